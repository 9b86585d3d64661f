//! The experiment campaign: paired, seeded trials of several methods, in parallel, each trial
//! appended to `DIR/trials.jsonl` the moment it finishes (`trial_log.rs`), resumable after a
//! kill, and divisible into shards that run on other machines (`campaign_merge.rs` joins them).

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Mutex;

use rayon::prelude::*;
use screwdriver::{ClosedLoop, Method, Result, RunOptions, TaskError};

use crate::campaign_config::{trial_seeds, trials_path, CampaignConfig};
use crate::campaign_settings::{settings_path, CampaignSettings};
use crate::trial_check::check_trials;
use crate::trial_log::{no_hook, recover, TrialAppender, WriteHook};
use crate::trial_record::TrialRecord;

/// The most trials a campaign takes: a million trials' records are about 10 GB per method.
pub const MAX_TRIALS: usize = 1_000_000;

/// `Err` unless there is a method, a trial (at most [`MAX_TRIALS`]) and a job, no method is
/// given twice, and every trial's seeds fit.
fn check_config(methods: &[Method], trials: usize, seed: u64, jobs: usize) -> Result<()> {
    if trials > MAX_TRIALS {
        return Err(TaskError::Invalid {
            name: "trials",
            reason: format!(
                "{trials} is more than a campaign records ({MAX_TRIALS}; a trial's record of one method takes about 10 KB)"
            ),
        });
    }
    if methods.is_empty() || trials == 0 || jobs == 0 {
        return Err(TaskError::Invalid {
            name: "campaign",
            reason: format!(
                "need at least one method, one trial and one job (got {} methods, {trials} trials, {jobs} jobs)",
                methods.len()
            ),
        });
    }
    for (i, m) in methods.iter().enumerate() {
        if let Some(j) = methods[..i].iter().position(|o| o.name() == m.name()) {
            return Err(TaskError::Invalid {
                name: "methods",
                reason: format!("{m} is given twice (as method {} and {})", j + 1, i + 1),
            });
        }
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
    check_methods(closed_loop, methods)?;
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
    check_methods(closed_loop, &config.methods)?;
    std::fs::create_dir_all(&config.out).map_err(|e| TaskError::file(&config.out, e))?;
    let _lock = lock_directory(&config.out)?;
    let path = trials_path(&config.out);
    let settings = CampaignSettings::of(closed_loop, config);
    let mut done = Vec::new();
    if path.exists() {
        if !config.resume {
            return Err(TaskError::file(
                &path,
                "exists: pass --resume to continue it",
            ));
        }
        check_settings(&settings, &config.out)?;
        done = recover(&path, hook)?;
        check_trials(&settings, &path, &done, false)?;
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

/// Builds each method's correction once, so that a method whose settings cannot run (a press
/// depth beyond the object, say) is refused, naming it, before any trial runs.
pub fn check_methods(closed_loop: &ClosedLoop<'_>, methods: &[Method]) -> Result<()> {
    for m in methods {
        m.correction(closed_loop.assets(), closed_loop.config())
            .map_err(|e| TaskError::Invalid {
                name: "method settings",
                reason: format!("{m}: {e}"),
            })?;
    }
    Ok(())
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
        .map_err(|e| TaskError::file(&path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(TaskError::file(
            &path,
            "another campaign is running in this directory: wait for it, or use another --out",
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(TaskError::file(&path, e)),
    }
}

/// A resume must find the settings its trials ran with, and run with the same ones.
fn check_settings(settings: &CampaignSettings, dir: &Path) -> Result<()> {
    match CampaignSettings::read(dir)? {
        Some(recorded) => settings.check_against(&recorded, &settings_path(dir)),
        None => Err(TaskError::file(
            &settings_path(dir),
            format!(
                "missing, so the settings of the trials in {} are unknown: restore it, or start the campaign again in another --out",
                trials_path(dir).display()
            ),
        )),
    }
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
    let seeds = trial_seeds(seed, trial)?;
    let mut episodes = Vec::new();
    let mut failures = Vec::new();
    for m in methods {
        match closed_loop.run(m, seeds, RunOptions::default()) {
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
        seed: seeds.state,
        noise_seed: seeds.noise,
        episodes,
        failures,
    })
}
