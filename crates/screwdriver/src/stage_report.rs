//! Stage by stage: what each stage of an episode did (its turn, the tilt it caused, the
//! contacts it held, where the lifted fingertips landed), and the quarter-turn metrics of a
//! method over a campaign.

use serde::Serialize;

use crate::contact_mode::ContactMode;
use crate::record::EpisodeRecord;

/// How close to the goal the final yaw must be for a success (rad; 0.1).
pub const SUCCESS_TOLERANCE: f64 = 0.1;

/// One stage of one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageSummary {
    /// Index in the episode's schedule.
    pub stage: usize,
    /// Its contact mode.
    pub mode: ContactMode,
    /// Steps run.
    pub steps: usize,
    /// True yaw change over the stage (rad).
    pub yaw_change: f64,
    /// Change of the true tilt, hypot(roll, pitch), over the stage (rad).
    pub tilt_change: f64,
    /// Share of (step, held fingertip) pairs in contact after the step.
    pub held_contacts: f64,
    /// The regrasp's landing error ([`crate::StepRecord::landing_error_m`]; m).
    pub landing_error_m: Option<f64>,
    /// Whether the episode dropped the screwdriver in this stage.
    pub dropped: bool,
}

fn tilt(rpy: &[f64; 3]) -> f64 {
    rpy[0].hypot(rpy[1])
}

impl EpisodeRecord {
    /// The stages run, in order (a stage without steps, the pregrasp, is not listed).
    pub fn stage_summaries(&self) -> Vec<StageSummary> {
        let mut out: Vec<StageSummary> = Vec::new();
        let mut starts: Vec<f64> = Vec::new();
        for s in &self.steps {
            if out.last().is_none_or(|l| l.stage != s.stage) {
                starts.push(tilt(&s.truth_rpy));
                out.push(StageSummary {
                    stage: s.stage,
                    mode: s.mode,
                    steps: 0,
                    yaw_change: 0.0,
                    tilt_change: 0.0,
                    held_contacts: 0.0,
                    landing_error_m: None,
                    dropped: false,
                });
            }
            let Some(last) = out.last_mut() else { continue };
            last.steps += 1;
            last.yaw_change += s.yaw_change;
            let held = (0..3).filter(|&f| s.mode.in_contact[f]);
            let (n, touching) = held.fold((0, 0), |(n, t), f| {
                (n + 1, t + usize::from(s.contacts_held[f]))
            });
            last.held_contacts += if n == 0 {
                1.0
            } else {
                touching as f64 / n as f64
            };
            last.landing_error_m = s.landing_error_m.or(last.landing_error_m);
            last.dropped = s.dropped;
        }
        let n = out.len();
        for k in 0..n {
            let end = starts.get(k + 1).copied().unwrap_or(self.final_tilt);
            out[k].tilt_change = end - starts[k];
            out[k].held_contacts /= out[k].steps.max(1) as f64;
        }
        out
    }

    /// Whether the episode ended within [`SUCCESS_TOLERANCE`] of `goal_yaw` (rad) without a
    /// drop.
    pub fn success(&self, goal_yaw: f64) -> bool {
        !self.dropped && (self.final_yaw_change - goal_yaw).abs() <= SUCCESS_TOLERANCE
    }
}

/// A method's quarter-turn metrics over a campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageMetrics {
    /// Share of episodes that succeeded ([`EpisodeRecord::success`] for the quarter turn).
    pub success: f64,
    /// Drops by the mode of the stage they happened in (turn, index-regrasp,
    /// thumb-middle-regrasp), as shares of the episodes.
    pub drops_by_mode: Vec<(String, f64)>,
    /// Mean |yaw change| over a regrasp (rad).
    pub regrasp_yaw_change: f64,
    /// Mean |tilt change| over a regrasp (rad).
    pub regrasp_tilt_change: f64,
    /// Mean landing error of the lifted fingertips after a regrasp (m).
    pub landing_error_m: f64,
    /// Share of (step, held fingertip) pairs in contact, in turns and in regrasps.
    pub held_contacts: (f64, f64),
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The metrics of `episodes` against the goal `goal_yaw` (rad); None if no episode has more
/// than one stage (the paper's turn).
pub fn stage_metrics(episodes: &[&EpisodeRecord], goal_yaw: f64) -> Option<StageMetrics> {
    if !episodes.iter().any(|e| e.steps.iter().any(|s| s.stage > 0)) {
        return None;
    }
    let n = episodes.len().max(1) as f64;
    let stages: Vec<StageSummary> = episodes.iter().flat_map(|e| e.stage_summaries()).collect();
    let regrasps = || stages.iter().filter(|s| s.mode.lifts_any());
    let modes = [
        ContactMode::TURN,
        ContactMode::INDEX_REGRASP,
        ContactMode::THUMB_MIDDLE_REGRASP,
    ];
    Some(StageMetrics {
        success: episodes.iter().filter(|e| e.success(goal_yaw)).count() as f64 / n,
        drops_by_mode: modes
            .iter()
            .map(|m| {
                let d = stages.iter().filter(|s| s.dropped && s.mode == *m).count();
                (m.name().to_string(), d as f64 / n)
            })
            .collect(),
        regrasp_yaw_change: mean(regrasps().map(|s| s.yaw_change.abs())),
        regrasp_tilt_change: mean(regrasps().map(|s| s.tilt_change.abs())),
        landing_error_m: mean(regrasps().filter_map(|s| s.landing_error_m)),
        held_contacts: (
            mean(
                stages
                    .iter()
                    .filter(|s| !s.mode.lifts_any())
                    .map(|s| s.held_contacts),
            ),
            mean(regrasps().map(|s| s.held_contacts)),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{StageMs, StepRecord};

    fn step(step: usize, stage: usize, mode: ContactMode, yaw_change: f64) -> StepRecord {
        StepRecord {
            step,
            truth_rpy: [0.01 * step as f64, 0.0, 0.0],
            estimate_rpy: [0.0; 3],
            yaw_error: 0.0,
            yaw_change,
            contacts_held: mode.in_contact,
            normal_forces: [0.0; 3],
            dropped: false,
            handle_top_offset: 0.0,
            hand_q: vec![0.0; 12],
            lp_eta: None,
            projection: None,
            fitness: 1.0,
            ms: StageMs::default(),
            stage,
            mode,
            landing_error_m: None,
            world_status: None,
        }
    }

    #[test]
    fn stages_sum_their_steps_and_a_drop_counts_in_its_stage() {
        let mut steps = vec![
            step(0, 1, ContactMode::TURN, -0.2),
            step(1, 1, ContactMode::TURN, -0.3),
            step(2, 2, ContactMode::INDEX_REGRASP, 0.05),
            step(3, 2, ContactMode::INDEX_REGRASP, 0.01),
            step(4, 3, ContactMode::TURN, -0.1),
        ];
        steps[3].landing_error_m = Some(0.002);
        steps[4].contacts_held = [true, false, true];
        steps[4].dropped = true;
        let record = EpisodeRecord {
            method: "expert".into(),
            seed: 0,
            noise_seed: 0,
            final_yaw_change: steps.iter().map(|s| s.yaw_change).sum(),
            steps,
            dropped: true,
            plan: None,
            final_tilt: 0.08,
        };
        let s = record.stage_summaries();
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].stage, s[0].steps), (1, 2));
        assert!((s[0].yaw_change + 0.5).abs() < 1e-12);
        assert!(
            (s[0].tilt_change - 0.02).abs() < 1e-12,
            "tilt at step 2 minus step 0"
        );
        assert_eq!(s[1].mode, ContactMode::INDEX_REGRASP);
        assert_eq!(s[1].landing_error_m, Some(0.002));
        assert!((s[1].held_contacts - 1.0).abs() < 1e-12);
        assert!((s[2].held_contacts - 2.0 / 3.0).abs() < 1e-12);
        assert!(
            (s[2].tilt_change - (0.08 - 0.04)).abs() < 1e-12,
            "to the final tilt"
        );
        assert!(s[2].dropped && !s[0].dropped);
        assert!(!record.success(-0.54), "a drop is no success");
        let m = stage_metrics(&[&record], -0.54).unwrap();
        assert_eq!(m.drops_by_mode[0], ("turn".to_string(), 1.0));
        assert!((m.regrasp_yaw_change - 0.06).abs() < 1e-12);
        assert!((m.landing_error_m - 0.002).abs() < 1e-12);
        let whole = EpisodeRecord {
            dropped: false,
            ..record.clone()
        };
        assert!(whole.success(-0.54 + 0.09) && !whole.success(-0.54 + 0.11));
    }
}
