//! Errors of identification: a malformed log (with its line and column), bad
//! options, or a fit that cannot be trusted.

use thiserror::Error;

/// Everything that can go wrong between a CSV log and a device estimate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IdentifyError {
    /// The log file itself is malformed; `line` is 1-based and counts the header.
    #[error("line {line}, column '{column}': {message}")]
    Log {
        /// 1-based line in the file (the header is line 1).
        line: u64,
        /// Column name as in the header (or the requested name when it is missing).
        column: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The log as a whole is unusable (too short, no excitation, irregular sampling …).
    #[error("{0}")]
    Data(String),
    /// An option is outside its valid range: `field = value is invalid, expected …`.
    #[error("{field} = {} is invalid, expected {expected}", haptic_iss_core::error::ShortFloat(*value))]
    Option {
        /// Option name with its unit, e.g. `cutoff_hz`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What would have been accepted.
        expected: String,
    },
    /// The fit failed or produced a non-physical result.
    #[error("fit failed: {0}")]
    Fit(String),
}

impl IdentifyError {
    /// Convenience constructor for [`IdentifyError::Option`].
    pub fn option(field: &'static str, value: f64, expected: impl Into<String>) -> Self {
        Self::Option {
            field,
            value,
            expected: expected.into(),
        }
    }

    /// `true` when the error is caused by the user's input (log or option), not by the fit.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, Self::Fit(_))
    }
}

/// Checks a finite, strictly positive option.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, IdentifyError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(IdentifyError::option(field, value, "a finite number > 0"))
    }
}

/// Checks a finite, non-negative option.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, IdentifyError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(IdentifyError::option(field, value, "a finite number >= 0"))
    }
}
