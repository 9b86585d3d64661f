#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Point3, Vector3};
use perception_icp::{AxisSweep, PoseEstimator, RegistrationConfig, RegistrationPipeline};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

fn pipeline() -> RegistrationPipeline {
    let config = RegistrationConfig {
        axis_sweep: Some(AxisSweep::new(Point3::origin(), Vector3::z_axis())),
        ..Default::default()
    };
    RegistrationPipeline::new(&common::model(), config).unwrap()
}

#[test]
fn no_prior_on_100_random_poses() {
    let p = pipeline();
    let mut rng = ChaCha12Rng::seed_from_u64(10);
    let (mut axis_ok, mut about_ok, mut n) = (0, 0, 0);
    let mut total_ms = Vec::new();
    for k in 0..100 {
        let truth = common::random_pose(&mut rng);
        let camera = common::camera_for(&truth, &mut rng);
        let scan = common::scan(&truth, camera, 0.0015, 100 + k);
        let est = p.estimate(&scan, None).unwrap();
        let (axis, about, _, trans) = common::errors(&truth, &est.world_from_object);
        if axis < 1.0 && trans < 0.002 {
            axis_ok += 1;
        }
        if about < 5.0 {
            about_ok += 1;
        }
        n += 1;
        total_ms.push(est.stage_ms.total_ms);
        if axis >= 1.0 || about >= 5.0 {
            println!("pose {k}: axis {axis:.2} about {about:.2} trans {trans:.4} points {} status {:?} inliers {}", scan.len(), est.status, est.ransac_inliers);
        }
    }
    total_ms.sort_by(f64::total_cmp);
    println!(
        "axis+translation ok {axis_ok}/{n}, about-axis ok {about_ok}/{n}, median total {:.1} ms",
        total_ms[n / 2]
    );
}
