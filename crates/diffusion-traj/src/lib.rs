//! # diffusion-traj
//!
//! Denoising diffusion over fixed-horizon trajectories, trained and sampled on a CPU with
//! candle: cosine or linear noise schedules ([`NoiseSchedule`]), epsilon prediction, a
//! [`Denoiser`] trait with an MLP denoiser ([`MlpDenoiser`], the fast default) and a temporal
//! U-Net ([`UNetDenoiser`], set [`ModelConfig::unet`]), conditioning on the start state by
//! inpainting and on a context vector with classifier-free guidance, per-dimension
//! normalisation ([`Normalizer`]), AdamW with warm-up and cosine decay and EMA weights, DDPM
//! and DDIM sampling, safetensors weights with versioned JSON metadata.

mod config;
mod dataset;
mod denoiser;
mod error;
mod model;
mod packed_mlp;
mod sampling;
mod schedule;
mod time_conv;
mod training;
mod unet;

pub use config::{Metadata, ModelConfig, Sampler, TrainConfig, TrainSummary, FORMAT_VERSION};
pub use dataset::{Normalizer, TrajectoryDataset, TrajectorySample, MIN_STD};
pub use denoiser::{Denoiser, MlpConfig, MlpDenoiser};
pub use error::{DiffusionError, Result};
pub use model::DiffusionModel;
pub use sampling::SampleRequest;
pub use schedule::{NoiseSchedule, ScheduleKind, MAX_DIFFUSION_STEPS};
pub use training::TrainProgress;
pub use unet::{UNetConfig, UNetDenoiser};
