//! The files of `haptic-iss replay`: the trajectory CSV it reads and the record's CSV it
//! writes (docs/SCHEMAS.md, `replay`).
//!
//! Input CSV (header required): `time_s,position_m,env_force_n`, optionally
//! `velocity_m_per_s`; other columns are ignored. Errors name the file, the line and
//! the column.

use crate::io::write_atomic_with;
use anyhow::Result;
use haptic_iss_study::replay::{check_trajectory, ReplayReport, TrajectoryRow};
use std::path::Path;

/// Reads a trajectory CSV; errors name the line and column.
pub fn read_trajectory(path: &Path) -> Result<Vec<TrajectoryRow>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("--in: cannot open {}: {e}", path.display()))?;
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(file);
    let headers = reader
        .headers()
        .map_err(|e| format!("{}: cannot read the header: {e}", path.display()))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let mut idx = [0usize; 3];
    for (slot, name) in idx.iter_mut().zip(["time_s", "position_m", "env_force_n"]) {
        *slot = col(name).ok_or_else(|| {
            format!(
                "{}: missing column '{name}', expected a header with time_s,position_m,env_force_n (found: {})",
                path.display(),
                headers.iter().collect::<Vec<_>>().join(",")
            )
        })?;
    }
    let vel = col("velocity_m_per_s");
    let mut rows = Vec::new();
    for (n, record) in reader.records().enumerate() {
        let line = n + 2;
        let record = record.map_err(|e| format!("{}: line {line}: {e}", path.display()))?;
        let get = |i: usize, name: &str| -> Result<f64, String> {
            let text = record.get(i).unwrap_or("");
            text.parse().map_err(|_| {
                format!(
                    "{}: line {line}, column {name}: '{text}' is not a number",
                    path.display()
                )
            })
        };
        rows.push(TrajectoryRow {
            time_s: get(idx[0], "time_s")?,
            position_m: get(idx[1], "position_m")?,
            env_force_n: get(idx[2], "env_force_n")?,
            velocity_m_per_s: vel.map(|i| get(i, "velocity_m_per_s")).transpose()?,
        });
    }
    // The library's check names the sample (0-based) and column; the file's line is sample + 2.
    check_trajectory(&rows).map_err(|e| {
        let e = match e.strip_prefix("sample ").and_then(|r| r.split_once(',')) {
            Some((i, rest)) => match i.parse::<usize>() {
                Ok(i) => format!("line {}, column{rest}", i + 2),
                Err(_) => e,
            },
            None => format!("no data rows, expected at least one sample after the header ({e})"),
        };
        format!("{}: {e}", path.display())
    })?;
    Ok(rows)
}

/// The CSV columns, in the record's key names.
pub const COLUMNS: [&str; 13] = [
    "time_s",
    "position_m",
    "env_force_n",
    "velocity_m_per_s",
    "rendered_force_n",
    "in_contact",
    "displayed_stiffness_n_per_m",
    "rendered_stiffness_n_per_m",
    "max_stiffness_n_per_m",
    "active_limit",
    "uncompensated_force_n",
    "observed_energy_j",
    "nonfinite_inputs",
];

/// Writes the replay record `r` as the CSV of [`COLUMNS`], whole or not at all.
pub fn write_replay_csv(path: &Path, r: &ReplayReport) -> Result<()> {
    write_atomic_with(path, |w| {
        writeln!(w, "{}", COLUMNS.join(","))?;
        for i in 0..r.samples {
            let max_k = r.max_stiffness_n_per_m[i].to_f64();
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.time_s[i],
                r.position_m[i],
                r.env_force_n[i],
                r.velocity_m_per_s[i],
                r.rendered_force_n[i],
                u8::from(r.in_contact[i]),
                r.displayed_stiffness_n_per_m[i],
                r.rendered_stiffness_n_per_m[i],
                crate::io::format_number(max_k),
                r.active_limit[i],
                r.uncompensated_force_n[i],
                r.observed_energy_j[i],
                r.nonfinite_inputs
            )?;
        }
        Ok(())
    })
}
