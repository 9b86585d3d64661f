//! Contacts, their frames, and a grasp (contacts, reference point, environment, external wrench).

use nalgebra::{Matrix3, Point3, Vector3, Vector6};

use crate::config::{check_force_bound, check_mu};
use crate::error::{GraspError, Result};

/// A fingertip contact in the world frame. `normal` is the unit direction in which the finger
/// pushes (into the object); it is normalised on use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point (m).
    pub position: Point3<f64>,
    /// Direction of the pushing force, into the object.
    pub normal: Vector3<f64>,
}

/// A contact of the object with the world (the screwdriver's tip on the table, say): a support
/// with its own friction cone and an optional normal-force bound, that does not count towards
/// the margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvironmentContact {
    /// Contact point (m).
    pub position: Point3<f64>,
    /// Direction of the force the world applies on the object.
    pub normal: Vector3<f64>,
    /// Friction coefficient of this contact.
    pub mu: f64,
    /// Upper bound of the normal force (N); `None` for unbounded.
    pub max_normal_force: Option<f64>,
}

/// An orthonormal contact frame: columns t1, t2, n (`R_i` of the paper's Section II-C).
pub fn contact_frame(normal: &Vector3<f64>) -> Matrix3<f64> {
    let n = normal.normalize();
    // The world axis least aligned with n gives a well-conditioned first tangent.
    let helper = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let t1 = helper.cross(&n).normalize();
    let t2 = n.cross(&t1);
    Matrix3::from_columns(&[t1, t2, n])
}

/// Everything the margin problem needs, in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Grasp {
    /// The hand's contacts.
    pub contacts: Vec<Contact>,
    /// The point torques are taken about (the observed cloud's centroid in the paper).
    pub reference_point: Point3<f64>,
    /// Supports of the object by the world (beyond the paper).
    pub environment: Vec<EnvironmentContact>,
    /// A wrench on the object besides the contacts (force N, torque N m about the reference
    /// point), gravity say; balance becomes G lambda + w = 0 (beyond the paper).
    pub external_wrench: Option<Vector6<f64>>,
}

impl Grasp {
    /// A grasp of the hand's contacts only, as in the paper.
    pub fn new(contacts: Vec<Contact>, reference_point: Point3<f64>) -> Self {
        Self {
            contacts,
            reference_point,
            environment: Vec::new(),
            external_wrench: None,
        }
    }

    /// `Err` naming the first bad entry: no contacts, a zero or NaN normal, a NaN position.
    pub fn validate(&self) -> Result<()> {
        if self.contacts.is_empty() {
            return Err(GraspError::NoContacts);
        }
        finite("reference_point", self.reference_point.coords.as_slice())?;
        for (i, c) in self.contacts.iter().enumerate() {
            finite(
                &format!("hand contact {i} position"),
                c.position.coords.as_slice(),
            )?;
            check_normal("hand", i, &c.normal)?;
        }
        for (i, c) in self.environment.iter().enumerate() {
            finite(
                &format!("environment contact {i} position"),
                c.position.coords.as_slice(),
            )?;
            check_normal("environment", i, &c.normal)?;
            check_mu("environment contact mu", c.mu)?;
            if let Some(bound) = c.max_normal_force {
                check_force_bound("environment contact max_normal_force", bound)?;
            }
        }
        if let Some(w) = &self.external_wrench {
            finite("external_wrench", w.as_slice())?;
        }
        Ok(())
    }
}

fn finite(what: &str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(GraspError::NonFinite {
            what: what.to_string(),
        })
    }
}

fn check_normal(which: &'static str, index: usize, n: &Vector3<f64>) -> Result<()> {
    let norm = n.norm();
    if norm.is_finite() && norm > 1e-12 {
        Ok(())
    } else {
        Err(GraspError::BadNormal {
            which,
            index,
            normal: [n.x, n.y, n.z],
        })
    }
}
