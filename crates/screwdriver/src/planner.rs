//! The planner seam ([`Planner`]) and the diffusion planner: N candidate trajectories from
//! the current state, the best one by predicted turn.

use std::path::Path;

use diffusion_traj::{DiffusionModel, SampleRequest, Sampler, WarmStart};
use hand_sim::TaskLayout;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{file_error, Result, TaskError};
use crate::layout::{TrajectoryRow, HORIZON, STATE_DIM, STEP_DIM};
use crate::plan::Plan;
use crate::replan::{stitch, ReplanRequest};
use crate::row_cost::RowCost;
use crate::task::{stage_context, Stage, Task};

/// Plans a stage from a start state.
pub trait Planner: Sync {
    /// A trajectory for `stage` whose first state is `q0` (the planner's canonical state),
    /// reproducible for `seed`: conditioned on the stage where the planner's model takes a
    /// context, its candidates chosen by the stage's turn.
    fn plan(&self, q0: &[f64; STATE_DIM], stage: &Stage, seed: u64) -> Result<Plan>;

    /// A fresh plan at step `request.t` of `stage` ([`crate::Replan::EveryStep`]), `now`
    /// being the state at that step: a plan anchored at the stage's start whose row t is
    /// `now`, so the methods read row t as when planning once. The default samples a plan
    /// from `now` ([`Planner::plan`]) and puts it after the rows executed
    /// ([`crate::stitch`]); [`DiffusionPlanner`] samples the remaining rows with the executed
    /// ones known, warm-started from the plan in force.
    fn replan(
        &self,
        now: &[f64; STATE_DIM],
        stage: &Stage,
        seed: u64,
        request: &ReplanRequest<'_>,
    ) -> Result<Plan> {
        let fresh = self.plan(now, stage, seed)?;
        Ok(stitch(request.previous, request.t, &fresh))
    }

    /// The context width of the planner's model (0: none).
    fn context_dim(&self) -> usize {
        0
    }

    /// What decides the plans besides `q0` and `seed` (settings, and which model), as data:
    /// a campaign records it, and a resumed campaign must have the same.
    fn settings(&self) -> serde_json::Value;
}

/// The planner of a loop whose methods follow no plan (the expert collecting
/// demonstrations): asked for a plan, it is an `Err`.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPlanner;

impl Planner for NoPlanner {
    fn plan(&self, _q0: &[f64; STATE_DIM], _stage: &Stage, _seed: u64) -> Result<Plan> {
        Err(TaskError::Invalid {
            name: "planner",
            reason: "this loop has no planner: its methods must follow no plan".into(),
        })
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::Value::String("no planner".into())
    }
}

/// Settings of [`DiffusionPlanner`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    /// Candidates sampled per plan (default 16, the reference's).
    pub candidates: usize,
    /// Sampler (default DDIM with 16 steps, deterministic).
    pub sampler: Sampler,
    /// Classifier-free guidance weight (default 1: plain conditional; the model has no context).
    pub guidance: f64,
    /// Weight of |roll| + |pitch| at the end in the cost (default 1).
    pub tilt_weight: f64,
    /// The cost's terms over every row (default: all weights 0, the last row alone).
    #[serde(default)]
    pub rows: RowCost,
    /// Clip each step's predicted x0 to the training data's range (None, the default: as the
    /// model was trained, which for the shipped model is off). DDPM over all 256 steps needs
    /// it: the cosine schedule's last alpha_bar is 3.7e-8, and the shipped model's unclipped
    /// DDPM samples diverge (actions of 1e17 rad); DDIM-16 starts at alpha_bar 0.0083.
    pub clip_denoised: Option<bool>,
    /// Threads the candidates' noise predictions are split over (default 1; the plans are
    /// the same for any count). A campaign already runs an episode per core; a lone loop
    /// (`run`, the `closed_loop_cycle` bench) can give the plan both.
    pub threads: usize,
    /// Replanning ([`crate::Replan::EveryStep`]): the share of the sampler's steps re-run
    /// from the plan in force, in (0, 1] (default 0.5: DDIM-16 runs its last 8 steps).
    pub warm_strength: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            candidates: 16,
            sampler: Sampler::Ddim {
                steps: 16,
                eta: 0.0,
            },
            guidance: 1.0,
            tilt_weight: 1.0,
            rows: RowCost::default(),
            clip_denoised: None,
            threads: 1,
            warm_strength: 0.5,
        }
    }
}

/// The trained diffusion model with candidate selection. The cost is |predicted yaw change -
/// goal| plus tilt_weight (|roll| + |pitch|) at the last row, plus the terms over every row
/// ([`PlannerConfig::rows`]).
#[derive(Debug)]
pub struct DiffusionPlanner {
    model: DiffusionModel,
    config: PlannerConfig,
    /// Which model: the digest of its files, or that it was never saved.
    source: String,
}

impl DiffusionPlanner {
    /// Loads the model in `dir` (`model.json`, `model.safetensors`); `Err` naming the file if
    /// either is missing or corrupt, or if the model is not of this task's layout.
    pub fn load(dir: &Path, config: PlannerConfig) -> Result<Self> {
        let mut digest = Sha256::new();
        for file in ["model.json", "model.safetensors"] {
            let path = dir.join(file);
            if !path.is_file() {
                return Err(file_error(
                    &path,
                    "missing model file (run `screwdriver train`)",
                ));
            }
            digest.update(std::fs::read(&path).map_err(|e| file_error(&path, e))?);
        }
        let model = DiffusionModel::load(dir)?;
        let m = model.metadata();
        if (m.horizon, m.dim, m.condition_dim) != (HORIZON, STEP_DIM, STATE_DIM) {
            return Err(TaskError::File {
                path: dir.join("model.json").display().to_string(),
                message: format!(
                    "model of horizon {}, dim {}, condition {}; the task needs {HORIZON}, {STEP_DIM}, {STATE_DIM}",
                    m.horizon, m.dim, m.condition_dim
                ),
            });
        }
        let mut planner = Self::new(model, config)?;
        let hex: String = digest
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        planner.source = format!("model files sha256 {hex}");
        Ok(planner)
    }

    /// [`DiffusionPlanner::load`], refusing a model whose context width is not `task`'s
    /// ([`Task::context_dim`]), with both widths in the error.
    pub fn load_for(dir: &Path, config: PlannerConfig, task: Task) -> Result<Self> {
        let planner = Self::load(dir, config)?;
        let width = planner.model.metadata().context_dim;
        if width != task.context_dim() {
            return Err(TaskError::File {
                path: dir.join("model.json").display().to_string(),
                message: format!(
                    "model of context width {width}; the {task} task needs a model of context width {}",
                    task.context_dim()
                ),
            });
        }
        Ok(planner)
    }

    /// Wraps a model; `Err` if there are no candidates, if the warm strength is not in
    /// (0, 1], if DDIM is asked for more steps than the model has, or if `clip_denoised` asks
    /// for clipping and the model stores no data range.
    pub fn new(mut model: DiffusionModel, config: PlannerConfig) -> Result<Self> {
        if config.candidates == 0 {
            return Err(TaskError::Invalid {
                name: "planner candidates",
                reason: "must be >= 1".into(),
            });
        }
        if !(config.warm_strength > 0.0 && config.warm_strength <= 1.0) {
            return Err(TaskError::Invalid {
                name: "planner warm_strength",
                reason: format!("must be in (0, 1], got {}", config.warm_strength),
            });
        }
        if let Sampler::Ddim { steps, .. } = config.sampler {
            let most = model.metadata().config.steps;
            if steps == 0 || steps > most {
                return Err(TaskError::Invalid {
                    name: "planner sampler",
                    reason: format!(
                        "DDIM over {steps} steps; the model has {most} diffusion steps, so 1 to {most}"
                    ),
                });
            }
        }
        if let Some(on) = config.clip_denoised {
            model.set_clip_denoised(on)?;
        }
        Ok(Self {
            model,
            config,
            source: "a model not loaded from files".into(),
        })
    }

    /// The stage's context for the model (empty for a model without one).
    fn context(&self, stage: &Stage) -> Vec<f64> {
        match self.model.metadata().context_dim {
            0 => Vec::new(),
            _ => stage_context(stage),
        }
    }

    /// The model.
    pub fn model(&self) -> &DiffusionModel {
        &self.model
    }

    fn cost(&self, rows: &[TrajectoryRow], goal_yaw: f64) -> f64 {
        let (first, last) = (&rows[0].state, &rows[rows.len() - 1].state);
        let turned = last[TaskLayout::YAW] - first[TaskLayout::YAW];
        let end = (turned - goal_yaw).abs()
            + self.config.tilt_weight
                * (last[TaskLayout::ROLL].abs() + last[TaskLayout::PITCH].abs());
        if self.config.rows.is_off() {
            end
        } else {
            end + self.config.rows.cost(rows, goal_yaw)
        }
    }

    /// The candidates [`Planner::plan`] chooses from for a stage of a model without context,
    /// in sampling order: `candidates` trajectories from `q0`, reproducible for `seed`.
    pub fn candidates(&self, q0: &[f64; STATE_DIM], seed: u64) -> Result<Vec<Vec<TrajectoryRow>>> {
        self.candidates_in(q0, &[], seed)
    }

    /// [`DiffusionPlanner::candidates`] conditioned on `context` (empty for a model without
    /// one).
    pub fn candidates_in(
        &self,
        q0: &[f64; STATE_DIM],
        context: &[f64],
        seed: u64,
    ) -> Result<Vec<Vec<TrajectoryRow>>> {
        self.candidates_warm(q0, context, seed, (None, None))
    }

    /// [`DiffusionPlanner::candidates_in`] with the trajectory's first values `prefix` known
    /// (None: `q0` alone) and warm-started from `warm` where given.
    pub fn candidates_warm(
        &self,
        q0: &[f64; STATE_DIM],
        context: &[f64],
        seed: u64,
        (prefix, warm): (Option<&[f64]>, Option<WarmStart<'_>>),
    ) -> Result<Vec<Vec<TrajectoryRow>>> {
        let c = &self.config;
        let samples = self.model.sample(&SampleRequest {
            guidance: c.guidance,
            context: (!context.is_empty()).then_some(context),
            prefix,
            warm_start: warm,
            threads: c.threads,
            ..SampleRequest::new(q0, c.candidates, c.sampler, seed)
        })?;
        Ok(samples
            .iter()
            .map(|flat| TrajectoryRow::read_all(flat))
            .collect())
    }

    /// The candidate of least cost for a turn of `goal_yaw` (rad), the cost being
    /// |predicted turn - goal| plus the tilt weight times the final tilt, plus the terms over
    /// every row ([`PlannerConfig::rows`]); candidates not of
    /// `HORIZON` rows are skipped. `Err` if none is left.
    pub fn choose_for(&self, candidates: &[Vec<TrajectoryRow>], goal_yaw: f64) -> Result<Plan> {
        let mut best: Option<(usize, f64)> = None;
        for (i, rows) in candidates.iter().enumerate() {
            if rows.len() != HORIZON {
                continue;
            }
            let cost = self.cost(rows, goal_yaw);
            if best.is_none_or(|(_, b)| cost < b) {
                best = Some((i, cost));
            }
        }
        let (candidate, cost) = best.ok_or(TaskError::Invalid {
            name: "diffusion samples",
            reason: "no sample of the task's shape".into(),
        })?;
        Ok(Plan {
            rows: candidates[candidate].clone(),
            candidate,
            cost,
        })
    }
}

impl Planner for DiffusionPlanner {
    fn plan(&self, q0: &[f64; STATE_DIM], stage: &Stage, seed: u64) -> Result<Plan> {
        self.choose_for(
            &self.candidates_in(q0, &self.context(stage), seed)?,
            stage.turn,
        )
    }

    fn replan(
        &self,
        now: &[f64; STATE_DIM],
        stage: &Stage,
        seed: u64,
        request: &ReplanRequest<'_>,
    ) -> Result<Plan> {
        let start = request
            .previous
            .rows
            .first()
            .map(|r| r.state)
            .ok_or(TaskError::Invalid {
                name: "plan in force",
                reason: "it has no rows".into(),
            })?;
        let prefix = request.known_prefix(now);
        let trajectory = request.warm_trajectory();
        let warm = WarmStart {
            trajectory: &trajectory,
            strength: self.config.warm_strength,
        };
        let candidates = self.candidates_warm(
            &start,
            &self.context(stage),
            seed,
            (Some(&prefix), Some(warm)),
        )?;
        self.choose_for(&candidates, stage.turn)
    }

    fn context_dim(&self) -> usize {
        self.model.metadata().context_dim
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::json!({ "config": self.config, "model": self.source })
    }
}
