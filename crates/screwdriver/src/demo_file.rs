//! The demonstrations file: expert trajectories, one per stage of each episode, with what
//! the trainer needs to know of them.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic_file::write_atomically;
use crate::error::{file_error, Result, TaskError};
use crate::layout::{HORIZON, STEP_DIM};

/// Dataset file format version.
pub const DEMO_FORMAT_VERSION: u32 = 1;

/// One stage of an expert episode (the whole episode for the paper's turn).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoEpisode {
    /// Seed of the episode's initial state.
    pub seed: u64,
    /// HORIZON x STEP_DIM values ([`crate::layout`]), yaw canonical (start in (-pi/2, pi/2]).
    pub trajectory: Vec<f64>,
    /// The stage's final yaw minus its initial yaw (rad, ground truth).
    pub yaw_change: f64,
    /// Whether the screwdriver dropped or tipped (or the world failed) during the stage.
    pub dropped: bool,
    /// Smallest grasp-LP margin over the steps (None if some step had no solvable grasp).
    pub min_margin: Option<f64>,
    /// Kept for training: no drop, all its rows, and at least half the stage's turn turned.
    pub kept: bool,
    /// The diffusion context the trajectory is conditioned on (empty for the paper's turn;
    /// the stage's [`crate::stage_context`] for the quarter turns).
    #[serde(default)]
    pub context: Vec<f64>,
    /// The stage of its episode this trajectory is (0 for the turn).
    #[serde(default)]
    pub stage: usize,
}

/// A dataset of expert episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoFile {
    /// [`DEMO_FORMAT_VERSION`].
    pub version: u32,
    /// Rows per trajectory.
    pub horizon: usize,
    /// Values per row.
    pub step_dim: usize,
    /// The task's goal (rad).
    pub goal_yaw: f64,
    /// Every episode run, kept or not.
    pub episodes: Vec<DemoEpisode>,
}

impl DemoFile {
    /// Writes the file atomically ([`crate::write_atomically`]).
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).map_err(|e| file_error(path, e))?;
        write_atomically(path, text.as_bytes())
    }

    /// Reads a file written by [`DemoFile::save`]; `Err` naming the file if it is missing, not
    /// a dataset, of another version or of another layout.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
        let file: Self = serde_json::from_str(&text)
            .map_err(|e| file_error(path, format!("not a demonstration file: {e}")))?;
        if file.version != DEMO_FORMAT_VERSION {
            return Err(file_error(
                path,
                format!(
                    "version {} (this build reads {DEMO_FORMAT_VERSION})",
                    file.version
                ),
            ));
        }
        if (file.horizon, file.step_dim) != (HORIZON, STEP_DIM) {
            return Err(TaskError::File {
                path: path.display().to_string(),
                message: format!(
                    "layout {}x{} (this build uses {HORIZON}x{STEP_DIM})",
                    file.horizon, file.step_dim
                ),
            });
        }
        Ok(file)
    }

    /// Episodes kept for training.
    pub fn kept(&self) -> impl Iterator<Item = &DemoEpisode> {
        self.episodes.iter().filter(|e| e.kept)
    }
}
