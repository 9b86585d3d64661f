//! How far each fingertip slides on the handle in a step, from a campaign's records.
//!
//! `cargo run --release -p screwdriver-lab --example fingertip_slip_in_a_campaign -- DIR [METHOD]` (default
//! baseline) reads `DIR/trials.jsonl` and, for every step k >= 1 that is followed by another
//! and whose fingertip touches before and after it, takes the contact point c at the start
//! (the measured joints after step k - 1, the true pose before step k) and carries it two ways
//! to the end of the step: with the fingertip's link (forward kinematics of the measured
//! joints after step k) and with the screwdriver (its true pose before step k + 1). The part
//! of their difference along the handle's surface is the slip; the screwdriver's carried point
//! minus c is how far the surface under the fingertip moved. It prints both per step and
//! finger, averaged over the episodes.

use std::collections::BTreeMap;

use hand_sim::{TaskLayout, HAND_TASK_DOF, TASK_DOF};
use screwdriver::{HandContactModel, StepRecord, TaskAssets};
use screwdriver_lab::{fingertip_slip, read_trials, trials_path};

/// The task configuration of the measured hand joints and a true pose (cap 0).
fn config(hand: &[f64], rpy: &[f64; 3]) -> [f64; TASK_DOF] {
    let mut q = [0.0; TASK_DOF];
    q[..HAND_TASK_DOF].copy_from_slice(&hand[..HAND_TASK_DOF]);
    q[TaskLayout::ROLL] = rpy[0];
    q[TaskLayout::PITCH] = rpy[1];
    q[TaskLayout::YAW] = rpy[2];
    q
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "out/experiment".into()));
    let method = args.next().unwrap_or_else(|| "baseline".into());
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let model = &assets.model;
    let contacts = HandContactModel::new(model, &assets.composite);
    // (step, finger) -> (slip sum, surface travel sum, count), both in metres.
    let mut sums: BTreeMap<(usize, usize), (f64, f64, usize)> = BTreeMap::new();
    for trial in read_trials(&trials_path(&dir))? {
        for episode in trial.episodes.iter().filter(|e| e.method == method) {
            let s: &[StepRecord] = &episode.steps;
            for k in 1..s.len().saturating_sub(1) {
                let before = config(&s[k - 1].hand_q, &s[k].truth_rpy);
                let after = config(&s[k].hand_q, &s[k + 1].truth_rpy);
                let slips = fingertip_slip(model, &contacts, &before, &after)?;
                for (i, slip) in slips.iter().enumerate() {
                    if !(s[k - 1].contacts_held[i] && s[k].contacts_held[i]) {
                        continue;
                    }
                    let entry = sums.entry((k, i)).or_insert((0.0, 0.0, 0));
                    entry.0 += slip.slip;
                    entry.1 += slip.travel;
                    entry.2 += 1;
                }
            }
        }
    }
    println!(
        "{method} in {}: mean slip / mean travel of the surface under the fingertip (mm), per step",
        dir.display()
    );
    println!("step  index            middle           thumb");
    let steps: Vec<usize> = sums.keys().map(|(k, _)| *k).collect();
    let (first, last) = (
        steps.first().copied().unwrap_or(1),
        steps.last().copied().unwrap_or(0),
    );
    for k in first..=last {
        let cells: Vec<String> = (0..3)
            .map(|i| match sums.get(&(k, i)) {
                Some(&(slip, travel, n)) if n > 0 => format!(
                    "{:>5.2} / {:>5.2} ({n:>3})",
                    1e3 * slip / n as f64,
                    1e3 * travel / n as f64
                ),
                _ => format!("{:>16}", "-"),
            })
            .collect();
        println!("{k:>4}  {}", cells.join("  "));
    }
    Ok(())
}
