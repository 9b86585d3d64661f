//! Beyond the paper: the plan's yaw reference and grip, executed from the estimated pose by
//! the expert's sticking-contact IK to an upright target; in a regrasp, the expert's
//! waypoints on the estimated pose ([`crate::PlanTracker`]).

use crate::error::Result;
use crate::loop_config::LoopConfig;
use crate::methods::correction::{Command, Corrected, Correction, StepContext};
use crate::plan_tracker::PlanTracker;
use crate::task_world::TaskAssets;

/// Follows the plan's turn (relative to its start) and fingertip force, on perception.
#[derive(Debug)]
pub struct Tracking<'a>(pub PlanTracker<'a>);

impl Correction for Tracking<'_> {
    /// It makes its own tracked step from the plan's reference, not from the plan's step.
    fn starts_from_the_plans_step(&self) -> bool {
        false
    }

    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let step = self.0.step(ctx)?;
        Ok(Corrected {
            lp_eta: step.margin,
            forces: Some(step.forces),
            ..Corrected::plain(Command::Hold(step.targets))
        })
    }
}

/// The registry's constructor.
pub(crate) fn build<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    Ok(Box::new(Tracking(PlanTracker::new(assets, config)?)))
}
