//! Simulation studies (`haptic_iss_sim::{study, sweep, faults}`): one run with its trace,
//! the Z-width sweep and the fault matrix, each returning the record of the CLI's
//! `--json` (`simulate`, `sweep`, `faults`) as a dict, with the same defaults.

use crate::record;
use haptic_iss_core::controllers::{ControllerKind, RateReference};
use haptic_iss_sim::faults::{run_fault_matrix, FaultMatrixRequest, FaultSizes};
use haptic_iss_sim::run::TRACE_HEADER;
use haptic_iss_sim::scenario::ReferenceToml;
use haptic_iss_sim::sweep::{checked_grid, run_sweep, SweepRequest};
use haptic_iss_sim::{study, StudyError, ValidScenario};
use haptic_iss_study::paper::{self, ReproduceRequest};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn study_error(e: StudyError) -> PyErr {
    match e {
        StudyError::Input(m) => PyValueError::new_err(m),
        StudyError::Failed(m) => PyRuntimeError::new_err(m),
    }
}

/// The scenario: `scenario_toml` text, else a file path or built-in name; with the
/// overrides of the reading and the seed.
fn scenario(
    name: &str,
    toml: Option<&str>,
    reference: Option<&str>,
    seed: Option<crate::Seed>,
) -> PyResult<ValidScenario> {
    let mut sc = match toml {
        Some(text) => ValidScenario::from_toml(text, "scenario_toml").map_err(|e| PyValueError::new_err(e.0))?,
        None => study::load_scenario(name).map_err(study_error)?,
    };
    if let Some(r) = reference {
        sc.controller.reference = match RateReference::parse(r) {
            Some(RateReference::Measured) => ReferenceToml::Measured,
            Some(RateReference::Rendered) => ReferenceToml::Rendered,
            None => {
                return Err(PyValueError::new_err(format!(
                    "reference = '{r}' is invalid, expected 'measured' or 'rendered'"
                )))
            }
        }
    }
    if let Some(s) = seed {
        sc.setup.loop_config.seed = s.0;
    }
    Ok(sc)
}

fn kind(keyword: &str, name: &str) -> PyResult<ControllerKind> {
    ControllerKind::parse(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{keyword} = '{name}' is unknown, expected one of {}",
            crate::controller_kinds().join(", ")
        ))
    })
}

/// The controllers named (duplicates once), every controller for `None`; an empty list
/// is refused rather than read as "every controller".
fn kinds(names: Option<Vec<String>>) -> PyResult<Vec<ControllerKind>> {
    let Some(names) = names else {
        return Ok(ControllerKind::ALL.to_vec());
    };
    non_empty("controllers", &names, "a controller name")?;
    let mut out = Vec::new();
    for n in names {
        let k = kind("controllers", &n)?;
        if !out.contains(&k) {
            out.push(k);
        }
    }
    Ok(out)
}

/// `Err` naming `field` when a list the caller passed is empty (`None` takes the default).
fn non_empty<T>(field: &str, values: &[T], what: &str) -> PyResult<()> {
    if values.is_empty() {
        Err(PyValueError::new_err(format!(
            "{field} = [] is empty, expected at least one {what} (or None for the default)"
        )))
    } else {
        Ok(())
    }
}

/// Closed-loop run of `kind` in a scenario (a built-in name or TOML file, or a TOML text
/// with `scenario_toml=`), under the sampled-loop certificate's monitor: the record of
/// `haptic-iss simulate --json` (`metrics.json`) plus `"trace"`, a dict of numpy arrays
/// with the columns of the CLI's trace CSV (empty unless `record`).
#[pyfunction]
#[pyo3(signature = (kind = "c2", scenario = "paper", *, scenario_toml = None, record = true, reference = None,
    seed = None))]
fn simulate<'py>(
    py: Python<'py>,
    kind: &str,
    scenario: &str,
    scenario_toml: Option<&str>,
    record: bool,
    reference: Option<&str>,
    seed: Option<crate::Seed>,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = self::scenario(scenario, scenario_toml, reference, seed)?;
    let k = self::kind("kind", kind)?;
    let (report, trace) = py
        .allow_threads(|| study::simulate_kind(&sc, k, record))
        .map_err(study_error)?;
    let out = self::record(py, &report)?;
    let columns = PyDict::new(py);
    if record {
        let rows: Vec<Vec<f64>> = trace.iter().map(|r| r.values()).collect();
        for (j, name) in TRACE_HEADER.iter().enumerate() {
            let col: Vec<f64> = rows.iter().map(|r| r.get(j).copied().unwrap_or(f64::NAN)).collect();
            columns.set_item(*name, col.into_pyarray(py))?;
        }
    }
    out.set_item("trace", columns)?;
    Ok(out)
}

/// Simulated Z-width (`haptic-iss sweep --json`, same defaults): every controller (or
/// `controllers`) on linear walls from `k_min_n_per_m` to `k_max_n_per_m` (`points`,
/// geometric) or at `stiffness_n_per_m`, each run started at the static equilibrium.
#[pyfunction]
#[pyo3(signature = (controllers = None, *, scenario = "zwidth", scenario_toml = None, k_min_n_per_m = None,
    k_max_n_per_m = None, points = None, stiffness_n_per_m = None, wall_damping_ns_per_m = 0.0,
    initial_velocities_m_per_s = None, delay_samples = None, reference = None, monitor_every_iss = false))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    controllers: Option<Vec<String>>,
    scenario: &str,
    scenario_toml: Option<&str>,
    k_min_n_per_m: Option<f64>,
    k_max_n_per_m: Option<f64>,
    points: Option<i128>,
    stiffness_n_per_m: Option<Vec<f64>>,
    wall_damping_ns_per_m: f64,
    initial_velocities_m_per_s: Option<Vec<f64>>,
    delay_samples: Option<i128>,
    reference: Option<&str>,
    monitor_every_iss: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let grid_given = k_min_n_per_m.is_some() || k_max_n_per_m.is_some() || points.is_some();
    if let Some(ks) = &stiffness_n_per_m {
        non_empty("stiffness_n_per_m", ks, "stiffness")?;
    }
    if grid_given && stiffness_n_per_m.is_some() {
        return Err(PyValueError::new_err(
            "stiffness_n_per_m is given with k_min_n_per_m, k_max_n_per_m or points, expected either the list or the grid (the CLI's --stiffness-n-per-m likewise)",
        ));
    }
    // The CLI's defaults: 40 points from 100 to 20 000 N/m.
    let (k_min_n_per_m, k_max_n_per_m) = (k_min_n_per_m.unwrap_or(100.0), k_max_n_per_m.unwrap_or(20_000.0));
    let points = crate::count("points", points.unwrap_or(40))?;
    let delay_samples = delay_samples.map(|d| crate::count("delay_samples", d)).transpose()?;
    let mut sc = self::scenario(scenario, scenario_toml, reference, None)?;
    if let Some(d) = delay_samples {
        study::set_delay(&mut sc, d).map_err(study_error)?;
    }
    let request = SweepRequest {
        controllers: kinds(controllers)?,
        stiffnesses_n_per_m: match stiffness_n_per_m {
            Some(ks) => ks,
            None => checked_grid(k_min_n_per_m, k_max_n_per_m, points).map_err(study_error)?,
        },
        wall_damping_ns_per_m,
        initial_velocities_m_per_s: initial_velocities_m_per_s.unwrap_or_default(),
        scenario: sc,
        monitor_every_iss,
    };
    let report = py.allow_threads(|| run_sweep(&request)).map_err(study_error)?;
    record(py, &report)
}

/// The fault-injection matrix (`haptic-iss faults --json`, same defaults): every
/// controller (or `controllers`) × the single faults of these sizes × the walls
/// `stiffness_n_per_m` (default 0.4, 1 and 4 × the scenario's k_e; the keyword of
/// `sweep()` and `faults --stiffness-n-per-m`, `stiffness` its older name), with the
/// certificate's violations per ISS run and the faults outside C4's model margin.
#[pyfunction]
#[pyo3(signature = (controllers = None, *, scenario = "paper", scenario_toml = None, stiffness_n_per_m = None,
    jitter_fraction = 0.1, missed_probability = 0.05, delay_samples = 1, noise_m = 5e-6,
    encoder_resolution_m = 1e-4, force_limit_n = 8.0, model_error = 0.3, c4_model_tolerance = 0.05,
    duration_s = None, seed = None, monitor_every_iss = false, stiffness = None))]
#[allow(clippy::too_many_arguments)]
fn faults<'py>(
    py: Python<'py>,
    controllers: Option<Vec<String>>,
    scenario: &str,
    scenario_toml: Option<&str>,
    stiffness_n_per_m: Option<Vec<f64>>,
    jitter_fraction: f64,
    missed_probability: f64,
    delay_samples: i128,
    noise_m: f64,
    encoder_resolution_m: f64,
    force_limit_n: f64,
    model_error: f64,
    c4_model_tolerance: f64,
    duration_s: Option<f64>,
    seed: Option<crate::Seed>,
    monitor_every_iss: bool,
    stiffness: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let stiffness = crate::keyword_or_older("stiffness_n_per_m", stiffness_n_per_m, "stiffness", stiffness)?;
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    let mut sc = self::scenario(scenario, scenario_toml, None, seed)?;
    if let Some(d) = duration_s {
        study::set_duration(&mut sc, d).map_err(study_error)?;
    }
    let sizes = FaultSizes {
        jitter_fraction,
        missed_probability,
        delay_samples,
        noise_m,
        encoder_resolution_m,
        force_limit_n,
        model_error,
    };
    let mut request = FaultMatrixRequest::new(sc, &sizes).map_err(study_error)?;
    request.controllers = kinds(controllers)?;
    request.c4_model_tolerance = c4_model_tolerance;
    request.monitor_every_iss = monitor_every_iss;
    if let Some(ks) = stiffness {
        non_empty("stiffness_n_per_m", &ks, "stiffness")?;
        request.stiffnesses.clear();
        for k in ks {
            if !request.stiffnesses.contains(&k) {
                request.stiffnesses.push(k);
            }
        }
    }
    let report = py.allow_threads(|| run_fault_matrix(&request)).map_err(study_error)?;
    record(py, &report)
}

/// The paper's experiment end to end: the record `haptic-iss reproduce` writes as
/// `report.json` (Table 4 with the readings and the force source, the limits, the exact
/// Z-width, the errata numbers and the reference checks; docs/SCHEMAS.md), without its
/// figures and traces. `scenario` (name or path) or `scenario_toml` replaces the paper's.
#[pyfunction]
#[pyo3(signature = (*, scenario = "paper", scenario_toml = None))]
fn reproduce<'py>(py: Python<'py>, scenario: &str, scenario_toml: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
    let mut request = ReproduceRequest::paper().map_err(|e| PyRuntimeError::new_err(e.0))?;
    request.scenario = self::scenario(scenario, scenario_toml, None, None)?;
    request.record_traces = false;
    let (report, _) = py
        .allow_threads(|| paper::reproduce(&request))
        .map_err(|e| PyRuntimeError::new_err(e.0))?;
    record(py, &report)
}

/// Adds the functions of this module to `m`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(faults, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    Ok(())
}
