//! Moving the wall's surface while the device is in contact: the step of the surface is
//! not a velocity of the hand, so neither the velocity estimate nor the environment
//! force's damping term spikes.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, LinearWall, SamplingPeriod};
use haptic_iss_runtime::{Actuation, Device, DeviceError, LogConfig, LoopHandle, Reading, RuntimeConfig, Wall};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

const RATE_HZ: f64 = 1000.0;
/// The device holds still here, m.
const X_M: f64 = 0.010;
const K: f64 = 1000.0;
const B: f64 = 50.0;

/// A device that never moves; counts its reads.
struct Still(Arc<AtomicU64>);

impl Device for Still {
    fn name(&self) -> &'static str {
        "still"
    }
    fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
        Ok(())
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        self.0.fetch_add(1, Ordering::Relaxed);
        Ok(Reading {
            position_m: X_M,
            device_time_s: 0.0,
        })
    }
    fn write(&mut self, _: &Actuation<'_>) -> Result<(), DeviceError> {
        Ok(())
    }
    fn close(&mut self) {}
}

fn wall(position_m: f64) -> Wall {
    Wall::new(AnyEnvironment::Linear(LinearWall::new(K, B).unwrap()), position_m).unwrap()
}

#[test]
fn moving_the_surface_under_a_still_device_is_no_velocity_and_no_damping_impulse() {
    let mut spec = ControllerSpec::paper(ControllerKind::PassThrough);
    spec.period = SamplingPeriod::from_rate_hz(RATE_HZ).unwrap();
    let mut cfg = RuntimeConfig::new(RATE_HZ);
    cfg.realtime_priority = None;
    cfg.watchdog_periods = 1000.0;
    cfg.force_limit_n = 1000.0;
    cfg.max_samples = Some(400);
    cfg.log = LogConfig {
        in_memory: true,
        ..LogConfig::default()
    };
    let reads = Arc::new(AtomicU64::new(0));
    let handle = LoopHandle::start(cfg, Still(Arc::clone(&reads)), &spec, wall(0.0)).unwrap();
    // Once the loop is running, move the surface 1 mm towards the device, then 3 mm back.
    while reads.load(Ordering::Relaxed) < 50 {
        std::thread::sleep(Duration::from_millis(1));
    }
    handle.params().set_wall(wall(0.001));
    while reads.load(Ordering::Relaxed) < 150 {
        std::thread::sleep(Duration::from_millis(1));
    }
    handle.params().set_wall(wall(-0.002));
    let done = handle.wait().unwrap();
    assert_eq!(done.stats.wall_changes, 2);
    let rows = &done.log;
    assert_eq!(rows.len(), 400);
    let mut seen = [false; 3];
    for r in rows {
        // The device is still: v = 0 at every sample, across both moves.
        assert!(
            r.velocity_estimate_m_per_s.abs() < 1e-9,
            "sample {}: v = {} m/s for a device that never moves",
            r.sample,
            r.velocity_estimate_m_per_s
        );
        // F_e = k·x_h with x_h the penetration into whichever wall was in force:
        // 10 mm (surface at 0), 9 mm (at 1 mm), 12 mm (at −2 mm); no damping term.
        let i = [0.010, 0.009, 0.012]
            .iter()
            .position(|x| (r.measured_position_m - x).abs() < 1e-12)
            .unwrap_or_else(|| panic!("sample {}: x_h = {}", r.sample, r.measured_position_m));
        seen[i] = true;
        let expected = K * [0.010, 0.009, 0.012][i];
        assert!(
            (r.env_force_n - expected).abs() < 1e-6,
            "sample {}: F_e = {} N, expected {expected} N",
            r.sample,
            r.env_force_n
        );
    }
    assert_eq!(seen, [true; 3], "all three walls were rendered");
}

/// A surface is placed where a reading can be: within the bound of
/// `Sample::is_valid`, which the message names. Farther out, every reading's
/// penetration failed that test and the loop latched a reading fault at its first sample.
#[test]
fn a_surface_beyond_a_readings_bound_is_refused_naming_it() {
    let bound = haptic_iss_core::DeviceParams::MAX_RECORDED_POSITION_M;
    let env = AnyEnvironment::Linear(LinearWall::new(K, B).unwrap());
    for ok in [0.0, -bound, bound, 0.25] {
        assert_eq!(Wall::new(env, ok).unwrap().position_m(), ok);
    }
    for bad in [-1e300, bound * (1.0 + f64::EPSILON), f64::NAN, f64::INFINITY] {
        let e = Wall::new(env, bad).unwrap_err();
        assert_eq!(e.field, "wall.position_m");
        assert_eq!(e.expected, format!("a position of at most {bound} m in size"), "{bad}");
    }
}
