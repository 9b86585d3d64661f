//! Which physics engine runs the world: rapier (always built) or MuJoCo (the `mujoco` cargo
//! feature). Every part of the loop sees the world only as a [`hand_sim::Simulator`].

use serde::{Deserialize, Serialize};

use crate::error::{Result, TaskError};

/// The physics engine of an episode's world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// rapier3d-f64 ([`hand_sim::HandWorld`], the default).
    #[default]
    Rapier,
    /// MuJoCo 3.17 (`hand_sim::MujocoWorld`; needs the `mujoco` feature).
    Mujoco,
}

/// How to get a build with MuJoCo, for the error of a build without it.
pub const MUJOCO_BUILD_HINT: &str = "this program was built without MuJoCo: run \
    `eval \"$(crates/hand-sim/tools/fetch_mujoco.sh)\"`, then build with `--features mujoco` \
    (e.g. `cargo run --release -p screwdriver --features mujoco -- ...`)";

impl Engine {
    /// Every engine, in report order.
    pub const ALL: [Engine; 2] = [Engine::Rapier, Engine::Mujoco];

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rapier => "rapier",
            Engine::Mujoco => "mujoco",
        }
    }

    /// Whether this build has the engine.
    pub fn is_built(self) -> bool {
        match self {
            Engine::Rapier => true,
            Engine::Mujoco => cfg!(feature = "mujoco"),
        }
    }

    /// `Err` saying how to build with the engine when this build lacks it.
    pub fn check_built(self) -> Result<()> {
        if self.is_built() {
            Ok(())
        } else {
            Err(self.not_built())
        }
    }

    /// The error of a build without the engine: how to build with it.
    pub(crate) fn not_built(self) -> TaskError {
        TaskError::Invalid {
            name: "engine",
            reason: format!("`{self}`: {MUJOCO_BUILD_HINT}"),
        }
    }
}

impl std::str::FromStr for Engine {
    type Err = TaskError;

    fn from_str(s: &str) -> Result<Self> {
        Engine::ALL
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| TaskError::Invalid {
                name: "engine",
                reason: format!("`{s}` is not one of rapier, mujoco"),
            })
    }
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engine_names_parse_and_an_unknown_one_is_refused() {
        for e in Engine::ALL {
            assert_eq!(e.name().parse::<Engine>().ok(), Some(e));
        }
        let err = "bullet".parse::<Engine>().err().map(|e| e.to_string());
        assert!(err.is_some_and(|e| e.contains("rapier, mujoco")));
    }

    #[test]
    fn a_build_without_mujoco_says_how_to_get_one() {
        let result = Engine::Mujoco.check_built();
        if cfg!(feature = "mujoco") {
            assert!(result.is_ok());
        } else {
            let text = result.err().map(|e| e.to_string()).unwrap_or_default();
            assert!(text.contains("--features mujoco"), "{text}");
            assert!(text.contains("fetch_mujoco.sh"), "{text}");
        }
        assert!(Engine::Rapier.check_built().is_ok());
    }
}
