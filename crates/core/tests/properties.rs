//! Property tests of the ISS model for random valid devices and periods.
//!
//! The references are independent of the implementation: condition III is typed
//! again here from Table 1 (with `b_eff = b_d + H'(0)k`, `k_eff = k + H'(0)k̇`,
//! `ḃ_eff = H'(0)k̇`), and roots are checked by substitution.

#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test code

use haptic_iss_core::{DeviceParams, IssModel, RateBoundaryForm, SamplingPeriod};
use proptest::prelude::*;

fn condition3_table1(m: f64, b: f64, h: f64, k: f64, r: f64) -> f64 {
    let b_eff = b + h * k;
    let k_eff = k + h * r;
    let a = b_eff - m;
    let c = k_eff - 0.5 * r - 0.5 * h * r;
    let d = m - k_eff + k;
    c - 0.5 - (1.0 + d * d) / (2.0 * a)
}

/// Devices with b_d > m_d (else no stiffness passes condition II without compensator).
fn device() -> impl Strategy<Value = (f64, f64)> {
    (0.02f64..2.0, 1.05f64..20.0).prop_map(|(m, ratio)| (m, m * ratio))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn boundary_zeroes_condition_three((m, b) in device(), t in 1e-4f64..0.01, frac in 0.0f64..1.0) {
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let model = IssModel::uncompensated(dev, SamplingPeriod::new(t).unwrap());
        let h = -t / 2.0;
        let s = model.static_interval();
        prop_assume!(!s.is_empty());
        // Anywhere in [0, α] the boundary exists and sits exactly on condition III = 0.
        let k = frac * s.upper_n_per_m;
        let g = model.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
        let scale = 1.0 + k.abs() + g.abs();
        prop_assert!(condition3_table1(m, b, h, k, g).abs() < 1e-7 * scale, "III(k, g) = {}", condition3_table1(m, b, h, k, g));
        // Just below the boundary condition III holds, just above it fails.
        let d = 1e-4 * scale;
        prop_assert!(condition3_table1(m, b, h, k, g - d) > 0.0);
        prop_assert!(condition3_table1(m, b, h, k, g + d) < 0.0);
    }

    #[test]
    fn alpha_satisfies_condition_three_at_rest((m, b) in device(), t in 1e-4f64..0.01) {
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let model = IssModel::uncompensated(dev, SamplingPeriod::new(t).unwrap());
        let h = -t / 2.0;
        // The certificate is empty when b − m is small against √T (the "+1" of Young's
        // inequality in condition III dominates); then there is no α to check.
        prop_assume!(model.alpha_n_per_m().is_some());
        let alpha = model.alpha_n_per_m().unwrap();
        let scale = 1.0 + alpha;
        prop_assert!(condition3_table1(m, b, h, alpha, 0.0).abs() < 1e-8 * scale);
        prop_assert!(condition3_table1(m, b, h, alpha * (1.0 - 1e-6), 0.0) > 0.0);
        prop_assert!(condition3_table1(m, b, h, alpha * (1.0 + 1e-6), 0.0) < 0.0 || alpha * (1.0 + 1e-6) >= model.condition2_limit_n_per_m().unwrap());
        // α lies below the condition-II limit 2(b − m)/T (eq 22), which is exact.
        let c2 = model.condition2_limit_n_per_m().unwrap();
        prop_assert!((c2 - 2.0 * (b - m) / t).abs() < 1e-9 * c2);
        prop_assert!(alpha < c2);
    }

    #[test]
    fn any_hprime_boundary_substitutes((m, b) in device(), t in 1e-4f64..0.01, hscale in -0.6f64..0.6, frac in 0.0f64..1.0) {
        // Compensated models: H'(0) = hscale·T, both signs.
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let h = hscale * t;
        let model = IssModel::new(dev, SamplingPeriod::new(t).unwrap(), h).unwrap();
        let kmax = model.condition2_limit_n_per_m().unwrap_or(1e5).min(1e5);
        let k = frac * kmax;
        if let Some(g) = model.rate_boundary(k, RateBoundaryForm::Exact) {
            let scale = 1.0 + k.abs() + g.abs();
            prop_assert!(condition3_table1(m, b, h, k, g).abs() < 1e-6 * scale);
        }
    }

    #[test]
    fn regions_shrink_as_the_period_grows((m, b) in device(), t1 in 1e-4f64..0.005, growth in 1.1f64..4.0) {
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let t2 = t1 * growth;
        prop_assume!(t2 < 0.02);
        let m1 = IssModel::uncompensated(dev, SamplingPeriod::new(t1).unwrap());
        let m2 = IssModel::uncompensated(dev, SamplingPeriod::new(t2).unwrap());
        prop_assume!(m2.alpha_n_per_m().is_some());
        prop_assert!(m2.alpha_n_per_m().unwrap() < m1.alpha_n_per_m().unwrap());
        prop_assert!(m2.condition2_limit_n_per_m().unwrap() < m1.condition2_limit_n_per_m().unwrap());
        // The rate boundary at any stiffness certified for the longer period drops too.
        let s2 = m2.static_interval();
        for i in 1..10 {
            let k = s2.lower_n_per_m + (s2.upper_n_per_m - s2.lower_n_per_m) * i as f64 / 10.0;
            let g1 = m1.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
            let g2 = m2.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
            prop_assert!(g2 < g1, "k={k}: g(T2)={g2} >= g(T1)={g1}");
        }
        // And the ISS area of a common grid shrinks.
        let kmax = m1.condition2_limit_n_per_m().unwrap();
        let rmax = 4.0 * kmax;
        let count = |model: &IssModel| {
            let mut n = 0usize;
            for i in 0..80 {
                for j in 0..80 {
                    let k = kmax * (i as f64 + 0.5) / 80.0;
                    let r = -rmax + 2.0 * rmax * (j as f64 + 0.5) / 80.0;
                    n += usize::from(model.conditions(k, r).all_hold());
                }
            }
            n
        };
        prop_assert!(count(&m2) <= count(&m1));
    }
}
