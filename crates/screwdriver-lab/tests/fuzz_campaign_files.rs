//! Property-based fuzzing of a campaign's files, with a fixed number of cases: `campaign.json`
//! and `trials.jsonl` mutated never panic their readers; settings written then read are the
//! same; trials appended then read are the same; `trials.jsonl` cut at any byte reads as a
//! prefix of its trials (a cut line dropped) or is an error, never other trials. Found cases
//! are kept in `proptest-regressions/fuzz_campaign_files.txt`.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use proptest::prelude::*;
use screwdriver::{EpisodeRecord, LoopConfig, StageMs, StepRecord, Task};
use screwdriver_lab::{read_trials, CampaignSettings, Shard, TrialRecord, CAMPAIGN_FORMAT_VERSION};

fn step(i: usize, yaw: f64) -> StepRecord {
    StepRecord {
        step: i,
        truth_rpy: [0.01, -0.02, yaw],
        estimate_rpy: [0.0, 0.0, yaw + 0.01],
        yaw_error: 0.01,
        yaw_change: -0.1,
        contacts_held: [true, i.is_multiple_of(2), true],
        normal_forces: [4.0, 3.5, 5.0],
        dropped: false,
        handle_top_offset: 0.001,
        hand_q: vec![0.1; 12],
        lp_eta: Some(0.5),
        projection: None,
        fitness: 0.9,
        ms: StageMs::default(),
        stage: 0,
        mode: screwdriver::ContactMode::TURN,
        landing_error_m: None,
        world_status: None,
    }
}

fn trial() -> impl Strategy<Value = TrialRecord> {
    (0usize..1000, 0usize..4, -1.0..1.0f64, any::<bool>()).prop_map(
        |(trial, steps, yaw, failed)| {
            let seed = 100 + trial as u64;
            TrialRecord {
                trial,
                seed,
                noise_seed: seed + 1_000_000,
                episodes: vec![EpisodeRecord {
                    method: "baseline".into(),
                    seed,
                    noise_seed: seed + 1_000_000,
                    steps: (0..steps).map(|i| step(i, yaw)).collect(),
                    final_yaw_change: -0.1 * steps as f64,
                    dropped: false,
                    plan: Some((3, 0.25)),
                    final_tilt: 0.01,
                }],
                failures: if failed {
                    vec![("both".into(), "world failed".into())]
                } else {
                    vec![]
                },
            }
        },
    )
}

fn settings() -> impl Strategy<Value = CampaignSettings> {
    (
        1usize..500,
        any::<u64>(),
        proptest::option::of(0usize..3),
        0.001..0.01f64,
        any::<bool>(),
    )
        .prop_map(|(trials, seed, shard, depth, quarter)| CampaignSettings {
            version: CAMPAIGN_FORMAT_VERSION,
            methods: vec!["baseline".into(), "lp-ds".into()],
            method_settings: Default::default(),
            trials,
            seed,
            shard: shard.map(|index| Shard { index, count: 3 }),
            engine: screwdriver::Engine::Rapier,
            loop_config: LoopConfig {
                press_depth_m: depth,
                task: if quarter {
                    Task::QuarterTurn
                } else {
                    Task::Turn
                },
                ..LoopConfig::default()
            },
            planner: serde_json::json!({"config": {"candidates": 16}, "model": "sha256 0"}),
        })
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("campaign-fuzz-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mutate(mut bytes: Vec<u8>, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    for &(at, byte, kind) in edits {
        let at = at % (bytes.len() + 1);
        match kind {
            0 if at < bytes.len() => bytes[at] = byte,
            1 => bytes.insert(at, byte),
            _ if at < bytes.len() => {
                bytes.remove(at);
            }
            _ => {}
        }
    }
    bytes
}

/// `trials` as `trials.jsonl` lines.
fn jsonl(trials: &[TrialRecord]) -> String {
    trials
        .iter()
        .map(|t| serde_json::to_string(t).unwrap() + "\n")
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn settings_written_then_read_are_the_same(s in settings()) {
        let d = dir("settings");
        s.write(&d).unwrap();
        prop_assert_eq!(CampaignSettings::read(&d).unwrap(), Some(s));
    }

    #[test]
    fn mutated_settings_never_panic(s in settings(), edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6)) {
        let d = dir("settings-mutated");
        s.write(&d).unwrap();
        let path = d.join("campaign.json");
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, mutate(bytes, &edits)).unwrap();
        let _ = CampaignSettings::read(&d);
    }

    #[test]
    fn trials_read_back_and_a_cut_file_is_a_prefix_or_an_error(
        mut trials in proptest::collection::vec(trial(), 1..4),
    ) {
        trials.sort_by_key(|t| t.trial);
        trials.dedup_by_key(|t| t.trial);
        let path = dir("trials").join("trials.jsonl");
        let text = jsonl(&trials);
        std::fs::write(&path, &text).unwrap();
        prop_assert_eq!(read_trials(&path).unwrap(), trials.clone());
        for cut in (0..text.len()).step_by(11) {
            std::fs::write(&path, &text.as_bytes()[..cut]).unwrap();
            if let Ok(read) = read_trials(&path) {
                prop_assert!(read.len() <= trials.len(), "cut at {}", cut);
                prop_assert_eq!(&read[..], &trials[..read.len()], "cut at {}", cut);
            }
        }
    }

    #[test]
    fn mutated_trials_never_panic(
        trials in proptest::collection::vec(trial(), 1..3),
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6),
    ) {
        let path = dir("trials-mutated").join("trials.jsonl");
        std::fs::write(&path, mutate(jsonl(&trials).into_bytes(), &edits)).unwrap();
        let _ = read_trials(&path);
    }
}
