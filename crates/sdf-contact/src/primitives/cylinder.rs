//! A cylinder with flat caps along z, centred on its frame's origin.

use nalgebra::{Point3, Vector3};
use rand::Rng;

use crate::error::{check_positive, Result};
use crate::sdf::Sdf;

/// A solid cylinder: radius `radius` about z, z in [-half_height, half_height].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    half_height: f64,
    radius: f64,
}

impl Cylinder {
    /// `Err` unless both are finite and positive.
    pub fn new(half_height: f64, radius: f64) -> Result<Self> {
        check_positive("cylinder half_height", half_height)?;
        check_positive("cylinder radius", radius)?;
        Ok(Self {
            half_height,
            radius,
        })
    }

    /// Half the height along z (m).
    pub fn half_height(&self) -> f64 {
        self.half_height
    }

    /// The radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Surface area (m^2): the side and two discs.
    pub fn area(&self) -> f64 {
        let side = std::f64::consts::TAU * self.radius * 2.0 * self.half_height;
        side + 2.0 * std::f64::consts::PI * self.radius * self.radius
    }

    /// A point uniform on the surface, with its outward normal.
    pub fn sample_surface<R: Rng>(&self, rng: &mut R) -> (Point3<f64>, Vector3<f64>) {
        let side = std::f64::consts::TAU * self.radius * 2.0 * self.half_height;
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let (c, s) = (phi.cos(), phi.sin());
        if rng.gen_range(0.0..self.area()) < side {
            let z = rng.gen_range(-self.half_height..=self.half_height);
            let n = Vector3::new(c, s, 0.0);
            (Point3::new(c * self.radius, s * self.radius, z), n)
        } else {
            // Uniform on a disc: radius ~ sqrt(u).
            let r = self.radius * rng.gen_range(0.0f64..=1.0).sqrt();
            let top = rng.gen_bool(0.5);
            let z = if top {
                self.half_height
            } else {
                -self.half_height
            };
            (
                Point3::new(c * r, s * r, z),
                Vector3::new(0.0, 0.0, z.signum()),
            )
        }
    }
}

impl super::SignedSquare for Cylinder {
    /// One square root (the radius), none for the outside distance.
    #[inline(always)]
    fn signed_square(&self, p: &Point3<f64>) -> f64 {
        let dr = (p.x * p.x + p.y * p.y).sqrt() - self.radius;
        let dz = p.z.abs() - self.half_height;
        let (er, ez) = (dr.max(0.0), dz.max(0.0));
        let inside = dr.max(dz).min(0.0);
        er * er + ez * ez - inside * inside
    }
}

impl Sdf for Cylinder {
    #[inline(always)]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        // Branch-free: the inside term is 0 outside, the outside term is 0 inside.
        let dr = (p.x * p.x + p.y * p.y).sqrt() - self.radius;
        let dz = p.z.abs() - self.half_height;
        let (er, ez) = (dr.max(0.0), dz.max(0.0));
        (er * er + ez * ez).sqrt() + dr.max(dz).min(0.0)
    }

    /// The enclosing box's distance bound.
    #[inline(always)]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        (p.x.abs().max(p.y.abs()) - self.radius).max(p.z.abs() - self.half_height)
    }

    #[inline(always)]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let sz = if p.z >= 0.0 { 1.0 } else { -1.0 };
        let dr = rho - self.radius;
        let dz = p.z.abs() - self.half_height;
        if dr <= 0.0 && dz <= 0.0 {
            // Inside: the nearer of the side and the cap.
            return if dr > dz && rho > 0.0 {
                (dr, Vector3::new(p.x / rho, p.y / rho, 0.0))
            } else if dr > dz {
                (dr, Vector3::x())
            } else {
                (dz, Vector3::new(0.0, 0.0, sz))
            };
        }
        if dz <= 0.0 {
            // Beside the side wall: no second square root.
            let inv = 1.0 / rho;
            return (dr, Vector3::new(p.x * inv, p.y * inv, 0.0));
        }
        if dr <= 0.0 {
            // Above or below a cap.
            return (dz, Vector3::new(0.0, 0.0, sz));
        }
        // Beyond the rim: towards the circle edge, with one division for both factors.
        let d = (dr * dr + dz * dz).sqrt();
        let inv = 1.0 / (d * rho);
        (
            d,
            Vector3::new(p.x * dr * inv, p.y * dr * inv, sz * dz * rho * inv),
        )
    }
}
