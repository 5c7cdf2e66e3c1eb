//! Builds `examples/c/haptic_loop.c` against the static library with the system C
//! compiler (`cc`, or `$CC`), runs it and checks its output against values known
//! independently of the code: the static equilibrium of the fake device on the
//! Hunt–Crossley wall, the ISS limits re-derived from Table 1 (α of eq 25, the condition-II limit of eq 22),
//! the start-up analyses (the exact Z-width against Jury's closed form and the library's
//! search, the budget's published criteria by hand), and the error paths.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

mod common;
use common::fields;
use haptic_iss_analysis::zwidth::passthrough_closed_form_n_per_m;
use haptic_iss_analysis::{max_stable_stiffness_for_wall_n_per_m, Wall, ZwidthLoop};
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::{DeviceParams, SamplingPeriod};
use std::collections::HashMap;

fn num(f: &HashMap<String, String>, key: &str) -> f64 {
    f.get(key)
        .unwrap_or_else(|| panic!("missing {key} in {f:?}"))
        .parse()
        .unwrap()
}

#[test]
fn c_loop_builds_runs_and_settles_on_the_wall() {
    let stdout = common::run_example("examples/c/haptic_loop.c", "haptic_loop");
    let line = |prefix: &str| common::line(&stdout, prefix);

    assert_eq!(line("haptic_iss ")["version"], env!("CARGO_PKG_VERSION"));
    // The linked library is the one just built: it knows every registered kind.
    let kinds: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.as_str()).collect();
    assert_eq!(line("kinds ")["names"], kinds.join(","));

    // Re-derived from Table 1 for the Omega.7 at 2 ms (docs/ERRATA.md §1).
    let lim = line("limits ");
    assert!((num(&lim, "alpha_n_per_m") - 452.80).abs() < 0.005 * 452.80);
    assert!((num(&lim, "condition2_limit_n_per_m") - 2.0 * (0.739 - 0.285) / 0.002).abs() < 1e-3);
    assert!((num(&lim, "vc_limit_n_per_m") - 739.0).abs() < 1e-3);

    // Start-up analyses. The pass-through Z-width is Jury's closed form (docs/ANALYSIS.md
    // §4), and the library's search to the bit (printed with 17 digits, which round-trip).
    let dev = DeviceParams::OMEGA7;
    let jury = passthrough_closed_form_n_per_m(&dev, SamplingPeriod::PAPER);
    let z = line("zwidth ");
    assert_eq!(z["controller"], "passthrough");
    assert_eq!(z["stable"], "1");
    assert!(
        (num(&z, "max_stiffness_n_per_m") / jury - 1.0).abs() < 1e-9,
        "{z:?} vs {jury}"
    );
    let lib = max_stable_stiffness_for_wall_n_per_m(
        &dev,
        SamplingPeriod::PAPER,
        &ZwidthLoop::PassThrough,
        &Wall::default(),
        0,
    )
    .unwrap()
    .unwrap();
    assert_eq!(num(&z, "max_stiffness_n_per_m").to_bits(), lib.to_bits());
    assert!((num(&z, "iss_alpha_n_per_m") - 452.80).abs() < 0.005 * 452.80);
    // A passive coupling is stable for every wall: INFINITY; k_vc = 0.995·2b_d/T.
    let vc = line("zwidth_vc ");
    assert_eq!(vc["unbounded"], "1");
    assert!((num(&vc, "vc_stiffness_n_per_m") - 0.995 * 739.0).abs() < 1e-9);
    let bad = line("zwidth_bad_delay ");
    assert_eq!(bad["status"], "3");
    assert!(bad["message"].contains("delay_samples = 51"), "{bad:?}");
    // The budget: the published criteria are 2b_d/T = 739 N/m by hand (no delay, no
    // wall damping, no quantum); the exact Z-width is Jury's; the cap lies below it.
    let criteria: HashMap<String, HashMap<String, String>> = stdout
        .lines()
        .filter(|l| l.starts_with("budget "))
        .map(|l| {
            let f = fields(l);
            (f["criterion"].clone(), f)
        })
        .collect();
    for c in ["colgate-schenkel", "gil-avello-rubio", "hulin", "abbott-okamura"] {
        assert!((num(&criteria[c], "max_stiffness_n_per_m") - 739.0).abs() < 1e-9, "{c}");
    }
    assert_eq!(criteria["colgate-schenkel"]["kind"], "passivity");
    assert_eq!(criteria["exact-zwidth"]["kind"], "stability");
    assert!((num(&criteria["exact-zwidth"], "max_stiffness_n_per_m") / jury - 1.0).abs() < 1e-9);
    let rec = line("budget_recommended ");
    assert_eq!(num(&rec, "count") as usize, criteria.len());
    assert!(criteria.contains_key(&rec["criterion"]), "{rec:?}");
    let cap = num(&rec, "max_stiffness_n_per_m");
    assert!(cap > 0.0 && cap < jury, "{rec:?}");
    // The sampled-loop certificate's static limit is the exact Z-width (docs/CERTIFICATE.md §10).
    let s = line("sampled ");
    assert!((num(&s, "static_limit_n_per_m") / jury - 1.0).abs() < 1e-6, "{s:?}");
    assert!((num(&s, "zwidth_n_per_m") / jury - 1.0).abs() < 1e-9, "{s:?}");
    assert_eq!((s["certified_100"].as_str(), s["certified_1e9"].as_str()), ("1", "0"));
    assert!(num(&s, "max_rate_100") > 0.0, "{s:?}");

    // Static equilibrium: operator 2 N = 5000·x^1.5 ⇒ x = (2/5000)^(2/3).
    let x_eq = (2.0f64 / 5000.0).powf(2.0 / 3.0);
    let k_eq = 2.0 / x_eq;
    for kind in ["c1", "c2"] {
        let r = line(&format!("controller={kind} "));
        assert_eq!(num(&r, "steps"), 6000.0);
        assert!(num(&r, "contact_steps") > 5000.0, "{kind}: {r:?}");
        assert!((num(&r, "mean_force_last_s_n") - 2.0).abs() < 0.02, "{kind}: {r:?}");
        assert!(
            (num(&r, "final_position_m") - x_eq).abs() < 0.03 * x_eq,
            "{kind}: {r:?}"
        );
        assert!((num(&r, "k_dis_n_per_m") - k_eq).abs() < 0.05 * k_eq, "{kind}: {r:?}");
        // Bounded: the impact transient stays within a few times the operator force.
        assert!(num(&r, "max_force_n") < 6.0, "{kind}: {r:?}");
        assert_eq!(r["nonfinite"], "0");
    }

    // Three axes, press along z: x and y exactly zero, z the wall force at the last
    // sample (k_dis grows slowly enough there for the rate limit to pass it).
    let m = line("multi_axis ");
    assert_eq!(num(&m, "off_axis_max_n"), 0.0);
    let z_last = 5000.0 * (0.004f64 * 499.0 / 500.0).powf(1.5);
    assert!((num(&m, "z_force_n") - z_last).abs() < 1e-5, "{m:?}");

    // Errors: codes of HissStatus and messages naming the value.
    let bad = line("bad_mass ");
    assert_eq!(bad["status"], "3");
    assert_eq!(bad["handle_null"], "1");
    assert!(
        bad["message"].contains("mass_kg") && bad["message"].contains("-1"),
        "{bad:?}"
    );
    let kind = line("bad_kind ");
    assert_eq!(kind["status"], "4");
    assert!(
        kind["message"].contains("c9") && kind["message"].contains("c2"),
        "{kind:?}"
    );
    assert_eq!(line("null_handle ")["status"], "1");
}

/// `examples/c/identify_device.c`: the chirp played on the fake SDK's device (a
/// frictionless mass-damper, 0.285 kg and 5 N·s/m, integrated in closed form), the fit,
/// and a controller built for the result. The device's own parameters are the reference.
#[test]
fn c_program_identifies_its_device_and_builds_a_controller_for_it() {
    let stdout = common::run_example("examples/c/identify_device.c", "identify_device");
    let line = |prefix: &str| common::line(&stdout, prefix);
    let chirp = line("chirp ");
    assert_eq!(num(&chirp, "samples"), 10_000.0);
    assert_eq!(num(&chirp, "first_force_n"), 0.0, "sin φ(0) = 0");
    let id = line("identified ");
    // A noise-free log of a frictionless device is recovered almost exactly
    // (docs/IDENTIFICATION.md): what is left is the derivative filter's bias.
    assert!((num(&id, "mass_kg") / 0.285 - 1.0).abs() < 1e-3, "{id:?}");
    assert!((num(&id, "damping_ns_per_m") / 5.0 - 1.0).abs() < 2e-3, "{id:?}");
    assert!(num(&id, "coulomb_n").abs() < 2e-3, "{id:?}");
    assert!(num(&id, "relative_error") < 1e-3, "{id:?}");
    assert_eq!((num(&id, "poor_fit"), num(&id, "device_valid")), (0.0, 1.0));
    assert!(
        (num(&id, "rate_hz") - 1000.0).abs() < 1e-6 && num(&id, "cutoff_hz") == 100.0,
        "{id:?}"
    );
    let c = line("controller ");
    assert_eq!(c["name"], "c2");
    assert_eq!(num(&c, "mass_kg"), num(&id, "mass_kg"));
    let bad = line("identify_bad_log ");
    assert_eq!(num(&bad, "status"), 3.0, "HISS_STATUS_INVALID_ARGUMENT");
    assert!(bad["message"].starts_with("force_n[5]: NaN is not finite"), "{bad:?}");
}

/// `examples/c/compare_controllers.c`: every kind on the paper's scenario through
/// `hiss_simulate`, printed with 17 digits: each line is the library's record to the bit.
#[test]
fn c_program_compares_every_controller_in_simulation() {
    let stdout = common::run_example("examples/c/compare_controllers.c", "compare_controllers");
    let sc = haptic_iss_sim::study::load_scenario("paper").unwrap();
    let runs: Vec<&str> = stdout.lines().filter(|l| l.starts_with("run ")).collect();
    assert_eq!(runs.len(), ControllerKind::ALL.len(), "{stdout}");
    for (kind, text) in ControllerKind::ALL.iter().zip(runs) {
        let f = common::line(text, "run ");
        assert_eq!(f["kind"], kind.as_str());
        let (r, _) = haptic_iss_sim::study::simulate_kind(&sc, *kind, false).unwrap();
        let m = &r.metrics;
        assert_eq!(f["verdict"], m.verdict.as_str());
        assert_eq!(num(&f, "samples"), m.samples as f64);
        // %.17g prints a double exactly enough to read it back to the bit.
        for (key, want) in [
            ("rmse_n", m.force_rmse_n),
            ("max_error_n", m.force_max_error_n),
            ("energy_j", m.stored_energy_j),
            ("max_penetration_m", m.max_penetration_m),
        ] {
            assert_eq!(num(&f, key).to_bits(), want.to_bits(), "{} {key}", kind.as_str());
        }
        assert_eq!(num(&f, "violations"), r.certificate_violations.unwrap_or(0) as f64);
    }
    let bad = common::line(&stdout, "simulate_bad_scenario ");
    assert_eq!(num(&bad, "status"), 3.0, "HISS_STATUS_INVALID_ARGUMENT");
    assert!(bad["message"].contains("no-such-scenario"), "{bad:?}");
}

/// `examples/c/discretize.c`: c2d, Bode, the hold's Taylor coefficients and the region
/// map from C, against closed forms: the ZOH of `1/(T/2·s + 1)` is
/// `(1 − e^{−2})/(z − e^{−2})`, its response at `θ = ωT` is that ratio at `z = e^{jθ}`,
/// eq 4's `H'(0) = −T/2` and `H''(0) = T²/3`, and the region's edge at the rate nearest
/// zero lies below the condition-II limit `2(b_d − m_d)/T` (eqs 14, 22).
#[test]
fn c_program_discretizes_plots_and_maps_the_region() {
    let stdout = common::run_example("examples/c/discretize.c", "discretize");
    let t = 0.002;
    let e = (-2.0f64).exp();
    let c = common::line(&stdout, "c2d ");
    assert!((num(&c, "num_last") - (1.0 - e)).abs() < 1e-14, "{c:?}");
    assert_eq!(num(&c, "den0"), 1.0);
    assert!((num(&c, "den1") + e).abs() < 1e-14, "{c:?}");
    assert!((num(&c, "dc_gain") - 1.0).abs() < 1e-13, "{c:?}");
    let b = common::line(&stdout, "bode ");
    let theta = 2.0 * std::f64::consts::PI * num(&b, "f_hz") * t;
    let (re, im) = (theta.cos() - e, theta.sin());
    let mag_db = 20.0 * ((1.0 - e) / re.hypot(im)).log10();
    let phase_deg = -im.atan2(re).to_degrees();
    assert!((num(&b, "magnitude_db") - mag_db).abs() < 1e-10, "{b:?} vs {mag_db}");
    assert!((num(&b, "phase_deg") - phase_deg).abs() < 1e-9, "{b:?} vs {phase_deg}");
    assert!(num(&common::line(&stdout, "bode_dc "), "magnitude_db").abs() < 1e-12);
    let h = common::line(&stdout, "hold ");
    assert!((num(&h, "none_hprime_s") + t / 2.0).abs() < 1e-18, "{h:?}");
    assert!((num(&h, "none_hsecond_s2") - t * t / 3.0).abs() < 1e-18, "{h:?}");
    assert!(num(&h, "foh_hprime_s").abs() < 1e-15, "{h:?}");
    let r = common::line(&stdout, "region ");
    assert_eq!((num(&r, "cells"), num(&r, "nk"), num(&r, "nr")), (3600.0, 60.0, 60.0));
    let fraction = num(&r, "iss_fraction");
    assert!(fraction > 0.0 && fraction < 1.0, "{r:?}");
    // Condition II (eq 14, A = b_d + H'(0)k − m_d > 0 with H'(0) = −T/2) ends the region
    // at k = 2(b_d − m_d)/T whatever the rate; the map's last cell inside lies below it.
    let d = DeviceParams::OMEGA7;
    let condition2 = 2.0 * (d.damping_ns_per_m() - d.mass_kg()) / t;
    let k = num(&r, "k_max_inside_n_per_m");
    assert!(k > 0.0 && k < condition2, "{k} vs {condition2}");
    let bad = common::line(&stdout, "refused ");
    assert_eq!(num(&bad, "status"), 3.0, "HISS_STATUS_INVALID_ARGUMENT");
    assert!(bad["message"].contains("prewarp_hz = 50"), "{bad:?}");
}
