//! Margin solves on 3-contact grasps: new solver per instance, reused structure, k = 4 and 8,
//! a new normal-force limit in place or rebuilt, the exact-cone SOCP, and the 12 solves of a
//! 12-step trajectory.
#![allow(clippy::expect_used, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use grasp_lp::{Formulation, MarginConfig, MarginSolver};

fn bench(c: &mut Criterion) {
    let grasps = common::random_grasps(64, 9);
    let mut k = 0;
    c.bench_function("LP k=4, new solver per grasp", |b| {
        b.iter(|| {
            k = (k + 1) % grasps.len();
            MarginSolver::new(MarginConfig::default())
                .unwrap()
                .solve(&grasps[k])
                .unwrap()
        })
    });
    for (name, config) in [
        ("LP k=4, reused structure", MarginConfig::default()),
        (
            "LP k=8, reused structure",
            MarginConfig {
                facets: 8,
                ..Default::default()
            },
        ),
        (
            "SOCP exact cone, reused structure",
            MarginConfig {
                formulation: Formulation::Socp,
                ..Default::default()
            },
        ),
    ] {
        let mut solver = MarginSolver::new(config).unwrap();
        solver.solve(&grasps[0]).unwrap(); // warm up: the first solve in a process is slower
        k = 0; // every bench cycles through the same grasps from the same start
        c.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % grasps.len();
                solver.solve(&grasps[k]).unwrap()
            })
        });
    }
    // The task's LP + DS sets n_f to the measured grip every step: in place, against the
    // rebuild a changed limit needed before `set_max_normal_force`.
    for facets in [4, 8] {
        let mut solver = MarginSolver::new(MarginConfig {
            facets,
            ..Default::default()
        })
        .unwrap();
        solver.solve(&grasps[0]).unwrap();
        k = 0;
        let mut limit = 0u32;
        c.bench_function(
            &format!("LP k={facets}, reused structure, a new n_f each solve"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % grasps.len();
                    limit = (limit + 1) % 20;
                    solver
                        .set_max_normal_force(1.0 + 0.5 * f64::from(limit))
                        .unwrap();
                    solver.solve(&grasps[k]).unwrap()
                })
            },
        );
        k = 0;
        c.bench_function(
            &format!("LP k={facets}, rebuilt for a new n_f each solve"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % grasps.len();
                    limit = (limit + 1) % 20;
                    MarginSolver::new(MarginConfig {
                        facets,
                        max_normal_force: 1.0 + 0.5 * f64::from(limit),
                        ..Default::default()
                    })
                    .unwrap()
                    .solve(&grasps[k])
                    .unwrap()
                })
            },
        );
    }
    let mut solver = MarginSolver::new(MarginConfig::default()).unwrap();
    solver.solve(&grasps[0]).unwrap();
    c.bench_function("LP k=4, 12 solves (one 12-step trajectory)", |b| {
        b.iter(|| {
            k = (k + 12) % (grasps.len() - 12);
            (0..12)
                .map(|s| solver.solve(&grasps[k + s]).unwrap().eta)
                .sum::<f64>()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
