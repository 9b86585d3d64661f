//! `DIR/campaign.json`: the settings that decide a campaign's trials, written when it starts
//! and checked by a resume and by a merge of shards. The loop's and the planner's settings
//! are embedded whole, so two campaigns agree exactly when the two values are equal.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use screwdriver::{write_atomically, ClosedLoop, Engine, LoopConfig, Replan, Result, TaskError};
use serde::{Deserialize, Serialize};

use crate::campaign_config::CampaignConfig;
use crate::shard::Shard;

/// The version of `campaign.json` this crate writes and reads.
pub const CAMPAIGN_FORMAT_VERSION: u32 = 3;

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
    /// The settings of the methods that carry their own ([`screwdriver::Method::settings`]),
    /// by name (the built-in methods' are in `loop_config`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub method_settings: BTreeMap<String, serde_json::Value>,
    /// Trials of the whole campaign (a resume may raise it; the shards of one campaign agree
    /// on it).
    pub trials: usize,
    /// Seed of trial 0.
    pub seed: u64,
    /// The share of the trials this directory runs (None: all of them).
    pub shard: Option<Shard>,
    /// The physics engine.
    pub engine: Engine,
    /// Every setting of the loop, the task among them.
    pub loop_config: LoopConfig,
    /// The planner's settings and model ([`screwdriver::Planner::settings`]).
    pub planner: serde_json::Value,
}

impl CampaignSettings {
    /// The settings of `config` run by `closed_loop`.
    pub fn of(closed_loop: &ClosedLoop<'_>, config: &CampaignConfig) -> Self {
        Self {
            version: CAMPAIGN_FORMAT_VERSION,
            methods: config
                .methods
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            method_settings: config
                .methods
                .iter()
                .filter(|m| !m.settings().is_null())
                .map(|m| (m.name().to_string(), m.settings().clone()))
                .collect(),
            trials: config.trials,
            seed: config.seed,
            shard: config.shard,
            engine: closed_loop.assets().engine,
            loop_config: closed_loop.config().clone(),
            planner: closed_loop.planner().settings(),
        }
    }

    /// The settings recorded in `dir` (`DIR/campaign.json`); `None` if there is no such file,
    /// `Err` naming the file if it cannot be read, is not a settings file, or is of another
    /// format version.
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = settings_path(dir);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| TaskError::file(&path, e))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| TaskError::file(&path, format!("not a campaign settings file: {e}")))?;
        let version = value.get("version").and_then(serde_json::Value::as_u64);
        if version != Some(u64::from(CAMPAIGN_FORMAT_VERSION)) {
            return Err(TaskError::file(
                &path,
                format!(
                    "campaign settings of format version {} (this program reads {CAMPAIGN_FORMAT_VERSION}): the campaign was run by another version; run it again into another --out",
                    version.map_or_else(|| "none (older)".to_string(), |v| v.to_string())
                ),
            ));
        }
        serde_json::from_value(value)
            .map(Some)
            .map_err(|e| TaskError::file(&path, format!("not a campaign settings file: {e}")))
    }

    /// Writes the settings to `DIR/campaign.json` (atomically).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = settings_path(dir);
        let text = serde_json::to_string_pretty(self).map_err(|e| TaskError::file(&path, e))?;
        write_atomically(&path, text.as_bytes())
    }

    /// The settings a reader of the summary needs, in one line: task, engine, seed, steps,
    /// execution, replanning, the DS rate and press depths.
    pub fn describe(&self) -> String {
        let l = &self.loop_config;
        let replan = match l.replan {
            Replan::Once => String::new(),
            Replan::EveryStep => format!(
                ", replanned every step (warm start at {})",
                self.planner["config"]["warm_strength"]
            ),
        };
        let ds_rate = match l.lp_ds.rate_hz {
            r if r == LoopConfig::default().lp_ds.rate_hz => String::new(),
            r => format!(", LP + DS targets at {r} Hz"),
        };
        format!(
            "task {}, engine {}, seed {}, {} steps of {} s per turn, execution {}{replan}{ds_rate}, press depth {} mm, upright press depth {} mm",
            l.task,
            self.engine,
            self.seed,
            l.steps,
            l.step_secs,
            l.execution,
            1e3 * l.press_depth_m,
            1e3 * l.upright_depth()
        )
    }

    /// The first setting but the trial count in which `self` differs from `other`, as (its
    /// path in the file, other's value, self's value).
    pub fn first_difference(&self, other: &Self) -> Option<(String, String, String)> {
        let value = |s: &Self| {
            let mut v = serde_json::to_value(Self {
                trials: 0,
                ..s.clone()
            })
            .unwrap_or_default();
            if let Some(fields) = v.as_object_mut() {
                fields.remove("trials");
            }
            v
        };
        first_difference(&value(other), &value(self), "")
    }

    /// `Err` naming the file `recorded` came from and the first setting in which this run's
    /// (`self`) differs.
    pub fn check_against(&self, recorded: &Self, path: &Path) -> Result<()> {
        match self.first_difference(recorded) {
            None => Ok(()),
            Some((name, was, now)) => Err(TaskError::file(
                path,
                format!("the campaign ran with {name} = {was}, this run asks for {now}: resume it with the same settings or use another --out"),
            )),
        }
    }
}

/// The first place (a dotted path) where JSON values `a` and `b` differ, with both values
/// there; None if they are equal.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    at: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    let here = |a: &Value, b: &Value| Some((at.to_string(), a.to_string(), b.to_string()));
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| {
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                let (u, v) = (x.get(k), y.get(k));
                match (u, v) {
                    (Some(u), Some(v)) => first_difference(u, v, &path),
                    _ => Some((
                        path,
                        u.map_or("nothing".into(), Value::to_string),
                        v.map_or("nothing".into(), Value::to_string),
                    )),
                }
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => here(a, b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_first_difference_names_its_path_and_both_values() {
        let a = json!({"loop_config": {"press_depth_m": 0.004, "lp_ds": {"rate_hz": 50.0}}, "methods": ["baseline"]});
        let b = json!({"loop_config": {"press_depth_m": 0.004, "lp_ds": {"rate_hz": 500.0}}, "methods": ["baseline"]});
        assert_eq!(
            first_difference(&a, &b, ""),
            Some((
                "loop_config.lp_ds.rate_hz".into(),
                "50.0".into(),
                "500.0".into()
            ))
        );
        assert_eq!(first_difference(&a, &a, ""), None);
        let c = json!({"methods": ["baseline", "both"]});
        let d = json!({"methods": ["baseline"]});
        assert_eq!(
            first_difference(&c, &d, "").map(|f| f.0),
            Some("methods".into())
        );
    }
}
