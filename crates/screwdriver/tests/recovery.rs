//! The staged expert's recovery: a fingertip that loses contact in a turn is put back, and the
//! demonstrations record the recovery as its own contact mode.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use screwdriver::methods::built_in_named;
use screwdriver::{
    ClosedLoop, ContactMode, DemoRecorder, LoopConfig, NoPlanner, Perception, RunOptions, Seeds,
    Task, TaskAssets, REGRASP_STEPS,
};

/// A validation seed on which the thumb loses contact in the last turn (stage 7).
const THUMB_LOST: u64 = 5020;

#[test]
fn a_thumb_lost_in_a_turn_is_put_back_and_recorded_as_its_own_mode() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let config = LoopConfig {
        task: Task::QuarterTurn,
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(&assets, &NoPlanner, config.clone());
    let mut recorder = DemoRecorder::new(THUMB_LOST, config.task.spec());
    let record = closed_loop
        .run(
            &built_in_named("expert").unwrap(),
            Seeds::same(THUMB_LOST),
            RunOptions {
                observer: Some(&mut recorder),
                perception: Perception::GroundTruth,
                ..RunOptions::default()
            },
        )
        .unwrap();
    let stages = config.stages(THUMB_LOST);
    let recovering: Vec<_> = record
        .steps
        .iter()
        .filter(|s| s.mode != stages[s.stage].mode)
        .collect();
    assert_eq!(recovering.len(), REGRASP_STEPS, "{recovering:?}");
    let stage = recovering[0].stage;
    for step in &recovering {
        assert_eq!(step.mode, ContactMode::THUMB_RECOVERY);
        assert_eq!((step.stage, stages[stage].mode), (stage, ContactMode::TURN));
    }
    // The turn so far (not kept), the recovery (kept, its mode as context), the rest.
    let of_stage: Vec<_> = recorder
        .stages()
        .iter()
        .filter(|d| d.stage == stage)
        .collect();
    assert_eq!(of_stage.len(), 3);
    assert!(!of_stage[0].kept);
    assert_eq!(
        of_stage[1].context[..3],
        ContactMode::THUMB_RECOVERY.flags()
    );
    assert_eq!(of_stage[1].context[3], 0.0);
    assert!(of_stage[1].kept);
    assert_eq!(of_stage[2].context[..3], ContactMode::TURN.flags());
    assert!(of_stage[2].context[3].abs() < stages[stage].turn.abs());
}
