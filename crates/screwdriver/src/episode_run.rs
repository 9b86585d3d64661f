//! One episode driven a step at a time: [`EpisodeRun`] cuts [`ClosedLoop::run_in`]'s loop at
//! its control cycle (perception, plan, correction), so the cycle can be run, timed and
//! benchmarked without the simulation.

use std::time::Instant;

use hand_sim::{
    HandScrewdriverModel, InitialState, SimState, Simulator, TaskLayout, WorldStatus,
    HAND_TASK_DOF, TASK_DOF,
};

use crate::closed_loop::ClosedLoop;
use crate::contact_mode::ContactMode;
use crate::episode::Episode;
use crate::error::Result;
use crate::method::Method;
use crate::methods::{Corrected, Correction};
use crate::observer::{ControlUpdate, StepObserver};
use crate::pose_tracker::{nearest_branch, Observation, PoseTracker};
use crate::record::{EpisodeRecord, StageMs, StepRecord};
use crate::regrasp::FingertipHomes;
use crate::replan::Replan;
use crate::task::Stage;

/// One episode of one method in one world, a step at a time.
pub struct EpisodeRun<'l> {
    closed_loop: &'l ClosedLoop<'l>,
    tracker: PoseTracker,
    correction: Box<dyn Correction + 'l>,
    episode: Episode,
    landing: Landing<'l>,
    stages: Vec<Stage>,
    /// The stage and the step within it of the next control cycle.
    at: (usize, usize),
    /// Steps recorded.
    step: usize,
    done: bool,
}

impl std::fmt::Debug for EpisodeRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EpisodeRun")
            .field("at", &self.at)
            .field("step", &self.step)
            .field("done", &self.done)
            .finish()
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
    /// Resets `world` to the random initial state of `seed` and prepares the episode of
    /// `method` (diffusion noise from `noise_seed`).
    pub fn start(
        closed_loop: &'l ClosedLoop<'l>,
        world: &mut dyn Simulator,
        method: Method,
        (seed, noise_seed): (u64, u64),
    ) -> Result<Self> {
        let tracker = closed_loop.tracker(seed)?;
        let correction = method.correction(closed_loop.assets(), closed_loop.config())?;
        let start = world.reset(&InitialState::random(seed, &closed_loop.assets().grasp))?;
        let stages = closed_loop.config().stages(seed);
        let steps = stages.iter().map(|s| s.steps).sum();
        let episode = Episode::start(method, (seed, noise_seed), &start, steps);
        let landing = closed_loop.landing(&start.q)?;
        let mut run = Self {
            closed_loop,
            tracker,
            correction,
            episode,
            landing,
            stages,
            at: (0, 0),
            step: 0,
            done: false,
        };
        run.skip_empty_stages();
        Ok(run)
    }

    /// Whether the episode has ended (every stage run, or a drop).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The control cycle of the next step, the simulation excluded: render and estimate the
    /// pose, build q from the encoders and the estimate, plan (at a stage's step 0, or every
    /// step when replanning), correct.
    pub fn control(&mut self, world: &dyn Simulator) -> Result<ControlCycle> {
        let (s, t) = self.at;
        let stage = &self.stages[s];
        let config = self.closed_loop.config();
        let planner = self.closed_loop.planner();
        let truth = world.state();
        let observation = self.tracker.observe(world)?; // depth + segmentation, estimate
        let q = measured_state(&truth, &observation); // joint encoders + estimate
        let follows = self.correction.follows_plan();
        let plan_ms = match t {
            0 => self
                .episode
                .plan((s, stage), (&q, &truth), planner, follows)?,
            _ if config.replan == Replan::EveryStep => {
                self.episode
                    .replan((s, stage, t), &q, planner, config.warm_strength)?
            }
            _ => 0.0,
        };
        let ctx = self
            .episode
            .context((stage, t), &q, (&truth, &observation), world, config);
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
        let (s, t) = self.at;
        let stage = self.stages[s];
        let ControlCycle {
            truth,
            observation,
            corrected,
            plan_ms,
            correction_ms,
        } = cycle;
        if observer.observes() {
            let plan = self.episode.plan_in_force();
            observer.on_control_update(&ControlUpdate {
                step: self.step,
                world: &*world,
                estimate: observation.estimate.world_from_object,
                planned_tips: self.closed_loop.planned_tips(plan, t)?,
                cloud: &observation.cloud,
                plan,
                lp_forces: corrected.lp_forces,
            })?;
        }
        let (status, simulation_ms) = timed(|| self.closed_loop.execute(world, corrected.command))?;
        let ms = StageMs {
            render: observation.render_ms,
            perception: observation.perception_ms,
            plan: plan_ms,
            correction: correction_ms,
            simulation: simulation_ms,
        };
        let diagnostics = (corrected.lp_eta, corrected.projection);
        let record = step_record(
            self.step,
            (&truth, &observation),
            &*world,
            status,
            diagnostics,
        );
        let landed = self.landing.error(&stage, t, &world.state())?;
        self.step += 1;
        let record = StepRecord {
            ms,
            stage: s,
            mode: stage.mode,
            landing_error_m: landed,
            ..record
        };
        if observer.observes() {
            observer.on_step_recorded(&record)?;
        }
        if self.episode.record(record) {
            self.done = true; // dropped
            return Ok(());
        }
        self.at = (s, t + 1);
        self.skip_empty_stages();
        Ok(())
    }

    /// The episode's record, the world ending as `world` is.
    pub fn finish(self, world: &dyn Simulator) -> EpisodeRecord {
        self.episode.finish(&world.state())
    }

    /// Moves past the stages whose steps are all run (and those of no steps); done after
    /// the last.
    fn skip_empty_stages(&mut self) {
        while let Some(stage) = self.stages.get(self.at.0) {
            if self.at.1 < stage.steps {
                return;
            }
            self.at = (self.at.0 + 1, 0);
        }
        self.done = true;
    }
}

/// The true start-of-episode contacts the regrasps aim the lifted fingertips at.
pub(crate) struct Landing<'a> {
    model: &'a HandScrewdriverModel,
    homes: FingertipHomes,
}

impl<'a> Landing<'a> {
    /// The landing check of `homes`.
    pub(crate) fn new(model: &'a HandScrewdriverModel, homes: FingertipHomes) -> Self {
        Self { model, homes }
    }

    /// After the last step of a regrasp, the largest distance of a lifted fingertip's centre
    /// from its home at the state `after` (m, ground truth); None after any other step.
    fn error(&self, stage: &Stage, t: usize, after: &SimState) -> Result<Option<f64>> {
        if !stage.mode.lifts_any() || t + 1 != stage.steps {
            return Ok(None);
        }
        let tips = self
            .model
            .fingertip_positions(&self.model.kinematics(&after.q)?);
        let mut worst: f64 = 0.0;
        for f in (0..3).filter(|&f| !stage.mode.in_contact[f]) {
            let home = self.homes.home_in_world(self.model, &after.q, f)?;
            worst = worst.max((tips[f] - home).norm());
        }
        Ok(Some(worst))
    }
}

/// `f`'s value and its wall-clock time (ms).
fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let start = Instant::now();
    let value = f()?;
    Ok((value, start.elapsed().as_secs_f64() * 1e3))
}

/// q from the joint encoders and the estimated pose (cap unobservable: 0).
fn measured_state(state: &SimState, obs: &Observation) -> [f64; TASK_DOF] {
    let mut q = state.q;
    q[TaskLayout::ROLL] = obs.rpy[0];
    q[TaskLayout::PITCH] = obs.rpy[1];
    q[TaskLayout::YAW] = obs.rpy[2];
    q[TaskLayout::CAP] = 0.0;
    q
}

/// The step's record from the truth and observation before it and the world after it
/// (stage times zero; the loop fills them in).
fn step_record(
    step: usize,
    (before, obs): (&SimState, &Observation),
    world: &dyn Simulator,
    status: WorldStatus,
    (lp_eta, projection): (Option<f64>, Option<(usize, f64)>),
) -> StepRecord {
    let after = world.state();
    let truth = [
        before.q[TaskLayout::ROLL],
        before.q[TaskLayout::PITCH],
        before.q[TaskLayout::YAW],
    ];
    let half = std::f64::consts::FRAC_PI_2;
    let yaw_error = obs.rpy[2] - nearest_branch(truth[2], obs.rpy[2], 2);
    StepRecord {
        step,
        truth_rpy: truth,
        estimate_rpy: obs.rpy,
        yaw_error: yaw_error.clamp(-half, half),
        yaw_change: after.q[TaskLayout::YAW] - before.q[TaskLayout::YAW],
        contacts_held: world.contacts().map(|c| c.in_contact),
        normal_forces: world.contacts().map(|c| c.normal_force),
        dropped: status.ends_episode(),
        world_status: (status != WorldStatus::Ok).then(|| status.name().to_string()),
        handle_top_offset: world.handle_top_offset(),
        hand_q: after.q[..HAND_TASK_DOF].to_vec(),
        lp_eta,
        projection,
        fitness: obs.estimate.fitness,
        ms: StageMs::default(),
        stage: 0,
        mode: ContactMode::TURN,
        landing_error_m: None,
    }
}
