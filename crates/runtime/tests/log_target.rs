//! A log target that cannot become the file is refused when the loop starts, not after
//! the run (whose log and summary would then be lost).
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, LinearWall, SamplingPeriod};
use haptic_iss_runtime::{Actuation, Device, DeviceError, LogConfig, LoopHandle, Reading, RuntimeConfig, Wall};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A device that records whether it was opened.
struct Probe(Arc<AtomicBool>);

impl Device for Probe {
    fn name(&self) -> &'static str {
        "probe"
    }
    fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
        self.0.store(true, Ordering::Relaxed);
        Ok(())
    }
    fn read(&mut self) -> Result<Reading, DeviceError> {
        Ok(Reading::default())
    }
    fn write(&mut self, _: &Actuation<'_>) -> Result<(), DeviceError> {
        Ok(())
    }
    fn close(&mut self) {}
}

/// Pass-through at 1 kHz on a 1000 N/m linear wall.
fn pass_through_on_a_wall() -> (ControllerSpec, Wall) {
    let mut spec = ControllerSpec::paper(ControllerKind::PassThrough);
    spec.period = SamplingPeriod::from_rate_hz(1000.0).unwrap();
    let wall = Wall::new(AnyEnvironment::Linear(LinearWall::new(1000.0, 0.0).unwrap()), 0.0).unwrap();
    (spec, wall)
}

/// A 1 kHz loop without real-time priority, logging to `target`, for `samples` samples.
fn logged_to(target: &std::path::Path, samples: Option<u64>) -> RuntimeConfig {
    let mut cfg = RuntimeConfig::new(1000.0);
    cfg.realtime_priority = None;
    cfg.max_samples = samples;
    cfg.log = LogConfig {
        csv: Some(target.to_path_buf()),
        ..LogConfig::default()
    };
    cfg
}

#[test]
fn a_directory_as_the_log_file_is_refused_before_the_device_is_opened() {
    let dir = std::env::temp_dir().join(format!("hiss-log-target-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (spec, wall) = pass_through_on_a_wall();
    let with_slash = std::path::PathBuf::from(format!("{}/", dir.display()));
    for target in [dir.clone(), with_slash] {
        let cfg = logged_to(&target, Some(10));
        let opened = Arc::new(AtomicBool::new(false));
        let err = match LoopHandle::start(cfg, Probe(Arc::clone(&opened)), &spec, wall) {
            Ok(_) => panic!("{} accepted as a log file", target.display()),
            Err(e) => e.0,
        };
        assert!(err.contains("is a directory"), "{err}");
        assert!(err.contains(&dir.display().to_string()), "names the path: {err}");
        assert!(!opened.load(Ordering::Relaxed), "the device was opened");
    }
    // Nothing was left in the directory or beside it.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir(&dir).unwrap();
}

/// A symbolic link keeps pointing at its file, which gets the log; a FIFO (a device
/// node as `/dev/null` alike) is refused before the run instead of being replaced by a
/// file at its end.
#[cfg(unix)]
#[test]
fn a_linked_log_keeps_its_link_and_a_fifo_is_refused() {
    use std::os::unix::fs::FileTypeExt;
    let dir = std::env::temp_dir().join(format!("hiss-log-special-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (spec, wall) = pass_through_on_a_wall();
    let (file, link) = (dir.join("run.csv"), dir.join("latest.csv"));
    std::os::unix::fs::symlink("run.csv", &link).unwrap();
    let done = LoopHandle::start(
        logged_to(&link, Some(10)),
        Probe(Arc::new(AtomicBool::new(false))),
        &spec,
        wall,
    )
    .unwrap()
    .wait()
    .unwrap();
    assert_eq!(done.log_error, None);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(
        std::fs::read_to_string(&file).unwrap().lines().count(),
        11,
        "header and 10 rows"
    );
    let fifo = dir.join("pipe");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a NUL-terminated path; mkfifo(3) reads it only.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let err = match LoopHandle::start(
        logged_to(&fifo, Some(10)),
        Probe(Arc::new(AtomicBool::new(false))),
        &spec,
        wall,
    ) {
        Ok(_) => panic!("a FIFO accepted as a log file"),
        Err(e) => e.0,
    };
    assert!(err.contains("is a device, FIFO or socket"), "{err}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A log that cannot be written at the end (here its target became a directory during
/// the run; a full disk is the usual cause) loses the log, not the run's record: the
/// run finishes with its counters and says why the log is missing.
#[test]
fn a_log_that_fails_at_the_end_keeps_the_runs_record() {
    let dir = std::env::temp_dir().join(format!("hiss-log-late-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("run.csv");
    let (spec, wall) = pass_through_on_a_wall();
    let cfg = logged_to(&target, Some(300));
    let handle = LoopHandle::start(cfg, Probe(Arc::new(AtomicBool::new(false))), &spec, wall).unwrap();
    // A non-empty directory where the file goes: the final rename cannot replace it.
    std::fs::create_dir_all(target.join("occupied")).unwrap();
    let done = handle.wait().unwrap();
    assert_eq!(done.stats.samples, 300);
    let why = done.log_error.clone().unwrap(); // the log's failure is reported
    assert!(!why.is_empty());
    let record = serde_json::to_value(haptic_iss_runtime::summary::RunSummary::new(&done, None)).unwrap();
    assert_eq!(record["samples"], 300);
    assert_eq!(record["log_error"], serde_json::Value::String(why));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A device that cannot open: the loop never runs, and an earlier log at the target is
/// kept as it was (it used to be replaced by a file holding only the header).
#[test]
fn a_device_that_does_not_open_leaves_an_earlier_log_alone() {
    struct Closed;
    impl Device for Closed {
        fn name(&self) -> &'static str {
            "closed"
        }
        fn open(&mut self, _: SamplingPeriod) -> Result<(), DeviceError> {
            Err(DeviceError::Other("no such device"))
        }
        fn read(&mut self) -> Result<Reading, DeviceError> {
            Ok(Reading::default())
        }
        fn write(&mut self, _: &Actuation<'_>) -> Result<(), DeviceError> {
            Ok(())
        }
        fn close(&mut self) {}
    }
    let dir = std::env::temp_dir().join(format!("hiss-log-kept-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("run.csv");
    std::fs::write(&target, "earlier,log\n1,2\n").unwrap();
    let (spec, wall) = pass_through_on_a_wall();
    let cfg = logged_to(&target, None);
    let err = match LoopHandle::start(cfg, Closed, &spec, wall) {
        Ok(_) => panic!("a device that cannot open started"),
        Err(e) => e.0,
    };
    assert!(err.contains("cannot open"), "{err}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "earlier,log\n1,2\n");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["run.csv"], "no temporary file is left");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rows that did not fit the ring (a writer that fell behind) leave gaps: such a file is
/// not written — the target keeps what it held and the error says why — where before it
/// was renamed into place as if whole. The ring of two rows overflows at once: the writer
/// drains it every few milliseconds, the loop fills it every half.
#[test]
fn a_log_that_lost_rows_is_not_written_and_says_why() {
    let dir = std::env::temp_dir().join(format!("hiss-log-dropped-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("run.csv");
    std::fs::write(&target, "earlier log\n").unwrap();
    let (mut spec, wall) = pass_through_on_a_wall();
    spec.period = SamplingPeriod::from_rate_hz(2000.0).unwrap();
    let mut cfg = logged_to(&target, Some(400));
    cfg.rate_hz = 2000.0;
    cfg.log.ring_rows = 2;
    cfg.log.in_memory = true;
    let done = LoopHandle::start(cfg, Probe(Arc::new(AtomicBool::new(false))), &spec, wall)
        .unwrap()
        .wait()
        .unwrap();
    assert!(done.stats.log_dropped > 0, "{:?}", done.stats);
    let err = done.log_error.expect("an error for the lost rows");
    assert!(
        err.contains(&format!("{} rows did not fit", done.stats.log_dropped)),
        "{err}"
    );
    assert!(err.contains("run.csv"), "names the file: {err}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "earlier log\n");
    // The rows kept in memory are returned all the same, with the gaps in `sample`.
    assert_eq!(done.log.len() as u64 + done.stats.log_dropped, done.stats.samples);
    assert!(done.log.windows(2).any(|w| w[1].sample > w[0].sample + 1));
    // No partial file left beside it.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
