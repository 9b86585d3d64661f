//! # sdf-contact
//!
//! Signed distance fields and the contact projection of the paper's Section II-B.
//!
//! - [`Sdf`]: signed distance (negative inside) and gradient in an object's frame;
//!   [`WorldSdf`] places one with `world_from_object`.
//! - Exact primitives ([`Sphere`], [`Capsule`], [`Cylinder`] with flat caps, [`Cuboid`]),
//!   [`Transformed`] and [`Union`]; a [`Composite`] is a union of placed primitives, and
//!   [`sample_surface`] draws its model cloud (uniform by area, seeded).
//! - [`Sdf::distance_and_gradient_batch`] evaluates many points in one call; a composite of
//!   cylinders (the screwdriver) runs it four points at a time in SIMD lanes (its speed
//!   against one-point calls: `cargo bench -p sdf-contact --bench sdf`).
//! - [`MeshSdf`] on a parry triangle mesh (exact, slow) and [`GridSdf`] (trilinear, fast).
//! - [`ContactModel`]: contact distances and their Jacobian over a configuration q;
//!   [`ContactProjector`] moves q until every contact is on the surface: the paper's gradient
//!   descent (Algorithm 1, Eq. 11-14) or Levenberg-Marquardt, with an optional smoothness term.
//!
//! First use: put a fingertip on an object's surface. A planar two-link finger (joints about
//! z at the origin and 40 mm out, a 40 mm distal link) touches a cylinder of radius 20 mm that
//! may slide along x; q = (joint 1, joint 2, the object's x). The projector moves q until the
//! tip is on the surface, keeping the object where it was (Eq. 13).
//!
//! ```
//! use nalgebra::{DMatrix, DVector, Point3, Vector3};
//! use sdf_contact::{ContactEval, ContactModel, ContactProjector, Cylinder, ProjectorConfig, Sdf};
//!
//! struct Finger { object: Cylinder, limits: Vec<(f64, f64)> }
//!
//! impl ContactModel for Finger {
//!     fn dim(&self) -> usize { 3 }
//!     fn n_contacts(&self) -> usize { 1 }
//!     fn object_dofs(&self) -> &[usize] { &[2] }
//!     fn limits(&self) -> &[(f64, f64)] { &self.limits }
//!     fn evaluate(&self, q: &DVector<f64>) -> sdf_contact::Result<ContactEval> {
//!         let (a, b) = (q[0], q[0] + q[1]);
//!         let knuckle = Point3::new(0.04 * a.cos(), 0.04 * a.sin(), 0.0);
//!         let tip = knuckle + Vector3::new(0.04 * b.cos(), 0.04 * b.sin(), 0.0);
//!         let centre = Vector3::new(q[2], 0.0, 0.0);
//!         let (d, n) = self.object.distance_and_gradient(&(tip - centre));
//!         // Eq. 12: dSDF/dp times dp/dq, one column per coordinate of q.
//!         let z = Vector3::z();
//!         let jacobian = DMatrix::from_row_slice(1, 3, &[
//!             n.dot(&z.cross(&tip.coords)),
//!             n.dot(&z.cross(&(tip - knuckle))),
//!             -n.x,
//!         ]);
//!         Ok(ContactEval { distances: DVector::from_element(1, d), jacobian })
//!     }
//! }
//!
//! # fn main() -> sdf_contact::Result<()> {
//! let finger = Finger {
//!     object: Cylinder::new(0.05, 0.02)?,
//!     limits: vec![(-1.5, 1.5), (-1.5, 1.5), (f64::NEG_INFINITY, f64::INFINITY)],
//! };
//! // The object sits 70 mm out on x; the finger starts bent away from it, 21 mm off.
//! let q0 = DVector::from_vec(vec![0.4, 0.3, 0.07]);
//! let projector = ContactProjector::new(ProjectorConfig::levenberg_marquardt())?;
//! let projection = projector.project(&finger, &q0, None)?;
//! assert!(projection.converged());
//! assert!(projection.max_residual < 1.5e-3 && projection.object_drift < 1e-3);
//! # Ok(()) }
//! ```
//!
//! Distances come from exact primitives and their unions:
//!
//! ```
//! use nalgebra::{Isometry3, Point3, Vector3};
//! use sdf_contact::{Composite, Cylinder, Primitive, Sdf, Sphere};
//! # fn main() -> sdf_contact::Result<()> {
//! let shape = Composite::from_parts(vec![
//!     (Cylinder::new(0.05, 0.02)?.into(), Isometry3::translation(0.0, 0.0, 0.15)),
//!     (Primitive::from(Sphere::new(0.01)?), Isometry3::identity()),
//! ])?;
//! let (d, gradient) = shape.distance_and_gradient(&Point3::new(0.03, 0.0, 0.15));
//! assert!((d - 0.01).abs() < 1e-12 && (gradient - Vector3::x()).norm() < 1e-12);
//! # Ok(()) }
//! ```

mod backtracking_descent;
mod coaxial;
mod composite;
mod contact_model;
mod contact_projector;
mod error;
mod grid_sdf;
mod mesh_sdf;
pub mod primitives;
mod projection;
mod projector_config;
mod sampling;
mod sdf;
mod transformed;
mod union;

pub use composite::Composite;
pub use contact_model::{ContactEval, ContactModel};
pub use contact_projector::ContactProjector;
pub use error::{Result, SdfError};
pub use grid_sdf::GridSdf;
pub use mesh_sdf::MeshSdf;
/// The nalgebra this crate's API is written in (points, vectors, matrices).
pub use nalgebra;
pub use primitives::{Capsule, Cuboid, Cylinder, Primitive, Sphere};
pub use projection::{Projection, ProjectionStatus};
pub use projector_config::{ProjectionMethod, ProjectorConfig};
pub use sampling::{sample_surface, SurfacePoint};
pub use sdf::{Sdf, SdfFn, WorldSdf, PROJECT_POINT_ITERATIONS, PROJECT_POINT_TOLERANCE};
pub use transformed::Transformed;
pub use union::Union;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
