//! A 1-D temporal U-Net denoiser, the reference's design (Janner et al.'s Diffuser, Chi et
//! al.'s `ConditionalUnet1D`) at a width that fits a CPU: the trajectory is a sequence of
//! `horizon` steps with `dim` channels; residual blocks of two kernel-3 convolutions with
//! group norm and Mish, conditioned by FiLM (a per-channel scale and bias from the step
//! embedding and the context); widths d, 2d, 4d with a stride-2 downsampling between levels
//! and upsampling back, skip connections across. The reference upsamples by a transposed
//! convolution; candle 0.11 has no gradient for it, so here it is nearest-neighbour doubling
//! then a kernel-3 convolution (the "resize-convolution", which also avoids checkerboard
//! artefacts). The convolutions are `TimeConv`s, not candle's `conv1d`, whose kernel
//! gradient is wrong for batches (see `time_conv.rs`). Training runs this candle network;
//! sampling runs a packed copy of its EMA weights outside candle (`packed_unet.rs`), which
//! computes the same forward to float rounding.

use candle_core::{DType, Module, Tensor, D};
use candle_nn::{group_norm, linear, GroupNorm, Linear, VarBuilder};
use serde::{Deserialize, Serialize};

use crate::denoiser::{mish, sinusoidal, Denoiser};
use crate::time_conv::TimeConv;

/// Sizes of the U-Net denoiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct UNetConfig {
    /// Channels of the first level, d; the levels have d, 2d, 4d (default 32).
    pub base_width: usize,
    /// Groups of each group norm; must divide d (default 8).
    pub groups: usize,
    /// Sinusoidal step-embedding size (default 64).
    pub time_embedding: usize,
}

impl Default for UNetConfig {
    fn default() -> Self {
        Self {
            base_width: 32,
            groups: 8,
            time_embedding: 64,
        }
    }
}

/// Levels of the U-Net (widths d, 2d, 4d), so the padded horizon is a multiple of 4.
pub(crate) const LEVELS: usize = 3;

/// TimeConv (kernel 3, same length) -> group norm -> Mish.
#[derive(Debug)]
struct ConvBlock {
    conv: TimeConv,
    norm: GroupNorm,
}

impl ConvBlock {
    fn new(
        c_in: usize,
        c_out: usize,
        groups: usize,
        vb: VarBuilder<'_>,
    ) -> candle_core::Result<Self> {
        Ok(Self {
            conv: TimeConv::new(c_in, c_out, 3, 1, vb.pp("conv"))?,
            norm: group_norm(groups, c_out, 1e-5, vb.pp("norm"))?,
        })
    }

    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        mish(&self.norm.forward(&self.conv.forward(x)?)?)
    }
}

/// Two conv blocks with FiLM between them and a residual connection (1x1 conv when the
/// width changes).
#[derive(Debug)]
struct ResidualBlock {
    first: ConvBlock,
    second: ConvBlock,
    film: Linear,
    skip: Option<TimeConv>,
    c_out: usize,
}

impl ResidualBlock {
    fn new(
        c_in: usize,
        c_out: usize,
        cond: usize,
        groups: usize,
        vb: VarBuilder<'_>,
    ) -> candle_core::Result<Self> {
        let skip = (c_in != c_out)
            .then(|| TimeConv::new(c_in, c_out, 1, 1, vb.pp("skip")))
            .transpose()?;
        Ok(Self {
            first: ConvBlock::new(c_in, c_out, groups, vb.pp("first"))?,
            second: ConvBlock::new(c_out, c_out, groups, vb.pp("second"))?,
            film: linear(cond, 2 * c_out, vb.pp("film"))?,
            skip,
            c_out,
        })
    }

    /// x: (batch, c_in, length); cond: (batch, cond).
    fn forward(&self, x: &Tensor, cond: &Tensor) -> candle_core::Result<Tensor> {
        let h = self.first.forward(x)?;
        // FiLM: per-channel scale and bias, broadcast over time.
        let film = self.film.forward(&mish(cond)?)?.unsqueeze(2)?;
        let scale = film.narrow(1, 0, self.c_out)?;
        let bias = film.narrow(1, self.c_out, self.c_out)?;
        let h = (h.broadcast_mul(&scale)? + bias.broadcast_as(h.shape())?)?;
        let h = self.second.forward(&h)?;
        let residual = match &self.skip {
            Some(conv) => conv.forward(x)?,
            None => x.clone(),
        };
        h + residual
    }
}

#[derive(Debug)]
struct DownLevel {
    blocks: [ResidualBlock; 2],
    down: Option<TimeConv>,
}

#[derive(Debug)]
struct UpLevel {
    blocks: [ResidualBlock; 2],
    /// The convolution after the nearest-neighbour doubling.
    up: TimeConv,
}

/// `horizon` padded to a multiple of 2^(levels - 1), the length the U-Net runs at.
pub(crate) fn padded_horizon(horizon: usize) -> usize {
    let m = 1 << (LEVELS - 1);
    horizon.div_ceil(m) * m
}

/// (batch, channels, length) -> (batch, channels, 2 length), each step repeated.
fn double_in_time(h: &Tensor) -> candle_core::Result<Tensor> {
    let (b, c, l) = h.dims3()?;
    h.unsqueeze(3)?
        .broadcast_as((b, c, l, 2))?
        .reshape((b, c, 2 * l))
}

/// The temporal U-Net over (batch, horizon * dim) trajectories.
#[derive(Debug)]
pub struct UNetDenoiser {
    time_in: Linear,
    time_out: Linear,
    down: Vec<DownLevel>,
    mid: [ResidualBlock; 2],
    up: Vec<UpLevel>,
    final_block: ConvBlock,
    final_conv: TimeConv,
    horizon: usize,
    dim: usize,
    time_embedding: usize,
}

impl UNetDenoiser {
    /// Builds the layers under `vb` for trajectories of `horizon` steps of `dim` values and
    /// contexts of `context_dim` values. `Err` if the group count does not divide the width.
    pub fn new(
        config: &UNetConfig,
        horizon: usize,
        dim: usize,
        context_dim: usize,
        vb: VarBuilder<'_>,
    ) -> candle_core::Result<Self> {
        let d = config.base_width;
        let g = config.groups;
        if g == 0 || !d.is_multiple_of(g) || config.time_embedding < 2 {
            return Err(candle_core::Error::Msg(format!(
                "U-Net: groups ({g}) must divide the base width ({d}), and the step embedding \
                 ({}) must be at least 2",
                config.time_embedding
            )));
        }
        let widths: [usize; LEVELS] = [d, 2 * d, 4 * d];
        let t_dim = config.time_embedding;
        let cond = t_dim + context_dim + 1;
        let time_in = linear(t_dim, 4 * t_dim, vb.pp("time_in"))?;
        let time_out = linear(4 * t_dim, t_dim, vb.pp("time_out"))?;
        let mut down = Vec::with_capacity(LEVELS);
        let mut c_in = dim;
        for (level, &w) in widths.iter().enumerate() {
            let vb = vb.pp(format!("down{level}"));
            let last = level + 1 == LEVELS;
            down.push(DownLevel {
                blocks: [
                    ResidualBlock::new(c_in, w, cond, g, vb.pp("block0"))?,
                    ResidualBlock::new(w, w, cond, g, vb.pp("block1"))?,
                ],
                down: (!last)
                    .then(|| TimeConv::new(w, w, 3, 2, vb.pp("down")))
                    .transpose()?,
            });
            c_in = w;
        }
        let top = widths[LEVELS - 1];
        let mid = [
            ResidualBlock::new(top, top, cond, g, vb.pp("mid0"))?,
            ResidualBlock::new(top, top, cond, g, vb.pp("mid1"))?,
        ];
        // Up: from the top level's width back to d, each level taking its skip connection.
        let mut up = Vec::with_capacity(LEVELS - 1);
        for level in (1..LEVELS).rev() {
            let vb = vb.pp(format!("up{level}"));
            let (w_here, w_below) = (widths[level], widths[level - 1]);
            up.push(UpLevel {
                blocks: [
                    ResidualBlock::new(2 * w_here, w_below, cond, g, vb.pp("block0"))?,
                    ResidualBlock::new(w_below, w_below, cond, g, vb.pp("block1"))?,
                ],
                up: TimeConv::new(w_below, w_below, 3, 1, vb.pp("up"))?,
            });
        }
        Ok(Self {
            time_in,
            time_out,
            down,
            mid,
            up,
            final_block: ConvBlock::new(d, d, g, vb.pp("final_block"))?,
            final_conv: TimeConv::new(d, dim, 1, 1, vb.pp("final_conv"))?,
            horizon,
            dim,
            time_embedding: t_dim,
        })
    }
}

impl Denoiser for UNetDenoiser {
    fn predict(&self, x: &Tensor, t: &Tensor, context: &Tensor) -> candle_core::Result<Tensor> {
        let b = x.dim(0)?;
        let emb = sinusoidal(t, self.time_embedding, x.device())?;
        let emb = self
            .time_out
            .forward(&mish(&self.time_in.forward(&emb)?)?)?;
        let cond = Tensor::cat(&[&emb, &context.to_dtype(DType::F32)?], D::Minus1)?;
        // (batch, horizon * dim) -> (batch, dim, horizon), zero-padded in time.
        let mut h = x
            .to_dtype(DType::F32)?
            .reshape((b, self.horizon, self.dim))?
            .transpose(1, 2)?;
        let pad = padded_horizon(self.horizon) - self.horizon;
        if pad > 0 {
            h = h.pad_with_zeros(2, 0, pad)?;
        }
        let h = h.contiguous()?;
        let mut skips = Vec::with_capacity(LEVELS);
        let mut h = h;
        for level in &self.down {
            h = level.blocks[0].forward(&h, &cond)?;
            h = level.blocks[1].forward(&h, &cond)?;
            skips.push(h.clone());
            if let Some(down) = &level.down {
                h = down.forward(&h)?;
            }
        }
        for block in &self.mid {
            h = block.forward(&h, &cond)?;
        }
        // The top level's skip pairs with the mid output; then each upsampled level with its
        // own.
        for level in &self.up {
            let skip = skips
                .pop()
                .ok_or_else(|| candle_core::Error::Msg("U-Net: skip missing".into()))?;
            h = Tensor::cat(&[&h, &skip], 1)?;
            h = level.blocks[0].forward(&h, &cond)?;
            h = level.blocks[1].forward(&h, &cond)?;
            h = level.up.forward(&double_in_time(&h)?)?;
        }
        let h = self.final_conv.forward(&self.final_block.forward(&h)?)?;
        h.narrow(2, 0, self.horizon)?
            .transpose(1, 2)?
            .contiguous()?
            .reshape((b, self.horizon * self.dim))
    }
}
