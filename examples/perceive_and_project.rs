//! Perception to contact: render a settled grasp with the depth camera (hand-sim), estimate
//! the screwdriver's pose from the segmented point cloud (perception-icp: FPFH + RANSAC, ICP,
//! the axis sweep), then project the fingertips onto contact at the estimated pose
//! (sdf-contact's Algorithm 1 through the task's contact model) and print how far each
//! fingertip was from the surface before and after.
//!
//! `cargo run --release --example perceive_and_project -- [SEED]` (default 0).

use dexterous::sim::{CameraConfig, InitialState, Simulator, TaskLayout};
use dexterous::task::{
    HandContactModel, PoseTracker, ProjectionCorrector, TaskAssets, PRESS_DEPTH,
};

fn main() -> anyhow::Result<()> {
    let seed: u64 = std::env::args().nth(1).map_or(Ok(0), |s| s.parse())?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let mut world = assets.world()?;
    let truth = world.reset(&InitialState::random(seed, &assets.grasp))?;
    let mut tracker = PoseTracker::new(
        &assets.composite,
        CameraConfig::default(),
        assets.model.mounting.world_from_screwdriver_base,
    )?;
    let seen = tracker.observe(&world)?;
    println!(
        "{} points seen; roll, pitch, yaw true {:.4} {:.4} {:.4}, estimated {:.4} {:.4} {:.4} (rad), fitness {:.2}, {:.1} ms",
        seen.cloud_points,
        truth.q[TaskLayout::ROLL],
        truth.q[TaskLayout::PITCH],
        truth.q[TaskLayout::YAW],
        seen.rpy[0],
        seen.rpy[1],
        seen.rpy[2],
        seen.estimate.fitness,
        seen.perception_ms
    );
    // The hand's joints with the object where perception sees it.
    let mut q = truth.q;
    q[TaskLayout::ROLL] = seen.rpy[0];
    q[TaskLayout::PITCH] = seen.rpy[1];
    q[TaskLayout::YAW] = seen.rpy[2];
    q[TaskLayout::CAP] = 0.0;
    let contact = HandContactModel::new(&assets.model, &assets.composite);
    let pressing = HandContactModel::new(&assets.model, &assets.composite)
        .one_sided()
        .pressing(PRESS_DEPTH)?;
    let (projected, report) =
        ProjectionCorrector::new(Default::default())?.correct(&pressing, &q)?;
    println!(
        "projection onto {} mm inside the surface: {} iterations, max |SDF| {:.2e} m",
        1e3 * PRESS_DEPTH,
        report.iterations,
        report.max_residual
    );
    let (before, after) = (contact.gaps(&q)?, contact.gaps(&projected)?);
    for (name, (b, a)) in ["index", "middle", "thumb"]
        .iter()
        .zip(before.iter().zip(&after))
    {
        println!(
            "{name:<6} gap to the estimated surface {:>7.2} mm -> {:>7.2} mm",
            1e3 * b.gap,
            1e3 * a.gap
        );
    }
    Ok(())
}
