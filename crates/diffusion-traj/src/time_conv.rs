//! A 1-D convolution over time as unfold + matmul ("im2col"), for the U-Net.
//!
//! candle 0.11.1's own `conv1d` computes a wrong kernel gradient for batches of more than one
//! (checked against central differences: errors of the order of the gradient itself at batch
//! 2, exact at batch 1), so a U-Net built on it does not train. Unfolding the kernel's
//! shifts into channels and multiplying by the weight matrix uses only ops whose gradients
//! are right (pad, narrow, cat, reshape, matmul); `tests/unet.rs` checks this one's gradient.

use candle_core::{Module, Tensor};
use candle_nn::{Init, VarBuilder};

/// A convolution over the last axis of (batch, c_in, length): odd kernel `k`, zero padding
/// k / 2 ("same"), stride 1 or 2 (length halved; it must be even).
#[derive(Debug)]
pub(crate) struct TimeConv {
    /// (c_out, k * c_in): column j * c_in + c is tap j of input channel c.
    weight: Tensor,
    bias: Tensor,
    k: usize,
    stride: usize,
}

impl TimeConv {
    pub fn new(
        c_in: usize,
        c_out: usize,
        k: usize,
        stride: usize,
        vb: VarBuilder<'_>,
    ) -> candle_core::Result<Self> {
        if k.is_multiple_of(2) || !(stride == 1 || stride == 2) {
            return Err(candle_core::Error::Msg(format!(
                "time convolution: kernel {k} must be odd and stride {stride} 1 or 2"
            )));
        }
        let fan_in = (k * c_in) as f64;
        let weight = vb.get_with_hints(
            (c_out, k * c_in),
            "weight",
            Init::Randn {
                mean: 0.0,
                stdev: (2.0 / fan_in).sqrt(),
            },
        )?;
        let bound = 1.0 / fan_in.sqrt();
        let bias = vb.get_with_hints(
            c_out,
            "bias",
            Init::Uniform {
                lo: -bound,
                up: bound,
            },
        )?;
        Ok(Self {
            weight,
            bias,
            k,
            stride,
        })
    }
}

impl Module for TimeConv {
    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        let (b, c, l) = x.dims3()?;
        let half = self.k / 2;
        let padded = if half > 0 {
            x.pad_with_zeros(2, half, half)?
        } else {
            x.clone()
        };
        let taps: Vec<Tensor> = (0..self.k)
            .map(|j| padded.narrow(2, j, l))
            .collect::<candle_core::Result<_>>()?;
        let mut cols = Tensor::cat(&taps, 1)?;
        let mut out_len = l;
        if self.stride == 2 {
            if l % 2 != 0 {
                return Err(candle_core::Error::Msg(format!(
                    "time convolution: stride 2 needs an even length, got {l}"
                )));
            }
            out_len = l / 2;
            cols = cols
                .reshape((b, self.k * c, out_len, 2))?
                .narrow(3, 0, 1)?
                .squeeze(3)?;
        }
        let rows = cols
            .transpose(1, 2)?
            .contiguous()?
            .reshape((b * out_len, self.k * c))?;
        let y = rows.matmul(&self.weight.t()?)?.broadcast_add(&self.bias)?;
        y.reshape((b, out_len, ()))?.transpose(1, 2)?.contiguous()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{DType, Device, Var};
    use candle_nn::VarMap;

    fn conv(k: usize, stride: usize, map: &VarMap) -> TimeConv {
        let vb = VarBuilder::from_varmap(map, DType::F32, &Device::Cpu);
        TimeConv::new(3, 4, k, stride, vb).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Same values as candle's conv1d (whose forward is right), with the weight laid out as
    /// (c_out, c_in, k).
    #[test]
    fn forward_matches_candle_conv1d() -> candle_core::Result<()> {
        let x = Tensor::randn(0f32, 1.0, (2, 3, 8), &Device::Cpu)?;
        for (k, stride) in [(3, 1), (3, 2), (1, 1)] {
            let map = VarMap::new();
            let c = conv(k, stride, &map);
            let kernel = c.weight.reshape((4, k, 3))?.transpose(1, 2)?.contiguous()?;
            let want = x
                .conv1d(&kernel, k / 2, stride, 1, 1)?
                .broadcast_add(&c.bias.reshape((1, 4, 1))?)?;
            let got = c.forward(&x)?;
            let err = (got - want)?.abs()?.max_all()?.to_scalar::<f32>()?;
            assert!(err < 1e-5, "k {k} stride {stride}: {err}");
        }
        Ok(())
    }

    /// The weight gradient at batch 2 against central differences.
    #[test]
    fn weight_gradient_matches_central_differences() -> candle_core::Result<()> {
        let x = Tensor::randn(0f32, 1.0, (2, 3, 8), &Device::Cpu)?;
        for stride in [1, 2] {
            let map = VarMap::new();
            let c = conv(3, stride, &map);
            let r = Tensor::randn(0f32, 1.0, c.forward(&x)?.shape(), &Device::Cpu)?;
            let loss =
                |c: &TimeConv| -> candle_core::Result<Tensor> { (c.forward(&x)? * &r)?.sum_all() };
            let grads = loss(&c)?.backward()?;
            let g = grads
                .get(&c.weight)
                .ok_or_else(|| candle_core::Error::Msg("no weight gradient".into()))?
                .flatten_all()?
                .to_vec1::<f32>()?;
            let w0 = c.weight.flatten_all()?.to_vec1::<f32>()?;
            let var = Var::from_tensor(&c.weight)?;
            let mut worst = 0f32;
            for k in 0..w0.len() {
                let at = |delta: f32| -> candle_core::Result<f32> {
                    let mut w = w0.clone();
                    w[k] += delta;
                    var.set(&Tensor::from_vec(w, c.weight.shape(), &Device::Cpu)?)?;
                    let moved = TimeConv {
                        weight: var.as_tensor().clone(),
                        bias: c.bias.clone(),
                        k: 3,
                        stride,
                    };
                    loss(&moved)?.to_scalar::<f32>()
                };
                let fd = (at(1e-2)? - at(-1e-2)?) / 2e-2;
                worst = worst.max((fd - g[k]).abs());
            }
            assert!(
                worst < 2e-2,
                "stride {stride}: worst gradient error {worst}"
            );
        }
        Ok(())
    }
}
