//! Joint targets that make joint-space PD press the fingertips with chosen forces.

use nalgebra::Vector3;

use super::hand_screwdriver::{Finger, HandScrewdriverModel, TaskLayout, TASK_DOF};
use crate::error::{check_finite, check_vector, HandSimError, Result};

impl HandScrewdriverModel {
    /// Targets q* = q + K^-1 J_f^T F_f for each finger f: when the fingertips are held at q
    /// by contact, PD torques K (q* - q) = J^T F push them with exactly the world forces F
    /// (no tangential push from the fingers' anisotropic stiffness). Object entries are copied.
    pub fn targets_for_fingertip_forces(
        &self,
        q: &[f64],
        world_forces: &[Vector3<f64>; 3],
        joint_stiffness: f64,
    ) -> Result<[f64; TASK_DOF]> {
        check_vector("q", q, TASK_DOF)?;
        for f in world_forces {
            check_finite("fingertip force", f.as_slice())?;
        }
        if !(joint_stiffness > 0.0 && joint_stiffness.is_finite()) {
            return Err(HandSimError::InvalidParameter {
                what: "joint_stiffness",
                value: joint_stiffness,
                reason: "must be positive and finite",
            });
        }
        let kin = self.kinematics(q)?;
        let jacobians = self.fingertip_jacobians(&kin)?;
        let mut out = [0.0; TASK_DOF];
        out.copy_from_slice(q);
        for finger in Finger::ALL {
            let torque = jacobians[finger.index()].transpose() * world_forces[finger.index()];
            for i in TaskLayout::finger_range(finger) {
                out[i] += torque[i] / joint_stiffness;
            }
        }
        Ok(out)
    }
}
