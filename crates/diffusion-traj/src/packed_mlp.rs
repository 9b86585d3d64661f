//! The MLP denoiser's forward pass for sampling, outside candle.
//!
//! Sampling runs the same small network 16 or more times on a batch of 16 to 32 rows. candle
//! pays for it in ways that have nothing to do with the arithmetic: four elementwise passes,
//! each with its own allocation, for every Mish (exp, +1, log, tanh), and a thread-count
//! lookup per operation. Here the EMA weights are copied once into [`PackedLinear`] layers
//! and Mish takes one exponential. The result matches candle's forward to float rounding (tested).

use crate::denoiser::MlpDenoiser;
use crate::error::Result;
use crate::packed_linear::PackedLinear;

/// The MLP of [`MlpDenoiser`] with its weights packed for sampling.
#[derive(Debug)]
pub(crate) struct PackedMlp {
    input: PackedLinear,
    hidden: Vec<PackedLinear>,
    output: PackedLinear,
    /// The linear skip from the noisy trajectory to the output, if the MLP has one.
    skip: Option<PackedLinear>,
    /// The sinusoidal embedding's frequencies (its half size).
    freqs: Vec<f32>,
}

impl PackedMlp {
    /// Copies `net`'s weights (the model's EMA network).
    pub(crate) fn new(net: &MlpDenoiser) -> Result<Self> {
        let (input, hidden, output, skip, time_embedding) = net.layers();
        Ok(Self {
            input: PackedLinear::from_candle(input)?,
            hidden: hidden
                .iter()
                .map(PackedLinear::from_candle)
                .collect::<Result<_>>()?,
            output: PackedLinear::from_candle(output)?,
            skip: skip.map(PackedLinear::from_candle).transpose()?,
            freqs: crate::denoiser::sinusoidal_frequencies(time_embedding),
        })
    }

    /// The predicted noise for `rows` trajectories `x` (rows x width, normalised) at step `t`
    /// with context rows `context` (rows x (context_dim + 1)), as rows x width.
    pub(crate) fn predict(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        let width = self.output.outputs();
        let ctx = context.len() / rows.max(1);
        // [x, sin(t f), cos(t f), context], as MlpDenoiser::predict concatenates them.
        let mut input = Vec::with_capacity(rows * self.input.inputs());
        let args: Vec<f32> = self.freqs.iter().map(|f| t as f32 * f).collect();
        for r in 0..rows {
            input.extend_from_slice(&x[r * width..(r + 1) * width]);
            input.extend(args.iter().map(|a| a.sin()));
            input.extend(args.iter().map(|a| a.cos()));
            input.extend_from_slice(&context[r * ctx..(r + 1) * ctx]);
        }
        let mut h = self.linear(&self.input, &input, rows);
        h.iter_mut().for_each(|v| *v = mish(*v));
        for layer in &self.hidden {
            let y = self.linear(layer, &h, rows);
            h.iter_mut().zip(y).for_each(|(h, y)| *h += mish(y));
        }
        let mut out = self.linear(&self.output, &h, rows);
        if let Some(skip) = &self.skip {
            let y = self.linear(skip, &x[..rows * width], rows);
            out.iter_mut().zip(y).for_each(|(o, y)| *o += y);
        }
        out
    }

    fn linear(&self, layer: &PackedLinear, x: &[f32], rows: usize) -> Vec<f32> {
        layer.forward_unchecked(x, rows)
    }
}

/// Mish, x tanh(softplus(x)), with one exponential: with n = e^x,
/// tanh(ln(1 + n)) = n (n + 2) / (n (n + 2) + 2).
#[inline]
pub(crate) fn mish(x: f32) -> f32 {
    if x > 20.0 {
        // tanh(softplus(20)) is 1 to f32 precision (and n^2 would overflow past 44).
        return x;
    }
    if x < -30.0 {
        // |mish(-30)| < 3e-12, and e^x would underflow past -87 into libm's slow error path.
        return 0.0;
    }
    let n = x.exp();
    let m = n * (n + 2.0);
    x * m / (m + 2.0)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::expect_used, clippy::unwrap_used)]
    use super::*;
    use crate::denoiser::test_support::{candle_predict, worst_relative};
    use crate::denoiser::MlpConfig;
    use candle_core::{DType, Device, Tensor};
    use candle_nn::{VarBuilder, VarMap};

    #[test]
    fn packed_forward_matches_candles_forward() {
        // Widths that are not whole panels, and row counts with a partial block.
        for linear_skip in [false, true] {
            packed_matches_candle(linear_skip);
        }
    }

    fn packed_matches_candle(linear_skip: bool) {
        let (width, context_dim) = (37, 3);
        let config = MlpConfig {
            hidden: 40,
            layers: 2,
            time_embedding: 16,
            linear_skip,
        };
        let vars = VarMap::new();
        let vb = VarBuilder::from_varmap(&vars, DType::F32, &Device::Cpu);
        let net = MlpDenoiser::new(&config, width, context_dim, vb).unwrap();
        // Fixed weights (candle's own init draws from a thread RNG).
        for (j, var) in vars.all_vars().iter().enumerate() {
            let dims = var.dims().to_vec();
            let n: usize = dims.iter().product();
            let values: Vec<f32> = (0..n)
                .map(|i| ((i * 31 + j * 7) as f32 * 0.013).sin() * 0.3)
                .collect();
            var.set(&Tensor::from_vec(values, dims, &Device::Cpu).unwrap())
                .unwrap();
        }
        let packed = PackedMlp::new(&net).unwrap();
        for rows in [1, 4, 7] {
            let x: Vec<f32> = (0..rows * width)
                .map(|i| (i as f32 * 0.37).sin() * 2.0)
                .collect();
            let ctx: Vec<f32> = (0..rows * (context_dim + 1))
                .map(|i| (i as f32 * 0.11).cos())
                .collect();
            for t in [0, 17, 255] {
                let got = packed.predict(&x, t, &ctx, rows);
                let want = candle_predict(&net, &x, t, &ctx, rows);
                let worst = worst_relative(&got, &want);
                assert!(
                    worst < 1e-5,
                    "linear skip {linear_skip}, rows {rows}, t {t}: relative difference {worst}"
                );
            }
        }
    }

    #[test]
    fn mish_matches_its_definition() {
        for i in -400..=400 {
            let x = i as f32 * 0.1;
            let want = f64::from(x) * (f64::from(x).exp().ln_1p()).tanh();
            let got = f64::from(mish(x));
            assert!(
                (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "mish({x}) = {got}, expected {want}"
            );
        }
    }
}
