#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{CameraConfig, DepthCamera, InitialState, Simulator};
use screwdriver::{nearest_branch, roll_pitch_yaw, PoseTracker, TaskAssets};
use sdf_contact::Sdf;

#[test]
fn segmented_cloud_lies_on_the_true_surface_and_the_first_estimate_is_close() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let mut world = assets.world().unwrap();
    for seed in [3, 4] {
        world
            .reset(&InitialState::random(seed, &assets.grasp))
            .unwrap();
        let camera = CameraConfig::default();
        let mut tracker = PoseTracker::new(
            &assets.composite,
            camera,
            assets.model.mounting.world_from_screwdriver_base,
        )
        .unwrap();
        let mut renderer = DepthCamera::new(camera).unwrap();
        let (depth, seg) = renderer.render(&world.render_primitives());
        let cloud = tracker.segmented_cloud(&depth, &seg).unwrap();
        assert!(cloud.len() > 500, "{} points", cloud.len());
        let object_from_world = world.object_pose().inverse();
        let mut worst: f64 = 0.0;
        for p in &cloud.points {
            worst = worst.max(assets.composite.distance(&(object_from_world * p)).abs());
        }
        // 1 mm depth noise (about 4.5 sigma along a ray at most) plus the engine's cylinder.
        assert!(
            worst < 0.006,
            "seed {seed}: a point {worst} m off the surface"
        );
        let (estimate, rpy) = tracker.register(&cloud).unwrap();
        let (roll, pitch, yaw) = roll_pitch_yaw(&world.object_pose());
        assert!(
            (rpy[0] - roll).abs() < 1f64.to_radians(),
            "roll {} vs {roll}",
            rpy[0]
        );
        assert!(
            (rpy[1] - pitch).abs() < 1f64.to_radians(),
            "pitch {} vs {pitch}",
            rpy[1]
        );
        let yaw_error = rpy[2] - nearest_branch(yaw, rpy[2], 2);
        assert!(
            yaw_error.abs() < 3f64.to_radians(),
            "seed {seed}: yaw error {yaw_error}"
        );
        // Inliers (within the fine stage's 2.5 mm gate) fit to the depth noise (1 mm) plus the
        // point-to-point error of a 3000-point model cloud (about 2.4 mm between points).
        assert!(
            estimate.inlier_rmse < 0.002,
            "inlier RMSE {}",
            estimate.inlier_rmse
        );
        assert!(estimate.fitness > 0.5, "fitness {}", estimate.fitness);
        // The first yaw is on the half-turn branch nearest 0.
        assert!(rpy[2].abs() <= std::f64::consts::FRAC_PI_2 + 1e-9);
    }
}

/// First frames of test trials whose global registration fit under MIN_FITNESS (0.14-0.18,
/// 7-67 deg off, in the campaign of commit 73c3804): the upright prior is tried and kept.
#[test]
fn a_first_estimate_that_fits_badly_is_redone_from_the_upright_prior() {
    // The fitness of the good first frames of the validation trials (0.3 and up).
    const MIN_FITNESS: f64 = 0.3;
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let mut world = assets.world().unwrap();
    for seed in [27, 31, 60, 114] {
        world
            .reset(&InitialState::random(seed, &assets.grasp))
            .unwrap();
        let camera = CameraConfig {
            noise_seed: seed,
            ..CameraConfig::default()
        };
        let mut tracker = PoseTracker::sharing(
            assets.registration().unwrap(),
            camera,
            assets.model.mounting.world_from_screwdriver_base,
        )
        .unwrap();
        let obs = tracker.observe(&world).unwrap();
        let (roll, pitch, yaw) = roll_pitch_yaw(&world.object_pose());
        let yaw_error = obs.rpy[2] - nearest_branch(yaw, obs.rpy[2], 2);
        println!(
            "seed {seed}: fitness {:.3}, errors roll {:.2} pitch {:.2} yaw {:.2} deg",
            obs.estimate.fitness,
            (obs.rpy[0] - roll).to_degrees(),
            (obs.rpy[1] - pitch).to_degrees(),
            yaw_error.to_degrees()
        );
        assert!(
            obs.estimate.fitness >= MIN_FITNESS,
            "seed {seed}: fitness {}",
            obs.estimate.fitness
        );
        assert!((obs.rpy[0] - roll).abs() < 1f64.to_radians(), "seed {seed}");
        assert!(
            (obs.rpy[1] - pitch).abs() < 1f64.to_radians(),
            "seed {seed}"
        );
    }
}

/// The fingertips' turn about the handle's axis between frames: the smallest of three turns
/// the same way (a held finger turns with the handle), 0 when they disagree (a finger lifted
/// the other way), bounded by MAX_FINGERTIP_TURN; about the pose's own axis, wherever it is.
#[test]
fn the_fingertips_turn_is_the_smallest_common_turn_about_the_axis() {
    use nalgebra::{Isometry3, Point3, Vector3};
    use screwdriver::{fingertip_turn, MAX_FINGERTIP_TURN};
    let pose = Isometry3::new(
        Vector3::new(0.1, -0.05, 0.02),
        Vector3::new(0.05, -0.03, 0.4),
    );
    let tip = |angle: f64, height: f64| {
        pose * Point3::new(0.03 * angle.cos(), 0.03 * angle.sin(), height)
    };
    let before = [tip(0.0, 0.15), tip(2.0, 0.12), tip(4.0, 0.18)];
    let turned = |d: [f64; 3]| {
        [
            tip(d[0], 0.15),
            tip(2.0 + d[1], 0.12),
            tip(4.0 + d[2], 0.18),
        ]
    };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(close(
        fingertip_turn(&pose, &before, &turned([0.1; 3])),
        0.1
    ));
    assert!(close(
        fingertip_turn(&pose, &before, &turned([-0.1, -0.3, -0.12])),
        -0.1
    ));
    assert!(close(
        fingertip_turn(&pose, &before, &turned([0.1, -0.5, 0.1])),
        0.0
    ));
    assert!(close(
        fingertip_turn(&pose, &before, &turned([0.5; 3])),
        MAX_FINGERTIP_TURN
    ));
    // Moving along the axis or towards it is no turn.
    let slid = [tip(0.0, 0.17), tip(2.0, 0.10), tip(4.0, 0.18)];
    assert!(close(fingertip_turn(&pose, &before, &slid), 0.0));
}
