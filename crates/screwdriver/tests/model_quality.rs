#![allow(clippy::expect_used, clippy::unwrap_used)]
//! The shipped model against the expert it was trained on, from grasps it never saw.

use grasp_lp::{MarginConfig, MarginSolver};
use hand_sim::{InitialState, Simulator, TaskLayout};
use screwdriver::layout::EPISODE_STEPS;
use screwdriver::{
    canonical_state, default_model_dir, expert_step, half_turn_shift, DiffusionPlanner,
    ExpertConfig, HandContactModel, Planner, PlannerConfig, TaskAssets,
};

/// The demonstrations use seeds 1,000,000 to 1,001,699; these start states are new. For each,
/// the settled grasp's first expert action (what a demonstration would start with) against
/// the chosen plan's first action, both from the true state. Measured: 0.291 of the expert's
/// action size with the shipped model, 0.312 with the previous one (trained on the expert
/// before `ExpertConfig::rolling_fingertips`; 0.241 against that expert), 0.904 with the one
/// before it (no linear skip).
#[test]
fn the_shipped_model_plans_the_experts_first_action_from_unseen_grasps() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let contact_model = HandContactModel::new(&assets.model, &assets.composite);
    let mut lp = MarginSolver::new(MarginConfig::default()).unwrap();
    let config = ExpertConfig::default();
    let (mut error, mut size) = (0.0, 0.0);
    for seed in 7_000_000..7_000_008u64 {
        let mut world = assets.world().unwrap();
        let q = world
            .reset(&InitialState::random(seed, &assets.grasp))
            .unwrap()
            .q;
        let yaw_target = q[TaskLayout::YAW] + config.goal_yaw / EPISODE_STEPS as f64;
        let expert = expert_step(
            &assets.model,
            &contact_model,
            &q,
            yaw_target,
            &config,
            assets.sim.joint_stiffness,
            &mut lp,
        )
        .unwrap();
        let plan = planner
            .plan(
                &canonical_state(&q, half_turn_shift(q[TaskLayout::YAW])),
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

/// `plan` is `choose` over `candidates`: the same seed gives the same 16 candidates, the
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
    let plan = planner.plan(&q0, 3).unwrap();
    assert_eq!(plan, planner.choose(&candidates).unwrap());
    assert_eq!(plan.rows, candidates[plan.candidate]);
    let goal = PlannerConfig::default().goal_yaw;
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
    assert!(planner.choose(&[]).is_err());
}
