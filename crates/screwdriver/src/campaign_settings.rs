//! `DIR/campaign.json`: the settings that decide a campaign's trials, written when it starts
//! and checked by a resume and by a merge of shards.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::atomic_file::write_atomically;
use crate::campaign::{CampaignConfig, Shard};
use crate::closed_loop::ClosedLoop;
use crate::engine::Engine;
use crate::error::{file_error, Result};
use crate::execution::Execution;
use crate::replan::Replan;
use crate::task::Task;

/// The version of `campaign.json` this crate writes and reads.
pub const CAMPAIGN_FORMAT_VERSION: u32 = 2;

/// The campaign's settings file in `dir`, written when it starts.
pub fn settings_path(dir: &Path) -> PathBuf {
    dir.join("campaign.json")
}

/// The settings that decide a campaign's trials (`DIR/campaign.json`): a resumed campaign
/// must be run with the same ones, or its trials would not be paired and comparable; so must
/// the shards of one campaign (all but [`CampaignSettings::shard`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSettings {
    /// [`CAMPAIGN_FORMAT_VERSION`] when written.
    pub version: u32,
    /// Method names, in run order.
    pub methods: Vec<String>,
    /// Trials of the whole campaign (a resume may raise it; the shards of one campaign agree
    /// on it).
    pub trials: usize,
    /// Seed of trial 0.
    pub seed: u64,
    /// The share of the trials this directory runs (None: all of them).
    pub shard: Option<Shard>,
    /// The task (files written before it was recorded ran the turn).
    #[serde(default)]
    pub task: Task,
    /// The physics engine (files written before it was recorded ran on rapier).
    #[serde(default)]
    pub engine: Engine,
    /// The loop's steps per turn stage (the whole episode of the paper's turn).
    pub steps: usize,
    /// The loop's step length (s).
    pub step_secs: f64,
    /// The projection's press depth (m).
    pub press_depth_m: f64,
    /// Upright's press depth (m).
    pub upright_press_depth_m: f64,
    /// What the plan's actions were added to.
    pub execution: Execution,
    /// When the plan-following methods planned (files written before it was recorded
    /// planned once).
    #[serde(default)]
    pub replan: Replan,
    /// The replanning warm start's strength (files written before it was recorded: 0.5, the
    /// default, unused when planning once).
    #[serde(default = "default_warm_strength")]
    pub warm_strength: f64,
    /// LP + DS's joint-target rate inside a step (Hz; files written before it was recorded:
    /// 50, the default).
    #[serde(default = "default_ds_rate_hz")]
    pub ds_rate_hz: f64,
    /// The planner's settings and model ([`crate::Planner::describe`]).
    pub planner: String,
    /// Every setting of the loop (its `Debug`: camera, projection, LP + DS, expert).
    pub loop_config: String,
}

impl CampaignSettings {
    /// The settings of `config` run by `closed_loop`.
    pub fn of(closed_loop: &ClosedLoop<'_>, config: &CampaignConfig) -> Self {
        let l = closed_loop.config();
        Self {
            version: CAMPAIGN_FORMAT_VERSION,
            methods: config
                .methods
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            trials: config.trials,
            seed: config.seed,
            shard: config.shard,
            task: l.task,
            engine: closed_loop.assets().engine,
            steps: l.steps,
            step_secs: l.step_secs,
            press_depth_m: l.press_depth_m,
            upright_press_depth_m: l.upright_depth(),
            execution: l.execution,
            replan: l.replan,
            warm_strength: l.warm_strength,
            ds_rate_hz: l.lp_ds.rate_hz,
            planner: closed_loop.planner().describe(),
            loop_config: format!("{l:?}"),
        }
    }

    /// The settings recorded in `dir` (`DIR/campaign.json`); `None` if there is no such file,
    /// `Err` naming the file if it cannot be read, is not a settings file, or is of another
    /// format version (files from before version 2 did not record every setting).
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = settings_path(dir);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| file_error(&path, format!("not a campaign settings file: {e}")))?;
        let version = value.get("version").and_then(serde_json::Value::as_u64);
        if version != Some(u64::from(CAMPAIGN_FORMAT_VERSION)) {
            return Err(file_error(
                &path,
                format!(
                    "campaign settings of format version {} (this program reads {CAMPAIGN_FORMAT_VERSION}): the campaign was run by another version; run it again into another --out",
                    version.map_or_else(|| "none (older)".to_string(), |v| v.to_string())
                ),
            ));
        }
        serde_json::from_value(value)
            .map(Some)
            .map_err(|e| file_error(&path, format!("not a campaign settings file: {e}")))
    }

    /// Writes the settings to `DIR/campaign.json` (atomically).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = settings_path(dir);
        let text = serde_json::to_string_pretty(self).map_err(|e| file_error(&path, e))?;
        write_atomically(&path, text.as_bytes())
    }

    /// The settings a reader of the summary needs, in one line: seed, steps, execution and
    /// press depths.
    pub fn describe(&self) -> String {
        let replan = match self.replan {
            Replan::Once => String::new(),
            Replan::EveryStep => format!(
                ", replanned every step (warm start at {})",
                self.warm_strength
            ),
        };
        let ds_rate = match self.ds_rate_hz {
            r if r == default_ds_rate_hz() => String::new(),
            r => format!(", LP + DS targets at {r} Hz"),
        };
        format!(
            "task {}, engine {}, seed {}, {} steps of {} s per turn, execution {}{replan}{ds_rate}, press depth {} mm, upright press depth {} mm",
            self.task,
            self.engine,
            self.seed,
            self.steps,
            self.step_secs,
            self.execution,
            1e3 * self.press_depth_m,
            1e3 * self.upright_press_depth_m
        )
    }

    /// The first setting but the trial count in which `self` differs from `other`, as (name,
    /// other's, self's).
    pub(crate) fn first_difference(&self, other: &Self) -> Option<(&'static str, String, String)> {
        let mm = |m: f64| format!("{} mm", 1e3 * m);
        let shard = |s: Option<Shard>| s.map_or_else(|| "none".to_string(), |s| s.to_string());
        let fields = [
            (
                "--task",
                self.task != other.task,
                other.task.to_string(),
                self.task.to_string(),
            ),
            (
                "--engine",
                self.engine != other.engine,
                other.engine.to_string(),
                self.engine.to_string(),
            ),
            (
                "methods",
                self.methods != other.methods,
                other.methods.join(","),
                self.methods.join(","),
            ),
            (
                "seed",
                self.seed != other.seed,
                other.seed.to_string(),
                self.seed.to_string(),
            ),
            (
                "--shard",
                self.shard != other.shard,
                shard(other.shard),
                shard(self.shard),
            ),
            (
                "steps x step length",
                (self.steps, self.step_secs) != (other.steps, other.step_secs),
                format!("{} x {} s", other.steps, other.step_secs),
                format!("{} x {} s", self.steps, self.step_secs),
            ),
            (
                "press depth",
                self.press_depth_m != other.press_depth_m,
                mm(other.press_depth_m),
                mm(self.press_depth_m),
            ),
            (
                "upright press depth",
                self.upright_press_depth_m != other.upright_press_depth_m,
                mm(other.upright_press_depth_m),
                mm(self.upright_press_depth_m),
            ),
            (
                "--execution",
                self.execution != other.execution,
                other.execution.to_string(),
                self.execution.to_string(),
            ),
            (
                "--replan",
                (self.replan, self.warm_strength) != (other.replan, other.warm_strength),
                format!("{} (warm start {})", other.replan, other.warm_strength),
                format!("{} (warm start {})", self.replan, self.warm_strength),
            ),
            (
                "--ds-rate-hz",
                self.ds_rate_hz != other.ds_rate_hz,
                format!("{} Hz", other.ds_rate_hz),
                format!("{} Hz", self.ds_rate_hz),
            ),
            (
                "the planner",
                self.planner != other.planner,
                format!("{:?}", other.planner),
                format!("{:?}", self.planner),
            ),
            (
                "the loop settings",
                self.loop_config != other.loop_config,
                format!("{:?}", other.loop_config),
                format!("{:?}", self.loop_config),
            ),
        ];
        fields
            .into_iter()
            .find(|f| f.1)
            .map(|(name, _, was, now)| (name, was, now))
    }

    /// `Err` naming the file `recorded` came from and the first setting in which this run's
    /// (`self`) differs.
    pub(crate) fn check_against(&self, recorded: &Self, path: &Path) -> Result<()> {
        match self.first_difference(recorded) {
            None => Ok(()),
            Some((name, was, now)) => Err(file_error(
                path,
                format!("the campaign ran with {name} {was}, this run asks for {now}: resume it with the same settings or use another --out"),
            )),
        }
    }
}

/// LP + DS's target rate in files written before it was recorded: the default (Hz).
fn default_ds_rate_hz() -> f64 {
    crate::lp_ds_correction::LpDsConfig::default().rate_hz
}

/// The warm start's strength in files written before it was recorded: the default.
fn default_warm_strength() -> f64 {
    crate::closed_loop::LoopConfig::default().warm_strength
}
