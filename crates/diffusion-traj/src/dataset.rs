//! Trajectory datasets and per-dimension normalisation.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, DiffusionError, Result};

/// One training example: a trajectory of `horizon` steps of `dim` values (row-major, step by
/// step) and an optional context vector.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectorySample {
    /// horizon * dim values.
    pub trajectory: Vec<f64>,
    /// context_dim values (empty without context).
    pub context: Vec<f64>,
}

/// Fixed-shape trajectories; the first `condition_dim` values of step 0 are the start state
/// the model is conditioned on (by inpainting).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryDataset {
    /// Steps per trajectory.
    pub horizon: usize,
    /// Values per step.
    pub dim: usize,
    /// Leading values of step 0 that are given at sampling time.
    pub condition_dim: usize,
    /// Length of the context vectors (0 for none).
    pub context_dim: usize,
    /// The samples.
    pub samples: Vec<TrajectorySample>,
}

/// The shape of a [`TrajectoryDataset`]'s samples, each count named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrajectoryShape {
    /// Steps per trajectory (at least 1).
    pub horizon: usize,
    /// Values per step (at least 1).
    pub dim: usize,
    /// Leading values of step 0 given at sampling time (at most `dim`; 0 for none).
    pub condition_dim: usize,
    /// Length of the context vectors (0 for none).
    pub context_dim: usize,
}

impl TrajectoryDataset {
    /// [`TrajectoryDataset::new`] with the counts named in `shape`.
    pub fn from_shape(shape: TrajectoryShape, samples: Vec<TrajectorySample>) -> Result<Self> {
        let TrajectoryShape {
            horizon,
            dim,
            condition_dim,
            context_dim,
        } = shape;
        Self::new(horizon, dim, condition_dim, context_dim, samples)
    }

    /// The shape of this dataset's samples.
    pub fn shape(&self) -> TrajectoryShape {
        TrajectoryShape {
            horizon: self.horizon,
            dim: self.dim,
            condition_dim: self.condition_dim,
            context_dim: self.context_dim,
        }
    }

    /// `Err` on an empty set, mixed shapes, non-finite values or condition_dim > dim. The
    /// counts in order: horizon, dim, condition_dim, context_dim
    /// ([`TrajectoryDataset::from_shape`] names them).
    pub fn new(
        horizon: usize,
        dim: usize,
        condition_dim: usize,
        context_dim: usize,
        samples: Vec<TrajectorySample>,
    ) -> Result<Self> {
        if samples.is_empty() {
            return Err(DiffusionError::Data("no samples".into()));
        }
        if horizon == 0 || dim == 0 || condition_dim > dim {
            return Err(DiffusionError::Data(format!(
                "bad shape: horizon {horizon}, dim {dim}, condition_dim {condition_dim}"
            )));
        }
        for (i, s) in samples.iter().enumerate() {
            if s.trajectory.len() != horizon * dim || s.context.len() != context_dim {
                return Err(DiffusionError::Data(format!(
                    "sample {i} has {} trajectory values and {} context values, expected {} and {context_dim}",
                    s.trajectory.len(),
                    s.context.len(),
                    horizon * dim
                )));
            }
            check_finite("trajectory", &s.trajectory)?;
            check_finite("context", &s.context)?;
        }
        Ok(Self {
            horizon,
            dim,
            condition_dim,
            context_dim,
            samples,
        })
    }

    /// (train, validation) with `validation_fraction` of the samples, shuffled by `seed`.
    pub fn split(&self, validation_fraction: f64, seed: u64) -> Result<(Self, Self)> {
        if !(0.0..1.0).contains(&validation_fraction) {
            return Err(DiffusionError::InvalidParameter {
                name: "validation_fraction",
                value: validation_fraction,
                reason: "must be in [0, 1)",
            });
        }
        let mut order: Vec<usize> = (0..self.samples.len()).collect();
        order.shuffle(&mut ChaCha12Rng::seed_from_u64(seed));
        let n_val = ((self.samples.len() as f64) * validation_fraction).round() as usize;
        let pick = |idx: &[usize]| Self {
            horizon: self.horizon,
            dim: self.dim,
            condition_dim: self.condition_dim,
            context_dim: self.context_dim,
            samples: idx.iter().map(|&i| self.samples[i].clone()).collect(),
        };
        Ok((pick(&order[n_val..]), pick(&order[..n_val])))
    }
}

/// The smallest standard deviation a [`Normalizer`] divides by.
pub const MIN_STD: f64 = 1e-6;

/// Per-dimension mean and standard deviation of the trajectories, fitted on the training split
/// and stored with the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normalizer {
    /// Mean per value of a step (dim).
    pub mean: Vec<f64>,
    /// Standard deviation per value of a step (dim), at least [`MIN_STD`].
    pub std: Vec<f64>,
    /// Smallest normalised value per value of a step (dim) in the fitted data.
    pub low: Vec<f64>,
    /// Largest normalised value per value of a step (dim).
    pub high: Vec<f64>,
}

impl Normalizer {
    /// Fits mean and std per step value over all samples and steps.
    pub fn fit(data: &TrajectoryDataset) -> Self {
        let d = data.dim;
        let n = (data.samples.len() * data.horizon) as f64;
        let mut mean = vec![0.0; d];
        for s in &data.samples {
            for (k, v) in s.trajectory.iter().enumerate() {
                mean[k % d] += v / n;
            }
        }
        let mut var = vec![0.0; d];
        for s in &data.samples {
            for (k, v) in s.trajectory.iter().enumerate() {
                var[k % d] += (v - mean[k % d]).powi(2) / n;
            }
        }
        let std: Vec<f64> = var.iter().map(|v| v.sqrt().max(MIN_STD)).collect();
        let (mut low, mut high) = (vec![f64::INFINITY; d], vec![f64::NEG_INFINITY; d]);
        for s in &data.samples {
            for (k, v) in s.trajectory.iter().enumerate() {
                let z = (v - mean[k % d]) / std[k % d];
                low[k % d] = low[k % d].min(z);
                high[k % d] = high[k % d].max(z);
            }
        }
        Self {
            mean,
            std,
            low,
            high,
        }
    }

    /// `Err` naming the first field that does not fit `dim` values per step: `mean`, `std`,
    /// `low` and `high` of length `dim`, every value finite,
    /// every std at least [`MIN_STD`] and every `low` at most its `high`.
    pub fn validate(&self, dim: usize) -> Result<()> {
        let fields: [(&'static str, &Vec<f64>); 4] = [
            ("normalizer mean", &self.mean),
            ("normalizer std", &self.std),
            ("normalizer low", &self.low),
            ("normalizer high", &self.high),
        ];
        for (what, v) in fields {
            if v.len() != dim {
                return Err(DiffusionError::WrongLength {
                    what,
                    expected: dim,
                    got: v.len(),
                });
            }
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(DiffusionError::NonFinite { what, index });
            }
        }
        if let Some(&s) = self.std.iter().find(|&&s| s < MIN_STD) {
            return Err(DiffusionError::InvalidParameter {
                name: "normalizer std",
                value: s,
                reason: "every std must be at least 1e-6",
            });
        }
        if let Some(k) = (0..self.low.len()).find(|&k| self.low[k] > self.high[k]) {
            return Err(DiffusionError::InvalidParameter {
                name: "normalizer low",
                value: self.low[k],
                reason: "each low must be at most its high",
            });
        }
        Ok(())
    }

    /// Data units to normalised, in place (any multiple of dim values).
    pub fn normalize(&self, values: &mut [f64]) {
        let d = self.mean.len();
        for (k, v) in values.iter_mut().enumerate() {
            *v = (*v - self.mean[k % d]) / self.std[k % d];
        }
    }

    /// Normalised to data units, in place.
    pub fn denormalize(&self, values: &mut [f64]) {
        let d = self.mean.len();
        for (k, v) in values.iter_mut().enumerate() {
            *v = *v * self.std[k % d] + self.mean[k % d];
        }
    }
}
