#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{InitialState, Simulator, HAND_TASK_DOF};
use nalgebra::Point3;
use screwdriver::{
    GravityModel, HandContactModel, LpDsConfig, LpDsCorrector, LpDsInput, TaskAssets,
};

#[test]
fn lp_ds_on_a_settled_grasp_solves_and_its_ds_converges_to_the_attractors() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let mut world = assets.world().unwrap();
    let q = world.reset(&InitialState::nominal()).unwrap().q;
    let cm = HandContactModel::new(&assets.model, &assets.composite);
    let mut planned = [0.0; HAND_TASK_DOF];
    planned.copy_from_slice(&q[..HAND_TASK_DOF]);
    let commanded = world.commanded_targets();
    let report = world.contacts();
    let kin = assets.model.kinematics(&q).unwrap();
    let centre = assets.model.world_from_object(&kin) * Point3::new(0.0, 0.0, 0.15);
    let input = LpDsInput {
        q: &q,
        planned: &planned,
        commanded: &commanded,
        report: &report,
        reference_point: centre,
        duration_secs: 1.0,
    };
    for gravity in [None, Some(GravityModel::default())] {
        let mut lp_ds = LpDsCorrector::new(LpDsConfig {
            gravity,
            ..LpDsConfig::default()
        })
        .unwrap();
        let cmd = lp_ds.correct(&assets.model, &cm, &input).unwrap();
        assert_eq!(cmd.targets.len(), 50);
        let eta = cmd.eta.expect("the nominal grasp's LP solves");
        assert!(eta.is_finite() && eta >= 0.0, "{eta}");
        // Every LP force pushes into the object or is zero (a fingertip out of contact).
        let gaps = cm.gaps(&q).unwrap();
        for (f, g) in cmd.forces.iter().zip(&gaps) {
            assert!(
                f.dot(&-g.outward_normal) >= -1e-9,
                "force {f} against normal"
            );
        }
        // The DS ends within 1 mm of each attractor (fingertips of the last target).
        let mut q_end = q;
        q_end[..HAND_TASK_DOF].copy_from_slice(cmd.targets.last().unwrap());
        let tips = assets
            .model
            .fingertip_positions(&assets.model.kinematics(&q_end).unwrap());
        for (tip, a) in tips.iter().zip(&cmd.attractors) {
            assert!(
                (tip - a).norm() < 1e-3,
                "{} m from the attractor",
                (tip - a).norm()
            );
        }
    }
}
