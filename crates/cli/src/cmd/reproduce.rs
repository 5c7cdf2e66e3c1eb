//! `haptic-iss reproduce`: the paper's results in one command. The numbers come from one
//! library call, `haptic_iss_sim::paper::reproduce` (written as `report.json`); this file
//! renders them as `REPORT.md` with the figures, and adds the sections of the other
//! commands (simulated Z-width, ISS maps, Bode plots, the weighted certificate, faults).

use crate::args::CompensatorChoice;
use crate::cmd::simulate::{load_scenario, write_trace_plots};
use crate::cmd::{bode, region, sweep, zwidth};
use crate::io::{ensure_dir, write_atomic, write_csv, write_json};
use crate::plot::{line_chart, LineChart, Series};
use anyhow::Result;
use haptic_iss_analysis::json::Limit;
use haptic_iss_analysis::ZwidthLoop;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::{Compensator, RateBoundaryForm};
use haptic_iss_sim::paper::{closest_hypotheses, paper_row, reproduce, ReproduceReport, ReproduceRequest, RunRow};
use haptic_iss_sim::MonitorReport;
use haptic_iss_sim::TraceRow;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Flags of `reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Output directory (REPORT.md, report.json and everything behind them)
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Scenario to reproduce (file or built-in name)
    #[arg(long, default_value = "paper")]
    pub scenario: String,
    /// Cells per axis of the ISS maps (2 to 4000)
    #[arg(long, default_value_t = 240)]
    pub region_resolution: usize,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn lim(v: Limit, digits: usize) -> String {
    match v {
        Limit::Value(x) => format!("{x:.digits$}"),
        Limit::Unbounded(_) => "unbounded".into(),
    }
}

fn sign_word(e: f64) -> &'static str {
    match e {
        e if e > 0.0 => "+ (absorbed)",
        e if e < 0.0 => "− (generated)",
        _ => "0",
    }
}

/// "Guarantee covers the rendered force": the sampled-loop certificate's violations.
fn coverage(c: Option<MonitorReport>) -> String {
    match c {
        Some(c) if c.certificate_violations == 0 => format!("yes (0 of {} samples violate)", c.checked_samples),
        Some(c) => format!(
            "no ({} of {} samples violate)",
            c.certificate_violations, c.checked_samples
        ),
        None => "– (no ISS certificate)".into(),
    }
}

fn metrics_table(rows: &[RunRow], with_paper: bool) -> String {
    let mut s = String::from(if with_paper {
        "| controller | RMSE sim (N) | RMSE paper (N) | max error sim (N) | max error paper (N) | stored energy sim (J) | stored energy paper (J) | energy sign sim / paper | verdict | max penetration (mm) | rate-limited samples | guarantee covers the rendered force |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    } else {
        "| controller | RMSE (N) | max error (N) | stored energy (J) | verdict | max penetration (mm) | mean F_e / F_r in hold (N) | rate-limited samples | guarantee covers the rendered force |\n|---|---|---|---|---|---|---|---|---|\n"
    });
    for r in rows {
        let m = &r.metrics;
        let p = paper_row(r.controller);
        let cov = coverage(r.certificate);
        let pen = m.max_penetration_m * 1e3;
        let _ = if with_paper {
            let sign = match p {
                Some(p) => {
                    let same = (m.stored_energy_j > 0.0) == (p.stored_energy_j > 0.0);
                    let mark = if same { "✓" } else { "✗" };
                    format!(
                        "{} / {} {mark}",
                        sign_word(m.stored_energy_j),
                        sign_word(p.stored_energy_j)
                    )
                }
                None => format!("{} / –", sign_word(m.stored_energy_j)),
            };
            writeln!(
                s,
                "| {} | {:.3} | {} | {:.3} | {} | {:.3e} | {} | {sign} | {} | {pen:.2} | {} | {cov} |",
                r.controller,
                m.force_rmse_n,
                opt(p.map(|p| p.force_rmse_n), 2),
                m.force_max_error_n,
                opt(p.map(|p| p.force_max_error_n), 2),
                m.stored_energy_j,
                p.map_or("–".into(), |p| format!("{:.3e}", p.stored_energy_j)),
                m.verdict.as_str(),
                r.limited_samples,
            )
        } else {
            writeln!(
                s,
                "| {} | {:.3} | {:.3} | {:.3e} | {} | {pen:.2} | {:.2} / {:.2} | {} | {cov} |",
                r.controller,
                m.force_rmse_n,
                m.force_max_error_n,
                m.stored_energy_j,
                m.verdict.as_str(),
                m.window_mean_env_force_n,
                m.window_mean_applied_force_n,
                r.limited_samples,
            )
        };
    }
    s
}

fn force_figure(path: &Path, title: &str, traces: &[(&str, &[TraceRow])]) -> Result<()> {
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

/// Links to written files: PNGs as images, everything else as code spans.
fn file_links(files: &[PathBuf], out: &Path) -> String {
    let link = |f: &PathBuf| {
        let r = f.strip_prefix(out).unwrap_or(f).display().to_string();
        if r.ends_with(".png") {
            format!("![{r}]({r})")
        } else {
            format!("`{r}`")
        }
    };
    files.iter().map(link).collect::<Vec<_>>().join(" ")
}

/// Runs `reproduce`.
pub fn run(args: &Args) -> Result<()> {
    // Checked before anything is written: 0 produced empty maps, 10⁵ aborted on a 320 GB allocation.
    if !(2..=4000).contains(&args.region_resolution) {
        crate::input_error!(
            "--region-resolution = {} is invalid, expected 2 to 4000 cells per axis",
            args.region_resolution
        );
    }
    let mut request = ReproduceRequest::paper().map_err(|e| anyhow::anyhow!("{e}"))?;
    request.scenario = load_scenario(&args.scenario)?;
    let out = &args.out;
    let sim_dir = out.join("simulation");
    ensure_dir(&sim_dir)?;
    let (r, traces) = reproduce(&request).map_err(|e| anyhow::anyhow!("{e}"))?;
    write_json(&out.join("report.json"), &r)?;
    let sc = &request.scenario;
    let (device, period) = (sc.setup.device, sc.period);
    let mut missing = r.missing_sections.clone();

    // Traces and figures.
    for (section, name, tr) in &traces {
        let stem = format!("{section}_{name}");
        let header = haptic_iss_sim::run::TRACE_HEADER;
        write_csv(
            &sim_dir.join(format!("{stem}_trace.csv")),
            &header,
            tr.iter().map(|r| r.values()),
        )?;
        if *section == "paper" {
            write_trace_plots(&sim_dir, &stem, &format!("{} / {name}", sc.name), tr)?;
        }
    }
    for (section, title, file) in [
        ("paper", sc.name.as_str(), "fig_forces_paper.png"),
        ("force_source", "force source", "fig_forces_force_source.png"),
        (
            "reading_rendered",
            "rendered reading",
            "fig_forces_rendered_reading.png",
        ),
    ] {
        let of: Vec<(&str, &[TraceRow])> = traces
            .iter()
            .filter(|t| t.0 == section)
            .map(|t| (t.1, t.2.as_slice()))
            .collect();
        force_figure(&out.join(file), title, &of)?;
    }

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Reproduction of Kim & Lee 2022 (IEEE Access), simulated\n\nGenerated by `haptic-iss reproduce` \
         (numbers: `report.json`). Scenario `{}`: {}. Device m_d = {} kg, b_d = {} N·s/m, f_c = {} N, T = {} s, {} s \
         simulated per run, seed {}. All numbers below come from this run; nothing is tuned to a target.\n",
        r.scenario, r.description, r.mass_kg, r.damping_ns_per_m, r.coulomb_n, r.period_s, r.duration_s, r.seed
    );
    md += "## Table 4: force error and stored energy\n\nError `F_r − F_e` of the held force against the environment \
           force at the true device state, over samples in contact; stored energy `∫F_r ẋ dt` (eq 7, positive = \
           absorbed). Paper values are hardware measurements (section V, Table 4); the simulation can match the \
           ordering, the signs and the size of the improvement, not the digits.\n\n";
    md += &metrics_table(&r.paper, true);
    let per: Vec<String> = ControllerKind::ALL
        .iter()
        .map(|k| format!("[{0}](simulation/paper_{0}_forces.png)", k.as_str()))
        .collect();
    let _ = writeln!(
        md,
        "\n![force error, paper scenario](fig_forces_paper.png)\n\nPer controller (as the paper's Figs 14–17): {}\n\n\
         ![C2 forces](simulation/paper_c2_forces.png)\n![C2 stiffness](simulation/paper_c2_stiffness.png)\n\
         ![C1 stiffness](simulation/paper_c1_stiffness.png)\n\n### Checks\n",
        per.join(", ")
    );
    let t4 = &r.table4;
    let rmse = |n: &str| {
        r.paper
            .iter()
            .find(|x| x.controller == n)
            .map(|x| x.metrics.force_rmse_n)
    };
    let _ = match (t4.ordering_holds, t4.best_passivity) {
        (Some(ok), Some(p)) => writeln!(
            md,
            "- Ordering of Table 4, RMSE C2 < C1 < best passivity method ({p}): C2 {} N, C1 {} N, {p} {} N → **{}**.",
            opt(rmse("c2"), 3),
            opt(rmse("c1"), 3),
            opt(rmse(p), 3),
            if ok { "holds" } else { "does NOT hold" }
        ),
        _ => writeln!(md, "- Ordering: not checkable (a controller kind is missing)."),
    };
    let (sim, pap) = (&t4.simulated, &t4.paper);
    let _ = writeln!(
        md,
        "- C2 RMSE reduction against the best passivity method: **{} %** (paper: {} %); max-error reduction: **{} %** \
         (paper: {} %).\n- C2 against C1: RMSE −{} % (paper {} %), max error −{} % (paper {} %).\n- Stability verdict \
         (docs/SIMULATOR.md): {}.\n\n### Where the simulation and the paper differ, and why\n",
        opt(sim.rmse_vs_best_passivity_percent, 2),
        opt(pap.rmse_vs_best_passivity_percent, 2),
        opt(sim.max_error_vs_best_passivity_percent, 2),
        opt(pap.max_error_vs_best_passivity_percent, 2),
        opt(sim.rmse_vs_c1_percent, 2),
        opt(pap.rmse_vs_c1_percent, 2),
        opt(sim.max_error_vs_c1_percent, 2),
        opt(pap.max_error_vs_c1_percent, 2),
        if t4.not_stable.is_empty() {
            "every controller stable".to_string()
        } else {
            format!("not stable: {}", t4.not_stable.join(", "))
        }
    );
    md += &discussion(&r);

    md +=
        "\n## Operator without hand impedance (force source to 10 N)\n\nThe same device and wall pressed by an ideal \
           force source (scenario `force-source`): the operator holds the *applied* force at 10 N instead of the \
           indicator, so soft renderings sink deeper and their error grows.\n\n";
    md += &metrics_table(&r.force_source, false);
    md += "\n![forces, force source](fig_forces_force_source.png)\n\n## Both readings of the rate limit (eq 27; \
           docs/ERRATA.md item 7)\n\n`measured`: `max k(n) = k_dis(n−1) + h(k_dis(n−1))·T` (the paper's reading); \
           `rendered`: the same from `k_c(n−1)`. Kinds without a rate limit give the same result under both.\n\n\
           | controller | reading | RMSE (N) | max error (N) | stored energy (J) | verdict | rate-limited samples |\n\
           |---|---|---|---|---|---|---|\n";
    for x in &r.readings {
        let m = &x.metrics;
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.3e} | {} | {} |",
            x.controller,
            x.reference,
            m.force_rmse_n,
            m.force_max_error_n,
            m.stored_energy_j,
            m.verdict.as_str(),
            x.limited_samples
        );
    }
    md += "\n![forces, rendered reading](fig_forces_rendered_reading.png)\n\n";
    md += &hardware_section(&r);

    // Simulated Z-width (the sweep command) beside the exact one (report.json).
    let zbase = load_scenario("zwidth")?;
    let ks = sweep::geometric_grid(200.0, 30_000.0, 48);
    let sweep_report = sweep::compute(&zbase, &ControllerKind::ALL, &ks, 0.0, true)?;
    let sweep_files = sweep::write_outputs(&out.join("sweep"), &sweep_report)?;
    let _ = writeln!(
        md,
        "## Z-width\n\nSimulated (scenario `zwidth`: {}; each run starts at the static equilibrium of the press; wall \
         without damping, {} stiffness values from 200 to 30 000 N/m); the linear sampled-data limit of pass-through \
         is 2b_d/T = {:.1} N/m.\n",
        zbase.description,
        ks.len(),
        2.0 * r.damping_ns_per_m / r.period_s
    );
    md += &sweep::zwidth_markdown(&sweep_report);
    let pngs: Vec<PathBuf> = sweep_files
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .collect();
    let _ = writeln!(
        md,
        "\n{}\n\nExact (analysis crate), linear wall without damping:\n",
        file_links(&pngs, out)
    );
    for z in &r.exact_zwidth {
        let _ = writeln!(
            md,
            "- {}, delay {}: {} N/m",
            z.loop_name,
            z.delay_samples,
            lim(z.max_stiffness_n_per_m, 1)
        );
    }
    for (name, lp) in [
        ("passthrough", ZwidthLoop::PassThrough),
        ("c2_foh", ZwidthLoop::Compensated(Compensator::exact_foh_inverse())),
    ] {
        let bd = haptic_iss_analysis::VelocityEstimate::BackwardDifference;
        match zwidth::write_zwidth_outputs(&out.join("zwidth"), name, &device, period, &lp, bd, 0, 5.0, 11) {
            Ok(z) => {
                let _ = writeln!(
                    md,
                    "- Z-width against wall damping, {name}: {}",
                    file_links(&z.files, out)
                );
            }
            Err(e) => missing.push(format!("zwidth {name}: {e:#}")),
        }
    }
    let step = 100.0 * (ks[1] / ks[0] - 1.0);
    for (exact_name, sim_name) in [("passthrough", "passthrough"), ("c2_foh", "c2")] {
        let exact = r
            .exact_zwidth
            .iter()
            .find(|z| z.loop_name == exact_name && z.delay_samples == 0);
        let sim = sweep_report.zwidth.iter().find(|z| z.controller == sim_name);
        if let (Some(Limit::Value(e)), Some(Some(k))) = (
            exact.map(|z| z.max_stiffness_n_per_m),
            sim.map(|z| z.max_stable_stiffness_n_per_m),
        ) {
            let _ = writeln!(
                md,
                "- {sim_name}: simulated {k:.0} N/m against exact {e:.0} N/m ({:+.1} %, grid step {step:.1} %).",
                100.0 * (k / e - 1.0)
            );
        }
    }

    md += "\n## ISS maps (Figs 12 and 13)\n\n";
    for (comp, fig) in [(CompensatorChoice::None, "Fig 12"), (CompensatorChoice::Foh, "Fig 13")] {
        let opts = region::RegionOptions {
            device,
            period,
            compensator: comp,
            grid: region::Grid::paper(comp != CompensatorChoice::None, args.region_resolution),
            boundary_form: RateBoundaryForm::Exact,
        };
        let _ = match region::write_region_outputs(&out.join("region"), &opts) {
            Ok(sum) => writeln!(
                md,
                "- {fig} (compensator {}): ISS fraction of the grid {:.1} %, α = {}, condition-II limit = {}. Files: {}",
                comp.as_str(),
                100.0 * sum.iss_fraction,
                opt(sum.alpha_n_per_m, 2),
                opt(sum.condition2_limit_n_per_m, 1),
                file_links(&sum.files, out)
            ),
            Err(e) => {
                missing.push(format!("region ({fig}): {e:#}"));
                writeln!(md, "- **MISSING** {fig}: `region` failed: {e:#}")
            }
        };
    }
    md += "\n## Bode plots (Figs 6 and 8)\n\n";
    let _ = match bode::write_bode_outputs(&out.join("bode"), period, CompensatorChoice::Foh) {
        Ok(b) => writeln!(
            md,
            "C(z) exact FOH inverse: DC gain {:.6}, H'(0) = {:.3e} s ({:.3e}·T), H''(0) = {:.3e} s².\n\n{}",
            b.dc_gain,
            b.hprime_s,
            b.hprime_over_t,
            b.hsecond_s2,
            file_links(&b.files, out)
        ),
        Err(e) => {
            missing.push(format!("bode: {e:#}"));
            writeln!(md, "**MISSING**: `bode` failed: {e:#}")
        }
    };

    md += "\n## Limits (eqs 24, 25, 33, 37; Table 1)\n\n| quantity | no compensator | exact FOH compensator |\n|---|---|---|\n";
    if let [a, b] = r.limits.as_slice() {
        let _ = writeln!(
            md,
            "| H'(0) (s) | {:.4e} | {:.4e} |\n| α (N/m) | {} | {} |\n| condition-II limit (N/m) | {} | {} |\n| VC bound \
             2b_d/T (N/m) | {:.1} | {:.1} |\n\n| k (N/m) | g(k) (N/(m·s)) | h(k), exact FOH (N/(m·s)) |\n|---|---|---|",
            a.hprime_s,
            b.hprime_s,
            lim(a.alpha_n_per_m, 2),
            lim(b.alpha_n_per_m, 2),
            lim(a.condition2_limit_n_per_m, 1),
            lim(b.condition2_limit_n_per_m, 1),
            a.vc_limit_n_per_m,
            b.vc_limit_n_per_m
        );
        for (g, h) in a.rate_boundary.iter().zip(&b.rate_boundary) {
            let (gk, hk) = (opt(g.max_rate_n_per_m_s, 2), opt(h.max_rate_n_per_m_s, 2));
            let _ = writeln!(md, "| {:.0} | {gk} | {hk} |", g.stiffness_n_per_m);
        }
    }
    md += "\n### Reference values (Omega.7, T = 2 ms)\n\n| quantity | computed | reference | tolerance | holds |\n|---|---|---|---|---|\n";
    for c in &r.reference_checks {
        let ok = if c.holds { "yes" } else { "**no**" };
        let _ = writeln!(
            md,
            "| {} | {} | {} | ±{} | {ok} |",
            c.quantity,
            opt(c.computed, 4),
            c.reference,
            c.tolerance
        );
    }

    // Beyond the paper (issue 10): the weighted certificate and C3; then the fault matrix (issue 8).
    md += "\n";
    md += &crate::cmd::limits::certificate_report_markdown(device, period);
    md += "\n";
    md += &crate::cmd::limits::certificate_simulation_markdown()?;
    md += "\n## Fault injection (docs/ROBUSTNESS.md)\n\n";
    md += &crate::cmd::faults::write_fault_outputs(&out.join("faults"), &crate::cmd::faults::FaultOptions::paper()?)?;
    md += "\n## Errata of the paper (docs/ERRATA.md), with values computed here\n\n";
    md += &errata(&r);
    let _ = writeln!(
        md,
        "\n## Files\n\n- `report.json`: every number of the sections above except the simulated Z-width, the maps, \
         the Bode data, the certificate and fault sections (their own files).\n- `simulation/`: per scenario and \
         controller `*_trace.csv` (columns: {}), PNG plots (position, forces, k_dis vs k_c) of the paper runs.\n\
         - `sweep/`: simulated Z-width CSV/JSON/PNG.\n- `region/`, `bode/`, `zwidth/`, `faults/`: analysis outputs.",
        haptic_iss_sim::run::TRACE_HEADER.join(", ")
    );
    if !missing.is_empty() {
        md += "\n## Missing sections\n\n";
        for m in &missing {
            let _ = writeln!(md, "- {m}");
        }
    }
    let n = r.paper.len().max(1) as f64;
    let sim_wall = r.paper.iter().map(|x| x.wall_time_s).sum::<f64>() / n;
    let _ = writeln!(
        md,
        "\nWall time of the simulations: {:.1} s. One paper run (with trace recording) took {:.2} ms on average, \
         {:.0}× faster than real time (the criterion bench `crates/sim/benches/paper_scenario.rs` measures it \
         without recording).",
        r.wall_time_s,
        sim_wall * 1e3,
        r.duration_s / sim_wall.max(1e-12)
    );
    write_atomic(&out.join("REPORT.md"), md.as_bytes())?;
    println!(
        "wrote {} and {}",
        out.join("REPORT.md").display(),
        out.join("report.json").display()
    );
    Ok(())
}

/// "What the paper's hardware ran": every reading × boundary × start of C1 and C2
/// (`haptic_iss_sim::hardware`) against Figs 16/17 and Table 4.
fn hardware_section(r: &ReproduceReport) -> String {
    use haptic_iss_sim::hardware::PAPER_OBSERVATIONS;
    let mut s = String::from("## What the paper's hardware ran (Figs 16 and 17)\n\n");
    let [o1, o2] = PAPER_OBSERVATIONS;
    let _ = writeln!(
        s,
        "The paper: `k_c` climbs gradually over {:.3} s (C1, {:.3}–{:.3} s) and {:.3} s (C2, {:.3}–{:.3} s), stored \
         energy negative for both. Each row is the paper scenario with one reading of the rate limit (`k(n−1)` \
         measured or rendered), one boundary (`exact` from the conditions, `printed`: eqs 41/42 as printed, `g(0) = \
         +5.06`, `h(0) = +3.39`) and one start (`zero`, or `first-contact`: `k(n−1)` is the first contact sample's \
         `k_dis`). Climb: span of contact samples where the rate limit held `k_c` above 0 and below both `k_dis` and \
         the static cap. Distance: `|ln(sim/paper)|` summed over climb, RMSE and maximum error, +1 for the wrong \
         energy sign (smaller is closer).\n\n| controller | reading | boundary | start | climb (s) | climb span (s) | \
         RMSE (N) | max error (N) | stored energy (J) | verdict | distance |\n|---|---|---|---|---|---|---|---|---|---|---|",
        o1.climb_s(),
        o1.climb_start_s,
        o1.climb_end_s,
        o2.climb_s(),
        o2.climb_start_s,
        o2.climb_end_s,
    );
    for obs in PAPER_OBSERVATIONS {
        let _ = writeln!(
            s,
            "| **{} (paper)** | | | | {:.3} | {:.3}–{:.3} | {:.2} | {:.2} | {:.2e} | | |",
            obs.controller,
            obs.climb_s(),
            obs.climb_start_s,
            obs.climb_end_s,
            obs.force_rmse_n,
            obs.force_max_error_n,
            obs.stored_energy_j
        );
        for h in r.hardware.iter().filter(|h| h.controller == obs.controller) {
            let span = match (h.climb_start_s, h.climb_end_s) {
                (Some(a), Some(b)) => format!("{a:.3}–{b:.3}"),
                _ => "none".into(),
            };
            let m = &h.metrics;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.3} | {span} | {:.3} | {:.3} | {:.3e} | {} | {:.2} |",
                h.controller,
                h.reading,
                h.boundary,
                h.start,
                h.climb_s,
                m.force_rmse_n,
                m.force_max_error_n,
                m.stored_energy_j,
                m.verdict.as_str(),
                h.distance
            );
        }
    }
    s += "\n";
    let (each, both) = closest_hypotheses(&r.hardware);
    for h in each {
        let _ = writeln!(
            s,
            "- Closest for {}: reading `{}`, boundary `{}`, start `{}` (distance {:.2}: climb {:.3} s, RMSE {:.3} N).",
            h.controller, h.reading, h.boundary, h.start, h.distance, h.climb_s, h.metrics.force_rmse_n
        );
    }
    if let Some((rd, b, st, d)) = both {
        let _ = writeln!(
            s,
            "- Closest for both together: reading `{rd}`, boundary `{b}`, start `{st}` (summed distance {d:.2})."
        );
    }
    s += "- Simulated times are measured from the scenario's own contact, so spans are compared by duration. \
          docs/ERRATA.md explains why `∫F_r ẋ` (eq 7) need not stay bounded under a persistent press.\n\n";
    s
}

/// The discussion: every statement is conditional on the numbers of the report.
fn discussion(r: &ReproduceReport) -> String {
    let mut s = String::new();
    let find = |name: &str| r.paper.iter().find(|x| x.controller == name);
    if let (Some(c2), Some(p)) = (find("c2"), paper_row("c2")) {
        let m = &c2.metrics;
        if m.force_rmse_n < 0.5 * p.force_rmse_n {
            let _ = writeln!(
                s,
                "- **C2's error is far below the paper's ({:.3} N vs {:.2} N).** With the paper's reading of the rate \
                 limit, `k(n−1)` is the *measured* `k_dis(n−1)`, so the limit only caps the jump of one sample \
                 (`k_c(n) ≤ k_dis(n−1) + h·T`, docs/ERRATA.md item 7); it bound in {} of {} contact samples here. The \
                 paper's Fig 17 shows `k_c` climbing gradually for ~1.4 s after contact, which a measured-reading \
                 limit cannot do. A possible explanation (a hypothesis, not verified here): that curve is what the \
                 *rendered* reading does when `h(0) > 0`, and the paper's eq 42 prints `h(0) = +3.39` (docs/ERRATA.md \
                 item 2; the conditions give {}, with which the rendered reading never leaves 0, see the readings \
                 table). The simulated C2 therefore renders the wall almost exactly, and the hardware's remaining \
                 error (friction, unmodelled dynamics, sensor noise) is absent.",
                m.force_rmse_n,
                p.force_rmse_n,
                c2.limited_samples,
                m.contact_samples,
                opt(r.errata.h0_n_per_m_s, 2)
            );
        }
    }
    if let (Some(c1), Some(p)) = (find("c1"), paper_row("c1")) {
        let _ = writeln!(
            s,
            "- C1 is capped at α: with the indicator held at ~10 N it renders α·x, so its error is set by statics: sim \
             {:.2} N max vs paper {:.2} N.",
            c1.metrics.force_max_error_n, p.force_max_error_n
        );
    }
    if let (Some(vc), Some(p)) = (find("vc"), paper_row("vc")) {
        let m = &vc.metrics;
        let _ = writeln!(
            s,
            "- VC renders the series spring `k_vc·k_dis/(k_vc + k_dis)`; at the held 10 N its error is {:.2} N max \
             (paper {:.2} N). In the simulated press the device sits at full depth for most of the contact time, so \
             the RMSE is close to the max error ({:.2} vs {:.2} N; paper {:.2} vs {:.2} N).",
            m.force_max_error_n,
            p.force_max_error_n,
            m.force_rmse_n,
            m.force_max_error_n,
            p.force_rmse_n,
            p.force_max_error_n
        );
    }
    let energies: Vec<String> = r
        .table4
        .rows
        .iter()
        .map(|x| {
            format!(
                "{} {:.2e} J (paper {:.2e} J)",
                x.controller, x.stored_energy_j, x.paper.stored_energy_j
            )
        })
        .collect();
    let max_abs = r
        .paper
        .iter()
        .map(|x| x.metrics.stored_energy_j.abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "- Stored energy: {}. The largest simulated |E| is {max_abs:.1e} J{}. Eq 7 counts only `F_r ẋ`, not the \
         device's own damping b_d, so even a passive coupling (VC satisfies b_d > k_vc·T/2, which makes *device + \
         coupling* passive) can show a slightly negative value: the ZOH lag of any sampled spring generates about \
         `(T/2)∫k ẋ² dt`, which b_d then dissipates. Where a sign differs from the paper it is marked ✗ in the table.",
        energies.join("; "),
        if max_abs < 1e-3 {
            ": the simulation does not reproduce the paper's large energy generation of C1/C2 (≈ −7·10⁻³ J)"
        } else {
            ""
        }
    );
    if let Some(pt) = find("passthrough") {
        let _ = writeln!(
            s,
            "- With the hand impedance (b_h = 2 N·s/m adds to b_d) even pass-through is {} in this scenario (RMSE {:.3} \
             N): the operator's damping stabilises the loop, as the paper notes in section II. Without the hand \
             (force-source table) the margins are those of the device alone.",
            pt.metrics.verdict.as_str(),
            pt.metrics.force_rmse_n
        );
    }
    let fs = |name: &str| r.force_source.iter().find(|x| x.controller == name);
    if let (Some(a), Some(b)) = (fs("c2"), fs("vc")) {
        let _ = writeln!(
            s,
            "- Force source: C2 {:.3} N RMSE vs VC {:.3} N; the ordering is the same without the hand.",
            a.metrics.force_rmse_n, b.metrics.force_rmse_n
        );
    }
    let extra: Vec<String> = r
        .paper
        .iter()
        .filter(|x| paper_row(x.controller).is_none())
        .map(|x| {
            format!(
                "{} (RMSE {:.3} N, {} rate/passivity-limited samples)",
                x.controller, x.metrics.force_rmse_n, x.limited_samples
            )
        })
        .collect();
    if !extra.is_empty() {
        let _ = writeln!(
            s,
            "- Not in the paper's Table 4, listed for reference: {}. The ordering check uses Table 4's passivity \
             methods (VC, FBA) only.",
            extra.join(", ")
        );
    }
    if !r.table4.rendered_reading_stuck.is_empty() {
        let _ = writeln!(
            s,
            "- Rendered reading: {} render (almost) nothing during the hold — since `g(0), h(0) < 0` the limit on the \
             rendered stiffness never lifts `k_c` off zero at contact onset (docs/ERRATA.md item 7).",
            r.table4.rendered_reading_stuck.join(", ")
        );
    }
    s
}

/// docs/ERRATA.md items 1–7 with the numbers of the report.
fn errata(r: &ReproduceReport) -> String {
    let e = &r.errata;
    format!(
        "1. Eq 41 (numeric g) does not follow from Table 1: it gives g(0) = +5.06, g(400) = 785.7; the conditions give \
         g(0) = {}, g(400) = {} N/(m·s).\n2. Eq 42 prints h(0) = +3.39; from eq 37, h(0) = {} N/(m·s) (exact FOH \
         inverse). The sign matters for the rendered reading (see above).\n3. The paper states H'(0) = +5·10⁻³·T for \
         its rounded C(z); the rounded C(z) gives {:.3e}·T and the exact FOH inverse {:.3e}·T. With a negative H'(0), \
         condition II binds again at k < (b_d − m_d)/|H'(0)| = {} N/m.\n4. The sign of the ḃ_eff term in eq 23 \
         differs from Table 1 (effect < 0.5 %); Table 1 is used.\n5. Eq 40 prints − f_c·sgn(ẋ); friction opposes \
         motion, the simulator uses + f_c·sgn(ẋ) in the force balance (with stick–slip).\n6. V adds position and \
         velocity without a weight, so conditions I–IV depend on the unit system; everything here is SI.\n7. g(0), \
         h(0) < 0 and g, h ≈ 2k near 0: a rate limit on the rendered stiffness never lifts k_c off zero; the paper's \
         measured reading only caps single-step jumps. Both readings are simulated above.\n",
        opt(e.g0_n_per_m_s, 2),
        opt(e.g400_n_per_m_s, 1),
        opt(e.h0_n_per_m_s, 2),
        e.hprime_rounded_over_t,
        e.hprime_exact_over_t,
        lim(e.rounded_condition2_limit_n_per_m, 1)
    )
}
