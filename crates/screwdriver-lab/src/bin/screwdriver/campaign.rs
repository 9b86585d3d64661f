//! `screwdriver compare`, `experiment` and `report`: paired trials, as a view in memory or as
//! a resumable campaign, and the summary of a campaign or of its shards joined.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{bail, Context};
use screwdriver::methods::Role;
use screwdriver::{write_atomically, GravityModel, LoopConfig, PlannerConfig};
use screwdriver_lab::{
    read_campaign, run_campaign, run_trials, summarise, trial_seeds, trials_path, write_figures,
    CampaignConfig, TrialRecord, NOISE_SEED_OFFSET,
};

use crate::setup::Setup;
use crate::{parse_methods, CompareArgs, ExperimentArgs};

/// Runs `args.trials` paired trials in memory and prints the summary table (the same
/// summary as a campaign's report, without files).
pub fn compare(args: &CompareArgs) -> anyhow::Result<()> {
    if args.trials == 0 {
        bail!("--trials must be at least 1");
    }
    trial_seeds(args.seed, args.trials - 1)?;
    let methods = parse_methods(&args.methods)?;
    let sampler = if args.ddim_steps == 0 {
        diffusion_traj::Sampler::Ddpm
    } else {
        diffusion_traj::Sampler::Ddim {
            steps: args.ddim_steps,
            eta: 0.0,
        }
    };
    let planner = args.execution.planner(PlannerConfig {
        sampler,
        clip_denoised: (args.ddim_steps == 0).then_some(true),
        ..PlannerConfig::default()
    });
    let mut loop_config = args.turn_goal.apply(args.execution.apply(LoopConfig {
        ..LoopConfig::for_task(args.task.task)
    }));
    if args.lp_gravity {
        loop_config.lp_ds.gravity = Some(GravityModel::default());
    }
    let setup = Setup::load(None, planner, loop_config, &args.engine)?;
    let start = Instant::now();
    let indices: Vec<usize> = (0..args.trials).collect();
    let jobs = rayon::current_num_threads();
    let done = run_trials(
        &setup.closed_loop(),
        &methods,
        &indices,
        args.seed,
        jobs,
        &|_| Ok(()),
    )?;
    let names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    println!(
        "{} trials from seed {} in {:.0} s (trial i: seed {} + i, noise seed + {NOISE_SEED_OFFSET})",
        args.trials,
        args.seed,
        start.elapsed().as_secs_f64(),
        args.seed
    );
    print!("{}", summarise(&done, &names)?.markdown());
    Ok(())
}

/// The experiment's loop settings from its flags; `Err` naming a depth that is not finite and
/// >= 0.
fn experiment_loop(args: &ExperimentArgs) -> anyhow::Result<LoopConfig> {
    for (flag, depth) in [
        ("--press-depth-mm", Some(args.press_depth_mm)),
        ("--upright-press-depth-mm", args.upright_press_depth_mm),
    ] {
        if let Some(d) = depth.filter(|d| !(d.is_finite() && *d >= 0.0)) {
            bail!("{flag} must be finite and >= 0, got {d}");
        }
    }
    // A depth at or beyond the screwdriver's deepest point is refused by the methods' own
    // check (`check_methods`), naming the range, before any trial runs.
    Ok(args.turn_goal.apply(args.execution.apply(LoopConfig {
        press_depth_m: 1e-3 * args.press_depth_mm,
        upright_press_depth_m: args.upright_press_depth_mm.map(|d| 1e-3 * d),
        ..LoopConfig::for_task(args.task.task)
    })))
}

/// Runs the campaign of `args` with progress on stderr, then its report.
pub fn experiment(args: &ExperimentArgs) -> anyhow::Result<()> {
    let methods = parse_methods(&args.methods)?;
    let config = CampaignConfig {
        methods: methods.clone(),
        trials: args.trials,
        seed: args.seed,
        jobs: args.jobs,
        out: args.out.clone(),
        resume: args.resume,
        shard: args.shard,
    };
    let setup = Setup::load(
        args.model.as_deref(),
        args.execution.planner(PlannerConfig::default()),
        experiment_loop(args)?,
        &args.engine,
    )?;
    let closed_loop = setup.closed_loop();
    let (trials, out) = (config.trials, config.out.clone());
    let start = Instant::now();
    let sums = std::sync::Mutex::new(vec![(0.0, 0usize); methods.len()]);
    let fresh = AtomicUsize::new(0);
    let bar = indicatif::ProgressBar::new(trials as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} trials [{elapsed_precise}, ETA {eta}] mean turned: {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let on_trial = |done: usize, total: usize, t: &TrialRecord| {
        let new = fresh.fetch_add(1, Ordering::Relaxed) + 1;
        let Ok(mut sums) = sums.lock() else { return };
        for e in &t.episodes {
            if let Some(i) = methods.iter().position(|m| m.name() == e.method) {
                sums[i].0 -= e.final_yaw_change;
                sums[i].1 += 1;
            }
        }
        let per = start.elapsed().as_secs_f64() / new as f64;
        let means: Vec<String> = methods
            .iter()
            .zip(sums.iter())
            .map(|(m, (s, n))| format!("{m} {:.3}", s / (*n).max(1) as f64))
            .collect();
        if !bar.is_hidden() {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.set_message(means.join(", "));
            if !t.failures.is_empty() {
                bar.println(format!("trial {}: failures {:?}", t.trial, t.failures));
            }
            return;
        }
        eprintln!(
            "[{done}/{total}] {:.0} s, ETA {:.0} s | mean turned: {}{}",
            start.elapsed().as_secs_f64(),
            per * (total - done) as f64,
            means.join(", "),
            if t.failures.is_empty() {
                String::new()
            } else {
                format!(" | failures {:?}", t.failures)
            }
        );
    };
    let all = run_campaign(&closed_loop, &config, &on_trial)?;
    bar.finish();
    let failed: usize = all.iter().map(|t| t.failures.len()).sum();
    println!(
        "{} trials ({} new) in {:.0} s, written to {}{}",
        all.len(),
        fresh.load(Ordering::Relaxed),
        start.elapsed().as_secs_f64(),
        trials_path(&out).display(),
        if failed > 0 {
            format!("; {failed} episodes FAILED (listed in the summary)")
        } else {
            String::new()
        }
    );
    report(&[out], None)
}

/// Writes the summary (Markdown and JSON) and figures of the campaign in `dirs` (one
/// directory, or the shards of one campaign joined) to `out` (default: the one directory).
pub fn report(dirs: &[PathBuf], out: Option<PathBuf>) -> anyhow::Result<()> {
    let out = match (out, dirs) {
        (Some(out), _) => out,
        (None, [one]) => one.clone(),
        (None, _) => bail!(
            "joining {} campaign directories needs --out DIR for the summary and figures",
            dirs.len()
        ),
    };
    let campaign = read_campaign(dirs)?;
    let mut methods = campaign.settings.methods.clone();
    let reference = |m: &String| {
        screwdriver::methods::built_in_named(m).is_ok_and(|b| b.role() == Role::Reference)
    };
    if let Some(i) = methods.iter().position(reference) {
        let b = methods.remove(i);
        methods.insert(0, b);
    }
    let summary = summarise(&campaign.trials, &methods).with_context(|| {
        format!(
            "summarising {}",
            dirs.iter()
                .map(|d| trials_path(d).display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })?;
    let shard = campaign
        .settings
        .shard
        .map_or_else(String::new, |s| format!(", shard {s} alone"));
    let md = format!(
        "Settings (campaign.json): {}{shard}.\n\n{}",
        campaign.settings.describe(),
        summary.markdown()
    );
    let (md_path, json_path) = (out.join("summary.md"), out.join("summary.json"));
    write_atomically(&md_path, md.as_bytes())?;
    write_atomically(
        &json_path,
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let figures = write_figures(&campaign.trials, &methods, &out)?;
    print!("{md}");
    for f in figures {
        println!("wrote {}", f.display());
    }
    println!("wrote {} and {}", md_path.display(), json_path.display());
    Ok(())
}
