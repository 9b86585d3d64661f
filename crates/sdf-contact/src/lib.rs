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
//!   cylinders (the screwdriver) runs it four points at a time in SIMD lanes (measured
//!   36 ns per point against 75 ns for one-point calls, `cargo bench -p sdf-contact --bench sdf`).
//! - [`MeshSdf`] on a parry triangle mesh (exact, slow) and [`GridSdf`] (trilinear, fast).
//! - [`ContactModel`]: contact distances and their Jacobian over a configuration q;
//!   [`ContactProjector`] moves q until every contact is on the surface: the paper's gradient
//!   descent (Algorithm 1, Eq. 11-14) or Levenberg-Marquardt, with an optional smoothness term.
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
pub use primitives::{Capsule, Cuboid, Cylinder, Primitive, Sphere};
pub use projection::{Projection, ProjectionStatus};
pub use projector_config::{ProjectionMethod, ProjectorConfig};
pub use sampling::{sample_surface, SurfacePoint};
pub use sdf::{Sdf, SdfFn, WorldSdf};
pub use transformed::Transformed;
pub use union::Union;
