#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use perception_icp::{AxisSweep, PoseEstimator, RegistrationConfig, RegistrationPipeline};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

#[test]
fn previous_pose_as_prior_on_100_random_poses() {
    // Tracking: the prior is the previous estimate, here the truth perturbed by up to 15 deg
    // and 1 cm; alpha = 0 trusts it over RANSAC (no ground truth enters the pipeline).
    let pipeline = RegistrationPipeline::new(
        &common::model(),
        RegistrationConfig {
            alpha: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(20);
    let mut ok = 0;
    let mut worst: f64 = 0.0;
    for k in 0..100 {
        let truth = common::random_pose(&mut rng);
        let camera = common::camera_for(&truth, &mut rng);
        let scan = common::scan(&truth, camera, 0.0015, 300 + k);
        let axis = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        )
        .normalize();
        let turn = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(axis),
            rng.gen_range(0.0..15f64.to_radians()),
        );
        let shift = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        )
        .normalize()
            * rng.gen_range(0.0..0.01);
        let prior = Isometry3::from_parts(
            Translation3::from(truth.translation.vector + shift),
            turn * truth.rotation,
        );
        let est = pipeline.estimate(&scan, Some(prior)).unwrap();
        let (_, _, full, _) = common::errors(&truth, &est.world_from_object);
        worst = worst.max(full);
        if full < 3.0 {
            ok += 1;
        }
    }
    println!("full rotation within 3 deg: {ok}/100 (worst {worst:.2} deg)");
    assert!(ok >= 98, "{ok}/100");
}

/// `AxisSweep::keep_margin`: from a prior turned 60 deg about the axis (two sweep steps, out
/// of ICP's reach), the sweep with no margin finds the rotation the nub shows; with a margin
/// of 1 no candidate may replace the start, so the estimate stays near the prior's turn.
#[test]
fn sweep_keep_margin_decides_between_the_prior_and_the_nub() {
    let sweep = AxisSweep::new(Point3::origin(), Vector3::z_axis());
    let pipeline = |keep_margin: f64| {
        RegistrationPipeline::new(
            &common::model(),
            RegistrationConfig {
                alpha: 0.0,
                axis_sweep: Some(AxisSweep {
                    keep_margin,
                    ..sweep
                }),
                // The sweep's own choice: with hypotheses, their ranking has the last word.
                hypotheses: None,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let (free, kept) = (pipeline(0.0), pipeline(1.0));
    let mut rng = ChaCha12Rng::seed_from_u64(21);
    let (mut found, mut stayed) = (0, 0);
    for k in 0..10 {
        let truth = common::random_pose(&mut rng);
        let camera = common::camera_for(&truth, &mut rng);
        let scan = common::scan(&truth, camera, 0.0015, 900 + k);
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 60f64.to_radians());
        let prior = Isometry3::from_parts(truth.translation, truth.rotation * turn);
        let (_, about_free, _, _) = common::errors(
            &truth,
            &free.estimate(&scan, Some(prior)).unwrap().world_from_object,
        );
        let (_, about_kept, _, _) = common::errors(
            &truth,
            &kept.estimate(&scan, Some(prior)).unwrap().world_from_object,
        );
        found += usize::from(about_free < 5.0);
        stayed += usize::from(about_kept > 30.0);
    }
    println!("no margin: {found}/10 within 5 deg; margin 1: {stayed}/10 still beyond 30 deg");
    assert!(found >= 8, "{found}/10");
    assert!(stayed >= 8, "{stayed}/10");
}

#[test]
fn a_fit_below_min_fitness_is_poor_fit_and_the_threshold_is_checked() {
    let mut rng = ChaCha12Rng::seed_from_u64(21);
    let truth = common::random_pose(&mut rng);
    let camera = common::camera_for(&truth, &mut rng);
    let scan = common::scan(&truth, camera, 0.0015, 77);
    let with = |min_fitness: f64| {
        RegistrationPipeline::new(
            &common::model(),
            RegistrationConfig {
                alpha: 0.0,
                min_fitness,
                ..Default::default()
            },
        )
    };
    // From the true pose the fit is good: Ok at the default threshold, PoorFit when the
    // threshold asks for more than it reached.
    let ok = with(RegistrationConfig::default().min_fitness)
        .unwrap()
        .estimate(&scan, Some(truth))
        .unwrap();
    assert_eq!(
        ok.status,
        perception_icp::EstimateStatus::Ok,
        "{}",
        ok.fitness
    );
    let strict = with((ok.fitness + 0.01).min(1.0))
        .unwrap()
        .estimate(&scan, Some(truth))
        .unwrap();
    assert_eq!(strict.status, perception_icp::EstimateStatus::PoorFit);
    assert!(!strict.status.is_ok());
    for bad in [-0.1, 1.5, f64::NAN] {
        assert!(with(bad).is_err(), "{bad}");
    }
}
