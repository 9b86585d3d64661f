//! The [`GraspQuality`] trait: one number per grasp, larger is better.

use crate::contact::Grasp;
use crate::error::Result;
use crate::solution::GraspStatus;

/// A grasp quality value and how it was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// The metric's value (0 when the grasp is not force-closed or the solve failed).
    pub value: f64,
    /// The solver status behind it (`Solved` for closed-form metrics).
    pub status: GraspStatus,
}

/// A grasp quality metric. `&mut self` so solvers can keep their structure between calls.
pub trait GraspQuality {
    /// A human-readable name.
    fn name(&self) -> &'static str;

    /// The quality of `grasp`; `Err` on bad input.
    fn quality(&mut self, grasp: &Grasp) -> Result<Quality>;
}
