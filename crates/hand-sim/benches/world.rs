//! One 12-step episode (12 s simulated; target under 0.6 s) and a 512 x 512 render (target
//! under 40 ms on 2 cores).

use criterion::{criterion_group, criterion_main, Criterion};
use hand_sim::{
    CameraConfig, DepthCamera, GraspClosingConfig, HandScrewdriverModel, HandWorld, InitialState,
    SimConfig, Simulator,
};

fn world() -> HandWorld {
    let model = match HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()) {
        Ok(m) => m,
        Err(e) => panic!("assets: {e}"),
    };
    match HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default()) {
        Ok(w) => w,
        Err(e) => panic!("world: {e}"),
    }
}

fn episode(c: &mut Criterion) {
    let mut group = c.benchmark_group("hand_world");
    group.sample_size(10);
    let start = InitialState::nominal();
    group.bench_function("episode_12_steps_of_1s", |b| {
        b.iter_batched(
            || {
                let mut w = world();
                let _ = w.reset(&start);
                w
            },
            |mut w| {
                for _ in 0..12 {
                    let _ = w.step(1.0);
                }
                w
            },
            criterion::BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn render(c: &mut Criterion) {
    let mut w = world();
    let _ = w.reset(&InitialState::nominal());
    let scene = w.render_primitives();
    let Ok(mut camera) = DepthCamera::new(CameraConfig::default()) else {
        panic!("camera");
    };
    c.bench_function("render_512x512", |b| b.iter(|| camera.render(&scene)));
}

criterion_group!(benches, episode, render);
criterion_main!(benches);
