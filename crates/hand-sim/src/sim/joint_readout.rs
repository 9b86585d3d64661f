//! Reading the task's q and dq/dt off the engine's bodies.

use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

use super::physics::Physics;
use super::world_builder::WorldHandles;
use crate::model::hand_screwdriver::{HandScrewdriverModel, TaskLayout, HAND_TASK_DOF, TASK_DOF};

/// Angle of `rotation` about the unit `axis` (its twist), in (-pi, pi].
pub(crate) fn twist_angle(rotation: &UnitQuaternion<f64>, axis: &Vector3<f64>) -> f64 {
    let q = rotation.quaternion();
    2.0 * f64::atan2(q.imag().dot(axis), q.w)
}

/// Roll, pitch and yaw of R = Rx(roll) Ry(pitch) Rz(yaw), the screwdriver's joint chain.
pub(crate) fn roll_pitch_yaw(rotation: &Rotation3<f64>) -> (f64, f64, f64) {
    let m = rotation.matrix();
    let pitch = m[(0, 2)].clamp(-1.0, 1.0).asin();
    let roll = f64::atan2(-m[(1, 2)], m[(2, 2)]);
    let yaw = f64::atan2(-m[(0, 1)], m[(0, 0)]);
    (roll, pitch, yaw)
}

/// The inverse of [`roll_pitch_yaw`].
#[cfg(test)]
pub(crate) fn rotation_from_roll_pitch_yaw(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
}

/// `yaw` (wrapped) moved by whole turns to lie within pi of `previous` (unwrapped).
pub(crate) fn unwrap_angle(previous: f64, yaw: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    previous + (yaw - previous + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

fn body_pose(physics: &Physics, body: RigidBodyHandle) -> (Isometry3<f64>, Vector3<f64>) {
    physics
        .bodies
        .get(body)
        .map_or((Isometry3::identity(), Vector3::zeros()), |b| {
            (*b.position(), *b.angvel())
        })
}

/// Hand joint angles and rates in task order.
pub(crate) fn finger_joints(
    physics: &Physics,
    handles: &WorldHandles,
    model: &HandScrewdriverModel,
) -> ([f64; HAND_TASK_DOF], [f64; HAND_TASK_DOF]) {
    let mut q = [0.0; HAND_TASK_DOF];
    let mut q_dot = [0.0; HAND_TASK_DOF];
    for (t, &j) in handles.finger_joints.iter().enumerate() {
        let joint = &model.hand.joints[j];
        let (parent_body, body_from_parent) = handles.link_bodies[joint.parent_link];
        let (child_body, body_from_child) = handles.link_bodies[joint.child_link];
        let (world_from_parent_body, parent_angvel) = body_pose(physics, parent_body);
        let (world_from_child_body, child_angvel) = body_pose(physics, child_body);
        let world_from_joint = world_from_parent_body * body_from_parent * joint.parent_from_joint;
        let world_from_child = world_from_child_body * body_from_child;
        let relative = world_from_joint.rotation.inverse() * world_from_child.rotation;
        q[t] = twist_angle(&relative, &joint.axis);
        let world_axis = world_from_joint.rotation * joint.axis.into_inner();
        q_dot[t] = (child_angvel - parent_angvel).dot(&world_axis);
    }
    (q, q_dot)
}

/// Joint-space PD as explicit torques, tau = K (q* - q) - D dq/dt clamped to the effort
/// limit, applied equal and opposite to each joint's child and parent bodies.
pub(crate) fn apply_pd_torques(
    physics: &mut Physics,
    handles: &WorldHandles,
    model: &HandScrewdriverModel,
    targets: &[f64; HAND_TASK_DOF],
    gains: (f64, f64, f64),
) {
    let (stiffness, damping, max_torque) = gains;
    let (q, q_dot) = finger_joints(physics, handles, model);
    for (_, body) in physics.bodies.iter_mut() {
        body.reset_torques(false);
    }
    for (t, &j) in handles.finger_joints.iter().enumerate() {
        let joint = &model.hand.joints[j];
        let tau =
            (stiffness * (targets[t] - q[t]) - damping * q_dot[t]).clamp(-max_torque, max_torque);
        let (parent_body, body_from_parent) = handles.link_bodies[joint.parent_link];
        let (child_body, _) = handles.link_bodies[joint.child_link];
        let world_from_parent = body_pose(physics, parent_body).0 * body_from_parent;
        let axis = world_from_parent.rotation
            * (joint.parent_from_joint.rotation * joint.axis.into_inner());
        if let Some(b) = physics.bodies.get_mut(child_body) {
            b.add_torque(axis * tau, true);
        }
        if let Some(b) = physics.bodies.get_mut(parent_body) {
            b.add_torque(-axis * tau, true);
        }
    }
}

/// The object's wrapped roll, pitch, yaw, cap angle, and their rates (world angular velocity
/// components for the first three).
pub(crate) fn object_joints(physics: &Physics, handles: &WorldHandles) -> ([f64; 4], [f64; 4]) {
    let (world_from_object, object_angvel) = body_pose(physics, handles.object_body);
    let (world_from_cap, cap_angvel) = body_pose(physics, handles.cap_body);
    let (roll, pitch, yaw) = roll_pitch_yaw(&world_from_object.rotation.to_rotation_matrix());
    let relative = world_from_object.rotation.inverse() * world_from_cap.rotation;
    let cap = twist_angle(&relative, &Vector3::z());
    let axis = world_from_object.rotation * Vector3::z();
    let cap_rate = (cap_angvel - object_angvel).dot(&axis);
    (
        [roll, pitch, yaw, cap],
        [object_angvel.x, object_angvel.y, object_angvel.z, cap_rate],
    )
}

/// Assembles task q from hand and object parts; `yaw` is the unwrapped yaw.
pub(crate) fn task_vectors(
    hand: ([f64; HAND_TASK_DOF], [f64; HAND_TASK_DOF]),
    object: ([f64; 4], [f64; 4]),
    yaw: f64,
) -> ([f64; TASK_DOF], [f64; TASK_DOF]) {
    let mut q = [0.0; TASK_DOF];
    let mut q_dot = [0.0; TASK_DOF];
    q[..HAND_TASK_DOF].copy_from_slice(&hand.0);
    q_dot[..HAND_TASK_DOF].copy_from_slice(&hand.1);
    q[HAND_TASK_DOF..].copy_from_slice(&object.0);
    q_dot[HAND_TASK_DOF..].copy_from_slice(&object.1);
    q[TaskLayout::YAW] = yaw;
    (q, q_dot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roll_pitch_yaw_round_trips() {
        for (r, p, y) in [(0.0, 0.0, 0.0), (0.1, -0.2, 2.5), (-0.4, 0.3, -3.0)] {
            let rotation = rotation_from_roll_pitch_yaw(r, p, y).to_rotation_matrix();
            let (r2, p2, y2) = roll_pitch_yaw(&rotation);
            assert!((r - r2).abs() < 1e-12 && (p - p2).abs() < 1e-12 && (y - y2).abs() < 1e-12);
        }
    }

    #[test]
    fn unwrap_follows_turns() {
        let mut yaw = 3.0;
        // Turning positively through +pi: the wrapped angle jumps to -pi and climbs again.
        for wrapped in [-3.1, -2.5, -1.0] {
            yaw = unwrap_angle(yaw, wrapped);
        }
        assert!(
            (yaw - (-1.0 + std::f64::consts::TAU)).abs() < 1e-12,
            "{yaw}"
        );
        // And back down through it.
        for wrapped in [-2.5, 3.0, 2.0] {
            yaw = unwrap_angle(yaw, wrapped);
        }
        assert!((yaw - 2.0).abs() < 1e-12, "{yaw}");
    }
}
