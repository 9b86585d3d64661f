//! A sphere centred on its frame's origin.

use nalgebra::{Point3, Vector3};
use rand::Rng;

use crate::error::{check_positive, Result};
use crate::sdf::Sdf;

/// A sphere of `radius` (m) about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    radius: f64,
}

impl Sphere {
    /// `Err` unless `radius` is finite and positive.
    pub fn new(radius: f64) -> Result<Self> {
        check_positive("sphere radius", radius)?;
        Ok(Self { radius })
    }

    /// The radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Surface area (m^2).
    pub fn area(&self) -> f64 {
        4.0 * std::f64::consts::PI * self.radius * self.radius
    }

    /// A point uniform on the surface, with its outward normal.
    pub fn sample_surface<R: Rng>(&self, rng: &mut R) -> (Point3<f64>, Vector3<f64>) {
        let n = unit_sphere(rng);
        (Point3::from(n * self.radius), n)
    }
}

/// A direction uniform on the unit sphere (Archimedes: z uniform, azimuth uniform).
pub(crate) fn unit_sphere<R: Rng>(rng: &mut R) -> Vector3<f64> {
    let z: f64 = rng.gen_range(-1.0..=1.0);
    let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vector3::new(s * phi.cos(), s * phi.sin(), z)
}

impl super::SignedSquare for Sphere {
    #[inline(always)]
    fn signed_square(&self, p: &Point3<f64>) -> f64 {
        let d = p.coords.norm() - self.radius;
        d * d.abs()
    }
}

impl Sdf for Sphere {
    #[inline(always)]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        p.coords.norm() - self.radius
    }

    /// The enclosing cube's distance bound.
    #[inline(always)]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        p.x.abs().max(p.y.abs()).max(p.z.abs()) - self.radius
    }

    #[inline(always)]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let r = p.coords.norm();
        let g = if r > 0.0 { p.coords / r } else { Vector3::z() };
        (r - self.radius, g)
    }
}
