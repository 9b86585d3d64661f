//! One episode of one method in one world, a step at a time: [`EpisodeRun`] owns the
//! episode's state and its verbs. [`EpisodeRun::control`] is the control cycle (observe,
//! estimate, plan, correct), apart from the simulation, so it can be run, timed and
//! benchmarked alone; [`EpisodeRun::execute`] commands the step and records it.

use std::time::Instant;

use hand_sim::{
    CameraConfig, InitialState, SimState, Simulator, TaskLayout, HAND_TASK_DOF, TASK_DOF,
};

use crate::error::Result;
use crate::execution::Execution;
use crate::landing::Landing;
use crate::loop_parts::LoopParts;
use crate::methods::{Corrected, Correction, StepContext};
use crate::observer::{ControlUpdate, StepObserver};
use crate::plan::Plan;
use crate::plan_tracker::PlanTracker;
use crate::pose_tracker::{Observation, PoseTracker};
use crate::record::{EpisodeRecord, StageMs, StepRecord};
use crate::replan::{Replan, ReplanRequest, STEP_NOISE_STRIDE};
use crate::seeds::Seeds;
use crate::stage_cursor::StageCursor;
use crate::step_record::{measured_state, step_record, Diagnostics};
use crate::task::Stage;

/// The noise seed of stage s is the episode's plus s times this (a prime, so stages of
/// nearby trials do not share noise).
pub const STAGE_NOISE_STRIDE: u64 = 1_000_003;

/// Where the loop's pose of the screwdriver comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Perception {
    /// The depth camera and registration (the default; the paper's).
    #[default]
    Camera,
    /// The true pose, no rendering: for a method that reads ground truth anyway (the expert
    /// collecting demonstrations), whose steps do not depend on the estimate.
    GroundTruth,
}

/// The current stage's plan, the yaws at its start and what it aims at.
#[derive(Debug, Clone, Default)]
struct StagePlan {
    /// The plan in force (replanning: the latest, anchored at the stage's start).
    plan: Option<Plan>,
    /// The estimated yaw at the stage's step 0 (rad).
    yaw0: f64,
    /// The true yaw at the stage's step 0 (rad).
    true_yaw0: f64,
    /// The turn to make from the estimated and the true start yaw ([`crate::TurnGoal`]; rad).
    turn: (f64, f64),
    /// The yaw a regrasp's held fingers keep, on the estimate and on the truth (rad).
    hold_yaw: (Option<f64>, Option<f64>),
}

/// One episode of one method in one world, a step at a time.
pub struct EpisodeRun<'l> {
    parts: LoopParts<'l>,
    method: String,
    seeds: Seeds,
    /// The pose tracker (None: ground truth, [`Perception::GroundTruth`]).
    tracker: Option<PoseTracker>,
    /// The plan tracked in closed loop ([`Execution::Tracked`]), which makes the planned step.
    plan_tracker: Option<PlanTracker<'l>>,
    correction: Box<dyn Correction + 'l>,
    landing: Landing<'l>,
    stages: Vec<Stage>,
    /// The next control cycle's place (None: the episode has ended).
    at: Option<StageCursor>,
    stage_plan: StagePlan,
    /// The first stage's plan (the one the record names): candidate and cost.
    first_plan: Option<(usize, f64)>,
    /// The true yaw at the start (rad).
    true_yaw0: f64,
    /// The estimated yaw at the first step (rad), once seen.
    yaw0: Option<f64>,
    steps: Vec<StepRecord>,
    dropped: bool,
}

impl std::fmt::Debug for EpisodeRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EpisodeRun")
            .field("method", &self.method)
            .field("seeds", &self.seeds)
            .field("at", &self.at)
            .field("steps", &self.steps.len())
            .field("dropped", &self.dropped)
            .finish_non_exhaustive()
    }
}

/// What one control cycle decided, and what it saw: the input of [`EpisodeRun::execute`].
#[derive(Debug, Clone)]
pub struct ControlCycle {
    /// The world's true state when the camera saw it.
    pub truth: SimState,
    /// The observation (estimate, cloud, times).
    pub observation: Observation,
    /// The command and what the correction reported.
    pub corrected: Corrected,
    /// The plan's time (ms; 0 at a step that did not plan).
    pub plan_ms: f64,
    /// The correction's time (ms).
    pub correction_ms: f64,
}

impl<'l> EpisodeRun<'l> {
    /// Resets `world` to the random initial state of `seeds.state` and prepares the episode
    /// of `correction`, recorded as `method`, its pose from `perception`.
    pub fn start(
        parts: LoopParts<'l>,
        world: &mut dyn Simulator,
        (method, correction): (&str, Box<dyn Correction + 'l>),
        seeds: Seeds,
        perception: Perception,
    ) -> Result<Self> {
        let tracker = match perception {
            Perception::Camera => Some(tracker(&parts, seeds.state)?),
            Perception::GroundTruth => None,
        };
        let plan_tracker = match parts.config.execution {
            Execution::Tracked => Some(PlanTracker::new(parts.assets, parts.config)?),
            Execution::Planned | Execution::Encoders => None,
        };
        let start = world.reset(&InitialState::random(seeds.state, &parts.assets.grasp))?;
        let stages = parts.config.stages(seeds.state);
        let steps = stages.iter().map(|s| s.steps).sum();
        Ok(Self {
            parts,
            method: method.to_string(),
            seeds,
            tracker,
            plan_tracker,
            correction,
            landing: Landing::at_start(parts.assets, &start.q)?,
            at: StageCursor::default().settle(&stages),
            stages,
            stage_plan: StagePlan {
                true_yaw0: start.q[TaskLayout::YAW],
                ..StagePlan::default()
            },
            first_plan: None,
            true_yaw0: start.q[TaskLayout::YAW],
            yaw0: None,
            steps: Vec::with_capacity(steps),
            dropped: false,
        })
    }

    /// Whether the episode has ended (every stage run, or a drop).
    pub fn is_done(&self) -> bool {
        self.at.is_none()
    }

    /// The control cycle of the next step, the simulation excluded: render and estimate the
    /// pose, build q from the encoders and the estimate, plan (at a stage's step 0, or every
    /// step when replanning), correct. `Err` if the episode has ended.
    pub fn control(&mut self, world: &dyn Simulator) -> Result<ControlCycle> {
        let at = self.cursor()?;
        let truth = world.state();
        let observation = self.observe(world, &truth)?; // depth + segmentation, estimate
        let q = measured_state(&truth, &observation); // joint encoders + estimate
        let plan_ms = self.plan(at, &q, &truth)?;
        let stage = &self.stages[at.stage];
        let row = self.stage_plan.plan.as_ref().and_then(|p| p.rows.get(at.t));
        let config = self.parts.config;
        let mut ctx = StepContext {
            t: at.t,
            steps: stage.steps,
            stage,
            step_secs: config.step_secs,
            q: &q,
            origin: config.execution.origin(&q, row),
            action: row.map_or([0.0; HAND_TASK_DOF], |r| r.action),
            plan: self.stage_plan.plan.as_ref(),
            observation: &observation,
            stage_yaw0: self.stage_plan.yaw0,
            stage_turn: self.stage_plan.turn.0,
            hold_yaw: self.stage_plan.hold_yaw.0,
            truth: &truth,
            true_stage_yaw0: self.stage_plan.true_yaw0,
            true_stage_turn: self.stage_plan.turn.1,
            true_hold_yaw: self.stage_plan.hold_yaw.1,
            world,
        };
        let starts_from_step = self.correction.starts_from_the_plans_step();
        if let (Some(tracker), Some(_), true) = (&mut self.plan_tracker, ctx.plan, starts_from_step)
        {
            (ctx.origin, ctx.action) = tracker.origin_and_action(&ctx)?;
        }
        let (corrected, correction_ms) = timed(|| self.correction.correct(&ctx))?;
        Ok(ControlCycle {
            truth,
            observation,
            corrected,
            plan_ms,
            correction_ms,
        })
    }

    /// Shows `observer` the cycle, executes its command in `world` for the step's length and
    /// records the step.
    pub fn execute(
        &mut self,
        world: &mut dyn Simulator,
        cycle: ControlCycle,
        observer: &mut dyn StepObserver,
    ) -> Result<()> {
        let at = self.cursor()?;
        let stage = self.stages[at.stage];
        if observer.observes() {
            self.show(observer, &*world, at, &cycle)?;
        }
        let ControlCycle {
            truth,
            observation,
            corrected,
            plan_ms,
            correction_ms,
        } = cycle;
        let diagnostics = Diagnostics {
            lp_eta: corrected.lp_eta,
            projection: corrected.projection,
        };
        let mode = corrected.mode.unwrap_or(stage.mode);
        let step_secs = self.parts.config.step_secs;
        let (status, simulation_ms) = timed(|| corrected.command.send(world, step_secs))?;
        let record = StepRecord {
            ms: StageMs {
                render: observation.render_ms,
                perception: observation.perception_ms,
                plan: plan_ms,
                correction: correction_ms,
                simulation: simulation_ms,
            },
            stage: at.stage,
            mode,
            landing_error_m: self.landing.error(&stage, at.t, &world.state())?,
            ..step_record(
                self.steps.len(),
                (&truth, &observation),
                &*world,
                status,
                diagnostics,
            )
        };
        if observer.observes() {
            observer.on_step_recorded(&record, &*world)?;
        }
        self.record(record, at);
        Ok(())
    }

    /// The episode's record, the world ending as `world` is.
    pub fn finish(self, world: &dyn Simulator) -> EpisodeRecord {
        let end = world.state();
        EpisodeRecord {
            method: self.method,
            seed: self.seeds.state,
            noise_seed: self.seeds.noise,
            steps: self.steps,
            final_yaw_change: end.q[TaskLayout::YAW] - self.true_yaw0,
            dropped: self.dropped,
            plan: self.first_plan,
            final_tilt: end.q[TaskLayout::ROLL].hypot(end.q[TaskLayout::PITCH]),
        }
    }

    /// The next cycle's place; `Err` once the episode has ended.
    fn cursor(&self) -> Result<StageCursor> {
        self.at.ok_or(crate::error::TaskError::Invalid {
            name: "episode",
            reason: "it has ended: no control cycle is left".into(),
        })
    }

    /// This step's pose of the screwdriver: the tracker's estimate, or the truth.
    fn observe(&mut self, world: &dyn Simulator, truth: &SimState) -> Result<Observation> {
        match &mut self.tracker {
            Some(tracker) => {
                let tips = encoder_fingertips(self.parts.assets, truth)?;
                tracker.observe_touching(world, Some(tips))
            }
            None => Ok(Observation::of_truth(
                world.object_pose(),
                [
                    truth.q[TaskLayout::ROLL],
                    truth.q[TaskLayout::PITCH],
                    truth.q[TaskLayout::YAW],
                ],
            )),
        }
    }

    /// At a stage's step 0, notes the stage's start yaws and samples its plan; later, under
    /// [`Replan::EveryStep`], replans. Nothing for a method that follows no plan. The time
    /// it took (ms).
    fn plan(&mut self, at: StageCursor, q: &[f64; TASK_DOF], truth: &SimState) -> Result<f64> {
        let start = Instant::now();
        if at.t == 0 {
            self.plan_stage(at.stage, q, truth)?;
        } else if self.parts.config.replan == Replan::EveryStep {
            let Some(previous) = &self.stage_plan.plan else {
                return Ok(0.0);
            };
            let request = ReplanRequest { previous, t: at.t };
            let seed = self
                .stage_seed(at.stage)
                .wrapping_add(STEP_NOISE_STRIDE.wrapping_mul(at.t as u64));
            let stage = &self.stages[at.stage];
            self.stage_plan.plan = Some(self.parts.planner.replan(q, stage, seed, &request)?);
        } else {
            return Ok(0.0);
        }
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// The stage's start: its yaws, and its plan from `q` for a method that follows one (the
    /// paper plans once per stage), its noise from the episode's noise seed plus
    /// [`STAGE_NOISE_STRIDE`] times the stage index.
    fn plan_stage(&mut self, s: usize, q: &[f64; TASK_DOF], truth: &SimState) -> Result<()> {
        let (yaw0, true_yaw0) = (q[TaskLayout::YAW], truth.q[TaskLayout::YAW]);
        let episode_yaw0 = *self.yaw0.get_or_insert(yaw0);
        let rule = self.parts.config.turn_goal;
        self.stage_plan = StagePlan {
            plan: None,
            yaw0,
            true_yaw0,
            turn: (
                rule.stage_turn(&self.stages, s, (episode_yaw0, yaw0)),
                rule.stage_turn(&self.stages, s, (self.true_yaw0, true_yaw0)),
            ),
            hold_yaw: (rule.hold_yaw(yaw0), rule.hold_yaw(true_yaw0)),
        };
        if self.correction.follows_plan() {
            let plan = self
                .parts
                .planner
                .plan(q, &self.stages[s], self.stage_seed(s))?;
            self.first_plan.get_or_insert((plan.candidate, plan.cost));
            self.stage_plan.plan = Some(plan);
        }
        Ok(())
    }

    /// The noise seed of stage `s`'s first plan.
    fn stage_seed(&self, s: usize) -> u64 {
        self.seeds
            .noise
            .wrapping_add(STAGE_NOISE_STRIDE.wrapping_mul(s as u64))
    }

    /// Shows `observer` the control update of `cycle` at `at`.
    fn show(
        &self,
        observer: &mut dyn StepObserver,
        world: &dyn Simulator,
        at: StageCursor,
        cycle: &ControlCycle,
    ) -> Result<()> {
        let plan = self.stage_plan.plan.as_ref();
        observer.on_control_update(&ControlUpdate {
            step: self.steps.len(),
            stage_index: at.stage,
            stage: &self.stages[at.stage],
            t: at.t,
            world,
            estimate: cycle.observation.estimate.world_from_object,
            planned_tips: self.planned_tips(plan, at.t)?,
            cloud: &cycle.observation.cloud,
            plan,
            corrected: &cycle.corrected,
        })
    }

    /// Keeps a step's record and moves on; a drop ends the episode.
    fn record(&mut self, record: StepRecord, at: StageCursor) {
        self.dropped = record.dropped;
        self.steps.push(record);
        self.at = match self.dropped {
            true => None,
            false => at.next().settle(&self.stages),
        };
    }

    /// The fingertips at the plan's state after step `t` of its stage (the last row's at the
    /// end), for an observer; `None` without a plan.
    fn planned_tips(
        &self,
        plan: Option<&Plan>,
        t: usize,
    ) -> Result<Option<[nalgebra::Point3<f64>; 3]>> {
        let Some(row) = plan.and_then(|p| p.rows.get(t + 1).or(p.rows.last())) else {
            return Ok(None);
        };
        let model = &self.parts.assets.model;
        let kin = model.kinematics(&row.state)?;
        Ok(Some(model.fingertip_positions(&kin)))
    }
}

/// The fingertips' positions (world) from the joint encoders alone: the hand's forward
/// kinematics, the object's joints left at 0 (they do not move a fingertip).
fn encoder_fingertips(
    assets: &crate::TaskAssets,
    truth: &SimState,
) -> Result<[nalgebra::Point3<f64>; 3]> {
    let mut q = truth.q;
    for i in [TaskLayout::ROLL, TaskLayout::PITCH, TaskLayout::YAW] {
        q[i] = 0.0;
    }
    let kin = assets.model.kinematics(&q)?;
    Ok(assets.model.fingertip_positions(&kin))
}

/// The pose tracker of an episode, its camera noise drawn from `seed`.
fn tracker(parts: &LoopParts<'_>, seed: u64) -> Result<PoseTracker> {
    let camera = CameraConfig {
        noise_seed: seed,
        ..parts.config.camera
    };
    PoseTracker::sharing(
        parts.assets.registration()?,
        camera,
        parts.assets.model.mounting.world_from_screwdriver_base,
    )
}

/// `f`'s value and its wall-clock time (ms).
fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let start = Instant::now();
    let value = f()?;
    Ok((value, start.elapsed().as_secs_f64() * 1e3))
}
