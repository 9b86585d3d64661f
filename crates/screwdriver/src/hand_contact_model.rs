//! [`sdf_contact::ContactModel`] from the hand's kinematics and the screwdriver's SDF.

use hand_sim::{HandScrewdriverModel, TaskLayout, TASK_DOF};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use sdf_contact::{Composite, ContactEval, ContactModel, Sdf, SdfError};

/// q's object entries: roll, pitch, yaw, cap.
const OBJECT_DOFS: [usize; 4] = [
    TaskLayout::ROLL,
    TaskLayout::PITCH,
    TaskLayout::YAW,
    TaskLayout::CAP,
];

/// The three fingertips of the hand against the screwdriver, over the task q in R^16.
///
/// The distance of fingertip f is SDF(object_from_world(q) p_f(q)) - r_tip, the gap between
/// the fingertip sphere and the surface; its row of the Jacobian is n^T (J_f - J_o) with n the
/// world-frame SDF gradient, J_f the fingertip centre's Jacobian and J_o that of the object
/// point at the same place (Eq. 12, with the object's coordinates in q).
///
/// With [`HandContactModel::one_sided`], a fingertip inside the surface counts as in contact
/// (distance 0, zero Jacobian row), so a projection moves only the fingertips that are off it.
/// The engine's contacts are compliant: a pressing fingertip sits a little inside the surface
/// by forward kinematics of the measured joints, and the two-sided model would pull it out of
/// contact.
///
/// With [`HandContactModel::pressing`], the distance is measured to a surface `depth` inside
/// the screwdriver's: a joint-position target projected onto it puts the fingertip that deep
/// into the object, and the hand's PD then presses it with about its fingertip stiffness
/// times the depth. [`HandContactModel::gaps`] always reports the true gaps.
#[derive(Debug)]
pub struct HandContactModel<'a> {
    model: &'a HandScrewdriverModel,
    sdf: &'a Composite,
    limits: Vec<(f64, f64)>,
    one_sided: bool,
    depth: f64,
    held: [bool; 3],
}

/// A fingertip's nearest surface point, outward normal and gap at one q (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingertipGap {
    /// Fingertip sphere centre.
    pub centre: Point3<f64>,
    /// Nearest point of the sphere to the surface (the contact point when touching).
    pub contact_point: Point3<f64>,
    /// Outward unit normal of the screwdriver there.
    pub outward_normal: Vector3<f64>,
    /// Sphere-to-surface gap (m, negative in penetration).
    pub gap: f64,
}

impl<'a> HandContactModel<'a> {
    /// The hand's fingertips against `sdf` (the screwdriver in its object frame).
    pub fn new(model: &'a HandScrewdriverModel, sdf: &'a Composite) -> Self {
        Self {
            model,
            sdf,
            limits: model.task_limits().to_vec(),
            one_sided: false,
            depth: 0.0,
            held: [true; 3],
        }
    }

    /// Restricts the model to the fingertips `held` marks (index, middle, thumb; default
    /// all): the others count as in contact (distance 0, zero Jacobian row), so a projection
    /// leaves the fingers a contact mode lifts where the plan put them.
    pub fn set_held(&mut self, held: [bool; 3]) {
        self.held = held;
    }

    /// The same model with penetrating fingertips counted as in contact (see the type's docs).
    pub fn one_sided(mut self) -> Self {
        self.one_sided = true;
        self
    }

    /// The same model with its zero set `depth` (m) inside the surface (see the type's docs).
    /// `Err` unless `depth` is in [0, [`HandContactModel::deepest_inside`]): at or beyond the
    /// object's deepest point there is no surface left to press onto, and a projection would
    /// move nothing.
    pub fn pressing(mut self, depth: f64) -> sdf_contact::Result<Self> {
        let deepest = self.deepest_inside();
        if !(depth.is_finite() && (0.0..deepest).contains(&depth)) {
            return Err(SdfError::Model(format!(
                "pressing depth must be in [0, {:.1} mm), the object's deepest point below its surface; got {} mm",
                1e3 * deepest,
                1e3 * depth
            )));
        }
        self.depth = depth;
        Ok(self)
    }

    /// How deep the object's deepest point lies below its surface (m): minus the least SDF
    /// along its axis (the object's z, where an axisymmetric object is deepest), sampled
    /// every 0.5 mm over 0.5 m.
    pub fn deepest_inside(&self) -> f64 {
        (0..=1000)
            .map(|i| {
                self.sdf
                    .distance(&Point3::new(0.0, 0.0, 0.0005 * f64::from(i)))
            })
            .fold(0.0, |deepest: f64, d| deepest.max(-d))
    }

    /// The fingertip gaps at `q` (the fingertips' SDF values, Eq. 11, and their normals).
    pub fn gaps(&self, q: &[f64]) -> sdf_contact::Result<[FingertipGap; 3]> {
        let kin = self.model.kinematics(q).map_err(sim_error)?;
        let world_from_object = self.model.world_from_object(&kin);
        let tips = self.model.fingertip_positions(&kin);
        let r = self.model.fingertip_radius;
        Ok(tips.map(|centre| {
            let (d, g) = self
                .sdf
                .distance_and_gradient(&world_from_object.inverse_transform_point(&centre));
            let n = world_from_object.rotation * g;
            FingertipGap {
                centre,
                contact_point: centre - n * r,
                outward_normal: n,
                gap: d - r,
            }
        }))
    }
}

fn sim_error(e: hand_sim::HandSimError) -> SdfError {
    SdfError::Model(e.to_string())
}

impl ContactModel for HandContactModel<'_> {
    fn dim(&self) -> usize {
        TASK_DOF
    }

    fn n_contacts(&self) -> usize {
        3
    }

    fn object_dofs(&self) -> &[usize] {
        &OBJECT_DOFS
    }

    fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }

    fn evaluate(&self, q: &DVector<f64>) -> sdf_contact::Result<ContactEval> {
        let kin = self.model.kinematics(q.as_slice()).map_err(sim_error)?;
        let world_from_object = self.model.world_from_object(&kin);
        let tips = self.model.fingertip_positions(&kin);
        let tip_jacobians = self.model.fingertip_jacobians(&kin).map_err(sim_error)?;
        let mut distances = DVector::zeros(3);
        let mut jacobian = DMatrix::zeros(3, TASK_DOF);
        for (f, tip) in tips.iter().enumerate() {
            let (d, g) = self
                .sdf
                .distance_and_gradient(&world_from_object.inverse_transform_point(tip));
            let n = world_from_object.rotation * g;
            let object_jacobian = self
                .model
                .object_point_jacobian(&kin, tip)
                .map_err(sim_error)?;
            // Eq. 12: dSDF/dp . (dp_tip/dq - dp_object/dq).
            let row = n.transpose() * (tip_jacobians[f] - object_jacobian);
            let gap = d - self.model.fingertip_radius + self.depth;
            if (self.one_sided && gap <= 0.0) || !self.held[f] {
                continue;
            }
            distances[f] = gap;
            jacobian.row_mut(f).copy_from(&row);
        }
        Ok(ContactEval {
            distances,
            jacobian,
        })
    }
}
