#![allow(clippy::expect_used, clippy::unwrap_used)]

use screwdriver::layout::{HORIZON, STATE_DIM};
use screwdriver::methods::{built_in, built_in_named};
use screwdriver::{
    task_model_dir, ClosedLoop, Command, ControlUpdate, DiffusionPlanner, EpisodeRecord, Execution,
    LoopConfig, Method, Plan, Planner, PlannerConfig, Replan, ReplanRequest, RunOptions, Seeds,
    Stage, StageMs, StepObserver, Task, TaskAssets,
};

/// The built-in method named `name`.
fn method(name: &str) -> Method {
    built_in_named(name).unwrap()
}

/// The shipped model of the paper's turn.
fn default_model_dir() -> std::path::PathBuf {
    task_model_dir(Task::Turn)
}

/// `method`'s episode in `closed_loop` from seeds (`seed`, `seed`), plain.
fn run(closed_loop: &ClosedLoop<'_>, method: &Method, seed: u64) -> EpisodeRecord {
    closed_loop
        .run(method, Seeds::same(seed), RunOptions::default())
        .unwrap()
}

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
    for method in built_in() {
        let a = run(&closed_loop, &method, 5);
        let b = run(&closed_loop, &method, 5);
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
        let projects = ["projection", "both", "upright"].contains(&method.name());
        assert!(
            a.steps.iter().all(|s| s.projection.is_some() == projects),
            "{method}"
        );
        assert_eq!(a.plan.is_none(), method.reads_ground_truth());
        assert_eq!(
            without_times(a),
            without_times(b),
            "{method} is not reproducible"
        );
    }
}

/// Keeps the targets of every `Hold` command the loop shows it.
#[derive(Default)]
struct HeldTargets(Vec<[f64; 12]>);

impl StepObserver for HeldTargets {
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> screwdriver::Result<()> {
        if let Command::Hold(targets) = &update.corrected.command {
            self.0.push(*targets);
        }
        Ok(())
    }
}

#[test]
fn under_tracked_execution_the_baseline_commands_the_tracking_methods_step() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let first_targets = |execution: Execution, method: &str| {
        let config = LoopConfig {
            steps: 1,
            execution,
            ..LoopConfig::default()
        };
        let mut held = HeldTargets::default();
        ClosedLoop::new(&assets, &planner, config)
            .run(
                &self::method(method),
                Seeds::same(7),
                RunOptions {
                    observer: Some(&mut held),
                    ..RunOptions::default()
                },
            )
            .unwrap();
        held.0[0]
    };
    // The tracked step is the tracking method's step, as the measured joints plus an action,
    // so the baseline, which adds the action to its origin, commands it (to rounding).
    let tracked = first_targets(Execution::Tracked, "baseline");
    let tracking = first_targets(Execution::Planned, "tracking");
    let planned = first_targets(Execution::Planned, "baseline");
    for (a, b) in tracked.iter().zip(&tracking) {
        assert!((a - b).abs() < 1e-12, "{a} against {b}");
    }
    assert_ne!(tracked, planned);
}

#[test]
fn the_baseline_executes_the_plans_own_targets_or_the_encoders_plus_its_steps() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let run = |execution: Execution, method: &str| {
        let config = LoopConfig {
            steps: 3,
            execution,
            ..LoopConfig::default()
        };
        without_times(run(
            &ClosedLoop::new(&assets, &planner, config),
            &self::method(method),
            7,
        ))
    };
    for method in ["baseline", "projection", "lp-ds"] {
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
    for method in ["tracking", "expert"] {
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
    for method in [method("baseline"), method("lp-ds")] {
        let a = without_times(run(&default, &method, 4));
        let b = without_times(run(&other, &method, 4));
        assert_eq!(a, b, "{method}");
    }
    assert_eq!(made.load(Ordering::Relaxed), 2);
}

/// A planner that notes every replanning step (its t, and whether the fresh plan kept the
/// executed rows and put the state now at row t), then plans as the shipped one.
struct Noting<'a> {
    inner: &'a DiffusionPlanner,
    requests: std::sync::Mutex<Vec<(usize, bool)>>,
}

impl Planner for Noting<'_> {
    fn plan(&self, q0: &[f64; STATE_DIM], stage: &Stage, seed: u64) -> screwdriver::Result<Plan> {
        self.inner.plan(q0, stage, seed)
    }

    fn replan(
        &self,
        now: &[f64; STATE_DIM],
        stage: &Stage,
        seed: u64,
        request: &ReplanRequest<'_>,
    ) -> screwdriver::Result<Plan> {
        let fresh = self.inner.replan(now, stage, seed, request)?;
        let t = request.t;
        let anchored = fresh.rows.len() == HORIZON
            && fresh.rows[..t] == request.previous.rows[..t]
            && fresh.rows[t].state == *now;
        self.requests.lock().unwrap().push((t, anchored));
        Ok(fresh)
    }

    fn settings(&self) -> serde_json::Value {
        self.inner.settings()
    }
}

#[test]
fn replanning_every_step_starts_as_planning_once_then_plans_from_each_state() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let inner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    let planner = Noting {
        inner: &inner,
        requests: Default::default(),
    };
    let run = |replan: Replan, method: &str| {
        let config = LoopConfig {
            steps: 3,
            replan,
            ..LoopConfig::default()
        };
        run(
            &ClosedLoop::new(&assets, &planner, config),
            &self::method(method),
            7,
        )
    };
    for method in ["baseline", "lp-ds", "tracking"] {
        planner.requests.lock().unwrap().clear();
        let once = run(Replan::Once, method);
        assert!(planner.requests.lock().unwrap().is_empty(), "{method}");
        let every = run(Replan::EveryStep, method);
        // Step 0's plan is the same sample, judged the same way; its step is the same.
        assert_eq!(once.plan, every.plan, "{method}");
        assert!(every.steps[1..].iter().all(|s| s.ms.plan > 0.0), "{method}");
        let (once, every) = (without_times(once), without_times(every));
        assert_eq!(once.steps[0], every.steps[0], "{method}");
        assert_ne!(once.steps[2].hand_q, every.steps[2].hand_q, "{method}");
        // Steps 1 and 2 replanned, each fresh plan anchored at the stage's start.
        let requests = planner.requests.lock().unwrap().clone();
        assert_eq!(requests, [(1, true), (2, true)], "{method}");
    }
    // The expert follows no plan: nothing to replan, the same episode.
    planner.requests.lock().unwrap().clear();
    assert_eq!(
        without_times(run(Replan::Once, "expert")),
        without_times(run(Replan::EveryStep, "expert"))
    );
    assert!(planner.requests.lock().unwrap().is_empty());
}

#[test]
fn a_plan_on_two_threads_is_the_plan_on_one() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let load = |threads| {
        let config = PlannerConfig {
            threads,
            ..PlannerConfig::default()
        };
        DiffusionPlanner::load(&default_model_dir(), config).unwrap()
    };
    let (one, two) = (load(1), load(2));
    let config = LoopConfig {
        steps: 2,
        replan: Replan::EveryStep,
        ..LoopConfig::default()
    };
    let run = |planner: &DiffusionPlanner| {
        without_times(run(
            &ClosedLoop::new(&assets, planner, config.clone()),
            &method("both"),
            11,
        ))
    };
    assert_eq!(run(&one), run(&two));
}
