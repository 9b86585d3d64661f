//! What an episode records: per step and in summary (serialised as JSON by `--json`).

use serde::{Deserialize, Serialize};

use crate::contact_mode::ContactMode;

/// Compute time of one step's stages (ms, wall clock).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StageMs {
    /// Rendering depth and segmentation.
    pub render: f64,
    /// Back-projection and registration.
    pub perception: f64,
    /// Diffusion sampling (the first step only: the plan is made once).
    pub plan: f64,
    /// The method's correction (projection, LP + DS, or the expert's IK).
    pub correction: f64,
    /// The physics of the 1 s step.
    pub simulation: f64,
}

impl StageMs {
    /// Perception + planning + correction: the step's computation without rendering or physics.
    pub fn compute(&self) -> f64 {
        self.perception + self.plan + self.correction
    }
}

/// One step of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Step index (0-based).
    pub step: usize,
    /// Ground-truth roll, pitch, yaw before the step (rad; yaw unwrapped).
    pub truth_rpy: [f64; 3],
    /// Estimated roll, pitch, yaw before the step (rad; yaw unwrapped by the tracker).
    pub estimate_rpy: [f64; 3],
    /// Estimated minus true yaw, modulo the half-turn symmetry (rad, in (-pi/2, pi/2]).
    pub yaw_error: f64,
    /// True yaw after minus before the step (rad).
    pub yaw_change: f64,
    /// Which fingertips (index, middle, thumb) touch the screwdriver after the step.
    pub contacts_held: [bool; 3],
    /// Each fingertip's normal force on the screwdriver after the step (N; index, middle,
    /// thumb).
    pub normal_forces: [f64; 3],
    /// Whether the screwdriver dropped or tipped (handle top > 0.02 m from nominal).
    pub dropped: bool,
    /// Handle-top distance from nominal after the step (m).
    pub handle_top_offset: f64,
    /// Measured hand joints after the step (rad, task order): for smoothness.
    pub hand_q: Vec<f64>,
    /// The grasp LP's margin (LP + DS methods and the expert's check).
    pub lp_eta: Option<f64>,
    /// Projection iterations and final max |SDF| (projection methods).
    pub projection: Option<(usize, f64)>,
    /// Registration fitness (share of scan points with a model point within the gate).
    pub fitness: f64,
    /// Stage times.
    pub ms: StageMs,
    /// Which stage of the episode's schedule the step belongs to (0 for the paper's turn).
    #[serde(default)]
    pub stage: usize,
    /// The stage's contact mode.
    #[serde(default)]
    pub mode: ContactMode,
    /// After the last step of a regrasp: the largest distance of a lifted fingertip's centre
    /// from its start-of-episode contact (m, ground truth).
    #[serde(default)]
    pub landing_error_m: Option<f64>,
    /// The world's status after the step when it was not ok: `dropped`, `left workspace`,
    /// `diverged`, or an engine warning (`unstable`, `contact buffer full`, ...; MuJoCo's).
    /// Absent when ok.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_status: Option<String>,
}

/// One episode of one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The method's name.
    pub method: String,
    /// Seed of the initial state (and of the camera noise).
    pub seed: u64,
    /// Seed of the diffusion noise.
    pub noise_seed: u64,
    /// The steps run.
    pub steps: Vec<StepRecord>,
    /// True final yaw minus initial yaw (rad).
    pub final_yaw_change: f64,
    /// Whether the episode ended with a drop.
    pub dropped: bool,
    /// The diffusion candidate chosen and its cost (None for the expert; the first stage's
    /// in a staged task).
    pub plan: Option<(usize, f64)>,
    /// The true tilt, hypot(roll, pitch), at the end (rad).
    #[serde(default)]
    pub final_tilt: f64,
}

impl EpisodeRecord {
    /// Median of the steps' compute time (ms).
    pub fn median_compute_ms(&self) -> f64 {
        median(self.steps.iter().map(|s| s.ms.compute()).collect())
    }

    /// Share of (step, fingertip) pairs in contact after the step.
    pub fn contact_share(&self) -> f64 {
        let n = self.steps.len() * 3;
        let held: usize = self
            .steps
            .iter()
            .map(|s| s.contacts_held.iter().filter(|&&c| c).count())
            .sum();
        if n == 0 {
            0.0
        } else {
            held as f64 / n as f64
        }
    }
}

/// The median of `values` (NaN if empty).
pub fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}
