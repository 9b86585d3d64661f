//! Attractors of a 12-step trajectory (3 contacts per step), a fingertip DS rolled for 1 s at
//! 1 kHz, and one damped-least-squares joint step.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ds_attractor::{
    dls_joint_velocity, integrate, AttractorBuilder, ContactStiffness, FingertipDs, ForceMap,
    PassiveDsConfig, Scheme,
};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

/// One step's contacts (position, normal) and forces.
type Step = (Vec<(Point3<f64>, Vector3<f64>)>, Vec<Vector3<f64>>);

fn bench(c: &mut Criterion) {
    let builder =
        AttractorBuilder::new(ContactStiffness::default(), ForceMap::ContactFrame).unwrap();
    let steps: Vec<Step> = (0..12)
        .map(|s| {
            let contacts = (0..3)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 3.0 + 0.1 * s as f64;
                    let out = Vector3::new(a.cos(), a.sin(), 0.0);
                    (Point3::from(out * 0.02 + Vector3::z() * 1.35), -out)
                })
                .collect::<Vec<_>>();
            let forces = contacts
                .iter()
                .map(|(_, n)| n * 3.0 + Vector3::z() * 0.2)
                .collect();
            (contacts, forces)
        })
        .collect();
    c.bench_function("attractors: 12 steps x 3 contacts", |b| {
        b.iter(|| {
            steps
                .iter()
                .map(|(contacts, forces)| {
                    builder
                        .attractors(black_box(contacts), black_box(forces))
                        .unwrap()[0]
                        .x
                })
                .sum::<f64>()
        })
    });
    let ds = FingertipDs::new(PassiveDsConfig::default(), Vector3::new(0.0, 0.0, 1.35)).unwrap();
    c.bench_function("fingertip DS: 1 s at 1 kHz, RK4", |b| {
        b.iter(|| {
            integrate(
                &ds,
                black_box(&Vector3::new(0.03, -0.02, 1.3)),
                1000.0,
                1.0,
                Scheme::RungeKutta4,
            )
            .unwrap()
            .len()
        })
    });
    let j = DMatrix::from_fn(3, 4, |r, c| {
        0.01 * (1.0 + r as f64) * (1.0 + ((r + 2 * c) % 5) as f64)
    });
    let v = DVector::from_vec(vec![0.01, -0.02, 0.005]);
    c.bench_function("DLS joint velocity, 3 x 4 jacobian", |b| {
        b.iter(|| dls_joint_velocity(black_box(&j), black_box(&v), 1e-3).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
