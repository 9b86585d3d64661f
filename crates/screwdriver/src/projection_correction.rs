//! The paper's Section II-B in the loop: after each executed step, the configuration the plan
//! asks for next is projected onto the screwdriver's SDF at its estimated pose (Algorithm 1,
//! Eq. 11-14), and "the projected configuration q* is then used to replace the diffusion model
//! output before proceeding to the next manipulation step".

use nalgebra::DVector;
use sdf_contact::{ContactProjector, Projection, ProjectorConfig};

use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use hand_sim::{HAND_TASK_DOF, TASK_DOF};

/// Projects the measured-and-estimated configuration onto contact.
#[derive(Debug)]
pub struct ProjectionCorrector {
    projector: ContactProjector,
}

impl ProjectionCorrector {
    /// With `config` (its `Default` is the paper's gradient descent: rates middle 0.05, index
    /// and thumb 0.01, epsilon 1.5 mm, 200 iterations).
    pub fn new(config: ProjectorConfig) -> Result<Self> {
        Ok(Self {
            projector: ContactProjector::new(config)?,
        })
    }

    /// q* from q (hand joints as given, object from perception), the object held by
    /// Eq. 13's penalty. A projection that does not converge is returned with its status.
    pub fn correct(
        &self,
        contact_model: &HandContactModel<'_>,
        q: &[f64; TASK_DOF],
    ) -> Result<([f64; TASK_DOF], Projection)> {
        let q0 = DVector::from_column_slice(q);
        let projection = self.projector.project(contact_model, &q0, None)?;
        let mut out = [0.0; TASK_DOF];
        out.copy_from_slice(projection.q.as_slice());
        Ok((out, projection))
    }

    /// The plan's output for this step projected: the joint targets q[0..12] + `action` with
    /// the object at its estimate in q, projected onto contact; returns the projected targets.
    pub fn correct_plan(
        &self,
        contact_model: &HandContactModel<'_>,
        q: &[f64; TASK_DOF],
        action: &[f64; HAND_TASK_DOF],
    ) -> Result<([f64; HAND_TASK_DOF], Projection)> {
        let mut planned = *q;
        for (p, a) in planned.iter_mut().zip(action) {
            *p += a;
        }
        let (projected, projection) = self.correct(contact_model, &planned)?;
        let mut targets = [0.0; HAND_TASK_DOF];
        targets.copy_from_slice(&projected[..HAND_TASK_DOF]);
        Ok((targets, projection))
    }
}
