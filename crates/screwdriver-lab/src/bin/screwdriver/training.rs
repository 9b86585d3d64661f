//! `screwdriver demos` and `screwdriver train`: the expert's demonstrations and the shipped
//! model.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{bail, Context};
use diffusion_traj::TrainConfig;
use screwdriver::{
    collect_demos, median, task_model_config, task_model_dir, train_model, DemoFile, LoopConfig,
};

use crate::{mean, DemosArgs, TrainArgs};

/// Runs the expert `args.episodes` times and writes the demonstrations.
pub fn demos(args: &DemosArgs) -> anyhow::Result<()> {
    let (episodes, seed, out) = (args.episodes, args.seed, &args.out);
    screwdriver::demo_seeds(episodes, seed)?;
    screwdriver::check_writable(out).with_context(|| format!("--out {}", out.display()))?;
    let assets = args.engine.load_assets()?;
    let config = args.turn_goal.apply(LoopConfig {
        ..LoopConfig::for_task(args.task.task)
    });
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let progress = |seed: u64, yaw: f64, kept: bool| {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if n.is_multiple_of(50) || n == episodes {
            eprintln!(
                "demos: {n}/{episodes} in {:.0} s (last: seed {seed}, yaw {yaw:.3}, kept {kept})",
                start.elapsed().as_secs_f64(),
            );
        }
    };
    let file = collect_demos(&assets, &config, (episodes, seed), &|r| {
        progress(r.seed, r.yaw_change, r.stages.iter().all(|s| s.kept))
    })?;
    file.save(out)?;
    let yaws: Vec<f64> = file.episodes.iter().map(|e| e.yaw_change).collect();
    let kept = file.kept().count();
    let dropped = file.episodes.iter().filter(|e| e.dropped).count();
    println!(
        "expert: {episodes} episodes ({} trajectories, one per stage) in {:.0} s; kept {kept} trajectories; dropped {dropped} episodes ({:.1}%); trajectory yaw change mean {:.3} rad, median {:.3}, min {:.3}, max {:.3}",
        file.episodes.len(),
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

/// `Err` unless `dir` can take a model: a directory, or nothing yet, that takes new files
/// (checked before the training, which takes minutes).
fn check_model_dir(dir: &std::path::Path) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("--out {}: exists and is not a directory", dir.display());
    }
    screwdriver::check_writable(&dir.join("model.json"))
        .with_context(|| format!("--out {}", dir.display()))
}

/// Trains the model on the demonstrations and saves it.
pub fn train(args: &TrainArgs) -> anyhow::Result<()> {
    let task = args.task.task;
    let shipped = task_model_dir(task);
    let out = args.out.clone().unwrap_or_else(|| shipped.clone());
    if args.out.is_none() && shipped.exists() {
        bail!(
            "train would replace the shipped model in {}: name it with --out {} to replace it, or give another --out",
            shipped.display(),
            shipped.display()
        );
    }
    check_model_dir(&out)?;
    let (steps, seed) = (args.steps, args.seed);
    let mut file = DemoFile::load(args.demos.first().context("--demos names no file")?)?;
    for path in &args.demos[1..] {
        file.episodes.extend(DemoFile::load(path)?.episodes);
    }
    if let Some(e) = file.kept().find(|e| e.context.len() != task.context_dim()) {
        bail!(
            "demonstrations of context width {} (seed {}); the {task} task's model needs {}",
            e.context.len(),
            e.seed,
            task.context_dim()
        );
    }
    let config = TrainConfig {
        steps,
        seed,
        validate_every: 500,
        ..TrainConfig::default()
    };
    let bar = indicatif::ProgressBar::new(config.steps as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} steps [{elapsed_precise}, ETA {eta}] {msg}",
    ) {
        bar.set_style(style);
    }
    let mut on_step = |p: &diffusion_traj::TrainProgress| {
        bar.set_position(p.step as u64);
        if p.step.is_multiple_of(10) {
            let best = p
                .best_validation
                .map_or("-".to_string(), |b| format!("{b:.4}"));
            bar.set_message(format!("loss {:.4}, best validation {best}", p.loss));
        }
    };
    let (_, summary) = train_model(&file, task_model_config(), &config, &out, &mut on_step)?;
    bar.finish();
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
