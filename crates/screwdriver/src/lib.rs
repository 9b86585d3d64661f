//! # screwdriver
//!
//! The task crate: the paper's in-hand screwdriver turning, composed from the workspace's
//! libraries. Data flows one way, one verb per stage of [`EpisodeRun`] (over any
//! `hand_sim::Simulator`): render depth and segmentation and estimate the screwdriver's pose
//! (perception-icp, prior = the previous estimate), build q from the joint encoders and the
//! estimate, plan (diffusion-traj, once per stage or every step), correct (each method a
//! [`Correction`]: sdf-contact projection, or grasp-lp + ds-attractor), command and step the
//! simulation, record. [`ClosedLoop::run`] runs one episode of any [`Method`].
//!
//! - [`layout`]: the task state and the 13 x 37 trajectory layout.
//! - [`Task`]: the paper's 12-step turn (the default), or the quarter turn in stages
//!   ([`TaskSpec::schedule`]: turns with regrasps between them, each stage a [`ContactMode`]);
//!   every task is a schedule run by the same loop, expert and demo collector.
//! - [`methods`]: the seam ([`Correction`]), the method value ([`Method`]: name, colour,
//!   constructor), and the built-in seven ([`methods::built_in`]): baseline, projection,
//!   lp-ds, both, upright and tracking (beyond the paper), expert. A method of your own is a
//!   [`Method::new`] away.
//! - [`LoopConfig`] and [`PlannerConfig`]: every setting, as serializable data.
//! - Adapters: [`HandContactModel`] (the `ContactModel` of the hand and the screwdriver's
//!   SDF), [`screwdriver_composite`] and [`model_cloud`] (one geometry from the URDF for the
//!   SDF and perception), [`grasp_from_report`] / [`grasp_from_gaps`] (grasp-lp contacts),
//!   [`PoseTracker`], [`DiffusionPlanner`].
//! - [`StagedExpert`] and [`collect_demos`]: demonstrations; [`train_model`]: the shipped
//!   model.
//!
//! The experiment harness (campaigns, reports, figures, video, the command line) is the
//! `screwdriver-lab` crate, on top of this one.

mod atomic_file;
mod closed_loop;
mod contact_mode;
mod demo_file;
mod demos;
mod engine;
mod episode_run;
mod error;
mod execution;
mod expert;
mod grasp_contacts;
mod hand_contact_model;
mod landing;
pub mod layout;
mod loop_config;
mod loop_parts;
mod lp_ds_config;
mod lp_ds_correction;
pub mod methods;
mod names;
mod object_geometry;
mod observer;
mod plan;
mod plan_tracker;
mod planner;
mod pose_tracker;
mod projection_correction;
mod record;
mod regrasp;
mod replan;
mod row_cost;
mod seeds;
mod stage_cursor;
mod stage_report;
mod staged_expert;
mod step_record;
mod task;
mod task_world;
mod training;
mod turn_goal;

pub use atomic_file::{check_writable, temporary_path, write_atomically, write_atomically_then};
pub use closed_loop::{ClosedLoop, RunOptions, WorldFactory};
pub use contact_mode::ContactMode;
pub use demo_file::{DemoEpisode, DemoFile, DEMO_FORMAT_VERSION};
pub use demos::{collect_demos, demo_run, demo_seeds, DemoRecorder, DemoRun};
pub use engine::{Engine, MUJOCO_BUILD_HINT};
pub use episode_run::{ControlCycle, EpisodeRun, Perception, STAGE_NOISE_STRIDE};
pub use error::{Result, TaskError};
pub use execution::Execution;
pub use expert::{ExpertConfig, ExpertStep, FingerGoal, PressFeedback};
pub use grasp_contacts::{grasp_from_gaps, grasp_from_report};
pub use hand_contact_model::{FingertipGap, HandContactModel};
pub use landing::Landing;
pub use loop_config::{LoopConfig, PRESS_DEPTH};
pub use loop_parts::LoopParts;
pub use lp_ds_config::{AttractorBase, Compliance, GravityModel, LpDsConfig, DS_INTEGRATION_HZ};
pub use lp_ds_correction::{LpDsCommand, LpDsCorrector, LpDsInput};
pub use methods::{Command, Corrected, Correction, Method, StepContext};
pub use names::parse_name;
pub use object_geometry::{
    axis_sweep, model_cloud, screwdriver_composite, BODY_LINK, CAP_LINK, MODEL_CLOUD_POINTS,
};
pub use observer::{ControlUpdate, NoObserver, ObserverList, StepObserver};
pub use plan::Plan;
pub use plan_tracker::PlanTracker;
pub use planner::{DiffusionPlanner, NoPlanner, Planner, PlannerConfig};
pub use pose_tracker::{
    fingertip_turn, nearest_branch, roll_pitch_yaw, rotation_from_rpy, tilt, Observation,
    PoseTracker, TrackerRegistration, FIRST_FRAME_HYPOTHESES, FREE_SPACE_TOLERANCE,
    FREE_SPACE_WEIGHT, MAX_FINGERTIP_TURN, MAX_TILT,
};
pub use projection_correction::ProjectionCorrector;
pub use record::{median, EpisodeRecord, StageMs, StepRecord};
pub use regrasp::{FingertipHomes, RegraspPhase, INDEX_LIFT_M, LIFT_M};
pub use replan::{stitch, Replan, ReplanRequest, STEP_NOISE_STRIDE};
pub use row_cost::RowCost;
pub use seeds::Seeds;
pub use stage_cursor::StageCursor;
pub use stage_report::{stage_metrics, StageMetrics, StageSummary, SUCCESS_TOLERANCE};
pub use staged_expert::{StageStep, StagedExpert};
pub use step_record::{measured_state, step_record, Diagnostics};
pub use task::{
    stage_context, Stage, Task, TaskSpec, QUARTER_TURN, REGRASP_STEPS, STAGE_CONTEXT_DIM,
};
pub use task_world::{canonical_state, half_turn_shift, TaskAssets};
pub use training::{dataset, task_model_config, train_model};
pub use turn_goal::TurnGoal;

/// The environment variable that overrides [`models_dir`]: `SCREWDRIVER_MODELS`.
pub const MODELS_ENV: &str = "SCREWDRIVER_MODELS";

/// The directory of the shipped models (`model/`, `model-quarter-turn/` and, in a checkout
/// of the repository, `model-mujoco/`): the directory in [`MODELS_ENV`] if it is set and not
/// empty, else this package's own `assets/` (packaged with the crate). A program's `--model`
/// flag comes before both.
pub fn models_dir() -> std::path::PathBuf {
    match std::env::var_os(MODELS_ENV) {
        Some(dir) if !dir.is_empty() => std::path::PathBuf::from(dir),
        _ => std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"),
    }
}

/// The shipped model's directory for `task`: `model` (the paper's turn, no context) or
/// `model-quarter-turn` (conditioned on the stage, for both quarter-turn schedules) under
/// [`models_dir`].
pub fn task_model_dir(task: Task) -> std::path::PathBuf {
    models_dir().join(task.spec().model_dir)
}

/// The README's examples, compiled as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
