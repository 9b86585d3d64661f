//! # grasp-lp
//!
//! Force-closure margins of a grasp, the paper's Section II-C (Eq. 15-20), on Clarabel.
//!
//! - [`Contact`] (position, pushing direction) and [`contact_frame`]; a [`Grasp`] adds the
//!   reference point (torques are about it), and beyond the paper, [`EnvironmentContact`]s
//!   (supports with their own friction cone) and an external wrench.
//! - [`grasp_matrix`]: planar 3 x 3n (fx, fy, tau_z; the paper's) or spatial 6 x 3n.
//! - [`MarginSolver`]: maximise eta subject to G lambda = 0 (+ w), F lambda >= eta 1,
//!   0 <= n_i . lambda_i <= n_f, eta >= 0; polyhedral cones (LP) or exact cones (SOCP); the
//!   standard cone |f_t| <= mu f_n or the paper's literal rows ([`ConeModel`]). Clarabel is
//!   called directly with a sparsity pattern built once per contact count and updated in place,
//!   a new normal-force limit included ([`MarginSolver::set_max_normal_force`]).
//! - [`GraspQuality`]: implemented by [`MarginSolver`] (eta) and [`FerrariCanny`] (epsilon).
//!
//! ```
//! use grasp_lp::{Contact, Grasp, MarginConfig, MarginSolver};
//! use nalgebra::{Point3, Vector3};
//! # fn main() -> grasp_lp::Result<()> {
//! // Three fingers at 120 degrees around a cylinder of radius 2 cm, pushing inwards.
//! let contacts = (0..3).map(|i| {
//!     let a = std::f64::consts::TAU * i as f64 / 3.0;
//!     let out = Vector3::new(a.cos(), a.sin(), 0.0);
//!     Contact { position: Point3::from(out * 0.02), normal: -out }
//! }).collect();
//! let mut solver = MarginSolver::new(MarginConfig::default())?;
//! let solution = solver.solve(&Grasp::new(contacts, Point3::origin()))?;
//! assert!(solution.status.is_solved() && solution.eta > 0.0);
//! # Ok(()) }
//! ```

mod config;
mod contact;
mod error;
mod ferrari_canny;
#[cfg(feature = "serde")]
mod grasp_file;
mod grasp_matrix;
mod margin_solver;
mod problem;
mod quality;
mod solution;

pub use config::{
    ConeModel, Formulation, MarginConfig, WrenchSpace, MAX_FACETS, MAX_MU, MAX_NORMAL_FORCE,
};
pub use contact::{contact_frame, Contact, EnvironmentContact, Grasp};
pub use error::{GraspError, Result};
pub use ferrari_canny::{FerrariCanny, MAX_SUBSETS};
#[cfg(feature = "serde")]
pub use grasp_file::parse_grasp_file;
pub use grasp_matrix::{contact_block, grasp_matrix, wrench_rows};
pub use margin_solver::MarginSolver;
pub use quality::{GraspQuality, Quality};
pub use solution::{GraspSolution, GraspStatus};

/// The nalgebra this crate's API is written in (points, vectors, the grasp matrix).
pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
