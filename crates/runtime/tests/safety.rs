//! The loop's logic with a scripted device: the watchdog latching a fault and the force
//! zero until reset, the NaN guard, and parameters applied at sample boundaries.
//!
//! Timing is not asserted: the watchdog's bound is 50 periods (100 ms) and the injected
//! stall 300 ms, so neither a loaded machine nor the stall's own wake-up decides a test.
//! The script counts samples from the first one that sees the loop's [`Params`] (the test
//! hands them over after `start` returns), so it does not depend on when that happens.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, LinearWall, SamplingPeriod};
use haptic_iss_runtime::{
    Actuation, Device, DeviceError, FaultKind, LoopHandle, Params, Reading, RuntimeConfig, StopReason, Wall,
};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

const RATE_HZ: f64 = 500.0;
/// A slow call: within the watchdog's 100 ms by 45 ms, and two of them in a row beyond
/// the hold bound `(1 + 50)·T` = 102 ms whatever the machine's load.
const SLOW_MS: u64 = 55;
/// Penetration the device holds, m.
const X_M: f64 = 0.01;

/// What the script does at one sample (relative to the first that sees the params).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    StallRead,
    StallWrite,
    /// A read or write within the watchdog's bound, but slow: [`SLOW_MS`].
    SlowRead,
    SlowWrite,
    NanReading,
    Stale,
    ResetInRead,
    WallInRead(f64),
    WallInWrite(f64),
    ControllerLimitInRead(f64),
    Stop,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Written {
    /// Relative sample (None before the params were seen).
    rel: Option<u64>,
    force_n: f64,
    env_force_n: f64,
}

struct Scripted {
    params: Arc<OnceLock<Params>>,
    base: Option<u64>,
    reads: u64,
    script: Vec<(u64, Action)>,
    written: Arc<Mutex<Vec<Written>>>,
}

impl Scripted {
    fn action(&self, phase_write: bool) -> Option<Action> {
        let rel = self.rel()?;
        self.script.iter().find_map(|&(at, a)| {
            let in_write = matches!(a, Action::StallWrite | Action::SlowWrite | Action::WallInWrite(_));
            (at == rel && in_write == phase_write).then_some(a)
        })
    }
    fn rel(&self) -> Option<u64> {
        self.base.map(|b| self.reads - 1 - b)
    }
}

fn wall(k: f64) -> Wall {
    Wall::new(AnyEnvironment::Linear(LinearWall::new(k, 0.0).unwrap()), 0.0).unwrap()
}

impl Device for Scripted {
    fn name(&self) -> &'static str {
        "scripted"
    }
    fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
        Ok(())
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        self.reads += 1;
        if self.base.is_none() && self.params.get().is_some() {
            self.base = Some(self.reads - 1);
        }
        let reading = Reading {
            position_m: X_M,
            device_time_s: 0.0,
        };
        let Some(params) = self.params.get() else {
            return Ok(reading);
        };
        match self.action(false) {
            Some(Action::StallRead) => std::thread::sleep(Duration::from_millis(300)),
            Some(Action::SlowRead) => std::thread::sleep(Duration::from_millis(SLOW_MS)),
            Some(Action::NanReading) => {
                return Ok(Reading {
                    position_m: f64::NAN,
                    ..reading
                })
            }
            Some(Action::Stale) => return Err(DeviceError::Stale),
            Some(Action::ResetInRead) => params.reset_fault(),
            Some(Action::WallInRead(k)) => params.set_wall(wall(k)),
            Some(Action::ControllerLimitInRead(f)) => {
                let mut spec = spec();
                spec.force_limit_n = f;
                params.set_controller(&spec).unwrap();
            }
            Some(Action::Stop) => params.request_stop(),
            _ => {}
        }
        Ok(reading)
    }
    fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
        self.written.lock().unwrap().push(Written {
            rel: self.rel(),
            force_n: a.force_n,
            env_force_n: a.env_force_n,
        });
        if let (Some(params), Some(action)) = (self.params.get(), self.action(true)) {
            match action {
                Action::StallWrite => std::thread::sleep(Duration::from_millis(300)),
                Action::SlowWrite => std::thread::sleep(Duration::from_millis(SLOW_MS)),
                Action::WallInWrite(k) => params.set_wall(wall(k)),
                _ => {}
            }
        }
        Ok(())
    }
    fn close(&mut self) {}
}

fn spec() -> ControllerSpec {
    let mut s = ControllerSpec::paper(ControllerKind::PassThrough);
    s.period = SamplingPeriod::from_rate_hz(RATE_HZ).unwrap();
    s
}

struct Run {
    /// Force and environment force written at each relative sample 0, 1, … (the clean
    /// stop's zero write last, with the relative index of the last sample).
    by_rel: Vec<Written>,
    finished: haptic_iss_runtime::Finished<Scripted>,
}

fn run(script: Vec<(u64, Action)>) -> Run {
    let params = Arc::new(OnceLock::new());
    let written = Arc::new(Mutex::new(Vec::new()));
    let device = Scripted {
        params: Arc::clone(&params),
        base: None,
        reads: 0,
        script,
        written: Arc::clone(&written),
    };
    let mut cfg = RuntimeConfig::new(RATE_HZ);
    cfg.watchdog_periods = 50.0;
    cfg.realtime_priority = None;
    // A bound on the run should the script's stop never come.
    cfg.max_samples = Some(20_000);
    cfg.log.in_memory = true;
    let handle = LoopHandle::start(cfg, device, &spec(), wall(1000.0)).unwrap();
    assert!(params.set(handle.params().clone()).is_ok());
    let finished = handle.wait().unwrap();
    let by_rel: Vec<Written> = written
        .lock()
        .unwrap()
        .iter()
        .filter(|w| w.rel.is_some())
        .copied()
        .collect();
    Run { by_rel, finished }
}

/// The force written at relative sample `rel` (by the loop, not the clean stop).
fn force_at(r: &Run, rel: u64) -> f64 {
    r.by_rel.iter().find(|w| w.rel == Some(rel)).unwrap().force_n
}

#[test]
fn a_stalled_read_trips_the_watchdog_and_the_force_is_zero_until_reset() {
    let r = run(vec![
        (5, Action::StallRead),
        (20, Action::ResetInRead),
        (30, Action::Stop),
    ]);
    assert_eq!(r.finished.stop_reason, StopReason::Requested);
    // k = 1000 N/m at 1 cm: passthrough renders 10 N.
    for rel in 0..5 {
        assert_eq!(force_at(&r, rel), 10.0, "sample {rel}");
    }
    // Found before the write: zero from the stalled sample itself, through the sample
    // in which the reset was asked for (it applies at the next boundary).
    for rel in 5..=20 {
        assert_eq!(force_at(&r, rel), 0.0, "sample {rel}");
    }
    for rel in 21..=30 {
        assert_eq!(force_at(&r, rel), 10.0, "sample {rel}");
    }
    let st = &r.finished.stats;
    assert_eq!(st.watchdog_trips, 1);
    assert_eq!(st.fault, None, "cleared by the reset");
    assert!(st.max_read_ns >= 300_000_000);
    // The step statistics cover the samples that were stepped: all but the 16 under the
    // fault, whose log rows show no step.
    assert_eq!(st.stepped_samples, st.samples - 16);
    let log = &r.finished.log;
    assert_eq!(log.len() as u64, st.samples, "no row dropped");
    assert!(log.iter().filter(|row| row.fault).all(|row| row.step_ns == 0));
    let stepped: Vec<u64> = log.iter().filter(|row| !row.fault).map(|row| row.step_ns).collect();
    assert_eq!(stepped.len() as u64, st.stepped_samples);
    let sum: u64 = stepped.iter().sum();
    assert_eq!(st.mean_step_ns, sum as f64 / stepped.len() as f64);
    assert_eq!(st.max_step_ns, stepped.iter().copied().max().unwrap());
    // The clean stop's write: zero.
    assert_eq!(r.by_rel.last().unwrap().force_n, 0.0);
}

#[test]
fn a_stalled_write_zeroes_the_force_from_the_next_sample() {
    let r = run(vec![(5, Action::StallWrite), (40, Action::Stop)]);
    for rel in 0..=5 {
        assert_eq!(force_at(&r, rel), 10.0, "sample {rel}");
    }
    for rel in 6..=40 {
        assert_eq!(force_at(&r, rel), 0.0, "sample {rel}: latched without a reset");
    }
    let fault = r.finished.stats.fault.unwrap();
    assert_eq!(fault.kind, FaultKind::WriteOverrun);
    assert!(fault.duration_ns >= 300_000_000);
}

/// Writes and reads each within the watchdog's bound hold the force 110 ms together,
/// beyond `(1 + watchdog_periods)·T`, sample after sample: at the second such hold the
/// fault is latched before the write, which writes 0. (Each call was timed alone, so this
/// held the force unnoticed.) One such hold alone, a stall, is a deadline miss only.
#[test]
fn calls_that_overrun_together_trip_the_hold_watchdog_at_the_second_long_hold() {
    let once = run(vec![(5, Action::SlowWrite), (6, Action::SlowRead), (12, Action::Stop)]);
    assert!((0..=12).all(|rel| force_at(&once, rel) == 10.0));
    assert_eq!(once.finished.stats.fault, None);
    assert!(once.finished.stats.deadline_misses >= 1);
    let mut script = vec![(5, Action::SlowWrite), (15, Action::Stop)];
    for rel in 6..=7 {
        script.extend([(rel, Action::SlowRead), (rel, Action::SlowWrite)]);
    }
    let r = run(script);
    for rel in 0..=6 {
        assert_eq!(force_at(&r, rel), 10.0, "sample {rel}");
    }
    for rel in 7..=15 {
        assert_eq!(force_at(&r, rel), 0.0, "sample {rel}: latched");
    }
    let st = &r.finished.stats;
    let fault = st.fault.unwrap();
    assert_eq!((fault.kind, fault.sample), (FaultKind::HoldOverrun, st.samples - 9));
    assert!(fault.duration_ns >= 2 * SLOW_MS * 1_000_000, "{fault:?}");
    assert_eq!(st.watchdog_trips, 1);
}

#[test]
fn a_nan_reading_and_a_stale_sample_latch_a_fault_with_zero_force() {
    for (action, kind) in [
        (Action::NanReading, FaultKind::NonFiniteReading),
        (Action::Stale, FaultKind::StaleSample),
    ] {
        let r = run(vec![(3, action), (8, Action::Stop)]);
        assert!(r
            .by_rel
            .iter()
            .all(|w| w.force_n.is_finite() && w.env_force_n.is_finite()));
        assert_eq!(force_at(&r, 2), 10.0);
        for rel in 3..=8 {
            assert_eq!(force_at(&r, rel), 0.0, "{action:?} sample {rel}");
        }
        let fault = r.finished.stats.fault.unwrap();
        assert_eq!(fault.kind, kind);
        assert_eq!(r.finished.stats.watchdog_trips, 1);
        // The log shows no position where none was read, and one wherever one was.
        let log = &r.finished.log;
        assert!(
            log.iter().any(|row| row.fault && row.measured_position_m.is_nan()),
            "{action:?}"
        );
        assert!(log
            .iter()
            .filter(|row| !row.fault)
            .all(|row| row.measured_position_m.is_finite()));
    }
}

#[test]
fn parameters_changed_inside_a_sample_apply_from_the_next_boundary() {
    let r = run(vec![
        (10, Action::WallInRead(1500.0)),
        (20, Action::WallInWrite(500.0)),
        (30, Action::ControllerLimitInRead(2.0)),
        (40, Action::Stop),
    ]);
    let f = |rel| force_at(&r, rel);
    let e = |rel: u64| r.by_rel.iter().find(|w| w.rel == Some(rel)).unwrap().env_force_n;
    // Each sample renders one wall, the one in force at its start.
    for rel in 0..=10 {
        assert_eq!((f(rel), e(rel)), (10.0, 10.0), "sample {rel}");
    }
    for rel in 11..=20 {
        assert_eq!((f(rel), e(rel)), (15.0, 15.0), "sample {rel}");
    }
    for rel in 21..=30 {
        assert_eq!((f(rel), e(rel)), (5.0, 5.0), "sample {rel}");
    }
    // The new controller saturates at 2 N; the wall stays.
    for rel in 31..=40 {
        assert_eq!((f(rel), e(rel)), (2.0, 5.0), "sample {rel}");
    }
    let st = &r.finished.stats;
    assert_eq!((st.wall_changes, st.controller_changes), (2, 1));
    assert_eq!(st.watchdog_trips, 0);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let start = |cfg: RuntimeConfig| {
        let device = Scripted {
            params: Arc::new(OnceLock::new()),
            base: None,
            reads: 0,
            script: vec![],
            written: Arc::new(Mutex::new(Vec::new())),
        };
        LoopHandle::start(cfg, device, &spec(), wall(1000.0)).err().unwrap().0
    };
    let with = |f: &dyn Fn(&mut RuntimeConfig)| {
        let mut c = RuntimeConfig::new(RATE_HZ);
        c.realtime_priority = None;
        f(&mut c);
        start(c)
    };
    assert!(with(&|c| c.rate_hz = 20_000.0).contains("rate_hz: got 20000"));
    assert!(with(&|c| c.rate_hz = f64::NAN).contains("rate_hz: got NaN"));
    assert!(with(&|c| c.force_limit_n = f64::INFINITY).contains("force_limit_n: got inf"));
    assert!(with(&|c| c.watchdog_periods = 0.0).contains("watchdog_periods: got 0"));
    // The spin is checked against the period of the rate the loop runs at, set last.
    for bad in [1000.0 / RATE_HZ * 1000.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = with(&|c| c.spin_us = Some(bad));
        let period_us = 1e6 / RATE_HZ;
        assert!(
            e.contains(&format!("spin_us: got {bad}")) && e.contains(&format!("below the period {period_us} µs")),
            "{e}"
        );
    }
    let mut c = RuntimeConfig::new(1000.0);
    c.spin_us = Some(990.0);
    c.rate_hz = 4000.0;
    assert!(c.validate().unwrap_err().0.contains("spin_us: got 990"));
    c.spin_us = None;
    assert!(c.validate().is_ok(), "the default spin follows the rate");
    assert!(with(&|c| c.realtime_priority = Some(0)).contains("realtime_priority: got 0"));
    // A controller designed for another period.
    let mut c = RuntimeConfig::new(1000.0);
    c.realtime_priority = None;
    assert!(start(c).contains("controller period_s: got 0.002"));
}

/// The sim device in the real-time loop gives the offline simulation's metrics to the
/// bit: the paper's hand, a force source (whose profile the operator reads once a sample),
/// and the force source with the velocity low-pass (one gain formula for both loops).
#[test]
fn the_sim_device_in_the_loop_is_the_simulation_to_the_bit() {
    use haptic_iss_runtime::SimDevice;
    use haptic_iss_sim::metrics::VerdictConfig;
    use haptic_iss_sim::{simulate, ValidScenario};
    for (name, filter_hz) in [("paper", None), ("force-source", None), ("force-source", Some(40.0))] {
        // The first 1.6 s of each (both make contact within the first second).
        let mut sc = ValidScenario::builtin(name).unwrap();
        sc.setup.loop_config.duration_s = 1.6;
        sc.setup.loop_config.velocity_filter_hz = filter_hz;
        sc.setup.verdict = VerdictConfig::for_window(1.0, 1.6);
        let spec = sc.controller_spec(ControllerKind::C2).unwrap();
        let mut controller = haptic_iss_core::controllers::AnyController::from_spec(&spec).unwrap();
        let offline = simulate(&sc.setup, &mut controller, false).metrics;
        let samples = SimDevice::scenario_samples(&sc);
        let device = SimDevice::new(&sc, samples).unwrap();
        let mut cfg = RuntimeConfig::new(1.0 / sc.period.seconds());
        cfg.realtime_priority = None;
        cfg.force_limit_n = sc.setup.loop_config.force_limit_n;
        cfg.velocity_filter_hz = filter_hz;
        // No watchdog trip on a loaded machine: a trip would change the forces.
        cfg.watchdog_periods = 1e4;
        let wall = Wall::new(sc.setup.environment, 0.0).unwrap();
        let done = LoopHandle::start(cfg, device, &spec, wall).unwrap().wait().unwrap();
        assert_eq!(done.stop_reason, StopReason::DeviceFinished, "{name}");
        assert_eq!(done.stats.samples, samples, "{name}");
        assert_eq!(done.controller, "c2");
        let live = done.device.metrics();
        assert!(
            offline.contact_samples > 200,
            "{name}: the cut keeps a contact: {offline:?}"
        );
        assert_eq!(live, offline, "{name}, filter {filter_hz:?}");
    }
}

/// A stop asked for while the sim device runs: the clean stop's zero write ends the run,
/// it is not a sample of the simulation (the device simulated one more sample, which the
/// metrics counted, with 0 N the loop never commanded).
#[test]
fn the_clean_stops_zero_write_is_not_a_simulated_sample() {
    use haptic_iss_runtime::SimDevice;
    use haptic_iss_sim::ValidScenario;
    let sc = ValidScenario::builtin("paper").unwrap();
    let spec = sc.controller_spec(ControllerKind::C2).unwrap();
    let device = SimDevice::new(&sc, SimDevice::scenario_samples(&sc)).unwrap();
    let mut cfg = RuntimeConfig::new(1.0 / sc.period.seconds());
    cfg.realtime_priority = None;
    cfg.watchdog_periods = 1e4;
    let handle = LoopHandle::start(cfg, device, &spec, Wall::new(sc.setup.environment, 0.0).unwrap()).unwrap();
    while handle.stats().samples < 50 {
        std::thread::sleep(Duration::from_millis(5));
    }
    handle.params().request_stop();
    let done = handle.wait().unwrap();
    assert_eq!(done.stop_reason, StopReason::Requested);
    assert!(done.stats.samples >= 50);
    assert_eq!(done.device.samples(), done.stats.samples);
    assert_eq!(done.device.metrics().samples, done.stats.samples);
}

/// A device whose `read` takes 1.2 periods: every deadline has passed when the sample
/// ends, so no sample after the first is preceded by the tenth-of-a-period sleep, and
/// each one counts as a short sleep (the warning of real-time throttling).
#[test]
fn samples_that_overrun_are_counted_as_short_sleeps() {
    struct Slow;
    impl Device for Slow {
        fn name(&self) -> &'static str {
            "slow"
        }
        fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
            Ok(())
        }
        fn read(&mut self) -> Result<Reading, DeviceError> {
            std::thread::sleep(Duration::from_secs_f64(1.2 / RATE_HZ));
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
    let mut cfg = RuntimeConfig::new(RATE_HZ);
    cfg.watchdog_periods = 1e4;
    cfg.realtime_priority = None;
    cfg.max_samples = Some(20);
    let done = LoopHandle::start(cfg, Slow, &spec(), wall(1000.0))
        .unwrap()
        .wait()
        .unwrap();
    let s = done.stats;
    assert_eq!(s.samples, 20);
    assert_eq!(s.short_sleeps, 19, "{s:?}");
    assert_eq!(
        s.deadline_misses, 20,
        "every sample ended after the next deadline: {s:?}"
    );
    assert_eq!(s.watchdog_trips, 0);
}

/// A panic in the device's (or a controller's) code on the loop thread: the loop still
/// writes a zero force and closes the device, stops running at once, and `wait` says the
/// thread panicked (it used to leave the last force on the device and `running` true).
#[test]
fn a_panic_on_the_loop_thread_still_zeroes_the_force_and_stops() {
    struct Panics {
        reads: u64,
        written: Arc<Mutex<Vec<f64>>>,
        closed: Arc<Mutex<bool>>,
    }
    impl Device for Panics {
        fn name(&self) -> &'static str {
            "panics"
        }
        fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
            Ok(())
        }
        fn read(&mut self) -> Result<Reading, DeviceError> {
            self.reads += 1;
            assert!(self.reads < 50, "the driver's bug at sample 50");
            Ok(Reading {
                position_m: X_M,
                device_time_s: 0.0,
            })
        }
        fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
            self.written.lock().unwrap().push(a.force_n);
            Ok(())
        }
        fn close(&mut self) {
            *self.closed.lock().unwrap() = true;
        }
    }
    let (written, closed) = (Arc::new(Mutex::new(Vec::new())), Arc::new(Mutex::new(false)));
    let device = Panics {
        reads: 0,
        written: Arc::clone(&written),
        closed: Arc::clone(&closed),
    };
    let mut cfg = RuntimeConfig::new(RATE_HZ);
    cfg.watchdog_periods = 1e4;
    cfg.realtime_priority = None;
    let handle = LoopHandle::start(cfg, device, &spec(), wall(1000.0)).unwrap();
    let t0 = std::time::Instant::now();
    while handle.is_running() {
        assert!(t0.elapsed() < Duration::from_secs(10), "still running after the panic");
        std::thread::sleep(Duration::from_millis(5));
    }
    let err = match handle.wait() {
        Ok(_) => panic!("a panicked loop finished cleanly"),
        Err(e) => e.0,
    };
    assert!(
        err.contains("panicked") && err.contains("the driver's bug at sample 50"),
        "{err}"
    );
    assert!(err.contains("a zero force was written"), "{err}");
    let w = written.lock().unwrap();
    // 49 samples rendered the wall (10 N at 1000 N/m, 10 mm), then the zero.
    assert_eq!(w.len(), 50, "{w:?}");
    assert!(w[..49].iter().all(|&f| f > 9.0), "{w:?}");
    assert_eq!(w[49], 0.0);
    assert!(*closed.lock().unwrap());
}

/// A finite but absurd reading (1e306 m: its velocity (x − x_prev)/T overflows; 2 km
/// and −1e10 m: beyond a reading's 1e3 m) is a bad reading: the fault latches and the force is zero from that sample on,
/// where the infinite wall force used to reach the controller and the device.
#[test]
fn an_absurd_finite_reading_latches_a_fault() {
    struct Jumps {
        to_m: f64,
        reads: u64,
        written: Arc<Mutex<Vec<(f64, f64)>>>,
    }
    impl Device for Jumps {
        fn name(&self) -> &'static str {
            "jumps"
        }
        fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
            Ok(())
        }
        fn read(&mut self) -> Result<Reading, DeviceError> {
            self.reads += 1;
            let position_m = if self.reads < 20 { X_M } else { self.to_m };
            Ok(Reading {
                position_m,
                device_time_s: 0.0,
            })
        }
        fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
            self.written.lock().unwrap().push((a.force_n, a.env_force_n));
            Ok(())
        }
        fn close(&mut self) {}
    }
    for to_m in [1e306, 2e3, -1e10] {
        let written = Arc::new(Mutex::new(Vec::new()));
        let mut cfg = RuntimeConfig::new(RATE_HZ);
        cfg.watchdog_periods = 1e4;
        cfg.realtime_priority = None;
        cfg.max_samples = Some(40);
        let device = Jumps {
            to_m,
            reads: 0,
            written: Arc::clone(&written),
        };
        let done = LoopHandle::start(cfg, device, &spec(), wall(1000.0))
            .unwrap()
            .wait()
            .unwrap();
        let fault = done.stats.fault.expect("a fault latched");
        assert_eq!((fault.kind, fault.sample), (FaultKind::NonFiniteReading, 19), "{to_m}");
        let w = written.lock().unwrap();
        assert!(w[..19].iter().all(|&(f, _)| f > 9.0), "{w:?}");
        assert!(w[19..].iter().all(|&(f, fe)| f == 0.0 && fe.is_finite()), "{w:?}");
    }
}

/// A write that ends the run (the device's scenario is over) completes its sample: it
/// is counted, timed and logged like every other (it used to be counted only).
#[test]
fn the_sample_whose_write_ends_the_run_is_logged_and_timed() {
    struct Ends(u64);
    impl Device for Ends {
        fn name(&self) -> &'static str {
            "ends"
        }
        fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
            Ok(())
        }
        fn read(&mut self) -> Result<Reading, DeviceError> {
            Ok(Reading {
                position_m: X_M,
                device_time_s: 0.0,
            })
        }
        fn write(&mut self, _: &Actuation<'_>) -> Result<(), DeviceError> {
            self.0 += 1;
            if self.0 == 10 {
                Err(DeviceError::Finished)
            } else {
                Ok(())
            }
        }
        fn close(&mut self) {}
    }
    let mut cfg = RuntimeConfig::new(RATE_HZ);
    cfg.watchdog_periods = 1e4;
    cfg.realtime_priority = None;
    cfg.log.in_memory = true;
    let done = LoopHandle::start(cfg, Ends(0), &spec(), wall(1000.0))
        .unwrap()
        .wait()
        .unwrap();
    assert_eq!(done.stop_reason, StopReason::DeviceFinished);
    assert_eq!(done.stats.samples, 10);
    assert_eq!(done.stats.stepped_samples, 10);
    assert_eq!(done.log.len(), 10);
    assert_eq!(done.log[9].sample, 9);
}

/// `set_duration_s`: `round(d · rate)` samples; half a period is the shortest run (one
/// sample), anything shorter or not a finite positive time is refused by name, and an
/// astronomically long one saturates.
#[test]
fn a_duration_is_a_whole_number_of_samples_and_at_least_one() {
    let mut cfg = RuntimeConfig::new(500.0);
    cfg.set_duration_s(1.0).unwrap();
    assert_eq!(cfg.max_samples, Some(500));
    cfg.set_duration_s(0.001).unwrap(); // half of T = 2 ms rounds up to one sample
    assert_eq!(cfg.max_samples, Some(1));
    cfg.set_duration_s(1e308).unwrap();
    assert_eq!(cfg.max_samples, Some(u64::MAX));
    for bad in [0.0009, 0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = cfg.set_duration_s(bad).unwrap_err().0;
        assert!(e.starts_with("duration_s = "), "{bad}: {e}");
    }
    assert!(cfg
        .set_duration_s(0.0009)
        .unwrap_err()
        .0
        .contains("at least half a period (0.001 s at 500 Hz)"));
    // A bad rate is named as the rate, in short form, not blamed on the duration
    // ("duration_s = 0.1 is invalid, expected at least half a period (NaN s at NaN Hz)").
    for (rate, shown) in [(f64::NAN, "NaN"), (0.0, "0"), (5e-324, "5e-324"), (1e300, "1e300")] {
        let mut cfg = RuntimeConfig::new(rate);
        let e = cfg.set_duration_s(0.1).unwrap_err().0;
        assert!(
            e.starts_with(&format!("invalid rate_hz: got {shown}, expected")),
            "{rate}: {e}"
        );
    }
    let mut cfg = RuntimeConfig::new(1000.0);
    cfg.force_limit_n = -1e300;
    let e = cfg.validate().unwrap_err().0;
    assert!(e.contains("got -1e300"), "{e}");
}
