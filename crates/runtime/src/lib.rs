//! # haptic-iss-runtime
//!
//! Runs the core's controllers in a real loop (docs/RUNTIME.md): a fixed-rate thread
//! (0.5–10 kHz) on absolute deadlines that reads a [`Device`], steps any controller
//! against a [`Wall`] and writes the force, with a force limit, a watchdog that latches a
//! fault and zeroes the force, live parameters handed over without blocking the loop
//! ([`Params`]), timing statistics ([`Stats`]) and a log drained by a background thread.
//!
//! Devices: [`SimDevice`] (the simulator's exact plant and operator, one sample per loop
//! sample) and [`UdpDevice`] (a datagram protocol for a device
//! bridge or an external simulator); any other implements [`Device`].
//!
//! ```no_run
//! use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
//! use haptic_iss_core::{AnyEnvironment, SamplingPeriod, LinearWall};
//! use haptic_iss_runtime::{LoopHandle, RuntimeConfig, SimDevice, Wall};
//! use haptic_iss_sim::ValidScenario;
//!
//! let sc = ValidScenario::builtin("paper").unwrap();
//! let device = SimDevice::new(&sc, SimDevice::scenario_samples(&sc)).unwrap();
//! let spec = sc.controller_spec(ControllerKind::C2).unwrap();
//! let wall = Wall::new(sc.setup.environment, 0.0).unwrap();
//! let run = LoopHandle::start(RuntimeConfig::new(500.0), device, &spec, wall).unwrap();
//! // From any thread, applied at the next sample boundary:
//! run.params().set_wall(Wall::new(AnyEnvironment::Linear(LinearWall::new(300.0, 1.0).unwrap()), 0.0).unwrap());
//! let done = run.wait().unwrap();
//! println!("{:?} {:?}", done.stats.jitter_us, done.device.metrics().force_rmse_n);
//! ```
#![warn(missing_docs)]

pub mod device;
pub mod interrupt;
pub mod log;
pub mod runtime;
pub mod sim_device;
pub mod stats;
pub mod summary;
pub mod timing;
pub mod udp;

pub use device::{Actuation, Device, DeviceError, Reading, Wall};
pub use log::{LogConfig, LogRow, LOG_HEADER};
pub use runtime::{
    Finished, LoopHandle, Params, RuntimeConfig, RuntimeError, StopReason, DEFAULT_SPIN_FRACTION, MAX_RATE_HZ,
    MIN_RATE_HZ, MIN_SLEEP_FRACTION,
};
pub use sim_device::{SimDevice, SimDeviceError};
pub use stats::{Fault, FaultKind, Jitter, Stats};
pub use summary::RunSummary;
pub use timing::Scheduling;
pub use udp::{UdpConfig, UdpDevice};
