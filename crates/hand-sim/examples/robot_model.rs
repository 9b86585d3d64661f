//! Loads both URDFs, prints the joint table and the fingertips at the reference default pose;
//! or, given a path, loads that URDF and prints its joint table.
//!
//! `cargo run -p hand-sim --example robot_model [-- ROBOT.urdf]`

use hand_sim::{Finger, HandScrewdriverModel, RobotModel};

fn print_joints(robot: &RobotModel) {
    println!("{} ({} dof)", robot.name, robot.dof());
    println!(
        "  {:>3}  {:<20} {:>10} {:>10} {:>8}",
        "q", "joint", "lower", "upper", "damping"
    );
    for dof in 0..robot.dof() {
        if let Some(j) = robot.dof_joint(dof) {
            println!(
                "  {dof:>3}  {:<20} {:>10.4} {:>10.4} {:>8.3}",
                j.name, j.limits.lower, j.limits.upper, j.damping
            );
        }
    }
}

/// Distance from a point (object frame) to the handle cylinder: radius 0.02, z in [0.10, 0.20].
fn handle_distance(p: &nalgebra::Point3<f64>) -> f64 {
    let radial = (p.x * p.x + p.y * p.y).sqrt() - 0.02;
    let axial = (p.z - 0.15).abs() - 0.05;
    let outside = (radial.max(0.0).powi(2) + axial.max(0.0).powi(2)).sqrt();
    outside + radial.max(axial).min(0.0)
}

fn main() -> anyhow::Result<()> {
    if let Some(path) = std::env::args().nth(1) {
        print_joints(&RobotModel::from_urdf_file(&path)?);
        return Ok(());
    }
    let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
    print_joints(&model.hand);
    print_joints(&model.screwdriver);
    let q = HandScrewdriverModel::default_task_q();
    let kin = model.kinematics(&q)?;
    let object_from_world = model.world_from_object(&kin).inverse();
    println!("\ntask q = {q:?}");
    println!("fingertip sphere radius {:.4} m", model.fingertip_radius);
    println!(
        "{:<8} {:>28} {:>22}",
        "finger", "world position (m)", "sphere to handle (m)"
    );
    for (finger, tip) in Finger::ALL.iter().zip(model.fingertip_positions(&kin)) {
        let gap = handle_distance(&(object_from_world * tip)) - model.fingertip_radius;
        println!(
            "{:<8} ({:>8.4}, {:>8.4}, {:>8.4}) {:>22.4}",
            finger.name(),
            tip.x,
            tip.y,
            tip.z,
            gap
        );
    }
    Ok(())
}
