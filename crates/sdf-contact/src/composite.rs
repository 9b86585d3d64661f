//! [`Composite`]: a union of placed primitives, the shape description shared by projection
//! (its SDF) and perception (its surface samples, see [`crate::sample_surface`]).

use nalgebra::{Isometry3, Point3, Vector3};

use crate::cylinder_batch::CylinderBatch;
use crate::error::{Result, SdfError};
use crate::primitives::{Capsule, Cuboid, Cylinder, Primitive, SignedSquare, Sphere};
use crate::sdf::Sdf;
use crate::transformed::Transformed;

/// A union of primitives, each placed in the object's frame.
///
/// The value is the minimum over the parts and the gradient is the nearest part's. For speed
/// the parts are also kept grouped by kind, and a query first picks the nearest part by
/// sign(d) d^2 (one square root for a cylinder, none for a box), then evaluates only that
/// part's distance and gradient.
#[derive(Debug, Clone)]
pub struct Composite {
    parts: Vec<Transformed<Primitive>>,
    spheres: Vec<Transformed<Sphere>>,
    capsules: Vec<Transformed<Capsule>>,
    cylinders: Vec<Transformed<Cylinder>>,
    cuboids: Vec<Transformed<Cuboid>>,
    cylinder_batch: CylinderBatch,
}

impl Composite {
    /// A composite from (primitive, object_from_primitive) pairs; `Err` if empty or a pose is
    /// not finite.
    pub fn from_parts(parts: Vec<(Primitive, Isometry3<f64>)>) -> Result<Self> {
        if parts.is_empty() {
            return Err(SdfError::Empty("composite"));
        }
        let mut out = Self {
            parts: Vec::with_capacity(parts.len()),
            spheres: Vec::new(),
            capsules: Vec::new(),
            cylinders: Vec::new(),
            cuboids: Vec::new(),
            cylinder_batch: CylinderBatch::default(),
        };
        for (shape, pose) in parts {
            out.parts.push(Transformed::new(shape, pose)?);
            match shape {
                Primitive::Sphere(s) => out.spheres.push(Transformed::new(s, pose)?),
                Primitive::Capsule(s) => out.capsules.push(Transformed::new(s, pose)?),
                Primitive::Cylinder(s) => out.cylinders.push(Transformed::new(s, pose)?),
                Primitive::Cuboid(s) => out.cuboids.push(Transformed::new(s, pose)?),
            }
        }
        out.cylinder_batch = CylinderBatch::new(&out.cylinders);
        Ok(out)
    }

    /// The placed parts, in the order given.
    pub fn parts(&self) -> &[Transformed<Primitive>] {
        &self.parts
    }
}

/// Which typed list and index holds the nearest part.
#[derive(Clone, Copy)]
enum Kind {
    Sphere,
    Capsule,
    Cylinder,
    Cuboid,
}

#[inline(always)]
fn fold_nearest<S: SignedSquare>(
    parts: &[Transformed<S>],
    kind: Kind,
    p: &Point3<f64>,
    best: &mut (f64, Kind, usize),
) {
    for (i, part) in parts.iter().enumerate() {
        let s = part.signed_square(p);
        if s < best.0 {
            *best = (s, kind, i);
        }
    }
}

impl Composite {
    /// The nearest part by sign(d) d^2 (cheap), in a fixed order so ties resolve the same way.
    #[inline(always)]
    fn nearest(&self, p: &Point3<f64>) -> (f64, Kind, usize) {
        let mut best = (f64::INFINITY, Kind::Cylinder, usize::MAX);
        fold_nearest(&self.spheres, Kind::Sphere, p, &mut best);
        fold_nearest(&self.capsules, Kind::Capsule, p, &mut best);
        let mut cylinder = (best.0, usize::MAX);
        if self.cylinder_batch.nearest(p, &mut cylinder) {
            best = (cylinder.0, Kind::Cylinder, cylinder.1);
        }
        fold_nearest(&self.cuboids, Kind::Cuboid, p, &mut best);
        best
    }

    fn winner_distance_and_gradient(
        &self,
        kind: Kind,
        i: usize,
        p: &Point3<f64>,
    ) -> (f64, Vector3<f64>) {
        let part: Option<(f64, Vector3<f64>)> = match kind {
            Kind::Sphere => self.spheres.get(i).map(|s| s.distance_and_gradient(p)),
            Kind::Capsule => self.capsules.get(i).map(|s| s.distance_and_gradient(p)),
            Kind::Cylinder => self.cylinders.get(i).map(|s| s.distance_and_gradient(p)),
            Kind::Cuboid => self.cuboids.get(i).map(|s| s.distance_and_gradient(p)),
        };
        // Only a NaN point finds no nearest part.
        part.unwrap_or((f64::NAN, Vector3::repeat(f64::NAN)))
    }
}

impl Sdf for Composite {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let (s, _, i) = self.nearest(p);
        if i == usize::MAX {
            return f64::NAN;
        }
        s.abs().sqrt().copysign(s)
    }

    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let (_, kind, i) = self.nearest(p);
        self.winner_distance_and_gradient(kind, i, p)
    }

    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        self.parts
            .iter()
            .map(|s| s.lower_bound(p))
            .fold(f64::INFINITY, f64::min)
    }
}
