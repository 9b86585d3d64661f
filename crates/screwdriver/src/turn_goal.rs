//! What each turn of a staged task aims at: the episode's cumulative goal, or the reference's
//! share past the turn's own start.

use serde::{Deserialize, Serialize};

/// Where a turn stage aims, and what a regrasp holds.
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
pub enum TurnGoal {
    /// Turn k aims at the episode's start yaw plus the turns of stages 0..=k (the last at the
    /// task's goal), so drift of the regrasps before it is made up; a regrasp's held fingers
    /// keep the yaw the regrasp started at (the default).
    #[default]
    Cumulative,
    /// The reference's rule: each turn aims at its own turn past the yaw it starts at, and a
    /// regrasp's held fingers keep the yaw as it is, so the regrasps' drift adds up.
    Relative,
}

impl TurnGoal {
    /// Its name (command line, files, `Display`).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The turn stage `s` of `stages` should make from its start yaw `stage_yaw0`, in an
    /// episode that started at `episode_yaw0` (rad).
    pub fn stage_turn(
        self,
        stages: &[crate::task::Stage],
        s: usize,
        (episode_yaw0, stage_yaw0): (f64, f64),
    ) -> f64 {
        match self {
            TurnGoal::Relative => stages.get(s).map_or(0.0, |st| st.turn),
            TurnGoal::Cumulative => {
                let goal: f64 = stages.iter().take(s + 1).map(|st| st.turn).sum();
                // Written so that a stage starting where the episode did gets its goal exactly
                // (the one-stage turn task is then the relative rule, to the bit).
                goal - (stage_yaw0 - episode_yaw0)
            }
        }
    }

    /// The yaw a regrasp's held fingers keep: the regrasp's start yaw (cumulative), or none
    /// (relative: the yaw as it is each step).
    pub fn hold_yaw(self, stage_yaw0: f64) -> Option<f64> {
        match self {
            TurnGoal::Cumulative => Some(stage_yaw0),
            TurnGoal::Relative => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Task, QUARTER_TURN};

    #[test]
    fn the_cumulative_rule_makes_up_the_drift_and_the_relative_one_does_not() {
        let stages = Task::QuarterTurn.schedule(0, 12);
        // The second turn (stage 4) starts 0.1 rad short of its cumulative start.
        let (start, drifted) = (0.3, 0.3 + QUARTER_TURN / 3.0 + 0.1);
        let cumulative = TurnGoal::Cumulative.stage_turn(&stages, 4, (start, drifted));
        assert!((cumulative - (QUARTER_TURN / 3.0 - 0.1)).abs() < 1e-12);
        let relative = TurnGoal::Relative.stage_turn(&stages, 4, (start, drifted));
        assert_eq!(relative, QUARTER_TURN / 3.0);
        // The last turn aims at the task's goal.
        let last = TurnGoal::Cumulative.stage_turn(&stages, 7, (start, start));
        assert!((last - QUARTER_TURN).abs() < 1e-12);
        assert_eq!(TurnGoal::Cumulative.hold_yaw(0.2), Some(0.2));
        assert_eq!(TurnGoal::Relative.hold_yaw(0.2), None);
        assert_eq!(
            "relative".parse::<TurnGoal>().ok(),
            Some(TurnGoal::Relative)
        );
    }
}
