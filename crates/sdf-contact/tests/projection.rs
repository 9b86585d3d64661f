#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::ThreeFingers;
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use sdf_contact::{ContactModel, ContactProjector, ProjectionStatus, ProjectorConfig};

/// Bound on the object's drift (rad, l2 over roll, pitch, yaw, cap) stated for these starts.
const DRIFT_BOUND: f64 = 0.01;

#[test]
fn fixture_jacobian_matches_finite_differences() {
    let model = ThreeFingers::new();
    for q in model.random_starts(20, 3) {
        let eval = model.evaluate(&q).unwrap();
        for i in 0..16 {
            let h = 1e-7;
            let mut plus = q.clone();
            let mut minus = q.clone();
            plus[i] += h;
            minus[i] -= h;
            let fd = (model.evaluate(&plus).unwrap().distances
                - model.evaluate(&minus).unwrap().distances)
                / (2.0 * h);
            for f in 0..3 {
                assert!(
                    (fd[f] - eval.jacobian[(f, i)]).abs() < 1e-6,
                    "contact {f} column {i}: {} vs {}",
                    fd[f],
                    eval.jacobian[(f, i)]
                );
            }
        }
    }
}

#[test]
fn nominal_configuration_touches() {
    let model = ThreeFingers::new();
    let d = model
        .evaluate(&ThreeFingers::nominal_q())
        .unwrap()
        .distances;
    assert!(d.amax() < 1e-12, "{d}");
}

fn run(config: ProjectorConfig, starts: &[DVector<f64>]) -> (Vec<usize>, f64) {
    let model = ThreeFingers::new();
    let projector = ContactProjector::new(config).unwrap();
    let eps = projector.config().epsilon;
    let mut iterations = Vec::new();
    let mut worst_drift: f64 = 0.0;
    for (k, q0) in starts.iter().enumerate() {
        let p = projector.project(&model, q0, None).unwrap();
        assert_eq!(p.status, ProjectionStatus::Converged, "start {k}: {p:?}");
        assert!(p.max_residual < eps);
        let check = model.evaluate(&p.q).unwrap().distances;
        assert!(
            check.amax() < eps,
            "start {k}: recomputed residuals {check}"
        );
        for (v, (lo, hi)) in p.q.iter().zip(model.limits()) {
            assert!(*v >= *lo && *v <= *hi);
        }
        worst_drift = worst_drift.max(p.object_drift);
        iterations.push(p.iterations);
    }
    iterations.sort_unstable();
    (iterations, worst_drift)
}

#[test]
fn both_projectors_reach_epsilon_from_200_starts_and_lm_needs_far_fewer_iterations() {
    let starts = ThreeFingers::new().random_starts(200, 7);
    let (gd, gd_drift) = run(ProjectorConfig::default(), &starts);
    let (lm, lm_drift) = run(ProjectorConfig::levenberg_marquardt(), &starts);
    let median = |v: &[usize]| v[v.len() / 2];
    println!(
        "gradient descent: median {} max {} iterations, drift {gd_drift:.4}; LM: median {} max {}, drift {lm_drift:.4}",
        median(&gd), gd[gd.len() - 1], median(&lm), lm[lm.len() - 1]
    );
    assert!(gd_drift < DRIFT_BOUND && lm_drift < DRIFT_BOUND);
    assert!(
        median(&lm) * 5 <= median(&gd),
        "LM {} vs GD {}",
        median(&lm),
        median(&gd)
    );
    assert!(lm[lm.len() - 1] <= 10);
}

#[test]
fn from_5_mm_off_the_surface() {
    let model = ThreeFingers::new();
    let lm = ContactProjector::new(ProjectorConfig::levenberg_marquardt()).unwrap();
    let starts =
        model.starts_off_surface(0.005, 32, 11, |q| lm.project(&model, q, None).unwrap().q);
    assert!(starts.len() >= 16, "{} starts", starts.len());
    let (gd, _) = run(ProjectorConfig::default(), &starts);
    let (lm, _) = run(ProjectorConfig::levenberg_marquardt(), &starts);
    println!(
        "5 mm starts ({}): GD median {} max {}; LM median {} max {}",
        starts.len(),
        gd[gd.len() / 2],
        gd[gd.len() - 1],
        lm[lm.len() / 2],
        lm[lm.len() - 1]
    );
}

#[test]
fn smoothness_term_keeps_the_projection_near_the_previous_configuration() {
    // q_prev: a configuration in contact; q0: the next plan's q, its finger joints moved by up
    // to 0.15 rad (the fingertips would slide or leave); the object where q_prev had it.
    let model = ThreeFingers::new();
    let lm = ContactProjector::new(ProjectorConfig::levenberg_marquardt()).unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(21);
    let cases: Vec<(DVector<f64>, DVector<f64>)> = model
        .random_starts(50, 21)
        .iter()
        .map(|start| {
            let q_prev = lm.project(&model, start, None).unwrap().q;
            let mut q0 = q_prev.clone();
            for i in 0..12 {
                q0[i] += rng.gen_range(-0.15..0.15);
            }
            (q_prev, q0)
        })
        .collect();
    for method in [
        ProjectorConfig::default(),
        ProjectorConfig::levenberg_marquardt(),
    ] {
        let plain = ContactProjector::new(method.clone()).unwrap();
        let smooth = ContactProjector::new(ProjectorConfig {
            smoothness_weight: 1e-4,
            ..method
        })
        .unwrap();
        let (mut far_plain, mut far_smooth) = (0.0, 0.0);
        for (q_prev, q0) in &cases {
            let a = plain.project(&model, q0, Some(q_prev)).unwrap();
            let b = smooth.project(&model, q0, Some(q_prev)).unwrap();
            assert!(a.converged() && b.converged(), "{a:?} {b:?}");
            far_plain += (&a.q - q_prev).norm();
            far_smooth += (&b.q - q_prev).norm();
        }
        let n = cases.len() as f64;
        println!(
            "{:?}: mean |q* - q_prev| {:.4} rad without, {:.4} with smoothness",
            plain.config().method,
            far_plain / n,
            far_smooth / n
        );
        assert!(far_smooth < 0.9 * far_plain, "{far_smooth} vs {far_plain}");
    }
}

#[test]
fn not_converging_is_a_status_with_residuals() {
    let model = ThreeFingers::new();
    let q0 = model.random_starts(1, 5).remove(0);
    for method in [
        ProjectorConfig::default(),
        ProjectorConfig::levenberg_marquardt(),
    ] {
        let projector = ContactProjector::new(ProjectorConfig {
            max_iterations: 1,
            ..method
        })
        .unwrap();
        let p = projector.project(&model, &q0, None).unwrap();
        assert_eq!(p.status, ProjectionStatus::MaxIterations);
        assert_eq!(p.residuals.len(), 3);
        assert!(p.max_residual >= projector.config().epsilon);
    }
    // A contact out of reach: the finger straightens, LM stops or runs out, no panic.
    let mut far = ThreeFingers::new();
    far.fingers[1].world_from_base.translation.vector.x += 0.2;
    let start = ThreeFingers::nominal_q();
    for method in [
        ProjectorConfig::default(),
        ProjectorConfig::levenberg_marquardt(),
    ] {
        let p = ContactProjector::new(method)
            .unwrap()
            .project(&far, &start, None)
            .unwrap();
        assert!(!p.converged());
        assert!(p.residuals[1] > 0.05, "{p:?}");
    }
}

#[test]
fn one_rate_serves_every_contact() {
    let model = ThreeFingers::new();
    let shared = ContactProjector::new(ProjectorConfig::uniform_rate(0.02)).unwrap();
    let spelled = ContactProjector::new(ProjectorConfig {
        rates: vec![0.02; 3],
        ..ProjectorConfig::default()
    })
    .unwrap();
    for q in model.random_starts(4, 11) {
        let (a, b) = (
            shared.project(&model, &q, None).unwrap(),
            spelled.project(&model, &q, None).unwrap(),
        );
        assert_eq!(a.q, b.q, "one shared rate is that rate for each contact");
        assert_eq!(a.status, b.status);
    }
}
