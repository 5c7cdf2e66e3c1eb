//! The loop's log: one [`LogRow`] per sample, pushed into a wait-free ring buffer
//! (`rtrb`) by the loop and drained by a background thread into memory and/or a CSV
//! file. A full ring drops the row (counted in `Stats::log_dropped`) rather than make
//! the loop wait.
//!
//! The CSV file is written whole or not at all: rows go to a temporary file beside the
//! target, renamed onto it once the run has ended and every row is on disk.

use haptic_iss_core::error::ShortFloat;
use rtrb::{Consumer, Producer, RingBuffer};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// One sample of the loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRow {
    /// Sample index from 0.
    pub sample: u64,
    /// Wake-up of the sample since the loop's first, s.
    pub t_s: f64,
    /// The device's time stamp of its reading, s.
    pub device_time_s: f64,
    /// Measured interval since the previous wake-up, s (0 for the first sample).
    pub interval_s: f64,
    /// Measured penetration `x_h`, m; NaN where no position was read (a failed, stale
    /// or non-finite reading).
    pub measured_position_m: f64,
    /// Velocity estimate, m/s.
    pub velocity_estimate_m_per_s: f64,
    /// Environment force from the measurement, N.
    pub env_force_n: f64,
    /// Controller output, N (0 while a fault is latched: the controller is not stepped).
    pub command_force_n: f64,
    /// Force written to the device, N.
    pub applied_force_n: f64,
    /// Displayed stiffness `k_dis(n)`, N/m.
    pub displayed_stiffness_n_per_m: f64,
    /// Rendered stiffness `k_c(n)`, N/m.
    pub rendered_stiffness_n_per_m: f64,
    /// Controller step, ns (0 where it was not stepped: `fault`).
    pub step_ns: u64,
    /// A fault was latched when the force was written.
    pub fault: bool,
}

/// CSV header of [`LogRow::write_csv`]: `simulate`'s trace columns where they apply
/// (`t_s`, `measured_position_m`, `velocity_estimate_m_per_s`, `env_force_n`,
/// `command_force_n`, `applied_force_n`, `displayed_stiffness_n_per_m`,
/// `rendered_stiffness_n_per_m`), then the loop's own.
pub const LOG_HEADER: [&str; 13] = [
    "t_s",
    "measured_position_m",
    "velocity_estimate_m_per_s",
    "env_force_n",
    "command_force_n",
    "applied_force_n",
    "displayed_stiffness_n_per_m",
    "rendered_stiffness_n_per_m",
    "sample",
    "device_time_s",
    "interval_s",
    "step_ns",
    "fault",
];

impl LogRow {
    /// One CSV line in [`LOG_HEADER`] order (numbers in short form, as the simulator's
    /// CSVs: `{}` writes a wall position of 1e300 m with 300 digits).
    pub fn write_csv<W: Write>(&self, w: &mut W) -> std::io::Result<()> {
        let f = ShortFloat;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            f(self.t_s),
            f(self.measured_position_m),
            f(self.velocity_estimate_m_per_s),
            f(self.env_force_n),
            f(self.command_force_n),
            f(self.applied_force_n),
            f(self.displayed_stiffness_n_per_m),
            f(self.rendered_stiffness_n_per_m),
            self.sample,
            f(self.device_time_s),
            f(self.interval_s),
            self.step_ns,
            u8::from(self.fault)
        )
    }
}

/// Where the log goes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogConfig {
    /// Write the rows to this CSV file (whole or not at all).
    pub csv: Option<PathBuf>,
    /// Keep the rows in memory, returned with the run's result.
    pub in_memory: bool,
    /// Slots of the ring buffer (rows between two drains; 0 = one second of samples).
    pub ring_rows: usize,
}

impl LogConfig {
    /// True when rows are recorded at all.
    pub fn enabled(&self) -> bool {
        self.csv.is_some() || self.in_memory
    }
}

/// The temporary file beside `target` that becomes it at the end.
fn partial_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// The writer thread's end of the log.
pub(crate) struct LogWriter {
    /// Set by [`LogWriter::finish`]: the file is renamed into place. A writer dropped
    /// without it (the loop thread never ran) or [`LogWriter::discard`]ed removes its
    /// temporary file instead, so an earlier log at the target is kept.
    stop: Arc<AtomicBool>,
    discard: Arc<AtomicBool>,
    thread: JoinHandle<(Vec<LogRow>, Option<String>)>,
    /// The file the log becomes (`None`: in memory only).
    target: Option<PathBuf>,
}

/// The file a log is renamed over: a symbolic link's file (the link is kept; a dangling
/// link's file is made); a device, FIFO or socket is refused, since the rename would
/// replace it with a file (run as root, `/dev/null` with a CSV).
fn file_behind(target: &std::path::Path) -> Result<std::path::PathBuf, String> {
    if std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return Err(format!(
            "log file {}: is a device, FIFO or socket, expected the path of a file",
            target.display()
        ));
    }
    Ok(match std::fs::symlink_metadata(target) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(target)
            .ok()
            .or_else(|| {
                let to = std::fs::read_link(target).ok()?;
                Some(target.parent().map_or(to.clone(), |dir| dir.join(&to)))
            })
            .unwrap_or_else(|| target.to_path_buf()),
        _ => target.to_path_buf(),
    })
}

impl LogWriter {
    /// A ring of `rows` slots and the thread draining it.
    pub(crate) fn start(config: &LogConfig, rows: usize) -> Result<(Producer<LogRow>, LogWriter), String> {
        let (producer, consumer) = RingBuffer::new(rows.max(1));
        let mut named = None;
        let file = match &config.csv {
            Some(target) => {
                // Refused here, before the run: found only at the rename, a directory
                // would cost the whole run's log (and its summary) at its end.
                let ends_in_separator = target.as_os_str().to_string_lossy().ends_with(std::path::is_separator);
                if target.is_dir() || ends_in_separator {
                    return Err(format!(
                        "log file {}: is a directory, expected the path of a file",
                        target.display()
                    ));
                }
                let target = file_behind(target)?;
                named = Some(target.clone());
                let tmp = partial_path(&target);
                let f = File::create(&tmp).map_err(|e| format!("log file {}: cannot create: {e}", target.display()))?;
                Some((BufWriter::new(f), tmp, target))
            }
            None => None,
        };
        let stop = Arc::new(AtomicBool::new(false));
        let discard = Arc::new(AtomicBool::new(false));
        let (stop_seen, discard_seen) = (Arc::clone(&stop), Arc::clone(&discard));
        let keep = config.in_memory;
        let thread = std::thread::Builder::new()
            .name("haptic-log".into())
            .spawn(move || drain(consumer, file, keep, stop_seen, &discard_seen))
            .map_err(|e| format!("cannot start the log thread: {e}"))?;
        Ok((
            producer,
            LogWriter {
                stop,
                discard,
                thread,
                target: named,
            },
        ))
    }

    /// Drains what is left, finishes the file and returns the rows kept in memory, with
    /// why the file could not be written, if it could not. `rows_dropped` rows did not fit
    /// the ring during the run: the file would have gaps, so it is not written (the
    /// target keeps what it held); the rows kept in memory are returned all the same.
    pub(crate) fn finish(self, rows_dropped: u64) -> (Vec<LogRow>, Option<String>) {
        let incomplete = rows_dropped > 0 && self.target.is_some();
        if incomplete {
            self.discard.store(true, Ordering::Release);
        }
        self.stop.store(true, Ordering::Release);
        let (rows, error) = self
            .thread
            .join()
            .unwrap_or_else(|_| (Vec::new(), Some("the log thread panicked".to_string())));
        match &self.target {
            Some(target) if incomplete => (
                rows,
                Some(format!(
                    "log file {}: {rows_dropped} rows did not fit the ring buffer (its writer fell behind the loop), so \
                     the file, which would have gaps, was not written (a larger ring_rows or a faster disk)",
                    target.display()
                )),
            ),
            _ => (rows, error),
        }
    }

    /// Ends the log of a loop that never ran (its device did not open): the temporary
    /// file is removed and the target keeps what it held.
    pub(crate) fn discard(self) {
        self.discard.store(true, Ordering::Release);
        self.stop.store(true, Ordering::Release);
        let _ = self.thread.join();
    }
}

fn drain(
    mut consumer: Consumer<LogRow>,
    mut file: Option<(BufWriter<File>, PathBuf, PathBuf)>,
    keep: bool,
    stop: Arc<AtomicBool>,
    discard: &AtomicBool,
) -> (Vec<LogRow>, Option<String>) {
    let mut kept = Vec::new();
    let mut failed: Option<String> = None;
    if let Some((w, _, _)) = file.as_mut() {
        if let Err(e) = writeln!(w, "{}", LOG_HEADER.join(",")) {
            failed = Some(e.to_string());
        }
    }
    loop {
        // Read the flag before draining: rows pushed before the loop ended are then seen.
        let last = stop.load(Ordering::Acquire) || consumer.is_abandoned();
        while let Ok(row) = consumer.pop() {
            if keep {
                kept.push(row);
            }
            if let (Some((w, _, _)), None) = (file.as_mut(), &failed) {
                if let Err(e) = row.write_csv(w) {
                    failed = Some(e.to_string());
                }
            }
        }
        if last {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    if let Some((mut w, tmp, target)) = file {
        // Every row is in (the loop's producer is gone or `finish` was called); the file
        // becomes the target only on `finish`. Discarded, or the writer dropped without
        // either (the loop thread never started): the target keeps what it held.
        let commit = loop {
            // `discard` is stored before `stop`: once `stop` is seen, so is a discard.
            if stop.load(Ordering::Acquire) {
                break !discard.load(Ordering::Acquire);
            }
            if Arc::strong_count(&stop) == 1 {
                break false;
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        if !commit {
            drop(w);
            let _ = std::fs::remove_file(&tmp);
            return (kept, None);
        }
        let done = match failed {
            Some(e) => Err(e),
            None => w
                .flush()
                .and_then(|_| w.get_ref().sync_all())
                .and_then(|_| std::fs::rename(&tmp, &target))
                .map_err(|e| e.to_string()),
        };
        if let Err(e) = done {
            let _ = std::fs::remove_file(&tmp);
            return (kept, Some(format!("log file {}: {e}", target.display())));
        }
    }
    (kept, None)
}
