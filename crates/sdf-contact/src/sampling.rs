//! Uniform surface samples of a [`Composite`]: the model cloud of perception.

use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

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
/// inside another part, or on a face glued to another part's face, are rejected (see
/// `visible`), so the samples are uniform on the union's outer surface. `Err` if nearly nothing of the surface is outside the other parts
/// (more than 1000 rejections per accepted point).
pub fn sample_surface(composite: &Composite, count: usize, seed: u64) -> Result<Vec<SurfacePoint>> {
    let parts = composite.parts();
    let areas: Vec<f64> = parts.iter().map(|p| p.shape.area()).collect();
    let total: f64 = areas.iter().sum();
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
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
        let normal = pose.rotation * local_normal;
        if visible(composite, i, &point, &normal) {
            out.push(SurfacePoint { point, normal });
        }
    }
    Ok(out)
}

/// A point of part `i` is on the union's outer surface unless another part contains it, or
/// touches it with an opposite normal (two faces glued together), or touches it with the same
/// normal and comes first (two flush faces: keep one).
fn visible(composite: &Composite, i: usize, point: &Point3<f64>, normal: &Vector3<f64>) -> bool {
    const TOUCH: f64 = 1e-9;
    composite.parts().iter().enumerate().all(|(j, other)| {
        if j == i {
            return true;
        }
        let d = other.distance(point);
        if d < -TOUCH {
            return false;
        }
        if d > TOUCH {
            return true;
        }
        let (_, g) = other.distance_and_gradient(point);
        g.dot(normal) >= 0.0 && j > i
    })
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
