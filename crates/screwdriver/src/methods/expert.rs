//! The demonstrator: ground truth and the sticking-contact IK toward an even share of the
//! stage's turn per step, and the regrasps' waypoints (the upper reference, not a perception
//! method).

use super::{Command, Corrected, Correction, StepContext};
use crate::error::Result;
use crate::staged_expert::{StageStep, StagedExpert};

/// The expert: [`StagedExpert`] on the true state, aiming at the stage's turn times
/// (t + 1) / steps past the true yaw at the stage's start; the regrasps' homes are the true
/// contacts at the episode's first step.
pub(crate) struct Expert<'a>(pub(crate) StagedExpert<'a>);

impl Correction for Expert<'_> {
    fn follows_plan(&self) -> bool {
        false
    }

    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        if self.0.homes().is_none() {
            self.0.record_homes(&ctx.truth.q)?;
        }
        let at = StageStep {
            stage: ctx.stage,
            k: ctx.t,
            yaw0: ctx.true_stage_yaw0,
        };
        let step = self.0.step(&ctx.truth.q, &at, None)?;
        Ok(Corrected {
            lp_eta: step.margin,
            ..Corrected::plain(Command::Hold(step.targets))
        })
    }
}
