//! Per method of a campaign: the mean turn per step (rad) over the episodes still running at
//! that step, and the thumb's base joint (task index 8; upper limit 1.5 rad) at the last step
//! of the turn: its mean over the episodes that reached it and how many were within 0.05 rad
//! of the limit. The evidence of RESULTS' "What limits" item 4 and of "Two engines".
//!
//! `cargo run --release -p screwdriver-lab --example thumb_range_in_a_campaign -- DIR`

use std::collections::BTreeMap;

use screwdriver::TaskAssets;
use screwdriver_lab::{read_trials, trials_path};

/// The thumb's base joint in the task's hand q.
const THUMB_BASE: usize = 8;

fn main() -> anyhow::Result<()> {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/experiment".into()),
    );
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let upper = assets.model.task_limits()[THUMB_BASE].1;
    // method -> (per-step (turn sum, episodes), thumb at the last step (sum, near, episodes))
    type PerMethod = (Vec<(f64, usize)>, (f64, usize, usize));
    let mut methods: BTreeMap<String, PerMethod> = BTreeMap::new();
    let mut order = Vec::new();
    for trial in read_trials(&trials_path(&dir))? {
        for e in &trial.episodes {
            if !order.contains(&e.method) {
                order.push(e.method.clone());
            }
            let entry = methods.entry(e.method.clone()).or_default();
            for (k, s) in e.steps.iter().enumerate() {
                if entry.0.len() <= k {
                    entry.0.resize(k + 1, (0.0, 0));
                }
                entry.0[k].0 -= s.yaw_change;
                entry.0[k].1 += 1;
            }
            if let Some(last) = e.steps.last().filter(|s| !s.dropped && e.steps.len() >= 12) {
                let thumb = last.hand_q[THUMB_BASE];
                entry.1 .0 += thumb;
                entry.1 .1 += usize::from(upper - thumb < 0.05);
                entry.1 .2 += 1;
            }
        }
    }
    println!(
        "{}: turn per step (rad), thumb base joint at the last step (limit {upper} rad)",
        dir.display()
    );
    for name in order {
        let Some((steps, (sum, near, n))) = methods.get(&name) else {
            continue;
        };
        let turns: Vec<String> = steps
            .iter()
            .map(|(t, c)| format!("{:.3}", t / (*c).max(1) as f64))
            .collect();
        println!(
            "{name:<11} thumb {:.3} rad, {near} of {n} within 0.05 of the limit; per step {}",
            sum / (*n).max(1) as f64,
            turns.join(" ")
        );
    }
    Ok(())
}
