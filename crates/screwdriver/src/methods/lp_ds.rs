//! The paper's grasp-margin LP whose forces become attractors of a dynamical system (Section
//! II-C), on the plan's targets or, for `both`, on their projection.

use hand_sim::HandScrewdriverModel;

use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::loop_config::LoopConfig;
use crate::lp_ds_config::LpDsConfig;
use crate::lp_ds_correction::{LpDsCorrector, LpDsInput};
use crate::methods::correction::{add, Command, Corrected, Correction, StepContext};
use crate::methods::projection::Projection;
use crate::task_world::TaskAssets;

/// LP + DS on the planned targets, streamed over the step.
#[derive(Debug)]
pub struct LpDs<'a> {
    /// The LP and the DS.
    pub corrector: LpDsCorrector,
    /// Kinematics.
    pub model: &'a HandScrewdriverModel,
    /// The two-sided contact model of the LP's contacts.
    pub contacts: HandContactModel<'a>,
    /// Project the planned configuration first (the `both` method).
    pub project_first: Option<Projection<'a>>,
}

impl<'a> LpDs<'a> {
    /// LP + DS of `config` on the hand and screwdriver of `assets`, after `project_first`
    /// if given.
    pub fn new(
        assets: &'a TaskAssets,
        config: &LpDsConfig,
        project_first: Option<Projection<'a>>,
    ) -> Result<Self> {
        Ok(Self {
            corrector: LpDsCorrector::new(config.clone())?,
            model: &assets.model,
            contacts: HandContactModel::new(&assets.model, &assets.composite),
            project_first,
        })
    }
}

impl Correction for LpDs<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let mut planned = add(&ctx.origin, &ctx.action);
        let mut projection = None;
        if let Some(p) = &mut self.project_first {
            let (targets, result) = p.project(ctx, &ctx.origin)?;
            projection = Some(result);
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
            forces: None,
            mode: None,
        })
    }
}

/// The registry's constructor of `lp-ds`.
pub(crate) fn build<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    Ok(Box::new(LpDs::new(assets, &config.lp_ds, None)?))
}

/// The registry's constructor of `both`: the projected plan output as LP + DS's planned
/// configuration.
pub(crate) fn build_both<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    let projection = Projection::new(assets, &config.projector, config.press_depth_m, false)?;
    Ok(Box::new(LpDs::new(
        assets,
        &config.lp_ds,
        Some(projection),
    )?))
}
