//! The paper's results as one library call (`haptic-iss reproduce`, which renders
//! `REPORT.md` and the figures from the returned record and writes it as `report.json`).
//!
//! [`reproduce`] runs the paper's scenario and the force-source variant for every
//! controller, both readings of the rate limit (docs/ERRATA.md item 7) and the hardware
//! hypotheses of [`crate::hardware`]; compares the runs with Table 4 of the paper
//! ([`PAPER_TABLE4`]: ordering, energy signs, the size of the improvement); computes
//! the ISS limits (α of eq 25, the condition-II limit, `g(k)`/`h(k)` of eqs 24/37), the
//! exact Z-width and the errata's numbers; and checks each against the paper's
//! reference values ([`REFERENCE_VALUES`]) with a stated tolerance. Nothing is tuned:
//! the scenarios are the built-in `paper` and `force-source` (docs/SIMULATOR.md).
//! Key table: docs/SCHEMAS.md, `reproduce`.

use crate::hardware::{best, best_combined, hypotheses, Hypothesis};
use haptic_iss_analysis::json::Limit;
use haptic_iss_analysis::zwidth::{max_stable_stiffness_n_per_m, ZwidthLoop};
use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_core::iss::virtual_coupling_limit;
use haptic_iss_core::{Compensator, IssModel, RateBoundaryForm, SCHEMA_VERSION};
use haptic_iss_sim::monitor::MonitorReport;
use haptic_iss_sim::run::{Outcome, TraceRow};
use haptic_iss_sim::scenario::{ReferenceToml, ScenarioError, ValidScenario};
use haptic_iss_sim::{Metrics, Verdict};
use serde::Serialize;
use std::time::Instant;

/// One row of the paper's Table 4 (hardware measurements, section V).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table4Row {
    /// Controller name as in [`ControllerKind::as_str`].
    pub controller: &'static str,
    /// RMSE of the rendered force against the environment force, N.
    pub force_rmse_n: f64,
    /// Largest error, N.
    pub force_max_error_n: f64,
    /// Stored energy `∫F_r ẋ dt` (eq 7), J; positive = absorbed.
    pub stored_energy_j: f64,
}

/// Table 4 of the paper.
pub const PAPER_TABLE4: [Table4Row; 4] = [
    Table4Row {
        controller: "vc",
        force_rmse_n: 3.26,
        force_max_error_n: 4.88,
        stored_energy_j: 9.59e-5,
    },
    Table4Row {
        controller: "fba",
        force_rmse_n: 3.02,
        force_max_error_n: 4.79,
        stored_energy_j: 1.09e-4,
    },
    Table4Row {
        controller: "c1",
        force_rmse_n: 1.95,
        force_max_error_n: 3.03,
        stored_energy_j: -6.72e-3,
    },
    Table4Row {
        controller: "c2",
        force_rmse_n: 0.43,
        force_max_error_n: 2.40,
        stored_energy_j: -8.20e-3,
    },
];

/// The passivity methods of Table 4 (TDPA is simulated and listed, but is not in the table).
pub const PASSIVITY_METHODS: [&str; 2] = ["vc", "fba"];

/// Table 4's row of `controller`.
pub fn paper_row(controller: &str) -> Option<Table4Row> {
    PAPER_TABLE4.iter().copied().find(|r| r.controller == controller)
}

/// What to reproduce.
#[derive(Debug, Clone)]
pub struct ReproduceRequest {
    /// The paper's scenario (hand impedance pressing to 10 N).
    pub scenario: ValidScenario,
    /// The same wall pressed by an ideal force source.
    pub force_source: ValidScenario,
    /// Keep every run's trace (for figures and CSVs).
    pub record_traces: bool,
}

impl ReproduceRequest {
    /// The built-in `paper` and `force-source` scenarios, with traces.
    pub fn paper() -> Result<Self, ScenarioError> {
        Ok(Self {
            scenario: ValidScenario::builtin("paper")?,
            force_source: ValidScenario::builtin("force-source")?,
            record_traces: true,
        })
    }
}

/// One simulated controller run.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    /// Controller name.
    pub controller: &'static str,
    /// Reading of the rate limit: `measured` or `rendered`.
    pub reference: &'static str,
    /// The run's metrics.
    pub metrics: Metrics,
    /// Contact samples where the rendered stiffness was below the measured one.
    pub limited_samples: u64,
    /// Wall-clock time of the run (with trace recording), s.
    pub wall_time_s: f64,
    /// The sampled-loop certificate's monitor; `null` for a controller without an ISS certificate.
    pub certificate: Option<MonitorReport>,
}

/// A simulated run of Table 4 beside the paper's.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Table4Comparison {
    /// Controller name.
    pub controller: &'static str,
    /// The paper's row.
    pub paper: Table4Row,
    /// Simulated RMSE, N.
    pub force_rmse_n: f64,
    /// Simulated largest error, N.
    pub force_max_error_n: f64,
    /// Simulated stored energy, J.
    pub stored_energy_j: f64,
    /// The simulated energy has the paper's sign.
    pub energy_sign_matches: bool,
}

/// Reductions of C2's error, percent: `100·(1 − C2/other)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reductions {
    /// C2's RMSE against the passivity method with the lowest RMSE.
    pub rmse_vs_best_passivity_percent: Option<f64>,
    /// C2's largest error against the same method.
    pub max_error_vs_best_passivity_percent: Option<f64>,
    /// C2's RMSE against C1's.
    pub rmse_vs_c1_percent: Option<f64>,
    /// C2's largest error against C1's.
    pub max_error_vs_c1_percent: Option<f64>,
}

/// The checks of Table 4: what a simulation can match (ordering, signs, size of the improvement).
#[derive(Debug, Clone, Serialize)]
pub struct Table4Checks {
    /// Per controller of Table 4.
    pub rows: Vec<Table4Comparison>,
    /// The passivity method (VC or FBA) with the lowest simulated RMSE; `null` if neither ran.
    pub best_passivity: Option<&'static str>,
    /// RMSE C2 < C1 < best passivity method; `null` when a controller is missing.
    pub ordering_holds: Option<bool>,
    /// Simulated reductions.
    pub simulated: Reductions,
    /// The same reductions from the paper's Table 4 (85.76 %, 49.90 %, 77.95 %, 20.79 %).
    pub paper: Reductions,
    /// Controllers whose verdict is not `stable`.
    pub not_stable: Vec<&'static str>,
    /// Controllers that render (almost) nothing during the hold with the rendered reading
    /// (mean applied force below 5 % of the environment's).
    pub rendered_reading_stuck: Vec<&'static str>,
}

/// ISS limits of one compensator choice.
#[derive(Debug, Clone, Serialize)]
pub struct LimitsRow {
    /// `none` or `foh` (the exact FOH inverse).
    pub compensator: &'static str,
    /// `H'(0)`, s (eq 33).
    pub hprime_s: f64,
    /// α (eq 25: condition III at k̇ = 0), N/m, `"unbounded"`, or `null` when no
    /// stiffness is certified.
    pub alpha_n_per_m: Option<Limit>,
    /// Condition-II limit, N/m, `"unbounded"`, or `null` when no stiffness satisfies it.
    pub condition2_limit_n_per_m: Option<Limit>,
    /// Virtual coupling's passivity bound `2b_d/T`, N/m.
    pub vc_limit_n_per_m: f64,
    /// `g(k)` (no compensator, eq 24) or `h(k)` (eq 37), N/(m·s), at [`LIMIT_STIFFNESSES_N_PER_M`];
    /// `null` where no rate keeps the conditions.
    pub rate_boundary: Vec<RatePoint>,
}

/// One point of a rate boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatePoint {
    /// k, N/m.
    pub stiffness_n_per_m: f64,
    /// Largest k̇, N/(m·s); `null` where the boundary does not exist.
    pub max_rate_n_per_m_s: Option<f64>,
}

/// The stiffnesses at which `g` and `h` are reported (the paper's Fig 12 range).
pub const LIMIT_STIFFNESSES_N_PER_M: [f64; 5] = [0.0, 100.0, 200.0, 300.0, 400.0];

/// Exact Z-width of one loop (linear wall without damping).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZwidthRow {
    /// `passthrough`, `c2_foh` (exact FOH inverse) or `c2_foh_rounded` (eq 32's rounding).
    pub loop_name: &'static str,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// Largest stable wall stiffness, N/m, or `"unbounded"` within the search range.
    pub max_stiffness_n_per_m: Limit,
}

/// The errata (docs/ERRATA.md) with the values computed here.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrataNumbers {
    /// Item 1: `g(0)` from the conditions, N/(m·s) (eq 41 prints +5.06).
    pub g0_n_per_m_s: Option<f64>,
    /// Item 1: `g(400)`, N/(m·s) (eq 41 gives 785.7).
    pub g400_n_per_m_s: Option<f64>,
    /// Item 2: `h(0)` with the exact FOH inverse, N/(m·s) (eq 42 prints +3.39).
    pub h0_n_per_m_s: Option<f64>,
    /// Item 3: `H'(0)/T` of the rounded C(z) of eq 32 (the paper states +5·10⁻³).
    pub hprime_rounded_over_t: f64,
    /// Item 3: `H'(0)/T` of the exact FOH inverse.
    pub hprime_exact_over_t: f64,
    /// Item 3: with the rounded C(z), condition II binds again below `(b_d − m_d)/|H'(0)|`, N/m.
    pub rounded_condition2_limit_n_per_m: Limit,
}

/// A computed number against the paper's (or its re-derived) value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceCheck {
    /// What is compared.
    pub quantity: &'static str,
    /// Computed here; `null` when the quantity does not exist.
    pub computed: Option<f64>,
    /// The reference value.
    pub reference: f64,
    /// Allowed `|computed − reference|` (absolute, in the quantity's unit).
    pub tolerance: f64,
    /// `|computed − reference| ≤ tolerance`.
    pub holds: bool,
}

/// The reference values of the Omega.7 at T = 2 ms, re-derived from Table 1 and eqs 24,
/// 25, 33, 37 (and docs/ERRATA.md items 1–3 where the paper prints other values):
/// `(quantity, value, absolute tolerance)`.
pub const REFERENCE_VALUES: [(&str, f64, f64); 17] = [
    ("condition-II limit 2(b_d − m_d)/T, no compensator (N/m)", 454.0, 0.05),
    ("α (eq 25), no compensator (N/m)", 452.80, 0.005),
    ("g(0) (N/(m·s))", -3.37, 0.02),
    ("g(100) (N/(m·s))", 195.3, 0.98),
    ("g(200) (N/(m·s))", 392.9, 1.96),
    ("g(300) (N/(m·s))", 587.0, 2.94),
    ("g(400) (N/(m·s))", 759.5, 3.80),
    ("h(0), exact FOH inverse (N/(m·s))", -3.38, 0.02),
    ("VC passivity bound 2b_d/T (N/m)", 739.0, 1e-9),
    ("H'(0)/T, exact FOH inverse", 0.0, 1e-6),
    ("H'(0)/T, rounded C(z) of eq 32", -5.75e-3, 0.03e-3),
    ("exact Z-width, pass-through, delay 0 (N/m)", 739.64, 0.74),
    ("exact Z-width, pass-through, delay 1 (N/m)", 246.69, 0.25),
    ("exact Z-width, pass-through, delay 2 (N/m)", 148.13, 0.15),
    ("exact Z-width, exact FOH inverse, delay 0 (N/m)", 21_869.6, 21.9),
    ("exact Z-width, exact FOH inverse, delay 1 (N/m)", 369.41, 0.37),
    ("exact Z-width, rounded C(z), delay 0 (N/m)", 18_795.4, 18.8),
];

/// Everything `REPORT.md` shows, as one record (`report.json`).
#[derive(Debug, Clone, Serialize)]
pub struct ReproduceReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Its description.
    pub description: String,
    /// `m_d`, kg.
    pub mass_kg: f64,
    /// `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// `f_c`, N.
    pub coulomb_n: f64,
    /// T, s.
    pub period_s: f64,
    /// Simulated time per run, s.
    pub duration_s: f64,
    /// Noise seed.
    pub seed: u64,
    /// Every controller on the paper's scenario, the paper's (measured) reading.
    pub paper: Vec<RunRow>,
    /// Every controller pressed by a force source.
    pub force_source: Vec<RunRow>,
    /// Every controller under both readings of the rate limit.
    pub readings: Vec<RunRow>,
    /// Table 4 against the simulation.
    pub table4: Table4Checks,
    /// C1 and C2 under every reading × boundary × start (Figs 16, 17).
    pub hardware: Vec<Hypothesis>,
    /// ISS limits without and with the exact FOH compensator.
    pub limits: Vec<LimitsRow>,
    /// Exact Z-width of the loops of [`REFERENCE_VALUES`].
    pub exact_zwidth: Vec<ZwidthRow>,
    /// The errata's numbers.
    pub errata: ErrataNumbers,
    /// Computed values against the reference values.
    pub reference_checks: Vec<ReferenceCheck>,
    /// Parts that failed, with the reason (the rest of the report is still valid).
    pub missing_sections: Vec<String>,
    /// Wall-clock time of [`reproduce`], s.
    pub wall_time_s: f64,
}

/// A run's trace, kept for figures: `(section, controller, rows)`.
pub type Traces = Vec<(&'static str, &'static str, Vec<TraceRow>)>;

fn reading_name(r: ReferenceToml) -> &'static str {
    match r {
        ReferenceToml::Measured => "measured",
        ReferenceToml::Rendered => "rendered",
    }
}

fn limited_samples(trace: &[TraceRow]) -> u64 {
    let limited = |r: &&TraceRow| {
        r.position_m > 0.0 && r.rendered_stiffness_n_per_m < r.displayed_stiffness_n_per_m * (1.0 - 1e-9) - 1e-9
    };
    trace.iter().filter(limited).count() as u64
}

/// Runs `kind` in `scenario` with the sampled-loop certificate's monitor where it has one.
pub fn run_monitored(
    scenario: &ValidScenario,
    kind: ControllerKind,
    record: bool,
) -> Result<(Outcome, Option<MonitorReport>), ScenarioError> {
    let spec = scenario.controller_spec(kind)?;
    let controller =
        AnyController::from_spec(&spec).map_err(|e| ScenarioError(format!("controller {}: {e}", kind.as_str())))?;
    Ok(haptic_iss_sim::study::run_monitored(
        scenario,
        kind,
        &spec,
        &controller,
        record,
        true,
    ))
}

fn run_all(
    scenario: &ValidScenario,
    section: &'static str,
    request: &ReproduceRequest,
    traces: &mut Traces,
) -> Result<Vec<RunRow>, ScenarioError> {
    let mut rows = Vec::new();
    for kind in ControllerKind::ALL {
        let t0 = Instant::now();
        // Traces are always recorded: the rate-limited count needs them.
        let (out, certificate) = run_monitored(scenario, kind, true)?;
        rows.push(RunRow {
            controller: kind.as_str(),
            reference: reading_name(scenario.controller.reference),
            limited_samples: limited_samples(&out.trace),
            metrics: out.metrics,
            wall_time_s: t0.elapsed().as_secs_f64(),
            certificate,
        });
        if request.record_traces {
            traces.push((section, kind.as_str(), out.trace));
        }
    }
    Ok(rows)
}

/// `100·(1 − a/b)` when `b > 0`.
fn reduction(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(100.0 * (1.0 - a / b)),
        _ => None,
    }
}

/// The reductions of C2's error for a table given as `controller -> (rmse, max error)`.
fn reductions(lookup: impl Fn(&str) -> Option<(f64, f64)>) -> (Reductions, Option<&'static str>) {
    let best = PASSIVITY_METHODS
        .iter()
        .copied()
        .filter_map(|p| lookup(p).map(|v| (p, v)))
        .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
    let c1 = lookup("c1");
    let c2 = lookup("c2");
    let r = Reductions {
        rmse_vs_best_passivity_percent: reduction(c2.map(|v| v.0), best.map(|b| b.1 .0)),
        max_error_vs_best_passivity_percent: reduction(c2.map(|v| v.1), best.map(|b| b.1 .1)),
        rmse_vs_c1_percent: reduction(c2.map(|v| v.0), c1.map(|v| v.0)),
        max_error_vs_c1_percent: reduction(c2.map(|v| v.1), c1.map(|v| v.1)),
    };
    (r, best.map(|b| b.0))
}

/// Compares the paper-scenario runs with Table 4.
pub fn table4_checks(paper: &[RunRow], readings: &[RunRow]) -> Table4Checks {
    let find = |name: &str| paper.iter().find(|r| r.controller == name);
    let sim = |name: &str| find(name).map(|r| (r.metrics.force_rmse_n, r.metrics.force_max_error_n));
    let (simulated, best_passivity) = reductions(sim);
    let (paper_reductions, _) = reductions(|name| paper_row(name).map(|p| (p.force_rmse_n, p.force_max_error_n)));
    let rmse = |name: &str| find(name).map(|r| r.metrics.force_rmse_n);
    let ordering_holds = match (rmse("c2"), rmse("c1"), best_passivity.and_then(rmse)) {
        (Some(c2), Some(c1), Some(p)) => Some(c2 < c1 && c1 < p),
        _ => None,
    };
    let rows = PAPER_TABLE4
        .iter()
        .filter_map(|p| {
            find(p.controller).map(|r| Table4Comparison {
                controller: p.controller,
                paper: *p,
                force_rmse_n: r.metrics.force_rmse_n,
                force_max_error_n: r.metrics.force_max_error_n,
                stored_energy_j: r.metrics.stored_energy_j,
                energy_sign_matches: (r.metrics.stored_energy_j > 0.0) == (p.stored_energy_j > 0.0),
            })
        })
        .collect();
    let stuck = |r: &&RunRow| {
        r.reference == "rendered"
            && r.metrics.window_mean_applied_force_n < 0.05 * r.metrics.window_mean_env_force_n.max(1e-9)
    };
    Table4Checks {
        rows,
        best_passivity,
        ordering_holds,
        simulated,
        paper: paper_reductions,
        not_stable: paper
            .iter()
            .filter(|r| r.metrics.verdict != Verdict::Stable)
            .map(|r| r.controller)
            .collect(),
        rendered_reading_stuck: readings.iter().filter(stuck).map(|r| r.controller).collect(),
    }
}

fn limits_row(scenario: &ValidScenario, compensator: Option<Compensator>) -> Result<LimitsRow, String> {
    let device = scenario.setup.device;
    let period = scenario.period;
    let hprime_s = compensator.map_or(-0.5 * period.seconds(), |c| c.hprime_s(period.seconds()));
    let model = IssModel::new(device, period, hprime_s).map_err(|e| e.to_string())?;
    Ok(LimitsRow {
        compensator: if compensator.is_some() { "foh" } else { "none" },
        hprime_s,
        alpha_n_per_m: model.alpha_n_per_m().map(Limit::from_f64),
        condition2_limit_n_per_m: model.condition2_limit_n_per_m().map(Limit::from_f64),
        vc_limit_n_per_m: virtual_coupling_limit(device, period, 0.0),
        rate_boundary: LIMIT_STIFFNESSES_N_PER_M
            .iter()
            .map(|&k| RatePoint {
                stiffness_n_per_m: k,
                max_rate_n_per_m_s: model.rate_boundary(k, RateBoundaryForm::Exact),
            })
            .collect(),
    })
}

fn exact_zwidth(scenario: &ValidScenario) -> Result<Vec<ZwidthRow>, String> {
    let device = scenario.setup.device;
    let loops = [
        ("passthrough", ZwidthLoop::PassThrough, 0..=2),
        (
            "c2_foh",
            ZwidthLoop::Compensated(Compensator::exact_foh_inverse()),
            0..=1,
        ),
        (
            "c2_foh_rounded",
            ZwidthLoop::Compensated(Compensator::paper_rounded()),
            0..=0,
        ),
    ];
    let mut rows = Vec::new();
    for (loop_name, lp, delays) in loops {
        for delay_samples in delays {
            let k = max_stable_stiffness_n_per_m(&device, scenario.period, &lp, 0.0, delay_samples)
                .map_err(|e| format!("exact Z-width {loop_name}: {e}"))?;
            rows.push(ZwidthRow {
                loop_name,
                delay_samples,
                max_stiffness_n_per_m: Limit::from_f64(k.unwrap_or(f64::INFINITY)),
            });
        }
    }
    Ok(rows)
}

fn errata(scenario: &ValidScenario) -> Result<ErrataNumbers, String> {
    let device = scenario.setup.device;
    let period = scenario.period;
    let t = period.seconds();
    let un = IssModel::uncompensated(device, period);
    let exact = Compensator::exact_foh_inverse();
    let hr = Compensator::paper_rounded().hprime_s(t);
    let foh = IssModel::new(device, period, exact.hprime_s(t)).map_err(|e| e.to_string())?;
    Ok(ErrataNumbers {
        g0_n_per_m_s: un.rate_boundary(0.0, RateBoundaryForm::Exact),
        g400_n_per_m_s: un.rate_boundary(400.0, RateBoundaryForm::Exact),
        h0_n_per_m_s: foh.rate_boundary(0.0, RateBoundaryForm::Exact),
        hprime_rounded_over_t: hr / t,
        hprime_exact_over_t: exact.hprime_s(t) / t,
        rounded_condition2_limit_n_per_m: Limit::from_f64(if hr < 0.0 {
            (device.damping_ns_per_m() - device.mass_kg()) / hr.abs()
        } else {
            f64::INFINITY
        }),
    })
}

/// The computed counterpart of each entry of [`REFERENCE_VALUES`], in the same order.
fn computed_references(limits: &[LimitsRow], zwidth: &[ZwidthRow], errata: &ErrataNumbers) -> Vec<Option<f64>> {
    let finite = |l: Limit| match l {
        Limit::Value(v) => Some(v),
        Limit::Unbounded(_) => None,
    };
    let none = limits.iter().find(|l| l.compensator == "none");
    let g = |k: f64| {
        none.and_then(|l| l.rate_boundary.iter().find(|p| p.stiffness_n_per_m == k))
            .and_then(|p| p.max_rate_n_per_m_s)
    };
    let z = |name: &str, d: usize| {
        zwidth
            .iter()
            .find(|r| r.loop_name == name && r.delay_samples == d)
            .and_then(|r| finite(r.max_stiffness_n_per_m))
    };
    vec![
        none.and_then(|l| l.condition2_limit_n_per_m).and_then(finite),
        none.and_then(|l| l.alpha_n_per_m).and_then(finite),
        g(0.0),
        g(100.0),
        g(200.0),
        g(300.0),
        g(400.0),
        errata.h0_n_per_m_s,
        none.map(|l| l.vc_limit_n_per_m),
        Some(errata.hprime_exact_over_t),
        Some(errata.hprime_rounded_over_t),
        z("passthrough", 0),
        z("passthrough", 1),
        z("passthrough", 2),
        z("c2_foh", 0),
        z("c2_foh", 1),
        z("c2_foh_rounded", 0),
    ]
}

/// Reproduces the paper: see the module documentation. Simulation failures of a section
/// are listed in `missing_sections`; a scenario that cannot build a controller is an error.
pub fn reproduce(request: &ReproduceRequest) -> Result<(ReproduceReport, Traces), ScenarioError> {
    let t0 = Instant::now();
    let sc = &request.scenario;
    let mut traces = Traces::new();
    let mut missing = Vec::new();
    let paper = run_all(sc, "paper", request, &mut traces)?;
    let force_source = run_all(&request.force_source, "force_source", request, &mut traces)?;
    let mut readings = Vec::new();
    for (reference, section) in [
        (ReferenceToml::Measured, "reading_measured"),
        (ReferenceToml::Rendered, "reading_rendered"),
    ] {
        let mut s = sc.clone();
        s.controller.reference = reference;
        readings.extend(run_all(&s, section, request, &mut traces)?);
    }
    let hardware = hypotheses(sc).unwrap_or_else(|e| {
        missing.push(format!("hardware hypotheses: {e}"));
        Vec::new()
    });
    let limits: Vec<LimitsRow> = [None, Some(Compensator::exact_foh_inverse())]
        .into_iter()
        .filter_map(|c| limits_row(sc, c).map_err(|e| missing.push(format!("limits: {e}"))).ok())
        .collect();
    let exact_zwidth = exact_zwidth(sc).unwrap_or_else(|e| {
        missing.push(e);
        Vec::new()
    });
    let errata = errata(sc).map_err(ScenarioError)?;
    let reference_checks = REFERENCE_VALUES
        .iter()
        .zip(computed_references(&limits, &exact_zwidth, &errata))
        .map(|(&(quantity, reference, tolerance), computed)| ReferenceCheck {
            quantity,
            computed,
            reference,
            tolerance,
            holds: computed.is_some_and(|c| (c - reference).abs() <= tolerance),
        })
        .collect();
    let device = sc.setup.device;
    let report = ReproduceReport {
        schema_version: SCHEMA_VERSION,
        scenario: sc.name.clone(),
        description: sc.description.clone(),
        mass_kg: device.mass_kg(),
        damping_ns_per_m: device.damping_ns_per_m(),
        coulomb_n: device.coulomb_n(),
        period_s: sc.period.seconds(),
        duration_s: sc.setup.loop_config.duration_s,
        seed: sc.setup.loop_config.seed,
        table4: table4_checks(&paper, &readings),
        paper,
        force_source,
        readings,
        hardware,
        limits,
        exact_zwidth,
        errata,
        reference_checks,
        missing_sections: missing,
        wall_time_s: t0.elapsed().as_secs_f64(),
    };
    Ok((report, traces))
}

/// The hypothesis settings closest to the paper for C1 and C2 together:
/// `(reading, boundary, start, summed distance)`.
pub type Combined = (&'static str, &'static str, &'static str, f64);

/// The closest hardware hypotheses: per controller (`c1`, `c2`), and for both together.
pub fn closest_hypotheses(rows: &[Hypothesis]) -> (Vec<&Hypothesis>, Option<Combined>) {
    (
        ["c1", "c2"].iter().filter_map(|c| best(rows, c)).collect(),
        best_combined(rows),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_headline_reductions_follow_from_its_table4() {
        // Section V: C2 lowers RMSE by 85.76 % and max error by 49.90 % against the
        // passivity methods; 77.95 % and 20.79 % against C1.
        let (r, best) = reductions(|n| paper_row(n).map(|p| (p.force_rmse_n, p.force_max_error_n)));
        assert_eq!(best, Some("fba"));
        for (got, want) in [
            (r.rmse_vs_best_passivity_percent, 85.76),
            (r.max_error_vs_best_passivity_percent, 49.90),
            (r.rmse_vs_c1_percent, 77.95),
            (r.max_error_vs_c1_percent, 20.79),
        ] {
            assert!((got.unwrap() - want).abs() < 0.005, "{got:?} vs {want}");
        }
    }

    #[test]
    fn limits_and_errata_match_the_closed_forms() {
        let sc = ValidScenario::builtin("paper").unwrap();
        let none = limits_row(&sc, None).unwrap();
        // Condition II: b_d − m_d + H'(0)·k > 0 with H'(0) = −T/2 ⇒ k < 2(b_d − m_d)/T.
        let d = sc.setup.device;
        let t = sc.period.seconds();
        let want = 2.0 * (d.damping_ns_per_m() - d.mass_kg()) / t;
        assert_eq!(none.condition2_limit_n_per_m, Some(Limit::Value(want)));
        assert_eq!(none.vc_limit_n_per_m, 2.0 * d.damping_ns_per_m() / t);
        let foh = limits_row(&sc, Some(Compensator::exact_foh_inverse())).unwrap();
        assert_eq!(foh.condition2_limit_n_per_m, Some(Limit::from_f64(f64::INFINITY)));
        let e = errata(&sc).unwrap();
        assert!(e.g0_n_per_m_s.unwrap() < 0.0 && e.h0_n_per_m_s.unwrap() < 0.0);
    }
}
