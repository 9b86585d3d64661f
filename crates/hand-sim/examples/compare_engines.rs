//! Settles the same random grasps on rapier and (with `--features mujoco`) on MuJoCo, holds
//! them, runs the scripted turn, and prints per engine: contacts, drift, yaw turned, speed.
//!
//! `cargo run --release -p hand-sim --example compare_engines [--features mujoco] [SEEDS]`

use std::time::Instant;

use hand_sim::{
    turn_targets, GraspClosingConfig, HandScrewdriverModel, HandWorld, InitialState, SimConfig,
    Simulator, TaskLayout,
};

fn main() -> anyhow::Result<()> {
    let seeds: u64 = std::env::args().nth(1).map_or(Ok(5), |s| s.parse())?;
    let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
    let grasp = GraspClosingConfig::default();
    let mut worlds: Vec<Box<dyn Simulator>> = vec![Box::new(HandWorld::new(
        model.clone(),
        SimConfig::default(),
        grasp,
    )?)];
    #[cfg(feature = "mujoco")]
    worlds.push(Box::new(hand_sim::MujocoWorld::new(
        model.clone(),
        hand_sim::MujocoConfig::default(),
        grasp,
    )?));
    for world in &mut worlds {
        let started = Instant::now();
        let mut simulated = 0.0;
        for seed in 0..seeds {
            let start = world.reset(&InitialState::random(seed, &grasp))?;
            let settled: Vec<String> = world
                .contacts()
                .iter()
                .map(|c| format!("{}:{:.2}N", c.in_contact as u8, c.normal_force))
                .collect();
            let before = world.object_pose();
            let mut lost = [false; 3];
            for _ in 0..50 {
                world.step(0.1)?;
                for c in world.contacts() {
                    lost[c.finger.index()] |= !c.in_contact;
                }
            }
            let drift = world.object_pose().rotation.angle_to(&before.rotation);
            let yaw0 = world.state().q[TaskLayout::YAW];
            let mut status = "ok";
            for _ in 0..12 {
                let q = world.state().q;
                let (targets, _) = turn_targets(
                    &model,
                    &q,
                    -std::f64::consts::PI / 24.0,
                    grasp.grip_force_n,
                    world.joint_stiffness(),
                )?;
                world.set_joint_targets(&targets)?;
                let report = world.step(1.0)?;
                if report.status.ends_episode() {
                    status = report.status.name();
                    break;
                }
            }
            simulated += 5.0 + 12.0 + grasp.settle_secs;
            let s = world.state();
            println!(
                "{:>6} seed {seed:>3}: settled [{}] start tilt {:.4} lost {lost:?} drift {drift:.4} rad; turn {:.3} rad, {status}, tilt {:.3}",
                world.engine(),
                settled.join(" "),
                start.q[TaskLayout::ROLL].hypot(start.q[TaskLayout::PITCH]),
                s.q[TaskLayout::YAW] - yaw0,
                s.q[TaskLayout::ROLL].hypot(s.q[TaskLayout::PITCH]),
            );
        }
        let wall = started.elapsed().as_secs_f64();
        println!(
            "{}: {simulated:.0} s simulated in {wall:.1} s ({:.0}x real time)",
            world.engine(),
            simulated / wall
        );
    }
    Ok(())
}
