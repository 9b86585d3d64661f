//! The paper's SDF contact projection of each step's planned configuration (Section II-B,
//! Algorithm 1), at the estimated pose or, for `upright`, with the object held upright.

use hand_sim::TaskLayout;
use sdf_contact::ProjectorConfig;

use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::loop_config::LoopConfig;
use crate::methods::correction::{Command, Corrected, Correction, StepContext};
use crate::projection_correction::ProjectionCorrector;
use crate::task_world::TaskAssets;

/// Projects q_t + a_t onto contact with the screwdriver's SDF, pressing in by the model's
/// press depth; only the fingertips the stage's contact mode holds are projected.
#[derive(Debug)]
pub struct Projection<'a> {
    /// The projection.
    pub projector: ProjectionCorrector,
    /// One-sided, pressing contact model.
    pub model: HandContactModel<'a>,
    /// Hold roll and pitch at 0 (the upright method) instead of at the estimate.
    pub upright: bool,
}

impl<'a> Projection<'a> {
    /// The projection of `projector` pressing `press_depth_m` (m) into the screwdriver of
    /// `assets`, upright if asked.
    pub fn new(
        assets: &'a TaskAssets,
        projector: &ProjectorConfig,
        press_depth_m: f64,
        upright: bool,
    ) -> Result<Self> {
        Ok(Self {
            projector: ProjectionCorrector::new(projector.clone())?,
            model: HandContactModel::new(&assets.model, &assets.composite)
                .one_sided()
                .pressing(press_depth_m)?,
            upright,
        })
    }

    /// The held fingertips of `ctx`'s stage projected from `origin` + the plan's action:
    /// the targets and the projection's (iterations, final max |SDF|).
    pub(crate) fn project(
        &mut self,
        ctx: &StepContext<'_>,
        origin: &[f64; hand_sim::TASK_DOF],
    ) -> Result<([f64; hand_sim::HAND_TASK_DOF], (usize, f64))> {
        self.model.set_held(ctx.stage.mode.in_contact);
        let mut held = *origin;
        if self.upright {
            held[TaskLayout::ROLL] = 0.0;
            held[TaskLayout::PITCH] = 0.0;
        }
        let (targets, p) = self
            .projector
            .correct_plan(&self.model, &held, &ctx.action)?;
        Ok((targets, (p.iterations, p.max_residual)))
    }
}

impl Correction for Projection<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let (targets, projection) = self.project(ctx, &ctx.origin)?;
        Ok(Corrected {
            projection: Some(projection),
            ..Corrected::plain(Command::Hold(targets))
        })
    }
}

/// The registry's constructor of `projection`.
pub(crate) fn build<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    Ok(Box::new(Projection::new(
        assets,
        &config.projector,
        config.press_depth_m,
        false,
    )?))
}

/// The registry's constructor of `upright` (beyond the paper): projection with the object
/// held at roll = pitch = 0 and the estimated yaw, at its own press depth.
pub(crate) fn build_upright<'a>(
    assets: &'a TaskAssets,
    config: &LoopConfig,
) -> Result<Box<dyn Correction + 'a>> {
    Ok(Box::new(Projection::new(
        assets,
        &config.projector,
        config.upright_depth(),
        true,
    )?))
}
