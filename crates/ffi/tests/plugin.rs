//! A device plugin (`examples/c/device_plugin.c`, built here as a shared library) loaded
//! with `load_device_plugin` and run in the real-time loop: the fake SDK's hand of 2 N
//! comes to rest on a 1000 N/m wall at x = 2 mm. Bad plugins are refused by name.
//! Timing is not asserted.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, LinearWall, SamplingPeriod};
use haptic_iss_ffi::load_device_plugin;
use haptic_iss_runtime::{LogConfig, LoopHandle, RuntimeConfig, StopReason, Wall};
use std::path::{Path, PathBuf};

mod common;

/// A shared library `lib<name>.so` from `source` (a file or C text).
fn compile(source: &str, name: &str) -> PathBuf {
    common::compile(source, &format!("lib{name}.so"), &["-shared", "-fPIC", "-lm"])
}

#[test]
fn the_example_plugin_drives_the_loop_to_the_walls_equilibrium() {
    let lib = compile("examples/c/device_plugin.c", "device_plugin");
    // SAFETY: our own example plugin.
    let device = unsafe { load_device_plugin(&lib, "hand_force_n=2.0") }.unwrap();
    let mut spec = ControllerSpec::paper(ControllerKind::C2);
    spec.period = SamplingPeriod::new(0.001).unwrap();
    let mut cfg = RuntimeConfig::new(1000.0);
    cfg.max_samples = Some(1500);
    // Generous: a loaded test machine must not trip the watchdog.
    cfg.watchdog_periods = 1000.0;
    cfg.realtime_priority = None;
    cfg.log = LogConfig {
        in_memory: true,
        ..LogConfig::default()
    };
    let wall = Wall::new(AnyEnvironment::Linear(LinearWall::new(1000.0, 0.0).unwrap()), 0.0).unwrap();
    let done = LoopHandle::start(cfg, device, &spec, wall).unwrap().wait().unwrap();
    assert_eq!(done.stop_reason, StopReason::Duration);
    assert_eq!(done.stats.samples, 1500);
    assert_eq!(done.stats.watchdog_trips, 0);
    let last = done.log.last().unwrap();
    // At rest the wall balances the hand: 1000·x = 2 N.
    assert!(
        (last.measured_position_m - 0.002).abs() < 2e-5,
        "{}",
        last.measured_position_m
    );
}

#[test]
fn bad_plugins_are_refused_naming_the_file_and_the_fault() {
    // SAFETY: the loader must fail before running anything.
    let missing = unsafe { load_device_plugin(Path::new("/nonexistent/libnothing.so"), "") }
        .err()
        .unwrap();
    assert!(
        missing.contains("cannot load") && missing.contains("libnothing.so"),
        "{missing}"
    );
    let plain = compile("int hiss_not_a_plugin(void) { return 0; }\n", "not_a_plugin");
    // SAFETY: a library with no initialisers and no entry point.
    let e = unsafe { load_device_plugin(&plain, "") }.err().unwrap();
    assert!(
        e.contains("is not a device plugin") && e.contains("hiss_device_plugin"),
        "{e}"
    );
    let lib = compile("examples/c/device_plugin.c", "device_plugin_args");
    // SAFETY: our own example plugin; its entry point refuses a malformed argument.
    let e = unsafe { load_device_plugin(&lib, "hand_force_n=abc") }.err().unwrap();
    assert!(e.contains("returned 1"), "{e}");
}
