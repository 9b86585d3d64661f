//! A box centred on its frame's origin, aligned with its axes.

use nalgebra::{Point3, Vector3};
use rand::Rng;

use crate::error::{check_positive, Result};
use crate::sdf::Sdf;

/// A box of half extents `half_extents` (m) along x, y, z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    half_extents: Vector3<f64>,
}

impl Cuboid {
    /// `Err` unless every half extent is finite and positive.
    pub fn new(half_extents: Vector3<f64>) -> Result<Self> {
        check_positive("box half extent x", half_extents.x)?;
        check_positive("box half extent y", half_extents.y)?;
        check_positive("box half extent z", half_extents.z)?;
        Ok(Self { half_extents })
    }

    /// The half extents along x, y and z (m).
    pub fn half_extents(&self) -> Vector3<f64> {
        self.half_extents
    }

    /// Face areas of the x, y and z face pairs (one face each, m^2).
    fn face_areas(&self) -> [f64; 3] {
        let h = self.half_extents;
        [4.0 * h.y * h.z, 4.0 * h.x * h.z, 4.0 * h.x * h.y]
    }

    /// Surface area (m^2).
    pub fn area(&self) -> f64 {
        2.0 * self.face_areas().iter().sum::<f64>()
    }

    /// A point uniform on the surface, with its outward normal.
    pub fn sample_surface<R: Rng>(&self, rng: &mut R) -> (Point3<f64>, Vector3<f64>) {
        let faces = self.face_areas();
        let mut pick = rng.gen_range(0.0..faces.iter().sum::<f64>());
        let mut axis = 2;
        for (i, a) in faces.iter().enumerate() {
            if pick < *a {
                axis = i;
                break;
            }
            pick -= a;
        }
        let h = self.half_extents;
        let mut p = Vector3::new(
            rng.gen_range(-h.x..=h.x),
            rng.gen_range(-h.y..=h.y),
            rng.gen_range(-h.z..=h.z),
        );
        let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
        p[axis] = sign * h[axis];
        let mut n = Vector3::zeros();
        n[axis] = sign;
        (Point3::from(p), n)
    }
}

impl super::SignedSquare for Cuboid {
    /// No square root.
    #[inline(always)]
    fn signed_square(&self, p: &Point3<f64>) -> f64 {
        let q = p.coords.abs() - self.half_extents;
        let inside = q.max().min(0.0);
        q.map(|v| v.max(0.0)).norm_squared() - inside * inside
    }
}

impl Sdf for Cuboid {
    #[inline(always)]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let q = p.coords.abs() - self.half_extents;
        q.map(|v| v.max(0.0)).norm() + q.max().min(0.0)
    }

    /// The largest face distance: exact inside, a bound outside.
    #[inline(always)]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        (p.coords.abs() - self.half_extents).max()
    }

    #[inline(always)]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let sign = p.coords.map(|v| if v >= 0.0 { 1.0 } else { -1.0 });
        let q = p.coords.abs() - self.half_extents;
        let outside = q.map(|v| v.max(0.0));
        let d = outside.norm();
        if d > 0.0 {
            return (d, outside.component_mul(&sign) / d);
        }
        // Inside: the nearest face.
        let axis = q.imax();
        let mut g = Vector3::zeros();
        g[axis] = sign[axis];
        (q[axis], g)
    }
}
