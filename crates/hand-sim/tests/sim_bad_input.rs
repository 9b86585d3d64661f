//! Bad input to the world and the camera gives errors that name it; limits are clamped.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    CameraConfig, DepthCamera, GraspClosingConfig, HandScrewdriverModel, HandSimError, HandWorld,
    InitialState, SimConfig, Simulator,
};

fn world() -> HandWorld {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default()).expect("world")
}

#[test]
fn targets_of_wrong_length_or_nan_are_errors() {
    let mut w = world();
    let before = w.commanded_targets();
    let err = w.set_joint_targets(&[0.0; 5]).expect_err("5 targets");
    assert!(err.to_string().contains("joint targets"), "{err}");
    let mut t = [0.5; 12];
    t[7] = f64::NAN;
    assert!(matches!(
        w.set_joint_targets(&t),
        Err(HandSimError::NonFinite { index: 7, .. })
    ));
    assert_eq!(
        w.commanded_targets(),
        before,
        "a rejected command must not change the targets"
    );
}

#[test]
fn out_of_limit_targets_are_clamped_and_reported() {
    let mut w = world();
    let mut t = InitialState::nominal().hand_q;
    t[1] = 9.0;
    t[8] = -9.0;
    let report = w.set_joint_targets(&t).expect("targets");
    assert_eq!(report.clamped, vec![1, 8]);
    assert_eq!(report.targets[1], 1.61);
    assert_eq!(report.targets[8], 0.263);
    // A 16-entry task q is accepted; its object entries are ignored.
    let mut q = [0.3; 16];
    q[14] = 100.0;
    assert!(w.set_joint_targets(&q).expect("task q").clamped.is_empty());
}

#[test]
fn negative_or_nan_duration_is_an_error() {
    let mut w = world();
    for d in [-1.0, f64::NAN, f64::INFINITY] {
        let err = w.step(d).expect_err("bad duration");
        assert!(err.to_string().contains("duration"), "{err}");
    }
    assert_eq!(w.state().time_secs, 0.0);
}

#[test]
fn bad_camera_configs_are_errors() {
    let bad = [
        CameraConfig {
            width: 0,
            ..CameraConfig::default()
        },
        CameraConfig {
            height: 0,
            ..CameraConfig::default()
        },
        CameraConfig {
            fov_y_deg: 0.0,
            ..CameraConfig::default()
        },
        CameraConfig {
            fov_y_deg: -10.0,
            ..CameraConfig::default()
        },
        CameraConfig {
            fov_y_deg: 180.0,
            ..CameraConfig::default()
        },
        CameraConfig {
            near_m: 0.0,
            ..CameraConfig::default()
        },
        CameraConfig {
            target: CameraConfig::default().eye,
            ..CameraConfig::default()
        },
        CameraConfig {
            depth_noise_std_m: f64::NAN,
            ..CameraConfig::default()
        },
    ];
    for config in bad {
        let err = DepthCamera::new(config).expect_err("bad camera");
        assert!(err.to_string().contains("camera"), "{err}");
    }
}

#[test]
fn bad_sim_configs_are_errors() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let bad = [
        SimConfig {
            dt_secs: 0.0,
            ..SimConfig::default()
        },
        SimConfig {
            dt_secs: f64::NAN,
            ..SimConfig::default()
        },
        SimConfig {
            solver_iterations: 0,
            ..SimConfig::default()
        },
        SimConfig {
            joint_stiffness: -1.0,
            ..SimConfig::default()
        },
        SimConfig {
            target_ramp_fraction: Some(1.5),
            ..SimConfig::default()
        },
    ];
    for config in bad {
        assert!(HandWorld::new(model.clone(), config, GraspClosingConfig::default()).is_err());
    }
    let grasp = GraspClosingConfig {
        grip_force_n: f64::NAN,
        ..GraspClosingConfig::default()
    };
    assert!(HandWorld::new(model, SimConfig::default(), grasp).is_err());
}

#[test]
fn nan_initial_state_is_an_error() {
    let mut w = world();
    let mut start = InitialState::nominal();
    start.yaw = f64::NAN;
    assert!(w.reset(&start).is_err());
}

#[test]
fn world_statuses_read_as_words() {
    use hand_sim::{EngineWarning, WorldStatus};
    assert_eq!(WorldStatus::Dropped.to_string(), "dropped");
    let warned = WorldStatus::Warned(EngineWarning::ContactBufferFull);
    assert_eq!(warned.to_string(), "contact buffer full");
    assert_eq!(EngineWarning::ContactBufferFull.to_string(), warned.name());
}
