//! The temporal U-Net's forward pass for sampling, outside candle.
//!
//! Through candle, one noise prediction of the U-Net is about a hundred small tensor
//! operations, each allocating its output and most of them copying a transposed or padded
//! view first; at a batch of 16 trajectories of 16 steps the arithmetic is the lesser part.
//! Here the EMA weights are copied once, the activations live as (batch x time) rows of
//! channels, and every convolution is one matrix product by faer over the unfolded kernel
//! taps ("im2col": row (b, t) holds x[b, t + j - k/2, c] at column j c_in + c, the layout
//! `TimeConv`'s weight already has). Group norm, FiLM and Mish are loops over those rows.
//! The result matches candle's forward to float rounding (tested against `UNetDenoiser`).

use std::collections::HashMap;

use candle_core::Var;
use candle_nn::VarMap;
use pulp::{Arch, Simd, WithSimd};

use crate::denoiser::sinusoidal_frequencies;
use crate::dense_layer::{in_row_blocks, DenseLayer as Dense, ROW_BLOCK};
use crate::error::{DiffusionError, Result};
use crate::simd_mish;
use crate::unet::{padded_horizon, UNetConfig, LEVELS};

/// Group norm's epsilon, as `UNetDenoiser` builds its norms.
const NORM_EPS: f32 = 1e-5;

/// Activations: `rows` = batch x `len` rows of `ch` channels, row-major.
#[derive(Debug, Clone)]
struct Act {
    data: Vec<f32>,
    batch: usize,
    len: usize,
    ch: usize,
}

/// A convolution over time: odd kernel `k`, zero padding k / 2, stride 1 or 2.
#[derive(Debug)]
struct Conv {
    dense: Dense,
    k: usize,
    stride: usize,
    c_in: usize,
}

impl Conv {
    fn forward(&self, x: &Act) -> Act {
        let len = x.len / self.stride;
        let rows = x.batch * len;
        let half = (self.k / 2) as isize;
        let data = if self.k == 1 && self.stride == 1 {
            self.dense.forward(&x.data, rows)
        } else {
            // im2col: row (b, t) holds the taps x[b, t stride + j - k/2] side by side.
            let width = self.k * self.c_in;
            let mut cols = vec![0.0; rows * width];
            for b in 0..x.batch {
                for t in 0..len {
                    let row = &mut cols[(b * len + t) * width..(b * len + t + 1) * width];
                    for j in 0..self.k {
                        let s = (t * self.stride) as isize + j as isize - half;
                        if s < 0 || s >= x.len as isize {
                            continue;
                        }
                        let src = (b * x.len + s as usize) * x.ch;
                        row[j * self.c_in..(j + 1) * self.c_in]
                            .copy_from_slice(&x.data[src..src + x.ch]);
                    }
                }
            }
            self.dense.forward(&cols, rows)
        };
        Act {
            data,
            batch: x.batch,
            len,
            ch: self.dense.outputs(),
        }
    }
}

/// Group norm over (channels of a group x time) per trajectory, then a per-channel affine.
#[derive(Debug)]
struct Norm {
    arch: Arch,
    groups: usize,
    weight: Vec<f32>,
    bias: Vec<f32>,
}

impl Norm {
    /// Normalises `x` in place and applies Mish to the result (the conv block's two steps
    /// after its convolution, in one pass over the rows).
    fn apply_then_mish(&self, x: &mut Act) {
        let (ch, per) = (x.ch, x.ch / self.groups);
        let n = (per * x.len) as f32;
        let mut sums = vec![0.0f32; ch];
        let mut mean = vec![0.0f32; ch];
        let mut scale = vec![0.0f32; ch];
        let mut shift = vec![0.0f32; ch];
        for block in x.data.chunks_exact_mut(x.len * ch) {
            // Per-channel sums over time, then per group: the mean, then the biased variance
            // about it (two passes, as candle's group norm computes them).
            channel_sums(block, ch, |v, _| v, &mut sums);
            for (g, chans) in mean.chunks_exact_mut(per).enumerate() {
                let m = sums[g * per..(g + 1) * per].iter().sum::<f32>() / n;
                chans.fill(m);
            }
            channel_sums(block, ch, |v, c| (v - mean[c]).powi(2), &mut sums);
            for g in 0..self.groups {
                let chans = g * per..(g + 1) * per;
                let var = sums[chans.clone()].iter().sum::<f32>() / n;
                let inv = 1.0 / (var + NORM_EPS).sqrt();
                for c in chans {
                    scale[c] = inv * self.weight[c];
                    shift[c] = self.bias[c] - mean[c] * scale[c];
                }
            }
            self.arch.dispatch(AffineMish {
                block,
                scale: &scale,
                shift: &shift,
            });
        }
    }
}

/// Each row of `block` (rows of `scale.len()` channels) becomes Mish(v scale + shift),
/// channel by channel.
struct AffineMish<'a> {
    block: &'a mut [f32],
    scale: &'a [f32],
    shift: &'a [f32],
}

impl WithSimd for AffineMish<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let (scale_head, scale_tail) = S::as_simd_f32s(self.scale);
        let (shift_head, shift_tail) = S::as_simd_f32s(self.shift);
        for row in self.block.chunks_exact_mut(self.scale.len()) {
            let (head, tail) = S::as_mut_simd_f32s(row);
            for ((v, s), o) in head.iter_mut().zip(scale_head).zip(shift_head) {
                *v = simd_mish::mish(simd, simd.mul_add_e_f32s(*v, *s, *o));
            }
            for ((v, s), o) in tail.iter_mut().zip(scale_tail).zip(shift_tail) {
                *v = simd_mish::mish_scalar(*v * s + o);
            }
        }
    }
}

/// `sums[c]` = the sum over the rows of `block` (rows of `ch` channels) of f(value, c).
fn channel_sums(block: &[f32], ch: usize, f: impl Fn(f32, usize) -> f32, sums: &mut [f32]) {
    sums.fill(0.0);
    for row in block.chunks_exact(ch) {
        for (c, (s, v)) in sums.iter_mut().zip(row).enumerate() {
            *s += f(*v, c);
        }
    }
}

/// Convolution -> group norm -> Mish.
#[derive(Debug)]
struct ConvBlock {
    conv: Conv,
    norm: Norm,
}

impl ConvBlock {
    fn forward(&self, x: &Act) -> Act {
        let mut h = self.conv.forward(x);
        self.norm.apply_then_mish(&mut h);
        h
    }
}

/// Two conv blocks with FiLM between them and a residual connection.
#[derive(Debug)]
struct Block {
    first: ConvBlock,
    second: ConvBlock,
    film: Dense,
    skip: Option<Conv>,
}

impl Block {
    /// `mish_cond`: Mish of the conditioning rows, one per trajectory.
    fn forward(&self, x: &Act, mish_cond: &[f32]) -> Act {
        let mut h = self.first.forward(x);
        let film = self.film.forward(mish_cond, x.batch);
        let c = h.ch;
        for b in 0..h.batch {
            let (scale, bias) = film[b * 2 * c..(b + 1) * 2 * c].split_at(c);
            for row in h.data[b * h.len * c..(b + 1) * h.len * c].chunks_exact_mut(c) {
                for ((v, s), o) in row.iter_mut().zip(scale).zip(bias) {
                    *v = *v * s + o;
                }
            }
        }
        let mut h = self.second.forward(&h);
        match &self.skip {
            Some(conv) => {
                let r = conv.forward(x);
                h.data.iter_mut().zip(&r.data).for_each(|(h, r)| *h += r);
            }
            None => h.data.iter_mut().zip(&x.data).for_each(|(h, r)| *h += r),
        }
        h
    }
}

#[derive(Debug)]
struct Down {
    blocks: [Block; 2],
    down: Option<Conv>,
}

#[derive(Debug)]
struct Up {
    blocks: [Block; 2],
    up: Conv,
}

/// The EMA U-Net of a model, packed for sampling.
#[derive(Debug)]
pub(crate) struct PackedUNet {
    time_in: Dense,
    time_out: Dense,
    down: Vec<Down>,
    mid: [Block; 2],
    up: Vec<Up>,
    final_block: ConvBlock,
    final_conv: Conv,
    freqs: Vec<f32>,
    horizon: usize,
    dim: usize,
}

/// The weights of a var map by name.
struct Weights(HashMap<String, Var>);

impl Weights {
    /// The values of `name` and its dims; `Err` naming it if it is missing.
    fn get(&self, name: &str) -> Result<(Vec<f32>, Vec<usize>)> {
        let var = self
            .0
            .get(name)
            .ok_or_else(|| DiffusionError::Config(format!("U-Net weight {name} is missing")))?;
        let t = var.as_tensor();
        Ok((t.flatten_all()?.to_vec1::<f32>()?, t.dims().to_vec()))
    }

    fn dense(&self, prefix: &str) -> Result<Dense> {
        let (w, dims) = self.get(&format!("{prefix}.weight"))?;
        let (b, _) = self.get(&format!("{prefix}.bias"))?;
        let &[outputs, inputs] = dims.as_slice() else {
            return Err(DiffusionError::Config(format!(
                "U-Net weight {prefix}.weight has dims {dims:?}, expected two"
            )));
        };
        if b.len() != outputs {
            return Err(DiffusionError::Config(format!(
                "U-Net bias {prefix}.bias has {} values for {outputs} outputs",
                b.len()
            )));
        }
        Ok(Dense::new(&w, outputs, inputs, b))
    }

    fn conv(&self, prefix: &str, k: usize, stride: usize) -> Result<Conv> {
        let dense = self.dense(prefix)?;
        let taps = dense.inputs();
        if !taps.is_multiple_of(k) {
            return Err(DiffusionError::Config(format!(
                "U-Net convolution {prefix} has {taps} inputs, not a multiple of its kernel {k}"
            )));
        }
        Ok(Conv {
            dense,
            k,
            stride,
            c_in: taps / k,
        })
    }

    fn norm(&self, prefix: &str, groups: usize) -> Result<Norm> {
        Ok(Norm {
            arch: Arch::new(),
            groups,
            weight: self.get(&format!("{prefix}.weight"))?.0,
            bias: self.get(&format!("{prefix}.bias"))?.0,
        })
    }

    fn conv_block(&self, prefix: &str, groups: usize) -> Result<ConvBlock> {
        Ok(ConvBlock {
            conv: self.conv(&format!("{prefix}.conv"), 3, 1)?,
            norm: self.norm(&format!("{prefix}.norm"), groups)?,
        })
    }

    fn block(&self, prefix: &str, groups: usize) -> Result<Block> {
        let skip = format!("{prefix}.skip.weight");
        Ok(Block {
            first: self.conv_block(&format!("{prefix}.first"), groups)?,
            second: self.conv_block(&format!("{prefix}.second"), groups)?,
            film: self.dense(&format!("{prefix}.film"))?,
            skip: self
                .0
                .contains_key(&skip)
                .then(|| self.conv(&format!("{prefix}.skip"), 1, 1))
                .transpose()?,
        })
    }

    fn pair(&self, a: &str, b: &str, groups: usize) -> Result<[Block; 2]> {
        Ok([self.block(a, groups)?, self.block(b, groups)?])
    }
}

impl PackedUNet {
    /// Copies the U-Net's weights from `vars` (the model's EMA var map), built by
    /// `UNetDenoiser::new` with `config` for trajectories of `horizon` steps of `dim` values.
    pub(crate) fn new(
        config: &UNetConfig,
        horizon: usize,
        dim: usize,
        vars: &VarMap,
    ) -> Result<Self> {
        let weights = Weights(
            vars.data()
                .lock()
                .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?
                .clone(),
        );
        let g = config.groups;
        let down = (0..LEVELS)
            .map(|level| {
                let p = format!("down{level}");
                Ok(Down {
                    blocks: weights.pair(&format!("{p}.block0"), &format!("{p}.block1"), g)?,
                    down: (level + 1 < LEVELS)
                        .then(|| weights.conv(&format!("{p}.down"), 3, 2))
                        .transpose()?,
                })
            })
            .collect::<Result<_>>()?;
        let up = (1..LEVELS)
            .rev()
            .map(|level| {
                let p = format!("up{level}");
                Ok(Up {
                    blocks: weights.pair(&format!("{p}.block0"), &format!("{p}.block1"), g)?,
                    up: weights.conv(&format!("{p}.up"), 3, 1)?,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            time_in: weights.dense("time_in")?,
            time_out: weights.dense("time_out")?,
            down,
            mid: weights.pair("mid0", "mid1", g)?,
            up,
            final_block: weights.conv_block("final_block", g)?,
            final_conv: weights.conv("final_conv", 1, 1)?,
            freqs: sinusoidal_frequencies(config.time_embedding),
            horizon,
            dim,
        })
    }

    /// The predicted noise for `rows` trajectories `x` (rows x horizon * dim, normalised) at
    /// step `t` with context rows `context` (rows x (context_dim + 1)), as in
    /// `UNetDenoiser::predict`; computed in blocks of [`ROW_BLOCK`] trajectories, so a
    /// trajectory's prediction is the same whatever trajectories are computed with it.
    pub(crate) fn predict(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        in_row_blocks(x, context, rows, |x, c| {
            self.predict_block(x, t, c, ROW_BLOCK)
        })
    }

    /// [`Self::predict`] for `rows` trajectories computed together.
    fn predict_block(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        let mish_cond = self.conditioning(t, context, rows);
        // (rows, horizon, dim) is already (batch x time) rows of channels; zero-pad in time.
        let len = padded_horizon(self.horizon);
        let w = self.horizon * self.dim;
        let mut data = vec![0.0; rows * len * self.dim];
        for b in 0..rows {
            data[b * len * self.dim..b * len * self.dim + w]
                .copy_from_slice(&x[b * w..(b + 1) * w]);
        }
        let mut h = Act {
            data,
            batch: rows,
            len,
            ch: self.dim,
        };
        let mut skips = Vec::with_capacity(LEVELS);
        for level in &self.down {
            h = level.blocks[0].forward(&h, &mish_cond);
            h = level.blocks[1].forward(&h, &mish_cond);
            skips.push(h.clone());
            if let Some(down) = &level.down {
                h = down.forward(&h);
            }
        }
        for block in &self.mid {
            h = block.forward(&h, &mish_cond);
        }
        for level in &self.up {
            // Built with LEVELS down levels and LEVELS - 1 up levels: a skip is always left.
            if let Some(skip) = skips.pop() {
                h = concat_channels(&h, &skip);
            }
            h = level.blocks[0].forward(&h, &mish_cond);
            h = level.blocks[1].forward(&h, &mish_cond);
            h = level.up.forward(&double_in_time(&h));
        }
        let h = self.final_conv.forward(&self.final_block.forward(&h));
        let mut out = Vec::with_capacity(rows * w);
        for b in 0..rows {
            out.extend_from_slice(&h.data[b * len * self.dim..b * len * self.dim + w]);
        }
        out
    }

    /// Mish of [time_out(Mish(time_in(sin, cos of t f))), context], one row per trajectory.
    fn conditioning(&self, t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        let args: Vec<f32> = self.freqs.iter().map(|f| t as f32 * f).collect();
        let emb: Vec<f32> = args
            .iter()
            .map(|a| a.sin())
            .chain(args.iter().map(|a| a.cos()))
            .collect();
        let mut hidden = self.time_in.forward(&emb, 1);
        hidden
            .iter_mut()
            .for_each(|v| *v = simd_mish::mish_scalar(*v));
        let emb = self.time_out.forward(&hidden, 1);
        let ctx = context.len() / rows.max(1);
        let mut cond = Vec::with_capacity(rows * (emb.len() + ctx));
        for r in 0..rows {
            cond.extend_from_slice(&emb);
            cond.extend_from_slice(&context[r * ctx..(r + 1) * ctx]);
        }
        cond.iter_mut()
            .for_each(|v| *v = simd_mish::mish_scalar(*v));
        cond
    }
}

/// [a, b] along channels, row by row.
fn concat_channels(a: &Act, b: &Act) -> Act {
    let mut data = Vec::with_capacity(a.data.len() + b.data.len());
    for (ra, rb) in a.data.chunks_exact(a.ch).zip(b.data.chunks_exact(b.ch)) {
        data.extend_from_slice(ra);
        data.extend_from_slice(rb);
    }
    Act {
        data,
        batch: a.batch,
        len: a.len,
        ch: a.ch + b.ch,
    }
}

/// Each time step repeated: (batch, len) rows -> (batch, 2 len).
fn double_in_time(h: &Act) -> Act {
    let mut data = Vec::with_capacity(2 * h.data.len());
    for row in h.data.chunks_exact(h.ch) {
        data.extend_from_slice(row);
        data.extend_from_slice(row);
    }
    Act {
        data,
        batch: h.batch,
        len: 2 * h.len,
        ch: h.ch,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::expect_used, clippy::unwrap_used)]
    use super::*;
    use crate::denoiser::test_support::{candle_predict, worst_relative};
    use crate::unet::UNetDenoiser;
    use candle_core::{DType, Device, Tensor};
    use candle_nn::VarBuilder;

    /// A U-Net with fixed, non-trivial weights (norms included), its var map and shapes.
    fn net(config: &UNetConfig, horizon: usize, dim: usize, ctx: usize) -> (UNetDenoiser, VarMap) {
        let vars = VarMap::new();
        let vb = VarBuilder::from_varmap(&vars, DType::F32, &Device::Cpu);
        let net = UNetDenoiser::new(config, horizon, dim, ctx, vb).unwrap();
        for (j, var) in vars.all_vars().iter().enumerate() {
            let dims = var.dims().to_vec();
            let n: usize = dims.iter().product();
            let fan_in = dims.iter().skip(1).product::<usize>().max(1) as f32;
            let values: Vec<f32> = (0..n)
                .map(|i| ((i * 31 + j * 7) as f32 * 0.013).sin() * 1.5 / fan_in.sqrt() + 0.01)
                .collect();
            var.set(&Tensor::from_vec(values, dims, &Device::Cpu).unwrap())
                .unwrap();
        }
        (net, vars)
    }

    #[test]
    fn packed_forward_matches_candles_forward() {
        // Horizons that need padding (13 -> 16, 6 -> 8) and one that does not (8).
        for (config, horizon, dim, ctx) in [
            (UNetConfig::default(), 13, 37, 1),
            (
                UNetConfig {
                    base_width: 8,
                    groups: 4,
                    time_embedding: 16,
                },
                6,
                3,
                2,
            ),
            (
                UNetConfig {
                    base_width: 8,
                    groups: 2,
                    time_embedding: 8,
                },
                8,
                2,
                0,
            ),
        ] {
            let (net, vars) = net(&config, horizon, dim, ctx);
            let packed = PackedUNet::new(&config, horizon, dim, &vars).unwrap();
            let w = horizon * dim;
            for rows in [1, 5] {
                let x: Vec<f32> = (0..rows * w)
                    .map(|i| (i as f32 * 0.37).sin() * 2.0)
                    .collect();
                let c: Vec<f32> = (0..rows * (ctx + 1))
                    .map(|i| (i as f32 * 0.11).cos())
                    .collect();
                for t in [0, 17, 255] {
                    let got = packed.predict(&x, t, &c, rows);
                    let want = candle_predict(&net, &x, t, &c, rows);
                    let worst = worst_relative(&got, &want);
                    let scale = want.iter().map(|v| v.abs()).fold(0.0f32, f32::max);
                    assert!(
                        scale > 0.1,
                        "a degenerate test network (outputs up to {scale})"
                    );
                    println!(
                        "d {}, horizon {horizon}, rows {rows}, t {t}: relative difference {worst:.2e}, outputs up to {scale:.2}",
                        config.base_width
                    );
                    assert!(
                        worst < 1e-5,
                        "d {}, horizon {horizon}, rows {rows}, t {t}: relative difference {worst}",
                        config.base_width
                    );
                }
            }
        }
    }

    #[test]
    fn a_missing_weight_is_named() {
        let config = UNetConfig {
            base_width: 8,
            groups: 4,
            time_embedding: 16,
        };
        let (_, vars) = net(&config, 6, 3, 1);
        vars.data().lock().unwrap().remove("mid1.film.weight");
        let err = PackedUNet::new(&config, 6, 3, &vars)
            .unwrap_err()
            .to_string();
        assert!(err.contains("mid1.film.weight"), "{err}");
    }
}
