//! The control cycle of the closed loop on the states of real episodes: perception (the
//! segmented cloud and the tracking registration), the plan and the correction, with the
//! camera's rendering and the simulation left out. One id per plan-following method
//! replanning every step (`Replan::EveryStep`, warm start 0.5), and the plan-once cycle of
//! the baseline and of both in the same run. Each iteration is the next step of an episode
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
    let mut g = c.benchmark_group("closed_loop_cycle");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let cases = [
        (Replan::Once, Method::Baseline),
        (Replan::Once, Method::Both),
        (Replan::EveryStep, Method::Baseline),
        (Replan::EveryStep, Method::Projection),
        (Replan::EveryStep, Method::LpDs),
        (Replan::EveryStep, Method::Both),
        (Replan::EveryStep, Method::Upright),
        (Replan::EveryStep, Method::Tracking),
    ];
    for (replan, method) in cases {
        let config = LoopConfig {
            replan,
            ..LoopConfig::default()
        };
        let closed_loop = ClosedLoop::new(&assets, &planner, config);
        let mut world = assets.simulator().expect("world");
        let mut seed = SEED;
        let mut run =
            EpisodeRun::start(&closed_loop, world.as_mut(), method, (seed, seed)).expect("start");
        let name = match replan {
            Replan::Once => format!("plan once: {method}"),
            Replan::EveryStep => format!("replan every step: {method}"),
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
