#![allow(clippy::expect_used, clippy::unwrap_used)]

//! The two corrections act on the plan's output: projection puts a fingertip the plan would
//! take off the screwdriver back into it, LP + DS starts that finger's attractor on the
//! surface.

use hand_sim::{InitialState, Simulator, HAND_TASK_DOF, TASK_DOF};
use nalgebra::Point3;
use screwdriver::{
    AttractorBase, Compliance, HandContactModel, LpDsConfig, LpDsCorrector, LpDsInput,
    ProjectionCorrector, TaskAssets,
};
use sdf_contact::ProjectorConfig;

/// The settled nominal grasp and an action that opens the index finger (joint 1 by -0.3 rad)
/// and closes the middle finger further (joint 5 by 0.2 rad).
fn grasp_and_opening_action(assets: &TaskAssets) -> ([f64; TASK_DOF], [f64; HAND_TASK_DOF]) {
    let mut world = assets.world().unwrap();
    let q = world.reset(&InitialState::nominal()).unwrap().q;
    let mut action = [0.0; HAND_TASK_DOF];
    action[1] = -0.3;
    action[5] = 0.2;
    (q, action)
}

fn with_action(q: &[f64; TASK_DOF], action: &[f64; HAND_TASK_DOF]) -> [f64; TASK_DOF] {
    let mut out = *q;
    for (o, a) in out.iter_mut().zip(action) {
        *o += a;
    }
    out
}

#[test]
fn projection_of_the_plan_presses_an_opened_fingertip_back_in_and_leaves_the_others() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let (q, action) = grasp_and_opening_action(&assets);
    let truth = HandContactModel::new(&assets.model, &assets.composite);
    let before = truth.gaps(&with_action(&q, &action)).unwrap();
    assert!(
        before[0].gap > 0.005,
        "the action opens the index: {}",
        before[0].gap
    );
    let depth = 0.004;
    let model = HandContactModel::new(&assets.model, &assets.composite)
        .one_sided()
        .pressing(depth)
        .unwrap();
    let projector = ProjectionCorrector::new(ProjectorConfig::default()).unwrap();
    let (targets, projection) = projector.correct_plan(&model, &q, &action).unwrap();
    assert!(projection.converged(), "{:?}", projection.status);
    let mut q_star = q;
    q_star[..HAND_TASK_DOF].copy_from_slice(&targets);
    let after = truth.gaps(&q_star).unwrap();
    let epsilon = ProjectorConfig::default().epsilon;
    println!(
        "index gap {:.4} -> {:.4} m; middle {:.4} -> {:.4}; thumb {:.4} -> {:.4}",
        before[0].gap, after[0].gap, before[1].gap, after[1].gap, before[2].gap, after[2].gap
    );
    assert!(
        before[1].gap < -depth,
        "the middle is deeper: {}",
        before[1].gap
    );
    assert!(
        before[2].gap > -depth,
        "the thumb is not: {}",
        before[2].gap
    );
    // The index and the thumb end `depth` inside, within the projection's epsilon.
    for f in [0, 2] {
        assert!(
            (after[f].gap + depth).abs() <= epsilon,
            "finger {f}: gap {} against -{depth} within {epsilon}",
            after[f].gap
        );
    }
    // The middle, already deeper, keeps the plan's targets.
    for j in 4..8 {
        assert!(
            (targets[j] - (q[j] + action[j])).abs() < 1e-9,
            "joint {j} moved"
        );
    }
}

#[test]
fn pressing_depth_must_be_finite_and_not_negative() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    for bad in [-0.001, f64::NAN, f64::INFINITY] {
        let e = HandContactModel::new(&assets.model, &assets.composite)
            .pressing(bad)
            .unwrap_err();
        assert!(e.to_string().contains("pressing depth"), "{e}");
    }
}

#[test]
fn lp_ds_starts_an_opened_fingers_attractor_on_the_surface() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let mut world = assets.world().unwrap();
    let q = world.reset(&InitialState::nominal()).unwrap().q;
    let (_, action) = grasp_and_opening_action(&assets);
    let planned_q = with_action(&q, &action);
    let mut planned = [0.0; HAND_TASK_DOF];
    planned.copy_from_slice(&planned_q[..HAND_TASK_DOF]);
    let commanded = world.commanded_targets();
    let report = world.contacts();
    let cm = HandContactModel::new(&assets.model, &assets.composite);
    assert!(cm.gaps(&q).unwrap()[0].gap < 0.005, "the index touches now");
    let planned_gaps = cm.gaps(&planned_q).unwrap();
    assert!(planned_gaps[0].gap > 0.005, "{}", planned_gaps[0].gap);
    let input = LpDsInput {
        q: &q,
        planned: &planned,
        commanded: &commanded,
        report: &report,
        reference_point: Point3::new(0.0, 0.0, 1.355),
        duration_secs: 1.0,
        held: [true; 3],
    };
    let run = |base| {
        let mut c = LpDsCorrector::new(LpDsConfig {
            base,
            ..LpDsConfig::default()
        })
        .unwrap();
        c.correct(&assets.model, &cm, &input).unwrap()
    };
    let (tip, contact) = (
        run(AttractorBase::PlannedTip),
        run(AttractorBase::PlannedContact),
    );
    assert_eq!(tip.forces, contact.forces, "the LP sees the same contacts");
    for (f, g) in planned_gaps.iter().enumerate() {
        let moved = contact.attractors[f] - tip.attractors[f];
        if g.gap > 0.0 {
            // Onto the surface along the normal, by the planned gap.
            assert!(
                (moved + g.outward_normal * g.gap).norm() < 1e-12,
                "finger {f}: moved {moved}, gap {}",
                g.gap
            );
        } else {
            assert_eq!(moved.norm(), 0.0, "finger {f} inside stays");
        }
    }
}

#[test]
fn lp_ds_rejects_a_hand_compliance_without_a_positive_joint_stiffness() {
    for bad in [0.0, -30.0, f64::NAN] {
        let e = LpDsCorrector::new(LpDsConfig {
            compliance: Compliance::Hand {
                joint_stiffness: bad,
            },
            ..LpDsConfig::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("joint stiffness"), "{e}");
    }
}
