//! When the loop plans: once per stage (the paper's), or at every step from the estimated
//! state (a receding horizon), each plan warm-started from the previous one.

use serde::{Deserialize, Serialize};

use crate::error::TaskError;
use crate::layout::{TrajectoryRow, HORIZON, STEP_DIM};
use crate::planner::Plan;

/// The noise seed of the plan at step t of a stage is the stage's plus t times this (a
/// prime, other than the stages' stride of 1,000,003).
pub const STEP_NOISE_STRIDE: u64 = 10_007;

/// When a plan-following method samples a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Replan {
    /// At each stage's step 0 (the default; the paper's): the plan is executed for the
    /// stage's steps.
    #[default]
    Once,
    /// At every step, from the measured-and-estimated state, over the planner's horizon
    /// (which slides), the candidates chosen by how near their turn at the stage's end comes
    /// to the stage's remaining turn. From step 1 on, the samples are warm-started from the
    /// previous plan shifted by one row ([`ReplanRequest`]). Row 0 of a fresh plan is the
    /// measured state, so the step's targets are the action added to the encoders whatever
    /// the execution says.
    EveryStep,
}

impl Replan {
    /// Both, in report order.
    pub const ALL: [Replan; 2] = [Replan::Once, Replan::EveryStep];

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Replan::Once => "once",
            Replan::EveryStep => "every-step",
        }
    }
}

impl std::str::FromStr for Replan {
    type Err = TaskError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Replan::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| TaskError::Invalid {
                name: "replan",
                reason: format!("`{s}` is not one of once, every-step"),
            })
    }
}

impl std::fmt::Display for Replan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a replanning step asks of the planner besides the state and the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanRequest<'a> {
    /// The previous step's fresh plan (its row 0 was the previous state), or None at a
    /// stage's step 0.
    pub previous: Option<&'a Plan>,
    /// The share of the sampler's steps re-run from the warm start, in (0, 1].
    pub warm_strength: f64,
    /// Steps left in the stage, this one included (at least 1).
    pub steps_left: usize,
    /// The turn still to make by the stage's end (rad, estimated yaw; the stage's turn minus
    /// the turn so far).
    pub turn_left: f64,
}

impl ReplanRequest<'_> {
    /// The previous plan shifted one row earlier, its last row repeated (HORIZON x STEP_DIM
    /// values, data units): the warm start. None without a previous plan.
    pub fn shifted_previous(&self) -> Option<Vec<f64>> {
        let rows = &self.previous?.rows;
        let last = rows.last()?;
        let mut flat = Vec::with_capacity(HORIZON * STEP_DIM);
        for k in 1..=HORIZON {
            rows.get(k).unwrap_or(last).write(&mut flat);
        }
        Some(flat)
    }
}

/// The plan the methods see at step `t` of a replanned stage: the rows already executed
/// (`executed`, rows 0..t of the stitched plan so far) followed by the fresh plan, so row t
/// is the fresh plan's row 0 and every method reads its step's row by t as when planning
/// once.
pub fn stitch(executed: Option<&Plan>, t: usize, fresh: &Plan) -> Plan {
    let mut rows: Vec<TrajectoryRow> = executed
        .map(|p| p.rows.iter().take(t).cloned().collect())
        .unwrap_or_default();
    rows.extend(fresh.rows.iter().cloned());
    Plan {
        rows,
        candidate: fresh.candidate,
        cost: fresh.cost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{ACTION_DIM, FORCE_DIM, STATE_DIM};

    fn plan(first: f64, len: usize) -> Plan {
        Plan {
            rows: (0..len)
                .map(|k| TrajectoryRow {
                    state: [first + k as f64; STATE_DIM],
                    action: [0.0; ACTION_DIM],
                    forces: [0.0; FORCE_DIM],
                })
                .collect(),
            candidate: 0,
            cost: 0.0,
        }
    }

    #[test]
    fn names_parse_and_others_are_refused_naming_both() {
        for r in Replan::ALL {
            assert_eq!(r.name().parse::<Replan>().ok(), Some(r));
        }
        let err = "always".parse::<Replan>().err().map(|e| e.to_string());
        assert!(err.is_some_and(|e| e.contains("once, every-step")));
    }

    #[test]
    fn the_warm_start_is_the_previous_plan_one_row_on() {
        let previous = plan(0.0, HORIZON);
        let request = ReplanRequest {
            previous: Some(&previous),
            warm_strength: 0.5,
            steps_left: 5,
            turn_left: -1.0,
        };
        let flat = request.shifted_previous().unwrap_or_default();
        assert_eq!(flat.len(), HORIZON * STEP_DIM);
        assert_eq!(flat[0], 1.0); // row 0 is the previous row 1
        assert_eq!(flat[(HORIZON - 2) * STEP_DIM], (HORIZON - 1) as f64);
        assert_eq!(flat[(HORIZON - 1) * STEP_DIM], (HORIZON - 1) as f64); // repeated
        let none = ReplanRequest {
            previous: None,
            ..request
        };
        assert!(none.shifted_previous().is_none());
    }

    #[test]
    fn a_stitched_plan_keeps_the_executed_rows_and_puts_the_fresh_plan_at_t() {
        let executed = plan(0.0, HORIZON);
        let fresh = plan(100.0, HORIZON);
        let stitched = stitch(Some(&executed), 3, &fresh);
        assert_eq!(stitched.rows.len(), 3 + HORIZON);
        assert_eq!(stitched.rows[2].state[0], 2.0);
        assert_eq!(stitched.rows[3].state[0], 100.0);
        assert_eq!(stitch(None, 0, &fresh), fresh);
    }
}
