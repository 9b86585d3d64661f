//! The crate's error type: bad input, named.

use std::path::PathBuf;

/// Everything that can be wrong with what a caller hands to this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HandSimError {
    /// A URDF file could not be read or parsed.
    #[error("URDF {source_name}: {message}")]
    Urdf {
        /// File path or the name given to an in-memory source.
        source_name: String,
        /// What the parser or reader said.
        message: String,
    },
    /// A URDF element is structurally wrong (unknown link, cycle, unsupported joint...).
    #[error("URDF {source_name}: {element}: {message}")]
    UrdfElement {
        /// File path or the name given to an in-memory source.
        source_name: String,
        /// The element at fault, e.g. `joint "joint_3.0"`.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file that should exist does not.
    #[error("file {path}: {message}")]
    File {
        /// The path that was tried.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A vector has the wrong number of entries.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// How many were needed.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its position.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A name (link, joint) that the model does not have.
    #[error("unknown {kind} \"{name}\"")]
    UnknownName {
        /// "link" or "joint".
        kind: &'static str,
        /// The name asked for.
        name: String,
    },
    /// A scalar parameter outside its valid range.
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The physics engine refused or failed (MuJoCo's library, scene compiler or state).
    #[error("{engine}: {message}")]
    Engine {
        /// `rapier` or `mujoco`.
        engine: &'static str,
        /// What went wrong, and what to do about it.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, HandSimError>;

/// Checks that `values` has `expected` entries, all finite.
pub(crate) fn check_vector(what: &'static str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() != expected {
        return Err(HandSimError::WrongLength {
            what,
            expected,
            got: values.len(),
        });
    }
    check_finite(what, values)
}

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(HandSimError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
