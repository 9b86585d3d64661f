#![allow(clippy::expect_used, clippy::unwrap_used)]

use screwdriver::{
    default_model_dir, ClosedLoop, DiffusionPlanner, EpisodeRecord, Execution, LoopConfig, Method,
    PlannerConfig, StageMs, TaskAssets,
};

/// The record without its wall-clock times.
fn without_times(mut r: EpisodeRecord) -> EpisodeRecord {
    for s in &mut r.steps {
        s.ms = StageMs::default();
    }
    r
}

#[test]
fn a_short_episode_of_every_method_runs_and_is_reproducible_bit_for_bit() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let config = LoopConfig {
        steps: 2,
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(&assets, &planner, config);
    for method in Method::ALL {
        let a = closed_loop.run(method, 5, 5).unwrap();
        let b = closed_loop.run(method, 5, 5).unwrap();
        assert_eq!(a.steps.len(), 2, "{method}");
        assert_eq!(a.method, method.name());
        for s in &a.steps {
            assert!(s
                .truth_rpy
                .iter()
                .chain(&s.estimate_rpy)
                .all(|v| v.is_finite()));
            assert!(s.ms.perception > 0.0 && s.ms.simulation > 0.0);
            assert_eq!(s.hand_q.len(), 12);
        }
        match method {
            Method::Projection | Method::Both | Method::Upright => {
                assert!(a.steps.iter().all(|s| s.projection.is_some()))
            }
            _ => assert!(a.steps.iter().all(|s| s.projection.is_none())),
        }
        assert_eq!(a.plan.is_none(), method == Method::Expert);
        assert_eq!(
            without_times(a),
            without_times(b),
            "{method} is not reproducible"
        );
    }
}

#[test]
fn the_baseline_executes_the_plans_own_targets_or_the_encoders_plus_its_steps() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let run = |execution: Execution, method: Method| {
        let config = LoopConfig {
            steps: 3,
            execution,
            ..LoopConfig::default()
        };
        without_times(
            ClosedLoop::new(&assets, &planner, config)
                .run(method, 7, 7)
                .unwrap(),
        )
    };
    for method in [Method::Baseline, Method::Projection, Method::LpDs] {
        let (planned, encoders) = (
            run(Execution::Planned, method),
            run(Execution::Encoders, method),
        );
        // Row 0 of the plan is the measured start, so the first step is the same either way;
        // after it the hand is not where the plan predicted, and the two part.
        assert_eq!(planned.steps[0], encoders.steps[0], "{method}");
        assert_eq!(planned.plan, encoders.plan, "{method}: the same plan");
        assert_ne!(
            planned.steps[1].hand_q, encoders.steps[1].hand_q,
            "{method}"
        );
    }
    // The methods that do not follow the plan's joints do not depend on it.
    for method in [Method::Tracking, Method::Expert] {
        assert_eq!(
            run(Execution::Planned, method),
            run(Execution::Encoders, method),
            "{method}"
        );
    }
}

#[test]
fn episodes_run_in_the_worlds_of_another_engine() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let config = LoopConfig {
        steps: 1,
        ..LoopConfig::default()
    };
    // A stand-in engine: the rapier world behind the trait object, counting the worlds made.
    let made = AtomicUsize::new(0);
    let engine = |a: &TaskAssets| -> screwdriver::Result<Box<dyn hand_sim::Simulator>> {
        made.fetch_add(1, Ordering::Relaxed);
        Ok(Box::new(a.world()?))
    };
    let default = ClosedLoop::new(&assets, &planner, config.clone());
    let other = ClosedLoop::new(&assets, &planner, config).with_engine(&engine);
    for method in [Method::Baseline, Method::LpDs] {
        let a = without_times(default.run(method, 4, 4).unwrap());
        let b = without_times(other.run(method, 4, 4).unwrap());
        assert_eq!(a, b, "{method}");
    }
    assert_eq!(made.load(Ordering::Relaxed), 2);
}
