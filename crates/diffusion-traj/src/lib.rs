//! # diffusion-traj
//!
//! Denoising diffusion over fixed-horizon trajectories, trained and sampled on a CPU with
//! candle: cosine or linear noise schedules ([`NoiseSchedule`]), epsilon prediction, a
//! [`Denoiser`] trait with an MLP denoiser ([`MlpDenoiser`], the fast default) and a temporal
//! U-Net ([`UNetDenoiser`], set [`ModelConfig::unet`]), conditioning on the start state by
//! inpainting and on a context vector with classifier-free guidance, per-dimension
//! normalisation ([`Normalizer`]), AdamW with warm-up and cosine decay and EMA weights, DDPM
//! and DDIM sampling, safetensors weights with versioned JSON metadata.
//!
//! First use: train a model on demonstrations and sample it from a new start. The toy
//! demonstrations are 1-D trajectories of 8 steps that go in a straight line from a start in
//! [-0.5, 0.5] to 1.0; the model learns where they go, and sampling writes the asked-for
//! start into step 0 (inpainting).
//!
//! ```
//! use diffusion_traj::{
//!     DiffusionModel, MlpConfig, ModelConfig, SampleRequest, Sampler, TrainConfig,
//!     TrajectoryDataset, TrajectorySample,
//! };
//! # fn main() -> diffusion_traj::Result<()> {
//! let horizon = 8;
//! let samples = (0..400)
//!     .map(|i| {
//!         let start = i as f64 / 399.0 - 0.5;
//!         let trajectory = (0..horizon)
//!             .map(|k| start + (1.0 - start) * k as f64 / (horizon - 1) as f64)
//!             .collect();
//!         TrajectorySample { trajectory, context: Vec::new() }
//!     })
//!     .collect();
//! // horizon 8, 1 value per step, the first 1 of them the condition, no context.
//! let data = TrajectoryDataset::new(horizon, 1, 1, 0, samples)?;
//! let config = ModelConfig {
//!     steps: 64,
//!     mlp: MlpConfig { hidden: 64, layers: 2, time_embedding: 16, linear_skip: false },
//!     clip_denoised: true,
//!     ..Default::default()
//! };
//! let mut model = DiffusionModel::new(&data, config)?;
//! let train = TrainConfig { steps: 1500, batch: 128, learning_rate: 2e-3, ..Default::default() };
//! model.train(&data, &train)?;
//! let request = SampleRequest::new(&[0.2], 16, Sampler::Ddim { steps: 16, eta: 0.0 }, 7);
//! let plans = model.sample(&request)?;
//! assert!(plans.iter().all(|plan| plan.len() == horizon && plan[0] == 0.2));
//! let mean_end = plans.iter().map(|plan| plan[horizon - 1]).sum::<f64>() / 16.0;
//! assert!((mean_end - 1.0).abs() < 0.2, "the plans end at {mean_end}, not near 1.0");
//! # Ok(()) }
//! ```

mod config;
mod dataset;
mod denoiser;
mod dense_layer;
mod error;
mod model;
mod packed_mlp;
mod packed_unet;
mod sampling;
mod schedule;
mod simd_mish;
mod time_conv;
mod training;
mod unet;

pub use config::{Metadata, ModelConfig, Sampler, TrainConfig, TrainSummary, FORMAT_VERSION};
pub use dataset::{Normalizer, TrajectoryDataset, TrajectorySample, TrajectoryShape, MIN_STD};
pub use denoiser::{Denoiser, MlpConfig, MlpDenoiser};
pub use error::{DiffusionError, Result};
pub use model::DiffusionModel;
pub use sampling::{SampleRequest, WarmStart};
pub use schedule::{NoiseSchedule, ScheduleKind, MAX_DIFFUSION_STEPS};
pub use training::TrainProgress;
pub use unet::{UNetConfig, UNetDenoiser};

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
