//! The task state and the diffusion trajectory layout.
//!
//! Task state q in R^16 ([`hand_sim::TaskLayout`]): index joints 0-3, middle 4-7, thumb
//! (Allegro 12-15) 8-11, then the screwdriver's roll, pitch, yaw (unwrapped) and cap (rad).
//!
//! A trajectory has [`HORIZON`] = 13 rows of [`STEP_DIM`] = 37 values, the reference's layout:
//! row k is the state q_k before action k (16), the action a_k = joint targets commanded at
//! step k minus the measured hand joints q_k[0..12] (12, rad), and the contact forces the
//! action presses with, F_k for index, middle, thumb (3 x 3, world frame, N). Row 12 is the
//! final state with zero action and force. The first 16 values (q_0) are the condition the
//! model is inpainted with.

use hand_sim::{HAND_TASK_DOF, TASK_DOF};

/// Steps of an episode (actions per trajectory).
pub const EPISODE_STEPS: usize = 12;
/// Rows of a trajectory: the states before each of the 12 actions and the final state.
pub const HORIZON: usize = EPISODE_STEPS + 1;
/// State values per row (the task q).
pub const STATE_DIM: usize = TASK_DOF;
/// Action values per row (joint-target deltas).
pub const ACTION_DIM: usize = HAND_TASK_DOF;
/// Force values per row (3 fingertips x 3).
pub const FORCE_DIM: usize = 9;
/// Values per row.
pub const STEP_DIM: usize = STATE_DIM + ACTION_DIM + FORCE_DIM;

/// One row of a trajectory, split into its parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// q_k.
    pub state: [f64; STATE_DIM],
    /// a_k (rad).
    pub action: [f64; ACTION_DIM],
    /// F_k (N, world frame, index then middle then thumb).
    pub forces: [f64; FORCE_DIM],
}

impl TrajectoryRow {
    /// Row `k` of a flat trajectory of `HORIZON * STEP_DIM` values; `None` if out of range.
    pub fn read(flat: &[f64], k: usize) -> Option<Self> {
        let row = flat.get(k * STEP_DIM..(k + 1) * STEP_DIM)?;
        let mut out = Self {
            state: [0.0; STATE_DIM],
            action: [0.0; ACTION_DIM],
            forces: [0.0; FORCE_DIM],
        };
        out.state.copy_from_slice(&row[..STATE_DIM]);
        out.action
            .copy_from_slice(&row[STATE_DIM..STATE_DIM + ACTION_DIM]);
        out.forces.copy_from_slice(&row[STATE_DIM + ACTION_DIM..]);
        Some(out)
    }

    /// The rows 0..HORIZON of a flat trajectory that it holds (all of them for one of
    /// `HORIZON * STEP_DIM` values).
    pub fn read_all(flat: &[f64]) -> Vec<Self> {
        (0..HORIZON).filter_map(|k| Self::read(flat, k)).collect()
    }

    /// Appends the row's 37 values to `flat`.
    pub fn write(&self, flat: &mut Vec<f64>) {
        flat.extend_from_slice(&self.state);
        flat.extend_from_slice(&self.action);
        flat.extend_from_slice(&self.forces);
    }
}
