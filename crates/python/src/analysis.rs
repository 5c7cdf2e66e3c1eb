//! Wrappers of the analysis (c2d, Bode, hold Taylor coefficients, Z-width),
//! identification and simulation crates.

use crate::{device, period, value_error};
use haptic_iss_analysis::c2d_report::c2d_report;
use haptic_iss_analysis::limits::{Certificate, LimitsRequest, LoopCompensator};
use haptic_iss_analysis::tf::{DiscreteTf, TransferFunction};
use haptic_iss_analysis::zwidth_report::ZwidthRequest;
use haptic_iss_analysis::{
    hold_taylor as core_hold_taylor, stiffness_budget, AnalysisError, BudgetInput, Method, VelocityEstimate, Wall,
    ZwidthLoop,
};
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::registry::CompensatorKind;
use haptic_iss_identify::{synthetic_log, ChirpSpec, LogNoise};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn analysis_error(e: AnalysisError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn method(name: &str, prewarp_hz: Option<f64>) -> PyResult<Method> {
    Method::from_name(name, prewarp_hz).map_err(analysis_error)
}

/// Continuous-to-discrete conversion (paper Table 2): the record of `haptic-iss c2d
/// --json` (docs/SCHEMAS.md) — `num`, `den` of H(z) (descending powers of z, `den`
/// leading 1), the model, poles, zeros, DC gain and the inverse's causality and
/// stability. Without `num` and `den`, the sampler/hold's Padé model `1/(T/2·s + 1)`.
#[pyfunction]
#[pyo3(signature = (num = None, den = None, period_s = 0.002, method = "zoh", *, prewarp_hz = None))]
fn c2d<'py>(
    py: Python<'py>,
    num: Option<Vec<f64>>,
    den: Option<Vec<f64>>,
    period_s: f64,
    method: &str,
    prewarp_hz: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = self::method(method, prewarp_hz)?;
    let model = match (num, den) {
        (Some(n), Some(d)) => Some(TransferFunction::new(&n, &d).map_err(analysis_error)?),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "num and den are given together (a model G(s)), or neither (the Padé sampler/hold)",
            ))
        }
    };
    let r = c2d_report(model.as_ref(), period_s, m).map_err(analysis_error)?;
    crate::record(py, &r)
}

/// Bode data of `num/den`: continuous in `s` when `period_s` is None, discrete in `z`
/// otherwise. Returns `{"frequency_hz", "magnitude_db", "phase_deg"}` (phase unwrapped).
#[pyfunction]
#[pyo3(signature = (num, den, frequency_hz, period_s = None))]
fn bode<'py>(
    py: Python<'py>,
    num: Vec<f64>,
    den: Vec<f64>,
    frequency_hz: crate::Floats1<'py>,
    period_s: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let f: Vec<f64> = frequency_hz.as_array().iter().copied().collect();
    let b = haptic_iss_analysis::freq::bode_of_coefficients(&num, &den, period_s, &f).map_err(analysis_error)?;
    let out = PyDict::new(py);
    out.set_item("frequency_hz", b.frequency_hz.into_pyarray(py))?;
    out.set_item("magnitude_db", b.magnitude_db.into_pyarray(py))?;
    out.set_item("phase_deg", b.phase_deg.into_pyarray(py))?;
    Ok(out)
}

fn curves<'py>(py: Python<'py>, curves: Vec<haptic_iss_analysis::freq::Curve>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    curves
        .into_iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("name", c.name)?;
            d.set_item("frequency_hz", c.bode.frequency_hz.into_pyarray(py))?;
            d.set_item("magnitude_db", c.bode.magnitude_db.into_pyarray(py))?;
            d.set_item("phase_deg", c.bode.phase_deg.into_pyarray(py))?;
            Ok(d)
        })
        .collect()
}

/// What `haptic-iss bode` computes: `{"summary", "fig6", "fig8"}`. `summary` is its
/// `bode_summary.json` record (`C(z)`'s causality and stability, `H(0)`, `H'(0)`,
/// `H''(0)` of `H(s) = ZOH·sampler·C(e^{sT})`, Table 2; `files` empty); `fig6` (sampler +
/// ZOH, its Padé model and each discretization) and `fig8` (`H(s)` and `H(0) + H'(0)s`)
/// are lists of curves `{"name", "frequency_hz", "magnitude_db", "phase_deg"}`, the
/// columns of its CSVs. `C(z)` is a `compensator` by name, or any `c_num`/`c_den`
/// (descending powers of z), named `"user"` as `--c-num/--c-den` are.
#[pyfunction]
#[pyo3(signature = (*, period_s = 0.002, compensator = "foh", compensator_coefficients = None, c_num = None, c_den = None))]
fn bode_figures<'py>(
    py: Python<'py>,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    c_num: Option<Vec<f64>>,
    c_den: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let per = period(period_s)?;
    let t = per.seconds();
    let (label, c) = match (c_num, c_den) {
        (Some(_), Some(_)) if compensator_coefficients.is_some() => {
            return Err(PyValueError::new_err(
                "compensator_coefficients is invalid with c_num and c_den, expected one C(z): a named or custom compensator, or c_num/c_den",
            ))
        }
        (Some(num), Some(den)) => {
            // The name is not used with coefficients, but a wrong one is still refused.
            crate::compensator(if compensator == "custom" { "none" } else { compensator }, None)?;
            ("user", DiscreteTf::new(&num, &den, t).map_err(analysis_error)?)
        }
        (None, None) => {
            let c = match crate::compensator(compensator, compensator_coefficients)? {
                Some(c) => DiscreteTf::from_core_compensator(&c, t),
                None => DiscreteTf::new(&[1.0], &[1.0], t),
            };
            let label = if compensator == "custom" { "user" } else { compensator };
            (label, c.map_err(analysis_error)?)
        }
        _ => return Err(PyValueError::new_err("c_num and c_den are given together, or neither")),
    };
    let (summary, fig6, fig8) = haptic_iss_analysis::freq::bode_summary(per, label, &c).map_err(analysis_error)?;
    let out = PyDict::new(py);
    out.set_item("summary", crate::record(py, &summary)?)?;
    out.set_item("fig6", curves(py, fig6)?)?;
    out.set_item("fig8", curves(py, fig8)?)?;
    Ok(out)
}

/// Taylor coefficients of `H(s) = ZOH·sampler·C(e^{sT})` at `s = 0` (eq 33, docs/ERRATA.md item 3):
/// `{"dc_gain", "hprime_s", "hsecond_s2"}`.
#[pyfunction]
#[pyo3(signature = (*, period_s = 0.002, compensator = "none", compensator_coefficients = None))]
fn hold_taylor<'py>(
    py: Python<'py>,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let per = period(period_s)?;
    let c = crate::compensator(compensator, compensator_coefficients)?
        .map(|c| DiscreteTf::from_core_compensator(&c, per.seconds()))
        .transpose()
        .map_err(analysis_error)?;
    let t = core_hold_taylor(c.as_ref(), per.seconds()).map_err(analysis_error)?;
    let out = PyDict::new(py);
    out.set_item("dc_gain", t.dc_gain)?;
    out.set_item("hprime_s", t.hprime_s)?;
    out.set_item("hsecond_s2", t.hsecond_s2)?;
    Ok(out)
}

/// The compensator `C(z) = 1/H(z)`, `H = c2d(1/(T/2·s + 1), T, method)` (eq 31–32), with
/// what it is: `{"num", "den", "period_s", "causal", "stable", "pole_radius",
/// "dc_gain", "hprime_s", "hsecond_s2"}` (the Taylor entries None when C has a pole at 1).
#[pyfunction]
#[pyo3(signature = (period_s = 0.002, method = "foh", *, prewarp_hz = None))]
fn design_compensator<'py>(
    py: Python<'py>,
    period_s: f64,
    method: &str,
    prewarp_hz: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = self::method(method, prewarp_hz)?;
    let per = period(period_s)?;
    let model = TransferFunction::pade_sampler_hold(per.seconds()).map_err(analysis_error)?;
    let c = haptic_iss_analysis::design_compensator(&model, per.seconds(), m).map_err(analysis_error)?;
    let r = haptic_iss_analysis::compensator::report(&c).map_err(analysis_error)?;
    let out = PyDict::new(py);
    out.set_item("num", c.num().to_vec().into_pyarray(py))?;
    out.set_item("den", c.den().to_vec().into_pyarray(py))?;
    out.set_item("period_s", c.period_s())?;
    out.set_item("method", m.name())?;
    out.set_item("causal", r.causal)?;
    out.set_item("stable", r.stable)?;
    out.set_item("pole_radius", r.pole_radius)?;
    out.set_item("dc_gain", r.taylor.map(|t| t.dc_gain))?;
    out.set_item("hprime_s", r.taylor.map(|t| t.hprime_s))?;
    out.set_item("hsecond_s2", r.taylor.map(|t| t.hsecond_s2))?;
    Ok(out)
}

/// Z-width: the largest stable wall stiffness, N/m, of a rendering loop ('passthrough',
/// 'vc' or 'c2') on a spring–damper wall of damping `wall_damping_ns_per_m`; `inf` when
/// stable up to the search cap (`zwidth()`'s "unbounded", C's `INFINITY`), 0 when no
/// positive stiffness is stable.
#[pyfunction]
#[pyo3(signature = (loop_kind = "passthrough", *, wall_damping_ns_per_m = 0.0, delay_samples = 0,
                    mass_kg = 0.285, damping_ns_per_m = 0.739, coulomb_n = 0.243, period_s = 0.002,
                    compensator = None, compensator_coefficients = None,
                    vc_stiffness_n_per_m = None, vc_damping_ns_per_m = None, velocity_filter_hz = None))]
#[allow(clippy::too_many_arguments)]
fn max_stable_stiffness(
    loop_kind: &str,
    wall_damping_ns_per_m: f64,
    delay_samples: i128,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    compensator: Option<&str>,
    compensator_coefficients: Option<(f64, f64, f64)>,
    vc_stiffness_n_per_m: Option<f64>,
    vc_damping_ns_per_m: Option<f64>,
    velocity_filter_hz: Option<f64>,
) -> PyResult<f64> {
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    let dev = device(mass_kg, damping_ns_per_m, coulomb_n)?;
    let per = period(period_s)?;
    // An option of another loop is refused rather than ignored, as `zwidth()` does.
    let unused = |given: bool, name: &str, of: &str| {
        if given {
            Err(PyValueError::new_err(format!(
                "{name} is an option of loop_kind = '{of}', not of '{loop_kind}'"
            )))
        } else {
            Ok(())
        }
    };
    if loop_kind != "c2" {
        unused(compensator.is_some(), "compensator", "c2")?;
        unused(compensator_coefficients.is_some(), "compensator_coefficients", "c2")?;
    }
    if loop_kind != "vc" {
        unused(vc_stiffness_n_per_m.is_some(), "vc_stiffness_n_per_m", "vc")?;
        unused(vc_damping_ns_per_m.is_some(), "vc_damping_ns_per_m", "vc")?;
    }
    let kind =
        match loop_kind {
            "passthrough" => ZwidthLoop::PassThrough,
            "vc" => {
                let vc_damping_ns_per_m = vc_damping_ns_per_m.unwrap_or(0.0);
                ZwidthLoop::VirtualCoupling {
                    // The core's passive default 0.995·2(b_d − b_vc)/T, as `zwidth` derives it.
                    coupling_stiffness_n_per_m: match vc_stiffness_n_per_m {
                        Some(k) => haptic_iss_core::controllers::checked_coupling_stiffness(k).map_err(value_error)?,
                        None => {
                            haptic_iss_core::controllers::VirtualCouplingConfig::passive_default(
                                dev,
                                per,
                                vc_damping_ns_per_m,
                            )
                            .map_err(value_error)?
                            .stiffness_n_per_m
                        }
                    },
                    coupling_damping_ns_per_m: vc_damping_ns_per_m,
                }
            }
            "c2" => match crate::compensator(compensator.unwrap_or("foh"), compensator_coefficients)? {
                Some(c) => ZwidthLoop::Compensated(c),
                None => return Err(PyValueError::new_err(
                    "compensator = 'none' is invalid for loop_kind = 'c2', expected 'foh', 'foh-rounded' or 'custom'",
                )),
            },
            other => {
                return Err(PyValueError::new_err(format!(
                    "loop_kind = '{other}' is invalid, expected 'passthrough', 'vc' or 'c2'"
                )))
            }
        };
    let wall = wall(wall_damping_ns_per_m, velocity_filter_hz);
    haptic_iss_analysis::max_stable_stiffness_for_wall_n_per_m(&dev, per, &kind, &wall, delay_samples)
        .map(|k| k.unwrap_or(f64::INFINITY))
        .map_err(analysis_error)
}

/// The wall damper `B` on the backward difference, or on its low-pass of cut-off `f_c`
/// (the library checks both values).
fn wall(wall_damping_ns_per_m: f64, velocity_filter_hz: Option<f64>) -> Wall {
    Wall {
        damping_ns_per_m: wall_damping_ns_per_m,
        velocity: match velocity_filter_hz {
            Some(cutoff_hz) => VelocityEstimate::LowPass { cutoff_hz },
            None => VelocityEstimate::BackwardDifference,
        },
    }
}

/// Stiffness budget: every published criterion, the exact Z-width and the ISS
/// certificates, and the recommended cap; exactly the record of `haptic-iss budget --json`.
#[pyfunction]
#[pyo3(signature = (*, mass_kg = 0.285, damping_ns_per_m = 0.739, coulomb_n = 0.243, period_s = 0.002,
                    delay_samples = 0, compensator = "none", compensator_coefficients = None,
                    wall_damping_ns_per_m = 0.0, velocity_filter_hz = None, encoder_quantum_m = 0.0))]
#[allow(clippy::too_many_arguments)]
fn budget<'py>(
    py: Python<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    delay_samples: i128,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    wall_damping_ns_per_m: f64,
    velocity_filter_hz: Option<f64>,
    encoder_quantum_m: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    let input = BudgetInput {
        device: device(mass_kg, damping_ns_per_m, coulomb_n)?,
        period: period(period_s)?,
        delay_samples,
        compensator: crate::compensator(compensator, compensator_coefficients)?,
        wall: wall(wall_damping_ns_per_m, velocity_filter_hz),
        encoder_quantum_m,
    };
    let b = py.allow_threads(|| stiffness_budget(&input)).map_err(analysis_error)?;
    crate::json_value(py, &b)
}

// ---------------------------------------------------------------------------
// Identification

/// A synthetic chirp log of a device (eq 40, exact stick–slip simulation): returns
/// `{"time_s", "force_n", "position_m"}` arrays. `force_noise_n` is the σ of a white
/// force disturbance on the device (the log records the commanded force), as in
/// `chirp()` and `haptic-iss chirp --force-noise-n` (default 10 mN); `force_std_n` is
/// its older name, still accepted. The chirp's defaults are `chirp()`'s (20 s at 1 kHz).
#[pyfunction]
#[pyo3(signature = (*, mass_kg = 0.285, damping_ns_per_m = 0.739, coulomb_n = 0.243, f0_hz = 0.1, f1_hz = 30.0,
                    amplitude_n = 1.5, duration_s = 20.0, rate_hz = 1000.0, sweep = "linear",
                    force_noise_n = None, encoder_resolution_m = 1e-6, seed = None, force_std_n = None))]
#[allow(clippy::too_many_arguments)]
fn chirp_log<'py>(
    py: Python<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    f0_hz: f64,
    f1_hz: f64,
    amplitude_n: f64,
    duration_s: f64,
    rate_hz: f64,
    sweep: &str,
    force_noise_n: Option<f64>,
    encoder_resolution_m: f64,
    seed: Option<crate::Seed>,
    force_std_n: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    // The keyword the caller used, for a message about the noise.
    let noise_keyword = if force_std_n.is_some() {
        "force_std_n"
    } else {
        "force_noise_n"
    };
    let force_std_n = crate::keyword_or_older("force_noise_n", force_noise_n, "force_std_n", force_std_n)?
        .unwrap_or(LogNoise::TYPICAL.force_std_n);
    // None: the typical log's seed (an `int` default would show as `...` in Python).
    let seed = seed.map_or(LogNoise::TYPICAL.seed, |s| s.0);
    let dev = device(mass_kg, damping_ns_per_m, coulomb_n)?;
    let sweep = crate::identify::sweep_law(sweep)?;
    let err = |e| crate::identify::renamed_error(e, "force_std_n", noise_keyword);
    let chirp = ChirpSpec::new(f0_hz, f1_hz, amplitude_n, duration_s, rate_hz, sweep).map_err(err)?;
    let noise = LogNoise {
        force_std_n,
        encoder_resolution_m,
        seed,
    };
    let log = synthetic_log(&chirp, dev, noise).map_err(err)?;
    let out = PyDict::new(py);
    out.set_item("time_s", log.time_s.into_pyarray(py))?;
    out.set_item("force_n", log.force_n.into_pyarray(py))?;
    out.set_item("position_m", log.position_m.into_pyarray(py))?;
    Ok(out)
}

// ---------------------------------------------------------------------------
// Simulation

/// Names of the built-in simulation scenarios.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    haptic_iss_sim::scenario::BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// Adds the functions of this module to `m`.
/// The sampled-loop certificate (`haptic-iss limits --certificate sampled --json`): the
/// static limit beside the exact Z-width of the same loop, and the certified one-sample
/// rate range at each stiffness (`rate_boundary`: `stiffness_n_per_m`,
/// `min_rate_n_per_m_s`, `max_rate_n_per_m_s`; `None` where `k` is not certified).
/// An empty `stiffness_n_per_m` reports fractions of the static limit, as the CLI does.
#[pyfunction]
#[pyo3(signature = (*, mass_kg = 0.285, damping_ns_per_m = 0.739, coulomb_n = 0.243, period_s = 0.002,
                    compensator = "none", compensator_coefficients = None, delay_samples = 0,
                    normalization = "energy-per-stiffness", stiffness_n_per_m = vec![]))]
#[allow(clippy::too_many_arguments)]
fn sampled_certificate<'py>(
    py: Python<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    delay_samples: i128,
    normalization: &str,
    stiffness_n_per_m: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    use haptic_iss_core::sampled::{Normalization, TransitionOptions, MAX_CERTIFIED_DELAY_SAMPLES};
    let dev = device(mass_kg, damping_ns_per_m, coulomb_n)?;
    let per = period(period_s)?;
    let comp = crate::compensator(compensator, compensator_coefficients)?;
    if delay_samples > MAX_CERTIFIED_DELAY_SAMPLES {
        return Err(PyValueError::new_err(format!(
            "delay_samples = {delay_samples} is invalid, expected at most {MAX_CERTIFIED_DELAY_SAMPLES} samples"
        )));
    }
    let normalization = match normalization {
        "energy" => Normalization::Energy,
        "energy-per-stiffness" => Normalization::EnergyPerStiffness,
        other => {
            return Err(PyValueError::new_err(format!(
                "normalization = '{other}' is invalid, expected 'energy' or 'energy-per-stiffness'"
            )))
        }
    };
    if let Some(k) = stiffness_n_per_m.iter().find(|k| !k.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "stiffness_n_per_m contains {k}, expected finite stiffnesses (N/m)"
        )));
    }
    let options = TransitionOptions {
        normalization,
        ..TransitionOptions::default()
    };
    let r =
        haptic_iss_analysis::sampled::sampled_certificate(dev, per, comp, delay_samples, options, &stiffness_n_per_m)
            .map_err(analysis_error)?;
    // The library's record (as the CLI's `--json` writes it), with the loop it is of.
    let out = crate::record(py, &r)?;
    out.set_item("period_s", per.seconds())?;
    out.set_item("compensator", compensator)?;
    Ok(out)
}

fn loop_compensator(name: &str, coefficients: Option<(f64, f64, f64)>) -> PyResult<LoopCompensator> {
    Ok(match crate::compensator(name, coefficients)? {
        Some(c) if name == "custom" => LoopCompensator::Custom(c),
        _ => LoopCompensator::Kind(CompensatorKind::parse(name).unwrap_or_default()),
    })
}

/// ISS limits of one loop under one certificate: exactly the record of
/// `haptic-iss limits --json` (`certificate` = 'paper', 'weighted' or 'sampled';
/// `delay_samples` 0 to 4 for every certificate; `lambda_per_s` only with 'weighted';
/// an empty `stiffness_n_per_m` is the CLI's default table).
#[pyfunction]
#[pyo3(signature = (*, mass_kg = 0.285, damping_ns_per_m = 0.739, coulomb_n = 0.243, period_s = 0.002,
                    compensator = "none", compensator_coefficients = None, certificate = "paper",
                    lambda_per_s = None, delay_samples = 0, stiffness_n_per_m = vec![], boundary = "exact",
                    normalization = "energy-per-stiffness"))]
#[allow(clippy::too_many_arguments)]
fn limits<'py>(
    py: Python<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    certificate: &str,
    lambda_per_s: Option<f64>,
    delay_samples: i128,
    stiffness_n_per_m: Vec<f64>,
    boundary: &str,
    normalization: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    use haptic_iss_core::sampled::Normalization;
    let req = LimitsRequest {
        device: device(mass_kg, damping_ns_per_m, coulomb_n)?,
        period: period(period_s)?,
        compensator: loop_compensator(compensator, compensator_coefficients)?,
        delay_samples,
        certificate: Certificate::parse(certificate).ok_or_else(|| {
            PyValueError::new_err(format!(
                "certificate = '{certificate}' is invalid, expected 'paper', 'weighted' or 'sampled'"
            ))
        })?,
        lambda_per_s,
        stiffnesses_n_per_m: stiffness_n_per_m,
        boundary: crate::boundary_form(boundary)?,
        normalization: match normalization {
            "energy" => Normalization::Energy,
            "energy-per-stiffness" => Normalization::EnergyPerStiffness,
            other => {
                return Err(PyValueError::new_err(format!(
                    "normalization = '{other}' is invalid, expected 'energy' or 'energy-per-stiffness'"
                )))
            }
        },
    };
    let r = py
        .allow_threads(|| haptic_iss_analysis::limits::limits(&req))
        .map_err(analysis_error)?;
    crate::json_value(py, &r)
}

/// The exact Z-width of the loop a controller renders a wall through, beside the ISS
/// limits of the same loop: exactly the record of `haptic-iss zwidth --json`. Every
/// controller the CLI takes ('passthrough', 'vc', 'c1' … 'c4-foh'); `compensator` only
/// for the compensated ones (default 'foh'), `vc_*` only for 'vc' (the coupling stiffness
/// derived from the device as the CLI does).
#[pyfunction]
#[pyo3(signature = (*, controller = "passthrough", compensator = None, mass_kg = 0.285, damping_ns_per_m = 0.739,
                    coulomb_n = 0.243, period_s = 0.002, delay_samples = 0, vc_stiffness_n_per_m = None,
                    vc_damping_ns_per_m = None, wall_damping_ns_per_m = 0.0, velocity_filter_hz = None))]
#[allow(clippy::too_many_arguments)]
fn zwidth<'py>(
    py: Python<'py>,
    controller: &str,
    compensator: Option<&str>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    delay_samples: i128,
    vc_stiffness_n_per_m: Option<f64>,
    vc_damping_ns_per_m: Option<f64>,
    wall_damping_ns_per_m: f64,
    velocity_filter_hz: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let delay_samples = crate::count("delay_samples", delay_samples)?;
    let kind = ControllerKind::parse(controller).ok_or_else(|| {
        PyValueError::new_err(format!(
            "controller = '{controller}' is unknown, expected one of {}",
            crate::controller_kinds().join(", ")
        ))
    })?;
    let comp = compensator
        .map(|c| {
            CompensatorKind::parse(c).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "compensator = '{c}' is invalid, expected 'none', 'foh' or 'foh-rounded'"
                ))
            })
        })
        .transpose()?;
    let req = ZwidthRequest {
        device: device(mass_kg, damping_ns_per_m, coulomb_n)?,
        period: period(period_s)?,
        controller: kind,
        compensator: comp,
        vc_stiffness_n_per_m,
        vc_damping_ns_per_m,
        delay_samples,
        wall: wall(wall_damping_ns_per_m, velocity_filter_hz),
    };
    let r = py
        .allow_threads(|| haptic_iss_analysis::zwidth_report::zwidth(&req))
        .map_err(analysis_error)?;
    crate::json_value(py, &r)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(limits, m)?)?;
    m.add_function(wrap_pyfunction!(zwidth, m)?)?;
    m.add_function(wrap_pyfunction!(c2d, m)?)?;
    m.add_function(wrap_pyfunction!(bode, m)?)?;
    m.add_function(wrap_pyfunction!(bode_figures, m)?)?;
    m.add_function(wrap_pyfunction!(hold_taylor, m)?)?;
    m.add_function(wrap_pyfunction!(design_compensator, m)?)?;
    m.add_function(wrap_pyfunction!(max_stable_stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(budget, m)?)?;
    m.add_function(wrap_pyfunction!(sampled_certificate, m)?)?;
    m.add_function(wrap_pyfunction!(chirp_log, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    Ok(())
}
