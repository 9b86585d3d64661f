//! One trial's record: the episodes of every method from one initial state and one noise
//! seed, as a line of `trials.jsonl`.

use screwdriver::EpisodeRecord;
use serde::{Deserialize, Serialize};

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
