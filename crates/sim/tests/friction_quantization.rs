//! Coulomb friction and encoder quantization in the closed loop, against the predictions
//! they are usually summarised by.
//!
//! * Beyond `K = 2b/T` the hold acts as a negative damping `KT/2 − b` on an oscillation of
//!   amplitude `A` at `ω = √(K/m)`: it generates `π(KT/2 − b)ωA²` per cycle, while Coulomb
//!   friction dissipates `4f_c·A`. The describing-function balance puts the threshold at
//!   `A* = 4f_c/(π ω (KT/2 − b))`, i.e. an initial velocity `v* = ωA* = 4f_c/(π(KT/2 − b))`:
//!   a smaller perturbation dies and the device sticks, a larger one grows.
//! * With an encoder quantum `Δ`, the force is constant within a cell; at a cell boundary
//!   the imbalance of a constant press is `KΔ/2` on either side. If friction holds it,
//!   `f_c > KΔ/2` (`K < 2f_c/Δ`, Abbott & Okamura's friction term), the device sticks;
//!   otherwise it hunts between the two cells for ever: a quantization limit cycle, even
//!   though the linear loop (`K < 2b/T`) is stable.
#![allow(clippy::disallowed_methods)] // references from the platform libm, independent of the simulator's
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss_core::controllers::PassThrough;
use haptic_iss_core::{DeviceParams, LinearWall, SamplingPeriod};
use haptic_iss_sim::metrics::VerdictConfig;
use haptic_iss_sim::operator::{Operator, Profile};
use haptic_iss_sim::plant::State;
use haptic_iss_sim::run::{simulate, LoopConfig, Outcome, Setup};

const T: f64 = 0.002;
const M: f64 = 0.285;
const B: f64 = 0.739;

struct Run {
    stiffness_n_per_m: f64,
    coulomb_n: f64,
    press_n: f64,
    initial_velocity_m_per_s: f64,
    encoder_m: f64,
    duration_s: f64,
}

fn run(r: &Run) -> Outcome {
    let device = DeviceParams::new(M, B, r.coulomb_n).unwrap();
    let mut loop_config = LoopConfig::ideal(SamplingPeriod::PAPER, r.duration_s);
    loop_config.encoder_resolution_m = r.encoder_m;
    let setup = Setup {
        device,
        device_damping_override_ns_per_m: None,
        operator: Operator::Force(Profile::new(vec![(0.0, r.press_n)])),
        environment: LinearWall::new(r.stiffness_n_per_m, 0.0).unwrap(),
        initial: State {
            position_m: r.press_n / r.stiffness_n_per_m,
            velocity_m_per_s: r.initial_velocity_m_per_s,
        },
        loop_config,
        verdict: VerdictConfig::for_window(0.0, r.duration_s),
    };
    simulate(&setup, &mut PassThrough::new(), true)
}

/// Largest |true velocity| over the last `seconds` of the trace, m/s.
fn tail_speed(out: &Outcome, seconds: f64) -> f64 {
    let n = (seconds / T) as usize;
    let rows = &out.trace[out.trace.len().saturating_sub(n)..];
    rows.iter().map(|r| r.velocity_m_per_s.abs()).fold(0.0, f64::max)
}

/// Distinct encoder readings over the last `seconds`.
fn tail_readings(out: &Outcome, seconds: f64, quantum_m: f64) -> usize {
    let n = (seconds / T) as usize;
    let rows = &out.trace[out.trace.len().saturating_sub(n)..];
    let mut cells: Vec<i64> = rows
        .iter()
        .map(|r| (r.measured_position_m / quantum_m).round() as i64)
        .collect();
    cells.sort_unstable();
    cells.dedup();
    cells.len()
}

fn critical_velocity(k: f64, fc: f64) -> f64 {
    4.0 * fc / (std::f64::consts::PI * (k * T / 2.0 - B))
}

/// A run beyond `2b/T` perturbed by `v0`, pressed hard enough that the oscillation stays in
/// contact (`F ≥ 4√(Km)·3v*` keeps `v0/ω` well below the equilibrium penetration `F/K` for
/// every `v0 ≤ 3v*`): the describing-function balance assumes a linear wall.
fn perturbed(k: f64, fc: f64, v0: f64) -> Outcome {
    let v_star = critical_velocity(k, if fc > 0.0 { fc } else { 0.243 });
    run(&Run {
        stiffness_n_per_m: k,
        coulomb_n: fc,
        press_n: 4.0 * (k * M).sqrt() * 3.0 * v_star,
        initial_velocity_m_per_s: v0,
        encoder_m: 0.0,
        duration_s: 4.0,
    })
}

/// Time at which the device comes to rest for good (its velocity exactly 0 from then on:
/// the exact propagator holds a stuck device at v = 0), or `None`.
fn rest_time(out: &Outcome) -> Option<f64> {
    let last_moving = out.trace.iter().rposition(|r| r.velocity_m_per_s != 0.0)?;
    out.trace.get(last_moving + 1).map(|r| r.t_s)
}

/// Largest |velocity| over `[0.5, 1] s` relative to the initial velocity.
fn early_growth(out: &Outcome, v0: f64) -> f64 {
    out.trace
        .iter()
        .filter(|r| r.t_s > 0.5 && r.t_s < 1.0)
        .map(|r| r.velocity_m_per_s.abs())
        .fold(0.0, f64::max)
        / v0
}

#[test]
fn coulomb_friction_threshold_beyond_2b_over_t_lies_between_0_85_and_1_2_times_the_describing_function_velocity() {
    // v* = 4f_c/(π(KT/2 − b)) over K = 1.5 … 5 × 2b/T and v0 = 0.5 … 2 v*: every run below
    // v* comes to rest within the 4 s; every run above keeps moving and has grown by 1 s.
    let fc = 0.243;
    for factor in [1.5, 2.0, 2.5, 3.0, 4.0, 5.0] {
        let k = factor * 2.0 * B / T;
        let v_star = critical_velocity(k, fc);
        for ratio in [0.5, 0.7, 0.85] {
            let out = perturbed(k, fc, ratio * v_star);
            assert!(
                rest_time(&out).is_some(),
                "K = {factor}·2b/T, v0 = {ratio}·v*: never came to rest"
            );
        }
        for ratio in [1.2, 1.4, 2.0] {
            let out = perturbed(k, fc, ratio * v_star);
            let g = early_growth(&out, ratio * v_star);
            assert!(
                rest_time(&out).is_none() && g > 1.0,
                "K = {factor}·2b/T, v0 = {ratio}·v*: rest {:?}, growth {g}",
                rest_time(&out)
            );
        }
    }
}

#[test]
fn without_coulomb_friction_the_same_small_perturbation_grows_beyond_2b_over_t() {
    // The control of the test above: with f_c = 0 nothing balances the hold's negative
    // damping, so even a tenth of v* grows (at least e^{σ·0.5 s}, σ = (KT/2 − b)/(2m)).
    for factor in [1.5, 3.0, 5.0] {
        let k = factor * 2.0 * B / T;
        let v0 = 0.1 * critical_velocity(k, 0.243);
        let out = perturbed(k, 0.0, v0);
        let sigma = (k * T / 2.0 - B) / (2.0 * M);
        assert!(rest_time(&out).is_none(), "K = {factor}·2b/T");
        assert!(early_growth(&out, v0) > (0.5 * sigma).exp(), "K = {factor}·2b/T");
    }
}

#[test]
fn quantization_limit_cycle_appears_when_friction_cannot_hold_half_a_quantum_of_force() {
    // A stable linear loop (K < 2b/T) pressed so that the equilibrium sits on a cell
    // boundary, x_e = (n + ½)Δ: it sticks iff f_c > KΔ/2.
    let q = 1e-4;
    for factor in [0.25, 0.5, 0.75] {
        let k = factor * 2.0 * B / T;
        let press = k * 40.5 * q;
        for (fc_ratio, cycles) in [(2.0, false), (0.5, true)] {
            let fc = fc_ratio * k * q / 2.0;
            let out = run(&Run {
                stiffness_n_per_m: k,
                coulomb_n: fc,
                press_n: press,
                initial_velocity_m_per_s: 0.0,
                encoder_m: q,
                duration_s: 6.0,
            });
            let readings = tail_readings(&out, 2.0, q);
            let moving = tail_speed(&out, 2.0) > 0.0;
            assert_eq!(
                (readings >= 2, moving),
                (cycles, cycles),
                "K = {factor}·2b/T, f_c = {fc_ratio}·KΔ/2: {readings} readings, moving {moving}"
            );
        }
    }
}

#[test]
fn quantization_limit_cycle_without_friction_hunts_between_two_neighbouring_cells() {
    // No friction at all: nothing holds the half-quantum imbalance, and the hunting stays
    // within one quantum of the equilibrium (it is a limit cycle, not a divergence).
    let q = 1e-4;
    let k = 0.5 * 2.0 * B / T;
    let out = run(&Run {
        stiffness_n_per_m: k,
        coulomb_n: 0.0,
        press_n: k * 40.5 * q,
        initial_velocity_m_per_s: 0.0,
        encoder_m: q,
        duration_s: 6.0,
    });
    assert_eq!(tail_readings(&out, 2.0, q), 2);
    let n = (2.0 / T) as usize;
    let rows = &out.trace[out.trace.len() - n..];
    let x_e = 40.5 * q;
    let worst = rows.iter().map(|r| (r.position_m - x_e).abs()).fold(0.0, f64::max);
    assert!(worst < q, "excursion {worst} m vs quantum {q} m");
}

#[test]
fn stored_energy_under_a_persistent_periodic_press_falls_linearly_although_the_loop_is_stable() {
    // K = ½·2b/T: the sampled loop is asymptotically stable (ISS), the state stays bounded
    // under the bounded press F(t) = 5 + sin(2π·2t) N. But the held spring lags by T/2,
    // F ≈ Kx − (KT/2)ẋ, so the wall port's power has the mean −(KT/2)⟨ẋ²⟩ and ∫F_r ẋ
    // (eq 7) falls by (KT/2)(ωA)²/2 per second for ever: no finite bound on it.
    let k = 0.5 * 2.0 * B / T;
    let w = 2.0 * std::f64::consts::PI * 2.0;
    let profile: Vec<(f64, f64)> = (0..=16_000)
        .map(|i| {
            let t = i as f64 * 0.0025;
            (t, 5.0 + (w * t).sin())
        })
        .collect();
    let energy_at = |duration_s: f64| {
        let device = DeviceParams::new(M, B, 0.0).unwrap();
        let setup = Setup {
            device,
            device_damping_override_ns_per_m: None,
            operator: Operator::Force(Profile::new(profile.clone())),
            environment: LinearWall::new(k, 0.0).unwrap(),
            initial: State {
                position_m: 5.0 / k,
                velocity_m_per_s: 0.0,
            },
            loop_config: LoopConfig::ideal(SamplingPeriod::PAPER, duration_s),
            verdict: VerdictConfig::for_window(0.0, duration_s),
        };
        simulate(&setup, &mut PassThrough::new(), false)
    };
    let runs: Vec<Outcome> = [10.0, 20.0, 30.0].iter().map(|&d| energy_at(d)).collect();
    let e: Vec<f64> = runs.iter().map(|o| o.metrics.stored_energy_j).collect();
    // Forced response of m ẍ + b ẋ + K x = sin ωt: A = 1/|K − mω² + i b ω|.
    let amp = 1.0 / ((k - M * w * w).powi(2) + (B * w).powi(2)).sqrt();
    let predicted_per_10_s = -(k * T / 2.0) * (w * amp).powi(2) / 2.0 * 10.0;
    for (a, b) in [(e[0], e[1]), (e[1], e[2])] {
        let d = b - a;
        assert!(
            (d / predicted_per_10_s - 1.0).abs() < 0.1,
            "ΔE per 10 s {d} J vs predicted {predicted_per_10_s} J ({e:?})"
        );
    }
    // The state stays bounded: the penetration never leaves a few amplitudes of 5 N/K.
    for o in &runs {
        assert!(
            o.metrics.max_penetration_m < 5.0 / k + 3.0 * amp,
            "{}",
            o.metrics.max_penetration_m
        );
    }
}
