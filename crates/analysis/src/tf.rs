//! Rational transfer functions: continuous `G(s)` and discrete `H(z)`, both with
//! coefficients in descending powers and the denominator normalised to a leading 1.

use crate::error::{positive, AnalysisError};
use crate::poly::{self, C64};
use nalgebra::{DMatrix, DVector};

/// A state-space realisation `ẋ = Ax + Bu, y = Cx + Du` (or `x⁺ = …` in discrete time), single input, single output.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// `A` (n × n).
    pub a: DMatrix<f64>,
    /// `B` (n × 1).
    pub b: DVector<f64>,
    /// `C` (1 × n), stored as a column.
    pub c: DVector<f64>,
    /// `D`.
    pub d: f64,
}

impl StateSpace {
    /// Order `n`.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Controllable canonical realisation of `num/den` (den monic, `deg num ≤ deg den`):
    /// `A` has `−a₁ … −aₙ` in its first row and ones below the diagonal, `B = e₁`,
    /// `C = [b₁ − b₀a₁, …, bₙ − b₀aₙ]`, `D = b₀`.
    pub(crate) fn controllable(num: &[f64], den: &[f64]) -> Self {
        let n = den.len().saturating_sub(1);
        let num = poly::pad_to(num, n + 1);
        let b0 = num.first().copied().unwrap_or(0.0);
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -den.get(j + 1).copied().unwrap_or(0.0)
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let b = DVector::from_fn(n, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let c = DVector::from_fn(n, |i, _| {
            num.get(i + 1).copied().unwrap_or(0.0) - b0 * den.get(i + 1).copied().unwrap_or(0.0)
        });
        Self { a, b, c, d: b0 }
    }

    /// Transfer function `C(xI − A)⁻¹B + D` as `(num, den)`, by the determinant lemma
    /// `num = det(xI − A + BC) + (D − 1)·det(xI − A)` (as `scipy.signal.ss2tf`).
    pub(crate) fn to_tf(&self) -> Result<(Vec<f64>, Vec<f64>), AnalysisError> {
        let den = poly::char_poly(&self.a)?;
        let closed = &self.a - &self.b * self.c.transpose();
        let num_a = poly::char_poly(&closed)?;
        let num = poly::add(&num_a, &poly::scale(&den, self.d - 1.0));
        Ok((poly::clean(&num), clean_den(&den)))
    }
}

/// Cleans round-off in a monic denominator without dropping its leading 1.
fn clean_den(den: &[f64]) -> Vec<f64> {
    let c = poly::clean(den);
    poly::pad_to(&c, den.len())
}

fn check_coefficients(name: &'static str, p: &[f64]) -> Result<(), AnalysisError> {
    if p.is_empty() {
        return Err(AnalysisError::InvalidModel {
            name,
            reason: "no coefficients given".into(),
        });
    }
    if let Some((i, c)) = p.iter().enumerate().find(|(_, c)| !c.is_finite()) {
        return Err(AnalysisError::InvalidModel {
            name,
            reason: format!("coefficient {} = {c} is not a finite number", i + 1),
        });
    }
    Ok(())
}

/// Checks and normalises `(num, den)`: finite coefficients, a non-zero
/// denominator, `deg num ≤ deg den` (proper), den leading coefficient 1.
fn normalise(num: &[f64], den: &[f64], what: &'static str) -> Result<(Vec<f64>, Vec<f64>), AnalysisError> {
    check_coefficients("numerator", num)?;
    check_coefficients("denominator", den)?;
    let den = poly::trim(den);
    let lead = den.first().copied().unwrap_or(0.0);
    if lead == 0.0 {
        return Err(AnalysisError::InvalidModel {
            name: "denominator",
            reason: "all coefficients are zero".into(),
        });
    }
    let num = poly::trim(num);
    if poly::degree(&num) > poly::degree(&den) {
        return Err(AnalysisError::InvalidModel {
            name: what,
            reason: format!(
                "improper: numerator degree {} exceeds denominator degree {} (expected a proper transfer function)",
                poly::degree(&num),
                poly::degree(&den)
            ),
        });
    }
    Ok((poly::scale(&num, 1.0 / lead), poly::scale(&den, 1.0 / lead)))
}

/// A continuous-time transfer function `G(s) = num(s)/den(s)`, proper, den monic.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    num: Vec<f64>,
    den: Vec<f64>,
}

impl TransferFunction {
    /// `num/den` in descending powers of `s`. Errors name the bad coefficient;
    /// improper functions (`deg num > deg den`) are rejected.
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self, AnalysisError> {
        let (num, den) = normalise(num, den, "continuous transfer function")?;
        Ok(Self { num, den })
    }

    /// The first-order Padé model of sampler + ZOH, `1/(T/2·s + 1)` (paper eq 31).
    pub fn pade_sampler_hold(period_s: f64) -> Result<Self, AnalysisError> {
        let t = positive("period_s", period_s)?;
        Self::new(&[1.0], &[0.5 * t, 1.0])
    }

    /// Numerator, descending powers of `s`.
    pub fn num(&self) -> &[f64] {
        &self.num
    }

    /// Denominator, descending powers of `s`, leading 1.
    pub fn den(&self) -> &[f64] {
        &self.den
    }

    /// Order (degree of the denominator).
    pub fn order(&self) -> usize {
        self.den.len().saturating_sub(1)
    }

    /// `G(s)` at a complex `s`.
    pub fn eval(&self, s: C64) -> C64 {
        poly::eval(&self.num, s) / poly::eval(&self.den, s)
    }

    /// Frequency response `G(j2πf)`.
    pub fn freq_response(&self, frequency_hz: f64) -> C64 {
        self.eval(C64::new(0.0, 2.0 * std::f64::consts::PI * frequency_hz))
    }

    /// Poles (roots of the denominator).
    pub fn poles(&self) -> Result<Vec<C64>, AnalysisError> {
        poly::roots(&self.den)
    }

    /// Finite zeros (roots of the numerator).
    pub fn zeros(&self) -> Result<Vec<C64>, AnalysisError> {
        poly::roots(&self.num)
    }

    /// Controllable canonical state-space realisation.
    pub fn state_space(&self) -> StateSpace {
        StateSpace::controllable(&self.num, &self.den)
    }
}

/// A discrete-time transfer function `H(z) = num(z)/den(z)` with sampling period
/// `T`, coefficients in descending powers of `z`, den leading coefficient 1.
/// It may be improper (non-causal), e.g. the inverse of a strictly proper model.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteTf {
    num: Vec<f64>,
    den: Vec<f64>,
    period_s: f64,
}

impl DiscreteTf {
    /// `num/den` in descending powers of `z`; must be proper (causal).
    pub fn new(num: &[f64], den: &[f64], period_s: f64) -> Result<Self, AnalysisError> {
        let period_s = positive("period_s", period_s)?;
        let (num, den) = normalise(num, den, "discrete transfer function")?;
        Ok(Self { num, den, period_s })
    }

    /// Like [`Self::new`] but accepts a non-causal (improper) function.
    pub fn new_allow_improper(num: &[f64], den: &[f64], period_s: f64) -> Result<Self, AnalysisError> {
        let period_s = positive("period_s", period_s)?;
        check_coefficients("numerator", num)?;
        check_coefficients("denominator", den)?;
        let den = poly::trim(den);
        let lead = den.first().copied().unwrap_or(0.0);
        if lead == 0.0 {
            return Err(AnalysisError::InvalidModel {
                name: "denominator",
                reason: "all coefficients are zero".into(),
            });
        }
        let num = poly::trim(num);
        Ok(Self {
            num: poly::scale(&num, 1.0 / lead),
            den: poly::scale(&den, 1.0 / lead),
            period_s,
        })
    }

    /// A core [`haptic_iss_core::Compensator`] `(z − z₀)/(c₁z + c₀)` as a transfer function.
    pub fn from_core_compensator(c: &haptic_iss_core::Compensator, period_s: f64) -> Result<Self, AnalysisError> {
        let (zero, den_z, den_1) = c.coefficients();
        Self::new(&[1.0, -zero], &[den_z, den_1], period_s)
    }

    /// Numerator, descending powers of `z`.
    pub fn num(&self) -> &[f64] {
        &self.num
    }

    /// Denominator, descending powers of `z`, leading 1.
    pub fn den(&self) -> &[f64] {
        &self.den
    }

    /// Sampling period `T`, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Causal (proper): `deg num ≤ deg den`.
    pub fn is_causal(&self) -> bool {
        poly::degree(&self.num) <= poly::degree(&self.den)
    }

    /// `H(z)` at a complex `z`.
    pub fn eval(&self, z: C64) -> C64 {
        poly::eval(&self.num, z) / poly::eval(&self.den, z)
    }

    /// Frequency response `H(e^{j2πfT})`.
    pub fn freq_response(&self, frequency_hz: f64) -> C64 {
        let w = 2.0 * std::f64::consts::PI * frequency_hz * self.period_s;
        self.eval(C64::from_polar(1.0, w))
    }

    /// DC gain `H(1)`: `num(1)/den(1)` in real arithmetic (the complex quotient of
    /// [`eval`](Self::eval) is NaN at a pole), and `±∞` (the sign of `num(1)`) with a
    /// pole at `z = 1`, an integrator: `den(1)` within the rounding of its coefficients'
    /// sum (`c2d` of a pole at `s = 0` leaves a `den(1)` of a few 10⁻¹⁶, of either sign,
    /// not 0). NaN when `num(1)` is within its rounding of 0 too (a zero cancels the pole);
    /// 0 for a zero numerator.
    pub fn dc_gain(&self) -> f64 {
        // The sum of n terms is exact to n·ε of the sum of their sizes.
        let rounding = |c: &[f64]| 2.0 * c.len() as f64 * f64::EPSILON * c.iter().map(|v| v.abs()).sum::<f64>();
        let (num_1, den_1) = (self.num.iter().sum::<f64>(), self.den.iter().sum::<f64>());
        if self.num.iter().all(|&c| c == 0.0) {
            // H ≡ 0, whatever the denominator.
            0.0
        } else if den_1.abs() > rounding(&self.den) {
            num_1 / den_1
        } else if num_1.abs() > rounding(&self.num) {
            f64::INFINITY.copysign(num_1)
        } else {
            f64::NAN
        }
    }

    /// Poles (roots of the denominator).
    pub fn poles(&self) -> Result<Vec<C64>, AnalysisError> {
        poly::roots(&self.den)
    }

    /// Finite zeros (roots of the numerator).
    pub fn zeros(&self) -> Result<Vec<C64>, AnalysisError> {
        poly::roots(&self.num)
    }

    /// Largest pole modulus (0 for an FIR filter).
    pub fn pole_radius(&self) -> Result<f64, AnalysisError> {
        Ok(self.poles()?.iter().fold(0.0_f64, |r, p| r.max(p.norm())))
    }

    /// Stable: every pole strictly inside the unit circle.
    pub fn is_stable(&self) -> Result<bool, AnalysisError> {
        Ok(self.pole_radius()? < 1.0)
    }

    /// `1/H(z)` (may be non-causal). Fails when the numerator is zero.
    pub fn inverse(&self) -> Result<Self, AnalysisError> {
        if self.num.iter().all(|&c| c == 0.0) {
            return Err(AnalysisError::InvalidModel {
                name: "discrete transfer function",
                reason: "cannot invert a zero transfer function".into(),
            });
        }
        Self::new_allow_improper(&self.den, &self.num, self.period_s)
    }

    /// Product `H₁(z)·H₂(z)`; the periods must agree.
    pub fn series(&self, other: &DiscreteTf) -> Result<Self, AnalysisError> {
        if (self.period_s - other.period_s).abs() > 1e-12 * self.period_s {
            return Err(AnalysisError::InvalidValue {
                name: "period_s",
                value: other.period_s,
                expected: "the same sampling period for both factors",
            });
        }
        Self::new_allow_improper(
            &poly::mul(&self.num, &other.num),
            &poly::mul(&self.den, &other.den),
            self.period_s,
        )
    }

    /// Controllable canonical realisation; fails for a non-causal function.
    pub fn state_space(&self) -> Result<StateSpace, AnalysisError> {
        if !self.is_causal() {
            return Err(AnalysisError::InvalidModel {
                name: "discrete transfer function",
                reason: "a non-causal (improper) transfer function has no state-space realisation".into(),
            });
        }
        Ok(StateSpace::controllable(&self.num, &self.den))
    }

    pub(crate) fn from_parts(num: Vec<f64>, den: Vec<f64>, period_s: f64) -> Self {
        Self { num, den, period_s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn state_space_round_trip_second_order() {
        // G(s) = (2s + 3)/(s² + 4s + 5): canonical form then back.
        let g = TransferFunction::new(&[2.0, 3.0], &[1.0, 4.0, 5.0]).unwrap();
        let ss = g.state_space();
        let (num, den) = ss.to_tf().unwrap();
        assert_relative_eq!(den.as_slice(), [1.0, 4.0, 5.0].as_slice(), epsilon = 1e-12);
        assert_relative_eq!(num.as_slice(), [2.0, 3.0].as_slice(), epsilon = 1e-12);
        // Direct evaluation at s = j: (3 + 2j)/(4 + 4j)
        let v = g.eval(C64::new(0.0, 1.0));
        let want = C64::new(3.0, 2.0) / C64::new(4.0, 4.0);
        assert_relative_eq!(v.re, want.re, epsilon = 1e-15);
        assert_relative_eq!(v.im, want.im, epsilon = 1e-15);
    }

    #[test]
    fn rejects_bad_models_by_name() {
        assert!(matches!(
            TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]),
            Err(AnalysisError::InvalidModel { .. })
        ));
        let e = TransferFunction::new(&[1.0, f64::NAN], &[1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("numerator"), "{e}");
        assert!(TransferFunction::new(&[1.0], &[0.0, 0.0]).is_err());
        assert!(TransferFunction::new(&[1.0], &[]).is_err());
        assert!(TransferFunction::pade_sampler_hold(-1.0).is_err());
    }

    #[test]
    fn inverse_and_causality() {
        let h = DiscreteTf::new(&[0.0, 0.86466], &[1.0, -0.13534], 0.002).unwrap();
        assert!(h.is_causal());
        let c = h.inverse().unwrap();
        assert!(!c.is_causal());
        assert!(c.state_space().is_err());
        assert_relative_eq!(c.dc_gain() * h.dc_gain(), 1.0, epsilon = 1e-14);
    }
}
