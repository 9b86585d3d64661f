//! Errors for bad input.

/// What was wrong with the input.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DsError {
    /// A value that must be finite was NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A contact normal that is zero, NaN or infinite.
    #[error("contact {index}: normal {normal:?} is not a finite non-zero direction")]
    BadNormal {
        /// The contact's index.
        index: usize,
        /// The normal given.
        normal: [f64; 3],
    },
    /// A parameter out of its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A matrix or vector of the wrong shape.
    #[error("{what} has shape {got:?}, expected {expected}")]
    WrongShape {
        /// Which input.
        what: &'static str,
        /// What was expected, in words.
        expected: String,
        /// What was given.
        got: (usize, usize),
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, DsError>;

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DsError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DsError::NonFinite { what })
    }
}
