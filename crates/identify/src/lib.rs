//! # haptic-iss-identify
//!
//! Identification of a 1-DOF haptic device from a chirp log: mass `m_d`, viscous damping
//! `b_d` and Coulomb friction `f_c` of paper eq 40, `F = m_d ẍ + b_d ẋ + f_c·sgn(ẋ)` (friction
//! opposes motion; the paper prints `− f_c`, docs/ERRATA.md item 5), as needed by every ISS bound.
//!
//! The data path reads in one direction:
//! [`chirp`] excitation → (device) → [`log`] loading and checks → [`derivatives`] with
//! zero-phase [`filter`]ing and half-sample alignment → [`fit`] (equation error, then
//! optionally output error against the exact [`simulate`]d positions) → [`Identification`].
//!
//! ```
//! use haptic_iss_identify::{identify, ChirpSpec, LogNoise, Method, Options, synthetic_log};
//! use haptic_iss_core::DeviceParams;
//!
//! let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 5.0, 1000.0, Default::default()).unwrap();
//! let log = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
//! let id = identify(&log, &Options::default()).unwrap();
//! assert!((id.params.mass_kg - 0.285).abs() < 0.03 * 0.285);
//! assert_eq!(id.method, Method::EquationError);
//! ```

pub mod chirp;
pub mod derivatives;
pub mod error;
pub mod filter;
pub mod fit;
pub mod log;
pub mod report;
pub mod simulate;

pub use chirp::{ChirpSpec, Sweep};
pub use error::IdentifyError;
pub use filter::Butterworth;
pub use fit::{Estimate, OutputErrorFit};
use haptic_iss_core::error::ShortFloat;
pub use log::{Columns, Log, Sampling};
pub use report::{chirp, identify_report, ChirpData, ChirpReport, ChirpRequest, IdentifyReport, IdentifyRequest};
pub use simulate::{simulate_positions, synthetic_log, LogNoise, ModelParams, State};

/// Which fit produces the reported parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Force regressed on filtered derivatives of the position (the paper's method).
    #[default]
    EquationError,
    /// Positions of the exactly simulated model fitted to the measured ones, started from the
    /// equation-error estimate.
    OutputError,
}

impl Method {
    /// Name as used on the command line and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::EquationError => "equation-error",
            Method::OutputError => "output-error",
        }
    }
}

/// Identification options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Which fit to report.
    pub method: Method,
    /// Butterworth order of the zero-phase filter (1–8; default 4, i.e. 8 after the two passes).
    pub filter_order: usize,
    /// Cutoff of the zero-phase filter, Hz; `None` = `rate/10`, at most
    /// [`MAX_DEFAULT_CUTOFF_HZ`] (100 Hz at 1 kHz and above: flat to 2·10⁻⁴ up to a 30 Hz
    /// chirp at order 4, while the q/T²-amplified encoder noise of the second difference
    /// is cut above it).
    pub cutoff_hz: Option<f64>,
    /// Runs of at least [`MIN_STICK_SAMPLES`] samples at or below this speed count as sticking
    /// (force and friction regressor set to 0 in the equation-error fit), m/s; `None` =
    /// `2·q·f_cutoff` with `q` the encoder step seen in the log.
    pub stick_velocity_m_per_s: Option<f64>,
    /// Cutoff of the high-pass applied to the output-error position residual, Hz; `None` =
    /// [`DEFAULT_OUTPUT_ERROR_HIGHPASS_HZ`], `Some(0.0)` = fit the raw positions.
    pub output_error_highpass_hz: Option<f64>,
}

/// Default residual high-pass of the output-error fit, Hz (see [`fit`]).
pub const DEFAULT_OUTPUT_ERROR_HIGHPASS_HZ: f64 = 1.0;

impl Default for Options {
    fn default() -> Self {
        Self {
            method: Method::EquationError,
            filter_order: 4,
            cutoff_hz: None,
            stick_velocity_m_per_s: None,
            output_error_highpass_hz: None,
        }
    }
}

/// What was fitted and how well.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The method whose estimate is reported.
    pub method: Method,
    /// Reported `m_d`, `b_d`, `f_c`.
    pub params: ModelParams,
    /// Their standard errors.
    pub std_errors: ModelParams,
    /// `‖F̄ − F̂‖/‖F̄‖` over the interior samples, with `F̂ = m_d a + b_d v + f_c sgn(v)` from the
    /// filtered derivatives and the reported parameters (the paper's 13.91 % metric).
    pub relative_error: f64,
    /// Condition number of the reported fit (see [`Estimate::condition_number`]).
    pub condition_number: f64,
    /// The equation-error estimate (always computed; the start of the output-error fit).
    pub equation_error: Estimate,
    /// The output-error fit when requested.
    pub output_error: Option<OutputErrorFit>,
    /// Timing of the log.
    pub sampling: Sampling,
    /// Filter cutoff used, Hz.
    pub cutoff_hz: f64,
    /// Filter order used.
    pub filter_order: usize,
    /// Stick threshold used, m/s.
    pub stick_velocity_m_per_s: f64,
    /// Encoder step estimated from the log (smallest non-zero position change), m.
    pub position_resolution_m: f64,
    /// Per-sample series for plots: time, aligned measured force, predicted force.
    pub series: Series,
}

/// Measured and predicted force at the interior samples (edges excluded).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// `t_n`, s.
    pub time_s: Vec<f64>,
    /// `F̄_n`, the held force aligned with the derivatives, N.
    pub measured_force_n: Vec<f64>,
    /// `F̂_n`, N.
    pub predicted_force_n: Vec<f64>,
}

/// A run of at least this many samples at or below the stick speed counts as sticking;
/// shorter dips are velocity reversals passing through zero.
pub const MIN_STICK_SAMPLES: usize = 3;

/// `true` where the speed stays at or below `threshold` for a run of at least `min_run` samples.
fn stick_mask(velocity: &[f64], threshold: f64, min_run: usize) -> Vec<bool> {
    let mut mask = vec![false; velocity.len()];
    let mut start: Option<usize> = None;
    let close = |mask: &mut Vec<bool>, from: usize, to: usize| {
        if to - from >= min_run {
            mask.iter_mut().take(to).skip(from).for_each(|m| *m = true);
        }
    };
    for (i, v) in velocity.iter().enumerate() {
        let slow = v.abs() <= threshold;
        match (slow, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                close(&mut mask, s, i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        close(&mut mask, s, velocity.len());
    }
    mask
}

/// Hat-weighted mean of `sgn(v(t))` over `[t_{n−1}, t_{n+1}]` with `v` linear between samples:
/// the friction term that the second difference at `t_n` sees (0 while sticking). The second
/// difference is the hat-weighted mean of `ẍ` over the two intervals (see [`derivatives`]), so
/// at a velocity reversal between samples the friction it contains is a fraction of `f_c`, not
/// `±f_c`; using plain `sgn(v_n)` there biased `b_d` by +11.7 % on a friction-dominated device
/// (+2.6 % with this average).
///
/// On the half interval towards a neighbour whose velocity has the other sign, the zero
/// crossing is at the fraction `φ = v_n/(v_n − v_nb)`, and `∫₀¹ (1 − τ)·sgn dτ = s·[(φ − φ²/2) − (1 − φ)²/2]`;
/// without a crossing the half contributes `s/2`.
fn hat_averaged_sign(velocity: &[f64], sticking: &[bool]) -> Vec<f64> {
    let half = |v: f64, nb: Option<f64>| -> f64 {
        let s = fit::sign_with_deadband(v, 0.0);
        match nb {
            Some(w) if w * v < 0.0 => {
                let phi = v / (v - w);
                s * ((phi - 0.5 * phi * phi) - 0.5 * (1.0 - phi) * (1.0 - phi))
            }
            _ => 0.5 * s,
        }
    };
    (0..velocity.len())
        .map(|n| {
            let stuck = sticking.get(n).copied().unwrap_or(false);
            match velocity.get(n) {
                Some(&v) if !stuck => {
                    let prev = n.checked_sub(1).and_then(|i| velocity.get(i)).copied();
                    let next = velocity.get(n + 1).copied();
                    half(v, prev) + half(v, next)
                }
                _ => 0.0,
            }
        })
        .collect()
}

/// Smallest non-zero `|x_{n+1} − x_n|`: the encoder step for a quantised log.
fn position_resolution(position_m: &[f64]) -> f64 {
    position_m
        .windows(2)
        .filter_map(|w| match w {
            [a, b] if b != a => Some((b - a).abs()),
            _ => None,
        })
        .fold(f64::INFINITY, f64::min)
}

/// Largest default cutoff, Hz: `rate/10` up to 1 kHz, this above.
///
/// The encoder noise of the second difference grows as `q/T²` and the band the filter
/// lets through as `1/T`, so a cutoff that scales with the rate lets in noise that grows
/// as the rate cubed: noise in the acceleration regressor biases the mass towards zero
/// (errors in variables). At `rate/10` a 1 µm encoder cost a 0.8 kg device 12 % of its
/// mass at 4 kHz and the Omega.7 27 % at 10 kHz; at 100 Hz both are within 2 %.
pub const MAX_DEFAULT_CUTOFF_HZ: f64 = 100.0;

/// Identifies `m_d, b_d, f_c` from a checked log.
pub fn identify(log: &Log, options: &Options) -> Result<Identification, IdentifyError> {
    let sampling = log.check()?;
    let rate_hz = 1.0 / sampling.period_s;
    let cutoff_hz = options.cutoff_hz.unwrap_or((0.1 * rate_hz).min(MAX_DEFAULT_CUTOFF_HZ));
    let filter = Butterworth::new(options.filter_order, cutoff_hz, rate_hz)?;
    let resolution = position_resolution(&log.position_m);
    let stick = match options.stick_velocity_m_per_s {
        Some(v) => error::non_negative("stick_velocity_m_per_s", v)?,
        None => 2.0 * resolution * cutoff_hz,
    };
    let d = derivatives::derivatives(log, &filter);
    // Edge samples carry the filter's start-up; leave out about one time constant.
    // In f64 first: a cut-off of 1e-300 Hz made the count overflow `usize`.
    let skip_samples = (2.0 * rate_hz / cutoff_hz).ceil() + 1.0;
    if !(skip_samples.is_finite() && d.time_s.len() as f64 > 2.0 * skip_samples + 10.0) {
        let lowest_hz = 4.0 * rate_hz / (d.time_s.len() as f64 - 14.0).max(1.0);
        let why = format!(
            "a cut-off above {} Hz for a log of {} samples (each edge discards 2·rate/cut-off samples)",
            ShortFloat(lowest_hz),
            log.len()
        );
        return Err(match options.cutoff_hz {
            Some(c) => IdentifyError::option("cutoff_hz", c, why),
            None => IdentifyError::Data(format!(
                "the log has {} samples, too few for the default filter at {} Hz: expected {why}",
                log.len(),
                ShortFloat(cutoff_hz)
            )),
        });
    }
    let skip = skip_samples as usize;
    let sticking = stick_mask(&d.velocity_m_per_s, stick, MIN_STICK_SAMPLES);
    let friction_raw = hat_averaged_sign(&d.velocity_m_per_s, &sticking);
    let force_moving: Vec<f64> = d
        .force_n
        .iter()
        .zip(&sticking)
        .map(|(&f, &st)| if st { 0.0 } else { f })
        .collect();
    let friction_f = filter.filtfilt(&friction_raw);
    let force_f = filter.filtfilt(&force_moving);
    let ee = fit::equation_error(&fit::Regression {
        acceleration: &d.acceleration_m_per_s2,
        velocity: &d.velocity_m_per_s,
        friction: &friction_f,
        force: &force_f,
        skip,
    })?;
    let (method, reported, oe) = match options.method {
        Method::EquationError => (Method::EquationError, ee, None),
        Method::OutputError => {
            let start_state = State {
                position_m: log.position_m.first().copied().unwrap_or(0.0),
                velocity_m_per_s: d.velocity_m_per_s.first().copied().unwrap_or(0.0),
            };
            let start = ModelParams {
                coulomb_n: ee.params.coulomb_n.max(0.0),
                ..ee.params
            };
            let highpass_hz = match options.output_error_highpass_hz {
                None => Some(DEFAULT_OUTPUT_ERROR_HIGHPASS_HZ),
                Some(f) => {
                    let f = error::non_negative("output_error_highpass_hz", f)?;
                    (f > 0.0).then_some(f)
                }
            };
            let oe = fit::output_error(
                &log.time_s,
                &log.force_n,
                &log.position_m,
                start,
                start_state,
                highpass_hz,
            )?;
            (Method::OutputError, oe.estimate, Some(oe))
        }
    };
    let p = reported.params;
    // Within the log's bounds the normal equations stay finite; a degenerate log can
    // still leave an estimate without a value, which no report or device file may carry.
    for (name, v) in [("m_d", p.mass_kg), ("b_d", p.damping_ns_per_m), ("f_c", p.coulomb_n)] {
        if !v.is_finite() {
            return Err(IdentifyError::Fit(format!(
                "the estimate of {name} is {v}, expected a finite number (is the log excited and in SI units?)"
            )));
        }
    }
    let mut series = Series::default();
    let (mut num, mut den) = (0.0, 0.0);
    let n = d.time_s.len();
    let rows = d
        .time_s
        .iter()
        .zip(&d.force_n)
        .zip(&d.velocity_m_per_s)
        .zip(&d.acceleration_m_per_s2)
        .take(n - skip)
        .skip(skip);
    for (((&t, &f), &v), &a) in rows {
        let predicted = p.mass_kg * a + p.damping_ns_per_m * v + p.coulomb_n * fit::sign_with_deadband(v, stick);
        series.time_s.push(t);
        series.measured_force_n.push(f);
        series.predicted_force_n.push(predicted);
    }
    // ‖F̄ − F̂‖/‖F̄‖ in units of a power of two near the largest force, so that a log in
    // tiny units (1e-300 N) does not underflow its sums to 0 / 0; a power of two scales
    // every term exactly, so an ordinary log's ratio is the same to the bit.
    let largest = series.measured_force_n.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    let scale = if largest > 0.0 && largest.is_finite() {
        2.0_f64.powi(largest.log2().floor() as i32)
    } else {
        1.0
    };
    for (f, predicted) in series.measured_force_n.iter().zip(&series.predicted_force_n) {
        let (f, predicted) = (f / scale, predicted / scale);
        num += (f - predicted) * (f - predicted);
        den += f * f;
    }
    let relative_error = if den > 0.0 { (num / den).sqrt() } else { f64::INFINITY };
    Ok(Identification {
        method,
        params: p,
        std_errors: reported.std_errors,
        relative_error,
        condition_number: reported.condition_number,
        equation_error: ee,
        output_error: oe,
        sampling,
        cutoff_hz,
        filter_order: options.filter_order,
        stick_velocity_m_per_s: stick,
        position_resolution_m: resolution,
        series,
    })
}

/// The README's example, compiled as a doctest so that it cannot rot (not run: the
/// output-error fit of a 20 s log is slow in a debug build).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctest;

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn constant_velocity_log_is_rejected_as_unidentifiable() {
        // The device slides at constant speed under a force with a tiny ripple: the
        // acceleration is zero and sgn(v) is constant, so mass and friction cannot be separated
        // from damping: the regressors are collinear.
        let time_s: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-3).collect();
        let log = Log {
            force_n: time_s.iter().map(|t| 1.0 + 1e-3 * (50.0 * t).sin()).collect(),
            position_m: time_s.iter().map(|t| 0.01 * t).collect(),
            time_s,
        };
        let e = identify(&log, &Options::default()).unwrap_err();
        assert!(matches!(&e, IdentifyError::Data(m) if m.contains("collinear")), "{e}");
    }

    #[test]
    fn hat_averaged_sign_by_hand() {
        // No reversal: ±1. Crossing half-way to the next sample (φ = 1/2): right half
        // s·[(1/2 − 1/8) − 1/8] = s/4, left half s/2, total 3/4. Crossing right at the next
        // sample's side (φ → 1): 1. Stuck samples: 0.
        let v = [1.0, 1.0, 1.0, -1.0, -1.0];
        let stuck = [false; 5];
        let s = hat_averaged_sign(&v, &stuck);
        assert_eq!(s[0], 1.0);
        assert_eq!(s[1], 1.0);
        assert!((s[2] - 0.75).abs() < 1e-15, "{s:?}");
        assert!((s[3] + 0.75).abs() < 1e-15, "{s:?}");
        assert_eq!(s[4], -1.0);
        let s = hat_averaged_sign(&[1.0, 1.0, -1e-12], &stuck[..3]);
        assert!((s[1] - 1.0).abs() < 1e-9, "{s:?}");
        let s = hat_averaged_sign(&v, &[false, false, true, false, false]);
        assert_eq!(s[2], 0.0);
    }

    #[test]
    fn stick_mask_needs_a_run() {
        let v = [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -0.0, -0.0];
        let m = stick_mask(&v, 0.1, 3);
        assert_eq!(m, [false, false, false, true, true, true, false, false, false]);
        let m = stick_mask(&v, 0.1, 2);
        assert_eq!(m, [false, false, false, true, true, true, false, true, true]);
    }

    #[test]
    fn the_relative_error_does_not_depend_on_the_force_unit() {
        let chirp = ChirpSpec::new(0.5, 30.0, 1.5, 4.0, 1000.0, Sweep::Linear).unwrap();
        let log = synthetic_log(&chirp, haptic_iss_core::DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
        let scaled = |k: f64| {
            let mut l = log.clone();
            l.force_n.iter_mut().for_each(|f| *f *= k);
            identify(&l, &Options::default()).unwrap().relative_error
        };
        let e = scaled(1.0);
        assert!(e > 0.0 && e < crate::report::POOR_FIT_RELATIVE_ERROR, "{e}");
        // Forces in tiny units: the sums of squares underflowed to 0/0 = inf before.
        let tiny = scaled(1e-300);
        assert!((tiny / e - 1.0).abs() < 1e-6, "{tiny} vs {e}");
    }

    #[test]
    fn bad_options_are_named() {
        let chirp = ChirpSpec::new(0.5, 30.0, 1.5, 2.0, 1000.0, Sweep::Linear).unwrap();
        let log = synthetic_log(&chirp, haptic_iss_core::DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
        let field = |o: Options| match identify(&log, &o).unwrap_err() {
            IdentifyError::Option { field, .. } => field,
            e => unreachable!("{e}"),
        };
        let d = Options::default();
        assert_eq!(
            field(Options {
                cutoff_hz: Some(-1.0),
                ..d
            }),
            "cutoff_hz"
        );
        assert_eq!(
            field(Options {
                cutoff_hz: Some(500.0),
                ..d
            }),
            "cutoff_hz"
        );
        // Too low for the log's 2000 samples (each edge would discard 2·rate/cut-off):
        // named, where 1e-300 overflowed the sample count and panicked.
        for c in [5e-324, 1e-300, 1e-17, 1.0] {
            assert_eq!(
                field(Options {
                    cutoff_hz: Some(c),
                    ..d
                }),
                "cutoff_hz",
                "{c}"
            );
        }
        assert_eq!(field(Options { filter_order: 0, ..d }), "filter_order");
        assert_eq!(
            field(Options {
                stick_velocity_m_per_s: Some(f64::NAN),
                ..d
            }),
            "stick_velocity_m_per_s"
        );
        let oe = Options {
            method: Method::OutputError,
            ..d
        };
        assert_eq!(
            field(Options {
                output_error_highpass_hz: Some(-2.0),
                ..oe
            }),
            "output_error_highpass_hz"
        );
    }
}
