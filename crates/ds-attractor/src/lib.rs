//! # ds-attractor
//!
//! Force-aware fingertip targets and the dynamical systems that reach them (the paper's
//! Section II-C 2, Eq. 21-23, and its future work: the attractor as a high-rate controller).
//!
//! - [`AttractorBuilder`]: x_i* = x_i + K_x^-1 G_i lambda_i with K_x = diag(k_t, k_t, k_n) in
//!   each contact's frame ([`ContactStiffness`], default 300, 300, 600 N/m); see [`attractor`]
//!   for what G_i is.
//! - [`DynamicalSystem`] (blanket impl for closures), [`LinearDs`], and [`FingertipDs`], the
//!   Khadivar-Billard law with clipped error, RBF gain and passive-DS damping.
//! - [`integrate`] a DS at a rate (Euler or RK4); [`dls_joint_velocity`] maps a Cartesian
//!   velocity to joints through a Jacobian, [`weighted_dls_joint_velocity`] with per-joint
//!   weights, such as [`joint_limit_weights`]' that slow joints near their limits;
//!   [`joint_torque`] gives J^T F.
//!
//! ```
//! use ds_attractor::{AttractorBuilder, ContactStiffness, ForceMap};
//! use nalgebra::{Point3, Vector3};
//! # fn main() -> ds_attractor::Result<()> {
//! let builder = AttractorBuilder::new(ContactStiffness::default(), ForceMap::ContactFrame)?;
//! // 3 N pushing along the normal -x: the target goes 5 mm into the object (3 N / 600 N/m).
//! let target = builder.attractors(&[(Point3::new(0.02, 0.0, 0.15), -Vector3::x())], &[Vector3::new(-3.0, 0.0, 0.0)])?;
//! assert!((target[0].x - 0.015).abs() < 1e-12);
//! # Ok(()) }
//! ```

pub mod attractor;
mod dynamical_system;
mod error;
mod integrator;
mod joint_step;
mod passive_ds;

pub use attractor::{AttractorBuilder, ContactStiffness, ForceMap};
pub use dynamical_system::{DynamicalSystem, LinearDs};
pub use error::{DsError, Result};
pub use integrator::{integrate, step, Scheme};
pub use joint_step::{dls_joint_velocity, joint_limit_weights, weighted_dls_joint_velocity};
pub use passive_ds::{joint_torque, pd_compliance, FingertipDs, PassiveDsConfig};

/// The nalgebra this crate's API is written in (points, vectors, matrices).
pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
