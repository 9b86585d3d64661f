//! The perception-planning-correction-control loop of one episode.

use std::time::Instant;

use grasp_lp::{GraspConfig as LpConfig, MarginSolver};
use hand_sim::{
    CameraConfig, HandWorld, InitialState, SimState, Simulator, TaskLayout, WorldStatus,
    HAND_TASK_DOF, TASK_DOF,
};
use sdf_contact::ProjectorConfig;

use crate::error::Result;
use crate::execution::Execution;
use crate::expert::{expert_step, ExpertConfig};
use crate::hand_contact_model::HandContactModel;
use crate::layout::EPISODE_STEPS;
use crate::lp_ds_correction::{LpDsConfig, LpDsCorrector, LpDsInput};
use crate::method::Method;
use crate::planner::{Plan, Planner};
use crate::pose_tracker::{nearest_branch, Observation, PoseTracker};
use crate::projection_correction::ProjectionCorrector;
use crate::record::{EpisodeRecord, StageMs, StepRecord};
use crate::task_world::TaskAssets;

/// Settings of an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// Steps (default 12).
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
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            steps: EPISODE_STEPS,
            step_secs: 1.0,
            camera: CameraConfig::default(),
            projector: ProjectorConfig::default(),
            press_depth_m: PRESS_DEPTH,
            upright_press_depth_m: None,
            lp_ds: LpDsConfig::default(),
            expert: ExpertConfig::default(),
            execution: Execution::default(),
        }
    }
}

impl LoopConfig {
    /// The press depth of [`Method::Upright`] (m).
    pub fn upright_depth(&self) -> f64 {
        self.upright_press_depth_m.unwrap_or(self.press_depth_m)
    }
}

/// The default of [`LoopConfig::press_depth_m`] (m): the demonstrations' 8 N grip
/// ([`ExpertConfig::grip_force_n`]) over the fingertip normal stiffness the hand's joint PD
/// gives at settled grasps (1,500-2,400 N/m, [`ds_attractor::pd_compliance`]). On 120
/// validation trials (seed 5000; docs/RESULTS.md) with the shipped model, depths of 0, 2, 4
/// and 6 mm turned 1.104, 1.110, 1.151 and 1.198 rad (baseline 1.098), with drops of 17.5%,
/// 20.0%, 23.3% and 41.7%. With the previous model (no linear skip), 1-8 mm turned 0.780 to
/// 0.949 rad, with drops rising from 49% to 77%.
pub const PRESS_DEPTH: f64 = 0.004;

/// What a method commands for one step.
enum Command {
    /// One set of targets held for the step.
    Hold([f64; HAND_TASK_DOF]),
    /// Targets at a fixed rate over the step.
    Stream(Vec<[f64; HAND_TASK_DOF]>),
}

/// Runs episodes of any method against one planner.
pub struct ClosedLoop<'a> {
    assets: &'a TaskAssets,
    planner: &'a dyn Planner,
    config: LoopConfig,
}

impl std::fmt::Debug for ClosedLoop<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosedLoop")
            .field("config", &self.config)
            .finish()
    }
}

/// Per-step outputs of the correction besides the command.
#[derive(Default)]
struct Diagnostics {
    lp_eta: Option<f64>,
    projection: Option<(usize, f64)>,
}

impl<'a> ClosedLoop<'a> {
    /// A loop over `assets` planning with `planner`.
    pub fn new(assets: &'a TaskAssets, planner: &'a dyn Planner, config: LoopConfig) -> Self {
        Self {
            assets,
            planner,
            config,
        }
    }

    /// The loop's settings.
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }

    /// The loop's planner.
    pub fn planner(&self) -> &dyn Planner {
        self.planner
    }

    /// One episode of `method` from the random initial state of `seed`, diffusion noise from
    /// `noise_seed`. A drop ends the episode early (recorded, not an error).
    pub fn run(&self, method: Method, seed: u64, noise_seed: u64) -> Result<EpisodeRecord> {
        let assets = self.assets;
        let mut world = assets.world()?;
        let camera = CameraConfig {
            noise_seed: seed,
            ..self.config.camera
        };
        let mut tracker = PoseTracker::sharing(
            assets.registration()?,
            camera,
            assets.model.mounting.world_from_screwdriver_base,
        )?;
        let contact_model = HandContactModel::new(&assets.model, &assets.composite);
        let depth = match method {
            Method::Upright => self.config.upright_depth(),
            _ => self.config.press_depth_m,
        };
        let projection_model = HandContactModel::new(&assets.model, &assets.composite)
            .one_sided()
            .pressing(depth)?;
        let projector = ProjectionCorrector::new(self.config.projector.clone())?;
        let mut lp_ds = LpDsCorrector::new(self.config.lp_ds.clone())?;
        let mut expert_lp = MarginSolver::new(LpConfig::default())?;
        let start = world.reset(&InitialState::random(seed, &assets.grasp))?;
        let yaw0 = start.q[TaskLayout::YAW];
        let mut plan: Option<Plan> = None;
        let mut estimated_yaw0 = 0.0;
        let mut steps = Vec::with_capacity(self.config.steps);
        let mut dropped = false;
        for t in 0..self.config.steps {
            let before = world.state();
            let obs = tracker.observe(&world)?; // render depth + segmentation, estimate pose
            let q = measured_state(&before, &obs); // joint encoders + estimated pose
            let t_plan = Instant::now();
            if t == 0 {
                estimated_yaw0 = q[TaskLayout::YAW];
            }
            if plan.is_none() && method != Method::Expert {
                plan = Some(self.planner.plan(&q, noise_seed)?); // plan once, at the start
            }
            let plan_ms = ms(t_plan);
            let row = plan.as_ref().and_then(|p| p.rows.get(t));
            let action = row.map_or([0.0; HAND_TASK_DOF], |r| r.action);
            // The configuration the plan's step starts from (the plan's joints or the encoders').
            let origin = self.config.execution.origin(&q, row);
            let t_corr = Instant::now();
            let mut diag = Diagnostics::default();
            let command = match method {
                Method::Baseline => Command::Hold(add(&origin, &action)),
                Method::Projection | Method::Upright => {
                    let mut held = origin;
                    if method == Method::Upright {
                        held[TaskLayout::ROLL] = 0.0;
                        held[TaskLayout::PITCH] = 0.0;
                    }
                    let (targets, p) = projector.correct_plan(&projection_model, &held, &action)?;
                    diag.projection = Some((p.iterations, p.max_residual));
                    Command::Hold(targets)
                }
                Method::LpDs | Method::Both => {
                    let mut planned = add(&origin, &action);
                    if method == Method::Both {
                        let (targets, p) =
                            projector.correct_plan(&projection_model, &origin, &action)?;
                        diag.projection = Some((p.iterations, p.max_residual));
                        planned = targets;
                    }
                    let input = LpDsInput {
                        q: &q,
                        planned: &planned,
                        commanded: &world.commanded_targets(),
                        report: &world.contacts(),
                        reference_point: obs.cloud_centroid,
                        duration_secs: self.config.step_secs,
                    };
                    let cmd = lp_ds.correct(&assets.model, &contact_model, &input)?;
                    diag.lp_eta = cmd.eta;
                    Command::Stream(cmd.targets)
                }
                Method::PoseTracking => {
                    // The plan's yaw (relative to its start) as the reference and its grip,
                    // executed from the estimated pose by the expert's sticking-contact IK to an
                    // upright target.
                    let (turn, grip) = plan
                        .as_ref()
                        .and_then(|p| p.reference(t))
                        .unwrap_or((0.0, self.config.expert.grip_force_n));
                    let config = ExpertConfig {
                        grip_force_n: grip,
                        ..self.config.expert
                    };
                    let step = expert_step(
                        &assets.model,
                        &contact_model,
                        &q,
                        estimated_yaw0 + turn,
                        &config,
                        assets.sim.joint_stiffness,
                        &mut expert_lp,
                    )?;
                    diag.lp_eta = step.margin;
                    Command::Hold(step.targets)
                }
                Method::Expert => {
                    let yaw_target = yaw0
                        + self.config.expert.goal_yaw * (t + 1) as f64 / self.config.steps as f64;
                    let step = expert_step(
                        &assets.model,
                        &contact_model,
                        &before.q,
                        yaw_target,
                        &self.config.expert,
                        assets.sim.joint_stiffness,
                        &mut expert_lp,
                    )?;
                    diag.lp_eta = step.margin;
                    Command::Hold(step.targets)
                }
            };
            let correction_ms = ms(t_corr);
            let t_sim = Instant::now();
            let status = self.execute(&mut world, command)?; // command, step 1 s
            let simulation_ms = ms(t_sim);
            let after = world.state();
            let record = step_record(t, &before, &after, &obs, &world, status, diag);
            let record = StepRecord {
                ms: StageMs {
                    render: obs.render_ms,
                    perception: obs.perception_ms,
                    plan: plan_ms,
                    correction: correction_ms,
                    simulation: simulation_ms,
                },
                ..record
            };
            dropped = record.dropped;
            steps.push(record);
            if dropped {
                break;
            }
        }
        Ok(EpisodeRecord {
            method: method.name().to_string(),
            seed,
            noise_seed,
            steps,
            final_yaw_change: world.state().q[TaskLayout::YAW] - yaw0,
            dropped,
            plan: plan.map(|p| (p.candidate, p.cost)),
        })
    }

    fn execute(&self, world: &mut HandWorld, command: Command) -> Result<WorldStatus> {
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
                    status = world.step(dt)?.status;
                    if status != WorldStatus::Ok {
                        break;
                    }
                }
            }
        }
        Ok(status)
    }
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

/// q's hand joints plus an action.
fn add(q: &[f64; TASK_DOF], action: &[f64; HAND_TASK_DOF]) -> [f64; HAND_TASK_DOF] {
    let mut out = [0.0; HAND_TASK_DOF];
    for i in 0..HAND_TASK_DOF {
        out[i] = q[i] + action[i];
    }
    out
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

fn step_record(
    step: usize,
    before: &SimState,
    after: &SimState,
    obs: &Observation,
    world: &HandWorld,
    status: WorldStatus,
    diag: Diagnostics,
) -> StepRecord {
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
        normal_forces: Some(world.contacts().map(|c| c.normal_force)),
        dropped: status != WorldStatus::Ok,
        handle_top_offset: world.handle_top_offset(),
        hand_q: after.q[..HAND_TASK_DOF].to_vec(),
        lp_eta: diag.lp_eta,
        projection: diag.projection,
        fitness: obs.estimate.fitness,
        ms: StageMs::default(),
    }
}
