//! One behaviour suite, run on every engine built in: rapier always, MuJoCo with
//! `--features mujoco`. Each check takes the world as `&mut dyn Simulator`, so both engines
//! answer the same questions through the one interface the task crate uses.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    segment, turn_targets, CameraConfig, DepthCamera, GraspClosingConfig, HandScrewdriverModel,
    HandWorld, InitialState, SimConfig, Simulator, TaskLayout, WorldStatus,
};
use nalgebra::Point3;
use rayon::prelude::*;

fn model() -> HandScrewdriverModel {
    HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets")
}

fn rapier() -> Box<dyn Simulator> {
    Box::new(
        HandWorld::new(model(), SimConfig::default(), GraspClosingConfig::default())
            .expect("world"),
    )
}

#[cfg(feature = "mujoco")]
fn mujoco() -> Box<dyn Simulator> {
    Box::new(
        hand_sim::MujocoWorld::new(
            model(),
            hand_sim::MujocoConfig::default(),
            GraspClosingConfig::default(),
        )
        .expect("world"),
    )
}

/// Holds a settled grasp for 5 s; the orientation drift (rad) and, per finger, whether it
/// ever lost contact (sampled every 0.1 s).
fn hold_five_seconds(w: &mut dyn Simulator, start: &InitialState) -> (f64, [bool; 3]) {
    w.reset(start).expect("reset");
    let before = w.object_pose();
    let mut lost = w.contacts().map(|c| !c.in_contact);
    for _ in 0..50 {
        let report = w.step(0.1).expect("step");
        assert_eq!(report.status, WorldStatus::Ok, "{}", w.engine());
        for c in w.contacts() {
            lost[c.finger.index()] |= !c.in_contact;
        }
    }
    (w.object_pose().rotation.angle_to(&before.rotation), lost)
}

/// 200 random starts hold 5 s: no fingertip loses contact, the orientation drifts under
/// 0.02 rad. Two worlds, one per core.
fn random_grasps_hold(make: fn() -> Box<dyn Simulator>) {
    let grasp = GraspClosingConfig::default();
    let failures: Vec<String> = (0..2u64)
        .into_par_iter()
        .flat_map_iter(|half| {
            let mut w = make();
            (half * 100..half * 100 + 100)
                .filter_map(|seed| {
                    let (drift, lost) =
                        hold_five_seconds(w.as_mut(), &InitialState::random(seed, &grasp));
                    (lost != [false; 3] || drift >= 0.02)
                        .then(|| format!("seed {seed}: drift {drift:.4} rad, lost {lost:?}"))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The scripted turn (fingertips rotated about the handle by -pi/24 a step for 12 steps)
/// turns the screwdriver the commanded way, by more than 0.5 rad, without dropping it.
fn scripted_turn_turns_the_commanded_way(make: fn() -> Box<dyn Simulator>) {
    let model = model();
    let grasp = GraspClosingConfig::default();
    let mut w = make();
    let start = w.reset(&InitialState::nominal()).expect("reset").q[TaskLayout::YAW];
    for step in 0..12 {
        let q = w.state().q;
        let (targets, _) = turn_targets(
            &model,
            &q,
            -std::f64::consts::PI / 24.0,
            grasp.grip_force_n,
            w.joint_stiffness(),
        )
        .expect("turn targets");
        w.set_joint_targets(&targets).expect("targets");
        let report = w.step(1.0).expect("step");
        assert_eq!(report.status, WorldStatus::Ok, "{} step {step}", w.engine());
    }
    let turned = w.state().q[TaskLayout::YAW] - start;
    assert!(turned < -0.5, "{}: turned only {turned} rad", w.engine());
}

/// The default camera sees the handle at the image centre, the hand and the table, and the
/// screwdriver's pixels back-project to within 1 mm of its surface.
fn camera_sees_the_handle(make: fn() -> Box<dyn Simulator>) {
    let mut w = make();
    w.reset(&InitialState::random(3, &GraspClosingConfig::default()))
        .expect("reset");
    let mut cam = DepthCamera::new(CameraConfig {
        depth_noise_std_m: 0.0,
        ..CameraConfig::default()
    })
    .expect("camera");
    let (depth, ids) = cam.render(&w.render_primitives());
    let screwdriver = ids
        .ids
        .iter()
        .filter(|&&id| id == segment::SCREWDRIVER)
        .count();
    assert!(
        screwdriver > 500,
        "{}: {screwdriver} screwdriver pixels",
        w.engine()
    );
    assert!(
        ids.ids.iter().any(|&id| segment::is_hand(id)),
        "{}: no hand pixel",
        w.engine()
    );
    assert!(
        ids.ids.contains(&segment::TABLE),
        "{}: no table pixel",
        w.engine()
    );
    let centre = ids.get(256, 256).or(ids.get(255, 255));
    assert_eq!(centre, Some(segment::SCREWDRIVER), "{}", w.engine());
    // A handle pixel lies on the handle's cylinder (radius 0.02 m about the object's z axis).
    let object_from_world = w.object_pose().inverse();
    let mut worst: f64 = 0.0;
    for v in (0..ids.height).step_by(7) {
        for u in (0..ids.width).step_by(7) {
            if ids.get(u, v) != Some(segment::SCREWDRIVER) {
                continue;
            }
            let Some(z) = depth.get(u, v) else { continue };
            let camera_point = cam.intrinsics().back_project(u as f64, v as f64, z);
            let p = object_from_world * (cam.world_from_camera() * camera_point);
            if p.z > 0.105 && p.z < 0.195 {
                worst = worst.max((p.x.hypot(p.y) - 0.02).abs());
            }
        }
    }
    assert!(
        worst < 1e-3,
        "{}: handle pixel {worst} m off the surface",
        w.engine()
    );
}

/// After a reset every fingertip reports a contact with the screwdriver: a positive normal
/// force, a point on the fingertip sphere, and a normal pointing away from the handle axis.
fn contacts_are_reported(make: fn() -> Box<dyn Simulator>) {
    let model = model();
    let mut w = make();
    for seed in 0..5 {
        let state = w
            .reset(&InitialState::random(seed, &GraspClosingConfig::default()))
            .expect("reset");
        let kin = model.kinematics(&state.q).expect("kinematics");
        let tips = model.fingertip_positions(&kin);
        let pose = w.object_pose();
        for c in w.contacts() {
            let f = c.finger.index();
            assert!(
                c.in_contact,
                "{} seed {seed}: finger {f} not in contact",
                w.engine()
            );
            assert_eq!(c.body, segment::SCREWDRIVER);
            assert!(
                c.normal_force > 0.1,
                "{} seed {seed}: force {}",
                w.engine(),
                c.normal_force
            );
            let from_centre = (c.world_point - tips[f]).norm();
            assert!(
                (from_centre - model.fingertip_radius).abs() < 2e-3,
                "{} seed {seed}: contact point {from_centre} m from the tip centre",
                w.engine()
            );
            let local = pose.inverse() * c.world_point;
            let axis_point = pose * Point3::new(0.0, 0.0, local.z);
            let away = (c.world_point - axis_point).normalize();
            assert!(
                c.world_normal.dot(&away) > 0.5 || local.z > 0.199,
                "{} seed {seed}: finger {f} normal {:?} does not point away from the axis",
                w.engine(),
                c.world_normal
            );
        }
    }
}

/// Bad input is refused the same way by every engine.
fn bad_input_is_refused(make: fn() -> Box<dyn Simulator>) {
    let mut w = make();
    assert!(w.set_joint_targets(&[0.0; 5]).is_err());
    assert!(w.set_joint_targets(&[f64::NAN; 12]).is_err());
    assert!(w.step(-1.0).is_err());
    assert!(w.step(f64::NAN).is_err());
    let mut start = InitialState::nominal();
    start.yaw = f64::INFINITY;
    assert!(w.reset(&start).is_err());
    let report = w.set_joint_targets(&[10.0; 12]).expect("clamped");
    assert_eq!(report.clamped.len(), 12);
}

macro_rules! suite {
    ($engine:ident $(, $cfg:meta)?) => {
        mod $engine {
            $(#[$cfg])?
            #[test]
            fn random_grasps_hold_for_five_seconds() {
                super::random_grasps_hold(super::$engine);
            }
            $(#[$cfg])?
            #[test]
            fn scripted_turn_turns_the_commanded_way() {
                super::scripted_turn_turns_the_commanded_way(super::$engine);
            }
            $(#[$cfg])?
            #[test]
            fn camera_sees_the_handle() {
                super::camera_sees_the_handle(super::$engine);
            }
            $(#[$cfg])?
            #[test]
            fn contacts_are_reported() {
                super::contacts_are_reported(super::$engine);
            }
            $(#[$cfg])?
            #[test]
            fn bad_input_is_refused() {
                super::bad_input_is_refused(super::$engine);
            }
        }
    };
}

suite!(rapier);
#[cfg(feature = "mujoco")]
suite!(mujoco);

/// MuJoCo's warnings become the step's status: a time step far too long for the fingers'
/// stiffness blows the state up, MuJoCo warns of a bad acceleration and resets, and the step
/// reports `Warned(Unstable)`, which ends an episode; the world then refuses to go on until
/// it is reset.
#[cfg(feature = "mujoco")]
#[test]
fn mujoco_instability_is_a_status_not_silence() {
    use hand_sim::{EngineWarning, MujocoConfig, MujocoWorld};
    let mut config = MujocoConfig::default();
    config.sim.dt_secs = 0.05;
    config.sim.joint_stiffness = 1e6;
    config.sim.max_joint_torque = 1e6;
    config.contact_time_constant = 0.1;
    let mut w = MujocoWorld::new(model(), config, GraspClosingConfig::default()).expect("world");
    let mut targets = InitialState::nominal().hand_q;
    let mut status = WorldStatus::Ok;
    for k in 0..40 {
        for t in targets.iter_mut() {
            *t = if k % 2 == 0 { -0.4 } else { 1.5 };
        }
        w.set_joint_targets(&targets).expect("targets");
        status = w.step(0.5).expect("step").status;
        if status != WorldStatus::Ok {
            break;
        }
    }
    assert_eq!(status, WorldStatus::Warned(EngineWarning::Unstable));
    assert!(status.ends_episode());
    assert_eq!(w.step(1.0).expect("step").physics_steps, 0);
}
