//! Property-based fuzzing of the URDF reader, with a fixed number of cases: arbitrary text and
//! mutated files (the shipped hand among them) never panic; a generated chain reads back with
//! its joints' kinds, limits, axes and damping; a file cut at any byte is an error or the same
//! robot. Found cases are kept in `proptest-regressions/fuzz_urdf.txt`.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{JointKind, RobotModel};
use proptest::prelude::*;

/// One generated joint: type, limits, axis, damping.
#[derive(Debug, Clone)]
struct GenJoint {
    kind: &'static str,
    lower: f64,
    span: f64,
    axis: [f64; 3],
    damping: f64,
}

fn joint() -> impl Strategy<Value = GenJoint> {
    let kind = prop_oneof![
        Just("revolute"),
        Just("continuous"),
        Just("prismatic"),
        Just("fixed")
    ];
    let axis = prop_oneof![
        Just([0.0, 0.0, 1.0]),
        Just([1.0, 0.0, 0.0]),
        Just([0.0, 0.6, 0.8])
    ];
    (kind, -3.0..0.0f64, 0.0..6.0f64, axis, 0.0..2.0f64).prop_map(
        |(kind, lower, span, axis, damping)| GenJoint {
            kind,
            lower,
            span,
            axis,
            damping,
        },
    )
}

/// A chain of links joined by `joints`, as URDF text.
fn chain(joints: &[GenJoint]) -> String {
    let mut text = String::from("<robot name=\"fuzz\">\n<link name=\"l0\"/>\n");
    for (i, j) in joints.iter().enumerate() {
        let [x, y, z] = j.axis;
        text.push_str(&format!(
            "<link name=\"l{}\"><inertial><mass value=\"0.1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link>\n<joint name=\"j{i}\" type=\"{}\"><parent link=\"l{i}\"/><child link=\"l{}\"/><origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/><axis xyz=\"{x} {y} {z}\"/><limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/><dynamics damping=\"{}\"/></joint>\n",
            i + 1,
            j.kind,
            i + 1,
            j.lower,
            j.lower + j.span,
            j.damping
        ));
    }
    text.push_str("</robot>\n");
    text
}

/// The model's joints as comparable values.
fn summary(model: &RobotModel) -> Vec<String> {
    model
        .joints
        .iter()
        .map(|j| {
            format!(
                "{} {:?} {:?} {:?} {}",
                j.name, j.kind, j.limits, j.axis, j.damping
            )
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = RobotModel::from_urdf_str("fuzz", &text);
        let _ = RobotModel::from_urdf_str("fuzz", &format!("<robot name=\"r\"><link name=\"a\"/>{text}</robot>"));
    }

    #[test]
    fn a_generated_chain_reads_back_its_joints(joints in proptest::collection::vec(joint(), 1..5)) {
        let model = RobotModel::from_urdf_str("chain", &chain(&joints)).unwrap();
        prop_assert_eq!(model.joints.len(), joints.len());
        for (got, want) in model.joints.iter().zip(&joints) {
            let kind = match want.kind {
                "revolute" => JointKind::Revolute,
                "continuous" => JointKind::Continuous,
                "prismatic" => JointKind::Prismatic,
                _ => JointKind::Fixed,
            };
            prop_assert_eq!(got.kind, kind);
            prop_assert_eq!(got.damping, want.damping);
            prop_assert!((got.axis.into_inner() - nalgebra::Vector3::from(want.axis)).norm() < 1e-12);
            if matches!(want.kind, "revolute" | "prismatic") {
                prop_assert_eq!((got.limits.lower, got.limits.upper), (want.lower, want.lower + want.span));
            }
        }
    }

    #[test]
    fn a_file_cut_at_any_byte_is_an_error_or_the_same_robot(joints in proptest::collection::vec(joint(), 1..3)) {
        let text = chain(&joints);
        let whole = summary(&RobotModel::from_urdf_str("whole", &text).unwrap());
        for cut in (0..text.len()).filter(|&c| text.is_char_boundary(c)) {
            if let Ok(model) = RobotModel::from_urdf_str("cut", &text[..cut]) {
                prop_assert_eq!(summary(&model), whole.clone(), "cut at {}", cut);
            }
        }
    }

    #[test]
    fn a_mutated_hand_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..8)) {
        let mut bytes = hand_sim::ALLEGRO_RIGHT_URDF.as_bytes().to_vec();
        for (at, byte, kind) in edits {
            let at = at % (bytes.len() + 1);
            match kind {
                0 if at < bytes.len() => bytes[at] = byte,
                1 => bytes.insert(at, byte),
                _ if at < bytes.len() => { bytes.remove(at); }
                _ => {}
            }
        }
        let _ = RobotModel::from_urdf_str("mutated", &String::from_utf8_lossy(&bytes));
    }
}
