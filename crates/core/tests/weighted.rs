//! The weighted certificate against independent evaluations: the dynamics written
//! out here (not taken from the crate), closed forms, and the exact sampled-loop
//! stability bound of the Omega.7 (Jury/Schur–Cohn on the ZOH discretization).

// Tests may unwrap and index (STYLE: panics are for tests only).
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::too_many_arguments)]

use approx::assert_relative_eq;
use haptic_iss_core::weighted::{resonant_static_limit, WeightedCertificate, WeightedEnvelope};
use haptic_iss_core::{Compensator, DeviceParams, IssModel, RateBoundaryForm, SamplingPeriod};
use proptest::prelude::*;

const M: f64 = 0.285;
const B: f64 = 0.739;
const T: f64 = 0.002;

/// `m v̇ = F − (b + H k) v − (k + H k̇) x`, written independently of the crate.
fn accel(m: f64, b: f64, h: f64, k: f64, rate: f64, x: f64, v: f64, f: f64) -> f64 {
    (f - (b + h * k) * v - (k + h * rate) * x) / m
}

/// The margins written from the definitions: P = k + λb_eff − mλ² (a′), β = b_eff − mλ (b),
/// γ = λk_eff − ½Ṗ with Ṗ = d/dt(k + λb_eff) = k̇ + λHk̇, and the determinant 4βγ − (Hk̇)² (c′)
/// of the quadratic form −βx₂² − γx₁² − Hk̇x₁x₂.
fn margins(m: f64, b: f64, h: f64, l: f64, k: f64, r: f64) -> (f64, f64, f64, f64) {
    let k_eff = k + h * r;
    let b_eff = b + h * k;
    let p = k + l * b_eff - m * l * l;
    let p_dot = r + l * h * r;
    let beta = b_eff - m * l;
    let gamma = l * k_eff - 0.5 * p_dot;
    (p, beta, gamma, 4.0 * beta * gamma - (h * r) * (h * r))
}

fn holds(m: f64, b: f64, h: f64, l: f64, k: f64, r: f64) -> bool {
    let (a, bb, g, c) = margins(m, b, h, l, k, r);
    a > 0.0 && bb > 0.0 && g > 0.0 && c > 0.0
}

/// `V = ½m(v + λx)² + ½Px²` with `P` given (written here, not taken from the crate).
fn lyapunov(m: f64, l: f64, p: f64, x: f64, v: f64) -> f64 {
    0.5 * m * (v + l * x).powi(2) + 0.5 * p * x * x
}

#[test]
fn lyapunov_rate_equals_stated_form_with_curved_stiffness() {
    // Integrate the LTV loop with k(t) = k₀ + a·sin(ωt) (k̈ ≠ 0) and a forcing F(t) by RK4
    // (dt = 10 µs), differentiate V(t) by central differences and compare with the stated
    // V̇ = −βx₂² − γx₁² − Hk̇x₁x₂ + F(x₂ + λx₁). The first-order choice P = k_eff instead
    // (the previous certificate) must differ by exactly ½H(k̈x₁² + 2k̇x₁x₂) (sympy).
    let dev = DeviceParams::OMEGA7;
    for (h, l, k0, amp, omega) in [
        (-T / 2.0, 1.0, 300.0, 150.0, 40.0),
        (-T / 2.0, 0.3, 100.0, 80.0, 200.0),
        (1e-4, 2.0, 800.0, 500.0, 90.0),
    ] {
        let cert = WeightedCertificate::new(dev, SamplingPeriod::PAPER, h, l).unwrap();
        let kk = |t: f64| k0 + amp * (omega * t).sin();
        let kd = |t: f64| amp * omega * (omega * t).cos();
        let kdd = |t: f64| -amp * omega * omega * (omega * t).sin();
        let force = |t: f64| 0.7 * (40.0 * t).sin() + 0.2;
        let dt = 1e-5;
        let (mut x, mut v, mut t) = (0.01, -0.05, 0.0);
        let mut hist = Vec::new();
        let rhs = |t: f64, x: f64, v: f64| (v, accel(M, B, h, kk(t), kd(t), x, v, force(t)));
        for _ in 0..4000 {
            hist.push((t, x, v));
            let (a1, b1) = rhs(t, x, v);
            let (a2, b2) = rhs(t + dt / 2.0, x + dt / 2.0 * a1, v + dt / 2.0 * b1);
            let (a3, b3) = rhs(t + dt / 2.0, x + dt / 2.0 * a2, v + dt / 2.0 * b2);
            let (a4, b4) = rhs(t + dt, x + dt * a3, v + dt * b3);
            x += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            t += dt;
        }
        let v_new = |i: usize| {
            let (t, x, v) = hist[i];
            lyapunov(M, l, kk(t) + l * (B + h * kk(t)) - M * l * l, x, v)
        };
        let v_old = |i: usize| {
            let (t, x, v) = hist[i];
            lyapunov(M, l, kk(t) + h * kd(t) + l * (B + h * kk(t)) - M * l * l, x, v)
        };
        let mut largest_curvature_term: f64 = 0.0;
        for i in (10..3990).step_by(131) {
            let (t, x, v) = hist[i];
            // The crate's V agrees with the one written here.
            assert_relative_eq!(cert.lyapunov_j(kk(t), x, v), v_new(i), max_relative = 1e-12);
            let numeric = (v_new(i + 1) - v_new(i - 1)) / (2.0 * dt);
            let stated = cert.lyapunov_rate_w(kk(t), kd(t), x, v, force(t));
            let scale = 1e-6 * (1.0 + stated.abs());
            assert!(
                (numeric - stated).abs() < scale,
                "h={h} λ={l} t={t}: V̇ numeric {numeric} vs stated {stated}"
            );
            let numeric_old = (v_old(i + 1) - v_old(i - 1)) / (2.0 * dt);
            let extra = 0.5 * h * (kdd(t) * x * x + 2.0 * kd(t) * x * v);
            assert!(
                (numeric_old - stated - extra).abs() < scale + 1e-6 * extra.abs(),
                "P = k_eff: V̇ {numeric_old} vs stated {stated} + {extra}"
            );
            largest_curvature_term = largest_curvature_term.max((0.5 * h * kdd(t) * x * x).abs());
        }
        // The k̈ term is not negligible against the tolerance, so the last check can fail.
        assert!(
            largest_curvature_term > 1e3 * 1e-6,
            "k̈ term {largest_curvature_term} too small"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// Chain rule at random states and random k̈ (which must not enter):
    /// m s (v̇ + λv) + P x v + ½Ṗx² with Ṗ = (1 + λH)k̇ equals the stated form.
    #[test]
    fn stated_form_is_the_chain_rule(
        m in 0.01f64..5.0, b in 0.05f64..20.0, t in 1e-4f64..0.01, hfrac in -1.0f64..1.0,
        lfrac in 0.01f64..3.0, k in 0.0f64..1e4, r in -1e4f64..1e4, x in -0.1f64..0.1, v in -1.0f64..1.0,
        f in -10.0f64..10.0,
    ) {
        let h = hfrac * t;
        let l = lfrac * b / m;
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let cert = WeightedCertificate::new(dev, SamplingPeriod::new(t).unwrap(), h, l).unwrap();
        let vdot = accel(m, b, h, k, r, x, v, f);
        let (p, _, _, _) = margins(m, b, h, l, k, r);
        let p_dot = r + l * h * r;
        let s = v + l * x;
        let chain = m * s * (vdot + l * v) + p * x * v + 0.5 * p_dot * x * x;
        let stated = cert.lyapunov_rate_w(k, r, x, v, f);
        let scale = 1e-9 * (1.0 + chain.abs() + (p * x * v).abs() + (m * s * vdot).abs());
        prop_assert!((chain - stated).abs() < scale, "chain {} stated {}", chain, stated);
        // Negative definiteness: where the conditions hold and F = 0, V̇ < 0 at any nonzero state.
        if holds(m, b, h, l, k, r) && (x != 0.0 || v != 0.0) {
            prop_assert!(cert.lyapunov_rate_w(k, r, x, v, 0.0) < 0.0);
        }
    }

    /// Static limit and rate boundary against bisection on the margins written above.
    #[test]
    fn limits_match_independent_evaluation(
        m in 0.01f64..5.0, b in 0.05f64..20.0, t in 1e-4f64..0.01, lfrac in 0.01f64..0.99,
        kfrac in 0.01f64..0.99,
    ) {
        let h = -t / 2.0;
        let l = lfrac * b / m;
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let cert = WeightedCertificate::uncompensated(dev, SamplingPeriod::new(t).unwrap(), l).unwrap();
        // Static limit: bisection on k with k̇ = 0 from a certified to an uncertified point.
        let (mut lo, mut hi) = (1e-9, 1e9);
        prop_assert!(holds(m, b, h, l, lo, 0.0) && !holds(m, b, h, l, hi, 0.0));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if holds(m, b, h, l, mid, 0.0) { lo = mid } else { hi = mid }
        }
        let ks = cert.static_limit().unwrap();
        prop_assert!((ks - lo).abs() <= 1e-9 * lo, "static {} vs bisection {}", ks, lo);
        // Rate interval at k inside the static interval: both ends are boundaries.
        let k = kfrac * ks;
        let (r_lo, r_hi) = cert.rate_interval(k).unwrap();
        prop_assert_eq!(cert.rate_boundary(k), Some(r_hi));
        for (r, inside, outside) in [(r_hi, -1.0, 1.0), (r_lo, 1.0, -1.0)] {
            let eps = 1e-7 * (1.0 + r.abs());
            prop_assert!(holds(m, b, h, l, k, r + inside * eps), "not certified inside {}", r);
            prop_assert!(!holds(m, b, h, l, k, r + outside * eps), "certified outside {}", r);
        }
        // The first-order rate 2λk/(1 − λH) bounds the rigorous one from above.
        prop_assert!(r_hi <= 2.0 * l * k / (1.0 - l * h) * (1.0 + 1e-12));
    }

    /// Envelope over λ against a brute-force grid of λ (2000 points) and the closed-form membership.
    #[test]
    fn envelope_is_the_sup_over_lambda(
        m in 0.01f64..5.0, b in 0.05f64..20.0, t in 1e-4f64..0.01, hfrac in -0.5f64..0.3, kfrac in 0.01f64..0.99,
    ) {
        let h = hfrac * t;
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let env = WeightedEnvelope::new(dev, SamplingPeriod::new(t).unwrap(), h).unwrap();
        let k_top = if h < 0.0 { b / -h } else { 100.0 * b / t };
        let k = kfrac * k_top;
        let p = env.rate_boundary(k).unwrap();
        let l_sup = (b + h * k) / m;
        let mut grid_best = f64::NEG_INFINITY;
        for i in 1..2000 {
            let l = l_sup * i as f64 / 2000.0;
            // Largest certified rate at this λ, by bisection on the margins from k̇ = 0
            // (certified for k > 0 wherever (a′), (b) hold) to 10¹² (never certified).
            if !holds(m, b, h, l, k, 0.0) { continue; }
            let (mut lo, mut hi) = (0.0, 1e12);
            prop_assert!(!holds(m, b, h, l, k, hi));
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if holds(m, b, h, l, k, mid) { lo = mid } else { hi = mid }
            }
            grid_best = grid_best.max(lo);
        }
        prop_assert!(grid_best.is_finite());
        let tol = 1e-3 * (1.0 + grid_best.abs());
        prop_assert!(p.rate_n_per_m_s >= grid_best - 1e-9 * (1.0 + grid_best.abs()), "envelope {} below grid {}", p.rate_n_per_m_s, grid_best);
        prop_assert!(p.rate_n_per_m_s <= grid_best + tol, "envelope {} above grid {}", p.rate_n_per_m_s, grid_best);
        // Just below the envelope some λ certifies; just above none does.
        let e = 1e-4 * (1.0 + p.rate_n_per_m_s.abs());
        prop_assert!(env.certifies(k, p.rate_n_per_m_s - e));
        prop_assert!(!env.certifies(k, p.rate_n_per_m_s + e));
    }

    /// The closed-form λ-interval against the margins: its midpoint certifies, and a grid
    /// λ that certifies lies inside it.
    #[test]
    fn certifying_lambdas_match_the_margins(
        m in 0.01f64..5.0, b in 0.05f64..20.0, t in 1e-4f64..0.01, hfrac in -0.5f64..0.3,
        kfrac in 0.0f64..0.99, rfrac in -3.0f64..3.0,
    ) {
        let h = hfrac * t;
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let env = WeightedEnvelope::new(dev, SamplingPeriod::new(t).unwrap(), h).unwrap();
        let k_top = if h < 0.0 { b / -h } else { 100.0 * b / t };
        let k = kfrac * k_top;
        let r = rfrac * 2.0 * b / m * k.max(1.0);
        let l_sup = (b + h * k) / m;
        let got = env.certifying_lambdas(k, r);
        if let Some((lo, hi)) = got {
            prop_assert!(holds(m, b, h, 0.5 * (lo + hi), k, r), "midpoint of ({}, {}) fails", lo, hi);
        }
        for i in 1..400 {
            let l = l_sup * i as f64 / 400.0;
            if holds(m, b, h, l, k, r) {
                let (lo, hi) = got.unwrap();
                prop_assert!(l >= lo * (1.0 - 1e-9) && l <= hi * (1.0 + 1e-9), "λ {} outside ({}, {})", l, lo, hi);
            }
        }
    }
}

/// Exact stability bound of the sampled loop `m ẍ + b ẋ = −k x(nT)` held by a ZOH
/// (no compensator): with `a = b/m`, `E = e^{−aT}`, `δ = aT` the characteristic
/// polynomial is `z² + (κc₁ − 1 − E)z + (E + κc₀)`, `κ = k m/b²`,
/// `c₁ = δ − 1 + E`, `c₀ = 1 − E − δE`; Jury: `κ < (1 − E)/c₀` and
/// `κ < 2(1 + E)/(c₁ − c₀)`.
fn exact_zwidth_uncompensated(m: f64, b: f64, t: f64) -> f64 {
    let a = b / m;
    let e = (-a * t).exp();
    let d = a * t;
    let (c1, c0) = (d - 1.0 + e, 1.0 - e - d * e);
    let kappa = ((1.0 - e) / c0).min(2.0 * (1.0 + e) / (c1 - c0));
    kappa * b * b / m
}

/// Schur–Cohn: all roots of `p` (highest degree first, real) strictly inside the unit circle.
fn schur_stable(p: &[f64]) -> bool {
    let mut p: Vec<f64> = p.to_vec();
    while p.len() > 1 {
        let n = p.len() - 1;
        let (a0, an) = (p[n], p[0]);
        if a0.abs() >= an.abs() {
            return false;
        }
        // Reduced polynomial: (an·p(z) − a0·p*(z))/z.
        let q: Vec<f64> = (0..n).map(|i| an * p[i] - a0 * p[n - i]).collect();
        p = q;
    }
    true
}

/// Exact bound with a compensator `C(z) = (z − z₀)/(c₁z + c₀)` in the force path:
/// `(z − 1)(z − E)(c₁z + c₀) + κ(g₁z + g₀)(z − z₀) = 0`, bisection on `k`.
fn exact_zwidth_compensated(m: f64, b: f64, t: f64, c: &Compensator) -> f64 {
    let (z0, c1, c0) = c.coefficients();
    let a = b / m;
    let e = (-a * t).exp();
    let d = a * t;
    let (g1, g0) = (d - 1.0 + e, 1.0 - e - d * e);
    let stable = |k: f64| {
        let kap = k / (m * a * a);
        // (z² − (1+E)z + E)(c₁z + c₀)
        let den = [c1, c0 - (1.0 + e) * c1, e * c1 - (1.0 + e) * c0, e * c0];
        let num = [0.0, kap * g1, kap * (g0 - g1 * z0), -kap * g0 * z0];
        let p: Vec<f64> = den.iter().zip(num.iter()).map(|(x, y)| x + y).collect();
        schur_stable(&p)
    };
    let (mut lo, mut hi) = (1.0, 1e7);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

#[test]
fn omega7_envelope_within_one_percent_of_passivity_and_below_exact_zwidth() {
    let env = WeightedEnvelope::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let sup = env.static_limit_sup().unwrap();
    let passivity = 2.0 * B / T;
    assert!((sup - passivity).abs() <= 0.01 * passivity);
    // A certificate at λ = 0.01·b_d/m_d already reaches 99 %.
    let cert = env.at(0.01 * B / M).unwrap();
    assert!(cert.static_limit().unwrap() >= 0.99 * passivity);
    let exact = exact_zwidth_uncompensated(M, B, T);
    // Hand value: 2b/T·(1 + δ/6) to first order in δ = bT/m = 5.186e-3 → 739.64 N/m.
    assert_relative_eq!(exact, 739.0 * (1.0 + B * T / M / 6.0), max_relative = 1e-5);
    assert!(sup < exact, "envelope {sup} above exact Z-width {exact}");
}

#[test]
fn rate_boundary_at_100_against_paper() {
    let paper = IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let g100 = paper.rate_boundary(100.0, RateBoundaryForm::Exact).unwrap();
    assert_relative_eq!(g100, 195.3, max_relative = 5e-3);
    let env = WeightedEnvelope::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    // Maximum over λ of the upper root of (c′), by mpmath (ternary search, 30 digits):
    // 431.313 N/(m·s) at λ* = 2.2017 s⁻¹.
    let w = env.rate_boundary(100.0).unwrap();
    assert_relative_eq!(w.rate_n_per_m_s, 431.313, max_relative = 1e-5);
    assert!(w.rate_n_per_m_s > 2.0 * g100);
}

#[test]
fn weighted_at_unit_lambda_contains_the_paper_region() {
    // λ = 1 s⁻¹ is the paper's implicit weight; without the Young loss its region must
    // contain the paper's (conditions I–IV) at every grid point.
    let paper = IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let cert = WeightedCertificate::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 1.0).unwrap();
    let mut inside = 0;
    for i in 0..=120 {
        for j in 0..=100 {
            let k = 600.0 * i as f64 / 120.0;
            let r = -2000.0 + 4000.0 * j as f64 / 100.0;
            if paper.conditions(k, r).all_hold() {
                inside += 1;
                assert!(cert.conditions(k, r).all_hold(), "({k}, {r}) in paper region only");
            }
        }
    }
    assert!(inside > 1000);
}

#[test]
fn resonant_limit_tracks_exact_zwidth_where_first_order_fails() {
    let (d, p) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let none = resonant_static_limit(d, p, None).unwrap();
    assert_relative_eq!(none, exact_zwidth_uncompensated(M, B, T), max_relative = 1e-4);
    for c in [Compensator::exact_foh_inverse(), Compensator::paper_rounded()] {
        let exact = exact_zwidth_compensated(M, B, T, &c);
        let est = resonant_static_limit(d, p, Some(&c)).unwrap();
        assert_relative_eq!(est, exact, max_relative = 3e-3);
        // The first-order weighted envelope: unbounded (exact inverse) or far above.
        let env = WeightedEnvelope::new(d, p, c.hprime_s(T)).unwrap();
        if let Some(s) = env.static_limit_sup() {
            assert!(s > 2.0 * exact, "first-order {s} vs exact {exact}");
        }
    }
}

#[test]
fn envelope_rate_is_above_the_papers_g_on_the_whole_paper_interval() {
    let paper = IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let env = WeightedEnvelope::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let alpha = paper.alpha_n_per_m().unwrap();
    for i in 1..1000 {
        let k = alpha * i as f64 / 1000.0;
        let g = paper.rate_boundary(k, RateBoundaryForm::Exact).unwrap();
        let w = env.rate_boundary(k).unwrap().rate_n_per_m_s;
        assert!(w > g, "k = {k}: envelope {w} <= g {g}");
    }
}
