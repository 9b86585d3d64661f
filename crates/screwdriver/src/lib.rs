//! # screwdriver
//!
//! The task crate: the paper's in-hand screwdriver turning, composed from the workspace's
//! libraries. Data flows one way, one line per stage in [`ClosedLoop::run_in`] (over any
//! `hand_sim::Simulator`): render depth and segmentation and estimate the screwdriver's pose
//! (perception-icp, prior = the previous estimate), build q from the joint encoders and the
//! estimate, plan (diffusion-traj, once at the start), correct (each method a
//! [`methods::Correction`]: sdf-contact projection, or grasp-lp + ds-attractor), command and
//! step the simulation, record.
//!
//! - [`layout`]: the task state and the 13 x 37 trajectory layout.
//! - Adapters: [`HandContactModel`] (the `ContactModel` of the hand and the screwdriver's SDF),
//!   [`screwdriver_composite`] and [`model_cloud`] (one geometry from the URDF for the SDF and
//!   perception), [`grasp_from_report`] / [`grasp_from_gaps`] (grasp-lp contacts).
//! - [`expert_step`] and [`collect_demos`]: demonstrations; [`train_model`]: the shipped model.
//! - [`ClosedLoop`] with a [`Method`]: baseline, projection, lp-ds, both, upright and tracking
//!   (beyond the paper), expert.
//! - [`Task`]: the paper's 12-step turn (the default), or the quarter turn in stages
//!   ([`Task::schedule`]: turns with regrasps between them, each stage a [`ContactMode`]); the
//!   loop plans once per stage, conditioned on [`stage_context`], and [`StagedExpert`] and
//!   [`collect_staged_demos`] give its demonstrations.
//! - [`run_campaign`], [`read_campaign`], [`summarise`] and [`write_figures`]: the paper's
//!   experiments (paired, seeded, resumable, in shards if asked), the summary table and the
//!   figures.

mod atomic_file;
mod campaign;
mod campaign_merge;
mod campaign_settings;
mod chart;
mod closed_loop;
mod contact_mode;
mod demos;
mod engine;
mod episode;
mod episode_run;
mod error;
mod execution;
mod expert;
mod figures;
mod grasp_contacts;
mod hand_contact_model;
pub mod layout;
mod lp_ds_correction;
mod method;
pub mod methods;
mod object_geometry;
mod observer;
mod planner;
mod pose_tracker;
mod projection_correction;
mod record;
mod regrasp;
mod replan;
mod report;
#[cfg(feature = "rerun")]
mod rerun_recording;
mod slip;
mod stage_report;
mod staged_demos;
mod staged_expert;
mod task;
mod task_world;
mod training;
mod trial_log;
mod video;

pub use atomic_file::write_atomically;
pub use campaign::{
    run_campaign, run_trials, trial_seeds, trials_path, CampaignConfig, Shard, TrialRecord,
    NOISE_SEED_OFFSET,
};
pub use campaign_merge::{read_campaign, Campaign};
pub use campaign_settings::{settings_path, CampaignSettings, CAMPAIGN_FORMAT_VERSION};
pub use chart::colour;
pub use closed_loop::{ClosedLoop, LoopConfig, WorldFactory, PRESS_DEPTH};
pub use contact_mode::ContactMode;
pub use demos::{
    collect_demos, expert_episode, expert_episode_in, DemoEpisode, DemoFile, DEMO_FORMAT_VERSION,
};
pub use engine::{Engine, MUJOCO_BUILD_HINT};
pub use episode_run::{ControlCycle, EpisodeRun};
pub use error::{Result, TaskError};
pub use execution::Execution;
pub use expert::{expert_step, expert_step_to, ExpertConfig, ExpertGoal, ExpertStep, FingerGoal};
pub use figures::{contacts_figure, paired_figure, pose_figure, stages_figure, write_figures};
pub use grasp_contacts::{grasp_from_gaps, grasp_from_report};
pub use hand_contact_model::{FingertipGap, HandContactModel};
pub use lp_ds_correction::{
    AttractorBase, Compliance, GravityModel, LpDsCommand, LpDsConfig, LpDsCorrector, LpDsInput,
    DS_INTEGRATION_HZ,
};
pub use method::Method;
pub use object_geometry::{
    axis_sweep, model_cloud, screwdriver_composite, BODY_LINK, CAP_LINK, MODEL_CLOUD_POINTS,
};
pub use observer::{ControlUpdate, NoObserver, ObserverList, StepObserver};
pub use planner::{DiffusionPlanner, Plan, Planner, PlannerConfig};
pub use pose_tracker::{
    nearest_branch, roll_pitch_yaw, rotation_from_rpy, tilt, Observation, PoseTracker,
    TrackerRegistration, MAX_TILT, MIN_FITNESS,
};
pub use projection_correction::ProjectionCorrector;
pub use record::{median, EpisodeRecord, StageMs, StepRecord};
pub use regrasp::{FingertipHomes, RegraspPhase, INDEX_LIFT_M, LIFT_M};
pub use replan::{stitch, Replan, ReplanRequest, STEP_NOISE_STRIDE};
pub use report::{bootstrap_ci95, jerk, summarise, MethodSummary, PoseErrors, Summary};
#[cfg(feature = "rerun")]
pub use rerun_recording::RerunRecording;
pub use slip::{fingertip_slip, FingertipSlip};
pub use stage_report::{stage_metrics, StageMetrics, StageSummary, SUCCESS_TOLERANCE};
pub use staged_demos::{collect_staged_demos, staged_expert_episode_in, StagedDemo};
pub use staged_expert::{StageStep, StagedExpert};
pub use task::{stage_context, Stage, Task, QUARTER_TURN, REGRASP_STEPS, STAGE_CONTEXT_DIM};
pub use task_world::{canonical_state, half_turn_shift, TaskAssets};
pub use training::{dataset, task_model_config, train_model};
pub use trial_log::read_trials;
pub use video::EpisodeVideo;

/// The shipped model's directory: `assets/model` of the workspace.
pub fn default_model_dir() -> std::path::PathBuf {
    TaskAssets::default_dir().join("model")
}

/// The shipped model of `task`: `assets/model` (the paper's turn, no context) or
/// `assets/model-quarter-turn` (conditioned on the stage, for both quarter-turn schedules).
pub fn task_model_dir(task: Task) -> std::path::PathBuf {
    match task {
        Task::Turn => default_model_dir(),
        Task::QuarterTurn | Task::QuarterTurnTwo => {
            TaskAssets::default_dir().join("model-quarter-turn")
        }
    }
}
