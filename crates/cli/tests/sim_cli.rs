//! End-to-end checks of `simulate` and `sweep` (`reproduce`: reproduce_cli.rs).
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_haptic-iss"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hiss-sim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn simulate_writes_trace_metrics_and_plots() {
    let out = tmp("simulate");
    let st = bin()
        .args(["simulate", "--controller", "c1", "--scenario", "paper", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    for f in [
        "trace.csv",
        "metrics.json",
        "trace_position.png",
        "trace_forces.png",
        "trace_stiffness.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["controller"], "c1");
    // C1 renders at most α·x at the ~10 N hold (x ≈ 15.9 mm): F_r ≈ 452.8·0.0159 ≈ 7.2 N,
    // an error of about 2.8 N against F_e ≈ 10 N.
    let max_err = m["metrics"]["force_max_error_n"].as_f64().unwrap();
    assert!((2.5..3.2).contains(&max_err), "{max_err}");
    let rows = std::fs::read_to_string(out.join("trace.csv")).unwrap().lines().count();
    assert_eq!(rows, 1 + 9500);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_controller_and_bad_scenario_are_usage_errors_naming_the_value() {
    let o = bin().args(["simulate", "--controller", "c9"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--controller = c9") && e.contains("c2"), "{e}");
    let dir = tmp("badscenario");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("s.toml");
    let text = haptic_iss_sim::scenario::PAPER_TOML.replace("force_limit_n = 12.0", "force_limit_n = -3.0");
    std::fs::write(&f, text).unwrap();
    let o = bin().args(["simulate", "--scenario"]).arg(&f).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("loop.force_limit_n = -3"), "{e}");
    let o = bin()
        .args(["simulate", "--scenario", "no-such-scenario"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_finds_the_sampled_spring_limit_of_pass_through() {
    let out = tmp("sweep");
    let st = bin()
        .args([
            "sweep",
            "--controller",
            "passthrough",
            "--k-min-n-per-m",
            "500",
            "--k-max-n-per-m",
            "1000",
            "--points",
            "21",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let k = r["zwidth"][0]["max_stable_stiffness_n_per_m"].as_f64().unwrap();
    // Linear limit of the frictionless sampled loop ≈ 2 b_d / T = 739 N/m; the grid step is 3.5 %,
    // and within ~1 % of the limit the envelope barely decays (quantised encoder), which the
    // verdict calls "did not decay": allow two grid steps below the limit, none above.
    let limit = 2.0 * 0.739 / 0.002;
    assert!(k <= limit && k >= limit / 1.07, "{k}");
    assert!(out.join("sweep.png").is_file() && out.join("sweep.csv").is_file());
    std::fs::remove_dir_all(&out).unwrap();
}
