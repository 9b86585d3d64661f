//! Expert demonstrations: seeded episodes of the expert in the simulator, kept when they turn
//! without a drop, written as one dataset file.

use std::path::Path;

use grasp_lp::{MarginConfig, MarginSolver};
use hand_sim::{InitialState, Simulator, TaskLayout, HAND_TASK_DOF, TASK_DOF};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{file_error, Result, TaskError};
use crate::expert::{expert_step, ExpertConfig, ExpertStep};
use crate::hand_contact_model::HandContactModel;
use crate::layout::{TrajectoryRow, EPISODE_STEPS, FORCE_DIM, HORIZON, STEP_DIM};
use crate::task_world::{canonical_state, half_turn_shift, TaskAssets};

/// Dataset file format version.
pub const DEMO_FORMAT_VERSION: u32 = 1;

/// One expert episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoEpisode {
    /// Seed of the initial state.
    pub seed: u64,
    /// HORIZON x STEP_DIM values ([`crate::layout`]), yaw canonical (start in (-pi/2, pi/2]).
    pub trajectory: Vec<f64>,
    /// Final yaw minus initial yaw (rad, ground truth).
    pub yaw_change: f64,
    /// Whether the screwdriver dropped or tipped (or the world failed) during the episode.
    pub dropped: bool,
    /// Smallest grasp-LP margin over the steps (None if some step had no solvable grasp).
    pub min_margin: Option<f64>,
    /// Kept for training: no drop and at least half the goal turned.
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
    /// The expert's goal (rad).
    pub goal_yaw: f64,
    /// Every episode run, kept or not.
    pub episodes: Vec<DemoEpisode>,
}

/// Runs the expert from the random initial state of `seed` in a fresh world of the assets'
/// engine; see [`expert_episode_in`].
pub fn expert_episode(
    assets: &TaskAssets,
    seed: u64,
    config: &ExpertConfig,
) -> Result<DemoEpisode> {
    expert_episode_in(assets.simulator()?.as_mut(), assets, seed, config)
}

/// Runs the expert in `world` (any engine) from the random initial state of `seed`.
pub fn expert_episode_in(
    world: &mut dyn Simulator,
    assets: &TaskAssets,
    seed: u64,
    config: &ExpertConfig,
) -> Result<DemoEpisode> {
    let contact_model = HandContactModel::new(&assets.model, &assets.composite);
    let mut lp = MarginSolver::new(MarginConfig::default())?;
    let start = world.reset(&InitialState::random(seed, &assets.grasp))?;
    let yaw0 = start.q[TaskLayout::YAW];
    let shift = half_turn_shift(yaw0);
    let mut flat = Vec::with_capacity(HORIZON * STEP_DIM);
    let mut dropped = false;
    let mut min_margin = Some(f64::INFINITY);
    for k in 0..EPISODE_STEPS {
        let q = world.state().q;
        let yaw_target = yaw0 + config.goal_yaw * (k + 1) as f64 / EPISODE_STEPS as f64;
        let step = expert_step(
            &assets.model,
            &contact_model,
            &q,
            yaw_target,
            config,
            world.joint_stiffness(),
            &mut lp,
        )?;
        min_margin = smaller_margin(min_margin, step.margin);
        expert_row(&q, shift, &step).write(&mut flat);
        world.set_joint_targets(&step.targets)?;
        let report = world.step(1.0)?;
        if report.status.ends_episode() {
            dropped = true;
            break;
        }
    }
    let end = world.state().q;
    if !dropped {
        TrajectoryRow {
            state: canonical_state(&end, shift),
            action: [0.0; HAND_TASK_DOF],
            forces: [0.0; FORCE_DIM],
        }
        .write(&mut flat);
    }
    let yaw_change = end[TaskLayout::YAW] - yaw0;
    let kept = !dropped
        && flat.len() == HORIZON * STEP_DIM
        && yaw_change * config.goal_yaw.signum() >= 0.5 * config.goal_yaw.abs();
    Ok(DemoEpisode {
        seed,
        trajectory: flat,
        yaw_change,
        dropped,
        min_margin,
        kept,
        context: Vec::new(),
        stage: 0,
    })
}

/// The smaller of two margins, None if either is (a step without a solvable grasp).
pub(crate) fn smaller_margin(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        _ => None,
    }
}

/// The trajectory row of an expert step from `q`: the canonical state (yaw shifted by
/// `shift`), the action (targets minus the measured joints) and the pressing forces.
pub(crate) fn expert_row(q: &[f64; TASK_DOF], shift: f64, step: &ExpertStep) -> TrajectoryRow {
    let mut row = TrajectoryRow {
        state: canonical_state(q, shift),
        action: [0.0; HAND_TASK_DOF],
        forces: [0.0; FORCE_DIM],
    };
    for ((a, t), q) in row.action.iter_mut().zip(&step.targets).zip(q) {
        *a = t - q;
    }
    for (f, force) in step.forces.iter().enumerate() {
        row.forces[3 * f..3 * f + 3].copy_from_slice(force.as_slice());
    }
    row
}

/// Runs `episodes` expert episodes with seeds `first_seed..`, in parallel over episodes;
/// `on_done` is called after each (for progress). An episode whose world fails is recorded as
/// dropped, not as an error.
pub fn collect_demos(
    assets: &TaskAssets,
    episodes: usize,
    first_seed: u64,
    config: &ExpertConfig,
    on_done: &(dyn Fn(&DemoEpisode) + Sync),
) -> DemoFile {
    let episodes: Vec<DemoEpisode> = (0..episodes as u64)
        .into_par_iter()
        .map(|i| {
            let seed = first_seed + i;
            let episode = expert_episode(assets, seed, config).unwrap_or(DemoEpisode {
                seed,
                trajectory: Vec::new(),
                yaw_change: 0.0,
                dropped: true,
                min_margin: None,
                kept: false,
                context: Vec::new(),
                stage: 0,
            });
            on_done(&episode);
            episode
        })
        .collect();
    DemoFile {
        version: DEMO_FORMAT_VERSION,
        horizon: HORIZON,
        step_dim: STEP_DIM,
        goal_yaw: config.goal_yaw,
        episodes,
    }
}

impl DemoFile {
    /// Writes the file atomically ([`crate::write_atomically`]).
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).map_err(|e| file_error(path, e))?;
        crate::write_atomically(path, text.as_bytes())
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
