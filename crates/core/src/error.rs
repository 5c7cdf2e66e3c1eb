//! The one error type of `core`: a parameter outside its valid range.

use core::fmt;

/// A parameter that failed validation: which field, its value, and what was expected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamError {
    /// Name of the field, with its unit, e.g. `"mass_kg"`.
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What would have been accepted, e.g. `"a finite value > 0"`.
    pub expected: &'static str,
}

impl ParamError {
    pub(crate) const fn new(field: &'static str, value: f64, expected: &'static str) -> Self {
        Self { field, value, expected }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {}: got {}, expected {}",
            self.field,
            ShortFloat(self.value),
            self.expected
        )
    }
}

/// A float for a message: as `{}` prints it for magnitudes in `[10⁻⁴, 10¹⁶)` (and 0,
/// ±∞, NaN), in exponent form otherwise (`{}` writes 5e-324 with 323 zeros).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortFloat(pub f64);

impl fmt::Display for ShortFloat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = self.0.abs();
        if m == 0.0 || !m.is_finite() || (1e-4..1e16).contains(&m) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl core::error::Error for ParamError {}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a finite value > 0"))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a finite value >= 0"))
    }
}

/// `value` when it lies in `[min, max]`, else the error of `field` with `expected`
/// (after [`positive`] or [`non_negative`], for a parameter's size bounds).
pub(crate) fn within(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    expected: &'static str,
) -> Result<f64, ParamError> {
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, expected))
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a finite value"))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn values_read_short() {
        assert_eq!(format!("{}", ShortFloat(5e-324)), "5e-324");
        assert_eq!(format!("{}", ShortFloat(-1.5e20)), "-1.5e20");
        assert_eq!(format!("{}", ShortFloat(0.002)), "0.002");
        assert_eq!(format!("{}", ShortFloat(0.0)), "0");
        assert_eq!(format!("{}", ShortFloat(f64::NAN)), "NaN");
        assert_eq!(format!("{}", ShortFloat(f64::NEG_INFINITY)), "-inf");
        let e = ParamError::new("period_s", 1e-310, "x");
        assert_eq!(format!("{e}"), "invalid period_s: got 1e-310, expected x");
    }
}
