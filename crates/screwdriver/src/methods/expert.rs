//! The demonstrator: ground truth and the sticking-contact IK toward an even share of the
//! stage's turn per step, and the regrasps' waypoints (the upper reference, not a perception
//! method).

use crate::error::Result;
use crate::loop_config::LoopConfig;
use crate::methods::correction::{Command, Corrected, Correction, StepContext};
use crate::plan_tracker::staged_expert;
use crate::staged_expert::{StageStep, StagedExpert};
use crate::task_world::TaskAssets;

/// The expert: [`StagedExpert`] on the true state, aiming at the stage's turn times
/// (t + 1) / steps past the true yaw at the stage's start; the regrasps' homes are the true
/// contacts at the episode's first step.
#[derive(Debug)]
pub struct Expert<'a>(pub StagedExpert<'a>);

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
            turn: ctx.true_stage_turn,
            hold_yaw: ctx.true_hold_yaw,
        };
        let contacts = ctx.world.contacts();
        let (step, mode) = self.0.step_sensing(&ctx.truth.q, &at, None, &contacts)?;
        Ok(Corrected {
            lp_eta: step.margin,
            forces: Some(step.forces),
            mode: (mode != ctx.stage.mode).then_some(mode),
            ..Corrected::plain(Command::Hold(step.targets))
        })
    }
}

/// The registry's constructor. The paper's one-grasp turn lifts no finger, so its expert does
/// not recover a lost contact and keeps the paper's fixed grip (its
/// [`crate::ExpertConfig::recover_below_n`] and [`crate::ExpertConfig::press_feedback`] are
/// off there).
pub(crate) fn build<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    let mut config = config.clone();
    if !config.task.spec().regrasps {
        config.expert.recover_below_n = None;
        config.expert.press_feedback = None;
    }
    Ok(Box::new(Expert(staged_expert(assets, &config)?)))
}
