#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{FingertipContact, InitialState, Simulator, HAND_TASK_DOF, TASK_DOF};
use nalgebra::Point3;
use screwdriver::{
    GravityModel, HandContactModel, LpDsCommand, LpDsConfig, LpDsCorrector, LpDsInput, TaskAssets,
};

/// The nominal settled grasp, planned to stay where it is, and what LP + DS starts from.
struct Nominal {
    assets: TaskAssets,
    q: [f64; TASK_DOF],
    planned: [f64; HAND_TASK_DOF],
    commanded: [f64; HAND_TASK_DOF],
    report: [FingertipContact; 3],
    centre: Point3<f64>,
}

impl Nominal {
    fn new() -> Self {
        let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
        let mut world = assets.world().unwrap();
        let q = world.reset(&InitialState::nominal()).unwrap().q;
        let mut planned = [0.0; HAND_TASK_DOF];
        planned.copy_from_slice(&q[..HAND_TASK_DOF]);
        let commanded = world.commanded_targets();
        let report = world.contacts();
        let kin = assets.model.kinematics(&q).unwrap();
        let centre = assets.model.world_from_object(&kin) * Point3::new(0.0, 0.0, 0.15);
        Self {
            assets,
            q,
            planned,
            commanded,
            report,
            centre,
        }
    }

    fn input(&self) -> LpDsInput<'_> {
        LpDsInput {
            q: &self.q,
            planned: &self.planned,
            commanded: &self.commanded,
            report: &self.report,
            reference_point: self.centre,
            duration_secs: 1.0,
            held: [true; 3],
        }
    }

    fn contact_model(&self) -> HandContactModel<'_> {
        HandContactModel::new(&self.assets.model, &self.assets.composite)
    }

    /// The last target's fingertips are within 1 mm of the attractors.
    fn assert_reaches_attractors(&self, cmd: &LpDsCommand) {
        let mut q_end = self.q;
        q_end[..HAND_TASK_DOF].copy_from_slice(cmd.targets.last().unwrap());
        let model = &self.assets.model;
        let tips = model.fingertip_positions(&model.kinematics(&q_end).unwrap());
        for (tip, a) in tips.iter().zip(&cmd.attractors) {
            assert!(
                (tip - a).norm() < 1e-3,
                "{} m from the attractor",
                (tip - a).norm()
            );
        }
    }
}

#[test]
fn lp_ds_on_a_settled_grasp_solves_and_its_ds_converges_to_the_attractors() {
    let nominal = Nominal::new();
    let (assets, q) = (&nominal.assets, nominal.q);
    let cm = nominal.contact_model();
    let input = nominal.input();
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
        nominal.assert_reaches_attractors(&cmd);
    }
}

#[test]
fn the_joint_limit_weights_take_the_press_off_the_thumbs_base_joint() {
    // The thumb's base joint (task index 8) carries the turn: a turning step raises it
    // towards its upper limit (1.5 rad), which ends the turn when reached. Here the plan
    // raises it by 0.15 rad from the nominal grasp; with the weights, the DS reaches the same
    // fingertip targets with less of that joint.
    let mut nominal = Nominal::new();
    nominal.planned[8] += 0.15;
    let cm = nominal.contact_model();
    let input = nominal.input();
    let assets = &nominal.assets;
    let commanded = nominal.commanded;
    let upper = assets.model.task_limits()[8].1;
    let run = |limit_weights: bool| {
        let mut lp_ds = LpDsCorrector::new(LpDsConfig {
            limit_weights,
            ..LpDsConfig::default()
        })
        .unwrap();
        lp_ds.correct(&assets.model, &cm, &input).unwrap()
    };
    let (plain, weighted) = (run(false), run(true));
    // Both reach the same attractors (the weights change only which joints move).
    for cmd in [&plain, &weighted] {
        nominal.assert_reaches_attractors(cmd);
    }
    let rise = |cmd: &LpDsCommand| cmd.targets.last().unwrap()[8] - commanded[8];
    eprintln!(
        "joint 8 from {:.4} (limit {upper}): plain {:+.4}, weighted {:+.4}",
        commanded[8],
        rise(&plain),
        rise(&weighted)
    );
    assert!(
        rise(&plain) > 0.0,
        "the plain step raises it: {}",
        rise(&plain)
    );
    // Measured: plain +0.106 rad, weighted +0.052 (0.49 of it).
    assert!(
        rise(&weighted) < 0.7 * rise(&plain),
        "weighted {} against plain {}",
        rise(&weighted),
        rise(&plain)
    );
}
