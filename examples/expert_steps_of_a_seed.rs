//! Prints the expert's steps for one seed: yaw, contacts, LP margin, IK convergence.
//!
//! `cargo run --release --example expert_steps_of_a_seed -- SEED`

use hand_sim::{InitialState, Simulator, TaskLayout};
use screwdriver::{ExpertConfig, HandContactModel, StageStep, StagedExpert, Task, TaskAssets};

fn main() -> anyhow::Result<()> {
    let seed: u64 = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "0".into())
        .parse()?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let mut world = assets.world()?;
    let cm = HandContactModel::new(&assets.model, &assets.composite);
    let mut expert = StagedExpert::new(
        &assets.model,
        HandContactModel::new(&assets.model, &assets.composite),
        ExpertConfig::default(),
        assets.sim.joint_stiffness,
    )?;
    let stage = Task::Turn.schedule(seed, 12)[0];
    let q0 = world.reset(&InitialState::random(seed, &assets.grasp))?.q;
    let yaw0 = q0[TaskLayout::YAW];
    println!("seed {seed}: start yaw {yaw0:.3}");
    for k in 0..stage.steps {
        let q = world.state().q;
        let target = yaw0 + stage.turn * (k + 1) as f64 / stage.steps as f64;
        let at = StageStep::new(&stage, k, yaw0);
        let step = expert.step(&q, &at, None)?;
        let gaps = cm.gaps(&q)?;
        world.set_joint_targets(&step.targets)?;
        let report = world.step(1.0)?;
        let touch: Vec<bool> = world.contacts().iter().map(|c| c.in_contact).collect();
        println!(
            "step {k:>2}: yaw {:>7.3} (target {:>7.3}) gaps {:>6.4} {:>6.4} {:>6.4} eta {:?} ik {} touch {:?} {:?}",
            world.state().q[TaskLayout::YAW], target, gaps[0].gap, gaps[1].gap, gaps[2].gap,
            step.margin.map(|m| (m * 1000.0).round() / 1000.0), step.ik_converged, touch, report.status
        );
    }
    Ok(())
}
