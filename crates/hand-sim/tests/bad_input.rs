//! Bad URDFs and bad configurations give errors that name what is wrong.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{HandScrewdriverModel, HandSimError, RobotModel};
use nalgebra::Isometry3;

fn urdf(joints: &str) -> String {
    format!(r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{joints}</robot>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn error_text(source: &str, text: &str) -> String {
    match RobotModel::from_urdf_str(source, text) {
        Ok(_) => panic!("{source} should be rejected"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn missing_file_names_the_path() {
    let err = RobotModel::from_urdf_file("/nonexistent/robot.urdf").expect_err("missing");
    assert!(err.to_string().contains("/nonexistent/robot.urdf"), "{err}");
}

#[test]
fn malformed_xml_names_the_source() {
    let text = error_text("broken.urdf", "<robot name=\"r\"><link name=\"a\">");
    assert!(
        text.contains("broken.urdf") && text.contains("malformed"),
        "{text}"
    );
}

#[test]
fn unknown_parent_link_names_the_joint_and_link() {
    let text = error_text(
        "unknown.urdf",
        &urdf(&(joint("j1", "revolute", "ghost", "b") + &joint("j2", "revolute", "b", "c"))),
    );
    assert!(
        text.contains("unknown.urdf") && text.contains("j1") && text.contains("ghost"),
        "{text}"
    );
}

#[test]
fn cycle_is_rejected() {
    // a -> b -> c -> b would give b two parents; a pure cycle b -> c -> b leaves a as a lone root
    // with b, c unreachable.
    let text = error_text(
        "cycle.urdf",
        &urdf(&(joint("j1", "revolute", "b", "c") + &joint("j2", "revolute", "c", "b"))),
    );
    assert!(
        text.contains("cycle.urdf") && text.contains("cycle"),
        "{text}"
    );
    let text = error_text(
        "two_parents.urdf",
        &urdf(
            &(joint("j1", "revolute", "a", "b")
                + &joint("j2", "revolute", "b", "c")
                + &joint("j3", "revolute", "c", "b")),
        ),
    );
    assert!(text.contains("j3") && text.contains("parent"), "{text}");
}

#[test]
fn unsupported_joint_type_names_the_joint() {
    let text = error_text(
        "floating.urdf",
        &urdf(&(joint("free", "floating", "a", "b") + &joint("j2", "revolute", "b", "c"))),
    );
    assert!(
        text.contains("free") && text.contains("unsupported"),
        "{text}"
    );
}

#[test]
fn mesh_collision_names_the_link() {
    let text = error_text(
        "mesh.urdf",
        r#"<robot name="r"><link name="body"><collision><geometry><mesh filename="x.stl"/></geometry></collision></link></robot>"#,
    );
    assert!(text.contains("body") && text.contains("x.stl"), "{text}");
}

#[test]
fn wrong_length_or_nan_q_is_an_error() {
    let m = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    assert!(matches!(
        m.kinematics(&[0.0; 15]),
        Err(HandSimError::WrongLength {
            expected: 16,
            got: 15,
            ..
        })
    ));
    let mut q = HandScrewdriverModel::default_task_q();
    q[3] = f64::NAN;
    assert!(matches!(
        m.kinematics(&q),
        Err(HandSimError::NonFinite { index: 3, .. })
    ));
    assert!(m
        .hand
        .forward_kinematics(&Isometry3::identity(), &[0.0; 3])
        .is_err());
    let mut short = [0.0; 4];
    assert!(m.hand.clamp_to_limits(&mut short).is_err());
}

#[test]
fn unknown_names_are_errors() {
    let m = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    assert!(m.hand.link_index("no_such_link").is_err());
    assert!(m.hand.dof_index("palm_link").is_err());
}

/// `urdf` with joint j1 (a -> b) given by `j1` and a plain j2 (b -> c).
fn with_j1(j1: &str) -> String {
    urdf(&format!("{j1}{}", joint("j2", "revolute", "b", "c")))
}

#[test]
fn non_finite_or_garbled_numbers_name_the_element() {
    let origin = |xyz: &str| {
        with_j1(&format!(
            r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="{xyz}"/>
               <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        ))
    };
    for (xyz, what) in [
        ("0 nan 0", "not finite"),
        ("inf 0 0", "not finite"),
        ("0 zero 0.0204 1", "4 values"),
        ("0 zero 0.0204", "not a number"),
        ("0 0", "2 values"),
    ] {
        let text = error_text("origin.urdf", &origin(xyz));
        assert!(
            text.contains("origin.urdf") && text.contains("j1") && text.contains(what),
            "{xyz}: {text}"
        );
    }
}

#[test]
fn a_revolute_joint_needs_finite_limits() {
    let no_limit = with_j1(
        r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#,
    );
    let text = error_text("nolimit.urdf", &no_limit);
    assert!(text.contains("j1") && text.contains("<limit>"), "{text}");
    for limit in [
        r#"lower="nan" upper="1" effort="1" velocity="1""#,
        r#"lower="-1" upper="1" effort="-1" velocity="1""#,
    ] {
        let bad = with_j1(&format!(
            r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit {limit}/></joint>"#
        ));
        let text = error_text("limit.urdf", &bad);
        assert!(text.contains("j1") && text.contains("<limit"), "{text}");
    }
    // A <limit> with no bounds (urdf-rs would read them as 0 and 0, freezing the joint), or
    // with one of them, is refused naming the missing bound.
    for (limit, missing) in [
        (r#"effort="1" velocity="1""#, "lower"),
        (r#"lower="-1" effort="1" velocity="1""#, "upper"),
        (r#"upper="1" effort="1" velocity="1""#, "lower"),
    ] {
        let bad = with_j1(&format!(
            r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit {limit}/></joint>"#
        ));
        let text = error_text("bounds.urdf", &bad);
        assert!(
            text.contains("j1") && text.contains("both bounds") && text.contains(missing),
            "{limit}: {text}"
        );
    }
    // A continuous or fixed joint needs none.
    let fine = with_j1(
        r#"<joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#,
    );
    assert!(RobotModel::from_urdf_str("fine.urdf", &fine).is_ok());
}

#[test]
fn negative_mass_or_damping_and_twice_named_joints_are_errors() {
    let mass = |value: &str| {
        format!(
            r#"<robot name="r"><link name="a"><inertial><mass value="{value}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#
        )
    };
    for value in ["-1", "nan"] {
        let text = error_text("mass.urdf", &mass(value));
        assert!(
            text.contains("link \"a\"") && text.contains("mass"),
            "{text}"
        );
    }
    let damping = with_j1(
        r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="-0.1"/></joint>"#,
    );
    let text = error_text("damping.urdf", &damping);
    assert!(text.contains("j1") && text.contains("damping"), "{text}");
    let twice = urdf(&(joint("j1", "revolute", "a", "b") + &joint("j1", "revolute", "b", "c")));
    let text = error_text("twice.urdf", &twice);
    assert!(
        text.contains("joint \"j1\"") && text.contains("defined twice"),
        "{text}"
    );
}
