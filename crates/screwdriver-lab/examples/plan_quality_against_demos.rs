//! How well the trained model's samples follow the demonstrations: for the first N kept
//! demonstrations' start states, the 16 candidates' predicted turn per step against the
//! demonstration's, and the chosen plan's actions against the demonstration's.
//!
//! `cargo run --release -p screwdriver-lab --example plan_quality_against_demos -- [DEMOS] [MODEL_DIR] [N]`

use screwdriver::layout::{TrajectoryRow, HORIZON};
use screwdriver::{task_model_dir, DemoFile, DiffusionPlanner, PlannerConfig, Task};

fn main() -> anyhow::Result<()> {
    let arg = |i: usize| std::env::args().nth(i);
    let demos = DemoFile::load(std::path::Path::new(
        &arg(1).unwrap_or_else(|| "out/demos.json".into()),
    ))?;
    let model = arg(2).map_or_else(|| task_model_dir(Task::Turn), std::path::PathBuf::from);
    let n: usize = arg(3).map_or(Ok(100), |s| s.parse())?;
    // PLAN_SAMPLER=ddpm samples with all 256 steps instead of the default DDIM-16 (with x0
    // clipping, without which the shipped model's DDPM samples diverge; PlannerConfig's
    // clip_denoised).
    let config = match std::env::var("PLAN_SAMPLER").as_deref() {
        Ok("ddpm") => PlannerConfig {
            sampler: diffusion_traj::Sampler::Ddpm,
            clip_denoised: Some(true),
            ..PlannerConfig::default()
        },
        _ => PlannerConfig::default(),
    };
    let planner = DiffusionPlanner::load(&model, config)?;
    let yaw = hand_sim::TaskLayout::YAW;
    let (mut step_err, mut final_err, mut action_err, mut count) = (0.0, 0.0, 0.0, 0usize);
    let mut action_size = 0.0;
    let (mut first_err, mut first_size) = (0.0, 0.0);
    let mut chosen_final_err = 0.0;
    let mut spread = 0.0;
    for e in demos.kept().take(n) {
        let rows = TrajectoryRow::read_all(&e.trajectory);
        let q0 = rows[0].state;
        let demo_turn = |k: usize| rows[k].state[yaw] - q0[yaw];
        // The 16 candidates the planner chooses from, and its choice.
        let candidates = planner.candidates(&q0, e.seed)?;
        let plan = planner.choose_for(&candidates, Task::Turn.goal_yaw())?;
        chosen_final_err +=
            (plan.rows[HORIZON - 1].state[yaw] - q0[yaw] - demo_turn(HORIZON - 1)).abs();
        let l1 =
            |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| (a - b).abs()).sum::<f64>() / 12.0;
        first_err += l1(&rows[0].action, &plan.rows[0].action);
        first_size += l1(&rows[0].action, &[0.0; 12]);
        for (d, p) in rows.iter().zip(&plan.rows).take(HORIZON - 1) {
            action_size += l1(&d.action, &[0.0; 12]);
            action_err += l1(&d.action, &p.action);
        }
        let finals: Vec<f64> = candidates
            .iter()
            .filter_map(|rows| rows.get(HORIZON - 1))
            .map(|r| r.state[yaw] - q0[yaw])
            .collect();
        let mean = finals.iter().sum::<f64>() / finals.len().max(1) as f64;
        spread += (finals.iter().map(|v| (v - mean).powi(2)).sum::<f64>()
            / finals.len().max(1) as f64)
            .sqrt();
        for pr in &candidates {
            for k in 1..HORIZON {
                let d =
                    (pr[k].state[yaw] - pr[k - 1].state[yaw]) - (demo_turn(k) - demo_turn(k - 1));
                step_err += d.abs() / (HORIZON - 1) as f64;
            }
            final_err += (pr[HORIZON - 1].state[yaw] - q0[yaw] - demo_turn(HORIZON - 1)).abs();
        }
        count += 1;
    }
    let m = count as f64;
    println!(
        "candidates' predicted final turn: mean standard deviation across the 16, {:.3} rad",
        spread / m
    );
    println!(
        "first action: mean |plan's - demo's| {:.4} rad, demo's mean |action| {:.4}",
        first_err / m,
        first_size / m
    );
    println!(
        "{count} demos: candidates' per-step turn error {:.4} rad, final turn error {:.3} rad; chosen plan's final turn error {:.3} rad, mean |action - demo's| {:.4} rad (demo's mean |action| {:.4})",
        step_err / (16.0 * m),
        final_err / (16.0 * m),
        chosen_final_err / m,
        action_err / (m * (HORIZON - 1) as f64),
        action_size / (m * (HORIZON - 1) as f64)
    );
    Ok(())
}
