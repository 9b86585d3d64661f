//! Blending a registration with a prior pose (the paper's Eq. 8-9).

use nalgebra::{Isometry3, Translation3};

/// q = slerp(q_prior, q_estimate, alpha) (Eq. 8), t = (1 - alpha) t_prior + alpha t_estimate
/// (Eq. 9); alpha in [0, 1] is the trust in the estimate (the paper: 0.01). alpha is clamped.
pub fn blend_poses(
    prior: &Isometry3<f64>,
    estimate: &Isometry3<f64>,
    alpha: f64,
) -> Isometry3<f64> {
    let a = if alpha.is_nan() {
        0.0
    } else {
        alpha.clamp(0.0, 1.0)
    };
    let rotation = prior
        .rotation
        .try_slerp(&estimate.rotation, a, 1e-12)
        .unwrap_or(if a < 0.5 {
            prior.rotation
        } else {
            estimate.rotation
        });
    let t = prior.translation.vector * (1.0 - a) + estimate.translation.vector * a;
    Isometry3::from_parts(Translation3::from(t), rotation)
}
