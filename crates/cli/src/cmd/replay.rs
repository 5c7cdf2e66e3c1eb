//! `haptic-iss replay`: runs a recorded trajectory through a controller.
//!
//! Input CSV (header required): `time_s,position_m,env_force_n`, optionally
//! `velocity_m_per_s` (otherwise the velocity is the backward difference of the
//! position, as a device estimates it; the first sample has velocity 0). Other
//! columns are ignored. `position_m` is the penetration (positive inside the
//! wall), `env_force_n` the environment's force at that position.
//!
//! Output CSV and `--json` record: `haptic_iss_sim::replay::ReplayReport`, the input
//! columns, the velocity used, `rendered_force_n` and the controller's diagnostics under
//! the names Python uses (`displayed_stiffness_n_per_m`, `rendered_stiffness_n_per_m`, …;
//! docs/SCHEMAS.md, `replay`).

use crate::args::{ControllerArgs, DeviceArgs, EnvironmentArgs, PeriodArgs};
use crate::error::InputError;
use anyhow::{Context, Result};
use haptic_iss_report::io::write_atomic_with;
use haptic_iss_sim::replay::{check_trajectory, replay, ReplayRequest, TrajectoryRow};
use std::path::{Path, PathBuf};

/// Flags of `replay`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub controller: ControllerArgs,
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    #[command(flatten)]
    pub environment: EnvironmentArgs,
    /// Input trajectory CSV (time_s,position_m,env_force_n[,velocity_m_per_s])
    #[arg(long = "in", value_name = "IN.csv")]
    pub input: PathBuf,
    /// Output CSV
    #[arg(long = "out", value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Print the replay record as JSON instead of text (the CSV is still written)
    #[arg(long)]
    pub json: bool,
}

/// Reads a trajectory CSV; errors name the line and column.
pub fn read_trajectory(path: &Path) -> Result<Vec<TrajectoryRow>> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("--in: cannot open {}", path.display()))
        .map_err(|e| InputError::new(format!("{e:#}")))?;
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(file);
    let headers = reader
        .headers()
        .map_err(|e| InputError::new(format!("{}: cannot read the header: {e}", path.display())))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let mut idx = [0usize; 3];
    for (slot, name) in idx.iter_mut().zip(["time_s", "position_m", "env_force_n"]) {
        *slot = col(name).ok_or_else(|| {
            InputError::new(format!(
                "{}: missing column '{name}', expected a header with time_s,position_m,env_force_n (found: {})",
                path.display(),
                headers.iter().collect::<Vec<_>>().join(",")
            ))
        })?;
    }
    let vel = col("velocity_m_per_s");
    let mut rows = Vec::new();
    for (n, record) in reader.records().enumerate() {
        let line = n + 2;
        let record = record.map_err(|e| InputError::new(format!("{}: line {line}: {e}", path.display())))?;
        let get = |i: usize, name: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            text.parse().map_err(|_| {
                InputError::new(format!(
                    "{}: line {line}, column {name}: '{text}' is not a number",
                    path.display()
                ))
                .into()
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
        InputError::new(format!("{}: {e}", path.display()))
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

/// Runs `replay`.
pub fn run(args: &Args) -> Result<()> {
    let device = args.device.resolve()?;
    let period = args.period.resolve()?;
    let environment = args.environment.resolve()?;
    let spec = args.controller.spec(device, period, environment)?;
    if let (Ok(a), Ok(b)) = (std::fs::canonicalize(&args.input), std::fs::canonicalize(&args.output)) {
        if a == b {
            return Err(InputError::new(format!(
                "--out = {} is the --in file, expected another file (the trajectory would be overwritten)",
                args.output.display()
            ))
            .into());
        }
    }
    let trajectory = read_trajectory(&args.input)?;
    // Both of replay's errors come from the input: the controller's options or the log.
    let r = replay(&ReplayRequest { spec, trajectory }).map_err(InputError::new)?;
    write_atomic_with(&args.output, |w| {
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
                haptic_iss_report::io::format_number(max_k),
                r.active_limit[i],
                r.uncompensated_force_n[i],
                r.observed_energy_j[i],
                r.nonfinite_inputs
            )?;
        }
        Ok(())
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "replayed {} samples through {}: {} limited; wrote {}",
            r.samples,
            r.controller,
            r.limited_samples,
            args.output.display()
        );
    }
    Ok(())
}
