//! Expert demonstrations of the quarter-turn tasks: one trajectory per stage, each conditioned
//! on its stage's context (the contact mode's flags and the stage's turn).

use hand_sim::{InitialState, Simulator, TaskLayout, HAND_TASK_DOF};
use rayon::prelude::*;

use crate::demos::{expert_row, smaller_margin, DemoEpisode, DemoFile, DEMO_FORMAT_VERSION};
use crate::error::Result;
use crate::expert::ExpertConfig;
use crate::hand_contact_model::HandContactModel;
use crate::layout::{TrajectoryRow, FORCE_DIM, HORIZON, STEP_DIM};
use crate::staged_expert::{StageStep, StagedExpert};
use crate::task::{stage_context, Stage, Task};
use crate::task_world::{canonical_state, half_turn_shift, TaskAssets};

/// One staged expert episode.
#[derive(Debug, Clone, PartialEq)]
pub struct StagedDemo {
    /// Seed of the initial state (and of the regrasp order).
    pub seed: u64,
    /// One trajectory per stage run with steps (the pregrasp has none), in order.
    pub stages: Vec<DemoEpisode>,
    /// Final yaw minus initial yaw (rad, ground truth).
    pub yaw_change: f64,
    /// Whether the screwdriver dropped (or the world failed).
    pub dropped: bool,
}

/// Runs the expert through `task`'s schedule for `seed` in `world`. A stage's trajectory has
/// HORIZON rows: its steps, then its final state repeated with zero action and force (a
/// regrasp's three steps are padded to the turn's twelve). A stage is kept when it ends
/// without a drop and, for a turn, has turned at least half its turn.
pub fn staged_expert_episode_in(
    world: &mut dyn Simulator,
    assets: &TaskAssets,
    seed: u64,
    task: Task,
    config: &ExpertConfig,
) -> Result<StagedDemo> {
    let contacts = HandContactModel::new(&assets.model, &assets.composite);
    let mut expert = StagedExpert::new(&assets.model, contacts, *config, world.joint_stiffness())?;
    let start = world.reset(&InitialState::random(seed, &assets.grasp))?;
    expert.record_homes(&start.q)?;
    let mut stages = Vec::new();
    let mut dropped = false;
    for (s, stage) in task.schedule(seed).iter().enumerate() {
        if stage.steps == 0 {
            continue;
        }
        let demo = stage_demo(world, &mut expert, stage, seed, s)?;
        dropped = demo.dropped;
        stages.push(demo);
        if dropped {
            break;
        }
    }
    Ok(StagedDemo {
        seed,
        stages,
        yaw_change: world.state().q[TaskLayout::YAW] - start.q[TaskLayout::YAW],
        dropped,
    })
}

/// The expert through one stage from the world's current state.
fn stage_demo(
    world: &mut dyn Simulator,
    expert: &mut StagedExpert<'_>,
    stage: &Stage,
    seed: u64,
    index: usize,
) -> Result<DemoEpisode> {
    let yaw0 = world.state().q[TaskLayout::YAW];
    let shift = half_turn_shift(yaw0);
    let mut flat = Vec::with_capacity(HORIZON * STEP_DIM);
    let mut dropped = false;
    let mut min_margin = Some(f64::INFINITY);
    for k in 0..stage.steps {
        let q = world.state().q;
        let at = StageStep { stage, k, yaw0 };
        let step = expert.step(&q, &at, None)?;
        min_margin = smaller_margin(min_margin, step.margin);
        expert_row(&q, shift, &step).write(&mut flat);
        world.set_joint_targets(&step.targets)?;
        let ok = !world.step(1.0)?.status.ends_episode();
        if !ok {
            dropped = true;
            break;
        }
    }
    let end = world.state().q;
    let last = TrajectoryRow {
        state: canonical_state(&end, shift),
        action: [0.0; HAND_TASK_DOF],
        forces: [0.0; FORCE_DIM],
    };
    while !dropped && flat.len() < HORIZON * STEP_DIM {
        last.write(&mut flat);
    }
    let yaw_change = end[TaskLayout::YAW] - yaw0;
    let turned_enough =
        stage.turn == 0.0 || yaw_change * stage.turn.signum() >= 0.5 * stage.turn.abs();
    Ok(DemoEpisode {
        seed,
        kept: !dropped && flat.len() == HORIZON * STEP_DIM && turned_enough,
        trajectory: flat,
        yaw_change,
        dropped,
        min_margin,
        context: stage_context(stage),
        stage: index,
    })
}

/// Runs `episodes` staged expert episodes of `task` with seeds `first_seed..` in parallel, in
/// the assets' rapier world; every stage's trajectory goes into the file (kept or not).
/// `on_done` is called after each episode. An episode whose world fails is recorded as
/// dropped with the stages it finished.
pub fn collect_staged_demos(
    assets: &TaskAssets,
    task: Task,
    episodes: usize,
    first_seed: u64,
    config: &ExpertConfig,
    on_done: &(dyn Fn(&StagedDemo) + Sync),
) -> DemoFile {
    let runs: Vec<StagedDemo> = (0..episodes as u64)
        .into_par_iter()
        .map(|i| {
            let seed = first_seed + i;
            let run = assets
                .simulator()
                .and_then(|mut w| staged_expert_episode_in(w.as_mut(), assets, seed, task, config))
                .unwrap_or(StagedDemo {
                    seed,
                    stages: Vec::new(),
                    yaw_change: 0.0,
                    dropped: true,
                });
            on_done(&run);
            run
        })
        .collect();
    DemoFile {
        version: DEMO_FORMAT_VERSION,
        horizon: HORIZON,
        step_dim: STEP_DIM,
        goal_yaw: task.goal_yaw(),
        episodes: runs.into_iter().flat_map(|r| r.stages).collect(),
    }
}
