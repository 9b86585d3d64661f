//! What a step's planned configuration q_t + a_t is built on: the plan's own joints (the
//! paper's open-loop execution), the joint encoders, or the plan tracked in closed loop.

use hand_sim::{HAND_TASK_DOF, TASK_DOF};
use serde::{Deserialize, Serialize};

use crate::layout::TrajectoryRow;

/// Which hand joints the plan's action a_t is added to at step t. The object's entries are
/// always the estimate's: the projection and the LP act on the screwdriver where perception
/// sees it.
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
pub enum Execution {
    /// The plan's own row t (the default): step t commands the trajectory's targets q_t + a_t
    /// as sampled, whatever the hand did. This is the paper's baseline ("sample a full
    /// trajectory from the diffusion model and directly execute it"; Section III), and the
    /// reference's action is a change of the joint targets, so the targets a plan commands
    /// are its own. The corrections start from the same planned configuration and replace it.
    #[default]
    Planned,
    /// The joint encoders: step t commands q_meas + a_t, the plan's step from wherever the
    /// hand is (beyond the paper; the default until this option existed). Adding the action
    /// to the measured joints feeds them back, so a finger the object stopped or pushed aside
    /// starts its next step from there.
    Encoders,
    /// The plan tracked in closed loop (beyond the paper): each step the plan's next yaw and
    /// grip become a reference, and the planned step is the expert's sticking-contact IK step
    /// towards it from the measured joints and the estimated pose ([`crate::PlanTracker`]),
    /// so yaw progress and tilt are fed back; the corrections correct that step. Without a
    /// plan it is `encoders`.
    Tracked,
}

impl Execution {
    /// Its name (command line, files, `Display`).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The configuration step t's action is added to: `measured` (encoders and the estimated
    /// pose), with its hand joints replaced by those of the plan's `row` t under
    /// [`Execution::Planned`]. Without a row (no plan, or past its end) it is `measured`.
    pub fn origin(
        self,
        measured: &[f64; TASK_DOF],
        row: Option<&TrajectoryRow>,
    ) -> [f64; TASK_DOF] {
        let mut q = *measured;
        if let (Execution::Planned, Some(row)) = (self, row) {
            q[..HAND_TASK_DOF].copy_from_slice(&row.state[..HAND_TASK_DOF]);
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::FORCE_DIM;

    #[test]
    fn planned_takes_the_rows_hand_joints_and_keeps_the_estimated_object() {
        let measured: [f64; TASK_DOF] = std::array::from_fn(|i| i as f64);
        let row = TrajectoryRow {
            state: std::array::from_fn(|i| 100.0 + i as f64),
            action: [0.0; HAND_TASK_DOF],
            forces: [0.0; FORCE_DIM],
        };
        let planned = Execution::Planned.origin(&measured, Some(&row));
        assert_eq!(planned[..HAND_TASK_DOF], row.state[..HAND_TASK_DOF]);
        assert_eq!(planned[HAND_TASK_DOF..], measured[HAND_TASK_DOF..]);
        assert_eq!(Execution::Encoders.origin(&measured, Some(&row)), measured);
        assert_eq!(Execution::Planned.origin(&measured, None), measured);
        for e in <Execution as strum::IntoEnumIterator>::iter() {
            assert_eq!(e.name().parse::<Execution>().ok(), Some(e));
        }
        let Err(err) = crate::names::parse_name::<Execution>("execution", "open") else {
            panic!("`open` parsed")
        };
        let err = err.to_string();
        assert!(
            err.contains("`open`") && err.contains("planned, encoders"),
            "{err}"
        );
    }
}
