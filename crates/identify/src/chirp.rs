//! Chirp excitation: the force profile a user plays on the device (paper section V:
//! 0.1–30 Hz, 1.5 N), sampled at the force-loop rate and held between samples.

use crate::error::{positive, IdentifyError};
use haptic_iss_core::error::ShortFloat;

/// How the instantaneous frequency moves from `f0` to `f1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sweep {
    /// `f(t) = f0 + (f1 − f0)·t/D`: phase `φ(t) = 2π(f0·t + (f1 − f0)·t²/(2D))`.
    #[default]
    Linear,
    /// `f(t) = f0·(f1/f0)^(t/D)`: phase `φ(t) = 2π·f0·D/ln(f1/f0)·((f1/f0)^(t/D) − 1)`.
    Log,
}

/// Most samples a chirp may have: 2.8 h at 1 kHz, 17 min at 10 kHz (the paper's is
/// 20 s). The profile, a simulated log of it and its CSV are held in memory, on the
/// order of 100 bytes a sample, so the earlier limit of 10⁹ samples asked for ~100 GB.
pub const MAX_CHIRP_SAMPLES: usize = 10_000_000;

/// Lowest frequency of a chirp, Hz.
pub const MIN_CHIRP_FREQUENCY_HZ: f64 = 1e-6;

/// A validated chirp: `F(t) = A·sin φ(t)`, sampled at `t_n = n/rate`, `n = 0 … round(D·rate) − 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChirpSpec {
    f0_hz: f64,
    f1_hz: f64,
    amplitude_n: f64,
    duration_s: f64,
    rate_hz: f64,
    sweep: Sweep,
}

impl ChirpSpec {
    /// The paper's excitation at 1 kHz: 0.1 → 30 Hz, 1.5 N, 20 s, linear sweep.
    pub const PAPER_1KHZ: ChirpSpec = ChirpSpec {
        f0_hz: 0.1,
        f1_hz: 30.0,
        amplitude_n: 1.5,
        duration_s: 20.0,
        rate_hz: 1000.0,
        sweep: Sweep::Linear,
    };

    /// Validates: all values finite and > 0, `f0, f1` from [`MIN_CHIRP_FREQUENCY_HZ`] to
    /// `rate/2` (Nyquist), the rate that of a loop period (`SamplingPeriod`: 0.5 Hz to
    /// 1 MHz), the amplitude at most `DeviceParams::MAX_RECORDED_FORCE_N` (what
    /// identification takes), 16 to [`MAX_CHIRP_SAMPLES`] samples.
    pub fn new(
        f0_hz: f64,
        f1_hz: f64,
        amplitude_n: f64,
        duration_s: f64,
        rate_hz: f64,
        sweep: Sweep,
    ) -> Result<Self, IdentifyError> {
        positive("f0_hz", f0_hz)?;
        positive("f1_hz", f1_hz)?;
        positive("amplitude_n", amplitude_n)?;
        positive("duration_s", duration_s)?;
        positive("rate_hz", rate_hz)?;
        if haptic_iss_core::SamplingPeriod::from_rate_hz(rate_hz).is_err() {
            return Err(IdentifyError::option(
                "rate_hz",
                rate_hz,
                "the rate of a loop period 1e-6 <= T < 2 s (above 0.5 Hz, at most 1 MHz)",
            ));
        }
        let max_force = haptic_iss_core::DeviceParams::MAX_RECORDED_FORCE_N;
        if amplitude_n > max_force {
            return Err(IdentifyError::option(
                "amplitude_n",
                amplitude_n,
                "an amplitude of at most 1e6 N (the largest force identification reads)",
            ));
        }
        for (field, f) in [("f0_hz", f0_hz), ("f1_hz", f1_hz)] {
            // Below it a log sweep's ln(f1/f0) overflows (f0 = 5e-324 gave NaN forces).
            if f < MIN_CHIRP_FREQUENCY_HZ {
                return Err(IdentifyError::option(field, f, "a frequency of at least 1e-6 Hz"));
            }
            if f > 0.5 * rate_hz {
                return Err(IdentifyError::option(
                    field,
                    f,
                    format!("a frequency <= rate_hz/2 = {} Hz (Nyquist)", 0.5 * rate_hz),
                ));
            }
        }
        let samples = (duration_s * rate_hz).round();
        if !(16.0..=MAX_CHIRP_SAMPLES as f64).contains(&samples) {
            return Err(IdentifyError::option(
                "duration_s",
                duration_s,
                format!(
                    "16 to 1e7 samples at rate_hz = {} (got {})",
                    ShortFloat(rate_hz),
                    ShortFloat(samples)
                ),
            ));
        }
        Ok(Self {
            f0_hz,
            f1_hz,
            amplitude_n,
            duration_s,
            rate_hz,
            sweep,
        })
    }

    /// Start frequency `f0`, Hz.
    pub const fn f0_hz(&self) -> f64 {
        self.f0_hz
    }

    /// End frequency `f1`, Hz.
    pub const fn f1_hz(&self) -> f64 {
        self.f1_hz
    }

    /// Amplitude `A`, N.
    pub const fn amplitude_n(&self) -> f64 {
        self.amplitude_n
    }

    /// Duration `D`, s.
    pub const fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Sampling rate, Hz.
    pub const fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The sweep law.
    pub const fn sweep(&self) -> Sweep {
        self.sweep
    }

    /// Number of samples `round(D·rate)`.
    pub fn samples(&self) -> usize {
        // Validated in `new` to lie in 16..=MAX_CHIRP_SAMPLES, so the cast is exact.
        (self.duration_s * self.rate_hz).round() as usize
    }

    /// Sampling period `1/rate`, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Phase `φ(t)` in radians (see [`Sweep`]).
    pub fn phase_rad(&self, time_s: f64) -> f64 {
        let tau = core::f64::consts::TAU;
        match self.sweep {
            Sweep::Linear => {
                tau * (self.f0_hz * time_s + (self.f1_hz - self.f0_hz) * time_s * time_s / (2.0 * self.duration_s))
            }
            Sweep::Log => {
                let ratio = self.f1_hz / self.f0_hz;
                if (ratio - 1.0).abs() < 1e-12 {
                    tau * self.f0_hz * time_s
                } else {
                    let ln_ratio = ratio.ln();
                    tau * self.f0_hz * self.duration_s / ln_ratio * ((ln_ratio * time_s / self.duration_s).exp_m1())
                }
            }
        }
    }

    /// Instantaneous frequency `φ'(t)/2π`, Hz.
    pub fn frequency_hz(&self, time_s: f64) -> f64 {
        match self.sweep {
            Sweep::Linear => self.f0_hz + (self.f1_hz - self.f0_hz) * time_s / self.duration_s,
            Sweep::Log => self.f0_hz * (self.f1_hz / self.f0_hz).powf(time_s / self.duration_s),
        }
    }

    /// The sampled profile: `(t_n, F_n = A·sin φ(t_n))`.
    pub fn profile(&self) -> (Vec<f64>, Vec<f64>) {
        let period_s = self.period_s();
        let time_s: Vec<f64> = (0..self.samples()).map(|n| n as f64 * period_s).collect();
        let mut force_n = vec![0.0; time_s.len()];
        self.forces_into(&mut force_n);
        (time_s, force_n)
    }

    /// The forces `F_n` of [`profile`](Self::profile) written into the first
    /// `min(force_n.len(), samples())` entries of `force_n`, without allocating (a C
    /// caller's buffer).
    pub fn forces_into(&self, force_n: &mut [f64]) {
        let period_s = self.period_s();
        for (n, f) in force_n.iter_mut().take(self.samples()).enumerate() {
            *f = self.amplitude_n * self.phase_rad(n as f64 * period_s).sin();
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn linear_and_log_phase_have_the_stated_frequency() {
        for sweep in [Sweep::Linear, Sweep::Log] {
            let c = ChirpSpec::new(0.1, 30.0, 1.5, 20.0, 1000.0, sweep).unwrap();
            // Numerical derivative of the phase equals 2π f(t); f(0) = f0, f(D) = f1.
            for t in [0.5, 7.0, 19.5] {
                let h = 1e-6;
                let dphi = (c.phase_rad(t + h) - c.phase_rad(t - h)) / (2.0 * h);
                let f = dphi / core::f64::consts::TAU;
                assert!(
                    (f - c.frequency_hz(t)).abs() < 1e-5 * c.frequency_hz(t),
                    "{sweep:?} {t}"
                );
            }
            assert!((c.frequency_hz(0.0) - 0.1).abs() < 1e-12);
            assert!((c.frequency_hz(20.0) - 30.0).abs() < 1e-9);
            assert_eq!(c.phase_rad(0.0), 0.0);
        }
    }

    #[test]
    fn profile_has_the_requested_length_and_amplitude() {
        let (t, f) = ChirpSpec::PAPER_1KHZ.profile();
        assert_eq!(t.len(), 20_000);
        assert_eq!(t[1], 0.001);
        let max = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(max <= 1.5 && max > 1.49);
    }

    #[test]
    fn rejects_bad_specs_by_name() {
        let bad = |r: Result<ChirpSpec, IdentifyError>| match r.unwrap_err() {
            IdentifyError::Option { field, .. } => field,
            e => unreachable!("{e}"),
        };
        assert_eq!(bad(ChirpSpec::new(0.0, 30.0, 1.5, 20.0, 1e3, Sweep::Linear)), "f0_hz");
        assert_eq!(
            bad(ChirpSpec::new(0.1, f64::NAN, 1.5, 20.0, 1e3, Sweep::Linear)),
            "f1_hz"
        );
        assert_eq!(bad(ChirpSpec::new(0.1, 600.0, 1.5, 20.0, 1e3, Sweep::Linear)), "f1_hz");
        // Absurd but finite: a subnormal start of a log sweep (its forces were NaN), a rate
        // no loop period has, an amplitude identification would refuse.
        assert_eq!(bad(ChirpSpec::new(5e-324, 30.0, 1.5, 2.0, 1e3, Sweep::Log)), "f0_hz");
        assert_eq!(bad(ChirpSpec::new(0.1, 30.0, 1.5, 1.0, 1e7, Sweep::Linear)), "rate_hz");
        assert_eq!(
            bad(ChirpSpec::new(1e-4, 1e-4, 1.5, 1e5, 1e-3, Sweep::Linear)),
            "rate_hz"
        );
        assert_eq!(
            bad(ChirpSpec::new(0.1, 30.0, 1e300, 20.0, 1e3, Sweep::Linear)),
            "amplitude_n"
        );
        assert!(ChirpSpec::new(1e-6, 30.0, 1e6, 20.0, 1e3, Sweep::Log).is_ok());
        assert_eq!(
            bad(ChirpSpec::new(0.1, 30.0, -1.0, 20.0, 1e3, Sweep::Linear)),
            "amplitude_n"
        );
        assert_eq!(
            bad(ChirpSpec::new(0.1, 30.0, 1.5, 0.001, 1e3, Sweep::Linear)),
            "duration_s"
        );
        assert_eq!(
            bad(ChirpSpec::new(0.1, 30.0, 1.5, 20.0, f64::INFINITY, Sweep::Linear)),
            "rate_hz"
        );
        // At most MAX_CHIRP_SAMPLES: 10⁴ s at 1 kHz is the last duration accepted.
        let at_most = ChirpSpec::new(0.1, 30.0, 1.5, 1e4, 1e3, Sweep::Linear).unwrap();
        assert_eq!(at_most.samples(), MAX_CHIRP_SAMPLES);
        assert_eq!(
            bad(ChirpSpec::new(0.1, 30.0, 1.5, 1e4 + 0.001, 1e3, Sweep::Linear)),
            "duration_s"
        );
    }
}
