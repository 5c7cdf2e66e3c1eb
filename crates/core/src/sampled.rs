//! The sampled loop itself, and its certificate: a stability proof of the force the
//! loop actually renders, not of a continuous stand-in (docs/CERTIFICATE.md, "The
//! sampled-loop certificate").
//!
//! # The loop
//!
//! One contact of a stiffness controller with the device of eq 40 (Coulomb friction
//! left to the input, below), sampled every `T` and held by a ZOH:
//!
//! * device `m_d ẍ + b_d ẋ = f_h − u`, `x` the penetration, `u` the force applied
//!   out of the wall, propagated *exactly* over one sample:
//!   `x⁺ = x + φ·v − γ_x·u`, `v⁺ = E·v − γ_v·u`, with `a = b_d/m_d`, `E = e^{−aT}`,
//!   `φ = (1 − E)/a`, `γ_v = (1 − E)/b_d`, `γ_x = (T − φ)/b_d`;
//! * the rendered force `F(n) = k(n)·x(n)` at the *rendered* stiffness `k(n)`;
//! * optionally C2's compensator `C(z) = (z − z₀)/(c₁z + c₀)` (eq 32) on `F`, realised
//!   with one state `q⁺ = p·q + F`, `u_c = (F + (p − z₀)q)/c₁`, `p = −c₀/c₁`;
//! * `d` samples of computation delay, `u(n) = u_c(n − d)`.
//!
//! With the state `z = (x, v·T, q/K, r₁/K … r_d/K)`, `K = b_d/T` (so every entry is
//! a length), one sample is `z(n+1) = A(k(n))·z(n) + w(n)`: `A` is affine in `k`, and
//! `w(n)` collects the operator's force over the sample, Coulomb friction (`|f| ≤ f_c`)
//! and encoder quantisation (`k·e`), all bounded.
//!
//! # The certificate
//!
//! *Frozen stiffness.* `k` is certified iff the discrete Lyapunov equation
//! `AᵀPA − P = −Q` has a solution `P ≻ 0` for some (every) `Q ≻ 0`, i.e. iff
//! `ρ(A(k)) < 1`: the static limit ([`SampledLoop::static_limit_n_per_m`]) is the
//! exact Z-width of the same loop.
//!
//! *Varying stiffness.* For each `k` take `Q(k) = diag(k/K, m_d/(b_dT), K/k, …)`, the
//! loop's energy `½kx² + ½m_dv²` (and `F²/2k` for each stored force) in these
//! coordinates, and `P(k) = (k/K)^{−β}·Σ (Aᵀ)ʲQ(k)Aʲ`, the Lyapunov solution scaled by
//! a normalisation `β ∈ [0, 1]` ([`Normalization`]). A transition `k → k'` between
//! two samples is *certified* ([`SampledLoop::transition_certified`]) when
//!
//! ```text
//! A(k)ᵀ P(k') A(k) ⪯ P(k) − μ·(k/K)^{−β}·Q(k)          (checked by Cholesky)
//! ```
//!
//! Then `V(n) = z(n)ᵀP(k(n))z(n)` falls by at least `μ·zᵀQ̂z` every sample of a
//! sequence whose consecutive pairs are certified, and with the input `w`:
//! `√V(n+1) ≤ σ·√V(n) + ‖w(n)‖_{P(k(n+1))}`, `σ < 1` uniform over any compact range
//! `[k_lo, k_hi] ⊂ (0, k_static)`: the contact is ISS with respect to the operator
//! force (docs/CERTIFICATE.md gives the proof). The pair test is exact in `k` and
//! `k'`: it needs no grid. [`SampledLoop::rate_bounds`] gives, for each `k`, the
//! contiguous range of `k'` it certifies: the varying-stiffness condition on the
//! rendered `k_c(n)`, increases and decreases alike.
//!
//! At the first contact sample (penetration between 0 and one sample of motion,
//! compensator and delay line at rest) any frozen-certified `k` is admitted: the
//! estimate starts from that sample's state.

// Matrices here are `[[f64; N]; N]` indexed by loops bounded by `N` or by `dim ≤ N`:
// every index is in bounds by construction, and no index comes from the caller; index
// loops read as the formulas they implement.
#![allow(clippy::indexing_slicing, clippy::needless_range_loop)]

use crate::compensator::Compensator;
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::{positive, ParamError};
use crate::math::exp;

/// Largest computation delay the sampled-loop certificate models, samples.
pub const MAX_CERTIFIED_DELAY_SAMPLES: usize = 4;

/// State dimension bound: `x`, `v`, one compensator state, the delay line.
const N: usize = 3 + MAX_CERTIFIED_DELAY_SAMPLES;

type Mat = [[f64; N]; N];

const ZERO: Mat = [[0.0; N]; N];

/// Calls `f::<D>(args)` with `D = dim` as a constant (`dim ≤ N`): the small matrix
/// kernels below then work on arrays of the size used, with loops the compiler unrolls.
macro_rules! by_dim {
    ($dim:expr, $f:ident($($arg:expr),*)) => {
        match $dim {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => $f::<N>($($arg),*),
        }
    };
}

/// Upper end of every stiffness search, N/m (as the Z-width search).
const SEARCH_CAP_N_PER_M: f64 = 1e8;

/// One contact of the sampled loop (module docs): device, period, compensator, delay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledLoop {
    period_s: f64,
    mass_kg: f64,
    damping_ns_per_m: f64,
    /// `E = e^{−aT}`.
    decay: f64,
    /// `φ/T = (1 − E)/(aT)`.
    phi_over_t: f64,
    /// `(z₀, p, c₁)` of the compensator.
    compensator: Option<(f64, f64, f64)>,
    delay_samples: usize,
    dim: usize,
}

impl SampledLoop {
    /// The loop of `device` sampled at `period`, with an optional compensator in the
    /// force path and `delay_samples` samples of computation delay (at most
    /// [`MAX_CERTIFIED_DELAY_SAMPLES`]).
    pub fn new(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Option<Compensator>,
        delay_samples: usize,
    ) -> Result<Self, ParamError> {
        if delay_samples > MAX_CERTIFIED_DELAY_SAMPLES {
            return Err(ParamError::new(
                "delay_samples",
                delay_samples as f64,
                "at most 4 samples of computation delay",
            ));
        }
        let t = period.seconds();
        let b = positive("damping_ns_per_m", device.damping_ns_per_m())?;
        let at = b * t / device.mass_kg();
        // (1 − E)/(aT) without cancellation for small aT.
        let phi_over_t = if at < 1e-4 {
            1.0 - at / 2.0 + at * at / 6.0
        } else {
            -libm::expm1(-at) / at
        };
        let compensator = compensator.map(|c| {
            let (zero, den_z, den_1) = c.coefficients();
            (zero, -den_1 / den_z, den_z)
        });
        let dim = 2 + usize::from(compensator.is_some()) + delay_samples;
        Ok(Self {
            period_s: t,
            mass_kg: device.mass_kg(),
            damping_ns_per_m: b,
            decay: exp(-at),
            phi_over_t,
            compensator,
            delay_samples,
            dim,
        })
    }

    /// Dimension of the loop's state.
    pub const fn dim(&self) -> usize {
        self.dim
    }

    /// Samples of computation delay.
    pub const fn delay_samples(&self) -> usize {
        self.delay_samples
    }

    /// Device mass, kg.
    pub const fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The stiffness scale `K = b_d/T`, N/m, of the state's coordinates.
    pub fn stiffness_scale_n_per_m(&self) -> f64 {
        self.damping_ns_per_m / self.period_s
    }

    /// `A(k)` in coordinates whose force states are scaled by `scale_n_per_m` (the
    /// certificate's, which may belong to another device's loop).
    fn matrix(&self, stiffness_n_per_m: f64, scale_n_per_m: f64) -> Mat {
        let mut a = ZERO;
        let kappa = stiffness_n_per_m / scale_n_per_m;
        // u in units of scale·length: γ_x·scale = (1 − φ/T)·scale·T/b_d, γ_v·T·scale = (1 − E)·scale·T/b_d.
        let gain = scale_n_per_m * self.period_s / self.damping_ns_per_m;
        let gx = (1.0 - self.phi_over_t) * gain;
        let gv = (1.0 - self.decay) * gain;
        // The row of u_c (the force after the compensator) over the state.
        let mut uc = [0.0; N];
        let first_delay = match self.compensator {
            Some((zero, pole, den_z)) => {
                uc[0] = kappa / den_z;
                uc[2] = (pole - zero) / den_z;
                a[2][0] = kappa;
                a[2][2] = pole;
                3
            }
            None => {
                uc[0] = kappa;
                2
            }
        };
        let mut u = [0.0; N];
        if self.delay_samples == 0 {
            u = uc;
        } else {
            u[first_delay + self.delay_samples - 1] = 1.0;
            a[first_delay] = uc;
            for i in 1..self.delay_samples {
                a[first_delay + i][first_delay + i - 1] = 1.0;
            }
        }
        a[0][0] = 1.0;
        a[0][1] = self.phi_over_t;
        a[1][1] = self.decay;
        for j in 0..N {
            a[0][j] -= gx * u[j];
            a[1][j] -= gv * u[j];
        }
        a
    }

    /// True when the frozen stiffness `k` is certified: `AᵀPA − P = −Q(k)` (the energy
    /// weight, module docs) has a solution `P ≻ 0`.
    pub fn frozen_certified(&self, stiffness_n_per_m: f64) -> bool {
        // `lyapunov_at`'s test without its normalisation (a positive factor on `P`).
        let k = stiffness_n_per_m;
        k > 0.0
            && self
                .energy_lyapunov(&self.matrix(k, self.stiffness_scale_n_per_m()), k)
                .is_some()
    }

    /// The solution `P ≻ 0` of `AᵀPA − P = −Q(k)` for `a = A(k)`, before normalisation.
    fn energy_lyapunov(&self, a: &Mat, stiffness_n_per_m: f64) -> Option<Mat> {
        lyapunov(a, &self.energy_weight(stiffness_n_per_m), self.dim)
    }

    /// `Q(k)`: the loop's energy in the state's coordinates (module docs).
    fn energy_weight(&self, stiffness_n_per_m: f64) -> Mat {
        let kappa = stiffness_n_per_m / self.stiffness_scale_n_per_m();
        let at = self.damping_ns_per_m * self.period_s / self.mass_kg();
        let mut q = ZERO;
        q[0][0] = kappa;
        q[1][1] = 1.0 / at;
        for i in 2..self.dim {
            q[i][i] = 1.0 / kappa;
        }
        q
    }

    /// `(P(k), μ-free decrease weight (k/K)^{−β}·Q(k))`, or `None` where `k` is not frozen-certified.
    fn lyapunov_at(&self, stiffness_n_per_m: f64, normalization: Normalization) -> Option<(Mat, Mat)> {
        let scale = self.stiffness_scale_n_per_m();
        let mut q = self.energy_weight(stiffness_n_per_m);
        let mut p = lyapunov(&self.matrix(stiffness_n_per_m, scale), &q, self.dim)?;
        let factor = libm::pow(stiffness_n_per_m / scale, -normalization.exponent());
        for i in 0..self.dim {
            for j in 0..self.dim {
                p[i][j] *= factor;
                q[i][j] *= factor;
            }
        }
        Some((p, q))
    }

    /// `P(k)` alone, from `a = A(k)` already formed (what [`lyapunov_at`](Self::lyapunov_at)
    /// gives first, to the bit).
    fn lyapunov_of(&self, a: &Mat, stiffness_n_per_m: f64, normalization: Normalization) -> Option<Mat> {
        let scale = self.stiffness_scale_n_per_m();
        let mut p = self.energy_lyapunov(a, stiffness_n_per_m)?;
        let factor = libm::pow(stiffness_n_per_m / scale, -normalization.exponent());
        for row in p.iter_mut().take(self.dim) {
            for v in row.iter_mut().take(self.dim) {
                *v *= factor;
            }
        }
        Some(p)
    }

    /// True when the transition `k → k'` from one sample to the next is certified with
    /// decrease `μ ∈ (0, 1)` (module docs): both frozen-certified and
    /// `P(k) − μQ̂(k) − A(k)ᵀP(k')A(k) ≻ 0`.
    pub fn transition_certified(&self, from_n_per_m: f64, to_n_per_m: f64, options: TransitionOptions) -> bool {
        if !(from_n_per_m > 0.0 && to_n_per_m > 0.0 && options.is_valid()) {
            return false;
        }
        let (Some((p_from, q_from)), Some((p_to, _))) = (
            self.lyapunov_at(from_n_per_m, options.normalization),
            self.lyapunov_at(to_n_per_m, options.normalization),
        ) else {
            return false;
        };
        self.pair_holds(from_n_per_m, &p_from, &q_from, &p_to, options.decrease)
    }

    fn pair_holds(&self, from_n_per_m: f64, p_from: &Mat, q_from: &Mat, p_to: &Mat, decrease: f64) -> bool {
        let a = self.matrix(from_n_per_m, self.stiffness_scale_n_per_m());
        let mut m = congruence(&a, p_to, self.dim);
        for i in 0..self.dim {
            for j in 0..self.dim {
                m[i][j] = p_from[i][j] - decrease * q_from[i][j] - m[i][j];
            }
        }
        positive_definite(&m, self.dim)
    }

    /// The certified one-sample range after `k`: `(k_down, k_up)`, N/m, the ends of the
    /// contiguous interval of `k'` around `k` whose transitions `k → k'` are certified,
    /// each to a relative width of `1e-6` (bisection; an end is `k·2⁻²⁰` or the static
    /// limit when the whole way is certified). `None` where `k` itself is not.
    ///
    /// Bisection assumes the certified set is an interval; [`transition_certified`]
    /// is the exact test of any one transition.
    ///
    /// [`transition_certified`]: Self::transition_certified
    pub fn rate_bounds(&self, stiffness_n_per_m: f64, options: TransitionOptions) -> Option<(f64, f64)> {
        let top = self.static_limit_n_per_m().unwrap_or(SEARCH_CAP_N_PER_M);
        self.rate_bounds_below(stiffness_n_per_m, options, top)
    }

    /// [`rate_bounds`](Self::rate_bounds) with the loop's static limit given (from
    /// [`static_limit_n_per_m`](Self::static_limit_n_per_m), or `1e8` N/m when that is
    /// `None`), so that a table of many stiffnesses searches for it once.
    pub fn rate_bounds_below(
        &self,
        stiffness_n_per_m: f64,
        options: TransitionOptions,
        static_limit_n_per_m: f64,
    ) -> Option<(f64, f64)> {
        let k = stiffness_n_per_m;
        if !(k > 0.0 && options.is_valid()) {
            return None;
        }
        let (p_from, q_from) = self.lyapunov_at(k, options.normalization)?;
        let holds = |to: f64| match self.lyapunov_at(to, options.normalization) {
            Some((p_to, _)) => self.pair_holds(k, &p_from, &q_from, &p_to, options.decrease),
            None => false,
        };
        if !holds(k) {
            return None;
        }
        // Bisection on the logarithm of the ratio k'/k, each way.
        let end = |far: f64| -> f64 {
            if holds(far) {
                return far;
            }
            let (mut good, mut bad) = (k, far);
            while libm::fabs(bad - good) > 1e-6 * k {
                let mid = libm::sqrt(good * bad);
                if holds(mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            good
        };
        let top = static_limit_n_per_m;
        let up = if k < top { end(top.min(4.0 * k)) } else { k };
        let down = end(k * libm::pow(2.0, -20.0));
        Some((down, up))
    }

    /// `V = zᵀP(k)z` for a state in physical units: `[x (m), v (m/s), q (N), r₁ … r_d (N)]`
    /// with `q` the compensator state of the realisation in the module docs (absent
    /// without a compensator) and `r_j = u_c(n − j)` the delay line; `None` when the
    /// length is not [`dim`](Self::dim) or `k` is not frozen-certified.
    ///
    /// Along a sequence of certified transitions with no input, `V(n+1) ≤ V(n)` at the
    /// stiffness of each sample: what the tests check on an independent simulation.
    pub fn lyapunov_value(&self, stiffness_n_per_m: f64, normalization: Normalization, state: &[f64]) -> Option<f64> {
        if state.len() != self.dim || !(stiffness_n_per_m > 0.0) {
            return None;
        }
        let (p, _) = self.lyapunov_at(stiffness_n_per_m, normalization)?;
        let scale = self.stiffness_scale_n_per_m();
        let mut z = [0.0; N];
        for (i, (zi, si)) in z.iter_mut().zip(state.iter()).enumerate() {
            *zi = match i {
                0 => *si,
                1 => *si * self.period_s,
                _ => *si / scale,
            };
        }
        let mut v = 0.0;
        for i in 0..self.dim {
            for j in 0..self.dim {
                v += z[i] * p[i][j] * z[j];
            }
        }
        Some(v)
    }

    /// The frozen decay `σ²(k) = max zᵀAᵀP(k)Az / zᵀP(k)z` of `V` over one sample at `k`
    /// (`< 1`), to `4·10⁻⁹`, rounded up; `None` where `k` is not frozen-certified.
    pub fn decay_factor(&self, stiffness_n_per_m: f64, normalization: Normalization) -> Option<f64> {
        if !(stiffness_n_per_m > 0.0) {
            return None;
        }
        let (p, _) = self.lyapunov_at(stiffness_n_per_m, normalization)?;
        Some(self.decay_of(stiffness_n_per_m, &p))
    }

    /// `σ²` of this loop at `k` measured in the Lyapunov function `p` (which may come
    /// from another device's loop): the smallest `s` with `sP − AᵀPA ⪰ 0`, rounded up;
    /// `≥ 1` means `p` certifies no decay for this loop.
    fn decay_of(&self, stiffness_n_per_m: f64, p: &Mat) -> f64 {
        let a = self.matrix(stiffness_n_per_m, self.stiffness_scale_n_per_m());
        let apa = congruence(&a, p, self.dim);
        smallest_factor(p, &apa, self.dim)
    }

    /// The jump factor `c(k → k') = max zᵀP(k')z / zᵀP(k)z` of a change of stiffness
    /// between samples, rounded up; `None` where either is not frozen-certified.
    pub fn jump_factor(&self, from_n_per_m: f64, to_n_per_m: f64, normalization: Normalization) -> Option<f64> {
        if !(from_n_per_m > 0.0 && to_n_per_m > 0.0) {
            return None;
        }
        let (p_from, _) = self.lyapunov_at(from_n_per_m, normalization)?;
        let (p_to, _) = self.lyapunov_at(to_n_per_m, normalization)?;
        Some(smallest_factor(&p_from, &p_to, self.dim))
    }

    /// The Lyapunov matrix `P(k)` of the family (module docs), for monitors that test
    /// many transitions along a run; `None` where `k` is not frozen-certified.
    pub fn lyapunov_solution(&self, stiffness_n_per_m: f64, normalization: Normalization) -> Option<LyapunovSolution> {
        if !(stiffness_n_per_m > 0.0) {
            return None;
        }
        let (p, _) = self.lyapunov_at(stiffness_n_per_m, normalization)?;
        Some(LyapunovSolution { stiffness_n_per_m, p })
    }

    /// `s(k → k') = max zᵀA(k)ᵀP(k')A(k)z / zᵀP(k)z`, rounded up: the factor on `V` of
    /// one sample at `k = from.stiffness` followed by the Lyapunov function of `k'`
    /// (`to`); `from == to` gives the frozen decay `σ²(k)`.
    pub fn transition_factor(&self, from: &LyapunovSolution, to: &LyapunovSolution) -> f64 {
        let a = self.matrix(from.stiffness_n_per_m, self.stiffness_scale_n_per_m());
        smallest_factor(&from.p, &congruence(&a, &to.p, self.dim), self.dim)
    }

    /// RMS device velocity, m/s, that encoder quantisation drives at the frozen
    /// stiffness `k`: the quantisation error `e(n)` of a resolution `q` taken as white
    /// noise of variance `q²/12` (Widrow's model, good while the motion spans several
    /// counts) entering the rendered force as `k·e(n)`. With `b = (A(k) − A(0))·e₁`
    /// the noise's input vector and `W = Σ AʲbbᵀAᵀʲ` the stationary covariance,
    /// `v_rms = (q/√12)·√W₂₂ / T`. `None` where `k` is not frozen-certified.
    ///
    /// It grows with the force noise `k·e` and without bound as `k` approaches the
    /// static limit (`ρ(A) → 1`): the ISS gain from the measurement error, which the
    /// certificate bounds but does not make small. A compensated loop, stable to far
    /// higher stiffness, carries far more of it near its limit.
    pub fn quantization_velocity_rms_m_per_s(&self, stiffness_n_per_m: f64, encoder_resolution_m: f64) -> Option<f64> {
        if !(stiffness_n_per_m > 0.0) || !self.frozen_certified(stiffness_n_per_m) {
            return None;
        }
        if !(encoder_resolution_m > 0.0) {
            return Some(0.0);
        }
        let scale = self.stiffness_scale_n_per_m();
        let a = self.matrix(stiffness_n_per_m, scale);
        let free = self.matrix(0.0, scale);
        let mut at = ZERO;
        let mut bb = ZERO;
        for i in 0..self.dim {
            for j in 0..self.dim {
                at[i][j] = a[j][i];
                bb[i][j] = (a[i][0] - free[i][0]) * (a[j][0] - free[j][0]);
            }
        }
        let w = lyapunov_solve(&at, &bb, self.dim)?;
        Some(encoder_resolution_m / libm::sqrt(12.0) * libm::sqrt(w[1][1].max(0.0)) / self.period_s)
    }

    /// The largest stiffness in `(0, upper]` whose [quantisation-driven velocity
    /// ](Self::quantization_velocity_rms_m_per_s) is at most `limit_m_per_s`, to a
    /// relative `10⁻⁶` (the response grows with `k` on the certified interval; the
    /// search brackets from `upper` down by halving, then bisects).
    pub fn quantization_limit_n_per_m(&self, upper_n_per_m: f64, encoder_resolution_m: f64, limit_m_per_s: f64) -> f64 {
        let ok = |k: f64| {
            self.quantization_velocity_rms_m_per_s(k, encoder_resolution_m)
                .is_some_and(|v| v <= limit_m_per_s)
        };
        if ok(upper_n_per_m) {
            return upper_n_per_m;
        }
        let (mut lo, mut hi) = (upper_n_per_m * 0.5, upper_n_per_m);
        while !ok(lo) {
            hi = lo;
            lo *= 0.5;
            // `<=`: with an upper end of 0 the halving never gets below it.
            if lo <= 1e-9 * upper_n_per_m {
                return 0.0;
            }
        }
        while hi - lo > 1e-6 * hi {
            let mid = 0.5 * (lo + hi);
            if ok(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The largest frozen stiffness certified, N/m: the upper end of the interval
    /// `(0, k_max)` on which `ρ(A(k)) < 1`, bisected to a relative width of `1e-9` and
    /// lowered by `10⁻⁷` of itself for the rounding of the Lyapunov solution next to
    /// `ρ = 1` (an independent eigenvalue computation of the Z-width agrees to ~10⁻⁸).
    ///
    /// `None` when every stiffness up to 10⁸ N/m is certified; `Some(0)` when none is.
    /// Like the Z-width search, it scans `k` geometrically (ratio 1.05) from
    /// `10⁻³·b_d/T`, so an unstable island narrower than 5 % could be missed.
    pub fn static_limit_n_per_m(&self) -> Option<f64> {
        let unit = self.stiffness_scale_n_per_m();
        let mut lo = 1e-3 * unit;
        while !self.frozen_certified(lo) {
            lo *= 0.1;
            if lo < 1e-6 * unit {
                return Some(0.0);
            }
        }
        let mut hi = lo;
        loop {
            if hi >= SEARCH_CAP_N_PER_M {
                return None;
            }
            let next = (hi * 1.05).min(SEARCH_CAP_N_PER_M);
            if !self.frozen_certified(next) {
                lo = hi;
                hi = next;
                break;
            }
            hi = next;
        }
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if self.frozen_certified(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo * (1.0 - 1e-7))
    }
}

/// `C = AB` on the leading `dim × dim` block.
#[cfg(test)]
fn mul(a: &Mat, b: &Mat, dim: usize) -> Mat {
    let mut c = ZERO;
    for i in 0..dim {
        for k in 0..dim {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..dim {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// `AᵀPA` on the leading `dim × dim` block, symmetrised.
fn congruence(a: &Mat, p: &Mat, dim: usize) -> Mat {
    by_dim!(dim, congruence_of(a, p))
}

/// [`congruence`] with `dim = D`.
fn congruence_of<const D: usize>(a: &Mat, p: &Mat) -> Mat {
    let mut pa = [[0.0; D]; D];
    for i in 0..D {
        for k in 0..D {
            let pik = p[i][k];
            for j in 0..D {
                pa[i][j] += pik * a[k][j];
            }
        }
    }
    let mut c = ZERO;
    for i in 0..D {
        for j in i..D {
            let mut s = 0.0;
            for k in 0..D {
                s += a[k][i] * pa[k][j];
            }
            c[i][j] = s;
            c[j][i] = s;
        }
    }
    c
}

/// The solution `P ≻ 0` of `AᵀPA − P = −Q` ([`lyapunov_solve`]), or `None` when there
/// is none: for `Q ≻ 0` exactly when `ρ(A) ≥ 1` (Lyapunov's theorem).
fn lyapunov(a: &Mat, q: &Mat, dim: usize) -> Option<Mat> {
    lyapunov_solve(a, q, dim).filter(|p| positive_definite(p, dim))
}

/// Unknowns of a symmetric `dim × dim` matrix, at most.
const PACKED: usize = N * (N + 1) / 2;

/// The symmetric solution of `AᵀPA − P = −Q` (`Q` symmetric), `P = Σ (Aᵀ)ʲQAʲ` when
/// `ρ(A) < 1`: the linear system of the `dim(dim+1)/2` entries `p_ij, i ≤ j`, solved by
/// Gaussian elimination with partial pivoting. `None` when the system is singular to
/// working precision (an eigenvalue product `λ_iλ_j = 1`) or the result is not finite.
fn lyapunov_solve(a: &Mat, q: &Mat, dim: usize) -> Option<Mat> {
    // The system's size follows `dim` (work arrays of the size used, not of `N`).
    match dim {
        1 => lyapunov_solve_packed::<1, 1>(a, q),
        2 => lyapunov_solve_packed::<2, 3>(a, q),
        3 => lyapunov_solve_packed::<3, 6>(a, q),
        4 => lyapunov_solve_packed::<4, 10>(a, q),
        5 => lyapunov_solve_packed::<5, 15>(a, q),
        6 => lyapunov_solve_packed::<6, 21>(a, q),
        _ => lyapunov_solve_packed::<N, PACKED>(a, q),
    }
}

/// [`lyapunov_solve`] with `dim = D` and `U = D(D+1)/2` unknowns.
fn lyapunov_solve_packed<const D: usize, const U: usize>(a: &Mat, q: &Mat) -> Option<Mat> {
    let mut pairs = [(0usize, 0usize); U];
    let mut n = 0;
    for i in 0..D {
        for j in i..D {
            pairs[n] = (i, j);
            n += 1;
        }
    }
    // Row (r, s): Σ_ij A_ir p_ij A_js − p_rs = −q_rs; the unknown p_ij (i ≤ j) stands
    // for p_ji as well, so its coefficient is A_ir·A_js + A_jr·A_is for i ≠ j.
    let mut m = [[0.0; U]; U];
    let mut rhs = [0.0; U];
    for (row, &(r, s)) in pairs.iter().enumerate() {
        for (col, &(i, j)) in pairs.iter().enumerate() {
            let mut v = a[i][r] * a[j][s];
            if i != j {
                v += a[j][r] * a[i][s];
            }
            m[row][col] = v;
        }
        m[row][row] -= 1.0;
        rhs[row] = -q[r][s];
    }
    for col in 0..U {
        let mut pivot = col;
        for row in col + 1..U {
            if libm::fabs(m[row][col]) > libm::fabs(m[pivot][col]) {
                pivot = row;
            }
        }
        if !(libm::fabs(m[pivot][col]) > 0.0) {
            return None;
        }
        m.swap(col, pivot);
        rhs.swap(col, pivot);
        let inv = 1.0 / m[col][col];
        for row in col + 1..U {
            let f = m[row][col] * inv;
            if f != 0.0 {
                for k in col..U {
                    m[row][k] -= f * m[col][k];
                }
                rhs[row] -= f * rhs[col];
            }
        }
    }
    let mut x = [0.0; U];
    for row in (0..U).rev() {
        let mut v = rhs[row];
        for k in row + 1..U {
            v -= m[row][k] * x[k];
        }
        x[row] = v / m[row][row];
    }
    let mut p = ZERO;
    for (k, &(i, j)) in pairs.iter().enumerate() {
        if !x[k].is_finite() {
            return None;
        }
        p[i][j] = x[k];
        p[j][i] = x[k];
    }
    Some(p)
}

/// `Σ (Aᵀ)ʲQAʲ` by doubling, for any `Q ⪰ 0`; `None` when it does not converge (the
/// tests' independent check of [`lyapunov_solve`]).
#[cfg(test)]
fn lyapunov_series(a: &Mat, q: &Mat, dim: usize) -> Option<Mat> {
    let mut p = *q;
    let mut power = *a;
    for _ in 0..64 {
        let add = congruence(&power, &p, dim);
        let mut add_max: f64 = 0.0;
        let mut p_max: f64 = 0.0;
        for i in 0..dim {
            for j in 0..dim {
                p[i][j] += add[i][j];
                add_max = add_max.max(libm::fabs(add[i][j]));
                p_max = p_max.max(libm::fabs(p[i][j]));
            }
        }
        if !(p_max < 1e150) {
            return None;
        }
        if add_max <= 1e-17 * p_max {
            return Some(p);
        }
        power = mul(&power, &power, dim);
    }
    None
}

/// The smallest `c` with `c·P − M ⪰ 0` (`P ≻ 0`, `M ⪰ 0`), i.e. the largest
/// generalised eigenvalue `λ` of `(M, P)`, as an upper bound within `4·10⁻⁹` of it.
///
/// `λ` is estimated as the largest eigenvalue of `S = L⁻¹ M L⁻ᵀ` with `P = LLᵀ`
/// (Cholesky): in closed form for `dim ≤ 3`, else (or when the closed form's estimate
/// fails the tests below) by cyclic Jacobi rotations. `c = λ(1 + 2·10⁻⁹)` is returned
/// when Cholesky tests find `cP − M` positive definite and `λ(1 − 2·10⁻⁹)P − M` not,
/// so neither the bound nor its tightness rests on the estimate's rounding; where no
/// estimate passes (two nearly equal largest eigenvalues, an ill-conditioned `P`) the
/// bracket search ([`smallest_factor_bisection`]) decides.
fn smallest_factor(p: &Mat, m: &Mat, dim: usize) -> f64 {
    match dim {
        1 => pencil_factor::<1>(p, m),
        2 => pencil_factor::<2>(p, m),
        3 => pencil_factor::<3>(p, m),
        4 => pencil_factor::<4>(p, m),
        5 => pencil_factor::<5>(p, m),
        6 => pencil_factor::<6>(p, m),
        _ => pencil_factor::<N>(p, m),
    }
    .unwrap_or_else(|| smallest_factor_bisection(p, m, dim))
}

/// [`smallest_factor`] on the leading `D × D` block, `None` when no estimate passes.
fn pencil_factor<const D: usize>(p: &Mat, m: &Mat) -> Option<f64> {
    let s = pencil_matrix::<D>(p, m)?;
    // Kept when `λ(1 + 2·10⁻⁹)` passes and `λ(1 − 2·10⁻⁹)` fails: the true value lies
    // between, so the bound is an upper one within 4·10⁻⁹ whatever the estimate's error.
    let verified = |lambda: f64| {
        let c = lambda * (1.0 + 2e-9);
        let below = lambda * (1.0 - 2e-9);
        (c > 0.0 && c < 1e300 && shifted_positive_definite(p, m, c, D) && !shifted_positive_definite(p, m, below, D))
            .then_some(c)
    };
    closed_form_max_eigenvalue::<D>(&s)
        .and_then(verified)
        .or_else(|| jacobi_max_eigenvalue::<D>(s).and_then(verified))
}

/// True when `c·P − M` is positive definite.
fn shifted_positive_definite(p: &Mat, m: &Mat, c: f64, dim: usize) -> bool {
    by_dim!(dim, shifted_positive_definite_of(p, m, c))
}

/// [`shifted_positive_definite`] with `dim = D`.
fn shifted_positive_definite_of<const D: usize>(p: &Mat, m: &Mat, c: f64) -> bool {
    let mut t = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..D {
            t[i][j] = c * p[i][j] - m[i][j];
        }
    }
    cholesky_of::<D, D>(&t).is_some()
}

/// [`smallest_factor`] by Cholesky tests alone: bracketed by doubling and halving,
/// bisected to a relative width of `10⁻⁹` and returned from the side where the test
/// passes (an upper bound).
fn smallest_factor_bisection(p: &Mat, m: &Mat, dim: usize) -> f64 {
    let passes = |c: f64| shifted_positive_definite(p, m, c, dim);
    let mut hi = 1.0;
    while !passes(hi) {
        hi *= 2.0;
        if !(hi < 1e300) {
            return f64::INFINITY;
        }
    }
    let mut lo = hi * 0.5;
    while lo > 1e-300 && passes(lo) {
        hi = lo;
        lo *= 0.5;
    }
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if passes(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The Cholesky factor `L` of a symmetric `D × D` matrix (`m = LLᵀ`, the leading block
/// of `m` when it is larger), or `None` when it is not positive definite.
fn cholesky_of<const D: usize, const M: usize>(m: &[[f64; M]; M]) -> Option<[[f64; D]; D]> {
    let mut l = [[0.0; D]; D];
    for j in 0..D {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d > 0.0) {
            return None;
        }
        let djj = libm::sqrt(d);
        l[j][j] = djj;
        for i in j + 1..D {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / djj;
        }
    }
    Some(l)
}

/// `S = L⁻¹ M L⁻ᵀ` (`P = LLᵀ`, Cholesky) on the leading `D × D` block, symmetrised: the
/// pencil `(M, P)` as one symmetric matrix with the same eigenvalues. `None` when `P`
/// is not positive definite.
fn pencil_matrix<const D: usize>(p: &Mat, m: &Mat) -> Option<[[f64; D]; D]> {
    let l: [[f64; D]; D] = cholesky_of(p)?;
    // X = L⁻¹M (forward substitution, column by column), then S = L⁻¹Xᵀ = L⁻¹ML⁻ᵀ.
    let forward = |b: &dyn Fn(usize, usize) -> f64| {
        let mut x = [[0.0; D]; D];
        for col in 0..D {
            for i in 0..D {
                let mut s = b(i, col);
                for k in 0..i {
                    s -= l[i][k] * x[k][col];
                }
                x[i][col] = s / l[i][i];
            }
        }
        x
    };
    let x = forward(&|i, j| m[i][j]);
    let mut s = forward(&|i, j| x[j][i]);
    for i in 0..D {
        for j in i + 1..D {
            let v = 0.5 * (s[i][j] + s[j][i]);
            s[i][j] = v;
            s[j][i] = v;
        }
    }
    Some(s)
}

/// The largest eigenvalue of a symmetric matrix in closed form for `D = 2` and `D = 3`
/// (for three, the trigonometric solution of the characteristic cubic: O. K. Smith,
/// Comm. ACM 4(4), 1961), `None` for other sizes or a non-finite result. Its error is a
/// small multiple of `ε·|S|` except where the two largest eigenvalues nearly coincide;
/// [`pencil_factor`] tests every estimate.
fn closed_form_max_eigenvalue<const D: usize>(s: &[[f64; D]; D]) -> Option<f64> {
    let lambda = match D {
        1 => s[0][0],
        2 => {
            let (a, b, d) = (s[0][0], s[0][1], s[1][1]);
            let half = 0.5 * (a - d);
            0.5 * (a + d) + libm::sqrt(half * half + b * b)
        }
        3 => {
            let off = s[0][1] * s[0][1] + s[0][2] * s[0][2] + s[1][2] * s[1][2];
            let q = (s[0][0] + s[1][1] + s[2][2]) / 3.0;
            let (d0, d1, d2) = (s[0][0] - q, s[1][1] - q, s[2][2] - q);
            let p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off;
            if !(p2 > 0.0) {
                return q.is_finite().then_some(q);
            }
            let p = libm::sqrt(p2 / 6.0);
            // det((S − qI)/p) / 2, the cosine of three times the angle of the largest root.
            let (b00, b11, b22) = (d0 / p, d1 / p, d2 / p);
            let (b01, b02, b12) = (s[0][1] / p, s[0][2] / p, s[1][2] / p);
            let det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
            let r = (0.5 * det).clamp(-1.0, 1.0);
            q + 2.0 * p * libm::cos(libm::acos(r) / 3.0)
        }
        _ => return None,
    };
    lambda.is_finite().then_some(lambda)
}

/// The largest eigenvalue of a symmetric `D × D` matrix by cyclic Jacobi rotations
/// (Golub & Van Loan, *Matrix Computations*, section 8.5); `None` when the iteration
/// does not settle.
fn jacobi_max_eigenvalue<const D: usize>(mut s: [[f64; D]; D]) -> Option<f64> {
    for _ in 0..32 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..D {
            diag += s[i][i] * s[i][i];
            for j in i + 1..D {
                off += s[i][j] * s[i][j];
            }
        }
        if !(off.is_finite() && diag.is_finite()) {
            return None;
        }
        if off <= 1e-30 * diag {
            let mut max = f64::NEG_INFINITY;
            for i in 0..D {
                max = max.max(s[i][i]);
            }
            return Some(max);
        }
        for pi in 0..D {
            for qi in pi + 1..D {
                let apq = s[pi][qi];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes s[p][q]: t = tan θ, the smaller root.
                let theta = (s[qi][qi] - s[pi][pi]) / (2.0 * apq);
                let t = if theta >= 0.0 {
                    1.0 / (theta + libm::sqrt(theta * theta + 1.0))
                } else {
                    -1.0 / (-theta + libm::sqrt(theta * theta + 1.0))
                };
                let c = 1.0 / libm::sqrt(t * t + 1.0);
                let sn = t * c;
                for k in 0..D {
                    let skp = s[k][pi];
                    let skq = s[k][qi];
                    s[k][pi] = c * skp - sn * skq;
                    s[k][qi] = sn * skp + c * skq;
                }
                for k in 0..D {
                    let spk = s[pi][k];
                    let sqk = s[qi][k];
                    s[pi][k] = c * spk - sn * sqk;
                    s[qi][k] = sn * spk + c * sqk;
                }
                // Zero in exact arithmetic: set so, or rounding keeps the sweep going.
                s[pi][qi] = 0.0;
                s[qi][pi] = 0.0;
            }
        }
    }
    None
}

/// True when the symmetric leading block of `m` is positive definite (Cholesky).
fn positive_definite(m: &Mat, dim: usize) -> bool {
    by_dim!(dim, positive_definite_of(m))
}

/// [`positive_definite`] with `dim = D`.
fn positive_definite_of<const D: usize>(m: &Mat) -> bool {
    cholesky_of::<D, N>(m).is_some()
}

/// One matrix `P(k)` of the Lyapunov family of a [`SampledLoop`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovSolution {
    stiffness_n_per_m: f64,
    p: Mat,
}

impl LyapunovSolution {
    /// The stiffness it belongs to, N/m.
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m
    }
}

/// The normalisation `β` of the Lyapunov family `P(k)` (module docs): which way the
/// certificate lets the stiffness move quickly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalization {
    /// `β = 0`: `V` is the loop's energy at `k`. Lowering `k` at a fixed state never
    /// raises it, so decreases are nearly free and increases slow.
    Energy,
    /// `β = 1` (default): `V` is the energy over `k/K`, which in continuous time no
    /// increase of `k` raises; a contact can build up stiffness, and decreases are slow.
    #[default]
    EnergyPerStiffness,
}

impl Normalization {
    /// `β`.
    pub const fn exponent(self) -> f64 {
        match self {
            Normalization::Energy => 0.0,
            Normalization::EnergyPerStiffness => 1.0,
        }
    }

    /// Short name (`energy`, `energy-per-stiffness`).
    pub const fn as_str(self) -> &'static str {
        match self {
            Normalization::Energy => "energy",
            Normalization::EnergyPerStiffness => "energy-per-stiffness",
        }
    }
}

/// How a transition is tested ([`SampledLoop::transition_certified`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionOptions {
    /// Decrease `μ ∈ (0, 1)` of `V` per sample, in units of the energy weight.
    pub decrease: f64,
    /// The normalisation `β` of `P(k)`.
    pub normalization: Normalization,
}

impl TransitionOptions {
    /// True when `μ ∈ (0, 1)`; an invalid `μ` certifies nothing.
    pub fn is_valid(&self) -> bool {
        self.decrease > 0.0 && self.decrease < 1.0
    }
}

impl Default for TransitionOptions {
    fn default() -> Self {
        Self {
            decrease: 0.5,
            normalization: Normalization::default(),
        }
    }
}

/// Largest number of rungs of a [`StiffnessLadder`].
pub const MAX_LADDER_RUNGS: usize = 512;

/// How a [`StiffnessLadder`] is built (controller C4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LadderOptions {
    /// The normalisation `β` of the Lyapunov family.
    pub normalization: Normalization,
    /// Lowest rung `k₀`, as a fraction of `b_d/T` (> 0).
    pub lowest_fraction_of_scale: f64,
    /// The top rung sits this fraction below the smallest static limit of the device
    /// set, in `[0, 1)`.
    pub cap_margin: f64,
    /// Smallest ratio between neighbouring rungs (> 1); a larger one is used when
    /// [`MAX_LADDER_RUNGS`] would not reach the top.
    pub min_ratio: f64,
    /// The fraction `1 − η ∈ (0, 1)` of each sample's Lyapunov decrease that may be
    /// spent on changes of stiffness; the rest, `η`, is the guaranteed decay.
    pub spend_fraction: f64,
    /// Largest budget `b_max`, in units of `ln V` (≥ 0): the transient bound `e^{b_max}`
    /// on `V` that changes may use up at once.
    pub budget_max: f64,
    /// Relative error of `m_d` and `b_d` the ladder is built for, in `[0, 0.5)`
    /// (default 5 %): every factor is the worst of the nominal device and the four
    /// corners `(m_d(1 ± δ), b_d(1 ± δ))`, each measured in its own Lyapunov family, and
    /// the ladder ends below the first rung where one of them is not certified. The
    /// budget then bounds each of those five devices' own `V` along its trajectory (a
    /// theorem for them; devices inside the box are covered in the tests by sampling).
    /// It costs little stiffness: on the Omega.7 at 2 ms the cap is 702.7 N/m at δ = 0,
    /// 667.5 at 5 %, 632.3 at 10 %, 562.0 at 20 % (95 % of the weakest corner's
    /// static limit), docs/CERTIFICATE.md.
    pub model_tolerance: f64,
    /// Encoder resolution of the loop, m (0: not modelled). With it, the cap is also
    /// kept where the velocity that quantisation drives at a frozen stiffness stays at
    /// most [`quantization_velocity_rms_max_m_per_s`](Self::quantization_velocity_rms_max_m_per_s)
    /// ([`SampledLoop::quantization_velocity_rms_m_per_s`]): near the static limit the
    /// loop is stable but amplifies encoder noise into a sustained buzz.
    pub encoder_resolution_m: f64,
    /// Largest RMS velocity, m/s, that encoder quantisation may drive at the cap
    /// (default 2.5 mm/s: its 4σ peaks stay below the 10 mm/s at which the
    /// simulator's verdict calls a sustained oscillation unstable, docs/SIMULATOR.md).
    pub quantization_velocity_rms_max_m_per_s: f64,
}

impl Default for LadderOptions {
    fn default() -> Self {
        Self {
            normalization: Normalization::default(),
            lowest_fraction_of_scale: 0.05,
            cap_margin: 0.05,
            min_ratio: 1.01,
            spend_fraction: 0.5,
            budget_max: core::f64::consts::LN_2 * 2.0,
            model_tolerance: 0.05,
            encoder_resolution_m: 0.0,
            quantization_velocity_rms_max_m_per_s: 2.5e-3,
        }
    }
}

/// The run-time table of controller C4: a ladder of stiffnesses `k₀ < … < k_N` and
/// the bookkeeping of a budgeted Lyapunov certificate on it.
///
/// With `V(n) = z(n)ᵀP(k_{i(n)})z(n)` (nominal family, module docs),
/// `ln V(n+1) ≤ ln V(n) + ln s(i(n) → i(n+1))`, where `s(i → j)` is the largest ratio
/// `zᵀA(k_i)ᵀP(k_j)A(k_i)z / zᵀP(k_i)z` over the device set (for `j = i` the frozen
/// decay `σ²_i < 1`; for a jump of several rungs the neighbour's `s` times the further
/// rungs' `c = max zᵀP(k_{j+1})z / zᵀP(k_j)z`, an upper bound). A controller keeps a
/// budget `b ∈ [0, b_max]` updated by [`budget_after`](Self::budget_after):
/// `b(n+1) = min(b_max, b(n) − η(−ln σ²_{i(n)}) − ln s(i(n) → i(n+1)))`, and makes no
/// move that would drive it below 0. Summing from any sample `m` of the contact,
/// `ln V(n) ≤ ln V(m) + b_max − η Σ_{m ≤ l < n}(−ln σ²_{i(l)})`: `V` decays
/// exponentially, with overshoot at most `e^{b_max}`, and with the bounded input the
/// contact is ISS (docs/CERTIFICATE.md, section 10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessLadder {
    rungs: usize,
    stiffness_n_per_m: [f64; MAX_LADDER_RUNGS],
    /// `ln σ²_i`: one sample at rung `i` (< 0).
    stay: [f64; MAX_LADDER_RUNGS],
    /// `ln s(i → i+1)`: one sample at rung `i`, then rung `i + 1`.
    step_up: [f64; MAX_LADDER_RUNGS],
    /// `ln s(i+1 → i)`.
    step_down: [f64; MAX_LADDER_RUNGS],
    /// `ln c(i → i+1)`: a further rung up within the same sample.
    chain_up: [f64; MAX_LADDER_RUNGS],
    /// `ln c(i+1 → i)`.
    chain_down: [f64; MAX_LADDER_RUNGS],
    budget_max: f64,
    spend_fraction: f64,
    static_limit_n_per_m: f64,
}

impl StiffnessLadder {
    /// The ladder of `device`'s loop at `period` with an optional compensator and
    /// `delay_samples` of delay (the loop C4 runs in).
    pub fn build(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Option<Compensator>,
        delay_samples: usize,
        options: LadderOptions,
    ) -> Result<Self, ParamError> {
        let lowest = positive("lowest_fraction_of_scale", options.lowest_fraction_of_scale)?;
        let check = |name: &'static str, v: f64, ok: bool, expected: &'static str| {
            if ok {
                Ok(v)
            } else {
                Err(ParamError::new(name, v, expected))
            }
        };
        let margin = options.cap_margin;
        check(
            "cap_margin",
            margin,
            (0.0..1.0).contains(&margin),
            "a fraction in [0, 1)",
        )?;
        let min_ratio = options.min_ratio;
        check(
            "min_ratio",
            min_ratio,
            min_ratio > 1.0 && min_ratio.is_finite(),
            "a finite ratio > 1",
        )?;
        let spend = options.spend_fraction;
        check(
            "spend_fraction",
            spend,
            spend > 0.0 && spend < 1.0,
            "a fraction in (0, 1)",
        )?;
        let budget_max = options.budget_max;
        check(
            "budget_max",
            budget_max,
            budget_max >= 0.0 && budget_max.is_finite(),
            "a finite budget >= 0 (ln V)",
        )?;
        let tol = options.model_tolerance;
        check(
            "model_tolerance",
            tol,
            (0.0..0.5).contains(&tol),
            "a relative error in [0, 0.5)",
        )?;
        let nominal = SampledLoop::new(device, period, compensator, delay_samples)?;
        let mut loops = [nominal; 5];
        let mut count = 1;
        if tol > 0.0 {
            for (dm, db) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                // A corner outside the device bounds is named by the nominal value it
                // comes from (the user gave 1e6 kg, not 1.05e6).
                let d = DeviceParams::new(
                    device.mass_kg() * (1.0 + dm * tol),
                    device.damping_ns_per_m() * (1.0 + db * tol),
                    device.coulomb_n(),
                )
                .map_err(|e| {
                    let nominal = match e.field {
                        "mass_kg" => device.mass_kg(),
                        _ => device.damping_ns_per_m(),
                    };
                    ParamError::new(
                        e.field,
                        nominal,
                        "a value whose model box (+-model_tolerance, C4 checks each corner) stays within 1e-6 to 1e6",
                    )
                })?;
                loops[count] = SampledLoop::new(d, period, compensator, delay_samples)?;
                count += 1;
            }
        }
        let loops = &loops[..count];
        let static_limit = nominal.static_limit_n_per_m().unwrap_or(SEARCH_CAP_N_PER_M);
        let mut top = static_limit;
        // `loops[0]` is the nominal loop, whose limit is `static_limit`.
        for lp in loops.iter().skip(1) {
            top = top.min(lp.static_limit_n_per_m().unwrap_or(SEARCH_CAP_N_PER_M));
        }
        let resolution = options.encoder_resolution_m;
        check(
            "encoder_resolution_m",
            resolution,
            (0.0..=1.0).contains(&resolution),
            "a resolution from 0 to 1 m (0: not modelled)",
        )?;
        let noise_max = options.quantization_velocity_rms_max_m_per_s;
        check(
            "quantization_velocity_rms_max_m_per_s",
            noise_max,
            noise_max > 0.0 && noise_max.is_finite(),
            "a finite velocity > 0 m/s",
        )?;
        let mut cap = (1.0 - margin) * top;
        if resolution > 0.0 {
            for lp in loops {
                cap = lp.quantization_limit_n_per_m(cap, resolution, noise_max);
            }
        }
        let k0 = lowest * nominal.stiffness_scale_n_per_m();
        if resolution > 0.0 && !(k0 < cap) {
            return Err(ParamError::new(
                "encoder_resolution_m",
                resolution,
                "a resolution whose quantisation noise leaves the lowest rung below the limit (a finer encoder or a larger quantization_velocity_rms_max_m_per_s)",
            ));
        }
        if !(k0 < cap) {
            // The margin when it alone pushed the cap below the lowest rung; else the
            // loop certifies almost nothing (e.g. a compensator that nearly destabilises
            // it), whatever the options.
            let default_margin = LadderOptions::default().cap_margin;
            return Err(if margin > default_margin && k0 < (1.0 - default_margin) * top {
                ParamError::new(
                    "cap_margin",
                    margin,
                    "a margin that leaves the cap (1 - cap_margin)·limit above the ladder's lowest rung",
                )
            } else {
                ParamError::new(
                    "static_limit_n_per_m",
                    static_limit,
                    "a loop (device, period, compensator, delay) that certifies stiffnesses above the ladder's lowest rung, lowest_fraction_of_scale·b_d/T",
                )
            });
        }
        let span = libm::log(cap / k0);
        let ratio_log = libm::log(min_ratio).max(span / (MAX_LADDER_RUNGS - 1) as f64);
        let rungs = ((span / ratio_log) as usize + 2).min(MAX_LADDER_RUNGS);
        let mut ladder = Self {
            rungs: 0,
            stiffness_n_per_m: [0.0; MAX_LADDER_RUNGS],
            stay: [0.0; MAX_LADDER_RUNGS],
            step_up: [0.0; MAX_LADDER_RUNGS],
            step_down: [0.0; MAX_LADDER_RUNGS],
            chain_up: [0.0; MAX_LADDER_RUNGS],
            chain_down: [0.0; MAX_LADDER_RUNGS],
            budget_max,
            spend_fraction: spend,
            static_limit_n_per_m: static_limit,
        };
        let dim = nominal.dim;
        // Each device of the set in its own Lyapunov family: the budget then bounds that
        // device's own V along its trajectory, whichever of the set the device is.
        // `a[slot][c]`, `p[slot][c]`: device c's A(k) and P(k) at this rung and the one
        // below, in alternating slots.
        let mut a = [[ZERO; 5]; 2];
        let mut p = [[ZERO; 5]; 2];
        'rungs: for i in 0..rungs {
            let k = if i + 1 == rungs {
                cap
            } else {
                (k0 * libm::exp(ratio_log * i as f64)).min(cap)
            };
            let (now, before) = (i % 2, 1 - i % 2);
            let mut sigma2: f64 = 0.0;
            for (c, lp) in loops.iter().enumerate() {
                a[now][c] = lp.matrix(k, lp.stiffness_scale_n_per_m());
                let Some(pc) = lp.lyapunov_of(&a[now][c], k, options.normalization) else {
                    // A device of the set is not certified here: the ladder ends below.
                    break 'rungs;
                };
                p[now][c] = pc;
                sigma2 = sigma2.max(smallest_factor(&pc, &congruence(&a[now][c], &pc, dim), dim));
            }
            if !(sigma2 < 1.0) {
                break;
            }
            if i > 0 {
                let (mut up, mut down, mut c_up, mut c_down) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                for c in 0..loops.len() {
                    let (p_now, p_before) = (&p[now][c], &p[before][c]);
                    up = up.max(smallest_factor(p_before, &congruence(&a[before][c], p_now, dim), dim));
                    down = down.max(smallest_factor(p_now, &congruence(&a[now][c], p_before, dim), dim));
                    c_up = c_up.max(smallest_factor(p_before, p_now, dim));
                    c_down = c_down.max(smallest_factor(p_now, p_before, dim));
                }
                ladder.step_up[i - 1] = libm::log(up);
                ladder.step_down[i - 1] = libm::log(down);
                ladder.chain_up[i - 1] = libm::log(c_up);
                ladder.chain_down[i - 1] = libm::log(c_down);
            }
            ladder.stiffness_n_per_m[i] = k;
            ladder.stay[i] = libm::log(sigma2);
            ladder.rungs = i + 1;
        }
        if ladder.rungs < 2 {
            return Err(ParamError::new(
                "model_tolerance",
                tol,
                "a device set whose lowest rungs are certified (a smaller model_tolerance)",
            ));
        }
        Ok(ladder)
    }

    /// Number of rungs.
    pub const fn rungs(&self) -> usize {
        self.rungs
    }

    /// Stiffness of rung `i`, N/m (the last rung for `i` beyond it).
    #[inline]
    pub fn stiffness_n_per_m(&self, rung: usize) -> f64 {
        let i = rung.min(self.rungs.saturating_sub(1));
        self.stiffness_n_per_m.get(i).copied().unwrap_or(0.0)
    }

    /// The cap (top rung), N/m.
    pub fn cap_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m(self.rungs)
    }

    /// The nominal loop's static limit (its exact Z-width), N/m.
    pub fn static_limit_n_per_m(&self) -> f64 {
        self.static_limit_n_per_m
    }

    /// Largest budget `b_max` (ln V).
    pub fn budget_max(&self) -> f64 {
        self.budget_max
    }

    /// The fraction `1 − η` of the decrease that may be spent.
    pub fn spend_fraction(&self) -> f64 {
        self.spend_fraction
    }

    /// `ln σ²` of rung `i`: the largest one-sample factor of `V` over the device set at
    /// that stiffness (negative: `V` decays), so the ladder's guaranteed decay there is
    /// `η(−ln σ²)`. `None` beyond the last rung.
    pub fn stay_log_factor(&self, rung: usize) -> Option<f64> {
        (rung < self.rungs).then(|| self.stay.get(rung).copied()).flatten()
    }

    /// The budget after one sample at rung `from` that ends at rung `to`, from budget
    /// `b`: `min(b_max, b − η(−ln σ²_from) − ln s(from → to))`, with `s` the one-sample
    /// factor for a neighbour (or the stay) and each further rung's `ln c` added.
    /// Negative means the move is not certified; `−∞` for a rung beyond the last.
    #[inline]
    pub fn budget_after(&self, budget: f64, from: usize, to: usize) -> f64 {
        if from.max(to) >= self.rungs {
            // No factor leads there (the arrays hold 0 beyond the last rung).
            return f64::NEG_INFINITY;
        }
        let stay = self.stay.get(from).copied().unwrap_or(0.0);
        let guaranteed = (1.0 - self.spend_fraction) * -stay;
        let log_factor = if to == from {
            stay
        } else if to > from {
            let mut f = self.step_up.get(from).copied().unwrap_or(f64::INFINITY);
            for i in from + 1..to {
                f += self.chain_up.get(i).copied().unwrap_or(f64::INFINITY);
            }
            f
        } else {
            // In the order of the moves, as for a climb: `from − 1` first, then down to `to`.
            let mut f = self.step_down.get(from - 1).copied().unwrap_or(f64::INFINITY);
            for i in (to..from - 1).rev() {
                f += self.chain_down.get(i).copied().unwrap_or(f64::INFINITY);
            }
            f
        };
        (budget - guaranteed - log_factor).min(self.budget_max)
    }

    /// The furthest rung on the way from `from` to `to` that one sample can end at from
    /// budget `b`: the rungs `from ± 1, from ± 2, …, to` are tried in turn and the walk
    /// stops at the first whose [`budget_after`](Self::budget_after) is negative (or NaN).
    /// Returns that rung and its budget; `from` itself, with its (perhaps negative)
    /// budget, when no move passes.
    ///
    /// The same rung and budget, to the bit, as calling `budget_after` for each rung, but
    /// in `O(|to − from|)` rather than `O(|to − from|²)`: each rung's factor is the one
    /// before it plus one `ln c` term. (Before this walk, a descent of three or more rungs
    /// summed its `ln c` terms in another order; that differs in the last bits of the
    /// budget, and so in the rung only where the budget lands within rounding of 0.)
    /// `to` past the top rung walks to the top rung.
    #[inline]
    pub fn furthest_move(&self, budget: f64, from: usize, to: usize) -> (usize, f64) {
        let to = to.min(self.rungs.saturating_sub(1));
        let stay = self.stay.get(from).copied().unwrap_or(0.0);
        // `budget_after`'s `(b − guaranteed) − ln factor`, its first difference formed once.
        let base = budget - (1.0 - self.spend_fraction) * -stay;
        let after = |log_factor: f64| (base - log_factor).min(self.budget_max);
        let mut best = (from, after(stay));
        if to > from {
            let mut f = self.step_up.get(from).copied().unwrap_or(f64::INFINITY);
            let mut rung = from;
            while rung < to {
                rung += 1;
                let b = after(f);
                if !(b >= 0.0) {
                    break;
                }
                best = (rung, b);
                f += self.chain_up.get(rung).copied().unwrap_or(f64::INFINITY);
            }
        } else if to < from {
            let mut f = self.step_down.get(from - 1).copied().unwrap_or(f64::INFINITY);
            let mut rung = from;
            while rung > to {
                rung -= 1;
                let b = after(f);
                if !(b >= 0.0) {
                    break;
                }
                best = (rung, b);
                // `rung ≥ 1` whenever the walk goes on (`rung > to ≥ 0`).
                f += self
                    .chain_down
                    .get(rung.wrapping_sub(1))
                    .copied()
                    .unwrap_or(f64::INFINITY);
            }
        }
        best
    }

    /// The rung nearest to `k` (in ratio), clamped to the ladder; NaN gives rung 0.
    #[inline]
    pub fn nearest_rung(&self, stiffness_n_per_m: f64) -> usize {
        self.nearest_rung_from(stiffness_n_per_m, 0)
    }

    /// [`nearest_rung`](Self::nearest_rung), searched from rung `hint` outwards: the same
    /// rung for any hint, found in `O(1)` when `k` lies beside the hint (a controller's
    /// `k_dis` moves little between samples) and in `O(log n)` steps at most.
    #[inline]
    pub fn nearest_rung_from(&self, stiffness_n_per_m: f64, hint: usize) -> usize {
        let k = stiffness_n_per_m;
        let last = self.rungs.saturating_sub(1);
        if !(k > self.stiffness_n_per_m(0)) {
            return 0;
        }
        if k >= self.stiffness_n_per_m(last) {
            return last;
        }
        // Here k_0 < k < k_last (so last ≥ 1): the i with k_i ≤ k < k_{i+1} is unique.
        // Bracket it, k_lo ≤ k < k_hi, by doubling steps away from the hint.
        let h = hint.min(last - 1);
        let (mut lo, mut hi);
        let mut stride = 1;
        if self.stiffness_n_per_m(h) <= k {
            lo = h;
            loop {
                let c = lo + stride;
                if c >= last {
                    hi = last;
                    break;
                }
                if self.stiffness_n_per_m(c) > k {
                    hi = c;
                    break;
                }
                lo = c;
                stride *= 2;
            }
        } else {
            hi = h;
            loop {
                if hi <= stride {
                    lo = 0;
                    break;
                }
                let c = hi - stride;
                if self.stiffness_n_per_m(c) <= k {
                    lo = c;
                    break;
                }
                hi = c;
                stride *= 2;
            }
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if self.stiffness_n_per_m(mid) <= k {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // k_lo ≤ k < k_hi: the nearer in ratio (k² against k_lo·k_hi).
        if k * k >= self.stiffness_n_per_m(lo) * self.stiffness_n_per_m(hi) {
            hi
        } else {
            lo
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::{DeviceParams, SamplingPeriod};

    /// A small deterministic generator in [−1, 1).
    fn uniform(z: &mut u64) -> f64 {
        *z ^= *z << 13;
        *z ^= *z >> 7;
        *z ^= *z << 17;
        (*z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// A random symmetric positive definite matrix `BBᵀ + εI` on the leading block.
    fn spd(z: &mut u64, dim: usize, eps: f64) -> Mat {
        let mut b = ZERO;
        for row in b.iter_mut().take(dim) {
            for v in row.iter_mut().take(dim) {
                *v = uniform(z);
            }
        }
        let mut m = ZERO;
        for i in 0..dim {
            for j in 0..dim {
                m[i][j] = (0..dim).map(|k| b[i][k] * b[j][k]).sum::<f64>();
            }
            m[i][i] += eps;
        }
        m
    }

    /// The loops C4 builds ladders for: plain and compensated, delay 0 to the largest.
    fn loops() -> impl Iterator<Item = SampledLoop> {
        let d = DeviceParams::omega7();
        let t = SamplingPeriod::new(0.002).unwrap();
        [None, Some(Compensator::paper_rounded())]
            .into_iter()
            .flat_map(move |comp| {
                (0..=MAX_CERTIFIED_DELAY_SAMPLES).map(move |delay| SampledLoop::new(d, t, comp, delay).unwrap())
            })
    }

    #[test]
    fn an_absurd_encoder_is_refused_and_an_empty_interval_ends_the_search() {
        let t = SamplingPeriod::new(0.002).unwrap();
        let d = DeviceParams::OMEGA7;
        for r in [1.5, 1e300, f64::INFINITY, -1e-6] {
            let options = LadderOptions {
                encoder_resolution_m: r,
                ..LadderOptions::default()
            };
            let e = StiffnessLadder::build(d, t, None, 0, options).unwrap_err();
            assert_eq!(e.field, "encoder_resolution_m", "{r}: {e}");
        }
        // An upper end of 0 N/m: nothing to search (this looped for ever).
        let lp = SampledLoop::new(d, t, None, 0).unwrap();
        assert_eq!(lp.quantization_limit_n_per_m(0.0, 1e-5, 1e-3), 0.0);
        // A stiffness the quantization allows is kept as the upper end.
        assert_eq!(lp.quantization_limit_n_per_m(100.0, 0.0, 1e-3), 100.0);
    }

    #[test]
    fn a_loop_that_certifies_almost_nothing_is_named_as_such() {
        // C(z) with a DC gain near -8e5: the loop certifies next to no stiffness, which
        // the error says, where it named an option C and Python cannot set.
        let t = SamplingPeriod::new(0.002).unwrap();
        let c = Compensator::new(1e6, 1.0, 0.3).unwrap();
        let e = StiffnessLadder::build(DeviceParams::OMEGA7, t, Some(c), 0, LadderOptions::default()).unwrap_err();
        assert_eq!(e.field, "static_limit_n_per_m", "{e}");
        assert!(e.value < 0.05 * 0.739 / 0.002, "{e}");
        // A margin that alone leaves nothing is named as the margin (a good loop).
        let wide = LadderOptions {
            cap_margin: 0.99,
            ..LadderOptions::default()
        };
        let e = StiffnessLadder::build(DeviceParams::OMEGA7, t, None, 0, wide).unwrap_err();
        assert_eq!((e.field, e.value), ("cap_margin", 0.99), "{e}");
    }

    #[test]
    fn a_model_box_beyond_the_device_bounds_names_the_nominal_value() {
        // 1e6 kg is a valid device, but its +5 % corner is not: the error names what the
        // user gave and why, not the corner's 1.05e6.
        let t = SamplingPeriod::new(0.002).unwrap();
        for (m, b, field, value) in [(1e6, 0.739, "mass_kg", 1e6), (0.285, 1e-6, "damping_ns_per_m", 1e-6)] {
            let d = DeviceParams::new(m, b, 0.0).unwrap();
            let e = StiffnessLadder::build(d, t, None, 0, LadderOptions::default()).unwrap_err();
            assert_eq!((e.field, e.value), (field, value), "{e}");
            assert!(e.expected.contains("model box"), "{e}");
        }
        // Without a box the same devices build.
        let exact = LadderOptions {
            model_tolerance: 0.0,
            ..LadderOptions::default()
        };
        let d = DeviceParams::new(0.285, 1e-6, 0.0).unwrap();
        assert!(StiffnessLadder::build(d, t, None, 0, exact).is_ok());
    }

    /// The direct Lyapunov solve equals the doubling series `Σ (Aᵀ)ʲQAʲ` (an independent
    /// computation) and satisfies its equation, from low stiffness to next to the
    /// static limit of every loop dimension; beyond the limit there is no solution ≻ 0.
    #[test]
    fn direct_lyapunov_solution_equals_the_series() {
        for lp in loops() {
            let limit = lp.static_limit_n_per_m().unwrap();
            let scale = lp.stiffness_scale_n_per_m();
            for fraction in [0.01f64, 0.1, 0.5, 0.9, 0.99, 0.999] {
                let k = fraction * limit;
                let a = lp.matrix(k, scale);
                let q = lp.energy_weight(k);
                let direct = lyapunov(&a, &q, lp.dim).expect("certified below the limit");
                let series = lyapunov_series(&a, &q, lp.dim).unwrap();
                let apa = congruence(&a, &direct, lp.dim);
                let size = direct.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..lp.dim {
                    for j in 0..lp.dim {
                        let tol = 1e-9 * size / (1.0 - fraction).max(1e-3);
                        assert!(
                            (direct[i][j] - series[i][j]).abs() <= tol,
                            "dim {} k {k}: {i},{j}",
                            lp.dim
                        );
                        let residual = apa[i][j] - direct[i][j] + q[i][j];
                        assert!(residual.abs() <= 1e-10 * size, "residual {residual:e}");
                    }
                }
            }
            let beyond = lp.matrix(1.01 * limit, scale);
            assert!(lyapunov(&beyond, &lp.energy_weight(1.01 * limit), lp.dim).is_none());
        }
    }

    /// The eigenvalue route of `smallest_factor` is an upper bound on the generalised
    /// eigenvalue within `5·10⁻⁹` of the Cholesky bisection's (which brackets it to
    /// `10⁻⁹`), for random pencils of every size, nearly equal pencils (`S ≈ 1.3·I`),
    /// two equal largest eigenvalues (the closed form's hard case, `acos` near −1)
    /// and `M = 0`.
    #[test]
    fn pencil_factor_agrees_with_the_bisection() {
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        for dim in 1..=N {
            for case in 0..250 {
                let mut p = spd(&mut z, dim, 0.05);
                let m = match case % 5 {
                    0 => spd(&mut z, dim, 1e-3),
                    1 => {
                        // P scaled and slightly perturbed: S ≈ 1.3·I.
                        let e = spd(&mut z, dim, 0.0);
                        let mut m = p;
                        for i in 0..dim {
                            for j in 0..dim {
                                m[i][j] = 1.3 * p[i][j] + 1e-7 * e[i][j];
                            }
                        }
                        m
                    }
                    2 => {
                        let mut m = p;
                        for row in m.iter_mut() {
                            for v in row.iter_mut() {
                                *v *= 0.97;
                            }
                        }
                        m
                    }
                    3 => {
                        // P = I, M = H·diag(1, 1, 0.3, …)·H with H a random Householder
                        // reflection: the two largest eigenvalues equal.
                        let mut v = [0.0; N];
                        for vi in v.iter_mut().take(dim) {
                            *vi = uniform(&mut z);
                        }
                        let norm2: f64 = v.iter().map(|x| x * x).sum();
                        let mut h = ZERO;
                        for i in 0..dim {
                            for j in 0..dim {
                                h[i][j] = f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / norm2;
                            }
                        }
                        let mut d = ZERO;
                        for (i, row) in d.iter_mut().enumerate().take(dim) {
                            row[i] = if i < 2 { 1.0 } else { 0.3 };
                        }
                        p = ZERO;
                        for (i, row) in p.iter_mut().enumerate().take(dim) {
                            row[i] = 1.0;
                        }
                        congruence(&h, &d, dim)
                    }
                    _ => ZERO,
                };
                let fast = smallest_factor(&p, &m, dim);
                let slow = smallest_factor_bisection(&p, &m, dim);
                assert!(shifted_positive_definite(&p, &m, fast, dim), "dim {dim} case {case}");
                if case % 5 == 4 {
                    // M = 0: every c > 0 passes; both return a tiny positive bound.
                    assert!(fast > 0.0 && slow > 0.0 && fast <= 1e-250 && slow <= 1e-250);
                } else {
                    assert!(
                        (fast - slow).abs() <= 5e-9 * slow,
                        "dim {dim} case {case}: {fast} vs {slow}"
                    );
                }
            }
        }
    }

    /// The 2×2 and 3×3 closed forms equal the Jacobi iteration on random symmetric
    /// matrices, including ones with a repeated eigenvalue.
    #[test]
    fn closed_form_eigenvalues_equal_jacobi() {
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        for _ in 0..500 {
            let mut s2 = [[0.0; 2]; 2];
            let mut s3 = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in i..3 {
                    let v = uniform(&mut z);
                    s3[i][j] = v;
                    s3[j][i] = v;
                    if i < 2 && j < 2 {
                        s2[i][j] = v;
                        s2[j][i] = v;
                    }
                }
            }
            for (closed, jacobi, size) in [
                (closed_form_max_eigenvalue(&s2), jacobi_max_eigenvalue(s2), 2.0),
                (closed_form_max_eigenvalue(&s3), jacobi_max_eigenvalue(s3), 3.0),
            ] {
                let (c, j) = (closed.unwrap(), jacobi.unwrap());
                assert!((c - j).abs() <= 1e-12 * size, "{c} vs {j}");
            }
        }
        // diag(2, 2, −1): the two largest coincide.
        let s = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -1.0]];
        assert!((closed_form_max_eigenvalue(&s).unwrap() - 2.0).abs() <= 1e-7);
        assert_eq!(jacobi_max_eigenvalue(s), Some(2.0));
    }

    /// The frozen test is the Lyapunov solution's existence, on both sides of every
    /// loop's static limit and at its edge.
    #[test]
    fn frozen_certified_is_whether_a_lyapunov_solution_exists() {
        for lp in loops() {
            let limit = lp.static_limit_n_per_m().unwrap();
            for r in [1e-3, 0.5, 0.999_999, 1.0, 1.000_000_2, 1.01, 2.0] {
                let k = limit * r;
                let solved = lp.lyapunov_solution(k, Normalization::Energy).is_some();
                assert_eq!(lp.frozen_certified(k), solved, "k = {k}, limit {limit}");
                assert_eq!(solved, r <= 1.0, "k = {k}, limit {limit}");
            }
        }
    }

    /// The rung nearest in ratio by a linear scan (an independent reference): the last
    /// `i` with `k_i ≤ k`, then the upper neighbour when `k² ≥ k_i·k_{i+1}`.
    fn nearest_by_scan(ladder: &StiffnessLadder, k: f64) -> usize {
        let n = ladder.rungs();
        if !(k > ladder.stiffness_n_per_m(0)) {
            return 0;
        }
        let lo = (0..n).rev().find(|&i| ladder.stiffness_n_per_m(i) <= k).unwrap();
        if lo + 1 == n {
            return lo;
        }
        let (a, b) = (ladder.stiffness_n_per_m(lo), ladder.stiffness_n_per_m(lo + 1));
        if k * k >= a * b {
            lo + 1
        } else {
            lo
        }
    }

    /// The hinted search finds the scan's rung for every hint (in and past the ladder),
    /// at every rung, between rungs, at ties and outside the ladder.
    #[test]
    fn nearest_rung_from_any_hint_is_the_scans_rung() {
        let d = DeviceParams::omega7();
        let t = SamplingPeriod::new(0.002).unwrap();
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        for comp in [None, Some(Compensator::paper_rounded())] {
            let ladder = StiffnessLadder::build(d, t, comp, 0, LadderOptions::default()).unwrap();
            let n = ladder.rungs();
            assert!(n > 100, "{n} rungs");
            let check = |k: f64| {
                let want = nearest_by_scan(&ladder, k);
                assert_eq!(ladder.nearest_rung(k), want, "k = {k:e}");
                for hint in [
                    0,
                    1,
                    n / 3,
                    want.saturating_sub(1),
                    want,
                    want + 1,
                    n - 2,
                    n - 1,
                    n,
                    n + 7,
                    usize::MAX,
                ] {
                    assert_eq!(ladder.nearest_rung_from(k, hint), want, "k = {k:e}, hint {hint}");
                }
            };
            for k in [f64::NAN, f64::NEG_INFINITY, -1.0, 0.0, f64::INFINITY, f64::MAX] {
                check(k);
            }
            let below_above = |k: f64| [k, f64::from_bits(k.to_bits() - 1), f64::from_bits(k.to_bits() + 1)];
            for i in 0..n {
                let k = ladder.stiffness_n_per_m(i);
                below_above(k).into_iter().for_each(check);
                if i + 1 < n {
                    // The geometric midpoint and its neighbours: the rounding's tie.
                    below_above(libm::sqrt(k * ladder.stiffness_n_per_m(i + 1)))
                        .into_iter()
                        .for_each(check);
                }
            }
            for _ in 0..2000 {
                check(ladder.stiffness_n_per_m(0) * libm::pow(10.0, 2.5 * uniform(&mut z) + 1.0));
            }
        }
    }

    /// [`StiffnessLadder::furthest_move`] is the walk over [`StiffnessLadder::budget_after`]
    /// it replaces, to the bit: start and end rungs at the ladders' ends, middles and random
    /// places, with budgets from empty (no move passes) to full, up and down.
    #[test]
    fn furthest_move_is_the_walk_over_budget_after() {
        let walk = |ladder: &StiffnessLadder, b: f64, from: usize, to: usize| {
            let mut best = (from, ladder.budget_after(b, from, from));
            let mut rung = from;
            while rung != to {
                rung = if to > rung { rung + 1 } else { rung - 1 };
                let after = ladder.budget_after(b, from, rung);
                if !(after >= 0.0) {
                    break;
                }
                best = (rung, after);
            }
            best
        };
        let d = DeviceParams::omega7();
        let t = SamplingPeriod::new(0.002).unwrap();
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        let mut ends = [0usize; 3]; // walks that stayed at `from`, stopped part way, arrived
        for comp in [None, Some(Compensator::paper_rounded())] {
            let ladder = StiffnessLadder::build(d, t, comp, 0, LadderOptions::default()).unwrap();
            let n = ladder.rungs();
            let b_max = ladder.budget_max();
            let mut rungs = [0, 1, 2, n / 2, n - 3, n - 2, n - 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
            for r in rungs.iter_mut().skip(7) {
                *r = (libm::fabs(uniform(&mut z)) * n as f64) as usize % n;
            }
            for &from in &rungs {
                for &to in &rungs {
                    let random = libm::fabs(uniform(&mut z)) * b_max;
                    for b in [0.0, 1e-6, 0.01 * b_max, 0.3 * b_max, b_max, random] {
                        let (rung, after) = ladder.furthest_move(b, from, to);
                        let want = walk(&ladder, b, from, to);
                        assert_eq!(rung, want.0, "from {from} to {to}, b = {b:e}");
                        assert_eq!(after.to_bits(), want.1.to_bits(), "from {from} to {to}, b = {b:e}");
                        ends[if rung == to {
                            2
                        } else if rung == from {
                            0
                        } else {
                            1
                        }] += 1;
                    }
                }
            }
        }
        assert!(ends.iter().all(|&e| e > 20), "{ends:?}");
        // Past the top rung the walk ends at the top (the arrays beyond are not rungs).
        let ladder = StiffnessLadder::build(d, t, None, 0, LadderOptions::default()).unwrap();
        let top = ladder.rungs() - 1;
        for from in [0, top / 2, top] {
            let b = ladder.budget_max();
            assert_eq!(
                ladder.furthest_move(b, from, top + 5),
                ladder.furthest_move(b, from, top)
            );
            assert!(ladder.furthest_move(b, from, usize::MAX).0 <= top);
        }
    }

    /// A move to or from beyond the top rung has no factor: `budget_after` says so with
    /// −∞ (it read the unfilled 0 of the arrays and returned a finite budget), and the
    /// stay factor exists on the rungs only, negative there (`V` decays).
    #[test]
    fn a_rung_beyond_the_top_has_no_budget_and_no_stay_factor() {
        let t = SamplingPeriod::new(0.002).unwrap();
        let ladder = StiffnessLadder::build(DeviceParams::omega7(), t, None, 0, LadderOptions::default()).unwrap();
        let top = ladder.rungs() - 1;
        let b = ladder.budget_max();
        assert!(ladder.budget_after(b, top - 1, top).is_finite());
        for (from, to) in [(top, top + 1), (top + 1, top), (top + 1, top + 1), (0, usize::MAX)] {
            assert_eq!(ladder.budget_after(b, from, to), f64::NEG_INFINITY, "{from} -> {to}");
        }
        for rung in [0, top / 2, top] {
            let stay = ladder.stay_log_factor(rung).unwrap();
            assert!(stay < 0.0 && stay.is_finite(), "{rung}: {stay}");
            // The stay's own budget step: b − η(−ln σ²) − ln σ² = b + (1 − η)(−ln σ²), capped.
            let half = 0.5 * b;
            let want = (half - (1.0 - ladder.spend_fraction()) * -stay - stay).min(b);
            assert_eq!(ladder.budget_after(half, rung, rung).to_bits(), want.to_bits());
        }
        assert_eq!(ladder.stay_log_factor(top + 1), None);
    }
}
