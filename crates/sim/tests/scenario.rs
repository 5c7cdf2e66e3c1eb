//! Scenario files: shipped copies, validation messages, determinism.
use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_sim::scenario::{BUILTIN, PAPER_TOML};
use haptic_iss_sim::{simulate, ValidScenario};

#[test]
fn shipped_scenario_files_equal_the_builtins() {
    for (name, text) in BUILTIN {
        let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let shipped = std::fs::read_to_string(&path).unwrap();
        assert_eq!(shipped, text, "scenarios/{name}.toml differs from the built-in");
        ValidScenario::from_toml(text, name).unwrap();
    }
}

fn err(text: &str) -> String {
    ValidScenario::from_toml(text, "test.toml").unwrap_err().0
}

#[test]
fn bad_fields_are_named() {
    let e = err(&PAPER_TOML.replace("duration_s = 19.0", "duration_s = -1.0"));
    assert!(e.contains("duration_s = -1") && e.contains("expected"), "{e}");
    let e = err(&PAPER_TOML.replace("mass_kg = 0.285", "mass_kg = 0.0"));
    assert!(e.contains("device.mass_kg"), "{e}");
    let e = err(&PAPER_TOML.replace("period_s = 0.002", "period_s = nan"));
    assert!(e.contains("loop.period_s"), "{e}");
    let e = err(&PAPER_TOML.replace("gain_m_per_ns = 0.01", "gain_m_per_ns = -0.01"));
    assert!(e.contains("operator.gain_m_per_ns"), "{e}");
    let e = err(&PAPER_TOML.replace("window_end_s = 15.0", "window_end_s = 30.0"));
    assert!(e.contains("metrics.window_end_s"), "{e}");
    let e = err(&PAPER_TOML.replace("encoder_resolution_m = 1e-5", "encoder_resolution_m = 5e-324"));
    assert!(
        e.contains("loop.encoder_resolution_m = 5e-324") && e.contains("finite inverse"),
        "{e}"
    );
    let e = err(&PAPER_TOML.replace("period_s = 0.002", "period_s = 5e-324"));
    assert!(
        e.contains("loop.period_s = 5e-324") && e.contains("1e-6 <= T < 2 s"),
        "{e}"
    );
    let e = err(&PAPER_TOML.replace("[loop]", "[loop]\nbogus = 1"));
    assert!(e.contains("bogus"), "{e}");
    let e = err(&PAPER_TOML.replace("[3.0, 10.0], [15.0, 10.0]", "[15.0, 10.0], [3.0, 10.0]"));
    assert!(e.contains("operator.target_force[3][0]"), "{e}");
    let e = err(&PAPER_TOML.replace(
        "stiffness_n_per_m = 400.0",
        "stiffness_n_per_m = 400.0\ncubic_n_per_m3 = 1e6",
    ));
    assert!(e.contains("rk4"), "{e}");
    assert!(ValidScenario::builtin("nope").unwrap_err().0.contains("paper"));
    // Walls beyond the studies' bounds (their forces overflow the metrics).
    let e = err(&PAPER_TOML.replace("stiffness = 5000.0", "stiffness = 1e308"));
    assert!(
        e.contains("environment.stiffness = 1e308 is invalid") && e.contains("at most 1e9 N/m^n"),
        "{e}"
    );
    let e = err(&PAPER_TOML.replace("damping = 100.0", "damping = 1e300"));
    assert!(e.contains("environment.damping = 1e300") && e.contains("1e6"), "{e}");
    let zwidth = BUILTIN.iter().find(|(n, _)| *n == "zwidth").unwrap().1;
    let e = err(&zwidth.replace("stiffness_n_per_m = 1000.0", "stiffness_n_per_m = 2e9"));
    assert!(
        e.contains("environment.stiffness_n_per_m = 2000000000 is invalid") && e.contains("1e9 N/m"),
        "{e}"
    );
    assert!(ValidScenario::from_toml(
        &zwidth.replace("stiffness_n_per_m = 1000.0", "stiffness_n_per_m = 1e9"),
        "z"
    )
    .is_ok());
    // A hand and a start within a device's, a wall's and the run box's bounds, printed short.
    let e = err(&PAPER_TOML.replace("stiffness_n_per_m = 400.0", "stiffness_n_per_m = 1e300"));
    assert!(e.contains("operator.stiffness_n_per_m = 1e300 is invalid"), "{e}");
    let e = err(&PAPER_TOML.replace("mass_kg = 0.285", "mass_kg = -1e300"));
    assert!(e.contains("device.mass_kg = -1e300 is invalid"), "{e}");
    let e = err(&PAPER_TOML.replace("position_m = -0.005", "position_m = 1e300"));
    assert!(
        e.contains("initial.position_m = 1e300 is invalid") && e.contains("1 m in size"),
        "{e}"
    );
    // The file's key, not the core's field name.
    let e = err(&PAPER_TOML.replace("stiffness = 5000.0", "stiffness = -5"));
    assert!(e.contains("environment.stiffness = -5 is invalid"), "{e}");
    let rk4 = PAPER_TOML.replace(
        "integrator = \"exact\"",
        "integrator = \"rk4\"\nrk4_substeps = 1000000000",
    );
    let e = err(&rk4);
    assert!(
        e.contains("loop.rk4_substeps = 1000000000 is invalid") && e.contains("1 to 1024"),
        "{e}"
    );
}

/// TOML syntax and type errors name the line and show it (some parser messages, such
/// as "duplicate key", name no key).
#[test]
fn toml_errors_show_the_line() {
    let e = err(&PAPER_TOML.replace("seed = 1", "seed = 1\nseed = 2"));
    assert!(
        e.starts_with("test.toml: line ") && e.contains("(`seed = 2`)") && e.contains("duplicate"),
        "{e}"
    );
    let e = err(&PAPER_TOML.replace("duration_s = 19.0", "duration_s = \"long\""));
    assert!(e.contains("(`duration_s = \"long\"`)") && e.contains("f64"), "{e}");
    let long = format!("description = \"{}", "x".repeat(100));
    let e = err(&PAPER_TOML
        .replace("description = \"", &long)
        .replace("retract\"", "retract"));
    assert!(e.contains("…`)"), "a long line is cut: {e}");
}

#[test]
fn runs_are_deterministic_for_a_seed_and_faults_change_them() {
    let faulty = PAPER_TOML.replace(
        "integrator = \"exact\"",
        "integrator = \"exact\"\njitter_fraction = 0.1\nmissed_sample_probability = 0.02\nposition_noise_m = 2e-6",
    );
    let run = |text: &str| {
        let sc = ValidScenario::from_toml(text, "t").unwrap();
        let mut c = AnyController::from_spec(&sc.controller_spec(ControllerKind::C1).unwrap()).unwrap();
        simulate(&sc.setup, &mut c, false).metrics
    };
    let a = run(&faulty);
    assert_eq!(a, run(&faulty));
    assert!(a.missed_samples > 0);
    let b = run(&faulty.replace("seed = 1", "seed = 2"));
    assert_ne!(a.stored_energy_j, b.stored_energy_j);
}

#[test]
fn rk4_path_reproduces_the_exact_paper_run() {
    let rk = PAPER_TOML.replace("integrator = \"exact\"", "integrator = \"rk4\"\nrk4_substeps = 32");
    let run = |text: &str| {
        let sc = ValidScenario::from_toml(text, "t").unwrap();
        let mut c = AnyController::from_spec(&sc.controller_spec(ControllerKind::C2).unwrap()).unwrap();
        simulate(&sc.setup, &mut c, false).metrics
    };
    let (a, b) = (run(PAPER_TOML), run(&rk));
    assert!((a.max_penetration_m - b.max_penetration_m).abs() < 1e-9);
    assert!((a.force_rmse_n - b.force_rmse_n).abs() < 1e-6);
}
