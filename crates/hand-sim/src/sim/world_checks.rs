//! What both engines' worlds check and compute the same way: their inputs, the drop test and
//! the workspace test.

use nalgebra::{Point3, Vector3};

use super::sim_config::SimConfig;
use super::simulator::{InitialState, WorldStatus};
use crate::error::{check_finite, HandSimError, Result};
use crate::model::hand_screwdriver::{HandScrewdriverModel, HAND_TASK_DOF, TASK_DOF};
use crate::model::robot_model::clamp_into_limits;

/// Height of the handle's top above the tip (m), for the drop check.
pub(crate) const HANDLE_TOP: f64 = 0.2;

/// The task q of `initial`, clamped into the model's limits; `Err` naming a non-finite entry.
pub(crate) fn initial_task_q(
    model: &HandScrewdriverModel,
    initial: &InitialState,
) -> Result<[f64; TASK_DOF]> {
    check_finite("initial hand q", &initial.hand_q)?;
    check_finite(
        "initial roll/pitch/yaw",
        &[initial.roll, initial.pitch, initial.yaw],
    )?;
    let mut q = initial.task_q();
    model.clamp_task_q(&mut q)?;
    Ok(q)
}

/// The 12 hand targets of `targets` (12 values, or a 16-entry task q whose object entries are
/// ignored), clamped into the limits, with the task indices that were clamped; `Err` on
/// another length or a non-finite value.
pub(crate) fn hand_targets(
    model: &HandScrewdriverModel,
    targets: &[f64],
) -> Result<([f64; HAND_TASK_DOF], Vec<usize>)> {
    if targets.len() != HAND_TASK_DOF && targets.len() != TASK_DOF {
        return Err(HandSimError::WrongLength {
            what: "joint targets (12 hand joints or a 16-entry task q)",
            expected: HAND_TASK_DOF,
            got: targets.len(),
        });
    }
    check_finite("joint targets", targets)?;
    let mut to = [0.0; HAND_TASK_DOF];
    to.copy_from_slice(&targets[..HAND_TASK_DOF]);
    let clamped = clamp_into_limits(&mut to, &model.task_limits());
    Ok((to, clamped))
}

/// `Err` unless a step's duration is finite and non-negative.
pub(crate) fn check_duration(duration_secs: f64) -> Result<()> {
    if duration_secs.is_finite() && duration_secs >= 0.0 {
        Ok(())
    } else {
        Err(HandSimError::InvalidParameter {
            what: "step duration_secs",
            value: duration_secs,
            reason: "must be finite and non-negative",
        })
    }
}

/// The screwdriver's tip on the table, world frame (m).
pub(crate) fn tip(model: &HandScrewdriverModel) -> Vector3<f64> {
    model
        .mounting
        .world_from_screwdriver_base
        .translation
        .vector
}

/// Distance of the handle top from its upright position (m), for the object at
/// `world_from_object`.
pub(crate) fn handle_top_offset(
    model: &HandScrewdriverModel,
    world_from_object: &nalgebra::Isometry3<f64>,
) -> f64 {
    let top = Point3::new(0.0, 0.0, HANDLE_TOP);
    let nominal = model.mounting.world_from_screwdriver_base * top;
    (world_from_object * top - nominal).norm()
}

/// The world's health from its moving bodies' positions (and, for rapier, velocities):
/// diverged on a non-finite value, left the workspace when one is farther than the radius
/// from the tip, dropped when the handle top is off by more than the threshold.
pub(crate) fn body_health(
    model: &HandScrewdriverModel,
    config: &SimConfig,
    bodies: impl Iterator<Item = (Vector3<f64>, bool)>,
    handle_top_offset: f64,
) -> WorldStatus {
    let tip = tip(model);
    let mut status = WorldStatus::Ok;
    for (p, finite) in bodies {
        if !(finite && p.iter().all(|v| v.is_finite())) {
            return WorldStatus::Diverged;
        }
        if (p - tip).norm() > config.workspace_radius {
            status = WorldStatus::LeftWorkspace;
        }
    }
    if status == WorldStatus::Ok && handle_top_offset > config.drop_threshold {
        status = WorldStatus::Dropped;
    }
    status
}
