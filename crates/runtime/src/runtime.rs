//! The loop thread, its configuration, its live parameters and its handle.
//!
//! # One sample
//!
//! 1. Wait for the deadline `t₀ + n·T` (sleep, then spin: [`crate::timing`]).
//! 2. At the boundary, take what another thread handed over since the last sample: a
//!    fault reset, a new [`Wall`], a new controller (each a wait-free read of a triple
//!    buffer; the setter built the controller, so the loop only copies it).
//! 3. `read` the device; `x_h = x − wall position`; velocity `v(n) = (x_h(n) − x_h(n−1))/T`
//!    (0 at the first sample and after a reset; `x_h(n−1)` in the frame of the wall now
//!    in force, so that moving the surface is not a velocity), optionally low-passed as in the
//!    simulator; `F_e(n)` from the wall.
//! 4. Step the controller on `(x_h, v, F_e)`; clamp to `±force_limit_n`; a non-finite
//!    output becomes 0.
//! 5. `write` the force.
//!
//! # Safety
//!
//! A `read`, controller step or `write` longer than `watchdog_periods·T`, a force held
//! longer than `(1 + watchdog_periods)·T` at two writes in a row, a stale
//! sample (`DeviceError::Stale`), a failed device call or a non-finite reading latch
//! a [`Fault`]: the force is 0 from then on (from this sample when found before its
//! write, else from the next), and the controller is not stepped, until
//! [`Params::reset_fault`]; the reset restarts the controller and the velocity
//! estimate from rest. Every stop (duration, request, device finished, peer gone)
//! writes a zero force before closing the device, unless the device is gone.

use crate::device::{Actuation, Device, DeviceError, Wall};
use crate::log::{LogConfig, LogRow, LogWriter};
use crate::stats::{bump, Fault, FaultKind, SharedStats, Stats};
use crate::timing::{enter_realtime, wait_until, Scheduling};
use haptic_iss_core::controllers::{AnyController, ControllerSpec};
use haptic_iss_core::{Controller, Environment, Sample, SamplingPeriod};
use serde::Serialize;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Slowest rate of the loop, Hz.
pub const MIN_RATE_HZ: f64 = 500.0;
/// Fastest rate of the loop, Hz.
pub const MAX_RATE_HZ: f64 = 10_000.0;

/// Share of each period the loop spins before its deadline by default.
///
/// A CPU left idle for most of a period can take milliseconds to run the loop again: a
/// virtual CPU is descheduled by its host, a physical one drops into a deep sleep state.
/// Spinning the last 80 % of each period keeps the CPU awake (docs/RUNTIME.md, "Timing on
/// this machine").
pub const DEFAULT_SPIN_FRACTION: f64 = 0.8;

/// Share of each period the loop sleeps at least, whatever the spin, as long as the
/// sample's work leaves that much: the spin is cut short when the work has eaten into
/// the sleep. Work beyond 0.9 T leaves less (a sample that overruns its deadline leaves
/// none), and work of about 0.95 T or more is throttled as below.
///
/// Linux stops a `SCHED_FIFO` thread that runs more than `sched_rt_runtime_us` of each
/// `sched_rt_period_us` (by default 95 % of each second) for the rest of that second, a
/// stall of tens of milliseconds; a tenth of each period asleep keeps the loop under it.
/// The price: the spin that absorbs a late wake-up of the sleep is then only
/// `0.9 T − work` long, so jitter grows as the work nears 0.9 T.
pub const MIN_SLEEP_FRACTION: f64 = 0.1;

/// An invalid setting or a failure to start, with the value and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct RuntimeError(pub String);

impl core::fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RuntimeError {}

fn bad(field: &str, value: impl core::fmt::Display, expected: &str) -> RuntimeError {
    RuntimeError(format!("invalid {field}: got {value}, expected {expected}"))
}

/// A float as a message shows it (`1e300`, not 301 digits).
fn short(v: f64) -> haptic_iss_core::error::ShortFloat {
    haptic_iss_core::error::ShortFloat(v)
}

/// How the loop runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RuntimeConfig {
    /// Loop rate, Hz, in [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]].
    pub rate_hz: f64,
    /// Samples to run (`None`: until stopped or the device ends the run).
    pub max_samples: Option<u64>,
    /// Largest force written, N (finite, > 0).
    pub force_limit_n: f64,
    /// A device call or controller step longer than this many periods trips the watchdog,
    /// as does a force held longer than one more period at two writes in a row (finite, > 0).
    pub watchdog_periods: f64,
    /// Time before a deadline at which the sleep ends and the spin begins, µs (finite, ≥ 0,
    /// below the period); `None`: [`DEFAULT_SPIN_FRACTION`]` · T` at the rate the loop
    /// runs. Cut short to leave [`MIN_SLEEP_FRACTION`]` · T` asleep when the work allows.
    pub spin_us: Option<f64>,
    /// `SCHED_FIFO` priority to ask for (1–99), or `None` for the normal class.
    pub realtime_priority: Option<i32>,
    /// Cut-off of the first-order velocity low-pass, Hz (`None`: the raw backward difference).
    pub velocity_filter_hz: Option<f64>,
    /// The log.
    pub log: LogConfig,
}

impl RuntimeConfig {
    /// Defaults at `rate_hz`: 20 N limit, watchdog at 3 periods, spin for the last
    /// [`DEFAULT_SPIN_FRACTION`] of each period, `SCHED_FIFO` 80 asked for, no log.
    pub fn new(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            max_samples: None,
            force_limit_n: 20.0,
            watchdog_periods: 3.0,
            spin_us: None,
            realtime_priority: Some(80),
            velocity_filter_hz: None,
            log: LogConfig::default(),
        }
    }

    /// Runs for `duration_s` (finite, > 0): `round(duration_s · rate_hz)` samples, the
    /// CLI's `--duration-s`, Python's and C's `duration_s`. A duration shorter than half a
    /// period, which would run no sample, is refused; so is a bad value, naming
    /// `duration_s` (`duration_s = -1 is invalid, expected …`). Set `rate_hz` first.
    pub fn set_duration_s(&mut self, duration_s: f64) -> Result<(), RuntimeError> {
        let invalid = |expected: String| {
            RuntimeError(format!(
                "duration_s = {} is invalid, expected {expected}",
                haptic_iss_core::error::ShortFloat(duration_s)
            ))
        };
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(invalid("a finite time > 0 s".into()));
        }
        // The rate first: a NaN rate made this blame the duration ("NaN s at NaN Hz").
        self.check_rate()?;
        let samples = (duration_s * self.rate_hz).round();
        if !(samples >= 1.0) {
            return Err(invalid(format!(
                "at least half a period ({} s at {} Hz), for one sample",
                short(0.5 / self.rate_hz),
                short(self.rate_hz)
            )));
        }
        // Saturates at u64::MAX for an astronomically long run (an f64 cast does).
        self.max_samples = Some(samples as u64);
        Ok(())
    }

    /// `rate_hz` within [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]].
    fn check_rate(&self) -> Result<(), RuntimeError> {
        if (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&self.rate_hz) {
            Ok(())
        } else {
            Err(bad(
                "rate_hz",
                short(self.rate_hz),
                &format!("a rate from {MIN_RATE_HZ} to {MAX_RATE_HZ} Hz"),
            ))
        }
    }

    /// The period, validated with every other field.
    pub fn validate(&self) -> Result<SamplingPeriod, RuntimeError> {
        self.check_rate()?;
        let period = SamplingPeriod::from_rate_hz(self.rate_hz).map_err(|e| RuntimeError(e.to_string()))?;
        if !(self.force_limit_n.is_finite() && self.force_limit_n > 0.0) {
            return Err(bad("force_limit_n", short(self.force_limit_n), "a finite force > 0 N"));
        }
        if !(self.watchdog_periods.is_finite() && self.watchdog_periods > 0.0) {
            return Err(bad(
                "watchdog_periods",
                short(self.watchdog_periods),
                "a finite number of periods > 0",
            ));
        }
        if let Some(us) = self.spin_us {
            let period_us = period.seconds() * 1e6;
            if !(us >= 0.0 && us < period_us) {
                return Err(bad(
                    "spin_us",
                    short(us),
                    &format!("a time >= 0 µs and below the period {} µs", short(period_us)),
                ));
            }
        }
        if let Some(p) = self.realtime_priority {
            if !(1..=99).contains(&p) {
                return Err(bad("realtime_priority", p, "a SCHED_FIFO priority from 1 to 99"));
            }
        }
        if let Some(f) = self.velocity_filter_hz {
            if !(f.is_finite() && f > 0.0) {
                return Err(bad("velocity_filter_hz", short(f), "a finite cut-off > 0 Hz"));
            }
        }
        if self.max_samples == Some(0) {
            return Err(bad("max_samples", 0, "at least 1 sample (or none for no limit)"));
        }
        Ok(period)
    }
}

/// Why the loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `max_samples` ran.
    Duration,
    /// [`LoopHandle::stop`] or [`Params::request_stop`].
    Requested,
    /// The device ended the run ([`DeviceError::Finished`]).
    DeviceFinished,
    /// The peer went away ([`DeviceError::Disconnected`]).
    PeerGone,
}

/// The outcome of a run.
#[derive(Debug)]
pub struct Finished<D> {
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// The counters at the end.
    pub stats: Stats,
    /// How the loop thread was scheduled.
    pub scheduling: Scheduling,
    /// The device, closed (a simulated one still holds its metrics).
    pub device: D,
    /// The rows kept in memory (empty unless [`LogConfig::in_memory`]).
    pub log: Vec<LogRow>,
    /// Why the log could not be written at the end (a full disk, a target replaced by a
    /// directory during the run), `None` when it was. The run's own record is kept.
    pub log_error: Option<String>,
    /// Name of the controller in force at the end.
    pub controller: &'static str,
}

/// A controller handed to the loop.
#[derive(Debug, Clone, Copy)]
struct ControllerUpdate {
    generation: u64,
    controller: AnyController,
}

/// A wall handed to the loop.
#[derive(Debug, Clone, Copy)]
struct WallUpdate {
    generation: u64,
    wall: Wall,
}

struct Shared {
    stats: SharedStats,
    stop: AtomicBool,
    resets: AtomicU64,
    running: AtomicBool,
}

/// The setters of a running loop: cheap to clone, usable from any thread (Rust, the C
/// ABI, Python). Each setter returns at once; the loop applies the change at its next
/// sample boundary, never inside a sample.
#[derive(Clone)]
pub struct Params {
    shared: Arc<Shared>,
    controller_in: Arc<Mutex<(u64, triple_buffer::Input<ControllerUpdate>)>>,
    wall_in: Arc<Mutex<(u64, triple_buffer::Input<WallUpdate>)>>,
    period: SamplingPeriod,
}

impl Params {
    /// Renders `wall` from the next sample on.
    pub fn set_wall(&self, wall: Wall) {
        let mut g = self.wall_in.lock().unwrap_or_else(PoisonError::into_inner);
        g.0 += 1;
        let generation = g.0;
        g.1.write(WallUpdate { generation, wall });
    }

    /// Builds the controller `spec` describes (here, on the caller's thread) and runs it
    /// from the next sample on, starting from rest. Its period must be the loop's.
    pub fn set_controller(&self, spec: &ControllerSpec) -> Result<(), RuntimeError> {
        let controller = build_controller(spec, self.period)?;
        let mut g = self.controller_in.lock().unwrap_or_else(PoisonError::into_inner);
        g.0 += 1;
        let generation = g.0;
        g.1.write(ControllerUpdate { generation, controller });
        Ok(())
    }

    /// Clears a latched fault at the next sample boundary (controller and velocity
    /// estimate restart from rest).
    pub fn reset_fault(&self) {
        self.shared.resets.fetch_add(1, Ordering::Release);
    }

    /// Asks the loop to stop after the current sample (zeroing the force).
    pub fn request_stop(&self) {
        self.shared.stop.store(true, Ordering::Release);
    }

    /// The counters now.
    pub fn stats(&self) -> Stats {
        self.shared.stats.snapshot()
    }

    /// True until the loop has stopped.
    pub fn is_running(&self) -> bool {
        self.shared.running.load(Ordering::Acquire)
    }

    /// The loop's period.
    pub fn period(&self) -> SamplingPeriod {
        self.period
    }
}

fn build_controller(spec: &ControllerSpec, period: SamplingPeriod) -> Result<AnyController, RuntimeError> {
    if spec.period != period {
        return Err(bad(
            "controller period_s",
            short(spec.period.seconds()),
            &format!("the loop's period {} s (1/rate_hz)", period.seconds()),
        ));
    }
    AnyController::from_spec(spec).map_err(|e| RuntimeError(format!("controller {}: {e}", spec.kind.as_str())))
}

/// A running loop.
pub struct LoopHandle<D> {
    params: Params,
    scheduling: Scheduling,
    thread: Option<JoinHandle<Result<Finished<D>, RuntimeError>>>,
}

impl<D: Device + 'static> LoopHandle<D> {
    /// Starts the loop thread on `device` with the controller `spec` describes, rendering
    /// `wall`. Returns once the thread has opened the device and set its scheduling
    /// ([`Self::scheduling`] says whether real-time was granted).
    pub fn start(config: RuntimeConfig, device: D, spec: &ControllerSpec, wall: Wall) -> Result<Self, RuntimeError> {
        let period = config.validate()?;
        let controller = build_controller(spec, period)?;
        let shared = Arc::new(Shared {
            stats: SharedStats::new(period.seconds()),
            stop: AtomicBool::new(false),
            resets: AtomicU64::new(0),
            running: AtomicBool::new(true),
        });
        let (c_in, c_out) = triple_buffer::triple_buffer(&ControllerUpdate {
            generation: 0,
            controller,
        });
        let (w_in, w_out) = triple_buffer::triple_buffer(&WallUpdate { generation: 0, wall });
        let rows = if config.log.ring_rows > 0 {
            config.log.ring_rows
        } else {
            (config.rate_hz.ceil() as usize).max(1024)
        };
        let (producer, writer) = if config.log.enabled() {
            let (p, w) = LogWriter::start(&config.log, rows).map_err(RuntimeError)?;
            (Some(p), Some(w))
        } else {
            (None, None)
        };
        let (ready_tx, ready_rx) = mpsc::channel::<Result<Scheduling, RuntimeError>>();
        let ctx = LoopContext {
            config,
            period,
            device,
            controller,
            wall,
            controller_out: c_out,
            wall_out: w_out,
            shared: Arc::clone(&shared),
            log: producer,
            closing: false,
        };
        let thread = std::thread::Builder::new()
            .name("haptic-loop".into())
            .spawn(move || run(ctx, &ready_tx, writer))
            .map_err(|e| RuntimeError(format!("cannot start the loop thread: {e}")))?;
        let params = Params {
            shared,
            controller_in: Arc::new(Mutex::new((0, c_in))),
            wall_in: Arc::new(Mutex::new((0, w_in))),
            period,
        };
        match ready_rx.recv() {
            Ok(Ok(scheduling)) => Ok(Self {
                params,
                scheduling,
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => Err(match thread.join() {
                Ok(Err(e)) => e,
                _ => RuntimeError("the loop thread ended before it started".into()),
            }),
        }
    }

    /// The setters (clone them into other threads).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// How the loop thread is scheduled.
    pub fn scheduling(&self) -> &Scheduling {
        &self.scheduling
    }

    /// The counters now.
    pub fn stats(&self) -> Stats {
        self.params.stats()
    }

    /// True until the loop has stopped by itself or been stopped.
    pub fn is_running(&self) -> bool {
        self.params.is_running()
    }

    /// Stops the loop after its current sample (zero force written) and returns the outcome.
    pub fn stop(mut self) -> Result<Finished<D>, RuntimeError> {
        self.params.request_stop();
        self.join_thread()
    }

    /// Waits until the loop stops by itself (duration, device) and returns the outcome.
    pub fn wait(mut self) -> Result<Finished<D>, RuntimeError> {
        self.join_thread()
    }

    fn join_thread(&mut self) -> Result<Finished<D>, RuntimeError> {
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| RuntimeError("the loop thread panicked".into()))?,
            None => Err(RuntimeError("the loop was already joined".into())),
        }
    }
}

impl<D> Drop for LoopHandle<D> {
    fn drop(&mut self) {
        if let Some(t) = self.thread.take() {
            self.params.request_stop();
            let _ = t.join();
        }
    }
}

struct LoopContext<D> {
    config: RuntimeConfig,
    period: SamplingPeriod,
    device: D,
    controller: AnyController,
    wall: Wall,
    controller_out: triple_buffer::Output<ControllerUpdate>,
    wall_out: triple_buffer::Output<WallUpdate>,
    shared: Arc<Shared>,
    log: Option<rtrb::Producer<LogRow>>,
    /// Set just before the clean stop's `close`: a panic after it needs no second one.
    closing: bool,
}

/// Nanoseconds from `from` to `to` (0 if `to` is earlier).
#[inline]
fn ns(from: Instant, to: Instant) -> u64 {
    u64::try_from(to.saturating_duration_since(from).as_nanos()).unwrap_or(u64::MAX)
}

fn run<D: Device>(
    mut ctx: LoopContext<D>,
    ready: &mpsc::Sender<Result<Scheduling, RuntimeError>>,
    writer: Option<LogWriter>,
) -> Result<Finished<D>, RuntimeError> {
    let scheduling = enter_realtime(ctx.config.realtime_priority);
    if let Err(e) = ctx.device.open(ctx.period) {
        ctx.shared.running.store(false, Ordering::Release);
        drop(ctx.log.take());
        if let Some(w) = writer {
            w.discard();
        }
        let e = RuntimeError(format!("device {}: cannot open: {e}", ctx.device.name()));
        let _ = ready.send(Err(e.clone()));
        return Err(e);
    }
    let _ = ready.send(Ok(scheduling.clone()));
    let stop_reason = std::panic::catch_unwind(AssertUnwindSafe(|| sample_loop(&mut ctx))).map_err(|payload| {
        // A panic in a device's or controller's code: every stop still writes a zero
        // force and closes the device, each tried on its own (the device may be what
        // panicked); a panic in the clean stop's own close leaves nothing to do.
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "(no message)".into());
        let after = if ctx.closing {
            "in the device's close, after the zero force"
        } else {
            let zero = std::panic::catch_unwind(AssertUnwindSafe(|| {
                ctx.device
                    .write(&Actuation {
                        force_n: 0.0,
                        env_force_n: 0.0,
                        saturated: false,
                        wall: &ctx.wall,
                    })
                    .is_ok()
            }));
            let closed = std::panic::catch_unwind(AssertUnwindSafe(|| ctx.device.close())).is_ok();
            match (zero, closed) {
                (Ok(true), true) => "a zero force was written and the device closed",
                (Ok(true), false) => "a zero force was written; the device's close panicked",
                (_, true) => "the zero force could not be written; the device was closed",
                (_, false) => "the zero force could not be written and the device's close panicked",
            }
        };
        RuntimeError(format!("the loop thread panicked: {what}; {after}"))
    });
    ctx.shared.running.store(false, Ordering::Release);
    drop(ctx.log.take());
    // A log file that cannot be written loses the file, not the run's record nor the
    // rows kept in memory.
    let rows_dropped = ctx.shared.stats.log_dropped.load(Ordering::Relaxed);
    let (log, log_error) = writer.map_or((Vec::new(), None), |w| w.finish(rows_dropped));
    let stop_reason = stop_reason?;
    Ok(Finished {
        stop_reason,
        stats: ctx.shared.stats.snapshot(),
        scheduling,
        controller: ctx.controller.name(),
        device: ctx.device,
        log,
        log_error,
    })
}

/// Latches `kind` in sample `n` unless a fault is latched already (the first one is kept).
#[inline]
fn latch(fault: &mut Option<Fault>, stats: &SharedStats, n: u64, kind: FaultKind, duration_ns: u64) {
    if fault.is_none() {
        let f = Fault {
            kind,
            sample: n,
            duration_ns,
        };
        *fault = Some(f);
        stats.set_fault(Some(f));
        bump(&stats.watchdog_trips, 1);
    }
}

/// What a device call's error means: the end of the run (`Finished`; `Disconnected`,
/// when nothing more can be written to the device) or a fault latched in sample `n`.
fn device_error(
    e: DeviceError,
    fault: &mut Option<Fault>,
    stats: &SharedStats,
    n: u64,
    device_gone: &mut bool,
) -> Option<StopReason> {
    match e {
        DeviceError::Finished => Some(StopReason::DeviceFinished),
        DeviceError::Disconnected => {
            *device_gone = true;
            Some(StopReason::PeerGone)
        }
        DeviceError::Stale => {
            latch(fault, stats, n, FaultKind::StaleSample, 0);
            None
        }
        _ => {
            latch(fault, stats, n, FaultKind::DeviceError, 0);
            None
        }
    }
}

/// The samples, until a stop (see the module docs); then the zero force and `close`.
fn sample_loop<D: Device>(ctx: &mut LoopContext<D>) -> StopReason {
    let t = ctx.period.seconds();
    let inv_t = 1.0 / t;
    let period = Duration::from_secs_f64(t);
    let spin = Duration::from_secs_f64(ctx.config.spin_us.map_or(DEFAULT_SPIN_FRACTION * t, |us| us * 1e-6));
    let min_sleep = Duration::from_secs_f64(MIN_SLEEP_FRACTION * t);
    let watchdog_ns = (ctx.config.watchdog_periods * t * 1e9) as u64;
    // A force is normally held one period, from one write to the next. Held longer than
    // the watchdog's bound on top of that at two writes in a row, the loop is not keeping
    // up (calls that overrun together, every sample): a fault. One long hold alone is a
    // stall between samples, already over when seen, and counted as a deadline miss.
    let hold_ns = ((1.0 + ctx.config.watchdog_periods) * t * 1e9) as u64;
    let mut last_write: Option<Instant> = None;
    let mut held_long = false;
    let limit = ctx.config.force_limit_n;
    let alpha = ctx
        .config
        .velocity_filter_hz
        .map(|fc| haptic_iss_sim::run::velocity_filter_gain(fc, t));
    let max_samples = ctx.config.max_samples.unwrap_or(u64::MAX);
    let shared = Arc::clone(&ctx.shared);
    let stats = &shared.stats;
    let mut fault: Option<Fault> = None;
    let mut resets_seen = 0u64;
    let mut wall_generation = 0u64;
    let mut controller_generation = 0u64;
    let mut prev_x: Option<f64> = None;
    let mut v_filt = 0.0;
    let mut prev_wake: Option<u64> = None;
    let start = Instant::now();
    let mut deadline = start;
    let mut n = 0u64;
    let mut device_gone = false;
    ctx.controller.reset();
    let reason = loop {
        if shared.stop.load(Ordering::Acquire) {
            break StopReason::Requested;
        }
        if n >= max_samples {
            break StopReason::Duration;
        }
        if wait_until(deadline, spin, min_sleep) < min_sleep && n > 0 {
            bump(&stats.short_sleeps, 1);
        }
        let wake = Instant::now();
        let wake_ns = ns(start, wake);
        stats.push_wake(wake_ns, prev_wake);
        let interval_s = prev_wake.map_or(0.0, |p| (wake_ns.saturating_sub(p)) as f64 * 1e-9);
        prev_wake = Some(wake_ns);

        // The boundary: what other threads handed over since the last sample.
        let resets = shared.resets.load(Ordering::Acquire);
        if resets != resets_seen {
            resets_seen = resets;
            if fault.take().is_some() {
                stats.set_fault(None);
                ctx.controller.reset();
                prev_x = None;
                v_filt = 0.0;
            }
        }
        if ctx.wall_out.update() {
            let u = ctx.wall_out.peek_output_buffer();
            if u.generation != wall_generation {
                wall_generation = u.generation;
                // A surface moved in one step is not the hand moving: the last penetration
                // is carried into the new wall's frame, so that the backward difference
                // does not turn the step into a velocity spike (and a damping impulse).
                if let Some(p) = prev_x.as_mut() {
                    *p += ctx.wall.position_m() - u.wall.position_m();
                }
                ctx.wall = u.wall;
                bump(&stats.wall_changes, 1);
            }
        }
        if ctx.controller_out.update() {
            let u = ctx.controller_out.peek_output_buffer();
            if u.generation != controller_generation {
                controller_generation = u.generation;
                ctx.controller = u.controller;
                bump(&stats.controller_changes, 1);
            }
        }

        // Read.
        let r0 = Instant::now();
        let reading = ctx.device.read();
        let r1 = Instant::now();
        let read_ns = ns(r0, r1);
        if read_ns > watchdog_ns {
            latch(&mut fault, stats, n, FaultKind::ReadOverrun, read_ns);
        }
        let reading = match reading {
            Ok(r) => Some(r),
            Err(e) => match device_error(e, &mut fault, stats, n, &mut device_gone) {
                Some(end) => break end,
                None => None,
            },
        };
        // The log shows no position where none was read (a failed, stale or NaN reading).
        // A position beyond a reading's bound (1e3 m) is a fault of the sensor chain too.
        let position_ok = haptic_iss_core::DeviceParams::is_recordable_position;
        let read_ok = reading.as_ref().is_some_and(|r| position_ok(r.position_m));
        let (x, device_time_s) = match reading {
            Some(r) if position_ok(r.position_m) => (ctx.wall.penetration_m(r.position_m), r.device_time_s),
            Some(r) => {
                latch(&mut fault, stats, n, FaultKind::NonFiniteReading, 0);
                (0.0, r.device_time_s)
            }
            None => (0.0, f64::NAN),
        };
        let (v, f_e) = if reading.is_some() && fault.is_none() {
            let v_raw = prev_x.map_or(0.0, |p| (x - p) * inv_t);
            prev_x = Some(x);
            let v = match alpha {
                Some(a) => {
                    v_filt += a * (v_raw - v_filt);
                    v_filt
                }
                None => v_raw,
            };
            (v, ctx.wall.environment.force_n(x, v))
        } else {
            (0.0, 0.0)
        };
        // A reading within bounds can still give a penetration or velocity beyond a
        // controller's reading bounds, or an infinite wall force (`Sample::is_valid`):
        // a bad reading as a NaN one is.
        let (v, f_e) = if haptic_iss_core::Sample::new(x, f_e).with_velocity(v).is_valid() {
            (v, f_e)
        } else {
            latch(&mut fault, stats, n, FaultKind::NonFiniteReading, 0);
            (0.0, 0.0)
        };

        // Step.
        let mut step_ns = None;
        let mut command = 0.0;
        let mut force = 0.0;
        let mut saturated = false;
        if fault.is_none() {
            let s0 = Instant::now();
            command = ctx.controller.step(&Sample::new(x, f_e).with_velocity(v));
            let took_ns = ns(s0, Instant::now());
            step_ns = Some(took_ns);
            if took_ns > watchdog_ns {
                latch(&mut fault, stats, n, FaultKind::StepOverrun, took_ns);
            } else if !command.is_finite() {
                bump(&stats.nonfinite, 1);
            } else if command > limit {
                (force, saturated) = (limit, true);
            } else if command < -limit {
                (force, saturated) = (-limit, true);
            } else {
                force = command;
            }
            if saturated {
                bump(&stats.saturated, 1);
            }
        }

        // Write.
        let w0 = Instant::now();
        let held_ns = last_write.map_or(0, |w| ns(w, w0));
        let long = held_ns > hold_ns;
        if long && held_long {
            // Found before this write: it already writes 0.
            (force, saturated) = (0.0, false);
            latch(&mut fault, stats, n, FaultKind::HoldOverrun, held_ns);
        }
        held_long = long;
        let latched = fault.is_some();
        let written = ctx.device.write(&Actuation {
            force_n: force,
            env_force_n: f_e,
            saturated,
            wall: &ctx.wall,
        });
        let w1 = Instant::now();
        // From the start of one write to the start of the next: the longest the device may
        // hold a force (it may take the force at any point of the call).
        last_write = Some(w0);
        let write_ns = ns(w0, w1);
        if write_ns > watchdog_ns {
            latch(&mut fault, stats, n, FaultKind::WriteOverrun, write_ns);
        }
        // A write that ends the run still completes its sample: timed, logged, counted.
        let ended = written
            .err()
            .and_then(|e| device_error(e, &mut fault, stats, n, &mut device_gone));
        stats.push_times(read_ns, step_ns, write_ns, ns(wake, w1));

        if let Some(log) = ctx.log.as_mut() {
            let d = ctx.controller.diagnostics();
            let row = LogRow {
                sample: n,
                t_s: wake_ns as f64 * 1e-9,
                device_time_s,
                interval_s,
                measured_position_m: if read_ok { x } else { f64::NAN },
                velocity_estimate_m_per_s: v,
                env_force_n: f_e,
                command_force_n: command,
                applied_force_n: force,
                displayed_stiffness_n_per_m: if latched { 0.0 } else { d.displayed_stiffness_n_per_m },
                rendered_stiffness_n_per_m: if latched { 0.0 } else { d.rendered_stiffness_n_per_m },
                step_ns: step_ns.unwrap_or(0),
                fault: latched,
            };
            if log.push(row).is_err() {
                bump(&stats.log_dropped, 1);
            }
        }

        n += 1;
        stats.samples.store(n, Ordering::Relaxed);
        if let Some(reason) = ended {
            break reason;
        }
        deadline += period;
        let done = Instant::now();
        if done > deadline {
            bump(&stats.deadline_misses, 1);
            // A whole period behind: move to the latest deadline passed, so that the next
            // sample starts at once and the ones missed in between are not run back to back.
            if let Some(behind) = done.checked_duration_since(deadline + period) {
                let skip = behind.as_nanos() / period.as_nanos().max(1) + 1;
                let skip = u32::try_from(skip).unwrap_or(u32::MAX);
                deadline += period * skip;
                bump(&stats.skipped_deadlines, u64::from(skip));
            }
        }
    };
    if !device_gone {
        // The clean stop: a zero force before the device is released.
        let _ = ctx.device.write(&Actuation {
            force_n: 0.0,
            env_force_n: 0.0,
            saturated: false,
            wall: &ctx.wall,
        });
    }
    ctx.closing = true;
    ctx.device.close();
    reason
}
