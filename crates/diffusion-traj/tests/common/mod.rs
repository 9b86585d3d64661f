//! Shared fixtures of the diffusion tests: the toy problem's data, and the check that a
//! model rejects another model's weights.
#![allow(dead_code, clippy::expect_used, clippy::unwrap_used)]

use std::path::Path;

use diffusion_traj::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

pub const H: usize = 8;
pub const GOALS: [[f64; 2]; 2] = [[2.0, 1.0], [2.0, -1.0]];

/// Straight lines from a random start to goal A or B; context one-hot of the goal.
pub fn dataset(n: usize, seed: u64) -> TrajectoryDataset {
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let samples = (0..n)
        .map(|i| {
            let s = [rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5)];
            let g = GOALS[i % 2];
            let trajectory = (0..H)
                .flat_map(|k| {
                    let a = k as f64 / (H - 1) as f64;
                    [s[0] + (g[0] - s[0]) * a, s[1] + (g[1] - s[1]) * a]
                })
                .collect();
            TrajectorySample {
                trajectory,
                context: if i % 2 == 0 {
                    vec![1.0, 0.0]
                } else {
                    vec![0.0, 1.0]
                },
            }
        })
        .collect();
    TrajectoryDataset::new(H, 2, 2, 2, samples).unwrap()
}

/// Saves `other` under `dir/other`, copies its weights over `dir`'s, and checks that loading
/// `dir` fails (the weights are of another shape).
pub fn assert_rejects_weights_of(dir: &Path, other: &DiffusionModel) {
    other.save(&dir.join("other")).unwrap();
    std::fs::copy(
        dir.join("other").join("model.safetensors"),
        dir.join("model.safetensors"),
    )
    .unwrap();
    assert!(DiffusionModel::load(dir).is_err());
}
