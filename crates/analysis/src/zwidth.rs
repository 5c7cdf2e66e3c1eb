//! Z-width (Colgate & Brown 1994): the exact discrete-time stability boundary of
//! a linear virtual wall rendered through the sampled loop.
//!
//! # The loop
//!
//! * Device (paper eq 40 without Coulomb friction): `m_d ẍ + b_d ẋ = −F`,
//!   `x` the penetration (positive into the wall), `F` the commanded force
//!   (positive out of the wall). It is discretized *exactly* with a ZOH:
//!   `s(n+1) = Φ s(n) − Γ u(n)`, `s = (x, ẋ)`, `[[Φ, Γ], [0, 1]] = exp([[A, B], [0, 0]]T)`.
//! * Sampler: the controller sees `x(n) = x(nT)`.
//! * Controller: a linear force law `F(z) = K(z)·X(z)` (below), then an
//!   optional pure delay of `d` samples: `u(n) = F(n − d)`. With `d = 0` the
//!   force computed from `x(n)` is held over `[nT, (n+1)T)` (Colgate's loop).
//! * The wall: spring `k` and damper `b` on the loop's velocity estimate `v̂`,
//!   `F(n) = k·x(n) + b·v̂(n)` ([`Wall`]). By default `v̂` is the backward difference,
//!   `W(z) = k + b·(1 − z⁻¹)/T`; with a first-order low-pass of cut-off `f_c` (the
//!   simulator's `velocity_filter_hz`), `v̂(n) = v̂(n−1) + a(v_raw(n) − v̂(n−1))`,
//!   `a = 1 − e^{−2πf_cT}`, and `W(z) = k + (b·a/T)(z − 1)/(z − (1 − a))`.
//!
//! Force laws `K(z)` of [`ZwidthLoop`]:
//!
//! * `PassThrough`: `K = W`.
//! * `VirtualCoupling { k_vc, b_vc }`: a massless proxy `p` joined to the device by
//!   `k_vc, b_vc` and to the wall `(k, b)`, with the proxy balance of
//!   `haptic_iss_core::controllers::virtual_coupling` solved every sample,
//!   `V(z)(X − P) = W(z)P` with `V = k_vc + b_vc(1 − z⁻¹)/T`. The commanded force is
//!   the *series* impedance `K = W·V/(W + V)`: the proxy has no mass, so it is the
//!   quasi-static series connection of the two spring–dampers, taken in discrete
//!   time (this is exact for the core controller while in contact, `p > 0`; the
//!   unilateral clamp `p ≥ 0, F ≥ 0` is nonlinear and left out).
//!   As `k → ∞`, `K → V`, so a passive coupling (`k_vc < 2(b_d − b_vc)/T`) keeps
//!   the loop stable for every wall.
//! * `Compensated(C)`: controller C2 renders the spring and passes it through
//!   its compensator (paper eq 32): `K = C(z)·W(z)`.
//!
//! # Stability and the search
//!
//! The closed-loop state `(x, ẋ, controller state, delay line)` evolves by one
//! matrix `M(k, b)`; the loop is asymptotically stable iff its spectral radius
//! `ρ(M) < 1` ([`spectral_radius`]). At `k = 0` the device's free integrator
//! keeps `ρ = 1`, so stiffness is searched on `k > 0`:
//! [`max_stable_stiffness_n_per_m`] scans `k` geometrically (ratio
//! [`SCAN_RATIO`]) from [`SCAN_START_FRACTION`]·`b_d/T` up to the cap
//! [`STIFFNESS_SEARCH_CAP_N_PER_M`], and bisects the first stable→unstable
//! crossing on `ρ − 1` to a relative width of `1e-12`. Unstable islands narrower
//! than the scan ratio could be missed; the linear walls studied here have one
//! stable interval `(0, k_max)`.
//!
//! # Closed form used in the tests
//!
//! For pass-through at `b = 0`, `d = 0`, the characteristic polynomial is
//! second order, `(z − 1)(z − E) + (k/b_d)(a₁z + a₀)` with `τ = m_d/b_d`,
//! `E = e^{−T/τ}`, `a₁ = T − τ(1 − E)`, `a₀ = τ(1 − E) − TE`; Jury's test gives
//! `k_max = b_d(1 − E)/a₀ = (2b_d/T)(1 + T/(6τ) + O(T²))`: Colgate's `2b_d/T`
//! to first order in `T/τ`.

use crate::c2d::zoh;
use crate::error::{finite, non_negative, positive, AnalysisError};
use crate::poly;
use crate::tf::{DiscreteTf, StateSpace};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
use nalgebra::{DMatrix, DVector};

/// Largest wall damping `|B|` of a Z-width, N·s/m: every wall's, the bound of a
/// device's damping (beyond it `k + B/T` leaves the range where the boundary search
/// means anything).
pub use haptic_iss_core::environment::MAX_WALL_DAMPING_NS_PER_M;

/// Largest delay of a Z-width search, samples (the loop's order grows with it).
pub const MAX_DELAY_SAMPLES: usize = 50;

/// Upper end of the stiffness search, N/m: 10⁸ N/m is ~1000× the stiffest
/// surface a haptic device can render; `None` from
/// [`max_stable_stiffness_n_per_m`] means "stable up to this cap".
pub const STIFFNESS_SEARCH_CAP_N_PER_M: f64 = 1e8;

/// Ratio between consecutive stiffnesses of the bracketing scan.
pub const SCAN_RATIO: f64 = 1.05;

/// The scan starts at this fraction of `b_d/T` (and goes down to 10⁻⁶ of it
/// if that is already unstable).
pub const SCAN_START_FRACTION: f64 = 1e-3;

/// The rendering loop whose Z-width is computed (see the module docs for each force law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZwidthLoop {
    /// No control: `F(n) = k·x(n) + b·(x(n) − x(n−1))/T`.
    PassThrough,
    /// Virtual coupling to a massless proxy (series impedance, module docs).
    VirtualCoupling {
        /// Coupling spring `k_vc`, N/m (> 0).
        coupling_stiffness_n_per_m: f64,
        /// Coupling damper `b_vc`, N·s/m (≥ 0).
        coupling_damping_ns_per_m: f64,
    },
    /// Controller C2's compensator `C(z)` in the force path (eq 32): `K = C(z)·W(z)`.
    Compensated(Compensator),
}

impl ZwidthLoop {
    /// Short name (`passthrough`, `vc`, `c2`).
    pub fn name(&self) -> &'static str {
        match self {
            ZwidthLoop::PassThrough => "passthrough",
            ZwidthLoop::VirtualCoupling { .. } => "vc",
            ZwidthLoop::Compensated(_) => "c2",
        }
    }
}

/// How the loop estimates the velocity the wall damper acts on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum VelocityEstimate {
    /// `v̂(n) = (x(n) − x(n−1))/T` (default; Colgate & Schenkel's wall).
    #[default]
    BackwardDifference,
    /// The backward difference through a first-order low-pass of cut-off `cutoff_hz`
    /// (finite > 0), discretized as the simulator does: `a = 1 − e^{−2πf_cT}`.
    LowPass {
        /// Cut-off frequency `f_c`, Hz.
        cutoff_hz: f64,
    },
}

/// The damper half of the wall `F = k·x + b·v̂` (the spring `k` is what is searched).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wall {
    /// Wall damping `b`, N·s/m (finite; negative values are allowed for analysis).
    pub damping_ns_per_m: f64,
    /// The velocity estimate `v̂`.
    pub velocity: VelocityEstimate,
}

impl Wall {
    /// A damper `b` on the backward-difference velocity.
    pub const fn backward_difference(damping_ns_per_m: f64) -> Self {
        Self {
            damping_ns_per_m,
            velocity: VelocityEstimate::BackwardDifference,
        }
    }

    /// `W(z) = k + b·V(z)` as `(numerator, denominator)` in descending powers of `z`
    /// (`|b|` at most [`MAX_WALL_DAMPING_NS_PER_M`])
    /// (module docs); the denominator is `z` (backward difference) or `z − (1 − a)`.
    pub fn transfer_polynomials(
        &self,
        stiffness_n_per_m: f64,
        period_s: f64,
    ) -> Result<([f64; 2], [f64; 2]), AnalysisError> {
        let k = finite("stiffness_n_per_m", stiffness_n_per_m)?;
        let b = finite("wall_damping_ns_per_m", self.damping_ns_per_m)?;
        if b.abs() > MAX_WALL_DAMPING_NS_PER_M {
            return Err(AnalysisError::InvalidValue {
                name: "wall_damping_ns_per_m",
                value: b,
                expected: "a wall damping of at most 1e6 N·s/m in size (as a device's)",
            });
        }
        let t = positive("period_s", period_s)?;
        Ok(match self.velocity {
            // W(z)·z = (k + b/T)z − b/T.
            VelocityEstimate::BackwardDifference => ([k + b / t, -b / t], [1.0, 0.0]),
            VelocityEstimate::LowPass { cutoff_hz } => {
                let fc = positive("velocity_filter_hz", cutoff_hz)?;
                // a = 1 − e^{−2πf_cT} without cancellation for small f_cT.
                let a = -(-2.0 * core::f64::consts::PI * fc * t).exp_m1();
                let c = 1.0 - a;
                let g = b * a / t;
                ([k + g, -(k * c + g)], [1.0, -c])
            }
        })
    }
}

/// The force law `K(z) = F(z)/X(z)` of `loop_kind` for the wall `(k, b)` with a
/// backward-difference velocity ([`force_law_for_wall`] for another estimate).
pub fn force_law(
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall_damping_ns_per_m: f64,
    period_s: f64,
) -> Result<DiscreteTf, AnalysisError> {
    force_law_for_wall(
        loop_kind,
        stiffness_n_per_m,
        &Wall::backward_difference(wall_damping_ns_per_m),
        period_s,
    )
}

/// The force law `K(z) = F(z)/X(z)` of `loop_kind` for the spring `k` and the damper `wall`.
pub fn force_law_for_wall(
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall: &Wall,
    period_s: f64,
) -> Result<DiscreteTf, AnalysisError> {
    let k = finite("stiffness_n_per_m", stiffness_n_per_m)?;
    let t = positive("period_s", period_s)?;
    let (w, wd) = wall.transfer_polynomials(k, t)?;
    match loop_kind {
        ZwidthLoop::PassThrough => DiscreteTf::new(&w, &wd, t),
        ZwidthLoop::VirtualCoupling {
            coupling_stiffness_n_per_m,
            coupling_damping_ns_per_m,
        } => {
            let kvc = positive("coupling_stiffness_n_per_m", *coupling_stiffness_n_per_m)?;
            let bvc = non_negative("coupling_damping_ns_per_m", *coupling_damping_ns_per_m)?;
            let v = [kvc + bvc / t, -bvc / t];
            // W = w/wd, V = v/z: K = W·V/(W + V) = (w·v)/(z·w + wd·v).
            let num = poly::mul(&w, &v);
            let den = poly::add(&poly::mul(&[1.0, 0.0], &w), &poly::mul(&wd, &v));
            if den.first().copied().unwrap_or(0.0) == 0.0 {
                return Err(AnalysisError::InvalidValue {
                    name: "stiffness_n_per_m",
                    value: k,
                    expected: "k + k_vc + (b + b_vc)/T != 0 (the proxy balance must be solvable)",
                });
            }
            DiscreteTf::new(&num, &den, t)
        }
        ZwidthLoop::Compensated(c) => {
            let cz = DiscreteTf::from_core_compensator(c, t)?;
            cz.series(&DiscreteTf::new(&w, &wd, t)?)
        }
    }
}

/// The closed-loop matrix `M` with `(x, ẋ, q, r₁…r_d)(n+1) = M·(…)(n)`
/// (backward-difference wall velocity; [`closed_loop_matrix_for_wall`] for another).
pub fn closed_loop_matrix(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall_damping_ns_per_m: f64,
    delay_samples: usize,
) -> Result<DMatrix<f64>, AnalysisError> {
    closed_loop_matrix_for_wall(
        device,
        period,
        loop_kind,
        stiffness_n_per_m,
        &Wall::backward_difference(wall_damping_ns_per_m),
        delay_samples,
    )
}

/// The closed-loop matrix `M` for the spring `k` and the damper `wall`.
pub fn closed_loop_matrix_for_wall(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall: &Wall,
    delay_samples: usize,
) -> Result<DMatrix<f64>, AnalysisError> {
    let t = period.seconds();
    let m = device.mass_kg();
    let bd = device.damping_ns_per_m();
    // Device ẋ = v, v̇ = −(b_d/m)v + (1/m)·input, input = −F applied.
    let plant = StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -bd / m]),
        b: DVector::from_column_slice(&[0.0, 1.0 / m]),
        c: DVector::from_column_slice(&[1.0, 0.0]),
        d: 0.0,
    };
    let dev = zoh(&plant, t)?;
    let ctrl = force_law_for_wall(loop_kind, stiffness_n_per_m, wall, t)?.state_space()?;
    let nk = ctrl.order();
    let d = delay_samples;
    let n = 2 + nk + d;
    let mut mat = DMatrix::zeros(n, n);
    // F(n) = Ck·q + Dk·x: as a row over the full state.
    let mut f_row = DVector::zeros(n);
    f_row[0] = ctrl.d;
    for j in 0..nk {
        f_row[2 + j] = ctrl.c[j];
    }
    // Applied force u(n): F(n) itself, or the last cell of the delay line.
    let mut u_row = DVector::zeros(n);
    if d == 0 {
        u_row.copy_from(&f_row);
    } else {
        u_row[2 + nk + d - 1] = 1.0;
    }
    // Device rows: s⁺ = Φs − Γu.
    for i in 0..2 {
        for j in 0..2 {
            mat[(i, j)] += dev.a[(i, j)];
        }
        for j in 0..n {
            mat[(i, j)] -= dev.b[i] * u_row[j];
        }
    }
    // Controller rows: q⁺ = Ak q + Bk x.
    for i in 0..nk {
        for j in 0..nk {
            mat[(2 + i, 2 + j)] = ctrl.a[(i, j)];
        }
        mat[(2 + i, 0)] = ctrl.b[i];
    }
    // Delay line: r₁⁺ = F, r_j⁺ = r_{j−1}.
    if d > 0 {
        for j in 0..n {
            mat[(2 + nk, j)] = f_row[j];
        }
        for i in 1..d {
            mat[(2 + nk + i, 2 + nk + i - 1)] = 1.0;
        }
    }
    Ok(mat)
}

/// Spectral radius of the closed loop at wall `(k, b)`; the loop is stable iff it is `< 1`.
pub fn spectral_radius(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall_damping_ns_per_m: f64,
    delay_samples: usize,
) -> Result<f64, AnalysisError> {
    spectral_radius_for_wall(
        device,
        period,
        loop_kind,
        stiffness_n_per_m,
        &Wall::backward_difference(wall_damping_ns_per_m),
        delay_samples,
    )
}

/// Spectral radius of the closed loop for the spring `k` and the damper `wall`.
pub fn spectral_radius_for_wall(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    stiffness_n_per_m: f64,
    wall: &Wall,
    delay_samples: usize,
) -> Result<f64, AnalysisError> {
    let m = closed_loop_matrix_for_wall(device, period, loop_kind, stiffness_n_per_m, wall, delay_samples)?;
    poly::spectral_radius(&m)
}

/// Largest wall stiffness `k` (N/m) for which the loop with wall damping `b`
/// is stable, i.e. the upper end of the stable interval `(0, k_max)`.
///
/// `Ok(None)`: stable for every scanned `k` up to [`STIFFNESS_SEARCH_CAP_N_PER_M`].
/// `Ok(Some(0.0))`: no positive stiffness is stable (not even 10⁻⁶·`b_d/T`).
pub fn max_stable_stiffness_n_per_m(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    wall_damping_ns_per_m: f64,
    delay_samples: usize,
) -> Result<Option<f64>, AnalysisError> {
    max_stable_stiffness_for_wall_n_per_m(
        device,
        period,
        loop_kind,
        &Wall::backward_difference(wall_damping_ns_per_m),
        delay_samples,
    )
}

/// [`max_stable_stiffness_n_per_m`] for the damper `wall` (any [`VelocityEstimate`]).
pub fn max_stable_stiffness_for_wall_n_per_m(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    wall: &Wall,
    delay_samples: usize,
) -> Result<Option<f64>, AnalysisError> {
    if delay_samples > MAX_DELAY_SAMPLES {
        return Err(AnalysisError::InvalidValue {
            name: "delay_samples",
            value: delay_samples as f64,
            expected: "at most 50 samples of delay",
        });
    }
    finite("wall_damping_ns_per_m", wall.damping_ns_per_m)?;
    if let VelocityEstimate::LowPass { cutoff_hz } = wall.velocity {
        positive("velocity_filter_hz", cutoff_hz)?;
    }
    let rho = |k: f64| spectral_radius_for_wall(device, period, loop_kind, k, wall, delay_samples);
    let unit = device.damping_ns_per_m() / period.seconds();
    // A stable starting stiffness.
    let mut lo = SCAN_START_FRACTION * unit;
    while rho(lo)? >= 1.0 {
        lo *= 0.1;
        if lo < 1e-6 * unit {
            return Ok(Some(0.0));
        }
    }
    // Geometric scan to the first unstable stiffness.
    let mut hi = lo;
    loop {
        if hi >= STIFFNESS_SEARCH_CAP_N_PER_M {
            return Ok(None);
        }
        let next = (hi * SCAN_RATIO).min(STIFFNESS_SEARCH_CAP_N_PER_M);
        if rho(next)? >= 1.0 {
            lo = hi;
            hi = next;
            break;
        }
        hi = next;
    }
    // Bisection on ρ − 1.
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if rho(mid)? < 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(0.5 * (lo + hi)))
}

/// One point of the `(k, b)` stability boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint {
    /// Wall damping `b`, N·s/m.
    pub wall_damping_ns_per_m: f64,
    /// Largest stable stiffness at that damping, N/m (`None`: stable up to the cap).
    pub max_stiffness_n_per_m: Option<f64>,
}

/// The Z-width boundary: [`max_stable_stiffness_n_per_m`] for every damping in `dampings_ns_per_m`.
pub fn boundary(
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    dampings_ns_per_m: &[f64],
    delay_samples: usize,
) -> Result<Vec<BoundaryPoint>, AnalysisError> {
    dampings_ns_per_m
        .iter()
        .map(|&b| {
            Ok(BoundaryPoint {
                wall_damping_ns_per_m: b,
                max_stiffness_n_per_m: max_stable_stiffness_n_per_m(device, period, loop_kind, b, delay_samples)?,
            })
        })
        .collect()
}

/// Closed form of the pass-through Z-width at `b = 0` without delay (module docs),
/// from Jury's test on `z² + c₁z + c₀`, `c₁ = κa₁ − (1 + E)`, `c₀ = E + κa₀`, `κ = k/b_d`:
/// `c₀ < 1 ⇔ κ < (1 − E)/a₀` and `1 − c₁ + c₀ > 0 ⇔ κ < 2(1 + E)/(a₁ − a₀)`
/// (`1 + c₁ + c₀ = κT(1 − E) > 0` always holds); `τ = m_d/b_d`, `E = e^{−T/τ}`.
/// The first bound is the binding one unless `T` is comparable with `τ`.
pub fn passthrough_closed_form_n_per_m(device: &DeviceParams, period: SamplingPeriod) -> f64 {
    let t = period.seconds();
    let bd = device.damping_ns_per_m();
    let tau = device.mass_kg() / bd;
    let e = (-t / tau).exp();
    let one_minus_e = -(-t / tau).exp_m1();
    let a1 = t - tau * one_minus_e;
    let a0 = tau * one_minus_e - t * e;
    let kappa_c0 = one_minus_e / a0;
    let kappa_flip = 2.0 * (1.0 + e) / (a1 - a0);
    bd * kappa_c0.min(kappa_flip)
}
