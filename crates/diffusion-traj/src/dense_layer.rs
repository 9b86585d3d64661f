//! [`DenseLayer`]: one f32 linear layer, y = x W^T + b, on faer's matmul, for the packed
//! samplers (`packed_mlp.rs`, `packed_unet.rs`).
//!
//! The product runs on one thread: sampling is already spread over the cores by a campaign's
//! trials, and at these sizes a second thread gains little (the `matmul` bench).

use candle_nn::Linear;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use pulp::{Arch, Simd, WithSimd};

use crate::error::Result;

/// Trajectories the packed samplers compute together. A batch runs in blocks of this many,
/// the last padded with zero trajectories, so that a trajectory's prediction does not depend
/// on how many are computed with it: faer's product takes another path, with another
/// rounding, for another row count, and a sampler's thread split (`SampleRequest::threads`)
/// must give the same samples to the bit. 16 is the planner's candidate count, which then
/// runs as one block.
pub(crate) const ROW_BLOCK: usize = 16;

/// `predict` over the `rows` trajectories of `x` (`width` values each) and `context` (the
/// same number of values each), in blocks of exactly [`ROW_BLOCK`], the last padded with
/// zeros; `predict` returns `width` values per trajectory of its block. The outputs in order.
pub(crate) fn in_row_blocks(
    x: &[f32],
    context: &[f32],
    rows: usize,
    predict: impl Fn(&[f32], &[f32]) -> Vec<f32>,
) -> Vec<f32> {
    let rows_max = rows.max(1);
    let (width, ctx) = (x.len() / rows_max, context.len() / rows_max);
    let mut out = Vec::with_capacity(rows * width);
    for start in (0..rows).step_by(ROW_BLOCK) {
        let n = ROW_BLOCK.min(rows - start);
        let mut xb = x[start * width..(start + n) * width].to_vec();
        let mut cb = context[start * ctx..(start + n) * ctx].to_vec();
        xb.resize(ROW_BLOCK * width, 0.0);
        cb.resize(ROW_BLOCK * ctx, 0.0);
        out.extend_from_slice(&predict(&xb, &cb)[..n * width]);
    }
    out
}

/// One linear layer, y = x W^T + b, with W^T (inputs x outputs) held for faer.
#[derive(Debug)]
pub(crate) struct DenseLayer {
    wt: Mat<f32>,
    bias: Vec<f32>,
    arch: Arch,
}

impl DenseLayer {
    /// From a weight of `outputs` x `inputs` values (row-major, candle's layout) and a bias.
    pub(crate) fn new(w: &[f32], outputs: usize, inputs: usize, bias: Vec<f32>) -> Self {
        Self {
            wt: Mat::from_fn(inputs, outputs, |k, o| w[o * inputs + k]),
            bias,
            arch: Arch::new(),
        }
    }

    /// A copy of a candle layer's weight and bias (a zero bias if it has none).
    pub(crate) fn from_candle(layer: &Linear) -> Result<Self> {
        let w = layer.weight().to_vec2::<f32>()?;
        let outputs = w.len();
        let inputs = w.first().map_or(0, Vec::len);
        let bias = match layer.bias() {
            Some(b) => b.to_vec1::<f32>()?,
            None => vec![0.0; outputs],
        };
        Ok(Self::new(&w.concat(), outputs, inputs, bias))
    }

    /// Inputs per row.
    pub(crate) fn inputs(&self) -> usize {
        self.wt.nrows()
    }

    /// Outputs per row.
    pub(crate) fn outputs(&self) -> usize {
        self.wt.ncols()
    }

    /// x W^T + b for `rows` rows of `x` (row-major, rows x inputs, as the caller builds it),
    /// as rows x outputs, row-major.
    pub(crate) fn forward(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let (inputs, outputs) = (self.wt.nrows(), self.wt.ncols());
        let mut out = vec![0.0; rows * outputs];
        matmul(
            MatMut::from_row_major_slice_mut(&mut out, rows, outputs),
            Accum::Replace,
            MatRef::from_row_major_slice(x, rows, inputs),
            self.wt.as_ref(),
            1.0,
            Par::Seq,
        );
        // The bias is added by a function compiled for the CPU's SIMD (pulp), which also
        // leaves the vector registers' upper halves clean on return: faer's kernels leave them
        // in use, and then every scalar float instruction after them (the Mish and norm loops
        // of a sampler) ran many times slower (measured in the `matmul` bench; docs/RESULTS.md).
        self.arch.dispatch(AddBias {
            out: &mut out,
            bias: &self.bias,
        });
        out
    }
}

/// Adds `bias` to every row of `out`.
struct AddBias<'a> {
    out: &'a mut [f32],
    bias: &'a [f32],
}

impl WithSimd for AddBias<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let (bias_head, bias_tail) = S::as_simd_f32s(self.bias);
        for row in self.out.chunks_exact_mut(self.bias.len()) {
            let (head, tail) = S::as_mut_simd_f32s(row);
            for (v, b) in head.iter_mut().zip(bias_head) {
                *v = simd.add_f32s(*v, *b);
            }
            for (v, b) in tail.iter_mut().zip(bias_tail) {
                *v += b;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_is_x_w_transposed_plus_b() {
        // Outputs not a whole SIMD vector, one row and many.
        for (outputs, inputs, rows) in [(37, 11, 1), (5, 3, 6), (32, 96, 256)] {
            let w: Vec<f32> = (0..outputs * inputs)
                .map(|i| (i as f32 * 0.7).sin())
                .collect();
            let b: Vec<f32> = (0..outputs).map(|o| o as f32 * 0.01).collect();
            let layer = DenseLayer::new(&w, outputs, inputs, b.clone());
            assert_eq!((layer.inputs(), layer.outputs()), (inputs, outputs));
            let x: Vec<f32> = (0..rows * inputs).map(|i| (i as f32 * 0.3).cos()).collect();
            let y = layer.forward(&x, rows);
            for r in 0..rows {
                for o in 0..outputs {
                    let want: f32 = b[o]
                        + (0..inputs)
                            .map(|k| x[r * inputs + k] * w[o * inputs + k])
                            .sum::<f32>();
                    let got = y[r * outputs + o];
                    assert!(
                        (got - want).abs() < 1e-4,
                        "row {r}, output {o}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
