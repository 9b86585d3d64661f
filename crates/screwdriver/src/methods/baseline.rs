//! The paper's baseline: the plan's targets, executed open loop (Section III).

use crate::error::Result;
use crate::loop_config::LoopConfig;
use crate::methods::correction::{add, Command, Corrected, Correction, StepContext};
use crate::task_world::TaskAssets;

/// Commands q_t + a_t from the plan as sampled.
#[derive(Debug, Default, Clone, Copy)]
pub struct Baseline;

impl Correction for Baseline {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        Ok(Corrected::plain(Command::Hold(add(
            &ctx.origin,
            &ctx.action,
        ))))
    }
}

/// The registry's constructor.
pub(crate) fn build<'a>(_: &'a TaskAssets, _: &LoopConfig) -> Result<Box<dyn Correction + 'a>> {
    Ok(Box::new(Baseline))
}
