//! Controller C3: C1's structure (eqs 26–30) on the weighted certificate
//! (`crate::weighted`, docs/CERTIFICATE.md), optionally with C2's compensator.
//!
//! 1. `k_dis(n) = F_e(n)/x_h(n)` (eq 1).
//! 2. `max k(n) = min{k(n−1) + r_λ(k(n−1))·T, k_cap}` with the weighted rate boundary
//!    `r_λ(k)`, the upper root of condition (c′) (`WeightedCertificate::rate_boundary`,
//!    ≈ `2λk/(1 − λH'(0))`), in place of `g`.
//! 3. `k_c(n) = min{k_dis(n), max k(n)}`, clamped at ≥ 0 (eq 30); `F_c = k_c·x_h`,
//!    through `C(z)` (eq 32) when compensated.
//!
//! **Choice of λ.** The static limit of the certificate is `(b_d − m_dλ)/|H'(0)|`
//! and its rate boundary grows with λ, so one weight trades one for the other.
//! C3 keeps a fraction [`C3_STATIC_FRACTION`] ρ of the envelope's static limit
//! `b_d/|H'(0)|` (2b_d/T without compensator) and takes the largest λ that does:
//! `m_dλ = (1 − ρ)b_d`, i.e. `λ = (1 − ρ)b_d/m_d` (0.130 s⁻¹ for the Omega.7, so
//! `k_cap` = 702 N/m at 2 ms, against C1's α = 452.8 N/m). The same λ is used with
//! the compensator.
//!
//! **Cap.** `k_cap = min{weighted static limit at λ, ρ·resonant_static_limit}`: the
//! second term matters with a compensator, where the first-order model (`H'(0) = 0`
//! for the exact FOH inverse) certifies every stiffness although the sampled loop
//! goes unstable at 21.9 kN/m (docs/CERTIFICATE.md §5). It is an estimate, not a
//! certificate; without compensator it is 739.6 N/m and does not bind.

use crate::compensator::Compensator;
use crate::controllers::iss_limiter::delayed_hprime_s;
use crate::controllers::{IssController, IssControllerConfig};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::ParamError;
use crate::sampled::SampledLoop;
use crate::weighted::{resonant_static_limit, WeightedCertificate};

/// Fraction ρ of the envelope's static limit that C3 keeps (see the module docs).
pub const C3_STATIC_FRACTION: f64 = 0.95;

/// C3's weight `λ = (1 − ρ)·b_d/m_d`, 1/s (module docs).
pub fn c3_lambda_per_s(device: DeviceParams) -> f64 {
    (1.0 - C3_STATIC_FRACTION) * device.damping_ns_per_m() / device.mass_kg()
}

impl IssControllerConfig {
    /// C3 without compensator (`H'(0) = −T/2`), λ by [`c3_lambda_per_s`].
    pub fn c3(device: DeviceParams, period: SamplingPeriod) -> Result<Self, ParamError> {
        Self::c3_with_lambda(device, period, None, c3_lambda_per_s(device))
    }

    /// C3 with a compensator in the force path (`H'(0)` from the compensator, as C2),
    /// named `c3-foh` (`ControllerKind::C3Compensated`).
    pub fn c3_compensated(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Compensator,
    ) -> Result<Self, ParamError> {
        Self::c3_with_lambda(device, period, Some(compensator), c3_lambda_per_s(device))
    }

    /// C3 with an explicit weight `λ` (1/s, finite and > 0); named `c3`, or `c3-foh`
    /// with a compensator.
    pub fn c3_with_lambda(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Option<Compensator>,
        lambda_per_s: f64,
    ) -> Result<Self, ParamError> {
        Self::c3_delayed(device, period, compensator, lambda_per_s, 0)
    }

    /// C3 for a loop with `delay_samples` samples of computation delay: the weighted
    /// certificate on `H'(0) − D·T`, and, for `D > 0`, ρ times the exact static limit of
    /// the delayed sampled loop (`crate::sampled`) in place of the resonant estimate,
    /// which does not model delay.
    pub fn c3_delayed(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Option<Compensator>,
        lambda_per_s: f64,
        delay_samples: usize,
    ) -> Result<Self, ParamError> {
        let hprime_s = delayed_hprime_s(compensator.as_ref(), period, delay_samples)?;
        let certificate = WeightedCertificate::new(device, period, hprime_s, lambda_per_s)?;
        let resonant = if delay_samples == 0 {
            resonant_static_limit(device, period, compensator.as_ref())
        } else {
            SampledLoop::new(device, period, compensator, delay_samples)?.static_limit_n_per_m()
        }
        .map(|k| C3_STATIC_FRACTION * k);
        let cap = match (certificate.static_limit(), resonant) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        // No certified stiffness at all (λ ≥ b_d/m_d with H'(0) ≤ 0): cap at zero.
        let cap = if certificate.static_interval().is_empty() {
            Some(0.0)
        } else {
            cap
        };
        let name = if compensator.is_some() { "c3-foh" } else { "c3" };
        Ok(IssControllerConfig::custom_weighted(
            name,
            certificate,
            cap,
            compensator,
        ))
    }
}

impl IssController {
    /// C3 without compensator (see the module docs).
    pub fn c3(device: DeviceParams, period: SamplingPeriod) -> Result<Self, ParamError> {
        Ok(Self::new(IssControllerConfig::c3(device, period)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{ActiveLimit, Controller, Sample};
    use approx::assert_relative_eq;

    #[test]
    fn omega7_lambda_and_cap_by_hand() {
        let cfg = IssControllerConfig::c3(DeviceParams::OMEGA7, SamplingPeriod::PAPER).unwrap();
        // λ = 0.05·0.739/0.285 = 0.129649 s⁻¹; cap = 0.95·2·0.739/0.002 = 702.05 N/m.
        assert_relative_eq!(
            cfg.weighted().unwrap().lambda_per_s(),
            0.05 * 0.739 / 0.285,
            max_relative = 1e-12
        );
        assert_relative_eq!(cfg.static_cap_n_per_m.unwrap(), 702.05, max_relative = 1e-12);
    }

    #[test]
    fn renders_above_alpha_but_not_above_cap() {
        let mut c = IssController::c3(DeviceParams::OMEGA7, SamplingPeriod::PAPER).unwrap();
        // k_dis = 600 N/m (> α = 452.8, < 702): after contact onset C3 renders it unchanged.
        c.step(&Sample::new(0.01, 6.0));
        let f = c.step(&Sample::new(0.01, 6.0));
        assert_relative_eq!(f, 6.0, max_relative = 1e-12);
        // k_dis = 1000 N/m: bounded by the cap.
        for _ in 0..3 {
            c.step(&Sample::new(0.01, 10.0));
        }
        assert_relative_eq!(c.diagnostics().rendered_stiffness_n_per_m, 702.05, max_relative = 1e-12);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::NoBoundary);
    }

    #[test]
    fn rate_limit_is_the_weighted_boundary() {
        let mut c = IssController::c3(DeviceParams::OMEGA7, SamplingPeriod::PAPER).unwrap();
        // k_dis = 200, then 400 > 200 + r(200)·T with r(200) the upper root of (c′) at
        // λ = 0.05·0.739/0.285: 51.8502493127425 N/(m·s) (mpmath, 30 digits; the
        // first-order 2λk/(1 + λT/2) = 51.8529).
        c.step(&Sample::new(0.01, 2.0));
        c.step(&Sample::new(0.01, 4.0));
        let want = 200.0 + 51.850_249_312_742_47 * 0.002;
        assert_relative_eq!(c.diagnostics().rendered_stiffness_n_per_m, want, max_relative = 1e-12);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::Rate);
    }

    #[test]
    fn compensated_cap_comes_from_the_resonant_estimate() {
        let cfg = IssControllerConfig::c3_compensated(
            DeviceParams::OMEGA7,
            SamplingPeriod::PAPER,
            Compensator::exact_foh_inverse(),
        )
        .unwrap();
        // H'(0) = 0: no first-order static limit; the cap is 0.95 × ≈21.85 kN/m.
        let cap = cfg.static_cap_n_per_m.unwrap();
        assert!(cap > 0.95 * 21.7e3 && cap < 0.95 * 21.9e3, "cap {cap}");
    }
}
