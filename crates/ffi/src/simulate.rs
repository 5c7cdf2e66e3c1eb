//! The closed-loop simulator for C (docs/SIMULATOR.md): one run of a scenario — a
//! built-in name (`paper`, `zwidth`, …) or a scenario TOML file — with one controller,
//! designed as the scenario designs it. It is the CLI's `simulate` and Python's
//! `simulate()` without the trace, so a C or C++ program can compare stabilizers on its
//! own device model before the hardware. One call of
//! `haptic_iss_sim::study::simulate_kind`; this file only converts the record.

use super::{kind_from, report, Failure, HissStatus};
use core::ffi::{c_char, CStr};
use haptic_iss_sim::metrics::Verdict;
use haptic_iss_sim::study::{load_scenario, simulate_kind, StudyError};

/// No growth, no bounce, no sustained oscillation in the stability window.
pub const HISS_VERDICT_STABLE: i32 = 0;
/// A growing or sustained oscillation, or contact lost while pressing.
pub const HISS_VERDICT_UNSTABLE: i32 = 1;
/// A non-finite or runaway state (the run stopped there).
pub const HISS_VERDICT_DIVERGED: i32 = 2;

/// The main metrics of one run ([`hiss_simulate`]; `haptic-iss simulate --json`'s
/// `metrics`, docs/SIMULATOR.md "Metrics").
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissSimulation {
    /// Samples simulated (fewer than `duration_s/period_s` when the run diverged).
    pub samples: u64,
    /// Sampling period of the scenario, s.
    pub period_s: f64,
    /// Simulated time asked for, s.
    pub duration_s: f64,
    /// `HISS_VERDICT_STABLE`, `_UNSTABLE` or `_DIVERGED`.
    pub verdict: i32,
    /// RMSE of the rendered force against the environment force in contact, N.
    pub force_rmse_n: f64,
    /// Largest |rendered − environment| force in contact, N.
    pub force_max_error_n: f64,
    /// Energy the loop stored, `∫F_r ẋ dt`, J (paper Table 4).
    pub stored_energy_j: f64,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// Largest |force| applied to the device, N.
    pub max_applied_force_n: f64,
    /// Time in contact, s.
    pub time_in_contact_s: f64,
    /// Growth rate of the oscillation envelope in the window, 1/s; `NAN` when there is
    /// no oscillation to measure.
    pub growth_rate_per_s: f64,
    /// Force updates lost (the scenario's `missed_sample_probability`).
    pub missed_samples: u64,
    /// Samples the amplifier saturated.
    pub saturated_samples: u64,
    /// True for the ISS controllers, whose runs the sampled-loop certificate's monitor
    /// checks (docs/CERTIFICATE.md section 10); the next two fields are 0 otherwise.
    pub certificate_monitored: bool,
    /// Contact samples the monitor checked.
    pub certificate_checked_samples: u64,
    /// Samples whose rendered stiffness broke the sampled-loop certificate.
    pub certificate_violations: u64,
}

fn verdict_code(v: Verdict) -> i32 {
    match v {
        Verdict::Stable => HISS_VERDICT_STABLE,
        Verdict::Unstable => HISS_VERDICT_UNSTABLE,
        Verdict::Diverged => HISS_VERDICT_DIVERGED,
    }
}

fn study_failure(e: StudyError) -> Failure {
    match e {
        StudyError::Input(m) => Failure::invalid(m),
        StudyError::Failed(m) => Failure(HissStatus::Numerical, m),
    }
}

/// Runs `scenario` (a built-in name, or the path of a scenario TOML file) with the
/// controller of kind `controller` (`hiss_controller_kind_name`), designed for the
/// scenario's device, period, compensator and delay, and writes its metrics to `*out`.
/// The run is deterministic for the scenario's seed: the same numbers as
/// `haptic-iss simulate --scenario S --controller K --json`.
///
/// A bad scenario (unknown name, malformed file, invalid value) or a controller the
/// scenario cannot build returns `HISS_STATUS_INVALID_ARGUMENT` with the library's
/// message; `*out` is written only on success.
///
/// # Safety
/// `scenario` and `controller` are NULL or NUL-terminated strings; `out` is NULL or
/// valid for writes; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_simulate(
    scenario: *const c_char,
    controller: *const c_char,
    out: *mut HissSimulation,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            if scenario.is_null() || out.is_null() {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "scenario and out must not be NULL".into(),
                ));
            }
            let kind = kind_from(controller, "controller")?;
            let name = CStr::from_ptr(scenario)
                .to_str()
                .map_err(|_| Failure::invalid("scenario is not UTF-8, expected a built-in name or a file path"))?;
            let sc = load_scenario(name).map_err(study_failure)?;
            let (record, _) = simulate_kind(&sc, kind, false).map_err(study_failure)?;
            let m = &record.metrics;
            out.write(HissSimulation {
                samples: m.samples,
                period_s: record.period_s,
                duration_s: record.duration_s,
                verdict: verdict_code(m.verdict),
                force_rmse_n: m.force_rmse_n,
                force_max_error_n: m.force_max_error_n,
                stored_energy_j: m.stored_energy_j,
                max_penetration_m: m.max_penetration_m,
                max_applied_force_n: m.max_applied_force_n,
                time_in_contact_s: m.time_in_contact_s,
                growth_rate_per_s: m.growth_rate_per_s.unwrap_or(f64::NAN),
                missed_samples: m.missed_samples,
                saturated_samples: m.saturated_samples,
                certificate_monitored: record.certificate_checked_samples.is_some(),
                certificate_checked_samples: record.certificate_checked_samples.unwrap_or(0),
                certificate_violations: record.certificate_violations.unwrap_or(0),
            });
            Ok(())
        })
    }
}
