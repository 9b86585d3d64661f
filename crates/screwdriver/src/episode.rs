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

/// One episode as it runs.
#[derive(Debug)]
pub(crate) struct Episode {
    method: Method,
    seed: u64,
    noise_seed: u64,
    /// The true yaw at the start (rad).
    true_yaw0: f64,
    /// The estimated yaw at step 0 (rad).
    estimated_yaw0: f64,
    plan: Option<Plan>,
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
            estimated_yaw0: 0.0,
            plan: None,
            steps: Vec::with_capacity(steps),
            dropped: false,
        }
    }

    /// At step 0: notes the estimated yaw and, for a method that `follows` a plan, samples
    /// it from `q` (the paper plans once, at the start). The time it took (ms).
    pub(crate) fn plan(
        &mut self,
        t: usize,
        q: &[f64; TASK_DOF],
        planner: &dyn Planner,
        follows: bool,
    ) -> Result<f64> {
        let start = Instant::now();
        if t == 0 {
            self.estimated_yaw0 = q[TaskLayout::YAW];
        }
        if self.plan.is_none() && follows {
            self.plan = Some(planner.plan(q, self.noise_seed)?);
        }
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// What the method sees at step `t`.
    pub(crate) fn context<'a>(
        &'a self,
        t: usize,
        q: &'a [f64; TASK_DOF],
        (truth, observation): (&'a SimState, &'a Observation),
        world: &'a dyn Simulator,
        config: &LoopConfig,
    ) -> StepContext<'a> {
        let row = self.plan.as_ref().and_then(|p| p.rows.get(t));
        StepContext {
            t,
            steps: config.steps,
            step_secs: config.step_secs,
            q,
            origin: config.execution.origin(q, row),
            action: row.map_or([0.0; HAND_TASK_DOF], |r| r.action),
            plan: self.plan.as_ref(),
            observation,
            estimated_yaw0: self.estimated_yaw0,
            truth,
            true_yaw0: self.true_yaw0,
            world,
        }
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
            plan: self.plan.map(|p| (p.candidate, p.cost)),
        }
    }
}
