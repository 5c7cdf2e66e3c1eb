//! `haptic-iss bode`: the Bode data of paper Fig 6 (sampler + ZOH, its Padé
//! model and each discretization of it) and Fig 8 (`H(s) = ZOH·sampler·C(e^{sT})`
//! and its first-order approximation `H(0) + H'(0)s`), as CSV, PNG and SVG.

use crate::args::{CompensatorChoice, PeriodArgs};
use crate::cmd::c2d::analysis_error;
use anyhow::Result;
use haptic_iss_analysis::compensator::report;
use haptic_iss_analysis::freq::{fig6_curves, fig8_curves, logspace_hz, Curve};
use haptic_iss_analysis::{c2d, hold_taylor, DiscreteTf, Method, TransferFunction};
use haptic_iss_core::SamplingPeriod;
use haptic_iss_report::bode::{bode_figure, BodeLine};
use haptic_iss_report::io::{ensure_dir, write_csv, write_json};
use plotters::style::{RGBColor, BLACK};
use serde::Serialize;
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

/// Lowest plotted frequency, Hz.
pub const START_HZ: f64 = 1.0;
/// The plot ends at this fraction of the Nyquist frequency `1/(2T)` (Tustin's zero sits at Nyquist).
pub const STOP_FRACTION_OF_NYQUIST: f64 = 0.99;
/// Frequencies per figure.
pub const POINTS: usize = 400;

/// One row of Table 2 in the summary.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Row {
    pub method: &'static str,
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

/// What `bode` computed and wrote.
#[derive(Debug, Clone, Serialize)]
pub struct BodeSummary {
    /// `haptic_iss_core::SCHEMA_VERSION`.
    pub schema_version: u32,
    pub period_s: f64,
    pub nyquist_hz: f64,
    /// `none`, `foh`, `foh-rounded` or `user`.
    pub compensator: String,
    /// `C(z)` causal, and stable (poles inside the unit circle).
    pub compensator_causal: bool,
    pub compensator_stable: bool,
    /// `C(z)` numerator/denominator (descending z, den leading 1).
    pub compensator_num: Vec<f64>,
    pub compensator_den: Vec<f64>,
    /// `H(0)`, `H'(0)` (s), `H''(0)` (s²) of `ZOH·sampler·C(e^{sT})`, computed exactly.
    pub dc_gain: f64,
    pub hprime_s: f64,
    pub hprime_over_t: f64,
    pub hsecond_s2: f64,
    /// Discretizations of the Padé model (Table 2).
    pub table2: Vec<Table2Row>,
    pub files: Vec<PathBuf>,
}

/// The compensator of a choice as a transfer function (`C = 1` for none).
pub fn compensator_tf(choice: CompensatorChoice, period_s: f64) -> Result<DiscreteTf> {
    match choice.compensator() {
        Some(c) => DiscreteTf::from_core_compensator(&c, period_s).map_err(|e| analysis_error("compensator", e)),
        None => DiscreteTf::new(&[1.0], &[1.0], period_s).map_err(|e| analysis_error("compensator", e)),
    }
}

fn csv_rows(curves: &[Curve]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = vec!["frequency_hz".to_string()];
    for c in curves {
        let key = slug(&c.name);
        header.push(format!("{key}_magnitude_db"));
        header.push(format!("{key}_phase_deg"));
    }
    let n = curves.first().map_or(0, |c| c.bode.frequency_hz.len());
    let rows = (0..n)
        .map(|i| {
            let mut row = vec![curves
                .first()
                .and_then(|c| c.bode.frequency_hz.get(i))
                .copied()
                .unwrap_or(f64::NAN)];
            for c in curves {
                row.push(c.bode.magnitude_db.get(i).copied().unwrap_or(f64::NAN));
                row.push(c.bode.phase_deg.get(i).copied().unwrap_or(f64::NAN));
            }
            row
        })
        .collect();
    (header, rows)
}

/// A CSV-friendly key from a legend label.
fn slug(name: &str) -> String {
    if name.starts_with("first order") {
        return "first_order_approx".into();
    }
    let ascii: String = name
        .replace("Padé", "pade")
        .replace('·', "_")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    ascii.split('_').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("_")
}

/// Line style per curve name: exact curves solid and thick, models and
/// approximations dashed, and `matched` dashed because it coincides with `zoh`
/// for this model.
fn style(name: &str) -> (RGBColor, u32, bool) {
    if name.contains("exact") || name == "ZOH(s)·sampler(s)" {
        (BLACK, 4, false)
    } else if name.starts_with("Padé") {
        (RGBColor(120, 120, 120), 2, true)
    } else if name.starts_with("zoh") {
        (RGBColor(31, 119, 180), 3, false)
    } else if name.starts_with("foh") {
        (RGBColor(255, 127, 14), 3, false)
    } else if name.starts_with("tustin") {
        (RGBColor(148, 103, 189), 2, false)
    } else if name.starts_with("impulse") {
        (RGBColor(140, 86, 75), 2, false)
    } else if name.starts_with("matched") {
        (RGBColor(44, 160, 44), 2, true)
    } else if name.starts_with("first order") {
        (RGBColor(31, 119, 180), 3, true)
    } else {
        (RGBColor(214, 39, 40), 3, false)
    }
}

fn write_figure(dir: &Path, stem: &str, title: &str, curves: &[Curve], files: &mut Vec<PathBuf>) -> Result<()> {
    let (header, rows) = csv_rows(curves);
    let csv = dir.join(format!("{stem}.csv"));
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&csv, &header_refs, rows)?;
    files.push(csv);
    let lines: Vec<BodeLine> = curves
        .iter()
        .map(|c| {
            let (color, width, dashed) = style(&c.name);
            BodeLine {
                label: c.name.clone(),
                bode: &c.bode,
                color,
                width,
                dashed,
            }
        })
        .collect();
    for ext in ["png", "svg"] {
        let p = dir.join(format!("{stem}.{ext}"));
        bode_figure(&p, title, &lines)?;
        files.push(p);
    }
    Ok(())
}

/// Writes Fig 6 and Fig 8 (CSV + PNG + SVG) and `bode_summary.json` into `dir`.
pub fn write_bode_outputs(dir: &Path, period: SamplingPeriod, compensator: CompensatorChoice) -> Result<BodeSummary> {
    let c = compensator_tf(compensator, period.seconds())?;
    write_bode_outputs_with(dir, period, compensator.as_str(), &c)
}

/// [`write_bode_outputs`] for any `C(z)` (e.g. user coefficients), named `label` in titles and JSON.
pub fn write_bode_outputs_with(dir: &Path, period: SamplingPeriod, label: &str, c: &DiscreteTf) -> Result<BodeSummary> {
    ensure_dir(dir)?;
    let t = period.seconds();
    let nyquist_hz = 0.5 / t;
    let freqs =
        logspace_hz(START_HZ, STOP_FRACTION_OF_NYQUIST * nyquist_hz, POINTS).map_err(|e| analysis_error("bode", e))?;
    let rep = report(c).map_err(|e| analysis_error("compensator", e))?;
    let mut files = Vec::new();
    let fig6 = fig6_curves(t, &freqs).map_err(|e| analysis_error("fig 6", e))?;
    let title6 = format!("Fig 6: ZOH(z)·sampler(z) of 1/(T/2·s+1), T = {} ms", t * 1e3);
    write_figure(dir, "fig6_bode", &title6, &fig6, &mut files)?;
    let fig8 = fig8_curves(t, c, &freqs).map_err(|e| analysis_error("fig 8", e))?;
    let title8 = format!("Fig 8: ZOH(s)·sampler(s)·C(z), C = {label}, T = {} ms", t * 1e3);
    write_figure(dir, "fig8_bode", &title8, &fig8, &mut files)?;
    let taylor = hold_taylor(Some(c), t).map_err(|e| analysis_error("H'(0)", e))?;
    let pade = TransferFunction::pade_sampler_hold(t).map_err(|e| analysis_error("--period-s", e))?;
    let table2 = Method::ALL
        .iter()
        .map(|&m| {
            let h = c2d(&pade, t, m).map_err(|e| analysis_error("c2d", e))?;
            Ok(Table2Row {
                method: m.name(),
                num: h.num().to_vec(),
                den: h.den().to_vec(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let summary_path = dir.join("bode_summary.json");
    files.push(summary_path.clone());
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
        files,
    };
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
    println!(
        "T = {} s, compensator {}: H(0) = {:.6}, H'(0) = {:.6e} s ({:.4e}·T), H''(0) = {:.6e} s²",
        s.period_s, s.compensator, s.dc_gain, s.hprime_s, s.hprime_over_t, s.hsecond_s2
    );
    for f in &s.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_csv_friendly() {
        assert_eq!(slug("ZOH(s)·sampler(s) exact"), "zoh_s_sampler_s_exact");
        assert_eq!(slug("Padé 1/(T/2·s+1)"), "pade_1_t_2_s_1");
        assert_eq!(slug("foh H(z)"), "foh_h_z");
    }
}
