#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::{around_cylinder, random_grasps};
use grasp_lp::{FerrariCanny, Grasp, GraspQuality, MarginConfig, MarginSolver, WrenchSpace};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

#[test]
fn ferrari_canny_and_the_margin_agree_on_force_closure() {
    for space in [WrenchSpace::Planar, WrenchSpace::Spatial] {
        let config = MarginConfig {
            wrench_space: space,
            mu: 0.5,
            ..Default::default()
        };
        let mut metrics: Vec<Box<dyn GraspQuality>> = vec![
            Box::new(MarginSolver::new(config.clone()).unwrap()),
            Box::new(FerrariCanny::new(config.clone()).unwrap()),
        ];
        let (mut closed, mut open) = (0, 0);
        for grasp in random_grasps(200, 4) {
            let eta = metrics[0].quality(&grasp).unwrap().value;
            let eps = metrics[1].quality(&grasp).unwrap().value;
            if eta.abs() < 1e-5 && eps < 1e-6 {
                open += 1;
            } else if eta > 1e-5 && eps > 1e-6 {
                closed += 1;
            } else {
                panic!("{space:?}: eta {eta} epsilon {eps} disagree on {grasp:?}");
            }
        }
        println!("{space:?}: {closed} force-closed, {open} not (both metrics)");
        assert!(closed > 0);
    }
}

#[test]
fn ferrari_canny_is_invariant_to_moving_the_whole_grasp_and_grows_with_friction() {
    let third = std::f64::consts::TAU / 3.0;
    let grasp = Grasp::new(
        around_cylinder(&[0.1, third, 2.0 * third - 0.2], 0.02),
        Point3::origin(),
    );
    let config = MarginConfig {
        wrench_space: WrenchSpace::Spatial,
        ..Default::default()
    };
    let fc = FerrariCanny::new(config.clone()).unwrap();
    let eps = fc.epsilon(&grasp).unwrap();
    assert!(eps > 0.0);
    // A translation keeps every contact frame: epsilon is unchanged. So does a turn about z
    // for horizontal normals (the frames' tangent z x n turns with them); in the plane that is
    // every rigid motion. A general rotation turns the pyramids about their normals (the
    // tangent comes from a world axis), which changes a polyhedral metric a little.
    let shift = Translation3::new(0.3, -0.1, 1.2);
    let moved = transform(
        &grasp,
        &Isometry3::from_parts(shift, UnitQuaternion::identity()),
    );
    assert!((fc.epsilon(&moved).unwrap() - eps).abs() < 1e-12);
    let planar = FerrariCanny::new(MarginConfig {
        wrench_space: WrenchSpace::Planar,
        ..config.clone()
    })
    .unwrap();
    let turned = transform(
        &grasp,
        &Isometry3::from_parts(shift, UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0)),
    );
    let (a, b) = (
        planar.epsilon(&grasp).unwrap(),
        planar.epsilon(&turned).unwrap(),
    );
    assert!(a > 0.0 && (a - b).abs() < 1e-9, "{a} vs {b}");
    let more = FerrariCanny::new(MarginConfig { mu: 0.6, ..config })
        .unwrap()
        .epsilon(&grasp)
        .unwrap();
    assert!(more > eps, "{more} vs {eps}");
}

fn transform(grasp: &Grasp, pose: &Isometry3<f64>) -> Grasp {
    Grasp::new(
        grasp
            .contacts
            .iter()
            .map(|c| grasp_lp::Contact {
                position: pose * c.position,
                normal: pose * c.normal,
            })
            .collect(),
        pose * grasp.reference_point,
    )
}

#[test]
fn ferrari_canny_of_one_finger_is_zero() {
    let grasp = Grasp::new(
        vec![grasp_lp::Contact {
            position: Point3::new(0.02, 0.0, 0.0),
            normal: -Vector3::x(),
        }],
        Point3::origin(),
    );
    assert_eq!(
        FerrariCanny::new(MarginConfig::default())
            .unwrap()
            .epsilon(&grasp)
            .unwrap(),
        0.0
    );
}

#[test]
fn ferrari_canny_refuses_an_enumeration_too_large() {
    let angles: Vec<f64> = (0..10).map(|i| i as f64 * 0.6).collect();
    let grasp = Grasp::new(around_cylinder(&angles, 0.02), Point3::origin());
    let config = MarginConfig {
        wrench_space: WrenchSpace::Spatial,
        facets: 8,
        ..Default::default()
    };
    let err = FerrariCanny::new(config)
        .unwrap()
        .epsilon(&grasp)
        .unwrap_err();
    assert!(err.to_string().contains("facet candidates"), "{err}");
}
