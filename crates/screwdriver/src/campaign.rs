//! The experiment campaign: paired, seeded trials of several methods, in parallel, each trial
//! appended to `DIR/trials.jsonl` the moment it finishes (`trial_log.rs`), resumable after a
//! kill, and divisible into shards that run on other machines (`campaign_merge.rs` joins them).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::campaign_settings::{settings_path, CampaignSettings};
use crate::closed_loop::ClosedLoop;
use crate::error::{file_error, Result, TaskError};
use crate::method::Method;
use crate::record::EpisodeRecord;
use crate::trial_log::{no_hook, recover, TrialAppender, WriteHook};

/// How far trial i's diffusion noise seed is from its initial-state seed.
pub const NOISE_SEED_OFFSET: u64 = 1_000_000;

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

impl TrialRecord {
    /// The record with every stage time zeroed: what a re-run of the trial reproduces.
    pub fn without_timings(&self) -> Self {
        let mut t = self.clone();
        for s in t.episodes.iter_mut().flat_map(|e| e.steps.iter_mut()) {
            s.ms = Default::default();
        }
        t
    }
}

/// The share `index`/`count` of a campaign's trials: those whose index is `index` modulo
/// `count` (`--shard K/N`, K in 0..N). Trial indices, and so seeds, are the whole campaign's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, in 0..count.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

impl Shard {
    /// Whether trial `trial` is this shard's.
    pub fn holds(&self, trial: usize) -> bool {
        trial % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = TaskError;

    /// `K/N` with N >= 1 and K < N.
    fn from_str(s: &str) -> Result<Self> {
        let bad = |reason: String| TaskError::Invalid {
            name: "--shard",
            reason,
        };
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("{s:?} is not K/N (for example 0/4)")))?;
        let parse = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| bad(format!("{s:?}: {v:?} is not a whole number")))
        };
        let (index, count) = (parse(k)?, parse(n)?);
        if count == 0 || index >= count {
            return Err(bad(format!("{s:?}: need N >= 1 and K in 0..N")));
        }
        Ok(Self { index, count })
    }
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignConfig {
    /// Methods, run in this order within each trial.
    pub methods: Vec<Method>,
    /// Trials of the whole campaign (a shard runs its share of them).
    pub trials: usize,
    /// Trial i uses initial-state seed `seed + i` and noise seed `seed + i + 1_000_000`.
    pub seed: u64,
    /// Worker threads.
    pub jobs: usize,
    /// Output directory (`trials.jsonl`, `campaign.json` and `campaign.lock` inside).
    pub out: PathBuf,
    /// Continue a campaign whose `trials.jsonl` exists (otherwise that is an error).
    pub resume: bool,
    /// Run only this shard's trials (None: all).
    pub shard: Option<Shard>,
}

/// The campaign's JSONL file in `dir`.
pub fn trials_path(dir: &Path) -> PathBuf {
    dir.join("trials.jsonl")
}

/// Trial `trial`'s (initial-state seed, noise seed) from the campaign's `seed`; `Err` if they
/// do not fit in a u64 (they would wrap round to other trials' seeds).
pub fn trial_seeds(seed: u64, trial: usize) -> Result<(u64, u64)> {
    let state = seed.checked_add(trial as u64);
    let noise = state.and_then(|s| s.checked_add(NOISE_SEED_OFFSET));
    match (state, noise) {
        (Some(s), Some(n)) => Ok((s, n)),
        _ => Err(TaskError::Invalid {
            name: "seed",
            reason: format!(
                "seed {seed} + trial {trial} (+ {NOISE_SEED_OFFSET} for the noise) is past the largest seed, {}",
                u64::MAX
            ),
        }),
    }
}

/// `Err` unless there is a method, a trial and a job, and every trial's seeds fit.
fn check_config(methods: &[Method], trials: usize, seed: u64, jobs: usize) -> Result<()> {
    if methods.is_empty() || trials == 0 || jobs == 0 {
        return Err(TaskError::Invalid {
            name: "campaign",
            reason: format!(
                "need at least one method, one trial and one job (got {} methods, {trials} trials, {jobs} jobs)",
                methods.len()
            ),
        });
    }
    trial_seeds(seed, trials - 1).map(|_| ())
}

/// Runs `trials` (indices) of `methods` from the campaign `seed` on `jobs` threads, handing
/// each finished trial to `on_trial` (which may record it) before it is kept; returns them
/// sorted by index. `Err` on bad settings, or the first `Err` of `on_trial`.
pub fn run_trials(
    closed_loop: &ClosedLoop<'_>,
    methods: &[Method],
    trials: &[usize],
    seed: u64,
    jobs: usize,
    on_trial: &(dyn Fn(&TrialRecord) -> Result<()> + Sync),
) -> Result<Vec<TrialRecord>> {
    let last = trials.iter().copied().max().unwrap_or(0);
    check_config(methods, last + 1, seed, jobs)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| TaskError::Invalid {
            name: "jobs",
            reason: e.to_string(),
        })?;
    let mut done = pool.install(|| {
        trials
            .par_iter()
            .map(|&trial| {
                let record = run_trial(closed_loop, methods, trial, seed)?;
                on_trial(&record)?;
                Ok(record)
            })
            .collect::<Result<Vec<_>>>()
    })?;
    done.sort_by_key(|t| t.trial);
    Ok(done)
}

/// Runs the campaign; `on_trial(done, total, record)` after each trial is on disk (for
/// progress; `total` counts this shard's trials). Returns every trial recorded, old and new,
/// sorted by trial index. While it runs, `DIR/campaign.lock` keeps a second campaign out of
/// the directory.
pub fn run_campaign(
    closed_loop: &ClosedLoop<'_>,
    config: &CampaignConfig,
    on_trial: &(dyn Fn(usize, usize, &TrialRecord) + Sync),
) -> Result<Vec<TrialRecord>> {
    run_campaign_hooked(closed_loop, config, on_trial, &no_hook)
}

/// [`run_campaign`] with a hook before each write to the trial log (tests stand a kill there).
pub(crate) fn run_campaign_hooked(
    closed_loop: &ClosedLoop<'_>,
    config: &CampaignConfig,
    on_trial: &(dyn Fn(usize, usize, &TrialRecord) + Sync),
    hook: WriteHook<'_>,
) -> Result<Vec<TrialRecord>> {
    check_config(&config.methods, config.trials, config.seed, config.jobs)?;
    std::fs::create_dir_all(&config.out).map_err(|e| file_error(&config.out, e))?;
    let _lock = lock_directory(&config.out)?;
    let path = trials_path(&config.out);
    let settings = CampaignSettings::of(closed_loop, config);
    let mut done = Vec::new();
    if path.exists() {
        if !config.resume {
            return Err(file_error(&path, "exists: pass --resume to continue it"));
        }
        check_settings(&settings, &config.out)?;
        done = recover(&path, hook)?;
        check_trials(&settings, &path, &done)?;
    }
    // A new campaign's settings replace any left by one that never finished a trial; a
    // resume's differ at most in the trial count, which covers every trial recorded.
    let recorded = done.iter().map(|t| t.trial + 1).max().unwrap_or(0);
    CampaignSettings {
        trials: settings.trials.max(recorded),
        ..settings.clone()
    }
    .write(&config.out)?;
    let finished: BTreeSet<usize> = done.iter().map(|t| t.trial).collect();
    let mine: Vec<usize> = (0..config.trials)
        .filter(|&i| config.shard.is_none_or(|s| s.holds(i)))
        .collect();
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|i| !finished.contains(i))
        .collect();
    let total = mine.len();
    let log = Mutex::new((TrialAppender::open(&path)?, total - todo.len()));
    let record = |t: &TrialRecord| -> Result<()> {
        let mut guard = log.lock().map_err(|_| TaskError::Invalid {
            name: "campaign",
            reason: "a worker panicked while writing".into(),
        })?;
        guard.0.append(t, hook)?;
        guard.1 += 1;
        on_trial(guard.1, total, t);
        Ok(())
    };
    let new = run_trials(
        closed_loop,
        &config.methods,
        &todo,
        config.seed,
        config.jobs,
        &record,
    )?;
    done.extend(new);
    done.sort_by_key(|t| t.trial);
    Ok(done)
}

/// Holds an exclusive lock on `DIR/campaign.lock` until dropped (the system drops it with the
/// process); `Err` if another campaign holds it.
fn lock_directory(dir: &Path) -> Result<std::fs::File> {
    let path = dir.join("campaign.lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| file_error(&path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(file_error(
            &path,
            "another campaign is running in this directory: wait for it, or use another --out",
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(file_error(&path, e)),
    }
}

/// A resume must find the settings its trials ran with, and run with the same ones.
fn check_settings(settings: &CampaignSettings, dir: &Path) -> Result<()> {
    match CampaignSettings::read(dir)? {
        Some(recorded) => settings.check_against(&recorded, &settings_path(dir)),
        None => Err(file_error(
            &settings_path(dir),
            format!(
                "missing, so the settings of the trials in {} are unknown: restore it, or start the campaign again in another --out",
                trials_path(dir).display()
            ),
        )),
    }
}

/// Each recorded trial must have run from this campaign's seeds, shard and methods.
fn check_trials(settings: &CampaignSettings, trials: &Path, done: &[TrialRecord]) -> Result<()> {
    for t in done {
        let (seed, _) = trial_seeds(settings.seed, t.trial)?;
        if t.seed != seed {
            return Err(file_error(
                trials,
                format!(
                    "trial {} ran from seed {}, but --seed {} gives it {seed}: resume with the campaign's seed",
                    t.trial, t.seed, settings.seed
                ),
            ));
        }
        if let Some(shard) = settings.shard.filter(|s| !s.holds(t.trial)) {
            return Err(file_error(
                trials,
                format!("trial {} is not shard {shard}'s", t.trial),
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
                trials,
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

/// Runs every method on trial `trial`: its initial state from seed `seed + trial`, its plan
/// noise from that + 1,000,000. An episode that errs or whose state is not finite is recorded
/// as a failure.
fn run_trial(
    closed_loop: &ClosedLoop<'_>,
    methods: &[Method],
    trial: usize,
    seed: u64,
) -> Result<TrialRecord> {
    let (seed, noise_seed) = trial_seeds(seed, trial)?;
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
    Ok(TrialRecord {
        trial,
        seed,
        noise_seed,
        episodes,
        failures,
    })
}
