//! Typed requests and serde records of the two identification front-end calls, shared by
//! the CLI (`haptic-iss identify --json`, `haptic-iss chirp --json`) and Python
//! (`haptic_iss.identify`, `haptic_iss.chirp`): [`identify_report`] fits eq 40 to a log and
//! returns an [`IdentifyReport`]; [`chirp`] builds the excitation (or a synthetic log) and
//! returns a [`ChirpReport`] beside the data. Key tables: docs/SCHEMAS.md.

use crate::{identify, ChirpSpec, Identification, IdentifyError, Log, LogNoise, Method, ModelParams, Options, Sweep};
use haptic_iss_core::{DeviceParams, SCHEMA_VERSION};
use serde::Serialize;

/// `m_d`, `b_d`, `f_c` with units, as in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamsRecord {
    /// `m_d`, kg.
    pub mass_kg: f64,
    /// `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// `f_c`, N.
    pub coulomb_n: f64,
}

impl From<ModelParams> for ParamsRecord {
    fn from(p: ModelParams) -> Self {
        Self {
            mass_kg: p.mass_kg,
            damping_ns_per_m: p.damping_ns_per_m,
            coulomb_n: p.coulomb_n,
        }
    }
}

impl From<DeviceParams> for ParamsRecord {
    fn from(d: DeviceParams) -> Self {
        ModelParams::from(d).into()
    }
}

/// 95 % intervals `[estimate − 1.96·se, estimate + 1.96·se]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntervalsRecord {
    /// kg.
    pub mass_kg: [f64; 2],
    /// N·s/m.
    pub damping_ns_per_m: [f64; 2],
    /// N.
    pub coulomb_n: [f64; 2],
}

/// Sampling of the log.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SamplingRecord {
    /// Number of samples.
    pub samples: usize,
    /// Mean sampling interval, s.
    pub period_s: f64,
    /// `1/period_s`, Hz.
    pub rate_hz: f64,
    /// RMS deviation of the sampling intervals from the mean, fraction of the mean.
    pub jitter_rms: f64,
    /// Largest deviation of one interval, fraction of the mean.
    pub jitter_max: f64,
}

/// The equation-error estimate (always computed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EquationErrorRecord {
    /// kg.
    pub mass_kg: f64,
    /// N·s/m.
    pub damping_ns_per_m: f64,
    /// N.
    pub coulomb_n: f64,
    /// Standard errors of the three.
    pub std_errors: ParamsRecord,
    /// Condition number of the regression.
    pub condition_number: f64,
    /// Samples in the regression.
    pub samples_used: usize,
}

/// Output-error details.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputErrorRecord {
    /// RMS of the position residual, m.
    pub position_rms_m: f64,
    /// RMS of the high-passed position residual, m.
    pub filtered_position_rms_m: f64,
    /// Residual high-pass, Hz; `null` = raw positions were fitted.
    pub highpass_hz: Option<f64>,
    /// Model evaluations of the fit.
    pub evaluations: usize,
    /// Why the fit stopped.
    pub termination: String,
    /// `(equation error − output error)/|output error|` per parameter (fractions): how much
    /// the differentiated-data estimate is off for this device and log.
    pub equation_error_relative_difference: ParamsRecord,
}

/// What to identify from a log: the fit's options and a name for the log in the record.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyRequest {
    /// Shown as `log` in the record (a file name, or `"<arrays>"`).
    pub log_name: String,
    /// Method, filter and thresholds.
    pub options: Options,
}

/// The record of one identification (`haptic-iss identify --json`, `haptic_iss.identify`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdentifyReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The request's `log_name`.
    pub log: String,
    /// `equation-error` or `output-error`: the fit reported at the top level.
    pub method: &'static str,
    /// `m_d`, kg.
    pub mass_kg: f64,
    /// `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// `f_c`, N.
    pub coulomb_n: f64,
    /// `‖F − F̂‖/‖F‖` (the paper's 13.91 % metric), as a fraction.
    pub relative_error: f64,
    /// Standard errors of the reported parameters.
    pub std_errors: ParamsRecord,
    /// 95 % intervals.
    pub confidence_95: IntervalsRecord,
    /// Condition number of the reported fit.
    pub condition_number: f64,
    /// Timing of the log.
    pub sampling: SamplingRecord,
    /// Butterworth order used (doubled by the forward–backward pass).
    pub filter_order: usize,
    /// Filter cutoff used, Hz.
    pub cutoff_hz: f64,
    /// Stick threshold used, m/s.
    pub stick_velocity_m_per_s: f64,
    /// Encoder step seen in the log, m.
    pub position_resolution_m: f64,
    /// The equation-error estimate.
    pub equation_error: EquationErrorRecord,
    /// `null` unless the method is `output-error`.
    pub output_error: Option<OutputErrorRecord>,
    /// Notes on the numbers (clamped friction, assumptions of the standard errors).
    pub notes: Vec<String>,
}

/// Identifies the log and builds its record; also returns the raw identification (for plots
/// and the device file).
pub fn identify_report(
    log: &Log,
    request: &IdentifyRequest,
) -> Result<(IdentifyReport, Identification), IdentifyError> {
    check_options(&request.options)?;
    let id = identify(log, &request.options)?;
    Ok((report_of(&request.log_name, &id), id))
}

/// Checks every option, also those the chosen method does not use (a bad high-pass is an
/// error with the equation-error method too).
pub fn check_options(o: &Options) -> Result<(), IdentifyError> {
    if let Some(c) = o.cutoff_hz {
        crate::error::positive("cutoff_hz", c)?;
    }
    if let Some(v) = o.stick_velocity_m_per_s {
        crate::error::non_negative("stick_velocity_m_per_s", v)?;
    }
    if let Some(h) = o.output_error_highpass_hz {
        crate::error::non_negative("output_error_highpass_hz", h)?;
        // A valid cut-off the chosen fit would ignore (0 is "no high-pass" for either).
        if h > 0.0 && o.method == crate::Method::EquationError {
            return Err(IdentifyError::option(
                "output_error_highpass_hz",
                h,
                "no high-pass with the equation-error fit (only the output-error fit reads it)",
            ));
        }
    }
    Ok(())
}

/// `(a − b)/|b|`, or `a − b` when `b = 0`.
fn relative_difference(a: f64, b: f64) -> f64 {
    if b != 0.0 {
        (a - b) / b.abs()
    } else {
        a - b
    }
}

/// A relative error `‖F̄ − F̂‖/‖F̄‖` above which a fit is reported as poor: the bounds of
/// docs/IDENTIFICATION.md (3 % on `m_d`) hold for fits well below it, and the paper's
/// hardware fit of the Omega.7 reports 13.91 %.
pub const POOR_FIT_RELATIVE_ERROR: f64 = 0.3;

/// Masses of haptic devices, kg: an estimate outside is noted as a likely unit error
/// (a log in mN or mm scales `m_d` by 1000).
pub const TYPICAL_MASS_KG: (f64, f64) = (1e-3, 1e2);

/// Lowest rate of a haptic loop, Hz: a log sampled slower is noted (its time in ms reads
/// as a rate 1000 times low).
pub const MIN_TYPICAL_RATE_HZ: f64 = 100.0;

/// `f̂_c` above this fraction of the largest force is noted for the equation-error fit:
/// on chirps of the simulated Omega.7-like device and a 1 kg, 0.5 N·s/m one, `m_d` and
/// `b_d` were within 2 % up to 30 % and off by 15–180 % at 60 % (docs/IDENTIFICATION.md).
pub const FRICTION_BIAS_FRACTION: f64 = 0.3;

/// The record of an identification.
pub fn report_of(log_name: &str, id: &Identification) -> IdentifyReport {
    let ee = &id.equation_error;
    let mut notes =
        vec!["standard errors assume white residuals: they measure noise, not the bias of the method".to_string()];
    if id.method == Method::EquationError {
        notes.push("equation error: the force was fitted on filtered derivatives of the position; --method output-error refits the positions and removes the derivative bias".into());
    } else {
        notes.push("output error: positions of the exactly simulated model were fitted (high-passed residual); the equation-error estimate was the start".into());
    }
    // Outside a device's range (e.g. a log in mN or mm read as SI): the digits printed
    // would read as 0, and no device file can be saved.
    for (name, v, unit) in [
        ("m_d", id.params.mass_kg, "kg"),
        ("b_d", id.params.damping_ns_per_m, "N·s/m"),
    ] {
        if !(DeviceParams::MIN_PARAMETER..=DeviceParams::MAX_PARAMETER).contains(&v) {
            notes.push(format!(
                "{name} = {} {unit} is outside a device's range 1e-6 to 1e6: is the log in SI units (N, m, s)?",
                haptic_iss_core::error::ShortFloat(v)
            ));
        }
    }
    // Plausible in a device's range, but far from a haptic device's: a log in mN or mm
    // (m_d × 1000 or ÷ 1000) or with its time in ms (the rate reads 1000 times low).
    let m = id.params.mass_kg;
    if (DeviceParams::MIN_PARAMETER..=DeviceParams::MAX_PARAMETER).contains(&m)
        && !(TYPICAL_MASS_KG.0..=TYPICAL_MASS_KG.1).contains(&m)
    {
        notes.push(format!(
            "m_d = {} kg is far from a haptic device's ({} to {} kg): are the force in N, the position in m and the time in s?",
            haptic_iss_core::error::ShortFloat(m),
            TYPICAL_MASS_KG.0,
            TYPICAL_MASS_KG.1
        ));
    }
    let rate_hz = 1.0 / id.sampling.period_s;
    if rate_hz < MIN_TYPICAL_RATE_HZ {
        notes.push(format!(
            "the log's rate is {} Hz, below a haptic loop's {MIN_TYPICAL_RATE_HZ} Hz: is the time column in seconds?",
            haptic_iss_core::error::ShortFloat(rate_hz)
        ));
    }
    let force_max = id.series.measured_force_n.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    if id.method == Method::EquationError && id.params.coulomb_n > FRICTION_BIAS_FRACTION * force_max {
        notes.push(format!(
            "f_c = {:.3} N is {:.0} % of the largest force ({:.3} N): where the device sticks for much of a cycle the \
             equation-error fit's m_d and b_d are biased (by tens of % at 60 %); --method output-error stays accurate",
            id.params.coulomb_n,
            100.0 * id.params.coulomb_n / force_max,
            force_max
        ));
    }
    if id.params.coulomb_n < 0.0 {
        notes.push(format!(
            "f_c = {:.3e} N < 0: no measurable Coulomb friction (a device file saves 0 when within 3 standard errors of 0)",
            id.params.coulomb_n
        ));
    }
    if id.relative_error > POOR_FIT_RELATIVE_ERROR {
        let hint = match id.method {
            Method::EquationError => "; try --method output-error, which fits the positions (a friction close to the force amplitude biases the derivatives' fit)",
            Method::OutputError => "; check the log's excitation (amplitude well above f_c, frequencies below Nyquist)",
        };
        notes.push(format!(
            "poor fit: relative error {:.0} % > {:.0} %, the estimates may be far off{hint}",
            100.0 * id.relative_error,
            100.0 * POOR_FIT_RELATIVE_ERROR
        ));
    }
    let ci = |v: f64, s: f64| [v - 1.96 * s, v + 1.96 * s];
    let (p, se) = (id.params, id.std_errors);
    IdentifyReport {
        schema_version: SCHEMA_VERSION,
        log: log_name.to_string(),
        method: id.method.as_str(),
        mass_kg: p.mass_kg,
        damping_ns_per_m: p.damping_ns_per_m,
        coulomb_n: p.coulomb_n,
        relative_error: id.relative_error,
        std_errors: se.into(),
        confidence_95: IntervalsRecord {
            mass_kg: ci(p.mass_kg, se.mass_kg),
            damping_ns_per_m: ci(p.damping_ns_per_m, se.damping_ns_per_m),
            coulomb_n: ci(p.coulomb_n, se.coulomb_n),
        },
        condition_number: id.condition_number,
        sampling: SamplingRecord {
            samples: id.sampling.samples,
            period_s: id.sampling.period_s,
            rate_hz: 1.0 / id.sampling.period_s,
            jitter_rms: id.sampling.jitter_rms,
            jitter_max: id.sampling.jitter_max,
        },
        filter_order: id.filter_order,
        cutoff_hz: id.cutoff_hz,
        stick_velocity_m_per_s: id.stick_velocity_m_per_s,
        position_resolution_m: id.position_resolution_m,
        equation_error: EquationErrorRecord {
            mass_kg: ee.params.mass_kg,
            damping_ns_per_m: ee.params.damping_ns_per_m,
            coulomb_n: ee.params.coulomb_n,
            std_errors: ee.std_errors.into(),
            condition_number: ee.condition_number,
            samples_used: ee.samples_used,
        },
        output_error: id.output_error.as_ref().map(|oe| OutputErrorRecord {
            position_rms_m: oe.position_rms_m,
            filtered_position_rms_m: oe.filtered_position_rms_m,
            highpass_hz: oe.highpass_hz,
            evaluations: oe.evaluations,
            termination: oe.termination.clone(),
            equation_error_relative_difference: ParamsRecord {
                mass_kg: relative_difference(ee.params.mass_kg, oe.estimate.params.mass_kg),
                damping_ns_per_m: relative_difference(ee.params.damping_ns_per_m, oe.estimate.params.damping_ns_per_m),
                coulomb_n: relative_difference(ee.params.coulomb_n, oe.estimate.params.coulomb_n),
            },
        }),
        notes,
    }
}

/// The device to save from an identification: a slightly negative friction within 3
/// standard errors of zero becomes 0; any other non-physical estimate is an error.
pub fn device_to_save(id: &Identification) -> Result<DeviceParams, IdentifyError> {
    let mut p = id.params;
    if p.coulomb_n < 0.0 && p.coulomb_n >= -3.0 * id.std_errors.coulomb_n.max(1e-6) {
        p.coulomb_n = 0.0;
    }
    p.to_device()
}

/// Where a saved device came from: the `[identification]` table of the device file that
/// `haptic-iss identify --save-device` and Python's `identify(save_device=...)` write.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// File name of the log (no directory).
    pub log: String,
    /// The fit.
    pub method: &'static str,
    /// `‖F̄ − F̂‖/‖F̄‖` of the fit.
    pub relative_error: f64,
    /// Condition number of the regression.
    pub condition_number: f64,
    /// Samples of the log.
    pub samples: usize,
    /// Sampling rate of the log, Hz.
    pub rate_hz: f64,
    /// Cut-off of the zero-phase derivative filter, Hz.
    pub cutoff_hz: f64,
    /// Standard error of `m_d`, kg.
    pub mass_kg_std_error: f64,
    /// Standard error of `b_d`, N·s/m.
    pub damping_ns_per_m_std_error: f64,
    /// Standard error of `f_c`, N.
    pub coulomb_n_std_error: f64,
}

impl Provenance {
    /// The provenance of `id`, fitted to the log named `log`.
    pub fn of(id: &Identification, log: &str) -> Self {
        Self {
            log: log.to_string(),
            method: id.method.as_str(),
            relative_error: id.relative_error,
            condition_number: id.condition_number,
            samples: id.sampling.samples,
            rate_hz: 1.0 / id.sampling.period_s,
            cutoff_hz: id.cutoff_hz,
            mass_kg_std_error: id.std_errors.mass_kg,
            damping_ns_per_m_std_error: id.std_errors.damping_ns_per_m,
            coulomb_n_std_error: id.std_errors.coulomb_n,
        }
    }
}

/// The excitation to build: a chirp, and optionally a device to simulate under it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChirpRequest {
    /// Start frequency, Hz.
    pub f0_hz: f64,
    /// End frequency, Hz (at most `rate_hz/2`).
    pub f1_hz: f64,
    /// Force amplitude, N.
    pub amplitude_n: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Sampling rate of the force loop, Hz.
    pub rate_hz: f64,
    /// Sweep law.
    pub sweep: Sweep,
    /// `Some`: simulate this device under the chirp, with this noise (a synthetic log).
    pub simulate: Option<(DeviceParams, LogNoise)>,
}

impl Default for ChirpRequest {
    /// The paper's excitation (section V): 0.1 → 30 Hz, 1.5 N, 20 s at 1 kHz, linear.
    fn default() -> Self {
        let paper = ChirpSpec::PAPER_1KHZ;
        Self {
            f0_hz: paper.f0_hz(),
            f1_hz: paper.f1_hz(),
            amplitude_n: paper.amplitude_n(),
            duration_s: paper.duration_s(),
            rate_hz: paper.rate_hz(),
            sweep: paper.sweep(),
            simulate: None,
        }
    }
}

/// The record of a chirp (`haptic-iss chirp --json`, `haptic_iss.chirp`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChirpReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The CSV written, `null` when none was.
    pub out: Option<String>,
    /// Number of samples.
    pub samples: usize,
    /// Sampling interval, s.
    pub period_s: f64,
    /// Start frequency, Hz.
    pub f0_hz: f64,
    /// End frequency, Hz.
    pub f1_hz: f64,
    /// Amplitude, N.
    pub amplitude_n: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// `linear` or `log`.
    pub sweep: &'static str,
    /// The simulated device; `null` without a simulation.
    pub device: Option<ParamsRecord>,
    /// Force noise of the simulation, N; `null` without a simulation.
    pub force_noise_n: Option<f64>,
    /// Encoder resolution of the simulation, m; `null` without a simulation.
    pub encoder_resolution_m: Option<f64>,
    /// Noise seed; `null` without a simulation.
    pub seed: Option<u64>,
}

/// The data of a chirp: the force profile, or a synthetic log with positions.
#[derive(Debug, Clone, PartialEq)]
pub enum ChirpData {
    /// `time_s`, `force_n` to play on the device.
    Profile(Vec<f64>, Vec<f64>),
    /// A synthetic log `time_s`, `force_n`, `position_m`.
    Log(Log),
}

/// Name of a sweep law as on the command line and in JSON.
pub fn sweep_name(s: Sweep) -> &'static str {
    match s {
        Sweep::Linear => "linear",
        Sweep::Log => "log",
    }
}

/// Builds the chirp (and the synthetic log when asked) and its record (`out` is `null`:
/// the caller sets it when it writes the data).
pub fn chirp(request: &ChirpRequest) -> Result<(ChirpReport, ChirpData), IdentifyError> {
    let r = request;
    let spec = ChirpSpec::new(r.f0_hz, r.f1_hz, r.amplitude_n, r.duration_s, r.rate_hz, r.sweep)?;
    let mut report = ChirpReport {
        schema_version: SCHEMA_VERSION,
        out: None,
        samples: spec.samples(),
        period_s: spec.period_s(),
        f0_hz: r.f0_hz,
        f1_hz: r.f1_hz,
        amplitude_n: r.amplitude_n,
        duration_s: r.duration_s,
        sweep: sweep_name(r.sweep),
        device: None,
        force_noise_n: None,
        encoder_resolution_m: None,
        seed: None,
    };
    let data = match r.simulate {
        Some((device, noise)) => {
            let log = crate::synthetic_log(&spec, device, noise)?;
            report.device = Some(device.into());
            report.force_noise_n = Some(noise.force_std_n);
            report.encoder_resolution_m = Some(noise.encoder_resolution_m);
            report.seed = Some(noise.seed);
            ChirpData::Log(log)
        }
        None => {
            let (t, f) = spec.profile();
            ChirpData::Profile(t, f)
        }
    };
    Ok((report, data))
}

impl ChirpData {
    /// Writes the data as CSV: `time_s,force_n` or `time_s,force_n,position_m`.
    pub fn write_csv(&self, writer: impl std::io::Write) -> Result<(), csv::Error> {
        match self {
            ChirpData::Log(log) => log.write_csv(writer),
            ChirpData::Profile(time_s, force_n) => {
                let mut csv = csv::Writer::from_writer(writer);
                csv.write_record(["time_s", "force_n"])?;
                for (t, f) in time_s.iter().zip(force_n) {
                    csv.write_record([t, f].map(|v| haptic_iss_core::error::ShortFloat(*v).to_string()))?;
                }
                csv.flush()?;
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_report_matches_the_spec_and_identify_recovers_the_device() {
        let req = ChirpRequest {
            duration_s: 5.0,
            simulate: Some((DeviceParams::OMEGA7, LogNoise::TYPICAL)),
            ..ChirpRequest::default()
        };
        let (rep, data) = chirp(&req).unwrap_or_else(|e| unreachable!("{e}"));
        assert_eq!(rep.samples, 5000);
        assert_eq!(rep.schema_version, SCHEMA_VERSION);
        let ChirpData::Log(log) = data else {
            unreachable!("a log was asked for")
        };
        let ask = IdentifyRequest {
            log_name: "synthetic".into(),
            options: Options::default(),
        };
        let (r, _) = identify_report(&log, &ask).unwrap_or_else(|e| unreachable!("{e}"));
        assert!((r.mass_kg - 0.285).abs() < 0.03 * 0.285);
        assert!(r.confidence_95.mass_kg[0] < r.mass_kg && r.mass_kg < r.confidence_95.mass_kg[1]);
        assert!(r.output_error.is_none());
    }
}
