//! A unit-consistent, weighted ISS certificate (beyond the paper; docs/CERTIFICATE.md).
//!
//! The loop model is the paper's (eqs 6 and 35): with `x₁ = x`, `x₂ = ẋ`,
//!
//! ```text
//! m_d ẋ₂ = F − b_eff x₂ − k_eff x₁,   b_eff = b_d + H'(0)k,   k_eff = k + H'(0)k̇.
//! ```
//!
//! The paper's candidate (eq 10) adds a velocity to a position with an implicit
//! weight of 1 s⁻¹ and bounds the remaining cross term with Young's inequality
//! (docs/ERRATA.md §6). Here the weight `λ > 0` (1/s) is free, and the quadratic weight `P`
//! depends on the stiffness `k` only (not on `k̇`), so that `Ṗ` is exact without
//! any assumption on `k̈`:
//!
//! ```text
//! V = ½m_d(x₂ + λx₁)² + ½P x₁²,   P = k + λb_eff − m_dλ²,   Ṗ = (1 + λH'(0))k̇,
//! V̇ = −βx₂² − γx₁² − H'(0)k̇·x₁x₂ + F·(x₂ + λx₁),
//! β = b_eff − m_dλ,   γ = λk − ½(1 − λH'(0))k̇.
//! ```
//!
//! The loop is ISS from `F` when, uniformly in time,
//!
//! | | condition | meaning |
//! |---|---|---|
//! | (a′) | `P = k + λb_eff − m_dλ² > 0` | `V` positive definite |
//! | (b) | `β > 0` | velocity dissipation |
//! | (c′) | `4βγ − H'(0)²k̇² > 0` | the quadratic form in `(x₁, x₂)` is negative definite |
//!
//! ((c′) with (b) implies `γ > 0`.) No Young constant enters the conditions (the input
//! term only sets the ISS gain), so they hold or fail in every unit system. At `k̇ = 0`
//! they reduce to `0 < k < (b_d − m_dλ)/|H'(0)|` for `H'(0) < 0`: the static limit
//! falls from `2b_d/T` (λ → 0, the classic passivity bound, eq 43 with `b_vc = 0`) as
//! λ grows, while the rate boundary (upper root of (c′) in `k̇`, ≈ `2λk/(1 − λH'(0))`)
//! grows with λ. [`WeightedEnvelope`] gives the supremum over λ.
//!
//! The alternative `P = k_eff + λb_eff − m_dλ²` cancels the cross term but puts `k̇`
//! into `P`, so `Ṗ` contains `H'(0)k̈` and `V̇` gains `½H'(0)k̈·x₁²`, positive whenever
//! `k̇` drops with `H'(0) < 0` (impulsively at every kink of a rate-limited `k`); it is
//! not used (docs/CERTIFICATE.md §3).
//!
//! [`resonant_static_limit`] evaluates the effective damping at the contact resonance
//! with the full `H(jω)` instead of its first-order term: it is not a certificate,
//! but it shows what the first-order model misses with a compensator (where
//! `H'(0) = 0` claims no static limit at all).

use crate::compensator::Compensator;
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::{positive, ParamError};
use crate::iss::{IssModel, StiffnessInterval};
use crate::math::{quadratic_roots, sqrt};

/// Golden-section iterations of the envelope maximisation: the bracket shrinks by
/// 0.618⁸⁰ ≈ 2·10⁻¹⁷, below double precision relative to the initial bracket.
const GOLDEN_ITERATIONS: usize = 80;

/// Margins of the weighted conditions at one `(k, k̇)`; (a′), (b), (c′) must be > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedConditions {
    /// (a′) `P = k + λb_eff − m_dλ²`, N/m.
    pub energy_weight_n_per_m: f64,
    /// (b) `β = b_eff − m_dλ`, N·s/m.
    pub velocity_margin_ns_per_m: f64,
    /// `γ = λk − ½(1 − λH'(0))k̇`, N/(m·s) (positive whenever (b) and (c′) hold).
    pub position_margin_n_per_m_s: f64,
    /// (c′) `4βγ − H'(0)²k̇²`, N²/m²: the determinant condition of the quadratic form.
    pub definiteness_margin_n2_per_m2: f64,
}

impl WeightedConditions {
    /// True when (a′), (b) and (c′) hold (and hence `γ > 0`).
    pub fn all_hold(&self) -> bool {
        self.energy_weight_n_per_m > 0.0
            && self.velocity_margin_ns_per_m > 0.0
            && self.position_margin_n_per_m_s > 0.0
            && self.definiteness_margin_n2_per_m2 > 0.0
    }
}

/// `{r : slope·r + offset > 0}` intersected with `(lo, hi)`; `None` when empty.
fn linear_in_rate(slope: f64, offset: f64, (lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    let (lo, hi) = if slope > 0.0 {
        (lo.max(-offset / slope), hi)
    } else if slope < 0.0 {
        (lo, hi.min(-offset / slope))
    } else if offset > 0.0 {
        (lo, hi)
    } else {
        return None;
    };
    (lo < hi).then_some((lo, hi))
}

/// `{x : a x² + b x + c > 0}` intersected with `(lo, hi)`; `None` when empty. When
/// the set is two intervals (`a > 0`, both roots inside) the lower one is returned.
fn quadratic_positive(a: f64, b: f64, c: f64, (lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    if a == 0.0 {
        return linear_in_rate(b, c, (lo, hi));
    }
    let nonempty = |(l, h): (f64, f64)| (l < h).then_some((l, h));
    match quadratic_roots(a, b, c) {
        None if a > 0.0 => nonempty((lo, hi)),
        None => None,
        Some((r1, r2)) if a < 0.0 => nonempty((lo.max(r1), hi.min(r2))),
        Some((r1, r2)) => nonempty((lo, hi.min(r1))).or_else(|| nonempty((lo.max(r2), hi))),
    }
}

/// `{k : slope·k + offset > 0}` intersected with `interval`.
fn linear_in_stiffness(slope: f64, offset: f64, interval: StiffnessInterval) -> StiffnessInterval {
    match linear_in_rate(slope, offset, (interval.lower_n_per_m, interval.upper_n_per_m)) {
        Some((lo, hi)) => StiffnessInterval {
            lower_n_per_m: lo,
            upper_n_per_m: hi,
        },
        None => StiffnessInterval::EMPTY,
    }
}

/// Rates satisfying (c′) at `(k, λ)` for a given `β`: `−H'(0)²k̇² − 2β(1 − λH'(0))k̇ +
/// 4βλk > 0`, a concave quadratic in `k̇` (linear for `H'(0) = 0`).
fn rates_of_c_prime(hprime_s: f64, lambda_per_s: f64, beta: f64, stiffness_n_per_m: f64) -> Option<(f64, f64)> {
    let (h, l, k) = (hprime_s, lambda_per_s, stiffness_n_per_m);
    quadratic_positive(
        -h * h,
        -2.0 * beta * (1.0 - l * h),
        4.0 * beta * l * k,
        (f64::NEG_INFINITY, f64::INFINITY),
    )
}

/// The weighted certificate for one device, period, `H'(0)` and weight `λ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedCertificate {
    model: IssModel,
    lambda_per_s: f64,
}

impl WeightedCertificate {
    /// Certificate with first-order hold coefficient `H'(0)` (s, eq 33) and weight
    /// `λ` (1/s, finite and > 0).
    pub fn new(
        device: DeviceParams,
        period: SamplingPeriod,
        hprime_s: f64,
        lambda_per_s: f64,
    ) -> Result<Self, ParamError> {
        Self::for_model(IssModel::new(device, period, hprime_s)?, lambda_per_s)
    }

    /// The certificate for a loop model (device, period, `H'(0)`) and weight `λ`.
    pub fn for_model(model: IssModel, lambda_per_s: f64) -> Result<Self, ParamError> {
        Ok(Self {
            model,
            lambda_per_s: positive("lambda_per_s", lambda_per_s)?,
        })
    }

    /// Without compensator: `H'(0) = −T/2` (eq 4).
    pub fn uncompensated(device: DeviceParams, period: SamplingPeriod, lambda_per_s: f64) -> Result<Self, ParamError> {
        Self::for_model(IssModel::uncompensated(device, period), lambda_per_s)
    }

    /// The weight `λ`, 1/s.
    pub const fn lambda_per_s(&self) -> f64 {
        self.lambda_per_s
    }

    /// The loop model: device, period and `H'(0)` (with `b_eff`, `k_eff`).
    pub const fn model(&self) -> &IssModel {
        &self.model
    }

    /// `P = k + λb_eff − m_dλ²`, N/m (module docs): a function of `k` alone, so
    /// `Ṗ = (1 + λH'(0))k̇` exactly.
    #[inline]
    pub fn energy_weight(&self, stiffness_n_per_m: f64) -> f64 {
        let l = self.lambda_per_s;
        stiffness_n_per_m + l * self.model.effective_damping(stiffness_n_per_m) - self.model.mass_kg() * l * l
    }

    /// The margins (a′), (b), γ and (c′) at `(k, k̇)` (module docs).
    #[inline]
    pub fn conditions(&self, stiffness_n_per_m: f64, rate_n_per_m_s: f64) -> WeightedConditions {
        let (h, l) = (self.model.hprime_s(), self.lambda_per_s);
        let (k, r) = (stiffness_n_per_m, rate_n_per_m_s);
        let beta = self.model.effective_damping(k) - self.model.mass_kg() * l;
        let gamma = l * k - 0.5 * (1.0 - l * h) * r;
        WeightedConditions {
            energy_weight_n_per_m: self.energy_weight(k),
            velocity_margin_ns_per_m: beta,
            position_margin_n_per_m_s: gamma,
            definiteness_margin_n2_per_m2: 4.0 * beta * gamma - h * h * r * r,
        }
    }

    /// `V = ½m_d(x₂ + λx₁)² + ½P x₁²`, J.
    pub fn lyapunov_j(&self, stiffness_n_per_m: f64, position_m: f64, velocity_m_per_s: f64) -> f64 {
        let s = velocity_m_per_s + self.lambda_per_s * position_m;
        0.5 * self.model.mass_kg() * s * s + 0.5 * self.energy_weight(stiffness_n_per_m) * position_m * position_m
    }

    /// The exact `V̇` along the loop, W: `−βx₂² − γx₁² − H'(0)k̇·x₁x₂ + F(x₂ + λx₁)`
    /// (module docs; no assumption on `k̈`).
    pub fn lyapunov_rate_w(
        &self,
        stiffness_n_per_m: f64,
        rate_n_per_m_s: f64,
        position_m: f64,
        velocity_m_per_s: f64,
        force_n: f64,
    ) -> f64 {
        let c = self.conditions(stiffness_n_per_m, rate_n_per_m_s);
        let (x1, x2) = (position_m, velocity_m_per_s);
        -c.velocity_margin_ns_per_m * x2 * x2
            - c.position_margin_n_per_m_s * x1 * x1
            - self.model.hprime_s() * rate_n_per_m_s * x1 * x2
            + force_n * (x2 + self.lambda_per_s * x1)
    }

    /// Constant stiffnesses (`k̇ = 0`) that satisfy the conditions:
    /// (a′) `(1 + λH'(0))k + λ(b_d − m_dλ) > 0`, (b) `H'(0)k + b_d − m_dλ > 0`,
    /// (c′) `4βλk > 0`, i.e. `k > 0`.
    pub fn static_interval(&self) -> StiffnessInterval {
        let (h, l) = (self.model.hprime_s(), self.lambda_per_s);
        let slack = self.model.damping_ns_per_m() - self.model.mass_kg() * l;
        let c = StiffnessInterval::ALL;
        let b = linear_in_stiffness(h, slack, c);
        linear_in_stiffness(1.0 + l * h, l * slack, b)
    }

    /// The largest certified constant stiffness, N/m: `(b_d − m_dλ)/|H'(0)|` for
    /// `H'(0) < 0` (2(b_d − m_dλ)/T without compensator); `None` when unbounded
    /// (`H'(0) ≥ 0`) or when nothing is certified (`λ ≥ b_d/m_d` with `H'(0) ≤ 0`).
    pub fn static_limit(&self) -> Option<f64> {
        self.static_interval().finite_upper()
    }

    /// Condition (b) alone as a stiffness limit, N/m (`None` when unbounded or empty).
    pub fn velocity_margin_limit(&self) -> Option<f64> {
        linear_in_stiffness(
            self.model.hprime_s(),
            self.model.damping_ns_per_m() - self.model.mass_kg() * self.lambda_per_s,
            StiffnessInterval::ALL,
        )
        .finite_upper()
    }

    /// The open interval of rates `(k̇_lo, k̇_hi)` certified at stiffness `k`, N/(m·s):
    /// the roots of (c′), `−H'(0)²k̇² − 2β(1 − λH'(0))k̇ + 4βλk = 0` (both finite for
    /// `H'(0) ≠ 0`; `k̇_lo = −∞` for `H'(0) = 0`). `None` when (a′) or (b) fails at `k`
    /// or no rate satisfies (c′).
    pub fn rate_interval(&self, stiffness_n_per_m: f64) -> Option<(f64, f64)> {
        if !stiffness_n_per_m.is_finite() {
            return None;
        }
        let k = stiffness_n_per_m;
        let beta = self.model.effective_damping(k) - self.model.mass_kg() * self.lambda_per_s;
        if !(beta > 0.0 && self.energy_weight(k) > 0.0) {
            return None;
        }
        rates_of_c_prime(self.model.hprime_s(), self.lambda_per_s, beta, k)
    }

    /// Rate boundary at stiffness `k`, N/(m·s): the upper root of (c′) (see
    /// [`Self::rate_interval`]), `≈ 2λk/(1 − λH'(0))` minus `O(H'(0)²k̇²/β)`.
    /// `None` where no rate is certified.
    pub fn rate_boundary(&self, stiffness_n_per_m: f64) -> Option<f64> {
        self.rate_interval(stiffness_n_per_m).map(|(_, hi)| hi)
    }
}

/// One point of the envelope over λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopePoint {
    /// The supremum over admissible λ of the certified rate at `k`, N/(m·s).
    pub rate_n_per_m_s: f64,
    /// The weight at which it is reached or approached, 1/s.
    pub lambda_per_s: f64,
}

/// The union over all weights `λ > 0` of the weighted certificates.
///
/// Each point of the union is certified by some fixed λ; a controller must commit
/// to one λ (changing λ along a trajectory changes `V`), so the envelope is an
/// analysis bound, and C3 uses one λ ((`c3_lambda_per_s` in `controllers`)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedEnvelope {
    model: IssModel,
}

impl WeightedEnvelope {
    /// The envelope for a device, period and `H'(0)` (s).
    pub fn new(device: DeviceParams, period: SamplingPeriod, hprime_s: f64) -> Result<Self, ParamError> {
        Ok(Self::for_model(IssModel::new(device, period, hprime_s)?))
    }

    /// Without compensator (`H'(0) = −T/2`).
    pub fn uncompensated(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self::for_model(IssModel::uncompensated(device, period))
    }

    /// The envelope for a loop model (device, period, `H'(0)`).
    pub const fn for_model(model: IssModel) -> Self {
        Self { model }
    }

    /// The loop model: device, period and `H'(0)`.
    pub const fn model(&self) -> &IssModel {
        &self.model
    }

    /// The certificate at one λ.
    pub fn at(&self, lambda_per_s: f64) -> Result<WeightedCertificate, ParamError> {
        WeightedCertificate::for_model(self.model, lambda_per_s)
    }

    /// Supremum of admissible weights at stiffness `k`: condition (b) needs
    /// `λ < b_eff/m_d = (b_d + H'(0)k)/m_d`. `None` when `b_eff ≤ 0`.
    pub fn lambda_sup(&self, stiffness_n_per_m: f64) -> Option<f64> {
        let l = (self.model.damping_ns_per_m() + self.model.hprime_s() * stiffness_n_per_m) / self.model.mass_kg();
        (l > 0.0).then_some(l)
    }

    /// Supremum over λ of the static limit, N/m: `b_d/|H'(0)|` for `H'(0) < 0`
    /// (`2b_d/T` without compensator, the passivity bound of eq 43), approached as
    /// λ → 0 but not reached (at λ = 0 the rate boundary vanishes). `None` when unbounded.
    pub fn static_limit_sup(&self) -> Option<f64> {
        (self.model.hprime_s() < 0.0).then(|| self.model.damping_ns_per_m() / -self.model.hprime_s())
    }

    /// The weights `λ` that certify the point `(k, k̇)`, as an open interval
    /// `(λ_lo, λ_hi)`; `None` when no weight does. Closed form: (b) is
    /// `λ < b_eff/m_d`; (a′) is `m_dλ² − b_effλ − k < 0` (λ between the roots);
    /// `γ > 0` is `λ(k + ½H'(0)k̇) > ½k̇`; (c′) is the quadratic in λ
    /// `4(b_eff − m_dλ)(λ(k + ½H'(0)k̇) − ½k̇) − H'(0)²k̇² > 0`. On the set where `β, γ > 0`
    /// the solution is one interval except possibly for `k ≤ 0` (then the lower one).
    pub fn certifying_lambdas(&self, stiffness_n_per_m: f64, rate_n_per_m_s: f64) -> Option<(f64, f64)> {
        let (k, r, m, h) = (
            stiffness_n_per_m,
            rate_n_per_m_s,
            self.model.mass_kg(),
            self.model.hprime_s(),
        );
        if !(k.is_finite() && r.is_finite()) {
            return None;
        }
        let b_eff = self.model.damping_ns_per_m() + h * k;
        // (a′): m_dλ² − b_effλ − k < 0 and λ > 0.
        let interval = quadratic_positive(-m, b_eff, k, (0.0, f64::INFINITY))?;
        // (b).
        let interval = linear_in_rate(-1.0, b_eff / m, interval)?;
        // γ > 0.
        let a = k + 0.5 * h * r;
        let interval = linear_in_rate(a, -0.5 * r, interval)?;
        // (c′): −4m_dA λ² + 4(b_eff A + ½m_d k̇)λ − (2b_eff k̇ + H'(0)²k̇²) > 0.
        quadratic_positive(
            -4.0 * m * a,
            4.0 * (b_eff * a + 0.5 * m * r),
            -(2.0 * b_eff * r + h * h * r * r),
            interval,
        )
    }

    /// True when some λ certifies `(k, k̇)`.
    pub fn certifies(&self, stiffness_n_per_m: f64, rate_n_per_m_s: f64) -> bool {
        self.certifying_lambdas(stiffness_n_per_m, rate_n_per_m_s).is_some()
    }

    /// Upper rate bound of (c′) at `(k, λ)` with (a′) required and (b) closed (`β ≥ 0`,
    /// so that for `H'(0) = 0` the supremum at `λ → b_eff/m_d` is reached); `−∞` when empty.
    fn closure_rate(&self, k: f64, l: f64) -> f64 {
        let beta = self.model.damping_ns_per_m() + self.model.hprime_s() * k - self.model.mass_kg() * l;
        let p = k + l * (self.model.damping_ns_per_m() + self.model.hprime_s() * k) - self.model.mass_kg() * l * l;
        if !(beta >= 0.0 && p > 0.0) {
            return f64::NEG_INFINITY;
        }
        let h = self.model.hprime_s();
        if h == 0.0 {
            // (c′) is β·(λk − ½k̇) > 0: k̇ < 2λk for every β > 0.
            return 2.0 * l * k;
        }
        match quadratic_roots(-h * h, -2.0 * beta * (1.0 - l * h), 4.0 * beta * l * k) {
            Some((_, hi)) => hi,
            None => f64::NEG_INFINITY,
        }
    }

    /// Supremum over λ of the certified rate at `k` (module docs), by golden-section
    /// search on `(0, b_eff/m_d)` with a fixed number of iterations. The objective (the
    /// upper root of (c′)) is quasi-concave in λ where it is positive: for a fixed rate
    /// `r* ≥ 0` with `k + ½H'(0)r* > 0`, the λ with root ≥ r* are where a concave quadratic
    /// in λ is ≥ 0, an interval. For `H'(0) ≠ 0` it vanishes at both ends (`β → 0`),
    /// so the maximum is inside; for `H'(0) = 0` it is `2λk`, largest at the end.
    /// `None` where no λ is admissible.
    pub fn rate_boundary(&self, stiffness_n_per_m: f64) -> Option<EnvelopePoint> {
        let k = stiffness_n_per_m;
        if !k.is_finite() {
            return None;
        }
        let hi = self.lambda_sup(k)?;
        let f = |l: f64| self.closure_rate(k, l);
        let inv_phi = 0.5 * (sqrt(5.0) - 1.0);
        let (mut a, mut b) = (0.0, hi);
        let mut c = b - inv_phi * (b - a);
        let mut d = a + inv_phi * (b - a);
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..GOLDEN_ITERATIONS {
            if fc < fd {
                a = c;
                c = d;
                fc = fd;
                d = a + inv_phi * (b - a);
                fd = f(d);
            } else {
                b = d;
                d = c;
                fd = fc;
                c = b - inv_phi * (b - a);
                fc = f(c);
            }
        }
        let mut best = EnvelopePoint {
            rate_n_per_m_s: fc,
            lambda_per_s: c,
        };
        for l in [d, a, b, hi] {
            let v = f(l);
            if v > best.rate_n_per_m_s {
                best = EnvelopePoint {
                    rate_n_per_m_s: v,
                    lambda_per_s: l,
                };
            }
        }
        (best.rate_n_per_m_s > f64::NEG_INFINITY).then_some(best)
    }
}

/// `H(jω) = (1 − e^{−jωT})/(jωT)·C(e^{jωT})` (eq 33 without truncation) as `(re, im)`.
pub fn hold_response(period_s: f64, omega_rad_per_s: f64, compensator: Option<&Compensator>) -> (f64, f64) {
    let theta = omega_rad_per_s * period_s;
    let (sin, cos) = (libm::sin(theta), libm::cos(theta));
    // (1 − e^{−jθ})/(jθ) = sin θ/θ − j(1 − cos θ)/θ.
    let (zr, zi) = if theta == 0.0 {
        (1.0, 0.0)
    } else {
        (sin / theta, -(1.0 - cos) / theta)
    };
    match compensator {
        None => (zr, zi),
        Some(c) => {
            let (z0, dz, d1) = c.coefficients();
            let (nr, ni) = (cos - z0, sin);
            let (dr, di) = (dz * cos + d1, dz * sin);
            let den = dr * dr + di * di;
            let (cr, ci) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
            (zr * cr - zi * ci, zr * ci + zi * cr)
        }
    }
}

/// Iterations of [`resonant_damping`]'s fixed point at most.
const RESONANCE_ITERATIONS: usize = 60;

/// The effective damping at the contact resonance, N·s/m:
/// `b_d + k·Im H(jω)/ω` with `ω = √(k·Re H(jω)/m_d)` (fixed point, at most 60 iterations).
/// To first order `Im H(jω)/ω = H'(0)` and this is `b_eff` of eq 35.
///
/// The iteration stops once the iterates repeat to the bit: a fixed point (`ω` maps
/// to itself) or a two-cycle in the last bits (`ω` maps back to the one before). Every
/// further iterate is then known, so the result is that of all 60 iterations, the
/// two-cycle's parity included, at a fraction of the `sin`/`cos` pairs (a C3
/// controller's set-up evaluates this a few hundred times, [`resonant_static_limit`]).
pub fn resonant_damping(
    device: DeviceParams,
    period: SamplingPeriod,
    compensator: Option<&Compensator>,
    stiffness_n_per_m: f64,
) -> f64 {
    let (m, t, k) = (device.mass_kg(), period.seconds(), stiffness_n_per_m);
    let nyquist = core::f64::consts::PI / t;
    let start = sqrt(k.max(0.0) / m).min(nyquist);
    // `(before, omega)` are the iterates i − 1 and i.
    let (mut before, mut omega) = (f64::NAN, start);
    for i in 1..=RESONANCE_ITERATIONS {
        let (re, _) = hold_response(t, omega, compensator);
        let next = sqrt((k * re / m).max(0.0)).min(nyquist);
        if next.to_bits() == omega.to_bits() {
            break;
        }
        if next.to_bits() == before.to_bits() {
            // Iterates alternate `next, omega, next, …` from i on: the last is `next`
            // when the iterations left after this one are even in number.
            if (RESONANCE_ITERATIONS - i) % 2 == 0 {
                omega = next;
            }
            break;
        }
        (before, omega) = (omega, next);
    }
    let eta = if omega > 0.0 {
        hold_response(t, omega, compensator).1 / omega
    } else {
        // Limit ω → 0: Im H(jω)/ω → H'(0), evaluated on a small frequency.
        let w = 1e-6 / t;
        hold_response(t, w, compensator).1 / w
    };
    device.damping_ns_per_m() + k * eta
}

/// The smallest stiffness at which [`resonant_damping`] reaches zero, N/m, searched
/// on a logarithmic grid up to 10⁹ N/m then bisected (bounded iterations); `None`
/// when none is found. An estimate of the exact Z-width, not a certificate: for the
/// Omega.7 at 2 ms it gives 739.6 N/m without compensator, 21.85 kN/m with the exact
/// FOH inverse and 18.78 kN/m with the paper's rounded one (exact sampled-loop
/// bounds: 739.6, 21.87 and 18.80 kN/m, docs/CERTIFICATE.md), where the first-order
/// model claims none, or 64 kN/m.
pub fn resonant_static_limit(
    device: DeviceParams,
    period: SamplingPeriod,
    compensator: Option<&Compensator>,
) -> Option<f64> {
    let f = |k: f64| resonant_damping(device, period, compensator, k);
    let mut lo = 1e-3 * device.damping_ns_per_m() / period.seconds();
    if !(f(lo) > 0.0) {
        return None;
    }
    let mut hi = lo;
    let mut found = false;
    for _ in 0..400 {
        hi = lo * 1.05;
        if hi > 1e9 {
            break;
        }
        if !(f(hi) > 0.0) {
            found = true;
            break;
        }
        lo = hi;
    }
    if !found {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const T: f64 = 0.002;

    fn omega7(lambda: f64) -> WeightedCertificate {
        WeightedCertificate::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER, lambda).unwrap()
    }

    #[test]
    fn static_limit_closed_form() {
        // (b_d − m_dλ)/(T/2) by hand: λ = 1 → (0.739 − 0.285)/0.001 = 454 N/m.
        assert_relative_eq!(omega7(1.0).static_limit().unwrap(), 454.0, max_relative = 1e-12);
        assert_relative_eq!(omega7(0.1).static_limit().unwrap(), 710.5, max_relative = 1e-12);
        // λ ≥ b_d/m_d: nothing certified.
        assert_eq!(omega7(0.739 / 0.285 + 1e-9).static_limit(), None);
    }

    #[test]
    fn rate_boundary_closed_form() {
        // λ = 1, k = 100: β = 0.739 − 0.1 − 0.285 = 0.354, (c′) is
        // −10⁻⁶k̇² − 2·0.354·1.001·k̇ + 141.6 = 0, upper root 199.743903516 (mpmath, 30 digits),
        // just below the first-order 200/1.001 = 199.8002.
        assert_relative_eq!(
            omega7(1.0).rate_boundary(100.0).unwrap(),
            199.743_903_515_987,
            max_relative = 1e-12
        );
        assert!(omega7(1.0).rate_boundary(100.0).unwrap() < 200.0 / 1.001);
        assert!(omega7(1.0).rate_boundary(454.0).is_none());
        // The lower root is finite for H'(0) ≠ 0: a steep drop of k is not certified.
        let (lo, _) = omega7(1.0).rate_interval(100.0).unwrap();
        // Product of the roots = 141.6/(−10⁻⁶) → lo = −141.6e6/199.7439.
        assert_relative_eq!(lo, -141.6e6 / 199.743_903_515_987, max_relative = 1e-9);
    }

    #[test]
    fn envelope_has_an_interior_maximum() {
        let env = WeightedEnvelope::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        assert_relative_eq!(env.static_limit_sup().unwrap(), 739.0, max_relative = 1e-12);
        // At k = 100 the upper root of (c′) vanishes at λ → b_eff/m_d = 2.2421 (β → 0); the
        // maximum, by a 300-step ternary search in mpmath (30 digits): 431.312971944 N/(m·s)
        // at λ* = 2.201665473 s⁻¹ (the first-order form would give 447.42 at the end).
        let p = env.rate_boundary(100.0).unwrap();
        assert_relative_eq!(p.rate_n_per_m_s, 431.312_971_944, max_relative = 1e-9);
        assert_relative_eq!(p.lambda_per_s, 2.201_665_473, max_relative = 1e-4);
    }

    #[test]
    fn zero_hprime_envelope_reaches_the_end() {
        // H'(0) = 0: (c′) is k̇ < 2λk for every β > 0, so the sup is 2λ_sup·k = 2(b_d/m_d)k.
        let env = WeightedEnvelope::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.0).unwrap();
        let p = env.rate_boundary(1000.0).unwrap();
        assert_relative_eq!(p.rate_n_per_m_s, 2.0 * 0.739 / 0.285 * 1000.0, max_relative = 1e-12);
    }

    /// The early stop changes nothing: the result equals that of all 60 iterations, to
    /// the bit, over stiffnesses from 10⁻³ N/m to past the Nyquist clamp, for three
    /// compensators and several devices and periods.
    #[test]
    fn resonant_damping_equals_sixty_iterations_to_the_bit() {
        fn sixty(d: DeviceParams, p: SamplingPeriod, c: Option<&Compensator>, k: f64) -> f64 {
            let (m, t) = (d.mass_kg(), p.seconds());
            let nyquist = core::f64::consts::PI / t;
            let mut omega = sqrt(k.max(0.0) / m).min(nyquist);
            for _ in 0..60 {
                let (re, _) = hold_response(t, omega, c);
                omega = sqrt((k * re / m).max(0.0)).min(nyquist);
            }
            let eta = if omega > 0.0 {
                hold_response(t, omega, c).1 / omega
            } else {
                let w = 1e-6 / t;
                hold_response(t, w, c).1 / w
            };
            d.damping_ns_per_m() + k * eta
        }
        let compensators = [
            None,
            Some(Compensator::exact_foh_inverse()),
            Some(Compensator::paper_rounded()),
        ];
        let devices = [
            DeviceParams::OMEGA7,
            DeviceParams::new(0.05, 3.0, 0.0).unwrap(),
            DeviceParams::new(2.0, 0.1, 0.0).unwrap(),
        ];
        let periods = [SamplingPeriod::PAPER, SamplingPeriod::new(1e-4).unwrap()];
        let mut cases = 0;
        for d in devices {
            for p in periods {
                for c in &compensators {
                    let mut k = 1e-3;
                    while k < 1e10 {
                        let got = resonant_damping(d, p, c.as_ref(), k);
                        assert_eq!(got.to_bits(), sixty(d, p, c.as_ref(), k).to_bits(), "k = {k:e}");
                        k *= 1.013;
                        cases += 1;
                    }
                }
            }
        }
        assert!(cases > 40_000);
    }

    #[test]
    fn hold_response_first_order() {
        // Small ω: Im H/ω → −T/2 without compensator and → 0 with the exact FOH inverse.
        let w = 1.0;
        assert_relative_eq!(hold_response(T, w, None).1 / w, -T / 2.0, max_relative = 1e-5);
        let c = Compensator::exact_foh_inverse();
        // The next term is O(T·(ωT)²) = O(4e-6·T).
        assert!((hold_response(T, w, Some(&c)).1 / w).abs() < 1e-4 * T);
    }
}
