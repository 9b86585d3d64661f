//! The paper's SDF contact projection of each step's planned configuration (Section II-B,
//! Algorithm 1), at the estimated pose or, for `upright`, with the object held upright.

use hand_sim::TaskLayout;

use super::{Command, Corrected, Correction, StepContext};
use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::projection_correction::ProjectionCorrector;

/// Projects q_t + a_t onto contact with the screwdriver's SDF, pressing in by the model's
/// press depth; only the fingertips the stage's contact mode holds are projected.
pub(crate) struct Projection<'a> {
    /// The projection.
    pub(crate) projector: ProjectionCorrector,
    /// One-sided, pressing contact model.
    pub(crate) model: HandContactModel<'a>,
    /// Hold roll and pitch at 0 (the upright method) instead of at the estimate.
    pub(crate) upright: bool,
}

impl Correction for Projection<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        self.model.set_held(ctx.stage.mode.in_contact);
        let mut held = ctx.origin;
        if self.upright {
            held[TaskLayout::ROLL] = 0.0;
            held[TaskLayout::PITCH] = 0.0;
        }
        let (targets, p) = self
            .projector
            .correct_plan(&self.model, &held, &ctx.action)?;
        Ok(Corrected {
            projection: Some((p.iterations, p.max_residual)),
            ..Corrected::plain(Command::Hold(targets))
        })
    }
}
