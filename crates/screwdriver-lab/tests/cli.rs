//! The command line refuses what would run nothing or wrong trials, before running any.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::process::Command;

fn screwdriver(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_screwdriver"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A one-trial baseline campaign, on one thread.
const ONE_TRIAL: [&str; 7] = [
    "experiment",
    "--methods",
    "baseline",
    "--trials",
    "1",
    "--jobs",
    "1",
];

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("screwdriver-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn compare_refuses_no_trials_and_seeds_that_wrap() {
    let (code, err) = screwdriver(&["compare", "--trials", "0"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--trials"), "{err}");
    let (code, err) = screwdriver(&["compare", "--seed", "18446744073709551615", "--trials", "2"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("largest seed"), "{err}");
}

#[test]
fn experiment_refuses_seeds_that_wrap_and_bad_shards_and_writes_nothing() {
    let out = temp_dir("wrap");
    let out_arg = out.to_str().unwrap();
    let max = u64::MAX.to_string();
    for args in [
        &["--seed", &max, "--trials", "2"][..],
        &["--trials", "0"][..],
        &["--shard", "2/2"][..],
    ] {
        let mut all = vec!["experiment", "--out", out_arg];
        all.extend_from_slice(args);
        let (code, err) = screwdriver(&all);
        assert_ne!(code, Some(0), "{args:?}");
        assert!(
            err.contains("seed") || err.contains("trial") || err.contains("--shard"),
            "{args:?}: {err}"
        );
        assert!(!out.join("trials.jsonl").exists(), "{args:?}");
    }
}

#[test]
fn report_refuses_an_empty_campaign_and_a_join_without_out() {
    let dir = temp_dir("empty");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, err) = screwdriver(&["report", dir.to_str().unwrap()]);
    assert_ne!(code, Some(0));
    assert!(err.contains("campaign.json"), "{err}");
    let (code, err) = screwdriver(&["report", "a", "b"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--out"), "{err}");
}

#[test]
fn an_unknown_engine_is_refused_naming_the_engines() {
    for command in ["run", "compare", "experiment", "demos"] {
        let (code, err) = screwdriver(&[command, "--engine", "bullet"]);
        assert_ne!(code, Some(0), "{command}");
        assert!(
            err.contains("bullet") && err.contains("rapier, mujoco"),
            "{command}: {err}"
        );
    }
}

/// In a build without the `mujoco` feature, `--engine mujoco` says how to build with it.
#[cfg(not(feature = "mujoco"))]
#[test]
fn mujoco_in_a_build_without_it_says_how_to_build_with_it() {
    for command in ["run", "compare", "experiment", "demos"] {
        let (code, err) = screwdriver(&[command, "--engine", "mujoco", "--seed", "0"]);
        assert_ne!(code, Some(0), "{command}");
        assert!(
            err.contains("--features mujoco") && err.contains("fetch_mujoco.sh"),
            "{command}: {err}"
        );
    }
}

/// With MuJoCo built in, a campaign runs on it, records the engine, and a resume on rapier
/// is refused.
#[cfg(feature = "mujoco")]
#[test]
fn a_campaign_on_mujoco_records_its_engine() {
    let dir = temp_dir("mujoco");
    let out = dir.to_str().unwrap();
    let args = ONE_TRIAL;
    let (code, err) = screwdriver(&[&args[..], &["--engine", "mujoco", "--out", out]].concat());
    assert_eq!(code, Some(0), "{err}");
    let settings = std::fs::read_to_string(dir.join("campaign.json")).unwrap();
    assert!(settings.contains("\"engine\": \"mujoco\""), "{settings}");
    let (code, err) = screwdriver(&[&args[..], &["--resume", "--out", out]].concat());
    assert_ne!(code, Some(0));
    assert!(
        err.contains("engine = \"mujoco\"") && err.contains("asks for \"rapier\""),
        "{err}"
    );
}

#[test]
fn an_unknown_task_is_refused_naming_the_tasks() {
    for command in ["run", "compare", "experiment", "demos", "train"] {
        let (code, err) = screwdriver(&[command, "--task", "half-turn"]);
        assert_ne!(code, Some(0), "{command}");
        assert!(
            err.contains("half-turn") && err.contains("turn, quarter-turn, quarter-turn-2"),
            "{command}: {err}"
        );
    }
}

#[test]
fn bad_replanning_flags_are_refused_naming_them() {
    for command in ["run", "compare", "experiment"] {
        let (code, err) = screwdriver(&[command, "--replan", "always"]);
        assert_ne!(code, Some(0), "{command}");
        assert!(err.contains("once, every-step"), "{command}: {err}");
        for strength in ["0", "1.5", "nan", "half"] {
            let (code, err) = screwdriver(&[command, "--warm-strength", strength]);
            assert_ne!(code, Some(0), "{command} {strength}");
            assert!(
                err.contains("--warm-strength"),
                "{command} {strength}: {err}"
            );
        }
    }
}

#[test]
fn a_replanned_campaign_records_it_and_refuses_a_resume_planning_once() {
    let dir = temp_dir("replan");
    let out = dir.to_str().unwrap();
    let args = ONE_TRIAL;
    let replan = ["--replan", "every-step", "--warm-strength", "0.25"];
    let (code, err) = screwdriver(&[&args[..], &replan[..], &["--out", out]].concat());
    assert_eq!(code, Some(0), "{err}");
    let settings = std::fs::read_to_string(dir.join("campaign.json")).unwrap();
    assert!(
        settings.contains("\"replan\": \"every-step\"")
            && settings.contains("\"warm_strength\": 0.25"),
        "{settings}"
    );
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("replanned every step (warm start at 0.25)"),
        "{summary}"
    );
    let (code, err) = screwdriver(&[&args[..], &["--resume", "--out", out]].concat());
    assert_ne!(code, Some(0));
    assert!(err.contains("loop_config.replan"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_ds_rate_outside_1_to_500_hz_is_refused() {
    for command in ["run", "compare", "experiment"] {
        for rate in ["0", "501", "nan", "fast"] {
            let (code, err) = screwdriver(&[command, "--ds-rate-hz", rate]);
            assert_ne!(code, Some(0), "{command} {rate}");
            assert!(err.contains("--ds-rate-hz"), "{command} {rate}: {err}");
        }
    }
}
