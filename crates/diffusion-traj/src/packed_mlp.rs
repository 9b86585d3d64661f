//! The MLP denoiser's forward pass for sampling, outside candle.
//!
//! Sampling runs the same small network 16 or more times on a batch of 16 to 32 rows. candle
//! pays for it in ways that have nothing to do with the arithmetic: four elementwise passes,
//! each with its own allocation, for every Mish (exp, +1, log, tanh), and a thread-count
//! lookup per operation. Here the EMA weights are copied once into panels (transposed,
//! zero-padded to whole SIMD vectors) and the products run as register-blocked
//! multiply-adds with runtime-dispatched SIMD (pulp: AVX2 + FMA where the CPU has them);
//! Mish takes one exponential. The result matches candle's forward to float rounding (tested).

use candle_nn::Linear;
use pulp::{Arch, Simd, WithSimd};

use crate::denoiser::MlpDenoiser;
use crate::error::{DiffusionError, Result};

/// Rows (trajectories) computed together: each panel of weights is loaded once per block.
const ROWS: usize = 4;

/// One linear layer, y = x W^T + b, with W^T cut into panels of `panel` output columns:
/// `panels[p][k][j]` is the weight from input k to output `p * panel + j` (0 past `outputs`).
#[derive(Debug)]
struct PackedLinear {
    inputs: usize,
    outputs: usize,
    panel: usize,
    panels: Vec<f32>,
    bias: Vec<f32>,
}

impl PackedLinear {
    fn new(layer: &Linear, panel: usize) -> Result<Self> {
        let w = layer.weight().to_vec2::<f32>()?;
        let outputs = w.len();
        let inputs = w.first().map_or(0, Vec::len);
        let bias = match layer.bias() {
            Some(b) => b.to_vec1::<f32>()?,
            None => vec![0.0; outputs],
        };
        if bias.len() != outputs || w.iter().any(|row| row.len() != inputs) {
            return Err(DiffusionError::Candle(format!(
                "linear layer of {outputs} x {inputs} with a bias of {}",
                bias.len()
            )));
        }
        let count = outputs.div_ceil(panel);
        let mut panels = vec![0.0; count * inputs * panel];
        for (o, row) in w.iter().enumerate() {
            let (p, j) = (o / panel, o % panel);
            for (k, v) in row.iter().enumerate() {
                panels[(p * inputs + k) * panel + j] = *v;
            }
        }
        Ok(Self {
            inputs,
            outputs,
            panel,
            panels,
            bias,
        })
    }
}

/// The MLP of [`MlpDenoiser`] with its weights packed for sampling.
#[derive(Debug)]
pub(crate) struct PackedMlp {
    arch: Arch,
    input: PackedLinear,
    hidden: Vec<PackedLinear>,
    output: PackedLinear,
    /// The linear skip from the noisy trajectory to the output, if the MLP has one.
    skip: Option<PackedLinear>,
    /// The sinusoidal embedding's frequencies (its half size).
    freqs: Vec<f32>,
}

/// The number of f32 lanes of the SIMD type the dispatch picks on this CPU.
struct Lanes;

impl WithSimd for Lanes {
    type Output = usize;
    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> usize {
        S::F32_LANES
    }
}

impl PackedMlp {
    /// Copies `net`'s weights (the model's EMA network).
    pub(crate) fn new(net: &MlpDenoiser) -> Result<Self> {
        let arch = Arch::new();
        // Two vectors per panel: with four rows, eight accumulators per block.
        let panel = 2 * arch.dispatch(Lanes);
        let (input, hidden, output, skip, time_embedding) = net.layers();
        Ok(Self {
            arch,
            input: PackedLinear::new(input, panel)?,
            hidden: hidden
                .iter()
                .map(|l| PackedLinear::new(l, panel))
                .collect::<Result<_>>()?,
            output: PackedLinear::new(output, panel)?,
            skip: skip.map(|l| PackedLinear::new(l, panel)).transpose()?,
            freqs: crate::denoiser::sinusoidal_frequencies(time_embedding),
        })
    }

    /// The predicted noise for `rows` trajectories `x` (rows x width, normalised) at step `t`
    /// with context rows `context` (rows x (context_dim + 1)), as rows x width.
    pub(crate) fn predict(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        let width = self.output.outputs;
        let ctx = context.len() / rows.max(1);
        // [x, sin(t f), cos(t f), context], as MlpDenoiser::predict concatenates them.
        let mut input = Vec::with_capacity(rows * self.input.inputs);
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
        let mut out = vec![0.0; rows * layer.outputs];
        self.arch.dispatch(Product {
            layer,
            x,
            rows,
            out: &mut out,
        });
        out
    }
}

/// Mish, x tanh(softplus(x)), with one exponential: with n = e^x,
/// tanh(ln(1 + n)) = n (n + 2) / (n (n + 2) + 2).
#[inline]
fn mish(x: f32) -> f32 {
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

/// out = x W^T + b over a block of rows at a time.
struct Product<'a> {
    layer: &'a PackedLinear,
    x: &'a [f32],
    rows: usize,
    out: &'a mut [f32],
}

impl WithSimd for Product<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Product {
            layer,
            x,
            rows,
            out,
        } = self;
        let (k, panel) = (layer.inputs, layer.panel);
        let lanes = S::F32_LANES;
        // Panels were cut for this CPU's lanes (Lanes above); anything else is a bug.
        debug_assert_eq!(panel, 2 * lanes);
        let mut tmp = [0.0f32; 64];
        for (p, weights) in layer.panels.chunks_exact(k * panel).enumerate() {
            let mut r0 = 0;
            while r0 < rows {
                let block = (rows - r0).min(ROWS);
                let mut acc = [[simd.splat_f32s(0.0); 2]; ROWS];
                let xs: [&[f32]; ROWS] = std::array::from_fn(|r| {
                    let row = r0 + r.min(block - 1);
                    &x[row * k..(row + 1) * k]
                });
                if block == ROWS {
                    for (kk, w) in weights.chunks_exact(panel).enumerate() {
                        let (w, _) = S::as_simd_f32s(w);
                        for (r, acc) in acc.iter_mut().enumerate() {
                            let v = simd.splat_f32s(xs[r][kk]);
                            acc[0] = simd.mul_add_e_f32s(v, w[0], acc[0]);
                            acc[1] = simd.mul_add_e_f32s(v, w[1], acc[1]);
                        }
                    }
                } else {
                    for (kk, w) in weights.chunks_exact(panel).enumerate() {
                        let (w, _) = S::as_simd_f32s(w);
                        for (acc, xs) in acc.iter_mut().zip(xs).take(block) {
                            let v = simd.splat_f32s(xs[kk]);
                            acc[0] = simd.mul_add_e_f32s(v, w[0], acc[0]);
                            acc[1] = simd.mul_add_e_f32s(v, w[1], acc[1]);
                        }
                    }
                }
                for (r, acc) in acc.iter().enumerate().take(block) {
                    let (stored, _) = S::as_mut_simd_f32s(&mut tmp[..panel]);
                    stored[0] = acc[0];
                    stored[1] = acc[1];
                    let row = &mut out[(r0 + r) * layer.outputs..(r0 + r + 1) * layer.outputs];
                    let first = p * panel;
                    let last = (first + panel).min(layer.outputs);
                    for (o, v) in row[first..last].iter_mut().zip(&tmp) {
                        *o = *v;
                    }
                    for (o, b) in row[first..last].iter_mut().zip(&layer.bias[first..last]) {
                        *o += b;
                    }
                }
                r0 += block;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::expect_used, clippy::unwrap_used)]
    use super::*;
    use crate::denoiser::{Denoiser, MlpConfig};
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
                let want = net
                    .predict(
                        &Tensor::from_slice(&x, (rows, width), &Device::Cpu).unwrap(),
                        &Tensor::from_vec(vec![t as f32; rows], rows, &Device::Cpu).unwrap(),
                        &Tensor::from_slice(&ctx, (rows, context_dim + 1), &Device::Cpu).unwrap(),
                    )
                    .unwrap()
                    .flatten_all()
                    .unwrap()
                    .to_vec1::<f32>()
                    .unwrap();
                assert_eq!(got.len(), want.len());
                let worst = got
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
                    .fold(0.0f32, f32::max);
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
