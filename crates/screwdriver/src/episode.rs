//! The bookkeeping of one episode in the closed loop: its plan, its start and its records.

use std::time::Instant;

use hand_sim::{SimState, Simulator, TaskLayout, HAND_TASK_DOF, TASK_DOF};

use crate::closed_loop::LoopConfig;
use crate::error::Result;
use crate::method::Method;
use crate::methods::StepContext;
use crate::planner::{Plan, Planner};
use crate::pose_tracker::Observation;
use crate::record::{EpisodeRecord, StepRecord};
use crate::replan::{ReplanRequest, STEP_NOISE_STRIDE};
use crate::task::Stage;

/// The noise seed of stage s is the episode's plus s times this (a prime, so stages of
/// nearby trials do not share noise).
pub const STAGE_NOISE_STRIDE: u64 = 1_000_003;

/// One episode as it runs.
#[derive(Debug)]
pub(crate) struct Episode {
    method: Method,
    seed: u64,
    noise_seed: u64,
    /// The true yaw at the start (rad).
    true_yaw0: f64,
    /// The estimated yaw at the current stage's step 0 (rad).
    stage_yaw0: f64,
    /// The true yaw at the current stage's step 0 (rad).
    true_stage_yaw0: f64,
    /// The current stage's plan (replanning: the latest, anchored at the stage's start).
    plan: Option<Plan>,
    /// The first stage's plan (the one the record names).
    first_plan: Option<(usize, f64)>,
    steps: Vec<StepRecord>,
    dropped: bool,
}

impl Episode {
    /// An episode of `method` from (`seed`, `noise_seed`), settled at `start`.
    pub(crate) fn start(
        method: Method,
        (seed, noise_seed): (u64, u64),
        start: &SimState,
        steps: usize,
    ) -> Self {
        Self {
            method,
            seed,
            noise_seed,
            true_yaw0: start.q[TaskLayout::YAW],
            stage_yaw0: 0.0,
            true_stage_yaw0: start.q[TaskLayout::YAW],
            plan: None,
            first_plan: None,
            steps: Vec::with_capacity(steps),
            dropped: false,
        }
    }

    /// At a stage's step 0: notes the estimated and true yaws and, for a method that
    /// `follows` a plan, samples the stage's plan from `q` (the paper plans once per stage,
    /// at its start), its noise from the episode's noise seed plus
    /// [`STAGE_NOISE_STRIDE`] times the stage index. The time it took (ms).
    pub(crate) fn plan(
        &mut self,
        (s, stage): (usize, &Stage),
        (q, truth): (&[f64; TASK_DOF], &SimState),
        planner: &dyn Planner,
        follows: bool,
    ) -> Result<f64> {
        let start = Instant::now();
        self.stage_yaw0 = q[TaskLayout::YAW];
        self.true_stage_yaw0 = truth.q[TaskLayout::YAW];
        self.plan = None;
        if follows {
            let plan = planner.plan_stage(q, stage, self.stage_seed(s))?;
            self.first_plan.get_or_insert((plan.candidate, plan.cost));
            self.plan = Some(plan);
        }
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// At step `t` > 0 of a stage under [`crate::Replan::EveryStep`]: a fresh plan with the
    /// stage's executed rows and `q`, the state now, known, warm-started from the plan in
    /// force at `warm_strength`, its noise from the stage's seed plus [`STEP_NOISE_STRIDE`]
    /// times t. Nothing for a method that follows no plan. The time it took (ms).
    pub(crate) fn replan(
        &mut self,
        (s, stage, t): (usize, &Stage, usize),
        q: &[f64; TASK_DOF],
        planner: &dyn Planner,
        warm_strength: f64,
    ) -> Result<f64> {
        let Some(previous) = &self.plan else {
            return Ok(0.0);
        };
        let start = Instant::now();
        let request = ReplanRequest {
            previous,
            t,
            warm_strength,
        };
        let seed = self
            .stage_seed(s)
            .wrapping_add(STEP_NOISE_STRIDE.wrapping_mul(t as u64));
        self.plan = Some(planner.replan_stage(q, stage, seed, &request)?);
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// The noise seed of stage `s`'s first plan.
    fn stage_seed(&self, s: usize) -> u64 {
        self.noise_seed
            .wrapping_add(STAGE_NOISE_STRIDE.wrapping_mul(s as u64))
    }

    /// What the method sees at step `t` of `stage`.
    pub(crate) fn context<'a>(
        &'a self,
        (stage, t): (&'a Stage, usize),
        q: &'a [f64; TASK_DOF],
        (truth, observation): (&'a SimState, &'a Observation),
        world: &'a dyn Simulator,
        config: &LoopConfig,
    ) -> StepContext<'a> {
        let row = self.plan.as_ref().and_then(|p| p.rows.get(t));
        StepContext {
            t,
            steps: stage.steps,
            stage,
            step_secs: config.step_secs,
            q,
            origin: config.execution.origin(q, row),
            action: row.map_or([0.0; HAND_TASK_DOF], |r| r.action),
            plan: self.plan.as_ref(),
            observation,
            stage_yaw0: self.stage_yaw0,
            truth,
            true_stage_yaw0: self.true_stage_yaw0,
            world,
        }
    }

    /// The current stage's plan, if its method follows one.
    pub(crate) fn plan_in_force(&self) -> Option<&Plan> {
        self.plan.as_ref()
    }

    /// Records a step; whether it dropped the screwdriver (which ends the episode).
    pub(crate) fn record(&mut self, step: StepRecord) -> bool {
        self.dropped = step.dropped;
        self.steps.push(step);
        self.dropped
    }

    /// The episode's record, the world ending at `end`.
    pub(crate) fn finish(self, end: &SimState) -> EpisodeRecord {
        EpisodeRecord {
            method: self.method.name().to_string(),
            seed: self.seed,
            noise_seed: self.noise_seed,
            steps: self.steps,
            final_yaw_change: end.q[TaskLayout::YAW] - self.true_yaw0,
            dropped: self.dropped,
            plan: self.first_plan,
            final_tilt: end.q[TaskLayout::ROLL].hypot(end.q[TaskLayout::PITCH]),
        }
    }
}
