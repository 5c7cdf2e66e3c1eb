//! `haptic-iss identify --in LOG.csv`: m_d, b_d and f_c of paper eq 40 from a chirp log, with
//! standard errors, the paper's relative force error, the fit's condition number, optional
//! plots and a device TOML that every other command accepts through `--device-file`.

use crate::error::InputError;
use anyhow::Result;
use clap::ValueEnum;
use haptic_iss_identify::report::check_options;
use haptic_iss_identify::{
    identify_report, Columns, Identification, IdentifyError, IdentifyReport, IdentifyRequest, Log, Method, Options,
};
use haptic_iss_report::device::{identified_device_file, write_device_file};
use haptic_iss_report::io;
use std::path::{Path, PathBuf};

/// Which fit to report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum MethodArg {
    /// Force regressed on zero-phase-filtered acceleration, velocity, sgn(velocity) (the paper's)
    #[default]
    EquationError,
    /// Exactly simulated positions fitted to the measured ones (no differentiated data; slower)
    OutputError,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::EquationError => Method::EquationError,
            MethodArg::OutputError => Method::OutputError,
        }
    }
}

/// Flags of `identify`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Log CSV with a header: time (s), held force (N), position (m)
    #[arg(long = "in", value_name = "LOG.csv")]
    pub input: Option<PathBuf>,
    /// The log as a positional argument (older spelling of --in)
    #[arg(value_name = "LOG.csv", hide = true)]
    pub log: Option<PathBuf>,
    /// Fit to report
    #[arg(long, value_enum, default_value_t = MethodArg::EquationError)]
    pub method: MethodArg,
    /// Name of the time column, s
    #[arg(long, default_value = "time_s")]
    pub time_column: String,
    /// Name of the force column, N (the force held from that sample to the next)
    #[arg(long, default_value = "force_n")]
    pub force_column: String,
    /// Name of the position column, m
    #[arg(long, default_value = "position_m")]
    pub position_column: String,
    /// Order of the zero-phase Butterworth filter (1–8; doubled by the forward–backward pass)
    #[arg(long, default_value_t = 4)]
    pub filter_order: usize,
    /// Cutoff of the zero-phase filter, Hz [default: sampling rate / 10, at most 100 Hz]
    #[arg(long, allow_negative_numbers = true)]
    pub cutoff_hz: Option<f64>,
    /// Runs of ≥ 3 samples at or below this speed count as sticking (static friction balances the force), m/s [default: 2·encoder step·cutoff]
    #[arg(long, allow_negative_numbers = true)]
    pub stick_velocity_m_per_s: Option<f64>,
    /// Output error: high-pass of the position residual, Hz; 0 fits raw positions [default: 1]
    #[arg(long, allow_negative_numbers = true)]
    pub highpass_hz: Option<f64>,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
    /// Directory for plots: measured vs predicted force and residual (identify_force.png)
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Write the identified device as TOML (for --device-file of every other command)
    #[arg(long, value_name = "FILE.toml")]
    pub save_device: Option<PathBuf>,
}

/// The flag that sets an option of the library.
fn flag_of(field: &str) -> &str {
    match field {
        "cutoff_hz" => "--cutoff-hz",
        "filter_order" => "--filter-order",
        "stick_velocity_m_per_s" => "--stick-velocity-m-per-s",
        "output_error_highpass_hz" => "--highpass-hz",
        other => other,
    }
}

/// Converts a library error: input problems exit with 2 and name the file or flag.
pub fn map_error(log: &Path, e: IdentifyError) -> anyhow::Error {
    match e {
        IdentifyError::Option { field, value, expected } => InputError::new(format!(
            "{} = {} is invalid, expected {expected}",
            flag_of(field),
            haptic_iss_core::error::ShortFloat(value)
        ))
        .into(),
        IdentifyError::Fit(m) => anyhow::anyhow!("{}: fit failed: {m}", log.display()),
        other => InputError::new(format!("{}: {other}", log.display())).into(),
    }
}

impl Args {
    /// The log given as `--in` or (hidden, older) as the positional argument.
    pub fn log_path(&self) -> Result<&Path> {
        match (&self.input, &self.log) {
            (Some(p), None) | (None, Some(p)) => Ok(p),
            (Some(_), Some(_)) => crate::input_error!("give the log once, as --in LOG.csv"),
            (None, None) => crate::input_error!("--in LOG.csv is missing, expected the chirp log to identify"),
        }
    }
}

/// Loads the log and identifies it through the library; returns the record and the raw
/// identification (for the plots and the device file).
pub fn compute(args: &Args) -> Result<(IdentifyReport, Identification)> {
    let path = args.log_path()?;
    let columns = Columns {
        time: args.time_column.clone(),
        force: args.force_column.clone(),
        position: args.position_column.clone(),
    };
    let request = IdentifyRequest {
        log_name: path.display().to_string(),
        options: Options {
            method: args.method.into(),
            filter_order: args.filter_order,
            cutoff_hz: args.cutoff_hz,
            stick_velocity_m_per_s: args.stick_velocity_m_per_s,
            output_error_highpass_hz: args.highpass_hz,
        },
    };
    // The flags are checked before the file is read, so a bad flag is named first.
    check_options(&request.options).map_err(|e| map_error(path, e))?;
    let log = Log::from_csv_path(path, &columns).map_err(|e| map_error(path, e))?;
    identify_report(&log, &request).map_err(|e| map_error(path, e))
}

/// Human-readable report.
pub fn render_text(r: &IdentifyReport) -> String {
    let mut s = String::new();
    s += &format!(
        "log {}: {} samples at {:.6} Hz (period {:.6e} s, jitter rms {:.3} %, max {:.3} %)\n",
        r.log,
        r.sampling.samples,
        r.sampling.rate_hz,
        r.sampling.period_s,
        100.0 * r.sampling.jitter_rms,
        100.0 * r.sampling.jitter_max
    );
    s += &format!(
        "method {} — zero-phase Butterworth order {} at {} Hz, force aligned to the half-sample hold, stick below {:.3e} m/s\n",
        r.method, r.filter_order, r.cutoff_hz, r.stick_velocity_m_per_s
    );
    let line = |name: &str, v: f64, se: f64, ci: [f64; 2], unit: &str| {
        format!(
            "  {name} = {v:<12.6} {unit:<6} ± {se:.2e} (95 %: {:.6} … {:.6})\n",
            ci[0], ci[1]
        )
    };
    s += &line("m_d", r.mass_kg, r.std_errors.mass_kg, r.confidence_95.mass_kg, "kg");
    s += &line(
        "b_d",
        r.damping_ns_per_m,
        r.std_errors.damping_ns_per_m,
        r.confidence_95.damping_ns_per_m,
        "N·s/m",
    );
    s += &line(
        "f_c",
        r.coulomb_n,
        r.std_errors.coulomb_n,
        r.confidence_95.coulomb_n,
        "N",
    );
    s += &format!(
        "relative error ‖F − F̂‖/‖F‖ = {:.2} % (paper, Omega.7 hardware: 13.91 %)\ncondition number {:.2}\n",
        100.0 * r.relative_error,
        r.condition_number
    );
    if let Some(oe) = &r.output_error {
        s += &format!(
            "output error: position residual rms {:.3e} m ({:.3e} m after the {} high-pass), {} evaluations\n",
            oe.position_rms_m,
            oe.filtered_position_rms_m,
            oe.highpass_hz.map_or("no".to_string(), |h| format!("{h} Hz")),
            oe.evaluations,
        );
        let d = &oe.equation_error_relative_difference;
        s += &format!(
            "equation error (start) m_d = {:.6}, b_d = {:.6}, f_c = {:.6}: {:+.2} %, {:+.2} %, {:+.2} % from output error\n",
            r.equation_error.mass_kg,
            r.equation_error.damping_ns_per_m,
            r.equation_error.coulomb_n,
            100.0 * d.mass_kg,
            100.0 * d.damping_ns_per_m,
            100.0 * d.coulomb_n
        );
    }
    for n in &r.notes {
        s += &format!("note: {n}\n");
    }
    s
}

/// Runs `identify`.
pub fn run(args: &Args) -> Result<()> {
    if let Some(out) = &args.save_device {
        io::check_not_input("--save-device", out, &[("--in", Some(args.log_path()?))]).map_err(InputError::new)?;
    }
    let (report, id) = compute(args)?;
    // Check the device before writing anything, so a failed save leaves no partial output.
    let device_file = match &args.save_device {
        Some(_) => {
            let log = args.log_path()?;
            let name = log
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            Some(identified_device_file(&id, &name)?)
        }
        None => None,
    };
    if let Some(dir) = &args.plot {
        haptic_iss_report::trace::write_identification_plots(dir, &id)?;
    }
    if let (Some(path), Some(file)) = (&args.save_device, device_file) {
        write_device_file(path, &file)?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", render_text(&report));
        if let Some(dir) = &args.plot {
            println!("plot: {}", dir.join("identify_force.png").display());
        }
        if let Some(path) = &args.save_device {
            println!("device file: {} (use with --device-file)", path.display());
        }
    }
    Ok(())
}
