//! The tracked step: the plan's next yaw and grip become a reference, and the step towards it
//! is made from the measured joints and the estimated pose by the expert's sticking-contact
//! IK, so yaw progress and tilt are fed back. The tracking method commands it; under
//! [`crate::Execution::Tracked`] it is the planned step that every method corrects.

use hand_sim::HAND_TASK_DOF;

use crate::error::Result;
use crate::expert::ExpertStep;
use crate::hand_contact_model::HandContactModel;
use crate::loop_config::LoopConfig;
use crate::methods::StepContext;
use crate::staged_expert::{StageStep, StagedExpert};
use crate::task_world::TaskAssets;

/// The expert's mechanism on the estimate, following a plan.
#[derive(Debug)]
pub struct PlanTracker<'a>(StagedExpert<'a>);

impl<'a> PlanTracker<'a> {
    /// A tracker over `assets` with the loop's expert settings.
    pub fn new(assets: &'a TaskAssets, config: &LoopConfig) -> Result<Self> {
        Ok(Self(staged_expert(assets, config)?))
    }

    /// The step of `ctx`: in a turn, towards the stage's start yaw plus the plan's turn to
    /// row t + 1 (bounded by 0 and the stage's turn, [`StepContext::stage_turn`]), pressing
    /// with row t's mean fingertip force (the expert's grip without a plan); in a regrasp, the expert's waypoints on the estimated pose, the held fingers
    /// keeping the stage's held yaw. The fingertips' homes are recorded at the first step.
    pub fn step(&mut self, ctx: &StepContext<'_>) -> Result<ExpertStep> {
        if self.0.homes().is_none() {
            self.0.record_homes(ctx.q)?;
        }
        let reference = ctx.plan.and_then(|p| p.reference(ctx.t));
        let grip = reference.map(|(_, grip)| grip);
        if ctx.stage.mode.lifts_any() {
            let at = StageStep {
                stage: ctx.stage,
                k: ctx.t,
                yaw0: ctx.stage_yaw0,
                turn: ctx.stage_turn,
                hold_yaw: ctx.hold_yaw,
            };
            self.0.step(ctx.q, &at, grip)
        } else {
            // The plan's turn so far, never past the stage's goal: a plan that turns further
            // than its stage asks is followed up to the goal.
            let goal = ctx.stage_turn;
            let turn = reference.map_or(0.0, |(turn, _)| turn);
            let turn = turn.clamp(goal.min(0.0), goal.max(0.0));
            self.0.step_towards(ctx.q, ctx.stage_yaw0 + turn, grip)
        }
    }

    /// The tracked step as a planned one: the measured configuration it starts from and
    /// its action (its targets minus the measured joints, rad).
    pub fn origin_and_action(
        &mut self,
        ctx: &StepContext<'_>,
    ) -> Result<([f64; hand_sim::TASK_DOF], [f64; HAND_TASK_DOF])> {
        let step = self.step(ctx)?;
        let mut action = [0.0; HAND_TASK_DOF];
        for ((a, t), q) in action.iter_mut().zip(&step.targets).zip(ctx.q) {
            *a = t - q;
        }
        Ok((*ctx.q, action))
    }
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
