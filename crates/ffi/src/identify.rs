//! Device identification for C (docs/IDENTIFICATION.md): the chirp to play on the device
//! ([`hiss_chirp`], the CLI's `chirp`) and the fit of `m_d`, `b_d`, `f_c` (eq 40) from the
//! logged time, held force and position ([`hiss_identify`], the CLI's `identify`). A C or
//! C++ loop can then identify its device on the hardware and build its controllers from
//! the result without leaving the program. Each is one call of the typed library
//! function of `haptic-iss-identify`; this file only converts the C structs (no maths of
//! its own).
//!
//! Optional values of [`HissIdentifyOptions`] are `NAN` for "the library's default",
//! because 0 is a valid setting of two of them (no stick detection, no high-pass).

use super::{report, write_default, Failure, HissDevice, HissStatus};
use core::ffi::c_char;
use haptic_iss_identify::report::{check_options, device_to_save, POOR_FIT_RELATIVE_ERROR};
use haptic_iss_identify::{identify, ChirpSpec, IdentifyError, Log, Method, Options, Sweep};

/// The equation-error fit: the force regressed on zero-phase filtered derivatives of the
/// position (the paper's method; the default).
pub const HISS_IDENTIFY_EQUATION_ERROR: i32 = 0;
/// The output-error fit: the positions of the exactly simulated model fitted to the
/// measured ones (Levenberg–Marquardt), started from the equation-error estimate.
pub const HISS_IDENTIFY_OUTPUT_ERROR: i32 = 1;

/// Linear sweep `f(t) = f0 + (f1 − f0)·t/D` (the paper's; the default).
pub const HISS_SWEEP_LINEAR: i32 = 0;
/// Logarithmic sweep `f(t) = f0·(f1/f0)^(t/D)`.
pub const HISS_SWEEP_LOG: i32 = 1;

/// A bad log or option as `HISS_STATUS_INVALID_ARGUMENT`, a failed fit as
/// `HISS_STATUS_NUMERICAL`; the message is the library's.
fn identify_failure(e: IdentifyError) -> Failure {
    if e.is_input_error() {
        Failure::invalid(e.to_string())
    } else {
        Failure(HissStatus::Numerical, e.to_string())
    }
}

// ---------------------------------------------------------------------------
// The chirp

/// The excitation `F(t_n) = A·sin φ(t_n)`, `t_n = n/rate`, `n = 0 … round(D·rate) − 1`,
/// held between samples. Start from [`hiss_chirp_default`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissChirp {
    /// Start frequency `f0`, Hz (> 0, at most `rate_hz/2`).
    pub f0_hz: f64,
    /// End frequency `f1`, Hz (> 0, at most `rate_hz/2`).
    pub f1_hz: f64,
    /// Force amplitude `A`, N (> 0).
    pub amplitude_n: f64,
    /// Duration `D`, s (16 to 10⁷ samples at `rate_hz`).
    pub duration_s: f64,
    /// Rate of the force loop that plays it, Hz (> 0).
    pub rate_hz: f64,
    /// `HISS_SWEEP_LINEAR` or `HISS_SWEEP_LOG`.
    pub sweep: i32,
}

/// Fills `out` with the paper's excitation at 1 kHz (section V): 0.1 → 30 Hz, 1.5 N,
/// 20 s, linear sweep (the CLI's `chirp` defaults).
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_chirp_default(out: *mut HissChirp) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let c = ChirpSpec::PAPER_1KHZ;
            HissChirp {
                f0_hz: c.f0_hz(),
                f1_hz: c.f1_hz(),
                amplitude_n: c.amplitude_n(),
                duration_s: c.duration_s(),
                rate_hz: c.rate_hz(),
                sweep: sweep_code(c.sweep()),
            }
        })
    }
}

fn sweep_code(s: Sweep) -> i32 {
    match s {
        Sweep::Linear => HISS_SWEEP_LINEAR,
        Sweep::Log => HISS_SWEEP_LOG,
    }
}

fn chirp_spec(c: &HissChirp) -> Result<ChirpSpec, Failure> {
    let sweep = match c.sweep {
        HISS_SWEEP_LINEAR => Sweep::Linear,
        HISS_SWEEP_LOG => Sweep::Log,
        other => {
            return Err(Failure::invalid(format!(
                "sweep = {other} is invalid, expected HISS_SWEEP_LINEAR (0) or HISS_SWEEP_LOG (1)"
            )))
        }
    };
    ChirpSpec::new(c.f0_hz, c.f1_hz, c.amplitude_n, c.duration_s, c.rate_hz, sweep).map_err(identify_failure)
}

/// The chirp's forces `F(t_n)`, N, one per sample of the loop that plays it
/// (`haptic_iss_identify::ChirpSpec::profile`; `haptic-iss chirp`): written to
/// `force_n[0 .. samples)` with `samples = round(D·rate)`, which is stored in `*samples`.
///
/// With `force_n` NULL or `capacity` below the count, nothing is written but `*samples`
/// and `HISS_STATUS_BUFFER_TOO_SMALL` is returned: call once with `force_n` NULL to learn
/// the size. A bad chirp returns `HISS_STATUS_INVALID_ARGUMENT` and leaves `*samples` as
/// it was.
///
/// # Safety
/// `chirp` and `samples` are NULL or valid; `force_n` is NULL or valid for `capacity`
/// writes; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_chirp(
    chirp: *const HissChirp,
    force_n: *mut f64,
    capacity: usize,
    samples: *mut usize,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(c), false) = (chirp.as_ref(), samples.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "chirp and samples must not be NULL".into(),
                ));
            };
            let spec = chirp_spec(c)?;
            let n = spec.samples();
            samples.write(n);
            if force_n.is_null() {
                return Err(Failure(
                    HissStatus::BufferTooSmall,
                    format!("force_n is NULL: the chirp has {n} forces"),
                ));
            }
            if capacity < n {
                return Err(Failure(
                    HissStatus::BufferTooSmall,
                    format!("capacity = {capacity} is too small, expected at least {n} forces"),
                ));
            }
            spec.forces_into(core::slice::from_raw_parts_mut(force_n, n));
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------
// The fit

/// How [`hiss_identify`] fits. Start from [`hiss_identify_options_default`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissIdentifyOptions {
    /// `HISS_IDENTIFY_EQUATION_ERROR` (default) or `HISS_IDENTIFY_OUTPUT_ERROR`.
    pub method: i32,
    /// Butterworth order of the zero-phase derivative filter, 1–8 (default 4, doubled by
    /// the forward–backward pass).
    pub filter_order: u32,
    /// Cut-off of that filter, Hz (> 0, below `rate/2`); `NAN`: `rate/10`, at most 100 Hz.
    pub cutoff_hz: f64,
    /// Speed at or below which a run of at least 3 samples counts as sticking, m/s
    /// (≥ 0; 0: never); `NAN`: twice the encoder step seen in the log times the cut-off.
    pub stick_velocity_m_per_s: f64,
    /// High-pass of the output-error fit's position residual, Hz (≥ 0; 0: the raw
    /// positions); `NAN`: 1 Hz.
    pub output_error_highpass_hz: f64,
}

/// Fills `out` with the defaults of `haptic-iss identify` and Python's `identify()`:
/// the equation-error fit, order 4, and `NAN` (the library's default) for the cut-off,
/// the stick speed and the high-pass.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_identify_options_default(out: *mut HissIdentifyOptions) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let o = Options::default();
            HissIdentifyOptions {
                method: method_code(o.method),
                filter_order: o.filter_order as u32,
                cutoff_hz: o.cutoff_hz.unwrap_or(f64::NAN),
                stick_velocity_m_per_s: o.stick_velocity_m_per_s.unwrap_or(f64::NAN),
                output_error_highpass_hz: o.output_error_highpass_hz.unwrap_or(f64::NAN),
            }
        })
    }
}

fn method_code(m: Method) -> i32 {
    match m {
        Method::EquationError => HISS_IDENTIFY_EQUATION_ERROR,
        Method::OutputError => HISS_IDENTIFY_OUTPUT_ERROR,
    }
}

/// `NAN` as `None` (the library's default), anything else as the value the library checks.
fn optional(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

fn options_of(o: &HissIdentifyOptions) -> Result<Options, Failure> {
    let method = match o.method {
        HISS_IDENTIFY_EQUATION_ERROR => Method::EquationError,
        HISS_IDENTIFY_OUTPUT_ERROR => Method::OutputError,
        other => {
            let expected = "HISS_IDENTIFY_EQUATION_ERROR (0) or HISS_IDENTIFY_OUTPUT_ERROR (1)";
            return Err(Failure::invalid(format!(
                "method = {other} is invalid, expected {expected}"
            )));
        }
    };
    let options = Options {
        method,
        filter_order: o.filter_order as usize,
        cutoff_hz: optional(o.cutoff_hz),
        stick_velocity_m_per_s: optional(o.stick_velocity_m_per_s),
        output_error_highpass_hz: optional(o.output_error_highpass_hz),
    };
    check_options(&options).map_err(identify_failure)?;
    Ok(options)
}

/// What [`hiss_identify`] found (the main values of `haptic-iss identify --json`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissIdentification {
    /// The fit reported: `HISS_IDENTIFY_EQUATION_ERROR` or `HISS_IDENTIFY_OUTPUT_ERROR`.
    pub method: i32,
    /// The estimates of `m_d` (kg), `b_d` (N·s/m) and `f_c` (N) as fitted; `f_c` may be
    /// slightly negative on a device without measurable friction.
    pub fitted: HissDevice,
    /// Their standard errors (same units; they assume white residuals).
    pub std_errors: HissDevice,
    /// The device to build controllers for (what `identify --save-device` writes): the
    /// estimates with a negative `f_c` within 3 standard errors of 0 set to 0. All zero
    /// when `device_valid` is false.
    pub device: HissDevice,
    /// False when the estimates are not a physical device (`m_d` or `b_d` not positive,
    /// or `f_c` clearly negative).
    pub device_valid: bool,
    /// `‖F̄ − F̂‖/‖F̄‖` of the fit over the interior samples (the paper's 13.91 % metric).
    pub relative_error: f64,
    /// True when `relative_error` exceeds `HISS_POOR_FIT_RELATIVE_ERROR`: the estimates
    /// may be far off (try the output-error fit, or a stronger excitation).
    pub poor_fit: bool,
    /// Condition number of the fit: large values mean poorly separable parameters.
    pub condition_number: f64,
    /// Samples of the log.
    pub samples: usize,
    /// Mean sampling period of the log, s.
    pub period_s: f64,
    /// RMS and largest deviation of one interval from the mean, fractions of the mean.
    pub jitter_rms: f64,
    /// See `jitter_rms`.
    pub jitter_max: f64,
    /// Cut-off of the derivative filter used, Hz.
    pub cutoff_hz: f64,
    /// Stick speed used, m/s.
    pub stick_velocity_m_per_s: f64,
    /// Encoder step seen in the log (smallest non-zero position change), m.
    pub position_resolution_m: f64,
}

/// The relative error above which [`HissIdentification::poor_fit`] is set (the
/// library's `POOR_FIT_RELATIVE_ERROR`; a literal, so that cbindgen can write it).
pub const HISS_POOR_FIT_RELATIVE_ERROR: f64 = 0.3;

/// Identifies `m_d`, `b_d`, `f_c` (eq 40; `haptic_iss_identify::identify`; `haptic-iss
/// identify`, Python's `identify()`) from `samples` rows of a log: `time_s[n]` strictly
/// increasing and nearly uniform, `force_n[n]` the force commanded and held from
/// `time_s[n]` on, `position_m[n]` the encoder reading at `time_s[n]` (at least 200
/// samples; a chirp of several seconds, [`hiss_chirp`]). `options` NULL takes the
/// defaults.
///
/// Bad input returns `HISS_STATUS_INVALID_ARGUMENT` with a message naming the array and
/// the 0-based sample (`force_n[17]: NaN is not finite, …`) or the option; a fit that
/// fails returns `HISS_STATUS_NUMERICAL` with the library's reason.
///
/// # Safety
/// `time_s`, `force_n`, `position_m` are NULL or valid for `samples` reads; `options` and
/// `out` are NULL or valid; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_identify(
    time_s: *const f64,
    force_n: *const f64,
    position_m: *const f64,
    samples: usize,
    options: *const HissIdentifyOptions,
    out: *mut HissIdentification,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            if out.is_null() {
                return Err(Failure(HissStatus::NullPointer, "out must not be NULL".into()));
            }
            if samples > 0 && (time_s.is_null() || force_n.is_null() || position_m.is_null()) {
                return Err(Failure(
                    HissStatus::NullPointer,
                    format!("time_s, force_n and position_m must not be NULL for {samples} samples"),
                ));
            }
            let options = match options.as_ref() {
                Some(o) => options_of(o)?,
                None => Options::default(),
            };
            // No samples: an empty log (refused by the library as too short), NULL or not.
            let column = |p: *const f64| {
                if samples == 0 {
                    Vec::new()
                } else {
                    core::slice::from_raw_parts(p, samples).to_vec()
                }
            };
            let log = Log {
                time_s: column(time_s),
                force_n: column(force_n),
                position_m: column(position_m),
            };
            let id = identify(&log, &options).map_err(|e| identify_failure(e.for_arrays()))?;
            let as_device = |p: haptic_iss_identify::ModelParams| HissDevice {
                mass_kg: p.mass_kg,
                damping_ns_per_m: p.damping_ns_per_m,
                coulomb_n: p.coulomb_n,
            };
            let device = device_to_save(&id).ok();
            out.write(HissIdentification {
                method: method_code(id.method),
                fitted: as_device(id.params),
                std_errors: as_device(id.std_errors),
                device: device.map_or(
                    HissDevice {
                        mass_kg: 0.0,
                        damping_ns_per_m: 0.0,
                        coulomb_n: 0.0,
                    },
                    HissDevice::from,
                ),
                device_valid: device.is_some(),
                relative_error: id.relative_error,
                poor_fit: id.relative_error > POOR_FIT_RELATIVE_ERROR,
                condition_number: id.condition_number,
                samples: id.sampling.samples,
                period_s: id.sampling.period_s,
                jitter_rms: id.sampling.jitter_rms,
                jitter_max: id.sampling.jitter_max,
                cutoff_hz: id.cutoff_hz,
                stick_velocity_m_per_s: id.stick_velocity_m_per_s,
                position_resolution_m: id.position_resolution_m,
            });
            Ok(())
        })
    }
}
