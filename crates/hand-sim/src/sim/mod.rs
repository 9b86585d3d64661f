//! The physics world: hand, screwdriver and table on rapier.

pub mod grasp_closing;
pub mod hand_world;
pub mod scripted_turn;
pub mod sim_config;
pub mod simulator;

mod contact_report;
mod joint_readout;
mod physics;
mod world_builder;
