//! Errors for bad input and failed I/O.

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DiffusionError {
    /// A dataset that cannot be trained on (empty, mixed shapes).
    #[error("dataset: {0}")]
    Data(String),
    /// A NaN or infinite value.
    #[error("{what} is not finite (index {index})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The first offending entry.
        index: usize,
    },
    /// A vector of the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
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
    /// A denoiser configuration that cannot be built (a U-Net whose group count does not
    /// divide its width, say).
    #[error("denoiser configuration: {0}")]
    Config(String),
    /// A model file that is missing, unreadable, or of another shape or version.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// An error inside candle (a bug here or a broken network), with candle's message.
    #[error("candle: {0}")]
    Candle(String),
}

impl From<candle_core::Error> for DiffusionError {
    fn from(e: candle_core::Error) -> Self {
        // The first line: candle appends a backtrace when RUST_BACKTRACE is set.
        DiffusionError::Candle(e.to_string().lines().next().unwrap_or_default().to_string())
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, DiffusionError>;

pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(DiffusionError::NonFinite { what, index }),
        None => Ok(()),
    }
}
