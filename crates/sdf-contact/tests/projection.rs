#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::ThreeFingers;
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use sdf_contact::{
    ContactModel, ContactProjector, ProjectionMethod, ProjectionStatus, ProjectorConfig,
};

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

/// One planar finger of two 40 mm links touching a cylinder that may slide along x (q[2]).
struct PlanarFinger {
    object: sdf_contact::Cylinder,
    limits: Vec<(f64, f64)>,
}

impl ContactModel for PlanarFinger {
    fn dim(&self) -> usize {
        3
    }
    fn n_contacts(&self) -> usize {
        1
    }
    fn object_dofs(&self) -> &[usize] {
        &[2]
    }
    fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }
    fn evaluate(&self, q: &DVector<f64>) -> sdf_contact::Result<sdf_contact::ContactEval> {
        use nalgebra::{DMatrix, Point3, Vector3};
        use sdf_contact::Sdf;
        let (a, b) = (q[0], q[0] + q[1]);
        let knuckle = Point3::new(0.04 * a.cos(), 0.04 * a.sin(), 0.0);
        let tip = knuckle + Vector3::new(0.04 * b.cos(), 0.04 * b.sin(), 0.0);
        let (d, n) = self
            .object
            .distance_and_gradient(&(tip - Vector3::new(q[2], 0.0, 0.0)));
        let z = Vector3::z();
        let row = [
            n.dot(&z.cross(&tip.coords)),
            n.dot(&z.cross(&(tip - knuckle))),
            -n.x,
        ];
        let jacobian = DMatrix::from_row_slice(1, 3, &row);
        Ok(sdf_contact::ContactEval {
            distances: DVector::from_element(1, d),
            jacobian,
        })
    }
}

#[test]
fn backtracking_converges_where_a_fixed_step_too_large_oscillates() {
    let finger = PlanarFinger {
        object: sdf_contact::Cylinder::new(0.05, 0.02).unwrap(),
        limits: vec![(-1.5, 1.5), (-1.5, 1.5), (f64::NEG_INFINITY, f64::INFINITY)],
    };
    let q0 = DVector::from_vec(vec![0.4, 0.3, 0.07]);
    // A tolerance of 10 um and a hand-picked rate: the fixed step overshoots the surface.
    for (rate, step_size) in [(1.0, 1e2), (1.0, 1e3), (10.0, 1e3)] {
        let config = |method| ProjectorConfig {
            method,
            rates: vec![rate],
            step_size,
            epsilon: 1e-5,
            ..ProjectorConfig::default()
        };
        let fixed = ContactProjector::new(config(ProjectionMethod::GradientDescent)).unwrap();
        let fixed = fixed.project(&finger, &q0, None).unwrap();
        assert_eq!(
            fixed.status,
            ProjectionStatus::MaxIterations,
            "rate {rate}, step {step_size}"
        );
        let method = ProjectionMethod::BacktrackingGradientDescent;
        let backtracking = ContactProjector::new(config(method)).unwrap();
        let result = backtracking.project(&finger, &q0, None).unwrap();
        assert!(
            result.converged(),
            "rate {rate}, step {step_size}: {}",
            result.status
        );
        assert!(result.max_residual < 1e-5 && result.iterations < 100);
    }
    // On the paper's three fingers at the paper's settings it converges as Algorithm 1 does.
    let model = ThreeFingers::new();
    let paper = ContactProjector::new(ProjectorConfig::backtracking()).unwrap();
    for q in model.random_starts(6, 6) {
        assert!(paper.project(&model, &q, None).unwrap().converged());
    }
}
