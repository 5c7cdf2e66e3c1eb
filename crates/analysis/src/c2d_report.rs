//! `c2d` as a record: the discretization of a continuous model (paper Table 2), its poles
//! and zeros, and what its inverse would be as a compensator (eqs 31–33).

use crate::compensator::report;
use crate::error::AnalysisError;
use crate::json::SCHEMA_VERSION;
use crate::poly::C64;
use crate::{c2d, DiscreteTf, Method, TransferFunction};
use serde::Serialize;

/// A pole or zero as `[re, im]`.
pub type ComplexJson = [f64; 2];

/// The record of `c2d`: `num`/`den` in descending powers of z, den leading 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct C2dReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `zoh`, `foh`, `tustin`, `impulse`, `matched`.
    pub method: &'static str,
    /// `T`, s.
    pub period_s: f64,
    /// Numerator of `H(z)`.
    pub num: Vec<f64>,
    /// Denominator of `H(z)`, leading 1.
    pub den: Vec<f64>,
    /// Tustin's prewarp frequency, Hz (`null`: none).
    pub prewarp_hz: Option<f64>,
    /// The continuous model, normalised (den leading 1).
    pub model_num: Vec<f64>,
    /// Its denominator.
    pub model_den: Vec<f64>,
    /// Poles of `H(z)`.
    pub poles: Vec<ComplexJson>,
    /// Zeros of `H(z)`.
    pub zeros: Vec<ComplexJson>,
    /// `H(1)`.
    pub dc_gain: f64,
    /// Is `1/H(z)` causal?
    pub inverse_causal: bool,
    /// Is it stable (the zeros of H inside the unit circle)? `null`: no inverse.
    pub inverse_stable: Option<bool>,
    /// `H(0)`, `H'(0)` (s) and `H''(0)` (s²) of `ZOH·sampler·C(e^{sT})` with `C = 1/H(z)`
    /// (eq 33), computed exactly; `null` when `C` has a pole at `z = 1`.
    pub inverse_hold_dc_gain: Option<f64>,
    /// See [`Self::inverse_hold_dc_gain`].
    pub inverse_hprime_s: Option<f64>,
    /// See [`Self::inverse_hold_dc_gain`].
    pub inverse_hsecond_s2: Option<f64>,
}

fn to_json(v: &[C64]) -> Vec<ComplexJson> {
    v.iter().map(|c| [c.re, c.im]).collect()
}

/// Discretizes `model` (`None`: the Padé sampler/hold `1/(T/2·s + 1)`, eq 31) with `method`.
pub fn c2d_report(model: Option<&TransferFunction>, period_s: f64, method: Method) -> Result<C2dReport, AnalysisError> {
    let tf = match model {
        Some(tf) => tf.clone(),
        None => TransferFunction::pade_sampler_hold(period_s)?,
    };
    let h = c2d(&tf, period_s, method)?;
    let inv = h.inverse().ok();
    let inverse = inv.as_ref().map(report).transpose()?;
    let taylor = inverse.as_ref().and_then(|r| r.taylor);
    Ok(C2dReport {
        schema_version: SCHEMA_VERSION,
        method: method.name(),
        period_s,
        num: h.num().to_vec(),
        den: h.den().to_vec(),
        prewarp_hz: match method {
            Method::Tustin { prewarp_hz } => prewarp_hz,
            _ => None,
        },
        model_num: tf.num().to_vec(),
        model_den: tf.den().to_vec(),
        poles: to_json(&h.poles()?),
        zeros: to_json(&h.zeros()?),
        dc_gain: h.dc_gain(),
        inverse_causal: inv.as_ref().is_some_and(DiscreteTf::is_causal),
        inverse_stable: inverse.as_ref().map(|r| r.stable),
        inverse_hold_dc_gain: taylor.map(|h| h.dc_gain),
        inverse_hprime_s: taylor.map(|h| h.hprime_s),
        inverse_hsecond_s2: taylor.map(|h| h.hsecond_s2),
    })
}
