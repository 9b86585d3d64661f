//! The seam every method plugs into: a [`Correction`] turns one step's context (the
//! estimate, the plan's row, the world's contacts) into a [`Command`].

use hand_sim::{SimState, Simulator, WorldStatus, HAND_TASK_DOF, TASK_DOF};
use nalgebra::Vector3;

use crate::error::Result;
use crate::plan::Plan;
use crate::pose_tracker::Observation;
use crate::task::Stage;

/// What a method sees at step `t` of a stage.
pub struct StepContext<'a> {
    /// Step index within the stage (0-based; the plan's row). The paper's turn is one stage.
    pub t: usize,
    /// Steps in the stage.
    pub steps: usize,
    /// The stage: its contact mode, steps and turn.
    pub stage: &'a Stage,
    /// How long the command is held (s).
    pub step_secs: f64,
    /// The joint encoders and the estimated pose (cap 0): what a real robot would know.
    pub q: &'a [f64; TASK_DOF],
    /// The configuration the plan's step starts from ([`crate::Execution::origin`]).
    pub origin: [f64; TASK_DOF],
    /// The plan's action at step t (zero without a plan or past its end; rad).
    pub action: [f64; HAND_TASK_DOF],
    /// The stage's plan, made at its step 0 (None for a method that follows none).
    pub plan: Option<&'a Plan>,
    /// This step's observation (the estimate and the scan's centroid).
    pub observation: &'a Observation,
    /// The estimated yaw at the stage's step 0 (rad).
    pub stage_yaw0: f64,
    /// The turn the stage makes from `stage_yaw0` (rad; [`crate::TurnGoal`]: the stage's own
    /// turn, or what is left to the episode's cumulative goal).
    pub stage_turn: f64,
    /// The yaw a regrasp's held fingers keep, on the estimate (rad; None: the yaw as it is).
    pub hold_yaw: Option<f64>,
    /// Ground truth before the step: for the expert alone, the upper reference.
    pub truth: &'a SimState,
    /// The true yaw at the start of the stage (rad): for the expert alone.
    pub true_stage_yaw0: f64,
    /// `stage_turn` from the true start yaw (rad): for the expert alone.
    pub true_stage_turn: f64,
    /// `hold_yaw` on the truth (rad): for the expert alone.
    pub true_hold_yaw: Option<f64>,
    /// The world, for what the hand itself senses (commanded targets, fingertip contacts).
    pub world: &'a dyn Simulator,
}

impl std::fmt::Debug for StepContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepContext")
            .field("t", &self.t)
            .field("stage", self.stage)
            .field("q", self.q)
            .field("origin", &self.origin)
            .field("action", &self.action)
            .finish_non_exhaustive()
    }
}

/// What a method commands for one step.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// One set of joint targets held for the step (task order, rad).
    Hold([f64; HAND_TASK_DOF]),
    /// Joint targets at a fixed rate over the step.
    Stream(Vec<[f64; HAND_TASK_DOF]>),
}

impl Command {
    /// Sends the command to `world` and steps it for `step_secs` (a stream's targets evenly
    /// spread over the step); the world's health, an engine warning of an earlier sub-step
    /// kept for the record.
    pub fn send(self, world: &mut dyn Simulator, step_secs: f64) -> Result<WorldStatus> {
        let mut status = WorldStatus::Ok;
        match self {
            Command::Hold(targets) => {
                world.set_joint_targets(&targets)?;
                status = world.step(step_secs)?.status;
            }
            Command::Stream(targets) => {
                let dt = step_secs / targets.len().max(1) as f64;
                for t in targets {
                    world.set_joint_targets(&t)?;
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

/// A step's command with what the correction reports about itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Corrected {
    /// The command.
    pub command: Command,
    /// The grasp LP's margin, where the method solves one.
    pub lp_eta: Option<f64>,
    /// The projection's iterations and final max |SDF|, where the method projects.
    pub projection: Option<(usize, f64)>,
    /// The grasp LP's force on each fingertip (index, middle, thumb; N, world frame; zero out
    /// of contact), where the method turns them into attractors (LP + DS).
    pub lp_forces: Option<[Vector3<f64>; 3]>,
    /// The force each fingertip's target presses with (index, middle, thumb; N, world frame),
    /// where the method knows it (the expert's and tracking's IK): a demonstration records it.
    pub forces: Option<[Vector3<f64>; 3]>,
    /// The contact mode the step held, where it is not the stage's (the expert putting back
    /// a fingertip lost in a turn): the step's record carries it.
    pub mode: Option<crate::contact_mode::ContactMode>,
}

impl Corrected {
    /// `command` with nothing to report.
    pub fn plain(command: Command) -> Self {
        Self {
            command,
            lp_eta: None,
            projection: None,
            lp_forces: None,
            forces: None,
            mode: None,
        }
    }
}

/// One method's step: the context in, the command out. One value serves one episode (it may
/// keep state between steps); [`crate::Method`] builds a fresh one for each.
pub trait Correction {
    /// Whether the method samples a diffusion plan at step 0 (the expert does not).
    fn follows_plan(&self) -> bool {
        true
    }

    /// Whether the command starts from the plan's step ([`StepContext::origin`] and
    /// [`StepContext::action`]); the loop makes the tracked step of
    /// [`crate::Execution::Tracked`] only for such a method (default: [`Correction::follows_plan`]).
    fn starts_from_the_plans_step(&self) -> bool {
        self.follows_plan()
    }

    /// The command for the step of `ctx`.
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected>;
}

/// `q`'s hand joints plus an action.
pub fn add(q: &[f64; TASK_DOF], action: &[f64; HAND_TASK_DOF]) -> [f64; HAND_TASK_DOF] {
    let mut out = [0.0; HAND_TASK_DOF];
    for i in 0..HAND_TASK_DOF {
        out[i] = q[i] + action[i];
    }
    out
}
