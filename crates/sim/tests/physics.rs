//! Physical truths of the simulator, checked against independent closed forms.
#![allow(clippy::disallowed_methods)] // references from the platform libm, independent of the simulator's
use approx::assert_relative_eq;
use haptic_iss_core::controllers::PassThrough;
use haptic_iss_core::{DeviceParams, LinearWall, SamplingPeriod};
use haptic_iss_sim::metrics::{Verdict, VerdictConfig};
use haptic_iss_sim::operator::{Hand, Intent, Operator, Profile};
use haptic_iss_sim::plant::{ExactPropagator, Forcing, NonlinearForcing, Plant, Rk4, State};
use haptic_iss_sim::run::{simulate, LoopConfig, Setup};
use nalgebra::{Matrix2, Matrix4};

const T: f64 = 0.002;

fn at(x: f64, v: f64) -> State {
    State {
        position_m: x,
        velocity_m_per_s: v,
    }
}

fn force(f0: f64, f1: f64) -> Forcing {
    Forcing {
        f0_n: f0,
        f1_n_per_s: f1,
    }
}

#[test]
fn mass_damper_under_constant_force_matches_hand_solution() {
    // m v' = F − b v ⇒ v(t) = F/b (1 − e^{−bt/m}), x(t) = F/b (t − m/b (1 − e^{−bt/m})).
    let (m, b, f) = (0.285, 0.739, 1.5);
    let plant = Plant {
        mass_kg: m,
        damping_ns_per_m: b,
        spring_n_per_m: 0.0,
        coulomb_n: 0.0,
    };
    let mut p = ExactPropagator::new(plant, T);
    let mut s = at(0.0, 0.0);
    for _ in 0..500 {
        s = p.step(s, force(f, 0.0), T);
    }
    let t = 500.0 * T;
    let e = (-b * t / m).exp();
    assert_relative_eq!(s.velocity_m_per_s, f / b * (1.0 - e), max_relative = 1e-11);
    assert_relative_eq!(s.position_m, f / b * (t - m / b * (1.0 - e)), max_relative = 1e-11);
}

#[test]
fn coulomb_friction_sticks_below_breakaway_and_slides_above() {
    let (m, b, fc) = (0.285, 0.739, 0.243);
    let plant = Plant {
        mass_kg: m,
        damping_ns_per_m: b,
        spring_n_per_m: 0.0,
        coulomb_n: fc,
    };
    let mut p = ExactPropagator::new(plant, T);
    // 0.2 N < f_c: stays exactly at rest.
    assert_eq!(p.step(at(0.0, 0.0), force(0.2, 0.0), T), at(0.0, 0.0));
    // A force ramp of 1 N/s breaks away at t = f_c/(1 N/s) = 0.243 s; before that no motion.
    let mut s = at(0.0, 0.0);
    let mut t = 0.0;
    while t + T <= 0.2429 {
        s = p.step(s, force(t, 1.0), T);
        t += T;
    }
    assert_eq!(s.position_m, 0.0);
    // Sliding from rest under 1 N: m v' = (1 − f_c) − b v.
    let mut s = at(0.0, 0.0);
    for _ in 0..100 {
        s = p.step(s, force(1.0, 0.0), T);
    }
    let v = (1.0 - fc) / b * (1.0 - (-b * 100.0 * T / m).exp());
    assert_relative_eq!(s.velocity_m_per_s, v, max_relative = 1e-11);
    // Coasting from 0.1 m/s with no force: m v' = −f_c − b v stops at
    // x* = (m/b)·v0 − (m/b)(f_c/b)·ln(1 + b v0/f_c), and stays there.
    let v0 = 0.1;
    let mut s = at(0.0, v0);
    for _ in 0..500 {
        s = p.step(s, Forcing::default(), T);
    }
    assert_eq!(s.velocity_m_per_s, 0.0);
    let x_stop = m / b * v0 - m / b * fc / b * (1.0 + b * v0 / fc).ln();
    assert_relative_eq!(s.position_m, x_stop, max_relative = 1e-10);
}

#[test]
fn exact_and_fine_rk4_agree_with_hand_spring_friction_and_reversals() {
    // Hand spring to an intent oscillating around the device: many stick–slip events.
    let plant = Plant {
        mass_kg: 0.385,
        damping_ns_per_m: 1.2,
        spring_n_per_m: 400.0,
        coulomb_n: 0.243,
    };
    let mut exact = ExactPropagator::new(plant, T);
    let rk4 = Rk4::new(plant, 64);
    let (mut a, mut b) = (at(0.0, 0.0), at(0.0, 0.0));
    let mut worst: f64 = 0.0;
    let xi = |t: f64| 0.004 * (2.0 * std::f64::consts::PI * 1.5 * t).sin();
    for n in 0..2000 {
        let t = n as f64 * T;
        let rate = (xi(t + T) - xi(t)) / T;
        let f = force(400.0 * xi(t) + 0.5 * rate - 0.3, 400.0 * rate);
        a = exact.step(a, f, T);
        b = rk4.step(
            b,
            &NonlinearForcing {
                affine: f,
                ..Default::default()
            },
            T,
        );
        worst = worst.max((a.position_m - b.position_m).abs());
    }
    assert!(
        exact.events.zero_crossings > 5,
        "the case must exercise friction events"
    );
    assert!(exact.events.sticks > 5, "the case must exercise sticking");
    assert!(worst < 1e-9, "worst position difference {worst:e} m");
}

#[test]
fn without_damping_or_control_energy_is_conserved() {
    // Undamped, frictionless mass on the hand spring, intent fixed at 0.
    let (m, k) = (0.385, 400.0);
    let plant = Plant {
        mass_kg: m,
        damping_ns_per_m: 0.0,
        spring_n_per_m: k,
        coulomb_n: 0.0,
    };
    let mut p = ExactPropagator::new(plant, T);
    let mut s = at(-0.01, 0.3);
    let e0 = 0.5 * m * 0.3f64.powi(2) + 0.5 * k * 0.01f64.powi(2);
    for _ in 0..100_000 {
        s = p.step(s, Forcing::default(), T);
    }
    let e = 0.5 * m * s.velocity_m_per_s.powi(2) + 0.5 * k * s.position_m.powi(2);
    assert_relative_eq!(e, e0, max_relative = 1e-9);
    // Through the whole loop: no device damping, undamped hand, the wall never touched.
    let device = DeviceParams::new(0.285, 1.0, 0.0).unwrap();
    let setup = Setup {
        device,
        device_damping_override_ns_per_m: Some(0.0),
        operator: Operator::Hand(Hand {
            mass_kg: 0.1,
            damping_ns_per_m: 0.0,
            stiffness_n_per_m: k,
            cubic_n_per_m3: 0.0,
            intent: Intent::Trajectory(Profile::new(vec![(0.0, -0.05)])),
        }),
        environment: LinearWall::new(1000.0, 0.0).unwrap(),
        initial: at(-0.06, 0.3),
        loop_config: LoopConfig::ideal(SamplingPeriod::PAPER, 20.0),
        verdict: VerdictConfig::for_window(0.0, 20.0),
    };
    let out = simulate(&setup, &mut PassThrough::new(), false);
    let energy = |s: State| 0.5 * m * s.velocity_m_per_s.powi(2) + 0.5 * k * (s.position_m + 0.05).powi(2);
    assert_relative_eq!(energy(out.final_state), energy(setup.initial), max_relative = 1e-9);
    assert_eq!(out.metrics.contact_samples, 0);
}

/// Growth rate ln|λ|/T of the sampled loop device + ZOH + pass-through spring, from the
/// eigenvalues of the discretised closed loop (independent of the simulator).
fn sampled_loop_growth_rate(m: f64, b: f64, k: f64) -> f64 {
    // ZOH discretisation by the augmented matrix exponential exp([[A, B], [0, 0]]·T).
    let mut aug = Matrix4::<f64>::zeros();
    aug[(0, 1)] = 1.0;
    aug[(1, 1)] = -b / m;
    aug[(1, 2)] = -1.0 / m; // input: the wall force, pushing out
    let e = (aug * T).exp();
    let phi = Matrix2::new(e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]);
    let gamma = nalgebra::Vector2::new(e[(0, 2)], e[(1, 2)]);
    // u(n) = F(n) = k x(n) (Γ carries the −1/m of a force pushing out): closed loop Φ + Γ·k·[1 0];
    // the constant operator force only shifts the equilibrium.
    let closed = phi + gamma * nalgebra::RowVector2::new(k, 0.0);
    closed
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm().ln() / T)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn pass_through_run(k: f64) -> haptic_iss_sim::Metrics {
    let device = DeviceParams::new(0.285, 0.739, 0.0).unwrap();
    let f = 2.0;
    let setup = Setup {
        device,
        device_damping_override_ns_per_m: None,
        operator: Operator::Force(Profile::new(vec![(0.0, f)])),
        environment: LinearWall::new(k, 0.0).unwrap(),
        initial: at(f / k, 0.01),
        loop_config: LoopConfig::ideal(SamplingPeriod::PAPER, 8.0),
        verdict: VerdictConfig::for_window(0.0, 8.0),
    };
    simulate(&setup, &mut PassThrough::new(), false).metrics
}

#[test]
fn pass_through_is_stable_below_and_unstable_above_the_sampled_spring_limit() {
    let (m, b) = (0.285, 0.739);
    let limit = 2.0 * b / T;
    for (factor, want) in [(0.8, Verdict::Stable), (1.2, Verdict::Unstable)] {
        let k = factor * limit;
        let metrics = pass_through_run(k);
        assert_eq!(metrics.verdict, want, "k = {k}: {metrics:?}");
        let expected = sampled_loop_growth_rate(m, b, k);
        let measured = metrics.growth_rate_per_s.unwrap();
        assert!(
            (measured - expected).abs() <= 0.1 * expected.abs(),
            "k = {k}: measured σ = {measured}, eigenvalue σ = {expected}"
        );
        assert_eq!(expected.signum(), if want == Verdict::Stable { -1.0 } else { 1.0 });
    }
}

#[test]
fn one_sample_delay_matches_the_delayed_loop_eigenvalue() {
    // F(n) = k·x(n−1): state [x, v, F_prev]; the delayed loop is unstable well below 2b/T.
    let (m, b) = (0.285, 0.739);
    let k = 200.0;
    let mut aug = Matrix4::<f64>::zeros();
    aug[(0, 1)] = 1.0;
    aug[(1, 1)] = -b / m;
    aug[(1, 2)] = -1.0 / m;
    let e = (aug * T).exp();
    // [x, v, u](n+1) with u(n+1) = k x(n): held force over [n, n+1) is u(n).
    let closed = nalgebra::Matrix3::new(
        e[(0, 0)],
        e[(0, 1)],
        e[(0, 2)],
        e[(1, 0)],
        e[(1, 1)],
        e[(1, 2)],
        k,
        0.0,
        0.0,
    );
    let expected = closed
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm().ln() / T)
        .fold(f64::NEG_INFINITY, f64::max);
    let device = DeviceParams::new(m, b, 0.0).unwrap();
    let f = 2.0;
    let mut loop_config = LoopConfig::ideal(SamplingPeriod::PAPER, 8.0);
    loop_config.compute_delay_samples = 1;
    let setup = Setup {
        device,
        device_damping_override_ns_per_m: None,
        operator: Operator::Force(Profile::new(vec![(0.0, f)])),
        environment: LinearWall::new(k, 0.0).unwrap(),
        initial: at(f / k, 0.01),
        loop_config,
        verdict: VerdictConfig::for_window(0.0, 8.0),
    };
    let metrics = simulate(&setup, &mut PassThrough::new(), false).metrics;
    let measured = metrics.growth_rate_per_s.unwrap();
    assert!(
        (measured - expected).abs() <= 0.1 * expected.abs(),
        "measured σ = {measured}, eigenvalue σ = {expected}"
    );
}

/// A run stops at the first state outside the 1 m box or not finite, and the metrics
/// keep only the samples before it: finite sums, the verdict `diverged`. A start outside
/// the box (or not finite) is one sample, diverged, with nothing accumulated.
#[test]
fn a_run_stops_where_the_state_leaves_the_box_and_counts_nothing_after() {
    // No operator force and no damping: a device thrown out of the wall drifts on.
    let run = |initial: State, k: f64| {
        let setup = Setup {
            device: DeviceParams::new(0.285, 0.739, 0.0).unwrap(),
            device_damping_override_ns_per_m: Some(0.0),
            operator: Operator::Force(Profile::new(vec![(0.0, 0.0)])),
            environment: LinearWall::new(k, 0.0).unwrap(),
            initial,
            loop_config: LoopConfig::ideal(SamplingPeriod::PAPER, 8.0),
            verdict: VerdictConfig::for_window(0.0, 8.0),
        };
        simulate(&setup, &mut PassThrough::new(), false)
    };
    // Undamped, the hold's energy gain throws the device out of a stiff wall, and it
    // drifts out of the box within the run.
    let out = run(at(0.001, 0.01), 1e5);
    let m = &out.metrics;
    assert_eq!(m.verdict, Verdict::Diverged, "{m:?}");
    assert!(m.samples > 1 && m.samples < 4000, "stopped early: {m:?}");
    assert!(out.final_state.position_m.abs() > 1.0 || !out.final_state.position_m.is_finite());
    assert!(m.max_penetration_m <= 1.0, "{m:?}");
    for v in [
        m.force_rmse_n,
        m.stored_energy_j,
        m.operator_work_j,
        m.max_applied_force_n,
    ] {
        assert!(v.is_finite(), "{m:?}");
    }
    for start in [at(2.0, 0.0), at(-1.5, 0.0), at(f64::NAN, 0.0), at(0.001, f64::INFINITY)] {
        let m = run(start, 1000.0).metrics;
        assert_eq!((m.verdict, m.samples), (Verdict::Diverged, 1), "{start:?}: {m:?}");
        assert_eq!(
            (m.max_penetration_m, m.stored_energy_j, m.contact_samples),
            (0.0, 0.0, 0),
            "{start:?}"
        );
    }
    // A start just outside whose next state is inside: the run goes on (to leave the box
    // on the other side), still diverged, and the first sample is not accumulated.
    let m = run(at(1.0001, -10.0), 1000.0).metrics;
    assert_eq!(m.verdict, Verdict::Diverged, "{m:?}");
    assert!(m.samples > 1 && m.max_penetration_m < 1.0, "{m:?}");
}
