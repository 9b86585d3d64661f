//! # dexterous
//!
//! Dexterous in-hand manipulation in Rust: a facade over the workspace's crates, each behind
//! a feature (all on by default). `default-features = false, features = ["perception"]` brings
//! one library alone.
//!
//! | feature | module | crate |
//! | --- | --- | --- |
//! | `sim` | [`sim`] | `hand-sim`: URDF models, the rapier world, the depth camera |
//! | `perception` | [`perception`] | `perception-icp`: FPFH, RANSAC, ICP, tracking |
//! | `sdf` | [`sdf`] | `sdf-contact`: signed distance fields, contact projection |
//! | `grasp` | [`grasp`] | `grasp-lp`: the grasp-margin LP and SOCP |
//! | `ds` | [`ds`] | `ds-attractor`: force-to-attractor maps, dynamical systems |
//! | `diffusion` | [`diffusion`] | `diffusion-traj`: trajectory diffusion models |
//! | `task` | [`task`] | `screwdriver`: the task crate that composes them all |
//! | `lab` | [`lab`] | `screwdriver-lab`: the experiment harness on the task (campaigns, reports, figures, video) |
//!
//! The repository's top-level `examples/` show how the libraries fit together
//! (`cargo run --release --example closed_loop`).

/// The nalgebra every library's API is written in (points, vectors, poses), whichever
/// features are on.
pub use nalgebra;

#[cfg(feature = "diffusion")]
pub use diffusion_traj as diffusion;
#[cfg(feature = "ds")]
pub use ds_attractor as ds;
#[cfg(feature = "grasp")]
pub use grasp_lp as grasp;
#[cfg(feature = "sim")]
pub use hand_sim as sim;
#[cfg(feature = "perception")]
pub use perception_icp as perception;
#[cfg(feature = "task")]
pub use screwdriver as task;
#[cfg(feature = "lab")]
pub use screwdriver_lab as lab;
#[cfg(feature = "sdf")]
pub use sdf_contact as sdf;
