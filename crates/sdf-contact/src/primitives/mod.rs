//! Exact SDFs of primitive shapes, each in its own frame (axis z where it has one).

mod capsule;
mod cuboid;
pub(crate) mod cylinder;
mod sphere;

pub use capsule::Capsule;
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use sphere::Sphere;

use nalgebra::{Point3, Vector3};
use rand::Rng;

use crate::sdf::Sdf;

/// sign(d) d^2 of the signed distance d: monotone in d, so a union can pick its nearest part
/// without the square roots and divisions of the distance and gradient.
#[doc(hidden)]
pub trait SignedSquare {
    /// sign(d) d^2 at `p`.
    fn signed_square(&self, p: &Point3<f64>) -> f64;
}

/// One of the primitive shapes, so a composite of them is a flat, monomorphic list.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Primitive {
    /// See [`Sphere`].
    Sphere(Sphere),
    /// See [`Capsule`].
    Capsule(Capsule),
    /// See [`Cylinder`].
    Cylinder(Cylinder),
    /// See [`Cuboid`].
    Cuboid(Cuboid),
}

impl Primitive {
    /// Surface area (m^2).
    pub fn area(&self) -> f64 {
        match self {
            Primitive::Sphere(s) => s.area(),
            Primitive::Capsule(s) => s.area(),
            Primitive::Cylinder(s) => s.area(),
            Primitive::Cuboid(s) => s.area(),
        }
    }

    /// A point uniform on the surface, with its outward normal.
    pub fn sample_surface<R: Rng>(&self, rng: &mut R) -> (Point3<f64>, Vector3<f64>) {
        match self {
            Primitive::Sphere(s) => s.sample_surface(rng),
            Primitive::Capsule(s) => s.sample_surface(rng),
            Primitive::Cylinder(s) => s.sample_surface(rng),
            Primitive::Cuboid(s) => s.sample_surface(rng),
        }
    }
}

impl Sdf for Primitive {
    #[inline]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        match self {
            Primitive::Sphere(s) => s.distance(p),
            Primitive::Capsule(s) => s.distance(p),
            Primitive::Cylinder(s) => s.distance(p),
            Primitive::Cuboid(s) => s.distance(p),
        }
    }

    #[inline]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        match self {
            Primitive::Sphere(s) => s.lower_bound(p),
            Primitive::Capsule(s) => s.lower_bound(p),
            Primitive::Cylinder(s) => s.lower_bound(p),
            Primitive::Cuboid(s) => s.lower_bound(p),
        }
    }

    #[inline]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        match self {
            Primitive::Sphere(s) => s.distance_and_gradient(p),
            Primitive::Capsule(s) => s.distance_and_gradient(p),
            Primitive::Cylinder(s) => s.distance_and_gradient(p),
            Primitive::Cuboid(s) => s.distance_and_gradient(p),
        }
    }
}

impl From<Sphere> for Primitive {
    fn from(s: Sphere) -> Self {
        Primitive::Sphere(s)
    }
}
impl From<Capsule> for Primitive {
    fn from(s: Capsule) -> Self {
        Primitive::Capsule(s)
    }
}
impl From<Cylinder> for Primitive {
    fn from(s: Cylinder) -> Self {
        Primitive::Cylinder(s)
    }
}
impl From<Cuboid> for Primitive {
    fn from(s: Cuboid) -> Self {
        Primitive::Cuboid(s)
    }
}
