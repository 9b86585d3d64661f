//! The paper's grasp-margin LP whose forces become attractors of a dynamical system (Section
//! II-C), on the plan's targets or, for `both`, on their projection.

use hand_sim::HandScrewdriverModel;

use super::projection::Projection;
use super::{add, Command, Corrected, Correction, StepContext};
use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::lp_ds_correction::{LpDsCorrector, LpDsInput};

/// LP + DS on the planned targets, streamed over the step.
pub(crate) struct LpDs<'a> {
    /// The LP and the DS.
    pub(crate) corrector: LpDsCorrector,
    /// Kinematics.
    pub(crate) model: &'a HandScrewdriverModel,
    /// The two-sided contact model of the LP's contacts.
    pub(crate) contacts: HandContactModel<'a>,
    /// Project the planned configuration first (the `both` method).
    pub(crate) project_first: Option<Projection<'a>>,
}

impl Correction for LpDs<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let mut planned = add(&ctx.origin, &ctx.action);
        let mut projection = None;
        if let Some(p) = &mut self.project_first {
            p.model.set_held(ctx.stage.mode.in_contact);
            let (targets, result) = p
                .projector
                .correct_plan(&p.model, &ctx.origin, &ctx.action)?;
            projection = Some((result.iterations, result.max_residual));
            planned = targets;
        }
        let input = LpDsInput {
            q: ctx.q,
            planned: &planned,
            commanded: &ctx.world.commanded_targets(),
            report: &ctx.world.contacts(),
            reference_point: ctx.observation.cloud_centroid,
            duration_secs: ctx.step_secs,
            held: ctx.stage.mode.in_contact,
        };
        let cmd = self.corrector.correct(self.model, &self.contacts, &input)?;
        Ok(Corrected {
            command: Command::Stream(cmd.targets),
            lp_eta: cmd.eta,
            projection,
            lp_forces: Some(cmd.forces),
        })
    }
}
