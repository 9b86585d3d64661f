//! The check that a campaign's recorded trials are the ones its settings describe, shared by a
//! resume, a report and a join of shards.

use std::path::Path;

use screwdriver::{Result, TaskError};

use crate::campaign_config::trial_seeds;
use crate::campaign_settings::CampaignSettings;
use crate::trial_record::TrialRecord;

/// `Err` naming `trials` (the file) and the trial unless every recorded trial ran from the
/// campaign's seeds (initial state and noise), in its shard, with its methods, and, if
/// `within` is set, at an index below its trial count (a resume may raise the count, so it
/// checks the rest alone).
pub fn check_trials(
    settings: &CampaignSettings,
    trials: &Path,
    done: &[TrialRecord],
    within: bool,
) -> Result<()> {
    let mut seen = std::collections::BTreeSet::new();
    for t in done {
        if !seen.insert(t.trial) {
            return Err(TaskError::file(
                trials,
                format!("trial {} is recorded twice", t.trial),
            ));
        }
        if within && t.trial >= settings.trials {
            return Err(TaskError::file(
                trials,
                format!(
                    "trial {} is past the campaign's {} trials (campaign.json)",
                    t.trial, settings.trials
                ),
            ));
        }
        let seeds = trial_seeds(settings.seed, t.trial)?;
        if (t.seed, t.noise_seed) != (seeds.state, seeds.noise) {
            return Err(TaskError::file(
                trials,
                format!(
                    "trial {} ran from seeds {} and {}, but the campaign's seed {} gives it {} and {}: it is another campaign's trial",
                    t.trial, t.seed, t.noise_seed, settings.seed, seeds.state, seeds.noise
                ),
            ));
        }
        if let Some(shard) = settings.shard.filter(|s| !s.holds(t.trial)) {
            return Err(TaskError::file(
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
            return Err(TaskError::file(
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
