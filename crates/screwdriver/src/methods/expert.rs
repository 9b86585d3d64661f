//! The demonstrator: ground truth and the sticking-contact IK toward an even share of the goal
//! turn per step (the upper reference, not a perception method).

use super::tracking::Tracking;
use super::{Command, Corrected, Correction, StepContext};
use crate::error::Result;
use crate::expert::expert_step;

/// The expert: [`Tracking`]'s IK on the true state, aiming at `goal_yaw` (t + 1) / steps past
/// the true start.
pub(crate) struct Expert<'a>(pub(crate) Tracking<'a>);

impl Correction for Expert<'_> {
    fn follows_plan(&self) -> bool {
        false
    }

    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let e = &mut self.0;
        let yaw_target = ctx.true_yaw0 + e.expert.goal_yaw * (ctx.t + 1) as f64 / ctx.steps as f64;
        let step = expert_step(
            e.model,
            &e.contacts,
            &ctx.truth.q,
            yaw_target,
            &e.expert,
            e.joint_stiffness,
            &mut e.lp,
        )?;
        Ok(Corrected {
            lp_eta: step.margin,
            ..Corrected::plain(Command::Hold(step.targets))
        })
    }
}
