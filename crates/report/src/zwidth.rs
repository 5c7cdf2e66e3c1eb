//! The figure of the exact Z-width over wall damping (`haptic_iss_analysis::zwidth_report`),
//! with the ISS limits of the same loop for reference.

use crate::bode::{log_y_chart, XyLine};
use crate::io::{ensure_dir, write_csv};
use anyhow::Result;
use haptic_iss_analysis::zwidth_report::DampingBoundary;
use haptic_iss_core::{DeviceParams, IssModel, SamplingPeriod};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Writes `zwidth_<name>.csv` (`wall_damping_ns_per_m, max_stiffness_n_per_m`; an empty
/// field = stable up to the search cap), `.png` and `.svg` into `dir`, with the ISS limits α and
/// condition II of `iss` at b = 0 and `2b_d/T` drawn for reference; returns the files.
#[allow(clippy::too_many_arguments)]
pub fn write_boundary_files(
    dir: &Path,
    name: &str,
    device: &DeviceParams,
    period: SamplingPeriod,
    iss: &IssModel,
    b: &DampingBoundary,
    delay_samples: usize,
    max_damping_ns_per_m: f64,
) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    let finite = |k: f64| if k.is_finite() { k } else { f64::NAN };
    let points: Vec<(f64, f64)> = b
        .wall_damping_ns_per_m
        .iter()
        .zip(&b.max_stiffness_n_per_m)
        .map(|(b, k)| (*b, finite(*k)))
        .collect();
    let csv = dir.join(format!("zwidth_{name}.csv"));
    // Stable up to the search cap: an empty field, as the JSON's "unbounded".
    write_csv(
        &csv,
        &["wall_damping_ns_per_m", "max_stiffness_n_per_m"],
        points
            .iter()
            .map(|(b, k)| vec![Some(*b), Some(*k).filter(|k| k.is_finite())]),
    )?;
    let mut files = vec![csv];
    let line = |label: String, points: Vec<(f64, f64)>, color: RGBColor, dashed: bool| XyLine {
        label,
        points,
        color,
        width: if dashed { 2 } else { 3 },
        dashed,
    };
    let hline = |v: f64| vec![(0.0, v), (max_damping_ns_per_m, v)];
    let mut lines = vec![line(
        format!("exact Z-width ({name}, delay {delay_samples})"),
        points,
        RGBColor(31, 119, 180),
        false,
    )];
    if let Some(a) = iss.alpha_n_per_m().filter(|a| a.is_finite()) {
        lines.push(line(
            format!("ISS α at b = 0 ({a:.0} N/m)"),
            hline(a),
            RGBColor(214, 39, 40),
            true,
        ));
    }
    if let Some(c) = iss.condition2_limit_n_per_m().filter(|c| c.is_finite()) {
        lines.push(line(
            format!("ISS condition II at b = 0 ({c:.0} N/m)"),
            hline(c),
            RGBColor(44, 160, 44),
            true,
        ));
    }
    let two_bd_t = 2.0 * device.damping_ns_per_m() / period.seconds();
    lines.push(line(
        format!("2b_d/T ({two_bd_t:.0} N/m)"),
        hline(two_bd_t),
        RGBColor(255, 127, 14),
        true,
    ));
    let (m, bd, ms) = (device.mass_kg(), device.damping_ns_per_m(), period.seconds() * 1e3);
    let title = format!("Z-width: {name}, m_d = {m} kg, b_d = {bd} N·s/m, T = {ms} ms");
    for ext in ["png", "svg"] {
        let p = dir.join(format!("zwidth_{name}.{ext}"));
        log_y_chart(
            &p,
            &title,
            "wall damping b [N·s/m]",
            "max stable stiffness k [N/m] (log)",
            &lines,
        )?;
        files.push(p);
    }
    Ok(files)
}
