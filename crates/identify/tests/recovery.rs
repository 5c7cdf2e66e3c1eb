//! Recovery of known devices from synthetic logs under the conditions: 20 s,
//! 0.1–30 Hz linear chirp of 1.5 N at 1 kHz, 1 µm encoder, 10 mN force noise.
//! The true parameters are the independent reference; the generator is the exact
//! piecewise-closed-form simulator (itself checked against closed forms in `simulate`).
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

use haptic_iss_core::DeviceParams;
use haptic_iss_identify::{
    identify, simulate_positions, synthetic_log, ChirpSpec, Log, LogNoise, Method, ModelParams, Options, State,
};

/// (m_d, b_d, f_c, seed): the paper's Omega.7 and devices that are lighter, heavier,
/// more or less damped and with or without friction.
const DEVICES: [(f64, f64, f64, u64); 4] = [
    (0.285, 0.739, 0.243, 11),
    (0.1, 2.0, 0.05, 12),
    (1.0, 0.3, 0.5, 13),
    (0.05, 5.0, 0.0, 14),
];

struct Errors {
    mass: f64,
    damping: f64,
    /// Relative to f_c, or absolute over 50 mN when f_c = 0.
    coulomb: f64,
}

fn errors(p: &ModelParams, m: f64, b: f64, fc: f64) -> Errors {
    Errors {
        mass: (p.mass_kg / m - 1.0).abs(),
        damping: (p.damping_ns_per_m / b - 1.0).abs(),
        coulomb: if fc > 0.0 {
            (p.coulomb_n / fc - 1.0).abs()
        } else {
            p.coulomb_n.abs() / 0.05
        },
    }
}

fn run(method: Method, log: &Log) -> haptic_iss_identify::Identification {
    identify(
        log,
        &Options {
            method,
            ..Options::default()
        },
    )
    .unwrap()
}

#[test]
fn both_methods_recover_known_devices_and_output_error_does_better() {
    let (mut total_ee, mut total_oe) = (0.0, 0.0);
    let (mut worst_mass_ee, mut worst_mass_oe, mut worst_damping_ee, mut worst_damping_oe) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (m, b, fc, seed) in DEVICES {
        let device = DeviceParams::new(m, b, fc).unwrap();
        let noise = LogNoise {
            seed,
            ..LogNoise::TYPICAL
        };
        let log = synthetic_log(&ChirpSpec::PAPER_1KHZ, device, noise).unwrap();
        let ee = run(Method::EquationError, &log);
        let oe = run(Method::OutputError, &log);
        assert_eq!(ee.method, Method::EquationError);
        assert_eq!(oe.method, Method::OutputError);
        let e = errors(&ee.params, m, b, fc);
        let o = errors(&oe.params, m, b, fc);
        let label = format!("device ({m}, {b}, {fc}): ee {:?} oe {:?}", ee.params, oe.params);
        // The acceptance bounds for the default method.
        assert!(e.mass < 0.03, "{label}");
        assert!(e.damping < 0.15, "{label}");
        assert!(e.coulomb < 0.20, "{label}");
        // Output error: tighter bounds on every device.
        assert!(o.mass < 0.005, "{label}");
        assert!(o.damping < 0.02, "{label}");
        assert!(o.coulomb < 0.02, "{label}");
        total_ee += e.mass + e.damping + e.coulomb;
        total_oe += o.mass + o.damping + o.coulomb;
        worst_mass_ee = worst_mass_ee.max(e.mass);
        worst_mass_oe = worst_mass_oe.max(o.mass);
        worst_damping_ee = worst_damping_ee.max(e.damping);
        worst_damping_oe = worst_damping_oe.max(o.damping);
        // 10 mN of force noise on 1.06 N rms: after the two-sample alignment (÷√2) the part of
        // the noise below the 100 Hz cutoff (1/5 of the band, ×0.45 in rms) shows up in the
        // motion and is explained; what is left is ≈ 0.3 % — a floor the fit cannot beat.
        // Friction-dominated devices are explained less well (eq 40 has no stick phase).
        assert!(
            ee.relative_error > 0.002 && ee.relative_error < 0.15,
            "{label}: {}",
            ee.relative_error
        );
        assert!(ee.condition_number >= 1.0 && ee.condition_number < 10.0, "{label}");
        assert!(
            ee.std_errors.mass_kg > 0.0 && ee.std_errors.mass_kg < 0.01 * m,
            "{label}"
        );
    }
    // Where the equation error is biased (differentiated, filtered data; friction-dominated
    // devices) the output error removes the bias. Where the equation error already sits at its
    // noise floor both are at the noise floor, so "better" is claimed on the totals and the
    // worst cases, not on every single number.
    assert!(
        total_oe < 0.5 * total_ee,
        "total relative error: oe {total_oe} ee {total_ee}"
    );
    assert!(
        worst_mass_oe < worst_mass_ee,
        "worst mass error: oe {worst_mass_oe} ee {worst_mass_ee}"
    );
    assert!(
        worst_damping_oe < worst_damping_ee,
        "worst damping error: oe {worst_damping_oe} ee {worst_damping_ee}"
    );
}

#[test]
fn noise_free_log_of_a_frictionless_device_is_recovered_almost_exactly() {
    // Without noise and quantisation the only error left is the O(T²) derivative error.
    let device = DeviceParams::new(0.285, 0.739, 0.0).unwrap();
    let log = synthetic_log(&ChirpSpec::PAPER_1KHZ, device, LogNoise::NONE).unwrap();
    let ee = run(Method::EquationError, &log);
    let e = errors(&ee.params, 0.285, 0.739, 0.0);
    assert!(e.mass < 1e-3 && e.damping < 1e-2 && e.coulomb < 0.01, "{:?}", ee.params);
    let oe = run(Method::OutputError, &log);
    let o = errors(&oe.params, 0.285, 0.739, 0.0);
    assert!(o.mass < 1e-5 && o.damping < 1e-5 && o.coulomb < 1e-4, "{:?}", oe.params);
}

#[test]
fn jittered_time_stamps_are_handled() {
    // ±20 % jitter on every interval (mean 1 ms): the exact simulator runs on the jittered
    // stamps, the derivatives use the non-uniform formulas.
    let chirp = ChirpSpec::PAPER_1KHZ;
    let mut t = 0.0;
    let time_s: Vec<f64> = (0..20_000)
        .map(|i| {
            let now = t;
            t += 1e-3 * (1.0 + 0.2 * (((i * 7919) % 101) as f64 / 50.0 - 1.0));
            now
        })
        .collect();
    let force_n: Vec<f64> = time_s.iter().map(|&t| 1.5 * chirp.phase_rad(t).sin()).collect();
    let p = ModelParams {
        mass_kg: 0.285,
        damping_ns_per_m: 0.739,
        coulomb_n: 0.243,
    };
    let x = simulate_positions(&time_s, &force_n, &p, State::default());
    let log = Log {
        time_s,
        force_n,
        position_m: x.iter().map(|v| (v / 1e-6).round() * 1e-6).collect(),
    };
    let s = log.check().unwrap();
    assert!(s.jitter_max > 0.15 && s.jitter_max < 0.25, "{s:?}");
    let ee = run(Method::EquationError, &log);
    let e = errors(&ee.params, 0.285, 0.739, 0.243);
    assert!(e.mass < 0.03 && e.damping < 0.15 && e.coulomb < 0.2, "{:?}", ee.params);
}

#[test]
fn ignoring_the_half_sample_would_bias_the_fit() {
    // The naive pairing of a_n with F_n uses a force centred at t_n + T/2:
    // F_n ≈ F(t_n) + (T/2)·Ḟ with Ḟ = m x⃛ + b ẍ. For a sinusoid x⃛ = −ω²ẋ, an extra term
    // −m·ω²·(T/2)·ẋ whose amplitude (≈ F·ωT/2) grows with frequency: ~7 % of the force at 30 Hz.
    // With f_c free, the square wave f_c·sgn(ẋ) (constant amplitude, in phase with ẋ) absorbs
    // most of it and b_d takes the rest, so the naive fit reports a spurious friction and a
    // wrong damping on a device that has none. Feed the pipeline (F_n + F_{n+1})/2, which its
    // alignment turns into a force centred at t_n + T/2 — the naive pairing — and compare.
    let device = DeviceParams::new(0.285, 0.739, 0.0).unwrap();
    let log = synthetic_log(&ChirpSpec::PAPER_1KHZ, device, LogNoise::NONE).unwrap();
    let aligned = run(Method::EquationError, &log);
    let mut naive_log = log.clone();
    let f = &log.force_n;
    for n in 0..f.len() - 1 {
        naive_log.force_n[n] = 0.5 * (f[n] + f[n + 1]);
    }
    let naive = run(Method::EquationError, &naive_log);
    let ea = errors(&aligned.params, 0.285, 0.739, 0.0);
    assert!(
        (naive.params.damping_ns_per_m / 0.739 - 1.0).abs() > 0.05,
        "naive {:?}",
        naive.params
    );
    assert!(naive.params.coulomb_n.abs() > 0.02, "naive {:?}", naive.params);
    assert!(aligned.params.coulomb_n.abs() < 0.005, "aligned {:?}", aligned.params);
    assert!(ea.damping < 0.01, "aligned {:?}", aligned.params);
}

#[test]
fn log_sweep_is_identified_and_absolute_time_does_not_matter() {
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 20.0, 1000.0, haptic_iss_identify::Sweep::Log).unwrap();
    let log = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
    let ee = run(Method::EquationError, &log);
    let e = errors(&ee.params, 0.285, 0.739, 0.243);
    assert!(e.mass < 0.03 && e.damping < 0.15 && e.coulomb < 0.2, "{:?}", ee.params);
    // The same log recorded 1000 s after the device clock started.
    let mut late = log.clone();
    late.time_s.iter_mut().for_each(|t| *t += 1000.0);
    let ee_late = run(Method::EquationError, &late);
    for (a, b) in [
        (ee.params.mass_kg, ee_late.params.mass_kg),
        (ee.params.damping_ns_per_m, ee_late.params.damping_ns_per_m),
        (ee.params.coulomb_n, ee_late.params.coulomb_n),
    ] {
        assert!((a - b).abs() < 1e-6 * a.abs(), "{a} vs {b}");
    }
}

#[test]
fn a_500_hz_log_is_identified() {
    // The paper's force loop runs at 2 ms: default cutoff 50 Hz, above the 30 Hz chirp. The
    // filter attenuates the top of the chirp by 1/(1 + (tan(30π/500)/tan(50π/500))^8) ≈ 0.986,
    // but force, velocity, acceleration and sgn(v) are filtered alike, so no bias follows.
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 20.0, 500.0, haptic_iss_identify::Sweep::Linear).unwrap();
    let log = synthetic_log(&chirp, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
    let ee = run(Method::EquationError, &log);
    assert!((ee.cutoff_hz - 50.0).abs() < 1e-9);
    let e = errors(&ee.params, 0.285, 0.739, 0.243);
    assert!(e.mass < 0.03 && e.damping < 0.15 && e.coulomb < 0.2, "{:?}", ee.params);
    let oe = run(Method::OutputError, &log);
    let o = errors(&oe.params, 0.285, 0.739, 0.243);
    assert!(
        o.mass < 0.005 && o.damping < 0.02 && o.coulomb < 0.02,
        "{:?}",
        oe.params
    );
}

#[test]
fn a_4_khz_log_of_a_heavy_device_is_identified_within_the_bounds() {
    // 0.8 kg, 3 N·s/m, 0.5 N at 4 kHz, 1 µm encoder: the encoder noise of the second
    // difference grows as 1/T², so the default cutoff stays at 100 Hz instead of rate/10
    // (at 400 Hz the mass came out 12 % light). The bounds for the default method.
    let chirp = ChirpSpec::new(0.1, 30.0, 1.5, 20.0, 4000.0, haptic_iss_identify::Sweep::Linear).unwrap();
    let device = DeviceParams::new(0.8, 3.0, 0.5).unwrap();
    let log = synthetic_log(&chirp, device, LogNoise::TYPICAL).unwrap();
    let ee = run(Method::EquationError, &log);
    assert!((ee.cutoff_hz - 100.0).abs() < 1e-9, "{}", ee.cutoff_hz);
    let e = errors(&ee.params, 0.8, 3.0, 0.5);
    assert!(e.mass < 0.03 && e.damping < 0.15 && e.coulomb < 0.2, "{:?}", ee.params);
}

/// A friction close to the chirp's 1.5 N amplitude leaves the device stuck for most of
/// each cycle: the equation-error fit of the derivatives is far off, and its record
/// says so (a poor-fit note), while the Omega.7's log, well fitted, gets none.
#[test]
fn a_poor_fit_is_reported_and_a_good_one_is_not() {
    use haptic_iss_identify::report::{report_of, POOR_FIT_RELATIVE_ERROR};
    let poor = |device: DeviceParams| {
        let log = synthetic_log(&ChirpSpec::PAPER_1KHZ, device, LogNoise::TYPICAL).unwrap();
        let id = run(Method::EquationError, &log);
        let noted = report_of("log", &id).notes.iter().any(|n| n.starts_with("poor fit"));
        (id.relative_error, noted)
    };
    let (err, noted) = poor(DeviceParams::new(0.8, 3.0, 1.4).unwrap());
    assert!(err > POOR_FIT_RELATIVE_ERROR && noted, "relative error {err}");
    let (err, noted) = poor(DeviceParams::OMEGA7);
    assert!(err < POOR_FIT_RELATIVE_ERROR && !noted, "relative error {err}");
}

/// Notes of a likely mistake: a friction large against the force (the equation-error fit
/// biased: a 1 kg, 0.5 N·s/m device with f_c at 60 % of a 5 N chirp came out with b_d
/// 180 % high and only 27.5 % relative error, under the poor-fit note's 30 %), and a log
/// in other units (force in mN: m_d 1000 times high; time in ms: the rate 1000 times low).
/// The Omega.7's log in SI units gets none of them.
#[test]
fn a_large_friction_and_a_log_in_other_units_are_noted() {
    use haptic_iss_identify::report::report_of;
    let notes = |log: &Log| report_of("log", &run(Method::EquationError, log)).notes;
    let has = |notes: &[String], start: &str| notes.iter().any(|n| n.starts_with(start));
    let clean = notes(&synthetic_log(&ChirpSpec::PAPER_1KHZ, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap());
    for start in ["f_c = ", "m_d = ", "the log's rate"] {
        assert!(!has(&clean, start), "{start}: {clean:?}");
    }
    let chirp = ChirpSpec::new(0.1, 30.0, 5.0, 20.0, 1000.0, haptic_iss_identify::Sweep::Linear).unwrap();
    let sticky = synthetic_log(&chirp, DeviceParams::new(1.0, 0.5, 3.0).unwrap(), LogNoise::TYPICAL).unwrap();
    let n = notes(&sticky);
    assert!(
        has(&n, "f_c = ") && n.iter().any(|n| n.contains("% of the largest force")),
        "{n:?}"
    );
    let fit = run(Method::OutputError, &sticky);
    assert!(
        (fit.params.damping_ns_per_m / 0.5 - 1.0).abs() < 0.05,
        "{:?}",
        fit.params
    );
    let omega = synthetic_log(&ChirpSpec::PAPER_1KHZ, DeviceParams::OMEGA7, LogNoise::TYPICAL).unwrap();
    let mut in_mn = omega.clone();
    in_mn.force_n.iter_mut().for_each(|f| *f *= 1e3);
    assert!(has(&notes(&in_mn), "m_d = "), "{:?}", notes(&in_mn));
    let mut in_ms = omega;
    in_ms.time_s.iter_mut().for_each(|t| *t *= 1e3);
    assert!(has(&notes(&in_ms), "the log's rate is 1 Hz"), "{:?}", notes(&in_ms));
}
