//! The ISS certificates of one device side by side (the `reproduce` report's section
//! "ISS certificates", docs/CERTIFICATE.md): the paper's, the weighted one at C3's `λ`
//! and as the envelope over `λ`, and the exact Z-width, without and with compensator.

use crate::compensator::hold_taylor;
use crate::json::SCHEMA_VERSION;
use crate::limits::optional_limit;
use crate::tf::DiscreteTf;
use crate::zwidth::{max_stable_stiffness_n_per_m, ZwidthLoop};
use haptic_iss_core::controllers::{c3_lambda_per_s, C3_STATIC_FRACTION};
use haptic_iss_core::weighted::{resonant_static_limit, WeightedCertificate, WeightedEnvelope};
use haptic_iss_core::{Compensator, DeviceParams, IssModel, RateBoundaryForm, SamplingPeriod};
use serde::Serialize;

/// Stiffnesses of the rate rows, N/m.
pub const RATE_STIFFNESSES_N_PER_M: [f64; 4] = [100.0, 200.0, 300.0, 400.0];

/// The rate boundaries at one stiffness, N/(m·s) (`null`: none certified).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RateRow {
    /// `k`, N/m.
    pub stiffness_n_per_m: f64,
    /// The paper's `g(k)` (eq 24, exact form).
    pub paper_n_per_m_s: Option<f64>,
    /// The weighted certificate's at C3's `λ`.
    pub weighted_c3_n_per_m_s: Option<f64>,
    /// The envelope's (supremum over `λ`).
    pub envelope_n_per_m_s: Option<f64>,
    /// The `λ` where the envelope's rate is reached, 1/s.
    pub envelope_lambda_per_s: Option<f64>,
}

/// One compensator's row: the first-order model against the resonance and the exact bound.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompensatorRow {
    /// `none`, `exact FOH inverse`, `paper's rounded`.
    pub compensator: &'static str,
    /// `H'(0)/T`.
    pub hprime_over_t: f64,
    /// `H''(0)/T²` (eq 33, exactly: [`hold_taylor`]).
    pub hsecond_over_t2: f64,
    /// The first-order weighted static limit `b_d/|H'(0)|`, N/m; `"unbounded"` for `H'(0) ≥ 0`.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub first_order_static_limit_n_per_m: Option<f64>,
    /// The resonant-damping estimate `b_d + k·Im H(jω)/ω`, N/m.
    pub resonant_estimate_n_per_m: Option<f64>,
    /// The exact Z-width, N/m (`null`: stable to 10⁸ N/m).
    pub zwidth_n_per_m: Option<f64>,
}

/// The comparison record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertificateComparison {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// C3's `λ = (1 − ρ)b_d/m_d`, 1/s.
    pub c3_lambda_per_s: f64,
    /// C3's `ρ`.
    pub c3_static_fraction: f64,
    /// α (eq 25), N/m: `null` when no stiffness is certified, `"unbounded"` when none is
    /// too stiff.
    #[serde(serialize_with = "crate::limits::optional_limit::serialize")]
    pub paper_alpha_n_per_m: Option<f64>,
    /// The weighted static limit at C3's `λ`, N/m.
    pub weighted_c3_static_limit_n_per_m: Option<f64>,
    /// The envelope's static limit (the supremum `2b_d/T`), N/m.
    pub envelope_static_limit_n_per_m: Option<f64>,
    /// The exact Z-width without compensator, N/m.
    pub zwidth_n_per_m: Option<f64>,
    /// Rate rows at [`RATE_STIFFNESSES_N_PER_M`].
    pub rates: Vec<RateRow>,
    /// No compensator, the exact FOH inverse, the paper's rounded one.
    pub compensators: Vec<CompensatorRow>,
}

/// The comparison for `device` at `period`.
pub fn certificate_comparison(device: DeviceParams, period: SamplingPeriod) -> CertificateComparison {
    let t = period.seconds();
    let lambda = c3_lambda_per_s(device);
    let paper = IssModel::uncompensated(device, period);
    let env = WeightedEnvelope::uncompensated(device, period);
    let c3 = WeightedCertificate::uncompensated(device, period, lambda).ok();
    let zw = |l: &ZwidthLoop| max_stable_stiffness_n_per_m(&device, period, l, 0.0, 0).ok().flatten();
    let exact = zw(&ZwidthLoop::PassThrough);
    let rates = RATE_STIFFNESSES_N_PER_M
        .iter()
        .map(|&k| {
            let e = env.rate_boundary(k);
            RateRow {
                stiffness_n_per_m: k,
                paper_n_per_m_s: paper.rate_boundary(k, RateBoundaryForm::Exact),
                weighted_c3_n_per_m_s: c3.and_then(|c| c.rate_boundary(k)),
                envelope_n_per_m_s: e.map(|e| e.rate_n_per_m_s),
                envelope_lambda_per_s: e.map(|e| e.lambda_per_s),
            }
        })
        .collect();
    let compensators = [
        ("none", None),
        ("exact FOH inverse", Some(Compensator::exact_foh_inverse())),
        ("paper's rounded", Some(Compensator::paper_rounded())),
    ]
    .into_iter()
    .map(|(name, c)| {
        let h = c.map_or(-0.5 * t, |c| c.hprime_s(t));
        let tf = c.and_then(|c| DiscreteTf::from_core_compensator(&c, t).ok());
        let hsecond = hold_taylor(tf.as_ref(), t).map_or(f64::NAN, |h| h.hsecond_s2);
        CompensatorRow {
            compensator: name,
            hprime_over_t: h / t,
            hsecond_over_t2: hsecond / (t * t),
            first_order_static_limit_n_per_m: WeightedEnvelope::new(device, period, h)
                .ok()
                .map(|e| e.static_limit_sup().unwrap_or(f64::INFINITY)),
            resonant_estimate_n_per_m: resonant_static_limit(device, period, c.as_ref()),
            zwidth_n_per_m: match c {
                Some(c) => zw(&ZwidthLoop::Compensated(c)),
                None => exact,
            },
        }
    })
    .collect();
    CertificateComparison {
        schema_version: SCHEMA_VERSION,
        c3_lambda_per_s: lambda,
        c3_static_fraction: C3_STATIC_FRACTION,
        paper_alpha_n_per_m: paper.alpha_n_per_m(),
        weighted_c3_static_limit_n_per_m: c3.and_then(|c| c.static_limit()),
        envelope_static_limit_n_per_m: env.static_limit_sup(),
        zwidth_n_per_m: exact,
        rates,
        compensators,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omega7_by_hand() {
        let c = certificate_comparison(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        // Envelope: 2b_d/T = 739 N/m; exact Z-width 2b/T(1 + δ/6 + …) ≈ 739.64 N/m.
        assert!((c.envelope_static_limit_n_per_m.unwrap() - 739.0).abs() < 1e-9);
        assert!((c.zwidth_n_per_m.unwrap() - 739.64).abs() < 0.01);
        // No compensator: (1 − e^{−u})/u = 1 − u/2 + u²/6 ⇒ H''(0) = T²/3.
        assert!((c.compensators[0].hsecond_over_t2 - 1.0 / 3.0).abs() < 1e-9);
        // Exact FOH inverse: H''/T² = 1/3 − (1 + E)/(2(1 − E)), E = e^{−2}.
        let e = (-2.0f64).exp();
        assert!((c.compensators[1].hsecond_over_t2 - (1.0 / 3.0 - (1.0 + e) / (2.0 * (1.0 - e)))).abs() < 1e-9);
        assert_eq!(c.compensators[1].first_order_static_limit_n_per_m, Some(f64::INFINITY));
    }
}
