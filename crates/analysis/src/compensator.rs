//! Compensator design (paper section IV-B, eqs 31–33; docs/ERRATA.md item 3).
//!
//! `C(z)` is the inverse of a discretization of a model of sampler + hold
//! (by default the Padé model `1/(T/2·s + 1)`); it is causal when the
//! discretization has as many zeros as poles, and stable when those zeros lie
//! inside the unit circle.
//!
//! With `C(z)` in the force path, the loop sees
//! `H(s) = ZOH(s)·sampler(s)·C(e^{sT}) ≈ H(0) + H'(0)s + ½H''(0)s²` (eq 33).
//! [`hold_taylor`] computes these coefficients exactly from the series
//! `(1 − e^{−sT})/(sT) = 1 − sT/2 + (sT)²/6 − …` and
//! `p(e^{sT}) = Σᵢ pᵢ e^{(n−i)sT}` for the numerator and denominator of `C`,
//! so it works for any `C(z)` (exact inverse, rounded coefficients, user
//! coefficients). The answers docs/ERRATA.md item 3 expects, `H'(0) = 0` for the exact FOH
//! inverse and `−5.75·10⁻³·T` for `(z − 0.13)/(0.57z + 0.30)`, come out of it.

use crate::c2d::{c2d, Method};
use crate::error::{positive, AnalysisError};
use crate::tf::{DiscreteTf, TransferFunction};

/// Taylor coefficients of `H(s) = ZOH(s)·sampler(s)·C(e^{sT})` at `s = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldTaylor {
    /// `H(0) = C(1)`, the DC gain.
    pub dc_gain: f64,
    /// `H'(0)`, s.
    pub hprime_s: f64,
    /// `H''(0)`, s².
    pub hsecond_s2: f64,
}

impl HoldTaylor {
    /// `H'(0)/H(0)`, s: the time constant that enters `b_eff = b_d + H'(0)k`
    /// once the DC gain is folded into `k` (what `haptic_iss_core::Compensator::hprime_s` returns).
    pub fn time_constant_s(&self) -> f64 {
        self.hprime_s / self.dc_gain
    }
}

/// Series coefficients `[c₀, c₁, c₂]` of `p(e^{sT})` in powers of `s`:
/// `c_k = Σᵢ pᵢ ((n − i)T)^k / k!`.
fn exp_series(p: &[f64], t: f64) -> [f64; 3] {
    let n = p.len().saturating_sub(1);
    let mut c = [0.0; 3];
    for (i, &pi) in p.iter().enumerate() {
        let a = (n - i) as f64 * t;
        c[0] += pi;
        c[1] += pi * a;
        c[2] += pi * a * a / 2.0;
    }
    c
}

/// Exact `H(0)`, `H'(0)`, `H''(0)` of `ZOH·sampler·C(e^{sT})` (eq 33); no compensator when `None`
/// (then `H'(0) = −T/2`, `H''(0) = T²/3`, eq 4).
///
/// Fails when `C` has a pole at `z = 1` (no Taylor series at `s = 0`).
pub fn hold_taylor(compensator: Option<&DiscreteTf>, period_s: f64) -> Result<HoldTaylor, AnalysisError> {
    let t = positive("period_s", period_s)?;
    let c = match compensator {
        None => [1.0, 0.0, 0.0],
        Some(cz) => {
            let a = exp_series(cz.num(), t);
            let b = exp_series(cz.den(), t);
            if b[0].abs() <= 1e-14 * b.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300) {
                return Err(AnalysisError::InvalidModel {
                    name: "compensator",
                    reason: "C(z) has a pole at z = 1, so H(s) has no Taylor series at s = 0".into(),
                });
            }
            let c0 = a[0] / b[0];
            let c1 = (a[1] - c0 * b[1]) / b[0];
            let c2 = (a[2] - c0 * b[2] - c1 * b[1]) / b[0];
            [c0, c1, c2]
        }
    };
    // ZOH·sampler = 1 − sT/2 + s²T²/6 − …
    let z = [1.0, -t / 2.0, t * t / 6.0];
    let h0 = c[0] * z[0];
    let h1 = c[1] * z[0] + c[0] * z[1];
    let h2 = c[2] * z[0] + c[1] * z[1] + c[0] * z[2];
    Ok(HoldTaylor {
        dc_gain: h0,
        hprime_s: h1,
        hsecond_s2: 2.0 * h2,
    })
}

/// `C(z) = 1/H(z)` with `H = c2d(model, T, method)`; may be non-causal (check [`CompensatorReport`]).
pub fn design_compensator(
    model: &TransferFunction,
    period_s: f64,
    method: Method,
) -> Result<DiscreteTf, AnalysisError> {
    c2d(model, period_s, method)?.inverse()
}

/// What a compensator is: causality, stability, and its hold Taylor coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct CompensatorReport {
    /// `C(z)`.
    pub compensator: DiscreteTf,
    /// `deg num ≤ deg den`.
    pub causal: bool,
    /// Largest pole modulus of `C`.
    pub pole_radius: f64,
    /// All poles strictly inside the unit circle, by more than [`MARGINAL_POLE_TOLERANCE`]
    /// (a pole on the circle computes to a modulus a rounding below or above 1).
    pub stable: bool,
    /// `H(0)`, `H'(0)`, `H''(0)` (`None` when `C` has a pole at `z = 1`).
    pub taylor: Option<HoldTaylor>,
}

/// How far inside the unit circle a pole must be to count as stable: a pole on the
/// circle, `(z + 1)(z − 0.5)`'s at −1, computes to a modulus of 1 − 2·10⁻¹⁶ and was
/// called stable; a compensator within 10⁻⁹ of the circle is marginal in practice.
pub const MARGINAL_POLE_TOLERANCE: f64 = 1e-9;

/// Analyses `c`.
pub fn report(c: &DiscreteTf) -> Result<CompensatorReport, AnalysisError> {
    let pole_radius = c.pole_radius()?;
    Ok(CompensatorReport {
        compensator: c.clone(),
        causal: c.is_causal(),
        pole_radius,
        stable: pole_radius < 1.0 - MARGINAL_POLE_TOLERANCE,
        taylor: hold_taylor(Some(c), c.period_s()).ok(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A pole on the unit circle is not stable however its modulus rounds: `1/(z + 1)` and
    /// `1/((z + 1)(z − 0.5))` alike (the second's computed modulus was just under 1), while
    /// a pole at 0.999 is.
    #[test]
    fn a_pole_on_the_unit_circle_is_not_stable_whichever_way_it_rounds() {
        let tf = |den: &[f64]| DiscreteTf::new(&[1.0], den, 0.002).unwrap();
        assert!(!report(&tf(&[1.0, 1.0])).unwrap().stable);
        let r = report(&tf(&[1.0, 0.5, -0.5])).unwrap();
        assert!((r.pole_radius - 1.0).abs() < 1e-12, "{}", r.pole_radius);
        assert!(!r.stable);
        assert!(report(&tf(&[1.0, -0.999])).unwrap().stable);
    }

    #[test]
    fn no_compensator_is_eq4() {
        let h = hold_taylor(None, 0.002).unwrap();
        assert_eq!(h.dc_gain, 1.0);
        assert_relative_eq!(h.hprime_s, -0.001, max_relative = 1e-15);
        // (1 − e^{−x})/x = 1 − x/2 + x²/6: H''(0) = 2·T²/6.
        assert_relative_eq!(h.hsecond_s2, 0.002 * 0.002 / 3.0, max_relative = 1e-15);
    }

    #[test]
    fn pure_delay_compensator_by_hand() {
        // C = z⁻¹ = 1/z: H = e^{−sT}(1 − sT/2 + …) → H'(0) = −3T/2, H''(0) = 2(T²/2 + T²/2 + T²/6).
        let t = 0.01;
        let c = DiscreteTf::new(&[1.0], &[1.0, 0.0], t).unwrap();
        let h = hold_taylor(Some(&c), t).unwrap();
        assert_relative_eq!(h.hprime_s, -1.5 * t, max_relative = 1e-14);
        assert_relative_eq!(
            h.hsecond_s2,
            2.0 * (0.5 + 0.5 + 1.0 / 6.0) * t * t,
            max_relative = 1e-14
        );
    }

    #[test]
    fn integrator_has_no_series() {
        let c = DiscreteTf::new(&[1.0, 0.0], &[1.0, -1.0], 0.002).unwrap();
        assert!(hold_taylor(Some(&c), 0.002).is_err());
    }
}
