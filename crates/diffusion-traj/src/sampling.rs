//! Sampling: DDPM or DDIM with inpainting of the start state and classifier-free guidance.

use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

use crate::config::{Metadata, Sampler};
use crate::error::{check_finite, DiffusionError, Result};
use crate::model::{normal_vec, DiffusionModel};

/// What to sample: `count` trajectories from `start` (the condition, exactly reproduced), with
/// `context` if the model has one, by `sampler` with guidance weight `guidance` (1: plain
/// conditional), reproducible for `seed`. [`SampleRequest::new`] gives no context and
/// guidance 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleRequest<'a> {
    /// The first `condition_dim` values of step 0 (data units).
    pub start: &'a [f64],
    /// The context (`context_dim` values), or None for the unconditional model.
    pub context: Option<&'a [f64]>,
    /// Trajectories to sample (at least 1).
    pub count: usize,
    /// DDPM or DDIM.
    pub sampler: Sampler,
    /// Classifier-free guidance weight (1: plain conditional).
    pub guidance: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// More of the trajectory than the start, known and written in at every step like it:
    /// its first `prefix.len()` values (data units, from step 0; between `condition_dim` and
    /// horizon * dim values, beginning with `start`'s). None (the default): the start alone.
    /// A receding-horizon planner gives the steps already executed and the state now.
    pub prefix: Option<&'a [f64]>,
    /// Start from a known trajectory partially noised instead of from pure noise (None, the
    /// default: from noise): a receding-horizon planner's previous plan.
    pub warm_start: Option<WarmStart<'a>>,
    /// Threads the noise predictions are split over, by whole trajectories (1, the default:
    /// the calling thread alone). Each trajectory's arithmetic is the same on any thread, so
    /// the samples are the same for any count.
    pub threads: usize,
}

/// A warm start (SDEdit): `trajectory` noised to the sampler's step at `strength` of its
/// schedule, then denoised over the sampler's remaining steps, so the samples stay near it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart<'a> {
    /// One trajectory (horizon * dim values, data units), shared by every sample.
    pub trajectory: &'a [f64],
    /// The share of the sampler's steps that are re-run, in (0, 1] (0.5: DDIM-16 runs its
    /// last 8 steps; 1: all of them, from the noisiest, where little of the trajectory is
    /// left).
    pub strength: f64,
}

impl<'a> SampleRequest<'a> {
    /// `count` trajectories from `start` by `sampler` from `seed`, without context, guidance 1.
    pub fn new(start: &'a [f64], count: usize, sampler: Sampler, seed: u64) -> Self {
        Self {
            start,
            context: None,
            count,
            sampler,
            guidance: 1.0,
            seed,
            prefix: None,
            warm_start: None,
            threads: 1,
        }
    }

    /// The same request warm-started from `warm`.
    pub fn with_warm_start(self, warm: WarmStart<'a>) -> Self {
        Self {
            warm_start: Some(warm),
            ..self
        }
    }

    /// The same request with `context` and guidance weight `guidance`.
    pub fn with_context(self, context: &'a [f64], guidance: f64) -> Self {
        Self {
            context: Some(context),
            guidance,
            ..self
        }
    }

    /// The values written in at every step: the prefix, or the start.
    fn known(&self) -> &'a [f64] {
        self.prefix.unwrap_or(self.start)
    }

    /// The same request with the trajectory's first `prefix.len()` values known.
    pub fn with_prefix(self, prefix: &'a [f64]) -> Self {
        Self {
            prefix: Some(prefix),
            ..self
        }
    }

    /// `Err` naming the first field that does not fit `m`.
    fn check(&self, m: &Metadata) -> Result<()> {
        if self.start.len() != m.condition_dim {
            return Err(DiffusionError::WrongLength {
                what: "start state",
                expected: m.condition_dim,
                got: self.start.len(),
            });
        }
        check_finite("start state", self.start)?;
        if let Some(c) = self.context {
            if c.len() != m.context_dim {
                return Err(DiffusionError::WrongLength {
                    what: "context",
                    expected: m.context_dim,
                    got: c.len(),
                });
            }
            check_finite("context", c)?;
        }
        if let Sampler::Ddim { steps, eta } = self.sampler {
            if steps == 0 || steps > m.config.steps {
                return Err(DiffusionError::InvalidParameter {
                    name: "DDIM steps",
                    value: steps as f64,
                    reason: "must be in 1..=the model's diffusion steps (ModelConfig::steps)",
                });
            }
            if !(0.0..=1.0).contains(&eta) {
                return Err(DiffusionError::InvalidParameter {
                    name: "DDIM eta",
                    value: eta,
                    reason: "must be in [0, 1]",
                });
            }
        }
        if self.count == 0 {
            return Err(DiffusionError::InvalidParameter {
                name: "candidates",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        if self.threads == 0 {
            return Err(DiffusionError::InvalidParameter {
                name: "threads",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        if !self.guidance.is_finite() {
            return Err(DiffusionError::InvalidParameter {
                name: "guidance",
                value: self.guidance,
                reason: "must be finite",
            });
        }
        if let Some(p) = self.prefix {
            if p.len() < m.condition_dim || p.len() > m.horizon * m.dim {
                return Err(DiffusionError::InvalidParameter {
                    name: "known prefix length",
                    value: p.len() as f64,
                    reason: "must be between the start's length and the trajectory's",
                });
            }
            check_finite("known prefix", p)?;
            if p[..m.condition_dim] != *self.start {
                return Err(DiffusionError::InvalidParameter {
                    name: "known prefix",
                    value: 0.0,
                    reason: "must begin with the start state",
                });
            }
        }
        if let Some(w) = &self.warm_start {
            if w.trajectory.len() != m.horizon * m.dim {
                return Err(DiffusionError::WrongLength {
                    what: "warm-start trajectory",
                    expected: m.horizon * m.dim,
                    got: w.trajectory.len(),
                });
            }
            check_finite("warm-start trajectory", w.trajectory)?;
            if !(w.strength > 0.0 && w.strength <= 1.0) {
                return Err(DiffusionError::InvalidParameter {
                    name: "warm-start strength",
                    value: w.strength,
                    reason: "must be in (0, 1]",
                });
            }
        }
        Ok(())
    }
}

/// The normalised, f32 inputs of one sampling run.
struct Conditioning {
    /// The normalised known values (start or prefix) written into every trajectory
    /// (inpainting).
    given: Vec<f32>,
    /// The context rows (with the flag 1), one per trajectory.
    context: Vec<f32>,
    /// The null-context rows (flag 0), one per trajectory.
    null: Vec<f32>,
    /// Whether classifier-free guidance mixes the two.
    guided: bool,
}

impl Conditioning {
    fn new(m: &Metadata, request: &SampleRequest<'_>) -> Self {
        let known = request.known();
        let mut given = vec![0.0; m.horizon * m.dim];
        given[..known.len()].copy_from_slice(known);
        m.normalizer.normalize(&mut given);
        let given: Vec<f32> = given[..known.len()].iter().map(|v| *v as f32).collect();
        let context = request.context;
        let row = |with: bool| -> Vec<f32> {
            let mut row: Vec<f32> = match (context, with) {
                (Some(c), true) => c.iter().map(|v| *v as f32).collect(),
                _ => vec![0.0; m.context_dim],
            };
            row.push(if with && context.is_some() { 1.0 } else { 0.0 });
            row
        };
        Self {
            given,
            context: row(true).repeat(request.count),
            null: row(false).repeat(request.count),
            guided: context.is_some() && request.guidance != 1.0,
        }
    }

    /// Writes the known values (the start, or the prefix) into every trajectory of `x` (rows
    /// of `w` values).
    fn inpaint(&self, x: &mut [f32], w: usize) {
        for row in x.chunks_exact_mut(w) {
            row[..self.given.len()].copy_from_slice(&self.given);
        }
    }
}

impl DiffusionModel {
    /// The denoiser's noise prediction for `rows` trajectories at step `t` with context rows
    /// `context`, from the packed copy of the EMA network.
    fn predict_noise(
        &self,
        x: &[f32],
        t: usize,
        context: &[f32],
        (rows, threads): (usize, usize),
    ) -> Result<Vec<f32>> {
        let net = self.packed_net()?;
        Ok(split_rows(threads, rows, x, context, |x, c, n| {
            net.predict(x, t, c, n)
        }))
    }

    /// The noise estimate at step `t`: guided (u + g (e - u)) if asked, plus the Gaussian
    /// skip if the model has one.
    fn guided_noise(
        &self,
        x: &[f32],
        t: usize,
        cond: &Conditioning,
        request: &SampleRequest<'_>,
    ) -> Result<Vec<f32>> {
        let rows = (request.count, request.threads);
        let mut e = self.predict_noise(x, t, &cond.context, rows)?;
        if cond.guided {
            // Classifier-free guidance: u + g (e - u).
            let u = self.predict_noise(x, t, &cond.null, rows)?;
            let g = request.guidance as f32;
            e.iter_mut()
                .zip(&u)
                .for_each(|(e, u)| *e = u + (*e - u) * g);
        }
        if self.meta.config.gaussian_skip {
            let s = (1.0 - self.schedule.alpha_bars[t]).sqrt() as f32;
            e.iter_mut().zip(x).for_each(|(e, x)| *e += x * s);
        }
        Ok(e)
    }

    /// The diffusion steps `sampler` visits, from the noisiest.
    fn sampler_steps(&self, sampler: Sampler) -> Vec<usize> {
        match sampler {
            Sampler::Ddpm => (0..self.schedule.steps()).rev().collect(),
            Sampler::Ddim { steps, .. } => {
                let n = steps.clamp(1, self.schedule.steps()); // checked: in 1..=steps
                let mut v: Vec<usize> = (0..n).map(|i| i * self.schedule.steps() / n).collect();
                v.reverse();
                v
            }
        }
    }

    /// The trajectories of `request` (data units, horizon * dim values each).
    ///
    /// Runs on the calling thread, from a copy of the EMA weights packed outside candle
    /// (`packed_mlp.rs`, `packed_unet.rs`), with [`SampleRequest::threads`] scoped threads
    /// for the noise predictions.
    pub fn sample(&self, request: &SampleRequest<'_>) -> Result<Vec<Vec<f64>>> {
        let m = &self.meta;
        request.check(m)?;
        let w = m.horizon * m.dim;
        let cond = Conditioning::new(m, request);
        let clip = DataRange::of(self)?;
        let mut rng = ChaCha12Rng::seed_from_u64(request.seed);
        let mut x = normal_vec(&mut rng, request.count * w);
        let mut steps = self.sampler_steps(request.sampler);
        if let Some(warm) = &request.warm_start {
            steps = self.noise_to_warm_start(&mut x, warm, steps);
        }
        for (k, &t) in steps.iter().enumerate() {
            cond.inpaint(&mut x, w);
            let e = self.guided_noise(&x, t, &cond, request)?;
            let noise = match request.sampler {
                Sampler::Ddpm => self.ddpm_step(&mut x, &e, t, clip.as_ref()),
                Sampler::Ddim { eta, .. } => {
                    let prev = steps.get(k + 1).map(|&p| self.schedule.alpha_bars[p]);
                    self.ddim_step(&mut x, &e, t, prev, eta, clip.as_ref())
                }
            };
            if let Some(sd) = noise {
                let z = normal_vec(&mut rng, request.count * w);
                x.iter_mut().zip(z).for_each(|(x, z)| *x += z * sd);
            }
        }
        cond.inpaint(&mut x, w);
        Ok(x.chunks_exact(w)
            .map(|r| {
                let mut r: Vec<f64> = r.iter().map(|v| f64::from(*v)).collect();
                m.normalizer.denormalize(&mut r);
                let known = request.known();
                r[..known.len()].copy_from_slice(known);
                r
            })
            .collect())
    }

    /// Replaces the pure noise `x` by `warm`'s trajectory noised to the first of the last
    /// `strength` share of `steps` (SDEdit: x_t = sqrt(abar_t) x0 + sqrt(1 - abar_t) e, with
    /// e the noise already drawn); the steps left to run.
    fn noise_to_warm_start(
        &self,
        x: &mut [f32],
        warm: &WarmStart<'_>,
        steps: Vec<usize>,
    ) -> Vec<usize> {
        let keep = ((warm.strength * steps.len() as f64).ceil() as usize).clamp(1, steps.len());
        let steps = steps[steps.len() - keep..].to_vec();
        let ab = self.schedule.alpha_bars[steps[0]];
        let mut x0 = warm.trajectory.to_vec();
        self.meta.normalizer.normalize(&mut x0);
        let (sa, se) = (ab.sqrt() as f32, (1.0 - ab).sqrt() as f32);
        for row in x.chunks_exact_mut(x0.len()) {
            for (x, x0) in row.iter_mut().zip(&x0) {
                *x = sa * *x0 as f32 + se * *x;
            }
        }
        steps
    }

    /// One DDPM step from diffusion step `t` on `x` with noise estimate `e`, x0 clipped to
    /// `clip` if given; the standard deviation of the noise to add after it (None at t = 0).
    fn ddpm_step(
        &self,
        x: &mut [f32],
        e: &[f32],
        t: usize,
        clip: Option<&DataRange>,
    ) -> Option<f32> {
        // x_{t-1} = (x_t - beta / sqrt(1 - abar) e) / sqrt(alpha) + sigma z.
        let ab = self.schedule.alpha_bars[t];
        let (beta, alpha) = (self.schedule.betas[t], self.schedule.alphas[t]);
        if let Some(range) = clip {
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
            for (i, (x, e)) in x.iter_mut().zip(e).enumerate() {
                let x0 = range.clip(i, (*x - e * se) * inv);
                *x = c0 * x0 + ct * *x;
            }
        } else {
            let c = (beta / (1.0 - ab).sqrt()) as f32;
            let inv = (1.0 / alpha.sqrt()) as f32;
            x.iter_mut()
                .zip(e)
                .for_each(|(x, e)| *x = (*x - e * c) * inv);
        }
        (t > 0).then(|| {
            let var = beta * (1.0 - self.schedule.alpha_bars[t - 1]) / (1.0 - ab);
            var.sqrt() as f32
        })
    }

    /// One DDIM step from diffusion step `t` to the next visited one, whose alpha_bar is
    /// `prev` (None: the end, alpha_bar 1), with stochasticity `eta` and x0 clipped to `clip`
    /// if given; the standard deviation of the noise to add after it (None when sigma is 0).
    fn ddim_step(
        &self,
        x: &mut [f32],
        e: &[f32],
        t: usize,
        prev: Option<f64>,
        eta: f64,
        clip: Option<&DataRange>,
    ) -> Option<f32> {
        // x0 = (x_t - sqrt(1 - abar) e) / sqrt(abar);
        // x_prev = sqrt(abar_prev) x0 + sqrt(1 - abar_prev - sigma^2) e + sigma z.
        let ab = self.schedule.alpha_bars[t];
        let prev = prev.unwrap_or(1.0);
        let sigma = eta
            * ((1.0 - prev) / (1.0 - ab) * (1.0 - ab / prev))
                .max(0.0)
                .sqrt();
        let (se, inv) = ((1.0 - ab).sqrt() as f32, (1.0 / ab.sqrt()) as f32);
        let sp = prev.sqrt() as f32;
        let dir = (1.0 - prev - sigma * sigma).max(0.0).sqrt() as f32;
        if let Some(range) = clip {
            // The noise re-derived from the clipped x0 keeps the DDIM step
            // consistent: e' = (x_t - sqrt(abar) x0) / sqrt(1 - abar).
            let (sa, inv_se) = (ab.sqrt() as f32, (1.0 / (1.0 - ab).sqrt()) as f32);
            for (i, (x, e)) in x.iter_mut().zip(e).enumerate() {
                let x0 = range.clip(i, (*x - e * se) * inv);
                let e = (*x - sa * x0) * inv_se;
                *x = x0 * sp + e * dir;
            }
        } else {
            x.iter_mut()
                .zip(e)
                .for_each(|(x, e)| *x = (*x - e * se) * inv * sp + e * dir);
        }
        (sigma > 0.0).then_some(sigma as f32)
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

/// `predict` over `rows` trajectories of `x` (and their `context` rows), split by whole
/// trajectories over up to `threads` scoped threads (the calling thread takes the first
/// share); the outputs in row order.
fn split_rows(
    threads: usize,
    rows: usize,
    x: &[f32],
    context: &[f32],
    predict: impl Fn(&[f32], &[f32], usize) -> Vec<f32> + Sync,
) -> Vec<f32> {
    let threads = threads.clamp(1, rows.max(1));
    if threads == 1 {
        return predict(x, context, rows);
    }
    let (w, c) = (x.len() / rows, context.len() / rows);
    let per = rows.div_ceil(threads);
    let shares: Vec<(usize, usize)> = (0..rows)
        .step_by(per)
        .map(|r| (r, per.min(rows - r)))
        .collect();
    let run =
        |&(r, n): &(usize, usize)| predict(&x[r * w..(r + n) * w], &context[r * c..(r + n) * c], n);
    std::thread::scope(|scope| {
        let others: Vec<_> = shares[1..]
            .iter()
            .map(|share| scope.spawn(|| run(share)))
            .collect();
        let mut out = run(&shares[0]);
        for handle in others {
            // A panic in a share is the predictor's bug: re-raise it on this thread.
            match handle.join() {
                Ok(y) => out.extend(y),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        out
    })
}
