//! A planned trajectory: the rows the planner chose, and which candidate it was.

use hand_sim::TaskLayout;

use crate::layout::TrajectoryRow;

/// A planned trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The HORIZON rows.
    pub rows: Vec<TrajectoryRow>,
    /// Which candidate was chosen.
    pub candidate: usize,
    /// Its cost.
    pub cost: f64,
}

impl Plan {
    /// The yaw of row t + 1 relative to row 0 (rad) and the mean fingertip force magnitude of
    /// row t (N): the reference the tracking method follows at step t. `None` past the end.
    pub fn reference(&self, t: usize) -> Option<(f64, f64)> {
        let (first, now, next) = (self.rows.first()?, self.rows.get(t)?, self.rows.get(t + 1)?);
        let grip = now
            .forces
            .chunks_exact(3)
            .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            .sum::<f64>()
            / 3.0;
        Some((
            next.state[TaskLayout::YAW] - first.state[TaskLayout::YAW],
            grip,
        ))
    }
}
