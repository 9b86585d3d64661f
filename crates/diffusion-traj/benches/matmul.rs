//! The MLP sampler's matrix products: the hand-written [`PackedLinear`] kernel against faer's
//! matmul (one thread, and two) on the same weights, in one run. The layers are those of the
//! default MLP (hidden 256, 3 residual layers, time embedding 64) at the reference shape
//! (13 x 37 = 481 values, context 1): 547 -> 256, 3 x 256 -> 256, 256 -> 481, for a batch of
//! 16 and of 32 candidates. Each variant runs the five products with their biases, and no
//! activations; faer writes into buffers allocated once, the kernel allocates its outputs.
//! The decision this bench backs is in docs/ARCHITECTURE.md ("faer, and the MLP kernel").
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use diffusion_traj::PackedLinear;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// (inputs, outputs) of each layer, in order.
const LAYERS: [(usize, usize); 5] = [(547, 256), (256, 256), (256, 256), (256, 256), (256, 481)];

struct Layer {
    packed: PackedLinear,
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
            let packed = PackedLinear::from_row_major(&weights, outputs, inputs, &bias).unwrap();
            let wt = Mat::from_fn(inputs, outputs, |k, o| weights[o * inputs + k]);
            Layer { packed, wt, bias }
        })
        .collect()
}

fn packed_forward(layers: &[Layer], x: &[f32], rows: usize) -> Vec<f32> {
    let mut h = x.to_vec();
    for layer in layers {
        h = layer.packed.forward(&h, rows).unwrap();
    }
    h
}

fn faer_forward(layers: &[Layer], x: &Mat<f32>, buffers: &mut [Mat<f32>], par: Par) {
    for (l, layer) in layers.iter().enumerate() {
        let (done, rest) = buffers.split_at_mut(l);
        let out = &mut rest[0];
        let input = if l == 0 {
            x.as_ref()
        } else {
            done[l - 1].as_ref()
        };
        matmul(
            out.as_mut(),
            Accum::Replace,
            input,
            layer.wt.as_ref(),
            1.0,
            par,
        );
        for j in 0..out.ncols() {
            let b = layer.bias[j];
            for i in 0..out.nrows() {
                out[(i, j)] += b;
            }
        }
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
        let mut buffers: Vec<Mat<f32>> = LAYERS.iter().map(|&(_, o)| Mat::zeros(rows, o)).collect();
        // The two compute the same thing.
        let want = packed_forward(&layers, &x, rows);
        faer_forward(&layers, &xm, &mut buffers, Par::Seq);
        let got = buffers.last().unwrap();
        let worst = (0..rows)
            .flat_map(|i| (0..got.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| (got[(i, j)] - want[i * got.ncols() + j]).abs())
            .fold(0.0f32, f32::max);
        println!("rows {rows}: faer and the kernel differ by at most {worst:e}");
        assert!(worst < 1e-3, "faer and the kernel differ by {worst}");

        group.bench_with_input(
            BenchmarkId::new("packed kernel", rows),
            &rows,
            |b, &rows| b.iter(|| packed_forward(&layers, &x, rows)),
        );
        group.bench_with_input(BenchmarkId::new("faer, 1 thread", rows), &rows, |b, _| {
            b.iter(|| faer_forward(&layers, &xm, &mut buffers, Par::Seq))
        });
        group.bench_with_input(BenchmarkId::new("faer, 2 threads", rows), &rows, |b, _| {
            b.iter(|| faer_forward(&layers, &xm, &mut buffers, Par::rayon(2)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
