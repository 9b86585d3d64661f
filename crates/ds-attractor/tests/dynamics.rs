#![allow(clippy::expect_used, clippy::unwrap_used)]

use ds_attractor::{
    dls_joint_velocity, integrate, joint_limit_weights, joint_torque, weighted_dls_joint_velocity,
    DsError, DynamicalSystem, FingertipDs, LinearDs, PassiveDsConfig, Scheme,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

#[test]
fn linear_ds_converges_at_the_rate_of_its_gain() {
    let target = Vector3::new(0.1, -0.2, 1.3);
    let ds = LinearDs::new(Matrix3::from_diagonal(&Vector3::new(2.0, 5.0, 0.5)), target).unwrap();
    let x0 = target + Vector3::new(0.03, -0.02, 0.05);
    // RK4 at 1 kHz tracks e^{-a t} per axis to 1e-9 relative.
    let path = integrate(&ds, &x0, 1000.0, 2.0, Scheme::RungeKutta4).unwrap();
    assert_eq!(path.len(), 2001);
    for (k, x) in path.iter().enumerate().step_by(100) {
        let t = k as f64 / 1000.0;
        for (axis, rate) in [2.0f64, 5.0, 0.5].iter().enumerate() {
            let expected = (x0[axis] - target[axis]) * (-rate * t).exp();
            assert!(
                ((x[axis] - target[axis]) - expected).abs()
                    <= 1e-9 * (x0[axis] - target[axis]).abs(),
                "t {t} axis {axis}"
            );
        }
    }
    // Euler at rate r contracts by exactly (1 - a / r) per step.
    let iso = LinearDs::isotropic(4.0, target).unwrap();
    let euler = integrate(&iso, &x0, 100.0, 1.0, Scheme::Euler).unwrap();
    let factor = (1.0f64 - 4.0 / 100.0).powi(100);
    assert!(((euler[100] - target) - (x0 - target) * factor).norm() < 1e-15);
}

#[test]
fn closures_are_dynamical_systems() {
    let spiral = |x: &Vector2<f64>| Vector2::new(-x.x - x.y, x.x - x.y);
    let path = integrate(
        &spiral,
        &Vector2::new(1.0, 0.0),
        200.0,
        5.0,
        Scheme::RungeKutta4,
    )
    .unwrap();
    let last = path.last().unwrap();
    assert!(
        (last.norm() - (-5.0f64).exp()).abs() < 1e-8,
        "{}",
        last.norm()
    );
}

#[test]
fn fingertip_ds_is_zero_at_the_target_and_clipped_far_away() {
    let config = PassiveDsConfig::default();
    let ds = FingertipDs::new(config, Vector3::new(0.0, 0.0, 1.3)).unwrap();
    assert_eq!(ds.velocity(&ds.target), Vector3::zeros());
    // Beyond d_max the speed is constant: (k + k_rbf e^{-1/8}) d_max.
    let speed = (config.k + config.k_rbf * (-0.125f64).exp()) * config.d_max;
    for r in [0.06, 0.2, 3.0] {
        let v = ds.velocity(&(ds.target + Vector3::new(r, 0.0, 0.0)));
        assert!((v.norm() - speed).abs() < 1e-12 && v.x < 0.0);
    }
    // Near the target the gain is k + k_rbf.
    let v = ds.velocity(&(ds.target + Vector3::new(1e-6, 0.0, 0.0)));
    assert!((v.x / -1e-6 - (config.k + config.k_rbf)).abs() < 1e-6);
    // f = -grad V.
    let x = ds.target + Vector3::new(0.02, -0.01, 0.03);
    let h = 1e-7;
    let grad = Vector3::from_fn(|i, _| {
        let mut e = Vector3::zeros();
        e[i] = h;
        (ds.potential(&(x + e)) - ds.potential(&(x - e))) / (2.0 * h)
    });
    assert!(
        (grad + ds.velocity(&x)).norm() < 1e-7,
        "{grad} vs {}",
        ds.velocity(&x)
    );
}

#[test]
fn passive_ds_dissipates_energy_from_random_starts() {
    // A 50 g fingertip driven only by the passive-DS force: W = 1/2 m v^2 + l0 V(x) never
    // grows (dW/dt = -v^T D v), and the fingertip ends at the target.
    let config = PassiveDsConfig::default();
    let ds = FingertipDs::new(config, Vector3::new(0.0, 0.0, 1.3)).unwrap();
    let mass = 0.05;
    let dt = 1e-4;
    let mut rng = ChaCha12Rng::seed_from_u64(3);
    for _ in 0..20 {
        let mut x = ds.target
            + Vector3::new(
                rng.gen_range(-0.1..0.1),
                rng.gen_range(-0.1..0.1),
                rng.gen_range(-0.1..0.1),
            );
        let mut v = Vector3::new(
            rng.gen_range(-0.2..0.2),
            rng.gen_range(-0.2..0.2),
            rng.gen_range(-0.2..0.2),
        );
        let energy = |x: &Vector3<f64>, v: &Vector3<f64>| {
            0.5 * mass * v.norm_squared() + config.l0 * ds.potential(x)
        };
        let mut w = energy(&x, &v);
        let w0 = w;
        for _ in 0..30_000 {
            // Semi-implicit Euler: kick with the force at (x, v), then drift.
            let f = ds.force(&x, &v);
            v += f * (dt / mass);
            x += v * dt;
            let w_next = energy(&x, &v);
            assert!(w_next <= w + 1e-9 * w0, "energy grew: {w} -> {w_next}");
            w = w_next;
        }
        assert!((x - ds.target).norm() < 1e-3, "{}", (x - ds.target).norm());
    }
}

#[test]
fn joint_step_follows_the_task_velocity() {
    // A planar two-link arm (lengths 0.05, 0.04): J q_dot = x_dot where J is invertible.
    let jac = |q: &[f64; 2]| {
        let (l1, l2) = (0.05, 0.04);
        DMatrix::from_row_slice(
            2,
            2,
            &[
                -l1 * q[0].sin() - l2 * (q[0] + q[1]).sin(),
                -l2 * (q[0] + q[1]).sin(),
                l1 * q[0].cos() + l2 * (q[0] + q[1]).cos(),
                l2 * (q[0] + q[1]).cos(),
            ],
        )
    };
    let fk = |q: &[f64; 2]| {
        Vector2::new(
            0.05 * q[0].cos() + 0.04 * (q[0] + q[1]).cos(),
            0.05 * q[0].sin() + 0.04 * (q[0] + q[1]).sin(),
        )
    };
    let j = jac(&[0.3, 0.9]);
    let xd = DVector::from_vec(vec![0.01, -0.02]);
    let qd = dls_joint_velocity(&j, &xd, 0.0).unwrap();
    assert!((&j * &qd - &xd).norm() < 1e-12);
    // The linear DS run through the joint step at 1 kHz brings the tip to its target.
    let target = Vector2::new(0.06, 0.04);
    let ds = LinearDs::isotropic(10.0, target).unwrap();
    let mut q = [0.3, 0.9];
    for _ in 0..2000 {
        let v = ds.velocity(&fk(&q));
        let qd =
            dls_joint_velocity(&jac(&q), &DVector::from_column_slice(v.as_slice()), 1e-3).unwrap();
        q[0] += qd[0] * 1e-3;
        q[1] += qd[1] * 1e-3;
    }
    assert!(
        (fk(&q) - target).norm() < 1e-6,
        "{}",
        (fk(&q) - target).norm()
    );
    // Redundant: 3 joints for a 2-d task, minimum norm solution.
    let j3 = DMatrix::from_row_slice(2, 3, &[1.0, 0.5, 0.2, 0.0, 1.0, 0.3]);
    let qd = dls_joint_velocity(&j3, &xd, 0.0).unwrap();
    assert!((&j3 * &qd - &xd).norm() < 1e-12);
}

#[test]
fn bad_input_is_an_error() {
    let j = DMatrix::zeros(3, 4);
    assert!(matches!(
        dls_joint_velocity(&j, &DVector::zeros(2), 0.1),
        Err(DsError::WrongShape { .. })
    ));
    assert!(dls_joint_velocity(&j, &DVector::zeros(3), -0.1).is_err());
    assert!(
        dls_joint_velocity(&j, &DVector::zeros(3), 0.0).is_err(),
        "singular without damping"
    );
    assert!(dls_joint_velocity(&j, &DVector::from_element(3, f64::NAN), 0.1).is_err());
    assert!(matches!(
        joint_torque(&DMatrix::zeros(2, 4), &Vector3::x()),
        Err(DsError::WrongShape { .. })
    ));
    assert_eq!(
        joint_torque(&DMatrix::identity(3, 3), &Vector3::x()).unwrap(),
        DVector::from_vec(vec![1.0, 0.0, 0.0])
    );
    for config in [
        PassiveDsConfig {
            k: 0.0,
            ..Default::default()
        },
        PassiveDsConfig {
            d_max: -1.0,
            ..Default::default()
        },
        PassiveDsConfig {
            k_rbf: f64::NAN,
            ..Default::default()
        },
        PassiveDsConfig {
            l0: 0.0,
            ..Default::default()
        },
        PassiveDsConfig {
            l1: -2.5,
            ..Default::default()
        },
    ] {
        assert!(
            FingertipDs::new(config, Vector3::zeros()).is_err(),
            "{config:?}"
        );
    }
    assert!(
        FingertipDs::new(PassiveDsConfig::default(), Vector3::new(f64::NAN, 0.0, 0.0)).is_err()
    );
    assert!(LinearDs::isotropic(0.0, Vector3::zeros()).is_err());
    let ds = LinearDs::isotropic(1.0, Vector3::zeros()).unwrap();
    assert!(integrate(
        &ds,
        &Vector3::new(f64::NAN, 0.0, 0.0),
        100.0,
        1.0,
        Scheme::Euler
    )
    .is_err());
    assert!(integrate(&ds, &Vector3::zeros(), 0.0, 1.0, Scheme::Euler).is_err());
    assert!(integrate(&ds, &Vector3::zeros(), 100.0, -1.0, Scheme::Euler).is_err());
}

#[test]
fn weighted_dls_shifts_motion_to_the_light_joints() {
    // A redundant 1-d task over 3 joints.
    let j = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]);
    let xd = DVector::from_vec(vec![0.03]);
    let ones = DVector::from_element(3, 1.0);
    let plain = dls_joint_velocity(&j, &xd, 1e-3).unwrap();
    let same = weighted_dls_joint_velocity(&j, &xd, 1e-3, &ones).unwrap();
    assert!((&plain - &same).norm() < 1e-15);
    // Joint 0 ten times heavier: the task is still met, joint 0 moves 1/10 as much as each other.
    let w = DVector::from_vec(vec![10.0, 1.0, 1.0]);
    let qd = weighted_dls_joint_velocity(&j, &xd, 0.0, &w).unwrap();
    assert!((&j * &qd - &xd).norm() < 1e-14, "{qd}");
    assert!(
        (qd[0] * 10.0 - qd[1]).abs() < 1e-14 && (qd[1] - qd[2]).abs() < 1e-14,
        "{qd}"
    );
    // Bad weights name themselves.
    for bad in [
        vec![1.0, 1.0],
        vec![1.0, 0.0, 1.0],
        vec![1.0, f64::NAN, 1.0],
    ] {
        let err = weighted_dls_joint_velocity(&j, &xd, 0.0, &DVector::from_vec(bad))
            .unwrap_err()
            .to_string();
        assert!(err.contains("joint weight"), "{err}");
    }
}

#[test]
fn joint_limit_weights_grow_towards_the_limits() {
    let limits = [(-1.0, 1.0); 4];
    let w = joint_limit_weights(&[0.0, 0.5, 0.9, -0.99], &limits, None, 1e6).unwrap();
    assert_eq!(w[0], 1.0, "mid-range weighs 1");
    // dH/dq = 4 (2q) / (4 (1 - q)^2 (q + 1)^2) at q = 0.5: 1 / (0.25 * 2.25) = 1.777...
    assert!(
        (w[1] - (1.0 + 1.0 / (0.25 * 2.25))).abs() < 1e-12,
        "{}",
        w[1]
    );
    assert!(w[2] > w[1] && w[3] > w[2], "{w}");
    // Symmetric about mid-range.
    let a = joint_limit_weights(&[0.7], &[(-1.0, 1.0)], None, 1e6).unwrap();
    let b = joint_limit_weights(&[-0.7], &[(-1.0, 1.0)], None, 1e6).unwrap();
    assert!((a[0] - b[0]).abs() < 1e-12);
    // At or past a limit: the cap.
    let w = joint_limit_weights(&[1.0, -2.0], &[(-1.0, 1.0); 2], None, 50.0).unwrap();
    assert_eq!((w[0], w[1]), (50.0, 50.0));
    // With velocities, only the joints moving towards their nearer limit are slowed.
    let w = joint_limit_weights(
        &[0.9, 0.9, -0.9],
        &[(-1.0, 1.0); 3],
        Some(&[1.0, -1.0, 1.0]),
        1e6,
    )
    .unwrap();
    assert!(w[0] > 1.0 && w[1] == 1.0 && w[2] == 1.0, "{w}");
    // Bad input.
    assert!(joint_limit_weights(&[0.0], &[(-1.0, 1.0); 2], None, 10.0).is_err());
    assert!(joint_limit_weights(&[0.0], &[(1.0, -1.0)], None, 10.0).is_err());
    assert!(joint_limit_weights(&[f64::NAN], &[(-1.0, 1.0)], None, 10.0).is_err());
    assert!(joint_limit_weights(&[0.0], &[(-1.0, 1.0)], None, 0.5).is_err());
    assert!(joint_limit_weights(&[0.0], &[(-1.0, 1.0)], Some(&[0.0, 1.0]), 10.0).is_err());
}

#[test]
fn joint_limit_weights_keep_a_redundant_joint_off_its_limit() {
    // x = q0 + q1 driven up by 0.5 at 0.5/s; joint 0 starts 0.1 below its limit of 1.
    let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let limits = [(-1.0, 1.0), (-2.0, 2.0)];
    let run = |weighted: bool| {
        let mut q = [0.9, 0.0];
        let mut last = [0.0; 2];
        let dt = 1e-3;
        for k in 1..=1000 {
            let target = 0.9 + 0.5 * k as f64 * dt;
            let v = DVector::from_vec(vec![0.5 + 20.0 * (target - 0.5 * dt - q[0] - q[1])]);
            let qd = if weighted {
                let w = joint_limit_weights(&q, &limits, Some(&last), 1e6).unwrap();
                weighted_dls_joint_velocity(&j, &v, 1e-3, &w).unwrap()
            } else {
                dls_joint_velocity(&j, &v, 1e-3).unwrap()
            };
            for i in 0..2 {
                q[i] = (q[i] + qd[i] * dt).clamp(limits[i].0, limits[i].1);
                last[i] = qd[i];
            }
        }
        q
    };
    let plain = run(false);
    let weighted = run(true);
    assert_eq!(
        plain[0], 1.0,
        "the plain DLS runs joint 0 into its limit: {plain:?}"
    );
    assert!(
        weighted[0] < 0.99,
        "the weighted one keeps it off: {weighted:?}"
    );
    // The weighted one tracks the task; the plain one lags, half of each step going to the
    // clamped joint (steady error 0.5 / 20 / 2 = 0.025 with this feedback gain).
    let lag = |q: [f64; 2]| 1.4 - q[0] - q[1];
    assert!(lag(weighted).abs() < 0.005, "{weighted:?}");
    assert!(lag(plain) > 0.02, "{plain:?}");
}
