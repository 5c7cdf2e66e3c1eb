//! Discretizations against closed forms (paper Table 2).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use approx::assert_relative_eq;
use haptic_iss_analysis::poly::{self, C64};
use haptic_iss_analysis::{c2d, DiscreteTf, Method, TransferFunction};

fn assert_poly(got: &[f64], want: &[f64], tol: f64) {
    // Compare after trimming leading (exact) zeros.
    let g = poly::trim(got);
    let w = poly::trim(want);
    assert_eq!(g.len(), w.len(), "got {got:?}, want {want:?}");
    for (a, b) in g.iter().zip(&w) {
        assert!((a - b).abs() <= tol, "got {got:?}, want {want:?}");
    }
}

/// Table 2 at T = 2 ms, to the 5 printed decimals (the Done-when asks for 4).
#[test]
fn table2_at_2ms() {
    let t = 0.002;
    let g = TransferFunction::pade_sampler_hold(t).unwrap();
    let tol = 5e-6;
    let h = c2d(&g, t, Method::Zoh).unwrap();
    assert_poly(h.num(), &[0.86466], tol);
    assert_poly(h.den(), &[1.0, -0.13534], tol);
    let h = c2d(&g, t, Method::Foh).unwrap();
    assert_poly(h.num(), &[0.56767, 0.29700], tol);
    assert_poly(h.den(), &[1.0, -0.13534], tol);
    let h = c2d(&g, t, Method::Tustin { prewarp_hz: None }).unwrap();
    assert_poly(h.num(), &[0.5, 0.5], 1e-12);
    assert_poly(h.den(), &[1.0, 0.0], 1e-12);
    let h = c2d(&g, t, Method::Impulse).unwrap();
    assert_poly(h.num(), &[2.0, 0.0], 1e-12);
    assert_poly(h.den(), &[1.0, -0.13534], tol);
    let h = c2d(&g, t, Method::Matched).unwrap();
    assert_poly(h.num(), &[0.86466], tol);
    assert_poly(h.den(), &[1.0, -0.13534], tol);
}

/// First-order `a/(s + a)` for several `aT`: closed forms of every method.
#[test]
fn first_order_closed_forms_other_periods() {
    for (a, t) in [(3.0, 0.1), (50.0, 0.001), (2.0 / 0.0005, 0.0005), (0.2, 0.7)] {
        let g = TransferFunction::new(&[a], &[1.0, a]).unwrap();
        let e = (-a * t).exp();
        let tol = 1e-11;
        // ZOH: pole e^{−aT}, gain 1 − e^{−aT}.
        let h = c2d(&g, t, Method::Zoh).unwrap();
        assert_poly(h.num(), &[1.0 - e], tol);
        assert_poly(h.den(), &[1.0, -e], tol);
        // FOH by its definition H(z) = (z−1)²/(Tz)·Z{g/s²} = 1 − (z−1)(1−E)/(aT(z−E)):
        // numerator (1 − (1−E)/(aT))z + (E·... ) → [(aT − 1 + E)z + (1 − E − aTE)]/(aT).
        let h = c2d(&g, t, Method::Foh).unwrap();
        let at = a * t;
        assert_poly(h.num(), &[(at - 1.0 + e) / at, (1.0 - e - at * e) / at], tol);
        assert_poly(h.den(), &[1.0, -e], tol);
        // Tustin by substitution s = (2/T)(z−1)/(z+1): aT(z+1)/((2 + aT)z + (aT − 2)).
        let h = c2d(&g, t, Method::Tustin { prewarp_hz: None }).unwrap();
        let d0 = 2.0 + at;
        assert_poly(h.num(), &[at / d0, at / d0], tol);
        assert_poly(h.den(), &[1.0, (at - 2.0) / d0], tol);
        // Impulse: T·Σ a e^{−anT} z^{−n} = aT z/(z − E).
        let h = c2d(&g, t, Method::Impulse).unwrap();
        assert_poly(h.num(), &[at, 0.0], tol * at.max(1.0));
        assert_poly(h.den(), &[1.0, -e], tol);
        // Matched: K/(z − E) with K = 1 − E (no finite zeros).
        let h = c2d(&g, t, Method::Matched).unwrap();
        assert_poly(h.num(), &[1.0 - e], tol);
    }
}

/// Tustin with prewarp: the response equals G exactly at the prewarp frequency.
#[test]
fn tustin_prewarp_matches_at_the_prewarp_frequency() {
    let t = 0.002;
    let g = TransferFunction::new(&[1.0, 30.0], &[1.0, 8.0, 400.0]).unwrap();
    let f0 = 120.0;
    let h = c2d(&g, t, Method::Tustin { prewarp_hz: Some(f0) }).unwrap();
    let (gd, gc) = (h.freq_response(f0), g.freq_response(f0));
    assert_relative_eq!(gd.re, gc.re, epsilon = 1e-10);
    assert_relative_eq!(gd.im, gc.im, epsilon = 1e-10);
    // Without prewarp the same frequency is mapped to ω' = (2/T)tan(ωT/2), so it differs.
    let plain = c2d(&g, t, Method::Tustin { prewarp_hz: None }).unwrap();
    assert!((plain.freq_response(f0) - gc).norm() > 0.05 * gc.norm());
}

/// A second-order model: ZOH against the step-invariance definition, Tustin by
/// substitution at sample points, matched poles/zeros, impulse against samples.
#[test]
fn second_order_model() {
    // G(s) = (s + 2)/(s² + 3s + 2) · 3 = 3(s+2)/((s+1)(s+2)) — no: use distinct poles and a zero.
    // G(s) = 6(s + 4)/((s + 1)(s + 3)) = (6s + 24)/(s² + 4s + 3).
    let g = TransferFunction::new(&[6.0, 24.0], &[1.0, 4.0, 3.0]).unwrap();
    let t: f64 = 0.05;
    let (e1, e3): (f64, f64) = ((-t).exp(), (-3.0 * t).exp());
    // Partial fractions: G = 9/(s+1) − 3/(s+3). Step response y(t) = 8 − 9e^{−t} + e^{−3t}.
    // ZOH: H(z) = (1 − z⁻¹)Z{y(nT)} = 8 − 9(z−1)/(z−e1) + (z−1)/(z−e3), i.e.
    // num = 8(z−e1)(z−e3) − 9(z−1)(z−e3) + (z−1)(z−e1).
    let num_zoh = poly::add(
        &poly::add(
            &poly::scale(&poly::mul(&[1.0, -e1], &[1.0, -e3]), 8.0),
            &poly::scale(&poly::mul(&[1.0, -1.0], &[1.0, -e3]), -9.0),
        ),
        &poly::mul(&[1.0, -1.0], &[1.0, -e1]),
    );
    let h = c2d(&g, t, Method::Zoh).unwrap();
    assert_poly(h.num(), &num_zoh, 1e-12);
    assert_poly(h.den(), &poly::mul(&[1.0, -e1], &[1.0, -e3]), 1e-12);
    // Impulse: T·(9e1^n − 3e3^n) → T(9z/(z−e1) − 3z/(z−e3)).
    let h = c2d(&g, t, Method::Impulse).unwrap();
    let num_imp = poly::add(
        &poly::scale(&poly::mul(&[1.0, 0.0], &[1.0, -e3]), 9.0 * t),
        &poly::scale(&poly::mul(&[1.0, 0.0], &[1.0, -e1]), -3.0 * t),
    );
    assert_poly(h.num(), &num_imp, 1e-12);
    // Tustin: H(z) equals G((2/T)(z−1)/(z+1)) at arbitrary points z.
    let h = c2d(&g, t, Method::Tustin { prewarp_hz: None }).unwrap();
    for z in [C64::new(0.3, 0.4), C64::new(-2.0, 1.0), C64::new(1.5, -0.2)] {
        let s = (z - 1.0) / (z + 1.0) * (2.0 / t);
        let (a, b) = (h.eval(z), g.eval(s));
        assert_relative_eq!(a.re, b.re, max_relative = 1e-10);
        assert_relative_eq!(a.im, b.im, max_relative = 1e-10);
    }
    // FOH: ramp invariance, the response to the sampled ramp equals the continuous ramp response
    // r(t) = ∫y = 8t − 9(1 − e^{−t}) + (1 − e^{−3t})/3 at the samples.
    let h = c2d(&g, t, Method::Foh).unwrap();
    let ramp_resp = |x: f64| 8.0 * x - 9.0 * (1.0 - (-x).exp()) + (1.0 - (-3.0 * x).exp()) / 3.0;
    let sim = simulate(&h, &(0..40).map(|n| n as f64 * t).collect::<Vec<_>>());
    for (n, y) in sim.iter().enumerate() {
        assert_relative_eq!(*y, ramp_resp(n as f64 * t), epsilon = 1e-10);
    }
    // Matched: poles e^{−T}, e^{−3T}, zero e^{−4T}, DC gain G(0) = 8.
    let h = c2d(&g, t, Method::Matched).unwrap();
    let k = 8.0 * (1.0 - e1) * (1.0 - e3) / (1.0 - (-4.0 * t).exp());
    assert_poly(h.num(), &[k, -k * (-4.0 * t).exp()], 1e-12);
    assert_relative_eq!(h.dc_gain(), 8.0, max_relative = 1e-12);
}

/// Difference-equation simulation of a causal `H(z)` (den monic), zero initial state.
fn simulate(h: &DiscreteTf, input: &[f64]) -> Vec<f64> {
    let n = h.den().len() - 1;
    let num = poly::pad_to(h.num(), n + 1);
    let mut y = vec![0.0; input.len()];
    for k in 0..input.len() {
        let mut acc = 0.0;
        for (i, b) in num.iter().enumerate() {
            if k >= i {
                acc += b * input[k - i];
            }
        }
        for (i, a) in h.den().iter().enumerate().skip(1) {
            if k >= i {
                acc -= a * y[k - i];
            }
        }
        y[k] = acc;
    }
    y
}

#[test]
fn matched_with_an_integrator() {
    // G = 1/(s(s + 2)): low-frequency asymptote 1/(2s); mapped (z−1)/T keeps it: H ≈ T/(2(z−1)).
    let g = TransferFunction::new(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
    let t = 0.01;
    let h = c2d(&g, t, Method::Matched).unwrap();
    let z = C64::from_polar(1.0, 1e-5);
    let got = h.eval(z) * (z - 1.0);
    assert_relative_eq!(got.re, t / 2.0, max_relative = 1e-4);
}

/// The device model `1/(m s² + b s)` has its pole at `s = 0`, which c2d maps to a
/// `den(1)` of rounding size and random sign: the DC gain printed was ±10⁹–10¹¹
/// depending on the period. It is +∞ (an integrator) for every method and period that
/// keeps the pole at 1, and a zero numerator discretizes to 0 (it was refused as a
/// numerical failure, 0/0 in the coefficient check).
#[test]
fn a_pole_at_s_0_has_an_infinite_dc_gain_and_a_zero_numerator_gives_0() {
    let device = TransferFunction::new(&[1.0], &[0.285, 0.739, 0.0]).unwrap();
    for t in [1e-5, 1e-4, 5e-4, 2e-3, 1e-2] {
        for method in [Method::Zoh, Method::Foh, Method::Matched] {
            let h = c2d(&device, t, method).unwrap();
            assert_eq!(h.dc_gain(), f64::INFINITY, "{method:?} at T = {t}");
        }
    }
    // A pole near, not at, z = 1 keeps its finite gain: 1/(s + 1e-6) at 1 ms, H(1) = 1e6.
    let slow = TransferFunction::new(&[1.0], &[1.0, 1e-6]).unwrap();
    assert_relative_eq!(
        c2d(&slow, 1e-3, Method::Zoh).unwrap().dc_gain(),
        1e6,
        max_relative = 1e-6
    );
    // A zero numerator is 0 at DC, over a pole at s = 0 too (there 0/0 read as NaN).
    for den in [[1.0, 1.0], [1.0, 0.0]] {
        let zero = TransferFunction::new(&[0.0], &den).unwrap();
        for method in [
            Method::Zoh,
            Method::Foh,
            Method::Tustin { prewarp_hz: None },
            Method::Matched,
        ] {
            let h = c2d(&zero, 2e-3, method).unwrap();
            assert!(h.num().iter().all(|&c| c == 0.0), "{method:?}: {:?}", h.num());
            assert_eq!(h.dc_gain(), 0.0, "{method:?} over {den:?}");
        }
    }
}

#[test]
fn integrator_and_double_integrator_by_hand() {
    let t = 0.01;
    // 1/s: ZOH T/(z − 1); Tustin (T/2)(z + 1)/(z − 1); FOH (T/2)(z + 1)/(z − 1) too (ramp-exact).
    let g = TransferFunction::new(&[1.0], &[1.0, 0.0]).unwrap();
    let h = c2d(&g, t, Method::Zoh).unwrap();
    assert_poly(h.num(), &[t], 1e-15);
    assert_poly(h.den(), &[1.0, -1.0], 1e-14);
    // The pole at z = 1 (e^{0·T}, exact): an infinite DC gain, not NaN.
    assert_eq!(h.dc_gain(), f64::INFINITY);
    let h = c2d(&g, t, Method::Tustin { prewarp_hz: None }).unwrap();
    assert_poly(h.num(), &[t / 2.0, t / 2.0], 1e-15);
    let h = c2d(&g, t, Method::Foh).unwrap();
    assert_poly(h.num(), &[t / 2.0, t / 2.0], 1e-15);
    // 1/s²: ZOH T²/2·(z + 1)/(z − 1)².
    let g = TransferFunction::new(&[1.0], &[1.0, 0.0, 0.0]).unwrap();
    let h = c2d(&g, t, Method::Zoh).unwrap();
    assert_poly(h.num(), &[t * t / 2.0, t * t / 2.0], 1e-14);
    assert_poly(h.den(), &[1.0, -2.0, 1.0], 1e-12);
}

#[test]
fn sixth_order_keeps_dc_gain_and_maps_poles() {
    // (s² + 3s + 2)/((s + 1)…(s + 6)): DC gain 2/720; ZOH/FOH/Tustin/matched keep it, poles e^{−iT}.
    // H(1) is a ratio of two sums that cancel to ~T⁶ ≈ 1.6e-8 of their terms, so the
    // expanded-coefficient form (as scipy's ss2tf) keeps only ~8 digits of it.
    let den = [1.0, 21.0, 175.0, 735.0, 1624.0, 1764.0, 720.0];
    let g = TransferFunction::new(&[1.0, 3.0, 2.0], &den).unwrap();
    let t = 0.05;
    for m in [
        Method::Zoh,
        Method::Foh,
        Method::Tustin { prewarp_hz: None },
        Method::Matched,
    ] {
        let h = c2d(&g, t, m).unwrap();
        assert_relative_eq!(h.dc_gain(), 2.0 / 720.0, max_relative = 1e-6);
    }
    let h = c2d(&g, t, Method::Zoh).unwrap();
    let want = (1..=6).fold(vec![1.0], |p, i| poly::mul(&p, &[1.0, -(-(i as f64) * t).exp()]));
    assert_poly(h.den(), &want, 1e-10);
}

#[test]
fn matched_and_zoh_with_complex_poles() {
    // 101/(s² + 2s + 101): poles −1 ± 10j → z² − 2e^{−T}cos(10T)z + e^{−2T}, DC gain 1.
    let g = TransferFunction::new(&[101.0], &[1.0, 2.0, 101.0]).unwrap();
    let t: f64 = 0.02;
    let want_den = [1.0, -2.0 * (-t).exp() * (10.0 * t).cos(), (-2.0 * t).exp()];
    for m in [Method::Matched, Method::Zoh, Method::Impulse] {
        let h = c2d(&g, t, m).unwrap();
        assert_poly(h.den(), &want_den, 1e-12);
    }
    let h = c2d(&g, t, Method::Matched).unwrap();
    assert_relative_eq!(h.dc_gain(), 1.0, max_relative = 1e-12);
    assert_eq!(poly::degree(h.num()), 0);
}

/// A model whose `n` poles crowd within `|p|·T` of `z = 1`: `H(z)` in coefficients cannot
/// hold it (its `H(1)` would be a difference of coefficients ~`(|p|T)⁻ⁿ` times larger
/// than itself), and `c2d` says so rather than return a wrong DC gain; at a period
/// where the poles are apart the same model keeps its DC gain `G(0) = 1`, as step
/// invariance (ZOH) and Tustin must.
#[test]
fn coefficients_that_cannot_hold_the_model_are_refused() {
    let mut den = vec![0.0; 7];
    den[0] = 1.0;
    den[6] = 1.0; // s⁶ + 1
    let g = TransferFunction::new(&[1.0], &den).unwrap();
    for m in Method::ALL {
        if m == Method::Impulse {
            continue; // no DC-gain rule; tested for refusal only below
        }
        let e = c2d(&g, 0.002, m).unwrap_err().to_string();
        assert!(
            e.contains("coefficients of H(z)") && e.contains("larger period"),
            "{}: {e}",
            m.name()
        );
        let h = c2d(&g, 0.5, m).unwrap();
        if m != Method::Matched {
            assert_relative_eq!(h.dc_gain(), 1.0, max_relative = 1e-9);
        }
    }
    assert!(c2d(&g, 0.002, Method::Impulse).is_err());
    // Twenty real poles −10 … −200 rad/s at 2 ms: stable, DC gain 1, not representable.
    let den20 = (1..=20).fold(vec![1.0], |p, i| poly::mul(&p, &[1.0, 10.0 * i as f64]));
    let g20 = TransferFunction::new(&[*den20.last().unwrap()], &den20).unwrap();
    assert!(c2d(&g20, 0.002, Method::Zoh).is_err());
    // The sixth-order model above: kept at 50 ms (its DC gain to 10⁻⁶ there); at 10 ms
    // the coefficient form's H(1) is off by ~4·10⁻⁴ and refused.
    let den6 = [1.0, 21.0, 175.0, 735.0, 1624.0, 1764.0, 720.0];
    let g6 = TransferFunction::new(&[1.0, 3.0, 2.0], &den6).unwrap();
    assert!(c2d(&g6, 0.05, Method::Zoh).is_ok());
    let e = c2d(&g6, 0.01, Method::Zoh).unwrap_err().to_string();
    assert!(e.contains("order 6") && e.contains("2.777778e-3"), "{e}");
}

/// Models whose coefficients do hold them are kept: an undamped oscillator whose poles
/// land on a check point of the unit circle (ωT = π/2, π/256; both forms are large
/// there and the point is left out), a third-order Butterworth through Tustin at 1 ms,
/// and an integrator with two real poles at 0.1 ms (errors of ~10⁻⁶, well inside).
#[test]
fn models_the_coefficients_hold_are_kept() {
    let t = 0.001;
    for wt in [std::f64::consts::FRAC_PI_2, std::f64::consts::PI / 256.0] {
        let w = wt / t;
        let g = TransferFunction::new(&[1.0], &[1.0, 0.0, w * w]).unwrap();
        for m in [Method::Zoh, Method::Foh, Method::Impulse] {
            let h = c2d(&g, t, m).unwrap_or_else(|e| panic!("ωT = {wt}, {}: {e}", m.name()));
            if m != Method::Impulse {
                // Step (ZOH) and ramp (FOH) invariance keep G(0) = 1/ω².
                assert_relative_eq!(h.dc_gain(), 1.0 / (w * w), max_relative = 1e-6);
            }
        }
    }
    let butter = TransferFunction::new(&[1.0], &[1.0, 2.0, 2.0, 1.0]).unwrap();
    let h = c2d(&butter, 0.001, Method::Tustin { prewarp_hz: None }).unwrap();
    assert_relative_eq!(h.dc_gain(), 1.0, max_relative = 1e-4);
    let g = TransferFunction::new(
        &[1.0, 1.0],
        &poly::mul(&[1.0, 0.0], &poly::mul(&[1.0, 10.0], &[1.0, 100.0])),
    )
    .unwrap();
    assert!(c2d(&g, 1e-4, Method::Zoh).is_ok());
}
