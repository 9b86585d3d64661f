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
use screwdriver::{
    default_model_dir, ClosedLoop, DiffusionPlanner, EpisodeRun, LoopConfig, Method, NoObserver,
    PlannerConfig, Replan, TaskAssets,
};

/// The first validation seed.
const SEED: u64 = 5000;

fn bench(c: &mut Criterion) {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).expect("assets");
    let planner =
        DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).expect("model");
    let two_threads = DiffusionPlanner::load(
        &default_model_dir(),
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
        (Replan::Once, Method::Baseline, 1),
        (Replan::Once, Method::Both, 1),
        (Replan::EveryStep, Method::Baseline, 1),
        (Replan::EveryStep, Method::Projection, 1),
        (Replan::EveryStep, Method::LpDs, 1),
        (Replan::EveryStep, Method::Both, 1),
        (Replan::EveryStep, Method::Upright, 1),
        (Replan::EveryStep, Method::Tracking, 1),
        (Replan::EveryStep, Method::Baseline, 2),
        (Replan::EveryStep, Method::Both, 2),
    ];
    for (replan, method, threads) in cases {
        let config = LoopConfig {
            replan,
            ..LoopConfig::default()
        };
        let planner = if threads == 2 { &two_threads } else { &planner };
        let closed_loop = ClosedLoop::new(&assets, planner, config);
        let mut world = assets.simulator().expect("world");
        let mut seed = SEED;
        let mut run =
            EpisodeRun::start(&closed_loop, world.as_mut(), method, (seed, seed)).expect("start");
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
                        run = EpisodeRun::start(&closed_loop, world.as_mut(), method, (seed, seed))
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
