//! The MLP denoiser's forward pass for sampling, outside candle.
//!
//! Sampling runs the same small network 16 or more times on a batch of 16 to 32 rows. candle
//! pays for it in ways that have nothing to do with the arithmetic: four elementwise passes,
//! each with its own allocation, for every Mish (exp, +1, log, tanh), and a thread-count
//! lookup per operation. Here the EMA weights are copied once into [`DenseLayer`]s (faer's
//! matmul, one thread) and Mish runs in SIMD vectors (`simd_mish.rs`). The result matches
//! candle's forward to float rounding (tested).

use pulp::Arch;

use crate::denoiser::MlpDenoiser;
use crate::dense_layer::{in_row_blocks, DenseLayer, ROW_BLOCK};
use crate::error::Result;
use crate::simd_mish;

/// The MLP of [`MlpDenoiser`] with its weights copied for sampling.
#[derive(Debug)]
pub(crate) struct PackedMlp {
    input: DenseLayer,
    hidden: Vec<DenseLayer>,
    output: DenseLayer,
    /// The linear skip from the noisy trajectory to the output, if the MLP has one.
    skip: Option<DenseLayer>,
    /// The sinusoidal embedding's frequencies (its half size).
    freqs: Vec<f32>,
    arch: Arch,
}

impl PackedMlp {
    /// Copies `net`'s weights (the model's EMA network).
    pub(crate) fn new(net: &MlpDenoiser) -> Result<Self> {
        let (input, hidden, output, skip, time_embedding) = net.layers();
        Ok(Self {
            input: DenseLayer::from_candle(input)?,
            hidden: hidden
                .iter()
                .map(DenseLayer::from_candle)
                .collect::<Result<_>>()?,
            output: DenseLayer::from_candle(output)?,
            skip: skip.map(DenseLayer::from_candle).transpose()?,
            freqs: crate::denoiser::sinusoidal_frequencies(time_embedding),
            arch: Arch::new(),
        })
    }

    /// The predicted noise for `rows` trajectories `x` (rows x width, normalised) at step `t`
    /// with context rows `context` (rows x (context_dim + 1)), as rows x width; computed in
    /// blocks of [`ROW_BLOCK`] rows, so a row's prediction is the same whatever rows are
    /// computed with it.
    pub(crate) fn predict(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        let ctx = context.len() / rows.max(1);
        in_row_blocks(x, context, rows, |x, c| self.predict_block(x, t, c, ctx))
    }

    /// [`Self::predict`] for exactly [`ROW_BLOCK`] rows with `ctx` context values each.
    fn predict_block(&self, x: &[f32], t: usize, context: &[f32], ctx: usize) -> Vec<f32> {
        let (width, rows) = (self.output.outputs(), ROW_BLOCK);
        // [x, sin(t f), cos(t f), context], as MlpDenoiser::predict concatenates them.
        let mut input = Vec::with_capacity(rows * self.input.inputs());
        let args: Vec<f32> = self.freqs.iter().map(|f| t as f32 * f).collect();
        for r in 0..rows {
            input.extend_from_slice(&x[r * width..(r + 1) * width]);
            input.extend(args.iter().map(|a| a.sin()));
            input.extend(args.iter().map(|a| a.cos()));
            input.extend_from_slice(&context[r * ctx..(r + 1) * ctx]);
        }
        let mut h = self.input.forward(&input, rows);
        simd_mish::mish_in_place(self.arch, &mut h);
        for layer in &self.hidden {
            let y = layer.forward(&h, rows);
            simd_mish::add_mish(self.arch, &mut h, &y);
        }
        let mut out = self.output.forward(&h, rows);
        if let Some(skip) = &self.skip {
            let y = skip.forward(&x[..rows * width], rows);
            out.iter_mut().zip(y).for_each(|(o, y)| *o += y);
        }
        out
    }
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
    fn a_rows_prediction_does_not_depend_on_the_rows_beside_it() {
        let (width, context_dim) = (37, 3);
        let config = MlpConfig {
            hidden: 64,
            layers: 2,
            time_embedding: 16,
            linear_skip: true,
        };
        let vars = VarMap::new();
        let vb = VarBuilder::from_varmap(&vars, DType::F32, &Device::Cpu);
        let net = MlpDenoiser::new(&config, width, context_dim, vb).unwrap();
        let packed = PackedMlp::new(&net).unwrap();
        let rows = 2 * ROW_BLOCK + 3;
        let x: Vec<f32> = (0..rows * width).map(|i| (i as f32 * 0.37).sin()).collect();
        let ctx: Vec<f32> = (0..rows * (context_dim + 1))
            .map(|i| (i as f32 * 0.11).cos())
            .collect();
        let all = packed.predict(&x, 9, &ctx, rows);
        // Shares of 1, 5, 6 and 16 rows, as a thread split cuts them: equal to the bit.
        for share in [1, 5, 6, ROW_BLOCK] {
            let mut parts = Vec::new();
            for start in (0..rows).step_by(share) {
                let n = share.min(rows - start);
                let c = context_dim + 1;
                parts.extend(packed.predict(
                    &x[start * width..(start + n) * width],
                    9,
                    &ctx[start * c..(start + n) * c],
                    n,
                ));
            }
            assert_eq!(parts, all, "shares of {share} rows");
        }
    }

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
}
