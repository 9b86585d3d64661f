//! The union of SDFs.

use nalgebra::{Point3, Vector3};

use crate::error::{Result, SdfError};
use crate::sdf::Sdf;

/// The union of SDFs: the minimum distance, with the gradient of the nearest part.
///
/// Inside an overlap of parts the value is the nearest part's (an upper bound of the true
/// depth): exact outside and on the surface, which is where contacts live.
#[derive(Debug, Clone)]
pub struct Union<S> {
    parts: Vec<S>,
}

impl<S: Sdf> Union<S> {
    /// `Err` if `parts` is empty.
    pub fn new(parts: Vec<S>) -> Result<Self> {
        if parts.is_empty() {
            return Err(SdfError::Empty("union"));
        }
        Ok(Self { parts })
    }

    /// The parts.
    pub fn parts(&self) -> &[S] {
        &self.parts
    }

    /// Signed distance, gradient and the index of the nearest part.
    pub fn nearest_part(&self, p: &Point3<f64>) -> (f64, Vector3<f64>, usize) {
        let mut best = (f64::INFINITY, Vector3::z(), 0);
        for (i, part) in self.parts.iter().enumerate() {
            if part.distance(p) < best.0 {
                let (d, g) = part.distance_and_gradient(p);
                best = (d, g, i);
            }
        }
        best
    }
}

impl<S: Sdf> Sdf for Union<S> {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.nearest(p, |part, p| (part.distance(p), ())).0
    }

    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        self.nearest(p, |part, p| part.distance_and_gradient(p))
    }

    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        self.parts
            .iter()
            .map(|s| s.lower_bound(p))
            .fold(f64::INFINITY, f64::min)
    }
}

impl<S: Sdf> Union<S> {
    /// The minimum of `eval` over the parts. Every part is evaluated: with no data-dependent
    /// branches, successive queries overlap in the CPU, which is faster for a handful of parts
    /// than skipping parts by bounds (`cargo bench -p sdf-contact --bench sdf`).
    #[inline]
    fn nearest<T: Copy>(
        &self,
        p: &Point3<f64>,
        eval: impl Fn(&S, &Point3<f64>) -> (f64, T),
    ) -> (f64, T) {
        let mut best = eval(&self.parts[0], p);
        for part in &self.parts[1..] {
            let candidate = eval(part, p);
            if candidate.0 < best.0 {
                best = candidate;
            }
        }
        best
    }
}
