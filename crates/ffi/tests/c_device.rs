//! Builds `examples/c/runtime_device.c` (a fake SDK plugged into the real-time loop as
//! C callbacks) against the static library, runs it and checks what it prints against
//! the static equilibrium of its device: the hand's 2 N held by the 1000 N/m wall that
//! the main thread swapped in during the run, x = 2 mm. Timing is not asserted.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

mod common;
use haptic_iss_ffi::{HISS_STOP_DURATION, HISS_STOP_RUNNING};

#[test]
fn a_c_device_runs_through_the_abi_and_takes_a_live_wall_change() {
    let stdout = common::run_example("examples/c/runtime_device.c", "runtime_device");
    let line = |prefix: &str| common::line(&stdout, prefix);

    let bad = line("error_path ");
    assert_eq!(bad["status"], "3", "{bad:?}");
    assert_eq!(bad["null_handle"], "1");
    assert!(
        bad["message"].contains("rate_hz") && bad["message"].contains("20000"),
        "{bad:?}"
    );
    let spin = line("spin_error ");
    assert_eq!(
        (spin["status"].as_str(), spin["null_handle"].as_str()),
        ("3", "1"),
        "{spin:?}"
    );
    assert!(
        spin["message"].contains("spin_us: got 1000") && spin["message"].contains("below the period 1000 µs"),
        "{spin:?}"
    );

    let fin = line("finished ");
    assert_eq!(fin["status"], "0");
    assert_eq!(fin["samples"], "1500");
    assert_eq!(fin["wall_changes"], "1");
    assert_eq!(fin["watchdog_trips"], "0");
    assert_eq!(fin["fault"], "-1");
    // No fault: every sample was stepped.
    assert_eq!(fin["stepped_samples"], "1500");
    // Stopped by its duration (1500 samples), and running before that.
    assert_eq!(fin["stop_reason"], HISS_STOP_DURATION.to_string());
    assert_eq!(line("running ")["stop_reason"], HISS_STOP_RUNNING.to_string());

    let dev = line("device ");
    assert_eq!((dev["opened"].as_str(), dev["closed"].as_str()), ("1", "1"));
    // The clean stop's zero force was the last write.
    assert_eq!(dev["last_force_n"].parse::<f64>().unwrap(), 0.0);
    // 1000 x = 2 N; the stop's zero-force period adds at most ½(2/0.285)(1 ms)² = 3.5 µm.
    let x: f64 = dev["position_m"].parse().unwrap();
    assert!((x - 0.002).abs() < 2e-5, "x = {x}");
    assert_eq!(line("result ")["ok"], "1");
}
