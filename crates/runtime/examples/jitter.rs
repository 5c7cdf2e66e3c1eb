//! The loop's timing on this machine: the `sim` device (the paper scenario's device and
//! hand, C2) at 1 kHz and at 4 kHz for 10 s each, asking for SCHED_FIFO.
//!
//! ```text
//! cargo run --release -p haptic-iss-runtime --example jitter [-- SECONDS [SPIN_FRACTION [READ_US]]]
//! ```
//!
//! `SPIN_FRACTION` sets the loop's spin before each deadline as a share of the period at
//! each rate (`RuntimeConfig::spin_us`; default `DEFAULT_SPIN_FRACTION`); `READ_US` makes
//! the device's `read` busy-wait that long, as a slow device SDK call would.
//!
//! Each rate runs twice: quiet, and with a second thread that hands the loop a new wall
//! every 10 ms and a new controller every 100 ms (live parameters at 100 Hz, as a slow
//! client re-parameterising a local servo loop would), so the two rows show whether the
//! hand-over costs the loop its deadlines.
//!
//! Prints one Markdown row per run: achieved rate, jitter `|Δt − T|` p50/p99/max,
//! misses (late samples + skipped deadlines, and their share of all deadlines), watchdog
//! trips, longest step, the
//! changes applied and the scheduling class granted; docs/RUNTIME.md quotes a run. The
//! targets of issue 21 are p99 ≤ 100 µs and misses ≤ 0.1 %, where a miss is a late
//! sample or a deadline skipped after a stall: the example says whether each run met them.

use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::SamplingPeriod;
use haptic_iss_core::{AnyEnvironment, LinearWall};
use haptic_iss_runtime::{
    Actuation, Device, DeviceError, LoopHandle, Reading, RuntimeConfig, Scheduling, SimDevice, Wall,
};
use haptic_iss_sim::ValidScenario;
use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seconds: f64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("SECONDS = {s} is invalid, expected a number of seconds"))?,
        None => 10.0,
    };
    let spin_fraction: Option<f64> = match std::env::args().nth(2) {
        Some(s) => match s.parse::<f64>() {
            Ok(f) if (0.0..1.0).contains(&f) => Some(f),
            _ => {
                return Err(format!("SPIN_FRACTION = {s} is invalid, expected a share of the period in [0, 1)").into())
            }
        },
        None => None,
    };
    let read_us: f64 = match std::env::args().nth(3) {
        Some(s) => match s.parse::<f64>() {
            Ok(us) if us.is_finite() && us >= 0.0 => us,
            _ => return Err(format!("READ_US = {s} is invalid, expected a finite time >= 0 µs").into()),
        },
        None => 0.0,
    };
    let paper = ValidScenario::builtin("paper")?;
    println!("| rate | live changes | samples | achieved rate | jitter p50 | p99 | max | misses (late + skipped) | watchdog trips | max step | changes applied | scheduling | targets |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (rate_hz, live) in [(1000.0, false), (1000.0, true), (4000.0, false), (4000.0, true)] {
        let sc = SimDevice::retimed(&paper, rate_hz)?;
        let samples = (seconds * rate_hz).round() as u64;
        let device = SlowRead {
            inner: SimDevice::new(&sc, samples)?,
            read: Duration::from_secs_f64(read_us * 1e-6),
        };
        let spec = sc.controller_spec(ControllerKind::C2)?;
        let mut cfg = RuntimeConfig::new(rate_hz);
        cfg.force_limit_n = sc.setup.loop_config.force_limit_n;
        cfg.max_samples = Some(samples);
        cfg.spin_us = spin_fraction.map(|f| f * 1e6 / rate_hz);
        let wall = Wall::new(sc.setup.environment, 0.0)?;
        let handle = LoopHandle::start(cfg, device, &spec, wall)?;
        if let Some(w) = handle.scheduling().warning() {
            eprintln!("{w}");
        }
        let changer = live.then(|| {
            let params = handle.params().clone();
            let (c2, c1) = (spec, sc.controller_spec(ControllerKind::C1));
            std::thread::spawn(move || {
                let mut i = 0u64;
                while params.is_running() {
                    std::thread::sleep(Duration::from_millis(10));
                    // Stiffer and softer walls in turn; every tenth change a new controller.
                    let k = if i % 2 == 0 { 1000.0 } else { 1200.0 };
                    if let Ok(w) = LinearWall::new(k, 0.0).map(AnyEnvironment::Linear) {
                        if let Ok(w) = Wall::new(w, 0.0) {
                            params.set_wall(w);
                        }
                    }
                    if i % 10 == 9 {
                        let next = if (i / 10) % 2 == 0 { c1.as_ref().ok() } else { Some(&c2) };
                        if let Some(spec) = next {
                            let _ = params.set_controller(spec);
                        }
                    }
                    i += 1;
                }
            })
        });
        let done = handle.wait()?;
        if let Some(t) = changer {
            let _ = t.join();
        }
        let s = done.stats;
        // A stall of many periods is one late sample and the deadlines skipped after it.
        let missed = s.deadline_misses + s.skipped_deadlines;
        let miss_share = missed as f64 / (s.samples + s.skipped_deadlines).max(1) as f64;
        let met = s.jitter_us.p99 <= 100.0 && miss_share <= 0.001;
        let sched = match &done.scheduling {
            Scheduling::Fifo { priority } => format!("SCHED_FIFO {priority}"),
            Scheduling::Normal { .. } => "normal".to_string(),
        };
        println!(
            "| {:.0} Hz | {} | {} | {:.3} Hz | {:.1} µs | {:.1} µs | {:.1} µs | {} + {} ({:.3} %) | {} | {:.1} µs | {} walls, {} controllers | {} | {} |",
            rate_hz,
            if live { "100 Hz" } else { "none" },
            s.samples,
            s.achieved_rate_hz,
            s.jitter_us.p50,
            s.jitter_us.p99,
            s.jitter_us.max,
            s.deadline_misses,
            s.skipped_deadlines,
            100.0 * miss_share,
            s.watchdog_trips,
            s.max_step_ns as f64 / 1e3,
            s.wall_changes,
            s.controller_changes,
            sched,
            if met { "met" } else { "missed" },
        );
    }
    Ok(())
}

/// The sim device with a `read` that busy-waits `read` first, as a slow SDK call would.
struct SlowRead {
    inner: SimDevice,
    read: Duration,
}

impl Device for SlowRead {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError> {
        self.inner.open(period)
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        let start = Instant::now();
        while start.elapsed() < self.read {
            std::hint::spin_loop();
        }
        self.inner.read()
    }
    fn write(&mut self, actuation: &Actuation<'_>) -> Result<(), DeviceError> {
        self.inner.write(actuation)
    }
    fn close(&mut self) {
        self.inner.close()
    }
}
