//! A campaign as the report reads it: from one directory, or joined from several (the shards
//! of one campaign run on other machines, `experiment --shard K/N`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use screwdriver::{Result, TaskError};

use crate::campaign_config::trials_path;
use crate::campaign_settings::{settings_path, CampaignSettings};
use crate::trial_check::check_trials;
use crate::trial_log::read_trials;
use crate::trial_record::TrialRecord;

/// A campaign's settings and trials, sorted by trial index.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// The settings (of the whole campaign when joined from shards: no shard).
    pub settings: CampaignSettings,
    /// The trials, each once.
    pub trials: Vec<TrialRecord>,
}

/// Reads one campaign directory: its settings (`Err` if missing) and trials.
fn read_one(dir: &Path) -> Result<Campaign> {
    let settings = CampaignSettings::read(dir)?.ok_or_else(|| {
        TaskError::file(
            &settings_path(dir),
            "missing: this is not a campaign directory, or one written by an older version",
        )
    })?;
    let trials = read_trials(&trials_path(dir))?;
    check_trials(&settings, &trials_path(dir), &trials, true)?;
    Ok(Campaign { settings, trials })
}

/// Reads the campaign in `dirs`: one directory as it is (a campaign still running, or one
/// shard, may lack trials), or several joined into one. Joining checks that their settings
/// agree but for the shard, that no trial is in two of them and that every one of the
/// campaign's trials is in one, and refuses otherwise, naming the directory and the trial.
pub fn read_campaign(dirs: &[PathBuf]) -> Result<Campaign> {
    let [first, rest @ ..] = dirs else {
        return Err(TaskError::Invalid {
            name: "campaign directories",
            reason: "none given".into(),
        });
    };
    let mut joined = read_one(first)?;
    if rest.is_empty() {
        return Ok(joined);
    }
    let mut owner: BTreeMap<usize, &Path> = joined
        .trials
        .iter()
        .map(|t| (t.trial, first.as_path()))
        .collect();
    for dir in rest {
        let next = read_one(dir)?;
        let unsharded = |s: &CampaignSettings| CampaignSettings {
            shard: None,
            ..s.clone()
        };
        if next.settings.trials != joined.settings.trials {
            return Err(TaskError::file(
                &settings_path(dir),
                format!(
                    "ran {} trials, but {} ran {}: these are not shards of one campaign",
                    next.settings.trials,
                    first.display(),
                    joined.settings.trials
                ),
            ));
        }
        if let Some((name, was, now)) =
            unsharded(&next.settings).first_difference(&unsharded(&joined.settings))
        {
            return Err(TaskError::file(
                &settings_path(dir),
                format!(
                    "ran with {name} = {now}, but {} ran with {name} = {was}: these are not shards of one campaign",
                    first.display()
                ),
            ));
        }
        for t in &next.trials {
            if let Some(other) = owner.insert(t.trial, dir) {
                return Err(TaskError::file(
                    &trials_path(dir),
                    format!(
                        "trial {} is also in {}: each trial must be in one directory",
                        t.trial,
                        other.display()
                    ),
                ));
            }
        }
        joined.trials.extend(next.trials);
    }
    let total = joined.settings.trials;
    if let Some(gap) = (0..total).find(|i| !owner.contains_key(i)) {
        let shard = joined.settings.shard.map_or_else(String::new, |s| {
            format!(" (shard {}/{}'s)", gap % s.count, s.count)
        });
        return Err(TaskError::Invalid {
            name: "campaign directories",
            reason: format!(
                "trial {gap}{shard} of {total} is in none of {}: a shard is missing or unfinished",
                dirs.iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
        });
    }
    if let Some((&extra, dir)) = owner.range(total..).next() {
        return Err(TaskError::file(
            &trials_path(dir),
            format!("trial {extra} is past the campaign's {total} trials"),
        ));
    }
    joined.trials.sort_by_key(|t| t.trial);
    joined.settings.shard = None;
    Ok(joined)
}
