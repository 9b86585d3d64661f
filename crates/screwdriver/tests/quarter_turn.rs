//! The quarter turn in stages: a regrasp in the simulation, the loop's stage records, and the
//! model's context width checked against the task.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{InitialState, Simulator, TaskLayout, WorldStatus};
use screwdriver::methods::built_in_named;
use screwdriver::{
    task_model_dir, ClosedLoop, ContactMode, DiffusionPlanner, ExpertConfig, HandContactModel,
    LoopConfig, PlannerConfig, RunOptions, Seeds, Stage, StageStep, StagedExpert, Task, TaskAssets,
    QUARTER_TURN, REGRASP_STEPS,
};

/// A validation seed (5000+) whose start is a typical grasp.
const SEED: u64 = 5001;

#[test]
fn both_regrasps_after_a_turn_keep_the_screwdriver_up_and_land_the_fingertips_home() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let contacts = HandContactModel::new(&assets.model, &assets.composite);
    let mut expert = StagedExpert::new(
        &assets.model,
        HandContactModel::new(&assets.model, &assets.composite),
        ExpertConfig::default(),
        assets.sim.joint_stiffness,
    )
    .unwrap();
    let mut world = assets.world().unwrap();
    let start = world
        .reset(&InitialState::random(SEED, &assets.grasp))
        .unwrap();
    expert.record_homes(&start.q).unwrap();
    let homes = *expert.homes().unwrap();
    let turn = Stage {
        mode: ContactMode::TURN,
        steps: 4,
        turn: QUARTER_TURN / 3.0,
    };
    let stages = [
        turn,
        Stage {
            mode: ContactMode::INDEX_REGRASP,
            steps: REGRASP_STEPS,
            turn: 0.0,
        },
        Stage {
            mode: ContactMode::THUMB_MIDDLE_REGRASP,
            steps: REGRASP_STEPS,
            turn: 0.0,
        },
    ];
    let mut yaw_after_turn = 0.0;
    for stage in &stages {
        let yaw0 = world.state().q[TaskLayout::YAW];
        for k in 0..stage.steps {
            let q = world.state().q;
            let step = expert
                .step(&q, &StageStep::new(stage, k, yaw0), None)
                .unwrap();
            world.set_joint_targets(&step.targets).unwrap();
            let status = world.step(1.0).unwrap().status;
            assert_eq!(status, WorldStatus::Ok, "{} step {k}", stage.mode);
            let touching = world.contacts().map(|c| c.in_contact);
            for (f, (&touches, &held)) in touching.iter().zip(&stage.mode.in_contact).enumerate() {
                if held {
                    assert!(
                        touches,
                        "{} step {k}: held fingertip {f} lost contact",
                        stage.mode
                    );
                } else if k == 0 {
                    assert!(
                        !touches,
                        "{} step {k}: fingertip {f} did not lift",
                        stage.mode
                    );
                }
            }
        }
        let q = world.state().q;
        if stage.mode == ContactMode::TURN {
            yaw_after_turn = q[TaskLayout::YAW];
            assert!(
                yaw_after_turn - yaw0 < -0.3,
                "turned {}",
                yaw_after_turn - yaw0
            );
            continue;
        }
        // The lifted fingertips are back on their start-of-episode contacts.
        let tips = assets
            .model
            .fingertip_positions(&assets.model.kinematics(&q).unwrap());
        for f in (0..3).filter(|&f| !stage.mode.in_contact[f]) {
            let home = homes.home_in_world(&assets.model, &q, f).unwrap();
            let landing = (tips[f] - home).norm();
            assert!(
                landing < 0.005,
                "{}: fingertip {f} {landing} m from home",
                stage.mode
            );
        }
        let gaps = contacts.gaps(&q).unwrap();
        assert!(gaps.iter().all(|g| g.gap < 0.002), "{gaps:?}");
    }
    let end = world.state().q;
    assert!(
        (end[TaskLayout::YAW] - yaw_after_turn).abs() < 0.1,
        "the regrasps turned the screwdriver by {}",
        end[TaskLayout::YAW] - yaw_after_turn
    );
    assert!(end[TaskLayout::ROLL].hypot(end[TaskLayout::PITCH]) < 0.03);
}

#[test]
fn the_loop_runs_a_quarter_turn_stage_by_stage_and_records_each_stage() {
    let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
    let task = Task::QuarterTurnTwo;
    let planner =
        DiffusionPlanner::load_for(&task_model_dir(task), PlannerConfig::default(), task).unwrap();
    let config = LoopConfig {
        task,
        steps: 2,
        ..LoopConfig::default()
    };
    let closed_loop = ClosedLoop::new(&assets, &planner, config.clone());
    let stages = config.stages(SEED);
    let with_steps: Vec<usize> = (0..stages.len()).filter(|&s| stages[s].steps > 0).collect();
    for method in ["expert", "lp-ds"] {
        let record = closed_loop
            .run(
                &built_in_named(method).unwrap(),
                Seeds::same(SEED),
                RunOptions::default(),
            )
            .unwrap();
        let summaries = record.stage_summaries();
        if !record.dropped {
            assert_eq!(record.steps.len(), 2 + 2 * REGRASP_STEPS + 2, "{method}");
            let indices: Vec<usize> = summaries.iter().map(|s| s.stage).collect();
            assert_eq!(indices, with_steps, "{method}");
        }
        for (s, st) in summaries.iter().enumerate() {
            assert_eq!(st.mode, stages[st.stage].mode, "{method} stage {s}");
            assert_eq!(
                st.landing_error_m.is_some(),
                st.mode.lifts_any() && st.steps == REGRASP_STEPS,
                "{method} stage {s}"
            );
        }
        for step in &record.steps {
            assert_eq!(step.mode, stages[step.stage].mode);
        }
        if method == "expert" {
            assert!(!record.dropped);
            assert!(
                record.final_yaw_change < -0.3,
                "{}",
                record.final_yaw_change
            );
        }
    }
}

#[test]
fn a_model_of_the_wrong_context_width_is_refused_naming_both_widths() {
    let turn_model = task_model_dir(Task::Turn);
    let err = DiffusionPlanner::load_for(&turn_model, PlannerConfig::default(), Task::QuarterTurn)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("model.json")
            && err.contains("context width 0")
            && err.contains("quarter-turn task needs a model of context width 4"),
        "{err}"
    );
    let staged = task_model_dir(Task::QuarterTurn);
    let err = DiffusionPlanner::load_for(&staged, PlannerConfig::default(), Task::Turn)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("context width 4")
            && err.contains("turn task needs a model of context width 0"),
        "{err}"
    );
    DiffusionPlanner::load_for(&turn_model, PlannerConfig::default(), Task::Turn).unwrap();
}
