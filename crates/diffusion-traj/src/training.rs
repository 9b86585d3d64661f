//! Training: epsilon prediction with inpainting, AdamW with warm-up and cosine decay, EMA.

use std::time::Instant;

use candle_core::{Device, Tensor};
use candle_nn::{AdamW, Optimizer, ParamsAdamW};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

use crate::config::{TrainConfig, TrainSummary};
use crate::dataset::TrajectoryDataset;
use crate::denoiser::Denoiser;
use crate::error::{DiffusionError, Result};
use crate::model::Network;
use crate::model::{copy_vars, normal_vec, DiffusionModel};

/// Where training stands after an optimiser step, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainProgress {
    /// Steps done.
    pub step: usize,
    /// Steps asked for ([`TrainConfig::steps`]).
    pub steps: usize,
    /// This step's training loss.
    pub loss: f64,
    /// The best validation loss so far (None before the first validation).
    pub best_validation: Option<f64>,
}

/// What a validation did to the run.
enum Validated {
    /// The EMA model is the best so far (and was checkpointed if asked).
    Improved,
    /// No better; keep going.
    Stalled,
    /// No better for `patience` validations: stop early.
    Stop,
}

impl DiffusionModel {
    /// Trains on `data` (split into training and validation by the config). `Err` if the data
    /// does not match the model's shapes or a parameter is invalid.
    pub fn train(
        &mut self,
        data: &TrajectoryDataset,
        config: &TrainConfig,
    ) -> Result<TrainSummary> {
        self.train_with_progress(data, config, &mut |_| {})
    }

    /// [`DiffusionModel::train`], calling `on_step` after every optimiser step (a binary draws
    /// its progress bar from it; the library prints nothing).
    pub fn train_with_progress(
        &mut self,
        data: &TrajectoryDataset,
        config: &TrainConfig,
        on_step: &mut dyn FnMut(&TrainProgress),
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
        // The EMA weights change from the first step on: the packed sampling copy is stale.
        self.packed = std::sync::OnceLock::new();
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
        let mut rng = ChaCha12Rng::seed_from_u64(config.seed);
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
                match self.validate(&validation, config, &mut best, &mut since_best)? {
                    Validated::Stop => stopped = true,
                    Validated::Improved | Validated::Stalled => {}
                }
            }
            on_step(&TrainProgress {
                step: steps_run,
                steps: config.steps,
                loss: last_loss,
                best_validation: best,
            });
            if stopped {
                break;
            }
        }
        let summary = TrainSummary {
            steps: steps_run,
            final_loss: last_loss,
            best_validation_loss: best,
            secs: start.elapsed().as_secs_f64(),
            stopped_early: stopped,
        };
        log::debug!(
            "trained {} steps in {:.1} s: final loss {:.4}, best validation loss {:?}{}",
            summary.steps,
            summary.secs,
            summary.final_loss,
            summary.best_validation_loss,
            if stopped { ", stopped early" } else { "" }
        );
        self.meta.training = Some(summary.clone());
        Ok(summary)
    }

    /// The EMA model's loss on every validation sample (a fixed noise seed); updates `best`
    /// and `since_best`, checkpoints a new best if asked, and says whether to stop.
    fn validate(
        &self,
        validation: &TrajectoryDataset,
        config: &TrainConfig,
        best: &mut Option<f64>,
        since_best: &mut usize,
    ) -> Result<Validated> {
        let mut vrng = ChaCha12Rng::seed_from_u64(config.seed ^ 0x5EED);
        let all: Vec<usize> = (0..validation.samples.len()).collect();
        let v = f64::from(
            self.loss(&self.ema_net, validation, &all, &mut vrng, false)?
                .to_scalar::<f32>()?,
        );
        if best.is_none_or(|b| v < b) {
            *best = Some(v);
            *since_best = 0;
            if let Some(path) = &config.checkpoint {
                self.save(path)?;
            }
            return Ok(Validated::Improved);
        }
        *since_best += 1;
        Ok(if config.patience.is_some_and(|p| *since_best >= p) {
            Validated::Stop
        } else {
            Validated::Stalled
        })
    }

    /// The epsilon-prediction loss on the samples `idx`, conditioned entries excluded.
    fn loss(
        &self,
        net: &Network,
        data: &TrajectoryDataset,
        idx: &[usize],
        rng: &mut ChaCha12Rng,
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
        let mut pred = net.predict(
            &xt,
            &Tensor::from_vec(ts, b, &device)?,
            &Tensor::from_vec(ctx, (b, c + 1), &device)?,
        )?;
        if self.meta.config.gaussian_skip {
            pred = (pred + xt.broadcast_mul(&s)?)?;
        }
        let err = (pred - noise)?
            .sqr()?
            .broadcast_mul(&mask.affine(-1.0, 1.0)?)?;
        let free = (w - self.meta.condition_dim).max(1) as f64;
        Ok(err.sum_all()?.affine(1.0 / (b as f64 * free), 0.0)?)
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
