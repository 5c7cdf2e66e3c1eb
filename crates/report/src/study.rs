//! The files of the simulation studies of `haptic_iss_sim`: the Z-width sweep and the
//! fault matrix (their records, CSVs, Markdown and figures).

use crate::chart::{heat_map, line_chart, HeatMap, LineChart, Series};
use crate::io::{check_targets, ensure_dir, write_atomic, write_json};
use anyhow::Result;
use haptic_iss_sim::faults::FaultMatrixReport;
use haptic_iss_sim::{SweepReport, Verdict};
use std::path::{Path, PathBuf};

/// Writes `sweep.csv`, `sweep.json` and `sweep.png` into `dir`.
pub fn write_sweep_files(dir: &Path, report: &SweepReport) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    let (csv, json, png) = (dir.join("sweep.csv"), dir.join("sweep.json"), dir.join("sweep.png"));
    check_targets(&[&csv, &json, &png])?;
    write_atomic(&csv, report.csv().as_bytes())?;
    write_json(&json, report)?;
    let series: Vec<Series> = report
        .zwidth
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let pts = report
                .cells
                .iter()
                .filter(|c| {
                    c.controller == row.controller
                        && c.initial_velocity_m_per_s.to_bits() == row.initial_velocity_m_per_s.to_bits()
                })
                .map(|c| {
                    (
                        c.stiffness_n_per_m,
                        f64::from(u8::from(c.verdict != Verdict::Stable)) + 0.03 * i as f64,
                    )
                })
                .collect();
            let label = format!(
                "{}, v0 = {} m/s (1 = unstable)",
                row.controller, row.initial_velocity_m_per_s
            );
            Series::new(label, pts, i)
        })
        .collect();
    let title = format!(
        "Simulated Z-width: {} with a linear wall, b = {} N·s/m",
        report.scenario, report.wall_damping_ns_per_m
    );
    line_chart(
        &png,
        &LineChart {
            title: &title,
            x_label: "wall stiffness k_e (N/m)",
            y_label: "verdict (0 stable, 1 unstable; offset per controller)",
            log_x: true,
            series: &series,
        },
    )?;
    Ok(vec![csv, json, png])
}

/// Writes `faults.md`, `faults.csv`, `faults.json` and one heat map per wall
/// stiffness, `faults_k<K>.png`; returns their paths.
pub fn write_fault_files(dir: &Path, r: &FaultMatrixReport) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    // Short form in the name: `{}` writes a stiffness of 1e-300 with 300 digits, too long a file name.
    let heat_map_path = |k: f64| dir.join(format!("faults_k{}.png", haptic_iss_core::error::ShortFloat(k)));
    let mut targets: Vec<PathBuf> = ["faults.md", "faults.csv", "faults.json"].map(|n| dir.join(n)).into();
    targets.extend(r.stiffnesses.iter().map(|&k| heat_map_path(k)));
    check_targets(&targets)?;
    let md = dir.join("faults.md");
    write_atomic(&md, r.markdown().as_bytes())?;
    let csv = dir.join("faults.csv");
    write_atomic(&csv, r.csv().as_bytes())?;
    let json = dir.join("faults.json");
    write_json(&json, r)?;
    let mut files = vec![md, csv, json];
    let legend = |names: &[String], sep: &str| {
        let items: Vec<String> = names.iter().enumerate().map(|(i, n)| format!("{i} {n}")).collect();
        items.join(sep)
    };
    let x_label = format!("fault: {}", legend(&r.fault_codes, "  "));
    let y_label = format!("controller: {}", legend(&r.controllers, ", "));
    let nx = r.faults.len();
    for &k in &r.stiffnesses {
        // Colour: log10 of the RMSE ratio to the fault-free run; blank = not stable.
        let values: Vec<Option<f64>> = r
            .controllers
            .iter()
            .flat_map(|c| r.faults.iter().map(move |f| (c, f)))
            .map(|(c, f)| {
                let row = r.row(c, f, k).filter(|row| row.verdict == Verdict::Stable)?;
                row.rmse_ratio.filter(|q| *q > 0.0).map(f64::log10)
            })
            .collect();
        let title = format!(
            "{} scenario, k_e = {}: log10(RMSE / fault-free), blank = not stable",
            r.scenario,
            haptic_iss_core::error::ShortFloat(k)
        );
        let png = heat_map_path(k);
        heat_map(
            &png,
            &HeatMap {
                title: &title,
                x_label: &x_label,
                y_label: &y_label,
                x_range: (-0.5, nx as f64 - 0.5),
                y_range: (-0.5, r.controllers.len() as f64 - 0.5),
                values: &values,
                nx,
                overlays: &[],
                color_label: "log10 RMSE ratio",
            },
        )?;
        files.push(png);
    }
    Ok(files)
}
