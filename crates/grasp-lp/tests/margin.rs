#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::{around_cylinder, random_grasps, worst_violation};
#[cfg(feature = "serde")]
use grasp_lp::parse_grasp_file;
use grasp_lp::{
    ConeModel, Contact, EnvironmentContact, Formulation, Grasp, GraspStatus, MarginConfig,
    MarginSolver, WrenchSpace,
};
use nalgebra::{Point3, Vector3, Vector6};

fn solve(grasp: &Grasp, config: MarginConfig) -> grasp_lp::GraspSolution {
    MarginSolver::new(config).unwrap().solve(grasp).unwrap()
}

#[test]
fn symmetric_three_finger_grasp_has_the_hand_derived_margin() {
    // Pure normal forces f n_i balance (sum of n_i = 0, radial so no torque). Each facet row
    // gives mu f_n - d_j . f_t <= mu f_n, so eta <= mu n_f, reached at f_n = n_f, f_t = 0.
    // The paper's rows give f_n - mu |.| <= f_n: eta = n_f. The exact cone: mu f_n - eta >=
    // |f_t| gives mu n_f as well.
    let third = std::f64::consts::TAU / 3.0;
    let grasp = Grasp::new(
        around_cylinder(&[0.0, third, 2.0 * third], 0.02),
        Point3::origin(),
    );
    for (config, expected) in [
        (MarginConfig::default(), 3.0),
        (
            MarginConfig {
                cone: ConeModel::Paper,
                ..Default::default()
            },
            10.0,
        ),
        (
            MarginConfig {
                formulation: Formulation::Socp,
                ..Default::default()
            },
            3.0,
        ),
        (
            MarginConfig {
                wrench_space: WrenchSpace::Spatial,
                facets: 8,
                ..Default::default()
            },
            3.0,
        ),
    ] {
        let s = solve(&grasp, config.clone());
        assert_eq!(s.status, GraspStatus::Solved);
        assert!((s.eta - expected).abs() < 1e-6, "{config:?}: eta {}", s.eta);
        for (f, c) in s.forces.iter().zip(&grasp.contacts) {
            assert!((f.dot(&c.normal) - config.max_normal_force).abs() < 1e-5 || expected < 10.0);
        }
    }
}

#[test]
fn antipodal_pair_is_force_closed_in_the_plane_only_inside_the_cone() {
    // Two contacts at (+-R, 0) whose normals are tilted by alpha from the line between them.
    // Balance with two contacts forces f along that line, so f_t / f_n = tan(alpha) and the
    // margin is f_n (mu - tan alpha) = n_f (mu - tan alpha) while tan(alpha) < mu, else 0.
    let config = MarginConfig::default();
    for alpha_deg in [0.0f64, 5.0, 10.0, 15.0, 20.0, 25.0] {
        let alpha = alpha_deg.to_radians();
        let contacts = vec![
            Contact {
                position: Point3::new(0.02, 0.0, 0.0),
                normal: Vector3::new(-alpha.cos(), alpha.sin(), 0.0),
            },
            Contact {
                position: Point3::new(-0.02, 0.0, 0.0),
                normal: Vector3::new(alpha.cos(), alpha.sin(), 0.0),
            },
        ];
        let s = solve(&Grasp::new(contacts, Point3::origin()), config.clone());
        let expected = (config.max_normal_force * (config.mu - alpha.tan())).max(0.0);
        assert!(s.status.is_solved(), "{alpha_deg}: {:?}", s.status);
        assert!(
            (s.eta - expected).abs() < 1e-6,
            "alpha {alpha_deg} deg: eta {} expected {expected}",
            s.eta
        );
        assert_eq!(s.eta > 1e-6, alpha.tan() < config.mu, "alpha {alpha_deg}");
    }
}

#[test]
fn every_solution_satisfies_its_constraints_on_1000_random_grasps() {
    let configs = [
        MarginConfig::default(),
        MarginConfig {
            facets: 8,
            wrench_space: WrenchSpace::Spatial,
            ..Default::default()
        },
        MarginConfig {
            cone: ConeModel::Paper,
            ..Default::default()
        },
        MarginConfig {
            formulation: Formulation::Socp,
            mu: 0.6,
            ..Default::default()
        },
        // mu > 1: the normal row is no longer implied by the cone rows and is kept.
        MarginConfig {
            mu: 1.5,
            ..Default::default()
        },
    ];
    let mut solvers: Vec<_> = configs
        .iter()
        .map(|c| MarginSolver::new(c.clone()).unwrap())
        .collect();
    let mut worst: f64 = 0.0;
    for (k, grasp) in random_grasps(1000, 1).iter().enumerate() {
        let i = k % configs.len();
        let s = solvers[i].solve(grasp).unwrap();
        assert_eq!(s.status, GraspStatus::Solved, "grasp {k} config {i}");
        let v = worst_violation(grasp, &configs[i], &s);
        worst = worst.max(v);
        assert!(v < 1e-7, "grasp {k} config {i}: violation {v:e}");
    }
    println!("worst constraint violation over 1000 grasps: {worst:.2e}");
}

#[cfg(feature = "serde")]
#[test]
fn lp_optimum_matches_scipy_highs_on_50_grasps() {
    let fixtures: Vec<serde_json::Value> =
        serde_json::from_str(include_str!("fixtures/lp_optima.json")).unwrap();
    assert_eq!(fixtures.len(), 50);
    let mut worst: f64 = 0.0;
    for (k, f) in fixtures.iter().enumerate() {
        let mut file = f.clone();
        file.as_object_mut().unwrap().remove("eta");
        let (grasp, config) = parse_grasp_file(&file.to_string()).unwrap();
        let s = solve(&grasp, config);
        let expected = f["eta"].as_f64().unwrap();
        worst = worst.max((s.eta - expected).abs());
        assert!(
            (s.eta - expected).abs() < 1e-6,
            "grasp {k}: {} vs scipy {expected}",
            s.eta
        );
    }
    println!("worst |eta - eta_scipy| over 50 grasps: {worst:.2e}");
}

#[test]
fn exact_cone_lies_inside_the_pyramid_and_fine_pyramids_approach_it() {
    for grasp in random_grasps(30, 2) {
        let socp = solve(
            &grasp,
            MarginConfig {
                formulation: Formulation::Socp,
                ..Default::default()
            },
        )
        .eta;
        let k4 = solve(&grasp, MarginConfig::default()).eta;
        let k64 = solve(
            &grasp,
            MarginConfig {
                facets: 64,
                ..Default::default()
            },
        )
        .eta;
        // The facet rows bound the circle from outside: a larger feasible set.
        assert!(socp <= k4 + 1e-6 && socp <= k64 + 1e-6, "{socp} {k4} {k64}");
        assert!(
            k64 - socp <= 0.01 * socp.max(0.1),
            "k=64 {k64} vs exact {socp}"
        );
    }
}

#[test]
fn reusing_the_solver_gives_the_same_answer_as_a_new_one() {
    let mut reused = MarginSolver::new(MarginConfig::default()).unwrap();
    for grasp in random_grasps(20, 3) {
        let a = reused.solve(&grasp).unwrap();
        let b = solve(&grasp, MarginConfig::default());
        // The optimal forces need not be unique (and the reused solver keeps the first grasp's
        // equilibration), so compare the optimum, and check the reused forces themselves.
        assert!((a.eta - b.eta).abs() < 1e-7, "{} vs {}", a.eta, b.eta);
        assert!(worst_violation(&grasp, &MarginConfig::default(), &a) < 1e-7);
    }
    // A different contact count rebuilds the structure.
    let two = Grasp::new(
        around_cylinder(&[0.0, std::f64::consts::PI], 0.02),
        Point3::origin(),
    );
    assert!((reused.solve(&two).unwrap().eta - 3.0).abs() < 1e-6);
}

#[test]
fn a_new_normal_force_limit_is_solved_in_place_as_a_new_solver_would() {
    let mut reused = MarginSolver::new(MarginConfig::default()).unwrap();
    for (i, grasp) in random_grasps(40, 5).iter().enumerate() {
        // A limit that changes every solve, as the task's measured grip does.
        let limit = 0.5 + 0.37 * i as f64;
        reused.set_max_normal_force(limit).unwrap();
        let config = MarginConfig {
            max_normal_force: limit,
            ..MarginConfig::default()
        };
        let a = reused.solve(grasp).unwrap();
        let b = solve(grasp, config.clone());
        assert!(a.status.is_solved(), "{i}: {:?}", a.status);
        assert!((a.eta - b.eta).abs() < 1e-7, "{i}: {} vs {}", a.eta, b.eta);
        // Balance, the cones and Eq. 18's new limit hold.
        assert!(worst_violation(grasp, &config, &a) < 1e-7, "{i}");
    }
    for bad in [0.0, -1.0, f64::NAN, 2e6] {
        let err = reused.set_max_normal_force(bad).unwrap_err().to_string();
        assert!(err.contains("max_normal_force"), "{bad}: {err}");
    }
    assert_eq!(reused.config().max_normal_force, 0.5 + 0.37 * 39.0);
}

/// The screwdriver held by three fingers on its handle, gravity at its centre of mass, and its
/// tip on the table.
fn held_screwdriver(with_table: bool, weight_n: f64) -> Grasp {
    let third = std::f64::consts::TAU / 3.0;
    let mut contacts = around_cylinder(&[0.0, third, 2.0 * third], 0.02);
    for c in &mut contacts {
        c.position.z = 0.15;
    }
    let com = Point3::new(0.0, 0.0, 0.13);
    Grasp {
        contacts,
        reference_point: com,
        environment: if with_table {
            vec![EnvironmentContact {
                position: Point3::origin(),
                normal: Vector3::z(),
                mu: 1.0,
                max_normal_force: None,
            }]
        } else {
            vec![]
        },
        external_wrench: Some(Vector6::new(0.0, 0.0, -weight_n, 0.0, 0.0, 0.0)),
    }
}

#[test]
fn environment_support_and_gravity_enter_the_balance() {
    let config = MarginConfig {
        wrench_space: WrenchSpace::Spatial,
        max_normal_force: 1.0,
        ..Default::default()
    };
    // Three fingers with n_f = 1 N and mu = 0.3 lift at most about 0.9 N: 100 N is infeasible
    // without the table, and a status, not a panic.
    let alone = solve(&held_screwdriver(false, 100.0), config.clone());
    assert_eq!(alone.status, GraspStatus::Infeasible);
    let supported = solve(&held_screwdriver(true, 100.0), config.clone());
    assert!(
        supported.status.is_solved() && supported.eta > 0.0,
        "{supported:?}"
    );
    // The table carries the weight.
    assert!(
        (supported.environment_forces[0].z - 100.0).abs() < 1e-5,
        "{:?}",
        supported.environment_forces
    );
    // A light screwdriver held by friction alone: still force-closed, with a smaller margin
    // than without gravity.
    let light = solve(&held_screwdriver(false, 0.3), config.clone());
    let weightless = solve(&held_screwdriver(false, 0.0), config.clone());
    assert!(light.status.is_solved() && light.eta > 0.0 && light.eta < weightless.eta);
    let total: Vector3<f64> = light.forces.iter().sum();
    assert!(
        (total.z - 0.3).abs() < 1e-6,
        "fingers lift the weight: {total}"
    );
}

#[test]
fn no_force_closure_gives_zero_margin() {
    // All three fingers push the same way: only lambda = 0 balances.
    let contacts = (0..3)
        .map(|i| Contact {
            position: Point3::new(0.01 * i as f64, 0.0, 0.0),
            normal: Vector3::x(),
        })
        .collect();
    let s = solve(
        &Grasp::new(contacts, Point3::origin()),
        MarginConfig::default(),
    );
    assert!(s.status.is_solved());
    assert!(s.eta.abs() < 1e-7, "{}", s.eta);
}
