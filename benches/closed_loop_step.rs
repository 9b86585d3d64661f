//! One closed-loop step's computation on a recorded step (simulation and rendering excluded):
//! perception (back-projection + tracking registration), planning (16 candidates, DDIM 16),
//! and each correction.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hand_sim::{CameraConfig, DepthCamera, InitialState, Simulator, TaskLayout, HAND_TASK_DOF};
use screwdriver::{
    default_model_dir, DiffusionPlanner, HandContactModel, LoopConfig, LpDsCorrector, LpDsInput,
    Planner, PlannerConfig, PoseTracker, ProjectionCorrector, TaskAssets,
};

fn bench(c: &mut Criterion) {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).expect("assets");
    let planner =
        DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).expect("model");
    let config = LoopConfig::default();
    // Record a step: a settled random grasp, one second held, then the camera's images.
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
    let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
    let (_, rpy0) = tracker.register(&cloud).expect("first estimate");
    let mut q = world.state().q;
    q[TaskLayout::ROLL] = rpy0[0];
    q[TaskLayout::PITCH] = rpy0[1];
    q[TaskLayout::YAW] = rpy0[2];
    q[TaskLayout::CAP] = 0.0;
    let plan = planner.plan(&q, 0).expect("plan");
    let action = plan.rows[0].action;
    let mut planned = [0.0; HAND_TASK_DOF];
    for i in 0..HAND_TASK_DOF {
        planned[i] = q[i] + action[i];
    }
    let contacts = world.contacts();
    let centroid = cloud.centroid().expect("centroid");
    let contact_model = HandContactModel::new(&assets.model, &assets.composite);
    let projection_model = HandContactModel::new(&assets.model, &assets.composite)
        .one_sided()
        .pressing(config.press_depth_m)
        .expect("depth");
    let projector = ProjectionCorrector::new(config.projector.clone()).expect("projector");
    let mut lp_ds = LpDsCorrector::new(config.lp_ds.clone()).expect("lp-ds");

    let input = LpDsInput {
        q: &q,
        planned: &planned,
        commanded: &world.commanded_targets(),
        report: &contacts,
        reference_point: centroid,
        duration_secs: 1.0,
        held: [true; 3],
    };
    let mut g = c.benchmark_group("closed_loop_step");
    g.sample_size(20);
    g.bench_function("perception (cloud + tracking registration)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate")
        })
    });
    g.bench_function("plan (16 candidates, DDIM 16)", |b| {
        b.iter(|| planner.plan(&q, 0).expect("plan"))
    });
    g.bench_function("projection correction (gradient descent)", |b| {
        b.iter(|| {
            projector
                .correct_plan(&projection_model, &q, &action)
                .expect("projection")
        })
    });
    g.bench_function("lp-ds correction (LP + attractors + 50 Hz DS)", |b| {
        b.iter(|| {
            lp_ds
                .correct(&assets.model, &contact_model, &input)
                .expect("lp-ds")
        })
    });
    g.bench_function("projection step (perception + projection)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate");
            projector
                .correct_plan(&projection_model, &q, &action)
                .expect("projection")
        })
    });
    g.bench_function("lp-ds step (perception + LP + DS)", |b| {
        b.iter(|| {
            let cloud = tracker.segmented_cloud(&depth, &seg).expect("cloud");
            tracker.register(&cloud).expect("estimate");
            lp_ds
                .correct(&assets.model, &contact_model, &input)
                .expect("lp-ds")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
