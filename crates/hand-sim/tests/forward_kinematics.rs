//! Forward kinematics against positions computed by hand.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use approx::assert_relative_eq;
use hand_sim::{Finger, HandScrewdriverModel, RobotModel, TaskLayout};
use nalgebra::{Isometry3, Point3, Rotation3, Vector3};

const PLANAR_ARM: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>"#;

fn model() -> HandScrewdriverModel {
    HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets load")
}

#[test]
fn planar_arm_matches_closed_form() {
    let arm = RobotModel::from_urdf_str("arm", PLANAR_ARM).expect("parses");
    assert_eq!(arm.dof(), 2);
    let hand = arm.link_index("hand").expect("link");
    for (a, b) in [(0.0, 0.0), (0.5, -0.3), (1.2, 2.0), (-2.5, 0.7)] {
        let poses = arm
            .forward_kinematics(&Isometry3::identity(), &[a, b])
            .expect("fk");
        let p = poses.world_from_link[hand].translation.vector;
        let expected = Vector3::new(
            0.3 * f64::cos(a) + 0.2 * f64::cos(a + b),
            0.3 * f64::sin(a) + 0.2 * f64::sin(a + b),
            0.1,
        );
        assert_relative_eq!(p, expected, epsilon = 1e-12);
    }
}

/// Index contact point in the palm frame at q = 0, written out from REFERENCE.md: j0 at
/// (0, 0.0435, -0.001542) rolled -0.0873 rad; j1, j2, j3 stacked 0.0204, 0.054, 0.0384 along z;
/// tip frame at (-0.013, 0, 0.016) with rpy (pi/2, 0, pi/2), contact 0.03 along its y (= the
/// distal link's z).
#[test]
fn index_fingertip_at_zero_matches_hand_computation() {
    let m = model();
    let q = [0.0; 16];
    let mut shifted = m.clone();
    shifted.mounting.world_from_palm = Isometry3::identity();
    let kin = shifted.kinematics(&q).expect("fk");
    let tip = shifted.fingertip_positions(&kin)[Finger::Index.index()];
    let along = Vector3::new(-0.013, 0.0, 0.0204 + 0.054 + 0.0384 + 0.016 + 0.03);
    let expected = Vector3::new(0.0, 0.0435, -0.001542)
        + Rotation3::from_axis_angle(&Vector3::x_axis(), -0.0873) * along;
    assert_relative_eq!(tip.coords, expected, epsilon = 1e-9);
}

/// Middle finger with j1 = pi/2 and the other joints 0: the finger beyond j1 points along the
/// palm's +x (flexion about y turns z into x).
#[test]
fn middle_fingertip_flexed_matches_hand_computation() {
    let mut m = model();
    m.mounting.world_from_palm = Isometry3::identity();
    let mut q = [0.0; 16];
    q[TaskLayout::finger_range(Finger::Middle).start + 1] = std::f64::consts::FRAC_PI_2;
    let kin = m.kinematics(&q).expect("fk");
    let tip = m.fingertip_positions(&kin)[Finger::Middle.index()];
    // j1 at z = 0.0007 + 0.0204; beyond it the local (x, z) maps to world (z, -x).
    let beyond = Vector3::new(-0.013, 0.0, 0.054 + 0.0384 + 0.046);
    let expected = Vector3::new(beyond.z, 0.0, 0.0007 + 0.0204 - beyond.x);
    assert_relative_eq!(tip.coords, expected, epsilon = 1e-9);
}

#[test]
fn screwdriver_top_follows_roll_pitch_yaw() {
    let m = model();
    let mut q = HandScrewdriverModel::default_task_q();
    for (roll, pitch, yaw) in [(0.0, 0.0, 0.0), (0.1, -0.05, 1.0), (-0.3, 0.2, -2.0)] {
        q[TaskLayout::ROLL] = roll;
        q[TaskLayout::PITCH] = pitch;
        q[TaskLayout::YAW] = yaw;
        let kin = m.kinematics(&q).expect("fk");
        let world_from_object = m.world_from_object(&kin);
        let top = world_from_object * Point3::new(0.0, 0.0, 0.2);
        let expected = Vector3::new(0.0, 0.0, 1.205)
            + Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
                * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
                * Vector3::new(0.0, 0.0, 0.2);
        assert_relative_eq!(top.coords, expected, epsilon = 1e-12);
        // The nub's end at yaw: (0.05, 0, 0.1) turned about the handle axis.
        let nub = world_from_object * Point3::new(0.05, 0.0, 0.1);
        let expected_nub = Vector3::new(0.0, 0.0, 1.205)
            + Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
                * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
                * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
                * Vector3::new(0.05, 0.0, 0.1);
        assert_relative_eq!(nub.coords, expected_nub, epsilon = 1e-12);
    }
}

#[test]
fn default_pose_puts_fingertips_near_the_handle() {
    let m = model();
    let kin = m
        .kinematics(&HandScrewdriverModel::default_task_q())
        .expect("fk");
    let object_from_world = m.world_from_object(&kin).inverse();
    for tip in m.fingertip_positions(&kin) {
        let p = object_from_world * tip;
        // Within 3 cm of the handle's top half, outside it.
        assert!(p.z > 0.1 && p.z < 0.24, "tip height {p}");
        assert!((p.x * p.x + p.y * p.y).sqrt() < 0.05, "tip radial {p}");
    }
}

#[test]
fn task_and_robot_coordinates_round_trip() {
    let m = model();
    let q: Vec<f64> = (0..16).map(|i| 0.01 * i as f64).collect();
    let hand_q = m.hand_q(&q).expect("hand q");
    assert_eq!(&hand_q[8..12], &m.ring_parked);
    let back = m
        .task_q(&hand_q, &m.screwdriver_q(&q).expect("object q"))
        .expect("task q");
    assert_eq!(back.to_vec(), q);
}

#[test]
fn clamping_reports_what_it_clamped() {
    let m = model();
    let mut q = HandScrewdriverModel::default_task_q();
    q[0] = 5.0;
    q[9] = -5.0;
    q[TaskLayout::YAW] = 100.0;
    let clamped = m.clamp_task_q(&mut q).expect("clamp");
    assert_eq!(clamped, vec![0, 9]);
    assert_eq!(q[0], 0.47);
    assert_eq!(q[9], -0.105);
    assert_eq!(q[TaskLayout::YAW], 100.0);
}

#[test]
fn the_embedded_reference_is_the_packaged_urdfs() {
    let packaged = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let from_files = HandScrewdriverModel::load(&packaged).expect("the package's assets load");
    let embedded = HandScrewdriverModel::reference().expect("the embedded URDFs load");
    let q = HandScrewdriverModel::default_task_q();
    let (a, b) = (
        from_files.kinematics(&q).unwrap(),
        embedded.kinematics(&q).unwrap(),
    );
    for (tip_a, tip_b) in from_files
        .fingertip_positions(&a)
        .iter()
        .zip(embedded.fingertip_positions(&b))
    {
        assert_eq!(
            tip_a, &tip_b,
            "the same fingertip from the file and the embedded text"
        );
    }
    assert_eq!(
        std::fs::read_to_string(packaged.join("allegro_right.urdf")).unwrap(),
        hand_sim::ALLEGRO_RIGHT_URDF
    );
}
