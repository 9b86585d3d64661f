//! Physics steps per second of both engines in one run (MuJoCo with `--features mujoco`):
//! one second of simulated time (500 steps of 2 ms) holding a settled grasp, and one second of
//! the scripted turn, on one core. The real-time factor is 1 s over the median.
//!
//! `cargo bench -p hand-sim --features mujoco --bench engines`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hand_sim::{
    turn_targets, GraspClosingConfig, HandScrewdriverModel, HandWorld, InitialState, SimConfig,
    Simulator,
};

fn model() -> HandScrewdriverModel {
    match HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()) {
        Ok(m) => m,
        Err(e) => panic!("assets: {e}"),
    }
}

fn engines() -> Vec<Box<dyn Simulator>> {
    let grasp = GraspClosingConfig::default();
    let mut worlds: Vec<Box<dyn Simulator>> = Vec::new();
    match HandWorld::new(model(), SimConfig::default(), grasp) {
        Ok(w) => worlds.push(Box::new(w)),
        Err(e) => panic!("rapier world: {e}"),
    }
    #[cfg(feature = "mujoco")]
    match hand_sim::MujocoWorld::new(model(), hand_sim::MujocoConfig::default(), grasp) {
        Ok(w) => worlds.push(Box::new(w)),
        Err(e) => panic!("mujoco world: {e}"),
    }
    worlds
}

fn one_second(c: &mut Criterion) {
    let model = model();
    let grasp = GraspClosingConfig::default();
    let start = InitialState::random(3, &grasp);
    let mut group = c.benchmark_group("engines");
    group.sample_size(20);
    group.throughput(Throughput::Elements(500));
    for mut world in engines() {
        let name = world.engine();
        if let Err(e) = world.reset(&start) {
            panic!("{name} reset: {e}");
        }
        group.bench_function(format!("{name}_hold_1s"), |b| b.iter(|| world.step(1.0)));
        // Each iteration also solves the scripted turn's targets (an IK solve).
        group.bench_function(format!("{name}_turn_1s"), |b| {
            b.iter(|| {
                let q = world.state().q;
                if let Ok((targets, _)) =
                    turn_targets(&model, &q, -0.13, 4.0, world.joint_stiffness())
                {
                    let _ = world.set_joint_targets(&targets);
                }
                world.step(1.0)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, one_second);
criterion_main!(benches);
