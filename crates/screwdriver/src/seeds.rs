//! The seeds of one episode.

use serde::{Deserialize, Serialize};

/// What makes an episode reproducible: the seed of its initial state (and of the camera's
/// noise and the regrasp order) and the seed of its diffusion noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Seeds {
    /// Seed of the initial state, the camera noise and the regrasp order.
    pub state: u64,
    /// Seed of the diffusion noise.
    pub noise: u64,
}

impl Seeds {
    /// The seeds `state` and `noise`.
    pub fn new(state: u64, noise: u64) -> Self {
        Self { state, noise }
    }

    /// One seed for both.
    pub fn same(seed: u64) -> Self {
        Self::new(seed, seed)
    }
}
