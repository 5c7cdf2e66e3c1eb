//! Timing statistics, shared between the loop thread (the only writer, with relaxed
//! atomic stores) and any reader ([`crate::LoopHandle::stats`]).
//!
//! The jitter of sample `n` is `|Δtₙ − T|`, the deviation of the measured interval
//! between the wake-ups of samples `n − 1` and `n` from the period. Its percentiles come
//! from a histogram of [`BIN_NS`]-wide bins up to [`HISTOGRAM_SPAN_NS`] (larger values
//! fall in an overflow bin; the maximum is exact): a percentile is reported as the upper
//! edge of its bin, so it is never under-stated, by at most one bin.

use serde::Serialize;
use std::sync::atomic::{
    fence, AtomicBool, AtomicU64, AtomicU8,
    Ordering::{Acquire, Relaxed, Release},
};

/// Width of a jitter bin, ns.
pub const BIN_NS: u64 = 500;
/// Span of the histogram, ns (20 ms).
pub const HISTOGRAM_SPAN_NS: u64 = 20_000_000;
const BINS: usize = (HISTOGRAM_SPAN_NS / BIN_NS) as usize + 1;

/// Which call a watchdog trip or a fault names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// `Device::read` overran the watchdog's bound.
    ReadOverrun,
    /// The controller step overran the watchdog's bound.
    StepOverrun,
    /// `Device::write` overran the watchdog's bound.
    WriteOverrun,
    /// The device had no new sample within its staleness bound (UDP).
    StaleSample,
    /// A device call failed.
    DeviceError,
    /// The device read a NaN or infinite position or one beyond 1e3 m, or one whose
    /// penetration or velocity is beyond a reading's bounds or whose wall force is not
    /// finite (`Sample::is_valid`: 1e3 m, 1e6 m/s).
    NonFiniteReading,
    /// The force was held longer than `(1 + watchdog_periods)·T` (write to write) at two
    /// writes in a row: the loop is not keeping up, e.g. a sample's calls, each within
    /// the bound, take longer together.
    HoldOverrun,
}

impl FaultKind {
    const ALL: [FaultKind; 7] = [
        FaultKind::ReadOverrun,
        FaultKind::StepOverrun,
        FaultKind::WriteOverrun,
        FaultKind::StaleSample,
        FaultKind::DeviceError,
        FaultKind::NonFiniteReading,
        FaultKind::HoldOverrun,
    ];

    /// Lower-case name.
    pub const fn as_str(self) -> &'static str {
        match self {
            FaultKind::ReadOverrun => "read_overrun",
            FaultKind::StepOverrun => "step_overrun",
            FaultKind::WriteOverrun => "write_overrun",
            FaultKind::StaleSample => "stale_sample",
            FaultKind::DeviceError => "device_error",
            FaultKind::NonFiniteReading => "non_finite_reading",
            FaultKind::HoldOverrun => "hold_overrun",
        }
    }
}

/// A latched fault: the force is zero from the sample after `sample` (or from `sample`
/// itself when the fault was found before its write) until a reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Fault {
    /// What tripped.
    pub kind: FaultKind,
    /// The sample (0-based) in which it tripped.
    pub sample: u64,
    /// How long the call took, ns (0 when no call overran).
    pub duration_ns: u64,
}

/// Percentiles of the sample-interval jitter `|Δt − T|`, µs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Jitter {
    /// Median (upper edge of its bin).
    pub p50: f64,
    /// 99th percentile (upper edge of its bin).
    pub p99: f64,
    /// Largest, exact.
    pub max: f64,
}

/// A snapshot of the loop's counters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Samples run.
    pub samples: u64,
    /// Nominal rate, Hz.
    pub rate_hz: f64,
    /// Intervals measured / their span: `(samples − 1)/(t_last − t_first)`, Hz (0 before two samples).
    pub achieved_rate_hz: f64,
    /// Jitter of the intervals.
    pub jitter_us: Jitter,
    /// Samples whose write ended after the next sample's deadline.
    pub deadline_misses: u64,
    /// Deadlines passed over after falling a whole period behind (the loop moves to the
    /// latest deadline passed instead of running the missed samples back to back).
    pub skipped_deadlines: u64,
    /// Samples (after the first) before which the loop slept less than
    /// `MIN_SLEEP_FRACTION · T`, because the sample before left less time or overran:
    /// with `SCHED_FIFO`, a run of these risks the kernel's real-time throttling, a stall
    /// of tens of milliseconds (docs/RUNTIME.md, "One sample").
    pub short_sleeps: u64,
    /// Times the watchdog latched a fault.
    pub watchdog_trips: u64,
    /// The fault latched now, if any.
    pub fault: Option<Fault>,
    /// Longest controller step, ns.
    pub max_step_ns: u64,
    /// Mean controller step, ns, over the samples whose step ran (`stepped_samples`).
    pub mean_step_ns: f64,
    /// Samples whose controller step ran: all but those under a latched fault, where
    /// the force is 0 and the controller is not stepped.
    pub stepped_samples: u64,
    /// Longest `Device::read`, ns.
    pub max_read_ns: u64,
    /// Longest `Device::write`, ns.
    pub max_write_ns: u64,
    /// Longest sample from wake-up to the end of its write, ns.
    pub max_sample_ns: u64,
    /// Samples whose force the limit changed.
    pub saturated_samples: u64,
    /// Samples whose controller output was not finite (zero force written instead).
    pub nonfinite_outputs: u64,
    /// Wall changes applied.
    pub wall_changes: u64,
    /// Controller changes applied.
    pub controller_changes: u64,
    /// Log rows lost because the ring buffer was full.
    pub log_dropped: u64,
}

/// The counters the loop writes.
pub(crate) struct SharedStats {
    pub(crate) rate_hz: f64,
    period_ns: u64,
    pub(crate) samples: AtomicU64,
    first_wake_ns: AtomicU64,
    last_wake_ns: AtomicU64,
    histogram: Box<[AtomicU64]>,
    intervals: AtomicU64,
    max_jitter_ns: AtomicU64,
    pub(crate) deadline_misses: AtomicU64,
    pub(crate) skipped_deadlines: AtomicU64,
    pub(crate) short_sleeps: AtomicU64,
    pub(crate) watchdog_trips: AtomicU64,
    /// Sequence of the fault fields (a seqlock): odd while the loop thread writes them,
    /// so a reader never pairs one fault's kind with another's sample.
    fault_seq: AtomicU64,
    fault_set: AtomicBool,
    fault_kind: AtomicU8,
    fault_sample: AtomicU64,
    fault_ns: AtomicU64,
    max_step_ns: AtomicU64,
    step_ns_sum: AtomicU64,
    steps: AtomicU64,
    max_read_ns: AtomicU64,
    max_write_ns: AtomicU64,
    max_sample_ns: AtomicU64,
    pub(crate) saturated: AtomicU64,
    pub(crate) nonfinite: AtomicU64,
    pub(crate) wall_changes: AtomicU64,
    pub(crate) controller_changes: AtomicU64,
    pub(crate) log_dropped: AtomicU64,
}

/// Raises an atomic maximum that only one thread writes.
#[inline]
fn raise(a: &AtomicU64, v: u64) {
    if v > a.load(Relaxed) {
        a.store(v, Relaxed);
    }
}

/// Adds to a counter that only one thread writes (a load and a store: no locked
/// read-modify-write on the loop's path).
#[inline]
pub(crate) fn bump(a: &AtomicU64, by: u64) {
    a.store(a.load(Relaxed).wrapping_add(by), Relaxed);
}

impl SharedStats {
    pub(crate) fn new(period_s: f64) -> Self {
        Self {
            rate_hz: 1.0 / period_s,
            period_ns: (period_s * 1e9).round() as u64,
            samples: AtomicU64::new(0),
            first_wake_ns: AtomicU64::new(0),
            last_wake_ns: AtomicU64::new(0),
            histogram: (0..BINS).map(|_| AtomicU64::new(0)).collect(),
            intervals: AtomicU64::new(0),
            max_jitter_ns: AtomicU64::new(0),
            deadline_misses: AtomicU64::new(0),
            skipped_deadlines: AtomicU64::new(0),
            short_sleeps: AtomicU64::new(0),
            watchdog_trips: AtomicU64::new(0),
            fault_seq: AtomicU64::new(0),
            fault_set: AtomicBool::new(false),
            fault_kind: AtomicU8::new(0),
            fault_sample: AtomicU64::new(0),
            fault_ns: AtomicU64::new(0),
            max_step_ns: AtomicU64::new(0),
            step_ns_sum: AtomicU64::new(0),
            steps: AtomicU64::new(0),
            max_read_ns: AtomicU64::new(0),
            max_write_ns: AtomicU64::new(0),
            max_sample_ns: AtomicU64::new(0),
            saturated: AtomicU64::new(0),
            nonfinite: AtomicU64::new(0),
            wall_changes: AtomicU64::new(0),
            controller_changes: AtomicU64::new(0),
            log_dropped: AtomicU64::new(0),
        }
    }

    /// A sample woke at `wake_ns` (since the loop's start) after a wake at `previous_ns`.
    #[inline]
    pub(crate) fn push_wake(&self, wake_ns: u64, previous_ns: Option<u64>) {
        match previous_ns {
            None => self.first_wake_ns.store(wake_ns, Relaxed),
            Some(p) => {
                let jitter = wake_ns.saturating_sub(p).abs_diff(self.period_ns);
                let bin = usize::try_from(jitter / BIN_NS).unwrap_or(usize::MAX).min(BINS - 1);
                if let Some(b) = self.histogram.get(bin) {
                    bump(b, 1);
                }
                bump(&self.intervals, 1);
                raise(&self.max_jitter_ns, jitter);
            }
        }
        self.last_wake_ns.store(wake_ns, Relaxed);
    }

    /// One sample's times; `step_ns` is `None` where the controller was not stepped (a
    /// latched fault), which then counts in no step statistic.
    #[inline]
    pub(crate) fn push_times(&self, read_ns: u64, step_ns: Option<u64>, write_ns: u64, sample_ns: u64) {
        raise(&self.max_read_ns, read_ns);
        if let Some(step_ns) = step_ns {
            raise(&self.max_step_ns, step_ns);
            bump(&self.step_ns_sum, step_ns);
            // Released after the sum: a reader that sees this count sees its steps' sum.
            self.steps.store(self.steps.load(Relaxed) + 1, Release);
        }
        raise(&self.max_write_ns, write_ns);
        raise(&self.max_sample_ns, sample_ns);
    }

    pub(crate) fn set_fault(&self, fault: Option<Fault>) {
        // Only the loop thread writes: mark the fields busy, write them, mark them done.
        let seq = self.fault_seq.load(Relaxed);
        self.fault_seq.store(seq.wrapping_add(1), Relaxed);
        fence(Release);
        match fault {
            Some(f) => {
                let kind = FaultKind::ALL.iter().position(|k| *k == f.kind).unwrap_or(0);
                self.fault_kind.store(kind as u8, Relaxed);
                self.fault_sample.store(f.sample, Relaxed);
                self.fault_ns.store(f.duration_ns, Relaxed);
                self.fault_set.store(true, Relaxed);
            }
            None => self.fault_set.store(false, Relaxed),
        }
        self.fault_seq.store(seq.wrapping_add(2), Release);
    }

    /// The latched fault, its fields from one write (retried while the loop thread
    /// writes them; it does so only when a fault latches or is reset).
    fn fault(&self) -> Option<Fault> {
        loop {
            let before = self.fault_seq.load(Acquire);
            if before % 2 == 1 {
                std::thread::yield_now();
                continue;
            }
            let fault = self.fault_set.load(Relaxed).then(|| Fault {
                kind: FaultKind::ALL
                    .get(usize::from(self.fault_kind.load(Relaxed)))
                    .copied()
                    .unwrap_or(FaultKind::DeviceError),
                sample: self.fault_sample.load(Relaxed),
                duration_ns: self.fault_ns.load(Relaxed),
            });
            fence(Acquire);
            if self.fault_seq.load(Relaxed) == before {
                return fault;
            }
        }
    }

    fn percentile_us(&self, counts: &[u64], total: u64, p: f64) -> f64 {
        if total == 0 {
            return 0.0;
        }
        // The smallest bin whose cumulative count reaches ⌈p·total⌉.
        let need = ((p * total as f64).ceil() as u64).max(1);
        let mut cum = 0u64;
        for (i, c) in counts.iter().enumerate() {
            cum += c;
            if cum >= need {
                if i == BINS - 1 {
                    return self.max_jitter_ns.load(Relaxed) as f64 / 1e3;
                }
                return ((i as u64 + 1) * BIN_NS) as f64 / 1e3;
            }
        }
        self.max_jitter_ns.load(Relaxed) as f64 / 1e3
    }

    pub(crate) fn snapshot(&self) -> Stats {
        let samples = self.samples.load(Relaxed);
        // Read once, before the sum: `stepped_samples` and the mean's divisor are one
        // count, and the sum holds those steps; of a running loop it may also hold the
        // step made since (the sum is not read atomically with the count).
        let steps = self.steps.load(Acquire);
        let counts: Vec<u64> = self.histogram.iter().map(|b| b.load(Relaxed)).collect();
        let total: u64 = counts.iter().sum();
        let (first, last) = (self.first_wake_ns.load(Relaxed), self.last_wake_ns.load(Relaxed));
        let achieved = if total > 0 && last > first {
            total as f64 / ((last - first) as f64 * 1e-9)
        } else {
            0.0
        };
        let max = self.max_jitter_ns.load(Relaxed) as f64 / 1e3;
        Stats {
            samples,
            rate_hz: self.rate_hz,
            achieved_rate_hz: achieved,
            jitter_us: Jitter {
                p50: self.percentile_us(&counts, total, 0.5).min(max),
                p99: self.percentile_us(&counts, total, 0.99).min(max),
                max,
            },
            deadline_misses: self.deadline_misses.load(Relaxed),
            skipped_deadlines: self.skipped_deadlines.load(Relaxed),
            short_sleeps: self.short_sleeps.load(Relaxed),
            watchdog_trips: self.watchdog_trips.load(Relaxed),
            fault: self.fault(),
            max_step_ns: self.max_step_ns.load(Relaxed),
            mean_step_ns: match steps {
                0 => 0.0,
                steps => self.step_ns_sum.load(Relaxed) as f64 / steps as f64,
            },
            stepped_samples: steps,
            max_read_ns: self.max_read_ns.load(Relaxed),
            max_write_ns: self.max_write_ns.load(Relaxed),
            max_sample_ns: self.max_sample_ns.load(Relaxed),
            saturated_samples: self.saturated.load(Relaxed),
            nonfinite_outputs: self.nonfinite.load(Relaxed),
            wall_changes: self.wall_changes.load(Relaxed),
            controller_changes: self.controller_changes.load(Relaxed),
            log_dropped: self.log_dropped.load(Relaxed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop thread latches and resets two different faults as fast as it can while
    /// another thread takes snapshots: every fault a snapshot shows is one that was
    /// written, its kind, sample and duration from the same write.
    #[test]
    fn a_snapshot_never_mixes_two_faults() {
        let s = std::sync::Arc::new(SharedStats::new(1e-3));
        let a = Fault {
            kind: FaultKind::StepOverrun,
            sample: 11,
            duration_ns: 111,
        };
        let b = Fault {
            kind: FaultKind::StaleSample,
            sample: 22,
            duration_ns: 222,
        };
        let writer = {
            let s = std::sync::Arc::clone(&s);
            std::thread::spawn(move || {
                for i in 0..200_000u32 {
                    s.set_fault(Some(if i % 2 == 0 { a } else { b }));
                    if i % 7 == 0 {
                        s.set_fault(None);
                    }
                }
            })
        };
        loop {
            let finished = writer.is_finished();
            match s.snapshot().fault {
                Some(f) if f == a || f == b => {}
                Some(f) => panic!("a mixed fault: {f:?}"),
                None => {}
            }
            if finished {
                break;
            }
        }
        writer.join().unwrap();
    }

    #[test]
    fn percentiles_are_bin_upper_edges_and_the_max_is_exact() {
        // T = 1 ms; 100 intervals: 98 exact, one 2.2 µs long, one 30 µs short.
        let s = SharedStats::new(1e-3);
        let mut t = 0u64;
        s.push_wake(t, None);
        for i in 0..100u64 {
            let prev = t;
            t += match i {
                10 => 1_002_200,
                20 => 970_000,
                _ => 1_000_000,
            };
            s.push_wake(t, Some(prev));
        }
        let st = s.snapshot();
        assert_eq!(st.jitter_us.p50, 0.5, "98 of 100 in the first bin [0, 0.5) µs");
        // The 99th of 100 sorted values is the 2.2 µs one, in bin [2, 2.5) µs.
        assert_eq!(st.jitter_us.p99, 2.5);
        assert_eq!(st.jitter_us.max, 30.0);
        // 100 intervals over 100 ms − 30 µs + 2.2 µs.
        let span_s = (100.0 * 1e6 - 30_000.0 + 2_200.0) * 1e-9;
        assert!((st.achieved_rate_hz - 100.0 / span_s).abs() < 1e-9);
    }
}
