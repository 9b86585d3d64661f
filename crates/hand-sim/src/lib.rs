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

pub mod error;
pub mod model;

pub use error::{HandSimError, Result};
pub use model::forward_kinematics::LinkPoses;
pub use model::hand_screwdriver::{
    Finger, HandScrewdriverModel, Mounting, SceneKinematics, TaskJacobian, TaskLayout,
    HAND_TASK_DOF, TASK_DOF,
};
pub use model::robot_model::{
    Collision, Geometry, Inertial, Joint, JointKind, JointLimits, Link, RobotModel,
};
