//! One run of a scenario under the sampled-loop certificate's monitor, and its record
//! (`haptic-iss simulate`'s `metrics.json`), shared by the sweep ([`crate::sweep`]) and
//! the fault matrix ([`crate::faults`]).

use crate::monitor::{certificate_loop, CertificateMonitor, MonitorReport};
use crate::run::{simulate, LoopConfig, Outcome, TraceRow};
use crate::scenario::{ValidScenario, BUILTIN};
use crate::Metrics;
use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec, WithController};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::sampled::SampledLoop;
use haptic_iss_core::Controller;
use haptic_iss_core::SCHEMA_VERSION;
use serde::Serialize;
use std::fmt;

/// Largest wall stiffness of a sweep or a fault matrix, N/m (N/m^n for Hunt–Crossley):
/// every wall's (`haptic_iss_core::environment`), beyond which the plots' axes and file
/// names stop being numbers one can read.
pub use haptic_iss_core::environment::MAX_WALL_STIFFNESS_N_PER_M;

/// Smallest wall stiffness of a sweep or a fault matrix, N/m: far below any wall a
/// device renders (a sweep's geometric grid from 5e-324 N/m was NaN).
pub const MIN_WALL_STIFFNESS_N_PER_M: f64 = 1e-6;

/// `k` when it is a wall stiffness a study takes (finite, from
/// [`MIN_WALL_STIFFNESS_N_PER_M`] to [`MAX_WALL_STIFFNESS_N_PER_M`]), else an input error
/// naming `field`.
pub fn wall_stiffness_in_range(field: &str, k: f64) -> Result<f64, StudyError> {
    if (MIN_WALL_STIFFNESS_N_PER_M..=MAX_WALL_STIFFNESS_N_PER_M).contains(&k) {
        Ok(k)
    } else {
        Err(invalid(
            field,
            k,
            &format!("a finite stiffness of at least {MIN_WALL_STIFFNESS_N_PER_M:e} and at most {MAX_WALL_STIFFNESS_N_PER_M:e} N/m"),
        ))
    }
}

/// Why a study could not run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StudyError {
    /// A value of the request is invalid (the message names it, its value and what is
    /// expected); front-ends report it as bad input.
    Input(String),
    /// A controller could not be built from a valid request.
    Failed(String),
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StudyError::Input(m) | StudyError::Failed(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for StudyError {}

/// `"<field> = <value> is invalid, expected <what>"` as an input error.
pub(crate) fn invalid(field: &str, value: impl Shown, expected: &str) -> StudyError {
    StudyError::Input(format!("{field} = {} is invalid, expected {expected}", value.shown()))
}

/// A value as an input error shows it: a float in [`ShortFloat`]'s form (`1e308`, not
/// 309 digits), anything else as `Display` writes it.
pub(crate) trait Shown {
    /// The text.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        ShortFloat(*self).to_string()
    }
}

impl Shown for &f64 {
    fn shown(&self) -> String {
        ShortFloat(**self).to_string()
    }
}

macro_rules! shown_by_display {
    ($($t:ty),*) => {$(
        impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
shown_by_display!(usize, u64, u32, &str, String, ShortFloat);

/// A scenario by name: a TOML file when `spec` is an existing path, else a built-in
/// name (`paper`, `force-source`, `zwidth`, …).
pub fn load_scenario(spec: &str) -> Result<ValidScenario, StudyError> {
    let path = std::path::Path::new(spec);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::Input(format!("cannot read {}: {e}", path.display())))?;
        return ValidScenario::from_toml(&text, &path.display().to_string())
            .map_err(|e| StudyError::Input(format!("{}: {e}", path.display())));
    }
    if BUILTIN.iter().any(|(n, _)| *n == spec) {
        return ValidScenario::builtin(spec).map_err(|e| StudyError::Input(e.0));
    }
    let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
    Err(invalid(
        "scenario",
        spec,
        &format!(
            "an existing TOML file or one of the built-in names {}",
            names.join(", ")
        ),
    ))
}

/// The controller spec of `kind` in `scenario`, as an input error when the scenario's
/// design device is invalid.
pub fn controller_spec(scenario: &ValidScenario, kind: ControllerKind) -> Result<ControllerSpec, StudyError> {
    scenario.controller_spec(kind).map_err(|e| StudyError::Input(e.0))
}

/// Runs `controller` (built from `spec`) in `scenario`, under the sampled-loop
/// certificate's monitor when `kind` has an ISS certificate (C1–C4 and their
/// compensated forms, [`certificate_loop`]; with `every_iss` false only C4 and
/// `c4-foh`); the monitor only watches, so the run is the same to the bit as without it.
pub fn run_monitored(
    scenario: &ValidScenario,
    kind: ControllerKind,
    spec: &ControllerSpec,
    controller: &AnyController,
    record: bool,
    every_iss: bool,
) -> (Outcome, Option<MonitorReport>) {
    let watched = every_iss || kind.sampled_loop_certified();
    let run = MonitoredRun {
        scenario,
        spec,
        certificate: watched.then(|| certificate_loop(scenario, kind, spec)).flatten(),
        promise: controller,
        record,
    };
    // One copy of the concrete controller (C4's holds its ladder); the loop is compiled
    // for it, not for the enum.
    controller.with_concrete_copy(run)
}

/// [`run_monitored`]'s work for the concrete controller.
struct MonitoredRun<'a> {
    scenario: &'a ValidScenario,
    spec: &'a ControllerSpec,
    certificate: Option<SampledLoop>,
    /// The controller whose promised decay the monitor asks for (C4's ladder).
    promise: &'a AnyController,
    record: bool,
}

impl WithController for MonitoredRun<'_> {
    type Output = (Outcome, Option<MonitorReport>);

    fn run<C: Controller>(self, controller: &mut C) -> Self::Output {
        match self.certificate {
            Some(lp) => {
                let mut monitored = CertificateMonitor::new(controller, lp, self.spec).with_promise_of(self.promise);
                let outcome = simulate(&self.scenario.setup, &mut monitored, self.record);
                (outcome, Some(monitored.report()))
            }
            None => (simulate(&self.scenario.setup, controller, self.record), None),
        }
    }
}

/// What one run yields: `metrics.json` of `haptic-iss simulate` (docs/SCHEMAS.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: String,
    /// Controller name (registry spelling).
    pub controller: String,
    /// Rate-limit reading of the scenario (`measured` or `rendered`).
    pub reference: String,
    /// Seed of the run.
    pub seed: u64,
    /// Sampling period, s.
    pub period_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// The run's metrics.
    pub metrics: Metrics,
    /// Samples in contact checked by the sampled-loop certificate's monitor; `None` for
    /// controllers without an ISS certificate.
    pub certificate_checked_samples: Option<u64>,
    /// Samples where the rendered stiffness broke the sampled-loop certificate's
    /// condition (docs/CERTIFICATE.md section 10); `None` as above.
    pub certificate_violations: Option<u64>,
}

impl RunRecord {
    /// The record of a run of `kind` in `scenario`.
    pub fn new(
        scenario: &ValidScenario,
        kind: ControllerKind,
        metrics: &Metrics,
        certificate: Option<MonitorReport>,
    ) -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            controller: kind.as_str().into(),
            reference: format!("{:?}", scenario.controller.reference).to_lowercase(),
            seed: scenario.setup.loop_config.seed,
            period_s: scenario.setup.loop_config.period_s,
            duration_s: scenario.setup.loop_config.duration_s,
            metrics: metrics.clone(),
            certificate_checked_samples: certificate.map(|c| c.checked_samples),
            certificate_violations: certificate.map(|c| c.certificate_violations),
        }
    }
}

/// A controller the request's values cannot build: an input error led by the field, so
/// that a front-end names it by its flag (`delay_samples = 5 …` → `--delay-samples = 5 …`).
pub(crate) fn controller_error(e: &haptic_iss_core::ParamError, which: &str) -> StudyError {
    StudyError::Input(format!(
        "{} = {} is invalid for controller {which}, expected {}",
        e.field,
        ShortFloat(e.value),
        e.expected
    ))
}

/// A monitored run of `kind` in `scenario`: its record and (with `record`) its trace.
pub fn simulate_kind(
    scenario: &ValidScenario,
    kind: ControllerKind,
    record: bool,
) -> Result<(RunRecord, Vec<TraceRow>), StudyError> {
    let spec = controller_spec(scenario, kind)?;
    let controller = AnyController::from_spec(&spec).map_err(|e| controller_error(&e, kind.as_str()))?;
    let (outcome, certificate) = run_monitored(scenario, kind, &spec, &controller, record, true);
    Ok((
        RunRecord::new(scenario, kind, &outcome.metrics, certificate),
        outcome.trace,
    ))
}

/// Overrides the simulated time of `scenario` (at least 10 periods); the stability
/// window is clipped to it (and starts halfway when nothing of it is left).
pub fn set_duration(scenario: &mut ValidScenario, duration_s: f64) -> Result<(), StudyError> {
    let lc = &mut scenario.setup.loop_config;
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(invalid("duration_s", duration_s, "a finite value > 0 s"));
    }
    if duration_s < 10.0 * lc.period_s {
        return Err(invalid(
            "duration_s",
            duration_s,
            &format!("at least 10 sampling periods ({} s)", 10.0 * lc.period_s),
        ));
    }
    let longer = LoopConfig { duration_s, ..*lc };
    longer
        .check_length()
        .map_err(|e: String| invalid("duration_s", duration_s, e.as_str()))?;
    lc.duration_s = duration_s;
    let v = &mut scenario.setup.verdict;
    v.window_end_s = v.window_end_s.min(duration_s);
    if v.window_start_s >= v.window_end_s {
        v.window_start_s = 0.5 * v.window_end_s;
    }
    Ok(())
}

/// A number as a CSV field: shortest round-trip text, in exponent form outside
/// `[1e-4, 1e16)` (`{}` writes 2.4e-19 with 18 zeros), `nan`/`inf`/`-inf` otherwise.
pub fn csv_number(v: f64) -> String {
    if v.is_finite() {
        ShortFloat(v).to_string()
    } else if v.is_nan() {
        "nan".into()
    } else if v > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// An optional count as a CSV field (empty when absent).
pub(crate) fn csv_count(v: Option<u64>) -> String {
    v.map_or(String::new(), |n| n.to_string())
}

impl RunRecord {
    /// One line of text: the errors, energy, penetration, contact time and verdict, and
    /// the certificate's count when the controller has one.
    pub fn summary(&self) -> String {
        let m = &self.metrics;
        let mut s = format!(
            "{} / {}: RMSE {:.3} N, max error {:.3} N, stored energy {:.3e} J, max penetration {:.2} mm, \
             {:.2} s in contact, {} (growth rate {})",
            self.scenario,
            self.controller,
            m.force_rmse_n,
            m.force_max_error_n,
            m.stored_energy_j,
            m.max_penetration_m * 1e3,
            m.time_in_contact_s,
            m.verdict.as_str(),
            m.growth_rate_per_s.map_or("n/a".into(), |g| format!("{g:.3} 1/s")),
        );
        if let (Some(v), Some(n)) = (self.certificate_violations, self.certificate_checked_samples) {
            s += &format!("\nsampled-loop certificate: {v} of {n} contact samples violate it");
        }
        s
    }
}

/// Overrides the computation delay of `scenario`, samples (0 to `run::MAX_DELAY_SAMPLES`);
/// the controllers are then designed for it.
pub fn set_delay(scenario: &mut ValidScenario, delay_samples: usize) -> Result<(), StudyError> {
    let max = crate::run::MAX_DELAY_SAMPLES;
    if delay_samples > max {
        return Err(invalid("delay_samples", delay_samples, &format!("0 to {max} samples")));
    }
    scenario.setup.loop_config.compute_delay_samples = delay_samples;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_are_short_and_read_back_to_the_bit() {
        for (v, text) in [
            (0.5, "0.5"),
            (0.0, "0"),
            (-1234.25, "-1234.25"),
            (2.4492935982947063e-19, "2.4492935982947063e-19"),
            (1e300, "1e300"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ] {
            assert_eq!(csv_number(v), text);
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
        assert_eq!(
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY].map(csv_number),
            ["nan", "inf", "-inf"]
        );
    }
}
