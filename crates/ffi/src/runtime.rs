//! The real-time loop of `haptic-iss-runtime` for C: a device given as four callbacks
//! ([`HissDeviceCallbacks`]), the loop thread started with [`hiss_loop_start`], its
//! wall and controller changed from any thread while it runs, its statistics read, and
//! the loop stopped (force zeroed, device closed) with [`hiss_loop_stop`] or awaited
//! with [`hiss_loop_wait`]. `examples/c/runtime_device.c` shows the shape for an SDK
//! (Force Dimension, OpenHaptics, Falcon): each callback is one or two SDK calls.
//!
//! The callbacks run on the loop thread, inside its deadline: `read` and `write` must
//! not block for long (the watchdog trips on a call longer than `watchdog_periods`
//! periods and zeroes the force until [`hiss_loop_reset_fault`]).

use super::{
    core_spec, environment, guard, handle_ref, report, write_default, Failure, Handle, HissEnvironment, HissStatus,
};
use super::{HissControllerSpec, HISS_ENVIRONMENT_HUNT_CROSSLEY};
use core::ffi::{c_char, c_void};
use haptic_iss_core::SamplingPeriod;
use haptic_iss_runtime::{
    Actuation, Device, DeviceError, FaultKind, LoopHandle, Params, Reading, RuntimeConfig, Scheduling, Stats,
    StopReason, Wall,
};

/// A device callback succeeded.
pub const HISS_DEVICE_OK: i32 = 0;
/// `read`/`write`: the device's run is over; the loop stops cleanly.
pub const HISS_DEVICE_FINISHED: i32 = 1;
/// `read`: no new sample (a stale reading); the watchdog trips.
pub const HISS_DEVICE_STALE: i32 = 2;
/// `read`/`write`: the device went away; the loop stops without a last write.
pub const HISS_DEVICE_DISCONNECTED: i32 = 3;

/// The loop has not stopped yet ([`HissLoopStats::stop_reason`]).
pub const HISS_STOP_RUNNING: i32 = 0;
/// Its duration (`max_samples`) ran.
pub const HISS_STOP_DURATION: i32 = 1;
/// [`hiss_loop_stop`] asked for it.
pub const HISS_STOP_REQUESTED: i32 = 2;
/// The device ended the run ([`HISS_DEVICE_FINISHED`]).
pub const HISS_STOP_DEVICE_FINISHED: i32 = 3;
/// The device's peer went away ([`HISS_DEVICE_DISCONNECTED`]).
pub const HISS_STOP_PEER_GONE: i32 = 4;

/// No fault latched ([`HissLoopStats::fault`]).
pub const HISS_FAULT_NONE: i32 = -1;
/// `read` overran the watchdog's bound.
pub const HISS_FAULT_READ_OVERRUN: i32 = 0;
/// The controller step overran the watchdog's bound.
pub const HISS_FAULT_STEP_OVERRUN: i32 = 1;
/// `write` overran the watchdog's bound.
pub const HISS_FAULT_WRITE_OVERRUN: i32 = 2;
/// `read` returned [`HISS_DEVICE_STALE`].
pub const HISS_FAULT_STALE_SAMPLE: i32 = 3;
/// A callback returned an error code (any other non-zero value).
pub const HISS_FAULT_DEVICE_ERROR: i32 = 4;
/// `read` gave a NaN or infinite position.
pub const HISS_FAULT_NON_FINITE_READING: i32 = 5;
/// The force was held longer than `(1 + watchdog_periods)·T` (write to write) at two
/// writes in a row (the loop is not keeping up: a sample's calls overrun together).
pub const HISS_FAULT_HOLD_OVERRUN: i32 = 6;

/// A device as C callbacks. Every callback gets `user`. Return [`HISS_DEVICE_OK`] (0),
/// one of the other `HISS_DEVICE_*` codes, or any other non-zero driver error code.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct HissDeviceCallbacks {
    /// Passed to every callback (the driver's state).
    pub user: *mut c_void,
    /// Called once on the loop thread before the first sample, with the loop's period, s
    /// (NULL: nothing to do).
    pub open: Option<unsafe extern "C" fn(user: *mut c_void, period_s: f64) -> i32>,
    /// Writes the device's position (m, positive towards the wall) and its time stamp (s).
    pub read: Option<unsafe extern "C" fn(user: *mut c_void, position_m: *mut f64, time_s: *mut f64) -> i32>,
    /// Applies `force_n` (N, positive pushes out of the wall) until the next sample;
    /// `env_force_n` is the rendered environment force (a force indicator's reading).
    pub write: Option<unsafe extern "C" fn(user: *mut c_void, force_n: f64, env_force_n: f64) -> i32>,
    /// Called once after the loop's last (zero) force (NULL: nothing to do).
    pub close: Option<unsafe extern "C" fn(user: *mut c_void)>,
}

/// The wall the loop renders: an environment model with its surface at `position_m`
/// on the device's axis (penetration `x − position_m`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissWall {
    /// The contact model.
    pub environment: HissEnvironment,
    /// Surface position, m, at most 1000 m in size (where a reading can be).
    pub position_m: f64,
}

/// How the loop runs; start from [`hiss_loop_config_default`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissLoopConfig {
    /// Loop rate, Hz (500–10000).
    pub rate_hz: f64,
    /// Run time, s (0: until [`hiss_loop_stop`] or the device ends the run).
    pub duration_s: f64,
    /// Largest force written, N (finite, > 0).
    pub force_limit_n: f64,
    /// A callback or controller step longer than this many periods trips the watchdog, as
    /// does a force held longer than one more period at two writes in a row.
    pub watchdog_periods: f64,
    /// `SCHED_FIFO` priority to ask for (1–99; 0: the normal class).
    pub realtime_priority: i32,
    /// Spin on the clock for this long before each deadline, µs (≥ 0, below the period;
    /// negative: the default, the last 80 % of the period); cut short so that the loop
    /// sleeps a tenth of each period when the sample's work leaves that much.
    pub spin_us: f64,
}

/// The loop's counters ([`hiss_loop_stats`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HissLoopStats {
    /// Samples run.
    pub samples: u64,
    /// Measured rate, Hz.
    pub achieved_rate_hz: f64,
    /// Jitter `|Δt − T|` median, µs.
    pub jitter_p50_us: f64,
    /// Jitter 99th percentile, µs.
    pub jitter_p99_us: f64,
    /// Largest jitter, µs.
    pub jitter_max_us: f64,
    /// Samples whose write ended after the next deadline.
    pub deadline_misses: u64,
    /// Faults latched so far.
    pub watchdog_trips: u64,
    /// The latched fault (`HISS_FAULT_*`), or [`HISS_FAULT_NONE`].
    pub fault: i32,
    /// The sample in which it tripped.
    pub fault_sample: u64,
    /// Longest controller step, ns.
    pub max_step_ns: u64,
    /// Wall changes applied.
    pub wall_changes: u64,
    /// Controller changes applied.
    pub controller_changes: u64,
    /// The loop thread runs in `SCHED_FIFO`.
    pub realtime: bool,
    /// The loop is still running.
    pub running: bool,
    /// Why the loop stopped (`HISS_STOP_*`; [`HISS_STOP_RUNNING`] while it runs).
    pub stop_reason: i32,
    /// Deadlines skipped after a sample overran a whole period.
    pub skipped_deadlines: u64,
    /// Sleeps cut short because the sample's work had eaten into them.
    pub short_sleeps: u64,
    /// Mean controller step, ns, over the `stepped_samples`.
    pub mean_step_ns: f64,
    /// Longest `read`, ns.
    pub max_read_ns: u64,
    /// Longest `write`, ns.
    pub max_write_ns: u64,
    /// Samples whose force was clamped to the force limit.
    pub saturated_samples: u64,
    /// Samples whose controller output was not finite (0 N written).
    pub nonfinite_outputs: u64,
    /// Log rows dropped because the ring was full.
    pub log_dropped: u64,
    /// Samples whose controller step ran (all but those under a latched fault).
    pub stepped_samples: u64,
}

/// The callbacks as a [`Device`].
pub(crate) struct CDevice(pub(crate) HissDeviceCallbacks);

// SAFETY: the callbacks and `user` are handed to the loop thread, which alone calls
// them; `hiss_loop_start`'s contract makes the caller accept that.
unsafe impl Send for CDevice {}

fn device_error(code: i32) -> DeviceError {
    match code {
        HISS_DEVICE_FINISHED => DeviceError::Finished,
        HISS_DEVICE_STALE => DeviceError::Stale,
        HISS_DEVICE_DISCONNECTED => DeviceError::Disconnected,
        c => DeviceError::Code(c),
    }
}

impl Device for CDevice {
    fn name(&self) -> &'static str {
        "c"
    }
    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError> {
        match self.0.open {
            // SAFETY: the caller of hiss_loop_start gave a valid callback and `user`.
            Some(f) => match unsafe { f(self.0.user, period.seconds()) } {
                HISS_DEVICE_OK => Ok(()),
                c => Err(device_error(c)),
            },
            None => Ok(()),
        }
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        let f = self.0.read.ok_or(DeviceError::Other("no read callback"))?;
        let (mut x, mut t) = (f64::NAN, f64::NAN);
        // SAFETY: as in `open`; both out-pointers are valid locals.
        match unsafe { f(self.0.user, &mut x, &mut t) } {
            HISS_DEVICE_OK => Ok(Reading {
                position_m: x,
                device_time_s: t,
            }),
            c => Err(device_error(c)),
        }
    }
    fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
        let f = self.0.write.ok_or(DeviceError::Other("no write callback"))?;
        // SAFETY: as in `open`.
        match unsafe { f(self.0.user, a.force_n, a.env_force_n) } {
            HISS_DEVICE_OK => Ok(()),
            c => Err(device_error(c)),
        }
    }
    fn close(&mut self) {
        if let Some(f) = self.0.close {
            // SAFETY: as in `open`.
            unsafe { f(self.0.user) }
        }
    }
}

const LOOP_MAGIC: u64 = 0x4849_5353_4C4F_4F50; // "HISSLOOP"

/// A running loop (opaque).
pub struct HissLoop {
    magic: u64,
    params: Params,
    realtime: bool,
    handle: Option<LoopHandle<CDevice>>,
}

impl Handle for HissLoop {
    const MAGIC: u64 = LOOP_MAGIC;
    unsafe fn magic(ptr: *const Self) -> u64 {
        // SAFETY: the caller's contract.
        unsafe { core::ptr::addr_of!((*ptr).magic).read() }
    }
}

fn wall_of(w: &HissWall) -> Result<Wall, Failure> {
    Ok(Wall::new(environment(&w.environment)?, w.position_m)?)
}

fn fault_code(kind: FaultKind) -> i32 {
    match kind {
        FaultKind::ReadOverrun => HISS_FAULT_READ_OVERRUN,
        FaultKind::StepOverrun => HISS_FAULT_STEP_OVERRUN,
        FaultKind::WriteOverrun => HISS_FAULT_WRITE_OVERRUN,
        FaultKind::StaleSample => HISS_FAULT_STALE_SAMPLE,
        FaultKind::DeviceError => HISS_FAULT_DEVICE_ERROR,
        FaultKind::NonFiniteReading => HISS_FAULT_NON_FINITE_READING,
        FaultKind::HoldOverrun => HISS_FAULT_HOLD_OVERRUN,
    }
}

fn stats_of(s: &Stats, realtime: bool, running: bool, stop: Option<StopReason>) -> HissLoopStats {
    HissLoopStats {
        samples: s.samples,
        achieved_rate_hz: s.achieved_rate_hz,
        jitter_p50_us: s.jitter_us.p50,
        jitter_p99_us: s.jitter_us.p99,
        jitter_max_us: s.jitter_us.max,
        deadline_misses: s.deadline_misses,
        watchdog_trips: s.watchdog_trips,
        fault: s.fault.map_or(HISS_FAULT_NONE, |f| fault_code(f.kind)),
        fault_sample: s.fault.map_or(0, |f| f.sample),
        max_step_ns: s.max_step_ns,
        wall_changes: s.wall_changes,
        controller_changes: s.controller_changes,
        realtime,
        running,
        stop_reason: match stop {
            None => HISS_STOP_RUNNING,
            Some(StopReason::Duration) => HISS_STOP_DURATION,
            Some(StopReason::Requested) => HISS_STOP_REQUESTED,
            Some(StopReason::DeviceFinished) => HISS_STOP_DEVICE_FINISHED,
            Some(StopReason::PeerGone) => HISS_STOP_PEER_GONE,
        },
        skipped_deadlines: s.skipped_deadlines,
        short_sleeps: s.short_sleeps,
        mean_step_ns: s.mean_step_ns,
        max_read_ns: s.max_read_ns,
        max_write_ns: s.max_write_ns,
        saturated_samples: s.saturated_samples,
        nonfinite_outputs: s.nonfinite_outputs,
        log_dropped: s.log_dropped,
        stepped_samples: s.stepped_samples,
    }
}

/// The defaults: 1 kHz, until stopped, 20 N, watchdog at 3 periods, `SCHED_FIFO` 80.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_config_default(out: *mut HissLoopConfig) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let d = RuntimeConfig::new(1000.0);
            HissLoopConfig {
                rate_hz: d.rate_hz,
                duration_s: 0.0,
                force_limit_n: d.force_limit_n,
                watchdog_periods: d.watchdog_periods,
                realtime_priority: d.realtime_priority.unwrap_or(0),
                spin_us: -1.0,
            }
        })
    }
}

/// The paper's wall at `position_m = 0`: Hunt–Crossley `k_e = 5000, b_e = 100, n = 1.5`.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_wall_default(out: *mut HissWall) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let (k, b, n) = haptic_iss_core::HuntCrossley::PAPER.parameters();
            HissWall {
                environment: HissEnvironment {
                    kind: HISS_ENVIRONMENT_HUNT_CROSSLEY,
                    stiffness: k,
                    damping: b,
                    exponent: n,
                },
                position_m: 0.0,
            }
        })
    }
}

/// Starts the loop thread on the device `device` with the controller `spec` (its
/// `period_s` must be `1/config->rate_hz`), rendering `wall`. Returns once the thread
/// has opened the device; `*out` then holds the handle (finish it with
/// [`hiss_loop_stop`] or [`hiss_loop_wait`]). On failure `*out` is NULL and `err`
/// names the bad value and what was expected. Real-time scheduling refused is not a
/// failure: [`HissLoopStats::realtime`] says which class the loop got.
///
/// # Safety
/// Every pointer is NULL or valid; `spec->kind` is NULL or NUL-terminated; `err` is NULL
/// or valid for `err_len` bytes. The callbacks and `device->user` stay valid until the
/// loop is finished, and may be called from the loop thread.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_start(
    config: *const HissLoopConfig,
    device: *const HissDeviceCallbacks,
    spec: *const HissControllerSpec,
    wall: *const HissWall,
    out: *mut *mut HissLoop,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        if !out.is_null() {
            out.write(core::ptr::null_mut());
        }
        report(err, err_len, || {
            let (Some(c), Some(d), Some(s), Some(w), false) = (
                config.as_ref(),
                device.as_ref(),
                spec.as_ref(),
                wall.as_ref(),
                out.is_null(),
            ) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "config, device, spec, wall and out must not be NULL".into(),
                ));
            };
            if d.read.is_none() || d.write.is_none() {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "device->read and device->write must not be NULL".into(),
                ));
            }
            let mut cfg = RuntimeConfig::new(c.rate_hz);
            cfg.force_limit_n = c.force_limit_n;
            cfg.watchdog_periods = c.watchdog_periods;
            cfg.realtime_priority = (c.realtime_priority != 0).then_some(c.realtime_priority);
            // Negative: the default; anything else (NaN included) goes to validation.
            cfg.spin_us = (c.spin_us.is_nan() || c.spin_us >= 0.0).then_some(c.spin_us);
            if !(c.duration_s.is_finite() && c.duration_s >= 0.0) {
                return Err(Failure::invalid(format!(
                    "config.duration_s = {} is invalid, expected a finite time >= 0 s (0: until stopped)",
                    haptic_iss_core::error::ShortFloat(c.duration_s)
                )));
            }
            if c.duration_s > 0.0 {
                cfg.set_duration_s(c.duration_s)
                    .map_err(|e| Failure::invalid(format!("config.{}", e.0)))?;
            }
            let core = core_spec(s)?;
            let handle = LoopHandle::start(cfg, CDevice(*d), &core, wall_of(w)?)
                .map_err(|e| Failure::invalid(format!("config: {e}")))?;
            let boxed = Box::new(HissLoop {
                magic: LOOP_MAGIC,
                params: handle.params().clone(),
                realtime: matches!(handle.scheduling(), Scheduling::Fifo { .. }),
                handle: Some(handle),
            });
            out.write(Box::into_raw(boxed));
            Ok(())
        })
    }
}

/// Renders `wall` from the loop's next sample on. Callable from any thread while the
/// loop runs; never waits for the loop.
///
/// # Safety
/// `lp` is NULL or a handle from [`hiss_loop_start`] not yet finished; `wall` is NULL or
/// valid; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_set_wall(
    lp: *const HissLoop,
    wall: *const HissWall,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: checked handle; pointers checked for NULL.
    unsafe {
        report(err, err_len, || {
            let l = handle_ref(lp).map_err(|s| Failure(s, "lp is not a live loop handle".into()))?;
            let w = wall
                .as_ref()
                .ok_or_else(|| Failure(HissStatus::NullPointer, "wall must not be NULL".into()))?;
            l.params.set_wall(wall_of(w)?);
            Ok(())
        })
    }
}

/// Runs the controller `spec` describes from the loop's next sample on (from rest).
/// Callable from any thread while the loop runs; the controller is built here, on the
/// caller's thread.
///
/// # Safety
/// As [`hiss_loop_set_wall`]; `spec->kind` is NULL or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_set_controller(
    lp: *const HissLoop,
    spec: *const HissControllerSpec,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: checked handle; pointers checked for NULL.
    unsafe {
        report(err, err_len, || {
            let l = handle_ref(lp).map_err(|s| Failure(s, "lp is not a live loop handle".into()))?;
            let s = spec
                .as_ref()
                .ok_or_else(|| Failure(HissStatus::NullPointer, "spec must not be NULL".into()))?;
            l.params
                .set_controller(&core_spec(s)?)
                .map_err(|e| Failure::invalid(e.0))
        })
    }
}

/// Clears a latched fault at the next sample boundary. Callable from any thread.
///
/// # Safety
/// `lp` is NULL or a live handle from [`hiss_loop_start`].
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_reset_fault(lp: *const HissLoop) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle.
        match unsafe { handle_ref(lp) } {
            Ok(l) => {
                l.params.reset_fault();
                HissStatus::Ok
            }
            Err(s) => s,
        }
    })
}

/// The loop's counters now. Callable from any thread.
///
/// # Safety
/// `lp` is NULL or a live handle from [`hiss_loop_start`]; `out` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_stats(lp: *const HissLoop, out: *mut HissLoopStats) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; `out` checked for NULL.
        match unsafe { handle_ref(lp) } {
            Ok(_) if out.is_null() => HissStatus::NullPointer,
            Ok(l) => {
                let s = stats_of(&l.params.stats(), l.realtime, l.params.is_running(), None);
                // SAFETY: non-null; validity is the caller's contract.
                unsafe { out.write(s) };
                HissStatus::Ok
            }
            Err(s) => s,
        }
    })
}

/// Shared end of `stop` and `wait`: joins the thread, writes the last counters, frees.
///
/// # Safety
/// As [`hiss_loop_stop`].
unsafe fn finish(lp: *mut HissLoop, out: *mut HissLoopStats, stop: bool) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; exclusive use and no later use are the caller's contract.
        let l = match unsafe { handle_ref(lp) } {
            Ok(_) => unsafe { Box::from_raw(lp) },
            Err(s) => return s,
        };
        let mut l = l;
        l.magic = 0;
        let Some(handle) = l.handle.take() else {
            return HissStatus::InvalidHandle;
        };
        let done = if stop { handle.stop() } else { handle.wait() };
        match done {
            Ok(f) => {
                if !out.is_null() {
                    // SAFETY: non-null; validity is the caller's contract.
                    unsafe { out.write(stats_of(&f.stats, l.realtime, false, Some(f.stop_reason))) };
                }
                HissStatus::Ok
            }
            Err(_) => HissStatus::Panic,
        }
    })
}

/// Stops the loop after its current sample (a zero force written, the device closed),
/// writes its last counters to `out` (may be NULL) and frees the handle.
///
/// # Safety
/// `lp` is NULL or a live handle from [`hiss_loop_start`], used by no other thread now
/// or later.
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_stop(lp: *mut HissLoop, out: *mut HissLoopStats) -> HissStatus {
    // SAFETY: forwarded.
    unsafe { finish(lp, out, true) }
}

/// Waits until the loop ends by itself (its duration ran, or the device ended the run),
/// then as [`hiss_loop_stop`].
///
/// # Safety
/// As [`hiss_loop_stop`].
#[no_mangle]
pub unsafe extern "C" fn hiss_loop_wait(lp: *mut HissLoop, out: *mut HissLoopStats) -> HissStatus {
    // SAFETY: forwarded.
    unsafe { finish(lp, out, false) }
}
