//! Beyond the paper: the plan's yaw reference and grip, executed from the estimated pose by
//! the expert's sticking-contact IK to an upright target; in a regrasp, the expert's
//! waypoints on the estimated pose.

use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::loop_config::LoopConfig;
use crate::methods::correction::{Command, Corrected, Correction, StepContext};
use crate::staged_expert::{StageStep, StagedExpert};
use crate::task_world::TaskAssets;

/// Follows the plan's turn (relative to its start) and fingertip force, on perception.
#[derive(Debug)]
pub struct Tracking<'a>(pub StagedExpert<'a>);

impl Correction for Tracking<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        if self.0.homes().is_none() {
            self.0.record_homes(ctx.q)?;
        }
        let reference = ctx.plan.and_then(|p| p.reference(ctx.t));
        let grip = reference.map(|(_, grip)| grip);
        let step = if ctx.stage.mode.lifts_any() {
            let at = StageStep {
                stage: ctx.stage,
                k: ctx.t,
                yaw0: ctx.stage_yaw0,
                turn: ctx.stage_turn,
                hold_yaw: ctx.hold_yaw,
            };
            self.0.step(ctx.q, &at, grip)?
        } else {
            let turn = reference.map_or(0.0, |(turn, _)| turn);
            self.0.step_towards(ctx.q, ctx.stage_yaw0 + turn, grip)?
        };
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
    Ok(Box::new(Tracking(staged_expert(assets, config)?)))
}

/// The expert's mechanism over `assets` with the loop's expert settings.
pub(crate) fn staged_expert<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<StagedExpert<'a>> {
    StagedExpert::new(
        &assets.model,
        HandContactModel::new(&assets.model, &assets.composite),
        config.expert,
        assets.joint_stiffness(),
    )
}
