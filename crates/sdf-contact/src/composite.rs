//! [`Composite`]: a union of placed primitives, the shape description shared by projection
//! (its SDF) and perception (its surface samples, see [`crate::sample_surface`]).

use nalgebra::{Isometry3, Point3, Vector3};

use crate::coaxial::{CoaxialGroups, CylinderHit, LANES};
use crate::error::{Result, SdfError};
use crate::primitives::{Capsule, Cuboid, Cylinder, Primitive, SignedSquare, Sphere};
use crate::sdf::Sdf;
use crate::transformed::Transformed;

/// A union of primitives, each placed in the object's frame.
///
/// The value is the minimum over the parts and the gradient is the nearest part's. For speed
/// the parts are also kept grouped by kind (and cylinders by the line of their axis, which
/// then share one change of frame and one square root), and a query first picks the nearest
/// part by sign(d) d^2, then evaluates only that part's distance and gradient.
#[derive(Debug, Clone)]
pub struct Composite {
    parts: Vec<Transformed<Primitive>>,
    spheres: Vec<Transformed<Sphere>>,
    capsules: Vec<Transformed<Capsule>>,
    cylinders: Vec<Transformed<Cylinder>>,
    cuboids: Vec<Transformed<Cuboid>>,
    coaxial: CoaxialGroups,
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
            coaxial: CoaxialGroups::default(),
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
        out.coaxial = CoaxialGroups::new(&out.cylinders);
        Ok(out)
    }

    /// The placed parts, in the order given.
    pub fn parts(&self) -> &[Transformed<Primitive>] {
        &self.parts
    }
}

/// Which typed list and index holds the nearest part.
#[derive(Clone, Copy)]
enum Nearest {
    None,
    Sphere(usize),
    Capsule(usize),
    Cylinder(CylinderHit),
    Cuboid(usize),
}

#[inline(always)]
fn fold_nearest<S: SignedSquare>(
    parts: &[Transformed<S>],
    p: &Point3<f64>,
    best_s: &mut f64,
) -> Option<usize> {
    let mut best = None;
    for (i, part) in parts.iter().enumerate() {
        let s = part.signed_square(p);
        if s < *best_s {
            *best_s = s;
            best = Some(i);
        }
    }
    best
}

impl Composite {
    /// The nearest part by sign(d) d^2 (cheap), in a fixed order so ties resolve the same way.
    #[inline(always)]
    fn nearest(&self, p: &Point3<f64>) -> (f64, Nearest) {
        let mut s = f64::INFINITY;
        let mut best = Nearest::None;
        if let Some(i) = fold_nearest(&self.spheres, p, &mut s) {
            best = Nearest::Sphere(i);
        }
        if let Some(i) = fold_nearest(&self.capsules, p, &mut s) {
            best = Nearest::Capsule(i);
        }
        if let Some(hit) = self.coaxial.nearest(p, s) {
            s = hit.signed_square;
            best = Nearest::Cylinder(hit);
        }
        if let Some(i) = fold_nearest(&self.cuboids, p, &mut s) {
            best = Nearest::Cuboid(i);
        }
        (s, best)
    }

    fn winner_distance_and_gradient(
        &self,
        nearest: Nearest,
        p: &Point3<f64>,
    ) -> (f64, Vector3<f64>) {
        let part: Option<(f64, Vector3<f64>)> = match nearest {
            Nearest::None => None,
            Nearest::Sphere(i) => self.spheres.get(i).map(|s| s.distance_and_gradient(p)),
            Nearest::Capsule(i) => self.capsules.get(i).map(|s| s.distance_and_gradient(p)),
            Nearest::Cylinder(hit) => Some(self.coaxial.distance_and_gradient(&hit, p)),
            Nearest::Cuboid(i) => self.cuboids.get(i).map(|s| s.distance_and_gradient(p)),
        };
        // Only a NaN point finds no nearest part.
        part.unwrap_or((f64::NAN, Vector3::repeat(f64::NAN)))
    }
}

impl Sdf for Composite {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        match self.nearest(p) {
            (_, Nearest::None) => f64::NAN,
            (s, _) => s.abs().sqrt().copysign(s),
        }
    }

    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let (_, nearest) = self.nearest(p);
        self.winner_distance_and_gradient(nearest, p)
    }

    /// Composites of cylinders only (the screwdriver) run the nearest-part search
    /// four points at a time (SIMD lanes); others evaluate point by point.
    fn distance_and_gradient_batch(
        &self,
        points: &[Point3<f64>],
        out: &mut Vec<(f64, Vector3<f64>)>,
    ) {
        out.clear();
        if !(self.spheres.is_empty() && self.capsules.is_empty() && self.cuboids.is_empty()) {
            out.extend(points.iter().map(|p| self.distance_and_gradient(p)));
            return;
        }
        out.reserve(points.len());
        let mut chunks = points.chunks_exact(LANES);
        for chunk in chunks.by_ref() {
            let Ok(lanes) = <&[Point3<f64>; LANES]>::try_from(chunk) else {
                continue;
            };
            out.extend(self.coaxial.distance_and_gradient_lanes(lanes));
        }
        out.extend(
            chunks
                .remainder()
                .iter()
                .map(|p| self.distance_and_gradient(p)),
        );
    }

    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        self.parts
            .iter()
            .map(|s| s.lower_bound(p))
            .fold(f64::INFINITY, f64::min)
    }
}
