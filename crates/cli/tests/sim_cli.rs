//! End-to-end checks of `simulate`, `sweep`, `faults` and `reproduce`.
mod support;
use support::*;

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
    let m = json_file(&out.join("metrics.json"));
    assert_schema(&m);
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
    assert!(
        e.contains("--controller") && e.contains("c9") && e.contains("c2"),
        "{e}"
    );
    let dir = tmp("badscenario");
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
    let r = json_file(&out.join("sweep.json"));
    assert_schema(&r);
    let k = r["zwidth"][0]["max_stable_stiffness_n_per_m"].as_f64().unwrap();
    // Linear limit of the frictionless sampled loop ≈ 2 b_d / T = 739 N/m; the grid step is 3.5 %,
    // and within ~1 % of the limit the envelope barely decays (quantised encoder), which the
    // verdict calls "did not decay": allow two grid steps below the limit, none above.
    let limit = 2.0 * 0.739 / 0.002;
    assert!(k <= limit && k >= limit / 1.07, "{k}");
    assert!(out.join("sweep.png").is_file() && out.join("sweep.csv").is_file());
    std::fs::remove_dir_all(&out).unwrap();
}

/// `--json` prints the record that the command writes as its JSON file, instead of the text.
#[test]
fn json_flags_print_the_written_record_instead_of_the_text() {
    let out = tmp("json-sweep");
    let v = json(&[
        "sweep",
        "--controllers",
        "passthrough,c4",
        "--stiffness-n-per-m",
        "300,1000",
        "--json",
        "--out",
        s(&out),
    ]);
    assert_schema(&v);
    assert_eq!(v, json_file(&out.join("sweep.json")));
    assert_eq!(v["cells"].as_array().unwrap().len(), 4);
    // Pass-through above 2 b_d / T = 739 N/m is unstable; C4 is not, and keeps its certificate.
    let cell = |c: &str, k: f64| {
        v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["controller"] == c && x["stiffness_n_per_m"] == k)
            .unwrap()
            .clone()
    };
    assert_eq!(cell("passthrough", 300.0)["verdict"], "stable");
    assert_ne!(cell("passthrough", 1000.0)["verdict"], "stable");
    assert!(cell("passthrough", 1000.0)["certificate_violations"].is_null());
    assert_eq!(cell("c4", 1000.0)["verdict"], "stable");
    assert_eq!(cell("c4", 1000.0)["certificate_violations"], 0);

    let out = tmp("json-simulate");
    let m = json(&["simulate", "--controller", "c4", "--json", "--out", s(&out)]);
    assert_eq!(m, json_file(&out.join("metrics.json")));
    assert_eq!(m["certificate_violations"], 0);
}

/// faults.csv names the controller and the fault of each row, as faults.json does.
#[test]
fn faults_rows_carry_names_and_the_c4_margin() {
    let out = tmp("faults");
    let v = json(&[
        "faults",
        "--controller",
        "c4",
        "--controller",
        "c1",
        "--stiffness",
        "5000",
        "--duration-s",
        "5",
        "--json",
        "--out",
        s(&out),
    ]);
    assert_schema(&v);
    assert_eq!(v, json_file(&out.join("faults.json")));
    let csv = std::fs::read_to_string(out.join("faults.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 11);
    let rows = v["rows"].as_array().unwrap();
    for (line, row) in lines[1..].iter().zip(rows) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[0], row["controller"].as_str().unwrap());
        assert_eq!(fields[1], row["fault"].as_str().unwrap());
        let inside = row["within_c4_model_margin"].as_bool().unwrap();
        assert_eq!(fields[15], if inside { "1" } else { "0" });
        if row["controller"] == "c4" && inside {
            assert_eq!(row["certificate_violations"], 0, "{row}");
        }
    }
    let outside = v["faults_outside_c4_model_margin"].as_array().unwrap();
    assert!(outside.iter().any(|f| f == "m_d +30%") && !outside.iter().any(|f| f == "delay 1T"));
}

/// Ctrl-C while a command writes its outputs: the unfinished temporary files are removed,
/// the old outputs stay, and the exit status says interrupted (130).
#[cfg(unix)]
#[test]
fn an_interrupted_simulate_leaves_no_temporary_files() {
    let dir = tmp("interrupted-simulate");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("trace.csv"), "old\n").unwrap();
    // 400 s of the paper's loop: a trace CSV of tens of MB, written for a good fraction
    // of a second after the simulation.
    let paper = include_str!("../../sim/src/builtin/paper.toml");
    assert!(paper.contains("duration_s = 19.0"));
    let scenario = dir.join("long.toml");
    std::fs::write(&scenario, paper.replacen("duration_s = 19.0", "duration_s = 400.0", 1)).unwrap();
    let child = bin()
        .args(["simulate", "--controller", "c1", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let partial = out.join(format!(".trace.csv.tmp-{}", child.id()));
    let t0 = std::time::Instant::now();
    while !partial.exists() {
        assert!(t0.elapsed().as_secs() < 60, "the trace was never begun");
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with the PID of the child this test spawned.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let done = child.wait_with_output().unwrap();
    assert_eq!(
        done.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["trace.csv"], "only the old output is left");
    assert_eq!(std::fs::read_to_string(out.join("trace.csv")).unwrap(), "old\n");
    assert!(String::from_utf8_lossy(&done.stderr).contains("interrupted: removed"));
    let _ = std::fs::remove_dir_all(&dir);
}
