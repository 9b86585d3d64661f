//! Sampling: DDPM or DDIM with inpainting of the start state and classifier-free guidance.

use candle_core::{Device, Tensor};
use rand::rngs::StdRng;
use rand::SeedableRng;

use crate::config::{Metadata, Sampler};
use crate::denoiser::Denoiser;
use crate::error::{check_finite, DiffusionError, Result};
use crate::model::{normal_vec, DiffusionModel, Network};

impl DiffusionModel {
    /// `count` trajectories (data units, horizon * dim each) starting at `start` (the
    /// condition, exactly reproduced), with `context` if the model has one, guidance weight
    /// `guidance` (1: plain conditional), reproducible for `seed`.
    ///
    /// Runs on the calling thread. The MLP runs from a packed copy of its EMA weights outside
    /// candle (`packed_mlp.rs`). The U-Net runs in candle on a one-thread pool: candle's
    /// multithreaded matrix products cost more than they gain on a network this small, and a
    /// caller running samplers in parallel keeps its cores. The pool is entered from a plain
    /// scoped thread: a rayon worker of another pool entering it directly would run its own
    /// pool's jobs while it waits (rayon's cross-pool `install`), so a campaign's plan timings
    /// included whole other episodes.
    pub fn sample(
        &self,
        start: &[f64],
        context: Option<&[f64]>,
        count: usize,
        sampler: Sampler,
        guidance: f64,
        seed: u64,
    ) -> Result<Vec<Vec<f64>>> {
        if matches!(self.ema_net, Network::Mlp(_)) {
            // The packed MLP runs on this thread without candle.
            return self.sample_on_this_thread(start, context, count, sampler, guidance, seed);
        }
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

    /// The denoiser's noise prediction for `rows` trajectories at step `t` with context rows
    /// `context`: the packed copy of an MLP, candle for the U-Net.
    fn predict_noise(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Result<Vec<f32>> {
        if let Some(mlp) = self.packed_mlp()? {
            return Ok(mlp.predict(x, t, context, rows));
        }
        let device = Device::Cpu;
        let w = x.len() / rows;
        let xt = Tensor::from_slice(x, (rows, w), &device)?;
        let ts = Tensor::from_vec(vec![t as f32; rows], rows, &device)?;
        let ctx = Tensor::from_slice(context, (rows, context.len() / rows), &device)?;
        Ok(self
            .ema_net
            .predict(&xt, &ts, &ctx)?
            .flatten_all()?
            .to_vec1::<f32>()?)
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
        let w = m.horizon * m.dim;
        let mut given = vec![0.0; w];
        given[..m.condition_dim].copy_from_slice(start);
        m.normalizer.normalize(&mut given);
        let given: Vec<f32> = given[..m.condition_dim].iter().map(|v| *v as f32).collect();
        let ctx_row = |with: bool| -> Vec<f32> {
            let mut row: Vec<f32> = match (context, with) {
                (Some(c), true) => c.iter().map(|v| *v as f32).collect(),
                _ => vec![0.0; m.context_dim],
            };
            row.push(if with && context.is_some() { 1.0 } else { 0.0 });
            row
        };
        let ctx = ctx_row(true).repeat(count);
        let null = ctx_row(false).repeat(count);
        let guided = context.is_some() && guidance != 1.0;
        let clip = DataRange::of(self)?;
        let mut rng = StdRng::seed_from_u64(seed);
        let mut x = normal_vec(&mut rng, count * w);
        // Inpainting: the start state written into every trajectory.
        let inpaint = |x: &mut [f32]| {
            for row in x.chunks_exact_mut(w) {
                row[..given.len()].copy_from_slice(&given);
            }
        };
        let eps = |x: &[f32], t: usize| -> Result<Vec<f32>> {
            let mut e = self.predict_noise(x, t, &ctx, count)?;
            if guided {
                // Classifier-free guidance: u + g (e - u).
                let u = self.predict_noise(x, t, &null, count)?;
                let g = guidance as f32;
                e.iter_mut()
                    .zip(&u)
                    .for_each(|(e, u)| *e = u + (*e - u) * g);
            }
            if self.meta.config.gaussian_skip {
                let s = (1.0 - self.schedule.alpha_bars[t]).sqrt() as f32;
                e.iter_mut().zip(x).for_each(|(e, x)| *e += x * s);
            }
            Ok(e)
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
            inpaint(&mut x);
            let e = eps(&x, t)?;
            let ab = self.schedule.alpha_bars[t];
            match sampler {
                Sampler::Ddpm => {
                    // x_{t-1} = (x_t - beta / sqrt(1 - abar) e) / sqrt(alpha) + sigma z.
                    let (beta, alpha) = (self.schedule.betas[t], self.schedule.alphas[t]);
                    if let Some(range) = &clip {
                        // The same mean from the clipped x0: the posterior
                        // c0 x0 + ct x_t, c0 = sqrt(abar_prev) beta / (1 - abar),
                        // ct = sqrt(alpha) (1 - abar_prev) / (1 - abar).
                        let ab_prev = if t > 0 {
                            self.schedule.alpha_bars[t - 1]
                        } else {
                            1.0
                        };
                        let (se, inv) = ((1.0 - ab).sqrt() as f32, (1.0 / ab.sqrt()) as f32);
                        let c0 = (ab_prev.sqrt() * beta / (1.0 - ab)) as f32;
                        let ct = (alpha.sqrt() * (1.0 - ab_prev) / (1.0 - ab)) as f32;
                        for (i, (x, e)) in x.iter_mut().zip(&e).enumerate() {
                            let x0 = range.clip(i, (*x - e * se) * inv);
                            *x = c0 * x0 + ct * *x;
                        }
                    } else {
                        let c = (beta / (1.0 - ab).sqrt()) as f32;
                        let inv = (1.0 / alpha.sqrt()) as f32;
                        x.iter_mut()
                            .zip(&e)
                            .for_each(|(x, e)| *x = (*x - e * c) * inv);
                    }
                    if t > 0 {
                        let var = beta * (1.0 - self.schedule.alpha_bars[t - 1]) / (1.0 - ab);
                        let sd = var.sqrt() as f32;
                        let z = normal_vec(&mut rng, count * w);
                        x.iter_mut().zip(z).for_each(|(x, z)| *x += z * sd);
                    }
                }
                Sampler::Ddim { eta, .. } => {
                    // x0 = (x_t - sqrt(1 - abar) e) / sqrt(abar);
                    // x_prev = sqrt(abar_prev) x0 + sqrt(1 - abar_prev - sigma^2) e + sigma z.
                    let prev = steps
                        .get(k + 1)
                        .map_or(1.0, |&p| self.schedule.alpha_bars[p]);
                    let sigma = eta
                        * ((1.0 - prev) / (1.0 - ab) * (1.0 - ab / prev))
                            .max(0.0)
                            .sqrt();
                    let (se, inv) = ((1.0 - ab).sqrt() as f32, (1.0 / ab.sqrt()) as f32);
                    let sp = prev.sqrt() as f32;
                    let dir = (1.0 - prev - sigma * sigma).max(0.0).sqrt() as f32;
                    if let Some(range) = &clip {
                        // The noise re-derived from the clipped x0 keeps the DDIM step
                        // consistent: e' = (x_t - sqrt(abar) x0) / sqrt(1 - abar).
                        let (sa, inv_se) = (ab.sqrt() as f32, (1.0 / (1.0 - ab).sqrt()) as f32);
                        for (i, (x, e)) in x.iter_mut().zip(&e).enumerate() {
                            let x0 = range.clip(i, (*x - e * se) * inv);
                            let e = (*x - sa * x0) * inv_se;
                            *x = x0 * sp + e * dir;
                        }
                    } else {
                        x.iter_mut()
                            .zip(&e)
                            .for_each(|(x, e)| *x = (*x - e * se) * inv * sp + e * dir);
                    }
                    if sigma > 0.0 {
                        let z = normal_vec(&mut rng, count * w);
                        let s = sigma as f32;
                        x.iter_mut().zip(z).for_each(|(x, z)| *x += z * s);
                    }
                }
            }
        }
        inpaint(&mut x);
        Ok(x.chunks_exact(w)
            .map(|r| {
                let mut r: Vec<f64> = r.iter().map(|v| f64::from(*v)).collect();
                m.normalizer.denormalize(&mut r);
                r[..m.condition_dim].copy_from_slice(start);
                r
            })
            .collect())
    }
}

/// The normalised data range x0 is clipped to, per value of a step.
pub(crate) struct DataRange {
    low: Vec<f32>,
    high: Vec<f32>,
}

impl DataRange {
    /// The model's range if it clips; `Err` if it clips but its normaliser stores no range
    /// (metadata written before the range was stored).
    fn of(model: &DiffusionModel) -> Result<Option<Self>> {
        let m = &model.meta;
        if !m.config.clip_denoised {
            return Ok(None);
        }
        Self::require(m)?;
        let n = &m.normalizer;
        let f = |v: &[f64]| v.iter().map(|v| *v as f32).collect();
        Ok(Some(Self {
            low: f(&n.low),
            high: f(&n.high),
        }))
    }

    /// `Err` unless `meta`'s normaliser stores the data range clipping needs.
    pub(crate) fn require(meta: &Metadata) -> Result<()> {
        let n = &meta.normalizer;
        if n.low.len() != meta.dim || n.high.len() != meta.dim {
            return Err(DiffusionError::InvalidParameter {
                name: "clip_denoised",
                value: 1.0,
                reason: "the normaliser stores no data range (fit before it was stored)",
            });
        }
        Ok(())
    }

    /// Entry `i` of a flattened trajectory, clipped.
    #[inline]
    fn clip(&self, i: usize, v: f32) -> f32 {
        let d = i % self.low.len();
        v.clamp(self.low[d], self.high[d])
    }
}
