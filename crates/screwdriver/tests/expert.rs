#![allow(clippy::expect_used, clippy::unwrap_used)]
//! The expert's turn per step against what it asks for.

use hand_sim::{InitialState, Simulator, TaskLayout};
use screwdriver::{
    ContactMode, ExpertConfig, HandContactModel, Stage, StageStep, StagedExpert, TaskAssets,
};

/// Mean turn (rad, positive in the goal's direction) of each of the first `steps` steps of
/// the expert over `seeds`, in a turn stage asking for pi/24 per step (the 12-step turn's
/// share of pi/2).
fn mean_turns(assets: &TaskAssets, expert: ExpertConfig, seeds: &[u64], steps: usize) -> Vec<f64> {
    let stage = Stage {
        mode: ContactMode::TURN,
        steps,
        turn: -std::f64::consts::PI / 24.0 * steps as f64,
    };
    let mut sums = vec![0.0; steps];
    for &seed in seeds {
        let contacts = HandContactModel::new(&assets.model, &assets.composite);
        let mut staged =
            StagedExpert::new(&assets.model, contacts, expert, assets.joint_stiffness()).unwrap();
        let mut world = assets.world().unwrap();
        let start = world
            .reset(&InitialState::random(seed, &assets.grasp))
            .unwrap();
        let yaw0 = start.q[TaskLayout::YAW];
        for (k, sum) in sums.iter_mut().enumerate() {
            let q = world.state().q;
            let at = StageStep::new(&stage, k, yaw0);
            let step = staged.step(&q, &at, None).unwrap();
            world.set_joint_targets(&step.targets).unwrap();
            let report = world.step(1.0).unwrap();
            assert!(!report.status.ends_episode(), "seed {seed} dropped");
            *sum -= world.state().q[TaskLayout::YAW] - q[TaskLayout::YAW]; // the goal is a negative yaw
        }
    }
    sums.iter().map(|s| s / seeds.len() as f64).collect()
}

/// Each step asks for pi/24 (the goal's share) plus what the last one left. Without the
/// rolling share, a fingertip centre carried round by the asked turn rolls the handle about
/// twice as far, and the next step has little left: measured over seeds 0-3, 0.25 and 0.02
/// rad for steps 0 and 1. With it, 0.14 and 0.14.
#[test]
fn with_rolling_fingertips_each_step_turns_about_what_it_asks() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let share = std::f64::consts::PI / 24.0;
    let seeds = [0, 1, 2, 3];
    let rolling = mean_turns(&assets, ExpertConfig::default(), &seeds, 2);
    let carried = mean_turns(
        &assets,
        ExpertConfig {
            rolling_fingertips: false,
            ..ExpertConfig::default()
        },
        &seeds,
        2,
    );
    println!("mean turns of steps 0 and 1: rolling {rolling:.3?}, carried {carried:.3?}");
    for (k, turn) in rolling.iter().enumerate() {
        assert!(
            (0.6 * share..1.4 * share).contains(turn),
            "rolling: step {k} turned {turn:.3} rad for {share:.3} asked"
        );
    }
    assert!(
        carried[0] > 1.5 * share,
        "carried: step 0 turned {:.3}",
        carried[0]
    );
    assert!(
        carried[1] < 0.5 * share,
        "carried: step 1 turned {:.3}",
        carried[1]
    );
}
