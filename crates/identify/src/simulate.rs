//! Exact simulation of the device model under a sampled-and-held force, and
//! synthetic chirp logs for trying identification without hardware.
//!
//! Model (paper eq 40 with the friction sign of docs/ERRATA.md item 5): `m_d ẍ + b_d ẋ + f_c·sgn(ẋ) = F(t)`,
//! with `F(t) = F_n` on `[t_n, t_{n+1})` (zero-order hold). While `ẋ ≠ 0` the net force
//! `u = F_n − f_c·sgn(ẋ)` is constant, so with `τ = m_d/b_d` and `v_∞ = u/b_d`
//!
//! ```text
//! v(t) = v_∞ + (v₀ − v_∞)·e^{−t/τ}
//! x(t) = x₀ + v_∞·t + (v₀ − v_∞)·τ·(1 − e^{−t/τ})
//! ```
//!
//! exactly. When `v_∞` has the opposite sign of `v₀` the velocity reaches zero at
//! `t* = τ·ln((v₀ − v_∞)/(−v_∞))`; there the device sticks while `|F_n| ≤ f_c`
//! (static friction equal to the Coulomb level) and otherwise starts moving in the
//! direction of `F_n` with `u = F_n − f_c·sgn(F_n)`. Each hold interval therefore has at
//! most two pieces, each propagated in closed form: no step size, no integration error.

use crate::chirp::ChirpSpec;
use crate::error::{non_negative, positive, IdentifyError};
use crate::log::Log;
use haptic_iss_core::DeviceParams;

/// Model parameters as plain numbers (an estimate may be non-physical before it is checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelParams {
    /// `m_d`, kg.
    pub mass_kg: f64,
    /// `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// `f_c`, N.
    pub coulomb_n: f64,
}

impl From<DeviceParams> for ModelParams {
    fn from(d: DeviceParams) -> Self {
        Self {
            mass_kg: d.mass_kg(),
            damping_ns_per_m: d.damping_ns_per_m(),
            coulomb_n: d.coulomb_n(),
        }
    }
}

impl ModelParams {
    /// The validated device (`m_d, b_d > 0`, `f_c ≥ 0`), or an error naming the bad estimate.
    pub fn to_device(self) -> Result<DeviceParams, IdentifyError> {
        DeviceParams::new(self.mass_kg, self.damping_ns_per_m, self.coulomb_n).map_err(|e| {
            IdentifyError::Fit(format!(
                "the estimate {} = {} is non-physical (expected {})",
                e.field,
                haptic_iss_core::error::ShortFloat(e.value),
                e.expected
            ))
        })
    }
}

/// State of the device: position (m) and velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Position, m.
    pub position_m: f64,
    /// Velocity, m/s.
    pub velocity_m_per_s: f64,
}

/// Closed-form propagation for `duration_s` under a constant net force `u` while the sign of
/// the velocity does not change (see the module docs).
fn propagate(state: State, net_force_n: f64, p: &ModelParams, duration_s: f64) -> State {
    let tau_s = p.mass_kg / p.damping_ns_per_m;
    let v_inf = net_force_n / p.damping_ns_per_m;
    let one_minus_e = -(-duration_s / tau_s).exp_m1();
    let dv = state.velocity_m_per_s - v_inf;
    State {
        position_m: state.position_m + v_inf * duration_s + dv * tau_s * one_minus_e,
        velocity_m_per_s: v_inf + dv * (1.0 - one_minus_e),
    }
}

/// Advances `state` over one hold interval of length `h_s` with the held force `force_n`.
///
/// `p` must have `m_d, b_d > 0` (checked by the callers); `f_c` may be any finite number.
pub fn step_held(state: State, force_n: f64, p: &ModelParams, h_s: f64) -> State {
    let fc = p.coulomb_n;
    let v = state.velocity_m_per_s;
    if v == 0.0 {
        return start_from_rest(state, force_n, p, h_s);
    }
    let s = v.signum();
    let net = force_n - fc * s;
    let v_inf = net / p.damping_ns_per_m;
    if v_inf * s < 0.0 {
        // Velocity heads through zero: t* = τ·ln((v − v_∞)/(−v_∞)).
        let tau_s = p.mass_kg / p.damping_ns_per_m;
        let t_star = tau_s * ((v - v_inf) / (-v_inf)).ln();
        if t_star < h_s {
            let at_zero = propagate(state, net, p, t_star);
            let rest = State {
                position_m: at_zero.position_m,
                velocity_m_per_s: 0.0,
            };
            return start_from_rest(rest, force_n, p, h_s - t_star);
        }
    }
    propagate(state, net, p, h_s)
}

/// From rest: stick while `|F| ≤ f_c`, otherwise slide in the direction of `F`.
fn start_from_rest(state: State, force_n: f64, p: &ModelParams, h_s: f64) -> State {
    if force_n.abs() <= p.coulomb_n || force_n == 0.0 {
        return State {
            position_m: state.position_m,
            velocity_m_per_s: 0.0,
        };
    }
    let s = force_n.signum();
    propagate(state, force_n - p.coulomb_n * s, p, h_s)
}

/// Positions `x(t_n)` of the model driven by `force_n[n]` held on `[t_n, t_{n+1})`, from `initial` at `t_0`.
///
/// Returns one position per time stamp; the last force sample is not used (it acts after the log ends).
pub fn simulate_positions(time_s: &[f64], force_n: &[f64], p: &ModelParams, initial: State) -> Vec<f64> {
    let mut out = Vec::with_capacity(time_s.len());
    simulate_into(time_s, force_n, p, initial, &mut out);
    out
}

/// As [`simulate_positions`], writing into `out` (cleared first) to reuse its allocation.
///
/// Same arithmetic as [`step_held`], with `1 − e^{−h/τ}` computed once per distinct interval
/// `h` (intervals within 10⁻⁹ relative count as equal; once for a uniformly sampled log).
pub fn simulate_into(time_s: &[f64], force_n: &[f64], p: &ModelParams, initial: State, out: &mut Vec<f64>) {
    out.clear();
    let mut state = initial;
    out.extend(time_s.first().map(|_| state.position_m));
    let tau_s = p.mass_kg / p.damping_ns_per_m;
    let mut cached_h = f64::NAN;
    let mut cached_one_minus_e = 0.0;
    for (tw, &f) in time_s.windows(2).zip(force_n) {
        if let [t0, t1] = tw {
            let h = t1 - t0;
            let v = state.velocity_m_per_s;
            let s = v.signum();
            let v_inf = (f - p.coulomb_n * s) / p.damping_ns_per_m;
            // Time stamps n·T differ from each other by a few ulp: treat intervals equal to 1e-9 as equal.
            if (h - cached_h).abs() > 1e-9 * h || cached_h.is_nan() {
                cached_h = h;
                cached_one_minus_e = -(-h / tau_s).exp_m1();
            }
            let dv = v - v_inf;
            let v_end = v_inf + dv * (1.0 - cached_one_minus_e);
            // Fast path: moving, and still moving the same way at the end of the interval (the
            // velocity is monotonic within it, so it did not pass through zero).
            if v != 0.0 && v_end * s > 0.0 {
                state = State {
                    position_m: state.position_m + v_inf * h + dv * tau_s * cached_one_minus_e,
                    velocity_m_per_s: v_end,
                };
            } else {
                state = step_held(state, f, p, h);
            }
            out.push(state.position_m);
        }
    }
}

/// Measurement imperfections of a synthetic log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogNoise {
    /// Standard deviation of a white force disturbance added to the commanded force (held per
    /// sample) before it acts on the device, N. The log records the commanded force.
    pub force_std_n: f64,
    /// Encoder resolution: logged positions are rounded to multiples of it, m (0 = exact).
    pub encoder_resolution_m: f64,
    /// Seed of the deterministic pseudo-random generator.
    pub seed: u64,
}

impl LogNoise {
    /// The issue's test conditions: 10 mN force noise, 1 µm encoder, seed 1.
    pub const TYPICAL: LogNoise = LogNoise {
        force_std_n: 0.01,
        encoder_resolution_m: 1e-6,
        seed: 1,
    };

    /// No noise and no quantisation.
    pub const NONE: LogNoise = LogNoise {
        force_std_n: 0.0,
        encoder_resolution_m: 0.0,
        seed: 1,
    };
}

/// A synthetic chirp log of the model: the chirp (commanded, logged) plus white Gaussian force
/// noise drives the device from rest at `x = 0`; positions are quantised to the encoder resolution.
pub fn synthetic_log(chirp: &ChirpSpec, device: DeviceParams, noise: LogNoise) -> Result<Log, IdentifyError> {
    non_negative("force_std_n", noise.force_std_n)?;
    if noise.force_std_n > haptic_iss_core::DeviceParams::MAX_RECORDED_FORCE_N {
        return Err(IdentifyError::option(
            "force_std_n",
            noise.force_std_n,
            "a force noise of at most 1e6 N (the largest force identification reads)",
        ));
    }
    let q = non_negative("encoder_resolution_m", noise.encoder_resolution_m)?;
    // 0 (no encoder) or a quantum whose inverse is finite, at most a metre (the scenario's
    // rule): 5e-324 m quantised every position to inf.
    if q != 0.0 && !(f64::MIN_POSITIVE..=1.0).contains(&q) {
        return Err(IdentifyError::option(
            "encoder_resolution_m",
            q,
            "0 (no quantisation) or a resolution from 2.3e-308 m to 1 m",
        ));
    }
    let (time_s, force_n) = chirp.profile();
    let mut rng = SplitMix64::new(noise.seed);
    let applied: Vec<f64> = force_n
        .iter()
        .map(|f| f + noise.force_std_n * rng.standard_normal())
        .collect();
    let p = ModelParams::from(device);
    let exact = simulate_positions(&time_s, &applied, &p, State::default());
    let q = noise.encoder_resolution_m;
    let position_m = exact
        .into_iter()
        .map(|x| if q > 0.0 { (x / q).round() * q } else { x })
        .collect();
    Ok(Log {
        time_s,
        force_n,
        position_m,
    })
}

/// Checks that a model can be simulated (`m_d, b_d > 0`, `f_c` finite).
pub(crate) fn check_simulable(p: &ModelParams) -> Result<(), IdentifyError> {
    positive("mass_kg", p.mass_kg)?;
    positive("damping_ns_per_m", p.damping_ns_per_m)?;
    if !p.coulomb_n.is_finite() {
        return Err(IdentifyError::option("coulomb_n", p.coulomb_n, "a finite number"));
    }
    Ok(())
}

/// Gaussian draws from the toolkit's one bit generator (`haptic_iss_core::rng::SplitMix64`,
/// Steele, Lea & Flood 2014): reproducible for a seed.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    bits: haptic_iss_core::rng::SplitMix64,
    spare: Option<f64>,
}

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            bits: haptic_iss_core::rng::SplitMix64::new(seed),
            spare: None,
        }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.bits.next_u64()
    }

    /// Uniform in `(0, 1]` (53 random bits).
    pub fn uniform(&mut self) -> f64 {
        self.bits.uniform_open_closed()
    }

    /// Standard normal by the Box–Muller transform.
    pub fn standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let theta = core::f64::consts::TAU * self.uniform();
        self.spare = Some(r * theta.sin());
        r * theta.cos()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    const P: ModelParams = ModelParams {
        mass_kg: 0.285,
        damping_ns_per_m: 0.739,
        coulomb_n: 0.243,
    };

    #[test]
    fn absurd_log_noise_is_refused_by_name() {
        let chirp = crate::ChirpSpec::PAPER_1KHZ;
        let d = DeviceParams::OMEGA7;
        for (noise, field) in [
            (
                LogNoise {
                    encoder_resolution_m: 5e-324,
                    ..LogNoise::NONE
                },
                "encoder_resolution_m",
            ),
            (
                LogNoise {
                    encoder_resolution_m: 2.0,
                    ..LogNoise::NONE
                },
                "encoder_resolution_m",
            ),
            (
                LogNoise {
                    force_std_n: 1e300,
                    ..LogNoise::NONE
                },
                "force_std_n",
            ),
        ] {
            match synthetic_log(&chirp, d, noise) {
                Err(IdentifyError::Option { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{noise:?}: {:?}", other.map(|l| l.len())),
            }
        }
        assert!(synthetic_log(&chirp, d, LogNoise::TYPICAL).is_ok());
    }

    #[test]
    fn frictionless_step_response_matches_closed_form() {
        // m ẍ + b ẋ = F from rest: x(t) = (F/b)(t − τ(1 − e^{−t/τ})), independent of the step count.
        let p = ModelParams { coulomb_n: 0.0, ..P };
        let time_s: Vec<f64> = (0..=1000).map(|n| n as f64 * 1e-3).collect();
        let force = vec![1.0; time_s.len()];
        let x = simulate_positions(&time_s, &force, &p, State::default());
        let tau = 0.285 / 0.739;
        for (&t, &xs) in time_s.iter().zip(&x) {
            let exact = (1.0 / 0.739) * (t - tau * (1.0 - (-t / tau).exp()));
            assert!((xs - exact).abs() < 1e-12, "t = {t}: {xs} vs {exact}");
        }
    }

    #[test]
    fn sticks_below_breakaway_and_slides_with_reduced_force_above() {
        let s0 = State::default();
        let stuck = step_held(s0, 0.2, &P, 1.0);
        assert_eq!(stuck, s0);
        // Above breakaway the net force is F − f_c: same as a frictionless device with F − f_c.
        let moving = step_held(s0, 1.0, &P, 0.5);
        let free = step_held(s0, 1.0 - 0.243, &ModelParams { coulomb_n: 0.0, ..P }, 0.5);
        assert!((moving.position_m - free.position_m).abs() < 1e-15);
        assert!((moving.velocity_m_per_s - free.velocity_m_per_s).abs() < 1e-15);
    }

    #[test]
    fn coasting_device_stops_where_friction_and_damping_say() {
        // Free coast (F = 0) from v0: m v̇ = −b v − f_c, v_∞ = −f_c/b. Stop time
        // t* = τ ln(1 + b v0/f_c), distance x(t*) = v_∞ t* + τ v0, then it stays put.
        let v0 = 0.5;
        let tau = P.mass_kg / P.damping_ns_per_m;
        let t_star = tau * (1.0 + P.damping_ns_per_m * v0 / P.coulomb_n).ln();
        let distance = tau * v0 - P.coulomb_n / P.damping_ns_per_m * t_star;
        let s = State {
            position_m: 0.0,
            velocity_m_per_s: v0,
        };
        let after = step_held(s, 0.0, &P, t_star + 0.3);
        assert_eq!(after.velocity_m_per_s, 0.0);
        assert!((after.position_m - distance).abs() < 1e-14);
    }

    #[test]
    fn agrees_with_a_fine_step_integrator_on_a_chirp() {
        // Independent check: semi-implicit Euler with 1000 sub-steps per sample and a
        // stick band, on 2 s of the paper's chirp.
        let chirp = ChirpSpec::new(0.5, 30.0, 1.5, 2.0, 1000.0, crate::chirp::Sweep::Linear).unwrap();
        let (t, f) = chirp.profile();
        let x = simulate_positions(&t, &f, &P, State::default());
        let (mut xe, mut ve) = (0.0f64, 0.0f64);
        let sub = 1000;
        let h = 1e-3 / sub as f64;
        let mut max_err = 0.0f64;
        for n in 0..t.len() - 1 {
            for _ in 0..sub {
                let fnet = if ve == 0.0 {
                    if f[n].abs() <= P.coulomb_n {
                        0.0
                    } else {
                        f[n] - P.coulomb_n * f[n].signum()
                    }
                } else {
                    f[n] - P.coulomb_n * ve.signum() - P.damping_ns_per_m * ve
                };
                let vn = ve + h * fnet / P.mass_kg;
                // Velocity crossing zero inside a sub-step: stop there (the exact model sticks or restarts).
                ve = if ve != 0.0 && vn * ve < 0.0 { 0.0 } else { vn };
                xe += h * ve;
            }
            max_err = max_err.max((xe - x[n + 1]).abs());
        }
        let range = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            max_err < 1e-5 * range.max(1e-3),
            "max error {max_err} m over range {range} m"
        );
    }

    #[test]
    fn normal_generator_has_unit_variance() {
        let mut g = SplitMix64::new(7);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.standard_normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard errors: mean 1/sqrt(n) ≈ 0.0022, variance sqrt(2/n) ≈ 0.0032.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
    }

    #[test]
    fn synthetic_log_is_quantised_and_deterministic() {
        let chirp = ChirpSpec::new(1.0, 10.0, 1.5, 1.0, 1000.0, crate::chirp::Sweep::Linear).unwrap();
        let a = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
        let b = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
        assert_eq!(a, b);
        for &x in &a.position_m {
            let k = x / 1e-6;
            assert!((k - k.round()).abs() < 1e-6, "{x}");
        }
    }
}
