//! What every command that runs episodes loads: the assets, the planner and the loop's
//! settings, built in one place.

use std::path::Path;

use anyhow::Context;
use screwdriver::{
    task_model_dir, ClosedLoop, DiffusionPlanner, LoopConfig, PlannerConfig, TaskAssets,
};

use crate::EngineFlag;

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
    /// Loads the assets of `world` (`--assets`, `--engine`) and the model in `model_dir` (None: the
    /// loop's task's shipped model, [`task_model_dir`]); errors name the file, a model whose
    /// context width is not the task's is refused, and so is an engine this build lacks.
    pub fn load(
        model_dir: Option<&Path>,
        planner: PlannerConfig,
        loop_config: LoopConfig,
        world: &EngineFlag,
    ) -> anyhow::Result<Self> {
        let assets = world.load_assets()?;
        let task = loop_config.task;
        let model_dir = model_dir.map_or_else(|| task_model_dir(task), Path::to_path_buf);
        let planner = DiffusionPlanner::load_for(&model_dir, planner, task)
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
