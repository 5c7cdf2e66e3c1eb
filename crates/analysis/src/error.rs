//! The error type of the analysis crate.

use haptic_iss_core::ParamError;

/// Everything that can go wrong in an analysis: bad input (named, with the value
/// and what was expected) or a numerical failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A scalar input outside its valid range (the value in short form: `1e308`).
    #[error("{name} = {} is invalid, expected {expected}", haptic_iss_core::error::ShortFloat(*value))]
    InvalidValue {
        /// Name of the input, with its unit.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A polynomial or transfer function that cannot be used.
    #[error("{name} is invalid: {reason}")]
    InvalidModel {
        /// Which polynomial / model.
        name: &'static str,
        /// Why it was rejected.
        reason: String,
    },
    /// An input (a name, a combination of options, a range) that cannot be used.
    #[error("{name} = {value} is invalid, expected {expected}")]
    Input {
        /// Name of the input, as the request's field.
        name: &'static str,
        /// The rejected value, as given.
        value: String,
        /// What would have been accepted, in words.
        expected: String,
    },
    /// A parameter rejected by `haptic-iss-core`.
    #[error("{0}")]
    Param(#[from] ParamError),
    /// An iterative numerical method did not converge or produced a non-finite value.
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// An [`AnalysisError::Input`]; a float is passed through [`shown`] first.
pub(crate) fn input(name: &'static str, value: impl ToString, expected: impl Into<String>) -> AnalysisError {
    AnalysisError::Input {
        name,
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// A float as a message shows it: `1e308`, not 309 digits.
pub(crate) fn shown(x: f64) -> String {
    haptic_iss_core::error::ShortFloat(x).to_string()
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, AnalysisError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(AnalysisError::InvalidValue {
            name,
            value,
            expected: "a finite number",
        })
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, AnalysisError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(AnalysisError::InvalidValue {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

/// Checks that `value` is finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, AnalysisError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(AnalysisError::InvalidValue {
            name,
            value,
            expected: "a finite number >= 0",
        })
    }
}
