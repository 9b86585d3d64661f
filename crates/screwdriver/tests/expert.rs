#![allow(clippy::expect_used, clippy::unwrap_used)]
//! The expert's turn per step against what it asks for.

use screwdriver::{
    default_model_dir, ClosedLoop, DiffusionPlanner, ExpertConfig, LoopConfig, Method,
    PlannerConfig, TaskAssets,
};

/// Mean turn (rad, positive in the goal's direction) of each of the first `steps` steps of
/// the expert over `seeds`, asked for the episode's share of pi/24 per step (the goal of
/// 12 steps, pi/2, scaled to `steps`).
fn mean_turns(assets: &TaskAssets, expert: ExpertConfig, seeds: &[u64], steps: usize) -> Vec<f64> {
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let config = LoopConfig {
        steps,
        expert: ExpertConfig {
            goal_yaw: -std::f64::consts::PI / 24.0 * steps as f64,
            ..expert
        },
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(assets, &planner, config);
    let mut sums = vec![0.0; steps];
    for &seed in seeds {
        let record = closed_loop.run(Method::Expert, seed, seed).unwrap();
        assert_eq!(record.steps.len(), steps, "seed {seed} dropped");
        for (sum, s) in sums.iter_mut().zip(&record.steps) {
            *sum -= s.yaw_change; // the goal is a negative yaw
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
