//! Damped least-squares inverse kinematics of the fingertips.

use nalgebra::{Matrix3, Matrix3x4, Point3, Vector4};

use super::hand_screwdriver::{Finger, HandScrewdriverModel, TaskLayout, TASK_DOF};
use crate::error::{check_vector, HandSimError, Result};

/// Settings of [`HandScrewdriverModel::fingertip_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkConfig {
    /// Damping lambda of dq = J^T (J J^T + lambda^2 I)^-1 e (default: 0.01 m).
    pub damping: f64,
    /// Largest joint change per iteration (default: 0.2 rad).
    pub max_step_rad: f64,
    /// Stop when every fingertip is this close to its target (default: 1e-5 m).
    pub tolerance: f64,
    /// Iteration cap (default: 100).
    pub max_iterations: usize,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            damping: 0.01,
            max_step_rad: 0.2,
            tolerance: 1e-5,
            max_iterations: 100,
        }
    }
}

/// The outcome of an IK solve; not reaching a target is a status, not an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkResult {
    /// The configuration found (object entries copied from the start, hand within limits).
    pub q: [f64; TASK_DOF],
    /// Distance of each fingertip from its target (0 for fingers without one) (m).
    pub residuals: [f64; 3],
    /// Iterations used.
    pub iterations: usize,
    /// Whether every residual is below the tolerance.
    pub converged: bool,
}

impl HandScrewdriverModel {
    /// Moves each finger that has a target so its fingertip centre reaches it, within joint
    /// limits, starting from `q_start`; fingers without a target keep their joints.
    pub fn fingertip_ik(
        &self,
        q_start: &[f64],
        world_targets: &[Option<Point3<f64>>; 3],
        config: &IkConfig,
    ) -> Result<IkResult> {
        check_vector("q_start", q_start, TASK_DOF)?;
        for target in world_targets.iter().flatten() {
            check_vector("fingertip target", target.coords.as_slice(), 3)?;
        }
        if !(config.damping > 0.0 && config.max_step_rad > 0.0 && config.tolerance > 0.0) {
            return Err(HandSimError::InvalidParameter {
                what: "IkConfig",
                value: config
                    .damping
                    .min(config.max_step_rad)
                    .min(config.tolerance),
                reason: "damping, max_step_rad and tolerance must be positive",
            });
        }
        let limits = self.task_limits();
        let mut q = [0.0; TASK_DOF];
        q.copy_from_slice(q_start);
        let mut residuals = [0.0; 3];
        let mut iterations = 0;
        loop {
            let kin = self.kinematics(&q)?;
            let tips = self.fingertip_positions(&kin);
            for (k, target) in world_targets.iter().enumerate() {
                residuals[k] = target.map_or(0.0, |t| (t - tips[k]).norm());
            }
            let converged = residuals.iter().all(|&r| r < config.tolerance);
            if converged || iterations == config.max_iterations {
                return Ok(IkResult {
                    q,
                    residuals,
                    iterations,
                    converged,
                });
            }
            iterations += 1;
            let jacobians = self.fingertip_jacobians(&kin)?;
            for finger in Finger::ALL {
                let Some(target) = world_targets[finger.index()] else {
                    continue;
                };
                let range = TaskLayout::finger_range(finger);
                let j: Matrix3x4<f64> = jacobians[finger.index()]
                    .fixed_columns::<4>(range.start)
                    .into();
                let error = target - tips[finger.index()];
                let jjt = j * j.transpose() + Matrix3::identity() * config.damping.powi(2);
                let Some(solved) = jjt.lu().solve(&error) else {
                    continue;
                };
                let mut dq: Vector4<f64> = j.transpose() * solved;
                let largest = dq.amax();
                if largest > config.max_step_rad {
                    dq *= config.max_step_rad / largest;
                }
                for (k, i) in range.enumerate() {
                    q[i] = (q[i] + dq[k]).clamp(limits[i].0, limits[i].1);
                }
            }
        }
    }
}
