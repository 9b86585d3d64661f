//! Builds the rapier world from the hand and screwdriver models, so physics, planner and
//! camera share one description.
//!
//! - Every moving hand link is a dynamic body whose frame is the link frame; fixed-joint
//!   children (tip and contact frames) and the parked ring finger are merged into their
//!   parent body. Finger joints are impulse joints; joint-space PD runs as explicit torques
//!   (rapier 0.30's force-based motors fight the grip: they hold only a quarter as much of
//!   the commanded fingertip force, and multibody motors are broken in this version).
//! - The screwdriver body hangs on a spherical joint at its tip (roll, pitch and yaw about the
//!   tip, as the reference's three revolute joints), damped by velocity motors; the cap turns
//!   on a revolute joint. The screwdriver does not collide with the table (the joint holds it);
//!   the hand's links do not collide with each other.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

use super::physics::Physics;
use super::sim_config::SimConfig;
use super::simulator::segment;
use crate::error::Result;
use crate::model::hand_screwdriver::{Finger, HandScrewdriverModel, TaskLayout, HAND_TASK_DOF};
use crate::model::robot_model::{Geometry, JointKind, Link, RobotModel};

/// Mass properties gathered per body (in the body frame) while the world is built; rapier
/// only folds additional mass properties in at the next step, so they are summed here.
type MassAccumulator = HashMap<RigidBodyHandle, MassProperties>;

const HAND_GROUP: Group = Group::GROUP_1;
const OBJECT_GROUP: Group = Group::GROUP_2;
const TABLE_GROUP: Group = Group::GROUP_3;

/// Half extents of the table box (m); its top is at the screwdriver's tip.
const TABLE_HALF_EXTENTS: [f64; 3] = [0.4, 0.4, 0.025];

/// Handles of what the world needs to read and drive.
#[derive(Debug, Clone)]
pub(crate) struct WorldHandles {
    /// Per hand link: its body and the link's pose in that body.
    pub link_bodies: Vec<(RigidBodyHandle, Isometry3<f64>)>,
    /// Finger joints in task order, with the hand joint index each drives.
    /// Finger joints in task order, as indices into the hand model's joints.
    pub finger_joints: [usize; HAND_TASK_DOF],
    /// Fingertip sphere colliders (index, middle, thumb).
    pub fingertip_colliders: [ColliderHandle; 3],
    pub object_body: RigidBodyHandle,
    pub cap_body: RigidBodyHandle,
}

/// Builds the world at task configuration `q` (hand joints and object angles).
pub(crate) fn build_world(
    model: &HandScrewdriverModel,
    config: &SimConfig,
    q: &[f64],
) -> Result<(Physics, WorldHandles)> {
    let params = IntegrationParameters {
        dt: config.dt_secs,
        num_solver_iterations: config.solver_iterations,
        contact_natural_frequency: config.contact_natural_frequency,
        // Coulomb friction (one cone per contact point) so tangential forces are reported.
        friction_model: FrictionModel::Coulomb,
        // Rapier lets joints and contacts drift by this (default 1 mm) before correcting; over a
        // four-joint finger that sagged 2.2 mm under grip, 0.1 mm brings it to 0.6 mm.
        normalized_allowed_linear_error: 1e-4,
        ..IntegrationParameters::default()
    };
    let mut physics = Physics::new(params, Vector3::new(0.0, 0.0, config.gravity_z));
    let mut masses = HashMap::new();
    let kin = model.kinematics(q)?;
    let link_bodies = add_hand(
        &mut physics,
        &mut masses,
        model,
        config,
        &kin.hand.world_from_link,
    )?;
    let finger_joints = add_finger_joints(&mut physics, &mut masses, model, config, &link_bodies);
    let fingertip_colliders = fingertip_colliders(&physics, model, &link_bodies);
    let table_body = add_table(&mut physics, model, config);
    let (object_body, cap_body) = add_screwdriver(
        &mut physics,
        &mut masses,
        model,
        config,
        &kin.screwdriver.world_from_link,
        table_body,
    )?;
    for (body, props) in masses {
        if let Some(rb) = physics.bodies.get_mut(body) {
            rb.set_additional_mass_properties(props, true);
        }
    }
    Ok((
        physics,
        WorldHandles {
            link_bodies,
            finger_joints,
            fingertip_colliders,
            object_body,
            cap_body,
        },
    ))
}

fn is_ring_link(model: &HandScrewdriverModel, link: usize) -> bool {
    let mut link = link;
    while let Some(j) = model.hand.links[link].parent_joint {
        if TaskLayout::RING_JOINTS.contains(&model.hand.joints[j].name.as_str()) {
            return true;
        }
        link = model.hand.joints[j].parent_link;
    }
    false
}

fn add_hand(
    physics: &mut Physics,
    masses: &mut MassAccumulator,
    model: &HandScrewdriverModel,
    config: &SimConfig,
    world_from_link: &[Isometry3<f64>],
) -> Result<Vec<(RigidBodyHandle, Isometry3<f64>)>> {
    let hand = &model.hand;
    let palm = physics
        .bodies
        .insert(RigidBodyBuilder::fixed().pose(world_from_link[hand.root_link]));
    let mut link_bodies = vec![(palm, Isometry3::identity()); hand.links.len()];
    let gravity_scale = if config.hand_gravity { 1.0 } else { 0.0 };
    for &j in &hand.joint_order {
        let joint = &hand.joints[j];
        let child = joint.child_link;
        let merged = joint.kind == JointKind::Fixed || is_ring_link(model, child);
        link_bodies[child] = if merged {
            let (body, body_from_parent) = link_bodies[joint.parent_link];
            let parent_from_child =
                world_from_link[joint.parent_link].inverse() * world_from_link[child];
            (body, body_from_parent * parent_from_child)
        } else {
            let body = RigidBodyBuilder::dynamic()
                .pose(world_from_link[child])
                .gravity_scale(gravity_scale)
                .can_sleep(false);
            (physics.bodies.insert(body), Isometry3::identity())
        };
    }
    let distal: Vec<usize> = Finger::ALL
        .iter()
        .map(|&f| model.hand.moving_link_of(model.fingertip_link(f)))
        .collect();
    for (link, &(body, body_from_link)) in link_bodies.iter().enumerate() {
        let id = segment::HAND_LINK_BASE + link as u16;
        let filter = if distal.contains(&link) && !config.distal_links_touch_object {
            TABLE_GROUP
        } else {
            OBJECT_GROUP | TABLE_GROUP
        };
        let groups = InteractionGroups::new(HAND_GROUP, filter);
        attach_link(
            physics,
            masses,
            &hand.links[link],
            (body, &body_from_link),
            id,
            groups,
            config,
        );
    }
    Ok(link_bodies)
}

fn attach_link(
    physics: &mut Physics,
    masses: &mut MassAccumulator,
    link: &Link,
    (body, body_from_link): (RigidBodyHandle, &Isometry3<f64>),
    segment_id: u16,
    groups: InteractionGroups,
    config: &SimConfig,
) {
    for c in &link.collisions {
        let (shape, shape_fix) = shared_shape(&c.geometry);
        let collider = ColliderBuilder::new(shape)
            .position(body_from_link * c.link_from_shape * shape_fix)
            .density(0.0)
            .friction(config.friction)
            .user_data(u128::from(segment_id))
            .collision_groups(groups);
        physics
            .colliders
            .insert_with_parent(collider, body, &mut physics.bodies);
    }
    if let Some(inertial) = link.inertial {
        let props = MassProperties::with_inertia_matrix(
            inertial.center_of_mass,
            inertial.mass,
            inertial.inertia,
        )
        .transform_by(body_from_link);
        let total = masses.get(&body).map_or(props, |m| *m + props);
        masses.insert(body, total);
    }
}

/// A parry shape for a URDF primitive, with the rotation that maps parry's y-aligned
/// cylinders onto URDF's z-aligned ones.
pub(crate) fn shared_shape(geometry: &Geometry) -> (SharedShape, Isometry3<f64>) {
    let y_to_z = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
    match *geometry {
        Geometry::Cuboid { half_extents } => (
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            Isometry3::identity(),
        ),
        Geometry::Sphere { radius } => (SharedShape::ball(radius), Isometry3::identity()),
        Geometry::Cylinder { radius, length } => {
            (SharedShape::cylinder(length / 2.0, radius), y_to_z)
        }
        Geometry::Capsule { radius, length } => {
            (SharedShape::capsule_y(length / 2.0, radius), y_to_z)
        }
    }
}

/// Rotation taking the x axis onto `axis` (rapier's revolute joints turn about their frame's x).
fn x_onto(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn add_finger_joints(
    physics: &mut Physics,
    masses: &mut MassAccumulator,
    model: &HandScrewdriverModel,
    config: &SimConfig,
    link_bodies: &[(RigidBodyHandle, Isometry3<f64>)],
) -> [usize; HAND_TASK_DOF] {
    let hand: &RobotModel = &model.hand;
    let dofs = model.hand_dofs_of_task();
    let mut out = [0; HAND_TASK_DOF];
    for (t, &dof) in dofs.iter().enumerate() {
        let j = hand.dof_joints[dof];
        let joint = &hand.joints[j];
        let frame = Isometry3::from_parts(Translation3::identity(), x_onto(&joint.axis));
        let (parent_body, body_from_parent) = link_bodies[joint.parent_link];
        let (child_body, body_from_child) = link_bodies[joint.child_link];
        let data = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(body_from_parent * joint.parent_from_joint * frame)
            .local_frame2(body_from_child * frame)
            .contacts_enabled(false)
            .limits(JointAxis::AngX, [joint.limits.lower, joint.limits.upper])
            .build();
        physics
            .impulse_joints
            .insert(parent_body, child_body, data, true);
        out[t] = j;
        let axis = body_from_child.rotation * joint.axis.into_inner();
        add_armature(
            masses,
            child_body,
            &axis,
            (config.joint_armature, config.joint_off_axis_inertia),
        );
    }
    out
}

/// Rotor inertia `armature` about the joint axis and `off_axis` about every direction
/// perpendicular to it, added to the child body (same increase about every parallel axis, so
/// it can be added at the centre of mass).
fn add_armature(
    masses: &mut MassAccumulator,
    body: RigidBodyHandle,
    axis: &Vector3<f64>,
    (armature, off_axis): (f64, f64),
) {
    if let Some(props) = masses.get_mut(&body) {
        let along = axis * axis.transpose();
        let across = Matrix3::identity() - along;
        let inertia = props.reconstruct_inertia_matrix() + along * armature + across * off_axis;
        *props = MassProperties::with_inertia_matrix(props.local_com, props.mass(), inertia);
    }
}

fn fingertip_colliders(
    physics: &Physics,
    model: &HandScrewdriverModel,
    link_bodies: &[(RigidBodyHandle, Isometry3<f64>)],
) -> [ColliderHandle; 3] {
    crate::model::hand_screwdriver::Finger::ALL.map(|finger| {
        let link = model.fingertip_link(finger);
        let id = u128::from(segment::HAND_LINK_BASE + link as u16);
        let body = link_bodies[link].0;
        physics
            .bodies
            .get(body)
            .into_iter()
            .flat_map(|b| b.colliders().iter().copied())
            .find(|&c| {
                physics
                    .colliders
                    .get(c)
                    .is_some_and(|col| col.user_data == id && col.shape().as_ball().is_some())
            })
            .unwrap_or_else(ColliderHandle::invalid)
    })
}

fn add_table(
    physics: &mut Physics,
    model: &HandScrewdriverModel,
    config: &SimConfig,
) -> RigidBodyHandle {
    let tip = model
        .mounting
        .world_from_screwdriver_base
        .translation
        .vector;
    let [hx, hy, hz] = TABLE_HALF_EXTENTS;
    let table = physics
        .bodies
        .insert(RigidBodyBuilder::fixed().translation(Vector3::new(tip.x, tip.y, tip.z - hz)));
    let collider = ColliderBuilder::cuboid(hx, hy, hz)
        .friction(config.friction)
        .user_data(u128::from(segment::TABLE))
        .collision_groups(InteractionGroups::new(TABLE_GROUP, HAND_GROUP));
    physics
        .colliders
        .insert_with_parent(collider, table, &mut physics.bodies);
    table
}

fn add_screwdriver(
    physics: &mut Physics,
    masses: &mut MassAccumulator,
    model: &HandScrewdriverModel,
    config: &SimConfig,
    world_from_link: &[Isometry3<f64>],
    table: RigidBodyHandle,
) -> Result<(RigidBodyHandle, RigidBodyHandle)> {
    let sd = &model.screwdriver;
    let body_link = model.object_link();
    let cap_link = sd.link_index("cap_link")?;
    let object = physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(world_from_link[body_link])
            .can_sleep(false),
    );
    let cap = physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(world_from_link[cap_link])
            .can_sleep(false),
    );
    for (link, body) in [(body_link, object), (cap_link, cap)] {
        let groups = InteractionGroups::new(OBJECT_GROUP, HAND_GROUP);
        attach_link(
            physics,
            masses,
            &sd.links[link],
            (body, &Isometry3::identity()),
            segment::SCREWDRIVER,
            groups,
            config,
        );
    }
    let table_from_world = physics
        .bodies
        .get(table)
        .map(|b| b.position().inverse())
        .unwrap_or_else(Isometry3::identity);
    let tip = GenericJointBuilder::new(JointAxesMask::LOCKED_SPHERICAL_AXES)
        .local_frame1(table_from_world * model.mounting.world_from_screwdriver_base)
        .local_frame2(Isometry3::identity())
        .contacts_enabled(false)
        .motor_model(JointAxis::AngX, MotorModel::ForceBased)
        .motor_model(JointAxis::AngY, MotorModel::ForceBased)
        .motor_model(JointAxis::AngZ, MotorModel::ForceBased)
        .motor_velocity(JointAxis::AngX, 0.0, config.object_tilt_damping)
        .motor_velocity(JointAxis::AngY, 0.0, config.object_tilt_damping)
        .motor_velocity(JointAxis::AngZ, 0.0, config.object_yaw_damping)
        .build();
    physics.impulse_joints.insert(table, object, tip, true);
    let cap_joint = sd
        .joints
        .iter()
        .find(|j| j.child_link == cap_link)
        .map(|j| j.parent_from_joint)
        .unwrap_or_else(Isometry3::identity);
    let z_frame = Isometry3::from_parts(Translation3::identity(), x_onto(&Vector3::z()));
    let cap_data = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(cap_joint * z_frame)
        .local_frame2(z_frame)
        .contacts_enabled(false)
        .build();
    physics.impulse_joints.insert(object, cap, cap_data, true);
    Ok((object, cap))
}
