//! # diffusion-traj
//!
//! Denoising diffusion over fixed-horizon trajectories, trained and sampled on a CPU with
//! candle: cosine or linear noise schedules ([`NoiseSchedule`]), epsilon prediction, a
//! [`Denoiser`] trait and an MLP denoiser ([`MlpDenoiser`]), conditioning on the start state by
//! inpainting and on a context vector with classifier-free guidance, per-dimension
//! normalisation ([`Normalizer`]), AdamW with warm-up and cosine decay and EMA weights, DDPM
//! and DDIM sampling, safetensors weights with versioned JSON metadata.
//!
//! Work in progress (see the issue): the temporal U-Net denoiser and the progress bar are not
//! here yet.

mod config;
mod dataset;
mod denoiser;
mod error;
mod model;
mod sampling;
mod schedule;
mod training;

pub use config::{Metadata, ModelConfig, Sampler, TrainConfig, TrainSummary, FORMAT_VERSION};
pub use dataset::{Normalizer, TrajectoryDataset, TrajectorySample};
pub use denoiser::{Denoiser, MlpConfig, MlpDenoiser};
pub use error::{DiffusionError, Result};
pub use model::DiffusionModel;
pub use schedule::{NoiseSchedule, ScheduleKind};
