//! The library's one error type. Every variant names the bad value and the limit it broke, so
//! that the CLI and the explorer can show it as a single line.

use std::path::PathBuf;

/// Errors returned by the bluenoise library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is outside the range the library accepts.
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user knows it (e.g. `sigma_i`, `width`).
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// Why it is rejected, e.g. "must be between 1 and 8".
        reason: String,
    },
    /// The parameters make the energy degenerate (e.g. every kernel term underflows to zero),
    /// so annealing could not make progress.
    #[error("degenerate energy: {0}")]
    Degenerate(String),
    /// A file could not be read, parsed or written.
    #[error("{}: {problem}", path.display())]
    File {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it, in words.
        problem: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::File`].
    pub fn file(path: impl Into<PathBuf>, problem: impl Into<String>) -> Self {
        Error::File {
            path: path.into(),
            problem: problem.into(),
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::invalid(name, value, "must be a finite number"));
    }
    if value <= 0.0 {
        return Err(Error::invalid(name, value, "must be greater than 0"));
    }
    Ok(())
}
