//! Noise schedules with the usual precomputed products.

use serde::{Deserialize, Serialize};

use crate::error::{DiffusionError, Result};

/// The shape of beta_t over the diffusion steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub enum ScheduleKind {
    /// Nichol and Dhariwal's cosine schedule (s = 0.008, betas clipped at 0.999): the
    /// reference's.
    #[default]
    Cosine,
    /// Ho et al.'s linear betas, 1e-4 to 0.02 for 1000 steps, scaled by 1000 / steps so that
    /// shorter schedules also end near pure noise.
    Linear,
}

/// The most diffusion steps a schedule may have (DDPM models use 1000; a model file asking
/// for more is taken as corrupt rather than sampled for minutes).
pub const MAX_DIFFUSION_STEPS: usize = 10_000;

/// beta_t, alpha_t = 1 - beta_t and alpha_bar_t = prod alpha_s for t = 0..steps.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSchedule {
    /// Which schedule.
    pub kind: ScheduleKind,
    /// beta_t.
    pub betas: Vec<f64>,
    /// alpha_t = 1 - beta_t.
    pub alphas: Vec<f64>,
    /// alpha_bar_t.
    pub alpha_bars: Vec<f64>,
}

impl NoiseSchedule {
    /// `Err` unless `steps` is in 2..=[`MAX_DIFFUSION_STEPS`].
    pub fn new(kind: ScheduleKind, steps: usize) -> Result<Self> {
        if !(2..=MAX_DIFFUSION_STEPS).contains(&steps) {
            return Err(DiffusionError::InvalidParameter {
                name: "diffusion steps",
                value: steps as f64,
                reason: "must be in 2..=10000",
            });
        }
        let betas: Vec<f64> = match kind {
            ScheduleKind::Linear => {
                let scale = 1000.0 / steps as f64;
                let (lo, hi) = (1e-4 * scale, (0.02 * scale).min(0.999));
                (0..steps)
                    .map(|t| lo + (hi - lo) * t as f64 / (steps - 1) as f64)
                    .collect()
            }
            ScheduleKind::Cosine => {
                let f = |t: f64| {
                    (((t / steps as f64) + 0.008) / 1.008 * std::f64::consts::FRAC_PI_2)
                        .cos()
                        .powi(2)
                };
                (0..steps)
                    .map(|t| (1.0 - f(t as f64 + 1.0) / f(t as f64)).min(0.999))
                    .collect()
            }
        };
        let alphas: Vec<f64> = betas.iter().map(|b| 1.0 - b).collect();
        let mut alpha_bars = Vec::with_capacity(steps);
        let mut prod = 1.0;
        for a in &alphas {
            prod *= a;
            alpha_bars.push(prod);
        }
        Ok(Self {
            kind,
            betas,
            alphas,
            alpha_bars,
        })
    }

    /// The number of steps.
    pub fn steps(&self) -> usize {
        self.betas.len()
    }
}
