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

    /// The error of a log given as arrays, not read from a file (Python's and C's
    /// `identify`): a [`Log`](Self::Log) error's line, which counts the header as line 1,
    /// becomes the 0-based index of the sample in its array, `force_n[17]: NaN is not
    /// finite, …`. Other errors are returned as they are.
    pub fn for_arrays(self) -> Self {
        match self {
            Self::Log { line, column, message } if line >= 2 => {
                Self::Data(format!("{column}[{}]: {message}", line - 2))
            }
            other => other,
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

#[cfg(test)]
mod tests {
    use crate::Log;

    /// A uniformly sampled, excited log of `n` samples.
    fn log(n: usize) -> Log {
        let time_s: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        Log {
            force_n: time_s.iter().map(|t| (40.0 * t).sin()).collect(),
            position_m: time_s.iter().map(|t| 1e-3 * (40.0 * t).cos()).collect(),
            time_s,
        }
    }

    #[test]
    fn array_errors_name_the_sample_index_not_a_file_line() {
        let mut bad = log(300);
        bad.force_n[17] = f64::NAN;
        let e = bad.check().unwrap_err();
        assert!(e.to_string().starts_with("line 19, column 'force_n'"), "{e}");
        let msg = e.for_arrays().to_string();
        assert!(msg.starts_with("force_n[17]: NaN is not finite"), "{msg}");

        let mut bad = log(300);
        bad.time_s[250] = bad.time_s[249];
        let msg = bad.check().unwrap_err().for_arrays().to_string();
        assert!(msg.starts_with("time_s[250]: time"), "{msg}");

        // Errors of the whole log, or of a whole column, are unchanged: no sample is named.
        let short = log(10).check().unwrap_err();
        assert_eq!(short.clone().for_arrays(), short);
        let mut flat = log(300);
        flat.force_n.iter_mut().for_each(|f| *f = 0.5);
        let e = flat.check().unwrap_err();
        assert_eq!(e.clone().for_arrays(), e);
        assert!(e.to_string().starts_with("force_n: the force is constant"), "{e}");
    }
}
