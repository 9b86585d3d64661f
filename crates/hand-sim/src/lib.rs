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
//! Limitations: collision geometry must be primitives (box, sphere, cylinder, capsule); URDF
//! floating, planar and spherical joints are rejected.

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
