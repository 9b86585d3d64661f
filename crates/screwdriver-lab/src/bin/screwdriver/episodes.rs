//! `screwdriver run`: one episode per method, a per-step table and a summary.

use hand_sim::CameraConfig;
use screwdriver::{
    write_atomically, EpisodeRecord, LoopConfig, ObserverList, PlannerConfig, RunOptions, Seeds,
    Task, QUARTER_TURN, SUCCESS_TOLERANCE,
};
use screwdriver_lab::EpisodeVideo;

use crate::setup::Setup;
use crate::{mean, parse_methods, RunArgs};

/// Runs `args.method` (or every method) once from `args.seed` and prints the tables.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    use anyhow::Context;
    let methods = parse_methods(&args.method)?;
    let (seed, noise_seed) = (args.seed, args.noise_seed.unwrap_or(args.seed));
    let loop_config = args.turn_goal.apply(args.execution.apply(LoopConfig {
        ..LoopConfig::for_task(args.task.task)
    }));
    let camera = loop_config.camera;
    let setup = Setup::load(
        args.model.as_deref(),
        args.execution.planner(PlannerConfig::default()),
        loop_config,
        &args.engine,
    )?;
    let closed_loop = setup.closed_loop();
    // What is refused is refused before anything is written: a build without rerun, a
    // recording of several episodes, then an output that cannot be written (the recording's
    // own file is created before the episode runs, and fails there).
    #[cfg(not(feature = "rerun"))]
    anyhow::ensure!(
        args.rerun.is_none(),
        "--rerun needs a build with the rerun feature: \
         cargo run --release -p screwdriver-lab --features rerun -- run ..."
    );
    for (flag, given) in [("--video", &args.video), ("--rerun", &args.rerun)] {
        anyhow::ensure!(
            given.is_none() || methods.len() == 1,
            "{flag} records one episode: give a single --method, not {}",
            args.method.join(",")
        );
    }
    for (flag, path) in [
        ("--json", &args.json),
        ("--video", &args.video),
        ("--plot", &args.plot),
    ] {
        if let Some(path) = path {
            screwdriver::check_writable(path)
                .with_context(|| format!("{flag} {}", path.display()))?;
        }
    }
    screwdriver_lab::check_methods(&closed_loop, &methods)?;
    let mut video = match &args.video {
        Some(_) => Some(EpisodeVideo::new(CameraConfig {
            width: 320,
            height: 320,
            fov_y_deg: 40.0,
            ..camera
        })?),
        None => None,
    };
    #[cfg(feature = "rerun")]
    let mut recording = match &args.rerun {
        Some(path) => Some(screwdriver_lab::RerunRecording::create(
            path,
            &setup.assets.model,
        )?),
        None => None,
    };
    let mut records = Vec::new();
    for m in &methods {
        let mut observers = ObserverList::default();
        if let Some(video) = video.as_mut() {
            observers.0.push(video);
        }
        #[cfg(feature = "rerun")]
        if let Some(recording) = recording.as_mut() {
            observers.0.push(recording);
        }
        let options = RunOptions {
            observer: Some(&mut observers),
            ..RunOptions::default()
        };
        let record = closed_loop
            .run(m, Seeds::new(seed, noise_seed), options)
            .with_context(|| format!("method {m}, seed {seed}"))?;
        if !args.quiet && args.task.task == Task::Turn {
            print_steps(&record);
        } else if !args.quiet {
            print_stages(&record);
        }
        records.push(record);
    }
    print_summary(&records, seed, noise_seed);
    if let (Some(path), Some(video)) = (&args.video, &video) {
        video.write_gif(path)?;
        println!("wrote {} ({} frames)", path.display(), video.frames());
    }
    #[cfg(feature = "rerun")]
    if let (Some(path), Some(recording)) = (&args.rerun, recording) {
        let updates = recording.updates();
        recording.finish()?;
        println!("wrote {} ({updates} control updates)", path.display());
    }
    if let Some(path) = &args.json {
        write_atomically(path, serde_json::to_string_pretty(&records)?.as_bytes())?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        screwdriver_lab::episode_figure(&records, path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// One row per episode: turned, success, dropped, contacts, compute, pose errors; the goal,
/// the success rule and the sign convention first, each column's meaning after.
fn print_summary(records: &[EpisodeRecord], seed: u64, noise_seed: u64) {
    let goal = QUARTER_TURN.abs();
    println!("\nSummary of seed {seed} (noise seed {noise_seed}).");
    println!(
        "Goal: turn the screwdriver {goal:.3} rad, a quarter turn (its yaw changes by -{goal:.3})."
    );
    println!("Success: turned within {SUCCESS_TOLERANCE} rad of {goal:.3} without a drop.");
    let mut table = comfy_table::Table::new();
    table.load_preset(comfy_table::presets::UTF8_FULL_CONDENSED);
    table.set_header([
        "method",
        "turned (rad)",
        "success",
        "dropped",
        "in contact",
        "compute (ms)",
        "roll/pitch error (deg)",
        "yaw error (deg)",
    ]);
    for r in records {
        let tilt = mean(r.steps.iter().map(|s| {
            0.5 * ((s.estimate_rpy[0] - s.truth_rpy[0]).abs()
                + (s.estimate_rpy[1] - s.truth_rpy[1]).abs())
        }));
        let yaw_err = mean(r.steps.iter().map(|s| s.yaw_error.abs()));
        let yes = |b: bool| if b { "yes" } else { "no" };
        table.add_row([
            r.method.clone(),
            format!("{:.3}", -r.final_yaw_change),
            yes(r.success(QUARTER_TURN)).to_string(),
            yes(r.dropped).to_string(),
            format!("{:.0}%", 100.0 * r.contact_share()),
            format!("{:.2}", r.median_compute_ms()),
            format!("{:.2}", tilt.to_degrees()),
            format!("{:.2}", yaw_err.to_degrees()),
        ]);
    }
    println!("{table}");
    for line in [
        "turned: minus the final yaw change (positive is towards the goal).",
        "in contact: the share of the steps' fingertips touching the handle.",
        "compute: the median per step of perception, plan and correction (wall clock).",
        "roll/pitch and yaw error: perception's mean |estimate - truth| over the steps (the",
        "expert reads the truth).",
    ] {
        println!("{line}");
    }
}

/// One line per stage: its mode, steps, turn, tilt change, held contacts and landing error.
fn print_stages(r: &EpisodeRecord) {
    println!("\n{} (seed {})", r.method, r.seed);
    println!(
        "{:>5} {:<21} {:>5} {:>10} {:>10} {:>8} {:>11} {:>8}",
        "stage", "mode", "steps", "dyaw rad", "dtilt deg", "held", "landing mm", "dropped"
    );
    for st in r.stage_summaries() {
        let landing = st
            .landing_error_m
            .map_or("-".to_string(), |e| format!("{:.1}", 1e3 * e));
        println!(
            "{:>5} {:<21} {:>5} {:>10.3} {:>10.2} {:>7.0}% {:>11} {:>8}",
            st.stage,
            st.mode.name(),
            st.steps,
            st.yaw_change,
            st.tilt_change.to_degrees(),
            100.0 * st.held_contacts,
            landing,
            st.dropped
        );
    }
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
