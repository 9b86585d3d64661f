//! The physics world holds, turns, and agrees with the kinematic model.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    segment, GraspClosingConfig, HandScrewdriverModel, HandWorld, InitialState, SimConfig,
    Simulator, TaskLayout, WorldStatus,
};

fn world(grasp: GraspClosingConfig) -> HandWorld {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    HandWorld::new(model, SimConfig::default(), grasp).expect("world")
}

#[test]
fn engine_link_poses_match_forward_kinematics_at_rest() {
    let mut w = world(GraspClosingConfig {
        settle_secs: 0.0,
        ..GraspClosingConfig::default()
    });
    let start = InitialState::random(3, &GraspClosingConfig::default());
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
/// (The engine's links then sit within about 1 um of forward kinematics of the measured joints;
/// 1.2 mm on the thumb tip before `SimConfig::joint_off_axis_inertia`.)
#[test]
fn pd_brings_joints_to_targets_in_free_space() {
    let mut w = world(GraspClosingConfig {
        settle_secs: 0.0,
        ..GraspClosingConfig::default()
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

/// Under grip the engine's links stay where forward kinematics of the measured joints puts
/// them: within 0.5 mm after a settled grasp (measured: 0.14-0.16 mm; about 2 mm on the thumb
/// before `joint_off_axis_inertia`).
#[test]
fn gripping_links_stay_on_forward_kinematics() {
    let mut w = world(GraspClosingConfig::default());
    for seed in 0..3 {
        let state = w
            .reset(&InitialState::random(seed, &GraspClosingConfig::default()))
            .expect("reset");
        let kin = w.model().kinematics(&state.q).expect("fk");
        for link in 0..w.model().hand.links.len() {
            let engine = w.hand_link_pose(link).expect("link");
            let offset = (engine.translation.vector
                - kin.hand.world_from_link[link].translation.vector)
                .norm();
            assert!(
                offset < 5e-4,
                "seed {seed}: {} sits {offset} m from forward kinematics",
                w.model().hand.links[link].name
            );
        }
        assert!(w.contacts().iter().all(|c| c.in_contact), "seed {seed}");
    }
}

/// Holds for 5 s; returns the orientation drift (rad) and, per finger, whether it ever lost
/// contact (sampled every 0.1 s).
fn hold_five_seconds(w: &mut HandWorld, start: &InitialState) -> (f64, [bool; 3]) {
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
    let mut w = world(GraspClosingConfig::default());
    let (drift, lost) = hold_five_seconds(&mut w, &InitialState::nominal());
    assert!(drift < 0.02, "orientation drifted {drift} rad in 5 s");
    assert_eq!(
        lost, [false; 3],
        "a fingertip lost contact (index, middle, thumb)"
    );
}

#[test]
fn link_contacts_agree_with_the_fingertip_report_and_show_the_other_links() {
    let mut w = world(GraspClosingConfig::default());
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
    // The index presses with its tip too, and no distal-link box touches the screwdriver.
    assert!(
        links
            .iter()
            .any(|(l, o, f)| name(*l) == "index_ee" && *o == segment::SCREWDRIVER && *f > 0.5),
        "index_ee: {links:?}"
    );
    for (l, o, f) in &links {
        assert!(
            !(["link_3.0", "link_7.0", "link_15.0"].contains(&name(*l))
                && *o == segment::SCREWDRIVER),
            "{} touches the screwdriver with {f} N",
            name(*l)
        );
    }
}

/// With `distal_links_touch_object` on, the index's distal-link box digs into the cap top in
/// the reference default pose and carries the index's load: the reason it is off by default.
#[test]
fn distal_boxes_on_the_object_take_the_index_load_from_its_tip() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let config = SimConfig {
        distal_links_touch_object: true,
        ..SimConfig::default()
    };
    let mut w = HandWorld::new(model, config, GraspClosingConfig::default()).expect("world");
    w.reset(&InitialState::nominal()).expect("reset");
    let model = w.model();
    let force_on = |link: &str| -> f64 {
        w.link_contacts()
            .iter()
            .filter(|(l, o, _)| model.hand.links[*l].name == link && *o == segment::SCREWDRIVER)
            .map(|e| e.2)
            .sum()
    };
    let (knuckle, tip) = (force_on("link_3.0"), force_on("index_ee"));
    assert!(
        knuckle > 1.0 && knuckle > 5.0 * tip,
        "box {knuckle} N, tip {tip} N"
    );
}
