//! `screwdriver`: demonstrations, training and the closed loop of the paper.
//!
//! - `screwdriver run [--method M|all] [--seed N] [--json FILE]`: one episode per method.
//! - `screwdriver demos [--episodes N] [--seed S] [--out FILE]`: expert demonstrations.
//! - `screwdriver train [--demos FILE] [--out DIR] [--steps N] [--seed S]`: the shipped model.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Parser, Subcommand};
use diffusion_traj::TrainConfig;
use screwdriver::{
    collect_demos, default_model_dir, median, read_campaign, run_campaign, run_trials, summarise,
    task_model_config, train_model, trials_path, write_atomically, write_figures, CampaignConfig,
    ClosedLoop, DemoFile, DiffusionPlanner, EpisodeRecord, Execution, ExpertConfig, LoopConfig,
    Method, PlannerConfig, Shard, TaskAssets, TrialRecord, NOISE_SEED_OFFSET,
};

#[derive(Parser, Debug)]
#[command(
    name = "screwdriver",
    about = "In-hand screwdriver turning: the paper's closed loop"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `--execution`, shared by the commands that run episodes.
#[derive(clap::Args, Debug)]
struct ExecutionFlag {
    /// What the plan's actions are added to: planned (the plan's own joints, the paper's
    /// open-loop execution) or encoders (the measured joints).
    #[arg(long, default_value = "planned")]
    execution: Execution,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one episode per method on one seed and print a per-step table and a summary.
    Run {
        /// baseline, projection, lp-ds, both, upright, tracking, expert, or all (default all).
        #[arg(long, default_value = "all")]
        method: String,
        /// Seed of the initial state and the camera noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Seed of the diffusion noise (default: the seed).
        #[arg(long)]
        noise_seed: Option<u64>,
        /// The model directory (default: assets/model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Write the episode records (a JSON array) to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Print only the summaries.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        execution: ExecutionFlag,
    },
    /// Run methods over seeds `seed..seed+trials` in parallel and print per-method means
    /// (paired: every method runs from the same initial state and plan noise of a trial).
    Compare {
        /// Comma-separated methods, or all (default baseline,projection,lp-ds).
        #[arg(long, default_value = "baseline,projection,lp-ds")]
        methods: String,
        /// Trials (at least 1).
        #[arg(long, default_value_t = 12)]
        trials: usize,
        /// First seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// DDIM steps of the planner (0: DDPM over all 256 steps, with x0 clipping).
        #[arg(long, default_value_t = 16)]
        ddim_steps: usize,
        /// LP + DS balances gravity with the tip as a support (beyond the paper).
        #[arg(long)]
        lp_gravity: bool,
        #[command(flatten)]
        execution: ExecutionFlag,
    },
    /// The paper's experiments: paired seeded trials of several methods in parallel, each
    /// appended to DIR/trials.jsonl as it finishes; then the report.
    Experiment {
        /// Comma-separated methods, the first being the reference (default
        /// baseline,projection,lp-ds).
        #[arg(long, default_value = "baseline,projection,lp-ds")]
        methods: String,
        /// Trials (default 120).
        #[arg(long, default_value_t = 120)]
        trials: usize,
        /// Seed of trial 0 (trial i: seed + i).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads (default 2).
        #[arg(long, default_value_t = 2)]
        jobs: usize,
        /// Output directory.
        #[arg(long, default_value = "out/experiment")]
        out: PathBuf,
        /// Continue the campaign in --out instead of refusing to overwrite it.
        #[arg(long)]
        resume: bool,
        /// Run only the trials whose index is K modulo N (K/N, e.g. 0/4), as one task of a
        /// batch job; `report DIR...` joins the shards' directories.
        #[arg(long)]
        shard: Option<Shard>,
        /// How far inside the screwdriver's surface the projection puts the fingertips (mm;
        /// default 4, `PRESS_DEPTH`).
        #[arg(long, default_value_t = 1e3 * screwdriver::PRESS_DEPTH)]
        press_depth_mm: f64,
        /// The same for the upright method alone (mm; default: --press-depth-mm).
        #[arg(long)]
        upright_press_depth_mm: Option<f64>,
        #[command(flatten)]
        execution: ExecutionFlag,
    },
    /// Summary table (Markdown, JSON) and figures (PNG) of a campaign directory, or of the
    /// shards of one campaign joined (their settings must agree and every trial be in one).
    Report {
        /// The campaign's directory, or its shards' directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the summary and figures (default: the one directory; required when
        /// joining several).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the expert from seeded random grasps and write the demonstrations.
    Demos {
        /// Episodes (default 1700: about 1,100 are kept, the expert stalls on the nub in a
        /// third of the initial yaws).
        #[arg(long, default_value_t = 1700)]
        episodes: usize,
        /// Seed of the first episode (episodes use seed, seed + 1, ...).
        #[arg(long, default_value_t = 1_000_000)]
        seed: u64,
        /// Output file (default out/demos.json).
        #[arg(long, default_value = "out/demos.json")]
        out: PathBuf,
    },
    /// Train the diffusion model on the demonstrations and save it.
    Train {
        /// Demonstrations (default out/demos.json).
        #[arg(long, default_value = "out/demos.json")]
        demos: PathBuf,
        /// Output directory (default assets/model).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Optimiser steps (default 8000).
        #[arg(long, default_value_t = 8000)]
        steps: usize,
        /// Seed of batches and noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Run {
            method,
            seed,
            noise_seed,
            model,
            json,
            quiet,
            execution,
        } => run(
            &method,
            (seed, noise_seed.unwrap_or(seed)),
            model,
            json,
            quiet,
            execution.execution,
        ),
        Command::Compare {
            methods,
            trials,
            seed,
            ddim_steps,
            lp_gravity,
            execution,
        } => compare(
            &methods,
            trials,
            seed,
            ddim_steps,
            lp_gravity,
            execution.execution,
        ),
        Command::Experiment {
            methods,
            trials,
            seed,
            jobs,
            out,
            resume,
            shard,
            press_depth_mm,
            upright_press_depth_mm,
            execution,
        } => experiment(
            &methods,
            CampaignConfig {
                methods: Vec::new(),
                trials,
                seed,
                jobs,
                out,
                resume,
                shard,
            },
            experiment_loop(
                (press_depth_mm, upright_press_depth_mm),
                execution.execution,
            )?,
        ),
        Command::Report { dirs, out } => report(&dirs, out),
        Command::Demos {
            episodes,
            seed,
            out,
        } => demos(episodes, seed, &out),
        Command::Train {
            demos,
            out,
            steps,
            seed,
        } => train(&demos, out.unwrap_or_else(default_model_dir), steps, seed),
    }
}

fn parse_methods(arg: &str) -> anyhow::Result<Vec<Method>> {
    if arg == "all" {
        return Ok(Method::ALL.to_vec());
    }
    arg.split(',')
        .map(|m| m.trim().parse::<Method>().map_err(anyhow::Error::from))
        .collect()
}

fn run(
    method: &str,
    (seed, noise_seed): (u64, u64),
    model: Option<PathBuf>,
    json: Option<PathBuf>,
    quiet: bool,
    execution: Execution,
) -> anyhow::Result<()> {
    let methods = parse_methods(method)?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let model_dir = model.unwrap_or_else(default_model_dir);
    let planner = DiffusionPlanner::load(&model_dir, PlannerConfig::default())
        .with_context(|| format!("loading the diffusion model from {}", model_dir.display()))?;
    let loop_config = LoopConfig {
        execution,
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(&assets, &planner, loop_config);
    let mut records = Vec::new();
    for m in methods {
        let record = closed_loop
            .run(m, seed, noise_seed)
            .with_context(|| format!("method {m}, seed {seed}"))?;
        if !quiet {
            print_steps(&record);
        }
        records.push(record);
    }
    println!("\nseed {seed}, noise seed {noise_seed}: summary (goal -1.571 rad)");
    println!(
        "{:<11} {:>10} {:>8} {:>9} {:>12} {:>12} {:>10}",
        "method", "yaw (rad)", "dropped", "contacts", "compute ms", "roll/pitch°", "yaw err°"
    );
    for r in &records {
        let tilt = mean(r.steps.iter().map(|s| {
            0.5 * ((s.estimate_rpy[0] - s.truth_rpy[0]).abs()
                + (s.estimate_rpy[1] - s.truth_rpy[1]).abs())
        }));
        let yaw_err = mean(r.steps.iter().map(|s| s.yaw_error.abs()));
        println!(
            "{:<11} {:>10.3} {:>8} {:>8.0}% {:>12.2} {:>12.2} {:>10.2}",
            r.method,
            r.final_yaw_change,
            r.dropped,
            100.0 * r.contact_share(),
            r.median_compute_ms(),
            tilt.to_degrees(),
            yaw_err.to_degrees()
        );
    }
    if let Some(path) = json {
        write_atomically(&path, serde_json::to_string_pretty(&records)?.as_bytes())?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn compare(
    methods: &str,
    trials: usize,
    first: u64,
    ddim_steps: usize,
    lp_gravity: bool,
    execution: Execution,
) -> anyhow::Result<()> {
    if trials == 0 {
        bail!("--trials must be at least 1");
    }
    screwdriver::trial_seeds(first, trials - 1)?;
    let methods = parse_methods(methods)?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let sampler = if ddim_steps == 0 {
        diffusion_traj::Sampler::Ddpm
    } else {
        diffusion_traj::Sampler::Ddim {
            steps: ddim_steps,
            eta: 0.0,
        }
    };
    let planner = DiffusionPlanner::load(
        &default_model_dir(),
        PlannerConfig {
            sampler,
            clip_denoised: (ddim_steps == 0).then_some(true),
            ..PlannerConfig::default()
        },
    )?;
    let mut loop_config = LoopConfig {
        execution,
        ..LoopConfig::default()
    };
    if lp_gravity {
        loop_config.lp_ds.gravity = Some(screwdriver::GravityModel::default());
    }
    let closed_loop = ClosedLoop::new(&assets, &planner, loop_config);
    let start = Instant::now();
    let indices: Vec<usize> = (0..trials).collect();
    let jobs = rayon::current_num_threads();
    let done = run_trials(&closed_loop, &methods, &indices, first, jobs, &|_| Ok(()))?;
    let names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    println!(
        "{trials} trials from seed {first} in {:.0} s (trial i: seed {first} + i, noise seed + {NOISE_SEED_OFFSET})",
        start.elapsed().as_secs_f64()
    );
    print!("{}", summarise(&done, &names)?.markdown());
    Ok(())
}

/// The experiment's loop settings from its flags; `Err` naming a depth that is not finite and
/// >= 0.
fn experiment_loop(
    (press_depth_mm, upright_press_depth_mm): (f64, Option<f64>),
    execution: Execution,
) -> anyhow::Result<LoopConfig> {
    for (flag, depth) in [
        ("--press-depth-mm", Some(press_depth_mm)),
        ("--upright-press-depth-mm", upright_press_depth_mm),
    ] {
        if let Some(d) = depth.filter(|d| !(d.is_finite() && *d >= 0.0)) {
            anyhow::bail!("{flag} must be finite and >= 0, got {d}");
        }
    }
    Ok(LoopConfig {
        press_depth_m: 1e-3 * press_depth_mm,
        upright_press_depth_m: upright_press_depth_mm.map(|d| 1e-3 * d),
        execution,
        ..LoopConfig::default()
    })
}

/// Runs the campaign `config` of `methods` (its own `methods` are replaced), then the report.
fn experiment(
    methods: &str,
    mut config: CampaignConfig,
    loop_config: LoopConfig,
) -> anyhow::Result<()> {
    let methods = parse_methods(methods)?;
    config.methods = methods.clone();
    let (trials, out) = (config.trials, config.out.clone());
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let planner = DiffusionPlanner::load(&default_model_dir(), PlannerConfig::default())?;
    let closed_loop = ClosedLoop::new(&assets, &planner, loop_config);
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
fn report(dirs: &[PathBuf], out: Option<PathBuf>) -> anyhow::Result<()> {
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
    if let Some(i) = methods.iter().position(|m| m == "baseline") {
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

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn print_steps(r: &EpisodeRecord) {
    println!(
        "\n{} (seed {}, plan candidate {:?})",
        r.method,
        r.seed,
        r.plan.map(|p| p.0)
    );
    println!(
        "{:>4} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8} {:>8} {:>8}",
        "step",
        "roll",
        "r est",
        "pitch",
        "p est",
        "yaw",
        "y est",
        "dyaw",
        "touch",
        "perc ms",
        "corr ms",
        "sim ms"
    );
    for s in &r.steps {
        let touch: String = s
            .contacts_held
            .iter()
            .map(|&c| if c { 'x' } else { '.' })
            .collect();
        println!(
            "{:>4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>7} {:>8.2} {:>8.2} {:>8.1}",
            s.step,
            s.truth_rpy[0],
            s.estimate_rpy[0],
            s.truth_rpy[1],
            s.estimate_rpy[1],
            s.truth_rpy[2],
            s.estimate_rpy[2],
            s.yaw_change,
            touch,
            s.ms.perception,
            s.ms.correction + s.ms.plan,
            s.ms.simulation
        );
    }
}

fn demos(episodes: usize, seed: u64, out: &std::path::Path) -> anyhow::Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let config = ExpertConfig::default();
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let file = collect_demos(&assets, episodes, seed, &config, &|e| {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if n.is_multiple_of(50) || n == episodes {
            eprintln!(
                "demos: {n}/{episodes} in {:.0} s (last: seed {}, yaw {:.3}, kept {})",
                start.elapsed().as_secs_f64(),
                e.seed,
                e.yaw_change,
                e.kept
            );
        }
    });
    file.save(out)?;
    let yaws: Vec<f64> = file.episodes.iter().map(|e| e.yaw_change).collect();
    let kept = file.kept().count();
    let dropped = file.episodes.iter().filter(|e| e.dropped).count();
    println!(
        "expert: {episodes} episodes in {:.0} s; kept {kept}; dropped {dropped} ({:.1}%); yaw change mean {:.3} rad, median {:.3}, min {:.3}, max {:.3}",
        start.elapsed().as_secs_f64(),
        100.0 * dropped as f64 / episodes as f64,
        mean(yaws.iter().copied()),
        median(yaws.clone()),
        yaws.iter().copied().fold(f64::INFINITY, f64::min),
        yaws.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    println!("wrote {}", out.display());
    Ok(())
}

fn train(demos: &std::path::Path, out: PathBuf, steps: usize, seed: u64) -> anyhow::Result<()> {
    let file = DemoFile::load(demos)?;
    let config = TrainConfig {
        steps,
        seed,
        validate_every: 500,
        progress: true,
        ..TrainConfig::default()
    };
    let (_, summary) = train_model(&file, task_model_config(), &config, &out)?;
    println!(
        "trained on {} episodes: {} steps in {:.0} s, final loss {:.4}, best validation loss {:?}",
        file.kept().count(),
        summary.steps,
        summary.secs,
        summary.final_loss,
        summary.best_validation_loss
    );
    println!("wrote {}", out.display());
    Ok(())
}
