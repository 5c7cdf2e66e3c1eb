//! `haptic-iss bode`: the Bode data of paper Fig 6 (sampler + ZOH, its Padé
//! model and each discretization of it) and Fig 8 (`H(s) = ZOH·sampler·C(e^{sT})`
//! and its first-order approximation `H(0) + H'(0)s`), as CSV, PNG and SVG.

use crate::args::{CompensatorChoice, PeriodArgs};
use crate::cmd::c2d::analysis_error;
use anyhow::Result;
use haptic_iss_analysis::freq::{bode_summary, BodeSummary};
use haptic_iss_analysis::DiscreteTf;
use haptic_iss_core::SamplingPeriod;
use haptic_iss_report::bode::write_bode_curves;
use haptic_iss_report::io::{check_targets, ensure_dir, write_json};
use std::path::{Path, PathBuf};

/// Flags of `bode`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Compensator C(z) of Fig 8 (none: plain sampler + ZOH and 1 − T/2·s)
    #[arg(long, value_enum, default_value_t = CompensatorChoice::Foh)]
    pub compensator: CompensatorChoice,
    /// User C(z) numerator, descending powers of z (with --c-den; overrides --compensator)
    #[arg(long, num_args = 1.., value_delimiter = ',', allow_negative_numbers = true, requires = "c_den")]
    pub c_num: Vec<f64>,
    /// User C(z) denominator, descending powers of z
    #[arg(long, num_args = 1.., value_delimiter = ',', allow_negative_numbers = true, requires = "c_num")]
    pub c_den: Vec<f64>,
    /// Output directory (fig6_bode.{csv,png,svg}, fig8_bode.{csv,png,svg}, bode_summary.json)
    #[arg(long, default_value = "out/bode")]
    pub out: PathBuf,
}

/// The compensator of a choice as a transfer function (`C = 1` for none).
pub fn compensator_tf(choice: CompensatorChoice, period_s: f64) -> Result<DiscreteTf> {
    match choice.compensator() {
        Some(c) => DiscreteTf::from_core_compensator(&c, period_s).map_err(|e| analysis_error("compensator", e)),
        None => DiscreteTf::new(&[1.0], &[1.0], period_s).map_err(|e| analysis_error("compensator", e)),
    }
}

/// Writes Fig 6 and Fig 8 (CSV + PNG + SVG) and `bode_summary.json` into `dir`.
pub fn write_bode_outputs(dir: &Path, period: SamplingPeriod, compensator: CompensatorChoice) -> Result<BodeSummary> {
    let c = compensator_tf(compensator, period.seconds())?;
    write_bode_outputs_with(dir, period, compensator.as_str(), &c)
}

/// [`write_bode_outputs`] for any `C(z)` (e.g. user coefficients), named `label` in titles and JSON.
pub fn write_bode_outputs_with(dir: &Path, period: SamplingPeriod, label: &str, c: &DiscreteTf) -> Result<BodeSummary> {
    let (mut summary, fig6, fig8) = bode_summary(period, label, c).map_err(|e| analysis_error("bode", e))?;
    ensure_dir(dir)?;
    let mut targets: Vec<PathBuf> = ["fig6_bode", "fig8_bode"]
        .iter()
        .flat_map(|stem| ["csv", "png", "svg"].map(|ext| dir.join(format!("{stem}.{ext}"))))
        .collect();
    targets.push(dir.join("bode_summary.json"));
    check_targets(&targets)?;
    let ms = period.seconds() * 1e3;
    let title6 = format!("Fig 6: ZOH(z)·sampler(z) of 1/(T/2·s+1), T = {ms} ms");
    summary
        .files
        .extend(write_bode_curves(dir, "fig6_bode", &title6, &fig6)?);
    let title8 = format!("Fig 8: ZOH(s)·sampler(s)·C(z), C = {label}, T = {ms} ms");
    summary
        .files
        .extend(write_bode_curves(dir, "fig8_bode", &title8, &fig8)?);
    let summary_path = dir.join("bode_summary.json");
    summary.files.push(summary_path.clone());
    write_json(&summary_path, &summary)?;
    Ok(summary)
}

/// Runs `bode`.
pub fn run(args: &Args) -> Result<()> {
    let period = args.period.resolve()?;
    let s = if args.c_num.is_empty() {
        write_bode_outputs(&args.out, period, args.compensator)?
    } else {
        let c = DiscreteTf::new(&args.c_num, &args.c_den, period.seconds())
            .map_err(|e| analysis_error("--c-num/--c-den", e))?;
        write_bode_outputs_with(&args.out, period, "user", &c)?
    };
    // Six decimals for a gain near 1, exponent form for one that would print hundreds of digits.
    let h0 = if s.dc_gain == 0.0 || (1e-4..1e6).contains(&s.dc_gain.abs()) {
        format!("{:.6}", s.dc_gain)
    } else {
        format!("{:.6e}", s.dc_gain)
    };
    println!(
        "T = {} s, compensator {}: H(0) = {h0}, H'(0) = {:.6e} s ({:.4e}·T), H''(0) = {:.6e} s²",
        s.period_s, s.compensator, s.hprime_s, s.hprime_over_t, s.hsecond_s2
    );
    if !s.compensator_stable {
        eprintln!("warning: C(z) is unstable (compensator_stable in bode_summary.json): a loop cannot run it");
    }
    for f in &s.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
