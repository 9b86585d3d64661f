//! # screwdriver-lab
//!
//! The experiment harness of the screwdriver task, beside the loop (the `screwdriver` crate)
//! and on top of it: paired, seeded trials of several methods as a campaign that is resumable
//! after a kill and divisible into shards ([`run_campaign`], [`read_campaign`]), their summary
//! ([`summarise`]) and figures ([`write_figures`]), an episode's GIF ([`EpisodeVideo`]) and,
//! with the `rerun` feature, its 3D recording; and the `screwdriver` command line.

mod campaign;
mod campaign_config;
mod campaign_merge;
mod campaign_settings;
mod chart;
mod figures;
mod report;
#[cfg(feature = "rerun")]
mod rerun_recording;
mod shard;
mod slip;
mod trial_check;
mod trial_log;
mod trial_record;
mod video;

pub use campaign::{check_methods, run_campaign, run_trials, MAX_TRIALS};
pub use campaign_config::{trial_seeds, trials_path, CampaignConfig, NOISE_SEED_OFFSET};
pub use campaign_merge::{read_campaign, Campaign};
pub use campaign_settings::{settings_path, CampaignSettings, CAMPAIGN_FORMAT_VERSION};
pub use chart::colour;
pub use figures::{
    contacts_figure, episode_figure, failures_figure, paired_figure, pose_figure, stages_figure,
    write_figures,
};
pub use report::{
    bootstrap_ci95, jerk, summarise, MethodSummary, PoseErrors, Summary, WRONG_BRANCH_DEG,
};
#[cfg(feature = "rerun")]
pub use rerun_recording::RerunRecording;
pub use shard::Shard;
pub use slip::{fingertip_slip, FingertipSlip};
pub use trial_log::read_trials;
pub use trial_record::TrialRecord;
pub use video::EpisodeVideo;

/// The README's examples, compiled as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
