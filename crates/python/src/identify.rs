//! `haptic_iss.identify`, `haptic_iss.chirp` and `haptic_iss.replay`: the same library
//! calls as `haptic-iss identify --json`, `chirp --json` and `replay --json`, returning
//! the same records as dicts (docs/SCHEMAS.md).

use crate::{device, spec_from};
use haptic_iss_core::DeviceParams;
use haptic_iss_identify::report::{chirp as lib_chirp, identify_report, ChirpRequest, IdentifyRequest};
use haptic_iss_identify::{IdentifyError, Log, LogNoise, Method, Options, Sweep};
use haptic_iss_report::device::{identified_device_file, write_device_file};
use haptic_iss_report::io::write_atomic_with;
use haptic_iss_sim::device_file::{DeviceFile, DeviceFileError};
use haptic_iss_study::replay::{check_trajectory, replay as lib_replay, ReplayRequest, TrajectoryRow};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

use crate::json_value as to_dict;

/// The chirp's sweep law by its name (`chirp()` and `synthetic_log()`).
pub(crate) fn sweep_law(name: &str) -> PyResult<Sweep> {
    match name {
        "linear" => Ok(Sweep::Linear),
        "log" => Ok(Sweep::Log),
        other => Err(PyValueError::new_err(format!(
            "sweep = '{other}' is invalid, expected 'linear' or 'log'"
        ))),
    }
}

fn id_error(e: IdentifyError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// [`id_error`] with the library's option `field` named by the keyword the caller used
/// (`output_error_highpass_hz` is `identify(highpass_hz=)`).
pub(crate) fn renamed_error(e: IdentifyError, field: &str, keyword: &'static str) -> PyErr {
    match e {
        IdentifyError::Option {
            field: f,
            value,
            expected,
        } if f == field => id_error(IdentifyError::Option {
            field: keyword,
            value,
            expected,
        }),
        e => id_error(e),
    }
}

/// Identifies `m_d, b_d, f_c` (eq 40) from a log of time, held force and position: the
/// record of `haptic-iss identify --json` (`log` names the data in it).
#[pyfunction]
#[pyo3(signature = (time_s, force_n, position_m, *, method = "equation-error", filter_order = 4, cutoff_hz = None,
                    stick_velocity_m_per_s = None, highpass_hz = None, log = "<arrays>", save_device = None))]
#[allow(clippy::too_many_arguments)]
fn identify<'py>(
    py: Python<'py>,
    time_s: crate::Floats1<'py>,
    force_n: crate::Floats1<'py>,
    position_m: crate::Floats1<'py>,
    method: &str,
    filter_order: i128,
    cutoff_hz: Option<f64>,
    stick_velocity_m_per_s: Option<f64>,
    highpass_hz: Option<f64>,
    log: &str,
    save_device: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let filter_order = crate::count("filter_order", filter_order)?;
    let method = match method {
        "equation-error" => Method::EquationError,
        "output-error" => Method::OutputError,
        other => {
            return Err(PyValueError::new_err(format!(
                "method = '{other}' is invalid, expected 'equation-error' or 'output-error'"
            )))
        }
    };
    let data = Log {
        time_s: time_s.to_vec(),
        force_n: force_n.to_vec(),
        position_m: position_m.to_vec(),
    };
    let request = IdentifyRequest {
        log_name: log.to_string(),
        options: Options {
            method,
            filter_order,
            cutoff_hz,
            stick_velocity_m_per_s,
            output_error_highpass_hz: highpass_hz,
        },
    };
    let (report, id) = identify_report(&data, &request)
        .map_err(|e| renamed_error(e.for_arrays(), "output_error_highpass_hz", "highpass_hz"))?;
    if let Some(path) = save_device {
        let file = identified_device_file(&id, log).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
        write_device_file(Path::new(path), &file).map_err(os_error)?;
    }
    to_dict(py, &report)
}

fn os_error(e: anyhow::Error) -> PyErr {
    PyOSError::new_err(format!("{e:#}"))
}

/// The built-in device presets' names (`device_preset(name)`).
#[pyfunction]
fn device_presets() -> Vec<&'static str> {
    DeviceParams::PRESETS.iter().map(|(name, _)| *name).collect()
}

fn device_dict<'py>(py: Python<'py>, d: DeviceParams) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("mass_kg", d.mass_kg())?;
    out.set_item("damping_ns_per_m", d.damping_ns_per_m())?;
    out.set_item("coulomb_n", d.coulomb_n())?;
    Ok(out)
}

/// A built-in device (`--device NAME`): `{"mass_kg", "damping_ns_per_m", "coulomb_n"}`,
/// the keywords of every analysis and simulation (`limits(**device_preset("omega7"))`).
#[pyfunction]
#[pyo3(signature = (name = "omega7"))]
fn device_preset<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    match DeviceParams::preset(name) {
        Some(d) => device_dict(py, d),
        None => Err(PyValueError::new_err(format!(
            "name = '{name}' is invalid, expected one of {}",
            device_presets().join(", ")
        ))),
    }
}

/// The device of a device TOML file (`--device-file`; written by `save_device`, by
/// `identify(save_device=...)` and by `haptic-iss identify --save-device`): the keywords
/// `{"mass_kg", "damping_ns_per_m", "coulomb_n"}`. With `identification=True`, the pair
/// `(device, provenance)`, the file's `[identification]` table as a dict or None.
#[pyfunction]
#[pyo3(signature = (path, *, identification = false))]
fn load_device<'py>(py: Python<'py>, path: &str, identification: bool) -> PyResult<Bound<'py, PyAny>> {
    let text = std::fs::read_to_string(path).map_err(|e| PyOSError::new_err(format!("cannot read {path}: {e}")))?;
    let (file, device) = DeviceFile::parse(&text).map_err(|e| {
        PyValueError::new_err(match e {
            DeviceFileError::Syntax(m) => format!("{path}:{m}"),
            DeviceFileError::Param(e) => format!("{path}: [device] {e}"),
        })
    })?;
    let d = device_dict(py, device)?.into_any();
    if !identification {
        return Ok(d);
    }
    let provenance = match &file.identification {
        Some(t) => to_dict(py, t)?,
        None => py.None().into_bound(py),
    };
    Ok((d, provenance).into_pyobject(py)?.into_any())
}

/// Writes a device TOML file of `m_d, b_d, f_c` (whole or not at all), for `--device-file`
/// and `load_device`.
#[pyfunction]
#[pyo3(signature = (path, *, mass_kg, damping_ns_per_m, coulomb_n = 0.0))]
fn save_device(path: &str, mass_kg: f64, damping_ns_per_m: f64, coulomb_n: f64) -> PyResult<()> {
    let d = device(mass_kg, damping_ns_per_m, coulomb_n)?;
    write_device_file(Path::new(path), &DeviceFile::new(d, None)).map_err(os_error)
}

/// The identification chirp (paper section V), or with `simulate_device=True` a synthetic
/// log of a model device (default the Omega.7): the record of `haptic-iss chirp --json`.
/// With `out` the CSV is written there (and `out` is in the record).
#[pyfunction]
#[pyo3(signature = (*, f0_hz = 0.1, f1_hz = 30.0, amplitude_n = 1.5, duration_s = 20.0, rate_hz = 1000.0,
                    sweep = "linear", simulate_device = false, mass_kg = None, damping_ns_per_m = None,
                    coulomb_n = None, force_noise_n = None, encoder_resolution_m = None, seed = None, out = None))]
#[allow(clippy::too_many_arguments)]
fn chirp<'py>(
    py: Python<'py>,
    f0_hz: f64,
    f1_hz: f64,
    amplitude_n: f64,
    duration_s: f64,
    rate_hz: f64,
    sweep: &str,
    simulate_device: bool,
    mass_kg: Option<f64>,
    damping_ns_per_m: Option<f64>,
    coulomb_n: Option<f64>,
    force_noise_n: Option<f64>,
    encoder_resolution_m: Option<f64>,
    seed: Option<crate::Seed>,
    out: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let sweep = sweep_law(sweep)?;
    let simulate = if simulate_device {
        let d = match (mass_kg, damping_ns_per_m) {
            (Some(m), Some(b)) => device(m, b, coulomb_n.unwrap_or(0.0))?,
            (None, None) if coulomb_n.is_none() => DeviceParams::OMEGA7,
            _ => {
                return Err(PyValueError::new_err(
                    "give mass_kg and damping_ns_per_m together (coulomb_n optional)",
                ))
            }
        };
        let t = LogNoise::TYPICAL;
        let noise = LogNoise {
            force_std_n: force_noise_n.unwrap_or(t.force_std_n),
            encoder_resolution_m: encoder_resolution_m.unwrap_or(t.encoder_resolution_m),
            seed: seed.as_ref().map_or(t.seed, |s| s.0),
        };
        Some((d, noise))
    } else if mass_kg.is_some()
        || damping_ns_per_m.is_some()
        || coulomb_n.is_some()
        || force_noise_n.is_some()
        || encoder_resolution_m.is_some()
        || seed.is_some()
    {
        return Err(PyValueError::new_err(
            "device and noise options only apply with simulate_device=True",
        ));
    } else {
        None
    };
    let request = ChirpRequest {
        f0_hz,
        f1_hz,
        amplitude_n,
        duration_s,
        rate_hz,
        sweep,
        simulate,
    };
    let (mut report, data) = lib_chirp(&request).map_err(|e| renamed_error(e, "force_std_n", "force_noise_n"))?;
    if let Some(path) = out {
        write_atomic_with(Path::new(path), |w| data.write_csv(w).map_err(Into::into)).map_err(os_error)?;
        report.out = Some(path.to_string());
    }
    to_dict(py, &report)
}

/// Runs a recorded trajectory through a controller (`kind`, and `options` as the keywords
/// of `Controller`):
/// the record of `haptic-iss replay --json` (one list per column; `velocity_m_per_s=None`
/// takes the backward difference of the position, 0 at the first sample).
#[pyfunction]
#[pyo3(signature = (kind, time_s, position_m, env_force_n, velocity_m_per_s = None, options = None))]
fn replay<'py>(
    py: Python<'py>,
    kind: &str,
    time_s: crate::Floats1<'py>,
    position_m: crate::Floats1<'py>,
    env_force_n: crate::Floats1<'py>,
    velocity_m_per_s: Option<crate::Floats1<'py>>,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (time_s, position_m, env_force_n) = (time_s.to_vec(), position_m.to_vec(), env_force_n.to_vec());
    let velocity_m_per_s = velocity_m_per_s.map(|v| v.to_vec());
    let n = time_s.len();
    let lens = [
        position_m.len(),
        env_force_n.len(),
        velocity_m_per_s.as_ref().map_or(n, Vec::len),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(PyValueError::new_err(format!(
            "time_s has {n} samples, position_m {}, env_force_n {}, velocity_m_per_s {}: expected the same length",
            lens[0], lens[1], lens[2]
        )));
    }
    let trajectory: Vec<TrajectoryRow> = (0..n)
        .map(|i| TrajectoryRow {
            time_s: time_s[i],
            position_m: position_m[i],
            env_force_n: env_force_n[i],
            velocity_m_per_s: velocity_m_per_s.as_ref().map(|v| v[i]),
        })
        .collect();
    check_trajectory(&trajectory).map_err(PyValueError::new_err)?;
    let spec = spec_from(kind, options.as_ref())?;
    let report = lib_replay(&ReplayRequest { spec, trajectory }).map_err(PyValueError::new_err)?;
    to_dict(py, &report)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(chirp, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(device_presets, m)?)?;
    m.add_function(wrap_pyfunction!(device_preset, m)?)?;
    m.add_function(wrap_pyfunction!(load_device, m)?)?;
    m.add_function(wrap_pyfunction!(save_device, m)?)?;
    Ok(())
}
