//! The sampled-loop certificate as a report: its static limit beside the exact
//! Z-width of the same loop, and its one-sample rate range at chosen stiffnesses
//! (`haptic_iss_core::sampled` has the loop, the proof and the tests it rests on;
//! docs/CERTIFICATE.md the derivation).

use crate::error::AnalysisError;
use crate::zwidth::{max_stable_stiffness_n_per_m, ZwidthLoop};
use haptic_iss_core::sampled::{SampledLoop, TransitionOptions};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
use serde::Serialize;

/// Fractions of the static limit at which [`sampled_certificate`] reports the rate
/// range when no stiffness is given.
pub const DEFAULT_FRACTIONS_OF_STATIC_LIMIT: [f64; 7] = [0.05, 0.25, 0.5, 0.75, 0.9, 0.95, 0.99];

/// The certified one-sample range at one stiffness, as rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledRatePoint {
    /// `k`, N/m.
    pub stiffness_n_per_m: f64,
    /// `(k_up − k)/T`, N/(m·s): the fastest certified increase; `None` where `k` itself
    /// is not certified (k ≤ 0 or beyond the static limit).
    pub max_rate_n_per_m_s: Option<f64>,
    /// `(k_down − k)/T`, N/(m·s), ≤ 0: the fastest certified decrease; `None` as above.
    pub min_rate_n_per_m_s: Option<f64>,
}

/// The sampled-loop certificate of one loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledCertificateReport {
    /// Version of this record (docs/SCHEMAS.md).
    pub schema_version: u32,
    /// Always `"sampled"`.
    pub certificate: &'static str,
    /// Samples of computation delay in the loop.
    pub delay_samples: usize,
    /// The normalisation of the Lyapunov family (`energy`, `energy-per-stiffness`).
    pub normalization: &'static str,
    /// The decrease `μ` per sample in the transition test.
    pub decrease: f64,
    /// Largest frozen stiffness certified, N/m; `None` when every stiffness to 10⁸ N/m is.
    pub static_limit_n_per_m: Option<f64>,
    /// The exact Z-width of the same loop (spectral radius of its transfer-function
    /// realisation, `crate::zwidth`), N/m; `None` when stable to 10⁸ N/m.
    pub zwidth_n_per_m: Option<f64>,
    /// The rate range at each requested stiffness.
    pub rate_boundary: Vec<SampledRatePoint>,
}

/// The sampled-loop certificate of `device` at `period` with an optional compensator
/// and `delay_samples` of computation delay, its rate range at `stiffnesses_n_per_m`
/// (empty: [`DEFAULT_FRACTIONS_OF_STATIC_LIMIT`] of the static limit).
pub fn sampled_certificate(
    device: DeviceParams,
    period: SamplingPeriod,
    compensator: Option<Compensator>,
    delay_samples: usize,
    options: TransitionOptions,
    stiffnesses_n_per_m: &[f64],
) -> Result<SampledCertificateReport, AnalysisError> {
    if !options.is_valid() {
        return Err(AnalysisError::InvalidValue {
            name: "decrease",
            value: options.decrease,
            expected: "a decrease μ in (0, 1)",
        });
    }
    crate::limits::check_stiffnesses(stiffnesses_n_per_m)?;
    let lp = SampledLoop::new(device, period, compensator, delay_samples)?;
    let static_limit = lp.static_limit_n_per_m();
    let zloop = match compensator {
        Some(c) => ZwidthLoop::Compensated(c),
        None => ZwidthLoop::PassThrough,
    };
    let zwidth = max_stable_stiffness_n_per_m(&device, period, &zloop, 0.0, delay_samples)?;
    let ks: Vec<f64> = if stiffnesses_n_per_m.is_empty() {
        let top = static_limit.unwrap_or(1e8);
        DEFAULT_FRACTIONS_OF_STATIC_LIMIT.iter().map(|f| f * top).collect()
    } else {
        stiffnesses_n_per_m.to_vec()
    };
    let t = period.seconds();
    let rate_boundary = ks
        .iter()
        .map(|&k| {
            let bounds = lp.rate_bounds_below(k, options, static_limit.unwrap_or(1e8));
            SampledRatePoint {
                stiffness_n_per_m: k,
                max_rate_n_per_m_s: bounds.map(|(_, up)| (up - k) / t),
                min_rate_n_per_m_s: bounds.map(|(down, _)| (down - k) / t),
            }
        })
        .collect();
    Ok(SampledCertificateReport {
        schema_version: crate::json::SCHEMA_VERSION,
        certificate: "sampled",
        delay_samples,
        normalization: options.normalization.as_str(),
        decrease: options.decrease,
        static_limit_n_per_m: static_limit,
        zwidth_n_per_m: zwidth,
        rate_boundary,
    })
}
