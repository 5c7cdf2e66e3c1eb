//! The ISS model of the sampled haptic loop (paper sections II–IV, eqs 4–25 and Table 1).
//!
//! The sampler and hold, with an optional compensator `C(z)`, are approximated to
//! first order by `H(s) ≈ 1 + H'(0)s` (eq 33; `H'(0) = −T/2` without compensator,
//! eq 4). The loop then behaves as the linear time-varying system (eqs 6, 35)
//!
//! ```text
//! F_h = m_d ẍ + b_eff ẋ + k_eff x,   b_eff = b_d + H'(0)k,   k_eff = k + H'(0)k̇,
//! ```
//!
//! and the Lyapunov candidate `V = ½m_d(x₂+x₁)² + ½(k+b_eff)x₁²` (eq 10) gives the
//! four conditions of Table 1. Everything here is derived for any
//! `(m_d, b_d, T, H'(0))`; no printed constant of eq 41/42 is used (docs/ERRATA.md §1–2).
//!
//! Units: SI throughout. The conditions add positions to velocities (docs/ERRATA.md §6),
//! so their values, and α, change with the unit system; SI is what the paper uses.

use crate::compensator::Compensator;
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::{finite, ParamError};
use crate::math::quadratic_roots;

/// An open interval of stiffness `(lower, upper)` in N/m; `upper` may be `+∞`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessInterval {
    /// Lower end, N/m (exclusive).
    pub lower_n_per_m: f64,
    /// Upper end, N/m (exclusive); `f64::INFINITY` when unbounded.
    pub upper_n_per_m: f64,
}

impl StiffnessInterval {
    /// The empty interval.
    pub const EMPTY: StiffnessInterval = StiffnessInterval {
        lower_n_per_m: 0.0,
        upper_n_per_m: 0.0,
    };
    /// All stiffnesses `k ≥ 0`.
    pub const ALL: StiffnessInterval = StiffnessInterval {
        lower_n_per_m: 0.0,
        upper_n_per_m: f64::INFINITY,
    };

    /// True when no stiffness lies in the interval.
    pub fn is_empty(&self) -> bool {
        !(self.lower_n_per_m < self.upper_n_per_m)
    }

    /// True when `k` lies strictly inside.
    pub fn contains(&self, stiffness_n_per_m: f64) -> bool {
        stiffness_n_per_m > self.lower_n_per_m && stiffness_n_per_m < self.upper_n_per_m
    }

    /// The upper end as a limit: `None` when the interval is empty (no stiffness lies in
    /// it), `Some(+∞)` when it is unbounded above.
    pub fn upper_limit(&self) -> Option<f64> {
        (!self.is_empty()).then_some(self.upper_n_per_m)
    }

    /// Finite upper end, or `None` when unbounded or empty.
    pub fn finite_upper(&self) -> Option<f64> {
        if self.is_empty() || !self.upper_n_per_m.is_finite() {
            None
        } else {
            Some(self.upper_n_per_m)
        }
    }

    fn intersect(self, other: StiffnessInterval) -> StiffnessInterval {
        let r = StiffnessInterval {
            lower_n_per_m: self.lower_n_per_m.max(other.lower_n_per_m),
            upper_n_per_m: self.upper_n_per_m.min(other.upper_n_per_m),
        };
        if r.is_empty() {
            StiffnessInterval::EMPTY
        } else {
            r
        }
    }

    /// `{k ≥ 0 : c1·k + c0 > 0}` as an interval.
    fn linear_positive(c1: f64, c0: f64) -> StiffnessInterval {
        if c1 == 0.0 {
            return if c0 > 0.0 { Self::ALL } else { Self::EMPTY };
        }
        let root = -c0 / c1;
        let r = if c1 > 0.0 {
            StiffnessInterval {
                lower_n_per_m: root.max(0.0),
                upper_n_per_m: f64::INFINITY,
            }
        } else {
            StiffnessInterval {
                lower_n_per_m: 0.0,
                upper_n_per_m: root,
            }
        };
        if r.is_empty() {
            Self::EMPTY
        } else {
            r
        }
    }
}

/// Which form of the condition-III rate boundary to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RateBoundaryForm {
    /// The exact upper root of the quadratic in `k̇` (default).
    #[default]
    Exact,
    /// The paper's form for the compensated case (eq 37): the `k̇²` term dropped.
    Linearised,
    /// Eqs 41 (no compensator) and 42 (compensated) with the paper's printed
    /// coefficients, as printed: they hold for the Omega.7 at `T = 2 ms` only, and their
    /// constant terms are positive (`g(0) = +5.06`, `h(0) = +3.39`) where the
    /// conditions give `−3.37` and `−3.38` (docs/ERRATA.md, items 1 and 2).
    Printed,
}

/// Eq 41 as printed, N/(m·s): `g(k) = 499.50k − 2.2705·10⁵ + √(2.4750·10⁵k² − 2.2592·10⁸k + 5.1554·10¹⁰)`.
pub fn printed_eq41(stiffness_n_per_m: f64) -> f64 {
    let k = stiffness_n_per_m;
    let radicand = 2.4750e5 * k * k - 2.2592e8 * k + 5.1554e10;
    499.50 * k - 2.2705e5 + libm::sqrt(radicand.max(0.0))
}

/// Eq 42 as printed, N/(m·s): `h(k) = (2.00·10⁵k² + 9.07·10⁹k + 1.54·10¹⁰)/(1.00·10⁵k + 4.54·10⁹)`.
pub fn printed_eq42(stiffness_n_per_m: f64) -> f64 {
    let k = stiffness_n_per_m;
    (2.00e5 * k * k + 9.07e9 * k + 1.54e10) / (1.00e5 * k + 4.54e9)
}

/// Values of the four conditions of Table 1 at one `(k, k̇)`; each must be > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConditionValues {
    /// Condition I (eq 11): `k + b_eff`.
    pub i: f64,
    /// Condition II (eq 14): `A = b_eff − m_d`.
    pub ii: f64,
    /// Condition III (eq 20): `C − ½ − (1 + D²)/(2A)`.
    pub iii: f64,
    /// Condition IV (eq 21): `(1 + D²)/(2A) + ½`.
    pub iv: f64,
}

impl ConditionValues {
    /// True when all four conditions hold (the point is in the ISS region).
    pub fn all_hold(&self) -> bool {
        self.i > 0.0 && self.ii > 0.0 && self.iii > 0.0 && self.iv > 0.0
    }
}

/// The paper's ISS certificate for one device, period and `H'(0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IssModel {
    mass_kg: f64,
    damping_ns_per_m: f64,
    period_s: f64,
    hprime_s: f64,
}

impl IssModel {
    /// Model with a given first-order hold coefficient `H'(0)` in seconds (eq 33).
    pub fn new(device: DeviceParams, period: SamplingPeriod, hprime_s: f64) -> Result<Self, ParamError> {
        Ok(Self {
            mass_kg: device.mass_kg(),
            damping_ns_per_m: device.damping_ns_per_m(),
            period_s: period.seconds(),
            hprime_s: finite("hprime_s", hprime_s)?,
        })
    }

    /// Model without compensator: `H'(0) = −T/2` (eq 4).
    pub fn uncompensated(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self {
            mass_kg: device.mass_kg(),
            damping_ns_per_m: device.damping_ns_per_m(),
            period_s: period.seconds(),
            hprime_s: -0.5 * period.seconds(),
        }
    }

    /// `H'(0)`, s.
    pub const fn hprime_s(&self) -> f64 {
        self.hprime_s
    }

    /// Sampling period, s.
    pub const fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Device mass, kg.
    pub const fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Device damping, N·s/m.
    pub const fn damping_ns_per_m(&self) -> f64 {
        self.damping_ns_per_m
    }

    /// `b_eff = b_d + H'(0)·k` (eqs 6, 35).
    #[inline]
    pub fn effective_damping(&self, stiffness_n_per_m: f64) -> f64 {
        self.damping_ns_per_m + self.hprime_s * stiffness_n_per_m
    }

    /// `k_eff = k + H'(0)·k̇` (eqs 6, 35).
    #[inline]
    pub fn effective_stiffness(&self, stiffness_n_per_m: f64, rate_n_per_m_s: f64) -> f64 {
        stiffness_n_per_m + self.hprime_s * rate_n_per_m_s
    }

    /// The four conditions of Table 1 at `(k, k̇)`, with `ḃ_eff = H'(0)k̇`.
    #[inline]
    pub fn conditions(&self, stiffness_n_per_m: f64, rate_n_per_m_s: f64) -> ConditionValues {
        let k = stiffness_n_per_m;
        let r = rate_n_per_m_s;
        let h = self.hprime_s;
        let m = self.mass_kg;
        let b_eff = self.effective_damping(k);
        let k_eff = k + h * r;
        let a = b_eff - m;
        let c = k_eff - 0.5 * r - 0.5 * h * r;
        let d = m - k_eff + k;
        let q = (1.0 + d * d) / (2.0 * a);
        ConditionValues {
            i: k + b_eff,
            ii: a,
            iii: c - 0.5 - q,
            iv: q + 0.5,
        }
    }

    /// Coefficients `(a₂, a₁, a₀)` of condition III multiplied by `2A`, as a
    /// quadratic in `k̇`: `a₂k̇² + a₁k̇ + a₀ > 0` (the corrected eq 23/36).
    ///
    /// With `A = b_d + H'(0)k − m_d`, `C = k + (H'(0) − 1)k̇/2`, `D = m_d − H'(0)k̇`:
    /// `2A(C − ½) − 1 − D² = −H'(0)²k̇² + (A(H'(0) − 1) + 2m_dH'(0))k̇ + 2A(k − ½) − 1 − m_d²`.
    pub fn condition3_quadratic(&self, stiffness_n_per_m: f64) -> (f64, f64, f64) {
        let h = self.hprime_s;
        let m = self.mass_kg;
        let a = self.effective_damping(stiffness_n_per_m) - m;
        (
            -h * h,
            a * (h - 1.0) + 2.0 * m * h,
            2.0 * a * (stiffness_n_per_m - 0.5) - 1.0 - m * m,
        )
    }

    /// The interval of rates `(k̇_lo, k̇_hi)` at stiffness `k` where condition III
    /// holds, or `None` where conditions I/II fail (A ≤ 0) or no rate satisfies III.
    /// `k̇_lo` is `−∞` when `H'(0) = 0`.
    pub fn rate_interval(&self, stiffness_n_per_m: f64) -> Option<(f64, f64)> {
        if !self.condition1_2_hold(stiffness_n_per_m) {
            return None;
        }
        let (a2, a1, a0) = self.condition3_quadratic(stiffness_n_per_m);
        if a2 == 0.0 {
            // Linear: a1·k̇ + a0 > 0 with a1 = −A < 0.
            return if a1 < 0.0 {
                Some((f64::NEG_INFINITY, -a0 / a1))
            } else {
                None
            };
        }
        let (lo, hi) = quadratic_roots(a2, a1, a0)?;
        (lo < hi).then_some((lo, hi))
    }

    /// [`Self::check_boundary_form`] for a loop with `delay_samples` of delay in its
    /// `H'(0)`: a delay with the printed boundary is refused by its own name (the
    /// delayed `H'(0)` is no value the user gave).
    pub fn check_boundary_form_delayed(&self, form: RateBoundaryForm, delay_samples: usize) -> Result<(), ParamError> {
        if form == RateBoundaryForm::Printed && delay_samples > 0 {
            return Err(ParamError::new(
                "delay_samples",
                delay_samples as f64,
                "0 with the printed boundary (eqs 41/42 are the undelayed loop's); use the exact or linearised one",
            ));
        }
        self.check_boundary_form(form)
    }

    /// `Ok` when `form` applies to this loop. [`RateBoundaryForm::Printed`] is the numeric
    /// eq 41 (no compensator) or eq 42 (the paper's FOH-inverse compensator, exact or
    /// rounded) of the Omega.7 at `T = 2 ms` without delay, so any other device, period,
    /// compensator or delay is refused (its numbers would be the Omega.7's); the other
    /// forms apply to every loop.
    pub fn check_boundary_form(&self, form: RateBoundaryForm) -> Result<(), ParamError> {
        if form != RateBoundaryForm::Printed {
            return Ok(());
        }
        let t = SamplingPeriod::PAPER.seconds();
        let paper_loop = [
            -0.5 * t,
            Compensator::loop_hprime_s(Some(&Compensator::exact_foh_inverse()), t, 0),
            Compensator::loop_hprime_s(Some(&Compensator::paper_rounded()), t, 0),
        ]
        .contains(&self.hprime_s);
        let omega7 = DeviceParams::OMEGA7;
        // The value that differs, named; every message says the way out.
        let refuse = |field, value, expected| Err(ParamError::new(field, value, expected));
        if self.mass_kg != omega7.mass_kg() {
            refuse(
                "mass_kg",
                self.mass_kg,
                "0.285 kg (the Omega.7's) for the printed boundary: eqs 41/42 hold for the Omega.7 at T = 2 ms only; use the exact or linearised one",
            )
        } else if self.damping_ns_per_m != omega7.damping_ns_per_m() {
            refuse(
                "damping_ns_per_m",
                self.damping_ns_per_m,
                "0.739 N·s/m (the Omega.7's) for the printed boundary: eqs 41/42 hold for the Omega.7 at T = 2 ms only; use the exact or linearised one",
            )
        } else if self.period_s != t {
            refuse(
                "period_s",
                self.period_s,
                "0.002 s for the printed boundary: eqs 41/42 hold for the Omega.7 at T = 2 ms only; use the exact or linearised one",
            )
        } else if !paper_loop {
            refuse(
                "hprime_s",
                self.hprime_s,
                "the H'(0) of no compensator (-T/2) or of the paper's FOH inverse, without delay, for the printed boundary (eqs 41/42); use the exact or linearised one",
            )
        } else {
            Ok(())
        }
    }

    /// Rate boundary of condition III at stiffness `k` (N/(m·s)): `g(k)` without
    /// compensator (eq 24, corrected per docs/ERRATA.md §1), `h(k)` with one (eq 37,
    /// corrected per docs/ERRATA.md §2). `None` where the boundary does not exist
    /// (condition I or II fails at `k`, or no rate satisfies condition III).
    pub fn rate_boundary(&self, stiffness_n_per_m: f64, form: RateBoundaryForm) -> Option<f64> {
        match form {
            RateBoundaryForm::Exact => self.rate_interval(stiffness_n_per_m).map(|(_, hi)| hi),
            RateBoundaryForm::Linearised => {
                if !self.condition1_2_hold(stiffness_n_per_m) {
                    return None;
                }
                let (_, a1, a0) = self.condition3_quadratic(stiffness_n_per_m);
                (a1 < 0.0).then(|| -a0 / a1)
            }
            // Eq 41 belongs to the loop without compensator (H'(0) = −T/2), eq 42 to C2's.
            RateBoundaryForm::Printed => {
                let g = if self.hprime_s == -0.5 * self.period_s {
                    printed_eq41(stiffness_n_per_m)
                } else {
                    printed_eq42(stiffness_n_per_m)
                };
                g.is_finite().then_some(g)
            }
        }
    }

    fn condition1_2_hold(&self, k: f64) -> bool {
        let b_eff = self.effective_damping(k);
        k + b_eff > 0.0 && b_eff - self.mass_kg > 0.0
    }

    /// Stiffnesses `k ≥ 0` where condition I holds.
    pub fn condition1_interval(&self) -> StiffnessInterval {
        StiffnessInterval::linear_positive(1.0 + self.hprime_s, self.damping_ns_per_m)
    }

    /// Stiffnesses `k ≥ 0` where condition II holds (eq 22: `k < 2(b_d − m_d)/T`
    /// without compensator; `k < (b_d − m_d)/|H'(0)|` for any negative `H'(0)`).
    pub fn condition2_interval(&self) -> StiffnessInterval {
        StiffnessInterval::linear_positive(self.hprime_s, self.damping_ns_per_m - self.mass_kg)
    }

    /// Upper limit of condition II (eq 22), N/m: `None` when no stiffness satisfies it
    /// (`b_d ≤ m_d·1 s⁻¹` with `H'(0) ≤ 0`), `Some(+∞)` when none is too stiff.
    pub fn condition2_limit_n_per_m(&self) -> Option<f64> {
        self.condition2_interval().upper_limit()
    }

    /// Stiffnesses `k ≥ 0` at which all four conditions hold for a constant
    /// stiffness (`k̇ = 0`). Its upper end is `α` (eq 25); its lower end is the
    /// small stiffness below which condition III fails even at rest (≈ 1.7 N/m
    /// for the Omega.7; the reason `g(0) < 0`, docs/ERRATA.md §7).
    pub fn static_interval(&self) -> StiffnessInterval {
        let base = self.condition1_interval().intersect(self.condition2_interval());
        if base.is_empty() {
            return StiffnessInterval::EMPTY;
        }
        // Condition III at k̇ = 0, times 2A > 0: a₀(k) = 2h k² + (2(b−m) − h)k − (b−m) − 1 − m² > 0.
        let h = self.hprime_s;
        let m = self.mass_kg;
        let bm = self.damping_ns_per_m - m;
        let (q2, q1, q0) = (2.0 * h, 2.0 * bm - h, -bm - 1.0 - m * m);
        let iii = if q2 == 0.0 {
            StiffnessInterval::linear_positive(q1, q0)
        } else {
            match quadratic_roots(q2, q1, q0) {
                // a₀ = −1 − m² < 0 where A = 0, so the A > 0 side of the parabola is
                // (r1, r2) for h < 0 and (r2, ∞) for h > 0.
                Some((r1, r2)) if q2 < 0.0 => StiffnessInterval {
                    lower_n_per_m: r1,
                    upper_n_per_m: r2,
                },
                Some((_, r2)) => StiffnessInterval {
                    lower_n_per_m: r2,
                    upper_n_per_m: f64::INFINITY,
                },
                None if q2 > 0.0 => StiffnessInterval::ALL,
                None => StiffnessInterval::EMPTY,
            }
        };
        base.intersect(iii)
    }

    /// `α` (eq 25): the largest constant stiffness that satisfies conditions I–IV, N/m.
    /// `None` when no stiffness satisfies them at all (condition II is empty when
    /// `b_d ≤ m_d·1 s⁻¹` and `H'(0) ≤ 0`, e.g. 1 kg with 0.5 N·s/m), `Some(+∞)` when
    /// there is no upper limit (e.g. the exact FOH compensator, `H'(0) = 0`). The two
    /// are opposite answers: a caller must not read `None` as "no limit".
    pub fn alpha_n_per_m(&self) -> Option<f64> {
        self.static_interval().upper_limit()
    }
}

/// Colgate's passivity bound for virtual coupling, `k_vc < 2(b_d − |b_vc|)/T` (eq 43),
/// in N/m. Zero or negative when `|b_vc| ≥ b_d`.
pub fn virtual_coupling_limit(device: DeviceParams, period: SamplingPeriod, coupling_damping_ns_per_m: f64) -> f64 {
    2.0 * (device.damping_ns_per_m() - libm::fabs(coupling_damping_ns_per_m)) / period.seconds()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn omega7() -> IssModel {
        IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER)
    }

    /// The printed eqs 41/42 are accepted for the loops they were printed for (the
    /// Omega.7 at 2 ms, no compensator or the paper's FOH inverse, no delay) and refused,
    /// naming the value that differs, for every other; the derived forms apply anywhere.
    #[test]
    fn printed_boundary_only_for_the_papers_loops() {
        let (d, t) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let hprime = |c: Option<Compensator>, delay| Compensator::loop_hprime_s(c.as_ref(), t.seconds(), delay);
        let loop_of = |d: DeviceParams, t: SamplingPeriod, h: f64| IssModel::new(d, t, h).unwrap();
        for c in [
            None,
            Some(Compensator::exact_foh_inverse()),
            Some(Compensator::paper_rounded()),
        ] {
            let m = loop_of(d, t, hprime(c, 0));
            assert!(m.check_boundary_form(RateBoundaryForm::Printed).is_ok(), "{c:?}");
            // Delayed, the same device and compensator: H'(0) − T, refused by its delay.
            let delayed = loop_of(d, t, hprime(c, 1));
            let e = delayed.check_boundary_form(RateBoundaryForm::Printed);
            assert_eq!(e.unwrap_err().field, "hprime_s", "{c:?} delayed");
            let e = delayed.check_boundary_form_delayed(RateBoundaryForm::Printed, 1);
            assert_eq!(e.unwrap_err().field, "delay_samples", "{c:?} delayed");
            assert!(m.check_boundary_form_delayed(RateBoundaryForm::Printed, 0).is_ok());
        }
        let other = |m: f64, b: f64| DeviceParams::new(m, b, 0.243).unwrap();
        let t1 = SamplingPeriod::new(0.001).unwrap();
        let custom = Compensator::new(0.1, 1.0, 0.2).unwrap();
        for (m, field) in [
            (loop_of(other(1.0, 0.739), t, -0.001), "mass_kg"),
            (loop_of(other(0.285, 0.5), t, -0.001), "damping_ns_per_m"),
            (loop_of(d, t1, -0.0005), "period_s"),
            (loop_of(d, t, hprime(Some(custom), 0)), "hprime_s"),
        ] {
            let e = m.check_boundary_form(RateBoundaryForm::Printed).unwrap_err();
            assert_eq!(e.field, field);
            for form in [RateBoundaryForm::Exact, RateBoundaryForm::Linearised] {
                assert!(m.check_boundary_form(form).is_ok());
            }
        }
    }

    #[test]
    fn reference_values_of_the_corrected_model() {
        let m = omega7();
        assert_relative_eq!(m.condition2_limit_n_per_m().unwrap(), 454.0, max_relative = 1e-9);
        assert_relative_eq!(m.alpha_n_per_m().unwrap(), 452.80, max_relative = 5e-3);
        let g = |k| m.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
        for (k, want) in [
            (0.0, -3.37),
            (100.0, 195.3),
            (200.0, 392.9),
            (300.0, 587.0),
            (400.0, 759.5),
        ] {
            assert_relative_eq!(g(k), want, max_relative = 5e-3);
        }
        assert_relative_eq!(
            virtual_coupling_limit(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.0),
            739.0,
            max_relative = 1e-9
        );
    }

    #[test]
    fn boundary_zeroes_condition_three() {
        let m = omega7();
        for k in [0.0, 50.0, 250.0, 450.0] {
            let r = m.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
            let c = m.conditions(k, r);
            assert!(c.iii.abs() < 1e-8 * (1.0 + r.abs()), "III = {} at k={k}", c.iii);
            assert!(m.conditions(k, r - 1.0).iii > 0.0);
            assert!(m.conditions(k, r + 1.0).iii < 0.0);
        }
    }

    #[test]
    fn no_boundary_beyond_condition_two() {
        let m = omega7();
        assert!(m.rate_boundary(454.5, RateBoundaryForm::Exact).is_none());
        // Just above α the boundary exists and is negative (only decreases allowed);
        // right at the condition-II limit no rate satisfies condition III at all.
        assert!(m.rate_boundary(453.0, RateBoundaryForm::Exact).unwrap() < 0.0);
        assert!(m.rate_boundary(453.99, RateBoundaryForm::Exact).is_none());
    }

    #[test]
    fn exact_foh_compensator_has_an_unbounded_alpha_and_known_boundary() {
        // H'(0) = 0: A = b − m, and h(k) = 2k − 1 − (1 + m²)/(b − m) exactly.
        let m = IssModel::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.0).unwrap();
        assert_eq!(m.alpha_n_per_m(), Some(f64::INFINITY));
        assert_eq!(m.condition2_limit_n_per_m(), Some(f64::INFINITY));
        let want = |k: f64| 2.0 * k - 1.0 - (1.0 + 0.285f64.powi(2)) / (0.739 - 0.285);
        for k in [0.0, 1000.0, 15000.0] {
            let h = m.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
            assert_relative_eq!(h, want(k), max_relative = 1e-12, epsilon = 1e-12);
        }
        assert_relative_eq!(want(0.0), -3.3815, max_relative = 1e-4);
    }

    /// Condition II (eq 22), `b_d − m_d + H'(0)k > 0` with `λ = 1 s⁻¹`, holds for no
    /// `k ≥ 0` when `b_d ≤ m_d` and `H'(0) ≤ 0`: no stiffness is certified, the opposite
    /// of the exact FOH loop's "no limit", and the two must read differently.
    #[test]
    fn a_device_with_too_little_damping_has_no_certified_stiffness() {
        let d = DeviceParams::new(1.0, 0.5, 0.0).unwrap();
        for hprime_s in [-0.001, 0.0] {
            let m = IssModel::new(d, SamplingPeriod::PAPER, hprime_s).unwrap();
            assert!(m.static_interval().is_empty(), "H'(0) = {hprime_s}");
            assert_eq!(m.alpha_n_per_m(), None, "H'(0) = {hprime_s}");
            assert_eq!(m.condition2_limit_n_per_m(), None, "H'(0) = {hprime_s}");
        }
        // With H'(0) > 0 condition II holds above (m_d − b_d)/H'(0) = 0.5/1e-3 = 500 N/m.
        let m = IssModel::new(d, SamplingPeriod::PAPER, 0.001).unwrap();
        assert_eq!(m.condition2_limit_n_per_m(), Some(f64::INFINITY));
        assert_relative_eq!(m.condition2_interval().lower_n_per_m, 500.0, max_relative = 1e-12);
    }

    #[test]
    fn rounded_compensator_condition_two_limit() {
        // docs/ERRATA.md §3: H'(0) = −5.75e-3·T ⇒ k < (b − m)/|H'(0)| ≈ 39.5 kN/m.
        let m = IssModel::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, -5.748e-3 * 0.002).unwrap();
        assert_relative_eq!(m.condition2_limit_n_per_m().unwrap(), 39.49e3, max_relative = 1e-3);
    }

    #[test]
    fn static_interval_lower_end_matches_g_zero_crossing() {
        let m = omega7();
        let s = m.static_interval();
        // The k̇ = 0 crossings are where the boundary changes sign.
        let g = |k| m.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
        assert!(g(s.lower_n_per_m + 1e-6) > 0.0 && g(s.lower_n_per_m - 1e-6) < 0.0);
        assert!(g(s.upper_n_per_m - 1e-6) > 0.0);
    }
}
