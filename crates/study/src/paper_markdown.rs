//! REPORT.md's sections that are text of the [`ReproduceReport`] alone: the metrics
//! tables with the "guarantee covers the rendered force" column, the checks of Table 4,
//! the force-source and rate-limit-reading sections, the limits and reference values,
//! the hardware hypotheses, the discussion and the errata with the report's numbers. A library
//! function, so that every front-end writes the same report from the same record.

use crate::paper::{closest_hypotheses, paper_row, ReproduceReport, RunRow};
use haptic_iss_analysis::json::Limit;
use haptic_iss_sim::MonitorReport;
use std::fmt::Write as _;

/// A number with `digits` decimals, `unbounded` when infinite, or `–` when absent.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        // An infinite limit (a compensated loop's α and condition II), as `region` says it.
        Some(_) => "unbounded".into(),
        None => "–".into(),
    }
}

/// A limit with `digits` decimals, or `unbounded`.
pub fn lim(v: Limit, digits: usize) -> String {
    match v {
        Limit::Value(x) => format!("{x:.digits$}"),
        Limit::Unbounded(_) => "unbounded".into(),
    }
}

/// [`lim`] of a limit that may not exist: "none" when no stiffness satisfies it.
pub fn lim_or_none(v: Option<Limit>, digits: usize) -> String {
    v.map_or_else(|| "none".into(), |v| lim(v, digits))
}

fn sign_word(e: f64) -> &'static str {
    match e {
        e if e > 0.0 => "+ (absorbed)",
        e if e < 0.0 => "− (generated)",
        _ => "0",
    }
}

/// `v` to 6 significant digits, in fixed notation (a reference check's computed value
/// beside its reference: −0.00574713 against −0.00575, not −0.0057).
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (5 - libm::floor(libm::log10(v.abs())) as i32).max(0) as usize;
    format!("{v:.decimals$}")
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

/// The metrics table of runs, beside the paper's Table 4 when `with_paper`.
pub fn metrics_table(rows: &[RunRow], with_paper: bool) -> String {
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

/// The heading and introduction of Table 4's section.
pub const TABLE4_INTRO: &str = "## Table 4: force error and stored energy\n\nError `F_r − F_e` of the held force \
    against the environment force at the true device state, over samples in contact; stored energy `∫F_r ẋ dt` (eq 7, \
    positive = absorbed). Paper values are hardware measurements (section V, Table 4); the simulation can match the \
    ordering, the signs and the size of the improvement, not the digits, and the checks below say which it does. \
    The last column is the sampled-loop certificate's monitor (docs/CERTIFICATE.md): a contact sample violates it \
    where the rendered stiffness is not certified, 0 included (the free device, whose position integrates the force, \
    is not ISS), though a stiffness of 0 renders no force.\n\n";

/// The exact Z-width of loop `name` without delay, N/m, to `digits` decimals (`–` when
/// the report has no such row).
fn exact_zwidth(r: &ReproduceReport, name: &str, digits: usize) -> String {
    r.exact_zwidth
        .iter()
        .find(|z| z.loop_name == name && z.delay_samples == 0)
        .map_or("–".to_string(), |z| lim(z.max_stiffness_n_per_m, digits))
}

/// The heading and introduction of the simulated Z-width section: the sweep's scenario
/// (`description`, `points` walls from 200 to 30 000 N/m) and pass-through's bounds.
pub fn zwidth_intro(r: &ReproduceReport, description: &str, points: usize) -> String {
    let exact = exact_zwidth(r, "passthrough", 1);
    format!(
        "## Z-width\n\nSimulated (scenario `zwidth`: {description}; each run starts at the static equilibrium of the \
         press; wall without damping, {points} stiffness values from 200 to 30 000 N/m). Pass-through's first-order \
         passivity bound is 2b_d/T = {:.1} N/m, its exact Z-width {exact} N/m (below). A controller that limits what \
         it renders (VC, FBA, C1–C4) can be stable on every wall by rendering less than `k_e`: \"stable\" is the \
         simulator's verdict, and each wall's force error is in `sweep/sweep.csv`.\n\n",
        2.0 * r.damping_ns_per_m / r.period_s
    )
}

/// The checks under Table 4: the ordering C2 < C1 < the best passivity method, the
/// reductions against the paper's, and the stability verdicts; ends with the heading of
/// the discussion ([`discussion`]).
pub fn table4_checks(r: &ReproduceReport) -> String {
    let mut md = String::new();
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
         (paper: {} %).\n- C2 against C1: RMSE reduction {} % (paper {} %), max-error reduction {} % (paper {} %).\n- \
         Stored-energy signs as the paper's: {} of {}.\n- Stability verdict (docs/SIMULATOR.md): {}.\n\n{}### Where \
         the simulation and the paper differ, and why\n",
        opt(sim.rmse_vs_best_passivity_percent, 2),
        opt(pap.rmse_vs_best_passivity_percent, 2),
        opt(sim.max_error_vs_best_passivity_percent, 2),
        opt(pap.max_error_vs_best_passivity_percent, 2),
        opt(sim.rmse_vs_c1_percent, 2),
        opt(pap.rmse_vs_c1_percent, 2),
        opt(sim.max_error_vs_c1_percent, 2),
        opt(pap.max_error_vs_c1_percent, 2),
        t4.rows.iter().filter(|x| x.energy_sign_matches).count(),
        t4.rows.len(),
        if t4.not_stable.is_empty() {
            "every controller stable".to_string()
        } else {
            format!("not stable: {}", t4.not_stable.join(", "))
        },
        reproduced(t4)
    );
    md
}

/// What of Table 4 the simulation reproduces: the ordering, and whether the signs and the
/// size of the improvement do too. The size is C2's RMSE as a fraction of the best
/// passivity method's (what a reduction leaves), reproduced within a factor of 2 of the
/// paper's: reductions of 99.9 % and 86 % leave 0.1 % and 14 %, not the same size.
fn reproduced(t4: &crate::paper::Table4Checks) -> String {
    let signs = t4.rows.iter().all(|x| x.energy_sign_matches);
    let size = match (
        t4.simulated.rmse_vs_best_passivity_percent,
        t4.paper.rmse_vs_best_passivity_percent,
    ) {
        (Some(a), Some(b)) if b < 100.0 => (0.5..=2.0).contains(&((100.0 - a) / (100.0 - b))),
        _ => false,
    };
    let ordering = t4.ordering_holds == Some(true);
    format!(
        "So this run reproduces {}; {}.\n\n",
        if ordering {
            "Table 4's ordering"
        } else {
            "not even Table 4's ordering"
        },
        match (signs, size) {
            (true, true) => "the energy signs and the size of the improvement too".to_string(),
            (true, false) => "the energy signs, but not the size of the improvement (why: below)".to_string(),
            (false, true) => "the size of the improvement, but not every energy sign (why: below)".to_string(),
            (false, false) => "neither every energy sign nor the size of the improvement (why: below)".to_string(),
        }
    )
}

/// The force-source section (scenario `force-source`): its heading, text and metrics table.
pub fn force_source_section(r: &ReproduceReport) -> String {
    let mut md = String::new();
    md +=
        "\n## Operator without hand impedance (force source to 10 N)\n\nThe same device and wall pressed by an ideal \
           force source (scenario `force-source`): the operator holds the *applied* force at 10 N instead of the \
           indicator, so soft renderings sink deeper and their error grows.\n\n";
    md += &metrics_table(&r.force_source, false);
    md
}

/// Both readings of the rate limit (eq 27, docs/ERRATA.md item 7): heading, text and table.
pub fn readings_section(r: &ReproduceReport) -> String {
    let mut md = String::new();
    md += "## Both readings of the rate limit (eq 27; \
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
    md
}

/// The limits of eqs 24, 25, 33, 37 (Table 1) for both compensators, g(k) and h(k), and
/// the reference values with their checks.
pub fn limits_section(r: &ReproduceReport) -> String {
    let mut md = String::new();
    md += "\n## Limits (eqs 24, 25, 33, 37; Table 1)\n\n| quantity | no compensator | exact FOH compensator |\n|---|---|---|\n";
    if let [a, b] = r.limits.as_slice() {
        let _ = writeln!(
            md,
            "| H'(0) (s) | {:.4e} | {:.4e} |\n| α (N/m) | {} | {} |\n| condition-II limit (N/m) | {} | {} |\n| VC bound \
             2b_d/T (N/m) | {:.1} | {:.1} |\n\n| k (N/m) | g(k) (N/(m·s)) | h(k), exact FOH (N/(m·s)) |\n|---|---|---|",
            a.hprime_s,
            b.hprime_s,
            lim_or_none(a.alpha_n_per_m, 2),
            lim_or_none(b.alpha_n_per_m, 2),
            lim_or_none(a.condition2_limit_n_per_m, 1),
            lim_or_none(b.condition2_limit_n_per_m, 1),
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
            c.computed.map_or("–".to_string(), significant),
            c.reference,
            c.tolerance
        );
    }

    md
}

/// "What the paper's hardware ran": every reading × boundary × start of C1 and C2
/// (`haptic_iss_study::hardware`) against Figs 16/17 and Table 4.
pub fn hardware_section(r: &ReproduceReport) -> String {
    use crate::hardware::PAPER_OBSERVATIONS;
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
pub fn discussion(r: &ReproduceReport) -> String {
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
                 table). The simulated C2 therefore renders the wall almost exactly; what the hardware adds beyond \
                 the modelled Coulomb friction and 10 µm encoder (unmodelled dynamics, a real hand, amplifier and \
                 sensor effects) is absent.",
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
            "- VC couples the device to a proxy on the wall through its spring `k_vc` (docs/BASELINES.md): the proxy \
             sits where `k_vc·(x − p)` balances the wall's force at `p`, so the wall is rendered softer; at the held \
             10 N its error is {:.2} N max \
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
    let fs = |name: &str| r.force_source.iter().find(|x| x.controller == name);
    if let (Some(pt), Some(pt_fs)) = (find("passthrough"), fs("passthrough")) {
        let _ = writeln!(
            s,
            "- Pass-through is {} in this scenario (RMSE {:.3} N) and {} without the hand (force-source table, RMSE \
             {:.3} N){}",
            pt.metrics.verdict.as_str(),
            pt.metrics.force_rmse_n,
            pt_fs.metrics.verdict.as_str(),
            pt_fs.metrics.force_rmse_n,
            if pt_fs.metrics.verdict == pt.metrics.verdict {
                ": the hand's damping (b_h = 2 N·s/m) is not what decides it here."
            } else {
                ": the hand's damping (b_h = 2 N·s/m, added to b_d) makes the difference, as the paper notes in \
                 section II."
            }
        );
    }
    if let Some(tdpa) = find("tdpa").filter(|t| t.limited_samples == 0) {
        let _ = writeln!(
            s,
            "- TDPA's observer never acted here (0 limited samples; RMSE {:.3} N, as pass-through): the textbook \
             observer pairs each force with the backward-difference velocity of the same sample, which books a held \
             spring as dissipated energy (docs/BASELINES.md), so it sees no deficit to remove.",
            tdpa.metrics.force_rmse_n
        );
    }
    let _ = writeln!(
        s,
        "- The simulated C2 uses the exact FOH inverse (`H'(0) = 0`, exact Z-width {} N/m), not the paper's rounded \
         C(z) of eq 32 (`H'(0) = {:.3e}·T`, {} N/m); the limits and Bode sections give both.",
        exact_zwidth(r, "c2_foh", 0),
        r.errata.hprime_rounded_over_t,
        exact_zwidth(r, "c2_foh_rounded", 0)
    );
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
pub fn errata(r: &ReproduceReport) -> String {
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

#[cfg(test)]
mod tests {
    use super::significant;

    /// Six significant digits whatever the size: a reference check's computed value
    /// must show the digits its tolerance is about.
    #[test]
    fn significant_keeps_six_digits() {
        assert_eq!(significant(-0.005747126436781602), "-0.00574713");
        assert_eq!(significant(739.639290281244), "739.639");
        assert_eq!(significant(21869.624921079543), "21869.6");
        assert_eq!(significant(1234567.8), "1234568");
        assert_eq!(significant(0.0), "0");
    }
}
