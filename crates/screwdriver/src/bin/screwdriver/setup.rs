//! What every command that runs episodes loads: the assets, the planner and the loop's
//! settings, built in one place.

use std::path::Path;

use anyhow::Context;
use screwdriver::{ClosedLoop, DiffusionPlanner, LoopConfig, PlannerConfig, TaskAssets};

/// The assets, the planner and the loop's settings.
pub struct Setup {
    /// The task's URDFs, SDF and simulator settings.
    pub assets: TaskAssets,
    /// The diffusion planner.
    pub planner: DiffusionPlanner,
    /// The loop's settings.
    pub loop_config: LoopConfig,
}

impl Setup {
    /// Loads the assets and the model in `model_dir`; errors name the file.
    pub fn load(
        model_dir: &Path,
        planner: PlannerConfig,
        loop_config: LoopConfig,
    ) -> anyhow::Result<Self> {
        let assets = TaskAssets::load(&TaskAssets::default_dir())?;
        let planner = DiffusionPlanner::load(model_dir, planner)
            .with_context(|| format!("loading the diffusion model from {}", model_dir.display()))?;
        Ok(Self {
            assets,
            planner,
            loop_config,
        })
    }

    /// The closed loop over this setup.
    pub fn closed_loop(&self) -> ClosedLoop<'_> {
        ClosedLoop::new(&self.assets, &self.planner, self.loop_config.clone())
    }
}
