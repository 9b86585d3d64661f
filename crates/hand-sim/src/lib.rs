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
//! ```no_run
//! use hand_sim::{HandScrewdriverModel, Finger};
//! # fn main() -> hand_sim::Result<()> {
//! let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
//! let q = HandScrewdriverModel::default_task_q();
//! let kin = model.kinematics(&q)?;
//! let tips = model.fingertip_positions(&kin);
//! let jacobians = model.fingertip_jacobians(&kin)?;
//! println!("index tip at {} moves with column 1 as {}", tips[Finger::Index.index()],
//!          jacobians[0].column(1));
//! # Ok(()) }
//! ```
//!
//! - [`HandWorld`]: the hand, the screwdriver and the table on rapier3d-f64 0.30
//!   ([`Simulator`]): joint-space PD on the 12 finger joints (explicit torques, with the
//!   reference's armature), the screwdriver on a damped spherical joint at its tip, the cap on
//!   a free revolute joint, fingertip contact reports, seeded random starts with a settled grasp
//!   ([`InitialState::random`]), targets held for an action with an optional linear ramp.
//! - [`DepthCamera`]: a pinhole depth and segmentation camera ray cast against the world
//!   (conventions in [`camera`]).
//!
//! ```no_run
//! use hand_sim::*;
//! # fn main() -> hand_sim::Result<()> {
//! let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
//! let mut world = HandWorld::new(model, SimConfig::default(), GraspConfig::default())?;
//! let state = world.reset(&InitialState::random(7, &GraspConfig::default()))?;
//! let (targets, _) = turn_targets(world.model(), &state.q, -0.13, 4.0, world.config().joint_stiffness)?;
//! world.set_joint_targets(&targets)?;
//! let report = world.step(1.0)?;
//! let (depth, segmentation) = DepthCamera::new(CameraConfig::default())?.render(&world.render_primitives());
//! # let _ = (report, depth, segmentation); Ok(()) }
//! ```
//!
//! Limitations:
//! - collision geometry must be primitives (box, sphere, cylinder, capsule); URDF floating,
//!   planar and spherical joints are rejected;
//! - the finger joints are rapier impulse joints, solved iteratively: under grip loads a link
//!   sits up to about 1.3 mm from forward kinematics of the measured joint angles (1.2 mm at
//!   rest on the thumb tip); the finger links do not collide with each other;
//! - the index fingertip rests on the free-spinning cap and, from some random starts, loses
//!   contact for moments while holding (measured: 7 of 20 seeds over 5 s); the middle finger
//!   and thumb on the handle held in all 20. The cause, seen with
//!   [`HandWorld::link_contacts`]: the index's distal link lies almost flat across the cap,
//!   and the box of that link (`link_3.0`, 0.0196 x 0.0275 x 0.016 m) presses on the cap's
//!   top instead of the fingertip sphere: 15.1 N against 0 N after the nominal reset (the tip
//!   then hovers within the 0.5 mm that counts as contact), 6-16 N in the 5 of 20 random
//!   starts whose index tip is out of contact after the reset. With that box removed every
//!   index tip is in contact after the reset. In some of those starts the index's `link_0.0`
//!   also sits 3-6 deg off its joint axis (the impulse joint gives under the PD torques).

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
    HAND_TASK_DOF, TASK_DOF,
};
pub use model::inverse_kinematics::{IkConfig, IkResult};
pub use model::robot_model::{
    Collision, Geometry, Inertial, Joint, JointKind, JointLimits, Link, RobotModel,
};
pub use sim::grasp_closing::{closed_grasp, nearest_object_point, ClosedGrasp, GraspConfig};
pub use sim::hand_world::HandWorld;
pub use sim::scripted_turn::turn_targets;
pub use sim::sim_config::SimConfig;
pub use sim::simulator::{
    segment, FingertipContact, InitialState, SimState, Simulator, StepReport, TargetReport,
    WorldStatus,
};
