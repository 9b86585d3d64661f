//! The diffusion planner: N candidate trajectories from the current state, the best one by
//! predicted turn.

use std::path::Path;

use diffusion_traj::{DiffusionModel, SampleRequest, Sampler, WarmStart};
use hand_sim::TaskLayout;
use sha2::{Digest, Sha256};

use crate::error::{file_error, Result, TaskError};
use crate::layout::{TrajectoryRow, HORIZON, STATE_DIM, STEP_DIM};
use crate::replan::{stitch, ReplanRequest};
use crate::task::{stage_context, Stage, Task};

/// A planned trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The HORIZON rows.
    pub rows: Vec<TrajectoryRow>,
    /// Which candidate was chosen.
    pub candidate: usize,
    /// Its cost.
    pub cost: f64,
}

impl Plan {
    /// The yaw of row t + 1 relative to row 0 (rad) and the mean fingertip force magnitude of
    /// row t (N): the reference the tracking method follows at step t. `None` past the end.
    pub fn reference(&self, t: usize) -> Option<(f64, f64)> {
        let (first, now, next) = (self.rows.first()?, self.rows.get(t)?, self.rows.get(t + 1)?);
        let grip = now
            .forces
            .chunks_exact(3)
            .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            .sum::<f64>()
            / 3.0;
        Some((
            next.state[TaskLayout::YAW] - first.state[TaskLayout::YAW],
            grip,
        ))
    }
}

/// Plans from a start state.
pub trait Planner: Sync {
    /// A trajectory whose first state is `q0` (the planner's canonical state), reproducible for
    /// `seed`.
    fn plan(&self, q0: &[f64; STATE_DIM], seed: u64) -> Result<Plan>;

    /// A trajectory for `stage` from `q0`: conditioned on the stage's context where the
    /// planner's model takes one, its candidates chosen by the stage's turn. The default
    /// ignores the stage ([`Planner::plan`]).
    fn plan_stage(&self, q0: &[f64; STATE_DIM], stage: &Stage, seed: u64) -> Result<Plan> {
        let _ = stage;
        self.plan(q0, seed)
    }

    /// A fresh plan at step `request.t` of `stage` ([`crate::Replan::EveryStep`]), `now`
    /// being the state at that step: a plan anchored at the stage's start whose row t is
    /// `now`, so the methods read row t as when planning once. The default samples a plan
    /// from `now` ([`Planner::plan_stage`]) and puts it after the rows executed
    /// ([`crate::stitch`]); [`DiffusionPlanner`] samples the remaining rows with the executed
    /// ones known, warm-started from the plan in force.
    fn replan_stage(
        &self,
        now: &[f64; STATE_DIM],
        stage: &Stage,
        seed: u64,
        request: &ReplanRequest<'_>,
    ) -> Result<Plan> {
        let fresh = self.plan_stage(now, stage, seed)?;
        Ok(stitch(request.previous, request.t, &fresh))
    }

    /// The context width of the planner's model (0: none).
    fn context_dim(&self) -> usize {
        0
    }

    /// What decides the plans besides `q0` and `seed` (settings, and which model), in one
    /// line: a campaign records it, and a resumed campaign must have the same.
    fn describe(&self) -> String;
}

/// Settings of [`DiffusionPlanner`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// Candidates sampled per plan (default 16, the reference's).
    pub candidates: usize,
    /// Sampler (default DDIM with 16 steps, deterministic).
    pub sampler: Sampler,
    /// Classifier-free guidance weight (default 1: plain conditional; the model has no context).
    pub guidance: f64,
    /// The yaw to turn over the trajectory in [`Planner::plan`] (default -pi/2);
    /// [`Planner::plan_stage`] aims for the stage's turn instead.
    pub goal_yaw: f64,
    /// Weight of |roll| + |pitch| at the end in the cost (default 1).
    pub tilt_weight: f64,
    /// Clip each step's predicted x0 to the training data's range (None, the default: as the
    /// model was trained, which for the shipped model is off). DDPM over all 256 steps needs
    /// it: the cosine schedule's last alpha_bar is 3.7e-8, and the shipped model's unclipped
    /// DDPM samples diverge (actions of 1e17 rad); DDIM-16 starts at alpha_bar 0.0083.
    pub clip_denoised: Option<bool>,
    /// Threads the candidates' noise predictions are split over (default 1; the plans are
    /// the same for any count). A campaign already runs an episode per core; a lone loop
    /// (`run`, the `closed_loop_cycle` bench) can give the plan both.
    pub threads: usize,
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
            goal_yaw: -std::f64::consts::FRAC_PI_2,
            tilt_weight: 1.0,
            clip_denoised: None,
            threads: 1,
        }
    }
}

/// The trained diffusion model with candidate selection: cost = |predicted yaw change - goal|
/// + tilt_weight (|roll| + |pitch|) at the last row.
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

    /// Wraps a model; `Err` if there are no candidates, or if `clip_denoised` asks for
    /// clipping and the model stores no data range.
    pub fn new(mut model: DiffusionModel, config: PlannerConfig) -> Result<Self> {
        if config.candidates == 0 {
            return Err(TaskError::Invalid {
                name: "planner candidates",
                reason: "must be >= 1".into(),
            });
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
        (turned - goal_yaw).abs()
            + self.config.tilt_weight
                * (last[TaskLayout::ROLL].abs() + last[TaskLayout::PITCH].abs())
    }

    /// The candidates [`Planner::plan`] chooses from, in sampling order: `candidates`
    /// trajectories from `q0`, reproducible for `seed`.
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

    /// The candidate of least cost (|predicted turn - goal| + tilt weight x final tilt);
    /// candidates not of `HORIZON` rows are skipped. `Err` if none is left.
    pub fn choose(&self, candidates: &[Vec<TrajectoryRow>]) -> Result<Plan> {
        self.choose_for(candidates, self.config.goal_yaw)
    }

    /// [`DiffusionPlanner::choose`] for a turn of `goal_yaw` (rad).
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
    fn plan(&self, q0: &[f64; STATE_DIM], seed: u64) -> Result<Plan> {
        self.choose(&self.candidates(q0, seed)?)
    }

    fn plan_stage(&self, q0: &[f64; STATE_DIM], stage: &Stage, seed: u64) -> Result<Plan> {
        self.choose_for(
            &self.candidates_in(q0, &self.context(stage), seed)?,
            stage.turn,
        )
    }

    fn replan_stage(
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
            strength: request.warm_strength,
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

    fn describe(&self) -> String {
        format!("{:?}; {}", self.config, self.source)
    }
}
