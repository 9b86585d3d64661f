//! The tasks and their stage schedules: the paper's 12-step turn, and the quarter turn in
//! stages with regrasps between the turns (the reference's screwdriver episode).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::contact_mode::ContactMode;
use crate::error::TaskError;
use crate::layout::EPISODE_STEPS;

/// Control steps of one regrasp stage: lift, move over the start-of-episode contact, place
/// (see [`crate::RegraspPhase`]).
pub const REGRASP_STEPS: usize = 3;

/// The yaw the quarter-turn tasks turn in all (rad; -pi/2, the reference goal).
pub const QUARTER_TURN: f64 = -std::f64::consts::FRAC_PI_2;

/// What an episode is asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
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
    QuarterTurnTwo,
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
    /// Every task, in report order.
    pub const ALL: [Task; 3] = [Task::Turn, Task::QuarterTurn, Task::QuarterTurnTwo];

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Task::Turn => "turn",
            Task::QuarterTurn => "quarter-turn",
            Task::QuarterTurnTwo => "quarter-turn-2",
        }
    }

    /// The yaw the whole episode aims to turn (rad).
    pub fn goal_yaw(self) -> f64 {
        QUARTER_TURN
    }

    /// Turn stages and the turn each asks for (rad).
    fn turns(self) -> (usize, f64) {
        match self {
            Task::Turn => (1, QUARTER_TURN),
            Task::QuarterTurn => (3, QUARTER_TURN / 3.0),
            Task::QuarterTurnTwo => (2, QUARTER_TURN / 2.0),
        }
    }

    /// The stages of the episode of `seed`. Turn: one 12-step turn. The quarter turns: the
    /// pregrasp, then turns of 12 steps with both regrasps between consecutive turns, their
    /// order drawn from `seed` (ChaCha8, so a seed names the same schedule on every build).
    pub fn schedule(self, seed: u64) -> Vec<Stage> {
        let (turns, turn) = self.turns();
        let turn_stage = Stage {
            mode: ContactMode::TURN,
            steps: EPISODE_STEPS,
            turn,
        };
        if self == Task::Turn {
            return vec![turn_stage];
        }
        let regrasp = |mode| Stage {
            mode,
            steps: REGRASP_STEPS,
            turn: 0.0,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SCHEDULE_SEED_SALT);
        let mut stages = vec![Stage {
            mode: ContactMode::PREGRASP,
            steps: 0,
            turn: 0.0,
        }];
        for k in 0..turns {
            if k > 0 {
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

    /// Control steps of the episode of any seed.
    pub fn total_steps(self) -> usize {
        self.schedule(0).iter().map(|s| s.steps).sum()
    }

    /// The context width the task's diffusion model must have: none for the turn (the
    /// paper's unconditioned model), the mode's flags and the stage's turn for the quarter
    /// turns ([`stage_context`]).
    pub fn context_dim(self) -> usize {
        match self {
            Task::Turn => 0,
            Task::QuarterTurn | Task::QuarterTurnTwo => STAGE_CONTEXT_DIM,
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

impl std::str::FromStr for Task {
    type Err = TaskError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Task::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| TaskError::Invalid {
                name: "task",
                reason: format!("`{s}` is not one of turn, quarter-turn, quarter-turn-2"),
            })
    }
}

impl std::fmt::Display for Task {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quarter_turn_is_the_references_schedule() {
        let mut orders = std::collections::HashSet::new();
        for seed in 0..40 {
            let s = Task::QuarterTurn.schedule(seed);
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
            assert_eq!(s, Task::QuarterTurn.schedule(seed), "seeded");
        }
        assert_eq!(orders.len(), 2, "both orders occur");
        let turns: f64 = Task::QuarterTurn.schedule(3).iter().map(|s| s.turn).sum();
        assert!((turns - QUARTER_TURN).abs() < 1e-12);
        assert_eq!(Task::QuarterTurn.total_steps(), 36 + 4 * REGRASP_STEPS);
    }

    #[test]
    fn the_short_schedule_and_the_turn() {
        let s = Task::QuarterTurnTwo.schedule(7);
        assert_eq!(s.len(), 5);
        assert_eq!(s[1].mode, ContactMode::TURN);
        assert!((s[1].turn - QUARTER_TURN / 2.0).abs() < 1e-12);
        assert_eq!(s[4].mode, ContactMode::TURN);
        let turn = Task::Turn.schedule(7);
        assert_eq!(turn.len(), 1);
        assert_eq!((turn[0].steps, turn[0].turn), (EPISODE_STEPS, QUARTER_TURN));
        assert_eq!(Task::Turn.context_dim(), 0);
        assert_eq!(Task::QuarterTurn.context_dim(), 4);
        assert_eq!(stage_context(&s[2]).len(), 4);
    }

    #[test]
    fn task_names_parse_and_an_unknown_one_is_refused() {
        for t in Task::ALL {
            assert_eq!(t.name().parse::<Task>().ok(), Some(t));
        }
        let Err(err) = "half-turn".parse::<Task>() else {
            panic!("parsed")
        };
        let err = err.to_string();
        assert!(
            err.contains("`half-turn`") && err.contains("quarter-turn"),
            "{err}"
        );
    }
}
