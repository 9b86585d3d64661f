//! `screwdriver`: the paper's closed loop, its experiments, the demonstrations and training.
//!
//! - `screwdriver run [--method M|all] [--seed N] [--json FILE]`: one episode per method,
//!   a per-step table and a summary.
//! - `screwdriver compare [--methods ...] [--trials N]`: a quick paired comparison in memory.
//! - `screwdriver experiment [--methods ...] [--trials N] [--out DIR] [--resume] [--shard K/N]`:
//!   the paper's experiments as a resumable campaign, then its report.
//! - `screwdriver report DIR... [--out DIR]`: the summary and figures of a campaign or of its
//!   shards joined.
//! - `screwdriver demos [--episodes N] [--seed S] [--out FILE]`: expert demonstrations.
//! - `screwdriver train [--demos FILE] [--out DIR] [--steps N] [--seed S]`: the shipped model.

mod campaign;
mod episodes;
mod setup;
mod training;

use std::path::PathBuf;
use std::str::FromStr;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use screwdriver::{
    Engine, Execution, LoopConfig, Method, PlannerConfig, Replan, RowCost, Task, TurnGoal,
};
use screwdriver_lab::Shard;
use strum::VariantNames;

#[derive(Parser, Debug)]
#[command(
    name = "screwdriver",
    version,
    about = "In-hand screwdriver turning: the paper's closed loop"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// A settings enum's flag: its names (one table, the enum's) as clap's possible values.
fn named<T>() -> impl TypedValueParser<Value = T>
where
    T: FromStr + VariantNames + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(T::VARIANTS).try_map(|s| s.parse::<T>())
}

/// `--method(s)`: a built-in method's name, or all.
fn method_name() -> PossibleValuesParser {
    let mut names = screwdriver::methods::built_in_names();
    names.push("all");
    PossibleValuesParser::new(names)
}

/// `--execution`, `--replan` and `--warm-strength`, shared by the commands that run episodes.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct ExecutionFlag {
    /// What the plan's actions are added to: planned (the plan's own joints, the paper's
    /// open-loop execution), encoders (the measured joints) or tracked (the plan's next yaw
    /// and grip as a reference, the step made from the measured joints and the estimate by
    /// the expert's sticking-contact IK; the corrections correct that step).
    /// The default is the task's: planned for turn, tracked for the staged tasks.
    #[arg(long, value_parser = named::<Execution>())]
    pub execution: Option<Execution>,
    /// When plan-following methods plan: once (at each stage's start, the paper's) or
    /// every-step (from the estimated state at every step, warm-started from the previous
    /// plan; row 0 is then the measured state, whatever --execution says).
    #[arg(long, default_value = "once", value_parser = named::<Replan>())]
    pub replan: Replan,
    /// With --replan every-step: the share of the sampler's steps re-run from the previous
    /// plan, in (0, 1] (0.5: DDIM-16 runs its last 8 steps).
    #[arg(long, default_value_t = PlannerConfig::default().warm_strength, value_parser = warm_strength)]
    pub warm_strength: f64,
    /// LP + DS's joint-target rate inside a step, in 1..=500 Hz (500: the DS and
    /// its joint step at the physics rate, one target per physics step). The DS is integrated
    /// at least 200 times a second whatever the rate.
    #[arg(long, default_value_t = LoopConfig::default().lp_ds.rate_hz, value_parser = ds_rate_hz)]
    pub ds_rate_hz: f64,
    /// The plan cost's weights over every row, RAMP,TILT,SMOOTHNESS (each >= 0; 0,0,0: the
    /// paper's cost on the last row alone): the mean deviation from a steady yaw
    /// ramp to the goal, the mean tilt, the mean joint second difference.
    #[arg(long, default_value = "0,0,0", value_parser = row_weights)]
    pub plan_row_weights: RowCost,
}

/// `--plan-row-weights`: three weights >= 0, comma-separated.
fn row_weights(s: &str) -> Result<RowCost, String> {
    let w: Vec<f64> = s
        .split(',')
        .map(|v| v.trim().parse::<f64>().map_err(|e| format!("`{v}`: {e}")))
        .collect::<Result<_, _>>()?;
    match w[..] {
        [ramp, tilt, smoothness] if w.iter().all(|v| v.is_finite() && *v >= 0.0) => Ok(RowCost {
            ramp,
            tilt,
            smoothness,
        }),
        _ => Err(format!(
            "three weights >= 0 (ramp,tilt,smoothness), got `{s}`"
        )),
    }
}

impl ExecutionFlag {
    /// `config` with these flags' settings.
    pub fn apply(&self, config: LoopConfig) -> LoopConfig {
        let lp_ds = config.lp_ds.clone().at_rate(self.ds_rate_hz);
        LoopConfig {
            execution: self.execution.unwrap_or(config.execution),
            replan: self.replan,
            lp_ds,
            ..config
        }
    }

    /// `planner` with these flags' settings (the warm strength, the row weights).
    pub fn planner(&self, planner: PlannerConfig) -> PlannerConfig {
        PlannerConfig {
            warm_strength: self.warm_strength,
            rows: self.plan_row_weights,
            ..planner
        }
    }
}

/// `--ds-rate-hz`: a rate in [1, 500] Hz (500: the physics rate).
fn ds_rate_hz(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("`{s}`: {e}"))?;
    if (1.0..=500.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be in [1, 500] Hz, got {v}"))
    }
}

/// `--warm-strength`: a number in (0, 1].
fn warm_strength(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("`{s}`: {e}"))?;
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(format!("must be in (0, 1], got {v}"))
    }
}

/// `--task`, shared by the commands that run or learn episodes.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct TaskFlag {
    /// turn (the paper's 12-step turn, one grasp), quarter-turn (three turns of pi/6 with
    /// regrasps between, the reference's schedule) or quarter-turn-2 (two turns of pi/4).
    #[arg(long, default_value = "turn", value_parser = named::<Task>())]
    pub task: Task,
}

/// `--turn-goal` and the expert's staged settings, shared by the commands that run episodes.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct TurnGoalFlag {
    /// What each turn of a quarter turn aims at: cumulative (the episode's goal so far, a
    /// regrasp holding the yaw it started at) or relative (the reference's: each turn's own
    /// share past where it starts). The paper's one-turn task is the same under either.
    #[arg(long, default_value = "cumulative", value_parser = named::<TurnGoal>())]
    pub turn_goal: TurnGoal,
    /// The expert does not put back a fingertip that lost contact in a turn (it does by
    /// default on the staged tasks; the paper's one-grasp turn never does).
    #[arg(long)]
    pub no_expert_recovery: bool,
    /// The staged expert's force feedback on each held fingertip's press: the gain of its
    /// integral (N per N of shortfall per step, in [0, 2]; 0: off; default 1; the press
    /// capped at 16 N). The paper's one-grasp turn has none.
    #[arg(long, value_parser = press_gain)]
    pub expert_press_gain: Option<f64>,
}

/// `--expert-press-gain`: a gain in [0, 2].
fn press_gain(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("`{s}`: {e}"))?;
    if (0.0..=2.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be in [0, 2], got {v}"))
    }
}

impl TurnGoalFlag {
    /// `config` with these flags' settings.
    pub fn apply(&self, mut config: LoopConfig) -> LoopConfig {
        config.turn_goal = self.turn_goal;
        if self.no_expert_recovery {
            config.expert.recover_below_n = None;
        }
        if let Some(gain) = self.expert_press_gain {
            config.expert.press_feedback = (gain > 0.0).then_some(screwdriver::PressFeedback {
                gain,
                ..screwdriver::PressFeedback::default()
            });
        }
        config
    }
}

/// `--engine` and `--assets`, the world of the commands that run episodes.
#[derive(clap::Args, Debug, Clone)]
pub struct EngineFlag {
    /// The physics engine: rapier, or mujoco (a build with `--features mujoco`, after
    /// `eval "$(crates/hand-sim/tools/fetch_mujoco.sh)"`).
    #[arg(long, default_value = "rapier", value_parser = named::<Engine>())]
    pub engine: Engine,
    /// The directory of allegro_right.urdf and screwdriver.urdf (default: $HAND_SIM_ASSETS,
    /// else hand-sim's own assets/).
    #[arg(long, value_name = "DIR")]
    pub assets: Option<PathBuf>,
}

impl EngineFlag {
    /// The task's assets from `--assets` (or hand-sim's default search), on `--engine`.
    pub fn load_assets(&self) -> anyhow::Result<screwdriver::TaskAssets> {
        let dir = self
            .assets
            .clone()
            .unwrap_or_else(screwdriver::TaskAssets::default_dir);
        Ok(screwdriver::TaskAssets::load(&dir)?.with_engine(self.engine)?)
    }
}

/// `screwdriver run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Comma-separated methods, or all.
    #[arg(long, default_value = "all", value_delimiter = ',', value_parser = method_name())]
    pub method: Vec<String>,
    /// Seed of the initial state and the camera noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Seed of the diffusion noise (default: the seed).
    #[arg(long)]
    pub noise_seed: Option<u64>,
    /// The model directory (default: the task's shipped model, model/ or
    /// model-quarter-turn/ under $SCREWDRIVER_MODELS, else under the screwdriver crate's
    /// assets/).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Write the episode records (a JSON array) to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a PNG of every method's turned so far against the step to this file, with the
    /// goal line, the regrasp steps shaded and any drop marked.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print only the summaries.
    #[arg(long)]
    pub quiet: bool,
    /// Write a GIF of the episode to this file: a frame per control update from the task
    /// camera's eye, zoomed to a 40 degree field of view (320 x 320, no depth noise), with the
    /// estimated axis (cyan) and the planned fingertip targets (red). Needs a single --method.
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Write a rerun recording of the episode to this file (a build with the `rerun` feature;
    /// open it with `pip install rerun-sdk; rerun PATH`): per control update the links, the
    /// screwdriver and the table, the observed cloud, the estimated and true poses, the plan's
    /// fingertip paths and the LP forces; per step the record's scalars. Needs a single
    /// --method.
    #[arg(long)]
    pub rerun: Option<PathBuf>,
    #[command(flatten)]
    pub task: TaskFlag,
    #[command(flatten)]
    pub turn_goal: TurnGoalFlag,
    #[command(flatten)]
    pub engine: EngineFlag,
    #[command(flatten)]
    pub execution: ExecutionFlag,
}

/// `screwdriver compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// Comma-separated methods, or all.
    #[arg(long, default_value = "baseline,projection,lp-ds", value_delimiter = ',', value_parser = method_name())]
    pub methods: Vec<String>,
    /// Trials (at least 1).
    #[arg(long, default_value_t = 12)]
    pub trials: usize,
    /// Seed of trial 0 (trial i: seed + i, noise seed + 1000000).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// DDIM steps of the planner (0: DDPM over all 256 steps, with x0 clipping).
    #[arg(long, default_value_t = 16)]
    pub ddim_steps: usize,
    /// LP + DS balances gravity with the tip as a support (beyond the paper).
    #[arg(long)]
    pub lp_gravity: bool,
    #[command(flatten)]
    pub task: TaskFlag,
    #[command(flatten)]
    pub turn_goal: TurnGoalFlag,
    #[command(flatten)]
    pub engine: EngineFlag,
    #[command(flatten)]
    pub execution: ExecutionFlag,
}

/// `screwdriver experiment`.
#[derive(clap::Args, Debug)]
pub struct ExperimentArgs {
    /// Comma-separated methods (the first being the reference), or all.
    #[arg(long, default_value = "baseline,projection,lp-ds", value_delimiter = ',', value_parser = method_name())]
    pub methods: Vec<String>,
    /// Trials.
    #[arg(long, default_value_t = 120)]
    pub trials: usize,
    /// Seed of trial 0 (trial i: seed + i).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Output directory.
    #[arg(long, default_value = "out/experiment")]
    pub out: PathBuf,
    /// Continue the campaign in --out instead of refusing to overwrite it.
    #[arg(long)]
    pub resume: bool,
    /// Run only the trials whose index is K modulo N (K/N, e.g. 0/4), as one task of a
    /// batch job; `report DIR...` joins the shards' directories.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// How far inside the screwdriver's surface the projection puts the fingertips (mm;
    /// the task crate's `PRESS_DEPTH`).
    #[arg(long, default_value_t = 1e3 * screwdriver::PRESS_DEPTH)]
    pub press_depth_mm: f64,
    /// The same for the upright method alone (mm; default: --press-depth-mm).
    #[arg(long)]
    pub upright_press_depth_mm: Option<f64>,
    /// The model directory (default: the task's shipped model, model/ or
    /// model-quarter-turn/ under $SCREWDRIVER_MODELS, else under the screwdriver crate's
    /// assets/).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub task: TaskFlag,
    #[command(flatten)]
    pub turn_goal: TurnGoalFlag,
    #[command(flatten)]
    pub engine: EngineFlag,
    #[command(flatten)]
    pub execution: ExecutionFlag,
}

/// `screwdriver report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// The campaign's directory, or its shards' directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the summary and figures (default: the one directory; required when
    /// joining several).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `screwdriver demos`.
#[derive(clap::Args, Debug)]
pub struct DemosArgs {
    /// Episodes (of the default's 1700 on the turn, about 1,100 are kept: the expert stalls
    /// on the nub in a third of the initial yaws).
    #[arg(long, default_value_t = 1700)]
    pub episodes: usize,
    /// Seed of the first episode (episodes use seed, seed + 1, ...).
    #[arg(long, default_value_t = 1_000_000)]
    pub seed: u64,
    /// Output file.
    #[arg(long, default_value = "out/demos.json")]
    pub out: PathBuf,
    #[command(flatten)]
    pub task: TaskFlag,
    #[command(flatten)]
    pub turn_goal: TurnGoalFlag,
    #[command(flatten)]
    pub engine: EngineFlag,
}

/// `screwdriver train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Demonstration files, comma-separated; their episodes are trained on together.
    #[arg(long, default_value = "out/demos.json", value_delimiter = ',')]
    pub demos: Vec<PathBuf>,
    #[command(flatten)]
    pub task: TaskFlag,
    /// Output directory (default: the task's shipped model's, model/ or model-quarter-turn/
    /// under $SCREWDRIVER_MODELS, else under the screwdriver crate's assets/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Optimiser steps.
    #[arg(long, default_value_t = 8000)]
    pub steps: usize,
    /// Seed of batches and noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one episode per method on one seed and print a per-step table and a summary.
    Run(RunArgs),
    /// Run methods over seeds `seed..seed+trials` in parallel and print the summary table
    /// (paired: every method runs from the same initial state and plan noise of a trial).
    Compare(CompareArgs),
    /// The paper's experiments: paired seeded trials of several methods in parallel, each
    /// appended to DIR/trials.jsonl as it finishes; then the report.
    Experiment(ExperimentArgs),
    /// Summary table (Markdown, JSON) and figures (PNG) of a campaign directory, or of the
    /// shards of one campaign joined (their settings must agree and every trial be in one).
    Report(ReportArgs),
    /// Run the expert from seeded random grasps and write the demonstrations.
    Demos(DemosArgs),
    /// Train the diffusion model on the demonstrations and save it.
    Train(TrainArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Run(args) => episodes::run(&args),
        Command::Compare(args) => campaign::compare(&args),
        Command::Experiment(args) => campaign::experiment(&args),
        Command::Report(args) => campaign::report(&args.dirs, args.out.clone()),
        Command::Demos(args) => training::demos(&args),
        Command::Train(args) => training::train(&args),
    }
}

/// The methods of `--method(s)`: built-in names, or all; `Err` naming a method given twice.
pub fn parse_methods(names: &[String]) -> anyhow::Result<Vec<Method>> {
    if names.iter().any(|n| n == "all") {
        anyhow::ensure!(
            names.len() == 1,
            "all stands alone, not beside other methods"
        );
        return Ok(screwdriver::methods::built_in());
    }
    for (i, n) in names.iter().enumerate() {
        anyhow::ensure!(!names[..i].contains(n), "method {n} is given twice");
    }
    names
        .iter()
        .map(|n| screwdriver::methods::built_in_named(n).map_err(anyhow::Error::from))
        .collect()
}

/// The mean of `values` (0 for none).
pub fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}
