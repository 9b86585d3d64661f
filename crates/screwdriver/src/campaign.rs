//! The experiment campaign: paired, seeded trials of several methods, in parallel, each trial
//! appended to a JSONL file the moment it finishes, resumable after an interruption.

use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::closed_loop::ClosedLoop;
use crate::error::{file_error, Result, TaskError};
use crate::execution::Execution;
use crate::method::Method;
use crate::record::EpisodeRecord;

/// One trial: one initial state and one diffusion noise seed, every method run from them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Trial index in the campaign.
    pub trial: usize,
    /// Seed of the initial state and the camera noise.
    pub seed: u64,
    /// Seed of the diffusion noise.
    pub noise_seed: u64,
    /// The episodes that ran, in the campaign's method order.
    pub episodes: Vec<EpisodeRecord>,
    /// Methods that failed with an error, and the error.
    pub failures: Vec<(String, String)>,
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignConfig {
    /// Methods, run in this order within each trial.
    pub methods: Vec<Method>,
    /// Trials.
    pub trials: usize,
    /// Trial i uses initial-state seed `seed + i` and noise seed `seed + i + 1_000_000`.
    pub seed: u64,
    /// Worker threads.
    pub jobs: usize,
    /// Output directory (`trials.jsonl` inside).
    pub out: PathBuf,
    /// Continue a campaign whose `trials.jsonl` exists (otherwise that is an error).
    pub resume: bool,
}

/// The campaign's JSONL file in `dir`.
pub fn trials_path(dir: &Path) -> PathBuf {
    dir.join("trials.jsonl")
}

/// The campaign's settings file in `dir`, written when it starts.
pub fn settings_path(dir: &Path) -> PathBuf {
    dir.join("campaign.json")
}

/// The settings that decide a campaign's trials (`DIR/campaign.json`): a resumed campaign
/// must be run with the same ones, or its trials would not be paired and comparable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSettings {
    /// Method names, in run order.
    pub methods: Vec<String>,
    /// Seed of trial 0.
    pub seed: u64,
    /// The loop's steps per episode.
    pub steps: usize,
    /// The loop's step length (s).
    pub step_secs: f64,
    /// The projection's press depth (m).
    pub press_depth_m: f64,
    /// Upright's press depth (m; absent in settings written before it was separate, when it
    /// was `press_depth_m`).
    #[serde(default)]
    pub upright_press_depth_m: Option<f64>,
    /// What the plan's actions were added to (absent in settings written before the choice
    /// existed, when it was always the encoders).
    #[serde(default)]
    pub execution: Option<Execution>,
    /// The planner's settings and model ([`crate::Planner::describe`]; absent in settings
    /// written before it was recorded).
    #[serde(default)]
    pub planner: Option<String>,
    /// Every setting of the loop (its `Debug`: camera, projection, LP + DS, expert; absent in
    /// settings written before it was recorded).
    #[serde(default)]
    pub loop_config: Option<String>,
}

impl CampaignSettings {
    /// The settings of `config` run by `closed_loop`.
    pub fn of(closed_loop: &ClosedLoop<'_>, config: &CampaignConfig) -> Self {
        let l = closed_loop.config();
        Self {
            methods: config
                .methods
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            seed: config.seed,
            steps: l.steps,
            step_secs: l.step_secs,
            press_depth_m: l.press_depth_m,
            upright_press_depth_m: Some(l.upright_depth()),
            execution: Some(l.execution),
            planner: Some(closed_loop.planner().describe()),
            loop_config: Some(format!("{l:?}")),
        }
    }

    /// The settings recorded in `dir` (`DIR/campaign.json`); `None` if there is no such file
    /// (campaigns from before it), `Err` naming the file if it cannot be read or parsed.
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = settings_path(dir);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| file_error(&path, format!("not a campaign settings file: {e}")))
    }

    /// The settings a reader of the summary needs, in one line: seed, steps, execution and
    /// press depths (a file from before the execution was recorded ran from the encoders).
    pub fn describe(&self) -> String {
        let execution = self.execution.map_or_else(
            || "encoders (recorded before the choice existed)".to_string(),
            |e| e.to_string(),
        );
        format!(
            "seed {}, {} steps of {} s, execution {execution}, press depth {} mm, upright press depth {} mm",
            self.seed,
            self.steps,
            self.step_secs,
            1e3 * self.press_depth_m,
            1e3 * self.upright_press_depth_m.unwrap_or(self.press_depth_m)
        )
    }

    /// `Err` naming the first setting in which `self` (this run's) differs from `recorded`.
    fn check_against(&self, recorded: &Self, path: &Path) -> Result<()> {
        let differs = |name: &str, was: String, now: String| {
            Err(file_error(
                path,
                format!("the campaign ran with {name} {was}, this run asks for {now}: resume it with the same settings or use another --out"),
            ))
        };
        if self.methods != recorded.methods {
            return differs(
                "methods",
                recorded.methods.join(","),
                self.methods.join(","),
            );
        }
        if self.seed != recorded.seed {
            return differs("seed", recorded.seed.to_string(), self.seed.to_string());
        }
        if (self.steps, self.step_secs) != (recorded.steps, recorded.step_secs) {
            return differs(
                "steps x step length",
                format!("{} x {} s", recorded.steps, recorded.step_secs),
                format!("{} x {} s", self.steps, self.step_secs),
            );
        }
        if self.press_depth_m != recorded.press_depth_m {
            return differs(
                "press depth",
                format!("{} mm", 1e3 * recorded.press_depth_m),
                format!("{} mm", 1e3 * self.press_depth_m),
            );
        }
        let upright = |s: &Self| s.upright_press_depth_m.unwrap_or(s.press_depth_m);
        if upright(self) != upright(recorded) {
            return differs(
                "upright press depth",
                format!("{} mm", 1e3 * upright(recorded)),
                format!("{} mm", 1e3 * upright(self)),
            );
        }
        let execution = |s: &Self| s.execution.unwrap_or(Execution::Encoders);
        if execution(self) != execution(recorded) {
            return differs(
                "--execution",
                execution(recorded).to_string(),
                execution(self).to_string(),
            );
        }
        // Older settings files did not record these; what they did record still binds.
        let changed = |now: &Option<String>, was: &Option<String>| {
            was.as_ref().is_some_and(|was| Some(was) != now.as_ref())
        };
        if changed(&self.planner, &recorded.planner) {
            return differs(
                "the planner",
                format!("{:?}", recorded.planner.as_deref().unwrap_or_default()),
                format!("{:?}", self.planner.as_deref().unwrap_or_default()),
            );
        }
        if changed(&self.loop_config, &recorded.loop_config) {
            return differs(
                "the loop settings",
                format!("{:?}", recorded.loop_config.as_deref().unwrap_or_default()),
                format!("{:?}", self.loop_config.as_deref().unwrap_or_default()),
            );
        }
        Ok(())
    }
}

/// Checks a resumed campaign against what it recorded: its settings file if it has one (older
/// campaigns have none), and in any case each recorded trial's seed and methods.
fn check_resume(settings: &CampaignSettings, dir: &Path, done: &[TrialRecord]) -> Result<()> {
    if let Some(recorded) = CampaignSettings::read(dir)? {
        settings.check_against(&recorded, &settings_path(dir))?;
    }
    let trials = trials_path(dir);
    for t in done {
        if t.seed != settings.seed + t.trial as u64 {
            return Err(file_error(
                &trials,
                format!(
                    "trial {} ran from seed {}, but --seed {} gives it {}: resume with the campaign's seed",
                    t.trial,
                    t.seed,
                    settings.seed,
                    settings.seed + t.trial as u64
                ),
            ));
        }
        let ran = t
            .episodes
            .iter()
            .map(|e| e.method.as_str())
            .chain(t.failures.iter().map(|(m, _)| m.as_str()));
        if let Some(other) = ran
            .into_iter()
            .find(|m| !settings.methods.iter().any(|s| s == m))
        {
            return Err(file_error(
                &trials,
                format!(
                    "trial {} ran method {other}, which is not in this run's {}",
                    t.trial,
                    settings.methods.join(",")
                ),
            ));
        }
    }
    Ok(())
}

/// Reads the trials recorded in `path`, sorted by trial index (the file is in completion
/// order); a last line cut by an interruption is skipped (that trial is run again). `Err` naming the file if an earlier line is not a trial.
pub fn read_trials(path: &Path) -> Result<Vec<TrialRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut out = Vec::with_capacity(lines.len());
    for (i, line) in lines.iter().enumerate() {
        match serde_json::from_str::<TrialRecord>(line) {
            Ok(t) => out.push(t),
            Err(_) if i + 1 == lines.len() && !text.ends_with('\n') => {}
            Err(e) => return Err(file_error(path, format!("line {}: {e}", i + 1))),
        }
    }
    out.sort_by_key(|t| t.trial);
    Ok(out)
}

/// Runs the campaign; `on_trial(done, total, record)` after each trial (for progress).
/// Returns every trial recorded, old and new, sorted by trial index.
pub fn run_campaign(
    closed_loop: &ClosedLoop<'_>,
    config: &CampaignConfig,
    on_trial: &(dyn Fn(usize, usize, &TrialRecord) + Sync),
) -> Result<Vec<TrialRecord>> {
    if config.methods.is_empty() || config.trials == 0 || config.jobs == 0 {
        return Err(TaskError::Invalid {
            name: "campaign",
            reason: "need at least one method, one trial and one job".into(),
        });
    }
    std::fs::create_dir_all(&config.out).map_err(|e| file_error(&config.out, e))?;
    let path = trials_path(&config.out);
    let settings = CampaignSettings::of(closed_loop, config);
    let mut done = Vec::new();
    let resuming = path.exists();
    if resuming {
        if !config.resume {
            return Err(file_error(&path, "exists: pass --resume to continue it"));
        }
        done = read_trials(&path)?;
        check_resume(&settings, &config.out, &done)?;
        // Drop a partial last line so appends start on a fresh line.
        let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
        if !text.is_empty() && !text.ends_with('\n') {
            let keep = text.rfind('\n').map_or(0, |i| i + 1);
            std::fs::write(&path, &text[..keep]).map_err(|e| file_error(&path, e))?;
        }
    }
    // A new campaign's settings replace any left by one that never finished a trial; a resumed
    // campaign's are checked above, and written if it predates the file.
    let settings_file = settings_path(&config.out);
    if !resuming || !settings_file.exists() {
        let text =
            serde_json::to_string_pretty(&settings).map_err(|e| file_error(&settings_file, e))?;
        std::fs::write(&settings_file, text).map_err(|e| file_error(&settings_file, e))?;
    }
    let finished: BTreeSet<usize> = done.iter().map(|t| t.trial).collect();
    let todo: Vec<usize> = (0..config.trials)
        .filter(|i| !finished.contains(i))
        .collect();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| file_error(&path, e))?;
    let sink = Mutex::new((file, finished.len()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.jobs)
        .build()
        .map_err(|e| TaskError::Invalid {
            name: "jobs",
            reason: e.to_string(),
        })?;
    let new: Vec<TrialRecord> = pool.install(|| {
        todo.par_iter()
            .map(|&trial| {
                let record = run_trial(closed_loop, &config.methods, trial, config.seed);
                let line = serde_json::to_string(&record).map_err(|e| file_error(&path, e))?;
                let mut guard = sink.lock().map_err(|_| TaskError::Invalid {
                    name: "campaign",
                    reason: "a worker panicked while writing".into(),
                })?;
                writeln!(guard.0, "{line}").map_err(|e| file_error(&path, e))?;
                guard.0.flush().map_err(|e| file_error(&path, e))?;
                guard.1 += 1;
                on_trial(guard.1, config.trials, &record);
                Ok(record)
            })
            .collect::<Result<Vec<_>>>()
    })?;
    done.extend(new);
    done.sort_by_key(|t| t.trial);
    Ok(done)
}

fn run_trial(
    closed_loop: &ClosedLoop<'_>,
    methods: &[Method],
    trial: usize,
    seed: u64,
) -> TrialRecord {
    let seed = seed + trial as u64;
    let noise_seed = seed + 1_000_000;
    let mut episodes = Vec::new();
    let mut failures = Vec::new();
    for &m in methods {
        match closed_loop.run(m, seed, noise_seed) {
            Ok(e)
                if e.steps
                    .iter()
                    .any(|s| !s.truth_rpy.iter().all(|v| v.is_finite())) =>
            {
                failures.push((m.name().to_string(), "non-finite state".to_string()))
            }
            Ok(e) => episodes.push(e),
            Err(e) => failures.push((m.name().to_string(), e.to_string())),
        }
    }
    TrialRecord {
        trial,
        seed,
        noise_seed,
        episodes,
        failures,
    }
}
