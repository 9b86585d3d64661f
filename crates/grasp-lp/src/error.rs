//! Errors for bad input. Solver outcomes (infeasible, unbounded, not converged) are not errors:
//! they are a [`crate::GraspStatus`] in the solution.

/// What was wrong with the input.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GraspError {
    /// A grasp needs at least one hand contact.
    #[error("no contacts: a grasp needs at least one")]
    NoContacts,
    /// A contact normal that is zero, NaN or infinite.
    #[error("{which} contact {index}: normal {normal:?} is not a finite non-zero direction")]
    BadNormal {
        /// "hand" or "environment".
        which: &'static str,
        /// The contact's index.
        index: usize,
        /// The normal given.
        normal: [f64; 3],
    },
    /// A value that must be finite was NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: String,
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
    /// A problem too large for a method (Ferrari-Canny's facet enumeration).
    #[error("too large: {0}")]
    TooLarge(String),
    /// A grasp file that is not valid JSON or not of the documented shape.
    #[error("grasp file: {0}")]
    InvalidFile(String),
    /// Clarabel refused the problem data (a bug here, reported rather than panicking).
    #[error("clarabel: {0}")]
    Solver(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, GraspError>;

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GraspError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}
