//! Train a small trajectory diffusion model and plan with it, the way the screwdriver task
//! does: trajectories of a fixed horizon, conditioned on their first state by inpainting,
//! sampled with DDIM, and the best candidate picked by a cost.
//!
//!     cargo run --release -p diffusion-traj --example arc_planner
//!
//! The data: 2-D points that travel a quarter circle about the origin, clockwise or
//! anticlockwise (two modes), from a start angle within 0.5 rad of -pi/2 and a radius in
//! [0.5, 1]. A row is (x, y); row 0 is
//! the condition. The example trains an MLP for 3,000 steps (about 30 s on two cores), saves
//! and reloads it, samples 16 candidates from a start it has not seen, and reports how far
//! each stays from a true arc and which way it turns.

use std::f64::consts::FRAC_PI_2;

use diffusion_traj::{
    DiffusionModel, MlpConfig, ModelConfig, Result, SampleRequest, Sampler, TrainConfig,
    TrajectoryDataset, TrajectorySample,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

const HORIZON: usize = 10;

/// The arc from angle `a0` at radius `r` turning by `turn` over the horizon, as flat (x, y).
fn arc(a0: f64, r: f64, turn: f64) -> Vec<f64> {
    (0..HORIZON)
        .flat_map(|k| {
            let a = a0 + turn * k as f64 / (HORIZON - 1) as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn dataset(n: usize, seed: u64) -> Result<TrajectoryDataset> {
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let samples = (0..n)
        .map(|i| {
            let (a0, r) = (rng.gen_range(-2.1..-1.1), rng.gen_range(0.5..1.0));
            let turn = if i % 2 == 0 { FRAC_PI_2 } else { -FRAC_PI_2 };
            TrajectorySample {
                trajectory: arc(a0, r, turn),
                context: Vec::new(),
            }
        })
        .collect();
    // horizon, values per row, condition = the whole first row, no context vector.
    TrajectoryDataset::new(HORIZON, 2, 2, 0, samples)
}

/// (largest distance from the start's circle, turn from the first to the last row).
fn judge(traj: &[f64]) -> (f64, f64) {
    let radius = traj[0].hypot(traj[1]);
    let off = traj
        .chunks_exact(2)
        .map(|p| (p[0].hypot(p[1]) - radius).abs())
        .fold(0.0, f64::max);
    let end = &traj[2 * (HORIZON - 1)..];
    let turn = (traj[0] * end[1] - traj[1] * end[0]).atan2(traj[0] * end[0] + traj[1] * end[1]);
    (off, turn)
}

fn main() -> Result<()> {
    let data = dataset(4000, 1)?;
    let config = ModelConfig {
        steps: 128,
        mlp: MlpConfig {
            hidden: 128,
            layers: 2,
            time_embedding: 32,
            linear_skip: true,
        },
        clip_denoised: true,
        ..Default::default()
    };
    let mut model = DiffusionModel::new(&data, config)?;
    let summary = model.train(
        &data,
        &TrainConfig {
            steps: 3000,
            learning_rate: 2e-3,
            ..Default::default()
        },
    )?;
    println!(
        "trained {} steps in {:.1} s, best validation loss {:?}",
        summary.steps, summary.secs, summary.best_validation_loss
    );

    let dir = std::env::temp_dir().join("diffusion-traj-arc-planner");
    model.save(&dir)?;
    let model = DiffusionModel::load(&dir)?;

    let start = [0.0, -0.8]; // angle -pi/2, radius 0.8
    let candidates = model.sample(&SampleRequest::new(
        &start,
        16,
        Sampler::Ddim {
            steps: 16,
            eta: 0.0,
        },
        7,
    ))?;
    let mut anticlockwise = 0;
    for (i, c) in candidates.iter().enumerate() {
        let (off, turn) = judge(c);
        anticlockwise += usize::from(turn > 0.0);
        println!(
            "candidate {i:2}: turns {turn:+.3} rad, {:.1} mm off its arc",
            off * 1e3
        );
    }
    println!("{anticlockwise} of 16 turn anticlockwise; the data holds both ways equally");
    // The planner's choice: the candidate whose turn is nearest the goal (here -pi/2).
    let best = candidates
        .iter()
        .map(|c| (judge(c).1 + FRAC_PI_2).abs())
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((i, miss)) = best {
        println!("nearest a clockwise quarter turn: candidate {i}, {miss:.3} rad short or over");
    }
    Ok(())
}
