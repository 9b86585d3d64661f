//! The control cycle of the closed loop on the states of real episodes: perception (the
//! segmented cloud and the tracking registration), the plan and the correction, with the
//! camera's rendering and the simulation left out. One id per plan-following method
//! replanning every step (`Replan::EveryStep`, warm start 0.5), the plan-once cycle of the
//! baseline and of both, and baseline and both replanning with the plan on two threads
//! (`PlannerConfig::threads`), in the same run. Each iteration is the next step of an episode
//! (validation seeds from 5000, a new episode when one ends); the step's simulation runs
//! between iterations, untimed.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use screwdriver::methods::built_in_named;
use screwdriver::{
    task_model_dir, ClosedLoop, DiffusionPlanner, LoopConfig, NoObserver, PlannerConfig, Replan,
    Seeds, Task, TaskAssets,
};

/// The first validation seed.
const SEED: u64 = 5000;

fn bench(c: &mut Criterion) {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).expect("assets");
    let model_dir = task_model_dir(Task::Turn);
    let planner = DiffusionPlanner::load(&model_dir, PlannerConfig::default()).expect("model");
    let two_threads = DiffusionPlanner::load(
        &model_dir,
        PlannerConfig {
            threads: 2,
            ..PlannerConfig::default()
        },
    )
    .expect("model");
    let mut g = c.benchmark_group("closed_loop_cycle");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let cases = [
        (Replan::Once, "baseline", 1),
        (Replan::Once, "both", 1),
        (Replan::EveryStep, "baseline", 1),
        (Replan::EveryStep, "projection", 1),
        (Replan::EveryStep, "lp-ds", 1),
        (Replan::EveryStep, "both", 1),
        (Replan::EveryStep, "upright", 1),
        (Replan::EveryStep, "tracking", 1),
        (Replan::EveryStep, "baseline", 2),
        (Replan::EveryStep, "both", 2),
    ];
    for (replan, name, threads) in cases {
        let method = built_in_named(name).expect("method");
        let config = LoopConfig {
            replan,
            ..LoopConfig::default()
        };
        let planner = if threads == 2 { &two_threads } else { &planner };
        let closed_loop = ClosedLoop::new(&assets, planner, config);
        let mut world = assets.simulator().expect("world");
        let mut seed = SEED;
        let mut run = closed_loop
            .start(&method, world.as_mut(), Seeds::same(seed))
            .expect("start");
        let name = match (replan, threads) {
            (Replan::Once, _) => format!("plan once: {method}"),
            (Replan::EveryStep, 1) => format!("replan every step: {method}"),
            (Replan::EveryStep, n) => format!("replan every step, plan on {n} threads: {method}"),
        };
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut timed = Duration::ZERO;
                for _ in 0..iters {
                    if run.is_done() {
                        seed += 1;
                        run = closed_loop
                            .start(&method, world.as_mut(), Seeds::same(seed))
                            .expect("start");
                    }
                    let start = Instant::now();
                    let cycle = run.control(world.as_ref()).expect("cycle");
                    let render = Duration::from_secs_f64(cycle.observation.render_ms * 1e-3);
                    timed += start.elapsed().saturating_sub(render);
                    run.execute(world.as_mut(), cycle, &mut NoObserver)
                        .expect("step");
                }
                timed
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
