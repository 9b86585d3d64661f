//! What a campaign runs: its methods, trials, seeds, workers and directory.

use std::path::{Path, PathBuf};

use screwdriver::{Method, Result, Seeds, TaskError};

use crate::shard::Shard;

/// How far trial i's diffusion noise seed is from its initial-state seed.
pub const NOISE_SEED_OFFSET: u64 = 1_000_000;

/// What to run.
#[derive(Debug, Clone)]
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

/// Trial `trial`'s seeds (initial state, noise) from the campaign's `seed`; `Err` if they
/// do not fit in a u64 (they would wrap round to other trials' seeds).
pub fn trial_seeds(seed: u64, trial: usize) -> Result<Seeds> {
    let state = seed.checked_add(trial as u64);
    let noise = state.and_then(|s| s.checked_add(NOISE_SEED_OFFSET));
    match (state, noise) {
        (Some(s), Some(n)) => Ok(Seeds::new(s, n)),
        _ => Err(TaskError::Invalid {
            name: "seed",
            reason: format!(
                "seed {seed} + trial {trial} (+ {NOISE_SEED_OFFSET} for the noise) is past the largest seed, {}",
                u64::MAX
            ),
        }),
    }
}
