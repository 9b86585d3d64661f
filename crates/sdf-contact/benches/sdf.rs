//! SDF and gradient of the screwdriver composite, and of its grid and mesh versions.
#![allow(clippy::expect_used, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use sdf_contact::{sample_surface, GridSdf, Sdf};

fn points(n: usize) -> Vec<Point3<f64>> {
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(1);
    (0..n)
        .map(|_| {
            Point3::new(
                rng.gen_range(-0.05..0.05),
                rng.gen_range(-0.05..0.05),
                rng.gen_range(-0.01..0.23),
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let shape = common::screwdriver();
    let pts = points(1024);
    c.bench_function(
        "screwdriver composite: distance + gradient, 1024 points",
        |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for p in &pts {
                    let (d, g) = shape.distance_and_gradient(black_box(p));
                    acc += d + g.x;
                }
                acc
            })
        },
    );
    let mut out = Vec::with_capacity(pts.len());
    c.bench_function(
        "screwdriver composite: distance + gradient, 1024 points in one batch call",
        |b| {
            b.iter(|| {
                shape.distance_and_gradient_batch(black_box(&pts), &mut out);
                out.iter().map(|(d, g)| d + g.x).sum::<f64>()
            })
        },
    );
    c.bench_function("screwdriver composite: distance only, 1024 points", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for p in &pts {
                acc += shape.distance(black_box(p));
            }
            acc
        })
    });
    let near: Vec<Point3<f64>> = sample_surface(&shape, 1024, 5)
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, s)| s.point + s.normal * (0.02 * (i as f64 / 1024.0) - 0.005))
        .collect();
    c.bench_function(
        "screwdriver composite: distance + gradient, 1024 points 5 mm in to 15 mm out",
        |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for p in &near {
                    let (d, g) = shape.distance_and_gradient(black_box(p));
                    acc += d + g.x;
                }
                acc
            })
        },
    );
    c.bench_function(
        "screwdriver composite: distance + gradient, 1024 points 5 mm in to 15 mm out, one batch call",
        |b| {
            b.iter(|| {
                shape.distance_and_gradient_batch(black_box(&near), &mut out);
                out.iter().map(|(d, g)| d + g.x).sum::<f64>()
            })
        },
    );
    let grid = GridSdf::sample(
        &shape,
        Point3::new(-0.06, -0.06, -0.02),
        Point3::new(0.06, 0.06, 0.24),
        0.001,
    )
    .unwrap();
    c.bench_function(
        "grid (1 mm) of the screwdriver: distance + gradient, 1024 points",
        |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for p in &pts {
                    let (d, g) = grid.distance_and_gradient(black_box(p));
                    acc += d + g.x;
                }
                acc
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
