//! Errors for bad input. Outcomes (a projection that did not converge) are not errors: they are
//! statuses in [`crate::Projection`].

/// What was wrong with the input.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SdfError {
    /// A value that must be finite was NaN or infinite.
    #[error("{what} is not finite (index {index}: {value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The first offending entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A vector or matrix had the wrong shape.
    #[error("{what} has shape {got:?}, expected {expected:?}")]
    WrongShape {
        /// Which input.
        what: &'static str,
        /// The expected (rows, columns).
        expected: (usize, usize),
        /// What was given.
        got: (usize, usize),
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
    /// A union with no parts, or a mesh without triangles.
    #[error("empty {0}: it needs at least one part")]
    Empty(&'static str),
    /// A [`crate::ContactModel`] failed to evaluate (its own message).
    #[error("contact model: {0}")]
    Model(String),
    /// A mesh that parry could not build.
    #[error("mesh: {0}")]
    Mesh(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, SdfError>;

/// Checks that every entry of `values` is finite.
pub fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SdfError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Checks that a parameter is finite and strictly positive.
pub fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SdfError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that a parameter is finite and non-negative.
pub fn check_non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SdfError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}
