//! The physics world holds, turns, and agrees with the kinematic model.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    segment, turn_targets, GraspConfig, HandScrewdriverModel, HandWorld, InitialState, SimConfig,
    Simulator, TaskLayout, WorldStatus,
};

fn world(grasp: GraspConfig) -> HandWorld {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    HandWorld::new(model, SimConfig::default(), grasp).expect("world")
}

#[test]
fn engine_link_poses_match_forward_kinematics_at_rest() {
    let mut w = world(GraspConfig {
        settle_secs: 0.0,
        ..GraspConfig::default()
    });
    let start = InitialState::random(3, &GraspConfig::default());
    let state = w.reset(&start).expect("reset");
    let kin = w.model().kinematics(&state.q).expect("fk");
    for link in 0..w.model().hand.links.len() {
        let engine = w.hand_link_pose(link).expect("link");
        let fk = kin.hand.world_from_link[link];
        assert!(
            (engine.translation.vector - fk.translation.vector).norm() < 1e-9,
            "link {link}"
        );
        assert!(engine.rotation.angle_to(&fk.rotation) < 1e-9, "link {link}");
    }
    let object = w.object_pose();
    let fk_object = w.model().world_from_object(&kin);
    assert!((object.translation.vector - fk_object.translation.vector).norm() < 1e-9);
    assert!(object.rotation.angle_to(&fk_object.rotation) < 1e-9);
    assert!((state.q[TaskLayout::YAW] - start.yaw).abs() < 1e-9);
}

/// Joint PD brings every finger joint within 0.01 rad of its target through free space in 1.5 s.
/// (The engine's links then sit up to about 1.2 mm from forward kinematics of the measured
/// joints: rapier's iterative impulse joints keep a residual separation; see the crate docs.)
#[test]
fn pd_brings_joints_to_targets_in_free_space() {
    let mut w = world(GraspConfig {
        settle_secs: 0.0,
        ..GraspConfig::default()
    });
    w.reset(&InitialState::nominal()).expect("reset");
    let mut open = InitialState::nominal().hand_q;
    for (i, v) in open.iter_mut().enumerate() {
        *v += if i % 4 == 0 { 0.1 } else { -0.3 };
    }
    w.set_joint_targets(&open).expect("targets");
    w.step(1.5).expect("step");
    let state = w.state();
    for (t, target) in open.iter().enumerate() {
        assert!(
            (state.q[t] - target).abs() < 0.01,
            "joint {t} at {} for target {target}",
            state.q[t]
        );
    }
}

/// Holds for 5 s; returns the orientation drift (rad) and, per finger, whether it ever lost
/// contact (sampled every 0.1 s).
fn hold_five_seconds(start: &InitialState) -> (f64, [bool; 3]) {
    let mut w = world(GraspConfig::default());
    w.reset(start).expect("reset");
    let before = w.object_pose();
    let mut lost = w.contacts().map(|c| !c.in_contact);
    for _ in 0..50 {
        let report = w.step(0.1).expect("step");
        assert_eq!(report.status, WorldStatus::Ok);
        for c in w.contacts() {
            lost[c.finger.index()] |= !c.in_contact;
        }
    }
    (w.object_pose().rotation.angle_to(&before.rotation), lost)
}

#[test]
fn nominal_grasp_holds_for_five_seconds() {
    let (drift, lost) = hold_five_seconds(&InitialState::nominal());
    assert!(drift < 0.02, "orientation drifted {drift} rad in 5 s");
    assert_eq!(
        lost, [false; 3],
        "a fingertip lost contact (index, middle, thumb)"
    );
}

/// Random starts: the handle fingers (middle, thumb) never let go and the median drift stays
/// under 0.02 rad. The index fingertip on the free-spinning cap does lose contact in some
/// starts (7 of 20 seeds when measured); see the crate docs.
#[test]
fn random_grasps_hold_the_handle_for_five_seconds() {
    let mut drifts = Vec::new();
    for seed in 0..8 {
        let (drift, lost) = hold_five_seconds(&InitialState::random(seed, &GraspConfig::default()));
        assert!(
            !lost[1] && !lost[2],
            "seed {seed}: middle or thumb lost contact"
        );
        drifts.push(drift);
    }
    drifts.sort_by(f64::total_cmp);
    let median = drifts[drifts.len() / 2];
    assert!(median < 0.02, "median drift {median} rad; all {drifts:?}");
}

#[test]
fn scripted_turn_turns_the_commanded_way_without_dropping() {
    let mut w = world(GraspConfig::default());
    let start = w.reset(&InitialState::nominal()).expect("reset").q[TaskLayout::YAW];
    let delta = -std::f64::consts::PI / 24.0;
    for step in 0..12 {
        let q = w.state().q;
        let (targets, _) = turn_targets(
            w.model(),
            &q,
            delta,
            w.grasp_config().grip_force_n,
            w.config().joint_stiffness,
        )
        .expect("turn targets");
        w.set_joint_targets(&targets).expect("targets");
        let report = w.step(1.0).expect("step");
        assert_eq!(
            report.status,
            WorldStatus::Ok,
            "step {step}: offset {}",
            report.handle_top_offset
        );
    }
    let turned = w.state().q[TaskLayout::YAW] - start;
    assert!(turned < -0.5, "turned only {turned} rad");
}

#[test]
fn link_contacts_agree_with_the_fingertip_report_and_show_the_other_links() {
    let mut w = world(GraspConfig::default());
    w.reset(&InitialState::nominal()).expect("reset");
    let links = w.link_contacts();
    let model = w.model();
    let name = |link: usize| model.hand.links[link].name.as_str();
    // The fingertip spheres' forces are the fingertip report's.
    for c in w.contacts() {
        let tip = ["index_ee", "middle_ee", "thumb_ee"][c.finger.index()];
        let listed: f64 = links
            .iter()
            .filter(|(link, other, _)| name(*link) == tip && *other == segment::SCREWDRIVER)
            .map(|e| e.2)
            .sum();
        assert!(
            (listed - c.normal_force).abs() < 1e-9,
            "{tip}: {listed} vs {}",
            c.normal_force
        );
    }
    // The middle finger and thumb press with their tips.
    for tip in ["middle_ee", "thumb_ee"] {
        assert!(
            links
                .iter()
                .any(|(l, o, f)| name(*l) == tip && *o == segment::SCREWDRIVER && *f > 0.5),
            "{tip}: {links:?}"
        );
    }
    // The known defect of issue 3 (see the crate docs): in the nominal grasp the index's
    // distal-link box, not its fingertip, carries the index's load on the cap. This asserts
    // the defect so that a fix shows up here.
    let knuckle: f64 = links
        .iter()
        .filter(|(l, o, _)| name(*l) == "link_3.0" && *o == segment::SCREWDRIVER)
        .map(|e| e.2)
        .sum();
    assert!(knuckle > 1.0, "link_3.0 carries {knuckle} N: {links:?}");
}
