//! The [`Sdf`] trait, a closure adapter and the world-frame wrapper.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::{check_finite, Result, SdfError};

/// A signed distance field in its object's frame: metres, negative inside.
///
/// `distance_and_gradient` returns the gradient of the distance, of unit norm wherever the
/// distance is differentiable (everywhere but the medial axis and the surface's creases).
/// The two methods are infallible and allocation-free so they can run in inner loops; use
/// [`Sdf::try_distance_and_gradient`] at a boundary where the point may be NaN.
pub trait Sdf {
    /// Signed distance at `p` (object frame, m).
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.distance_and_gradient(p).0
    }

    /// Signed distance at `p` and its gradient (object frame).
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>);

    /// A cheap lower bound of the distance at `p` (no square root), used by [`crate::Union`]
    /// to skip parts that cannot be nearest. The default, minus infinity, never skips.
    fn lower_bound(&self, _p: &Point3<f64>) -> f64 {
        f64::NEG_INFINITY
    }

    /// [`Sdf::distance_and_gradient`] at each of `points`, written to `out` (cleared first).
    /// Shapes may override it with a batch that evaluates several points at once (see
    /// [`crate::Composite`]); the values are those of the one-point call.
    fn distance_and_gradient_batch(
        &self,
        points: &[Point3<f64>],
        out: &mut Vec<(f64, Vector3<f64>)>,
    ) {
        out.clear();
        out.extend(points.iter().map(|p| self.distance_and_gradient(p)));
    }

    /// As [`Sdf::distance_and_gradient`], with an `Err` if `p` is not finite.
    fn try_distance_and_gradient(&self, p: &Point3<f64>) -> Result<(f64, Vector3<f64>)> {
        check_finite("point", p.coords.as_slice())?;
        Ok(self.distance_and_gradient(p))
    }

    /// The point of the surface nearest `p` (object frame, m): `p - d * grad d`, repeated
    /// while the distance there exceeds [`PROJECT_POINT_TOLERANCE`] (1 um), at most
    /// [`PROJECT_POINT_ITERATIONS`] (8) times. One step is exact for the primitives; fields
    /// whose distance is only a bound (grids, unions near a crease) take the further steps.
    /// `Err` if `p` is not finite or the gradient vanishes (`p` on the medial axis).
    fn project_point(&self, p: &Point3<f64>) -> Result<Point3<f64>> {
        check_finite("point", p.coords.as_slice())?;
        let mut at = *p;
        for _ in 0..PROJECT_POINT_ITERATIONS {
            let (d, gradient) = self.distance_and_gradient(&at);
            if d.abs() <= PROJECT_POINT_TOLERANCE {
                break;
            }
            let squared = gradient.norm_squared();
            if squared.is_nan() || squared <= f64::EPSILON {
                return Err(SdfError::InvalidParameter {
                    name: "point's distance gradient norm",
                    value: squared.sqrt(),
                    reason:
                        "the gradient vanishes there (the medial axis): no nearest surface point",
                });
            }
            at -= gradient * (d / squared);
        }
        Ok(at)
    }
}

/// The distance (m) under which [`Sdf::project_point`] stops: 1e-6.
pub const PROJECT_POINT_TOLERANCE: f64 = 1e-6;

/// The most steps [`Sdf::project_point`] takes: 8.
pub const PROJECT_POINT_ITERATIONS: usize = 8;

impl<S: Sdf + ?Sized> Sdf for Box<S> {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        (**self).distance(p)
    }
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        (**self).distance_and_gradient(p)
    }
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        (**self).lower_bound(p)
    }
    fn distance_and_gradient_batch(
        &self,
        points: &[Point3<f64>],
        out: &mut Vec<(f64, Vector3<f64>)>,
    ) {
        (**self).distance_and_gradient_batch(points, out)
    }
}

impl<S: Sdf + ?Sized> Sdf for &S {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        (**self).distance(p)
    }
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        (**self).distance_and_gradient(p)
    }
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        (**self).lower_bound(p)
    }
    fn distance_and_gradient_batch(
        &self,
        points: &[Point3<f64>],
        out: &mut Vec<(f64, Vector3<f64>)>,
    ) {
        (**self).distance_and_gradient_batch(points, out)
    }
}

/// An SDF given by a closure returning (distance, gradient): for tests and quick experiments.
#[derive(Clone, Copy)]
pub struct SdfFn<F>(pub F);

impl<F> std::fmt::Debug for SdfFn<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SdfFn(..)")
    }
}

impl<F: Fn(&Point3<f64>) -> (f64, Vector3<f64>)> Sdf for SdfFn<F> {
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        (self.0)(p)
    }
}

/// An object-frame SDF seen from the world: `world_from_object` places the object.
#[derive(Debug, Clone)]
pub struct WorldSdf<S> {
    /// The SDF in the object's frame.
    pub sdf: S,
    world_from_object: Isometry3<f64>,
    object_from_world: Isometry3<f64>,
}

impl<S: Sdf> WorldSdf<S> {
    /// Places `sdf` at `world_from_object`.
    pub fn new(sdf: S, world_from_object: Isometry3<f64>) -> Self {
        Self {
            sdf,
            world_from_object,
            object_from_world: world_from_object.inverse(),
        }
    }

    /// Moves the object; `Err` if the pose is not finite.
    pub fn set_world_from_object(&mut self, world_from_object: Isometry3<f64>) -> Result<()> {
        check_finite(
            "world_from_object translation",
            world_from_object.translation.vector.as_slice(),
        )?;
        check_finite(
            "world_from_object rotation",
            world_from_object.rotation.coords.as_slice(),
        )?;
        self.world_from_object = world_from_object;
        self.object_from_world = world_from_object.inverse();
        Ok(())
    }

    /// The object's pose.
    pub fn world_from_object(&self) -> &Isometry3<f64> {
        &self.world_from_object
    }
}

impl<S: Sdf> Sdf for WorldSdf<S> {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.sdf.distance(&(self.object_from_world * p))
    }
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let (d, g) = self
            .sdf
            .distance_and_gradient(&(self.object_from_world * p));
        (d, self.world_from_object.rotation * g)
    }
}
