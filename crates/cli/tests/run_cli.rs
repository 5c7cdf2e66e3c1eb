//! End-to-end checks of `run`: the sim device against `simulate`, the log file, and
//! bad flags. Timing figures are not asserted (they belong to the jitter example).

mod support;
use std::path::PathBuf;
use support::*;

/// The paper scenario cut to its first 2.4 s (contact is made after about 1 s).
fn short_paper(dir: &std::path::Path) -> PathBuf {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper.toml")).unwrap();
    let text = text
        .replace("duration_s = 19.0", "duration_s = 2.4")
        .replace("window_start_s = 4.0", "window_start_s = 1.2")
        .replace("window_end_s = 15.0", "window_end_s = 2.4");
    assert!(text.contains("duration_s = 2.4") && text.contains("window_end_s = 2.4"));
    let p = dir.join("short.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn json_of(out: &std::process::Output) -> serde_json::Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn run_on_the_sim_device_gives_simulates_force_rmse_and_writes_its_log() {
    let dir = tmp("sim");
    let scenario = short_paper(&dir);
    let log = dir.join("log.csv");
    let live = json_of(
        &bin()
            .args([
                "run",
                "--device",
                "sim",
                "--controller",
                "c2",
                "--json",
                "--realtime-priority",
                "0",
            ])
            // A loaded test machine must not trip the watchdog: a trip zeroes the force.
            .args(["--watchdog-periods", "1000", "--scenario"])
            .arg(&scenario)
            .arg("--log")
            .arg(&log)
            .output()
            .unwrap(),
    );
    let offline = json_of(
        &bin()
            .args(["simulate", "--controller", "c2", "--json", "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(dir.join("sim"))
            .output()
            .unwrap(),
    );
    assert_eq!(live["device"], "sim");
    assert_eq!(live["controller"], "c2");
    assert_eq!(live["stop_reason"], "duration");
    assert_eq!(live["samples"], 1200);
    assert_eq!(live["watchdog_trips"], 0);
    for key in ["achieved_rate_hz", "deadline_misses", "max_step_ns"] {
        assert!(live[key].is_number(), "{key}");
    }
    for p in ["p50", "p99", "max"] {
        assert!(live["jitter_us"][p].as_f64().unwrap() >= 0.0);
    }
    let (a, b) = (
        live["metrics"]["force_rmse_n"].as_f64().unwrap(),
        offline["metrics"]["force_rmse_n"].as_f64().unwrap(),
    );
    assert!(b > 0.0 && offline["metrics"]["contact_samples"].as_u64().unwrap() > 300);
    // Within 5 % is the bound; with no trip the loop is the simulation exactly.
    assert!((a - b).abs() <= 0.05 * b, "run {a} N, simulate {b} N");
    assert_eq!(live["metrics"], offline["metrics"]);

    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..3],
        ["t_s", "measured_position_m", "velocity_estimate_m_per_s"]
    );
    assert_eq!(lines.count(), 1200);
}

#[test]
fn bad_flags_are_named_and_exit_2() {
    let log_dir = std::env::temp_dir().join(format!("hiss-run-logdir-{}", std::process::id()));
    std::fs::create_dir_all(&log_dir).unwrap();
    let log_dir = log_dir.to_string_lossy().into_owned();
    let cases: [(&[&str], &str); 9] = [
        (
            &["--rate-hz", "20000"],
            "--rate-hz = 20000 is invalid, expected a rate from 500 to 10000 Hz",
        ),
        (
            &["--rate-hz", "0"],
            "--rate-hz = 0 is invalid, expected a rate from 500",
        ),
        (&["--rate-hz", "nan"], "--rate-hz = NaN is invalid"),
        (&["--log", &log_dir], "it is a directory"),
        (&["--duration-s=-1"], "--duration-s = -1"),
        (&["--device", "udp"], "--peer"),
        (&["--watchdog-periods", "0"], "--watchdog-periods: got 0"),
        // The paper scenario's period is 2 ms.
        (
            &["--spin-us", "2000"],
            "--spin-us: got 2000, expected a time >= 0 µs and below the period 2000 µs",
        ),
        (&["--spin-us", "nan"], "--spin-us: got NaN"),
    ];
    for (flags, needle) in cases {
        let out = bin().arg("run").args(flags).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(needle), "{flags:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&log_dir);
}

/// `run --device c`: the example plugin (examples/c/device_plugin.c, built here as a
/// shared library) drives the loop; its hand of 2 N comes to rest on the paper's
/// Hunt–Crossley wall (k_e = 5000 N/m^1.5) at x = (2/5000)^(2/3) = 5.43 mm.
#[test]
fn run_on_a_device_plugin_rests_at_the_walls_equilibrium() {
    let dir = tmp("plugin");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let lib = dir.join("libdevice_plugin.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = std::process::Command::new(&cc)
        .args([
            "-std=c99", "-Wall", "-Wextra", "-Werror", "-O1", "-shared", "-fPIC", "-I",
        ])
        .arg(root.join("crates/ffi/include"))
        .arg(root.join("examples/c/device_plugin.c"))
        .args(["-lm", "-o"])
        .arg(&lib)
        .status()
        .unwrap();
    assert!(built.success(), "C compilation of the plugin failed");
    let log = dir.join("log.csv");
    let args = [
        "run",
        "--device",
        "c",
        "--device-lib",
        s(&lib),
        "--device-args",
        "hand_force_n=2.0",
        "--controller",
        "c2",
        "--rate-hz",
        "1000",
        "--duration-s",
        "1.5",
        "--realtime-priority",
        "0",
        "--watchdog-periods",
        "1000",
        "--log",
        s(&log),
        "--json",
    ];
    let v = json_of(&run(&args));
    assert_schema(&v);
    assert_eq!(v["device"], "c");
    assert_eq!(v["samples"], 1500);
    assert_eq!(v["watchdog_trips"], 0);
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "measured_position_m").unwrap();
    let last: f64 = lines.last().unwrap().split(',').nth(col).unwrap().parse().unwrap();
    let rest = (2.0f64 / 5000.0).powf(2.0 / 3.0);
    assert!((last - rest).abs() < 2e-5, "{last} vs {rest}");
    // A library that is not a plugin, and a missing --device-lib, are refused by name.
    let e = usage_error(&["run", "--device", "c", "--duration-s", "0.1"]);
    assert!(e.contains("--device-lib"), "{e}");
    let e = usage_error(&[
        "run",
        "--device",
        "c",
        "--device-lib",
        s(&dir.join("missing.so")),
        "--duration-s",
        "0.1",
    ]);
    assert!(e.contains("--device-lib") && e.contains("missing.so"), "{e}");
}

/// Ctrl-C stops the loop as its duration would: the run's record is printed, its log
/// written whole, and the process ends normally, long before the scenario's 19 s.
#[cfg(unix)]
#[test]
fn an_interrupt_stops_the_loop_cleanly_and_keeps_the_log() {
    let dir = tmp("interrupt");
    let log = dir.join("log.csv");
    let child = bin()
        .args(["run", "--device", "sim", "--scenario", "paper", "--json"])
        .args(["--realtime-priority", "0", "--watchdog-periods", "1000", "--log"])
        .arg(&log)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The temporary log file appears when the loop starts.
    let partial = dir.join(format!(".log.csv.partial-{}", child.id()));
    let t0 = std::time::Instant::now();
    while !partial.exists() {
        assert!(t0.elapsed().as_secs() < 20, "the loop never started");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with the PID of the child this test spawned.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    assert!(t0.elapsed().as_secs() < 15, "the paper's 19 s ran to the end");
    let record = json_of(&out);
    assert_eq!(record["stop_reason"], "requested");
    let samples = record["samples"].as_u64().unwrap();
    // 19 s at 2 ms is 9500 samples; half a second or more ran.
    assert!((100..9500).contains(&samples), "{samples} samples");
    let text = std::fs::read_to_string(&log).unwrap();
    assert_eq!(
        text.lines().count() as u64,
        samples + 1,
        "header and one row per sample"
    );
    assert!(!partial.exists());
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
}
