//! [`DiffusionModel`]: training, sampling, saving and loading.

use std::path::Path;
use std::time::Instant;

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{AdamW, Optimizer, ParamsAdamW, VarBuilder, VarMap};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::dataset::{Normalizer, TrajectoryDataset};
use crate::denoiser::{Denoiser, MlpConfig, MlpDenoiser};
use crate::error::{check_finite, DiffusionError, Result};
use crate::schedule::{NoiseSchedule, ScheduleKind};

/// The metadata format version written by this crate.
pub const FORMAT_VERSION: u32 = 1;

/// The model's architecture and diffusion process. `Default`: cosine schedule, 256 steps, MLP
/// denoiser, context dropout 0.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    /// Noise schedule (default cosine).
    pub schedule: ScheduleKind,
    /// Diffusion steps (default 256).
    pub steps: usize,
    /// MLP sizes.
    pub mlp: MlpConfig,
    /// Probability of dropping the context in training, for classifier-free guidance (0.1).
    pub context_dropout: f64,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            schedule: ScheduleKind::Cosine,
            steps: 256,
            mlp: MlpConfig::default(),
            context_dropout: 0.1,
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
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// A trajectory diffusion model with an MLP denoiser and EMA weights.
pub struct DiffusionModel {
    meta: Metadata,
    schedule: NoiseSchedule,
    weights: VarMap,
    ema: VarMap,
    net: MlpDenoiser,
    ema_net: MlpDenoiser,
}

impl std::fmt::Debug for DiffusionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DiffusionModel")
            .field("meta", &self.meta)
            .finish()
    }
}

fn normal_vec(rng: &mut StdRng, n: usize) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

impl DiffusionModel {
    /// A fresh model for `data`'s shapes, normalised on `data`.
    pub fn new(data: &TrajectoryDataset, config: ModelConfig) -> Result<Self> {
        let meta = Metadata {
            version: FORMAT_VERSION,
            horizon: data.horizon,
            dim: data.dim,
            condition_dim: data.condition_dim,
            context_dim: data.context_dim,
            config,
            normalizer: Normalizer::fit(data),
            training: None,
        };
        Self::from_metadata(meta)
    }

    fn from_metadata(meta: Metadata) -> Result<Self> {
        if !(0.0..1.0).contains(&meta.config.context_dropout) {
            return Err(DiffusionError::InvalidParameter {
                name: "context_dropout",
                value: meta.config.context_dropout,
                reason: "must be in [0, 1)",
            });
        }
        let schedule = NoiseSchedule::new(meta.config.schedule, meta.config.steps)?;
        let width = meta.horizon * meta.dim;
        let device = Device::Cpu;
        let weights = VarMap::new();
        let net = MlpDenoiser::new(
            &meta.config.mlp,
            width,
            meta.context_dim,
            VarBuilder::from_varmap(&weights, DType::F32, &device),
        )?;
        let ema = VarMap::new();
        let ema_net = MlpDenoiser::new(
            &meta.config.mlp,
            width,
            meta.context_dim,
            VarBuilder::from_varmap(&ema, DType::F32, &device),
        )?;
        copy_vars(&weights, &ema, 0.0)?;
        Ok(Self {
            meta,
            schedule,
            weights,
            ema,
            net,
            ema_net,
        })
    }

    /// The metadata.
    pub fn metadata(&self) -> &Metadata {
        &self.meta
    }

    /// Trains on `data` (split into training and validation by the config). `Err` if the data
    /// does not match the model's shapes or a parameter is invalid.
    pub fn train(
        &mut self,
        data: &TrajectoryDataset,
        config: &TrainConfig,
    ) -> Result<TrainSummary> {
        self.check_shapes(data)?;
        if config.batch == 0 || config.steps == 0 {
            return Err(DiffusionError::InvalidParameter {
                name: "batch/steps",
                value: 0.0,
                reason: "must be > 0",
            });
        }
        let start = Instant::now();
        let (train, validation) = data.split(config.validation_fraction, config.seed)?;
        if train.samples.is_empty() {
            return Err(DiffusionError::Data(
                "no training samples after the split".into(),
            ));
        }
        let mut opt = AdamW::new(
            self.weights.all_vars(),
            ParamsAdamW {
                lr: config.learning_rate,
                weight_decay: 1e-4,
                ..Default::default()
            },
        )?;
        let mut rng = StdRng::seed_from_u64(config.seed);
        let (mut best, mut since_best, mut last_loss, mut stopped) =
            (None::<f64>, 0usize, f64::NAN, false);
        let mut steps_run = 0;
        for step in 0..config.steps {
            opt.set_learning_rate(learning_rate(config, step));
            let idx: Vec<usize> = (0..config.batch)
                .map(|_| rng.gen_range(0..train.samples.len()))
                .collect();
            let loss = self.loss(&self.net, &train, &idx, &mut rng, true)?;
            opt.backward_step(&loss)?;
            copy_vars(&self.weights, &self.ema, config.ema_decay)?;
            last_loss = f64::from(loss.to_scalar::<f32>()?);
            steps_run = step + 1;
            if !validation.samples.is_empty() && (step + 1) % config.validate_every.max(1) == 0 {
                let mut vrng = StdRng::seed_from_u64(config.seed ^ 0x5EED);
                let all: Vec<usize> = (0..validation.samples.len()).collect();
                let v = f64::from(
                    self.loss(&self.ema_net, &validation, &all, &mut vrng, false)?
                        .to_scalar::<f32>()?,
                );
                if best.is_none_or(|b| v < b) {
                    best = Some(v);
                    since_best = 0;
                    if let Some(path) = &config.checkpoint {
                        self.save(path)?;
                    }
                } else {
                    since_best += 1;
                    if config.patience.is_some_and(|p| since_best >= p) {
                        stopped = true;
                        break;
                    }
                }
            }
        }
        let summary = TrainSummary {
            steps: steps_run,
            final_loss: last_loss,
            best_validation_loss: best,
            secs: start.elapsed().as_secs_f64(),
            stopped_early: stopped,
        };
        self.meta.training = Some(summary.clone());
        Ok(summary)
    }

    fn check_shapes(&self, data: &TrajectoryDataset) -> Result<()> {
        let m = &self.meta;
        if (data.horizon, data.dim, data.condition_dim, data.context_dim)
            != (m.horizon, m.dim, m.condition_dim, m.context_dim)
        {
            return Err(DiffusionError::Data(format!(
                "dataset shape (horizon {}, dim {}, condition {}, context {}) differs from the model's ({}, {}, {}, {})",
                data.horizon, data.dim, data.condition_dim, data.context_dim, m.horizon, m.dim, m.condition_dim, m.context_dim
            )));
        }
        Ok(())
    }

    /// The epsilon-prediction loss on the samples `idx`, conditioned entries excluded.
    fn loss(
        &self,
        net: &MlpDenoiser,
        data: &TrajectoryDataset,
        idx: &[usize],
        rng: &mut StdRng,
        dropout: bool,
    ) -> Result<Tensor> {
        let (b, w, c) = (
            idx.len(),
            self.meta.horizon * self.meta.dim,
            self.meta.context_dim,
        );
        let device = Device::Cpu;
        let mut x0 = Vec::with_capacity(b * w);
        let mut ctx = Vec::with_capacity(b * (c + 1));
        let mut ts = Vec::with_capacity(b);
        let mut coef = (Vec::with_capacity(b), Vec::with_capacity(b));
        for &i in idx {
            let mut traj = data.samples[i].trajectory.clone();
            self.meta.normalizer.normalize(&mut traj);
            x0.extend(traj.iter().map(|v| *v as f32));
            let keep = !(dropout && rng.gen_bool(self.meta.config.context_dropout));
            ctx.extend(
                data.samples[i]
                    .context
                    .iter()
                    .map(|v| if keep { *v as f32 } else { 0.0 }),
            );
            ctx.push(if keep { 1.0 } else { 0.0 });
            let t = rng.gen_range(0..self.schedule.steps());
            ts.push(t as f32);
            let ab = self.schedule.alpha_bars[t];
            coef.0.push(ab.sqrt() as f32);
            coef.1.push((1.0 - ab).sqrt() as f32);
        }
        let noise = Tensor::from_vec(normal_vec(rng, b * w), (b, w), &device)?;
        let x0 = Tensor::from_vec(x0, (b, w), &device)?;
        let a = Tensor::from_vec(coef.0, (b, 1), &device)?;
        let s = Tensor::from_vec(coef.1, (b, 1), &device)?;
        let mut xt = (x0.broadcast_mul(&a)? + noise.broadcast_mul(&s)?)?;
        // Inpainting: the start state is given, clean.
        let mask = self.condition_mask(b)?;
        xt = (xt.broadcast_mul(&mask.affine(-1.0, 1.0)?)? + x0.broadcast_mul(&mask)?)?;
        let pred = net.predict(
            &xt,
            &Tensor::from_vec(ts, b, &device)?,
            &Tensor::from_vec(ctx, (b, c + 1), &device)?,
        )?;
        let err = (pred - noise)?
            .sqr()?
            .broadcast_mul(&mask.affine(-1.0, 1.0)?)?;
        let free = (w - self.meta.condition_dim).max(1) as f64;
        Ok(err.sum_all()?.affine(1.0 / (b as f64 * free), 0.0)?)
    }

    /// 1 on the conditioned entries (step 0's first condition_dim values), as (1, width).
    fn condition_mask(&self, _b: usize) -> Result<Tensor> {
        let w = self.meta.horizon * self.meta.dim;
        let m: Vec<f32> = (0..w)
            .map(|k| {
                if k < self.meta.condition_dim {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        Ok(Tensor::from_vec(m, (1, w), &Device::Cpu)?)
    }

    /// `count` trajectories (data units, horizon * dim each) starting at `start` (the
    /// condition, exactly reproduced), with `context` if the model has one, guidance weight
    /// `guidance` (1: plain conditional), reproducible for `seed`.
    pub fn sample(
        &self,
        start: &[f64],
        context: Option<&[f64]>,
        count: usize,
        sampler: Sampler,
        guidance: f64,
        seed: u64,
    ) -> Result<Vec<Vec<f64>>> {
        let m = &self.meta;
        if start.len() != m.condition_dim {
            return Err(DiffusionError::WrongLength {
                what: "start state",
                expected: m.condition_dim,
                got: start.len(),
            });
        }
        check_finite("start state", start)?;
        if let Some(c) = context {
            if c.len() != m.context_dim {
                return Err(DiffusionError::WrongLength {
                    what: "context",
                    expected: m.context_dim,
                    got: c.len(),
                });
            }
            check_finite("context", c)?;
        }
        if count == 0 {
            return Err(DiffusionError::InvalidParameter {
                name: "candidates",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        if !guidance.is_finite() {
            return Err(DiffusionError::InvalidParameter {
                name: "guidance",
                value: guidance,
                reason: "must be finite",
            });
        }
        let device = Device::Cpu;
        let w = m.horizon * m.dim;
        let mut given = vec![0.0; w];
        given[..m.condition_dim].copy_from_slice(start);
        m.normalizer.normalize(&mut given);
        let given: Vec<f32> = given.iter().map(|v| *v as f32).collect();
        let given = Tensor::from_vec(given, (1, w), &device)?;
        let mask = self.condition_mask(count)?;
        let keep = mask.affine(-1.0, 1.0)?;
        let ctx_row = |with: bool| -> Vec<f32> {
            let mut row: Vec<f32> = match (context, with) {
                (Some(c), true) => c.iter().map(|v| *v as f32).collect(),
                _ => vec![0.0; m.context_dim],
            };
            row.push(if with && context.is_some() { 1.0 } else { 0.0 });
            row
        };
        let ctx = Tensor::from_vec(
            ctx_row(true).repeat(count),
            (count, m.context_dim + 1),
            &device,
        )?;
        let null = Tensor::from_vec(
            ctx_row(false).repeat(count),
            (count, m.context_dim + 1),
            &device,
        )?;
        let mut rng = StdRng::seed_from_u64(seed);
        let mut x = Tensor::from_vec(normal_vec(&mut rng, count * w), (count, w), &device)?;
        let inpaint = |x: &Tensor| -> candle_core::Result<Tensor> {
            x.broadcast_mul(&keep)?
                .broadcast_add(&given.broadcast_mul(&mask)?)
        };
        let eps = |x: &Tensor, t: usize| -> candle_core::Result<Tensor> {
            let ts = Tensor::from_vec(vec![t as f32; count], count, &device)?;
            let e = self.ema_net.predict(x, &ts, &ctx)?;
            if context.is_none() || guidance == 1.0 {
                return Ok(e);
            }
            let u = self.ema_net.predict(x, &ts, &null)?;
            &u + ((e - &u)? * guidance)?
        };
        let steps: Vec<usize> = match sampler {
            Sampler::Ddpm => (0..self.schedule.steps()).rev().collect(),
            Sampler::Ddim { steps, .. } => {
                let n = steps.clamp(1, self.schedule.steps());
                let mut v: Vec<usize> = (0..n).map(|i| i * self.schedule.steps() / n).collect();
                v.reverse();
                v
            }
        };
        for (k, &t) in steps.iter().enumerate() {
            x = inpaint(&x)?;
            let e = eps(&x, t)?;
            let ab = self.schedule.alpha_bars[t];
            x = match sampler {
                Sampler::Ddpm => {
                    let (beta, alpha) = (self.schedule.betas[t], self.schedule.alphas[t]);
                    let mean = ((&x - (e * (beta / (1.0 - ab).sqrt()))?)? * (1.0 / alpha.sqrt()))?;
                    if t == 0 {
                        mean
                    } else {
                        let var = beta * (1.0 - self.schedule.alpha_bars[t - 1]) / (1.0 - ab);
                        let z =
                            Tensor::from_vec(normal_vec(&mut rng, count * w), (count, w), &device)?;
                        (mean + (z * var.sqrt())?)?
                    }
                }
                Sampler::Ddim { eta, .. } => {
                    let prev = steps
                        .get(k + 1)
                        .map_or(1.0, |&p| self.schedule.alpha_bars[p]);
                    let x0 = ((&x - (&e * (1.0 - ab).sqrt())?)? * (1.0 / ab.sqrt()))?;
                    let sigma = eta
                        * ((1.0 - prev) / (1.0 - ab) * (1.0 - ab / prev))
                            .max(0.0)
                            .sqrt();
                    let dir = (&e * (1.0 - prev - sigma * sigma).max(0.0).sqrt())?;
                    let mut next = ((x0 * prev.sqrt())? + dir)?;
                    if sigma > 0.0 {
                        let z =
                            Tensor::from_vec(normal_vec(&mut rng, count * w), (count, w), &device)?;
                        next = (next + (z * sigma)?)?;
                    }
                    next
                }
            };
        }
        x = inpaint(&x)?;
        let rows = x.to_dtype(DType::F64)?.to_vec2::<f64>()?;
        Ok(rows
            .into_iter()
            .map(|mut r| {
                m.normalizer.denormalize(&mut r);
                r[..m.condition_dim].copy_from_slice(start);
                r
            })
            .collect())
    }

    /// Writes `DIR/model.safetensors` (EMA weights) and `DIR/model.json` (metadata), each to a
    /// temporary file then renamed, so an interrupted save leaves the previous files intact.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let io = |e: std::io::Error| DiffusionError::File {
            path: dir.display().to_string(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(io)?;
        let weights = dir.join("model.safetensors");
        let tmp = dir.join("model.safetensors.tmp");
        self.ema.save(&tmp).map_err(|e| DiffusionError::File {
            path: tmp.display().to_string(),
            message: e.to_string(),
        })?;
        let json = serde_json::to_string_pretty(&self.meta)
            .map_err(|e| DiffusionError::Candle(e.to_string()))?;
        let meta_tmp = dir.join("model.json.tmp");
        std::fs::write(&meta_tmp, json).map_err(io)?;
        std::fs::rename(&tmp, &weights).map_err(io)?;
        std::fs::rename(&meta_tmp, dir.join("model.json")).map_err(io)
    }

    /// Loads a model saved by [`DiffusionModel::save`]; `Err` naming the file if it is missing,
    /// of another version, truncated or of another shape.
    pub fn load(dir: &Path) -> Result<Self> {
        let meta_path = dir.join("model.json");
        let bad = |p: &Path, m: String| DiffusionError::File {
            path: p.display().to_string(),
            message: m,
        };
        let text =
            std::fs::read_to_string(&meta_path).map_err(|e| bad(&meta_path, e.to_string()))?;
        let meta: Metadata = serde_json::from_str(&text)
            .map_err(|e| bad(&meta_path, format!("not model metadata: {e}")))?;
        if meta.version != FORMAT_VERSION {
            return Err(bad(
                &meta_path,
                format!(
                    "format version {} (this crate reads {FORMAT_VERSION})",
                    meta.version
                ),
            ));
        }
        let mut model = Self::from_metadata(meta)?;
        let weights = dir.join("model.safetensors");
        if !weights.exists() {
            return Err(bad(&weights, "missing".into()));
        }
        model
            .ema
            .load(&weights)
            .map_err(|e| bad(&weights, e.to_string()))?;
        copy_vars(&model.ema, &model.weights, 0.0)?;
        Ok(model)
    }
}

/// Learning rate at `step`: linear warm-up, then cosine decay to zero.
fn learning_rate(config: &TrainConfig, step: usize) -> f64 {
    if step < config.warmup {
        return config.learning_rate * (step + 1) as f64 / config.warmup as f64;
    }
    let span = (config.steps - config.warmup).max(1) as f64;
    let progress = (step - config.warmup) as f64 / span;
    config.learning_rate * 0.5 * (1.0 + (std::f64::consts::PI * progress).cos())
}

/// target = decay * target + (1 - decay) * source, variable by variable (same names).
fn copy_vars(source: &VarMap, target: &VarMap, decay: f64) -> Result<()> {
    let src = source
        .data()
        .lock()
        .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?;
    let dst = target
        .data()
        .lock()
        .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?;
    for (name, var) in src.iter() {
        let Some(t) = dst.get(name) else {
            return Err(DiffusionError::Candle(format!(
                "EMA has no variable {name}"
            )));
        };
        let blended = ((t.as_tensor() * decay)? + (var.as_tensor() * (1.0 - decay))?)?;
        Var::set(t, &blended)?;
    }
    Ok(())
}
