//! One episode of a method in the closed loop, printing its steps: each step the depth camera
//! sees the scene (hand-sim), the screwdriver's pose is estimated (perception-icp), the
//! diffusion plan (diffusion-traj, made at step 0) is corrected by the method (sdf-contact,
//! or grasp-lp + ds-attractor), and the hand executes it in the simulation.
//!
//! `cargo run --release --example closed_loop -- [METHOD] [SEED] [STEPS]` (default lp-ds, 0,
//! 12; methods: baseline, projection, lp-ds, both, upright, tracking, expert).

use dexterous::task::methods::built_in_named;
use dexterous::task::{task_model_dir, ClosedLoop, DiffusionPlanner, LoopConfig, RunOptions};
use dexterous::task::{PlannerConfig, Seeds, Task, TaskAssets};

fn main() -> anyhow::Result<()> {
    let arg = |i: usize| std::env::args().nth(i);
    let method = built_in_named(arg(1).as_deref().unwrap_or("lp-ds"))?;
    let seed: u64 = arg(2).map_or(Ok(0), |s| s.parse())?;
    let steps: usize = arg(3).map_or(Ok(12), |s| s.parse())?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let planner = DiffusionPlanner::load(&task_model_dir(Task::Turn), PlannerConfig::default())?;
    let config = LoopConfig {
        steps,
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(&assets, &planner, config);
    let episode = closed_loop.run(&method, Seeds::same(seed), RunOptions::default())?;
    println!("{method}, seed {seed}: step, true yaw, estimated yaw, turned this step (rad), fingertips touching, ms of perception + plan + correction");
    for s in &episode.steps {
        let touching = s.contacts_held.iter().filter(|&&c| c).count();
        println!(
            "{:>4} {:>9.4} {:>9.4} {:>9.4} {touching}/3 {:>7.2}",
            s.step,
            s.truth_rpy[2],
            s.estimate_rpy[2],
            s.yaw_change,
            s.ms.compute()
        );
    }
    println!(
        "turned {:.3} of 1.571 rad{}",
        -episode.final_yaw_change,
        if episode.dropped { ", dropped" } else { "" }
    );
    Ok(())
}
