//! The tasks and their stage schedules: the paper's 12-step turn, and the quarter turn in
//! stages with regrasps between the turns (the reference's screwdriver episode). Every task is
//! one kind of data ([`TaskSpec`]) run by the same loop, expert and demo collector.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use strum::{Display, EnumIter, EnumString, IntoStaticStr, VariantNames};

use crate::contact_mode::ContactMode;

/// Control steps of one regrasp stage: lift, move over the start-of-episode contact, place
/// (see [`crate::RegraspPhase`]).
pub const REGRASP_STEPS: usize = 3;

/// The yaw every task turns in all (rad; -pi/2, the reference goal).
pub const QUARTER_TURN: f64 = -std::f64::consts::FRAC_PI_2;

/// What an episode is asked to do. Its name (`turn`, `quarter-turn`, `quarter-turn-2`) is the
/// same on the command line, in files and in `Display`.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Default,
    Serialize,
    Deserialize,
    Display,
    EnumString,
    EnumIter,
    IntoStaticStr,
    VariantNames,
)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum Task {
    /// The paper's protocol (the default): one grasp, 12 steps, aiming for -pi/2.
    #[default]
    Turn,
    /// The reference's screwdriver episode: the pregrasp, then three turns of 12 steps, each
    /// aiming for pi/6 past the yaw it starts at, with two regrasps in a seeded random order
    /// between turns.
    QuarterTurn,
    /// The shorter schedule: two turns of pi/4 (within one grasp's reach here) with the two
    /// regrasps between them.
    #[serde(rename = "quarter-turn-2")]
    #[strum(serialize = "quarter-turn-2")]
    QuarterTurnTwo,
}

/// What a task is, as data: everything the loop, the expert, the demo collector and the
/// trainer need to know of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TaskSpec {
    /// Turn stages.
    pub turns: usize,
    /// The yaw the whole episode turns (rad), shared evenly by the turn stages.
    pub goal_yaw: f64,
    /// Whether the episode starts with the pregrasp stage (the world's grasp closing at
    /// reset, no control step) and puts both regrasps between consecutive turns.
    pub regrasps: bool,
    /// Whether the task's diffusion model is conditioned on the stage ([`stage_context`]).
    pub conditioned: bool,
    /// The shipped model's directory under the assets directory.
    pub model_dir: &'static str,
}

/// One stage of an episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stage {
    /// Which fingertips hold the screwdriver through the stage.
    pub mode: ContactMode,
    /// Control steps (1 s each; 0 for the pregrasp, which is the world's grasp closing at
    /// reset).
    pub steps: usize,
    /// The yaw the stage aims to turn past the yaw it starts at (rad; 0 for a regrasp).
    pub turn: f64,
}

impl Task {
    /// Its name (command line, files, records).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The task as data.
    pub fn spec(self) -> TaskSpec {
        let (turns, regrasps) = match self {
            Task::Turn => (1, false),
            Task::QuarterTurn => (3, true),
            Task::QuarterTurnTwo => (2, true),
        };
        TaskSpec {
            turns,
            goal_yaw: QUARTER_TURN,
            regrasps,
            conditioned: regrasps,
            model_dir: if regrasps {
                "model-quarter-turn"
            } else {
                "model"
            },
        }
    }

    /// The yaw the whole episode aims to turn (rad).
    pub fn goal_yaw(self) -> f64 {
        self.spec().goal_yaw
    }

    /// The stages of the episode of `seed`, each turn `turn_steps` long
    /// ([`TaskSpec::schedule`]).
    pub fn schedule(self, seed: u64, turn_steps: usize) -> Vec<Stage> {
        self.spec().schedule(seed, turn_steps)
    }

    /// Control steps of an episode with turns of `turn_steps`.
    pub fn total_steps(self, turn_steps: usize) -> usize {
        self.schedule(0, turn_steps).iter().map(|s| s.steps).sum()
    }

    /// The context width the task's diffusion model must have: none for the turn (the
    /// paper's unconditioned model), the mode's flags and the stage's turn for the quarter
    /// turns ([`stage_context`]).
    pub fn context_dim(self) -> usize {
        self.spec().context_dim()
    }
}

impl TaskSpec {
    /// The execution the task's loop runs by default: the plan tracked in closed loop for a
    /// task with regrasps (chosen on the quarter turn's validation trials, docs/RESULTS.md
    /// "Quarter turn"), the plan's own joints, the paper's open loop, for the one-grasp turn.
    pub fn default_execution(&self) -> crate::execution::Execution {
        if self.regrasps {
            crate::execution::Execution::Tracked
        } else {
            crate::execution::Execution::Planned
        }
    }

    /// The stages of the episode of `seed`: the pregrasp if the task regrasps, then `turns`
    /// turns of `turn_steps` steps sharing the goal evenly, with both regrasps between
    /// consecutive turns in an order drawn from `seed` (ChaCha8, so a seed names the same
    /// schedule on every build).
    pub fn schedule(&self, seed: u64, turn_steps: usize) -> Vec<Stage> {
        let turn_stage = Stage {
            mode: ContactMode::TURN,
            steps: turn_steps,
            turn: self.goal_yaw / self.turns.max(1) as f64,
        };
        let regrasp = |mode| Stage {
            mode,
            steps: REGRASP_STEPS,
            turn: 0.0,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SCHEDULE_SEED_SALT);
        let mut stages = Vec::new();
        if self.regrasps {
            stages.push(Stage {
                mode: ContactMode::PREGRASP,
                steps: 0,
                turn: 0.0,
            });
        }
        for k in 0..self.turns {
            if k > 0 && self.regrasps {
                let mut pair = [
                    ContactMode::INDEX_REGRASP,
                    ContactMode::THUMB_MIDDLE_REGRASP,
                ];
                if rng.gen_bool(0.5) {
                    pair.swap(0, 1);
                }
                stages.extend(pair.map(regrasp));
            }
            stages.push(turn_stage);
        }
        stages
    }

    /// The width of the model's context ([`STAGE_CONTEXT_DIM`] if conditioned, else 0).
    pub fn context_dim(&self) -> usize {
        if self.conditioned {
            STAGE_CONTEXT_DIM
        } else {
            0
        }
    }

    /// The diffusion context of `stage` for this task's model (empty if unconditioned).
    pub fn context(&self, stage: &Stage) -> Vec<f64> {
        if self.conditioned {
            stage_context(stage)
        } else {
            Vec::new()
        }
    }
}

/// Salt of the schedule's seed, so the regrasp order is not correlated with the initial state
/// drawn from the same trial seed.
const SCHEDULE_SEED_SALT: u64 = 0x005e_ed0f_5c4e_d01e;

/// Values of [`stage_context`]: the three contact flags and the stage's turn.
pub const STAGE_CONTEXT_DIM: usize = ContactMode::WIDTH + 1;

/// The diffusion model's context for a stage: the mode's flags (+1 held, -1 lifted) and the
/// turn the stage aims for (rad).
pub fn stage_context(stage: &Stage) -> Vec<f64> {
    let mut c = stage.mode.flags().to_vec();
    c.push(stage.turn);
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::EPISODE_STEPS;
    use strum::IntoEnumIterator;

    #[test]
    fn the_quarter_turn_is_the_references_schedule() {
        let mut orders = std::collections::HashSet::new();
        for seed in 0..40 {
            let s = Task::QuarterTurn.schedule(seed, EPISODE_STEPS);
            let modes: Vec<_> = s.iter().map(|st| st.mode).collect();
            assert_eq!(
                s.len(),
                8,
                "pregrasp, turn, 2 regrasps, turn, 2 regrasps, turn"
            );
            assert_eq!(modes[0], ContactMode::PREGRASP);
            assert_eq!(s[0].steps, 0);
            for k in [1, 4, 7] {
                assert_eq!(modes[k], ContactMode::TURN);
                assert_eq!(s[k].steps, EPISODE_STEPS);
                assert!((s[k].turn - QUARTER_TURN / 3.0).abs() < 1e-12);
            }
            for pair in [[2, 3], [5, 6]] {
                let mut both = [modes[pair[0]], modes[pair[1]]];
                orders.insert(both);
                both.sort_by_key(|m| m.name());
                assert_eq!(
                    both,
                    [
                        ContactMode::INDEX_REGRASP,
                        ContactMode::THUMB_MIDDLE_REGRASP
                    ]
                );
                assert!(pair
                    .iter()
                    .all(|&k| s[k].steps == REGRASP_STEPS && s[k].turn == 0.0));
            }
            assert_eq!(s, Task::QuarterTurn.schedule(seed, EPISODE_STEPS), "seeded");
        }
        assert_eq!(orders.len(), 2, "both orders occur");
        let turns: f64 = Task::QuarterTurn
            .schedule(3, EPISODE_STEPS)
            .iter()
            .map(|s| s.turn)
            .sum();
        assert!((turns - QUARTER_TURN).abs() < 1e-12);
        assert_eq!(
            Task::QuarterTurn.total_steps(EPISODE_STEPS),
            36 + 4 * REGRASP_STEPS
        );
    }

    #[test]
    fn the_short_schedule_and_the_turn() {
        let s = Task::QuarterTurnTwo.schedule(7, EPISODE_STEPS);
        assert_eq!(s.len(), 5);
        assert_eq!(s[1].mode, ContactMode::TURN);
        assert!((s[1].turn - QUARTER_TURN / 2.0).abs() < 1e-12);
        assert_eq!(s[4].mode, ContactMode::TURN);
        let turn = Task::Turn.schedule(7, EPISODE_STEPS);
        assert_eq!(turn.len(), 1);
        assert_eq!((turn[0].steps, turn[0].turn), (EPISODE_STEPS, QUARTER_TURN));
        assert_eq!(Task::Turn.schedule(7, 3)[0].steps, 3);
        assert_eq!(Task::Turn.context_dim(), 0);
        assert_eq!(Task::QuarterTurn.context_dim(), 4);
        assert_eq!(stage_context(&s[2]).len(), 4);
        assert!(Task::Turn.spec().context(&turn[0]).is_empty());
    }

    #[test]
    fn task_names_are_one_table_for_parsing_display_and_files() {
        for t in Task::iter() {
            assert_eq!(t.name().parse::<Task>().ok(), Some(t));
            assert_eq!(t.to_string(), t.name());
            let json = serde_json::to_string(&t).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", t.name()));
        }
        assert_eq!(Task::VARIANTS, ["turn", "quarter-turn", "quarter-turn-2"]);
        assert!("half-turn".parse::<Task>().is_err());
    }
}
