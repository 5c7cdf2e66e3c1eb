//! The analyses of the C ABI (`hiss_zwidth`, `hiss_budget`, `hiss_sampled_certificate`)
//! called through the rlib: each equals the typed library call it wraps, to the bit, for
//! the Omega.7 at 2 ms and for another device, period and delay; agrees with values known
//! independently of the code (Jury's closed form of the pass-through Z-width, the
//! published criteria evaluated by hand); and refuses bad input with a status and a
//! message naming the value.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_analysis::budget::{stiffness_budget, BudgetInput};
use haptic_iss_analysis::sampled::sampled_certificate;
use haptic_iss_analysis::zwidth::passthrough_closed_form_n_per_m;
use haptic_iss_analysis::zwidth_report::{zwidth, ZwidthRequest};
use haptic_iss_analysis::{max_stable_stiffness_for_wall_n_per_m, CriterionKind, VelocityEstimate, Wall, ZwidthLoop};
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::iss::StiffnessInterval;
use haptic_iss_core::registry::CompensatorKind;
use haptic_iss_core::sampled::{Normalization, TransitionOptions};
use haptic_iss_core::{Compensator, DeviceParams, IssModel, SamplingPeriod};
mod common;
use common::with_err;
use haptic_iss_ffi::*;
use std::ffi::{c_char, CStr};
use std::mem::MaybeUninit;
use std::ptr;

/// `None` as the C ABI writes it.
fn or(v: Option<f64>, none: f64) -> f64 {
    v.unwrap_or(none)
}

/// Same bits (NaN equals NaN).
#[track_caller]
fn same(got: f64, want: f64, what: &str) {
    assert_eq!(got.to_bits(), want.to_bits(), "{what}: {got} vs {want}");
}

fn device(m: f64, b: f64, f: f64) -> HissDevice {
    HissDevice {
        mass_kg: m,
        damping_ns_per_m: b,
        coulomb_n: f,
    }
}

fn comp(kind: i32) -> HissCompensator {
    HissCompensator {
        kind,
        zero: 0.0,
        den_z: 0.0,
        den_1: 0.0,
    }
}

fn zwidth_default() -> HissZwidthRequest {
    common::default_of(hiss_zwidth_request_default)
}

fn c_zwidth(r: &HissZwidthRequest) -> Result<HissZwidth, (HissStatus, String)> {
    let mut out = MaybeUninit::uninit();
    let (st, msg) = with_err(|e, n| unsafe { hiss_zwidth(r, out.as_mut_ptr(), e, n) });
    if st == HissStatus::Ok {
        Ok(unsafe { out.assume_init() })
    } else {
        Err((st, msg))
    }
}

/// The status added for the analyses has a name.
#[test]
fn numerical_status_has_a_name() {
    assert_eq!(
        unsafe { CStr::from_ptr(hiss_status_name(HissStatus::Numerical as i32)) },
        c"numerical failure"
    );
}

// ---------------------------------------------------------------------------
// Z-width

/// The default request is the paper's loop: the Omega.7 of section V at 2 ms,
/// pass-through, no compensator, no wall damping, no delay (the CLI's and Python's
/// defaults, `ZwidthRequest::default()`).
#[test]
fn zwidth_default_request_is_the_omega7_at_2ms() {
    let r = zwidth_default();
    assert_eq!(unsafe { CStr::from_ptr(r.controller) }, c"passthrough");
    assert_eq!(r.device, device(0.285, 0.739, 0.243));
    assert_eq!(r.period_s, 0.002);
    assert_eq!(r.compensator.kind, HISS_COMPENSATOR_NONE);
    assert_eq!(
        (
            r.vc_stiffness_n_per_m,
            r.vc_damping_ns_per_m,
            r.wall_damping_ns_per_m,
            r.velocity_filter_hz
        ),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(r.delay_samples, 0);
    let lib = ZwidthRequest::default();
    assert_eq!(lib.device, DeviceParams::new(0.285, 0.739, 0.243).unwrap());
    assert_eq!(lib.period.seconds(), r.period_s);
    assert_eq!(lib.controller, ControllerKind::PassThrough);
    assert_eq!(
        unsafe { hiss_zwidth_request_default(ptr::null_mut()) },
        HissStatus::NullPointer
    );
}

/// Every linear controller, on the Omega.7 at 2 ms, on a light, well-damped device at
/// 1 ms with a delay, a damped wall and a filtered velocity, and with a delay beyond
/// the ISS certificates: the C Z-width is the typed library call's
/// (`max_stable_stiffness_for_wall_n_per_m`) to the bit, on the loop each controller
/// renders (the spring for pass-through, C1, C4; the core's passive coupling
/// `0.995·2b_d/T` for VC; `C(z)` for C2, C3-foh, C4-foh), and `H'(0)` is the hold's
/// `−T/2` or the compensator's, minus `D·T`, with α and condition II of that `H'(0)`.
/// One controller of two loops is compared with the library's whole `zwidth` report
/// (the CLI's and Python's record), field by field.
#[test]
fn zwidth_equals_the_library_to_the_bit() {
    type Case = (&'static CStr, i32, Option<CompensatorKind>);
    let cases: [Case; 8] = [
        (c"passthrough", HISS_COMPENSATOR_NONE, None),
        (c"c1", HISS_COMPENSATOR_NONE, None),
        (c"c4", HISS_COMPENSATOR_NONE, None),
        (c"vc", HISS_COMPENSATOR_NONE, None),
        (c"c2", HISS_COMPENSATOR_EXACT_FOH, Some(CompensatorKind::Foh)),
        (c"c2", HISS_COMPENSATOR_PAPER_ROUNDED, Some(CompensatorKind::FohRounded)),
        (c"c3-foh", HISS_COMPENSATOR_EXACT_FOH, Some(CompensatorKind::Foh)),
        (
            c"c4-foh",
            HISS_COMPENSATOR_PAPER_ROUNDED,
            Some(CompensatorKind::FohRounded),
        ),
    ];
    // (device, period, delay, wall damping, velocity filter, the cases run, the case
    // compared with the whole report); the Omega.7 runs every controller.
    type Loop = (HissDevice, f64, u32, f64, f64, &'static [usize], usize);
    let loops: [Loop; 3] = [
        (
            device(0.285, 0.739, 0.243),
            0.002,
            0,
            0.0,
            0.0,
            &[0, 1, 2, 3, 4, 5, 6, 7],
            4,
        ),
        (device(0.1, 2.0, 0.05), 0.001, 2, 0.4, 150.0, &[0, 3, 5, 6], 3),
        (device(0.285, 0.739, 0.243), 0.002, 7, 0.0, 0.0, &[1, 5], usize::MAX),
    ];
    let mut finite = 0;
    for (dev, t, d, b, fc, run, full) in loops {
        let lib_dev = DeviceParams::new(dev.mass_kg, dev.damping_ns_per_m, dev.coulomb_n).unwrap();
        let period = SamplingPeriod::new(t).unwrap();
        let wall = Wall {
            damping_ns_per_m: b,
            velocity: if fc > 0.0 {
                VelocityEstimate::LowPass { cutoff_hz: fc }
            } else {
                VelocityEstimate::BackwardDifference
            },
        };
        for (i, (kind, ck, lib_comp)) in cases.into_iter().enumerate() {
            if !run.contains(&i) {
                continue;
            }
            let mut r = zwidth_default();
            r.controller = kind.as_ptr();
            r.device = dev;
            r.period_s = t;
            r.compensator = comp(ck);
            r.delay_samples = d;
            r.wall_damping_ns_per_m = b;
            r.velocity_filter_hz = fc;
            let got = c_zwidth(&r).unwrap_or_else(|e| panic!("{kind:?}: {e:?}"));
            let what = format!("{kind:?} compensator {ck} T = {t} d = {d}");
            let k_vc = 0.995 * 2.0 * dev.damping_ns_per_m / t;
            let (lp, hprime) = match lib_comp.and_then(CompensatorKind::compensator) {
                Some(c) => (ZwidthLoop::Compensated(c), c.hprime_s(t) - f64::from(d) * t),
                None if kind == c"vc" => (
                    ZwidthLoop::VirtualCoupling {
                        coupling_stiffness_n_per_m: k_vc,
                        coupling_damping_ns_per_m: 0.0,
                    },
                    -0.5 * t - f64::from(d) * t,
                ),
                None => (ZwidthLoop::PassThrough, -0.5 * t - f64::from(d) * t),
            };
            let k = max_stable_stiffness_for_wall_n_per_m(&lib_dev, period, &lp, &wall, d as usize).unwrap();
            same(got.max_stiffness_n_per_m, or(k, f64::INFINITY), &what);
            assert!(
                (got.hprime_s - hprime).abs() < 1e-15,
                "{what}: H'(0) = {}",
                got.hprime_s
            );
            assert_eq!(got.search_cap_n_per_m, 1e8);
            assert!((got.two_bd_over_t_n_per_m - 2.0 * dev.damping_ns_per_m / t).abs() < 1e-9);
            if kind == c"vc" {
                assert!((got.vc_stiffness_n_per_m - k_vc).abs() < 1e-9 * k_vc, "{what}");
                assert_eq!(got.vc_damping_ns_per_m, 0.0);
            } else {
                assert!(got.vc_stiffness_n_per_m.is_nan() && got.vc_damping_ns_per_m.is_nan());
            }
            // α (eq 25) and condition II (eq 22) of the ISS model at that H'(0), up to 4
            // samples of delay.
            let iss = IssModel::new(lib_dev, period, got.hprime_s).unwrap();
            let upper = |i: StiffnessInterval| {
                if d > 4 || i.is_empty() {
                    0.0
                } else {
                    i.upper_n_per_m
                }
            };
            same(got.iss_alpha_n_per_m, upper(iss.static_interval()), &what);
            same(
                got.iss_condition2_limit_n_per_m,
                upper(iss.condition2_interval()),
                &what,
            );
            assert_eq!(got.iss_certified, d <= 4, "{what}");
            assert!(got.has_stable_interval, "{what}");
            finite += usize::from(got.max_stiffness_n_per_m.is_finite());
            if i != full {
                continue;
            }
            let want = zwidth(&ZwidthRequest {
                device: lib_dev,
                period,
                controller: ControllerKind::parse(kind.to_str().unwrap()).unwrap(),
                compensator: lib_comp,
                vc_stiffness_n_per_m: None,
                vc_damping_ns_per_m: None,
                delay_samples: d as usize,
                wall,
            })
            .unwrap();
            same(got.max_stiffness_n_per_m, want.max_stiffness_n_per_m, &what);
            same(got.search_cap_n_per_m, want.search_cap_n_per_m, &what);
            same(got.hprime_s, want.hprime_s, &what);
            same(got.iss_alpha_n_per_m, or(want.iss_alpha_n_per_m, 0.0), &what);
            same(
                got.iss_condition2_limit_n_per_m,
                or(want.iss_condition2_limit_n_per_m, 0.0),
                &what,
            );
            same(got.two_bd_over_t_n_per_m, want.two_bd_over_t_n_per_m, &what);
            same(got.vc_stiffness_n_per_m, or(want.vc_stiffness_n_per_m, f64::NAN), &what);
            same(got.vc_damping_ns_per_m, or(want.vc_damping_ns_per_m, f64::NAN), &what);
        }
    }
    assert!(finite >= 8, "{finite} finite Z-widths");
}

/// Pass-through without delay or wall damping: the exact Z-width is Jury's closed form
/// `b_d(1 − E)/a₀` (docs/ANALYSIS.md §4), `2b_d/T` to first order in `T/τ`.
#[test]
fn passthrough_zwidth_is_jurys_closed_form() {
    for (m, b, t) in [(0.285, 0.739, 0.002), (0.1, 2.0, 0.001), (1.2, 5.0, 0.0005)] {
        let mut r = zwidth_default();
        r.device = device(m, b, 0.0);
        r.period_s = t;
        let got = c_zwidth(&r).unwrap();
        let jury =
            passthrough_closed_form_n_per_m(&DeviceParams::new(m, b, 0.0).unwrap(), SamplingPeriod::new(t).unwrap());
        assert!(
            (got.max_stiffness_n_per_m / jury - 1.0).abs() < 1e-9,
            "m {m} b {b} T {t}: {} vs Jury {jury}",
            got.max_stiffness_n_per_m
        );
        // Colgate's 2b_d/T, to first order in T/τ (τ = m/b): k_max/(2b/T) − 1 ≈ T/(6τ).
        let colgate = 2.0 * b / t;
        same(got.two_bd_over_t_n_per_m, colgate, "2b_d/T");
        let tau = m / b;
        assert!(((got.max_stiffness_n_per_m / colgate - 1.0) / (t / (6.0 * tau)) - 1.0).abs() < 0.05);
    }
    // Omega.7 at 2 ms: 739.6 N/m (docs/ANALYSIS.md §4).
    let got = c_zwidth(&zwidth_default()).unwrap();
    assert!(
        (got.max_stiffness_n_per_m - 739.6).abs() < 0.05,
        "{}",
        got.max_stiffness_n_per_m
    );
}

/// "Unbounded", "no interval" and "not certified" are told apart.
#[test]
fn zwidth_unbounded_none_and_uncertified() {
    // A passive coupling (k_vc < 2(b_d − b_vc)/T) keeps the loop stable for every wall:
    // unbounded, INFINITY.
    let mut r = zwidth_default();
    r.controller = c"vc".as_ptr();
    let vc = c_zwidth(&r).unwrap();
    assert!(vc.has_stable_interval);
    assert_eq!(vc.max_stiffness_n_per_m, f64::INFINITY);
    assert!((vc.vc_stiffness_n_per_m - 0.995 * 2.0 * 0.739 / 0.002).abs() < 1e-9);
    assert_eq!(vc.vc_damping_ns_per_m, 0.0);
    let lib = max_stable_stiffness_for_wall_n_per_m(
        &DeviceParams::OMEGA7,
        SamplingPeriod::PAPER,
        &ZwidthLoop::VirtualCoupling {
            coupling_stiffness_n_per_m: vc.vc_stiffness_n_per_m,
            coupling_damping_ns_per_m: 0.0,
        },
        &Wall::default(),
        0,
    )
    .unwrap();
    assert_eq!(lib, None);
    // A wall damper of −2b_d leaves the device negatively damped at every k: no interval.
    let mut r = zwidth_default();
    r.wall_damping_ns_per_m = -2.0 * 0.739;
    let none = c_zwidth(&r).unwrap();
    assert!(!none.has_stable_interval);
    assert_eq!(none.max_stiffness_n_per_m, 0.0);
    let lib = max_stable_stiffness_for_wall_n_per_m(
        &DeviceParams::OMEGA7,
        SamplingPeriod::PAPER,
        &ZwidthLoop::PassThrough,
        &Wall::backward_difference(-2.0 * 0.739),
        0,
    )
    .unwrap();
    assert_eq!(lib, Some(0.0));
    // The exact FOH inverse has H'(0) = 0: no ISS cap (eq 25), INFINITY.
    let mut r = zwidth_default();
    r.controller = c"c2".as_ptr();
    r.compensator = comp(HISS_COMPENSATOR_EXACT_FOH);
    let c2 = c_zwidth(&r).unwrap();
    assert!(c2.iss_certified);
    assert_eq!(c2.iss_alpha_n_per_m, f64::INFINITY);
    assert_eq!(c2.iss_condition2_limit_n_per_m, f64::INFINITY);
    // m_d > b_d: condition II (eq 22, k < 2(b_d − m_d)/T) holds for no stiffness: 0.
    let mut r = zwidth_default();
    r.device = device(1.0, 0.5, 0.0);
    let heavy = c_zwidth(&r).unwrap();
    assert!(heavy.iss_certified);
    assert!(heavy.iss_alpha_n_per_m == 0.0 && heavy.iss_condition2_limit_n_per_m == 0.0);
    // Beyond 4 samples of delay the ISS certificates do not apply (0); the Z-width does.
    let mut r = zwidth_default();
    r.delay_samples = 5;
    let late = c_zwidth(&r).unwrap();
    assert!(!late.iss_certified && late.iss_alpha_n_per_m == 0.0);
    assert!(late.max_stiffness_n_per_m > 0.0 && late.max_stiffness_n_per_m < 739.0 / 3.0);
}

#[test]
fn zwidth_bad_input_names_the_value() {
    type Case = (fn(&mut HissZwidthRequest), HissStatus, &'static [&'static str]);
    let cases: [Case; 13] = [
        (
            |r| r.wall_damping_ns_per_m = f64::NAN,
            HissStatus::InvalidArgument,
            &["wall_damping_ns_per_m = NaN"],
        ),
        (
            |r| r.period_s = -0.001,
            HissStatus::InvalidArgument,
            &["period_s = -0.001"],
        ),
        (
            |r| r.period_s = f64::NAN,
            HissStatus::InvalidArgument,
            &["period_s", "NaN"],
        ),
        (
            |r| r.delay_samples = 51,
            HissStatus::InvalidArgument,
            &["delay_samples = 51", "50"],
        ),
        (
            |r| r.device.mass_kg = -1.0,
            HissStatus::InvalidArgument,
            &["mass_kg = -1"],
        ),
        (
            |r| r.velocity_filter_hz = -5.0,
            HissStatus::InvalidArgument,
            &["velocity_filter_hz = -5"],
        ),
        (
            |r| r.controller = c"c9".as_ptr(),
            HissStatus::UnknownKind,
            &["request.controller = \"c9\"", "passthrough"],
        ),
        (
            |r| r.controller = c"fba".as_ptr(),
            HissStatus::InvalidArgument,
            &["controller = fba", "linear loop"],
        ),
        (
            |r| r.controller = c"c2".as_ptr(),
            HissStatus::InvalidArgument,
            &["compensator = none", "c2"],
        ),
        (
            |r| r.compensator = comp(HISS_COMPENSATOR_EXACT_FOH),
            HissStatus::InvalidArgument,
            &["compensator = foh", "passthrough"],
        ),
        (
            |r| r.compensator = comp(HISS_COMPENSATOR_CUSTOM),
            HissStatus::InvalidArgument,
            &["HISS_COMPENSATOR_CUSTOM"],
        ),
        (
            |r| r.compensator = comp(9),
            HissStatus::InvalidArgument,
            &["compensator.kind = 9"],
        ),
        (
            |r| r.vc_stiffness_n_per_m = 500.0,
            HissStatus::InvalidArgument,
            &["vc_stiffness_n_per_m = 500", "only vc"],
        ),
    ];
    for (edit, want, words) in cases {
        let mut r = zwidth_default();
        edit(&mut r);
        let (st, msg) = c_zwidth(&r).unwrap_err();
        assert_eq!(st, want, "{msg}");
        for w in words {
            assert!(msg.contains(w), "{msg:?} should contain {w:?}");
        }
    }
    // vc with a negative coupling stiffness.
    let mut r = zwidth_default();
    r.controller = c"vc".as_ptr();
    r.vc_stiffness_n_per_m = -1.0;
    let (st, msg) = c_zwidth(&r).unwrap_err();
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("vc_stiffness_n_per_m = -1"), "{msg}");
    // NULL pointers.
    let r = zwidth_default();
    let mut out = MaybeUninit::uninit();
    let (st, msg) = with_err(|e, n| unsafe { hiss_zwidth(ptr::null(), out.as_mut_ptr(), e, n) });
    assert_eq!(st, HissStatus::NullPointer);
    assert!(msg.contains("request"), "{msg}");
    assert_eq!(
        unsafe { hiss_zwidth(&r, ptr::null_mut(), ptr::null_mut(), 0) },
        HissStatus::NullPointer
    );
    let mut r = zwidth_default();
    r.controller = ptr::null();
    let (st, msg) = c_zwidth(&r).unwrap_err();
    assert_eq!(st, HissStatus::NullPointer);
    assert!(msg.contains("request.controller is NULL"), "{msg}");
}

// ---------------------------------------------------------------------------
// Stiffness budget

fn name(buf: &[c_char]) -> &str {
    unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap()
}

fn budget_default() -> HissBudgetRequest {
    common::default_of(hiss_budget_request_default)
}

fn c_budget(r: &HissBudgetRequest) -> Result<HissBudget, (HissStatus, String)> {
    let mut out = MaybeUninit::uninit();
    let (st, msg) = with_err(|e, n| unsafe { hiss_budget(r, out.as_mut_ptr(), e, n) });
    if st == HissStatus::Ok {
        Ok(unsafe { out.assume_init() })
    } else {
        Err((st, msg))
    }
}

#[track_caller]
fn budget_equals_library(got: &HissBudget, input: &BudgetInput) {
    let want = stiffness_budget(input).unwrap();
    assert_eq!(name(&got.compensator), want.compensator);
    same(got.hprime_s, want.hprime_s, "hprime_s");
    assert_eq!(got.criteria_count, want.criteria.len());
    for (c, w) in got.criteria.iter().zip(&want.criteria) {
        assert_eq!(name(&c.name), w.criterion);
        let kind = match w.kind {
            CriterionKind::Passivity => HISS_CRITERION_PASSIVITY,
            CriterionKind::Stability => HISS_CRITERION_STABILITY,
            CriterionKind::Certificate => HISS_CRITERION_CERTIFICATE,
        };
        assert_eq!(c.kind, kind, "{}", w.criterion);
        same(
            c.max_stiffness_n_per_m,
            or(w.max_stiffness_n_per_m, f64::INFINITY),
            w.criterion,
        );
    }
    for c in &got.criteria[got.criteria_count..] {
        assert_eq!((name(&c.name), c.kind, c.max_stiffness_n_per_m), ("", 0, 0.0));
    }
    let rec = &want.recommended;
    assert_eq!(name(&got.recommended_criterion), rec.criterion.unwrap_or(""));
    same(
        got.recommended_max_stiffness_n_per_m,
        or(rec.max_stiffness_n_per_m, 0.0),
        "recommended",
    );
    same(
        got.recommended_margin_to_exact_zwidth,
        or(rec.margin_to_exact_zwidth, f64::NAN),
        "margin",
    );
}

fn criterion(b: &HissBudget, n: &str) -> f64 {
    b.criteria[..b.criteria_count]
        .iter()
        .find(|c| name(&c.name) == n)
        .unwrap_or_else(|| panic!("no {n}"))
        .max_stiffness_n_per_m
}

/// The defaults are the paper's loop (`BudgetInput::paper`, the CLI's and Python's),
/// and the published criteria are what they are by hand: `2b_d/T = 739 N/m` for
/// Colgate & Schenkel, Gil et al., Hulin et al. (`b_d/(T/2)`) and Abbott & Okamura
/// without a quantum; α ≈ 452.8 N/m (Table 1, docs/ERRATA.md §1); the exact Z-width
/// Jury's closed form.
#[test]
fn budget_defaults_are_the_papers_loop_and_the_criteria_are_right() {
    let r = budget_default();
    assert_eq!(r.device, device(0.285, 0.739, 0.243));
    assert_eq!(r.period_s, 0.002);
    assert_eq!(r.compensator.kind, HISS_COMPENSATOR_NONE);
    assert_eq!(
        (
            r.delay_samples,
            r.wall_damping_ns_per_m,
            r.velocity_filter_hz,
            r.encoder_quantum_m
        ),
        (0, 0.0, 0.0, 0.0)
    );
    let b = c_budget(&r).unwrap();
    budget_equals_library(&b, &BudgetInput::paper());
    assert_eq!(name(&b.compensator), "none");
    assert_eq!(b.hprime_s, -0.001);
    for c in ["colgate-schenkel", "gil-avello-rubio", "hulin", "abbott-okamura"] {
        assert!((criterion(&b, c) - 739.0).abs() < 1e-9, "{c}: {}", criterion(&b, c));
    }
    let jury = passthrough_closed_form_n_per_m(&DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    assert!((criterion(&b, "exact-zwidth") / jury - 1.0).abs() < 1e-9);
    assert!((criterion(&b, "iss-alpha") - 452.8).abs() < 0.005 * 452.8);
    // The weighted envelope b_d/|H'(0)| = 0.739/0.001.
    assert!((criterion(&b, "weighted-envelope") - 739.0).abs() < 1e-9);
    // At C3's weight λ = 0.05·b_d/m_d: (b_d − m_dλ)/|H'(0)| = 0.95·739.
    assert!((criterion(&b, "weighted-c3") - 0.95 * 739.0).abs() < 1e-9);
    assert_eq!(b.criteria_count, 10);
    // A cap is recommended, below the exact Z-width.
    assert!(!name(&b.recommended_criterion).is_empty());
    assert!(b.recommended_max_stiffness_n_per_m > 0.0 && b.recommended_max_stiffness_n_per_m < jury);
    assert!(b.recommended_margin_to_exact_zwidth > 0.0);
    assert_eq!(
        unsafe { CStr::from_ptr(hiss_criterion_kind_name(HISS_CRITERION_CERTIFICATE)) },
        c"certificate"
    );
    assert_eq!(unsafe { CStr::from_ptr(hiss_criterion_kind_name(9)) }, c"unknown");
    assert_eq!(
        unsafe { hiss_budget_request_default(ptr::null_mut()) },
        HissStatus::NullPointer
    );
}

/// Another device, period, delay, compensator, quantum, and a damped filtered wall:
/// still the library's budget to the bit; Abbott & Okamura's `2f_c/Δ` and Hulin's
/// delay term by hand.
#[test]
fn budget_equals_the_library_for_other_loops() {
    let dev = device(0.1, 2.0, 0.05);
    let lib_dev = DeviceParams::new(0.1, 2.0, 0.05).unwrap();
    let period = SamplingPeriod::new(0.001).unwrap();
    // Paper-rounded compensator, one sample of delay, a 10 µm encoder.
    let mut r = budget_default();
    r.device = dev;
    r.period_s = 0.001;
    r.compensator = comp(HISS_COMPENSATOR_PAPER_ROUNDED);
    r.delay_samples = 1;
    r.encoder_quantum_m = 1e-5;
    let b = c_budget(&r).unwrap();
    budget_equals_library(
        &b,
        &BudgetInput {
            device: lib_dev,
            period,
            delay_samples: 1,
            compensator: Some(Compensator::paper_rounded()),
            wall: Wall::default(),
            encoder_quantum_m: 1e-5,
        },
    );
    assert_eq!(name(&b.compensator), "foh-rounded");
    // min(2b_d/T, 2f_c/Δ) = min(4000, 10000); Hulin: b_d/(T/2 + T) = 2/0.0015.
    assert!((criterion(&b, "abbott-okamura") - 4000.0).abs() < 1e-9);
    assert!((criterion(&b, "hulin") - 2.0 / 0.0015).abs() < 1e-9);
    // A custom compensator, a damped wall on a 100 Hz filtered velocity, two samples of
    // delay: no sampled-loop criteria (it models F = k·x only).
    let mut r = budget_default();
    r.device = dev;
    r.period_s = 0.001;
    r.compensator = HissCompensator {
        kind: HISS_COMPENSATOR_CUSTOM,
        zero: 0.2,
        den_z: 0.6,
        den_1: 0.2,
    };
    r.delay_samples = 2;
    r.wall_damping_ns_per_m = 0.3;
    r.velocity_filter_hz = 100.0;
    let b = c_budget(&r).unwrap();
    budget_equals_library(
        &b,
        &BudgetInput {
            device: lib_dev,
            period,
            delay_samples: 2,
            compensator: Some(Compensator::new(0.2, 0.6, 0.2).unwrap()),
            wall: Wall {
                damping_ns_per_m: 0.3,
                velocity: VelocityEstimate::LowPass { cutoff_hz: 100.0 },
            },
            encoder_quantum_m: 0.0,
        },
    );
    assert_eq!(name(&b.compensator), "custom");
    assert_eq!(b.criteria_count, 8);
    // Colgate & Schenkel: 2(b_d − |B|)/T.
    assert!((criterion(&b, "colgate-schenkel") - 2.0 * (2.0 - 0.3) / 0.001).abs() < 1e-9);
    // Beyond 4 samples: no certificate, no recommended cap (NaN, "").
    let mut r = budget_default();
    r.delay_samples = 5;
    let b = c_budget(&r).unwrap();
    budget_equals_library(
        &b,
        &BudgetInput {
            delay_samples: 5,
            ..BudgetInput::paper()
        },
    );
    assert_eq!(name(&b.recommended_criterion), "");
    assert_eq!(b.recommended_max_stiffness_n_per_m, 0.0);
}

#[test]
fn budget_bad_input_names_the_value() {
    type Case = (fn(&mut HissBudgetRequest), HissStatus, &'static [&'static str]);
    let cases: [Case; 7] = [
        (
            |r| r.wall_damping_ns_per_m = f64::NAN,
            HissStatus::InvalidArgument,
            &["wall_damping_ns_per_m = NaN"],
        ),
        (
            |r| r.encoder_quantum_m = -1.0,
            HissStatus::InvalidArgument,
            &["encoder_quantum_m = -1"],
        ),
        (
            |r| r.delay_samples = 51,
            HissStatus::InvalidArgument,
            &["delay_samples = 51", "50"],
        ),
        (
            |r| r.period_s = -0.002,
            HissStatus::InvalidArgument,
            &["period_s = -0.002"],
        ),
        (
            |r| r.device.damping_ns_per_m = f64::NAN,
            HissStatus::InvalidArgument,
            &["damping_ns_per_m = NaN"],
        ),
        (
            |r| r.velocity_filter_hz = f64::NAN,
            HissStatus::InvalidArgument,
            &["velocity_filter_hz = NaN"],
        ),
        (
            |r| r.compensator = comp(9),
            HissStatus::InvalidArgument,
            &["compensator.kind = 9"],
        ),
    ];
    for (edit, want, words) in cases {
        let mut r = budget_default();
        edit(&mut r);
        let (st, msg) = c_budget(&r).unwrap_err();
        assert_eq!(st, want, "{msg}");
        for w in words {
            assert!(msg.contains(w), "{msg:?} should contain {w:?}");
        }
    }
    let r = budget_default();
    let mut out = MaybeUninit::uninit();
    assert_eq!(
        unsafe { hiss_budget(ptr::null(), out.as_mut_ptr(), ptr::null_mut(), 0) },
        HissStatus::NullPointer
    );
    let (st, msg) = with_err(|e, n| unsafe { hiss_budget(&r, ptr::null_mut(), e, n) });
    assert_eq!(st, HissStatus::NullPointer);
    assert!(msg.contains("out"), "{msg}");
}

// ---------------------------------------------------------------------------
// Sampled-loop certificate

fn c_sampled(
    dev: &HissDevice,
    t: f64,
    c: &HissCompensator,
    delay: u32,
    norm: i32,
    ks: &[f64],
) -> Result<(HissSampledCertificate, Vec<HissSampledRate>), (HissStatus, String)> {
    let mut out = MaybeUninit::uninit();
    let blank = HissSampledRate {
        stiffness_n_per_m: -1.0,
        certified: true,
        min_rate_n_per_m_s: 0.0,
        max_rate_n_per_m_s: 0.0,
    };
    let mut rates = vec![blank; ks.len()];
    let (st, msg) = with_err(|e, n| unsafe {
        hiss_sampled_certificate(
            dev,
            t,
            c,
            delay,
            norm,
            ks.as_ptr(),
            rates.as_mut_ptr(),
            ks.len(),
            out.as_mut_ptr(),
            e,
            n,
        )
    });
    if st == HissStatus::Ok {
        Ok((unsafe { out.assume_init() }, rates))
    } else {
        Err((st, msg))
    }
}

/// The C certificate is the library's to the bit, for the Omega.7 at 2 ms and for a
/// compensated loop with a delay on another device; its static limit is the exact
/// Z-width (docs/CERTIFICATE.md §10: the frozen-stiffness certificate is exact), so for
/// pass-through Jury's closed form.
#[test]
fn sampled_certificate_equals_the_library_and_jury() {
    let cases = [
        (
            device(0.285, 0.739, 0.243),
            0.002,
            comp(HISS_COMPENSATOR_NONE),
            0u32,
            HISS_NORMALIZATION_ENERGY_PER_STIFFNESS,
        ),
        (
            device(0.1, 2.0, 0.0),
            0.001,
            comp(HISS_COMPENSATOR_EXACT_FOH),
            1,
            HISS_NORMALIZATION_ENERGY,
        ),
    ];
    for (dev, t, c, d, norm) in cases {
        let lib_dev = DeviceParams::new(dev.mass_kg, dev.damping_ns_per_m, dev.coulomb_n).unwrap();
        let period = SamplingPeriod::new(t).unwrap();
        let ks = [0.0, 50.0, 300.0, 700.0, 1e9];
        let (got, rates) = c_sampled(&dev, t, &c, d, norm, &ks).unwrap();
        let lib_comp = match c.kind {
            HISS_COMPENSATOR_NONE => None,
            _ => Some(Compensator::exact_foh_inverse()),
        };
        let options = TransitionOptions {
            normalization: if norm == HISS_NORMALIZATION_ENERGY {
                Normalization::Energy
            } else {
                Normalization::EnergyPerStiffness
            },
            ..TransitionOptions::default()
        };
        let want = sampled_certificate(lib_dev, period, lib_comp, d as usize, options, &ks).unwrap();
        same(
            got.static_limit_n_per_m,
            or(want.static_limit_n_per_m, f64::INFINITY),
            "static",
        );
        same(got.zwidth_n_per_m, or(want.zwidth_n_per_m, f64::INFINITY), "zwidth");
        same(got.decrease, want.decrease, "decrease");
        assert_eq!(rates.len(), want.rate_boundary.len());
        let mut certified = 0;
        for (g, w) in rates.iter().zip(&want.rate_boundary) {
            same(g.stiffness_n_per_m, w.stiffness_n_per_m, "k");
            assert_eq!(
                g.certified,
                w.max_rate_n_per_m_s.is_some(),
                "k = {}",
                w.stiffness_n_per_m
            );
            same(g.max_rate_n_per_m_s, or(w.max_rate_n_per_m_s, f64::NAN), "max rate");
            same(g.min_rate_n_per_m_s, or(w.min_rate_n_per_m_s, f64::NAN), "min rate");
            if g.certified {
                certified += 1;
                assert!(g.min_rate_n_per_m_s <= 0.0 && g.max_rate_n_per_m_s >= 0.0);
            }
        }
        assert!(certified >= 2, "{certified}");
        // k = 0 and k beyond the static limit are not certified.
        assert!(!rates[0].certified && rates[0].max_rate_n_per_m_s.is_nan());
        assert!(!rates[4].certified);
        if c.kind == HISS_COMPENSATOR_NONE && d == 0 {
            let jury = passthrough_closed_form_n_per_m(&lib_dev, period);
            assert!(
                (got.static_limit_n_per_m / jury - 1.0).abs() < 1e-6,
                "{}",
                got.static_limit_n_per_m
            );
            assert!((got.zwidth_n_per_m / jury - 1.0).abs() < 1e-9);
        }
    }
    // count = 0: both arrays may be NULL, only `out` is written.
    let mut out = MaybeUninit::uninit();
    let dev = device(0.285, 0.739, 0.243);
    let none = comp(HISS_COMPENSATOR_NONE);
    let st = unsafe {
        hiss_sampled_certificate(
            &dev,
            0.002,
            &none,
            0,
            HISS_NORMALIZATION_ENERGY_PER_STIFFNESS,
            ptr::null(),
            ptr::null_mut(),
            0,
            out.as_mut_ptr(),
            ptr::null_mut(),
            0,
        )
    };
    assert_eq!(st, HissStatus::Ok);
    assert!(unsafe { out.assume_init() }.static_limit_n_per_m > 700.0);
}

#[test]
fn sampled_certificate_bad_input_names_the_value() {
    let dev = device(0.285, 0.739, 0.243);
    let none = comp(HISS_COMPENSATOR_NONE);
    let norm = HISS_NORMALIZATION_ENERGY_PER_STIFFNESS;
    let err = |r: Result<_, (HissStatus, String)>| r.map(|_| ()).unwrap_err();
    let (st, msg) = err(c_sampled(&dev, 0.002, &none, 5, norm, &[100.0]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("delay_samples = 5") && msg.contains("at most 4"), "{msg}");
    let (st, msg) = err(c_sampled(&dev, 0.002, &none, 0, norm, &[100.0, f64::NAN]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("stiffness_n_per_m = NaN"), "{msg}");
    let (st, msg) = err(c_sampled(&dev, 0.002, &none, 0, norm, &[-3.0]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("stiffness_n_per_m = -3"), "{msg}");
    let (st, msg) = err(c_sampled(&dev, -0.002, &none, 0, norm, &[]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("period_s = -0.002"), "{msg}");
    let (st, msg) = err(c_sampled(&dev, 0.002, &none, 0, 7, &[]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("normalization = 7"), "{msg}");
    let bad = device(0.285, f64::NAN, 0.0);
    let (st, msg) = err(c_sampled(&bad, 0.002, &none, 0, norm, &[]));
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("damping_ns_per_m = NaN"), "{msg}");
    // NULL: the required structs, and the arrays when count > 0.
    let mut out = MaybeUninit::uninit();
    let mut rate = MaybeUninit::<HissSampledRate>::uninit();
    let k = 100.0;
    let (st, msg) = with_err(|e, n| unsafe {
        hiss_sampled_certificate(
            ptr::null(),
            0.002,
            &none,
            0,
            norm,
            &k,
            rate.as_mut_ptr(),
            1,
            out.as_mut_ptr(),
            e,
            n,
        )
    });
    assert_eq!(st, HissStatus::NullPointer);
    assert!(msg.contains("device"), "{msg}");
    let (st, msg) = with_err(|e, n| unsafe {
        hiss_sampled_certificate(
            &dev,
            0.002,
            &none,
            0,
            norm,
            ptr::null(),
            rate.as_mut_ptr(),
            1,
            out.as_mut_ptr(),
            e,
            n,
        )
    });
    assert_eq!(st, HissStatus::NullPointer);
    assert!(msg.contains("count = 1"), "{msg}");
}
