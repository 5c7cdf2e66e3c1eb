//! Figures of a simulated or logged run: the trace of `haptic_iss_sim` (position,
//! forces, stiffness) and the fit of `haptic_iss_identify` (measured vs predicted force).

use crate::chart::{line_chart, stacked_line_charts, LineChart, Series};
use crate::io::{check_targets, ensure_dir};
use anyhow::Result;
use haptic_iss_identify::Identification;
use haptic_iss_sim::TraceRow;
use std::path::{Path, PathBuf};

fn series(trace: &[TraceRow], f: impl Fn(&TraceRow) -> f64, label: &str, color: usize) -> Series {
    Series::new(label, trace.iter().map(|r| (r.t_s, f(r))).collect(), color)
}

fn chart<'a>(title: &'a str, y_label: &'a str, series: &'a [Series]) -> LineChart<'a> {
    LineChart {
        title,
        x_label: "time (s)",
        y_label,
        log_x: false,
        series,
    }
}

/// Writes the three trace figures: `<stem>_position.png`, `<stem>_forces.png`, `<stem>_stiffness.png`.
pub fn write_trace_plots(dir: &Path, stem: &str, title: &str, trace: &[TraceRow]) -> Result<Vec<PathBuf>> {
    let in_contact = |f: fn(&TraceRow) -> f64| move |r: &TraceRow| if r.position_m > 0.0 { f(r) } else { f64::NAN };
    let pos = [
        series(trace, |r| r.position_m * 1e3, "device penetration x (mm)", 0),
        series(trace, |r| r.intent_m * 1e3, "hand intent x_i (mm)", 1).dashed(),
    ];
    let vel = [series(trace, |r| r.velocity_m_per_s * 1e3, "device velocity (mm/s)", 2)];
    let forces = [
        series(
            trace,
            |r| r.true_env_force_n,
            "environment force F_e at the device (N)",
            0,
        ),
        series(trace, |r| r.applied_force_n, "rendered force F_r (held) (N)", 1),
        series(trace, |r| r.operator_force_n, "operator force on the device (N)", 2).dashed(),
    ];
    let err = [series(
        trace,
        in_contact(|r| r.applied_force_n - r.true_env_force_n),
        "F_r − F_e in contact (N)",
        3,
    )];
    let ks = [
        series(
            trace,
            in_contact(|r| r.displayed_stiffness_n_per_m),
            "measured k_dis (N/m)",
            0,
        ),
        series(
            trace,
            in_contact(|r| r.rendered_stiffness_n_per_m),
            "rendered k_c (N/m)",
            1,
        ),
    ];
    let (t1, t2, t3) = (
        format!("{title}: position"),
        format!("{title}: forces"),
        format!("{title}: stiffness"),
    );
    // In the order of `trace_plot_paths`: position, forces, stiffness.
    let figures = [
        vec![
            chart(&t1, "position (mm)", &pos),
            chart("velocity", "velocity (mm/s)", &vel),
        ],
        vec![
            chart(&t2, "force (N)", &forces),
            chart("force error", "error (N)", &err),
        ],
        vec![chart(&t3, "stiffness (N/m)", &ks)],
    ];
    let files = trace_plot_paths(dir, stem);
    check_targets(&files)?;
    for (charts, p) in figures.iter().zip(&files) {
        stacked_line_charts(p, charts)?;
    }
    Ok(files.to_vec())
}

/// The files [`write_trace_plots`] writes, in its order.
pub fn trace_plot_paths(dir: &Path, stem: &str) -> [PathBuf; 3] {
    ["position", "forces", "stiffness"].map(|name| dir.join(format!("{stem}_{name}.png")))
}

/// Writes `DIR/identify_force.png`: measured vs predicted force (whole log and the last
/// second), and the residual.
pub fn write_identification_plots(dir: &Path, id: &Identification) -> Result<PathBuf> {
    ensure_dir(dir)?;
    let ser = &id.series;
    let points = |v: &[f64]| -> Vec<(f64, f64)> { ser.time_s.iter().copied().zip(v.iter().copied()).collect() };
    let residual: Vec<f64> = ser
        .measured_force_n
        .iter()
        .zip(&ser.predicted_force_n)
        .map(|(m, p)| m - p)
        .collect();
    let t_end = ser.time_s.last().copied().unwrap_or(0.0);
    let tail = |v: &[f64]| -> Vec<(f64, f64)> {
        ser.time_s
            .iter()
            .copied()
            .zip(v.iter().copied())
            .filter(|(t, _)| *t >= t_end - 1.0)
            .collect()
    };
    let whole = [
        Series::new("measured F (aligned)", points(&ser.measured_force_n), 0),
        Series::new("predicted F (model)", points(&ser.predicted_force_n), 1),
    ];
    let zoom = [
        Series::new("measured F (aligned)", tail(&ser.measured_force_n), 0),
        Series::new("predicted F (model)", tail(&ser.predicted_force_n), 1),
    ];
    let res = [Series::new("measured − predicted", points(&residual), 2)];
    let title_whole = format!(
        "{}: m_d = {:.4} kg, b_d = {:.4} N·s/m, f_c = {:.4} N, relative error {:.2} %",
        id.method.as_str(),
        id.params.mass_kg,
        id.params.damping_ns_per_m,
        id.params.coulomb_n,
        100.0 * id.relative_error
    );
    let charts = [
        LineChart {
            title: &title_whole,
            x_label: "time [s]",
            y_label: "force [N]",
            log_x: false,
            series: &whole,
        },
        LineChart {
            title: "last second (highest chirp frequencies)",
            x_label: "time [s]",
            y_label: "force [N]",
            log_x: false,
            series: &zoom,
        },
        LineChart {
            title: "residual",
            x_label: "time [s]",
            y_label: "force [N]",
            log_x: false,
            series: &res,
        },
    ];
    let path = dir.join("identify_force.png");
    stacked_line_charts(&path, &charts)?;
    Ok(path)
}

/// One figure of `F_r − F_e` in contact over time, one line per controller's trace.
pub fn force_error_figure(path: &Path, title: &str, traces: &[(&str, &[TraceRow])]) -> Result<()> {
    let series: Vec<Series> = traces
        .iter()
        .enumerate()
        .map(|(i, (name, tr))| {
            let e = |r: &TraceRow| {
                if r.position_m > 0.0 {
                    r.applied_force_n - r.true_env_force_n
                } else {
                    f64::NAN
                }
            };
            Series::new(*name, tr.iter().map(|r| (r.t_s, e(r))).collect(), i)
        })
        .collect();
    let t = format!("{title}: rendered minus environment force in contact, per controller");
    let chart = LineChart {
        title: &t,
        x_label: "time (s)",
        y_label: "F_r − F_e (N)",
        log_x: false,
        series: &series,
    };
    line_chart(path, &chart)
}
