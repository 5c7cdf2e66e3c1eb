//! `limits`: the stiffness limits and the rate boundary of one loop under one ISS
//! certificate, as one typed request and one serde record (docs/SCHEMAS.md, `limits`).
//!
//! * `paper`: the paper's `V = ½m_d(x₂+x₁)² + ½(k+b_eff)x₁²`, conditions I–IV of
//!   Table 1: α (eq 25), the condition-II limit (eq 22), the rate boundary `g`/`h`
//!   (eqs 24/37, corrected per docs/ERRATA.md items 1–2);
//! * `weighted`: `V = ½m_d(x₂+λx₁)² + ½Px₁²` (docs/CERTIFICATE.md) at one weight `λ`,
//!   or the envelope (supremum) over all weights;
//! * `sampled`: the sampled loop itself ([`crate::sampled`]).
//!
//! Computation delay is a loop parameter of every certificate: `D` samples add `−D·T`
//! to `H'(0)` (`haptic_iss_core::registry::CompensatorKind::hprime_s`), which the paper's
//! and the weighted certificates see through their first-order model `H ≈ 1 + H'(0)s`.

use crate::error::AnalysisError;
use crate::json::SCHEMA_VERSION;
use crate::sampled::sampled_certificate;
use haptic_iss_core::iss::virtual_coupling_limit;
use haptic_iss_core::registry::CompensatorKind;
use haptic_iss_core::sampled::{Normalization, TransitionOptions, MAX_CERTIFIED_DELAY_SAMPLES};
use haptic_iss_core::weighted::{WeightedCertificate, WeightedEnvelope};
use haptic_iss_core::{Compensator, DeviceParams, IssModel, RateBoundaryForm, SamplingPeriod};
use serde::Serialize;

/// Default stiffnesses of the rate-boundary table, N/m (the paper's Table 1 range, Fig 12).
pub const DEFAULT_STIFFNESSES_N_PER_M: [f64; 5] = [0.0, 100.0, 200.0, 300.0, 400.0];

/// Which ISS certificate to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Certificate {
    /// The paper's, conditions I–IV (Table 1).
    #[default]
    Paper,
    /// The weighted one of docs/CERTIFICATE.md.
    Weighted,
    /// The sampled loop's own (exact ZOH, compensator, delay).
    Sampled,
}

impl Certificate {
    /// Every certificate.
    pub const ALL: [Certificate; 3] = [Certificate::Paper, Certificate::Weighted, Certificate::Sampled];

    /// The name on command lines and in JSON.
    pub const fn as_str(self) -> &'static str {
        match self {
            Certificate::Paper => "paper",
            Certificate::Weighted => "weighted",
            Certificate::Sampled => "sampled",
        }
    }

    /// Parses a name (ASCII case ignored).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|c| c.as_str().eq_ignore_ascii_case(name))
    }
}

/// The compensator of a loop: a registered kind, or user coefficients (`"custom"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopCompensator {
    /// `none`, `foh` or `foh-rounded`.
    Kind(CompensatorKind),
    /// `C(z) = (z − z₀)/(c₁z + c₀)` with user coefficients.
    Custom(Compensator),
}

impl Default for LoopCompensator {
    fn default() -> Self {
        LoopCompensator::Kind(CompensatorKind::None)
    }
}

impl LoopCompensator {
    /// The name in JSON: the kind's, or `"custom"`.
    pub const fn name(&self) -> &'static str {
        match self {
            LoopCompensator::Kind(k) => k.as_str(),
            LoopCompensator::Custom(_) => "custom",
        }
    }

    /// The compensator, `None` without one.
    pub fn compensator(&self) -> Option<Compensator> {
        match self {
            LoopCompensator::Kind(k) => k.compensator(),
            LoopCompensator::Custom(c) => Some(*c),
        }
    }

    /// `H'(0)` of hold, compensator and `delay_samples` of delay, s.
    pub fn hprime_s(&self, period: SamplingPeriod, delay_samples: usize) -> f64 {
        match self {
            LoopCompensator::Kind(k) => k.hprime_s(period.seconds(), delay_samples),
            LoopCompensator::Custom(c) => c.hprime_s(period.seconds()) - delay_samples as f64 * period.seconds(),
        }
    }
}

/// What `limits` evaluates.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsRequest {
    /// The device.
    pub device: DeviceParams,
    /// The sampling period.
    pub period: SamplingPeriod,
    /// The compensator in the force path.
    pub compensator: LoopCompensator,
    /// Samples of computation delay, 0 to [`MAX_CERTIFIED_DELAY_SAMPLES`].
    pub delay_samples: usize,
    /// The certificate.
    pub certificate: Certificate,
    /// Weight `λ` of the weighted certificate, 1/s; `None`: the envelope over `λ`.
    pub lambda_per_s: Option<f64>,
    /// Stiffnesses of the rate-boundary table, N/m (≥ 0); empty: the default table
    /// ([`DEFAULT_STIFFNESSES_N_PER_M`], or fractions of the static limit for `sampled`).
    pub stiffnesses_n_per_m: Vec<f64>,
    /// Form of the paper's rate boundary (other certificates: `Exact` only).
    pub boundary: RateBoundaryForm,
    /// Normalisation of the sampled certificate's Lyapunov family.
    pub normalization: Normalization,
}

impl Default for LimitsRequest {
    /// The Omega.7 at 2 ms, no compensator, no delay, the paper's certificate.
    fn default() -> Self {
        Self {
            device: DeviceParams::OMEGA7,
            period: SamplingPeriod::PAPER,
            compensator: LoopCompensator::default(),
            delay_samples: 0,
            certificate: Certificate::Paper,
            lambda_per_s: None,
            stiffnesses_n_per_m: Vec::new(),
            boundary: RateBoundaryForm::Exact,
            normalization: Normalization::default(),
        }
    }
}

/// `{"mass_kg", "damping_ns_per_m", "coulomb_n"}` of a record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeviceRecord {
    /// `m_d`, kg.
    pub mass_kg: f64,
    /// `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// `f_c`, N.
    pub coulomb_n: f64,
}

impl From<DeviceParams> for DeviceRecord {
    fn from(d: DeviceParams) -> Self {
        Self {
            mass_kg: d.mass_kg(),
            damping_ns_per_m: d.damping_ns_per_m(),
            coulomb_n: d.coulomb_n(),
        }
    }
}

/// `serde(serialize_with)` for an `Option<f64>` limit: `None` is `null` (does not exist
/// or does not apply), `Some(+∞)` is `"unbounded"`, a finite value a number.
pub mod optional_limit {
    use crate::json::Limit;
    use serde::{Serialize, Serializer};

    /// Writes `None` as `null`, `Some(∞)` as `"unbounded"`.
    pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        x.map(Limit::from_f64).serialize(s)
    }
}

/// One point of the rate boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatePoint {
    /// `k`, N/m.
    pub stiffness_n_per_m: f64,
    /// The largest certified `k̇` at `k`, N/(m·s); `null` where none is certified,
    /// `"unbounded"` where no rate is too fast.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub max_rate_n_per_m_s: Option<f64>,
}

/// The record of the paper's and the weighted certificates (`limits --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IssLimits {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The device.
    pub device: DeviceRecord,
    /// `T`, s.
    pub period_s: f64,
    /// `none`, `foh`, `foh-rounded` or `custom`.
    pub compensator: &'static str,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// `paper` or `weighted`.
    pub certificate: Certificate,
    /// The weighted certificate's `λ`, 1/s; `null` for the paper's and for the envelope.
    pub lambda_per_s: Option<f64>,
    /// `H'(0)` of hold, compensator and delay, s.
    pub hprime_s: f64,
    /// Paper: α (eq 25), N/m. `null` for the weighted certificate, or when no
    /// stiffness is certified; `"unbounded"` when none is too stiff.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub alpha_n_per_m: Option<f64>,
    /// Paper: the condition-II limit (eq 22), N/m; `null` for the weighted certificate.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub condition2_limit_n_per_m: Option<f64>,
    /// Weighted: the largest certified constant stiffness, N/m (the envelope: its
    /// supremum `b_d/|H'(0)|`); `null` for the paper's.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub static_limit_n_per_m: Option<f64>,
    /// Weighted: the limit of condition (b) `H'(0)k + b_d − m_dλ > 0` alone, N/m
    /// (the envelope: as the static limit); `null` for the paper's.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub condition_b_limit_n_per_m: Option<f64>,
    /// Virtual coupling's passivity bound `2b_d/T` (eq 43), N/m.
    pub vc_limit_n_per_m: f64,
    /// The rate boundary at each requested stiffness.
    pub rate_boundary: Vec<RatePoint>,
}

/// One point of the sampled certificate's rate range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledRate {
    /// `k`, N/m.
    pub stiffness_n_per_m: f64,
    /// The fastest certified increase, N/(m·s); `null` where `k` is not certified.
    pub max_rate_n_per_m_s: Option<f64>,
    /// The fastest certified decrease, N/(m·s) (≤ 0); `null` where `k` is not certified.
    pub min_rate_n_per_m_s: Option<f64>,
}

/// The record of the sampled certificate (`limits --certificate sampled --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledLimits {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The device.
    pub device: DeviceRecord,
    /// `T`, s.
    pub period_s: f64,
    /// `none`, `foh`, `foh-rounded` or `custom`.
    pub compensator: &'static str,
    /// Always `sampled`.
    pub certificate: Certificate,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// `energy` or `energy-per-stiffness`.
    pub normalization: &'static str,
    /// The decrease `μ` per sample of the transition test.
    pub decrease: f64,
    /// Largest certified frozen stiffness, N/m; `"unbounded"` when every stiffness to
    /// 10⁸ N/m is.
    #[serde(with = "crate::json::unbounded")]
    pub static_limit_n_per_m: f64,
    /// The exact Z-width of the same loop, N/m; `"unbounded"` when stable to 10⁸ N/m.
    #[serde(with = "crate::json::unbounded")]
    pub zwidth_n_per_m: f64,
    /// The one-sample rate range at each stiffness.
    pub rate_boundary: Vec<SampledRate>,
}

/// The record of `limits`: [`IssLimits`] or [`SampledLimits`] by certificate.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LimitsRecord {
    /// `paper` or `weighted`.
    Iss(IssLimits),
    /// `sampled`.
    Sampled(SampledLimits),
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> AnalysisError {
    AnalysisError::InvalidValue { name, value, expected }
}

/// `Err` naming `stiffness_n_per_m` for the first stiffness outside a wall's range,
/// `0 <= k <= MAX_WALL_STIFFNESS_N_PER_M`, at which a rate boundary or a condition is to
/// be evaluated (a wall no simulator or device renders is not; `1e300` printed 300
/// digits). The one check of the limits, the sampled certificate, Python and C.
pub fn check_stiffnesses<'a>(stiffnesses_n_per_m: impl IntoIterator<Item = &'a f64>) -> Result<(), AnalysisError> {
    let max = haptic_iss_core::environment::MAX_WALL_STIFFNESS_N_PER_M;
    match stiffnesses_n_per_m.into_iter().find(|k| !(0.0..=max).contains(*k)) {
        Some(&k) => Err(invalid("stiffness_n_per_m", k, "a stiffness from 0 to 1e9 N/m")),
        None => Ok(()),
    }
}

/// Checks the request's combinations and values (names are the request's fields).
pub fn check(req: &LimitsRequest) -> Result<(), AnalysisError> {
    if req.delay_samples > MAX_CERTIFIED_DELAY_SAMPLES {
        return Err(invalid(
            "delay_samples",
            req.delay_samples as f64,
            "at most 4 samples of delay",
        ));
    }
    check_stiffnesses(&req.stiffnesses_n_per_m)?;
    if let Some(l) = req.lambda_per_s {
        if !(l.is_finite() && l > 0.0) {
            return Err(invalid("lambda_per_s", l, "a finite weight > 0 (1/s)"));
        }
        if req.certificate != Certificate::Weighted {
            return Err(invalid(
                "lambda_per_s",
                l,
                "no weight unless the certificate is weighted",
            ));
        }
    }
    if req.certificate != Certificate::Sampled && req.normalization != Normalization::default() {
        return Err(AnalysisError::InvalidModel {
            name: "normalization",
            reason: format!(
                "the normalization {} belongs to the sampled certificate, not to the {} one (it would be ignored)",
                req.normalization.as_str(),
                req.certificate.as_str()
            ),
        });
    }
    if req.certificate != Certificate::Paper && req.boundary != RateBoundaryForm::Exact {
        return Err(AnalysisError::InvalidModel {
            name: "boundary",
            reason: format!(
                "only the exact form exists for the {} certificate (the linearised and printed forms are the paper's)",
                req.certificate.as_str()
            ),
        });
    }
    Ok(())
}

/// Evaluates the request.
pub fn limits(req: &LimitsRequest) -> Result<LimitsRecord, AnalysisError> {
    check(req)?;
    let (device, period) = (req.device, req.period);
    if req.certificate == Certificate::Sampled {
        let options = TransitionOptions {
            normalization: req.normalization,
            ..TransitionOptions::default()
        };
        let r = sampled_certificate(
            device,
            period,
            req.compensator.compensator(),
            req.delay_samples,
            options,
            &req.stiffnesses_n_per_m,
        )?;
        return Ok(LimitsRecord::Sampled(SampledLimits {
            schema_version: SCHEMA_VERSION,
            device: device.into(),
            period_s: period.seconds(),
            compensator: req.compensator.name(),
            certificate: Certificate::Sampled,
            delay_samples: r.delay_samples,
            normalization: r.normalization,
            decrease: r.decrease,
            static_limit_n_per_m: r.static_limit_n_per_m.unwrap_or(f64::INFINITY),
            zwidth_n_per_m: r.zwidth_n_per_m.unwrap_or(f64::INFINITY),
            rate_boundary: r
                .rate_boundary
                .iter()
                .map(|p| SampledRate {
                    stiffness_n_per_m: p.stiffness_n_per_m,
                    max_rate_n_per_m_s: p.max_rate_n_per_m_s,
                    min_rate_n_per_m_s: p.min_rate_n_per_m_s,
                })
                .collect(),
        }));
    }
    let hprime_s = req.compensator.hprime_s(period, req.delay_samples);
    let model = IssModel::new(device, period, hprime_s)?;
    model.check_boundary_form_delayed(req.boundary, req.delay_samples)?;
    let ks: &[f64] = if req.stiffnesses_n_per_m.is_empty() {
        &DEFAULT_STIFFNESSES_N_PER_M
    } else {
        &req.stiffnesses_n_per_m
    };
    let mut out = IssLimits {
        schema_version: SCHEMA_VERSION,
        device: device.into(),
        period_s: period.seconds(),
        compensator: req.compensator.name(),
        delay_samples: req.delay_samples,
        certificate: req.certificate,
        lambda_per_s: req.lambda_per_s,
        hprime_s,
        alpha_n_per_m: None,
        condition2_limit_n_per_m: None,
        static_limit_n_per_m: None,
        condition_b_limit_n_per_m: None,
        vc_limit_n_per_m: virtual_coupling_limit(device, period, 0.0),
        rate_boundary: Vec::with_capacity(ks.len()),
    };
    let rate: Box<dyn Fn(f64) -> Option<f64>> = match (req.certificate, req.lambda_per_s) {
        (Certificate::Weighted, Some(l)) => {
            let cert = WeightedCertificate::new(device, period, hprime_s, l)?;
            out.static_limit_n_per_m = cert.static_interval().upper_limit();
            out.condition_b_limit_n_per_m = cert
                .velocity_margin_limit()
                .or((hprime_s >= 0.0 && device.damping_ns_per_m() > device.mass_kg() * l).then_some(f64::INFINITY));
            Box::new(move |k| cert.rate_boundary(k))
        }
        (Certificate::Weighted, None) => {
            let env = WeightedEnvelope::new(device, period, hprime_s)?;
            let sup = Some(env.static_limit_sup().unwrap_or(f64::INFINITY));
            out.static_limit_n_per_m = sup;
            out.condition_b_limit_n_per_m = sup;
            Box::new(move |k| env.rate_boundary(k).map(|e| e.rate_n_per_m_s))
        }
        _ => {
            out.alpha_n_per_m = model.alpha_n_per_m();
            out.condition2_limit_n_per_m = model.condition2_limit_n_per_m();
            let form = req.boundary;
            Box::new(move |k| model.rate_boundary(k, form))
        }
    };
    out.rate_boundary = ks
        .iter()
        .map(|&k| RatePoint {
            stiffness_n_per_m: k,
            max_rate_n_per_m_s: rate(k).filter(|r| !r.is_nan()),
        })
        .collect();
    Ok(LimitsRecord::Iss(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    fn iss(req: LimitsRequest) -> IssLimits {
        match limits(&req).unwrap() {
            LimitsRecord::Iss(r) => r,
            LimitsRecord::Sampled(_) => unreachable!(),
        }
    }

    fn weighted(device: DeviceParams, period: SamplingPeriod, lambda: Option<f64>) -> IssLimits {
        iss(LimitsRequest {
            device,
            period,
            certificate: Certificate::Weighted,
            lambda_per_s: lambda,
            stiffnesses_n_per_m: vec![100.0, 400.0],
            ..LimitsRequest::default()
        })
    }

    #[test]
    fn weighted_at_one_lambda_by_hand() {
        // λ = 1: static (b − mλ)/(T/2) = 454 N/m; rate at k = 100: upper root of
        // −10⁻⁶k̇² − 2·0.354·1.001·k̇ + 141.6 = 0 (β = 0.354), 199.743903516 (mpmath).
        let r = weighted(DeviceParams::OMEGA7, SamplingPeriod::PAPER, Some(1.0));
        assert!(close(r.static_limit_n_per_m.unwrap(), 454.0, 1e-12));
        assert!(close(
            r.rate_boundary[0].max_rate_n_per_m_s.unwrap(),
            199.743_903_515_987,
            1e-12
        ));
        assert_eq!(r.alpha_n_per_m, None);
        // Another device: m = 0.1, b = 2, T = 1 ms, λ = 5 → 2(2 − 0.5)/0.001 = 3000 N/m.
        let d = DeviceParams::new(0.1, 2.0, 0.0).unwrap();
        let p = SamplingPeriod::new(0.001).unwrap();
        assert!(close(
            weighted(d, p, Some(5.0)).static_limit_n_per_m.unwrap(),
            3000.0,
            1e-12
        ));
        assert!(close(weighted(d, p, None).static_limit_n_per_m.unwrap(), 4000.0, 1e-12));
    }

    #[test]
    fn envelope_by_hand_and_json_keys() {
        let r = weighted(DeviceParams::OMEGA7, SamplingPeriod::PAPER, None);
        assert!(close(r.static_limit_n_per_m.unwrap(), 739.0, 1e-12));
        // Maximum over λ of the upper root of (c′) at k = 100, by mpmath (ternary search):
        // 431.312971944 N/(m·s) at λ* = 2.2017 s⁻¹.
        assert!(close(
            r.rate_boundary[0].max_rate_n_per_m_s.unwrap(),
            431.312_971_944,
            1e-9
        ));
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["schema_version"], SCHEMA_VERSION);
        assert_eq!(v["certificate"], "weighted");
        assert!(v["lambda_per_s"].is_null() && v["alpha_n_per_m"].is_null());
        let foh = iss(LimitsRequest {
            compensator: LoopCompensator::Kind(CompensatorKind::Foh),
            ..LimitsRequest::default()
        });
        let v = serde_json::to_value(&foh).unwrap();
        assert_eq!(v["alpha_n_per_m"], "unbounded");
        assert_eq!(v["compensator"], "foh");
    }

    #[test]
    fn delay_moves_the_paper_limits_by_minus_d_t() {
        // Condition II: k < (b_d − m_d)/|H'(0)| with H'(0) = −T/2 − D·T (eq 22).
        let (m, b, t) = (0.285, 0.739, 0.002);
        for d in 0..=4usize {
            let r = iss(LimitsRequest {
                delay_samples: d,
                ..LimitsRequest::default()
            });
            let h = 0.5 * t + d as f64 * t;
            assert!(close(r.hprime_s, -h, 1e-12));
            assert!(close(r.condition2_limit_n_per_m.unwrap(), (b - m) / h, 1e-12));
            let w = iss(LimitsRequest {
                delay_samples: d,
                certificate: Certificate::Weighted,
                ..LimitsRequest::default()
            });
            assert!(close(w.static_limit_n_per_m.unwrap(), b / h, 1e-12));
        }
        let e = limits(&LimitsRequest {
            delay_samples: 5,
            ..LimitsRequest::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("delay_samples = 5"), "{e}");
    }
}
