//! A capsule along z, centred on its frame's origin.

use nalgebra::{Point3, Vector3};
use rand::Rng;

use super::sphere::unit_sphere;
use crate::error::{check_positive, Result};
use crate::sdf::Sdf;

/// A capsule: the segment z in [-half_length, half_length] swept by a ball of `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    half_length: f64,
    radius: f64,
}

impl Capsule {
    /// `Err` unless both are finite and positive.
    pub fn new(half_length: f64, radius: f64) -> Result<Self> {
        check_positive("capsule half_length", half_length)?;
        check_positive("capsule radius", radius)?;
        Ok(Self {
            half_length,
            radius,
        })
    }

    /// Half the length of its segment along z, the hemispheres' centres at +-it (m).
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// The radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Surface area (m^2): the side plus two hemispheres.
    pub fn area(&self) -> f64 {
        let tau = std::f64::consts::TAU;
        tau * self.radius * 2.0 * self.half_length + 2.0 * tau * self.radius * self.radius
    }

    /// A point uniform on the surface, with its outward normal.
    pub fn sample_surface<R: Rng>(&self, rng: &mut R) -> (Point3<f64>, Vector3<f64>) {
        let side = std::f64::consts::TAU * self.radius * 2.0 * self.half_length;
        if rng.gen_range(0.0..self.area()) < side {
            let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let z = rng.gen_range(-self.half_length..=self.half_length);
            let n = Vector3::new(phi.cos(), phi.sin(), 0.0);
            (Point3::new(n.x * self.radius, n.y * self.radius, z), n)
        } else {
            let n = unit_sphere(rng);
            let z = self.half_length.copysign(n.z);
            (Point3::new(0.0, 0.0, z) + n * self.radius, n)
        }
    }
}

impl super::SignedSquare for Capsule {
    #[inline(always)]
    fn signed_square(&self, p: &Point3<f64>) -> f64 {
        let d = self.distance(p);
        d * d.abs()
    }
}

impl Sdf for Capsule {
    #[inline(always)]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let z = p.z.clamp(-self.half_length, self.half_length);
        Vector3::new(p.x, p.y, p.z - z).norm() - self.radius
    }

    /// The enclosing box's distance bound.
    #[inline(always)]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        (p.x.abs().max(p.y.abs()) - self.radius).max(p.z.abs() - self.half_length - self.radius)
    }

    #[inline(always)]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let z = p.z.clamp(-self.half_length, self.half_length);
        let v = Vector3::new(p.x, p.y, p.z - z);
        let r = v.norm();
        let g = if r > 0.0 { v / r } else { Vector3::x() };
        (r - self.radius, g)
    }
}
