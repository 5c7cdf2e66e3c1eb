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
        // The ladder's top rung sits cap_margin = 5 % below the static limit.
        assert!(
            cap >= 0.95 * zw * (1.0 - 1e-6) && cap < zw,
            "delay {delay}: cap {cap}, Z-width {zw}"
        );
        for c in &r.cells {
            assert_eq!(c.certificate_violations, Some(0), "delay {delay}: {c:?}");
            assert_ne!(c.verdict, Verdict::Diverged, "delay {delay}: {c:?}");
            // Below half the Z-width the compensated loop is well damped: stable. Above it the
            // encoder's 10 µm steps keep a bounded limit cycle near the verdict's 10 mm/s
            // sustain floor (docs/CERTIFICATE.md section 10), which the verdict reads either way
            // from one wall to the next (unstable at 14.5 and 20.8 kN/m, stable at 16.3 kN/m).
            if c.stiffness_n_per_m < 0.5 * zw {
                assert_eq!(c.verdict, Verdict::Stable, "delay {delay}: {c:?}");
            }
        }
    }
}
