//! When the loop plans: once per stage (the paper's), or at every step from the state now
//! over the stage's remaining horizon, each plan warm-started from the one in force.

use serde::{Deserialize, Serialize};

use crate::layout::{TrajectoryRow, HORIZON, STATE_DIM, STEP_DIM};
use crate::plan::Plan;

/// The noise seed of the plan at step t of a stage is the stage's plus t times this (a
/// prime, other than the stages' stride of 1,000,003).
pub const STEP_NOISE_STRIDE: u64 = 10_007;

/// When a plan-following method samples a plan.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    Serialize,
    Deserialize,
    strum::Display,
    strum::EnumString,
    strum::EnumIter,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum Replan {
    /// At each stage's step 0 (the default; the paper's): the plan is executed for the
    /// stage's steps.
    #[default]
    Once,
    /// At every step, over the stage's remaining horizon: the plan stays anchored at the
    /// stage's start, its rows 0..t (the steps executed, at the states measured) and row t's
    /// state (the state now, measured and estimated) are known and written in, and the rest
    /// is sampled, warm-started from the plan in force ([`ReplanRequest`]); the candidates
    /// are chosen by their turn at the stage's end, as at step 0. Row t's state is the
    /// measured one, so the step's targets are the action added to the encoders whatever the
    /// execution says.
    EveryStep,
}

impl Replan {
    /// Its name (command line, files, `Display`).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// What a replanning step gives the planner besides the state now and the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanRequest<'a> {
    /// The plan in force, anchored at the stage's start: its rows 0..t were executed.
    pub previous: &'a Plan,
    /// The step (of the stage) being planned, at least 1.
    pub t: usize,
}

impl ReplanRequest<'_> {
    /// The known start of the fresh plan (data units): rows 0..t of the plan in force, then
    /// `now`, the state at step t.
    pub fn known_prefix(&self, now: &[f64; STATE_DIM]) -> Vec<f64> {
        let mut flat = Vec::with_capacity(self.t * STEP_DIM + STATE_DIM);
        for row in self.previous.rows.iter().take(self.t) {
            row.write(&mut flat);
        }
        flat.extend_from_slice(now);
        flat
    }

    /// The warm start: the plan in force's first HORIZON rows (HORIZON x STEP_DIM values,
    /// data units; its last row repeated if it is shorter).
    pub fn warm_trajectory(&self) -> Vec<f64> {
        let rows = &self.previous.rows;
        let mut flat = Vec::with_capacity(HORIZON * STEP_DIM);
        if let Some(last) = rows.last() {
            for k in 0..HORIZON {
                rows.get(k).unwrap_or(last).write(&mut flat);
            }
        }
        flat
    }
}

/// For a planner that cannot take a known prefix: the plan in force's rows 0..t followed by
/// `fresh`, a plan sampled from the state now, so that row t is the fresh plan's row 0 and
/// every method reads its step's row by t as when planning once.
pub fn stitch(previous: &Plan, t: usize, fresh: &Plan) -> Plan {
    let mut rows: Vec<TrajectoryRow> = previous.rows.iter().take(t).cloned().collect();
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
    use crate::layout::{ACTION_DIM, FORCE_DIM};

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
        for r in <Replan as strum::IntoEnumIterator>::iter() {
            assert_eq!(r.name().parse::<Replan>().ok(), Some(r));
        }
        let err = crate::names::parse_name::<Replan>("replan", "always")
            .err()
            .map(|e| e.to_string());
        assert!(err.is_some_and(|e| e.contains("once, every-step")));
    }

    #[test]
    fn the_known_prefix_is_the_executed_rows_then_the_state_now() {
        let previous = plan(0.0, HORIZON);
        let request = ReplanRequest {
            previous: &previous,
            t: 3,
        };
        let prefix = request.known_prefix(&[9.0; STATE_DIM]);
        assert_eq!(prefix.len(), 3 * STEP_DIM + STATE_DIM);
        assert_eq!(prefix[2 * STEP_DIM], 2.0); // row 2's state
        assert_eq!(prefix[3 * STEP_DIM], 9.0); // the state now
        let warm = request.warm_trajectory();
        assert_eq!(warm.len(), HORIZON * STEP_DIM);
        assert_eq!(warm[(HORIZON - 1) * STEP_DIM], (HORIZON - 1) as f64);
        let short = plan(0.0, 2);
        let warm = ReplanRequest {
            previous: &short,
            ..request
        }
        .warm_trajectory();
        assert_eq!(warm.len(), HORIZON * STEP_DIM);
        assert_eq!(warm[(HORIZON - 1) * STEP_DIM], 1.0); // the last row repeated
    }

    #[test]
    fn a_stitched_plan_keeps_the_executed_rows_and_puts_the_fresh_plan_at_t() {
        let executed = plan(0.0, HORIZON);
        let fresh = plan(100.0, HORIZON);
        let stitched = stitch(&executed, 3, &fresh);
        assert_eq!(stitched.rows.len(), 3 + HORIZON);
        assert_eq!(stitched.rows[2].state[0], 2.0);
        assert_eq!(stitched.rows[3].state[0], 100.0);
        assert_eq!(stitch(&executed, 0, &fresh), fresh);
    }
}
