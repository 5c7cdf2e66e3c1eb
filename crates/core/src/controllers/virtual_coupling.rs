//! Virtual coupling (Colgate, Stanley & Brown 1995; passivity bound of Colgate &
//! Schenkel 1997, paper eq 43).
//!
//! A massless proxy sits in the environment, joined to the device by a spring
//! `k_vc` and damper `b_vc`. Each step the proxy is placed where the coupling
//! force balances the environment force at the proxy,
//!
//! ```text
//! k_vc (x − x_p) + b_vc (ẋ − ẋ_p) = F_env(x_p, ẋ_p),   ẋ_p = (x_p − x_p(n−1))/T,
//! ```
//!
//! and the coupling force is commanded. For a linear wall `k_e` this is the series
//! spring `k_vc·k_e/(k_vc + k_e)` the operator feels (paper section V). The
//! sampled loop is passive when `k_vc < 2(b_d − |b_vc|)/T` (eq 43); the default
//! `k_vc` is 0.995 of that bound (the paper uses 735 of 739 N/m).

use crate::controller::{
    check_force_limit, finish_step, hold_on_nonfinite, ActiveLimit, Controller, Diagnostics, Sample,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::environment::{Environment, RootForce};
use crate::error::{non_negative, positive, within, ParamError};
use crate::iss::virtual_coupling_limit;
use crate::math::sqrt;

/// Smallest coupling stiffness `k_vc`, N/m.
pub const MIN_COUPLING_STIFFNESS_N_PER_M: f64 = 1e-6;

/// `k_vc` when it is within a coupling's bounds, [`MIN_COUPLING_STIFFNESS_N_PER_M`] to a
/// wall's largest stiffness, else the error naming `vc_stiffness_n_per_m`: the one check
/// of the controller's and of the Z-width analysis's coupling.
pub fn checked_coupling_stiffness(stiffness_n_per_m: f64) -> Result<f64, ParamError> {
    within(
        "vc_stiffness_n_per_m",
        stiffness_n_per_m,
        MIN_COUPLING_STIFFNESS_N_PER_M,
        crate::environment::MAX_WALL_STIFFNESS_N_PER_M,
        "a stiffness from 1e-6 to 1e9 N/m",
    )
}

/// Fraction of the passivity bound used by [`VirtualCouplingConfig::passive_default`].
pub const DEFAULT_BOUND_FRACTION: f64 = 0.995;

/// Coupling spring, damper, period and saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualCouplingConfig {
    /// Coupling stiffness `k_vc`, N/m.
    pub stiffness_n_per_m: f64,
    /// Coupling damping `b_vc`, N·s/m.
    pub damping_ns_per_m: f64,
    /// Sampling period, s.
    pub period_s: f64,
    /// Saturation of the commanded force, N.
    pub force_limit_n: f64,
}

impl VirtualCouplingConfig {
    /// Explicit coupling parameters (`1e-6 ≤ k_vc ≤ 1e9 N/m`, `0 ≤ b_vc ≤ 1e6 N·s/m`: a
    /// wall's bounds, as a 1e300 N/m coupling rendered 1e282 N; below 1e-6 N/m the
    /// Z-width search of the loop underflowed to "nothing stable").
    pub fn new(stiffness_n_per_m: f64, damping_ns_per_m: f64, period: SamplingPeriod) -> Result<Self, ParamError> {
        use crate::environment::MAX_WALL_DAMPING_NS_PER_M;
        let k = positive("vc_stiffness_n_per_m", stiffness_n_per_m)?;
        let b = non_negative("vc_damping_ns_per_m", damping_ns_per_m)?;
        Ok(Self {
            stiffness_n_per_m: checked_coupling_stiffness(k)?,
            damping_ns_per_m: within(
                "vc_damping_ns_per_m",
                b,
                0.0,
                MAX_WALL_DAMPING_NS_PER_M,
                "a damping of at most 1e6 N·s/m",
            )?,
            period_s: period.seconds(),
            force_limit_n: f64::INFINITY,
        })
    }

    /// `b_vc` given, `k_vc` = `DEFAULT_BOUND_FRACTION` × `2(b_d − |b_vc|)/T`.
    /// Fails when `|b_vc| ≥ b_d` (no passive coupling spring exists).
    pub fn passive_default(
        device: DeviceParams,
        period: SamplingPeriod,
        damping_ns_per_m: f64,
    ) -> Result<Self, ParamError> {
        let bound = virtual_coupling_limit(device, period, damping_ns_per_m);
        if !(bound > 0.0) {
            return Err(ParamError::new(
                "vc_damping_ns_per_m",
                damping_ns_per_m,
                "|b_vc| < b_d (else no passive k_vc exists)",
            ));
        }
        Self::new(DEFAULT_BOUND_FRACTION * bound, damping_ns_per_m, period)
    }

    /// With a force saturation.
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }
}

/// Virtual coupling to a proxy in the environment `E`.
#[derive(Debug, Clone, Copy)]
pub struct VirtualCoupling<E> {
    config: VirtualCouplingConfig,
    environment: E,
    proxy_m: f64,
    /// The proxy of the step before, `p(n−2)`: with `proxy_m` it extrapolates the
    /// starting point of the next solve.
    proxy_before_m: f64,
    /// `√p(n−1)` and `√p(n−2)` as the solve in the root found them (see
    /// [`Environment::smooth_in_root`]): the next guess in the root is extrapolated
    /// from these, with no square root between one step's proxy and the next solve.
    proxy_root: f64,
    proxy_root_before: f64,
    /// `1/T`, so that the proxy solve multiplies instead of dividing.
    inv_period_per_s: f64,
    diag: Diagnostics,
}

/// Bound on the residual evaluations of one proxy solve. A warm-started solve needs
/// one or two in the root, two or three in the penetration; the bisection fallback
/// halves the bracket at least every second evaluation, which from `[0, x]` reaches
/// the tolerance within ≈ 110.
const PROXY_ITERATIONS: usize = 128;

/// Relative tolerance of the proxy, `1e-15·x`. The former Illinois iteration
/// stopped at a bracket of `1e-15·(1 + x)`: the same for penetrations of a metre
/// and more, but coarse at shallow contact, where it put the force off by up to
/// 8e-10 relative; this one is right to ≈ 1e-13 there too (tests below).
const PROXY_TOLERANCE: f64 = 1e-15;

/// An iterate is accepted without evaluating it when its predicted error (the first
/// term the reverted step leaves out, or from the last two Newton steps where the
/// derivatives are unknown) moves the proxy by less than
/// `PROXY_TOLERANCE·x/PREDICTED_MARGIN` …
const PREDICTED_MARGIN: f64 = 10.0;

/// … and the residual it predicts is below this fraction of the environment force,
/// so the force is right to ≈ 1e-13 relative also where the proxy is shallow.
const PREDICTED_FORCE_FRACTION: f64 = 1e-13;

/// … and the step is in the regime where the prediction holds: `|a₂·s| ≤` this
/// (reverted step), or the last step at most this fraction of the one before (Newton).
const PREDICTED_RATIO: f64 = 1e-3;

impl<E: Environment> VirtualCoupling<E> {
    /// Coupling with `config` to `environment`, proxy at rest at the surface.
    pub fn new(config: VirtualCouplingConfig, environment: E) -> Self {
        Self {
            config,
            environment,
            proxy_m: 0.0,
            proxy_before_m: 0.0,
            proxy_root: 0.0,
            proxy_root_before: 0.0,
            inv_period_per_s: 1.0 / config.period_s,
            diag: Diagnostics::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &VirtualCouplingConfig {
        &self.config
    }

    /// Current proxy penetration, m.
    pub fn proxy_m(&self) -> f64 {
        self.proxy_m
    }

    /// Residual `r` of the proxy balance at proxy penetration `p = p(w)` for the
    /// unknown `w` of `U`, its derivatives in `w` (NaN where the environment gives
    /// none) and the environment force, with `ẋ_p = (p − p(n−1))/T` and
    /// `G(w) = F_env(p(w), ẋ_p(w))`:
    ///
    /// ```text
    /// r(w)   = k_vc (x − p) + b_vc (v − ẋ_p) − G(w)
    /// r'(w)  = −(k_vc + b_vc/T)·p'(w) − G'(w)
    /// r''(w) = −(k_vc + b_vc/T)·p''(w) − G''(w),   r'''(w) = −G'''(w)
    /// ```
    #[inline]
    fn residual<U: Unknown>(&self, x: f64, v: f64, w: f64) -> Balance {
        let inv_t = self.inv_period_per_s;
        let p = U::penetration(w);
        let vp = (p - self.proxy_m) * inv_t;
        let g = U::proxy_force(&self.environment, w, vp, self.proxy_m, inv_t);
        let spring = self.spring();
        let r = self.coupling::<U>(x, v, w) - g.force_n;
        let dr = -spring * U::slope(w) - g.slope;
        let [g2, g3, g4, g5] = g.higher;
        Balance {
            r,
            dr,
            higher: [-spring * U::CURVATURE - g2, -g3, -g4, -g5],
            f: g.force_n,
            df: g.slope,
        }
    }

    /// Places the proxy in `[0, x]`: the root of the balance `r(p) = 0` (`r` falls
    /// with `p` for a wall whose force grows with penetration and rate).
    ///
    /// Returns `0` when `r(0) ≤ 0` (the coupling cannot push the proxy in) and `x`
    /// when `r(x) ≥ 0` (the environment cannot hold it back). Otherwise it solves for
    /// `w = √p` where the environment is smooth in the root
    /// ([`Environment::smooth_in_root`], Hunt–Crossley with `n = 1.5`: `r` is then a
    /// polynomial in `w` and a step takes no square root) and for `p` itself
    /// elsewhere (a linear wall's `r` is linear in `p`), with
    /// [`bracketed_newton`](Self::bracketed_newton).
    ///
    /// Returns the proxy, the unknown it was solved for (`√p` or `p`) and the
    /// coupling force there (before the clamp at 0).
    fn solve_proxy(&self, x: f64, v: f64) -> (f64, f64, f64) {
        let r_lo = self.residual::<Penetration>(x, v, 0.0).r;
        if r_lo <= 0.0 {
            // The coupling cannot push the proxy in.
            return (0.0, 0.0, self.coupling_at_surface(x, v));
        }
        // The proxy extrapolated from the last two steps (clamped into `[0, x]`).
        if self.environment.smooth_in_root() {
            let w = (2.0 * self.proxy_root - self.proxy_root_before).max(0.0);
            // The clamp in a branch: a `min` with `√x` would put a square root on the
            // loop's dependency chain.
            let w = if w * w < x { w } else { clamped_root(x) };
            // At `w = 0` the balance is flat in `w` (no Newton step): start a proxy that
            // was at the surface where the coupling alone would put it, at or beyond
            // the root (the environment's force only lowers `r`).
            let w = if w > 0.0 { w } else { self.coupling_root(r_lo, x) };
            let (p, w) = self.bracketed_newton::<Root>(x, v, r_lo, w, sqrt(x));
            (p, w, self.coupling::<Root>(x, v, w))
        } else {
            let guess = (2.0 * self.proxy_m - self.proxy_before_m).max(0.0);
            let (p, w) = self.bracketed_newton::<Penetration>(x, v, r_lo, guess.min(x), x);
            (p, w, self.coupling::<Penetration>(x, v, w))
        }
    }

    /// The coupling force `k_vc (x − p) + b_vc (v − ẋ_p)` with the proxy at `p(w)`. In
    /// the root as `C₀ − (k_vc + b_vc/T)·w²`, with `C₀` its value at the surface: the
    /// only term that waits for `x` is ready at once, and after the solve it is one
    /// multiplication and a subtraction from `w`.
    #[inline]
    fn coupling<U: Unknown>(&self, x: f64, v: f64, w: f64) -> f64 {
        let p = U::penetration(w);
        if U::IS_ROOT {
            self.coupling_at_surface(x, v) - self.spring() * p
        } else {
            let c = &self.config;
            c.stiffness_n_per_m * (x - p) + c.damping_ns_per_m * (v - (p - self.proxy_m) * self.inv_period_per_s)
        }
    }

    /// `k_vc + b_vc/T`: the coupling force's slope in `p`, with the proxy's rate.
    #[inline]
    fn spring(&self) -> f64 {
        self.config.stiffness_n_per_m + self.config.damping_ns_per_m * self.inv_period_per_s
    }

    /// The coupling force with the proxy at the surface, `k_vc·x + b_vc (v + p(n−1)/T)`.
    #[inline]
    fn coupling_at_surface(&self, x: f64, v: f64) -> f64 {
        let c = &self.config;
        c.stiffness_n_per_m * x + c.damping_ns_per_m * (v + self.proxy_m * self.inv_period_per_s)
    }

    /// `√p` of the root of the coupling's own balance, `r(0) − (k_vc + b_vc/T)·p = 0`,
    /// clamped to `√x`.
    #[cold]
    #[inline(never)]
    fn coupling_root(&self, r_lo: f64, x: f64) -> f64 {
        sqrt((r_lo / self.spring()).min(x))
    }

    /// The root of `r(w)` on `[0, w_hi]` (`p(w_hi) = x`), given `r(0) = r_lo > 0`,
    /// as a penetration in `[0, x]` and the `w` it came from.
    ///
    /// Steps start from `w` and are kept inside a shrinking bracket `[lo, hi]` with
    /// `r(lo) > 0 > r(hi)`; a step that leaves the bracket, or that is more than half
    /// the step before it, is replaced by bisection (an environment without partials
    /// gets secant slopes). It stops when a Newton step `s = −r/r'` moves `p` by at
    /// most `PROXY_TOLERANCE·x`, or when the next iterate's predicted error is far
    /// below that and below `PREDICTED_FORCE_FRACTION` of the force:
    ///
    /// - Where the balance's derivatives to the fifth are known and smooth (the root
    ///   of a Hunt–Crossley `n = 1.5` contact, whose `r(w)` is a polynomial of degree
    ///   five; [`RootForce`]), the step reverts the Taylor series of `r` at `w`
    ///   through `s⁴` ([`reverted_step`]; through `s²` it is Chebyshev's method), and
    ///   its error is the first term left out, `A₅s⁵`. From a warm start one
    ///   evaluation usually ends the solve, two where the guess of `w` is off by more
    ///   than ≈ 5·10⁻⁴ (relative).
    /// - Elsewhere it is Newton's, with the error `|s|·(s/s₋)²` predicted from the
    ///   last two steps: two or three evaluations (the former Illinois iteration
    ///   needed a dozen).
    #[inline]
    fn bracketed_newton<U: Unknown>(&self, x: f64, v: f64, r_lo: f64, mut w: f64, w_hi: f64) -> (f64, f64) {
        let tol = PROXY_TOLERANCE * x;
        // `p(w)` rounded may pass `x` by an ulp where `w_hi = √x` was rounded up.
        let done = |w: f64| (U::penetration(w).min(x), w);
        let (mut lo, mut hi) = (0.0, w_hi);
        // `r(hi) < 0` known; until then `hi = w_hi` is only the end of the interval.
        let mut hi_known = false;
        let mut last_step = w_hi;
        let mut last_was_newton = false;
        // The point evaluated before `w`, for a secant slope when `E` gives none.
        let (mut w_before, mut r_before) = (0.0, r_lo);
        for _ in 0..PROXY_ITERATIONS {
            let Balance {
                r,
                mut dr,
                higher,
                f,
                df,
            } = self.residual::<U>(x, v, w);
            let has_slope = !dr.is_nan();
            if !has_slope {
                dr = (r - r_before) / (w - w_before);
                (w_before, r_before) = (w, r);
            }
            if r > 0.0 {
                if w >= w_hi {
                    return (x, w_hi); // the environment cannot hold the proxy back
                }
                lo = w;
            } else if r == 0.0 {
                return done(w);
            } else {
                // r < 0, or NaN (hostile input): shrink from above, as the former
                // Illinois iteration did, so that the loop still ends.
                hi = w;
                hi_known = true;
            }
            let newton = w - r / dr;
            let step = newton - w;
            if U::change(w, step) <= tol {
                return done(newton.max(lo).min(hi));
            }
            let curved = has_slope && higher.iter().all(|d| d.is_finite());
            // A prediction holds only where the step keeps the force clear of its clamp
            // at 0: beyond it the balance loses the force's slope, which no estimate
            // from this side sees (a review found a proxy 290 tolerances off there).
            let smooth_ahead = f > 2.0 * (df * step).abs();
            let (candidate, accept) = if curved {
                let (correction, predicted, a2) = reverted_step(step, dr, higher);
                let candidate = newton + correction;
                let inside = candidate > lo && candidate < hi;
                let accept = inside
                    && smooth_ahead
                    && (a2 * step).abs() <= PREDICTED_RATIO
                    && PREDICTED_MARGIN * U::change(candidate, predicted) <= tol
                    && (dr * predicted).abs() <= PREDICTED_FORCE_FRACTION * f;
                (candidate, accept)
            } else {
                // Quadratic convergence (Newton, not secant): the error after this step
                // ≈ |step|·(step/last_step)².
                let ratio = step / last_step;
                let predicted = step.abs() * ratio * ratio;
                let inside = newton > lo && newton < hi;
                let accept = has_slope
                    && last_was_newton
                    && inside
                    && smooth_ahead
                    && ratio.abs() <= PREDICTED_RATIO
                    && PREDICTED_MARGIN * U::change(newton, predicted) <= tol
                    && (dr * predicted).abs() <= PREDICTED_FORCE_FRACTION * f;
                (newton, accept)
            };
            if accept {
                return done(candidate);
            }
            let step = candidate - w;
            let inside = candidate > lo && candidate < hi;
            last_was_newton = inside && 2.0 * step.abs() <= last_step.abs();
            let next = if last_was_newton {
                candidate
            } else if !hi_known && candidate >= hi {
                w_hi // overshoot past an unchecked end: is the root at x?
            } else {
                0.5 * (lo + hi)
            };
            let step = next - w;
            if U::change(w, step) <= tol {
                return done(next);
            }
            last_step = step;
            w = next;
        }
        done(w)
    }
}

/// The root of the balance's Taylor polynomial at `w`, by series reversion
/// (Abramowitz & Stegun 1964, 3.6.25): with Newton's step `t = −r/r'` and
/// `aₖ = r⁽ᵏ⁾/(k!·r')`, the root is at `w + t + A₂t² + A₃t³ + A₄t⁴ + A₅t⁵ + …`,
///
/// ```text
/// A₂ = −a₂,  A₃ = 2a₂² − a₃,  A₄ = 5a₂(a₃ − a₂²) − a₄,
/// A₅ = 14a₂⁴ − 21a₂²a₃ + 6a₂a₄ + 3a₃² − a₅.
/// ```
///
/// Through `A₃` this is Chebyshev's method. Returns the correction to Newton's
/// iterate through `t⁴`, `|A₅t⁵|` (the first term left out: the step's error to
/// leading order) and `a₂` (`|a₂t| ≪ 1` is the regime where that estimate holds).
#[inline]
fn reverted_step(t: f64, dr: f64, [d2, d3, d4, d5]: [f64; 4]) -> (f64, f64, f64) {
    let inv = 1.0 / dr;
    let a2 = 0.5 * d2 * inv;
    let a3 = d3 * inv * (1.0 / 6.0);
    let a4 = d4 * inv * (1.0 / 24.0);
    let a5 = d5 * inv * (1.0 / 120.0);
    let c3 = 2.0 * a2 * a2 - a3;
    let c4 = 5.0 * a2 * (a3 - a2 * a2) - a4;
    let c5 = 14.0 * a2 * a2 * a2 * a2 - 21.0 * a2 * a2 * a3 + 6.0 * a2 * a4 + 3.0 * a3 * a3 - a5;
    let t2 = t * t;
    (t2 * ((c3 * t - a2) + c4 * t2), (c5 * t2 * t2 * t).abs(), a2)
}

/// `√x` for a guess clamped to `x`, out of line so that the compiler branches to it.
#[cold]
#[inline(never)]
fn clamped_root(x: f64) -> f64 {
    sqrt(x)
}

/// The unknown a proxy solve steps in: the penetration `p` itself or its root.
trait Unknown {
    /// The penetration `p(w)`.
    fn penetration(w: f64) -> f64;
    /// `dp/dw`.
    fn slope(w: f64) -> f64;
    /// `d²p/dw²`, a constant.
    const CURVATURE: f64;
    /// Whether `w = √p`.
    const IS_ROOT: bool;
    /// `|p(w + dw) − p(w)|`: how far a step `dw` moves the proxy.
    fn change(w: f64, dw: f64) -> f64;
    /// The environment force on the proxy at `p(w)`, moving at `vp = (p(w) − p₋)/T`,
    /// and its total derivative in `w` (through `p` and `vp`).
    fn proxy_force<E: Environment>(environment: &E, w: f64, vp: f64, previous_m: f64, inv_t: f64) -> RootForce;
}

/// The balance `r(w)` and its derivatives in `w` (NaN where unknown), and the
/// environment force.
struct Balance {
    r: f64,
    dr: f64,
    /// `[r⁽²⁾, r⁽³⁾, r⁽⁴⁾, r⁽⁵⁾]`, derivatives in `w`.
    higher: [f64; 4],
    f: f64,
    /// `dG/dw`, the environment force's slope.
    df: f64,
}

/// `w = p`.
struct Penetration;

impl Unknown for Penetration {
    const CURVATURE: f64 = 0.0;
    const IS_ROOT: bool = false;
    #[inline]
    fn penetration(w: f64) -> f64 {
        w
    }
    #[inline]
    fn slope(_: f64) -> f64 {
        1.0
    }
    #[inline]
    fn change(_: f64, dw: f64) -> f64 {
        dw.abs()
    }
    #[inline]
    fn proxy_force<E: Environment>(environment: &E, w: f64, vp: f64, _: f64, inv_t: f64) -> RootForce {
        let (f, df_dx, df_dv) = environment.force_and_partials(w, vp);
        RootForce {
            force_n: f,
            slope: df_dx + df_dv * inv_t,
            higher: [f64::NAN; 4],
        }
    }
}

/// `w = √p`.
struct Root;

impl Unknown for Root {
    const CURVATURE: f64 = 2.0;
    const IS_ROOT: bool = true;
    #[inline]
    fn penetration(w: f64) -> f64 {
        w * w
    }
    #[inline]
    fn slope(w: f64) -> f64 {
        2.0 * w
    }
    #[inline]
    fn change(w: f64, dw: f64) -> f64 {
        (dw * (2.0 * w + dw)).abs()
    }
    #[inline]
    fn proxy_force<E: Environment>(environment: &E, w: f64, _: f64, previous_m: f64, inv_t: f64) -> RootForce {
        environment.proxy_force_at_root(w, previous_m, inv_t)
    }
}

impl<E: Environment> Controller for VirtualCoupling<E> {
    fn step(&mut self, sample: &Sample) -> f64 {
        if !sample.is_valid() {
            return hold_on_nonfinite(&mut self.diag);
        }
        let x = sample.position_m;
        let v = sample.velocity_m_per_s;
        let previous_force = self.diag.force_n;
        let c = self.config;
        let (proxy, root, force, in_contact) = if x > 0.0 {
            let (p, w, f) = self.solve_proxy(x, v);
            (p, w, f.max(0.0), p > 0.0)
        } else {
            (x.min(0.0), 0.0, 0.0, false)
        };
        self.diag.in_contact = in_contact;
        let k = if in_contact && x > 0.0 { force / x } else { 0.0 };
        // k_dis = F_e/x of this coupling's own environment model, as the proxy and
        // the contact above: `sample.env_force_n` is the same number only when the
        // caller evaluates the same model (a replayed log or another model differs),
        // and the evaluation is off the solve's dependency chain (≈ free in time).
        self.diag.displayed_stiffness_n_per_m = if x > 0.0 {
            self.environment.force_n(x, v) / x
        } else {
            0.0
        };
        self.diag.rendered_stiffness_n_per_m = k;
        self.diag.max_stiffness_n_per_m = c.stiffness_n_per_m;
        self.diag.active_limit = if in_contact {
            ActiveLimit::Passivity
        } else {
            ActiveLimit::OutOfContact
        };
        self.diag.uncompensated_force_n = force;
        let out = finish_step(&mut self.diag, force, c.force_limit_n, previous_force);
        if self.diag.active_limit != ActiveLimit::NonFinite {
            self.proxy_before_m = self.proxy_m;
            self.proxy_m = proxy.max(0.0);
            self.proxy_root_before = self.proxy_root;
            self.proxy_root = root.max(0.0);
        }
        out
    }

    fn reset(&mut self) {
        self.proxy_m = 0.0;
        self.proxy_before_m = 0.0;
        self.proxy_root = 0.0;
        self.proxy_root_before = 0.0;
        self.diag = Diagnostics::default();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "vc"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::{AnyEnvironment, HuntCrossley, LinearWall};
    use approx::assert_relative_eq;
    extern crate std;
    use std::format;

    #[test]
    fn linear_wall_gives_series_spring() {
        let cfg = VirtualCouplingConfig::new(735.0, 0.0, SamplingPeriod::PAPER).unwrap();
        let wall = LinearWall::new(300.0, 0.0).unwrap();
        let mut vc = VirtualCoupling::new(cfg, wall);
        let f = vc.step(&Sample::new(0.01, 3.0));
        // Paper section V: 1/(1/300 + 1/735) = 213.0 N/m.
        assert_relative_eq!(f / 0.01, 1.0 / (1.0 / 300.0 + 1.0 / 735.0), max_relative = 1e-9);
    }

    #[test]
    fn hunt_crossley_proxy_balances() {
        let cfg = VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.0).unwrap();
        assert_relative_eq!(cfg.stiffness_n_per_m, 0.995 * 739.0, max_relative = 1e-9);
        let mut vc = VirtualCoupling::new(cfg, HuntCrossley::PAPER);
        let x = 0.02;
        let f = vc.step(&Sample::new(x, 0.0));
        let p = vc.proxy_m();
        let vp = p / 0.002;
        assert!(p > 0.0 && p < x);
        assert_relative_eq!(f, HuntCrossley::PAPER.force_n(p, vp), max_relative = 1e-9);
        assert_relative_eq!(f, cfg.stiffness_n_per_m * (x - p), max_relative = 1e-9);
    }

    /// Sets the proxy history and solves once (the controller's state before a step).
    /// Returns the proxy and the coupling force the step would command (before its clamp).
    fn solve_from<E: Environment>(
        vc: &mut VirtualCoupling<E>,
        p_prev: f64,
        p_before: f64,
        x: f64,
        v: f64,
    ) -> (f64, f64) {
        vc.proxy_m = p_prev;
        vc.proxy_before_m = p_before;
        vc.proxy_root = p_prev.sqrt();
        vc.proxy_root_before = p_before.sqrt();
        let (p, _, f) = vc.solve_proxy(x, v);
        (p, f)
    }

    /// The coupling force the step commands (before the clamp at 0) with the proxy at `p`.
    fn coupling_force(c: &VirtualCouplingConfig, p_prev: f64, x: f64, v: f64, p: f64) -> f64 {
        let vp = (p - p_prev) / c.period_s;
        c.stiffness_n_per_m * (x - p) + c.damping_ns_per_m * (v - vp)
    }

    /// The proxy balance written out again, independently of `VirtualCoupling::residual`
    /// (`force_n` only, division by `T`).
    fn reference_residual<E: Environment>(
        c: &VirtualCouplingConfig,
        env: &E,
        p_prev: f64,
        x: f64,
        v: f64,
        p: f64,
    ) -> f64 {
        let vp = (p - p_prev) / c.period_s;
        c.stiffness_n_per_m * (x - p) + c.damping_ns_per_m * (v - vp) - env.force_n(p, vp)
    }

    /// The root by plain bisection on `[0, x]`, to the last bit (until the midpoint
    /// is one of the ends): 0 or x where the balance has no sign change, as documented.
    fn bisection_root<E: Environment>(c: &VirtualCouplingConfig, env: &E, p_prev: f64, x: f64, v: f64) -> f64 {
        let r = |p| reference_residual(c, env, p_prev, x, v, p);
        if r(0.0) <= 0.0 {
            return 0.0;
        }
        if r(x) >= 0.0 {
            return x;
        }
        let (mut lo, mut hi) = (0.0, x);
        for _ in 0..2200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if r(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The former solver (bracketed Illinois on `[0, x]`, 60 iterations, bracket
    /// 1e-15·(1 + x)), kept to check that the new one agrees with it.
    fn former_illinois<E: Environment>(c: &VirtualCouplingConfig, env: &E, p_prev: f64, x: f64, v: f64) -> f64 {
        let r = |p| reference_residual(c, env, p_prev, x, v, p);
        let (mut lo, mut hi) = (0.0, x);
        let (mut f_lo, mut f_hi) = (r(lo), r(hi));
        if f_lo <= 0.0 {
            return lo;
        }
        if f_hi >= 0.0 {
            return hi;
        }
        let mut side = 0i8;
        let mut p = hi;
        for _ in 0..60 {
            p = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            if !(p > lo && p < hi) {
                p = 0.5 * (lo + hi);
            }
            let f_p = r(p);
            if f_p == 0.0 || (hi - lo) <= 1e-15 * (1.0 + x.abs()) {
                break;
            }
            if f_p > 0.0 {
                lo = p;
                f_lo = f_p;
                if side == 1 {
                    f_hi *= 0.5;
                }
                side = 1;
            } else {
                hi = p;
                f_hi = f_p;
                if side == -1 {
                    f_lo *= 0.5;
                }
                side = -1;
            }
        }
        p
    }

    /// An environment that gives no partials (the trait's provided method): the solve
    /// must still find the root, with secant slopes.
    struct NoPartials<E>(E);

    impl<E: Environment> Environment for NoPartials<E> {
        fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
            self.0.force_n(penetration_m, velocity_m_per_s)
        }
    }

    /// An environment solved in the root without curvatures: Newton steps there.
    struct RootWithoutCurvature<E>(E);

    impl<E: Environment> Environment for RootWithoutCurvature<E> {
        fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
            self.0.force_n(penetration_m, velocity_m_per_s)
        }
        fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
            self.0.force_and_partials(penetration_m, velocity_m_per_s)
        }
        fn smooth_in_root(&self) -> bool {
            self.0.smooth_in_root()
        }
        fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
            RootForce {
                higher: [f64::NAN; 4],
                ..self.0.proxy_force_at_root(root, previous_m, inv_period_per_s)
            }
        }
    }

    /// An environment solved in the root without any derivative: secant steps there.
    struct RootWithoutPartials<E>(E);

    impl<E: Environment> Environment for RootWithoutPartials<E> {
        fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
            self.0.force_n(penetration_m, velocity_m_per_s)
        }
        fn smooth_in_root(&self) -> bool {
            self.0.smooth_in_root()
        }
    }

    /// Counts the environment evaluations of the solve.
    struct Counting<'a, E>(E, &'a core::cell::Cell<u32>);

    impl<E: Environment> Environment for Counting<'_, E> {
        fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
            self.0.force_n(penetration_m, velocity_m_per_s)
        }
        fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
            self.1.set(self.1.get() + 1);
            self.0.force_and_partials(penetration_m, velocity_m_per_s)
        }
        fn smooth_in_root(&self) -> bool {
            self.0.smooth_in_root()
        }
        fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
            self.1.set(self.1.get() + 1);
            self.0.proxy_force_at_root(root, previous_m, inv_period_per_s)
        }
    }

    /// Stats of one comparison sweep: cases, worst errors found.
    #[derive(Default, Debug)]
    struct Sweep {
        cases: u32,
        /// Cases solved in the root (and there also without curvatures and without slopes).
        in_root: u32,
        at_zero: u32,
        at_x: u32,
        /// Largest force error as a fraction of what the check allows.
        worst_force_budget: f64,
        /// Largest relative force error where the force is well conditioned (not below
        /// 1 % of the terms that make it up, `k_vc·x`, `b_vc·|v|`, `b_vc·|ẋ_p|`) …
        worst_force_relative: f64,
        /// … and the same for the former Illinois iteration.
        worst_former_force_relative: f64,
        worst_proxy_vs_bisection: f64,
        worst_proxy_vs_former: f64,
    }

    /// How far a solve may put the proxy from the bisection root: the tolerance
    /// `PROXY_TOLERANCE·x`; plus the rounding of the balance's terms (of size `terms`,
    /// a few ulps), over its smallest slope `k_vc + b_vc/T`, within which two
    /// evaluations of the balance in another order may disagree about its sign (the
    /// solve in the root evaluates the Hunt–Crossley force as `w³(c₀ + c₁w²)`, the
    /// reference as `x·√x·(k_e + b_e ẋ)`); plus a couple of the smallest steps
    /// between doubles.
    fn proxy_tolerance(c: &VirtualCouplingConfig, x: f64, terms: f64) -> f64 {
        PROXY_TOLERANCE * x + rounding_floor(c, terms) + 1e-323
    }

    /// The rounding part of [`proxy_tolerance`].
    fn rounding_floor(c: &VirtualCouplingConfig, terms: f64) -> f64 {
        4.0 * f64::EPSILON * terms / (c.stiffness_n_per_m + c.damping_ns_per_m / c.period_s)
    }

    /// Checks one solve, its proxy `p` and force `f`, against the bisection root `p_ref`:
    /// proxy within the tolerance `PROXY_TOLERANCE·x`, force within 1e-12 relative plus a floor (what that
    /// tolerance allows, and the rounding of the terms that cancel in the force).
    /// Returns the force error, the floor and the size of those terms.
    fn check_case(
        c: &VirtualCouplingConfig,
        p_prev: f64,
        x: f64,
        v: f64,
        (p, f): (f64, f64),
        p_ref: f64,
        case: &str,
    ) -> [f64; 3] {
        assert!((0.0..=x).contains(&p), "proxy {p:e} outside [0, x], {case}");
        let vp = (p_ref - p_prev) / c.period_s;
        // The terms of the balance, also as the solve in the root writes the coupling
        // force, `k_vc·x + b_vc (v + p(n−1)/T) − (k_vc + b_vc/T)·p`.
        let terms = c.stiffness_n_per_m * x + c.damping_ns_per_m * (v.abs() + vp.abs() + (p_prev + p_ref) / c.period_s);
        let dp = (p - p_ref).abs();
        let tol = proxy_tolerance(c, x, terms);
        assert!(
            dp <= tol,
            "proxy {p:e} vs bisection {p_ref:e} ({dp:e} > {tol:e}), {case}"
        );
        let f_ref = coupling_force(c, p_prev, x, v, p_ref);
        let from_tolerance = (c.stiffness_n_per_m + c.damping_ns_per_m / c.period_s) * PROXY_TOLERANCE * x;
        let floor = from_tolerance + 4.0 * f64::EPSILON * terms;
        let df = (f - f_ref).abs();
        assert!(
            df <= 1e-12 * f_ref.abs() + floor,
            "force {f:e} vs bisection {f_ref:e}, {case}"
        );
        [df, floor, terms]
    }

    /// Solves every (x, v, p(n−1), p(n−2)) of the grid with `env` (Newton) and with
    /// `env` behind [`NoPartials`] (secant), checks both with [`check_case`], and the
    /// Newton proxy against the former Illinois result to the former tolerance.
    fn sweep<E: Environment>(c: VirtualCouplingConfig, env: E, xs: &[f64], vs: &[f64], sweep: &mut Sweep) {
        let reference_env = NoPartials(&env);
        let mut newton = VirtualCoupling::new(c, &env);
        let mut secant = VirtualCoupling::new(c, NoPartials(&env));
        let mut root_newton = VirtualCoupling::new(c, RootWithoutCurvature(&env));
        let mut root_secant = VirtualCoupling::new(c, RootWithoutPartials(&env));
        for &x in xs {
            for &v in vs {
                for p_prev in [0.0, 1e-9 * x, 0.3 * x, 0.9 * x, x, 3.0 * x, 1e-7, 0.01] {
                    let p_ref = bisection_root(&c, &reference_env, p_prev, x, v);
                    let p_old = former_illinois(&c, &reference_env, p_prev, x, v);
                    for p_before in [p_prev, 0.0, 2.0 * p_prev, 0.5 * p_prev + 1e-6] {
                        let case = format!("x = {x:e}, v = {v:e}, p(n-1) = {p_prev:e}, p(n-2) = {p_before:e}, {c:?}");
                        let p_secant = solve_from(&mut secant, p_prev, p_before, x, v);
                        check_case(&c, p_prev, x, v, p_secant, p_ref, &format!("secant, {case}"));
                        if env.smooth_in_root() {
                            let p = solve_from(&mut root_newton, p_prev, p_before, x, v);
                            check_case(&c, p_prev, x, v, p, p_ref, &format!("root, Newton, {case}"));
                            let p = solve_from(&mut root_secant, p_prev, p_before, x, v);
                            check_case(&c, p_prev, x, v, p, p_ref, &format!("root, secant, {case}"));
                            // As the solver sees it, through `&E`.
                            sweep.in_root += u32::from(newton.environment.smooth_in_root());
                        }
                        let solved = solve_from(&mut newton, p_prev, p_before, x, v);
                        let [df, floor, terms] =
                            check_case(&c, p_prev, x, v, solved, p_ref, &format!("newton, {case}"));
                        let p = solved.0;
                        let tol_old = 1e-15 * (1.0 + x) + rounding_floor(&c, terms);
                        let d_old = (p - p_old).abs();
                        assert!(d_old <= tol_old, "proxy {p:e} vs former {p_old:e}, {case}");

                        let f_ref = coupling_force(&c, p_prev, x, v, p_ref);
                        sweep.cases += 1;
                        sweep.at_zero += u32::from(p_ref == 0.0);
                        sweep.at_x += u32::from(p_ref == x);
                        sweep.worst_force_budget = sweep.worst_force_budget.max(df / (1e-12 * f_ref.abs() + floor));
                        if terms <= 100.0 * f_ref.abs() {
                            let df_old = (coupling_force(&c, p_prev, x, v, p_old) - f_ref).abs();
                            sweep.worst_force_relative = sweep.worst_force_relative.max(df / f_ref.abs());
                            sweep.worst_former_force_relative =
                                sweep.worst_former_force_relative.max(df_old / f_ref.abs());
                        }
                        sweep.worst_proxy_vs_bisection = sweep
                            .worst_proxy_vs_bisection
                            .max((p - p_ref).abs() / (PROXY_TOLERANCE * x));
                        sweep.worst_proxy_vs_former = sweep.worst_proxy_vs_former.max(d_old / tol_old);
                    }
                }
            }
        }
    }

    #[test]
    fn proxy_solve_matches_bisection_reference() {
        let period = SamplingPeriod::PAPER;
        let configs = [
            VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, period, 0.0).unwrap(),
            VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, period, 0.3).unwrap(),
            VirtualCouplingConfig::new(20_000.0, 5.0, SamplingPeriod::new(0.001).unwrap()).unwrap(),
        ];
        let xs = [1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 0.004, 0.0159, 0.05, 0.3];
        let vs = [-50.0, -1.0, -0.05, 0.0, 0.05, 1.0, 50.0];
        let mut s = Sweep::default();
        for c in configs {
            sweep(c, HuntCrossley::PAPER, &xs, &vs, &mut s);
            sweep(c, HuntCrossley::new(3000.0, 20.0, 1.3).unwrap(), &xs, &vs, &mut s);
            sweep(c, HuntCrossley::new(2e5, 0.0, 1.3).unwrap(), &xs, &vs, &mut s);
            // In the root (n = 1.5): with the rate term, without it, and with
            // `k_e < b_e p(n−1)/T` at p(n−1) = 1 cm, where the force clamps below some `w`.
            sweep(c, HuntCrossley::new(3000.0, 20.0, 1.5).unwrap(), &xs, &vs, &mut s);
            sweep(c, HuntCrossley::new(2e5, 0.0, 1.5).unwrap(), &xs, &vs, &mut s);
            sweep(c, HuntCrossley::new(50.0, 100.0, 1.5).unwrap(), &xs, &vs, &mut s);
            sweep(c, LinearWall::new(630.0, 0.0).unwrap(), &xs, &vs, &mut s);
            sweep(c, LinearWall::new(5000.0, 20.0).unwrap(), &xs, &vs, &mut s);
        }
        std::println!("{s:?}");
        // The grid reaches both ends of [0, x] (root at 0: the damper pulls out; at x:
        // the environment cannot hold the proxy back), and four environments in the root.
        assert!(s.at_zero > 100 && s.at_x > 100 && s.in_root == 4 * s.cases / 8, "{s:?}");
    }

    #[test]
    fn proxy_solve_survives_hostile_finite_inputs() {
        let c = VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.3).unwrap();
        let big = [f64::MIN_POSITIVE, 5e-324, 1e-300, 1e150, 1e300, f64::MAX];
        let envs = [
            AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
            AnyEnvironment::HuntCrossley(HuntCrossley::new(3000.0, 20.0, 1.3).unwrap()),
            AnyEnvironment::Linear(LinearWall::new(5000.0, 20.0).unwrap()),
        ];
        for env in envs {
            let mut vc = VirtualCoupling::new(c, env);
            for &x in &big {
                for v in [-f64::MAX, -1e300, -1.0, 0.0, 1.0, 1e300, f64::MAX] {
                    for &p_prev in &[0.0, 5e-324, 1e-300, 0.01, 1e300, f64::MAX] {
                        let (p, _) = solve_from(&mut vc, p_prev, p_prev, x, v);
                        let case = format!("x = {x:e}, v = {v:e}, p(n-1) = {p_prev:e}, {env:?}");
                        // Where the balance itself is finite, the bisection root is the answer.
                        let r = |p| reference_residual(&c, &env, p_prev, x, v, p);
                        if r(0.0).is_finite() && r(x).is_finite() {
                            assert!((0.0..=x).contains(&p), "proxy {p:e}, {case}");
                            let p_ref = bisection_root(&c, &env, p_prev, x, v);
                            let tol = PROXY_TOLERANCE * x + 1e-323;
                            assert!((p - p_ref).abs() <= tol, "proxy {p:e} vs bisection {p_ref:e}, {case}");
                        }
                        // And the whole step stays panic-free with a finite, held or computed force.
                        vc.proxy_m = p_prev.min(1e300);
                        let f = vc.step(&Sample::new(x, 0.0).with_velocity(v));
                        assert!(f.is_finite(), "force {f:e}, {case}");
                    }
                }
            }
        }
    }

    /// Random balances in the root (Hunt–Crossley n = 1.5, with and without rate terms,
    /// periods, couplings and depths over decades), each solved from a guess whose
    /// error is drawn from 1e-13 to 10 % of the root: the solve agrees with bisection
    /// whichever step (reverted after one evaluation, after two, bisection) ends it.
    #[test]
    fn root_solve_matches_bisection_on_random_balances() {
        let mut rng = crate::rng::SplitMix64::new(0x00c0_ffee);
        let mut u = || rng.uniform_closed_open();
        let mut draws = [0.0; 16];
        let (mut cases, mut after_one, mut after_two) = (0u32, 0u32, 0u32);
        let calls = core::cell::Cell::new(0u32);
        for _ in 0..20_000 {
            draws.iter_mut().for_each(|d| *d = u());
            let log_uniform = |d: f64, lo: f64, hi: f64| lo * (hi / lo).powf(d);
            let period = SamplingPeriod::new(log_uniform(draws[0], 1e-4, 1e-2)).unwrap();
            let b_vc = if draws[1] < 0.5 {
                0.0
            } else {
                log_uniform(draws[2], 1e-3, 10.0)
            };
            let c = VirtualCouplingConfig::new(log_uniform(draws[3], 10.0, 1e5), b_vc, period).unwrap();
            let b_e = if draws[4] < 0.3 {
                0.0
            } else {
                log_uniform(draws[5], 1e-2, 1e4)
            };
            let env = HuntCrossley::new(log_uniform(draws[6], 10.0, 1e6), b_e, 1.5).unwrap();
            let x = log_uniform(draws[7], 1e-9, 0.3);
            let v = (2.0 * draws[8] - 1.0) * log_uniform(draws[9], 1e-6, 10.0);
            let p_prev = if draws[10] < 0.1 { 0.0 } else { 1.5 * x * draws[11] };
            let p_ref = bisection_root(&c, &env, p_prev, x, v);
            // The guess in the root, `2√p(n−1) − √p(n−2)`, off the root by the drawn error.
            let error = log_uniform(draws[12], 1e-13, 0.1) * if draws[13] < 0.5 { -1.0 } else { 1.0 };
            let guess = p_ref.sqrt() * (1.0 + error);
            let mut vc = VirtualCoupling::new(c, Counting(env, &calls));
            vc.proxy_m = p_prev;
            vc.proxy_root = p_prev.sqrt();
            vc.proxy_root_before = 2.0 * vc.proxy_root - guess;
            calls.set(0);
            let (p, _, f) = vc.solve_proxy(x, v);
            let case = format!("x = {x:e}, v = {v:e}, p(n-1) = {p_prev:e}, guess {guess:e}, {c:?}, {env:?}");
            check_case(&c, p_prev, x, v, (p, f), p_ref, &case);
            if p_ref > 0.0 && p_ref < x {
                cases += 1;
                // One evaluation at p = 0, then the rounds in the root.
                after_one += u32::from(calls.get() == 2);
                after_two += u32::from(calls.get() == 3);
            }
        }
        std::println!("{cases} interior roots: {after_one} solved after one evaluation, {after_two} after two");
        // Both ends of a solve are exercised: the guess was good enough for one step, or not.
        assert!(
            cases > 10_000 && after_one > cases / 5 && after_two > cases / 5,
            "{cases} {after_one} {after_two}"
        );
    }

    /// A press like the benches' (raised cosine to 15.9 mm, 8 Hz tremor, release) into
    /// `env`: every step's force against the bisection root, and the environment
    /// evaluations per contact step (mean, most).
    fn press<E: Environment + Copy>(env: E) -> (f64, u32) {
        let calls = core::cell::Cell::new(0u32);
        let cfg = VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.0).unwrap();
        let mut vc = VirtualCoupling::new(cfg, Counting(env, &calls));
        let mut reference = VirtualCoupling::new(cfg, env);
        let depth = 0.0159;
        let (mut x_before, mut contact_steps, mut evaluations, mut worst) = (-0.002f64, 0u32, 0u32, 0u32);
        let (mut worst_relative, mut worst_former_relative) = (0.0f64, 0.0f64);
        for n in 0..800 {
            let t = n as f64 * 0.002;
            let x = if t < 0.1 {
                -0.002 + 0.02 * t
            } else if t < 0.5 {
                depth * 0.5 * (1.0 - (core::f64::consts::PI * (t - 0.1) / 0.4).cos())
            } else if t < 1.1 {
                depth + 0.0002 * (2.0 * core::f64::consts::PI * 8.0 * (t - 0.5)).sin()
            } else if t < 1.5 {
                depth * 0.5 * (1.0 + (core::f64::consts::PI * (t - 1.1) / 0.4).cos()) - 0.002 * (t - 1.1) / 0.4
            } else {
                -0.002
            };
            let v = (x - x_before) / 0.002;
            x_before = x;
            let p_prev = reference.proxy_m();
            let p_ref = bisection_root(&cfg, &env, p_prev, x.max(0.0), v);
            calls.set(0);
            let sample = Sample::new(x, 0.0).with_velocity(v);
            let f = vc.step(&sample);
            reference.step(&sample);
            if x > 0.0 {
                contact_steps += 1;
                evaluations += calls.get();
                worst = worst.max(calls.get());
                let f_ref = coupling_force(&cfg, p_prev, x, v, p_ref).max(0.0);
                assert!(
                    (f - f_ref).abs() <= 1e-12 * f_ref + 1e-14 * cfg.stiffness_n_per_m * x,
                    "step {n}: {f} vs {f_ref}"
                );
                let p_old = former_illinois(&cfg, &env, p_prev, x, v);
                let f_old = coupling_force(&cfg, p_prev, x, v, p_old).max(0.0);
                worst_relative = worst_relative.max((f - f_ref).abs() / f_ref);
                worst_former_relative = worst_former_relative.max((f_old - f_ref).abs() / f_ref);
            }
        }
        let mean = f64::from(evaluations) / f64::from(contact_steps);
        std::println!(
            "{contact_steps} contact steps, {mean:.3} evaluations on average, at most {worst}; \
             force vs bisection: worst relative {worst_relative:.2e} (former Illinois {worst_former_relative:.2e})"
        );
        assert!(contact_steps > 600);
        (mean, worst)
    }

    /// The solve in `p` (an environment that does not offer the root).
    struct InPenetration<E>(E);

    impl<E: Environment> Environment for InPenetration<E> {
        fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
            self.0.force_n(penetration_m, velocity_m_per_s)
        }
        fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
            self.0.force_and_partials(penetration_m, velocity_m_per_s)
        }
    }

    /// A review's counterexample: a Hunt–Crossley force that clamps at 0 (`c₀ < 0`) just
    /// above the root, and guesses around that kink. An iterate a few ulps on the
    /// force's side took Newton's step with the force's slope, which the clamped side
    /// does not have, and the error predicted from the last two steps accepted a proxy
    /// 290 times the tolerance off. Both unknowns, guesses from 1e-15 to 1e-6 about the
    /// kink.
    #[test]
    fn predicted_acceptance_stays_clear_of_a_clamped_force() {
        let c = VirtualCouplingConfig::new(200.0, 0.3, SamplingPeriod::new(1e-4).unwrap()).unwrap();
        let env = HuntCrossley::new(100.0, 1e4, 1.5).unwrap();
        let (p_prev, x, v) = (0.010001, 0.0105, -0.3433333333670703);
        // The force clamps below w_k = √(−c₀/c₁) = 0.1.
        let c1: f64 = 1e4 / 1e-4;
        let c0 = 100.0 - c1 * p_prev;
        let kink = (-c0 / c1).sqrt();
        let p_ref = bisection_root(&c, &env, p_prev, x, v);
        assert!(p_ref < kink * kink && p_ref > 0.99 * kink * kink, "{p_ref}");
        let mut root = VirtualCoupling::new(c, env);
        let mut penetration = VirtualCoupling::new(c, InPenetration(env));
        let mut cases = 0;
        for offset in [
            -1e-6,
            -1e-9,
            -1e-12,
            -1e-15,
            0.0,
            1e-15,
            1e-12,
            1e-9,
            1e-6,
            4.44433708e-8,
        ] {
            let guess = kink * (1.0 + offset);
            let case = format!("guess √p = {guess:e}");
            root.proxy_m = p_prev;
            root.proxy_root = p_prev.sqrt();
            root.proxy_root_before = 2.0 * root.proxy_root - guess;
            let (p, _, f) = root.solve_proxy(x, v);
            check_case(&c, p_prev, x, v, (p, f), p_ref, &format!("root, {case}"));
            let solved = solve_from(&mut penetration, p_prev, 2.0 * p_prev - guess * guess, x, v);
            check_case(&c, p_prev, x, v, solved, p_ref, &format!("penetration, {case}"));
            cases += 1;
        }
        assert_eq!(cases, 10);
    }

    /// Random balances whose Hunt–Crossley force clamps (`c₀ < 0`) just below the
    /// proxy's reach, with guesses from 1e-16 to 1e-3 about the kink, in both unknowns
    /// (400 000 once: worst 0.35 of the tolerance). The tolerance adds the rounding of
    /// the environment's own terms, `x√x(k_e + b_e|ẋ_p|)`: they cancel near the kink, so
    /// there the root itself is only known to that.
    #[test]
    fn clamped_forces_near_the_kink_match_bisection() {
        let mut rng = crate::rng::SplitMix64::new(99);
        let mut u = || rng.uniform_closed_open();
        let log_uniform = |d: f64, lo: f64, hi: f64| lo * (hi / lo).powf(d);
        let mut worst = 0.0f64;
        for _ in 0..5_000 {
            let d: [f64; 12] = core::array::from_fn(|_| u());
            let t = log_uniform(d[0], 1e-4, 1e-2);
            let b_vc = if d[1] < 0.5 { 0.0 } else { log_uniform(d[2], 1e-3, 10.0) };
            let c = VirtualCouplingConfig::new(log_uniform(d[3], 10.0, 1e5), b_vc, SamplingPeriod::new(t).unwrap())
                .unwrap();
            let (k_e, b_e) = (log_uniform(d[4], 10.0, 1e5), log_uniform(d[5], 1.0, 1e5));
            let env = HuntCrossley::new(k_e, b_e, 1.5).unwrap();
            // `c₀ = k_e − c₁p(n−1) < 0`; the force clamps below `w_k = √(−c₀/c₁)`.
            let c1 = b_e / t;
            let p_prev = (k_e / c1) * (1.0 + log_uniform(d[6], 1e-6, 10.0));
            let kink = ((c1 * p_prev - k_e) / c1).sqrt();
            let x = kink * kink * (1.0 + log_uniform(d[7], 1e-9, 1.0));
            let v = (2.0 * d[8] - 1.0) * log_uniform(d[9], 1e-6, 10.0);
            let p_ref = bisection_root(&c, &env, p_prev, x, v);
            let guess = kink * (1.0 + log_uniform(d[10], 1e-16, 1e-3) * if d[11] < 0.5 { -1.0 } else { 1.0 });
            let vp = (p_ref - p_prev) / t;
            let env_terms = p_ref * p_ref.sqrt() * (k_e + b_e * vp.abs());
            let terms = c.stiffness_n_per_m * x + c.damping_ns_per_m * (v.abs() + vp.abs() + (p_prev + p_ref) / t);
            let tol = proxy_tolerance(&c, x, terms + 8.0 * env_terms);
            let case = format!("{c:?}, {env:?}, p(n-1) = {p_prev:e}, x = {x:e}, v = {v:e}, guess √p = {guess:e}");
            let mut root = VirtualCoupling::new(c, env);
            root.proxy_m = p_prev;
            root.proxy_root = p_prev.sqrt();
            root.proxy_root_before = 2.0 * root.proxy_root - guess;
            let in_root = root.solve_proxy(x, v).0;
            let mut penetration = VirtualCoupling::new(c, InPenetration(env));
            let in_penetration = solve_from(&mut penetration, p_prev, 2.0 * p_prev - guess * guess, x, v).0;
            for (p, unknown) in [(in_root, "root"), (in_penetration, "penetration")] {
                let error = (p - p_ref).abs();
                assert!(
                    error <= tol,
                    "{unknown}: {p:e} vs bisection {p_ref:e} ({error:e} > {tol:e}), {case}"
                );
                worst = worst.max(error / tol);
            }
        }
        std::println!("worst proxy error near a clamp: {worst:.3} of the tolerance");
    }

    #[test]
    fn press_needs_one_evaluation_in_the_root_or_two_newton_steps_per_step() {
        // Each count has one evaluation at p = 0 (cheap: no contact there). In the root
        // (the paper's n = 1.5) the reverted step ends most solves after one more ...
        let (mean, worst) = press(HuntCrossley::PAPER);
        assert!(mean <= 2.2 && worst <= 4, "root: {mean} {worst}");
        // ... and Newton in the penetration (n = 1.3) after two or three.
        let (mean, worst) = press(HuntCrossley::new(5000.0, 100.0, 1.3).unwrap());
        assert!(mean <= 3.2 && worst <= 8, "penetration: {mean} {worst}");
    }

    #[test]
    fn rejects_damping_at_or_above_device_damping() {
        assert!(VirtualCouplingConfig::passive_default(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0.739).is_err());
    }

    #[test]
    fn a_coupling_has_a_walls_bounds() {
        let t = SamplingPeriod::PAPER;
        assert!(VirtualCouplingConfig::new(1e9, 1e6, t).is_ok());
        for (k, b, field) in [
            (1e300, 0.0, "vc_stiffness_n_per_m"),
            (1.1e9, 0.0, "vc_stiffness_n_per_m"),
            (0.0, 0.0, "vc_stiffness_n_per_m"),
            (1e-7, 0.0, "vc_stiffness_n_per_m"),
            (700.0, 1.1e6, "vc_damping_ns_per_m"),
            (700.0, -1.0, "vc_damping_ns_per_m"),
        ] {
            assert_eq!(VirtualCouplingConfig::new(k, b, t).unwrap_err().field, field, "{k} {b}");
        }
    }
}
