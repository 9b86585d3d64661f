//! Sweeps MuJoCo world settings on validation seeds (5000 on): per setting, settles N random
//! grasps (default 20), holds each 5 s, then runs the scripted turn (12 steps of -pi/24), and
//! prints the mean and worst orientation drift over the hold, the grasps that lost a contact,
//! the mean turn and the drops. How docs/RESULTS.md's "Two engines" chose MujocoConfig's
//! defaults.
//!
//! `N=100 cargo run --release -p hand-sim --features mujoco --example mujoco_settings -- kp=3,kv=1 kp=30,kv=1,imp=10,noslip=5`
//!
//! Keys: kp, kv (PD gains), imp (impratio), condim, ell (elliptic cones 0/1), self (finger
//! self-collision 0/1), dt, tc (contact time constant), noslip (iterations), mu (friction).

use hand_sim::{
    turn_targets, GraspClosingConfig, HandScrewdriverModel, InitialState, MujocoConfig,
    MujocoWorld, Simulator, TaskLayout,
};
fn run(cfg: MujocoConfig, label: &str) -> anyhow::Result<()> {
    let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
    let grasp = GraspClosingConfig::default();
    let mut w = MujocoWorld::new(model.clone(), cfg, grasp)?;
    let (mut drift_sum, mut lost_n, mut turn_sum, mut drops, mut worst) = (0.0, 0, 0.0, 0, 0.0f64);
    let n: u64 = std::env::var("N").map_or(Ok(20), |v| v.parse())?;
    for seed in 5000..5000 + n {
        w.reset(&InitialState::random(seed, &grasp))?;
        let before = w.object_pose();
        let mut lost = false;
        for _ in 0..50 {
            w.step(0.1)?;
            lost |= w.contacts().iter().any(|c| !c.in_contact);
        }
        let d = w.object_pose().rotation.angle_to(&before.rotation);
        drift_sum += d;
        worst = worst.max(d);
        lost_n += lost as usize;
        let y0 = w.state().q[TaskLayout::YAW];
        for _ in 0..12 {
            let q = w.state().q;
            let (t, _) = turn_targets(
                &model,
                &q,
                -std::f64::consts::PI / 24.0,
                grasp.grip_force_n,
                w.joint_stiffness(),
            )?;
            w.set_joint_targets(&t)?;
            if w.step(1.0)?.status.ends_episode() {
                drops += 1;
                break;
            }
        }
        turn_sum += w.state().q[TaskLayout::YAW] - y0;
    }
    println!(
        "{label:40} drift mean {:.4} worst {:.4} lost {lost_n}/{n} turn mean {:.3} drops {drops}",
        drift_sum / n as f64,
        worst,
        turn_sum / n as f64
    );
    Ok(())
}
fn main() -> anyhow::Result<()> {
    let base = MujocoConfig::default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    for a in &args {
        let mut c = base.clone();
        for kv in a.split(',') {
            let Some((k, v)) = kv.split_once('=') else {
                anyhow::bail!("expected key=value, got {kv}");
            };
            match k {
                "kp" => c.sim.joint_stiffness = v.parse()?,
                "kv" => c.sim.joint_damping = v.parse()?,
                "imp" => c.impratio = v.parse()?,
                "condim" => c.condim = v.parse()?,
                "ell" => c.elliptic_cones = v == "1",
                "self" => c.finger_self_collision = v == "1",
                "dt" => c.sim.dt_secs = v.parse()?,
                "tc" => c.contact_time_constant = v.parse()?,
                "noslip" => c.noslip_iterations = v.parse()?,
                "mu" => c.sim.friction = v.parse()?,
                _ => anyhow::bail!("key {k}"),
            }
        }
        run(c, a)?;
    }
    Ok(())
}
