//! Compensator design and H'(0), H''(0) against independent evaluations (docs/ERRATA.md item 3).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use approx::assert_relative_eq;
use haptic_iss_analysis::compensator::report;
use haptic_iss_analysis::freq::{compensated_hold, jw};
use haptic_iss_analysis::poly::C64;
use haptic_iss_analysis::{design_compensator, hold_taylor, DiscreteTf, Method, TransferFunction};
use haptic_iss_core::Compensator;

/// H'(0) by central differences of H(jω) along the imaginary axis:
/// H'(0) ≈ (H(jω) − H(−jω))/(2jω), H''(0) ≈ −(H(jω) + H(−jω) − 2H(0))/ω².
fn numeric_derivatives(c: Option<&DiscreteTf>, t: f64) -> (f64, f64) {
    let h = |w: f64| compensated_hold(C64::new(0.0, w), c, t);
    let w1 = 1e-2;
    let d1 = (h(w1) - h(-w1)) / C64::new(0.0, 2.0 * w1);
    let w2 = 1.0;
    let d2 = -(h(w2) + h(-w2) - h(0.0) * 2.0) / (w2 * w2);
    (d1.re, d2.re)
}

#[test]
fn exact_foh_inverse_is_causal_stable_and_cancels_the_lag() {
    for t in [0.0005, 0.002, 0.01] {
        let pade = TransferFunction::pade_sampler_hold(t).unwrap();
        let c = design_compensator(&pade, t, Method::Foh).unwrap();
        let e = (-2.0f64).exp();
        // 1/H_foh = 2(z − E)/((1+E)z + (1−3E)), normalised to a monic denominator.
        assert_relative_eq!(c.num()[0], 2.0 / (1.0 + e), max_relative = 1e-12);
        assert_relative_eq!(c.num()[1], -2.0 * e / (1.0 + e), max_relative = 1e-11);
        assert_relative_eq!(c.den()[1], (1.0 - 3.0 * e) / (1.0 + e), max_relative = 1e-11);
        let r = report(&c).unwrap();
        assert!(r.causal && r.stable);
        assert_relative_eq!(r.pole_radius, (1.0 - 3.0 * e) / (1.0 + e), max_relative = 1e-11);
        // Same filter as core's exact inverse.
        let core = DiscreteTf::from_core_compensator(&Compensator::exact_foh_inverse(), t).unwrap();
        for (a, b) in c.num().iter().zip(core.num()) {
            assert_relative_eq!(a, b, max_relative = 1e-11);
        }
        let taylor = hold_taylor(Some(&c), t).unwrap();
        let (d1, d2) = numeric_derivatives(Some(&c), t);
        assert_relative_eq!(taylor.dc_gain, 1.0, epsilon = 1e-12);
        assert!(taylor.hprime_s.abs() < 1e-12 * t, "H'(0) = {}", taylor.hprime_s);
        assert!(d1.abs() < 1e-9 * t, "numeric H'(0) = {d1}");
        assert_relative_eq!(taylor.hsecond_s2, d2, max_relative = 1e-4);
        assert_relative_eq!(
            taylor.time_constant_s(),
            Compensator::exact_foh_inverse().hprime_s(t),
            epsilon = 1e-15
        );
    }
}

#[test]
fn rounded_paper_coefficients_give_minus_5_75e_3_t() {
    let t = 0.002;
    let core = Compensator::paper_rounded();
    let c = DiscreteTf::from_core_compensator(&core, t).unwrap();
    let taylor = hold_taylor(Some(&c), t).unwrap();
    let (d1, d2) = numeric_derivatives(Some(&c), t);
    // Independent: numerical differentiation of H(jω).
    assert_relative_eq!(taylor.hprime_s, d1, max_relative = 1e-6);
    assert_relative_eq!(taylor.hsecond_s2, d2, max_relative = 1e-4);
    // Hand value (the values re-derived from Table 1 for the Omega.7 at 2 ms): C(1) = 0.87/0.87 = 1, C'(1) = (0.30 + 0.57·0.13)/0.87², H'(0) = T(C'(1) − ½).
    assert_relative_eq!(taylor.dc_gain, 1.0, epsilon = 1e-14);
    assert_relative_eq!(taylor.hprime_s, t * (0.3741 / 0.7569 - 0.5), max_relative = 1e-12);
    assert_relative_eq!(taylor.hprime_s / t, -5.75e-3, max_relative = 1e-3);
    // Core's first-order formula agrees.
    assert_relative_eq!(taylor.time_constant_s(), core.hprime_s(t), max_relative = 1e-12);
}

#[test]
fn user_coefficients_with_non_unit_gain() {
    // C(z) = (z − 0.2)/(0.5z + 0.1): C(1) = 0.8/0.6.
    let t = 0.001;
    let core = Compensator::new(0.2, 0.5, 0.1).unwrap();
    let c = DiscreteTf::from_core_compensator(&core, t).unwrap();
    let taylor = hold_taylor(Some(&c), t).unwrap();
    let (d1, _) = numeric_derivatives(Some(&c), t);
    assert_relative_eq!(taylor.dc_gain, 0.8 / 0.6, max_relative = 1e-13);
    assert_relative_eq!(taylor.hprime_s, d1, max_relative = 1e-6);
    assert_relative_eq!(taylor.time_constant_s(), core.hprime_s(t), max_relative = 1e-12);
}

#[test]
fn causality_and_stability_of_each_inverse() {
    // Paper section IV-B: FOH, Tustin and impulse give causal inverses; ZOH and matched do not
    // (one-sample delay in H). Tustin's inverse 2z/(z + 1) has its pole on the unit circle.
    let t = 0.002;
    let pade = TransferFunction::pade_sampler_hold(t).unwrap();
    let check = |m: Method| report(&design_compensator(&pade, t, m).unwrap()).unwrap();
    assert!(!check(Method::Zoh).causal);
    assert!(!check(Method::Matched).causal);
    let foh = check(Method::Foh);
    assert!(foh.causal && foh.stable);
    let tustin = check(Method::Tustin { prewarp_hz: None });
    assert!(tustin.causal && !tustin.stable);
    assert_relative_eq!(tustin.pole_radius, 1.0, epsilon = 1e-12);
    let imp = check(Method::Impulse);
    assert!(imp.causal && imp.stable);
    // Impulse inverse (z − E)/(2z): DC gain (1 − E)/2, not 1 (cannot express the lag).
    assert_relative_eq!(
        imp.taylor.unwrap().dc_gain,
        (1.0 - (-2.0f64).exp()) / 2.0,
        max_relative = 1e-12
    );
}

#[test]
fn numeric_check_of_the_uncompensated_hold() {
    let t = 0.004;
    let taylor = hold_taylor(None, t).unwrap();
    let (d1, d2) = numeric_derivatives(None, t);
    assert_relative_eq!(taylor.hprime_s, d1, max_relative = 1e-8);
    assert_relative_eq!(taylor.hsecond_s2, d2, max_relative = 1e-4);
    assert_relative_eq!(compensated_hold(jw(0.0), None, t).re, 1.0);
}
