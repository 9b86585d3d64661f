//! Robot models from URDF: the kinematic tree, forward kinematics and point Jacobians.

pub mod fingertip_force;
pub mod forward_kinematics;
pub mod hand_screwdriver;
pub mod inverse_kinematics;
pub mod point_jacobian;
pub mod robot_model;
pub mod urdf_loader;
mod urdf_numbers;
