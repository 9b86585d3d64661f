//! The first frame of each episode, registered as the loop registers it: its yaw error
//! against the truth (modulo the nub bar's half turn), its status and fitness.
//!
//! `cargo run --release -p screwdriver --example first_frames -- FIRST COUNT`
//! (default: the validation seeds 5000-5119). The first frame of seed s is the same in both
//! tasks and every method (the reset state and the camera noise come from s).

use std::process::ExitCode;

use hand_sim::{CameraConfig, InitialState, Simulator};
use screwdriver::{nearest_branch, roll_pitch_yaw, PoseTracker, TaskAssets};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("first_frames: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let (first, count) = match args[..] {
        [] => (5000, 120),
        [f] => (f, 120),
        [f, c, ..] => (f, c),
    };
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let mut world = assets.world()?;
    let registration = assets.registration()?;
    let (mut over, mut errors) = (0, Vec::new());
    println!("seed,yaw_error_deg,status,fitness,hypotheses,ms,each (yaw error deg: fine residual + penalty)");
    for seed in first..first + count {
        world.reset(&InitialState::random(seed, &assets.grasp))?;
        let camera = CameraConfig {
            noise_seed: seed,
            ..CameraConfig::default()
        };
        let mut tracker = PoseTracker::sharing(
            registration.clone(),
            camera,
            assets.model.mounting.world_from_screwdriver_base,
        )?;
        let observation = tracker.observe(&world)?;
        let (_, _, yaw) = roll_pitch_yaw(&world.object_pose());
        let error = (observation.rpy[2] - nearest_branch(yaw, observation.rpy[2], 2)).to_degrees();
        over += usize::from(error.abs() > 10.0);
        errors.push(error.abs());
        let hypotheses: Vec<String> = observation
            .estimate
            .hypotheses
            .iter()
            .map(|h| {
                let (_, _, y) = roll_pitch_yaw(&h.world_from_object);
                let e = (y - nearest_branch(yaw, y, 2)).to_degrees();
                format!("{e:.1}:{:.3}+{:.3}", h.fine_residual, h.penalty)
            })
            .collect();
        println!(
            "{seed},{error:.2},{},{:.3},{},{:.1},{}",
            observation.estimate.status,
            observation.estimate.fitness,
            observation.estimate.hypotheses.len(),
            observation.perception_ms,
            hypotheses.join(" ")
        );
    }
    errors.sort_by(f64::total_cmp);
    let p95 = errors[(errors.len() * 95 / 100).min(errors.len() - 1)];
    println!("# {over} of {count} first frames over 10 deg; p95 {p95:.2} deg");
    Ok(())
}
