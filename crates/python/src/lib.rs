//! Python bindings of haptic-iss (module `haptic_iss._native`, re-exported by the
//! `haptic_iss` package). A thin layer: every computation is the Rust crates' own;
//! results come back as numpy arrays and plain dicts. Units are SI.
//!
//! Errors: an invalid parameter raises `ValueError` naming the value and what was
//! expected; an unknown option name raises `TypeError`.

use haptic_iss_core::controllers::{
    AnyController, ControllerKind, ControllerSpec, RateReference, RateStart, TdpaVariant,
};
use haptic_iss_core::multi_dof::{MultiAxis as CoreMultiAxis, NormalAxis as CoreNormalAxis, UnitNormal, VectorSample};
use haptic_iss_core::registry::ControllerOption;
use haptic_iss_core::{
    AnyEnvironment, Compensator, Controller as _, DeviceParams, Diagnostics, HuntCrossley, IssModel, LinearWall,
    ParamError, RateBoundaryForm, Sample, SamplingPeriod,
};
use numpy::ndarray::{Array1, Array2, Dimension, Ix1, Ix2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike, PyReadonlyArray, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod analysis;
mod identify;
mod runtime;
mod studies;

/// Any serde value as the Python object `json.loads` makes of its JSON (as the CLI
/// prints it).
pub(crate) fn json_value<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A record as the dict `json.loads` makes of its JSON.
pub(crate) fn record<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyDict>> {
    Ok(json_value(py, value)?.downcast_into::<PyDict>()?)
}

/// A `ParamError` as a Python `ValueError`.
pub(crate) fn value_error(e: ParamError) -> PyErr {
    PyValueError::new_err(format!(
        "{} = {} is invalid, expected {}",
        e.field,
        haptic_iss_core::error::ShortFloat(e.value),
        e.expected
    ))
}

/// The value of a keyword given under its name or its older one (`None`: neither); both
/// at once is a `ValueError` naming the two.
pub(crate) fn keyword_or_older<T>(
    name: &str,
    value: Option<T>,
    older: &str,
    old_value: Option<T>,
) -> PyResult<Option<T>> {
    match (value, old_value) {
        (Some(_), Some(_)) => Err(PyValueError::new_err(format!(
            "{name} and {older} are one setting ({older} is its older name): give one"
        ))),
        (given, old) => Ok(given.or(old)),
    }
}

/// A count from Python (`int`, ≥ 0): a negative or huge one is a `ValueError` naming it,
/// where the conversion to an unsigned type would raise an `OverflowError` that names
/// nothing (counts are taken as `i128`, so only beyond ±2¹²⁷ does that remain).
pub(crate) fn count(name: &str, value: i128) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| {
        PyValueError::new_err(format!(
            "{name} = {value} is invalid, expected a non-negative integer below 2**64"
        ))
    })
}

/// A generator seed from Python: an `int` from 0 to 2⁶⁴ − 1. Any other `int`, however
/// large, is a `ValueError` naming it (pyo3's conversion raises an `OverflowError` that
/// names nothing; an `i128` still overflowed beyond ±2¹²⁷); a non-integer is the usual
/// `TypeError`.
pub(crate) struct Seed(pub(crate) u64);

impl<'py> FromPyObject<'py> for Seed {
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        match ob.extract::<u64>() {
            Ok(v) => Ok(Self(v)),
            Err(_) if ob.is_instance_of::<pyo3::types::PyInt>() => Err(PyValueError::new_err(format!(
                "seed = {} is invalid, expected an integer from 0 to 2**64 - 1",
                ob.str()?
            ))),
            Err(e) => Err(e),
        }
    }
}

/// Validated device from keyword values.
pub(crate) fn device(mass_kg: f64, damping_ns_per_m: f64, coulomb_n: f64) -> PyResult<DeviceParams> {
    DeviceParams::new(mass_kg, damping_ns_per_m, coulomb_n).map_err(value_error)
}

pub(crate) fn period(period_s: f64) -> PyResult<SamplingPeriod> {
    SamplingPeriod::new(period_s).map_err(value_error)
}

/// A compensator by CLI name (`"none"`, `"foh"`, `"foh-rounded"`) or `"custom"` with coefficients.
pub(crate) fn compensator(name: &str, coefficients: Option<(f64, f64, f64)>) -> PyResult<Option<Compensator>> {
    match (name, coefficients) {
        ("none", None) => Ok(None),
        ("foh", None) => Ok(Some(Compensator::exact_foh_inverse())),
        ("foh-rounded", None) => Ok(Some(Compensator::paper_rounded())),
        ("custom", Some((z, dz, d1))) => Compensator::new(z, dz, d1).map(Some).map_err(value_error),
        ("custom", None) => Err(PyValueError::new_err(
            "compensator = 'custom' needs compensator_coefficients = (zero, den_z, den_1)",
        )),
        (other, Some(_)) if other != "custom" => Err(PyValueError::new_err(format!(
            "compensator_coefficients are only used with compensator = 'custom', got compensator = '{other}'"
        ))),
        (other, _) => Err(PyValueError::new_err(format!(
            "compensator = '{other}' is invalid, expected 'none', 'foh', 'foh-rounded' or 'custom'"
        ))),
    }
}

fn boundary_form(name: &str) -> PyResult<RateBoundaryForm> {
    match name {
        "exact" => Ok(RateBoundaryForm::Exact),
        "linearised" => Ok(RateBoundaryForm::Linearised),
        "printed" => Ok(RateBoundaryForm::Printed),
        other => Err(PyValueError::new_err(format!(
            "boundary = '{other}' is invalid, expected 'exact', 'linearised' or 'printed'"
        ))),
    }
}

/// The ISS model for a device, period, compensator and delay: `H'(0) = −T/2` without a
/// compensator (eq 4), the compensator's otherwise (eq 33, docs/ERRATA.md §3), less
/// `D·T` for `D` samples of delay (at most `MAX_CERTIFIED_DELAY_SAMPLES`, as `limits`).
pub(crate) fn delayed_model(
    device: DeviceParams,
    period: SamplingPeriod,
    comp: Option<Compensator>,
    delay_samples: usize,
) -> PyResult<IssModel> {
    let max = haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;
    if delay_samples > max {
        return Err(PyValueError::new_err(format!(
            "delay_samples = {delay_samples} is invalid, expected at most {max} samples of delay"
        )));
    }
    let hprime_s = Compensator::loop_hprime_s(comp.as_ref(), period.seconds(), delay_samples);
    IssModel::new(device, period, hprime_s).map_err(value_error)
}

/// Finite values only (inputs to the analysis functions).
fn finite_all(name: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(PyValueError::new_err(format!(
            "{name} contains {v}, expected finite values"
        ))),
        None => Ok(()),
    }
}

/// An array argument of `D` dimensions: anything numpy converts to `float64` (a list, an
/// integer array). Another number of dimensions is a `TypeError` that gives the shape it
/// got and the one expected, where numpy's conversion names only its own types.
pub(crate) struct Floats<'py, D: Dimension>(PyArrayLike<'py, f64, D, AllowTypeChange>);

/// A 1-d [`Floats`].
pub(crate) type Floats1<'py> = Floats<'py, Ix1>;
/// A 2-d [`Floats`].
pub(crate) type Floats2<'py> = Floats<'py, Ix2>;

impl Floats1<'_> {
    /// The values, copied.
    pub(crate) fn to_vec(&self) -> Vec<f64> {
        self.as_array().iter().copied().collect()
    }
}

impl<'py, D: Dimension> std::ops::Deref for Floats<'py, D> {
    type Target = PyReadonlyArray<'py, f64, D>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl<'py, D: Dimension + 'py> FromPyObject<'py> for Floats<'py, D>
where
    PyArrayLike<'py, f64, D, AllowTypeChange>: FromPyObject<'py>,
{
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        ob.extract().map(Self).map_err(|e| {
            let n = D::NDIM.unwrap_or(0);
            let shape = ob.py().import("numpy").and_then(|np| np.call_method1("shape", (ob,)));
            match shape.and_then(|s| s.extract::<Vec<usize>>()) {
                Ok(shape) if shape.len() != n => {
                    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
                    let comma = if shape.len() == 1 { "," } else { "" };
                    PyTypeError::new_err(format!(
                        "got an array of shape ({}{comma}), expected a {n}-d array or sequence of numbers",
                        dims.join(", ")
                    ))
                }
                // Ragged, or not numbers: numpy's reason, under the argument's name.
                _ => PyTypeError::new_err(format!("expected a {n}-d array or sequence of numbers ({e})")),
            }
        })
    }
}

/// The ISS conditions are of a wall's stiffness `k ≥ 0` (a rate may be negative): the
/// analysis's own check.
fn stiffnesses_non_negative<'a>(ks: impl Iterator<Item = &'a f64>) -> PyResult<()> {
    haptic_iss_analysis::limits::check_stiffnesses(ks).map_err(|e| PyValueError::new_err(e.to_string()))
}

fn to_vec(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    finite_all(name, &v)?;
    Ok(v)
}

// ---------------------------------------------------------------------------
// ISS limits and regions

/// Rate boundary `g(k)` / `h(k)` (eqs 24/37, corrected per docs/ERRATA.md §1–2) at every
/// stiffness of the array (finite, ≥ 0), N/(m·s); NaN where it does not exist.
#[pyfunction]
#[pyo3(signature = (stiffness_n_per_m, *, mass_kg=0.285, damping_ns_per_m=0.739, coulomb_n=0.243,
                    period_s=0.002, compensator="none", compensator_coefficients=None, boundary="exact",
                    delay_samples=0))]
#[allow(clippy::too_many_arguments)]
fn rate_boundary<'py>(
    py: Python<'py>,
    stiffness_n_per_m: Floats1<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    boundary: &str,
    delay_samples: i128,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let delay_samples = count("delay_samples", delay_samples)?;
    let m = delayed_model(
        device(mass_kg, damping_ns_per_m, coulomb_n)?,
        period(period_s)?,
        self::compensator(compensator, compensator_coefficients)?,
        delay_samples,
    )?;
    let form = boundary_form(boundary)?;
    m.check_boundary_form_delayed(form, delay_samples)
        .map_err(value_error)?;
    let ks = stiffness_n_per_m.as_array();
    stiffnesses_non_negative(ks.iter())?;
    let out: Array1<f64> = ks.map(|&k| m.rate_boundary(k, form).unwrap_or(f64::NAN));
    Ok(out.into_pyarray(py))
}

/// Conditions I–IV of Table 1 on the grid `stiffness_n_per_m × rate_n_per_m_s`
/// (Figs 12/13). Arrays have shape `(len(rate), len(stiffness))`; `"iss"` is True
/// where all four hold.
#[pyfunction]
#[pyo3(signature = (stiffness_n_per_m, rate_n_per_m_s, *, mass_kg=0.285, damping_ns_per_m=0.739,
                    coulomb_n=0.243, period_s=0.002, compensator="none", compensator_coefficients=None,
                    delay_samples=0))]
#[allow(clippy::too_many_arguments)]
fn region<'py>(
    py: Python<'py>,
    stiffness_n_per_m: Floats1<'py>,
    rate_n_per_m_s: Floats1<'py>,
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
    period_s: f64,
    compensator: &str,
    compensator_coefficients: Option<(f64, f64, f64)>,
    delay_samples: i128,
) -> PyResult<Bound<'py, PyDict>> {
    let m = delayed_model(
        device(mass_kg, damping_ns_per_m, coulomb_n)?,
        period(period_s)?,
        self::compensator(compensator, compensator_coefficients)?,
        count("delay_samples", delay_samples)?,
    )?;
    let ks = to_vec("stiffness_n_per_m", &stiffness_n_per_m)?;
    stiffnesses_non_negative(ks.iter())?;
    let rs = to_vec("rate_n_per_m_s", &rate_n_per_m_s)?;
    // As the CLI's 4000 × 4000: a 1e5 × 1e5 grid asked for 80 GB and aborted the process.
    const MAX_CELLS: usize = 16_000_000;
    if rs.len().saturating_mul(ks.len()) > MAX_CELLS {
        return Err(PyValueError::new_err(format!(
            "stiffness_n_per_m × rate_n_per_m_s = {} × {} points is invalid, expected at most {MAX_CELLS} cells (4000 × 4000)",
            ks.len(),
            rs.len()
        )));
    }
    let shape = (rs.len(), ks.len());
    let mut c = [
        Array2::<f64>::zeros(shape),
        Array2::<f64>::zeros(shape),
        Array2::<f64>::zeros(shape),
        Array2::<f64>::zeros(shape),
    ];
    let mut iss = Array2::<bool>::from_elem(shape, false);
    for (j, &r) in rs.iter().enumerate() {
        for (i, &k) in ks.iter().enumerate() {
            let v = m.conditions(k, r);
            let [a, b, cc, d] = &mut c;
            a[(j, i)] = v.i;
            b[(j, i)] = v.ii;
            cc[(j, i)] = v.iii;
            d[(j, i)] = v.iv;
            iss[(j, i)] = v.all_hold();
        }
    }
    let out = PyDict::new(py);
    out.set_item("stiffness_n_per_m", Array1::from(ks).into_pyarray(py))?;
    out.set_item("rate_n_per_m_s", Array1::from(rs).into_pyarray(py))?;
    let [a, b, cc, d] = c;
    out.set_item("i", a.into_pyarray(py))?;
    out.set_item("ii", b.into_pyarray(py))?;
    out.set_item("iii", cc.into_pyarray(py))?;
    out.set_item("iv", d.into_pyarray(py))?;
    out.set_item("iss", iss.into_pyarray(py))?;
    // As in `limits()`: a number, "unbounded", or None when no stiffness is certified.
    let limit = |v: Option<f64>| v.map(haptic_iss_analysis::json::Limit::from_f64);
    out.set_item("alpha_n_per_m", json_value(py, &limit(m.alpha_n_per_m()))?)?;
    out.set_item(
        "condition2_limit_n_per_m",
        json_value(py, &limit(m.condition2_limit_n_per_m()))?,
    )?;
    out.set_item("hprime_s", m.hprime_s())?;
    Ok(out)
}

// ---------------------------------------------------------------------------
// Controllers

/// Names of every controller kind.
#[pyfunction]
fn controller_kinds() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.as_str()).collect()
}

/// A controller kind by name or alias (the registry's), or a ValueError listing them.
fn parse_kind(kind: &str) -> PyResult<ControllerKind> {
    ControllerKind::parse(kind).ok_or_else(|| {
        PyValueError::new_err(format!(
            "controller kind '{kind}' is unknown, expected one of {}",
            controller_kinds().join(", ")
        ))
    })
}

/// The keyword options `kind` reads (from the registry), as Python keywords.
#[pyfunction]
fn controller_options(kind: &str) -> PyResult<Vec<String>> {
    let k = parse_kind(kind)?;
    Ok(k.options().iter().map(|o| o.as_str().replace('-', "_")).collect())
}

const SPEC_OPTIONS: &str = "mass_kg, damping_ns_per_m, coulomb_n, period_s, compensator, \
     compensator_coefficients, reference, boundary, force_limit_n, vc_damping_ns_per_m, vc_stiffness_n_per_m, \
     rate_start, fba_damping_scale, tdpa_variant, delay_samples, encoder_resolution_m, model_tolerance, \
     cap_margin, environment, environment_params";

/// Option `key`'s `value` as a `T`; a value of the wrong type or shape is an error that
/// names the option (pyo3's own message does not).
fn extract<'py, T: FromPyObject<'py>>(key: &str, value: &Bound<'py, PyAny>) -> PyResult<T> {
    value.extract().map_err(|e| {
        let py = value.py();
        let text = format!("{key}: {}", e.value(py));
        if e.is_instance_of::<PyValueError>(py) {
            PyValueError::new_err(text)
        } else {
            PyTypeError::new_err(text)
        }
    })
}

/// A wall parameter refused by the core, named by the option it came from.
fn env_params_error(e: ParamError) -> PyErr {
    PyValueError::new_err(format!("environment_params: {e}"))
}

/// A controller spec from a kind name and keyword options (defaults: the paper's).
fn spec_from(kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<ControllerSpec> {
    let k = parse_kind(kind)?;
    let mut spec = ControllerSpec::paper(k);
    let (mut m, mut b, mut fc) = (
        spec.device.mass_kg(),
        spec.device.damping_ns_per_m(),
        spec.device.coulomb_n(),
    );
    let mut comp_name = String::from("foh");
    let mut comp_coef: Option<(f64, f64, f64)> = None;
    let mut env_name = String::from("hunt-crossley");
    let mut env_params: Option<Vec<f64>> = None;
    if let Some(opts) = options {
        for (key, value) in opts.iter() {
            let key: String = key.extract()?;
            // The registry says which options each controller reads; refuse the others,
            // as the CLI and the C ABI do.
            let option = match key.as_str() {
                "compensator_coefficients" => Some(ControllerOption::Compensator),
                other => ControllerOption::parse(other),
            };
            if option.is_some_and(|o| !k.accepts(o)) {
                let takes: Vec<String> = k.options().iter().map(|o| o.as_str().replace('-', "_")).collect();
                return Err(PyValueError::new_err(format!(
                    "{key} is not an option of {}, which takes: {}",
                    k.as_str(),
                    takes.join(", ")
                )));
            }
            match key.as_str() {
                "mass_kg" => m = extract(&key, &value)?,
                "damping_ns_per_m" => b = extract(&key, &value)?,
                "coulomb_n" => fc = extract(&key, &value)?,
                "period_s" => spec.period = period(extract(&key, &value)?)?,
                "compensator" => comp_name = extract(&key, &value)?,
                "compensator_coefficients" => comp_coef = extract(&key, &value)?,
                "reference" => {
                    let r: String = extract(&key, &value)?;
                    // The registry's parser, as the CLI and the studies read it.
                    spec.reference = RateReference::parse(&r).ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "reference = '{r}' is invalid, expected 'measured' or 'rendered'"
                        ))
                    })?;
                }
                "boundary" => spec.boundary_form = boundary_form(&extract::<String>(&key, &value)?)?,
                "force_limit_n" => spec.force_limit_n = extract(&key, &value)?,
                "vc_damping_ns_per_m" => spec.vc_damping_ns_per_m = extract(&key, &value)?,
                "vc_stiffness_n_per_m" => spec.vc_stiffness_n_per_m = extract(&key, &value)?,
                "rate_start" => {
                    let v: String = extract(&key, &value)?;
                    spec.rate_start = match v.as_str() {
                        "zero" => RateStart::Zero,
                        "first-contact" => RateStart::FirstContact,
                        other => {
                            return Err(PyValueError::new_err(format!(
                                "rate_start = '{other}' is invalid, expected 'zero' or 'first-contact'"
                            )))
                        }
                    };
                }
                "fba_damping_scale" => spec.fba_damping_scale = extract(&key, &value)?,
                "tdpa_variant" => {
                    let v: String = extract(&key, &value)?;
                    spec.tdpa_variant = TdpaVariant::parse(&v).ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "tdpa_variant = '{v}' is invalid, expected 'textbook' or 'held-force'"
                        ))
                    })?;
                }
                "delay_samples" => spec.delay_samples = count("delay_samples", extract(&key, &value)?)?,
                "encoder_resolution_m" => spec.ladder.encoder_resolution_m = extract(&key, &value)?,
                "model_tolerance" => spec.ladder.model_tolerance = extract(&key, &value)?,
                "cap_margin" => spec.ladder.cap_margin = extract(&key, &value)?,
                "environment" => env_name = extract(&key, &value)?,
                "environment_params" => env_params = extract(&key, &value)?,
                other => {
                    return Err(PyTypeError::new_err(format!(
                        "unknown option '{other}', expected one of {SPEC_OPTIONS}"
                    )))
                }
            }
        }
    }
    spec.device = device(m, b, fc)?;
    match compensator(&comp_name, comp_coef)? {
        Some(c) => spec.compensator = c,
        None if k.uses_compensator() => {
            return Err(PyValueError::new_err(format!(
                "compensator = 'none' is invalid for {}, expected 'foh', 'foh-rounded' or 'custom'",
                k.as_str()
            )))
        }
        None => {}
    }
    spec.environment = match (env_name.as_str(), env_params.as_deref()) {
        ("hunt-crossley", None) => AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
        ("hunt-crossley", Some([ke, be, n])) => {
            AnyEnvironment::HuntCrossley(HuntCrossley::new(*ke, *be, *n).map_err(env_params_error)?)
        }
        ("linear", Some([k, bw])) => AnyEnvironment::Linear(LinearWall::new(*k, *bw).map_err(env_params_error)?),
        (name, p) => {
            return Err(PyValueError::new_err(format!(
                "environment = '{name}' with environment_params = {p:?} is invalid, expected 'hunt-crossley' \
                 (default, or params (k_e, b_e, n)) or 'linear' with params (k, b)"
            )))
        }
    };
    Ok(spec)
}

fn build(spec: &ControllerSpec) -> PyResult<AnyController> {
    AnyController::from_spec(spec).map_err(value_error)
}

fn diagnostics_dict<'py>(py: Python<'py>, d: &Diagnostics) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("in_contact", d.in_contact)?;
    out.set_item("displayed_stiffness_n_per_m", d.displayed_stiffness_n_per_m)?;
    out.set_item("rendered_stiffness_n_per_m", d.rendered_stiffness_n_per_m)?;
    out.set_item("max_stiffness_n_per_m", d.max_stiffness_n_per_m)?;
    out.set_item("active_limit", d.active_limit.as_str())?;
    out.set_item("uncompensated_force_n", d.uncompensated_force_n)?;
    out.set_item("force_n", d.force_n)?;
    out.set_item("observed_energy_j", d.observed_energy_j)?;
    out.set_item("nonfinite_inputs", d.nonfinite_inputs)?;
    Ok(out)
}

fn same_len(name: &str, len: usize, want: usize) -> PyResult<()> {
    if len == want {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name} has {len} samples, expected {want} (the length of position_m)"
        )))
    }
}

/// One 1-DOF controller (`kind` as in `controller_kinds()`; options as keywords).
#[pyclass(module = "haptic_iss._native")]
struct Controller {
    inner: AnyController,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (kind = "c2", **options))]
    fn new(kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            inner: build(&spec_from(kind, options)?)?,
        })
    }

    /// One step: the force to command, N.
    #[pyo3(signature = (position_m, env_force_n, velocity_m_per_s = 0.0))]
    fn step(&mut self, position_m: f64, env_force_n: f64, velocity_m_per_s: f64) -> f64 {
        self.inner.step(&Sample {
            position_m,
            velocity_m_per_s,
            env_force_n,
        })
    }

    /// Vectorised replay of a recorded trajectory; returns a dict of arrays
    /// (`force_n`, `displayed_stiffness_n_per_m`, `rendered_stiffness_n_per_m`,
    /// `max_stiffness_n_per_m`, `uncompensated_force_n`, `in_contact`) and the list
    /// `active_limit`. Resets the controller first unless `reset=False`.
    #[pyo3(signature = (position_m, env_force_n, velocity_m_per_s = None, reset = true))]
    fn replay<'py>(
        &mut self,
        py: Python<'py>,
        position_m: Floats1<'py>,
        env_force_n: Floats1<'py>,
        velocity_m_per_s: Option<Floats1<'py>>,
        reset: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = position_m.as_array();
        let f = env_force_n.as_array();
        let n = x.len();
        same_len("env_force_n", f.len(), n)?;
        let v = velocity_m_per_s.as_ref().map(|v| v.as_array());
        if let Some(v) = &v {
            same_len("velocity_m_per_s", v.len(), n)?;
        }
        if reset {
            self.inner.reset();
        }
        let mut force = Vec::with_capacity(n);
        let mut k_dis = Vec::with_capacity(n);
        let mut k_c = Vec::with_capacity(n);
        let mut k_max = Vec::with_capacity(n);
        let mut f_unc = Vec::with_capacity(n);
        let mut contact = Vec::with_capacity(n);
        let mut limit = Vec::with_capacity(n);
        for i in 0..n {
            let s = Sample {
                position_m: x[i],
                velocity_m_per_s: v.as_ref().map_or(0.0, |v| v[i]),
                env_force_n: f[i],
            };
            force.push(self.inner.step(&s));
            let d = self.inner.diagnostics();
            k_dis.push(d.displayed_stiffness_n_per_m);
            k_c.push(d.rendered_stiffness_n_per_m);
            k_max.push(d.max_stiffness_n_per_m);
            f_unc.push(d.uncompensated_force_n);
            contact.push(d.in_contact);
            limit.push(d.active_limit.as_str());
        }
        let out = PyDict::new(py);
        out.set_item("force_n", force.into_pyarray(py))?;
        out.set_item("displayed_stiffness_n_per_m", k_dis.into_pyarray(py))?;
        out.set_item("rendered_stiffness_n_per_m", k_c.into_pyarray(py))?;
        out.set_item("max_stiffness_n_per_m", k_max.into_pyarray(py))?;
        out.set_item("uncompensated_force_n", f_unc.into_pyarray(py))?;
        out.set_item("in_contact", contact.into_pyarray(py))?;
        out.set_item("active_limit", limit)?;
        out.set_item("nonfinite_inputs", self.inner.diagnostics().nonfinite_inputs)?;
        Ok(out)
    }

    /// Back to the initial state.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Diagnostics of the last step as a dict.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        diagnostics_dict(py, &self.inner.diagnostics())
    }

    /// The kind name.
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn __repr__(&self) -> String {
        format!("Controller('{}')", self.inner.name())
    }
}

/// Three per-axis controllers (paper section V): each axis has its own `k_dis`, rate
/// limit and compensator state; cross-coupling is ignored; each axis is sign-symmetric.
#[pyclass(module = "haptic_iss._native")]
struct MultiAxis {
    inner: CoreMultiAxis<AnyController, 3>,
}

/// The per-axis samples of three vectors (the core's [`VectorSample::axes`]).
fn axes(p: [f64; 3], v: [f64; 3], f: [f64; 3]) -> [Sample; 3] {
    VectorSample {
        penetration_m: p,
        velocity_m_per_s: v,
        env_force_n: f,
    }
    .axes()
}

fn check_n3(name: &str, a: &PyReadonlyArray2<'_, f64>, n: Option<usize>) -> PyResult<usize> {
    let shape = a.shape();
    let rows = shape.first().copied().unwrap_or(0);
    if shape.get(1) != Some(&3) || n.is_some_and(|n| n != rows) {
        return Err(PyValueError::new_err(format!(
            "{name} has shape {shape:?}, expected (n, 3) with n = {}",
            n.map_or("any".to_string(), |n| n.to_string())
        )));
    }
    Ok(rows)
}

/// A 3-DOF controller as the `(n, 3)` replay drives it.
trait Step3 {
    fn reset3(&mut self);
    /// Forces for one sample of penetration, velocity and environment force vectors.
    fn step3(&mut self, p: [f64; 3], v: [f64; 3], f: [f64; 3]) -> [f64; 3];
}

impl Step3 for CoreMultiAxis<AnyController, 3> {
    fn reset3(&mut self) {
        self.reset();
    }
    fn step3(&mut self, p: [f64; 3], v: [f64; 3], f: [f64; 3]) -> [f64; 3] {
        self.step(&axes(p, v, f))
    }
}

impl Step3 for CoreNormalAxis<AnyController> {
    fn reset3(&mut self) {
        self.reset();
    }
    fn step3(&mut self, p: [f64; 3], v: [f64; 3], f: [f64; 3]) -> [f64; 3] {
        self.step(&VectorSample {
            penetration_m: p,
            velocity_m_per_s: v,
            env_force_n: f,
        })
    }
}

/// The vectorised replay of both 3-DOF classes: shapes checked first (nothing is reset
/// on a bad shape), then a reset unless `reset` is false, then one step per row.
fn replay_n3<'py>(
    py: Python<'py>,
    inner: &mut impl Step3,
    penetration_m: &PyReadonlyArray2<'py, f64>,
    env_force_n: &PyReadonlyArray2<'py, f64>,
    velocity_m_per_s: Option<&PyReadonlyArray2<'py, f64>>,
    reset: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = check_n3("penetration_m", penetration_m, None)?;
    check_n3("env_force_n", env_force_n, Some(n))?;
    if let Some(v) = velocity_m_per_s {
        check_n3("velocity_m_per_s", v, Some(n))?;
    }
    if reset {
        inner.reset3();
    }
    let p = penetration_m.as_array();
    let f = env_force_n.as_array();
    let v = velocity_m_per_s.map(|v| v.as_array());
    let mut out = Array2::<f64>::zeros((n, 3));
    for i in 0..n {
        let row = |a: &numpy::ndarray::ArrayView2<'_, f64>| [a[(i, 0)], a[(i, 1)], a[(i, 2)]];
        let vel = v.as_ref().map_or([0.0; 3], row);
        for (j, fj) in inner.step3(row(&p), vel, row(&f)).into_iter().enumerate() {
            out[(i, j)] = fj;
        }
    }
    Ok(out.into_pyarray(py))
}

#[pymethods]
impl MultiAxis {
    #[new]
    #[pyo3(signature = (kind = "c2", **options))]
    fn new(kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            inner: CoreMultiAxis::replicate(build(&spec_from(kind, options)?)?),
        })
    }

    /// One step; returns the three forces, N.
    #[pyo3(signature = (penetration_m, env_force_n, velocity_m_per_s = [0.0; 3]))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        penetration_m: [f64; 3],
        env_force_n: [f64; 3],
        velocity_m_per_s: [f64; 3],
    ) -> Bound<'py, PyArray1<f64>> {
        let f = self.inner.step(&axes(penetration_m, velocity_m_per_s, env_force_n));
        f.to_vec().into_pyarray(py)
    }

    /// Vectorised replay over `(n, 3)` arrays; returns the `(n, 3)` forces. Resets first
    /// unless `reset=False`.
    #[pyo3(signature = (penetration_m, env_force_n, velocity_m_per_s = None, reset = true))]
    fn replay<'py>(
        &mut self,
        py: Python<'py>,
        penetration_m: Floats2<'py>,
        env_force_n: Floats2<'py>,
        velocity_m_per_s: Option<Floats2<'py>>,
        reset: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        replay_n3(
            py,
            &mut self.inner,
            &penetration_m,
            &env_force_n,
            velocity_m_per_s.as_deref(),
            reset,
        )
    }

    /// Resets every axis.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Diagnostics of the three axes, a list of dicts.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .diagnostics()
            .iter()
            .map(|d| diagnostics_dict(py, d))
            .collect()
    }

    fn __repr__(&self) -> String {
        let name = self.inner.axis(0).map_or("?", |c| c.name());
        format!("MultiAxis('{name}', axes=3)")
    }
}

/// One controller along the unit normal of a tilted wall: `x_n = p·n̂`, `ẋ_n = v·n̂`,
/// `F_n = F_e·n̂` go through the 1-DOF controller; the tangential part of `F_e` is passed
/// through unchanged.
#[pyclass(module = "haptic_iss._native")]
struct NormalAxis {
    inner: CoreNormalAxis<AnyController>,
}

#[pymethods]
impl NormalAxis {
    #[new]
    #[pyo3(signature = (normal, kind = "c2", **options))]
    fn new(normal: [f64; 3], kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let n = UnitNormal::new(normal).map_err(value_error)?;
        Ok(Self {
            inner: CoreNormalAxis::new(n, build(&spec_from(kind, options)?)?),
        })
    }

    /// The unit normal.
    #[getter]
    fn normal(&self) -> [f64; 3] {
        self.inner.normal().components()
    }

    /// One step; returns the force vector, N.
    #[pyo3(signature = (penetration_m, env_force_n, velocity_m_per_s = [0.0; 3]))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        penetration_m: [f64; 3],
        env_force_n: [f64; 3],
        velocity_m_per_s: [f64; 3],
    ) -> Bound<'py, PyArray1<f64>> {
        let s = VectorSample {
            penetration_m,
            velocity_m_per_s,
            env_force_n,
        };
        self.inner.step(&s).to_vec().into_pyarray(py)
    }

    /// Vectorised replay over `(n, 3)` arrays; returns the `(n, 3)` forces. Resets first
    /// unless `reset=False`.
    #[pyo3(signature = (penetration_m, env_force_n, velocity_m_per_s = None, reset = true))]
    fn replay<'py>(
        &mut self,
        py: Python<'py>,
        penetration_m: Floats2<'py>,
        env_force_n: Floats2<'py>,
        velocity_m_per_s: Option<Floats2<'py>>,
        reset: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        replay_n3(
            py,
            &mut self.inner,
            &penetration_m,
            &env_force_n,
            velocity_m_per_s.as_deref(),
            reset,
        )
    }

    /// Resets the controller.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Diagnostics of the normal axis.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        diagnostics_dict(py, &self.inner.diagnostics())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(rate_boundary, m)?)?;
    m.add_function(wrap_pyfunction!(region, m)?)?;
    m.add_function(wrap_pyfunction!(controller_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(controller_options, m)?)?;
    m.add_class::<Controller>()?;
    m.add_class::<MultiAxis>()?;
    m.add_class::<NormalAxis>()?;
    m.add_class::<runtime::Loop>()?;
    analysis::register(m)?;

    identify::register(m)?;
    studies::register(m)?;
    Ok(())
}
