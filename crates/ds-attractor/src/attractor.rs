//! Fingertip attractors from contact forces (Eq. 21-23).
//!
//! Each contact is an impedance: a fingertip held by stiffness K_x (diagonal in the contact
//! frame: k_t, k_t along the tangents, k_n along the normal; Eq. 21) and commanded to
//! x* = x + dx pushes with K_x dx. So the displacement that makes contact force lambda_i is
//! dx_i = K_x^-1 G_i lambda_i (Eq. 22), where G_i is the 3 x 3 block of the contact's
//! force-to-position map: the world-to-contact-frame rotation R_i^T, with the result rotated
//! back to the world by R_i. In the world frame that is the compliance
//! C_i = R_i K_x^-1 R_i^T = (I - n n^T) / k_t + n n^T / k_n, independent of the choice of
//! tangents because both tangential stiffnesses are equal. Units: N / (N/m) = m.

use nalgebra::{Matrix3, Point3, Vector3};

use crate::error::{check_finite, check_positive, DsError, Result};

/// The contact stiffness of Eq. 21. `Default` is the paper's (300, 600) N/m.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactStiffness {
    /// k_t along both tangents (N/m; default 300).
    pub tangential: f64,
    /// k_n along the normal (N/m; default 600).
    pub normal: f64,
}

impl Default for ContactStiffness {
    fn default() -> Self {
        Self {
            tangential: 300.0,
            normal: 600.0,
        }
    }
}

/// How a contact force becomes a fingertip displacement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum ForceMap {
    /// G_i = R_i^T (world to contact frame), result back in the world: dx in metres. The default.
    #[default]
    ContactFrame,
    /// The paper's text taken literally: G_i is the contact's planar grasp-matrix block
    /// [I_{2x3}; skew(r_i)_{2,:}] about `reference_point`, so G_i lambda_i = (fx, fy, tau_z)
    /// and dx = K^-1 (fx, fy, tau_z) with K = diag(k_t, k_t, k_n) in world axes. Its third
    /// component is a torque over a stiffness (m^2, not m): kept only to reproduce the paper.
    PaperPlanarGrasp {
        /// The point torques are taken about (the object's centroid).
        reference_point: Point3<f64>,
    },
}

/// Computes attractors x* = x + K_x^-1 G_i lambda_i for contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttractorBuilder {
    stiffness: ContactStiffness,
    map: ForceMap,
}

impl AttractorBuilder {
    /// `Err` unless both stiffnesses are finite and positive.
    pub fn new(stiffness: ContactStiffness, map: ForceMap) -> Result<Self> {
        check_positive("tangential stiffness", stiffness.tangential)?;
        check_positive("normal stiffness", stiffness.normal)?;
        if let ForceMap::PaperPlanarGrasp { reference_point } = map {
            check_finite("reference_point", reference_point.coords.as_slice())?;
        }
        Ok(Self { stiffness, map })
    }

    /// The world-frame compliance C = R K_x^-1 R^T of a contact with this normal (m/N).
    pub fn compliance(&self, normal: &Vector3<f64>) -> Result<Matrix3<f64>> {
        let n = unit_normal(0, normal)?;
        let nn = n * n.transpose();
        Ok((Matrix3::identity() - nn) / self.stiffness.tangential + nn / self.stiffness.normal)
    }

    /// Eq. 22: the displacement dx_i (m) for contact force `force` (N, world frame).
    pub fn displacement(
        &self,
        position: &Point3<f64>,
        normal: &Vector3<f64>,
        force: &Vector3<f64>,
    ) -> Result<Vector3<f64>> {
        check_finite("contact force", force.as_slice())?;
        check_finite("contact position", position.coords.as_slice())?;
        match self.map {
            ForceMap::ContactFrame => Ok(self.compliance(normal)? * force),
            ForceMap::PaperPlanarGrasp { reference_point } => {
                unit_normal(0, normal)?;
                let r = position - reference_point;
                let tau_z = r.x * force.y - r.y * force.x;
                Ok(Vector3::new(
                    force.x / self.stiffness.tangential,
                    force.y / self.stiffness.tangential,
                    tau_z / self.stiffness.normal,
                ))
            }
        }
    }

    /// Eq. 23: the attractors x_i* = x_i + dx_i of contacts (position, normal) with forces.
    pub fn attractors(
        &self,
        contacts: &[(Point3<f64>, Vector3<f64>)],
        forces: &[Vector3<f64>],
    ) -> Result<Vec<Point3<f64>>> {
        if contacts.len() != forces.len() {
            return Err(DsError::WrongShape {
                what: "forces",
                expected: format!("one per contact ({})", contacts.len()),
                got: (forces.len(), 3),
            });
        }
        contacts
            .iter()
            .zip(forces)
            .enumerate()
            .map(|(i, ((p, n), f))| {
                unit_normal(i, n)?;
                Ok(p + self.displacement(p, n, f)?)
            })
            .collect()
    }
}

fn unit_normal(index: usize, n: &Vector3<f64>) -> Result<Vector3<f64>> {
    let norm = n.norm();
    if norm.is_finite() && norm > 1e-12 {
        Ok(n / norm)
    } else {
        Err(DsError::BadNormal {
            index,
            normal: [n.x, n.y, n.z],
        })
    }
}
