//! Frequency responses and Bode data (paper Figs 6 and 8).
//!
//! * The exact sampler + ZOH, `ZOH(s)·sampler(s) = (1 − e^{−sT})/(sT)` (paper eq 2–4).
//! * Its first-order Padé model `1/(T/2·s + 1)` (eq 31).
//! * Each discretization `H(z)` of that model evaluated on the unit circle,
//!   `z = e^{jωT}` (Fig 6).
//! * `H(s) = ZOH(s)·sampler(s)·C(e^{sT})` and its first-order approximation
//!   `H(0) + H'(0)s` (eq 33, Fig 8).

use crate::c2d::{c2d, Method};
use crate::compensator::hold_taylor;
use crate::error::{positive, AnalysisError};
use crate::poly::C64;
use crate::tf::{DiscreteTf, TransferFunction};
use std::f64::consts::PI;

/// Bode data as plain vectors of equal length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bode {
    /// Frequency, Hz.
    pub frequency_hz: Vec<f64>,
    /// Magnitude `20·log₁₀|G|`, dB.
    pub magnitude_db: Vec<f64>,
    /// Phase, degrees, unwrapped along the frequency axis (starts in (−180, 180]).
    pub phase_deg: Vec<f64>,
}

/// One named curve of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label.
    pub name: String,
    /// Its Bode data.
    pub bode: Bode,
}

/// `points` frequencies spaced logarithmically from `start_hz` to `stop_hz` (both included).
pub fn logspace_hz(start_hz: f64, stop_hz: f64, points: usize) -> Result<Vec<f64>, AnalysisError> {
    let a = positive("start_hz", start_hz)?;
    let b = positive("stop_hz", stop_hz)?;
    if b <= a {
        return Err(AnalysisError::InvalidValue {
            name: "stop_hz",
            value: b,
            expected: "a frequency above start_hz",
        });
    }
    if points < 2 {
        return Err(AnalysisError::InvalidValue {
            name: "points",
            value: points as f64,
            expected: "at least 2 points",
        });
    }
    let (la, lb) = (a.log10(), b.log10());
    Ok((0..points)
        .map(|i| 10f64.powf(la + (lb - la) * i as f64 / (points - 1) as f64))
        .collect())
}

/// Bode data of `response(f)` (a complex gain at frequency `f` in Hz) at `frequencies_hz`.
/// The phase is unwrapped against the last finite one, so that a point where the gain is
/// not finite (a pole on the axis) leaves the points after it as they are.
pub fn bode(frequencies_hz: &[f64], response: impl Fn(f64) -> C64) -> Bode {
    let mut out = Bode {
        frequency_hz: frequencies_hz.to_vec(),
        magnitude_db: Vec::with_capacity(frequencies_hz.len()),
        phase_deg: Vec::with_capacity(frequencies_hz.len()),
    };
    let mut previous: Option<f64> = None;
    for &f in frequencies_hz {
        let g = response(f);
        out.magnitude_db.push(20.0 * g.norm().log10());
        let mut phase = g.arg().to_degrees();
        if let Some(p) = previous {
            phase += 360.0 * ((p - phase) / 360.0).round();
        }
        if phase.is_finite() {
            previous = Some(phase);
        }
        out.phase_deg.push(phase);
    }
    out
}

/// Bode data of the transfer function `num/den` (descending powers) at `frequencies_hz`:
/// in `s` when `period_s` is `None`, in `z = e^{j2πfT}` when it is `Some(T)` (then
/// `num/den` may be improper, as a compensator's inverse can be). Frequencies must be
/// finite and ≥ 0 Hz. The call behind Python's `bode` and C's `hiss_bode`.
pub fn bode_of_coefficients(
    num: &[f64],
    den: &[f64],
    period_s: Option<f64>,
    frequencies_hz: &[f64],
) -> Result<Bode, AnalysisError> {
    if let Some(bad) = frequencies_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
        return Err(AnalysisError::Input {
            name: "frequency_hz",
            value: haptic_iss_core::error::ShortFloat(*bad).to_string(),
            expected: "finite frequencies >= 0 Hz".into(),
        });
    }
    let response: Box<dyn Fn(f64) -> C64> = match period_s {
        None => {
            let tf = TransferFunction::new(num, den)?;
            Box::new(move |hz| tf.freq_response(hz))
        }
        Some(t) => {
            let tf = DiscreteTf::new_allow_improper(num, den, t)?;
            Box::new(move |hz| tf.freq_response(hz))
        }
    };
    // A pole on the axis (an integrator at 0 Hz) has no magnitude or phase there.
    if let Some(&f) = frequencies_hz.iter().find(|&&f| {
        let g = response(f);
        !(g.re.is_finite() && g.im.is_finite())
    }) {
        return Err(AnalysisError::Input {
            name: "frequency_hz",
            value: haptic_iss_core::error::ShortFloat(f).to_string(),
            expected: "frequencies where the transfer function is finite (it has a pole there)".into(),
        });
    }
    Ok(bode(frequencies_hz, response))
}

/// `s = j2πf`.
pub fn jw(frequency_hz: f64) -> C64 {
    C64::new(0.0, 2.0 * PI * frequency_hz)
}

/// `e^x − 1` without cancellation for small complex `x`:
/// `expm1(a)·cos b − 2sin²(b/2) + j·e^a·sin b`.
fn expm1_c(x: C64) -> C64 {
    let (a, b) = (x.re, x.im);
    let half = (0.5 * b).sin();
    C64::new(a.exp_m1() * b.cos() - 2.0 * half * half, a.exp() * b.sin())
}

/// Exact sampler + zero-order hold `(1 − e^{−sT})/(sT)` (paper eq 4 before the
/// approximation), `= −expm1(−sT)/(sT)`, and 1 at `s = 0`.
pub fn zoh_sampler(s: C64, period_s: f64) -> C64 {
    let x = s * period_s;
    if x.norm() == 0.0 {
        C64::new(1.0, 0.0)
    } else {
        -expm1_c(-x) / x
    }
}

/// `H(s) = ZOH(s)·sampler(s)·C(e^{sT})` (paper eq 33); `C = 1` when `None`.
pub fn compensated_hold(s: C64, compensator: Option<&DiscreteTf>, period_s: f64) -> C64 {
    let c = compensator.map_or(C64::new(1.0, 0.0), |c| c.eval((s * period_s).exp()));
    zoh_sampler(s, period_s) * c
}

/// The curves of paper Fig 6: exact sampler + ZOH, its Padé model, and the five
/// discretizations of the Padé model (Table 2) on the unit circle.
pub fn fig6_curves(period_s: f64, frequencies_hz: &[f64]) -> Result<Vec<Curve>, AnalysisError> {
    let t = positive("period_s", period_s)?;
    let pade = TransferFunction::pade_sampler_hold(t)?;
    let mut curves = vec![
        Curve {
            name: "ZOH(s)·sampler(s) exact".into(),
            bode: bode(frequencies_hz, |f| zoh_sampler(jw(f), t)),
        },
        Curve {
            name: "Padé 1/(T/2·s+1)".into(),
            bode: bode(frequencies_hz, |f| pade.freq_response(f)),
        },
    ];
    for m in Method::ALL {
        let h = c2d(&pade, t, m)?;
        curves.push(Curve {
            name: format!("{} H(z)", m.name()),
            bode: bode(frequencies_hz, |f| h.freq_response(f)),
        });
    }
    Ok(curves)
}

/// The curves of paper Fig 8 for compensator `C(z)`: `ZOH·sampler`,
/// `ZOH·sampler·C(e^{sT})` and the first-order approximation `H(0) + H'(0)s`.
pub fn fig8_curves(
    period_s: f64,
    compensator: &DiscreteTf,
    frequencies_hz: &[f64],
) -> Result<Vec<Curve>, AnalysisError> {
    let t = positive("period_s", period_s)?;
    let taylor = hold_taylor(Some(compensator), t)?;
    Ok(vec![
        Curve {
            name: "ZOH(s)·sampler(s)".into(),
            bode: bode(frequencies_hz, |f| zoh_sampler(jw(f), t)),
        },
        Curve {
            name: "ZOH(s)·sampler(s)·C(z)".into(),
            bode: bode(frequencies_hz, |f| compensated_hold(jw(f), Some(compensator), t)),
        },
        Curve {
            name: format!("first order H(0) + H'(0)s, H'(0) = {}", seconds_text(taylor.hprime_s)),
            bode: bode(frequencies_hz, |f| {
                C64::new(taylor.dc_gain, 0.0) + jw(f) * taylor.hprime_s
            }),
        },
    ])
}

/// `0 s` for an exact zero, else three significant digits in scientific notation.
fn seconds_text(v: f64) -> String {
    if v == 0.0 {
        "0 s".into()
    } else {
        format!("{v:.3e} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn zoh_sampler_closed_form() {
        // |(1 − e^{−jωT})/(jωT)| = |sinc(ωT/2)|, phase −ωT/2.
        let t = 0.002;
        for f in [0.01, 1.0, 50.0, 200.0] {
            let w = 2.0 * PI * f;
            let g = zoh_sampler(jw(f), t);
            let x = 0.5 * w * t;
            assert_relative_eq!(g.norm(), x.sin() / x, max_relative = 1e-10);
            assert_relative_eq!(g.arg(), -x, max_relative = 1e-9);
        }
    }

    #[test]
    fn phase_is_unwrapped() {
        // A pure delay of 3 samples: phase −3ωT keeps going past −180°.
        let t = 0.002;
        let f = logspace_hz(1.0, 240.0, 200).unwrap();
        let b = bode(&f, |f| (-jw(f) * (3.0 * t)).exp());
        for (fi, p) in b.frequency_hz.iter().zip(&b.phase_deg) {
            assert_relative_eq!(*p, -3.0 * 360.0 * fi * t, epsilon = 1e-9);
        }
        assert!(b.magnitude_db.iter().all(|m| m.abs() < 1e-12));
    }

    #[test]
    fn a_compensator_whose_response_overflows_is_refused() {
        let period = haptic_iss_core::SamplingPeriod::PAPER;
        let t = period.seconds();
        // Finite coefficients, but C(e^{jωT}) and H(0) = C(1) overflow (1e308·2/2 is fine,
        // 1e308·e^{jωT} + 1 over e^{jωT} + 1 near Nyquist is not).
        for (num, den) in [([1e308, 1.0], [1.0, 1.0]), ([1e308, 1e308], [1e-10, 1.0])] {
            let c = DiscreteTf::new(&num, &den, t).unwrap();
            match bode_summary(period, "user", &c) {
                Err(AnalysisError::InvalidModel { name, reason }) => {
                    assert_eq!(name, "compensator");
                    assert!(reason.contains("overflows"), "{reason}");
                }
                other => panic!("{num:?}/{den:?}: {:?}", other.map(|r| r.0.dc_gain)),
            }
        }
        // A large but representable gain passes, with every value finite.
        let c = DiscreteTf::new(&[1e300, 1.0], &[1.0, 1.0], t).unwrap();
        let (summary, _, fig8) = bode_summary(period, "user", &c).unwrap();
        assert!(summary.dc_gain.is_finite() && summary.dc_gain > 1e299);
        assert!(fig8.iter().all(|c| c.bode.magnitude_db.iter().all(|m| m.is_finite())));
    }

    #[test]
    fn bode_of_coefficients_is_continuous_without_a_period_and_refuses_bad_frequencies() {
        // 1/(s + 1) at ω = 1 rad/s: −3.0103 dB, −45°; z⁻¹ at T: 0 dB, −360·f·T°.
        let w1 = 1.0 / (2.0 * PI);
        let b = bode_of_coefficients(&[1.0], &[1.0, 1.0], None, &[w1]).unwrap();
        assert_relative_eq!(b.magnitude_db[0], -10.0 * 2f64.log10(), max_relative = 1e-12);
        assert_relative_eq!(b.phase_deg[0], -45.0, max_relative = 1e-12);
        let b = bode_of_coefficients(&[1.0], &[1.0, 0.0], Some(0.002), &[50.0]).unwrap();
        assert!(b.magnitude_db[0].abs() < 1e-12);
        assert_relative_eq!(b.phase_deg[0], -36.0, max_relative = 1e-12);
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let e = bode_of_coefficients(&[1.0], &[1.0, 1.0], None, &[1.0, bad]).unwrap_err();
            assert!(e.to_string().starts_with("frequency_hz = "), "{e}");
        }
        assert!(bode_of_coefficients(&[1.0], &[1.0, 1.0], Some(0.0), &[1.0]).is_err());
        // An integrator has a pole at 0 Hz: that frequency is named, not written as NaN.
        let e = bode_of_coefficients(&[1.0], &[1.0, 0.0], None, &[0.0, 1.0]).unwrap_err();
        assert!(
            e.to_string().contains("frequency_hz = 0 is invalid") && e.to_string().contains("pole"),
            "{e}"
        );
        let e = bode_of_coefficients(&[1.0], &[1.0, -1.0], Some(0.002), &[0.0, 10.0]).unwrap_err();
        assert!(e.to_string().contains("frequency_hz = 0"), "{e}");
    }

    #[test]
    fn a_point_without_a_phase_leaves_the_unwrapping_of_the_rest_alone() {
        // 1/s from 0 Hz: the first point is not finite; the others are −90° each.
        let b = bode(&[0.0, 1.0, 10.0], |f| C64::new(1.0, 0.0) / jw(f));
        assert!(!b.phase_deg[0].is_finite());
        for p in &b.phase_deg[1..] {
            assert_relative_eq!(*p, -90.0, max_relative = 1e-12);
        }
    }

    #[test]
    fn a_compensated_hold_that_vanishes_is_not_an_overflow() {
        // C(z) = (z − 1)²/z²: H(0) = H'(0) = 0, so the first-order curve is exactly 0 (−∞ dB).
        let period = haptic_iss_core::SamplingPeriod::PAPER;
        let c = DiscreteTf::new(&[1.0, -2.0, 1.0], &[1.0, 0.0, 0.0], period.seconds()).unwrap();
        let (summary, _, fig8) = bode_summary(period, "user", &c).unwrap();
        assert_eq!((summary.dc_gain, summary.hprime_s), (0.0, 0.0));
        assert!(fig8[2].bode.magnitude_db.iter().all(|m| *m == f64::NEG_INFINITY));
    }

    #[test]
    fn methods_by_name_take_a_prewarp_with_tustin_only() {
        assert_eq!(Method::from_name("zoh", None).unwrap(), Method::Zoh);
        assert_eq!(
            Method::from_name("tustin", Some(10.0)).unwrap(),
            Method::Tustin { prewarp_hz: Some(10.0) }
        );
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name(), None).unwrap().name(), m.name());
        }
        let e = Method::from_name("foh", Some(10.0)).unwrap_err().to_string();
        assert!(e.contains("prewarp_hz = 10") && e.contains("'foh'"), "{e}");
        let e = Method::from_name("bogus", None).unwrap_err().to_string();
        assert!(e.contains("method = 'bogus'") && e.contains("'matched'"), "{e}");
    }

    #[test]
    fn logspace_ends_and_errors() {
        let f = logspace_hz(0.1, 250.0, 5).unwrap();
        assert_relative_eq!(f[0], 0.1, max_relative = 1e-14);
        assert_relative_eq!(f[4], 250.0, max_relative = 1e-14);
        assert!(logspace_hz(0.0, 1.0, 5).is_err());
        assert!(logspace_hz(2.0, 1.0, 5).is_err());
        assert!(logspace_hz(1.0, 2.0, 1).is_err());
    }
}

/// Lowest frequency of `bode`'s figures, Hz.
pub const BODE_START_HZ: f64 = 1.0;
/// The figures end at this fraction of the Nyquist frequency `1/(2T)` (Tustin's zero sits at Nyquist).
pub const BODE_STOP_FRACTION_OF_NYQUIST: f64 = 0.99;
/// Frequencies per figure.
pub const BODE_POINTS: usize = 400;

/// One row of Table 2 in the summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Table2Row {
    /// The discretization (`zoh`, `foh`, `tustin`, `impulse`, `matched`).
    pub method: &'static str,
    /// Numerator, descending powers of `z`.
    pub num: Vec<f64>,
    /// Denominator, descending powers of `z`, leading 1.
    pub den: Vec<f64>,
}

/// What `bode` computes (`bode_summary.json`, docs/SCHEMAS.md).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BodeSummary {
    /// `haptic_iss_core::SCHEMA_VERSION`.
    pub schema_version: u32,
    /// Sampling period `T`, s.
    pub period_s: f64,
    /// `1/(2T)`, Hz.
    pub nyquist_hz: f64,
    /// `none`, `foh`, `foh-rounded` or `user`.
    pub compensator: String,
    /// `C(z)` causal.
    pub compensator_causal: bool,
    /// `C(z)` stable (poles inside the unit circle).
    pub compensator_stable: bool,
    /// `C(z)` numerator (descending z).
    pub compensator_num: Vec<f64>,
    /// `C(z)` denominator (descending z, leading 1).
    pub compensator_den: Vec<f64>,
    /// `H(0)` of `ZOH·sampler·C(e^{sT})`, computed exactly.
    pub dc_gain: f64,
    /// `H'(0)`, s.
    pub hprime_s: f64,
    /// `H'(0)/T`.
    pub hprime_over_t: f64,
    /// `H''(0)`, s².
    pub hsecond_s2: f64,
    /// Discretizations of the Padé model (Table 2).
    pub table2: Vec<Table2Row>,
    /// Files written by the front-end (empty from the library).
    pub files: Vec<std::path::PathBuf>,
}

/// The Bode data of paper Fig 6 (sampler + ZOH, its Padé model and each discretization)
/// and Fig 8 (`H(s) = ZOH·sampler·C(e^{sT})` and `H(0) + H'(0)s`) at
/// [`BODE_POINTS`] frequencies from [`BODE_START_HZ`] (or two decades below the end, for
/// a long period) to 99 % of Nyquist, with the
/// summary: `C(z)`'s causality and stability, `H(0)`, `H'(0)`, `H''(0)` and Table 2.
pub fn bode_summary(
    period: haptic_iss_core::SamplingPeriod,
    label: &str,
    c: &DiscreteTf,
) -> Result<(BodeSummary, Vec<Curve>, Vec<Curve>), AnalysisError> {
    let t = period.seconds();
    let nyquist_hz = 0.5 / t;
    let stop_hz = BODE_STOP_FRACTION_OF_NYQUIST * nyquist_hz;
    // Two decades at least: at T ≥ 0.5 s the Nyquist frequency is at or below the start.
    let freqs = logspace_hz(BODE_START_HZ.min(0.01 * stop_hz), stop_hz, BODE_POINTS)?;
    let rep = crate::compensator::report(c)?;
    let fig6 = fig6_curves(t, &freqs)?;
    let fig8 = fig8_curves(t, c, &freqs)?;
    let taylor = hold_taylor(Some(c), t)?;
    // Coefficients far apart in size (1e308 beside 1) overflow C(e^{jωT}) or its
    // Taylor series in floating point: refused rather than written as inf or NaN.
    let overflow = |what: String| AnalysisError::InvalidModel {
        name: "compensator",
        reason: format!(
            "{what} overflows (is not finite in floating point); expected coefficients of C(z) of comparable size"
        ),
    };
    for (what, v) in [
        ("its H(0)", taylor.dc_gain),
        ("its H'(0)", taylor.hprime_s),
        ("its H''(0)", taylor.hsecond_s2),
    ] {
        if !v.is_finite() {
            return Err(overflow(what.into()));
        }
    }
    for curve in &fig8 {
        let b = &curve.bode;
        // −∞ dB is an exact zero (C(z) = (z − 1)²/z² makes H(0) + H'(0)s vanish), not an overflow.
        let bad = b
            .magnitude_db
            .iter()
            .zip(&b.phase_deg)
            .position(|(m, p)| !((m.is_finite() || *m == f64::NEG_INFINITY) && p.is_finite()));
        if let Some(i) = bad {
            return Err(overflow(format!(
                "its response {} at {} Hz",
                curve.name,
                haptic_iss_core::error::ShortFloat(b.frequency_hz[i])
            )));
        }
    }
    let pade = TransferFunction::pade_sampler_hold(t)?;
    let table2 = Method::ALL
        .iter()
        .map(|&m| {
            let h = c2d(&pade, t, m)?;
            Ok(Table2Row {
                method: m.name(),
                num: h.num().to_vec(),
                den: h.den().to_vec(),
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    let summary = BodeSummary {
        schema_version: haptic_iss_core::SCHEMA_VERSION,
        period_s: t,
        nyquist_hz,
        compensator: label.to_string(),
        compensator_causal: rep.causal,
        compensator_stable: rep.stable,
        compensator_num: c.num().to_vec(),
        compensator_den: c.den().to_vec(),
        dc_gain: taylor.dc_gain,
        hprime_s: taylor.hprime_s,
        hprime_over_t: taylor.hprime_s / t,
        hsecond_s2: taylor.hsecond_s2,
        table2,
        files: Vec::new(),
    };
    Ok((summary, fig6, fig8))
}
