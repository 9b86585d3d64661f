//! The model's configuration, training parameters and summary, sampler choice, metadata.

use serde::{Deserialize, Serialize};

use crate::dataset::Normalizer;
use crate::denoiser::MlpConfig;
use crate::schedule::ScheduleKind;
use crate::unet::UNetConfig;

/// The metadata format version written by this crate.
pub const FORMAT_VERSION: u32 = 2;

/// The model's architecture and diffusion process. `Default`: cosine schedule, 256 steps, MLP
/// denoiser, context dropout 0.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    /// Noise schedule (default cosine).
    pub schedule: ScheduleKind,
    /// Diffusion steps (default 256).
    pub steps: usize,
    /// MLP sizes (the denoiser unless `unet` is set).
    pub mlp: MlpConfig,
    /// Use the temporal U-Net denoiser with these sizes instead of the MLP (default none).
    pub unet: Option<UNetConfig>,
    /// Probability of dropping the context in training, for classifier-free guidance (0.1).
    pub context_dropout: f64,
    /// Add the Gaussian-data predictor sqrt(1 - alpha_bar_t) x_t to the network's output, so
    /// the network learns only the residual noise (default false). For unit-variance data it
    /// is the optimal epsilon at every t; it matters when the trajectory has more values than
    /// the MLP's hidden width, which cannot pass x_t through at high noise levels.
    pub gaussian_skip: bool,
    /// Seed of the initial weights (default 0).
    pub init_seed: u64,
    /// At every sampling step, clip the predicted clean trajectory x0 to the training data's
    /// range, dimension by dimension (the normalised minimum and maximum stored in the
    /// [`Normalizer`]; diffusers' `clip_sample`, per dimension instead of [-1, 1]).
    pub clip_denoised: bool,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            schedule: ScheduleKind::Cosine,
            steps: 256,
            mlp: MlpConfig::default(),
            unet: None,
            context_dropout: 0.1,
            gaussian_skip: false,
            init_seed: 0,
            clip_denoised: false,
        }
    }
}

/// Training parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainConfig {
    /// Optimiser steps (default 2000).
    pub steps: usize,
    /// Batch size (default 256).
    pub batch: usize,
    /// Peak learning rate of AdamW (default 1e-3).
    pub learning_rate: f64,
    /// Linear warm-up steps, then cosine decay to 0 (default 100).
    pub warmup: usize,
    /// EMA decay of the weights used for sampling (default 0.995).
    pub ema_decay: f64,
    /// Validation every this many steps (default 200).
    pub validate_every: usize,
    /// Stop after this many validations without improvement (default none).
    pub patience: Option<usize>,
    /// Share of the data held out (default 0.1).
    pub validation_fraction: f64,
    /// Seed of batches, steps and noise (default 0).
    pub seed: u64,
    /// Save the EMA model here (atomically) at every best validation (default none).
    pub checkpoint: Option<std::path::PathBuf>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            steps: 2000,
            batch: 256,
            learning_rate: 1e-3,
            warmup: 100,
            ema_decay: 0.995,
            validate_every: 200,
            patience: None,
            validation_fraction: 0.1,
            seed: 0,
            checkpoint: None,
        }
    }
}

/// What training did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainSummary {
    /// Steps run.
    pub steps: usize,
    /// Training loss of the last step.
    pub final_loss: f64,
    /// Best validation loss (EMA weights), if validated.
    pub best_validation_loss: Option<f64>,
    /// Wall time (s).
    pub secs: f64,
    /// Stopped by patience.
    pub stopped_early: bool,
}

/// Sampling method.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Sampler {
    /// Ancestral DDPM over every step.
    Ddpm,
    /// DDIM over `steps` evenly spaced steps; `eta` 0 is deterministic.
    Ddim {
        /// Steps used.
        steps: usize,
        /// Stochasticity (0 deterministic, 1 DDPM-like).
        eta: f64,
    },
}

/// Everything stored with the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metadata {
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Steps per trajectory.
    pub horizon: usize,
    /// Values per step.
    pub dim: usize,
    /// Leading values of step 0 given at sampling time.
    pub condition_dim: usize,
    /// Context length.
    pub context_dim: usize,
    /// Architecture and schedule.
    pub config: ModelConfig,
    /// Normalisation fitted on the training split.
    pub normalizer: Normalizer,
    /// The last training run.
    pub training: Option<TrainSummary>,
}
