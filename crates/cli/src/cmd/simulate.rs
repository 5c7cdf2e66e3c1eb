//! `haptic-iss simulate`: one closed-loop run of a scenario with one controller
//! (`haptic_iss_sim::study::simulate_kind`); writes the trace CSV, `metrics.json` and PNG
//! plots (position, forces, k_dis vs k_c). Its helpers (scenario loading, trace plots)
//! serve `sweep`, `faults`, `run` and `reproduce` too.

pub use crate::args::ReferenceArg;
use crate::args::{parse_controller_kind, study_flag_error};
use crate::error::InputError;
use anyhow::Result;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_report::io::{check_targets, ensure_dir, write_csv, write_json};
use haptic_iss_report::trace::{trace_plot_paths, write_trace_plots};
use haptic_iss_sim::run::TRACE_HEADER;
use haptic_iss_sim::study::{self, RunRecord};
use haptic_iss_sim::{Metrics, MonitorReport, Outcome, TraceRow, ValidScenario};
use std::path::{Path, PathBuf};

/// Flags of `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Controller: passthrough, vc, fba, tdpa, c1, c2, c3, c3-foh, c4, c4-foh
    #[arg(long, default_value = "c2", value_parser = parse_controller_kind)]
    pub controller: ControllerKind,
    /// Scenario: a TOML file, or a built-in name (paper, force-source, zwidth)
    #[arg(long, default_value = "paper")]
    pub scenario: String,
    /// Override the scenario's rate-limit reading
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// Override the scenario's seed
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory (trace.csv, metrics.json, PNG plots)
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
    /// Print the metrics.json record on stdout instead of the text (files are still written)
    #[arg(long)]
    pub json: bool,
}

/// Parses a controller name, naming `flag` on error.
pub fn parse_controller(flag: &str, name: &str) -> Result<ControllerKind> {
    parse_controller_kind(name.trim()).map_err(|e| InputError::new(format!("{flag} = {name} is invalid: {e}")).into())
}

/// Loads a scenario from a file, or a built-in name when no such file exists.
pub fn load_scenario(spec: &str) -> Result<ValidScenario> {
    study::load_scenario(spec).map_err(|e| study_flag_error(e, &[("scenario", "--scenario")]))
}

/// Runs `kind` in `scenario` under the sampled-loop certificate's monitor (the report
/// is `None` for controllers without an ISS certificate).
pub fn run_controller_monitored(
    scenario: &ValidScenario,
    kind: ControllerKind,
    record: bool,
) -> Result<(Outcome, Option<MonitorReport>)> {
    let spec = study::controller_spec(scenario, kind).map_err(|e| study_flag_error(e, &[]))?;
    let controller = haptic_iss_core::controllers::AnyController::from_spec(&spec)
        .map_err(|e| anyhow::anyhow!("controller {}: {e}", kind.as_str()))?;
    Ok(study::run_monitored(scenario, kind, &spec, &controller, record, true))
}

/// The record of a run (`metrics.json`).
pub fn run_report(
    scenario: &ValidScenario,
    kind: ControllerKind,
    metrics: &Metrics,
    certificate: Option<MonitorReport>,
) -> RunRecord {
    RunRecord::new(scenario, kind, metrics, certificate)
}

/// Writes a trace CSV.
pub fn write_trace(path: &Path, trace: &[TraceRow]) -> Result<()> {
    write_csv(path, &TRACE_HEADER, trace.iter().map(|r| r.values()))
}

/// Applies the overrides of the flags to a scenario.
pub fn apply_overrides(scenario: &mut ValidScenario, reference: Option<ReferenceArg>, seed: Option<u64>) {
    if let Some(r) = reference {
        scenario.controller.reference = r.toml();
    }
    if let Some(s) = seed {
        scenario.setup.loop_config.seed = s;
    }
}

/// Runs `simulate`.
pub fn run(args: &Args) -> Result<()> {
    let kind = args.controller;
    let mut scenario = load_scenario(&args.scenario)?;
    apply_overrides(&mut scenario, args.reference, args.seed);
    let (report, trace) = study::simulate_kind(&scenario, kind, true).map_err(|e| study_flag_error(e, &[]))?;
    ensure_dir(&args.out)?;
    let (csv, json) = (args.out.join("trace.csv"), args.out.join("metrics.json"));
    let mut targets = vec![csv.clone(), json.clone()];
    targets.extend(trace_plot_paths(&args.out, "trace"));
    check_targets(&targets)?;
    write_trace(&csv, &trace)?;
    write_json(&json, &report)?;
    write_trace_plots(
        &args.out,
        "trace",
        &format!("{} / {}", scenario.name, kind.as_str()),
        &trace,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("{}", report.summary());
    println!("wrote {}", args.out.display());
    Ok(())
}
