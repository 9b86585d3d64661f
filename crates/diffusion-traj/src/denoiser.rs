//! The [`Denoiser`] trait and the MLP denoiser.

use candle_core::{DType, Device, Tensor, D};
use candle_nn::{linear, Linear, Module, VarBuilder};
use serde::{Deserialize, Serialize};

/// Predicts the noise epsilon in a noisy, normalised trajectory.
///
/// `x`: (batch, horizon * dim); `t`: (batch,) diffusion steps as f32; `context`:
/// (batch, context_dim + 1), the last column 1 where the context is given and 0 where it is
/// dropped (classifier-free guidance). Returns (batch, horizon * dim). Implement it to bring
/// your own network; its weights must live in the `VarBuilder` the model hands it.
pub trait Denoiser {
    /// The predicted noise.
    fn predict(&self, x: &Tensor, t: &Tensor, context: &Tensor) -> candle_core::Result<Tensor>;
}

/// Sizes of the MLP denoiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MlpConfig {
    /// Hidden width (default 256).
    pub hidden: usize,
    /// Hidden layers (default 3).
    pub layers: usize,
    /// Sinusoidal step-embedding size (default 64).
    pub time_embedding: usize,
    /// Add a linear map of the noisy trajectory, width x width and zero at the start, to the
    /// output (default false). At low noise the noise is what the trajectory holds beyond the
    /// data's span, which a network narrower than the trajectory cannot pass through its
    /// hidden layers; this map can (a projection off that span). Costs one width x width
    /// product per call.
    pub linear_skip: bool,
}

impl Default for MlpConfig {
    fn default() -> Self {
        Self {
            hidden: 256,
            layers: 3,
            time_embedding: 64,
            linear_skip: false,
        }
    }
}

/// An MLP over [flattened trajectory, sinusoidal step embedding, context with its flag], Mish
/// activations, with residual hidden layers: the fast default denoiser.
#[derive(Debug)]
pub struct MlpDenoiser {
    input: Linear,
    hidden: Vec<Linear>,
    output: Linear,
    skip: Option<Linear>,
    time_embedding: usize,
}

/// x tanh(softplus(x)).
pub(crate) fn mish(x: &Tensor) -> candle_core::Result<Tensor> {
    x * x.exp()?.affine(1.0, 1.0)?.log()?.tanh()?
}

/// The sinusoidal embedding of step t: sin and cos of t / 10000^(2i / size).
pub(crate) fn sinusoidal(t: &Tensor, size: usize, device: &Device) -> candle_core::Result<Tensor> {
    let freqs = sinusoidal_frequencies(size);
    let half = freqs.len();
    let freqs = Tensor::from_vec(freqs, (1, half), device)?;
    let args = t.unsqueeze(1)?.broadcast_mul(&freqs)?;
    Tensor::cat(&[args.sin()?, args.cos()?], D::Minus1)
}

/// The frequencies 1 / 10000^(2i / size), i < size / 2, of [`sinusoidal`].
pub(crate) fn sinusoidal_frequencies(size: usize) -> Vec<f32> {
    let half = size / 2;
    (0..half)
        .map(|i| (-(10000f32.ln()) * i as f32 / half as f32).exp())
        .collect()
}

impl MlpDenoiser {
    /// The input layer, the residual hidden layers, the output layer, the linear skip and the
    /// step-embedding size (for the packed sampling copy).
    pub(crate) fn layers(&self) -> (&Linear, &[Linear], &Linear, Option<&Linear>, usize) {
        (
            &self.input,
            &self.hidden,
            &self.output,
            self.skip.as_ref(),
            self.time_embedding,
        )
    }

    /// Builds the layers under `vb` for trajectories of `width` values and contexts of
    /// `context_dim` values.
    pub fn new(
        config: &MlpConfig,
        width: usize,
        context_dim: usize,
        vb: VarBuilder<'_>,
    ) -> candle_core::Result<Self> {
        let inputs = width + config.time_embedding + context_dim + 1;
        let input = linear(inputs, config.hidden, vb.pp("input"))?;
        let hidden = (0..config.layers)
            .map(|i| linear(config.hidden, config.hidden, vb.pp(format!("hidden{i}"))))
            .collect::<candle_core::Result<_>>()?;
        let output = linear(config.hidden, width, vb.pp("output"))?;
        let skip = if config.linear_skip {
            let weight = vb.pp("skip").get_with_hints(
                (width, width),
                "weight",
                candle_nn::Init::Const(0.0),
            )?;
            Some(Linear::new(weight, None))
        } else {
            None
        };
        Ok(Self {
            input,
            hidden,
            output,
            skip,
            time_embedding: config.time_embedding,
        })
    }
}

impl Denoiser for MlpDenoiser {
    fn predict(&self, x: &Tensor, t: &Tensor, context: &Tensor) -> candle_core::Result<Tensor> {
        let emb = sinusoidal(t, self.time_embedding, x.device())?;
        let input = Tensor::cat(&[x, &emb, context], D::Minus1)?.to_dtype(DType::F32)?;
        let mut h = mish(&self.input.forward(&input)?)?;
        for layer in &self.hidden {
            h = (&h + mish(&layer.forward(&h)?)?)?;
        }
        let out = self.output.forward(&h)?;
        match &self.skip {
            Some(skip) => out + skip.forward(&x.to_dtype(DType::F32)?)?,
            None => Ok(out),
        }
    }
}

/// Helpers for the tests that check a packed sampler against candle's forward.
#[cfg(test)]
pub(crate) mod test_support {
    #![allow(clippy::unwrap_used)]
    use super::Denoiser;
    use candle_core::{Device, Tensor};

    /// `net`'s candle forward on `rows` rows of `x` and `context` at step `t`, flattened.
    pub(crate) fn candle_predict(
        net: &impl Denoiser,
        x: &[f32],
        t: usize,
        context: &[f32],
        rows: usize,
    ) -> Vec<f32> {
        let dev = Device::Cpu;
        net.predict(
            &Tensor::from_slice(x, (rows, x.len() / rows), &dev).unwrap(),
            &Tensor::from_vec(vec![t as f32; rows], rows, &dev).unwrap(),
            &Tensor::from_slice(context, (rows, context.len() / rows), &dev).unwrap(),
        )
        .unwrap()
        .flatten_all()
        .unwrap()
        .to_vec1::<f32>()
        .unwrap()
    }

    /// The largest |got - want| / (1 + |want|); the two must have the same length.
    pub(crate) fn worst_relative(got: &[f32], want: &[f32]) -> f32 {
        assert_eq!(got.len(), want.len());
        got.iter()
            .zip(want)
            .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
            .fold(0.0f32, f32::max)
    }
}
