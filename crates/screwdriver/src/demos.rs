//! Expert demonstrations: the closed loop running the expert (ground truth, no camera) with
//! an observer, [`DemoRecorder`], that writes each stage's trajectory. One collector serves
//! every task: the paper's turn is a one-stage schedule.

use hand_sim::{TaskLayout, HAND_TASK_DOF, TASK_DOF};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::closed_loop::{ClosedLoop, RunOptions};
use crate::demo_file::{DemoEpisode, DemoFile, DEMO_FORMAT_VERSION};
use crate::episode_run::Perception;
use crate::error::{Result, TaskError};
use crate::layout::{TrajectoryRow, FORCE_DIM, HORIZON, STEP_DIM};
use crate::loop_config::LoopConfig;
use crate::methods::{built_in, Command, Method};
use crate::observer::{ControlUpdate, StepObserver};
use crate::planner::NoPlanner;
use crate::record::StepRecord;
use crate::seeds::Seeds;
use crate::task::{Stage, TaskSpec, REGRASP_STEPS};
use crate::task_world::{canonical_state, half_turn_shift, TaskAssets};

/// One expert episode's demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoRun {
    /// Seed of the initial state (and of the regrasp order).
    pub seed: u64,
    /// One trajectory per stage run with steps (the pregrasp has none), in order; a turn in
    /// which the expert put back a lost fingertip is split into the turn so far (not kept),
    /// the recovery (its own contact mode) and the rest of the turn.
    pub stages: Vec<DemoEpisode>,
    /// Final yaw minus initial yaw (rad, ground truth).
    pub yaw_change: f64,
    /// Whether the screwdriver dropped (or the world failed).
    pub dropped: bool,
}

/// Runs `episodes` expert episodes of `config`'s task (its expert settings and turn-goal
/// rule) with seeds `first_seed..` in parallel, in fresh worlds of the assets' engine; every
/// stage's trajectory goes into the file (kept or not). `on_done` is called after each
/// episode. An episode whose world fails is recorded as one dropped, empty trajectory. `Err`
/// if there is no episode or the seeds would pass `u64::MAX`.
pub fn collect_demos(
    assets: &TaskAssets,
    config: &LoopConfig,
    (episodes, first_seed): (usize, u64),
    on_done: &(dyn Fn(&DemoRun) + Sync),
) -> Result<DemoFile> {
    demo_seeds(episodes, first_seed)?;
    let task = config.task;
    let closed_loop = ClosedLoop::new(assets, &NoPlanner, config.clone());
    let method = reference_method()?;
    let runs: Vec<DemoRun> = (0..episodes as u64)
        .into_par_iter()
        .map(|i| {
            let seed = first_seed + i;
            let run = demo_run(&closed_loop, &method, seed).unwrap_or_else(|_| DemoRun {
                seed,
                stages: vec![failed(seed)],
                yaw_change: 0.0,
                dropped: true,
            });
            on_done(&run);
            run
        })
        .collect();
    Ok(DemoFile {
        version: DEMO_FORMAT_VERSION,
        horizon: HORIZON,
        step_dim: STEP_DIM,
        goal_yaw: task.goal_yaw(),
        episodes: runs.into_iter().flat_map(|r| r.stages).collect(),
    })
}

/// `Err` unless there is an episode and seeds `first_seed..first_seed + episodes` fit in a
/// u64.
pub fn demo_seeds(episodes: usize, first_seed: u64) -> Result<()> {
    let last = (episodes as u64).checked_sub(1).ok_or(TaskError::Invalid {
        name: "episodes",
        reason: "need at least one".into(),
    })?;
    first_seed
        .checked_add(last)
        .map(|_| ())
        .ok_or_else(|| TaskError::Invalid {
            name: "seed",
            reason: format!(
                "seeds {first_seed} to {first_seed} + {last} pass the largest seed, {}",
                u64::MAX
            ),
        })
}

/// The expert through `closed_loop`'s schedule for `seed`, recorded.
pub fn demo_run(closed_loop: &ClosedLoop<'_>, method: &Method, seed: u64) -> Result<DemoRun> {
    let mut recorder = DemoRecorder::new(seed, closed_loop.config().task.spec());
    let record = closed_loop.run(
        method,
        Seeds::same(seed),
        RunOptions {
            observer: Some(&mut recorder),
            perception: Perception::GroundTruth,
            ..RunOptions::default()
        },
    )?;
    Ok(DemoRun {
        seed,
        stages: recorder.stages,
        yaw_change: record.final_yaw_change,
        dropped: record.dropped,
    })
}

/// The built-in method that reads ground truth: the expert.
fn reference_method() -> Result<Method> {
    built_in()
        .into_iter()
        .find(Method::reads_ground_truth)
        .ok_or(TaskError::Invalid {
            name: "method",
            reason: "no built-in method reads ground truth".into(),
        })
}

/// A dropped, empty trajectory of `seed`.
fn failed(seed: u64) -> DemoEpisode {
    DemoEpisode {
        seed,
        trajectory: Vec::new(),
        yaw_change: 0.0,
        dropped: true,
        min_margin: None,
        kept: false,
        context: Vec::new(),
        stage: 0,
    }
}

/// The stage being recorded.
#[derive(Debug, Clone)]
struct StageInProgress {
    index: usize,
    /// The stage the trajectory is of: the schedule's, or a recovery's or the rest of a turn
    /// after one ([`segment_of`]).
    stage: Stage,
    /// The steps of the schedule's stage.
    stage_steps: usize,
    /// The step being run (0-based, in the schedule's stage).
    t: usize,
    yaw0: f64,
    shift: f64,
    flat: Vec<f64>,
    min_margin: Option<f64>,
}

/// The observer that writes each stage's trajectory as the loop runs a method that holds
/// one set of targets a step and says the forces they press with (the expert): row k is the
/// canonical state before step k, the action (targets minus the measured joints) and the
/// forces; a stage that ends without a drop is padded to HORIZON rows with its final state
/// (zero action and force).
#[derive(Debug)]
pub struct DemoRecorder {
    seed: u64,
    task: TaskSpec,
    current: Option<StageInProgress>,
    stages: Vec<DemoEpisode>,
}

impl DemoRecorder {
    /// A recorder of the episode of `seed` of `task`.
    pub fn new(seed: u64, task: TaskSpec) -> Self {
        Self {
            seed,
            task,
            current: None,
            stages: Vec::new(),
        }
    }

    /// The stages recorded so far.
    pub fn stages(&self) -> &[DemoEpisode] {
        &self.stages
    }

    /// Ends the trajectory in progress at the state `end` (its final row unless it dropped);
    /// an `interrupted` one (a turn cut short by a recovery) is written but not kept.
    fn end_stage(&mut self, end: &[f64; TASK_DOF], dropped: bool, interrupted: bool) {
        let Some(mut st) = self.current.take() else {
            return;
        };
        let last = TrajectoryRow {
            state: canonical_state(end, st.shift),
            action: [0.0; HAND_TASK_DOF],
            forces: [0.0; FORCE_DIM],
        };
        while !dropped && st.flat.len() < HORIZON * STEP_DIM {
            last.write(&mut st.flat);
        }
        let yaw_change = end[TaskLayout::YAW] - st.yaw0;
        let turn = st.stage.turn;
        let turned_enough = turn == 0.0 || yaw_change * turn.signum() >= 0.5 * turn.abs();
        self.stages.push(DemoEpisode {
            seed: self.seed,
            kept: !dropped && !interrupted && st.flat.len() == HORIZON * STEP_DIM && turned_enough,
            trajectory: st.flat,
            yaw_change,
            dropped,
            min_margin: st.min_margin,
            context: self.task.context(&st.stage),
            stage: st.index,
        });
    }
}

impl StepObserver for DemoRecorder {
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> Result<()> {
        let q = update.world.state().q;
        let in_progress = self.current.as_ref().map(|st| st.stage);
        let segment = segment_of(update, in_progress.filter(|_| update.t > 0));
        if update.t == 0 || in_progress.is_some_and(|st| st.mode != segment.mode) {
            if update.t > 0 {
                let interrupted = in_progress.is_some_and(|st| st.mode == update.stage.mode);
                self.end_stage(&q, false, interrupted);
            }
            let yaw0 = q[TaskLayout::YAW];
            self.current = Some(StageInProgress {
                index: update.stage_index,
                stage: segment,
                stage_steps: update.stage.steps,
                t: update.t,
                yaw0,
                shift: half_turn_shift(yaw0),
                flat: Vec::with_capacity(HORIZON * STEP_DIM),
                min_margin: Some(f64::INFINITY),
            });
        }
        let (Command::Hold(targets), Some(forces)) =
            (&update.corrected.command, update.corrected.forces)
        else {
            return Err(TaskError::Invalid {
                name: "demonstration",
                reason: "the method must hold one set of targets a step and give their forces"
                    .into(),
            });
        };
        let st = self.current.as_mut().ok_or(TaskError::Invalid {
            name: "demonstration",
            reason: "a step outside a stage".into(),
        })?;
        st.t = update.t;
        st.min_margin = smaller_margin(st.min_margin, update.corrected.lp_eta);
        demo_row(&q, st.shift, targets, &forces).write(&mut st.flat);
        Ok(())
    }

    fn on_step_recorded(
        &mut self,
        record: &StepRecord,
        world: &dyn hand_sim::Simulator,
    ) -> Result<()> {
        let ends = self
            .current
            .as_ref()
            .is_some_and(|st| st.t + 1 == st.stage_steps);
        if record.dropped || ends {
            self.end_stage(&world.state().q, record.dropped, false);
        }
        Ok(())
    }
}

/// The stage a step's row belongs to: a recovery's own (the mode the method says it held,
/// [`crate::Corrected::mode`], [`REGRASP_STEPS`] steps, no turn), the rest of a turn after a
/// recovery (its share of the turn over the steps left), or the schedule's stage.
/// `in_progress` is the trajectory being written (None at a stage's first step).
fn segment_of(update: &ControlUpdate<'_>, in_progress: Option<Stage>) -> Stage {
    let stage = *update.stage;
    match update.corrected.mode {
        Some(mode) if mode != stage.mode => Stage {
            mode,
            steps: REGRASP_STEPS,
            turn: 0.0,
        },
        _ => match in_progress {
            Some(st) if st.mode != stage.mode => {
                let left = stage.steps.saturating_sub(update.t);
                Stage {
                    steps: left,
                    turn: stage.turn * left as f64 / stage.steps.max(1) as f64,
                    ..stage
                }
            }
            Some(st) => st,
            None => stage,
        },
    }
}

/// The smaller of two margins, None if either is (a step without a solvable grasp).
fn smaller_margin(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        _ => None,
    }
}

/// The trajectory row of a step from `q`: the canonical state (yaw shifted by `shift`), the
/// action (`targets` minus the measured joints) and the pressing `forces`.
fn demo_row(
    q: &[f64; TASK_DOF],
    shift: f64,
    targets: &[f64; HAND_TASK_DOF],
    forces: &[Vector3<f64>; 3],
) -> TrajectoryRow {
    let mut row = TrajectoryRow {
        state: canonical_state(q, shift),
        action: [0.0; HAND_TASK_DOF],
        forces: [0.0; FORCE_DIM],
    };
    for ((a, t), q) in row.action.iter_mut().zip(targets).zip(q) {
        *a = t - q;
    }
    for (f, force) in forces.iter().enumerate() {
        row.forces[3 * f..3 * f + 3].copy_from_slice(force.as_slice());
    }
    row
}
