//! The MLP sampler's matrix products on faer's matmul, on one thread and on two. The layers
//! are those of the default MLP (hidden 256, 3 residual layers, time embedding 64) at the
//! reference shape (13 x 37 = 481 values, context 1): 547 -> 256, 3 x 256 -> 256, 256 -> 481,
//! for a batch of 16 and of 32 candidates. Each variant runs the five products with their
//! biases (added in SIMD, as `DenseLayer` adds them), and no activations, into buffers
//! allocated once. The hand-written kernel this replaced, and the run that chose faer, are in
//! docs/ARCHITECTURE.md ("faer, and the MLP kernel").
//!
//! A second group times one faer product followed by a scalar Mish over its output (the
//! U-Net's first convolution at 16 candidates: 256 rows, 3 x 37 -> 32), with the bias added by
//! a scalar loop, and by a pulp-dispatched SIMD function as `DenseLayer` adds it. faer's
//! kernels return with the vector registers' upper halves in use, and scalar float code after
//! them is slowed until a function compiled for AVX clears them on return.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// (inputs, outputs) of each layer, in order.
const LAYERS: [(usize, usize); 5] = [(547, 256), (256, 256), (256, 256), (256, 256), (256, 481)];

struct Layer {
    /// W^T, inputs x outputs, for faer.
    wt: Mat<f32>,
    bias: Vec<f32>,
}

fn layers() -> Vec<Layer> {
    LAYERS
        .iter()
        .enumerate()
        .map(|(l, &(inputs, outputs))| {
            let weights: Vec<f32> = (0..outputs * inputs)
                .map(|i| ((i * 31 + l * 7) as f32 * 0.013).sin() * 0.05)
                .collect();
            let bias: Vec<f32> = (0..outputs)
                .map(|o| (o as f32 * 0.1).cos() * 0.01)
                .collect();
            let wt = Mat::from_fn(inputs, outputs, |k, o| weights[o * inputs + k]);
            Layer { wt, bias }
        })
        .collect()
}

/// The five products by a plain triple loop in f64, as a reference.
fn reference_forward(layers: &[Layer], x: &[f32], rows: usize) -> Vec<f64> {
    let mut h: Vec<f64> = x.iter().map(|v| f64::from(*v)).collect();
    for layer in layers {
        let (inputs, outputs) = (layer.wt.nrows(), layer.wt.ncols());
        let mut y = vec![0.0; rows * outputs];
        for r in 0..rows {
            for o in 0..outputs {
                y[r * outputs + o] = f64::from(layer.bias[o])
                    + (0..inputs)
                        .map(|k| h[r * inputs + k] * f64::from(layer.wt[(k, o)]))
                        .sum::<f64>();
            }
        }
        h = y;
    }
    h
}

fn faer_forward(
    layers: &[Layer],
    x: &Mat<f32>,
    buffers: &mut [Vec<f32>],
    rows: usize,
    par: Par,
    arch: pulp::Arch,
) {
    for (l, layer) in layers.iter().enumerate() {
        let (done, rest) = buffers.split_at_mut(l);
        let out = &mut rest[0];
        let input = if l == 0 {
            x.as_ref()
        } else {
            faer::MatRef::from_row_major_slice(&done[l - 1], rows, layer.wt.nrows())
        };
        matmul(
            faer::MatMut::from_row_major_slice_mut(out, rows, layer.wt.ncols()),
            Accum::Replace,
            input,
            layer.wt.as_ref(),
            1.0,
            par,
        );
        arch.dispatch(AddBias {
            out,
            bias: &layer.bias,
        });
    }
}

fn bench(c: &mut Criterion) {
    let layers = layers();
    let mut group = c.benchmark_group("MLP products, 547-256-256-256-256-481");
    for rows in [16usize, 32] {
        let x: Vec<f32> = (0..rows * LAYERS[0].0)
            .map(|i| (i as f32 * 0.37).sin())
            .collect();
        let xm = Mat::from_fn(rows, LAYERS[0].0, |i, k| x[i * LAYERS[0].0 + k]);
        let mut buffers: Vec<Vec<f32>> = LAYERS.iter().map(|&(_, o)| vec![0.0; rows * o]).collect();
        let arch = pulp::Arch::new();
        // faer computes the products (against an f64 reference).
        let want = reference_forward(&layers, &x, rows);
        faer_forward(&layers, &xm, &mut buffers, rows, Par::Seq, arch);
        let got = buffers.last().unwrap();
        let worst = got
            .iter()
            .zip(&want)
            .map(|(g, w)| (f64::from(*g) - w).abs())
            .fold(0.0f64, f64::max);
        println!("rows {rows}: faer and the f64 reference differ by at most {worst:e}");
        assert!(worst < 1e-3, "faer and the reference differ by {worst}");

        group.bench_with_input(
            BenchmarkId::new("faer, 1 thread", rows),
            &rows,
            |b, &rows| b.iter(|| faer_forward(&layers, &xm, &mut buffers, rows, Par::Seq, arch)),
        );
        group.bench_with_input(
            BenchmarkId::new("faer, 2 threads", rows),
            &rows,
            |b, &rows| {
                b.iter(|| faer_forward(&layers, &xm, &mut buffers, rows, Par::rayon(2), arch))
            },
        );
    }
    group.finish();
}

/// x tanh(softplus(x)) with one exponential (libm's), as the samplers' scalar Mish.
fn mish(x: f32) -> f32 {
    let n = x.clamp(-30.0, 20.0).exp();
    let m = n * (n + 2.0);
    x * m / (m + 2.0)
}

/// Adds `bias` to every row of `out` in SIMD vectors.
struct AddBias<'a> {
    out: &'a mut [f32],
    bias: &'a [f32],
}

impl pulp::WithSimd for AddBias<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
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

fn bench_then_mish(c: &mut Criterion) {
    let (rows, inputs, outputs) = (256, 111, 32);
    let w = Mat::from_fn(inputs, outputs, |k, o| {
        ((k * 7 + o) as f32 * 0.01).sin() * 0.1
    });
    let bias: Vec<f32> = (0..outputs).map(|o| o as f32 * 0.01).collect();
    let x: Vec<f32> = (0..rows * inputs)
        .map(|i| (i as f32 * 0.37).sin())
        .collect();
    let arch = pulp::Arch::new();
    let run = |simd_bias: bool| {
        let mut out = vec![0.0f32; rows * outputs];
        matmul(
            faer::MatMut::from_row_major_slice_mut(&mut out, rows, outputs),
            Accum::Replace,
            faer::MatRef::from_row_major_slice(&x, rows, inputs),
            w.as_ref(),
            1.0,
            Par::Seq,
        );
        if simd_bias {
            arch.dispatch(AddBias {
                out: &mut out,
                bias: &bias,
            });
        } else {
            for row in out.chunks_exact_mut(outputs) {
                row.iter_mut().zip(&bias).for_each(|(y, b)| *y += b);
            }
        }
        out.iter_mut().for_each(|v| *v = mish(*v));
        out
    };
    assert_eq!(
        run(true),
        run(false),
        "the two ways compute the same values"
    );
    let mut group = c.benchmark_group("faer product 256 x 111 -> 32, then Mish");
    group.bench_function("bias added by a scalar loop", |b| b.iter(|| run(false)));
    group.bench_function("bias added in SIMD (pulp)", |b| b.iter(|| run(true)));
    group.finish();
}

criterion_group!(benches, bench, bench_then_mish);
criterion_main!(benches);
