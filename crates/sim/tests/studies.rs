//! The fault matrix and the Z-width sweep as library calls (issue 17): C4 keeps the
//! sampled-loop certificate of the true loop in every fault inside its model margin,
//! the report names the faults outside it, and the sweep of C4 and `c4-foh` to 30 kN/m
//! stays stable (or, for `c4-foh` near its Z-width, bounded) without violations.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss_core::controllers::{C4Config, ControllerKind};
use haptic_iss_sim::faults::{run_fault_matrix, Fault, FaultMatrixRequest, FaultSizes};
use haptic_iss_sim::sweep::{geometric_grid, run_sweep, SweepRequest};
use haptic_iss_sim::{certificate_loop, study, ValidScenario, Verdict};

const C4S: [ControllerKind; 2] = [ControllerKind::C4, ControllerKind::C4Compensated];

/// The paper scenario, shortened to `duration_s` (the press reaches its 10 N hold at 3 s).
fn paper(duration_s: f64) -> ValidScenario {
    let mut s = ValidScenario::builtin("paper").unwrap();
    study::set_duration(&mut s, duration_s).unwrap();
    s
}

#[test]
fn c4_keeps_its_certificate_in_every_fault_inside_its_model_margin() {
    let mut request = FaultMatrixRequest::new(paper(8.0), &FaultSizes::default()).unwrap();
    request.controllers = C4S.to_vec();
    assert!(FaultMatrixRequest::paper()
        .unwrap()
        .controllers
        .contains(&ControllerKind::C4));
    let r = run_fault_matrix(&request).unwrap();
    // The certificate models the device it is built for (tolerance 0), its compensator and
    // up to MAX_CERTIFIED_DELAY_SAMPLES of delay: of the default faults only "none" and the
    // one-sample delay are inside; every other changes the loop it does not model.
    let inside: Vec<&str> = r
        .faults
        .iter()
        .filter(|f| !r.faults_outside_c4_model_margin.contains(f))
        .map(String::as_str)
        .collect();
    assert_eq!(inside, ["none", "delay 1T"]);
    assert_eq!(r.faults_outside_c4_model_margin.len(), r.faults.len() - 2);
    assert_eq!(r.rows.len(), 2 * 11 * 3);
    for row in &r.rows {
        assert_eq!(
            row.within_c4_model_margin,
            inside.contains(&row.fault.as_str()),
            "{row:?}"
        );
        let checked = row.certificate_checked_samples.unwrap();
        assert!(checked > 1000, "{row:?}");
        if row.within_c4_model_margin {
            assert_eq!(row.certificate_violations, Some(0), "{row:?}");
            assert_eq!(row.verdict, Verdict::Stable, "{row:?}");
        }
    }
}

#[test]
fn a_design_error_inside_the_ladders_tolerance_keeps_the_certificate() {
    // C4 built to cover ±2 % of m_d and b_d, designed for a device 2 % off: the true
    // device differs from the design by 1/scale − 1, so +2 % design (true −1.96 %) is
    // inside and −2 % design (true +2.04 %) is just outside.
    let sizes = FaultSizes {
        model_error: 0.02,
        ..FaultSizes::default()
    };
    let mut request = FaultMatrixRequest::new(paper(6.0), &sizes).unwrap();
    request.controllers = vec![ControllerKind::C4];
    request.stiffnesses = vec![5000.0];
    request.faults = vec![
        Fault::None,
        Fault::DesignMass { scale: 1.02 },
        Fault::DesignMass { scale: 0.98 },
        Fault::DesignDamping { scale: 1.02 },
        Fault::DesignDamping { scale: 0.98 },
    ];
    request.c4_model_tolerance = 0.02;
    let r = run_fault_matrix(&request).unwrap();
    assert_eq!(r.faults_outside_c4_model_margin, ["m_d -2%", "b_d -2%"]);
    for row in r.rows.iter().filter(|row| row.within_c4_model_margin) {
        assert_eq!(row.certificate_violations, Some(0), "{row:?}");
    }
}

/// The zwidth scenario's sweep of `kinds` to 30 kN/m (coarse, both ends included) with
/// `delay` samples of computation delay.
fn sweep(kinds: &[ControllerKind], delay: usize) -> haptic_iss_sim::SweepReport {
    let mut scenario = ValidScenario::builtin("zwidth").unwrap();
    scenario.setup.loop_config.compute_delay_samples = delay;
    let request = SweepRequest {
        controllers: kinds.to_vec(),
        stiffnesses_n_per_m: geometric_grid(100.0, 30_000.0, 9),
        ..SweepRequest::new(scenario)
    };
    run_sweep(&request).unwrap()
}

#[test]
fn c4_sweep_is_stable_to_30_kn_per_m_with_and_without_delay() {
    for delay in [0, 1] {
        let r = sweep(&[ControllerKind::C4], delay);
        assert_eq!(r.cells.len(), 9);
        assert!((r.cells.last().unwrap().stiffness_n_per_m - 30_000.0).abs() < 1e-6);
        for c in &r.cells {
            assert_eq!(c.verdict, Verdict::Stable, "delay {delay}: {c:?}");
            assert_eq!(c.certificate_violations, Some(0), "delay {delay}: {c:?}");
        }
        assert!(r.zwidth[0].stable_to_grid_end);
    }
}

#[test]
fn c4_foh_sweep_keeps_the_certificate_and_its_cap_near_the_compensated_z_width() {
    for delay in [0, 1] {
        let r = sweep(&[ControllerKind::C4Compensated], delay);
        let mut scenario = ValidScenario::builtin("zwidth").unwrap();
        scenario.setup.loop_config.compute_delay_samples = delay;
        let spec = study::controller_spec(&scenario, ControllerKind::C4Compensated).unwrap();
        let zw = certificate_loop(&scenario, ControllerKind::C4Compensated, &spec)
            .unwrap()
            .static_limit_n_per_m()
            .unwrap();
        let cap = C4Config::compensated(spec.device, spec.period, spec.compensator, delay, spec.ladder)
            .unwrap()
            .ladder
            .cap_n_per_m();
        // The ladder's top rung sits at most cap_margin = 5 % below the static limit: lower
        // where the device-model margin or the encoder's quantisation noise binds
        // (`LadderOptions`, docs/CERTIFICATE.md section 10).
        assert!(
            cap <= 0.95 * zw * (1.0 + 1e-9) && cap > 0.3 * zw,
            "delay {delay}: cap {cap}, Z-width {zw}"
        );
        for c in &r.cells {
            assert_eq!(c.certificate_violations, Some(0), "delay {delay}: {c:?}");
            // The noise-aware cap keeps the compensated loop quiet on every wall.
            assert_eq!(c.verdict, Verdict::Stable, "delay {delay}: {c:?}");
        }
    }
}

fn matrix(scenario: &str, kinds: &[ControllerKind], ks: &[f64], faults: &[Fault]) -> haptic_iss_sim::FaultMatrixReport {
    let request = FaultMatrixRequest {
        scenario: ValidScenario::builtin(scenario).unwrap(),
        controllers: kinds.to_vec(),
        stiffnesses: ks.to_vec(),
        faults: faults.to_vec(),
        c4_model_tolerance: 0.0,
        monitor_every_iss: true,
    };
    run_fault_matrix(&request).unwrap()
}

#[test]
fn one_sample_delay_shrinks_the_z_width_to_2b_over_3t() {
    // Pass-through on a linear wall: stable for k < 2b_d/(T(1 + 2d)) (Routh–Hurwitz,
    // first order in T): 739 N/m without delay, 246 N/m with d = 1. The zwidth
    // scenario has no friction and no hand damping, so the bound is the device's.
    let faults = [Fault::None, Fault::Delay { samples: 1 }];
    let r = matrix("zwidth", &[ControllerKind::PassThrough], &[150.0, 400.0], &faults);
    let verdict = |f: &str, k: f64| r.row("passthrough", f, k).unwrap().verdict;
    assert_eq!(verdict("none", 150.0), Verdict::Stable);
    assert_eq!(verdict("none", 400.0), Verdict::Stable);
    assert_eq!(verdict("delay 1T", 150.0), Verdict::Stable);
    assert_ne!(verdict("delay 1T", 400.0), Verdict::Stable);
    assert!(r.rows.iter().all(|row| row.certificate_violations.is_none()));
}

#[test]
fn saturation_and_missed_samples_act_as_specified() {
    let faults = [
        Fault::None,
        Fault::Saturation { limit_n: 8.0 },
        Fault::Missed { probability: 0.05 },
    ];
    let n = ValidScenario::builtin("paper").unwrap().setup.loop_config.samples() as f64;
    let r = matrix("paper", &[ControllerKind::C2], &[5000.0], &faults);
    let sat = r.row("c2", "saturation 8 N", 5000.0).unwrap();
    // The press reaches about 10 N on the indicator, so an 8 N amplifier saturates
    // and never applies more than 8 N.
    assert!(sat.max_applied_force_n <= 8.0 + 1e-12, "{sat:?}");
    assert!(sat.saturated_samples > 0);
    assert!(r.row("c2", "none", 5000.0).unwrap().max_applied_force_n > 8.0);
    // Missed samples: binomial(n, 0.05), within 5 standard deviations.
    let missed = r.row("c2", "missed 5%", 5000.0).unwrap().missed_samples as f64;
    let sd = (n * 0.05 * 0.95).sqrt();
    assert!((missed - 0.05 * n).abs() < 5.0 * sd, "{missed} of {n}");
    assert_eq!(r.row("c2", "none", 5000.0).unwrap().missed_samples, 0);
}

#[test]
fn c1_follows_alpha_when_designed_for_a_wrong_device() {
    // α grows with b_d and shrinks with m_d (condition II: k < 2(b_d − m_d)/T), so C1
    // designed for +30 % b_d (or −30 % m_d) renders a stiffer wall and tracks the
    // 5000 N/m^1.5 environment better; +30 % m_d (−30 % b_d) does worse.
    let faults = FaultSizes::default().faults().unwrap();
    let r = matrix("paper", &[ControllerKind::C1], &[5000.0], &faults[..1]);
    let design: Vec<Fault> = faults
        .iter()
        .copied()
        .filter(|f| f.short().len() == 2 || *f == Fault::None)
        .collect();
    let r2 = matrix("paper", &[ControllerKind::C1], &[5000.0], &design);
    let rmse = |f: &str| r2.row("c1", f, 5000.0).unwrap().force_rmse_n;
    assert_eq!(r.rows[0].force_rmse_n, rmse("none"));
    assert!(rmse("m_d +30%") > rmse("none"));
    assert!(rmse("m_d -30%") < rmse("none"));
    assert!(rmse("b_d +30%") < rmse("none"));
    assert!(rmse("b_d -30%") > rmse("none"));
    assert!(r2.rows.iter().all(|row| row.bounded));
}

/// At most 100 initial velocities a sweep (each multiplies every run), checked by the
/// library for every front-end before anything runs; 100 are taken.
#[test]
fn a_sweep_takes_at_most_100_initial_velocities() {
    let request = |n: usize| SweepRequest {
        controllers: vec![ControllerKind::PassThrough],
        stiffnesses_n_per_m: vec![100.0],
        initial_velocities_m_per_s: vec![0.01; n],
        ..SweepRequest::new(ValidScenario::builtin("zwidth").unwrap())
    };
    let e = run_sweep(&request(101)).unwrap_err();
    assert_eq!(
        e,
        study::StudyError::Input(
            "initial_velocity_m_per_s given 101 values is invalid, expected at most 100 values".into()
        )
    );
    assert!(run_sweep(&request(100)).is_ok());
}
