//! The perception-planning-correction-control loop of one episode.

use hand_sim::{CameraConfig, Simulator, WorldStatus, TASK_DOF};
use nalgebra::Point3;
use sdf_contact::ProjectorConfig;

use crate::episode_run::{EpisodeRun, Landing};
use crate::error::Result;
use crate::execution::Execution;
use crate::expert::ExpertConfig;
use crate::hand_contact_model::HandContactModel;
use crate::layout::EPISODE_STEPS;
use crate::lp_ds_correction::LpDsConfig;
use crate::method::Method;
use crate::methods::Command;
use crate::observer::{NoObserver, StepObserver};
use crate::planner::{Plan, Planner};
use crate::pose_tracker::PoseTracker;
use crate::record::EpisodeRecord;
use crate::regrasp::FingertipHomes;
use crate::replan::Replan;
use crate::task::{Stage, Task};
use crate::task_world::TaskAssets;

/// Settings of an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// The task: the paper's turn (default) or a quarter turn in stages.
    pub task: Task,
    /// Steps of each turn stage (default 12).
    pub steps: usize,
    /// Simulated time each action is held (default 1 s).
    pub step_secs: f64,
    /// The camera (default: the reference's; its noise seed is replaced by the trial seed).
    pub camera: CameraConfig,
    /// The projection (default: the paper's gradient descent).
    pub projector: ProjectorConfig,
    /// How deep inside the surface the projection puts a fingertip that the plan's target
    /// leaves outside it (m; default PRESS_DEPTH). A target on the surface presses with no
    /// force under position control; one `d` inside presses with about the fingertip's PD
    /// stiffness times d.
    pub press_depth_m: f64,
    /// The same for [`Method::Upright`] alone (m; default None: `press_depth_m`). Upright's
    /// targets lie on the upright screwdriver, so a deeper press squeezes the handle back
    /// upright instead of tipping it further (docs/RESULTS.md, "Pressing harder").
    pub upright_press_depth_m: Option<f64>,
    /// The LP + DS correction (default: the paper's LP, K_x and DS).
    pub lp_ds: LpDsConfig,
    /// The expert (default: -pi/2 over the episode).
    pub expert: ExpertConfig,
    /// What the plan's actions are added to (default: the plan's own joints, the paper's
    /// open-loop execution).
    pub execution: Execution,
    /// When plan-following methods plan (default: once per stage, the paper's).
    pub replan: Replan,
    /// Replanning: the share of the sampler's steps re-run from the previous plan, in
    /// (0, 1] (default 0.5: DDIM-16 runs its last 8 steps).
    pub warm_strength: f64,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            task: Task::Turn,
            steps: EPISODE_STEPS,
            step_secs: 1.0,
            camera: CameraConfig::default(),
            projector: ProjectorConfig::default(),
            press_depth_m: PRESS_DEPTH,
            upright_press_depth_m: None,
            lp_ds: LpDsConfig::default(),
            expert: ExpertConfig::default(),
            execution: Execution::default(),
            replan: Replan::default(),
            warm_strength: 0.5,
        }
    }
}

impl LoopConfig {
    /// The press depth of [`Method::Upright`] (m).
    pub fn upright_depth(&self) -> f64 {
        self.upright_press_depth_m.unwrap_or(self.press_depth_m)
    }

    /// The stages of the episode of `seed`: the task's schedule ([`Task::schedule`]) with
    /// each turn stage `steps` long; the paper's turn aims for the expert's goal.
    pub fn stages(&self, seed: u64) -> Vec<Stage> {
        let mut stages = self.task.schedule(seed);
        for stage in stages.iter_mut().filter(|s| !s.mode.lifts_any()) {
            stage.steps = self.steps;
            if self.task == Task::Turn {
                stage.turn = self.expert.goal_yaw;
            }
        }
        stages
    }
}

/// The default of [`LoopConfig::press_depth_m`] (m; 4 mm): the demonstrations' 8 N grip
/// ([`ExpertConfig::grip_force_n`]) over the fingertip normal stiffness the hand's joint PD
/// gives at settled grasps (1,500-2,400 N/m, [`ds_attractor::pd_compliance`]). The depths
/// tried on the validation trials are in docs/RESULTS.md ("Validation").
pub const PRESS_DEPTH: f64 = 0.004;

/// Runs episodes of any method against one planner.
pub struct ClosedLoop<'a> {
    assets: &'a TaskAssets,
    planner: &'a dyn Planner,
    config: LoopConfig,
    engine: Option<&'a WorldFactory<'a>>,
}

/// Makes a fresh world of some engine for an episode (see [`ClosedLoop::with_engine`]).
pub type WorldFactory<'a> = dyn Fn(&TaskAssets) -> Result<Box<dyn Simulator>> + Sync + 'a;

impl std::fmt::Debug for ClosedLoop<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosedLoop")
            .field("config", &self.config)
            .finish()
    }
}

impl<'a> ClosedLoop<'a> {
    /// A loop over `assets` planning with `planner`.
    pub fn new(assets: &'a TaskAssets, planner: &'a dyn Planner, config: LoopConfig) -> Self {
        Self {
            assets,
            planner,
            config,
            engine: None,
        }
    }

    /// The same loop, its episodes (in [`ClosedLoop::run`], and so in campaigns) in worlds
    /// made by `engine` instead of the assets' own ([`TaskAssets::simulator`]).
    pub fn with_engine(self, engine: &'a WorldFactory<'a>) -> Self {
        Self {
            engine: Some(engine),
            ..self
        }
    }

    /// The task's assets (and the engine of their worlds).
    pub fn assets(&self) -> &TaskAssets {
        self.assets
    }

    /// The loop's settings.
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }

    /// The loop's planner.
    pub fn planner(&self) -> &dyn Planner {
        self.planner
    }

    /// One episode of `method` in a fresh world (of [`ClosedLoop::with_engine`]'s factory, by
    /// default [`TaskAssets::simulator`], on the assets' engine); see [`ClosedLoop::run_in`].
    pub fn run(&self, method: Method, seed: u64, noise_seed: u64) -> Result<EpisodeRecord> {
        self.run_observed(method, seed, noise_seed, &mut NoObserver)
    }

    /// [`ClosedLoop::run`], showing `observer` every control update (an [`crate::EpisodeVideo`]
    /// records them).
    pub fn run_observed(
        &self,
        method: Method,
        seed: u64,
        noise_seed: u64,
        observer: &mut dyn StepObserver,
    ) -> Result<EpisodeRecord> {
        let mut world = match self.engine {
            Some(make) => make(self.assets)?,
            None => self.assets.simulator()?,
        };
        self.run_in_observed(world.as_mut(), method, (seed, noise_seed), observer)
    }

    /// One episode of `method` in `world` (any engine), from the random initial state of
    /// `seed`, diffusion noise from `noise_seed`. A drop ends the episode early (recorded,
    /// not an error).
    pub fn run_in(
        &self,
        world: &mut dyn Simulator,
        method: Method,
        seed: u64,
        noise_seed: u64,
    ) -> Result<EpisodeRecord> {
        self.run_in_observed(world, method, (seed, noise_seed), &mut NoObserver)
    }

    /// [`ClosedLoop::run_in`], showing `observer` every control update before its command
    /// is executed; `(seed, noise_seed)` as there.
    pub fn run_in_observed(
        &self,
        world: &mut dyn Simulator,
        method: Method,
        seeds: (u64, u64),
        observer: &mut dyn StepObserver,
    ) -> Result<EpisodeRecord> {
        let mut run = EpisodeRun::start(self, world, method, seeds)?;
        while !run.is_done() {
            let cycle = run.control(&*world)?;
            run.execute(world, cycle, observer)?;
        }
        Ok(run.finish(&*world))
    }

    /// The fingertips at the plan's state after step `t` of its stage (the last row's at the
    /// end), for an observer; `None` without a plan.
    pub(crate) fn planned_tips(
        &self,
        plan: Option<&Plan>,
        t: usize,
    ) -> Result<Option<[Point3<f64>; 3]>> {
        let Some(row) = plan.and_then(|p| p.rows.get(t + 1).or(p.rows.last())) else {
            return Ok(None);
        };
        let kin = self.assets.model.kinematics(&row.state)?;
        Ok(Some(self.assets.model.fingertip_positions(&kin)))
    }

    /// The true fingertip contacts at the start, for the regrasps' landing errors.
    pub(crate) fn landing(&self, q: &[f64; TASK_DOF]) -> Result<Landing<'_>> {
        let contacts = HandContactModel::new(&self.assets.model, &self.assets.composite);
        Ok(Landing::new(
            &self.assets.model,
            FingertipHomes::record(&self.assets.model, &contacts, q)?,
        ))
    }

    /// The pose tracker of an episode, its camera noise drawn from `seed`.
    pub(crate) fn tracker(&self, seed: u64) -> Result<PoseTracker> {
        let camera = CameraConfig {
            noise_seed: seed,
            ..self.config.camera
        };
        PoseTracker::sharing(
            self.assets.registration()?,
            camera,
            self.assets.model.mounting.world_from_screwdriver_base,
        )
    }

    /// Sends `command` to `world` and steps it for the step's length; the world's health.
    pub(crate) fn execute(
        &self,
        world: &mut dyn Simulator,
        command: Command,
    ) -> Result<WorldStatus> {
        let mut status = WorldStatus::Ok;
        match command {
            Command::Hold(targets) => {
                world.set_joint_targets(&targets)?;
                status = world.step(self.config.step_secs)?.status;
            }
            Command::Stream(targets) => {
                let dt = self.config.step_secs / targets.len().max(1) as f64;
                for t in targets {
                    world.set_joint_targets(&t)?;
                    // An engine warning of an earlier sub-step is kept for the record.
                    let now = world.step(dt)?.status;
                    if now != WorldStatus::Ok {
                        status = now;
                    }
                    if status.ends_episode() {
                        break;
                    }
                }
            }
        }
        Ok(status)
    }
}
