//! Loading and checking a device log: CSV with a header, one row per sample.
//!
//! Default columns `time_s,force_n,position_m` (other names selectable). Every value must be
//! finite, time strictly increasing and the sampling near-uniform (the zero-phase filter
//! assumes a constant period); each problem is reported with its line and column.

use crate::error::IdentifyError;
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::DeviceParams;
use std::io::Read;

/// A log: the force `force_n[n]` is the value commanded (and held) from `time_s[n]` on,
/// `position_m[n]` the encoder reading at `time_s[n]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// Sample times, s (strictly increasing).
    pub time_s: Vec<f64>,
    /// Held force, N.
    pub force_n: Vec<f64>,
    /// Measured position, m.
    pub position_m: Vec<f64>,
}

/// Column names to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Time column (s).
    pub time: String,
    /// Force column (N).
    pub force: String,
    /// Position column (m).
    pub position: String,
}

impl Default for Columns {
    fn default() -> Self {
        Self {
            time: "time_s".into(),
            force: "force_n".into(),
            position: "position_m".into(),
        }
    }
}

/// Minimum number of samples accepted for identification.
pub const MIN_SAMPLES: usize = 200;

/// Largest accepted deviation of one sampling interval from the mean interval (fraction).
pub const MAX_INTERVAL_DEVIATION: f64 = 0.25;

/// Largest force of a log, N, in size (`DeviceParams::MAX_RECORDED_FORCE_N`): forces of
/// 1e300 N gave estimates of 1e299 and standard errors of inf.
pub const MAX_LOG_FORCE_N: f64 = DeviceParams::MAX_RECORDED_FORCE_N;

/// Largest position of a log, m, in size (`DeviceParams::MAX_RECORDED_POSITION_M`).
pub const MAX_LOG_POSITION_M: f64 = DeviceParams::MAX_RECORDED_POSITION_M;

/// Timing statistics of a log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Number of samples.
    pub samples: usize,
    /// Mean sampling interval, s.
    pub period_s: f64,
    /// RMS deviation of the intervals from the mean, as a fraction of the mean.
    pub jitter_rms: f64,
    /// Largest deviation of one interval from the mean, as a fraction of the mean.
    pub jitter_max: f64,
}

fn log_error(line: u64, column: &str, message: impl Into<String>) -> IdentifyError {
    IdentifyError::Log {
        line,
        column: column.to_string(),
        message: message.into(),
    }
}

impl Log {
    /// Reads a CSV log (header line first) from `reader` and checks it with [`Log::check`].
    pub fn from_csv_reader(reader: impl Read, columns: &Columns) -> Result<Self, IdentifyError> {
        let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(reader);
        let header = rdr
            .headers()
            .map_err(|e| log_error(1, "header", format!("cannot read the header: {e}")))?
            .clone();
        if header.iter().all(str::is_empty) {
            return Err(log_error(
                1,
                "header",
                "the file is empty, expected a header line (e.g. time_s,force_n,position_m) and rows",
            ));
        }
        let find = |name: &str| -> Result<usize, IdentifyError> {
            header.iter().position(|h| h == name).ok_or_else(|| {
                log_error(
                    1,
                    name,
                    format!(
                        "column not found in the header (found: {}); choose another name with the column flags",
                        header.iter().collect::<Vec<_>>().join(", ")
                    ),
                )
            })
        };
        let idx = [find(&columns.time)?, find(&columns.force)?, find(&columns.position)?];
        let names = [&columns.time, &columns.force, &columns.position];
        let mut log = Log::default();
        let mut record = csv::StringRecord::new();
        loop {
            match rdr.read_record(&mut record) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => {
                    let line = e.position().map_or(0, |p| p.line());
                    return Err(log_error(line, "row", format!("malformed CSV row: {e}")));
                }
            }
            let line = record.position().map_or(0, |p| p.line());
            let mut values = [0.0f64; 3];
            for ((value, &i), name) in values.iter_mut().zip(&idx).zip(names) {
                let text = record
                    .get(i)
                    .ok_or_else(|| log_error(line, name, "missing value (row has too few fields)"))?;
                let v: f64 = text
                    .parse()
                    .map_err(|_| log_error(line, name, format!("'{text}' is not a number")))?;
                if !v.is_finite() {
                    return Err(log_error(
                        line,
                        name,
                        format!("{v} is not finite, expected a finite number"),
                    ));
                }
                *value = v;
            }
            let [t, f, x] = values;
            log.time_s.push(t);
            log.force_n.push(f);
            log.position_m.push(x);
        }
        log.check_with_names(columns)?;
        Ok(log)
    }

    /// Reads and checks a CSV file.
    pub fn from_csv_path(path: &std::path::Path, columns: &Columns) -> Result<Self, IdentifyError> {
        let file = std::fs::File::open(path)
            .map_err(|e| IdentifyError::Data(format!("cannot open log {}: {e}", path.display())))?;
        Self::from_csv_reader(std::io::BufReader::new(file), columns)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// `true` when the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Checks the log with the default column names in messages (lines assume a header line).
    pub fn check(&self) -> Result<Sampling, IdentifyError> {
        self.check_with_names(&Columns::default())
    }

    /// Checks: equal lengths, finite values, at least [`MIN_SAMPLES`], strictly increasing
    /// time, every interval within [`MAX_INTERVAL_DEVIATION`] of the mean, and excitation
    /// (the force varies and the position moves). Line numbers count the header as line 1.
    pub fn check_with_names(&self, columns: &Columns) -> Result<Sampling, IdentifyError> {
        let n = self.len();
        if self.force_n.len() != n || self.position_m.len() != n {
            return Err(IdentifyError::Data(format!(
                "columns have different lengths: {} times, {} forces, {} positions",
                n,
                self.force_n.len(),
                self.position_m.len()
            )));
        }
        let line_of = |i: usize| i as u64 + 2;
        for (name, col) in [
            (&columns.time, &self.time_s),
            (&columns.force, &self.force_n),
            (&columns.position, &self.position_m),
        ] {
            if let Some((i, v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(log_error(
                    line_of(i),
                    name,
                    format!("{v} is not finite, expected a finite number"),
                ));
            }
        }
        for (name, col, max, unit) in [
            (&columns.force, &self.force_n, MAX_LOG_FORCE_N, "N"),
            (&columns.position, &self.position_m, MAX_LOG_POSITION_M, "m"),
        ] {
            if let Some((i, v)) = col.iter().enumerate().find(|(_, v)| v.abs() > max) {
                return Err(log_error(
                    line_of(i),
                    name,
                    format!(
                        "{} {unit} is too large, expected at most {max:e} {unit} in size (SI units)",
                        ShortFloat(*v)
                    ),
                ));
            }
        }
        if n < MIN_SAMPLES {
            return Err(IdentifyError::Data(format!(
                "the log has {n} samples, expected at least {MIN_SAMPLES} (a chirp of several seconds)"
            )));
        }
        for (i, w) in self.time_s.windows(2).enumerate() {
            if let [a, b] = w {
                if b <= a {
                    return Err(log_error(
                        line_of(i + 1),
                        &columns.time,
                        format!(
                            "time {} s does not increase (previous sample: {} s), expected strictly increasing time",
                            ShortFloat(*b),
                            ShortFloat(*a)
                        ),
                    ));
                }
            }
        }
        let (first, last) = match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => return Err(IdentifyError::Data("the log is empty".into())),
        };
        let period_s = (last - first) / (n - 1) as f64;
        // A loop's period (`SamplingPeriod`): a log sampled every 10 s gave m_d = 2.9e7 kg.
        if haptic_iss_core::SamplingPeriod::new(period_s).is_err() {
            return Err(IdentifyError::Data(format!(
                "{}: the mean sampling interval {} s is outside 1e-6 <= T < 2 s, expected a loop from 0.5 Hz to 1 MHz",
                columns.time,
                ShortFloat(period_s)
            )));
        }
        let mut sum_sq = 0.0;
        let mut jitter_max = 0.0f64;
        for (i, w) in self.time_s.windows(2).enumerate() {
            if let [a, b] = w {
                let dev = ((b - a) - period_s) / period_s;
                sum_sq += dev * dev;
                if dev.abs() > MAX_INTERVAL_DEVIATION {
                    return Err(log_error(
                        line_of(i + 1),
                        &columns.time,
                        format!(
                            "sampling interval {} s deviates {:.0} % from the mean {} s, expected near-uniform sampling (within {:.0} %)",
                            b - a,
                            100.0 * dev,
                            period_s,
                            100.0 * MAX_INTERVAL_DEVIATION
                        ),
                    ));
                }
                jitter_max = jitter_max.max(dev.abs());
            }
        }
        let jitter_rms = (sum_sq / (n - 1) as f64).sqrt();
        let range = |v: &[f64]| {
            let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
            hi - lo
        };
        let force_range = range(&self.force_n);
        if force_range <= 0.0 {
            // A whole column, not one of its lines.
            return Err(IdentifyError::Data(format!(
                "{}: the force is constant over all {n} samples: no excitation, expected a chirp",
                columns.force
            )));
        }
        let position_range = range(&self.position_m);
        if position_range <= 0.0 {
            return Err(IdentifyError::Data(format!(
                "{}: the position never changes over all {n} samples: the device did not move, expected a response to the force",
                columns.position
            )));
        }
        Ok(Sampling {
            samples: n,
            period_s,
            jitter_rms,
            jitter_max,
        })
    }

    /// Writes the log as CSV with the default column names.
    pub fn write_csv(&self, writer: impl std::io::Write) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_writer(writer);
        w.write_record(["time_s", "force_n", "position_m"])?;
        for ((t, f), x) in self.time_s.iter().zip(&self.force_n).zip(&self.position_m) {
            // Shortest round-trip text, in exponent form for the tiny and the huge.
            w.write_record([t, f, x].map(|v| ShortFloat(*v).to_string()))?;
        }
        w.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    fn text(rows: usize, f: impl Fn(usize) -> String) -> String {
        let mut s = String::from("time_s,force_n,position_m\n");
        for i in 0..rows {
            s += &f(i);
            s.push('\n');
        }
        s
    }

    fn good_row(i: usize) -> String {
        let t = i as f64 * 1e-3;
        format!("{t},{},{}", (t * 10.0).sin(), 1e-3 * (t * 10.0).cos())
    }

    fn err(s: &str, cols: &Columns) -> IdentifyError {
        Log::from_csv_reader(s.as_bytes(), cols).unwrap_err()
    }

    #[test]
    fn a_time_that_does_not_increase_is_shown_short() {
        let rows = text(300, |i| if i == 17 { "1e300,0,0".into() } else { good_row(i) });
        let e = err(&rows, &Columns::default()).to_string();
        assert!(e.contains("s does not increase (previous sample: 1e300 s)"), "{e}");
    }

    #[test]
    fn reads_a_good_log_and_reports_its_sampling() {
        let log = Log::from_csv_reader(text(300, good_row).as_bytes(), &Columns::default()).unwrap();
        assert_eq!(log.len(), 300);
        let s = log.check().unwrap();
        assert!((s.period_s - 1e-3).abs() < 1e-12);
        assert!(s.jitter_max < 1e-9);
    }

    #[test]
    fn every_problem_names_line_and_column() {
        let cols = Columns::default();
        let e = err(&text(300, good_row).replace("position_m", "pos"), &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 1, column, .. } if column == "position_m"),
            "{e}"
        );
        let nan = text(300, |i| if i == 57 { "0.057,nan,0".into() } else { good_row(i) });
        let e = err(&nan, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 59, column, .. } if column == "force_n"),
            "{e}"
        );
        let word = text(300, |i| if i == 3 { "0.003,1,abc".into() } else { good_row(i) });
        let e = err(&word, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 5, column, .. } if column == "position_m"),
            "{e}"
        );
        let back = text(300, |i| if i == 100 { "0.0985,0,0".into() } else { good_row(i) });
        let e = err(&back, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 102, column, .. } if column == "time_s"),
            "{e}"
        );
        let gap = text(300, |i| good_row(if i >= 150 { i + 1 } else { i }));
        let e = err(&gap, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 152, column, .. } if column == "time_s"),
            "{e}"
        );
        assert!(e.to_string().contains("near-uniform"), "{e}");
        // Values beyond the log's bounds (other units, or corrupt) name their line.
        let huge = text(300, |i| if i == 10 { "0.01,-2e6,0".into() } else { good_row(i) });
        let e = err(&huge, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 12, column, message } if column == "force_n" && message.contains("-2000000 N is too large") && message.contains("1e6 N")),
            "{e}"
        );
        let far = text(300, |i| if i == 20 { "0.02,0,1e300".into() } else { good_row(i) });
        let e = err(&far, &cols);
        assert!(
            matches!(&e, IdentifyError::Log { line: 22, column, message } if column == "position_m" && message.contains("1e300 m")),
            "{e}"
        );
        let at_bounds = text(300, |i| {
            if i == 20 {
                format!("0.02,{MAX_LOG_FORCE_N},-{MAX_LOG_POSITION_M}")
            } else {
                good_row(i)
            }
        });
        assert!(Log::from_csv_reader(at_bounds.as_bytes(), &cols).is_ok());
        // An empty file is said to be empty, not to lack a column.
        for empty in ["", "\n", "  \n"] {
            let e = err(empty, &cols);
            assert!(e.to_string().contains("the file is empty"), "{empty:?}: {e}");
        }
    }

    #[test]
    fn too_short_and_unexcited_logs_are_rejected() {
        let cols = Columns::default();
        let e = err(&text(50, good_row), &cols);
        assert!(matches!(&e, IdentifyError::Data(m) if m.contains("50 samples")), "{e}");
        let flat = text(300, |i| format!("{},0.5,{}", i as f64 * 1e-3, i as f64 * 1e-6));
        let e = err(&flat, &cols);
        // A whole column is named without a line.
        assert!(
            matches!(&e, IdentifyError::Data(m) if m.starts_with("force_n: the force is constant")),
            "{e}"
        );
        assert!(e.to_string().contains("no excitation"), "{e}");
        // Sampled every 10 s: no loop's period.
        let slow = text(300, |i| {
            let t = i as f64 * 10.0;
            format!("{t},{},{}", (t * 0.01).sin(), 1e-3 * (t * 0.01).cos())
        });
        let e = err(&slow, &cols);
        assert!(
            matches!(&e, IdentifyError::Data(m) if m.starts_with("time_s: the mean sampling interval 10 s")),
            "{e}"
        );
        let still = text(300, |i| format!("{},{},0.01", i as f64 * 1e-3, (i as f64).sin()));
        let e = err(&still, &cols);
        assert!(
            matches!(&e, IdentifyError::Data(m) if m.starts_with("position_m: the position never changes")),
            "{e}"
        );
    }

    #[test]
    fn other_column_names_and_order() {
        let s = (0..300)
            .map(|i| format!("{},{},{},7", 1e-6 * i as f64, (i as f64).sin(), 1e-3 * i as f64))
            .collect::<Vec<_>>()
            .join("\n");
        let s = format!("x,F,t,extra\n{s}\n");
        let cols = Columns {
            time: "t".into(),
            force: "F".into(),
            position: "x".into(),
        };
        let log = Log::from_csv_reader(s.as_bytes(), &cols).unwrap();
        assert_eq!(log.time_s[2], 2e-3);
        assert_eq!(log.position_m[2], 2e-6);
    }

    #[test]
    fn write_then_read_round_trips() {
        let log = Log::from_csv_reader(text(300, good_row).as_bytes(), &Columns::default()).unwrap();
        let mut buf = Vec::new();
        log.write_csv(&mut buf).unwrap();
        let back = Log::from_csv_reader(buf.as_slice(), &Columns::default()).unwrap();
        assert_eq!(log, back);
    }
}
