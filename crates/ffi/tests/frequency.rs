//! Discretization, Bode data, the hold's Taylor coefficients and region maps through the
//! C ABI (`hiss_c2d`, `hiss_bode`, `hiss_hold_taylor`, `hiss_region_map`), called
//! through the rlib: each agrees with a closed form known independently of the code (the
//! ZOH of a first-order lag, `|1/(jω + 1)|`, a pure delay, eq 4's `H'(0) = −T/2`), equals
//! the typed library call it wraps, and refuses bad input with a status and a message
//! naming the value.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::{DeviceParams, IssModel, SamplingPeriod};
mod common;
use common::with_err;
use haptic_iss_ffi::*;
use std::mem::MaybeUninit;
use std::ptr;

fn tf(num: &[f64], den: &[f64]) -> HissTransferFunction {
    HissTransferFunction {
        num: num.as_ptr(),
        num_len: num.len(),
        den: den.as_ptr(),
        den_len: den.len(),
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

/// A status and its message.
type Refused = (HissStatus, String);

/// `hiss_c2d` into buffers of 8, the coefficients and the record.
fn c2d(
    model: Option<&HissTransferFunction>,
    t: f64,
    method: i32,
    prewarp: f64,
) -> Result<(Vec<f64>, Vec<f64>, HissC2d), Refused> {
    let (mut num, mut den) = ([0.0; 8], [0.0; 8]);
    let mut out = MaybeUninit::<HissC2d>::uninit();
    let model = model.map_or(ptr::null(), |m| m as *const _);
    let (status, msg) = with_err(|e, n| unsafe {
        hiss_c2d(
            model,
            t,
            method,
            prewarp,
            num.as_mut_ptr(),
            den.as_mut_ptr(),
            8,
            out.as_mut_ptr(),
            e,
            n,
        )
    });
    if status != HissStatus::Ok {
        return Err((status, msg));
    }
    let out = unsafe { out.assume_init() };
    Ok((num[..out.num_len].to_vec(), den[..out.den_len].to_vec(), out))
}

#[test]
fn c2d_of_the_pade_model_is_the_closed_form_zoh_of_a_first_order_lag() {
    // 1/(τs + 1), τ = T/2: the ZOH gives (1 − e^{−T/τ})/(z − e^{−T/τ}) = (1 − e^{−2})/(z − e^{−2}).
    let t = 0.002;
    let (num, den, r) = c2d(None, t, HISS_C2D_ZOH, 0.0).unwrap();
    let e = (-2.0f64).exp();
    let lead = num.len() - 1;
    assert!(num[..lead].iter().all(|c| c.abs() < 1e-15), "{num:?}");
    assert!((num[lead] - (1.0 - e)).abs() < 1e-14, "{num:?}");
    assert_eq!(den.len(), 2);
    assert!((den[0] - 1.0).abs() < 1e-15 && (den[1] + e).abs() < 1e-14, "{den:?}");
    assert!((r.dc_gain - 1.0).abs() < 1e-13, "{}", r.dc_gain);
    // The same model given explicitly: the same result to the bit.
    let model = tf(&[1.0], &[t / 2.0, 1.0]);
    let (num2, den2, _) = c2d(Some(&model), t, HISS_C2D_ZOH, 0.0).unwrap();
    assert_eq!((num2, den2), (num, den));
    // Tustin of 1/(τs + 1): (1 + z⁻¹)/(1 + 2τ/T + (1 − 2τ/T)z⁻¹) = (z + 1)/(2z) at τ = T/2.
    let (num, den, r) = c2d(None, t, HISS_C2D_TUSTIN, 0.0).unwrap();
    assert!((num[0] - 0.5).abs() < 1e-15 && (num[1] - 0.5).abs() < 1e-15, "{num:?}");
    assert!((den[0] - 1.0).abs() < 1e-15 && den[1].abs() < 1e-15, "{den:?}");
    // Its inverse 2z/(z + 1) is causal, with a zero at 0 (stable) and a pole at −1.
    assert!(r.inverse_causal);
    assert_eq!(
        r.inverse_stable, 0,
        "the inverse's pole at z = −1 is not inside the unit circle"
    );
}

#[test]
fn c2d_reports_the_sizes_when_the_buffers_are_short_and_refuses_bad_input() {
    let mut out = MaybeUninit::<HissC2d>::uninit();
    let (status, msg) = with_err(|e, n| unsafe {
        hiss_c2d(
            ptr::null(),
            0.002,
            HISS_C2D_FOH,
            0.0,
            ptr::null_mut(),
            ptr::null_mut(),
            0,
            out.as_mut_ptr(),
            e,
            n,
        )
    });
    assert_eq!(status, HissStatus::BufferTooSmall, "{msg}");
    let out = unsafe { out.assume_init() };
    assert_eq!((out.num_len, out.den_len), (2, 2), "{out:?}");
    assert!(msg.contains("num_out and den_out"), "{msg}");
    for (method, t, prewarp, needles) in [
        (9, 0.002, 0.0, &["method = 9", "HISS_C2D_ZOH"][..]),
        (HISS_C2D_ZOH, 0.002, 50.0, &["prewarp_hz = 50", "only 'tustin'"][..]),
        (HISS_C2D_TUSTIN, 0.002, 400.0, &["prewarp"][..]),
        (HISS_C2D_ZOH, -1.0, 0.0, &["period_s = -1"][..]),
    ] {
        let (status, msg) = c2d(None, t, method, prewarp).unwrap_err();
        assert_eq!(status, HissStatus::InvalidArgument, "{msg}");
        for n in needles {
            assert!(msg.contains(n), "expected '{n}' in: {msg}");
        }
    }
    // 1/(s⁶ + 1) at 2 ms: its coefficients cannot hold the discretized model.
    let sixth = tf(&[1.0], &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let (status, msg) = c2d(Some(&sixth), 0.002, HISS_C2D_ZOH, 0.0).unwrap_err();
    assert_eq!(status, HissStatus::Numerical, "{msg}");
    assert!(msg.contains("coefficients"), "{msg}");
    let empty = tf(&[], &[1.0]);
    let (status, msg) = c2d(Some(&empty), 0.002, HISS_C2D_ZOH, 0.0).unwrap_err();
    assert_eq!(status, HissStatus::InvalidArgument);
    assert!(msg.contains("num_len = 0"), "{msg}");
    let null = HissTransferFunction {
        num: ptr::null(),
        num_len: 2,
        den: [1.0].as_ptr(),
        den_len: 1,
    };
    assert_eq!(
        c2d(Some(&null), 0.002, HISS_C2D_ZOH, 0.0).unwrap_err().0,
        HissStatus::NullPointer
    );
}

fn bode(g: &HissTransferFunction, t: f64, f: &[f64]) -> Result<(Vec<f64>, Vec<f64>), Refused> {
    let (mut mag, mut phase) = (vec![0.0; f.len()], vec![0.0; f.len()]);
    let (status, msg) =
        with_err(|e, n| unsafe { hiss_bode(g, t, f.as_ptr(), f.len(), mag.as_mut_ptr(), phase.as_mut_ptr(), e, n) });
    if status == HissStatus::Ok {
        Ok((mag, phase))
    } else {
        Err((status, msg))
    }
}

#[test]
fn bode_matches_the_closed_forms_of_a_lag_and_of_a_delay() {
    let f = [0.0, 0.1, 1.0, 10.0, 100.0];
    // 1/(s + 1): |G| = 1/√(1 + ω²), ∠G = −atan ω.
    let (mag, phase) = bode(&tf(&[1.0], &[1.0, 1.0]), 0.0, &f).unwrap();
    for ((hz, m), p) in f.iter().zip(&mag).zip(&phase) {
        let w = 2.0 * std::f64::consts::PI * hz;
        assert!((m - (-10.0 * (1.0 + w * w).log10())).abs() < 1e-12, "{hz} Hz: {m}");
        assert!((p + w.atan().to_degrees()).abs() < 1e-10, "{hz} Hz: {p}");
    }
    // z⁻³ at T: 0 dB and −3·360·f·T degrees, unwrapped past −180.
    let t = 0.002;
    let f: Vec<f64> = (0..50).map(|i| 5.0 * f64::from(i)).collect();
    let (mag, phase) = bode(&tf(&[1.0], &[1.0, 0.0, 0.0, 0.0]), t, &f).unwrap();
    for ((hz, m), p) in f.iter().zip(&mag).zip(&phase) {
        assert!(m.abs() < 1e-12, "{hz} Hz: {m}");
        assert!((p + 3.0 * 360.0 * hz * t).abs() < 1e-9, "{hz} Hz: {p}");
    }
    let (status, msg) = bode(&tf(&[1.0], &[1.0, 1.0]), 0.0, &[1.0, -2.0]).unwrap_err();
    assert_eq!(status, HissStatus::InvalidArgument);
    assert!(msg.contains("frequency_hz = -2") && msg.contains(">= 0 Hz"), "{msg}");
    let (status, _) = with_err(|e, n| unsafe {
        hiss_bode(
            &tf(&[1.0], &[1.0]),
            0.0,
            ptr::null(),
            3,
            ptr::null_mut(),
            ptr::null_mut(),
            e,
            n,
        )
    });
    assert_eq!(status, HissStatus::NullPointer);
}

fn hold(t: f64, c: HissCompensator) -> Result<HissHoldTaylor, Refused> {
    let mut out = MaybeUninit::uninit();
    let (status, msg) = with_err(|e, n| unsafe { hiss_hold_taylor(t, &c, out.as_mut_ptr(), e, n) });
    if status == HissStatus::Ok {
        Ok(unsafe { out.assume_init() })
    } else {
        Err((status, msg))
    }
}

#[test]
fn hold_taylor_is_eq_4_without_a_compensator_and_zero_slope_with_the_exact_foh_inverse() {
    let t = 0.002;
    let h = hold(t, comp(HISS_COMPENSATOR_NONE)).unwrap();
    // ZOH·sampler = (1 − e^{−sT})/(sT) = 1 − sT/2 + s²T²/6 − …: H'' = 2·T²/6.
    assert_eq!(h.dc_gain, 1.0);
    assert!((h.hprime_s + t / 2.0).abs() < 1e-18, "{}", h.hprime_s);
    assert!((h.hsecond_s2 - t * t / 3.0).abs() < 1e-18, "{}", h.hsecond_s2);
    let h = hold(t, comp(HISS_COMPENSATOR_EXACT_FOH)).unwrap();
    assert!((h.dc_gain - 1.0).abs() < 1e-14 && h.hprime_s.abs() < 1e-15, "{h:?}");
    // The paper's rounded compensator: H'(0) = −5.75e-3·T (docs/ERRATA.md).
    let h = hold(t, comp(HISS_COMPENSATOR_PAPER_ROUNDED)).unwrap();
    assert!((h.hprime_s / t + 5.75e-3).abs() < 5e-5, "{}", h.hprime_s / t);
    // A compensator with a pole at z = 1 (no Taylor series at s = 0) is refused by the core.
    let pole_at_one = HissCompensator {
        kind: HISS_COMPENSATOR_CUSTOM,
        zero: 0.5,
        den_z: 1.0,
        den_1: -1.0,
    };
    let (status, msg) = hold(t, pole_at_one).unwrap_err();
    assert_eq!(status, HissStatus::InvalidArgument);
    assert!(
        msg.contains("pole -den_1/den_z = 1 is invalid") && msg.contains("inside the unit circle"),
        "{msg}"
    );
    assert!(hold(0.0, comp(HISS_COMPENSATOR_NONE))
        .unwrap_err()
        .1
        .contains("period_s = 0"));
}

fn region_default() -> HissRegionRequest {
    common::default_of(hiss_region_request_default)
}

#[test]
fn region_map_is_the_libraries_conditions_at_the_cell_centres() {
    let mut r = region_default();
    r.resolution = 40;
    let mut grid = HissRegionGrid::default();
    let mut len = 0usize;
    // The size first.
    let (status, _) = with_err(|e, n| unsafe { hiss_region_map(&r, ptr::null_mut(), 0, &mut grid, &mut len, e, n) });
    assert_eq!(status, HissStatus::BufferTooSmall);
    assert_eq!((grid.nk, grid.nr, len), (40, 40, 1600));
    // Fig 12's axes.
    assert_eq!((grid.k_min_n_per_m, grid.k_max_n_per_m), (0.0, 600.0));
    assert_eq!((grid.rate_min_n_per_m_s, grid.rate_max_n_per_m_s), (-2000.0, 2000.0));
    let mut cells = vec![HissConditions::default(); len];
    let (status, msg) =
        with_err(|e, n| unsafe { hiss_region_map(&r, cells.as_mut_ptr(), len, &mut grid, &mut len, e, n) });
    assert_eq!(status, HissStatus::Ok, "{msg}");
    let model = IssModel::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, -0.001).unwrap();
    let mut inside = 0;
    for j in 0..grid.nr {
        for i in 0..grid.nk {
            let k = grid.k_min_n_per_m + (i as f64 + 0.5) * (grid.k_max_n_per_m - grid.k_min_n_per_m) / grid.nk as f64;
            let rate = grid.rate_min_n_per_m_s
                + (j as f64 + 0.5) * (grid.rate_max_n_per_m_s - grid.rate_min_n_per_m_s) / grid.nr as f64;
            let want = model.conditions(k, rate);
            let got = cells[j * grid.nk + i];
            assert_eq!(
                (got.i, got.ii, got.iii, got.iv, got.iss),
                (want.i, want.ii, want.iii, want.iv, want.all_hold()),
                "cell ({i}, {j})"
            );
            inside += usize::from(got.iss);
            // Conditions I and II in closed form (eqs 11, 14): b_eff = b_d + H'(0)·k with
            // H'(0) = −T/2, I = k + b_eff, II = b_eff − m_d.
            let b_eff = 0.739 - 0.001 * k;
            assert!(
                (got.i - (k + b_eff)).abs() < 1e-9 * k.max(1.0),
                "cell ({i}, {j}): {}",
                got.i
            );
            assert!((got.ii - (b_eff - 0.285)).abs() < 1e-12, "cell ({i}, {j}): {}", got.ii);
        }
    }
    assert!((grid.iss_fraction - inside as f64 / len as f64).abs() < 1e-15);
    // Stiffnesses beyond α (≈ 400 N/m at 2 ms) are outside at every rate; small ones at
    // zero rate inside.
    assert!(inside > 0 && inside < len, "{inside}");
    r.resolution = 1;
    let (status, msg) =
        with_err(|e, n| unsafe { hiss_region_map(&r, cells.as_mut_ptr(), len, &mut grid, &mut len, e, n) });
    assert_eq!(status, HissStatus::InvalidArgument);
    assert!(msg.contains("resolution = 1"), "{msg}");
    let mut r = region_default();
    r.k_min_n_per_m = -5.0;
    let (status, msg) =
        with_err(|e, n| unsafe { hiss_region_map(&r, cells.as_mut_ptr(), len, &mut grid, &mut len, e, n) });
    assert_eq!(status, HissStatus::InvalidArgument, "{msg}");
}
