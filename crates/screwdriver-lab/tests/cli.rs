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

#[test]
fn an_assets_directory_without_the_urdfs_is_refused_naming_the_file() {
    let empty = temp_dir("no-urdfs");
    std::fs::create_dir_all(&empty).unwrap();
    for command in ["run", "compare", "demos"] {
        let (code, err) = screwdriver(&[command, "--assets", empty.to_str().unwrap()]);
        assert_ne!(code, Some(0), "{command}");
        assert!(
            err.contains("allegro_right.urdf") && err.contains("missing"),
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

/// The command's output and error text, and whether it took less than `secs` (work refused
/// before it starts takes no episode).
fn refused_quickly(args: &[&str], secs: f64) -> String {
    let start = std::time::Instant::now();
    let (code, err) = screwdriver(args);
    assert_ne!(code, Some(0), "{args:?} ran: {err}");
    assert!(
        start.elapsed().as_secs_f64() < secs,
        "{args:?} took {:.1} s before refusing",
        start.elapsed().as_secs_f64()
    );
    err
}

#[test]
fn demos_refuse_seeds_that_wrap_and_a_directory_as_out_before_any_episode() {
    let err = refused_quickly(
        &[
            "demos",
            "--episodes",
            "2",
            "--seed",
            "18446744073709551615",
            "--out",
            "/tmp/never.json",
        ],
        20.0,
    );
    assert!(err.contains("largest seed"), "{err}");
    let dir = temp_dir("demos-out");
    std::fs::create_dir_all(&dir).unwrap();
    let err = refused_quickly(
        &["demos", "--episodes", "50", "--out", dir.to_str().unwrap()],
        20.0,
    );
    assert!(
        err.contains("--out") && err.contains("is a directory"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn train_refuses_an_existing_file_as_out_and_the_shipped_model_unless_named() {
    let dir = temp_dir("train-out");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"not a model directory").unwrap();
    let missing = dir.join("no-demos.json");
    let err = refused_quickly(
        &[
            "train",
            "--demos",
            missing.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
        ],
        20.0,
    );
    assert!(err.contains("not a directory"), "{err}");
    assert_eq!(std::fs::read(&file).unwrap(), b"not a model directory");
    // Without --out, train would write into the shipped model's directory: refused.
    let err = refused_quickly(&["train", "--demos", missing.to_str().unwrap()], 20.0);
    assert!(
        err.contains("shipped model") && err.contains("--out"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_trial_count_past_what_a_campaign_records_is_refused_before_campaign_json() {
    let out = temp_dir("huge");
    let err = refused_quickly(
        &[
            "experiment",
            "--methods",
            "baseline",
            "--trials",
            "1000000000000",
            "--out",
            out.to_str().unwrap(),
        ],
        20.0,
    );
    assert!(err.contains("trials") && err.contains("1000000"), "{err}");
    assert!(!out.join("campaign.json").exists());
}

#[test]
fn a_method_twice_too_many_ddim_steps_and_a_press_depth_past_the_object_are_refused() {
    let out = temp_dir("silent");
    let out_arg = out.to_str().unwrap();
    let err = refused_quickly(
        &[
            "experiment",
            "--methods",
            "baseline,baseline",
            "--out",
            out_arg,
        ],
        20.0,
    );
    assert!(err.contains("baseline is given twice"), "{err}");
    let err = refused_quickly(
        &["compare", "--ddim-steps", "100000", "--trials", "1"],
        20.0,
    );
    assert!(
        err.contains("DDIM over 100000 steps") && err.contains("1 to 256"),
        "{err}"
    );
    for depth in ["1e300", "30"] {
        let err = refused_quickly(
            &[
                "experiment",
                "--methods",
                "baseline,projection",
                "--trials",
                "1",
                "--press-depth-mm",
                depth,
                "--out",
                out_arg,
            ],
            20.0,
        );
        assert!(
            err.contains("projection") && err.contains("pressing depth must be in [0,"),
            "{depth}: {err}"
        );
    }
    assert!(!out.join("trials.jsonl").exists());
}

#[test]
fn output_paths_of_run_are_checked_before_any_episode() {
    let dir = temp_dir("run-out");
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.to_str().unwrap();
    for flag in ["--json", "--video", "--plot"] {
        let err = refused_quickly(&["run", "--method", "baseline", flag, d], 20.0);
        assert!(
            err.contains(flag) && err.contains("is a directory"),
            "{flag}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `run --json` onto a device writes into it and leaves it a device; through a link, it
/// writes the link's target.
#[test]
fn run_json_writes_through_a_link_and_into_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let (code, err) = screwdriver(&[
        "run",
        "--method",
        "expert",
        "--json",
        "/dev/null",
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    let dir = temp_dir("run-link");
    std::fs::create_dir_all(dir.join("real")).unwrap();
    let link = dir.join("ep.json");
    std::os::unix::fs::symlink("real/ep.json", &link).unwrap();
    let (code, err) = screwdriver(&[
        "run",
        "--method",
        "expert",
        "--json",
        link.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(dir.join("real/ep.json")).unwrap();
    assert!(text.contains("\"method\": \"expert\""), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A report checks every trial against campaign.json: another campaign's trial (its seed not
/// this campaign's), or a trial past the campaign's count, is refused naming it.
#[test]
fn a_report_refuses_trials_that_campaign_json_does_not_describe() {
    let dir = temp_dir("report-check");
    let out = dir.to_str().unwrap();
    let (code, err) = screwdriver(&[&ONE_TRIAL[..], &["--out", out]].concat());
    assert_eq!(code, Some(0), "{err}");
    let path = dir.join("trials.jsonl");
    let line = std::fs::read_to_string(&path).unwrap();
    let mut trial: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    trial["seed"] = serde_json::json!(8);
    std::fs::write(&path, format!("{trial}\n")).unwrap();
    let (code, err) = screwdriver(&["report", out]);
    assert_ne!(code, Some(0));
    assert!(
        err.contains("trial 0") && err.contains("another campaign"),
        "{err}"
    );
    std::fs::write(&path, &line).unwrap();
    let mut extra: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    extra["trial"] = serde_json::json!(99);
    extra["seed"] = serde_json::json!(99);
    extra["noise_seed"] = serde_json::json!(1_000_099);
    std::fs::write(&path, format!("{line}{extra}\n")).unwrap();
    let (code, err) = screwdriver(&["report", out]);
    assert_ne!(code, Some(0));
    assert!(
        err.contains("trial 99") && err.contains("past the campaign's 1 trials"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// clap's conventions: `--version` prints the version and exits 0; a mistyped subcommand or
/// flag gets a suggestion; an unknown method is a usage error (exit 2) listing the methods.
#[test]
fn version_typos_and_a_wrong_method_follow_claps_conventions() {
    let out = Command::new(env!("CARGO_BIN_EXE_screwdriver"))
        .arg("--version")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let version = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        version.trim(),
        format!("screwdriver {}", env!("CARGO_PKG_VERSION"))
    );
    let (code, err) = screwdriver(&["experimnt"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("similar subcommand") && err.contains("'experiment'"),
        "{err}"
    );
    let (code, err) = screwdriver(&["run", "--sed", "3"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("similar argument") && err.contains("'--seed'"),
        "{err}"
    );
    let (code, err) = screwdriver(&["run", "--method", "lpds"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("invalid value 'lpds'") && err.contains("lp-ds"),
        "{err}"
    );
}
