//! The plan cost's terms over every row of a candidate, beside the last-row terms of
//! [`crate::PlannerConfig`]: a turn is judged on how it gets to its goal, not only on where it
//! ends.

use hand_sim::{TaskLayout, HAND_TASK_DOF};
use serde::{Deserialize, Serialize};

use crate::layout::TrajectoryRow;

/// The weights of the whole-trajectory terms of the plan cost (each 0 by default: the
/// paper's cost on the last row alone).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RowCost {
    /// Weight of the mean over the rows of |yaw_k - yaw_0 - goal k / (H - 1)| (rad): how far
    /// the plan strays from a steady ramp to the stage's goal (default 0).
    pub ramp: f64,
    /// Weight of the mean over the rows of |roll| + |pitch| (rad; default 0).
    pub tilt: f64,
    /// Weight of the mean over the rows of the hand joints' second difference, its Euclidean
    /// norm (rad; default 0): a plan that reverses its joints step to step costs more.
    pub smoothness: f64,
}

impl RowCost {
    /// Whether every weight is 0 (the cost is the last row's alone).
    pub fn is_off(&self) -> bool {
        self.ramp == 0.0 && self.tilt == 0.0 && self.smoothness == 0.0
    }

    /// The weighted terms for `rows` aiming to turn `goal_yaw` (rad) over them; 0 for fewer
    /// than two rows.
    pub fn cost(&self, rows: &[TrajectoryRow], goal_yaw: f64) -> f64 {
        let n = rows.len();
        if n < 2 || self.is_off() {
            return 0.0;
        }
        let yaw0 = rows[0].state[TaskLayout::YAW];
        let mut ramp = 0.0;
        let mut tilt = 0.0;
        for (k, row) in rows.iter().enumerate() {
            let target = goal_yaw * k as f64 / (n - 1) as f64;
            ramp += (row.state[TaskLayout::YAW] - yaw0 - target).abs();
            tilt += row.state[TaskLayout::ROLL].abs() + row.state[TaskLayout::PITCH].abs();
        }
        let mut smoothness = 0.0;
        for w in rows.windows(3) {
            let second: f64 = (0..HAND_TASK_DOF)
                .map(|j| (w[2].state[j] - 2.0 * w[1].state[j] + w[0].state[j]).powi(2))
                .sum();
            smoothness += second.sqrt();
        }
        let rows_f = n as f64;
        self.ramp * ramp / rows_f
            + self.tilt * tilt / rows_f
            + self.smoothness * smoothness / (n.saturating_sub(2).max(1)) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{ACTION_DIM, FORCE_DIM, STATE_DIM};

    fn rows(yaws: &[f64]) -> Vec<TrajectoryRow> {
        yaws.iter()
            .map(|&y| {
                let mut state = [0.0; STATE_DIM];
                state[TaskLayout::YAW] = y;
                TrajectoryRow {
                    state,
                    action: [0.0; ACTION_DIM],
                    forces: [0.0; FORCE_DIM],
                }
            })
            .collect()
    }

    #[test]
    fn a_steady_ramp_costs_nothing_and_a_reversing_plan_with_the_same_end_costs_more() {
        let weights = RowCost {
            ramp: 1.0,
            tilt: 1.0,
            smoothness: 1.0,
        };
        let steady = rows(&[0.0, -0.1, -0.2, -0.3]);
        assert!(weights.cost(&steady, -0.3).abs() < 1e-12);
        let reversing = rows(&[0.0, -0.3, 0.0, -0.3]);
        assert!((weights.cost(&reversing, -0.3) - 0.1).abs() < 1e-12);
        assert_eq!(RowCost::default().cost(&reversing, -0.3), 0.0);
        assert!(RowCost::default().is_off());
    }
}
