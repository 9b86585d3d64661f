#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::around_cylinder;
#[cfg(feature = "serde")]
use grasp_lp::parse_grasp_file;
use grasp_lp::{
    Contact, EnvironmentContact, FerrariCanny, Grasp, GraspError, MarginConfig, MarginSolver,
};
use nalgebra::{Point3, Vector3, Vector6};

fn grasp() -> Grasp {
    Grasp::new(around_cylinder(&[0.0, 2.0, 4.0], 0.02), Point3::origin())
}

#[test]
fn bad_configs_are_errors_naming_the_field() {
    for (config, field) in [
        (
            MarginConfig {
                mu: 0.0,
                ..Default::default()
            },
            "mu",
        ),
        (
            MarginConfig {
                mu: -0.3,
                ..Default::default()
            },
            "mu",
        ),
        (
            MarginConfig {
                mu: f64::NAN,
                ..Default::default()
            },
            "mu",
        ),
        (
            MarginConfig {
                facets: 2,
                ..Default::default()
            },
            "facets",
        ),
        (
            MarginConfig {
                max_normal_force: 0.0,
                ..Default::default()
            },
            "max_normal_force",
        ),
        (
            MarginConfig {
                max_normal_force: -1.0,
                ..Default::default()
            },
            "max_normal_force",
        ),
        (
            MarginConfig {
                max_iterations: 0,
                ..Default::default()
            },
            "max_iterations",
        ),
        (
            MarginConfig {
                gap_tolerance: 0.0,
                ..Default::default()
            },
            "gap_tolerance",
        ),
    ] {
        let err = MarginSolver::new(config.clone()).unwrap_err();
        assert!(err.to_string().contains(field), "{err} should name {field}");
        assert!(FerrariCanny::new(config).is_err());
    }
}

#[test]
fn bad_grasps_are_errors() {
    let mut solver = MarginSolver::new(MarginConfig::default()).unwrap();
    let empty = Grasp::new(vec![], Point3::origin());
    assert_eq!(solver.solve(&empty).unwrap_err(), GraspError::NoContacts);
    for normal in [
        Vector3::zeros(),
        Vector3::new(f64::NAN, 0.0, 1.0),
        Vector3::new(f64::INFINITY, 0.0, 0.0),
    ] {
        let mut g = grasp();
        g.contacts[1].normal = normal;
        let err = solver.solve(&g).unwrap_err();
        assert!(
            matches!(
                err,
                GraspError::BadNormal {
                    which: "hand",
                    index: 1,
                    ..
                }
            ),
            "{err}"
        );
    }
    let mut g = grasp();
    g.contacts[2].position.x = f64::NAN;
    assert!(solver
        .solve(&g)
        .unwrap_err()
        .to_string()
        .contains("hand contact 2 position"));
    let mut g = grasp();
    g.reference_point.z = f64::NAN;
    assert!(solver.solve(&g).is_err());
    let mut g = grasp();
    g.external_wrench = Some(Vector6::repeat(f64::NAN));
    assert!(solver
        .solve(&g)
        .unwrap_err()
        .to_string()
        .contains("external_wrench"));
    let mut g = grasp();
    g.environment.push(EnvironmentContact {
        position: Point3::origin(),
        normal: Vector3::z(),
        mu: 0.0,
        max_normal_force: None,
    });
    assert!(solver.solve(&g).unwrap_err().to_string().contains("mu"));
    // After errors the solver still works.
    assert!(solver.solve(&grasp()).unwrap().eta > 0.0);
    let fc = FerrariCanny::new(MarginConfig::default()).unwrap();
    assert_eq!(fc.epsilon(&empty).unwrap_err(), GraspError::NoContacts);
    let _ = Contact {
        position: Point3::origin(),
        normal: Vector3::x(),
    };
}

#[cfg(feature = "serde")]
#[test]
fn bad_grasp_files_are_clear_errors() {
    let ok = r#"{"contacts": [{"position": [0.02, 0, 0], "normal": [-1, 0, 0]},
                              {"position": [-0.02, 0, 0], "normal": [1, 0, 0]}]}"#;
    let (g, c) = parse_grasp_file(ok).unwrap();
    assert_eq!(g.contacts.len(), 2);
    assert_eq!(c, MarginConfig::default());
    assert_eq!(g.reference_point, Point3::origin());
    for (text, needle) in [
        ("not json", "grasp file"),
        (r#"{"mu": 0.3}"#, "contacts"),
        (r#"{"contacts": []}"#, "no contacts"),
        (
            r#"{"contacts": [{"position": [0, 0, 0], "normal": [0, 0, 0]}]}"#,
            "normal",
        ),
        (
            r#"{"contacts": [{"position": [0, 0], "normal": [1, 0, 0]}]}"#,
            "grasp file",
        ),
        (
            r#"{"contacts": [{"position": [0, 0, 0], "normal": [1, 0, 0]}], "facets": 2}"#,
            "facets",
        ),
        (
            r#"{"contacts": [{"position": [0, 0, 0], "normal": [1, 0, 0]}], "formulation": "qp"}"#,
            "grasp file",
        ),
        (
            r#"{"contacts": [{"position": [0, 0, 0], "normal": [1, 0, 0]}], "frobnicate": 1}"#,
            "frobnicate",
        ),
    ] {
        let err = parse_grasp_file(text).unwrap_err().to_string();
        assert!(
            err.contains(needle),
            "{text}: {err} should mention {needle}"
        );
    }
}

#[cfg(feature = "serde")]
#[test]
fn out_of_range_facets_friction_and_forces_are_refused_before_solving() {
    let contact = r#""contacts": [{"position": [0, 0, 0], "normal": [1, 0, 0]}]"#;
    let env = |field: &str| {
        format!(
            r#"{{{contact}, "environment": [{{"position": [0, 0, 0], "normal": [0, 0, 1], {field}}}]}}"#
        )
    };
    for (text, needle) in [
        (
            format!(r#"{{{contact}, "facets": 1000000000000}}"#),
            "facets",
        ),
        (format!(r#"{{{contact}, "facets": 65}}"#), "facets"),
        (format!(r#"{{{contact}, "mu": 1e300}}"#), "mu"),
        (
            format!(r#"{{{contact}, "max_normal_force": 1e300}}"#),
            "max_normal_force",
        ),
        (env(r#""mu": 1e300"#), "environment contact mu"),
        (
            env(r#""mu": 1, "max_normal_force": 1e300"#),
            "environment contact max_normal_force",
        ),
    ] {
        let err = match parse_grasp_file(&text) {
            Err(e) => e.to_string(),
            Ok((grasp, config)) => grasp_lp::MarginSolver::new(config)
                .and_then(|mut s| s.solve(&grasp))
                .expect_err(&text)
                .to_string(),
        };
        assert!(err.contains(needle), "{text}: {err}");
    }
    // At the bounds the three-finger example still solves to an optimum.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/three_fingers.json"
    ))
    .unwrap()
    .replace("\"mu\": 0.3", "\"mu\": 10.0")
    .replace("\"facets\": 4", "\"facets\": 64")
    .replace("\"max_normal_force\": 10.0", "\"max_normal_force\": 1e6");
    let (grasp, config) = parse_grasp_file(&text).unwrap();
    assert_eq!((config.mu, config.facets), (10.0, 64));
    let solution = grasp_lp::MarginSolver::new(config)
        .unwrap()
        .solve(&grasp)
        .unwrap();
    assert!(solution.status.is_solved(), "{:?}", solution.status);
}

#[test]
fn statuses_say_how_the_solver_ended_in_words() {
    assert_eq!(grasp_lp::GraspStatus::Solved.to_string(), "solved");
    assert!(grasp_lp::GraspStatus::Infeasible
        .to_string()
        .starts_with("infeasible"));
}
