#![allow(clippy::expect_used, clippy::unwrap_used)]
//! The shipped model against the expert it was trained on, from grasps it never saw.

use hand_sim::{InitialState, Simulator, TaskLayout};
use screwdriver::layout::EPISODE_STEPS;
use screwdriver::{
    canonical_state, half_turn_shift, task_model_dir, DiffusionPlanner, ExpertConfig,
    HandContactModel, Planner, PlannerConfig, StageStep, StagedExpert, Task, TaskAssets,
};

fn default_model_dir() -> std::path::PathBuf {
    task_model_dir(Task::Turn)
}

/// The demonstrations use seeds 1,000,000 to 1,001,699; these start states are new. For each,
/// the settled grasp's first expert action (what a demonstration would start with) against
/// the chosen plan's first action, both from the true state (the figures measured with the
/// shipped and the earlier models: docs/notes/2026-12-22-measurements-moved-from-the-code.md).
#[test]
fn the_shipped_model_plans_the_experts_first_action_from_unseen_grasps() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let stage = Task::Turn.schedule(0, EPISODE_STEPS)[0];
    let (mut error, mut size) = (0.0, 0.0);
    for seed in 7_000_000..7_000_008u64 {
        let contact_model = HandContactModel::new(&assets.model, &assets.composite);
        let mut staged = StagedExpert::new(
            &assets.model,
            contact_model,
            ExpertConfig::default(),
            assets.sim.joint_stiffness,
        )
        .unwrap();
        let mut world = assets.world().unwrap();
        let q = world
            .reset(&InitialState::random(seed, &assets.grasp))
            .unwrap()
            .q;
        let at = StageStep::new(&stage, 0, q[TaskLayout::YAW]);
        let expert = staged.step(&q, &at, None).unwrap();
        let plan = planner
            .plan(
                &canonical_state(&q, half_turn_shift(q[TaskLayout::YAW])),
                &stage,
                seed,
            )
            .unwrap();
        let planned = plan.rows[0].action;
        for ((target, q), planned) in expert.targets.iter().zip(&q).zip(&planned) {
            let want = target - q;
            error += (planned - want).abs();
            size += want.abs();
        }
    }
    let ratio = error / size;
    println!("first action: mean |plan - expert| / mean |expert| = {ratio:.3}");
    assert!(
        ratio < 0.35,
        "the plan's first action is off by {ratio:.3} of the expert's"
    );
}

/// `plan` is `choose_for` over `candidates`: the same seed gives the same 16 candidates, the
/// chosen one has the least cost of them, and an empty candidate list is an error.
#[test]
fn the_plan_is_the_cheapest_of_the_candidates() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let mut world = assets.world().unwrap();
    let q = world
        .reset(&InitialState::random(7_000_100, &assets.grasp))
        .unwrap()
        .q;
    let q0 = canonical_state(&q, half_turn_shift(q[TaskLayout::YAW]));
    let candidates = planner.candidates(&q0, 3).unwrap();
    assert_eq!(candidates.len(), PlannerConfig::default().candidates);
    assert_eq!(
        candidates,
        planner.candidates(&q0, 3).unwrap(),
        "reproducible"
    );
    let stage = Task::Turn.schedule(0, EPISODE_STEPS)[0];
    let goal = stage.turn;
    let plan = planner.plan(&q0, &stage, 3).unwrap();
    assert_eq!(plan, planner.choose_for(&candidates, goal).unwrap());
    assert_eq!(plan.rows, candidates[plan.candidate]);
    for rows in &candidates {
        let (first, last) = (&rows[0].state, &rows[rows.len() - 1].state);
        let cost = (last[TaskLayout::YAW] - first[TaskLayout::YAW] - goal).abs()
            + last[TaskLayout::ROLL].abs()
            + last[TaskLayout::PITCH].abs();
        assert!(
            plan.cost <= cost + 1e-12,
            "a cheaper candidate: {cost} < {}",
            plan.cost
        );
    }
    assert!(planner.choose_for(&[], goal).is_err());
}
