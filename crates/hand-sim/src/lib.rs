//! # hand-sim
//!
//! Robot models and the simulated world of in-hand manipulation.
//!
//! - [`RobotModel`]: a kinematic tree read from URDF (urdf-rs): forward kinematics of every
//!   link, analytic point Jacobians, joint limits and clamping.
//! - [`HandScrewdriverModel`]: the Allegro hand and the screwdriver as one model over the task's
//!   q in R^16 = index, middle, thumb joints (Allegro 0-3, 4-7, 12-15), then the screwdriver's
//!   roll, pitch, yaw and cap ([`TaskLayout`]); fingertip positions and 3 x 16 Jacobians.
//!
//! First use: load the hand and the screwdriver from their URDFs (this package's `assets/`,
//! or the directory in `HAND_SIM_ASSETS`; see [`HandScrewdriverModel::default_assets_dir`];
//! [`HandScrewdriverModel::reference`] needs no file) and ask where the fingertips are.
//!
//! ```
//! use hand_sim::{HandScrewdriverModel, Finger};
//! # fn main() -> hand_sim::Result<()> {
//! let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
//! let q = HandScrewdriverModel::default_task_q();
//! let kin = model.kinematics(&q)?;
//! let tips = model.fingertip_positions(&kin);
//! let jacobians = model.fingertip_jacobians(&kin)?;
//! println!("index tip at {} moves with column 1 as {}", tips[Finger::Index.index()],
//!          jacobians[0].column(1));
//! assert_eq!(jacobians[0].shape(), (3, 16));
//! # Ok(()) }
//! ```
//!
//! - [`HandWorld`]: the hand, the screwdriver and the table on rapier3d-f64 0.30
//!   ([`Simulator`]): joint-space PD on the 12 finger joints (explicit torques, with the
//!   reference's armature), the screwdriver on a damped spherical joint at its tip, the cap on
//!   a free revolute joint, fingertip contact reports, seeded random starts with a settled grasp
//!   ([`InitialState::random`]), targets held for an action with an optional linear ramp.
//! - `MujocoWorld` (cargo feature `mujoco`, off by default): the same world on MuJoCo 3.17
//!   through `mujoco-rs`, written as MJCF from the same parsed URDFs, with position actuators,
//!   finger self-collision (parent and child links excluded) and MuJoCo's warnings reported as
//!   [`WorldStatus::Warned`]. `tools/fetch_mujoco.sh` fetches the shared library from the
//!   `mujoco==3.17.0` wheel and prints the two variables the build and the run need.
//! - [`Simulator`] is the one interface of both worlds: reset, targets, step, state,
//!   fingertip contacts, the ground-truth pose, the camera's primitives, the PD stiffness.
//! - [`DepthCamera`]: a pinhole depth and segmentation camera ray cast against the world
//!   (conventions in [`camera`]).
//!
//! Then step the world: settle a seeded grasp, command a turn of -0.13 rad for 0.1 s, and look
//! through the camera.
//!
//! ```
//! use hand_sim::*;
//! # fn main() -> hand_sim::Result<()> {
//! let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
//! let mut world = HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default())?;
//! let state = world.reset(&InitialState::random(7, &GraspClosingConfig::default()))?;
//! let (targets, _) = turn_targets(world.model(), &state.q, -0.13, 4.0, world.config().joint_stiffness)?;
//! world.set_joint_targets(&targets)?;
//! let report = world.step(0.1)?;
//! assert_eq!(report.status, WorldStatus::Ok);
//! let (_depth, segmentation) = DepthCamera::new(CameraConfig::default())?.render(&world.render_primitives());
//! assert!(segmentation.ids.contains(&segment::SCREWDRIVER), "the camera sees the handle");
//! # Ok(()) }
//! ```
//!
//! Limitations:
//! - collision geometry must be primitives (box, sphere, cylinder, capsule); URDF floating,
//!   planar and spherical joints are rejected;
//! - the finger joints are rapier impulse joints, solved iteratively; each finger link gets
//!   the armature about its axis and the same inertia about the other directions
//!   ([`SimConfig::joint_off_axis_inertia`]), which keeps the links near forward kinematics
//!   of the measured joints under grip; the finger links do not collide with each other;
//! - the fingertip spheres are the fingers' only contact surfaces with the screwdriver: the
//!   distal-link boxes collide with the table only ([`SimConfig::distal_links_touch_object`]).
//!   The sphere stands in for the real sensor-covered fingertip and leaves the 16 mm between
//!   the box's end and the sphere uncovered; with the boxes on, the index box's back corner
//!   digs into the cap top in the reference default pose and carries the index's load
//!   ([`HandWorld::link_contacts`] shows it). The behaviour suite (`tests/world_behaviour.rs`)
//!   holds 200 random grasps 5 s with every fingertip in contact.

pub mod camera;
pub mod error;
pub mod model;
pub mod sim;

pub use camera::{
    CameraConfig, DepthCamera, DepthImage, Intrinsics, RenderPrimitive, SegmentationImage,
};
pub use error::{HandSimError, Result};
pub use model::forward_kinematics::LinkPoses;
pub use model::hand_screwdriver::{
    Finger, HandScrewdriverModel, Mounting, SceneKinematics, TaskJacobian, TaskLayout,
    ALLEGRO_RIGHT_URDF, ASSETS_ENV, HAND_TASK_DOF, SCREWDRIVER_URDF, TASK_DOF,
};
pub use model::inverse_kinematics::{IkConfig, IkResult};
pub use model::robot_model::{
    Collision, Geometry, Inertial, Joint, JointKind, JointLimits, Link, RobotModel,
};
pub use sim::grasp_closing::{closed_grasp, nearest_object_point, ClosedGrasp, GraspClosingConfig};
pub use sim::hand_world::HandWorld;
#[cfg(feature = "mujoco")]
pub use sim::mujoco::{check_library_version, MujocoConfig, MujocoWorld, MUJOCO_VERSION};
pub use sim::scripted_turn::turn_targets;
pub use sim::sim_config::SimConfig;
pub use sim::simulator::{
    segment, EngineWarning, FingertipContact, InitialState, SimState, Simulator, StepReport,
    TargetReport, WorldStatus,
};

/// The nalgebra this crate's API is written in (points, poses, Jacobians).
pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
