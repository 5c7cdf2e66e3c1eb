//! The passivity baselines FBA and TDPA, checked step by step against their
//! defining properties, and in closed loop with an exact device model on a wall
//! five times stiffer than the pass-through Z-width.
//!
//! Device model: `m ẍ + b ẋ = u` with `u = F_h − F` constant over each period, propagated
//! exactly, `v' = v·e^{−bT/m} + (u/b)(1 − e^{−bT/m})`,
//! `x' = x + (v·m/b)(1 − e^{−bT/m}) + (u/b)(T − (m/b)(1 − e^{−bT/m}))`.
//! Energies are recomputed here from positions and commanded forces, never read back.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test code: std may panic in tests

use haptic_iss_core::controllers::{
    held_damper_limit, EnergyPairing, EnergyReference, Fba, FbaConfig, PassThrough, Tdpa, TdpaConfig,
};
use haptic_iss_core::{Controller, DeviceParams, Environment, LinearWall, Sample, SamplingPeriod};
use proptest::prelude::*;

const M: f64 = 0.285;
const B: f64 = 0.739;
const T: f64 = 0.002;
/// Five times the pass-through Z-width `2b_d/T` (Colgate's bound of eq 43 with b_vc = 0, 739 N/m).
const K_WALL: f64 = 5.0 * 2.0 * B / T;
const F_HAND: f64 = 2.0;

fn device() -> DeviceParams {
    DeviceParams::OMEGA7
}

fn period() -> SamplingPeriod {
    SamplingPeriod::PAPER
}

/// Mass–damper propagated exactly under a held force.
#[derive(Debug, Clone, Copy)]
struct ExactDevice {
    x: f64,
    v: f64,
}

impl ExactDevice {
    fn advance(&mut self, net_force_n: f64, dt: f64) {
        let tau = M / B;
        let decay = 1.0 - (-dt / tau).exp();
        let v0 = self.v;
        self.v = v0 * (1.0 - decay) + net_force_n / B * decay;
        self.x += v0 * tau * decay + net_force_n / B * (dt - tau * decay);
    }
}

/// One closed-loop sample: what the controller saw and commanded.
#[derive(Debug, Clone, Copy)]
struct Step {
    x: f64,
    v: f64,
    env_force: f64,
    force: f64,
}

/// A constant operator force pressing into the stiff linear wall from `x0` at rest.
fn press(controller: &mut dyn Controller, seconds: f64, x0: f64) -> Vec<Step> {
    press_with(controller, seconds, x0, false)
}

/// [`press`], with the controller given the exact velocity or, as a device would, the
/// backward difference `(x(n) − x(n−1))/T`.
fn press_with(controller: &mut dyn Controller, seconds: f64, x0: f64, backward_difference: bool) -> Vec<Step> {
    let wall = LinearWall::new(K_WALL, 0.0).unwrap();
    let mut d = ExactDevice { x: x0, v: 0.0 };
    let mut x_previous = x0;
    let n = (seconds / T).round() as usize;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let v = if backward_difference {
            (d.x - x_previous) / T
        } else {
            d.v
        };
        x_previous = d.x;
        let env_force = wall.force_n(d.x, v);
        let force = controller.step(&Sample::new(d.x, env_force).with_velocity(v));
        out.push(Step {
            x: d.x,
            v,
            env_force,
            force,
        });
        d.advance(F_HAND - force, T);
    }
    out
}

/// Peak-to-peak penetration over `[from_s, to_s)`, m, and the smallest and largest.
fn span(run: &[Step], from_s: f64, to_s: f64) -> (f64, f64, f64) {
    let s = &run[(from_s / T) as usize..(to_s / T) as usize];
    let lo = s.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let hi = s.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
    (hi - lo, lo, hi)
}

/// Σ F(k−1)·Δx(k): the exact work of the held force (energy into the wall side), J.
fn held_energy(run: &[Step]) -> Vec<f64> {
    let mut e = 0.0;
    let mut out = vec![0.0];
    for w in run.windows(2) {
        e += w[0].force * (w[1].x - w[0].x);
        out.push(e);
    }
    out
}

#[test]
fn exact_device_model_is_a_semigroup_and_reaches_terminal_velocity() {
    // Two steps of T equal one step of 2T (exact propagation), and under a constant
    // force the velocity tends to u/b.
    let mut a = ExactDevice { x: 0.01, v: -0.2 };
    let mut b = a;
    a.advance(1.5, T);
    a.advance(1.5, T);
    b.advance(1.5, 2.0 * T);
    assert!((a.x - b.x).abs() < 1e-15 && (a.v - b.v).abs() < 1e-14);
    let mut c = ExactDevice { x: 0.0, v: 0.0 };
    c.advance(1.0, 20.0); // 52 time constants
    assert!((c.v - 1.0 / B).abs() < 1e-12);
}

#[test]
fn pass_through_grows_on_the_stiff_wall() {
    let run = press(&mut PassThrough::new(), 4.0, 0.0);
    let (early, _, _) = span(&run, 0.0, 0.2);
    let (late, lo, _) = span(&run, 3.5, 4.0);
    // Equilibrium penetration F_h/k = 0.54 mm; the hold drives it into bouncing off the wall.
    assert!(late > 5.0 * early, "early {early} late {late}");
    assert!(lo < -0.01, "bounces {lo} m off the wall");
    // The held force delivered net energy to the operator side (active).
    let e = held_energy(&run);
    assert!(e.iter().cloned().fold(f64::INFINITY, f64::min) < -0.01);
}

// ---------------------------------------------------------------- FBA

/// Observed energy (B1) recomputed from the run, with the reset out of contact.
fn fba_energy(run: &[Step], damping_scale: f64) -> Vec<f64> {
    let mut e = 0.0;
    let mut out = vec![0.0];
    for w in run.windows(2) {
        let dx = w[1].x - w[0].x;
        e += w[0].force * dx + damping_scale * B * dx * dx / T;
        if !(w[1].x > 0.0 && w[1].env_force > 0.0) {
            e = e.min(0.0);
        }
        out.push(e);
    }
    out
}

fn check_fba_bound(run: &[Step], damping_scale: f64) {
    for (n, (s, e)) in run.iter().zip(fba_energy(run, damping_scale)).enumerate() {
        assert!(e >= -1e-12, "E({n}) = {e} < 0");
        let bound = 2.0 * (damping_scale * B * e.max(0.0) / T).sqrt();
        assert!(
            s.force.abs() <= bound * (1.0 + 1e-12) + 1e-15,
            "F({n}) = {} > {bound}",
            s.force
        );
        assert!(
            s.force <= s.env_force.max(0.0) + 1e-15,
            "F({n}) above the environment force"
        );
    }
}

#[test]
fn fba_bound_holds_at_every_sample_and_the_wall_stays_bounded() {
    for scale in [1.0, 0.5] {
        let cfg = FbaConfig::new(device(), period()).with_damping_scale(scale).unwrap();
        let mut fba = Fba::new(cfg);
        assert_eq!(fba.name(), "fba");
        let run = press(&mut fba, 4.0, 0.0);
        check_fba_bound(&run, scale);
        // Bounded from the first contact sample, FBA renders the spring 2βb/T; a step
        // load F_h on an undamped spring overshoots to 2F_h/k. Damping only lowers it.
        let x_max = 2.0 * F_HAND / cfg.bounded_stiffness_n_per_m();
        let (_, lo, hi) = span(&run, 0.0, 4.0);
        assert!(
            hi <= x_max * 1.001 && lo >= -1e-9,
            "β {scale}: x in [{lo}, {hi}], bound {x_max}"
        );
        // Passivity at the operator port: the work F_h·x of the constant hand force covers
        // the kinetic energy at every sample (exact model, independent of the controller).
        for s in &run {
            assert!(F_HAND * s.x + 1e-12 >= 0.5 * M * s.v * s.v, "x {} v {}", s.x, s.v);
        }
    }
}

#[test]
fn fba_scaled_damping_settles_at_the_bounded_stiffness() {
    // β = ½: bounded stiffness b/T = 369.5 N/m, so the contact settles near F_h/(b/T) = 5.41 mm.
    let cfg = FbaConfig::new(device(), period()).with_damping_scale(0.5).unwrap();
    let run = press(&mut Fba::new(cfg), 8.0, 0.0);
    let (late, lo, hi) = span(&run, 7.5, 8.0);
    let centre = 0.5 * (lo + hi);
    let expected = F_HAND * T / B;
    assert!(
        (centre - expected).abs() < 0.05 * expected,
        "centre {centre} vs {expected}"
    );
    let (early, _, _) = span(&run, 0.0, 0.5);
    assert!(late < 0.5 * early, "early {early} late {late}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Arbitrary (even unphysical, active) sample sequences: FBA's energy stays ≥ 0 and its
    /// force within (B3) at every sample, whatever the environment does.
    #[test]
    fn fba_bound_holds_for_any_sequence(
        steps in prop::collection::vec((-2e-3f64..2e-3, 0.0f64..50.0), 10..300),
        scale in 0.05f64..=1.0,
    ) {
        let cfg = FbaConfig::new(device(), period()).with_damping_scale(scale).unwrap();
        let mut fba = Fba::new(cfg);
        let mut x = 0.0;
        let mut run = Vec::new();
        for (dx, f_e) in steps {
            x += dx;
            let force = fba.step(&Sample::new(x, f_e));
            run.push(Step { x, v: 0.0, env_force: if x > 0.0 { f_e } else { 0.0 }, force });
        }
        check_fba_bound(&run, scale);
    }
}

// ---------------------------------------------------------------- TDPA

/// Checks the held-force property: after a step where the PC could act unconstrained
/// (or did not need to), `E(n) ≥ −|F(n−1)|·|Δx(n) − v(n−1)T|`.
fn check_held_force_deficit(run: &[Step], cap: f64) -> usize {
    let e = held_energy(run);
    let mut checked = 0;
    for n in 1..run.len() {
        let (p, s) = (run[n - 1], run[n]);
        let in_contact = p.x > 0.0 && p.env_force > 0.0;
        let predicted = e[n - 1] + p.env_force * p.v * T;
        let alpha = if p.v.abs() > 0.0 {
            (p.force - p.env_force) / p.v
        } else {
            0.0
        };
        let unconstrained = predicted >= 0.0 || (p.force > 0.0 && alpha < cap * (1.0 - 1e-9) && p.v.abs() >= 1e-6);
        if in_contact && unconstrained {
            let tolerance = p.force.abs() * (s.x - p.x - p.v * T).abs() + 1e-12;
            assert!(e[n] >= -tolerance, "E({n}) = {} below −{tolerance}", e[n]);
            checked += 1;
        }
    }
    checked
}

#[test]
fn tdpa_keeps_the_stiff_wall_bounded_and_settles_at_equilibrium() {
    let cap = held_damper_limit(device(), period());
    assert!((cap - M / T).abs() < 1e-12);
    let mut tdpa = Tdpa::with_device(device(), period());
    assert_eq!(tdpa.name(), "tdpa");
    let run = press(&mut tdpa, 4.0, 0.0);
    let checked = check_held_force_deficit(&run, cap);
    assert!(checked > 1000, "only {checked} steps checked");
    let (early, _, _) = span(&run, 0.0, 0.2);
    let (late, lo, hi) = span(&run, 3.5, 4.0);
    assert!(late < 0.2 * early, "early {early} late {late}");
    let x_eq = F_HAND / K_WALL;
    assert!(
        (0.5 * (lo + hi) - x_eq).abs() < 0.1 * x_eq,
        "centre {} vs {x_eq}",
        0.5 * (lo + hi)
    );
    // The same contact under pass-through delivers > 10 mJ to the operator; here the deficit
    // of the held-force energy stays at the level of one-step prediction errors.
    let worst = held_energy(&run).into_iter().fold(f64::INFINITY, f64::min);
    assert!(worst > -1e-4, "worst deficit {worst} J");
}

#[test]
fn tdpa_variants_also_bound_the_wall() {
    for cfg in [
        TdpaConfig::new(device(), period()).with_reference(EnergyReference::EnvironmentStorage),
        TdpaConfig::new(device(), period()).with_window(100).unwrap(),
    ] {
        let run = press(&mut Tdpa::new(cfg), 4.0, 0.0);
        let (late, lo, hi) = span(&run, 3.5, 4.0);
        let x_eq = F_HAND / K_WALL;
        assert!(
            late < 0.1 * x_eq && (0.5 * (lo + hi) - x_eq).abs() < 0.05 * x_eq,
            "{cfg:?}: [{lo}, {hi}]"
        );
    }
}

#[test]
fn collocated_observer_with_exact_velocity_misses_the_hold() {
    // The textbook pairing F(n)·v(n)·T sees a held spring as (nearly) lossless, so the PC
    // stays idle and the wall behaves as pass-through does (documented in BASELINES.md).
    let cfg = TdpaConfig::new(device(), period()).with_pairing(EnergyPairing::Collocated);
    let run = press(&mut Tdpa::new(cfg), 4.0, 0.0);
    let (_, lo, _) = span(&run, 3.5, 4.0);
    assert!(lo < -0.01, "bounces {lo} m off the wall");
}

#[test]
fn collocated_observer_reads_a_held_spring_cycle_as_dissipative() {
    // Spring k, backward-difference velocity: Σ k x(n)(x(n) − x(n−1)) = ½k x_N² + ½k ΣΔx²
    // − ½k x_0² (upper Riemann sum). On a closed cycle x_N = x_0 the observer ends at +½k ΣΔx²
    // although the hold generated ½k ΣΔx²; the PC never acts.
    let k = 2000.0;
    let cfg = TdpaConfig::new(device(), period()).with_pairing(EnergyPairing::Collocated);
    let mut tdpa = Tdpa::new(cfg);
    // x(n) = x_c − A cos(2πn/N) starts at its lowest point, so x(n) ≥ x(0) and every
    // partial sum ½k(x_n² − x_0²) + ½kΣΔx² is ≥ 0.
    let path: Vec<f64> = (0..=200)
        .map(|i| 1e-3 - 5e-4 * (std::f64::consts::TAU * f64::from(i) / 200.0).cos())
        .collect();
    let mut sum_dx2 = 0.0;
    let mut first_e = 0.0;
    for (i, &x) in path.iter().enumerate() {
        let v = if i == 0 { 0.0 } else { (x - path[i - 1]) / T };
        if i > 0 {
            sum_dx2 += (x - path[i - 1]).powi(2);
        }
        let f = tdpa.step(&Sample::new(x, k * x).with_velocity(v));
        assert_eq!(f, k * x, "PC acted at step {i}");
        if i == 0 {
            first_e = tdpa.observed_energy_j();
        }
    }
    assert_eq!(first_e, 0.0);
    let expected = 0.5 * k * sum_dx2; // x_N = x_0
    assert!(
        (tdpa.observed_energy_j() - expected).abs() < 1e-9 * expected.max(1e-12),
        "{} vs {expected}",
        tdpa.observed_energy_j()
    );
    // The held-force observer on the same cycle sees the generation and the PC acts.
    let mut held = Tdpa::with_device(device(), period());
    let mut acted = false;
    for (i, &x) in path.iter().enumerate() {
        let v = if i == 0 { 0.0 } else { (x - path[i - 1]) / T };
        held.step(&Sample::new(x, k * x).with_velocity(v));
        acted |= held.damping_ns_per_m() > 0.0;
    }
    assert!(acted);
}

#[test]
fn reference_following_adds_about_half_kt_of_damping() {
    // Prescribed motion x = x_c + A sin ωt inside a spring k: the trapezoid reference makes the
    // PC cancel the hold's negative damping kT/2 (eq 6), acting at most steps by small amounts.
    let k = 3000.0;
    let cfg = TdpaConfig::new(device(), period()).with_reference(EnergyReference::EnvironmentStorage);
    let mut tdpa = Tdpa::new(cfg);
    let omega = std::f64::consts::TAU * 5.0;
    let (mut sum_alpha, mut count, mut acting) = (0.0, 0, 0);
    for i in 0..1000 {
        let t = f64::from(i) * T;
        let x = 2e-3 + 1e-3 * (omega * t).sin();
        let v = 1e-3 * omega * (omega * t).cos();
        tdpa.step(&Sample::new(x, k * x).with_velocity(v));
        if i >= 500 {
            sum_alpha += tdpa.damping_ns_per_m();
            count += 1;
            if tdpa.damping_ns_per_m() > 0.0 {
                acting += 1;
            }
        }
    }
    let mean = sum_alpha / f64::from(count);
    assert!(
        (mean - k * T / 2.0).abs() < 0.25 * k * T / 2.0,
        "mean α {mean} vs kT/2 = {}",
        k * T / 2.0
    );
    assert!(acting > count / 2, "acting at {acting} of {count} steps");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Collocated PO/PC on active sequences (the force is larger moving out than moving in):
    /// the observed energy, recomputed from the commanded forces, never goes below zero
    /// beyond rounding after a step where the PC was free to act, although the uncorrected
    /// observer would.
    #[test]
    fn collocated_energy_never_below_zero_on_active_sequences(
        pairs in prop::collection::vec((0.02f64..0.5, 1.0f64..20.0, 0.5f64..20.0), 10..100),
    ) {
        let cfg = TdpaConfig::new(device(), period())
            .with_pairing(EnergyPairing::Collocated)
            .with_max_damping(f64::INFINITY)
            .unwrap();
        let mut tdpa = Tdpa::new(cfg);
        let (mut e, mut raw) = (0.0, 0.0f64);
        let mut raw_min = 0.0f64;
        let samples = pairs.into_iter().flat_map(|(speed, f_in, extra)| [(speed, f_in), (-speed, f_in + extra)]);
        for (i, (v, f_e)) in samples.enumerate() {
            // In, then out at the same speed with a larger force: active hysteresis.
            let f = tdpa.step(&Sample::new(0.01, f_e).with_velocity(v));
            raw += f_e * v * T;
            raw_min = raw_min.min(raw);
            e += f * v * T;
            prop_assert!((e - tdpa.observed_energy_j()).abs() <= 1e-12 * (1.0 + e.abs()));
            let clamped = f == 0.0;
            if !clamped {
                prop_assert!(e >= -1e-12 * (1.0 + raw.abs()), "E = {} at step {}", e, i);
            }
        }
        // Without the PC every in/out pair loses extra·speed·T: the sequence is active.
        prop_assert!(raw_min < 0.0);
    }
}

#[test]
fn fba_transmits_soft_initial_contact_and_bounds_deeper_hunt_crossley() {
    // Paper Fig. 15: "force bounding does not occur at the initial contact … occurs when the
    // insertion depth increases". With E ≈ ∫k_e x^1.5 dx = k_e x^2.5/2.5 (quasi-static press),
    // F_e = k_e x^1.5 exceeds (B3) once √x > 1.6·β·b_d/(T·k_e): x* = 3.495 mm for β = ½.
    use haptic_iss_core::HuntCrossley;
    let hc = HuntCrossley::PAPER;
    let (k_e, _, _) = hc.parameters();
    let mut fba = Fba::new(FbaConfig::paper(device(), period()));
    let x_star = (1.6 * 0.5 * B / (T * k_e)).powi(2);
    let mut d = ExactDevice { x: -1e-4, v: 0.0 };
    let mut first_bounded = None;
    for i in 0..3000 {
        let t = f64::from(i) * T;
        let env_force = hc.force_n(d.x, d.v);
        let force = fba.step(&Sample::new(d.x, env_force).with_velocity(d.v));
        let bounded = fba.diagnostics().active_limit == haptic_iss_core::ActiveLimit::Passivity;
        if bounded && first_bounded.is_none() {
            first_bounded = Some(d.x);
        }
        d.advance(10.0 * (t / 6.0).min(1.0) - force, T); // hand force ramps to 10 N over 6 s
    }
    let x1 = first_bounded.unwrap();
    assert!(
        (x1 - x_star).abs() < 0.05 * x_star,
        "bounding from {x1} m, expected {x_star} m"
    );
}

#[test]
fn tdpa_with_a_backward_difference_velocity_still_settles() {
    // A device estimates velocity by backward difference: the PC's one-step prediction is
    // then lagged, yet the held-force observer still bounds the wall; the collocated one
    // stays blind to the hold (upper Riemann sum, BASELINES.md).
    let cap = held_damper_limit(device(), period());
    let run = press_with(&mut Tdpa::with_device(device(), period()), 8.0, 0.0, true);
    assert!(check_held_force_deficit(&run, cap) > 2000);
    let (_, lo, hi) = span(&run, 7.0, 8.0);
    let x_eq = F_HAND / K_WALL;
    assert!(lo > 0.85 * x_eq && hi < 1.15 * x_eq, "[{lo}, {hi}] vs {x_eq}");
    let cfg = TdpaConfig::new(device(), period()).with_pairing(EnergyPairing::Collocated);
    let blind = press_with(&mut Tdpa::new(cfg), 4.0, 0.0, true);
    assert!(span(&blind, 3.5, 4.0).1 < -0.01);
}
