//! What every episode of a loop shares: the task's assets, the planner and the settings.

use crate::loop_config::LoopConfig;
use crate::planner::Planner;
use crate::task_world::TaskAssets;

/// The parts of a closed loop that its episodes share.
#[derive(Clone, Copy)]
pub struct LoopParts<'a> {
    /// The hand, the screwdriver, their SDF and the engine's settings.
    pub assets: &'a TaskAssets,
    /// Plans each stage for the methods that follow a plan.
    pub planner: &'a dyn Planner,
    /// The loop's settings.
    pub config: &'a LoopConfig,
}

impl std::fmt::Debug for LoopParts<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoopParts")
            .field("config", self.config)
            .finish_non_exhaustive()
    }
}
