//! Errors for bad input. Registration outcomes (too few inliers, not converged) are statuses.

/// What was wrong with the input.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PerceptionError {
    /// A cloud with no points where some are needed.
    #[error("empty cloud: {0}")]
    EmptyCloud(&'static str),
    /// Fewer points than an operation needs.
    #[error("{what}: {got} points, needs at least {needed}")]
    TooFewPoints {
        /// Which operation.
        what: &'static str,
        /// Points given.
        got: usize,
        /// Points needed.
        needed: usize,
    },
    /// A degenerate cloud (collinear or coincident points).
    #[error("degenerate cloud: {0}")]
    Degenerate(String),
    /// A NaN or infinite value.
    #[error("{what} is not finite (index {index})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The first offending index.
        index: usize,
    },
    /// A parameter out of range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// Images or arrays whose sizes do not match.
    #[error("size mismatch: {0}")]
    SizeMismatch(String),
    /// Anything else that is wrong with the input (a malformed file, say).
    #[error("{0}")]
    InvalidInput(String),
    /// An I/O error reading or writing a file.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PerceptionError>;

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PerceptionError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}
