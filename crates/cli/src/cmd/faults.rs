//! `haptic-iss faults`: the fault-injection matrix controller × fault × environment
//! stiffness (`haptic_iss_sim::faults`, which documents the faults and C4's model
//! margin). Writes `faults.md`, `faults.csv` (one row per run, by name), `faults.json`
//! and one heat map per stiffness, `faults_k<K>.png`.

use crate::args::{flag_as_typed, parse_controllers, study_flag_error};
use crate::cmd::simulate::load_scenario;
use anyhow::Result;
use clap::ArgAction;
use haptic_iss_sim::faults::{run_fault_matrix, FaultSizes};
use haptic_iss_sim::study;
use std::path::{Path, PathBuf};

pub use haptic_iss_sim::faults::{Fault, FaultMatrixReport, FaultMatrixRequest};

/// The request of the matrix (the name `reproduce` uses).
pub type FaultOptions = FaultMatrixRequest;

/// Flags of `faults`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Scenario: a TOML file, or a built-in name (paper, force-source, zwidth)
    #[arg(long, default_value = "paper")]
    pub scenario: String,
    /// Controllers, comma-separated or repeated [default: every kind]
    #[arg(long = "controller", alias = "controllers", value_name = "NAME", value_delimiter = ',', action = ArgAction::Append)]
    pub controllers: Vec<String>,
    /// Wall stiffnesses k_e (N/m for a linear wall, N/m^n for Hunt–Crossley), comma-separated
    /// or repeated [default: 0.4, 1 and 4 × the scenario's]
    #[arg(long, alias = "stiffness", value_delimiter = ',', action = ArgAction::Append, allow_negative_numbers = true)]
    pub stiffness_n_per_m: Vec<f64>,
    /// Sampling jitter, fraction of T (0 ≤ j < 1)
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub jitter_fraction: f64,
    /// Probability that a force update is lost (0 ≤ p < 1)
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub missed_probability: f64,
    /// Computation delay, samples (1 to 16)
    #[arg(long, default_value_t = 1)]
    pub delay_samples: usize,
    /// Position noise σ, m (> 0)
    #[arg(long, default_value_t = 5e-6, allow_negative_numbers = true)]
    pub noise_m: f64,
    /// Coarse encoder resolution, m (> 0)
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    pub encoder_resolution_m: f64,
    /// Force saturation, N (> 0)
    #[arg(long, default_value_t = 8.0, allow_negative_numbers = true)]
    pub force_limit_n: f64,
    /// Relative error of the design device parameters m_d and b_d (0 < e < 1): ±e each
    #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
    pub model_error: f64,
    /// Relative error of m_d and b_d that C4's ladder is built to cover (0 ≤ δ < 0.5)
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub c4_model_tolerance: f64,
    /// Check every ISS controller's run against the sampled-loop certificate, not only C4's
    #[arg(long)]
    pub monitor_every_iss: bool,
    /// Override the scenario's duration, s (the stability window is clipped to it)
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Override the scenario's seed
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory
    #[arg(long, default_value = "out/faults")]
    pub out: PathBuf,
    /// Print the faults.json record on stdout instead of the tables (files are still written)
    #[arg(long)]
    pub json: bool,
}

/// Runs the matrix.
pub fn compute(options: &FaultOptions) -> Result<FaultMatrixReport> {
    run_fault_matrix(options).map_err(|e| study_flag_error(e, &[]))
}

/// Runs the matrix and writes its files into `dir`; returns the markdown.
pub fn write_fault_outputs(dir: &Path, options: &FaultOptions) -> Result<String> {
    let report = compute(options)?;
    write_report(dir, &report)?;
    Ok(report.markdown())
}

/// Writes the files of a computed matrix; returns their paths.
pub fn write_report(dir: &Path, r: &FaultMatrixReport) -> Result<Vec<PathBuf>> {
    haptic_iss_report::study::write_fault_files(dir, r)
}

/// Fields of the library's requests and their flags (as typed).
fn flags() -> [(&'static str, &'static str); 10] {
    [
        ("jitter_fraction", "--jitter-fraction"),
        ("missed_probability", "--missed-probability"),
        ("delay_samples", "--delay-samples"),
        ("noise_m", "--noise-m"),
        ("encoder_resolution_m", "--encoder-resolution-m"),
        ("force_limit_n", "--force-limit-n"),
        ("model_error", "--model-error"),
        ("duration_s", "--duration-s"),
        ("stiffness", flag_as_typed(&["--stiffness-n-per-m", "--stiffness"])),
        ("c4_model_tolerance", "--c4-model-tolerance"),
    ]
}

/// The request the flags describe.
pub fn options_from_args(args: &Args) -> Result<FaultOptions> {
    let sizes = FaultSizes {
        jitter_fraction: args.jitter_fraction,
        missed_probability: args.missed_probability,
        delay_samples: args.delay_samples,
        noise_m: args.noise_m,
        encoder_resolution_m: args.encoder_resolution_m,
        force_limit_n: args.force_limit_n,
        model_error: args.model_error,
    };
    sizes.faults().map_err(|e| study_flag_error(e, &flags()))?;
    let mut scenario = load_scenario(&args.scenario)?;
    if let Some(d) = args.duration_s {
        study::set_duration(&mut scenario, d).map_err(|e| study_flag_error(e, &flags()))?;
    }
    if let Some(seed) = args.seed {
        scenario.setup.loop_config.seed = seed;
    }
    let mut request = FaultMatrixRequest::new(scenario, &sizes).map_err(|e| study_flag_error(e, &flags()))?;
    request.controllers = parse_controllers(flag_as_typed(&["--controller", "--controllers"]), &args.controllers)?;
    request.c4_model_tolerance = args.c4_model_tolerance;
    request.monitor_every_iss = args.monitor_every_iss;
    if !args.stiffness_n_per_m.is_empty() {
        request.stiffnesses.clear();
        for &k in &args.stiffness_n_per_m {
            if !request.stiffnesses.contains(&k) {
                request.stiffnesses.push(k);
            }
        }
    }
    Ok(request)
}

/// Runs `faults`.
pub fn run(args: &Args) -> Result<()> {
    let report = run_fault_matrix(&options_from_args(args)?).map_err(|e| study_flag_error(e, &flags()))?;
    let files = write_report(&args.out, &report)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.markdown());
        for f in &files {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}
