//! Z-width against closed forms, Colgate's bound and independent time-domain simulation.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use approx::assert_relative_eq;
use haptic_iss_analysis::zwidth::{boundary, passthrough_closed_form_n_per_m};
use haptic_iss_analysis::{max_stable_stiffness_n_per_m, spectral_radius, ZwidthLoop};
use haptic_iss_core::compensator::CompensatorState;
use haptic_iss_core::{Compensator, DeviceParams, IssModel, SamplingPeriod};

fn period(t: f64) -> SamplingPeriod {
    SamplingPeriod::new(t).unwrap()
}

/// Pass-through at b = 0: the exact boundary is the Jury closed form
/// `b_d(1 − E)/(τ(1 − E) − TE) = (2b_d/T)(1 + T/(6τ) + O(T²))`, τ = m_d/b_d.
/// Colgate's `2b_d/T` drops the `T/(6τ)` term (it neglects the motion of the
/// mass during one sample), so the two agree to `T/(6τ)`: 0.086 % for the
/// Omega.7 at 2 ms, and the gap shrinks linearly with T.
#[test]
fn passthrough_matches_colgate_for_small_t() {
    let d = DeviceParams::OMEGA7;
    let tau = d.mass_kg() / d.damping_ns_per_m();
    for t in [0.004, 0.002, 0.0005, 0.0001] {
        let p = period(t);
        let k = max_stable_stiffness_n_per_m(&d, p, &ZwidthLoop::PassThrough, 0.0, 0)
            .unwrap()
            .unwrap();
        assert_relative_eq!(k, passthrough_closed_form_n_per_m(&d, p), max_relative = 1e-9);
        let colgate = 2.0 * d.damping_ns_per_m() / t;
        let gap = k / colgate - 1.0;
        assert!(gap > 0.0, "exact bound above Colgate's: {k} vs {colgate}");
        assert_relative_eq!(gap, t / (6.0 * tau), max_relative = 0.02);
    }
    let k = max_stable_stiffness_n_per_m(&d, SamplingPeriod::PAPER, &ZwidthLoop::PassThrough, 0.0, 0)
        .unwrap()
        .unwrap();
    assert!((k - 739.0).abs() < 1.0, "{k}");
}

/// A device with a short time constant (T/τ = 0.2) so that the second-order terms matter.
fn fast_device() -> DeviceParams {
    DeviceParams::new(0.01, 1.0, 0.0).unwrap()
}

#[test]
fn passthrough_closed_form_far_from_small_t() {
    let d = fast_device();
    let p = period(0.002);
    let k = max_stable_stiffness_n_per_m(&d, p, &ZwidthLoop::PassThrough, 0.0, 0)
        .unwrap()
        .unwrap();
    // Hand value of the Jury bound: τ = 0.01, T/τ = 0.2.
    let e = (-0.2f64).exp();
    let want = 1.0 * (1.0 - e) / (0.01 * (1.0 - e) - 0.002 * e);
    assert_relative_eq!(k, want, max_relative = 1e-9);
}

/// Independent simulation of the sampled loop: exact mass–damper motion under a
/// held force (closed form), the controller as a difference equation, optional delay.
/// Returns max |x| over the last 10 % of `steps` divided by max |x| over the first 10 %.
fn simulate_growth(d: &DeviceParams, t: f64, steps: usize, delay: usize, mut law: impl FnMut(f64) -> f64) -> f64 {
    let (m, bd) = (d.mass_kg(), d.damping_ns_per_m());
    let tau = m / bd;
    let e = (-t / tau).exp();
    let (mut x, mut v) = (1e-3, 0.0);
    let mut queue = std::collections::VecDeque::from(vec![0.0; delay]);
    let window = steps / 10;
    let (mut first, mut last) = (0.0f64, 0.0f64);
    for n in 0..steps {
        let f = law(x);
        queue.push_back(f);
        let u = queue.pop_front().unwrap();
        // m v̇ = −b_d v − u over one period with u held.
        let v_inf = -u / bd;
        let x_next = x + v_inf * t + (v - v_inf) * tau * (1.0 - e);
        v = v_inf + (v - v_inf) * e;
        x = x_next;
        if n < window {
            first = first.max(x.abs());
        }
        if n >= steps - window {
            last = last.max(x.abs());
        }
    }
    last / first
}

#[test]
fn time_domain_confirms_passthrough_boundary_with_damping_and_delay() {
    let d = fast_device();
    let t = 0.002;
    for (b, delay) in [(0.0, 0), (0.3, 0), (0.0, 1), (0.2, 2)] {
        let k = max_stable_stiffness_n_per_m(&d, period(t), &ZwidthLoop::PassThrough, b, delay)
            .unwrap()
            .unwrap();
        for (factor, stable) in [(0.9, true), (1.1, false)] {
            let kk = factor * k;
            let mut prev = 1e-3;
            let growth = simulate_growth(&d, t, 20_000, delay, |x| {
                let f = kk * x + b * (x - prev) / t;
                prev = x;
                f
            });
            assert_eq!(
                growth < 1.0,
                stable,
                "b = {b}, delay = {delay}, k = {kk}: growth {growth}"
            );
        }
    }
}

#[test]
fn time_domain_confirms_compensated_boundary() {
    // C2's compensator stepped by core's own filter code, not by the analysis crate.
    let t = 0.002;
    for d in [fast_device(), DeviceParams::OMEGA7] {
        for c in [Compensator::exact_foh_inverse(), Compensator::paper_rounded()] {
            let k = max_stable_stiffness_n_per_m(&d, period(t), &ZwidthLoop::Compensated(c), 0.0, 0)
                .unwrap()
                .unwrap();
            for (factor, stable) in [(0.9, true), (1.1, false)] {
                let kk = factor * k;
                let mut s = CompensatorState::default();
                let growth = simulate_growth(&d, t, 20_000, 0, |x| c.step(&mut s, kk * x));
                assert_eq!(growth < 1.0, stable, "{d:?} {c:?} k = {kk}: growth {growth}");
            }
        }
    }
}

#[test]
fn virtual_coupling_series_spring() {
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    let k_pt = max_stable_stiffness_n_per_m(&d, p, &ZwidthLoop::PassThrough, 0.0, 0)
        .unwrap()
        .unwrap();
    // A passive coupling (k_vc < 2b_d/T, b_vc = 0) is stable for every wall stiffness.
    let passive = ZwidthLoop::VirtualCoupling {
        coupling_stiffness_n_per_m: 735.0,
        coupling_damping_ns_per_m: 0.0,
    };
    assert_eq!(max_stable_stiffness_n_per_m(&d, p, &passive, 0.0, 0).unwrap(), None);
    // A stiffer coupling: with b = b_vc = 0 the force law is the static series spring
    // k·k_vc/(k + k_vc), unstable once it exceeds k_pt: k_max = k_pt·k_vc/(k_vc − k_pt).
    let kvc = 1000.0;
    let stiff = ZwidthLoop::VirtualCoupling {
        coupling_stiffness_n_per_m: kvc,
        coupling_damping_ns_per_m: 0.0,
    };
    let k = max_stable_stiffness_n_per_m(&d, p, &stiff, 0.0, 0).unwrap().unwrap();
    assert_relative_eq!(k, k_pt * kvc / (kvc - k_pt), max_relative = 1e-8);
}

#[test]
fn iss_limits_are_conservative_for_passthrough() {
    // ISS (a sufficient condition, for time-varying k) must not allow more than the exact LTI boundary.
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    let iss = IssModel::uncompensated(d, p);
    let k = max_stable_stiffness_n_per_m(&d, p, &ZwidthLoop::PassThrough, 0.0, 0)
        .unwrap()
        .unwrap();
    assert!(iss.alpha_n_per_m().unwrap() < k);
    assert!(iss.condition2_limit_n_per_m().unwrap() < k);
}

#[test]
fn spectral_radius_is_one_at_zero_stiffness_and_rejects_bad_input() {
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    // Free device: the integrator pole z = 1 remains.
    let r = spectral_radius(&d, p, &ZwidthLoop::PassThrough, 0.0, 0.0, 0).unwrap();
    assert_relative_eq!(r, 1.0, epsilon = 1e-12);
    assert!(spectral_radius(&d, p, &ZwidthLoop::PassThrough, f64::NAN, 0.0, 0).is_err());
    assert!(max_stable_stiffness_n_per_m(&d, p, &ZwidthLoop::PassThrough, f64::INFINITY, 0).is_err());
    let bad = ZwidthLoop::VirtualCoupling {
        coupling_stiffness_n_per_m: -1.0,
        coupling_damping_ns_per_m: 0.0,
    };
    let e = spectral_radius(&d, p, &bad, 100.0, 0.0, 0).unwrap_err();
    assert!(e.to_string().contains("coupling_stiffness_n_per_m = -1"), "{e}");
}

#[test]
fn boundary_grows_with_wall_damping_for_passthrough() {
    // With backward-difference damping the loop gains damping b: to first order k < 2(b_d + b)/T.
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    let pts = boundary(&d, p, &ZwidthLoop::PassThrough, &[0.0, 0.1, 0.2], 0).unwrap();
    for w in pts.windows(2) {
        assert!(w[1].max_stiffness_n_per_m.unwrap() > w[0].max_stiffness_n_per_m.unwrap());
    }
    let k01 = pts[1].max_stiffness_n_per_m.unwrap();
    assert_relative_eq!(k01, 2.0 * (0.739 + 0.1) / 0.002, max_relative = 0.01);
}

/// The continuous-time equivalent of paper Fig 7(b): the device sees `k·H(s)`, so at the
/// stability boundary `m_d s² + b_d s + k·H(s) = 0` has a root `s = jω`:
/// `ω² = k·Re H(jω)/m_d` and `b_d = −k·Im H(jω)/ω`. The exact sampled-loop boundary
/// must satisfy this balance up to aliasing (small here).
#[test]
fn boundary_balances_device_damping_against_hold_lag() {
    use haptic_iss_analysis::freq::compensated_hold;
    use haptic_iss_analysis::poly::C64;
    use haptic_iss_analysis::DiscreteTf;
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    let t = p.seconds();
    let cases = [
        (ZwidthLoop::PassThrough, None),
        (
            ZwidthLoop::Compensated(Compensator::exact_foh_inverse()),
            Some(DiscreteTf::from_core_compensator(&Compensator::exact_foh_inverse(), t).unwrap()),
        ),
        (
            ZwidthLoop::Compensated(Compensator::paper_rounded()),
            Some(DiscreteTf::from_core_compensator(&Compensator::paper_rounded(), t).unwrap()),
        ),
    ];
    for (lp, c) in cases {
        let k = max_stable_stiffness_n_per_m(&d, p, &lp, 0.0, 0).unwrap().unwrap();
        let h = |w: f64| compensated_hold(C64::new(0.0, w), c.as_ref(), t);
        let mut w = (k / d.mass_kg()).sqrt();
        for _ in 0..50 {
            w = (k * h(w).re / d.mass_kg()).sqrt();
        }
        let b_equivalent = -k * h(w).im / w;
        assert_relative_eq!(b_equivalent, d.damping_ns_per_m(), max_relative = 0.01);
    }
}
