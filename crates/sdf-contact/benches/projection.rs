//! Projection of 3 fingertips over the 16-dim q from starts 5 mm off the surface.
#![allow(clippy::expect_used, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use sdf_contact::{ContactProjector, ProjectorConfig};

/// Starts with all three contacts 5 mm off the surface.
fn starts_5mm(model: &common::ThreeFingers) -> Vec<DVector<f64>> {
    let lm = ContactProjector::new(ProjectorConfig::levenberg_marquardt()).unwrap();
    model.starts_off_surface(0.005, 32, 11, |q| lm.project(model, q, None).unwrap().q)
}

fn bench(c: &mut Criterion) {
    let model = common::ThreeFingers::new();
    let starts = starts_5mm(&model);
    assert!(starts.len() >= 16, "{} starts", starts.len());
    for (name, config) in [
        (
            "levenberg-marquardt",
            ProjectorConfig::levenberg_marquardt(),
        ),
        ("gradient descent", ProjectorConfig::default()),
    ] {
        let projector = ContactProjector::new(config).unwrap();
        let mut k = 0;
        c.bench_function(
            &format!("project 3 contacts, 16-dim q, 5 mm start: {name}"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % starts.len();
                    projector.project(&model, &starts[k], None).unwrap()
                })
            },
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
