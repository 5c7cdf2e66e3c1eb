//! `haptic-iss sweep`: a simulated Z-width (`haptic_iss_sim::sweep`): wall
//! stiffness × controller → stable or not, the largest stable stiffness per controller
//! and the certificate violations of the ISS controllers. Runs in parallel, with a
//! progress bar on a terminal; writes `sweep.csv`, `sweep.json` and `sweep.png`.

use crate::args::{flag_as_typed, parse_controllers, study_flag_error, ReferenceArg};
use crate::cmd::simulate::{apply_overrides, load_scenario};
use anyhow::Result;
use clap::ArgAction;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_sim::sweep::{run_sweep_with_progress, SweepRequest};
use haptic_iss_sim::{study, ValidScenario};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

pub use haptic_iss_sim::sweep::{geometric_grid, Cell, SweepReport, ZwidthRow};

/// Flags of `sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Base scenario (file or built-in name); its environment is replaced by the swept wall
    #[arg(long, default_value = "zwidth")]
    pub scenario: String,
    /// Controllers to sweep, comma-separated or repeated [default: every kind]
    #[arg(long = "controller", alias = "controllers", value_name = "NAME", value_delimiter = ',', action = ArgAction::Append)]
    pub controllers: Vec<String>,
    /// Smallest wall stiffness of the geometric grid, N/m
    #[arg(long, alias = "k-min", default_value_t = 100.0, allow_negative_numbers = true)]
    pub k_min_n_per_m: f64,
    /// Largest wall stiffness of the geometric grid, N/m
    #[arg(long, alias = "k-max", default_value_t = 20_000.0, allow_negative_numbers = true)]
    pub k_max_n_per_m: f64,
    /// Stiffness values of the geometric grid (2 to 10000)
    #[arg(long, default_value_t = 40)]
    pub points: usize,
    /// Wall stiffnesses, N/m, comma-separated or repeated, instead of the geometric grid
    #[arg(
        long,
        alias = "stiffness",
        value_delimiter = ',',
        action = ArgAction::Append,
        allow_negative_numbers = true,
        conflicts_with_all = ["k_min_n_per_m", "k_max_n_per_m", "points"]
    )]
    pub stiffness_n_per_m: Vec<f64>,
    /// Wall damping, N·s/m
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping_ns_per_m: f64,
    /// Initial velocity perturbation, m/s (comma-separated or repeated: one sweep per value) [default: the scenario's]
    #[arg(long = "initial-velocity-m-per-s", value_name = "V", value_delimiter = ',', action = ArgAction::Append, allow_negative_numbers = true)]
    pub initial_velocities_m_per_s: Vec<f64>,
    /// Override the scenario's computation delay, samples (0 to 16)
    #[arg(long)]
    pub delay_samples: Option<usize>,
    /// Override the rate-limit reading of the base scenario
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// Output directory (sweep.csv, sweep.json, sweep.png)
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Print the sweep.json record on stdout instead of the table (files are still written)
    #[arg(long)]
    pub json: bool,
    /// Check every ISS controller's run against the sampled-loop certificate, not only C4's
    #[arg(long)]
    pub monitor_every_iss: bool,
}

/// Runs the sweep with the scenario's own initial velocity (no files).
pub fn compute(
    base: &ValidScenario,
    kinds: &[ControllerKind],
    ks: &[f64],
    b: f64,
    progress: bool,
) -> Result<SweepReport> {
    let request = SweepRequest {
        controllers: kinds.to_vec(),
        stiffnesses_n_per_m: ks.to_vec(),
        wall_damping_ns_per_m: b,
        ..SweepRequest::new(base.clone())
    };
    run_with_bar(&request, progress, &[])
}

fn run_with_bar(request: &SweepRequest, progress: bool, flags: &[(&str, &str)]) -> Result<SweepReport> {
    let runs = request.controllers.len() * request.stiffnesses_n_per_m.len();
    let bar = ProgressBar::new((runs * request.initial_velocities_m_per_s.len().max(1)) as u64);
    if !(progress && std::io::stderr().is_terminal()) {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template("sweep {bar:40} {pos}/{len} runs ({eta})") {
        bar.set_style(style);
    }
    let report = run_sweep_with_progress(request, &|| bar.inc(1)).map_err(|e| study_flag_error(e, flags))?;
    bar.finish_and_clear();
    Ok(report)
}

/// Writes `sweep.csv`, `sweep.json` and `sweep.png` into `dir`.
pub fn write_outputs(dir: &Path, report: &SweepReport) -> Result<Vec<PathBuf>> {
    haptic_iss_report::study::write_sweep_files(dir, report)
}

/// Runs `sweep`.
pub fn run(args: &Args) -> Result<()> {
    let (kmin_flag, kmax_flag) = (
        flag_as_typed(&["--k-min-n-per-m", "--k-min"]),
        flag_as_typed(&["--k-max-n-per-m", "--k-max"]),
    );
    let kmin = crate::args::positive_flag(kmin_flag, args.k_min_n_per_m)?;
    let kmax = crate::args::positive_flag(kmax_flag, args.k_max_n_per_m)?;
    // The studies' own grid checks (range, order, points), every field named by its flag.
    let grid = haptic_iss_sim::sweep::checked_grid(kmin, kmax, args.points).map_err(|e| {
        let e = match e {
            study::StudyError::Input(m) => study::StudyError::Input(
                m.replace("k_min_n_per_m", kmin_flag)
                    .replace("k_max_n_per_m", kmax_flag),
            ),
            other => other,
        };
        study_flag_error(e, &[("points", "--points")])
    })?;
    let controllers = parse_controllers(flag_as_typed(&["--controller", "--controllers"]), &args.controllers)?;
    let mut scenario = load_scenario(&args.scenario)?;
    apply_overrides(&mut scenario, args.reference, None);
    if let Some(d) = args.delay_samples {
        study::set_delay(&mut scenario, d).map_err(|e| study_flag_error(e, &[("delay_samples", "--delay-samples")]))?;
    }
    let stiffness_flag = flag_as_typed(&["--stiffness-n-per-m", "--stiffness"]);
    let request = SweepRequest {
        stiffnesses_n_per_m: if args.stiffness_n_per_m.is_empty() {
            grid
        } else {
            args.stiffness_n_per_m.clone()
        },
        controllers,
        wall_damping_ns_per_m: args.wall_damping_ns_per_m,
        initial_velocities_m_per_s: args.initial_velocities_m_per_s.clone(),
        scenario,
        monitor_every_iss: args.monitor_every_iss,
    };
    let delay = if args.delay_samples.is_some() {
        "--delay-samples"
    } else {
        "loop.compute_delay_samples"
    };
    let flags = [
        ("wall_damping_ns_per_m", "--wall-damping-ns-per-m"),
        ("stiffness_n_per_m", stiffness_flag),
        ("initial_velocity_m_per_s", "--initial-velocity-m-per-s"),
        ("delay_samples", delay), // a delay a controller refuses: the flag's, or the scenario's
    ];
    let report = run_with_bar(&request, !args.json, &flags)?;
    write_outputs(&args.out, &report)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.zwidth_markdown());
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
