//! Which physics engine runs the world: rapier (always built) or MuJoCo (the `mujoco` cargo
//! feature). Every part of the loop sees the world only as a [`hand_sim::Simulator`].

use serde::{Deserialize, Serialize};

use crate::error::{Result, TaskError};

/// The physics engine of an episode's world.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Default,
    Serialize,
    Deserialize,
    strum::Display,
    strum::EnumString,
    strum::EnumIter,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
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
    (e.g. `cargo run --release -p screwdriver-lab --features mujoco -- ...`)";

impl Engine {
    /// Its name (command line, files, `Display`).
    pub fn name(self) -> &'static str {
        self.into()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engine_names_parse_and_an_unknown_one_is_refused() {
        for e in <Engine as strum::IntoEnumIterator>::iter() {
            assert_eq!(e.name().parse::<Engine>().ok(), Some(e));
        }
        let err = crate::names::parse_name::<Engine>("engine", "bullet")
            .err()
            .map(|e| e.to_string());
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
