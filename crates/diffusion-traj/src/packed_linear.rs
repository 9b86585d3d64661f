//! [`PackedLinear`]: one f32 linear layer, y = x W^T + b, packed for a CPU's SIMD width.
//!
//! The weights are copied once into panels (W^T, transposed and zero-padded to whole SIMD
//! vectors) and the product runs as register-blocked multiply-adds, four rows at a time, with
//! runtime-dispatched SIMD (pulp: AVX2 + FMA where the CPU has them). It serves the MLP
//! sampler (`packed_mlp.rs`), whose layers are 16 to 32 rows by a few hundred inputs and
//! outputs. The `matmul` bench measures it against faer's matmul on the same weights.

use candle_nn::Linear;
use pulp::{Arch, Simd, WithSimd};

use crate::error::{DiffusionError, Result};

/// Rows (trajectories) computed together: each panel of weights is loaded once per block.
const ROWS: usize = 4;

/// One linear layer, y = x W^T + b, with W^T cut into panels of two SIMD vectors of output
/// columns: `panels[p][k][j]` is the weight from input k to output `p * panel + j` (0 past
/// `outputs`).
#[derive(Debug, Clone)]
pub struct PackedLinear {
    arch: Arch,
    inputs: usize,
    outputs: usize,
    panel: usize,
    panels: Vec<f32>,
    bias: Vec<f32>,
}

impl PackedLinear {
    /// Packs `weights` (row-major, `outputs` x `inputs`: row o holds the weights into output
    /// o, as in `candle_nn::Linear` and PyTorch) and `bias` (`outputs` values). `Err` when the
    /// lengths do not match the shape, the shape is empty, or a value is not finite.
    pub fn from_row_major(
        weights: &[f32],
        outputs: usize,
        inputs: usize,
        bias: &[f32],
    ) -> Result<Self> {
        if outputs == 0 || inputs == 0 || weights.len() != outputs * inputs || bias.len() != outputs
        {
            return Err(DiffusionError::Data(format!(
                "a linear layer of {outputs} x {inputs} needs {} weights and {outputs} biases, got {} and {}",
                outputs * inputs,
                weights.len(),
                bias.len()
            )));
        }
        if weights.iter().chain(bias).any(|v| !v.is_finite()) {
            return Err(DiffusionError::Data(
                "a linear layer's weights or biases are not finite".into(),
            ));
        }
        let arch = Arch::new();
        // Two vectors per panel: with four rows, eight accumulators per block.
        let panel = 2 * arch.dispatch(Lanes);
        let count = outputs.div_ceil(panel);
        let mut panels = vec![0.0; count * inputs * panel];
        for (o, row) in weights.chunks_exact(inputs).enumerate() {
            let (p, j) = (o / panel, o % panel);
            for (k, v) in row.iter().enumerate() {
                panels[(p * inputs + k) * panel + j] = *v;
            }
        }
        Ok(Self {
            arch,
            inputs,
            outputs,
            panel,
            panels,
            bias: bias.to_vec(),
        })
    }

    /// Packs a candle layer (its weight and bias, or a zero bias).
    pub(crate) fn from_candle(layer: &Linear) -> Result<Self> {
        let w = layer.weight().to_vec2::<f32>()?;
        let outputs = w.len();
        let inputs = w.first().map_or(0, Vec::len);
        let bias = match layer.bias() {
            Some(b) => b.to_vec1::<f32>()?,
            None => vec![0.0; outputs],
        };
        let flat: Vec<f32> = w.concat();
        Self::from_row_major(&flat, outputs, inputs, &bias)
    }

    /// Inputs per row.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// Outputs per row.
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// y = x W^T + b for `rows` rows of `x` (row-major, `rows` x `inputs`), as `rows` x
    /// `outputs`. `Err` when `x` does not hold `rows` x `inputs` values.
    pub fn forward(&self, x: &[f32], rows: usize) -> Result<Vec<f32>> {
        if x.len() != rows * self.inputs {
            return Err(DiffusionError::Data(format!(
                "{rows} rows of {} inputs need {} values, got {}",
                self.inputs,
                rows * self.inputs,
                x.len()
            )));
        }
        Ok(self.forward_unchecked(x, rows))
    }

    /// [`PackedLinear::forward`] for callers that built `x` to the layer's shape.
    pub(crate) fn forward_unchecked(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let mut out = vec![0.0; rows * self.outputs];
        self.arch.dispatch(Product {
            layer: self,
            x,
            rows,
            out: &mut out,
        });
        out
    }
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

    #[test]
    fn forward_is_x_w_transposed_plus_b() {
        // Outputs not a whole panel, and row counts with a partial block of four.
        let (outputs, inputs) = (37, 11);
        let w: Vec<f32> = (0..outputs * inputs)
            .map(|i| (i as f32 * 0.7).sin())
            .collect();
        let b: Vec<f32> = (0..outputs).map(|o| o as f32 * 0.01).collect();
        let layer = PackedLinear::from_row_major(&w, outputs, inputs, &b).unwrap();
        for rows in [1, 4, 6] {
            let x: Vec<f32> = (0..rows * inputs).map(|i| (i as f32 * 0.3).cos()).collect();
            let y = layer.forward(&x, rows).unwrap();
            for r in 0..rows {
                for o in 0..outputs {
                    let want: f32 = b[o]
                        + (0..inputs)
                            .map(|k| x[r * inputs + k] * w[o * inputs + k])
                            .sum::<f32>();
                    assert!(
                        (y[r * outputs + o] - want).abs() < 1e-5,
                        "row {r}, output {o}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_shapes_and_values_are_errors() {
        let w = vec![0.5; 6];
        assert!(PackedLinear::from_row_major(&w, 2, 4, &[0.0; 2]).is_err());
        assert!(PackedLinear::from_row_major(&w, 2, 3, &[0.0; 3]).is_err());
        assert!(PackedLinear::from_row_major(&w, 0, 3, &[]).is_err());
        let mut bad = w.clone();
        bad[1] = f32::NAN;
        assert!(PackedLinear::from_row_major(&bad, 2, 3, &[0.0; 2]).is_err());
        let layer = PackedLinear::from_row_major(&w, 2, 3, &[0.0; 2]).unwrap();
        assert!(layer.forward(&[1.0; 5], 2).is_err());
        assert_eq!(layer.forward(&[1.0; 6], 2).unwrap(), vec![1.5; 4]);
    }
}
