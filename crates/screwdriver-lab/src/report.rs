//! The campaign's summary: per-method statistics against the baseline, as Markdown and JSON.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use serde::Serialize;

use screwdriver::{
    median, stage_metrics, EpisodeRecord, Result, StageMetrics, TaskError, QUARTER_TURN,
};

use crate::chart::reads_ground_truth;
use crate::trial_record::TrialRecord;

/// One method's row of the summary table. "Turned" is minus the final yaw change, so that
/// turning in the goal's direction (negative yaw) is positive.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Method name.
    pub method: String,
    /// Trials with an episode of this method.
    pub trials: usize,
    /// Mean turned (rad).
    pub mean_turned: f64,
    /// 95% bootstrap interval of the mean turned (rad).
    pub turned_ci95: (f64, f64),
    /// Mean turned minus the baseline's, over the trials both ran (rad).
    pub improvement: f64,
    /// `improvement` over the baseline's mean turned (%).
    pub improvement_pct: f64,
    /// 95% paired bootstrap interval of `improvement` (rad): the trials are resampled, each
    /// with both its episodes, so the interval is of the per-trial differences' mean.
    pub improvement_ci95: (f64, f64),
    /// Share of trials where it turned more than the baseline (NaN if none is paired).
    pub win_share: f64,
    /// Share of episodes that dropped or tipped the screwdriver (NaN if none ran).
    pub drop_rate: f64,
    /// Share of (step, fingertip) pairs in contact after the step.
    pub contacts_held: f64,
    /// Mean fingertip normal force after each step, over every (step, fingertip) pair (N;
    /// NaN without steps).
    pub grip_n: f64,
    /// 95th percentile of the same forces (N).
    pub grip_p95_n: f64,
    /// Mean |third difference| of the measured hand joints over steps (rad per step^3).
    pub jerk: f64,
    /// Median per-step time of perception, planning, correction, and their sum (ms).
    pub median_ms: [f64; 4],
    /// Median computation of a whole episode (perception + planning + correction, ms).
    pub median_episode_ms: f64,
    /// Episodes that failed with an error.
    pub failures: usize,
    /// Share of episodes that ended within 0.1 rad of the quarter turn without a drop
    /// ([`EpisodeRecord::success`]).
    pub success: f64,
    /// The stage metrics, for a task in stages (None for the paper's turn).
    pub stages: Option<StageMetrics>,
}

/// Pose-estimation errors over every step of every episode (degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseErrors {
    /// Steps counted.
    pub steps: usize,
    /// Mean |roll error|.
    pub roll_deg: f64,
    /// Mean |pitch error|.
    pub pitch_deg: f64,
    /// Mean |yaw error| modulo the half-turn symmetry.
    pub yaw_deg: f64,
    /// 95th percentile of |yaw error|.
    pub yaw_p95_deg: f64,
    /// Share of the steps whose |yaw error| exceeds [`WRONG_BRANCH_DEG`].
    pub yaw_over_share: f64,
    /// Episodes counted (perception methods).
    pub episodes: usize,
    /// Episodes whose first frame's |yaw error| exceeds [`WRONG_BRANCH_DEG`].
    pub first_frames_over: usize,
    /// Distinct first frames (trials: every method of a trial sees the same first frame)
    /// whose |yaw error| exceeds [`WRONG_BRANCH_DEG`], and the trials counted.
    pub trials_first_frame_over: (usize, usize),
}

/// The |yaw error| (deg) beyond which an estimate is on a wrong branch of the handle's
/// near symmetry (10 deg: the nub bar is 10 mm thick at 20-50 mm from the axis).
pub const WRONG_BRANCH_DEG: f64 = 10.0;

/// An episode that failed with an error instead of running.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// Trial index.
    pub trial: usize,
    /// Method name.
    pub method: String,
    /// The error.
    pub error: String,
}

/// The whole summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Trials read.
    pub trials: usize,
    /// Every failed episode, by trial.
    pub failures: Vec<Failure>,
    /// One row per method, the baseline first if present.
    pub methods: Vec<MethodSummary>,
    /// Pose estimation.
    pub pose: PoseErrors,
}

fn turned(e: &EpisodeRecord) -> f64 {
    -e.final_yaw_change
}

/// The 95th percentile (the value at rank floor(0.95 n) of the sorted values; NaN if empty).
fn percentile_95(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(((v.len() as f64) * 0.95) as usize)
        .copied()
        .unwrap_or(f64::NAN)
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The 2.5% and 97.5% quantiles of the mean over 2000 seeded resamples.
pub fn bootstrap_ci95(values: &[f64], seed: u64) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let n = values.len();
    let mut means: Vec<f64> = (0..2000)
        .map(|_| (0..n).map(|_| values[rng.gen_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    (means[49], means[1949])
}

/// Mean |third difference| of the hand joints over an episode's steps.
pub fn jerk(e: &EpisodeRecord) -> f64 {
    let q: Vec<&Vec<f64>> = e.steps.iter().map(|s| &s.hand_q).collect();
    let mut total = 0.0;
    let mut count = 0usize;
    for w in q.windows(4) {
        let rows = w[0]
            .iter()
            .zip(w[1].iter())
            .zip(w[2].iter())
            .zip(w[3].iter());
        for (((a, b), c), d) in rows {
            total += (d - 3.0 * c + 3.0 * b - a).abs();
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        total / count as f64
    }
}

fn episode_of<'a>(t: &'a TrialRecord, method: &str) -> Option<&'a EpisodeRecord> {
    t.episodes.iter().find(|e| e.method == method)
}

/// Summarises trials for `methods` (names), the first being the reference for improvements;
/// `Err` if there is no trial or no method (nothing to summarise).
pub fn summarise(trials: &[TrialRecord], methods: &[String]) -> Result<Summary> {
    let Some(base) = methods.first() else {
        return Err(TaskError::Invalid {
            name: "summary",
            reason: "no method to summarise".into(),
        });
    };
    if trials.is_empty() {
        return Err(TaskError::Invalid {
            name: "summary",
            reason: "no trial is recorded".into(),
        });
    }
    let rows = methods
        .iter()
        .map(|m| method_summary(trials, m, base))
        .collect();
    let failures = trials
        .iter()
        .flat_map(|t| {
            t.failures.iter().map(|(method, error)| Failure {
                trial: t.trial,
                method: method.clone(),
                error: error.clone(),
            })
        })
        .collect();
    Ok(Summary {
        trials: trials.len(),
        failures,
        methods: rows,
        pose: pose_errors(trials),
    })
}

fn method_summary(trials: &[TrialRecord], method: &str, base: &str) -> MethodSummary {
    let eps: Vec<&EpisodeRecord> = trials
        .iter()
        .filter_map(|t| episode_of(t, method))
        .collect();
    let values: Vec<f64> = eps.iter().map(|e| turned(e)).collect();
    let paired: Vec<(f64, f64)> = trials
        .iter()
        .filter_map(|t| Some((turned(episode_of(t, method)?), turned(episode_of(t, base)?))))
        .collect();
    let differences: Vec<f64> = paired.iter().map(|(m, b)| m - b).collect();
    let improvement = mean(&differences);
    let base_mean = mean(&paired.iter().map(|p| p.1).collect::<Vec<_>>());
    let wins = paired.iter().filter(|(m, b)| m > b).count();
    let steps: Vec<&screwdriver::StepRecord> = eps.iter().flat_map(|e| &e.steps).collect();
    let forces: Vec<f64> = steps.iter().flat_map(|s| s.normal_forces).collect();
    let stage =
        |f: &dyn Fn(&screwdriver::StageMs) -> f64| median(steps.iter().map(|s| f(&s.ms)).collect());
    MethodSummary {
        method: method.to_string(),
        trials: eps.len(),
        mean_turned: mean(&values),
        turned_ci95: bootstrap_ci95(&values, 7),
        improvement,
        improvement_pct: 100.0 * improvement / base_mean.abs(),
        improvement_ci95: bootstrap_ci95(&differences, 11),
        win_share: wins as f64 / paired.len() as f64,
        drop_rate: eps.iter().filter(|e| e.dropped).count() as f64 / eps.len() as f64,
        contacts_held: mean(&eps.iter().map(|e| e.contact_share()).collect::<Vec<_>>()),
        grip_n: mean(&forces),
        grip_p95_n: percentile_95(&forces),
        jerk: mean(&eps.iter().map(|e| jerk(e)).collect::<Vec<_>>()),
        median_ms: [
            stage(&|m| m.perception),
            stage(&|m| m.plan),
            stage(&|m| m.correction),
            stage(&|m| m.compute()),
        ],
        median_episode_ms: median(
            eps.iter()
                .map(|e| e.steps.iter().map(|s| s.ms.compute()).sum())
                .collect(),
        ),
        failures: trials
            .iter()
            .map(|t| t.failures.iter().filter(|(m, _)| m == method).count())
            .sum(),
        success: eps.iter().filter(|e| e.success(QUARTER_TURN)).count() as f64 / eps.len() as f64,
        stages: stage_metrics(&eps, QUARTER_TURN),
    }
}

fn pose_errors(trials: &[TrialRecord]) -> PoseErrors {
    let steps: Vec<&screwdriver::StepRecord> = trials
        .iter()
        .flat_map(|t| &t.episodes)
        .filter(|e| !reads_ground_truth(&e.method))
        .flat_map(|e| &e.steps)
        .collect();
    let deg = |v: Vec<f64>| mean(&v).to_degrees();
    let yaw: Vec<f64> = steps.iter().map(|s| s.yaw_error.abs()).collect();
    let p95 = percentile_95(&yaw);
    let over = |e: f64| e.abs().to_degrees() > WRONG_BRANCH_DEG;
    // Per trial with a perception method, its episodes whose first frame is over.
    let first_over: Vec<(usize, usize)> = trials
        .iter()
        .map(|t| {
            let perceiving = t.episodes.iter().filter(|e| !reads_ground_truth(&e.method));
            let first_over = |e: &&screwdriver::EpisodeRecord| {
                e.steps.first().is_some_and(|s| over(s.yaw_error))
            };
            (
                perceiving.clone().count(),
                perceiving.filter(first_over).count(),
            )
        })
        .filter(|(episodes, _)| *episodes > 0)
        .collect();
    PoseErrors {
        yaw_over_share: yaw.iter().filter(|e| over(**e)).count() as f64 / yaw.len().max(1) as f64,
        episodes: first_over.iter().map(|(episodes, _)| episodes).sum(),
        first_frames_over: first_over.iter().map(|(_, over)| over).sum(),
        trials_first_frame_over: (
            first_over.iter().filter(|(_, over)| *over > 0).count(),
            first_over.len(),
        ),
        steps: steps.len(),
        roll_deg: deg(steps
            .iter()
            .map(|s| (s.estimate_rpy[0] - s.truth_rpy[0]).abs())
            .collect()),
        pitch_deg: deg(steps
            .iter()
            .map(|s| (s.estimate_rpy[1] - s.truth_rpy[1]).abs())
            .collect()),
        yaw_deg: deg(yaw),
        yaw_p95_deg: p95.to_degrees(),
    }
}

/// The paper's figure for a method, where it gives one.
fn paper_column(method: &str) -> &'static str {
    screwdriver::methods::built_in_named(method)
        .ok()
        .and_then(|m| m.paper())
        .map_or("", |p| p.summary)
}

/// `v` with `digits` decimals, "-" when it is not a number (no episode, or no record of it).
fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".to_string()
    }
}

/// Failures listed in the Markdown summary before "and N more".
const FAILURES_LISTED: usize = 20;

impl Summary {
    /// The table as Markdown: a line on the trials (and on failed episodes, listed after the
    /// pose line), a row per method; "-" where a method has no episode to measure.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "{} trials. Turned = minus the final yaw change (rad; the goal is 1.571).",
            self.trials
        );
        if !self.failures.is_empty() {
            s.push_str(&format!(
                " **{} episodes failed** (listed below the table).",
                self.failures.len()
            ));
        }
        s.push_str("\n\n| method | turned (95% CI) | vs baseline (95% CI) | wins | drops | contacts held | grip N: mean, p95 | jerk | ms/step: perception, plan, correction, total | ms/episode | failures | paper |\n");
        s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
        for (i, m) in self.methods.iter().enumerate() {
            s.push_str(&method_row(m, i == 0));
        }
        if self.methods.iter().any(|m| m.stages.is_some()) {
            s.push_str(&stage_table(&self.methods));
        }
        let p = &self.pose;
        s.push_str(&format!(
            "\nPose estimation over {} steps (perception methods): mean |roll error| {} deg, |pitch error| {} deg, |yaw error| (modulo the half turn) {} deg, 95th percentile {} deg; {}% of steps over {WRONG_BRANCH_DEG} deg. First frames over {WRONG_BRANCH_DEG} deg: {} of {} trials ({} of {} episodes).\n",
            p.steps, num(p.roll_deg, 3), num(p.pitch_deg, 3), num(p.yaw_deg, 2), num(p.yaw_p95_deg, 2),
            num(100.0 * p.yaw_over_share, 2), p.trials_first_frame_over.0, p.trials_first_frame_over.1,
            p.first_frames_over, p.episodes
        ));
        if !self.failures.is_empty() {
            s.push_str("\nFailed episodes:\n\n");
            for f in self.failures.iter().take(FAILURES_LISTED) {
                s.push_str(&format!("- trial {}, {}: {}\n", f.trial, f.method, f.error));
            }
            if self.failures.len() > FAILURES_LISTED {
                s.push_str(&format!(
                    "- and {} more (summary.json lists them all)\n",
                    self.failures.len() - FAILURES_LISTED
                ));
            }
        }
        s
    }
}

/// The quarter-turn table: success, drops by stage, the regrasps' disturbance and landing,
/// contacts held by the fingertips each stage holds.
fn stage_table(methods: &[MethodSummary]) -> String {
    let pct = |v: f64| {
        if v.is_finite() {
            format!("{:.1}%", 100.0 * v)
        } else {
            "-".to_string()
        }
    };
    let mut s = String::from("\nBy stage (success: final yaw within 0.1 rad of the goal, no drop; drops by the stage they happened in; a regrasp's |yaw| and |tilt| change; the lifted fingertips' landing error; contacts held by the fingertips the stage holds):\n\n| method | success | drops: turn, index regrasp, thumb-middle regrasp | regrasp abs yaw change (rad) | regrasp abs tilt change (deg) | landing error (mm) | contacts held: turns, regrasps |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for m in methods {
        let Some(st) = &m.stages else { continue };
        let drops: Vec<String> = st.drops_by_mode.iter().map(|(_, d)| pct(*d)).collect();
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {}, {} |\n",
            m.method,
            pct(st.success),
            drops.join(", "),
            num(st.regrasp_yaw_change, 3),
            num(st.regrasp_tilt_change.to_degrees(), 2),
            num(1e3 * st.landing_error_m, 1),
            pct(st.held_contacts.0),
            pct(st.held_contacts.1),
        ));
    }
    s
}

/// One method's row of the Markdown table; the reference row is not compared with itself.
fn method_row(m: &MethodSummary, reference: bool) -> String {
    let pct = |v: f64| {
        if v.is_finite() {
            format!("{:.1}%", 100.0 * v)
        } else {
            "-".to_string()
        }
    };
    let (versus, wins) = if reference || !m.improvement.is_finite() {
        ("-".to_string(), "-".to_string())
    } else {
        (
            format!(
                "{:+.3} ({:+.1}%; {:+.3}, {:+.3})",
                m.improvement, m.improvement_pct, m.improvement_ci95.0, m.improvement_ci95.1
            ),
            pct(m.win_share),
        )
    };
    let turned = if m.mean_turned.is_finite() {
        format!(
            "{:.3} ({:.3}, {:.3})",
            m.mean_turned, m.turned_ci95.0, m.turned_ci95.1
        )
    } else {
        "-".to_string()
    };
    format!(
        "| {} | {turned} | {versus} | {wins} | {} | {} | {}, {} | {} | {}, {}, {}, {} | {} | {} | {} |\n",
        m.method,
        pct(m.drop_rate),
        pct(m.contacts_held),
        num(m.grip_n, 1),
        num(m.grip_p95_n, 1),
        num(m.jerk, 4),
        num(m.median_ms[0], 1),
        num(m.median_ms[1], 1),
        num(m.median_ms[2], 2),
        num(m.median_ms[3], 1),
        num(m.median_episode_ms, 0),
        m.failures,
        paper_column(&m.method)
    )
}
