//! The report's figures (PNG): the paper's Fig. 7-8, 9-10, 11-12, and contact persistence.

use std::path::{Path, PathBuf};

use crate::campaign::TrialRecord;
use crate::error::Result;
use crate::plot::{Canvas, Panel, Rgb, PALETTE};
use crate::pose_tracker::nearest_branch;
use crate::record::EpisodeRecord;

/// A method's colour in every figure: baseline blue, projection orange, lp-ds green, both
/// red, expert purple, others (tracking) grey.
pub fn colour(method: &str) -> Rgb {
    match method {
        "baseline" => PALETTE[0],
        "projection" => PALETTE[1],
        "lp-ds" => PALETTE[2],
        "both" => PALETTE[3],
        "expert" => PALETTE[4],
        "upright" => PALETTE[6],
        _ => PALETTE[5],
    }
}

/// The colour's name, for titles.
pub fn colour_name(method: &str) -> &'static str {
    match method {
        "baseline" => "BLUE",
        "projection" => "ORANGE",
        "lp-ds" => "GREEN",
        "both" => "RED",
        "expert" => "PURPLE",
        "upright" => "BROWN",
        _ => "GREY",
    }
}

fn episode<'a>(t: &'a TrialRecord, method: &str) -> Option<&'a EpisodeRecord> {
    t.episodes.iter().find(|e| e.method == method)
}

/// The longest episode's step count (0 without episodes).
fn max_steps(trials: &[TrialRecord]) -> usize {
    trials
        .iter()
        .flat_map(|t| &t.episodes)
        .map(|e| e.steps.len())
        .max()
        .unwrap_or(0)
}

/// Mean turned per step (minus the yaw change) over the episodes that reached each step.
fn per_step_turn(trials: &[TrialRecord], method: &str, steps: usize) -> Vec<(f64, f64)> {
    (0..steps)
        .filter_map(|k| {
            let v: Vec<f64> = trials
                .iter()
                .filter_map(|t| episode(t, method)?.steps.get(k).map(|s| -s.yaw_change))
                .collect();
            (!v.is_empty()).then(|| (k as f64, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

/// The running sum of [`per_step_turn`]: the mean turned so far at each step.
fn cumulative_turn(trials: &[TrialRecord], method: &str, steps: usize) -> Vec<(f64, f64)> {
    let mut total = 0.0;
    per_step_turn(trials, method, steps)
        .into_iter()
        .map(|(k, v)| {
            total += v;
            (k, total)
        })
        .collect()
}

const W: usize = 1000;
const PANEL_H: usize = 240;
const LEFT: usize = 90;
const GAP: usize = 60;

fn rect(row: usize) -> (usize, usize, usize, usize) {
    (
        LEFT,
        GAP / 2 + 10 + row * (PANEL_H + GAP),
        W - LEFT - 20,
        PANEL_H,
    )
}

fn canvas(rows: usize) -> Canvas {
    Canvas::new(W, GAP / 2 + 10 + rows * (PANEL_H + GAP))
}

/// Fig. 7-8: estimated (orange) and true (blue) roll, pitch, yaw (rad) over the steps of the
/// first `method` episode without a drop; yaw truth on the estimate's half-turn branch.
pub fn pose_figure(trials: &[TrialRecord], method: &str, path: &Path) -> Result<bool> {
    let full = trials
        .iter()
        .filter_map(|t| episode(t, method).map(|e| (t.trial, e)))
        .find(|(_, e)| !e.dropped)
        .or_else(|| {
            trials
                .first()
                .and_then(|t| episode(t, method).map(|e| (t.trial, e)))
        });
    let Some((trial, e)) = full else {
        return Ok(false);
    };
    let mut c = canvas(3);
    let n = e.steps.len().max(2) as f64 - 1.0;
    for axis in 0..3 {
        let truth: Vec<(f64, f64)> = e
            .steps
            .iter()
            .map(|s| {
                let v = if axis == 2 {
                    nearest_branch(s.truth_rpy[2], s.estimate_rpy[2], 2)
                } else {
                    s.truth_rpy[axis]
                };
                (s.step as f64, v)
            })
            .collect();
        let est: Vec<(f64, f64)> = e
            .steps
            .iter()
            .map(|s| (s.step as f64, s.estimate_rpy[axis]))
            .collect();
        let all: Vec<f64> = truth.iter().chain(&est).map(|p| p.1).collect();
        let p = Panel::fitted(rect(axis), (0.0, n), &all, axis < 2);
        c.axes(&p);
        let name = ["ROLL", "PITCH", "YAW"][axis];
        c.labels(
            &p,
            &format!("{name} (RAD) VS STEP, {method} TRIAL {trial}: TRUTH BLUE, ESTIMATE ORANGE"),
        );
        c.line(&p, &truth, PALETTE[0]);
        c.points(&p, &truth, PALETTE[0]);
        c.line(&p, &est, PALETTE[1]);
        c.points(&p, &est, PALETTE[1]);
    }
    c.save(path)?;
    Ok(true)
}

/// Fig. 9-10 or 11-12: per trial, turned(`method`) - turned(baseline) as bars (top), and the
/// mean turned per step of the baseline and `method` (bottom).
pub fn paired_figure(trials: &[TrialRecord], method: &str, path: &Path) -> Result<bool> {
    let diffs: Vec<(f64, f64)> = trials
        .iter()
        .filter_map(|t| {
            let (m, b) = (episode(t, method)?, episode(t, "baseline")?);
            Some((t.trial as f64, b.final_yaw_change - m.final_yaw_change))
        })
        .collect();
    if diffs.is_empty() {
        return Ok(false);
    }
    let mut c = canvas(2);
    let n = trials.len() as f64;
    let values: Vec<f64> = diffs.iter().map(|d| d.1).collect();
    let top = Panel::fitted(rect(0), (-1.0, n), &values, true);
    c.axes(&top);
    c.labels(
        &top,
        &format!("TURNED {method} MINUS BASELINE (RAD) PER TRIAL: GREEN MORE, RED LESS"),
    );
    let pos: Vec<(f64, f64)> = diffs.iter().copied().filter(|d| d.1 >= 0.0).collect();
    let neg: Vec<(f64, f64)> = diffs.iter().copied().filter(|d| d.1 < 0.0).collect();
    c.bars(&top, &pos, 0.7, PALETTE[2]);
    c.bars(&top, &neg, 0.7, PALETTE[3]);
    let steps = max_steps(trials).max(1);
    let base = per_step_turn(trials, "baseline", steps);
    let other = per_step_turn(trials, method, steps);
    let all: Vec<f64> = base.iter().chain(&other).map(|p| p.1).collect();
    let bottom = Panel::fitted(rect(1), (0.0, steps.max(2) as f64 - 1.0), &all, true);
    c.axes(&bottom);
    c.labels(
        &bottom,
        &format!(
            "MEAN TURN PER STEP (RAD) VS STEP: BASELINE BLUE, {method} {}",
            colour_name(method)
        ),
    );
    for (series, m) in [(&base, "baseline"), (&other, method)] {
        c.line(&bottom, series, colour(m));
        c.points(&bottom, series, colour(m));
    }
    c.save(path)?;
    Ok(true)
}

/// Contact persistence: the share of fingertips touching after each step, per method (top),
/// and the mean turned so far per step (bottom).
pub fn contacts_figure(trials: &[TrialRecord], methods: &[String], path: &Path) -> Result<bool> {
    let steps = max_steps(trials);
    if steps == 0 {
        return Ok(false);
    }
    let mut c = canvas(2);
    let top = Panel {
        rect: rect(0),
        x: (0.0, steps.max(2) as f64 - 1.0),
        y: (0.0, 1.0),
    };
    c.axes(&top);
    c.labels(
        &top,
        "SHARE OF FINGERTIPS IN CONTACT AFTER EACH STEP, PER METHOD",
    );
    let mut cumulative = Vec::new();
    for m in methods {
        let share: Vec<(f64, f64)> = (0..steps)
            .filter_map(|k| {
                let v: Vec<f64> = trials
                    .iter()
                    .filter_map(|t| episode(t, m)?.steps.get(k))
                    .map(|s| s.contacts_held.iter().filter(|&&x| x).count() as f64 / 3.0)
                    .collect();
                (!v.is_empty()).then(|| (k as f64, v.iter().sum::<f64>() / v.len() as f64))
            })
            .collect();
        c.line(&top, &share, colour(m));
        cumulative.push((m.clone(), cumulative_turn(trials, m, steps)));
    }
    let all: Vec<f64> = cumulative
        .iter()
        .flat_map(|(_, v)| v.iter().map(|p| p.1))
        .collect();
    let bottom = Panel::fitted(rect(1), (0.0, steps.max(2) as f64 - 1.0), &all, true);
    c.axes(&bottom);
    c.labels(&bottom, "MEAN TURNED SO FAR (RAD) VS STEP, PER METHOD");
    for (m, series) in &cumulative {
        c.line(&bottom, series, colour(m));
    }
    c.save(path)?;
    Ok(true)
}

/// The quarter turn: the mean turned so far (rad) against the step, per method, over the
/// episodes that reached the step (a dropped episode leaves the mean), the steps of the
/// regrasps shaded grey (their place in the schedule is the same for every seed). `false`
/// (nothing written) for episodes of one stage.
pub fn stages_figure(trials: &[TrialRecord], methods: &[String], path: &Path) -> Result<bool> {
    let longest = trials
        .iter()
        .flat_map(|t| &t.episodes)
        .max_by_key(|e| e.steps.len());
    let Some(longest) = longest.filter(|e| e.steps.iter().any(|s| s.stage > 0)) else {
        return Ok(false);
    };
    let steps = longest.steps.len();
    let series: Vec<(String, Vec<(f64, f64)>)> = methods
        .iter()
        .map(|m| (m.clone(), cumulative_turn(trials, m, steps)))
        .collect();
    let mut all: Vec<f64> = series
        .iter()
        .flat_map(|(_, v)| v.iter().map(|p| p.1))
        .collect();
    all.push(0.0);
    let mut c = canvas(1);
    let p = Panel::fitted(rect(0), (0.0, steps.max(2) as f64 - 1.0), &all, true);
    let shade = [225, 225, 225];
    for st in longest.steps.iter().filter(|s| s.mode.lifts_any()) {
        let x = st.step as f64;
        c.bars(&p, &[(x, p.y.1), (x, p.y.0)], 1.0, shade);
    }
    c.axes(&p);
    c.labels(&p, "TURNED SO FAR (RAD) VS STEP, REGRASPS SHADED");
    // The legend: each method's name in its colour, in a row under the panel.
    let (left, top, _, height) = p.rect;
    let mut x = left;
    for m in methods {
        let name = m.to_uppercase();
        c.text(x, top + height + 30, &name, colour(m));
        x += Canvas::text_width(&name) + 24;
    }
    for (m, xy) in &series {
        c.line(&p, xy, colour(m));
        c.points(&p, xy, colour(m));
    }
    c.save(path)?;
    Ok(true)
}

/// Writes every figure that the methods present allow into `dir`; returns the files written.
pub fn write_figures(
    trials: &[TrialRecord],
    methods: &[String],
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let pose_method = methods
        .iter()
        .find(|m| *m != "expert")
        .cloned()
        .unwrap_or_default();
    let p = dir.join("fig7_8_pose.png");
    if pose_figure(trials, &pose_method, &p)? {
        out.push(p);
    }
    for (m, name) in [
        ("projection", "fig9_10_projection.png"),
        ("lp-ds", "fig11_12_lp_ds.png"),
    ] {
        let p = dir.join(name);
        if methods.iter().any(|x| x == m) && paired_figure(trials, m, &p)? {
            out.push(p);
        }
    }
    let p = dir.join("contacts.png");
    if contacts_figure(trials, methods, &p)? {
        out.push(p);
    }
    let p = dir.join("quarter_turn_stages.png");
    if stages_figure(trials, methods, &p)? {
        out.push(p);
    }
    Ok(out)
}
