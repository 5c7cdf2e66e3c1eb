//! Device parameters and the sampling period, validated at construction.

use crate::error::{non_negative, positive, within, ParamError};

/// Linear model of a 1-DOF haptic device with its local controller (paper eq 40):
/// `F = m_d ẍ + b_d ẋ + f_c·sgn(ẋ)` (friction opposes motion; the paper prints
/// the other sign, docs/ERRATA.md §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceParams {
    mass_kg: f64,
    damping_ns_per_m: f64,
    coulomb_n: f64,
}

impl DeviceParams {
    /// Force Dimension Omega.7, z axis, as identified in the paper (section V):
    /// `m_d = 0.285 kg`, `b_d = 0.739 N·s/m`, `f_c = 0.243 N`.
    pub const OMEGA7: DeviceParams = DeviceParams {
        mass_kg: 0.285,
        damping_ns_per_m: 0.739,
        coulomb_n: 0.243,
    };

    /// Validated parameters: mass and damping from [`Self::MIN_PARAMETER`] to
    /// [`Self::MAX_PARAMETER`], Coulomb friction from 0 to [`Self::MAX_PARAMETER`].
    pub fn new(mass_kg: f64, damping_ns_per_m: f64, coulomb_n: f64) -> Result<Self, ParamError> {
        let max = Self::MAX_PARAMETER;
        Ok(Self {
            mass_kg: within(
                "mass_kg",
                positive("mass_kg", mass_kg)?,
                Self::MIN_PARAMETER,
                max,
                "a mass from 1e-6 to 1e6 kg",
            )?,
            damping_ns_per_m: within(
                "damping_ns_per_m",
                positive("damping_ns_per_m", damping_ns_per_m)?,
                Self::MIN_PARAMETER,
                max,
                "a damping from 1e-6 to 1e6 N·s/m",
            )?,
            coulomb_n: within(
                "coulomb_n",
                non_negative("coulomb_n", coulomb_n)?,
                0.0,
                max,
                "a friction of at most 1e6 N",
            )?,
        })
    }

    /// Largest mass (kg), damping (N·s/m) and friction (N) [`Self::new`] takes: six
    /// orders of magnitude above any haptic device, and far enough below the range of
    /// `f64` that the analyses' products (`b_d²`, `k·b_d/T`, …) stay finite.
    pub const MAX_PARAMETER: f64 = 1e6;

    /// Smallest mass (kg) and damping (N·s/m) [`Self::new`] takes: six orders of
    /// magnitude below any haptic device. Below it the analyses' scales (`b_d/T`, `b_d/m_d`)
    /// leave the range where they mean anything: a subnormal damping made C4's ladder
    /// search run without end.
    pub const MIN_PARAMETER: f64 = 1e-6;

    /// Largest force of a recorded log (identification, replay), N, in size: the
    /// largest friction [`Self::new`] takes. Beyond it a log is in other units or
    /// corrupt, and sums over it overflow.
    pub const MAX_RECORDED_FORCE_N: f64 = Self::MAX_PARAMETER;

    /// Largest position of a recorded log, m, in size: a thousand times any haptic
    /// workspace (a log in millimetres still passes), small enough that differences and
    /// sums over it stay finite.
    pub const MAX_RECORDED_POSITION_M: f64 = 1e3;

    /// True for a position a device can read: at most [`Self::MAX_RECORDED_POSITION_M`]
    /// in size (NaN is not): the bound of a controller's reading, a loop's and a wall's.
    #[inline]
    pub fn is_recordable_position(position_m: f64) -> bool {
        position_m.abs() <= Self::MAX_RECORDED_POSITION_M
    }

    /// The Omega.7 preset ([`Self::OMEGA7`]).
    pub const fn omega7() -> Self {
        Self::OMEGA7
    }

    /// The built-in presets by name, as every front-end spells them (`--device omega7`).
    pub const PRESETS: [(&'static str, DeviceParams); 1] = [("omega7", Self::OMEGA7)];

    /// The preset called `name` (see [`Self::PRESETS`]).
    pub fn preset(name: &str) -> Option<Self> {
        Self::PRESETS.iter().find(|(n, _)| *n == name).map(|&(_, d)| d)
    }

    /// Device mass `m_d`, kg.
    pub const fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Viscous damping `b_d`, N·s/m.
    pub const fn damping_ns_per_m(&self) -> f64 {
        self.damping_ns_per_m
    }

    /// Coulomb friction `f_c`, N.
    pub const fn coulomb_n(&self) -> f64 {
        self.coulomb_n
    }
}

/// Sampling period `T` of the force loop, in seconds.
///
/// Valid periods are finite, > 0 and < 2 s: condition I, `(1 − T/2)k + b_d > 0`,
/// only holds for every k when `T < 2 s` (paper section IV-A).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct SamplingPeriod(f64);

impl SamplingPeriod {
    /// The paper's period, 2 ms (500 Hz).
    pub const PAPER: SamplingPeriod = SamplingPeriod(0.002);

    /// Shortest period, s: a 1 MHz loop, a hundred times the fastest haptic loops. Below
    /// it the analyses' coefficients (`2/T`, `b_d/T`, `e^{−aT}` against 1) leave the
    /// range where they mean anything: at `T = 1e-300 s` α printed 300 digits and the
    /// Z-width failed on an infinite coefficient.
    pub const MIN_SECONDS: f64 = 1e-6;

    /// Validated period: finite, [`Self::MIN_SECONDS`] `≤ T < 2 s`.
    pub fn new(period_s: f64) -> Result<Self, ParamError> {
        if (Self::MIN_SECONDS..2.0).contains(&period_s) {
            Ok(Self(period_s))
        } else {
            Err(ParamError::new(
                "period_s",
                period_s,
                "a finite period with 1e-6 <= T < 2 s (a loop from 1 MHz to 0.5 Hz)",
            ))
        }
    }

    /// From a rate in Hz (`T = 1/rate`).
    pub fn from_rate_hz(rate_hz: f64) -> Result<Self, ParamError> {
        // Named as the rate the caller gave (a rate of 1e300 Hz was "period_s = 1e-300").
        let rate = positive("rate_hz", rate_hz)?;
        Self::new(1.0 / rate).map_err(|_| {
            ParamError::new(
                "rate_hz",
                rate_hz,
                "a rate with a period 1e-6 <= T < 2 s (above 0.5 Hz, at most 1 MHz)",
            )
        })
    }

    /// The period in seconds.
    pub const fn seconds(self) -> f64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_each_bad_field_by_name() {
        assert_eq!(DeviceParams::new(0.0, 1.0, 0.0).unwrap_err().field, "mass_kg");
        assert_eq!(DeviceParams::new(f64::NAN, 1.0, 0.0).unwrap_err().field, "mass_kg");
        assert_eq!(DeviceParams::new(1.0, -1.0, 0.0).unwrap_err().field, "damping_ns_per_m");
        assert_eq!(
            DeviceParams::new(1.0, f64::INFINITY, 0.0).unwrap_err().field,
            "damping_ns_per_m"
        );
        assert_eq!(DeviceParams::new(1.0, 1.0, -0.1).unwrap_err().field, "coulomb_n");
        assert!(DeviceParams::new(1.0, 1.0, 0.0).is_ok());
        // Beyond 1e6 the analyses overflow (a 1e308 N·s/m damping made 2b_d/T infinite).
        let big = DeviceParams::MAX_PARAMETER;
        assert!(DeviceParams::new(big, big, big).is_ok());
        let above = f64::from_bits(big.to_bits() + 1);
        assert_eq!(DeviceParams::new(above, 1.0, 0.0).unwrap_err().field, "mass_kg");
        assert_eq!(
            DeviceParams::new(1.0, 1e308, 0.0).unwrap_err().field,
            "damping_ns_per_m"
        );
        assert_eq!(DeviceParams::new(1.0, 1.0, above).unwrap_err().field, "coulomb_n");
        // Below 1e-6 the scales vanish (a subnormal damping made C4's ladder run without end).
        let small = DeviceParams::MIN_PARAMETER;
        assert!(DeviceParams::new(small, small, 0.0).is_ok());
        let below = f64::from_bits(small.to_bits() - 1);
        assert_eq!(DeviceParams::new(below, 1.0, 0.0).unwrap_err().field, "mass_kg");
        let e = DeviceParams::new(1.0, 5e-324, 0.0).unwrap_err();
        assert_eq!(
            (e.field, e.expected),
            ("damping_ns_per_m", "a damping from 1e-6 to 1e6 N·s/m")
        );
    }

    #[test]
    fn period_range() {
        for bad in [0.0, -0.001, 2.0, 3.0, f64::NAN, f64::INFINITY, 5e-324, 1e-300, 9.99e-7] {
            assert_eq!(SamplingPeriod::new(bad).unwrap_err().field, "period_s", "{bad}");
        }
        assert_eq!(SamplingPeriod::new(1e-6).unwrap().seconds(), 1e-6);
        assert_eq!(SamplingPeriod::from_rate_hz(500.0).unwrap().seconds(), 0.002);
        assert!(SamplingPeriod::from_rate_hz(0.0).is_err());
        for r in [1e300, 5e-324, 0.4, 2e6] {
            assert_eq!(SamplingPeriod::from_rate_hz(r).unwrap_err().field, "rate_hz", "{r}");
        }
    }
}
