//! The physics world: hand, screwdriver and table on rapier, and with the `mujoco` feature on
//! MuJoCo; both behind the [`simulator::Simulator`] trait.

pub mod grasp_closing;
pub mod hand_world;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod scripted_turn;
pub mod sim_config;
pub mod simulator;

mod contact_report;
mod joint_readout;
mod physics;
mod target_ramp;
mod world_builder;
mod world_checks;
