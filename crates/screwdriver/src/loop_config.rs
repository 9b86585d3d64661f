//! The loop's settings, as data: a campaign file embeds them whole and a resume compares
//! them as values.

use hand_sim::CameraConfig;
use sdf_contact::ProjectorConfig;
use serde::{Deserialize, Serialize};

use crate::execution::Execution;
use crate::expert::ExpertConfig;
use crate::layout::EPISODE_STEPS;
use crate::lp_ds_config::LpDsConfig;
use crate::replan::Replan;
use crate::task::{Stage, Task};
use crate::turn_goal::TurnGoal;

/// Settings of an episode: the task, the loop's timing and camera, and the built-in methods'
/// settings (a method of a user's own carries its own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopConfig {
    /// The task: the paper's turn (default) or a quarter turn in stages.
    pub task: Task,
    /// Steps of each turn stage (default 12).
    pub steps: usize,
    /// Simulated time each action is held (s; default 1).
    pub step_secs: f64,
    /// The camera (default: the reference's; its noise seed is replaced by the trial seed).
    pub camera: CameraConfig,
    /// The projection (default: the paper's gradient descent).
    pub projector: ProjectorConfig,
    /// How deep inside the surface the projection puts a fingertip that the plan's target
    /// leaves outside it (m; default [`PRESS_DEPTH`]). A target on the surface presses with
    /// no force under position control; one `d` inside presses with about the fingertip's PD
    /// stiffness times d.
    pub press_depth_m: f64,
    /// The same for the upright method alone (m; default None: `press_depth_m`). Upright's
    /// targets lie on the upright screwdriver, so a deeper press squeezes the handle back
    /// upright instead of tipping it further (docs/RESULTS.md, "Pressing harder").
    pub upright_press_depth_m: Option<f64>,
    /// The LP + DS correction (default: the paper's LP, K_x and DS).
    pub lp_ds: LpDsConfig,
    /// The expert, and tracking's mechanism (default: [`ExpertConfig::default`]).
    pub expert: ExpertConfig,
    /// What the plan's actions are added to (default: the plan's own joints, the paper's
    /// open-loop execution; [`LoopConfig::for_task`]: the task's).
    pub execution: Execution,
    /// When plan-following methods plan (default: once per stage, the paper's).
    pub replan: Replan,
    /// What each turn aims at and what a regrasp holds (default: the episode's cumulative
    /// goal; the paper's one-stage turn is the same under either rule).
    #[serde(default)]
    pub turn_goal: TurnGoal,
}

impl LoopConfig {
    /// The defaults for `task`: [`LoopConfig::default`] with the task and its execution
    /// ([`crate::TaskSpec::default_execution`]).
    pub fn for_task(task: Task) -> Self {
        Self {
            task,
            execution: task.spec().default_execution(),
            ..Self::default()
        }
    }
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
            turn_goal: TurnGoal::default(),
        }
    }
}

impl LoopConfig {
    /// The press depth of the upright method (m).
    pub fn upright_depth(&self) -> f64 {
        self.upright_press_depth_m.unwrap_or(self.press_depth_m)
    }

    /// The stages of the episode of `seed`: the task's schedule ([`Task::schedule`]) with
    /// each turn stage `steps` long.
    pub fn stages(&self, seed: u64) -> Vec<Stage> {
        self.task.schedule(seed, self.steps)
    }
}

/// The default of [`LoopConfig::press_depth_m`] (m; 4 mm): the demonstrations' 8 N grip
/// ([`ExpertConfig::grip_force_n`]) over the fingertip normal stiffness the hand's joint PD
/// gives at settled grasps ([`ds_attractor::pd_compliance`]; docs/RESULTS.md, "Validation",
/// has the stiffnesses and the depths tried).
pub const PRESS_DEPTH: f64 = 0.004;
