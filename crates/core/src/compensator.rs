//! The first-order compensator `C(z)` of controller C2 (paper eq 32).
//!
//! `C(z) = (z − z₀) / (c₁z + c₀)`: the inverse of the first-order-hold (triangle
//! hold) discretization of the Padé sampler/hold model `1/(T/2·s + 1)` (eq 31).
//! That model has its pole at `−2/T`, so the discrete pole is `e^{−2}` for every
//! `T` and
//!
//! ```text
//! H_foh(z) = ((1+E)/2·z + (1−3E)/2) / (z − E),   E = e^{−2}
//! ```
//!
//! (paper Table 2, exact: 0.56767 z + 0.29700 over z − 0.13534). Its inverse is causal and its
//! pole `−(1−3E)/(1+E) ≈ −0.523` lies inside the unit circle.

use crate::error::{within, ParamError};
use crate::math::exp;

/// A first-order discrete filter `y(n) = (x(n) − z₀x(n−1) − c₀y(n−1)) / c₁`, i.e.
/// `C(z) = (z − z₀)/(c₁z + c₀)`. Configuration only; the state lives in
/// [`CompensatorState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compensator {
    zero: f64,
    den_z: f64,
    den_1: f64,
}

impl Compensator {
    /// The exact inverse of the FOH discretization (valid for every `T`, see the module docs).
    pub fn exact_foh_inverse() -> Self {
        let e = exp(-2.0);
        Self {
            zero: e,
            den_z: 0.5 * (1.0 + e),
            den_1: 0.5 * (1.0 - 3.0 * e),
        }
    }

    /// The paper's rounded coefficients `(z − 0.13)/(0.57z + 0.30)` (eq 32).
    pub fn paper_rounded() -> Self {
        Self {
            zero: 0.13,
            den_z: 0.57,
            den_1: 0.30,
        }
    }

    /// Largest size of a user coefficient.
    pub const MAX_COEFFICIENT: f64 = 1e6;

    /// User coefficients of `C(z) = (z − zero)/(den_z·z + den_1)`. The filter must
    /// be causal and stable: `den_z ≠ 0` and `|den_1/den_z| < 1`.
    pub fn new(zero: f64, den_z: f64, den_1: f64) -> Result<Self, ParamError> {
        // Bounded like a device's parameters: a zero at 1e300 made C2 command 1e300 N.
        let coefficient = |field, v| {
            within(
                field,
                v,
                -Self::MAX_COEFFICIENT,
                Self::MAX_COEFFICIENT,
                "a coefficient of at most 1e6 in size",
            )
        };
        let zero = coefficient("compensator zero", zero)?;
        let den_z = coefficient("compensator den_z", den_z)?;
        let den_1 = coefficient("compensator den_1", den_1)?;
        if zero == 1.0 {
            // C(1) = 0: no static force at all, and H'(0) = C'(1)/C(1) has no value
            // (every certificate failed on "hprime_s = inf").
            return Err(ParamError {
                field: "compensator zero",
                value: zero,
                expected: "a zero other than 1 (C(1) = 0 renders no static force)",
            });
        }
        if den_z == 0.0 {
            return Err(ParamError {
                field: "compensator den_z",
                value: den_z,
                expected: "a non-zero value (causal C(z))",
            });
        }
        // Named as the pole, the ratio that fails (a tiny den_z, not den_1, may be the cause).
        let pole = -den_1 / den_z;
        if !(libm::fabs(pole) < 1.0) {
            return Err(ParamError {
                field: "compensator pole -den_1/den_z",
                value: pole,
                expected: "a pole inside the unit circle (|den_1/den_z| < 1)",
            });
        }
        Ok(Self { zero, den_z, den_1 })
    }

    /// `(zero, den_z, den_1)`.
    pub const fn coefficients(&self) -> (f64, f64, f64) {
        (self.zero, self.den_z, self.den_1)
    }

    /// Pole of `C(z)`: `−den_1/den_z`.
    pub fn pole(&self) -> f64 {
        -self.den_1 / self.den_z
    }

    /// DC gain `C(1)`.
    pub fn dc_gain(&self) -> f64 {
        (1.0 - self.zero) / (self.den_z + self.den_1)
    }

    /// `dC/dz` at `z = 1`: `(den_1 + den_z·zero)/(den_z + den_1)²`.
    pub fn derivative_at_one(&self) -> f64 {
        let s = self.den_z + self.den_1;
        (self.den_1 + self.den_z * self.zero) / (s * s)
    }

    /// `H'(0)` of `H(s) = (1 − e^{−sT})/(sT) · C(e^{sT})` (eq 33), in seconds,
    /// for a compensator with unit DC gain: `H'(0) = T·(C'(1) − ½)`.
    ///
    /// The exact FOH inverse gives 0; the paper's rounded coefficients give
    /// `−5.75·10⁻³·T`, not the printed `+5·10⁻³·T` (docs/ERRATA.md §3). For a DC gain
    /// `G ≠ 1`, `H(s) ≈ G(1 + s·H'(0)/G)` and the value returned is `H'(0)/G`,
    /// the time constant that enters `b_eff` once the gain is folded into `k`.
    pub fn hprime_s(&self, period_s: f64) -> f64 {
        let g = self.dc_gain();
        period_s * (self.derivative_at_one() / g - 0.5)
    }

    /// `H'(0)` of a loop with `compensator` (or none) and `delay_samples` samples of
    /// computation delay, s: `−T/2 − D·T` without a compensator, the compensator's own
    /// [`hprime_s`](Self::hprime_s) `− D·T` with one (a delay of `D` samples adds `−D·T`
    /// to the slope at 0).
    pub fn loop_hprime_s(compensator: Option<&Compensator>, period_s: f64, delay_samples: usize) -> f64 {
        let base = match compensator {
            Some(c) => c.hprime_s(period_s),
            None => -0.5 * period_s,
        };
        base - delay_samples as f64 * period_s
    }

    /// One step of the filter with state `s`.
    #[inline]
    pub fn step(&self, state: &mut CompensatorState, input: f64) -> f64 {
        let y = (input - self.zero * state.prev_input - self.den_1 * state.prev_output) / self.den_z;
        state.prev_input = input;
        state.prev_output = y;
        y
    }
}

/// The two-number state of a [`Compensator`]; `Default` is the zero (rest) state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CompensatorState {
    prev_input: f64,
    prev_output: f64,
}

impl CompensatorState {
    /// `(x(n−1), y(n−1))`.
    pub const fn values(&self) -> (f64, f64) {
        (self.prev_input, self.prev_output)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn an_unstable_pole_is_named_as_the_pole() {
        // A tiny den_z puts the pole far outside; the message names the pole, not den_1.
        for (den_z, den_1, pole) in [(5e-324, 0.3, f64::NEG_INFINITY), (1.0, -1.0, 1.0), (0.5, 1.0, -2.0)] {
            let e = Compensator::new(0.5, den_z, den_1).unwrap_err();
            assert_eq!(e.field, "compensator pole -den_1/den_z", "{e}");
            assert_eq!(e.value, pole, "{e}");
        }
        assert!(Compensator::new(0.5, 1.0, 0.3).is_ok());
        let e = Compensator::new(1.0, 0.57, 0.3).unwrap_err();
        assert_eq!((e.field, e.value), ("compensator zero", 1.0), "{e}");
        assert!(Compensator::new(1.0 + 1e-12, 0.57, 0.3).is_ok());
    }

    #[test]
    fn exact_inverse_matches_table2_and_has_zero_hprime() {
        let c = Compensator::exact_foh_inverse();
        let (z0, dz, d1) = c.coefficients();
        assert_relative_eq!(z0, 0.13534, epsilon = 1e-5);
        assert_relative_eq!(dz, 0.56767, epsilon = 1e-5);
        assert_relative_eq!(d1, 0.29700, epsilon = 1e-5);
        assert_relative_eq!(c.dc_gain(), 1.0, epsilon = 1e-14);
        assert!(c.hprime_s(0.002).abs() < 1e-17);
    }

    #[test]
    fn rounded_hprime_by_hand() {
        // C'(1) = (0.30 + 0.57·0.13)/0.87² = 0.3741/0.7569; H'(0) = T(C'(1) − ½).
        let c = Compensator::paper_rounded();
        let want = 0.002 * (0.3741 / 0.7569 - 0.5);
        assert_relative_eq!(c.hprime_s(0.002), want, max_relative = 1e-12);
        assert_relative_eq!(c.hprime_s(0.002) / 0.002, -5.75e-3, max_relative = 1e-3);
    }

    #[test]
    fn step_response_by_hand() {
        // Unit step into (z − 0.13)/(0.57z + 0.30): y0 = 1/0.57, y1 = (1 − 0.13 − 0.30·y0)/0.57.
        let c = Compensator::paper_rounded();
        let mut s = CompensatorState::default();
        let y0 = c.step(&mut s, 1.0);
        let y1 = c.step(&mut s, 1.0);
        assert_relative_eq!(y0, 1.0 / 0.57, max_relative = 1e-14);
        assert_relative_eq!(y1, (0.87 - 0.30 / 0.57) / 0.57, max_relative = 1e-14);
        let mut y = y1;
        for _ in 0..200 {
            y = c.step(&mut s, 1.0);
        }
        assert_relative_eq!(y, c.dc_gain(), max_relative = 1e-12);
    }

    #[test]
    fn rejects_unstable_or_noncausal() {
        assert!(Compensator::new(0.1, 0.0, 0.3).is_err());
        assert!(Compensator::new(0.1, 0.3, 0.6).is_err());
        assert!(Compensator::new(f64::NAN, 0.5, 0.3).is_err());
    }
}
