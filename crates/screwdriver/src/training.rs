//! Training the shipped diffusion model on the demonstrations.

use std::path::Path;

use diffusion_traj::{
    DiffusionModel, MlpConfig, ModelConfig, TrainConfig, TrainProgress, TrainSummary,
    TrajectoryDataset, TrajectorySample,
};

use crate::demo_file::DemoFile;
use crate::error::{Result, TaskError};
use crate::layout::{HORIZON, STATE_DIM, STEP_DIM};

/// The task's model: cosine schedule, 256 steps, MLP 256 x 3 (the fast denoiser), no context.
/// A trajectory has 481 values, more than the hidden width, so both skips are on: the Gaussian
/// skip for high noise, the linear skip for low noise (what each changes: docs/RESULTS.md,
/// "The model", measured by `examples/plan_quality_against_demos.rs`).
pub fn task_model_config() -> ModelConfig {
    ModelConfig {
        mlp: MlpConfig {
            hidden: 256,
            layers: 3,
            time_embedding: 64,
            linear_skip: true,
        },
        gaussian_skip: true,
        ..ModelConfig::default()
    }
}

/// The dataset of the kept episodes, conditioned on their contexts (none for the paper's
/// turn; the stage context for the quarter turns); `Err` if none is kept or if two kept
/// episodes have contexts of different widths.
pub fn dataset(demos: &DemoFile) -> Result<TrajectoryDataset> {
    let samples: Vec<TrajectorySample> = demos
        .kept()
        .map(|e| TrajectorySample {
            trajectory: e.trajectory.clone(),
            context: e.context.clone(),
        })
        .collect();
    let width = samples.first().map_or(0, |s| s.context.len());
    if let Some(other) = samples.iter().find(|s| s.context.len() != width) {
        return Err(TaskError::Invalid {
            name: "demonstrations",
            reason: format!(
                "contexts of widths {width} and {} in one dataset",
                other.context.len()
            ),
        });
    }
    if samples.is_empty() {
        return Err(TaskError::Invalid {
            name: "demonstrations",
            reason: "no kept episode to train on".into(),
        });
    }
    Ok(TrajectoryDataset::new(
        HORIZON, STEP_DIM, STATE_DIM, width, samples,
    )?)
}

/// Trains a fresh model on `demos` and saves it in `out_dir`.
pub fn train_model(
    demos: &DemoFile,
    model_config: ModelConfig,
    train_config: &TrainConfig,
    out_dir: &Path,
    on_step: &mut dyn FnMut(&TrainProgress),
) -> Result<(DiffusionModel, TrainSummary)> {
    let data = dataset(demos)?;
    let mut model = DiffusionModel::new(&data, model_config)?;
    let summary = model.train_with_progress(&data, train_config, on_step)?;
    model.save(out_dir)?;
    Ok((model, summary))
}
