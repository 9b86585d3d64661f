#![allow(clippy::expect_used, clippy::unwrap_used)]

use screwdriver::methods::built_in_named;
use screwdriver::{
    task_model_dir, ClosedLoop, DiffusionPlanner, LoopConfig, Method, PlannerConfig, Seeds, Task,
    TaskAssets,
};
use screwdriver_lab::{
    read_campaign, read_trials, run_campaign, settings_path, summarise, trials_path, write_figures,
    CampaignConfig, Shard,
};

/// The shipped assets and model.
fn fixtures() -> (TaskAssets, DiffusionPlanner) {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default()).unwrap();
    (assets, planner)
}

/// The shipped model of the paper's turn.
fn default_model_dir() -> std::path::PathBuf {
    task_model_dir(Task::Turn)
}

/// The built-in methods named.
fn methods(names: &[&str]) -> Vec<Method> {
    names.iter().map(|n| built_in_named(n).unwrap()).collect()
}

/// Episodes of one step: a campaign test needs records, not turns.
fn one_step() -> LoopConfig {
    LoopConfig {
        steps: 1,
        ..LoopConfig::default()
    }
}

#[test]
fn a_campaign_appends_each_trial_resumes_without_redoing_and_reports() {
    let (assets, planner) = fixtures();
    let closed_loop = ClosedLoop::new(&assets, &planner, one_step());
    let dir = std::env::temp_dir().join(format!("screwdriver-campaign-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut config = CampaignConfig {
        methods: methods(&["baseline", "projection"]),
        trials: 2,
        seed: 40,
        jobs: 2,
        out: dir.clone(),
        resume: false,
        shard: None,
    };
    let first = run_campaign(&closed_loop, &config, &|_, _, _| {}).unwrap();
    assert_eq!(
        first.iter().map(|t| t.trial).collect::<Vec<_>>(),
        vec![0, 1]
    );
    for t in &first {
        assert_eq!(t.seed, 40 + t.trial as u64);
        assert_eq!(t.episodes.len(), 2, "{:?}", t.failures);
        assert_eq!(t.episodes[0].method, "baseline");
        assert_eq!(t.episodes[1].method, "projection");
    }
    // Without --resume an existing campaign is not overwritten.
    let err = run_campaign(&closed_loop, &config, &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("trials.jsonl") && err.contains("--resume"),
        "{err}"
    );
    // An interruption that cut the last line: that trial alone is run again.
    let path = trials_path(&dir);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let kept = lines[0].to_string();
    let kept_trial: screwdriver_lab::TrialRecord = serde_json::from_str(&kept).unwrap();
    let cut_trial: screwdriver_lab::TrialRecord = serde_json::from_str(lines[1]).unwrap();
    std::fs::write(
        &path,
        format!("{kept}\n{}", &lines[1][..lines[1].len() / 2]),
    )
    .unwrap();
    assert_eq!(read_trials(&path).unwrap().len(), 1);
    config.resume = true;
    config.trials = 3;
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let all = run_campaign(&closed_loop, &config, &|_, _, _| {
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(ran.into_inner(), 2, "the cut trial and the new third one");
    assert_eq!(
        all.iter().map(|t| t.trial).collect::<Vec<_>>(),
        vec![0, 1, 2]
    );
    let reread = read_trials(&path).unwrap();
    assert_eq!(reread, all);
    let again = |trial: usize| reread.iter().find(|t| t.trial == trial).unwrap().clone();
    assert_eq!(
        serde_json::to_string(&again(kept_trial.trial)).unwrap(),
        kept,
        "the whole trial kept as written"
    );
    // The cut trial, run again, gives the same record as the first time (reproducible).
    let strip = |mut t: screwdriver_lab::TrialRecord| {
        for e in &mut t.episodes {
            for s in &mut e.steps {
                s.ms = Default::default();
            }
        }
        t
    };
    assert_eq!(strip(again(cut_trial.trial)), strip(cut_trial));
    // A kill between a trial's JSON and its newline: the whole trial is kept, not run again,
    // and the resume ends its line before appending.
    let whole = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, whole.trim_end_matches('\n')).unwrap();
    assert_eq!(read_trials(&path).unwrap().len(), 3);
    let kept_all = run_campaign(&closed_loop, &config, &|_, _, _| {
        panic!("all trials are done")
    });
    assert_eq!(kept_all.unwrap(), all);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
    // A second campaign in the same directory while one runs is refused (the lock is held).
    let lock = std::fs::File::open(dir.join("campaign.lock")).unwrap();
    lock.try_lock().unwrap();
    let err = run_campaign(&closed_loop, &config, &|_, _, _| panic!("no trial may run"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("another campaign is running"), "{err}");
    drop(lock);
    // A resume with other settings is refused before any trial runs, and the file is kept.
    let before = std::fs::read_to_string(&path).unwrap();
    let refused = |loop_: &ClosedLoop<'_>, c: &CampaignConfig| {
        let err = run_campaign(loop_, c, &|_, _, _| panic!("no trial may run"))
            .unwrap_err()
            .to_string();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), before);
        err
    };
    let recorded: screwdriver_lab::CampaignSettings =
        serde_json::from_str(&std::fs::read_to_string(settings_path(&dir)).unwrap()).unwrap();
    assert_eq!(recorded.seed, 40);
    assert_eq!(recorded.methods, ["baseline", "projection"]);
    assert_eq!(
        recorded.describe(),
        "task turn, engine rapier, seed 40, 1 steps of 1 s per turn, execution planned, press depth 4 mm, upright press depth 4 mm"
    );
    assert_eq!(recorded.loop_config.task, Task::Turn);
    assert_eq!(
        &recorded.loop_config,
        closed_loop.config(),
        "embedded whole"
    );
    assert_eq!(recorded.engine, screwdriver::Engine::Rapier);
    // A campaign resumed on another engine is refused, naming both (the settings are
    // checked before any world is made, so this holds in a build without MuJoCo too).
    let mut on_mujoco = assets.clone();
    on_mujoco.engine = screwdriver::Engine::Mujoco;
    let mujoco_loop = ClosedLoop::new(&on_mujoco, &planner, closed_loop.config().clone());
    let err = refused(&mujoco_loop, &config);
    assert!(
        err.contains("engine = \"rapier\"") && err.contains("asks for \"mujoco\""),
        "{err}"
    );
    let other_seed = CampaignConfig {
        seed: 41,
        ..config.clone()
    };
    let err = refused(&closed_loop, &other_seed);
    assert!(
        err.contains("campaign.json") && err.contains("seed = 40"),
        "{err}"
    );
    let other_methods = CampaignConfig {
        methods: methods(&["baseline", "lp-ds"]),
        ..config.clone()
    };
    let err = refused(&closed_loop, &other_methods);
    assert!(err.contains("methods[1] = \"projection\""), "{err}");
    let one_step = |loop_config: LoopConfig| {
        ClosedLoop::new(
            &assets,
            &planner,
            LoopConfig {
                steps: 1,
                ..loop_config
            },
        )
    };
    let deeper = one_step(LoopConfig {
        press_depth_m: 0.006,
        ..LoopConfig::default()
    });
    let err = refused(&deeper, &config);
    assert!(
        err.contains("loop_config.press_depth_m = 0.004") && err.contains("asks for 0.006"),
        "{err}"
    );
    let deeper_upright = one_step(LoopConfig {
        upright_press_depth_m: Some(0.018),
        ..LoopConfig::default()
    });
    let err = refused(&deeper_upright, &config);
    assert!(
        err.contains("loop_config.upright_press_depth_m = null"),
        "{err}"
    );
    // A campaign resumed with another task is refused, naming both.
    let quarter = one_step(LoopConfig {
        task: Task::QuarterTurn,
        ..LoopConfig::default()
    });
    let err = refused(&quarter, &config);
    assert!(
        err.contains("loop_config.task = \"turn\"") && err.contains("asks for \"quarter-turn\""),
        "{err}"
    );
    // The planner and every loop setting are recorded too: another candidate count, or an
    // LP + DS setting the command line does not reach, is refused as well.
    assert_eq!(recorded.planner["config"]["candidates"], 16);
    assert!(
        recorded.planner["model"]
            .as_str()
            .is_some_and(|m| m.contains("sha256")),
        "{:?}",
        recorded.planner
    );
    let eight = DiffusionPlanner::load(
        &default_model_dir(),
        PlannerConfig {
            candidates: 8,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let fewer = ClosedLoop::new(
        &assets,
        &eight,
        LoopConfig {
            steps: 1,
            ..LoopConfig::default()
        },
    );
    let err = refused(&fewer, &config);
    assert!(
        err.contains("planner.config.candidates = 16") && err.contains("asks for 8"),
        "{err}"
    );
    let mut lp_ds = LoopConfig::default().lp_ds;
    lp_ds.contact_gap_m *= 2.0;
    let other_lp_ds = one_step(LoopConfig {
        lp_ds,
        ..LoopConfig::default()
    });
    let err = refused(&other_lp_ds, &config);
    assert!(err.contains("loop_config.lp_ds.contact_gap_m"), "{err}");
    // An older settings file (before every setting was recorded) is refused with a clear
    // error, and nothing runs.
    let mut older: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(settings_path(&dir)).unwrap()).unwrap();
    older.as_object_mut().unwrap().remove("version");
    std::fs::write(settings_path(&dir), older.to_string()).unwrap();
    let err = refused(&closed_loop, &config);
    assert!(
        err.contains("campaign.json") && err.contains("format version none"),
        "{err}"
    );
    // A settings file that is not one is an error naming it, and nothing runs.
    std::fs::write(settings_path(&dir), "not json").unwrap();
    let err = refused(&closed_loop, &config);
    assert!(
        err.contains("campaign.json") && err.contains("not a campaign settings file"),
        "{err}"
    );
    assert_eq!(
        screwdriver_lab::CampaignSettings::read(&dir)
            .unwrap_err()
            .to_string(),
        err
    );
    // With campaign.json deleted, the trials' settings are unknown: a resume is refused, even
    // with the same settings, and no settings file is written in its place.
    std::fs::remove_file(settings_path(&dir)).unwrap();
    for c in [&config, &other_seed, &other_methods] {
        let err = refused(&closed_loop, c);
        assert!(
            err.contains("campaign.json") && err.contains("missing"),
            "{err}"
        );
        assert!(!settings_path(&dir).exists());
    }
    recorded.write(&dir).unwrap();
    let resumed = run_campaign(&closed_loop, &config, &|_, _, _| {
        panic!("all trials are done")
    });
    assert_eq!(resumed.unwrap().len(), 3);
    // The report: a row per method, the baseline's improvement 0, figures written.
    let methods = vec!["baseline".to_string(), "projection".to_string()];
    let summary = summarise(&all, &methods).unwrap();
    assert_eq!(summary.trials, 3);
    assert_eq!(summary.methods.len(), 2);
    assert_eq!(summary.methods[0].improvement, 0.0);
    assert!(summary.markdown().contains("| projection |"));
    let (lo, hi) = summary.methods[1].improvement_ci95;
    assert!(lo <= summary.methods[1].improvement && summary.methods[1].improvement <= hi);
    // The improvement's interval is paired: a method that turns exactly 0.1 rad more than the
    // baseline in every trial has the interval (0.1, 0.1), however much the trials differ.
    let mut shifted = all.clone();
    for t in &mut shifted {
        let base = t.episodes[0].final_yaw_change;
        t.episodes[1].final_yaw_change = base - 0.1;
    }
    let paired = &summarise(&shifted, &methods).unwrap().methods[1];
    assert!((paired.improvement - 0.1).abs() < 1e-12);
    let (lo, hi) = paired.improvement_ci95;
    assert!(
        (lo - 0.1).abs() < 1e-12 && (hi - 0.1).abs() < 1e-12,
        "{lo} {hi}"
    );
    assert!(paired.turned_ci95.1 - paired.turned_ci95.0 > 1e-3);
    // The grip: the settled grasp presses (the demonstrations' grip is 8 N per fingertip).
    for m in &summary.methods {
        assert!(
            m.grip_n > 1.0 && m.grip_n < 40.0 && m.grip_p95_n >= m.grip_n,
            "{}: {} {}",
            m.method,
            m.grip_n,
            m.grip_p95_n
        );
    }
    let figures = write_figures(&all, &methods, &dir).unwrap();
    assert!(figures
        .iter()
        .any(|f| f.ends_with("fig9_10_projection.png")));
    for f in &figures {
        assert!(
            std::fs::metadata(f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
    // One trial's episodes as `run --plot` draws them; no episode is an error.
    let plot = dir.join("episode.png");
    screwdriver_lab::episode_figure(&all[0].episodes, &plot).unwrap();
    assert!(std::fs::metadata(&plot).unwrap().len() > 1000);
    // The failure figure is the staged tasks': nothing is written for the one-stage turn.
    let failures = dir.join("failures.png");
    assert!(!screwdriver_lab::failures_figure(&all, &methods, &failures).unwrap());
    assert!(!failures.exists());
    let err = screwdriver_lab::episode_figure(&[], &plot).unwrap_err();
    assert!(err.to_string().contains("no episode"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bootstrap_interval_brackets_the_mean_and_is_reproducible() {
    let values: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.1).collect();
    let (lo, hi) = screwdriver_lab::bootstrap_ci95(&values, 1);
    let mean = values.iter().sum::<f64>() / 50.0;
    assert!(lo < mean && mean < hi && hi - lo < 1.0, "{lo} {mean} {hi}");
    assert_eq!(screwdriver_lab::bootstrap_ci95(&values, 1), (lo, hi));
}

#[test]
fn shards_joined_equal_the_whole_campaign_and_bad_joins_are_refused() {
    let (assets, planner) = fixtures();
    let closed_loop = ClosedLoop::new(&assets, &planner, one_step());
    let root = std::env::temp_dir().join(format!("screwdriver-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let run = |name: &str, shard: Option<&str>, seed: u64| {
        let config = CampaignConfig {
            methods: methods(&["baseline", "expert"]),
            trials: 3,
            seed,
            jobs: 2,
            out: root.join(name),
            resume: false,
            shard: shard.map(|s| s.parse::<Shard>().unwrap()),
        };
        run_campaign(&closed_loop, &config, &|_, _, _| {}).unwrap();
        root.join(name)
    };
    let whole = run("whole", None, 60);
    let (s0, s1) = (run("s0", Some("0/2"), 60), run("s1", Some("1/2"), 60));
    let trial_ids = |dir: &std::path::Path| -> Vec<usize> {
        read_trials(&trials_path(dir))
            .unwrap()
            .iter()
            .map(|t| t.trial)
            .collect()
    };
    assert_eq!(trial_ids(&s0), vec![0, 2]);
    assert_eq!(trial_ids(&s1), vec![1]);
    let unsharded = read_campaign(std::slice::from_ref(&whole)).unwrap();
    let joined = read_campaign(&[s1.clone(), s0.clone()]).unwrap();
    assert_eq!(joined.settings, unsharded.settings);
    let strip = |c: &screwdriver_lab::Campaign| {
        c.trials
            .iter()
            .map(|t| t.without_timings())
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&joined), strip(&unsharded));
    let names = vec!["baseline".to_string(), "expert".to_string()];
    assert_eq!(
        summarise(&strip(&joined), &names).unwrap(),
        summarise(&strip(&unsharded), &names).unwrap()
    );
    // One shard alone reads (a partial campaign), but does not join as a whole one.
    assert_eq!(
        read_campaign(std::slice::from_ref(&s0))
            .unwrap()
            .trials
            .len(),
        2
    );
    let err = read_campaign(&[s0.clone(), whole.clone()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("also in") && err.contains("trial 0"), "{err}");
    let s0_again = root.join("s0_again");
    std::fs::create_dir_all(&s0_again).unwrap();
    for f in ["trials.jsonl", "campaign.json"] {
        std::fs::copy(s0.join(f), s0_again.join(f)).unwrap();
    }
    let err = read_campaign(&[s0.clone(), s0_again])
        .unwrap_err()
        .to_string();
    assert!(err.contains("trial 0 is also in"), "{err}");
    let other = run("other_seed", Some("1/2"), 61);
    let err = read_campaign(&[s0.clone(), other]).unwrap_err().to_string();
    assert!(
        err.contains("other_seed") && err.contains("seed = 61") && err.contains("seed = 60"),
        "{err}"
    );
    // A shard whose last trial is missing (killed in flight) leaves a gap that is named.
    let text = std::fs::read_to_string(trials_path(&s0)).unwrap();
    let first_line = text.lines().find(|l| l.contains("\"trial\":0")).unwrap();
    std::fs::write(trials_path(&s0), format!("{first_line}\n")).unwrap();
    let err = read_campaign(&[s0, s1]).unwrap_err().to_string();
    assert!(
        err.contains("trial 2 (shard 0/2's) of 3 is in none"),
        "{err}"
    );
    assert!(read_campaign(&[]).is_err());
    // Bad shards are refused by name.
    for bad in ["2/2", "0/0", "1", "a/2"] {
        let err = bad.parse::<Shard>().unwrap_err().to_string();
        assert!(err.contains("--shard"), "{bad}: {err}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn nothing_to_summarise_is_an_error_and_failures_are_listed() {
    assert!(summarise(&[], &["baseline".to_string()]).is_err());
    let failed = screwdriver_lab::TrialRecord {
        trial: 4,
        seed: 4,
        noise_seed: 1_000_004,
        episodes: Vec::new(),
        failures: vec![
            ("baseline".into(), "perception: no points".into()),
            ("lp-ds".into(), "grasp-lp: not optimal".into()),
        ],
    };
    let names = vec!["baseline".to_string(), "lp-ds".to_string()];
    let summary = summarise(std::slice::from_ref(&failed), &names).unwrap();
    let md = summary.markdown();
    assert!(md.contains("2 episodes failed"), "{md}");
    assert!(
        md.contains("- trial 4, lp-ds: grasp-lp: not optimal"),
        "{md}"
    );
    assert!(md.contains("| baseline | - | - | - | - |"), "{md}");
    assert!(!md.contains("NaN"), "{md}");
    assert_eq!(summary.methods[1].failures, 1);
}

#[test]
fn seeds_that_would_wrap_are_refused() {
    assert_eq!(
        screwdriver_lab::trial_seeds(5, 2).unwrap(),
        Seeds::new(7, 7 + screwdriver_lab::NOISE_SEED_OFFSET)
    );
    let err = screwdriver_lab::trial_seeds(u64::MAX, 1)
        .unwrap_err()
        .to_string();
    assert!(err.contains("largest seed"), "{err}");
    assert!(screwdriver_lab::trial_seeds(u64::MAX - screwdriver_lab::NOISE_SEED_OFFSET, 0).is_ok());
    assert!(
        screwdriver_lab::trial_seeds(u64::MAX - screwdriver_lab::NOISE_SEED_OFFSET, 1).is_err()
    );
}
