//! The paper's baseline: the plan's targets, executed open loop (Section III).

use super::{add, Command, Corrected, Correction, StepContext};
use crate::error::Result;

/// Commands q_t + a_t from the plan as sampled.
#[derive(Debug, Default)]
pub(crate) struct Baseline;

impl Correction for Baseline {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        Ok(Corrected::plain(Command::Hold(add(
            &ctx.origin,
            &ctx.action,
        ))))
    }
}
