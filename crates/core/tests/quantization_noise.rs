//! The velocity that encoder quantisation drives in the sampled loop, against an
//! independent impulse response of the loop written out here (exact ZOH device,
//! rendered force `k·(x + e)`, the FOH-inverse compensator as a difference equation),
//! and C4's noise-aware cap.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss_core::sampled::{LadderOptions, SampledLoop, StiffnessLadder};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};

/// `√Σ v(n)²` of the velocity's response to a unit measurement error at n = 0, with
/// `C(z) = (z − z₀)/(c₁z + c₀)` on the force when `comp` is given.
fn impulse_velocity_norm(m: f64, b: f64, t: f64, k: f64, comp: Option<(f64, f64, f64)>, delay: usize) -> f64 {
    let a = b / m;
    let e = (-a * t).exp();
    let (phi, gv) = ((1.0 - e) / a, (1.0 - e) / b);
    let gx = (t - phi) / b;
    let (mut x, mut v) = (0.0, 0.0);
    let (mut f_prev, mut u_prev) = (0.0, 0.0);
    let mut line = vec![0.0; delay];
    let mut sum = 0.0;
    for n in 0..400_000 {
        let meas = x + if n == 0 { 1.0 } else { 0.0 };
        let f = k * meas;
        // c₁·u(n) + c₀·u(n−1) = f(n) − z₀·f(n−1)
        let uc = match comp {
            Some((z0, c1, c0)) => (f - z0 * f_prev - c0 * u_prev) / c1,
            None => f,
        };
        f_prev = f;
        u_prev = uc;
        line.push(uc);
        let u = line.remove(0);
        let (xn, vn) = (x + phi * v - gx * u, e * v - gv * u);
        x = xn;
        v = vn;
        sum += v * v;
    }
    sum.sqrt()
}

#[test]
fn quantization_velocity_matches_an_independent_impulse_response() {
    let e2 = (-2.0f64).exp();
    let foh = Some((e2, 0.5 * (1.0 + e2), 0.5 * (1.0 - 3.0 * e2)));
    let q = 1e-5;
    for (device, t) in [
        (DeviceParams::OMEGA7, 0.002),
        (DeviceParams::new(0.8, 3.0, 0.0).unwrap(), 0.001),
    ] {
        let (m, b) = (device.mass_kg(), device.damping_ns_per_m());
        let period = SamplingPeriod::new(t).unwrap();
        for (comp, coeffs, delay, fractions) in [
            (None, None, 0, [0.2, 0.6, 0.9]),
            (Some(Compensator::exact_foh_inverse()), foh, 0, [0.2, 0.6, 0.9]),
            (None, None, 1, [0.3, 0.7, 0.9]),
        ] {
            let lp = SampledLoop::new(device, period, comp, delay).unwrap();
            let limit = lp.static_limit_n_per_m().unwrap();
            for f in fractions {
                let k = f * limit;
                let got = lp.quantization_velocity_rms_m_per_s(k, q).unwrap();
                let want = q / 12f64.sqrt() * impulse_velocity_norm(m, b, t, k, coeffs, delay);
                assert!((got - want).abs() <= 1e-3 * want, "k = {k}: {got} vs {want}");
            }
            assert!(lp.quantization_velocity_rms_m_per_s(1.01 * limit, q).is_none());
        }
    }
}

#[test]
fn the_noise_grows_towards_the_limit_and_the_compensator_amplifies_it() {
    let (d, t) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let plain = SampledLoop::new(d, t, None, 0).unwrap();
    let foh = SampledLoop::new(d, t, Some(Compensator::exact_foh_inverse()), 0).unwrap();
    let v = |lp: &SampledLoop, k: f64| lp.quantization_velocity_rms_m_per_s(k, 1e-5).unwrap();
    assert!(v(&plain, 200.0) < v(&plain, 400.0) && v(&plain, 400.0) < v(&plain, 700.0));
    // The force noise is k·e: at 90 % of its own limit the FOH loop, stable to ~30 times
    // the stiffness, carries far more of it than the plain loop at 90 % of its limit.
    let near = |lp: &SampledLoop| v(lp, 0.9 * lp.static_limit_n_per_m().unwrap());
    assert!(near(&foh) > 10.0 * near(&plain), "{} vs {}", near(&foh), near(&plain));
    assert!(v(&foh, 20_000.0) > 4.0 * v(&foh, 10_000.0));
}

#[test]
fn c4_caps_where_quantization_noise_reaches_its_limit() {
    let (d, t) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let foh = Some(Compensator::exact_foh_inverse());
    // The device model exact (no tolerance), so that the nominal loop alone sets the cap.
    let exact = LadderOptions {
        model_tolerance: 0.0,
        ..LadderOptions::default()
    };
    let noisy = LadderOptions {
        encoder_resolution_m: 1e-5,
        ..exact
    };
    let free = StiffnessLadder::build(d, t, foh, 0, exact).unwrap();
    let capped = StiffnessLadder::build(d, t, foh, 0, noisy).unwrap();
    let lp = SampledLoop::new(d, t, foh, 0).unwrap();
    let limit = noisy.quantization_velocity_rms_max_m_per_s;
    assert!(
        capped.cap_n_per_m() < 0.7 * free.cap_n_per_m(),
        "{}",
        capped.cap_n_per_m()
    );
    let at_cap = lp
        .quantization_velocity_rms_m_per_s(capped.cap_n_per_m(), 1e-5)
        .unwrap();
    assert!(at_cap <= limit && at_cap > 0.999 * limit, "{at_cap}");
    // Without compensator the Omega.7's noise stays below the limit up to the usual cap.
    let plain_free = StiffnessLadder::build(d, t, None, 0, exact).unwrap();
    let plain_capped = StiffnessLadder::build(d, t, None, 0, noisy).unwrap();
    assert_eq!(plain_capped.cap_n_per_m(), plain_free.cap_n_per_m());
    // A coarse encoder leaves nothing to render: refused, naming the resolution.
    let coarse = LadderOptions {
        encoder_resolution_m: 1e-1,
        ..LadderOptions::default()
    };
    let e = StiffnessLadder::build(d, t, foh, 0, coarse).unwrap_err();
    assert_eq!(e.field, "encoder_resolution_m");
}
