//! The simulator through the C ABI (`hiss_simulate`), called through the rlib: every
//! field is `haptic_iss_sim::study::simulate_kind`'s record to the bit, for every kind on
//! the paper's scenario and for a scenario file; C1's force error at the paper's 10 N
//! hold is the α-capped spring's, known in closed form; bad input gets a status and a
//! message and leaves `*out` alone.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

mod common;
use common::with_err;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_ffi::*;
use haptic_iss_sim::metrics::Verdict;
use haptic_iss_sim::study::{load_scenario, simulate_kind};
use std::ffi::CString;
use std::ptr;

fn simulate(scenario: &str, kind: &str) -> (HissStatus, String, HissSimulation) {
    let (s, k) = (CString::new(scenario).unwrap(), CString::new(kind).unwrap());
    let mut out = HissSimulation {
        samples: u64::MAX,
        period_s: f64::NAN,
        duration_s: f64::NAN,
        verdict: -1,
        force_rmse_n: f64::NAN,
        force_max_error_n: f64::NAN,
        stored_energy_j: f64::NAN,
        max_penetration_m: f64::NAN,
        max_applied_force_n: f64::NAN,
        time_in_contact_s: f64::NAN,
        growth_rate_per_s: f64::NAN,
        missed_samples: u64::MAX,
        saturated_samples: u64::MAX,
        certificate_monitored: false,
        certificate_checked_samples: u64::MAX,
        certificate_violations: u64::MAX,
    };
    let (st, msg) = with_err(|e, l| unsafe { hiss_simulate(s.as_ptr(), k.as_ptr(), &mut out, e, l) });
    (st, msg, out)
}

fn verdict(v: Verdict) -> i32 {
    match v {
        Verdict::Stable => HISS_VERDICT_STABLE,
        Verdict::Unstable => HISS_VERDICT_UNSTABLE,
        Verdict::Diverged => HISS_VERDICT_DIVERGED,
    }
}

fn assert_is_the_librarys(scenario: &str, kind: ControllerKind, got: &HissSimulation) {
    let (r, _) = simulate_kind(&load_scenario(scenario).unwrap(), kind, false).unwrap();
    let m = &r.metrics;
    let bits = |a: f64, b: f64| a.to_bits() == b.to_bits();
    assert_eq!(got.samples, m.samples, "{}", kind.as_str());
    assert_eq!(got.verdict, verdict(m.verdict));
    assert_eq!(
        (got.missed_samples, got.saturated_samples),
        (m.missed_samples, m.saturated_samples)
    );
    for (field, a, b) in [
        ("period_s", got.period_s, r.period_s),
        ("duration_s", got.duration_s, r.duration_s),
        ("force_rmse_n", got.force_rmse_n, m.force_rmse_n),
        ("force_max_error_n", got.force_max_error_n, m.force_max_error_n),
        ("stored_energy_j", got.stored_energy_j, m.stored_energy_j),
        ("max_penetration_m", got.max_penetration_m, m.max_penetration_m),
        ("max_applied_force_n", got.max_applied_force_n, m.max_applied_force_n),
        ("time_in_contact_s", got.time_in_contact_s, m.time_in_contact_s),
        (
            "growth_rate_per_s",
            got.growth_rate_per_s,
            m.growth_rate_per_s.unwrap_or(f64::NAN),
        ),
    ] {
        assert!(bits(a, b), "{} {field}: {a} vs {b}", kind.as_str());
    }
    assert_eq!(got.certificate_monitored, r.certificate_checked_samples.is_some());
    assert_eq!(
        got.certificate_checked_samples,
        r.certificate_checked_samples.unwrap_or(0)
    );
    assert_eq!(got.certificate_violations, r.certificate_violations.unwrap_or(0));
}

#[test]
fn every_kind_on_the_paper_scenario_is_the_librarys_record() {
    for kind in ControllerKind::ALL {
        let (st, msg, got) = simulate("paper", kind.as_str());
        assert_eq!(st, HissStatus::Ok, "{}: {msg}", kind.as_str());
        assert_is_the_librarys("paper", kind, &got);
        // 19 s at 2 ms, none diverged on the paper's wall.
        assert_eq!(got.samples, 9500, "{}", kind.as_str());
        // The ISS controllers' runs are monitored (C1–C4 and their compensated forms).
        let iss = !matches!(
            kind,
            ControllerKind::PassThrough | ControllerKind::VirtualCoupling | ControllerKind::Fba | ControllerKind::Tdpa
        );
        assert_eq!(got.certificate_monitored, iss, "{}", kind.as_str());
    }
    // C1 caps the rendered stiffness at α: at the hold (≈ 10 N, x ≈ 15.9 mm) it renders
    // about α·x ≈ 7.2 N, so its largest force error is near 2.8 N (docs/SIMULATOR.md).
    let (_, _, c1) = simulate("paper", "c1");
    assert!((2.5..3.2).contains(&c1.force_max_error_n), "{}", c1.force_max_error_n);
    assert_eq!(c1.verdict, HISS_VERDICT_STABLE);
}

#[test]
fn a_scenario_file_runs_as_the_cli_reads_it() {
    let dir = std::env::temp_dir().join(format!("hiss-ffi-simulate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let paper = haptic_iss_sim::scenario::PAPER_TOML;
    assert!(paper.contains("stiffness = 5000.0"));
    let file = dir.join("soft.toml");
    std::fs::write(&file, paper.replacen("stiffness = 5000.0", "stiffness = 2000.0", 1)).unwrap();
    let path = file.to_str().unwrap();
    let (st, msg, got) = simulate(path, "c2");
    assert_eq!(st, HissStatus::Ok, "{msg}");
    assert_eq!(got.samples, 9500);
    // A softer wall: the hand presses deeper than on the paper's (k_e x^1.5 = 10 N).
    let (_, _, paper_run) = simulate("paper", "c2");
    assert!(got.max_penetration_m > paper_run.max_penetration_m);
    assert_is_the_librarys(path, ControllerKind::C2, &got);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_gets_a_status_and_leaves_out_alone() {
    let (st, msg, out) = simulate("no-such-scenario", "c2");
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("no-such-scenario"), "{msg}");
    assert_eq!(out.samples, u64::MAX, "out written on failure");
    let (st, msg, _) = simulate("paper", "c9");
    assert_eq!(st, HissStatus::UnknownKind);
    assert!(msg.contains("controller = \"c9\" is unknown"), "{msg}");
    let k = CString::new("c2").unwrap();
    let mut out = std::mem::MaybeUninit::<HissSimulation>::uninit();
    let (st, _) = with_err(|e, l| unsafe { hiss_simulate(ptr::null(), k.as_ptr(), out.as_mut_ptr(), e, l) });
    assert_eq!(st, HissStatus::NullPointer);
    let s = CString::new("paper").unwrap();
    let (st, _) = with_err(|e, l| unsafe { hiss_simulate(s.as_ptr(), k.as_ptr(), ptr::null_mut(), e, l) });
    assert_eq!(st, HissStatus::NullPointer);
}
