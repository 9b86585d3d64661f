//! Sampling: DDPM or DDIM with inpainting of the start state and classifier-free guidance.

use candle_core::{DType, Device, Tensor};
use rand::rngs::StdRng;
use rand::SeedableRng;

use crate::config::Sampler;
use crate::denoiser::Denoiser;
use crate::error::{check_finite, DiffusionError, Result};
use crate::model::{normal_vec, DiffusionModel};

impl DiffusionModel {
    /// `count` trajectories (data units, horizon * dim each) starting at `start` (the
    /// condition, exactly reproduced), with `context` if the model has one, guidance weight
    /// `guidance` (1: plain conditional), reproducible for `seed`.
    ///
    /// Runs on one thread: candle's multithreaded matrix products cost more than they gain on
    /// a denoiser this small (measured: 16 candidates with DDIM 16 went from about 32 ms to
    /// 22 ms on 2 cores, with identical samples), and a caller running samplers in parallel
    /// keeps its cores. The one-thread pool is entered from a plain scoped thread: a rayon
    /// worker of another pool entering it directly would run its own pool's jobs while it
    /// waits (rayon's cross-pool `install`), so a campaign's plan timings included whole
    /// other episodes.
    pub fn sample(
        &self,
        start: &[f64],
        context: Option<&[f64]>,
        count: usize,
        sampler: Sampler,
        guidance: f64,
        seed: u64,
    ) -> Result<Vec<Vec<f64>>> {
        std::thread::scope(|scope| {
            scope
                .spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(1)
                        .build()
                        .map_err(|e| {
                            DiffusionError::Candle(format!("sampling thread pool: {e}"))
                        })?;
                    pool.install(|| {
                        self.sample_on_this_thread(start, context, count, sampler, guidance, seed)
                    })
                })
                .join()
                .map_err(|_| DiffusionError::Candle("the sampling thread panicked".into()))?
        })
    }

    fn sample_on_this_thread(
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
            let e = if context.is_none() || guidance == 1.0 {
                e
            } else {
                let u = self.ema_net.predict(x, &ts, &null)?;
                (&u + ((e - &u)? * guidance)?)?
            };
            if self.meta.config.gaussian_skip {
                e + (x * (1.0 - self.schedule.alpha_bars[t]).sqrt())?
            } else {
                Ok(e)
            }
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
}
