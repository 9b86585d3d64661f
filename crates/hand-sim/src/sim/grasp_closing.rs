//! Seeded initial states and the kinematic grasp that closes the fingers onto the handle.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

use super::simulator::{InitialState, Simulator};
use super::world_builder::shared_shape;
use crate::error::{HandSimError, Result};
use crate::model::hand_screwdriver::{HandScrewdriverModel, HAND_TASK_DOF, TASK_DOF};
use crate::model::inverse_kinematics::{IkConfig, IkResult};

/// How initial states are drawn and how the grasp is closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspClosingConfig {
    /// Half-width of the uniform roll and pitch noise (default: 0.05 rad).
    pub tilt_noise: f64,
    /// Half-width of the uniform noise on each hand joint about the default pose
    /// (default: 0.03 rad).
    pub hand_noise: f64,
    /// Force with which each fingertip presses along the surface normal once closed
    /// (default: 4 N).
    pub grip_force_n: f64,
    /// Simulated time for the fingers to close and settle (default: 0.6 s), split over
    /// `closing_passes`.
    pub settle_secs: f64,
    /// Closing passes (default: 3): each recomputes the grasp on the settled pose and doubles
    /// the grip force of every fingertip still out of contact.
    pub closing_passes: usize,
}

impl Default for GraspClosingConfig {
    fn default() -> Self {
        Self {
            tilt_noise: 0.05,
            hand_noise: 0.03,
            grip_force_n: 4.0,
            settle_secs: 0.6,
            closing_passes: 3,
        }
    }
}

impl GraspClosingConfig {
    /// Checks the fields once; [`crate::HandWorld::new`] calls it.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("GraspClosingConfig.grip_force_n", self.grip_force_n),
            ("GraspClosingConfig.settle_secs", self.settle_secs),
        ];
        for (what, value) in checks {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(HandSimError::InvalidParameter {
                    what,
                    value,
                    reason: "must be non-negative and finite",
                });
            }
        }
        Ok(())
    }
}

impl InitialState {
    /// The reference default pose with the screwdriver upright at yaw 0.
    pub fn nominal() -> Self {
        let q = HandScrewdriverModel::default_task_q();
        let mut hand_q = [0.0; HAND_TASK_DOF];
        hand_q.copy_from_slice(&q[..HAND_TASK_DOF]);
        Self {
            roll: 0.0,
            pitch: 0.0,
            yaw: 0.0,
            hand_q,
        }
    }

    /// A seeded random start: yaw uniform in [-pi, pi], roll and pitch uniform within
    /// `tilt_noise`, hand joints within `hand_noise` of the default pose.
    pub fn random(seed: u64, config: &GraspClosingConfig) -> Self {
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        let mut state = Self::nominal();
        let pi = std::f64::consts::PI;
        state.yaw = rng.gen_range(-pi..pi);
        let tilt = config.tilt_noise.abs();
        if tilt > 0.0 {
            state.roll = rng.gen_range(-tilt..tilt);
            state.pitch = rng.gen_range(-tilt..tilt);
        }
        let noise = config.hand_noise.abs();
        if noise > 0.0 {
            for v in &mut state.hand_q {
                *v += rng.gen_range(-noise..noise);
            }
        }
        state
    }

    /// Task q of this start (cap at 0).
    pub fn task_q(&self) -> [f64; TASK_DOF] {
        let mut q = [0.0; TASK_DOF];
        q[..HAND_TASK_DOF].copy_from_slice(&self.hand_q);
        q[HAND_TASK_DOF] = self.roll;
        q[HAND_TASK_DOF + 1] = self.pitch;
        q[HAND_TASK_DOF + 2] = self.yaw;
        q
    }
}

/// Nearest point of the screwdriver's surface (body and cap) to `world_point` at task q, with
/// the signed distance (negative inside).
pub fn nearest_object_point(
    model: &HandScrewdriverModel,
    q: &[f64],
    world_point: &Point3<f64>,
) -> Result<(Point3<f64>, f64)> {
    let kin = model.kinematics(q)?;
    let mut best = (*world_point, f64::INFINITY);
    for (link, world_from_link) in kin.screwdriver.world_from_link.iter().enumerate() {
        for c in &model.screwdriver.links[link].collisions {
            let (shape, fix) = shared_shape(&c.geometry);
            let pose: Isometry3<f64> = world_from_link * c.link_from_shape * fix;
            let projection = shape.project_point(&pose, world_point, false);
            let distance = (projection.point - world_point).norm();
            let signed = if projection.is_inside {
                -distance
            } else {
                distance
            };
            if signed < best.1 {
                best = (projection.point, signed);
            }
        }
    }
    Ok(best)
}

/// Unit outward normal of the screwdriver's surface at its point nearest to `world_point`
/// (the direction from that surface point to `world_point`, flipped when inside), with the
/// surface point; `None` when the point lies exactly on the surface.
pub fn outward_normal(
    model: &HandScrewdriverModel,
    q: &[f64],
    world_point: &Point3<f64>,
) -> Result<Option<(Point3<f64>, Vector3<f64>)>> {
    let (surface, signed) = nearest_object_point(model, q, world_point)?;
    Ok((signed.abs() > 1e-12).then(|| (surface, (world_point - surface) / signed)))
}

/// A closed grasp: the touching configuration and the joint targets that press from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedGrasp {
    /// IK that puts each fingertip sphere on the surface (touching, not penetrating).
    pub touch: IkResult,
    /// Outward surface normals at the touch points (world frame).
    pub normals: [Vector3<f64>; 3],
    /// Joint targets: `touch.q` plus the offsets that press each fingertip with `grip_force_n`
    /// along -normal through PD of stiffness `joint_stiffness`.
    pub targets: [f64; TASK_DOF],
}

/// Closes the fingers from `q` onto the nearest points of the screwdriver: IK to touch, then
/// targets that press each fingertip with `grip_force_n[finger]` along the inward normal.
pub fn closed_grasp(
    model: &HandScrewdriverModel,
    q: &[f64],
    grip_force_n: [f64; 3],
    joint_stiffness: f64,
) -> Result<ClosedGrasp> {
    let kin = model.kinematics(q)?;
    let tips = model.fingertip_positions(&kin);
    let mut goals = [None; 3];
    for (k, tip) in tips.iter().enumerate() {
        goals[k] =
            outward_normal(model, q, tip)?.map(|(surface, n)| surface + n * model.fingertip_radius);
    }
    let touch = model.fingertip_ik(q, &goals, &IkConfig::default())?;
    let kin = model.kinematics(&touch.q)?;
    let mut normals = [Vector3::zeros(); 3];
    for (k, tip) in model.fingertip_positions(&kin).iter().enumerate() {
        if let Some((_, n)) = outward_normal(model, &touch.q, tip)? {
            normals[k] = n;
        }
    }
    let forces = std::array::from_fn(|k| -normals[k] * grip_force_n[k]);
    let targets = model.targets_for_fingertip_forces(&touch.q, &forces, joint_stiffness)?;
    Ok(ClosedGrasp {
        touch,
        normals,
        targets,
    })
}

/// Closes the grasp of a freshly reset `world` on task configuration `q`: closes on `q`, then
/// again on each settled pose, pressing twice as hard with the fingertips not yet in contact.
/// `joint_stiffness` is the world's PD stiffness (N m/rad), which turns forces into targets.
/// Both engines' `reset` end with it.
pub(crate) fn settle_grasp(
    world: &mut dyn Simulator,
    model: &HandScrewdriverModel,
    grasp: &GraspClosingConfig,
    joint_stiffness: f64,
    q: &[f64; TASK_DOF],
) -> Result<()> {
    let mut q_measured = *q;
    let mut forces = [grasp.grip_force_n; 3];
    let passes = grasp.closing_passes.max(1);
    for pass in 0..passes {
        let closed = closed_grasp(model, &q_measured, forces, joint_stiffness)?;
        world.set_joint_targets(&closed.targets)?;
        world.step(grasp.settle_secs / passes as f64)?;
        q_measured = world.state().q;
        for contact in world.contacts() {
            if !contact.in_contact && pass + 1 < passes {
                forces[contact.finger.index()] *= 2.0;
            }
        }
    }
    Ok(())
}
