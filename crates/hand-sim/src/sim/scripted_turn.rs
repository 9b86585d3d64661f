//! A kinematically planned turn: the fingertips carried with the object to a goal pose that
//! is turned about the handle axis and upright, then pressed onto the surface.

use nalgebra::Vector3;

use super::grasp_closing::outward_normal;
use crate::error::Result;
use crate::model::hand_screwdriver::{HandScrewdriverModel, TaskLayout, TASK_DOF};
use crate::model::inverse_kinematics::{IkConfig, IkResult};

/// Joint targets for one turn step. The goal object pose has yaw `q[YAW] + delta_yaw` and
/// roll = pitch = 0 (upright); each measured fingertip centre is carried rigidly from the
/// current object pose to the goal (IK), then pressed with `grip_force_n` along the goal
/// surface's inward normal (see [`HandScrewdriverModel::targets_for_fingertip_forces`]). If
/// the contacts stick, the object follows the fingers. `q` is the measured task configuration.
pub fn turn_targets(
    model: &HandScrewdriverModel,
    q: &[f64],
    delta_yaw: f64,
    grip_force_n: f64,
    joint_stiffness: f64,
) -> Result<([f64; TASK_DOF], IkResult)> {
    let kin = model.kinematics(q)?;
    let world_from_object = model.world_from_object(&kin);
    let mut q_goal = [0.0; TASK_DOF];
    q_goal.copy_from_slice(q);
    q_goal[TaskLayout::ROLL] = 0.0;
    q_goal[TaskLayout::PITCH] = 0.0;
    q_goal[TaskLayout::YAW] += delta_yaw;
    let world_from_goal = model.world_from_object(&model.kinematics(&q_goal)?);
    let goal_from_world = world_from_goal * world_from_object.inverse();
    let tips = model.fingertip_positions(&kin);
    let goals = tips.map(|p| Some(goal_from_world * p));
    let moved = model.fingertip_ik(q, &goals, &IkConfig::default())?;
    q_goal[..TaskLayout::ROLL].copy_from_slice(&moved.q[..TaskLayout::ROLL]);
    let mut forces = [Vector3::zeros(); 3];
    for (k, goal) in goals.iter().enumerate() {
        let Some(goal) = goal else { continue };
        if let Some((_, n)) = outward_normal(model, &q_goal, goal)? {
            forces[k] = -n * grip_force_n;
        }
    }
    let targets = model.targets_for_fingertip_forces(&moved.q, &forces, joint_stiffness)?;
    Ok((targets, moved))
}
