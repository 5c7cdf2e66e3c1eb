//! What the loop drives: the [`Device`] trait, what it reads and writes, and the
//! [`Wall`] the loop renders.

use core::fmt;
use haptic_iss_core::{AnyEnvironment, Environment, ParamError, SamplingPeriod};

/// One reading of the device at the start of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Position of the device along the wall's normal, m (positive towards and into
    /// the wall, the core's sign convention; the loop subtracts [`Wall::position_m`]).
    pub position_m: f64,
    /// The device's own time stamp of the reading, s (its clock, for the log).
    pub device_time_s: f64,
}

/// What the loop writes to the device at the end of a sample.
#[derive(Debug, Clone, Copy)]
pub struct Actuation<'a> {
    /// The force to hold until the next sample, N (positive pushes out of the wall):
    /// always finite and within the loop's force limit.
    pub force_n: f64,
    /// The environment force the loop rendered from this sample's reading, N: what a
    /// force indicator shows (the simulated operator of the paper presses by it).
    pub env_force_n: f64,
    /// The force limit changed the controller's output this sample.
    pub saturated: bool,
    /// The wall in force this sample.
    pub wall: &'a Wall,
}

/// Why a device call failed. Built without allocation: a device reports its failure
/// from inside the real-time loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceError {
    /// The device's run is over (a simulated scenario ended): the loop stops cleanly.
    Finished,
    /// The peer went away (it said goodbye or fell silent past the timeout): the loop
    /// stops cleanly.
    Disconnected,
    /// No new sample arrived within the device's staleness bound: the watchdog trips.
    Stale,
    /// An operating-system error.
    Io(std::io::ErrorKind),
    /// A driver's error code (the C callbacks' non-zero return).
    Code(i32),
    /// Anything else, named.
    Other(&'static str),
}

impl fmt::Display for DeviceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeviceError::Finished => write!(f, "the device's run is over"),
            DeviceError::Disconnected => write!(f, "the peer went away"),
            DeviceError::Stale => write!(f, "no new sample within the staleness bound"),
            DeviceError::Io(k) => write!(f, "I/O error: {k}"),
            DeviceError::Code(c) => write!(f, "driver error code {c}"),
            DeviceError::Other(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for DeviceError {}

/// A haptic device (or a stand-in for one) that the loop reads once and writes once
/// per sample. `read` and `write` run on the loop thread inside the deadline: they must
/// not allocate or block for long (the watchdog trips on a call that overruns).
pub trait Device: Send {
    /// Short name for reports (`"sim"`, `"udp"`, `"c"`).
    fn name(&self) -> &'static str;

    /// Prepares the device for a loop at `period` (called once, on the loop thread,
    /// before the first sample).
    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError>;

    /// The reading at the start of a sample.
    fn read(&mut self) -> Result<Reading, DeviceError>;

    /// Applies the force of the sample.
    fn write(&mut self, actuation: &Actuation<'_>) -> Result<(), DeviceError>;

    /// Releases the device (called once, after the loop wrote its last, zero, force).
    fn close(&mut self);
}

/// The wall the loop renders: an environment model whose surface sits at `position_m`
/// on the device's axis, so that the penetration is `x_h = x − position_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// The contact model (stiffness and damping live here).
    pub environment: AnyEnvironment,
    /// Position of the surface on the device's axis, m.
    position_m: f64,
}

impl Wall {
    /// A wall at `position_m`, at most [`DeviceParams::MAX_RECORDED_POSITION_M`] (1000 m)
    /// from 0 in size. The loop checks the penetration `x − position_m` against the same
    /// bound ([`Sample::is_valid`]), so a wall much farther out than that would latch a
    /// reading fault at the first sample of a device near 0 (a haptic workspace); near the
    /// bound itself a penetration can still be out of range and is faulted as such.
    ///
    /// [`DeviceParams::MAX_RECORDED_POSITION_M`]: haptic_iss_core::DeviceParams::MAX_RECORDED_POSITION_M
    /// [`Sample::is_valid`]: haptic_iss_core::Sample::is_valid
    pub fn new(environment: AnyEnvironment, position_m: f64) -> Result<Self, ParamError> {
        if haptic_iss_core::DeviceParams::is_recordable_position(position_m) {
            Ok(Self {
                environment,
                position_m,
            })
        } else {
            Err(ParamError {
                field: "wall.position_m",
                value: position_m,
                expected: "a position of at most 1000 m in size",
            })
        }
    }

    /// The surface's position, m.
    pub const fn position_m(&self) -> f64 {
        self.position_m
    }

    /// Penetration `x_h = x − position_m`, m.
    #[inline]
    pub fn penetration_m(&self, device_position_m: f64) -> f64 {
        device_position_m - self.position_m
    }

    /// The environment's force at device position `x` moving at `v`, N.
    #[inline]
    pub fn force_n(&self, device_position_m: f64, velocity_m_per_s: f64) -> f64 {
        self.environment
            .force_n(self.penetration_m(device_position_m), velocity_m_per_s)
    }
}
