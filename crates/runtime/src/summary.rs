//! What a front-end shows of a finished run: one typed, serialisable summary.

use crate::device::Device;
use crate::runtime::{Finished, StopReason};
use crate::stats::Stats;
use crate::timing::Scheduling;
use haptic_iss_sim::Metrics;
use serde::Serialize;

/// The summary of a run: the loop's counters at the top level (`achieved_rate_hz`,
/// `jitter_us`, `deadline_misses`, `watchdog_trips`, `max_step_ns`, …), then the
/// simulator's metrics when the device was simulated.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// [`haptic_iss_core::SCHEMA_VERSION`] (docs/SCHEMAS.md, `run`).
    pub schema_version: u32,
    /// The device's name.
    pub device: &'static str,
    /// The controller in force at the end.
    pub controller: &'static str,
    /// Why the loop stopped.
    pub stop_reason: StopReason,
    /// How the loop thread was scheduled.
    pub scheduling: Scheduling,
    /// The loop's counters.
    #[serde(flatten)]
    pub stats: Stats,
    /// `simulate`'s metrics of the run (`sim` device only).
    pub metrics: Option<Metrics>,
    /// The UDP device's counters: positions taken, dropped as out of order or
    /// malformed, samples that reused the last one (`udp` device only).
    pub udp: Option<crate::udp::UdpCounters>,
    /// Why the log file could not be written at the end (`null` when it was, or none
    /// was asked for).
    pub log_error: Option<String>,
}

impl RunSummary {
    /// The summary of `run`, with the simulator's `metrics` if there are any.
    pub fn new<D: Device>(run: &Finished<D>, metrics: Option<Metrics>) -> Self {
        Self {
            schema_version: haptic_iss_core::SCHEMA_VERSION,
            device: run.device.name(),
            controller: run.controller,
            stop_reason: run.stop_reason,
            scheduling: run.scheduling.clone(),
            stats: run.stats,
            metrics,
            udp: None,
            log_error: run.log_error.clone(),
        }
    }

    /// The summary with the UDP device's counters.
    pub fn with_udp(self, counters: crate::udp::UdpCounters) -> Self {
        Self {
            udp: Some(counters),
            ..self
        }
    }
}
