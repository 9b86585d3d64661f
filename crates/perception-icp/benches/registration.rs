//! The reference case: partial noisy scans (sigma 1.5 mm) of the screwdriver from 0.5 m at
//! random poses. Whole pipeline without a prior, with a prior, FPFH of a scan, one ICP
//! iteration. Stage medians are printed after the run.
#![allow(clippy::expect_used, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Point3, Vector3};
use perception_icp::*;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

fn bench(c: &mut Criterion) {
    let config = RegistrationConfig {
        axis_sweep: Some(AxisSweep::new(Point3::origin(), Vector3::z_axis())),
        ..Default::default()
    };
    let pipeline = RegistrationPipeline::new(&common::model(), config.clone()).unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(77);
    let cases: Vec<_> = (0..16)
        .map(|k| {
            let truth = common::random_pose(&mut rng);
            let camera = common::camera_for(&truth, &mut rng);
            (truth, common::scan(&truth, camera, 0.0015, 500 + k))
        })
        .collect();
    let mut k = 0;
    let mut stages = Vec::new();
    c.bench_function(
        "pipeline, no prior (FPFH + RANSAC + ICP + axis sweep)",
        |b| {
            b.iter(|| {
                k = (k + 1) % cases.len();
                let e = pipeline.estimate(&cases[k].1, None).unwrap();
                stages.push(e.stage_ms);
                e
            })
        },
    );
    let before = RegistrationPipeline::new(
        &common::model(),
        RegistrationConfig {
            hypotheses: None,
            ..config.clone()
        },
    )
    .unwrap();
    c.bench_function(
        "pipeline, no prior (FPFH + RANSAC + ICP + axis sweep), before hypotheses",
        |b| {
            b.iter(|| {
                k = (k + 1) % cases.len();
                before.estimate(&cases[k].1, None).unwrap()
            })
        },
    );
    let tuned = RegistrationPipeline::new(
        &common::model(),
        RegistrationConfig::tuned(AxisSweep::new(Point3::origin(), Vector3::z_axis())),
    )
    .unwrap();
    let mut tuned_stages = Vec::new();
    c.bench_function(
        "pipeline, no prior, tuned preset (coarse ICP 30 iterations)",
        |b| {
            b.iter(|| {
                k = (k + 1) % cases.len();
                let e = tuned.estimate(&cases[k].1, None).unwrap();
                tuned_stages.push(e.stage_ms);
                e
            })
        },
    );
    let tracking = RegistrationPipeline::new(
        &common::model(),
        RegistrationConfig {
            alpha: 0.0,
            axis_sweep: None,
            ..config
        },
    )
    .unwrap();
    c.bench_function("pipeline, previous pose as prior (ICP only)", |b| {
        b.iter(|| {
            k = (k + 1) % cases.len();
            tracking.estimate(&cases[k].1, Some(cases[k].0)).unwrap()
        })
    });
    // The screwdriver task's tracking step: the previous pose as prior, the sweep about the
    // axis with its keep margin and the nub bar's half-turn symmetry, with the ranked
    // hypotheses (now) and without (before them), in the same run.
    let in_loop = |hypotheses: Option<HypothesisConfig>| {
        RegistrationPipeline::new(
            &common::model(),
            RegistrationConfig {
                alpha: 0.0,
                hypotheses,
                ..RegistrationConfig::tuned(AxisSweep {
                    flips: false,
                    keep_margin: 0.1,
                    symmetry_order: 2,
                    ..AxisSweep::new(Point3::origin(), Vector3::z_axis())
                })
            },
        )
        .unwrap()
    };
    for (name, hypotheses) in [
        ("in-loop tracking step, before hypotheses", None),
        (
            "in-loop tracking step, hypotheses (default)",
            Some(HypothesisConfig::default()),
        ),
        (
            "in-loop tracking step, 2 hypotheses",
            Some(HypothesisConfig {
                count: 2,
                ..HypothesisConfig::default()
            }),
        ),
        (
            "in-loop tracking step, 4 hypotheses, alternatives refined by 15 point-to-plane iterations",
            Some(HypothesisConfig {
                refine_coarse_iterations: 0,
                refine_fine_iterations: 15,
                ..HypothesisConfig::default()
            }),
        ),
    ] {
        let pipeline = in_loop(hypotheses);
        c.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % cases.len();
                pipeline.estimate(&cases[k].1, Some(cases[k].0)).unwrap()
            })
        });
    }
    c.bench_function("voxel downsample of one scan (5 mm)", |b| {
        b.iter(|| voxel_downsample(&cases[0].1, 0.005).unwrap())
    });
    let mut down = voxel_downsample(&cases[0].1, 0.005).unwrap();
    estimate_normals(
        &mut down,
        &NormalConfig::default(),
        NormalOrientation::TowardsSensor,
    )
    .unwrap();
    println!("scan 0: {} points after 5 mm voxels", down.len());
    c.bench_function("FPFH of one scan", |b| {
        b.iter(|| compute_fpfh(&down, &FpfhConfig::default()).unwrap())
    });
    c.bench_function("FPFH's neighbourhoods of one scan (25 mm, 100)", |b| {
        b.iter(|| radius_neighbourhoods(&down.points, 0.025, 100).unwrap())
    });
    let model = common::model();
    let mut model_down = voxel_downsample(&model, 0.005).unwrap();
    model_down.normals = model_down.normals.take();
    let tree = NearestGrid::new(&model_down.points, 0.002, 0.015).unwrap();
    let target = IcpTarget {
        points: &model_down.points,
        normals: model_down.normals.as_deref(),
        tree: &tree,
    };
    let one = IcpConfig {
        max_iterations: 1,
        ..IcpConfig::fine()
    };
    let init = cases[0].0.inverse();
    c.bench_function("one point-to-plane ICP iteration", |b| {
        b.iter(|| icp(&down.points, &target, &init, IcpMetric::PointToPlane, &one).unwrap())
    });
    // An icp() call ends with one more correspondence pass that scores the returned pose, so
    // the call above holds two passes and one solve. Ten iterations that never stop early
    // (zero tolerances) hold eleven passes and ten solves: a tenth of it is the cost of an
    // iteration within a run.
    let ten = IcpConfig {
        max_iterations: 10,
        relative_fitness: 0.0,
        relative_rmse: 0.0,
        ..IcpConfig::fine()
    };
    c.bench_function("ten point-to-plane ICP iterations", |b| {
        b.iter(|| {
            let r = icp(&down.points, &target, &init, IcpMetric::PointToPlane, &ten).unwrap();
            assert_eq!(r.iterations, 10);
            r
        })
    });
    for (name, stages) in [("paper defaults", &stages), ("tuned preset", &tuned_stages)] {
        let median = |f: &dyn Fn(&StageTimes) -> f64| {
            let mut v: Vec<f64> = stages.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        print!("{name}: ");
        println!(
        "stage medians (ms): downsample {:.2} normals {:.2} fpfh {:.2} ransac {:.2} icp coarse {:.2} icp fine {:.2} axis sweep {:.2} total {:.2}",
        median(&|s| s.downsample_ms), median(&|s| s.normals_ms), median(&|s| s.fpfh_ms), median(&|s| s.ransac_ms),
        median(&|s| s.icp_coarse_ms), median(&|s| s.icp_fine_ms), median(&|s| s.axis_sweep_ms), median(&|s| s.total_ms)
    );
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(20); targets = bench }
criterion_main!(benches);
