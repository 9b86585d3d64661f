//! One closed-loop step's computation on a recorded step (simulation and rendering excluded):
//! perception (back-projection + tracking registration), planning (16 candidates, DDIM 16),
//! and the projection and LP + DS corrections, each the built-in method's own correction
//! ([`screwdriver::Method::correction`]) on the step's context.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hand_sim::{CameraConfig, DepthCamera, InitialState, Simulator};
use screwdriver::methods::built_in_named;
use screwdriver::{
    measured_state, task_model_dir, DiffusionPlanner, LoopConfig, Planner, PlannerConfig,
    PoseTracker, StepContext, Task, TaskAssets,
};

fn bench(c: &mut Criterion) {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).expect("assets");
    let planner = DiffusionPlanner::load(&task_model_dir(Task::Turn), PlannerConfig::default())
        .expect("model");
    let config = LoopConfig::default();
    let stage = config.stages(3)[0];
    // Record a step: a settled random grasp, then the camera's images and the first estimate.
    let mut world = assets.world().expect("world");
    world
        .reset(&InitialState::random(3, &assets.grasp))
        .expect("reset");
    let mut tracker = PoseTracker::new(
        &assets.composite,
        CameraConfig::default(),
        assets.model.mounting.world_from_screwdriver_base,
    )
    .expect("tracker");
    let mut camera = DepthCamera::new(CameraConfig::default()).expect("camera");
    let (depth, seg) = camera.render(&world.render_primitives());
    let observation = tracker.observe(&world).expect("first estimate");
    let truth = world.state();
    let q = measured_state(&truth, &observation);
    let plan = planner.plan(&q, &stage, 0).expect("plan");
    let ctx = StepContext {
        t: 0,
        steps: stage.steps,
        stage: &stage,
        step_secs: config.step_secs,
        q: &q,
        origin: config.execution.origin(&q, plan.rows.first()),
        action: plan.rows[0].action,
        plan: Some(&plan),
        observation: &observation,
        stage_yaw0: q[hand_sim::TaskLayout::YAW],
        stage_turn: stage.turn,
        hold_yaw: None,
        truth: &truth,
        true_stage_yaw0: truth.q[hand_sim::TaskLayout::YAW],
        true_stage_turn: stage.turn,
        true_hold_yaw: None,
        world: &world,
    };
    let correction = |name: &str| {
        built_in_named(name)
            .and_then(|m| m.correction(&assets, &config))
            .expect("correction")
    };
    let (mut projection, mut lp_ds) = (correction("projection"), correction("lp-ds"));
    let mut g = c.benchmark_group("closed_loop_step");
    g.sample_size(20);
    g.bench_function("perception (cloud + tracking registration)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate")
        })
    });
    g.bench_function("plan (16 candidates, DDIM 16)", |b| {
        b.iter(|| planner.plan(&q, &stage, 0).expect("plan"))
    });
    g.bench_function("projection correction (gradient descent)", |b| {
        b.iter(|| projection.correct(&ctx).expect("projection"))
    });
    g.bench_function("lp-ds correction (LP + attractors + 50 Hz DS)", |b| {
        b.iter(|| lp_ds.correct(&ctx).expect("lp-ds"))
    });
    g.bench_function("projection step (perception + projection)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate");
            projection.correct(&ctx).expect("projection")
        })
    });
    g.bench_function("lp-ds step (perception + LP + DS)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate");
            lp_ds.correct(&ctx).expect("lp-ds")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
