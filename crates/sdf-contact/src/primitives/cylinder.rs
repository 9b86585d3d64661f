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
        signed_square_rz(dr, p.z.abs() - self.half_height)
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
        let (d, g_rho, g_z) = rz_distance_and_gradient(rho, p.z, self.radius, self.half_height);
        if g_rho == 0.0 {
            return (d, Vector3::new(0.0, 0.0, g_z));
        }
        // On the axis any radial direction will do.
        let (ux, uy) = if rho > 0.0 {
            (p.x / rho, p.y / rho)
        } else {
            (1.0, 0.0)
        };
        (d, Vector3::new(g_rho * ux, g_rho * uy, g_z))
    }
}

/// sign(d) d^2 of a flat-capped cylinder from the radial excess dr = rho - radius and the axial
/// excess dz = |z| - half_height (no square root).
#[inline(always)]
pub(crate) fn signed_square_rz(dr: f64, dz: f64) -> f64 {
    // Plain comparisons (maxsd/minsd), not f64::max's NaN rules, ordered so that a NaN
    // excess stays NaN (and no union picks a NaN).
    let er = if dr < 0.0 { 0.0 } else { dr };
    let ez = if dz < 0.0 { 0.0 } else { dz };
    let larger = if dr > dz { dr } else { dz };
    let inside = if larger < 0.0 { larger } else { 0.0 };
    er * er + ez * ez - inside * inside
}

/// Distance and its derivatives (d/d rho, d/d z) of a flat-capped cylinder in its (rho, z)
/// half-plane, without branches on the region the point is in: outside, towards the nearest
/// point of the rim, side or cap; inside, the nearer of the side and the cap.
#[inline(always)]
pub(crate) fn rz_distance_and_gradient(
    rho: f64,
    z: f64,
    radius: f64,
    half_height: f64,
) -> (f64, f64, f64) {
    let max = fast_max;
    let (dr, dz) = (rho - radius, z.abs() - half_height);
    let sz = if z >= 0.0 { 1.0 } else { -1.0 };
    let (er, ez) = (max(dr, 0.0), max(dz, 0.0));
    let outside = (er * er + ez * ez).sqrt();
    let larger = max(dr, dz);
    let inside = if larger < 0.0 { larger } else { 0.0 };
    let inv = 1.0 / max(outside, f64::MIN_POSITIVE);
    let is_outside = outside > 0.0;
    let side_wins = dr > dz;
    let g_rho = if is_outside {
        er * inv
    } else if side_wins {
        1.0
    } else {
        0.0
    };
    let g_z = if is_outside {
        sz * ez * inv
    } else if side_wins {
        0.0
    } else {
        sz
    };
    (outside + inside, g_rho, g_z)
}

/// max by a plain comparison (maxsd), without f64::max's NaN rules.
#[inline(always)]
pub(crate) fn fast_max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
