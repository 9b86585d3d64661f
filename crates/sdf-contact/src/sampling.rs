//! Uniform surface samples of a [`Composite`]: the model cloud of perception.

use nalgebra::{Point3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::composite::Composite;
use crate::error::{Result, SdfError};
use crate::sdf::Sdf;

/// A point on a surface with its outward unit normal (object frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position (m).
    pub point: Point3<f64>,
    /// Outward unit normal.
    pub normal: Vector3<f64>,
}

/// `count` points uniform by area on the outer surface of `composite`, reproducible for `seed`.
///
/// A part is drawn with probability proportional to its area and a point uniform on it; points
/// buried inside another part (deeper than 1e-9 m) are rejected, so the samples are uniform on
/// the union's visible surface. `Err` if nearly nothing of the surface is outside the other parts
/// (more than 1000 rejections per accepted point).
pub fn sample_surface(composite: &Composite, count: usize, seed: u64) -> Result<Vec<SurfacePoint>> {
    let parts = composite.parts();
    let areas: Vec<f64> = parts.iter().map(|p| p.shape.area()).collect();
    let total: f64 = areas.iter().sum();
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    let max_attempts = count.saturating_mul(1000).max(1000);
    let mut attempts = 0usize;
    while out.len() < count {
        attempts += 1;
        if attempts > max_attempts {
            return Err(SdfError::Empty("visible surface of the composite"));
        }
        let i = pick(&areas, rng.gen_range(0.0..total));
        let part = &parts[i];
        let (local, local_normal) = part.shape.sample_surface(&mut rng);
        let pose = part.parent_from_shape();
        let point = pose * local;
        let buried = parts
            .iter()
            .enumerate()
            .any(|(j, other)| j != i && other.distance(&point) < -1e-9);
        if !buried {
            out.push(SurfacePoint {
                point,
                normal: pose.rotation * local_normal,
            });
        }
    }
    Ok(out)
}

fn pick(areas: &[f64], mut u: f64) -> usize {
    for (i, a) in areas.iter().enumerate() {
        if u < *a {
            return i;
        }
        u -= a;
    }
    areas.len() - 1
}
