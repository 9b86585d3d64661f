//! Samples plans for the first demonstration's start state and prints their actions and yaw
//! beside the demonstration's (a check of the trained model).
//!
//! `cargo run --release -p screwdriver-lab --example plans_beside_demos -- [DEMOS] [MODEL_DIR]`

use screwdriver::layout::TrajectoryRow;
use screwdriver::{task_model_dir, DemoFile, DiffusionPlanner, Planner, PlannerConfig, Task};

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/demos.json".into());
    let demos = DemoFile::load(std::path::Path::new(&path))?;
    let model = std::env::args()
        .nth(2)
        .map_or_else(|| task_model_dir(Task::Turn), std::path::PathBuf::from);
    let planner = DiffusionPlanner::load(&model, PlannerConfig::default())?;
    for e in demos.kept().take(3) {
        let rows = TrajectoryRow::read_all(&e.trajectory);
        let plan = planner.plan(&rows[0].state, &Task::Turn.schedule(0, 12)[0], 0)?;
        println!(
            "demo seed {} (cost of plan {:.3}, candidate {})",
            e.seed, plan.cost, plan.candidate
        );
        for (k, (d, p)) in rows.iter().zip(&plan.rows).enumerate() {
            let norm = |a: &[f64]| a.iter().map(|v| v * v).sum::<f64>().sqrt();
            println!(
                "  {k:>2}: yaw demo {:>7.3} plan {:>7.3} | |a| demo {:.3} plan {:.3} | a0..3 demo {:?} plan {:?}",
                d.state[14], p.state[14], norm(&d.action), norm(&p.action),
                d.action[..4].iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
                p.action[..4].iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}
