//! Settles a grasp, holds it, then turns the screwdriver with a scripted rotation of the
//! fingertips; prints yaw per step and the contact forces, writes depth and segmentation PNGs.
//!
//! `cargo run --release -p hand-sim --example hold_and_turn [OUT_DIR]`

use std::path::PathBuf;

use hand_sim::{
    segment, turn_targets, CameraConfig, DepthCamera, GraspClosingConfig, HandScrewdriverModel,
    HandWorld, InitialState, SimConfig, Simulator, TaskLayout,
};

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/hold_and_turn".into()),
    );
    std::fs::create_dir_all(&out)?;
    let model = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir())?;
    let mut world = HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default())?;
    let start = world.reset(&InitialState::nominal())?;
    println!(
        "settled: yaw {:.4} roll {:.4} pitch {:.4}",
        start.q[TaskLayout::YAW],
        start.q[TaskLayout::ROLL],
        start.q[TaskLayout::PITCH]
    );
    print_contacts(&world);
    let hold = world.step(1.0)?;
    println!(
        "hold 1 s: status {:?}, yaw {:.4}",
        hold.status,
        world.state().q[TaskLayout::YAW]
    );
    let delta = -std::f64::consts::PI / 24.0;
    for step in 0..12 {
        let q = world.state().q;
        let (targets, plan) = turn_targets(
            world.model(),
            &q,
            delta,
            world.grasp_config().grip_force_n,
            world.config().joint_stiffness,
        )?;
        world.set_joint_targets(&targets)?;
        let report = world.step(1.0)?;
        let s = world.state();
        println!(
            "step {step:>2}: yaw {:>8.4} rad  roll {:>7.4}  pitch {:>7.4}  status {:?}  top offset {:.4} m  ik residual {:.1e}  wall {:.3} s",
            s.q[TaskLayout::YAW], s.q[TaskLayout::ROLL], s.q[TaskLayout::PITCH], report.status,
            report.handle_top_offset, plan.residuals.iter().cloned().fold(0.0, f64::max), report.wall_secs
        );
        print_contacts(&world);
    }
    let mut camera = DepthCamera::new(CameraConfig::default())?;
    let (depth, seg) = camera.render(&world.render_primitives());
    write_depth_png(&out.join("depth.png"), &depth)?;
    write_segmentation_png(&out.join("segmentation.png"), &seg)?;
    println!(
        "wrote {} and {}",
        out.join("depth.png").display(),
        out.join("segmentation.png").display()
    );
    Ok(())
}

fn print_contacts(world: &HandWorld) {
    for c in world.contacts() {
        println!(
            "    {:<6} contact {:<5} normal force {:>7.3} N  tangential {:>7.3} N",
            c.finger.name(),
            c.in_contact,
            c.normal_force,
            c.tangential_force
        );
    }
}

fn write_png(
    path: &std::path::Path,
    width: usize,
    height: usize,
    rgb: &[u8],
) -> anyhow::Result<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = png::Encoder::new(file, width as u32, height as u32);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(rgb)?;
    Ok(())
}

fn write_depth_png(path: &std::path::Path, depth: &hand_sim::DepthImage) -> anyhow::Result<()> {
    let finite = depth.depth_m.iter().copied().filter(|d| d.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), d| {
        (a.min(d), b.max(d))
    });
    let rgb: Vec<u8> = depth
        .depth_m
        .iter()
        .flat_map(|&d| {
            let g = if d.is_finite() {
                (255.0 * (1.0 - (d - lo) / (hi - lo).max(1e-9))) as u8
            } else {
                0
            };
            [g, g, g]
        })
        .collect();
    write_png(path, depth.width, depth.height, &rgb)
}

fn write_segmentation_png(
    path: &std::path::Path,
    seg: &hand_sim::SegmentationImage,
) -> anyhow::Result<()> {
    let rgb: Vec<u8> = seg
        .ids
        .iter()
        .flat_map(|&id| match id {
            segment::BACKGROUND => [0, 0, 0],
            segment::TABLE => [120, 90, 60],
            segment::SCREWDRIVER => [230, 60, 40],
            _ if segment::is_hand(id) => [60, 120 + (id % 8) as u8 * 15, 220],
            _ => [255, 255, 255],
        })
        .collect();
    write_png(path, seg.width, seg.height, &rgb)
}
