//! Identification through the C ABI (`hiss_chirp`, `hiss_identify`), called through the
//! rlib: the chirp is the library's to the bit and the paper's excitation by its closed
//! form; the fit equals `haptic_iss_identify::identify` to the bit and recovers devices
//! known independently of the code (the parameters a synthetic log was simulated with)
//! within the bounds of docs/IDENTIFICATION.md; bad input gets a status and a message
//! naming the array and sample or the option.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::DeviceParams;
mod common;
use common::with_err;
use haptic_iss_ffi::*;
use haptic_iss_identify::report::POOR_FIT_RELATIVE_ERROR;
use haptic_iss_identify::{identify, synthetic_log, ChirpSpec, Log, LogNoise, Method, Options, Sweep};

use std::mem::MaybeUninit;
use std::ptr;

fn chirp_default() -> HissChirp {
    common::default_of(hiss_chirp_default)
}

fn options_default() -> HissIdentifyOptions {
    common::default_of(hiss_identify_options_default)
}

/// The chirp's forces through the C ABI: the size query, then the fill.
fn chirp_forces(c: &HissChirp) -> Vec<f64> {
    let mut n = 0usize;
    let (st, msg) = with_err(|e, l| unsafe { hiss_chirp(c, ptr::null_mut(), 0, &mut n, e, l) });
    assert_eq!(st, HissStatus::BufferTooSmall, "{msg}");
    assert_eq!(msg, format!("force_n is NULL: the chirp has {n} forces"));
    let mut f = vec![f64::NAN; n];
    let mut written = 0usize;
    let (st, msg) = with_err(|e, l| unsafe { hiss_chirp(c, f.as_mut_ptr(), f.len(), &mut written, e, l) });
    assert_eq!(st, HissStatus::Ok, "{msg}");
    assert_eq!(written, n);
    f
}

/// The C ABI's identification of `log`.
fn c_identify(log: &Log, options: Option<&HissIdentifyOptions>) -> Result<HissIdentification, (HissStatus, String)> {
    let mut out = MaybeUninit::uninit();
    let (st, msg) = with_err(|e, l| unsafe {
        hiss_identify(
            log.time_s.as_ptr(),
            log.force_n.as_ptr(),
            log.position_m.as_ptr(),
            log.len(),
            options.map_or(ptr::null(), |o| o as *const _),
            out.as_mut_ptr(),
            e,
            l,
        )
    });
    if st == HissStatus::Ok {
        Ok(unsafe { out.assume_init() })
    } else {
        Err((st, msg))
    }
}

#[test]
fn the_chirp_is_the_papers_excitation() {
    let c = chirp_default();
    // Section V: 0.1 → 30 Hz, 1.5 N, 20 s at 1 kHz, linear.
    assert_eq!(
        (c.f0_hz, c.f1_hz, c.amplitude_n, c.duration_s, c.rate_hz),
        (0.1, 30.0, 1.5, 20.0, 1000.0)
    );
    assert_eq!(c.sweep, HISS_SWEEP_LINEAR);
    let f = chirp_forces(&c);
    assert_eq!(f.len(), 20_000);
    let (_, want) = ChirpSpec::PAPER_1KHZ.profile();
    assert!(f.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
    // The closed form A·sin(2π(f0·t + (f1 − f0)·t²/(2D))) at a few samples.
    for n in [0usize, 1, 777, 12_345, 19_999] {
        let t = n as f64 * 1e-3;
        let phase = 2.0 * std::f64::consts::PI * (0.1 * t + 29.9 * t * t / 40.0);
        assert!((f[n] - 1.5 * phase.sin()).abs() < 1e-9, "sample {n}: {}", f[n]);
    }

    // A logarithmic sweep at another rate is the library's too.
    let log_sweep = HissChirp {
        sweep: HISS_SWEEP_LOG,
        rate_hz: 500.0,
        duration_s: 8.0,
        f1_hz: 20.0,
        ..c
    };
    let spec = ChirpSpec::new(0.1, 20.0, 1.5, 8.0, 500.0, Sweep::Log).unwrap();
    let f = chirp_forces(&log_sweep);
    assert_eq!(f, spec.profile().1);
}

#[test]
fn a_bad_chirp_is_refused_naming_the_value() {
    let c = chirp_default();
    let mut n = 0usize;
    let mut buf = [0.0; 16];
    for (bad, needle) in [
        (
            HissChirp { f1_hz: 600.0, ..c },
            "f1_hz = 600 is invalid, expected a frequency <= rate_hz/2 = 500 Hz",
        ),
        (
            HissChirp {
                amplitude_n: f64::NAN,
                ..c
            },
            "amplitude_n = NaN is invalid",
        ),
        (
            HissChirp { duration_s: 0.001, ..c },
            "duration_s = 0.001 is invalid, expected 16 to 1e7 samples",
        ),
        (
            HissChirp { sweep: 7, ..c },
            "sweep = 7 is invalid, expected HISS_SWEEP_LINEAR (0) or HISS_SWEEP_LOG (1)",
        ),
    ] {
        let (st, msg) = with_err(|e, l| unsafe { hiss_chirp(&bad, buf.as_mut_ptr(), buf.len(), &mut n, e, l) });
        assert_eq!(st, HissStatus::InvalidArgument, "{msg}");
        assert!(msg.contains(needle), "{msg}");
    }
    let (st, _) = with_err(|e, l| unsafe { hiss_chirp(ptr::null(), buf.as_mut_ptr(), 16, &mut n, e, l) });
    assert_eq!(st, HissStatus::NullPointer);
    let (st, _) = with_err(|e, l| unsafe { hiss_chirp(&c, buf.as_mut_ptr(), 16, ptr::null_mut(), e, l) });
    assert_eq!(st, HissStatus::NullPointer);
    // A buffer one short writes nothing.
    let mut short = vec![7.0; 19_999];
    let (st, msg) = with_err(|e, l| unsafe { hiss_chirp(&c, short.as_mut_ptr(), short.len(), &mut n, e, l) });
    assert_eq!((st, n), (HissStatus::BufferTooSmall, 20_000));
    assert_eq!(msg, "capacity = 19999 is too small, expected at least 20000 forces");
    assert!(short.iter().all(|&v| v == 7.0));
    // A bad chirp leaves the count as it was.
    let mut kept = 123usize;
    let bad = HissChirp { f0_hz: -1.0, ..c };
    let (st, _) = with_err(|e, l| unsafe { hiss_chirp(&bad, ptr::null_mut(), 0, &mut kept, e, l) });
    assert_eq!((st, kept), (HissStatus::InvalidArgument, 123));
}

#[test]
fn identify_is_the_librarys_fit_and_recovers_known_devices() {
    // The Omega.7 of the paper and a heavier, more damped device (10 s logs).
    for (m, b, fc, seed) in [(0.285, 0.739, 0.243, 3), (0.8, 2.5, 0.4, 4)] {
        let device = DeviceParams::new(m, b, fc).unwrap();
        let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 10.0, 1000.0, Sweep::Linear).unwrap();
        let log = synthetic_log(
            &chirp,
            device,
            LogNoise {
                seed,
                ..LogNoise::TYPICAL
            },
        )
        .unwrap();
        for method in [HISS_IDENTIFY_EQUATION_ERROR, HISS_IDENTIFY_OUTPUT_ERROR] {
            let options = HissIdentifyOptions {
                method,
                ..options_default()
            };
            let got = c_identify(&log, Some(&options)).unwrap();
            let lib_method = if method == HISS_IDENTIFY_OUTPUT_ERROR {
                Method::OutputError
            } else {
                Method::EquationError
            };
            let want = identify(
                &log,
                &Options {
                    method: lib_method,
                    ..Options::default()
                },
            )
            .unwrap();
            let label = format!("({m}, {b}, {fc}) method {method}: {got:?}");
            assert_eq!(got.method, method, "{label}");
            for (a, w) in [
                (got.fitted.mass_kg, want.params.mass_kg),
                (got.fitted.damping_ns_per_m, want.params.damping_ns_per_m),
                (got.fitted.coulomb_n, want.params.coulomb_n),
                (got.std_errors.mass_kg, want.std_errors.mass_kg),
                (got.std_errors.damping_ns_per_m, want.std_errors.damping_ns_per_m),
                (got.std_errors.coulomb_n, want.std_errors.coulomb_n),
                (got.relative_error, want.relative_error),
                (got.condition_number, want.condition_number),
                (got.period_s, want.sampling.period_s),
                (got.jitter_rms, want.sampling.jitter_rms),
                (got.jitter_max, want.sampling.jitter_max),
                (got.cutoff_hz, want.cutoff_hz),
                (got.stick_velocity_m_per_s, want.stick_velocity_m_per_s),
                (got.position_resolution_m, want.position_resolution_m),
            ] {
                assert_eq!(a.to_bits(), w.to_bits(), "{label}");
            }
            // The true device, within docs/IDENTIFICATION.md's bounds of the default fit.
            assert!((got.fitted.mass_kg / m - 1.0).abs() < 0.03, "{label}");
            assert!((got.fitted.damping_ns_per_m / b - 1.0).abs() < 0.15, "{label}");
            assert!((got.fitted.coulomb_n / fc - 1.0).abs() < 0.2, "{label}");
            assert!(got.device_valid && !got.poor_fit, "{label}");
            assert_eq!(got.device, got.fitted, "{label}: a positive friction is kept");
            // The log's timing and the defaults the library resolved: 1 kHz, rate/10.
            assert_eq!(got.samples, 10_000);
            assert!((got.period_s - 1e-3).abs() < 1e-12 && got.jitter_max < 1e-6, "{label}");
            assert_eq!(got.cutoff_hz, 100.0);
            assert!((got.position_resolution_m - 1e-6).abs() < 1e-12, "{label}");
            assert_eq!(got.stick_velocity_m_per_s, 2.0 * got.position_resolution_m * 100.0);
        }
        // NULL options are the defaults.
        let got = c_identify(&log, None).unwrap();
        let want = c_identify(&log, Some(&options_default())).unwrap();
        assert_eq!(got, want);
    }
    assert_eq!(HISS_POOR_FIT_RELATIVE_ERROR, POOR_FIT_RELATIVE_ERROR);
}

#[test]
fn bad_logs_and_options_are_refused_naming_the_sample_or_the_option() {
    let device = DeviceParams::OMEGA7;
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 2.0, 1000.0, Sweep::Linear).unwrap();
    let log = synthetic_log(&chirp, device, LogNoise::TYPICAL).unwrap();
    let invalid = |log: &Log, options: Option<&HissIdentifyOptions>, needle: &str| {
        let (st, msg) = c_identify(log, options).unwrap_err();
        assert_eq!(st, HissStatus::InvalidArgument, "{msg}");
        assert!(msg.contains(needle), "{needle:?} not in {msg:?}");
    };
    let mut bad = log.clone();
    bad.force_n[17] = f64::NAN;
    invalid(&bad, None, "force_n[17]: NaN is not finite, expected a finite number");
    let mut bad = log.clone();
    bad.position_m[1999] = f64::INFINITY;
    invalid(&bad, None, "position_m[1999]: inf is not finite");
    let mut bad = log.clone();
    bad.time_s[500] = bad.time_s[499];
    invalid(&bad, None, "time_s[500]: time");
    let short = Log {
        time_s: log.time_s[..150].to_vec(),
        force_n: log.force_n[..150].to_vec(),
        position_m: log.position_m[..150].to_vec(),
    };
    invalid(&short, None, "the log has 150 samples, expected at least 200");
    let o = options_default();
    invalid(
        &log,
        Some(&HissIdentifyOptions { method: 2, ..o }),
        "method = 2 is invalid",
    );
    invalid(
        &log,
        Some(&HissIdentifyOptions { filter_order: 0, ..o }),
        "filter_order",
    );
    invalid(
        &log,
        Some(&HissIdentifyOptions { cutoff_hz: -5.0, ..o }),
        "cutoff_hz = -5 is invalid",
    );
    invalid(
        &log,
        Some(&HissIdentifyOptions {
            cutoff_hz: f64::INFINITY,
            ..o
        }),
        "cutoff_hz = inf is invalid",
    );
    invalid(
        &log,
        Some(&HissIdentifyOptions {
            stick_velocity_m_per_s: -1e-3,
            ..o
        }),
        "stick_velocity_m_per_s = -0.001 is invalid",
    );
    // An option the chosen fit does not use is checked too.
    invalid(
        &log,
        Some(&HissIdentifyOptions {
            output_error_highpass_hz: -1.0,
            ..o
        }),
        "output_error_highpass_hz = -1 is invalid",
    );

    let mut out = MaybeUninit::uninit();
    let (st, msg) = with_err(|e, l| unsafe {
        hiss_identify(
            ptr::null(),
            ptr::null(),
            ptr::null(),
            0,
            ptr::null(),
            out.as_mut_ptr(),
            e,
            l,
        )
    });
    assert_eq!(st, HissStatus::InvalidArgument, "{msg}");
    assert!(msg.contains("the log has 0 samples, expected at least 200"), "{msg}");
    let p = log.time_s.as_ptr();
    let (st, msg) =
        with_err(|e, l| unsafe { hiss_identify(p, ptr::null(), p, 2000, ptr::null(), out.as_mut_ptr(), e, l) });
    assert_eq!(st, HissStatus::NullPointer, "{msg}");
    let (st, _) = with_err(|e, l| unsafe { hiss_identify(p, p, p, 2000, ptr::null(), ptr::null_mut(), e, l) });
    assert_eq!(st, HissStatus::NullPointer);
    let mut o = MaybeUninit::<HissIdentifyOptions>::uninit();
    assert_eq!(
        unsafe { hiss_identify_options_default(ptr::null_mut()) },
        HissStatus::NullPointer
    );
    assert_eq!(unsafe { hiss_identify_options_default(o.as_mut_ptr()) }, HissStatus::Ok);
    let o = unsafe { o.assume_init() };
    assert!(o.cutoff_hz.is_nan() && o.stick_velocity_m_per_s.is_nan() && o.output_error_highpass_hz.is_nan());
    assert_eq!((o.method, o.filter_order), (HISS_IDENTIFY_EQUATION_ERROR, 4));
}

#[test]
fn options_given_reach_the_library() {
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 5.0, 1000.0, Sweep::Linear).unwrap();
    let log = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
    let given = HissIdentifyOptions {
        method: HISS_IDENTIFY_OUTPUT_ERROR,
        filter_order: 2,
        cutoff_hz: 50.0,
        stick_velocity_m_per_s: 0.0,
        output_error_highpass_hz: 0.0,
    };
    let got = c_identify(&log, Some(&given)).unwrap();
    let want = identify(
        &log,
        &Options {
            method: Method::OutputError,
            filter_order: 2,
            cutoff_hz: Some(50.0),
            stick_velocity_m_per_s: Some(0.0),
            output_error_highpass_hz: Some(0.0),
        },
    )
    .unwrap();
    assert_eq!((got.cutoff_hz, got.stick_velocity_m_per_s), (50.0, 0.0));
    assert_eq!(got.fitted.mass_kg.to_bits(), want.params.mass_kg.to_bits());
    // 0: the raw positions were fitted (no high-pass).
    assert_eq!(want.output_error.as_ref().map(|o| o.highpass_hz), Some(None));
    // And differ from the defaults' fit.
    assert_ne!(got, c_identify(&log, None).unwrap());
}

/// `device` is what a device file would hold (a negative friction within three standard
/// errors of 0 as 0; zeros and `device_valid` false for a fit that is no device), and
/// `poor_fit` flags a log the model does not explain.
#[test]
fn the_device_to_build_for_and_the_poor_fit_flag() {
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 10.0, 1000.0, Sweep::Linear).unwrap();
    let frictionless = DeviceParams::new(0.285, 0.739, 0.0).unwrap();
    let log = synthetic_log(
        &chirp,
        frictionless,
        LogNoise {
            seed: 0,
            ..LogNoise::TYPICAL
        },
    )
    .unwrap();
    let id = c_identify(&log, None).unwrap();
    assert!(
        id.fitted.coulomb_n < 0.0 && id.fitted.coulomb_n > -3.0 * id.std_errors.coulomb_n,
        "{id:?}"
    );
    assert!(id.device_valid && !id.poor_fit, "{id:?}");
    assert_eq!(id.device.coulomb_n, 0.0);
    assert_eq!(
        (id.device.mass_kg, id.device.damping_ns_per_m),
        (id.fitted.mass_kg, id.fitted.damping_ns_per_m)
    );

    // The force's sign turned: a good fit of a negative mass and damping, no device.
    let mut flipped = log.clone();
    flipped.force_n.iter_mut().for_each(|f| *f = -*f);
    let id = c_identify(&flipped, None).unwrap();
    assert!(id.fitted.mass_kg < 0.0 && !id.device_valid && !id.poor_fit, "{id:?}");
    assert_eq!(
        id.device,
        HissDevice {
            mass_kg: 0.0,
            damping_ns_per_m: 0.0,
            coulomb_n: 0.0
        }
    );

    // Positions unrelated to the force: the model explains almost nothing.
    let mut noise = log.clone();
    let mut state = 1u64;
    for p in &mut noise.position_m {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        *p = 1e-3 * (state >> 11) as f64 / (1u64 << 53) as f64;
    }
    let id = c_identify(&noise, None).unwrap();
    assert!(
        id.poor_fit && id.relative_error > HISS_POOR_FIT_RELATIVE_ERROR,
        "{id:?}"
    );
}
