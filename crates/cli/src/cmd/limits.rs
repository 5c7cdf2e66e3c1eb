//! `haptic-iss limits`: α, the condition-II limit, the VC bound, H'(0) and the rate
//! boundary of one loop (device, period, compensator, delay) under one certificate.
//! The computation is `haptic_iss_analysis::limits::limits`; this file parses the
//! flags, calls it and renders the record (docs/SCHEMAS.md, `limits`).

use crate::args::{library_error, CompensatorChoice, DeviceArgs, PeriodArgs};
use anyhow::Result;
use clap::{ArgAction, ValueEnum};
pub use haptic_iss_analysis::limits::DeviceRecord as DeviceJson;
pub use haptic_iss_analysis::limits::DEFAULT_STIFFNESSES_N_PER_M;
use haptic_iss_analysis::limits::{limits, Certificate, IssLimits, LimitsRecord, LimitsRequest, SampledLimits};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::sampled::Normalization;
use haptic_iss_core::{DeviceParams, RateBoundaryForm, SamplingPeriod};

/// Which ISS certificate to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum CertificateChoice {
    /// The paper's V = ½m_d(x₂+x₁)² + ½(k+b_eff)x₁², conditions I–IV (Table 1)
    #[default]
    Paper,
    /// Weighted V = ½m_d(x₂+λx₁)² + ½Px₁², P = k + λb_eff − m_dλ², no k̈ neglected (docs/CERTIFICATE.md)
    Weighted,
    /// The sampled loop itself: exact ZOH device, compensator and delay (docs/CERTIFICATE.md)
    Sampled,
}

impl CertificateChoice {
    /// The library's certificate.
    pub fn certificate(self) -> Certificate {
        match self {
            CertificateChoice::Paper => Certificate::Paper,
            CertificateChoice::Weighted => Certificate::Weighted,
            CertificateChoice::Sampled => Certificate::Sampled,
        }
    }
}

/// Form of the rate boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum BoundaryFormArg {
    /// Exact upper root of the condition-III quadratic in k̇
    #[default]
    Exact,
    /// The paper's eq 37 form: the k̇² term dropped
    Linearised,
    /// Eqs 41/42 exactly as printed (Omega.7 at 2 ms only; positive constant terms)
    Printed,
}

impl From<BoundaryFormArg> for RateBoundaryForm {
    fn from(f: BoundaryFormArg) -> Self {
        match f {
            BoundaryFormArg::Exact => RateBoundaryForm::Exact,
            BoundaryFormArg::Linearised => RateBoundaryForm::Linearised,
            BoundaryFormArg::Printed => RateBoundaryForm::Printed,
        }
    }
}

/// `--normalization` of the sampled certificate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum NormalizationArg {
    /// V = the loop's energy: decreases nearly free, increases slow
    Energy,
    /// V = energy/(k·T/b_d): increases favoured (a contact builds up stiffness), decreases slow
    #[default]
    EnergyPerStiffness,
}

/// Flags of `limits`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Compensator C(z) in the force path
    #[arg(long, value_enum, default_value_t = CompensatorChoice::None)]
    pub compensator: CompensatorChoice,
    /// Stiffnesses of the rate-boundary table, N/m (comma list or repeated) [default: 0,100,200,300,400; sampled: fractions of its static limit]
    #[arg(long = "stiffness-n-per-m", alias = "stiffness", value_name = "K", value_delimiter = ',',
          action = ArgAction::Append, allow_negative_numbers = true)]
    pub stiffness_n_per_m: Vec<f64>,
    /// Rate-boundary form (paper certificate only)
    #[arg(long, value_enum, default_value_t = BoundaryFormArg::Exact)]
    pub boundary: BoundaryFormArg,
    /// ISS certificate: the paper's, the weighted one, or the sampled loop's (docs/CERTIFICATE.md)
    #[arg(long, value_enum, default_value_t = CertificateChoice::Paper)]
    pub certificate: CertificateChoice,
    /// Weight λ of the weighted certificate, 1/s (> 0) [default: the envelope over all λ]
    #[arg(long = "lambda-per-s", value_name = "L", allow_negative_numbers = true)]
    pub lambda_per_s: Option<f64>,
    /// Computation delay between sampling and force output, samples (0 to 4; H'(0) − D·T for the paper's and the weighted certificates)
    #[arg(long = "delay-samples", value_name = "D", default_value_t = 0)]
    pub delay_samples: usize,
    /// Normalisation of the sampled certificate's Lyapunov family
    #[arg(long, value_enum, default_value_t = NormalizationArg::EnergyPerStiffness)]
    pub normalization: NormalizationArg,
    /// Print the JSON record instead of text
    #[arg(long)]
    pub json: bool,
}

/// The request's fields and the flags that set them (for error messages).
pub const FLAGS: [(&str, &[&str]); 4] = [
    ("stiffness_n_per_m", &["--stiffness-n-per-m", "--stiffness"]),
    ("lambda_per_s", &["--lambda-per-s"]),
    ("delay_samples", &["--delay-samples"]),
    // Whole phrases, so that only the field's name is replaced, not the same word in
    // the message's text.
    ("normalization is invalid", &["--normalization is invalid"]),
];

impl Args {
    /// The library request of these flags.
    pub fn request(&self) -> Result<LimitsRequest> {
        Ok(LimitsRequest {
            device: self.device.resolve()?,
            period: self.period.resolve()?,
            compensator: self.compensator.loop_compensator(),
            delay_samples: self.delay_samples,
            certificate: self.certificate.certificate(),
            lambda_per_s: self.lambda_per_s,
            stiffnesses_n_per_m: self.stiffness_n_per_m.clone(),
            boundary: self.boundary.into(),
            normalization: match self.normalization {
                NormalizationArg::Energy => Normalization::Energy,
                NormalizationArg::EnergyPerStiffness => Normalization::EnergyPerStiffness,
            },
        })
    }
}

/// The paper's certificate without delay at `stiffnesses_n_per_m` (for `reproduce`).
pub fn compute(
    device: DeviceParams,
    period: SamplingPeriod,
    compensator: CompensatorChoice,
    stiffnesses_n_per_m: &[f64],
    form: RateBoundaryForm,
) -> Result<IssLimits> {
    let req = LimitsRequest {
        device,
        period,
        compensator: compensator.loop_compensator(),
        stiffnesses_n_per_m: stiffnesses_n_per_m.to_vec(),
        boundary: form,
        ..LimitsRequest::default()
    };
    match limits(&req).map_err(|e| library_error(e, &FLAGS))? {
        LimitsRecord::Iss(r) => Ok(r),
        LimitsRecord::Sampled(_) => anyhow::bail!("the paper's certificate gave a sampled record"),
    }
}

/// Runs `limits`.
pub fn run(args: &Args) -> Result<()> {
    let r = limits(&args.request()?).map_err(|e| library_error(e, &FLAGS))?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        match &r {
            LimitsRecord::Iss(r) => print!("{}", render_text(r)),
            LimitsRecord::Sampled(r) => print!("{}", render_sampled_text(r)),
        }
    }
    Ok(())
}

fn opt(v: Option<f64>, unit: &str) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.2} {unit}"),
        Some(_) => "unbounded".into(),
        None => "none".into(),
    }
}

fn head(d: &DeviceJson, period_s: f64, compensator: &str, delay: usize) -> String {
    format!(
        "device: m_d = {} kg, b_d = {} N·s/m, f_c = {} N; T = {period_s} s; compensator: {compensator}; delay: {delay} samples\n",
        d.mass_kg, d.damping_ns_per_m, d.coulomb_n
    )
}

/// Human-readable report of the sampled certificate.
pub fn render_sampled_text(r: &SampledLimits) -> String {
    let mut s = head(&r.device, r.period_s, r.compensator, r.delay_samples);
    s += &format!(
        "certificate: sampled loop (exact ZOH, compensator, delay); normalization {}, decrease μ = {}\n",
        r.normalization, r.decrease
    );
    s += &format!(
        "static limit (frozen k)    {}\n",
        opt(Some(r.static_limit_n_per_m), "N/m")
    );
    s += &format!("exact Z-width, same loop   {}\n", opt(Some(r.zwidth_n_per_m), "N/m"));
    s += "one-sample rate range (certified k(n) → k(n+1)):\n      k [N/m]   min k̇ [N/(m·s)]   max k̇ [N/(m·s)]\n";
    for p in &r.rate_boundary {
        match (p.min_rate_n_per_m_s, p.max_rate_n_per_m_s) {
            (Some(lo), Some(hi)) => s += &format!("  {:>11.3}   {:>16.3}   {:>16.3}\n", p.stiffness_n_per_m, lo, hi),
            _ => s += &format!("  {:>11.3}   none (k not certified)\n", p.stiffness_n_per_m),
        }
    }
    s
}

/// Human-readable report of the paper's or the weighted certificate.
pub fn render_text(r: &IssLimits) -> String {
    let mut s = head(&r.device, r.period_s, r.compensator, r.delay_samples);
    let paper = r.certificate == Certificate::Paper;
    s += &match (paper, r.lambda_per_s) {
        (true, _) => "certificate: paper (conditions I–IV, Table 1)\n".to_string(),
        (false, Some(l)) => format!("certificate: weighted, λ = {} 1/s\n", ShortFloat(l)),
        (false, None) => "certificate: weighted, envelope (supremum) over λ\n".to_string(),
    };
    s += &format!(
        "H'(0)                      {:.6e} s ({:.4e}·T)\n",
        r.hprime_s,
        r.hprime_s / r.period_s
    );
    if paper {
        s += &format!("alpha (static ISS limit)   {}\n", opt(r.alpha_n_per_m, "N/m"));
        s += &format!(
            "condition-II limit         {}\n",
            opt(r.condition2_limit_n_per_m, "N/m")
        );
    } else {
        s += &format!("static ISS limit           {}\n", opt(r.static_limit_n_per_m, "N/m"));
        s += &format!(
            "condition-(b) limit        {}\n",
            opt(r.condition_b_limit_n_per_m, "N/m")
        );
    }
    s += &format!("VC passivity bound 2b_d/T  {:.2} N/m\n", r.vc_limit_n_per_m);
    let (name, none) = if paper {
        ("condition III", "none (condition I/II/III fails)")
    } else {
        ("condition (c′)", "none (condition (a)/(b)/(c) fails)")
    };
    s += &format!("rate boundary ({name}):\n      k [N/m]   max k̇ [N/(m·s)]\n");
    for p in &r.rate_boundary {
        let rate = match p.max_rate_n_per_m_s {
            Some(v) if v.is_finite() => format!("{v:.3}"),
            Some(_) => "unbounded".into(),
            None => none.into(),
        };
        s += &format!("  {:>11.3}   {}\n", p.stiffness_n_per_m, rate);
    }
    s
}

fn cell(v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.decimals$}"),
        Some(_) => "unbounded".into(),
        None => "none".into(),
    }
}

/// [`haptic_iss_analysis::certificates::certificate_comparison`] as a markdown section
/// (for the `reproduce` report, docs/CERTIFICATE.md).
pub fn certificate_report_markdown(device: DeviceParams, period: SamplingPeriod) -> String {
    let c = haptic_iss_analysis::certificates::certificate_comparison(device, period);
    let (bd, t) = (device.damping_ns_per_m(), period.seconds());
    let mut s = String::from("## ISS certificates: the paper's and the weighted one\n\n");
    s += &format!(
        "Device m_d = {} kg, b_d = {bd} N·s/m, T = {t} s. Weighted certificate: V = ½m_d(x₂+λx₁)² + ½Px₁², \
         P = k + λb_eff − m_dλ², rate boundary from 4βγ > H'(0)²k̇² (docs/CERTIFICATE.md); C3 uses λ = (1 − ρ)b_d/m_d = {:.4} 1/s (ρ = {}).\n\n",
        device.mass_kg(),
        c.c3_lambda_per_s,
        c.c3_static_fraction
    );
    s += "| quantity, no compensator | paper (Table 1) | weighted, C3's λ | weighted envelope (sup over λ) | exact Z-width |\n";
    s += "|---|---|---|---|---|\n";
    s += &format!(
        "| static limit, N/m | {} | {} | {} | {} |\n",
        cell(c.paper_alpha_n_per_m, 2),
        cell(c.weighted_c3_static_limit_n_per_m, 2),
        cell(c.envelope_static_limit_n_per_m, 2),
        cell(c.zwidth_n_per_m, 2)
    );
    for r in &c.rates {
        s += &format!(
            "| rate boundary at k = {} N/m, N/(m·s) | {} | {} | {} (λ = {}) | – |\n",
            r.stiffness_n_per_m,
            cell(r.paper_n_per_m_s, 1),
            cell(r.weighted_c3_n_per_m_s, 1),
            cell(r.envelope_n_per_m_s, 1),
            cell(r.envelope_lambda_per_s, 3),
        );
    }
    s += &format!(
        "\nThe envelope's static limit is the supremum 2b_d/T = {:.2} N/m, approached as λ → 0 (where the rate \
         boundary vanishes); it stays below the exact sampled-loop bound by {:.3} %.\n\n",
        2.0 * bd / t,
        c.zwidth_n_per_m.map_or(f64::NAN, |z| 100.0 * (1.0 - 2.0 * bd / t / z))
    );
    s += "| compensator | H'(0)/T | H''(0)/T² | first-order weighted static limit, N/m | resonant-damping estimate, N/m | exact Z-width, N/m |\n";
    s += "|---|---|---|---|---|---|\n";
    for r in &c.compensators {
        s += &format!(
            "| {} | {:.4e} | {:.4} | {} | {} | {} |\n",
            r.compensator,
            r.hprime_over_t,
            r.hsecond_over_t2,
            cell(r.first_order_static_limit_n_per_m, 1).replace("unbounded", "none (unbounded)"),
            cell(r.resonant_estimate_n_per_m, 1),
            cell(r.zwidth_n_per_m, 1)
        );
    }
    s += "\nWith a compensator the first-order model (H(s) ≈ 1 + H'(0)s) misses the instability at the contact \
          resonance ω = √(k/m_d): the resonant-damping estimate b_d + k·Im H(jω)/ω tracks the exact bound, \
          and C3 caps at ρ times it.\n";
    s
}

/// [`haptic_iss_study::limits_check::simulated_comparison`] as a markdown section (for
/// `reproduce` and docs/CERTIFICATE.md).
pub fn certificate_simulation_markdown() -> Result<String> {
    let runs = haptic_iss_study::limits_check::simulated_comparison().map_err(|e| anyhow::anyhow!("{}", e.0))?;
    let mut s = String::from("## Simulated comparison: C1, C2, C3\n\n");
    s += "Built-in `paper` scenario (Omega.7, Hunt–Crossley k_e = 5000, b_e = 100, n = 1.5, hand pressing to \
          10 N) and the impact scenario of `haptic_iss_study::limits_check::impact_scenario` (force source, \
          50 mm/s impact on a linear wall, 5 N press). `c3-foh` is C3 with the exact FOH-inverse compensator; \
          σ is the growth rate of the velocity oscillation (negative: decaying). An impact that bounces (many contact \
          entries) is chatter, which no certificate here covers (one contact at a time): near the Z-width whether it \
          settles need not be monotone in the wall's stiffness.\n\n";
    s += "| scenario | controller | RMSE, N | max error, N | stored energy, J | σ, 1/s | contact entries | verdict |\n\
          |---|---|---|---|---|---|---|---|\n";
    for r in &runs.runs {
        s += &format!(
            "| {} | {} | {:.3} | {:.3} | {:.3e} | {} | {} | {} |\n",
            r.scenario,
            r.controller,
            r.force_rmse_n,
            r.force_max_error_n,
            r.stored_energy_j,
            r.growth_rate_per_s.map_or("–".into(), |g| format!("{g:.3}")),
            r.contact_entries,
            r.verdict
        );
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn markdown_report_has_the_comparison() {
        use haptic_iss_core::{DeviceParams, SamplingPeriod};
        let md = super::certificate_report_markdown(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        assert!(md.starts_with("## "));
        assert!(md.contains("| static limit, N/m | 452.8"), "{md}");
        assert!(md.contains("| 739.00 | 739.64 |"), "{md}");
        assert!(md.contains("195.3") && md.contains("431.3"), "{md}");
    }
}
