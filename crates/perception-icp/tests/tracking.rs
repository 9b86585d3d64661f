#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use perception_icp::{PoseEstimator, RegistrationConfig, RegistrationPipeline};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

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
    let mut rng = StdRng::seed_from_u64(20);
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
