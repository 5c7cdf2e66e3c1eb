//! What the paper's hardware ran: C1 and C2 under every combination of the rate
//! limit's reading (`k(n−1)` measured or rendered), boundary (exact or eqs 41/42 as
//! printed) and start at contact onset (0 or the first contact sample's `k_dis`),
//! against what the paper reports for Figs 16 and 17 and Table 4.
//!
//! The paper says `k_c` "is controlled to gradually increase" over 1.188–2.910 s (C1,
//! Fig 16) and 1.064–2.464 s (C2, Fig 17) and reports negative stored energy for both.
//! A rate limit relative to the measured `k_dis(n−1)` only caps single-sample jumps and
//! cannot produce a climb of more than a second; a limit on the rendered `k_c(n−1)` from
//! 0 with the conditions' `g(0), h(0) < 0` never leaves 0. Each hypothesis is simulated
//! on the paper's scenario and scored by how far it is from the paper's figures.

use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec};
use haptic_iss_core::{Compensator, IssModel, RateBoundaryForm};
use haptic_iss_sim::metrics::Metrics;
use haptic_iss_sim::run::{simulate, TraceRow};
use haptic_iss_sim::scenario::{BoundaryToml, RateStartToml, ReferenceToml, ScenarioError, ValidScenario};
use serde::Serialize;

/// What the paper reports for one controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperObservation {
    /// Controller name (`c1`, `c2`).
    pub controller: &'static str,
    /// Start of the gradual increase of `k_c`, s.
    pub climb_start_s: f64,
    /// End of it, s.
    pub climb_end_s: f64,
    /// Table 4 RMSE, N.
    pub force_rmse_n: f64,
    /// Table 4 maximum error, N.
    pub force_max_error_n: f64,
    /// Table 4 stored energy, J (negative for both).
    pub stored_energy_j: f64,
}

impl PaperObservation {
    /// Duration of the climb, s.
    pub fn climb_s(&self) -> f64 {
        self.climb_end_s - self.climb_start_s
    }
}

/// Figs 16 and 17 and Table 4.
pub const PAPER_OBSERVATIONS: [PaperObservation; 2] = [
    PaperObservation {
        controller: "c1",
        climb_start_s: 1.188,
        climb_end_s: 2.910,
        force_rmse_n: 1.95,
        force_max_error_n: 3.03,
        stored_energy_j: -6.72e-3,
    },
    PaperObservation {
        controller: "c2",
        climb_start_s: 1.064,
        climb_end_s: 2.464,
        force_rmse_n: 0.43,
        force_max_error_n: 2.40,
        stored_energy_j: -8.20e-3,
    },
];

/// One simulated hypothesis.
#[derive(Debug, Clone, Serialize)]
pub struct Hypothesis {
    /// `c1` or `c2`.
    pub controller: &'static str,
    /// `measured` or `rendered`.
    pub reading: &'static str,
    /// `exact` or `printed`.
    pub boundary: &'static str,
    /// `zero` or `first-contact`.
    pub start: &'static str,
    /// Span over which the rate limit held `k_c` above 0 and below both `k_dis` and the
    /// static cap, s (first to last such contact sample; 0 when it never did).
    pub climb_s: f64,
    /// When that span started and ended, s (`None` when it never did).
    pub climb_start_s: Option<f64>,
    /// End of the span, s.
    pub climb_end_s: Option<f64>,
    /// The run's metrics (RMSE, maximum error, stored energy, verdict …).
    pub metrics: Metrics,
    /// `|ln(sim/paper)|` summed over climb, RMSE and maximum error, plus 1 when the
    /// stored energy has the other sign (smaller is closer; a missing climb counts as
    /// the climb of one sample).
    pub distance: f64,
}

/// Span of climbing contact samples: `0 < k_c < min(k_dis, cap)` by more than 0.1 %
/// (a `k_c` held at 0 is not a climb).
pub fn climb_span(trace: &[TraceRow], cap_n_per_m: Option<f64>) -> Option<(f64, f64)> {
    let limited = |r: &&TraceRow| {
        let target = cap_n_per_m.map_or(r.displayed_stiffness_n_per_m, |c| r.displayed_stiffness_n_per_m.min(c));
        r.position_m > 0.0 && r.rendered_stiffness_n_per_m > 0.0 && r.rendered_stiffness_n_per_m < target * (1.0 - 1e-3)
    };
    let first = trace.iter().find(limited)?;
    let last = trace.iter().rev().find(limited)?;
    Some((first.t_s, last.t_s))
}

fn log_ratio(sim: f64, paper: f64) -> f64 {
    libm::log(sim.max(1e-12) / paper).abs()
}

/// Whether the printed boundary applies to the loop of `spec` (C1 or C2): the Omega.7
/// at 2 ms, no delay, no compensator or the paper's.
fn printed_applies(spec: &ControllerSpec) -> bool {
    let compensator = (spec.kind == ControllerKind::C2).then_some(&spec.compensator);
    let hprime_s = Compensator::loop_hprime_s(compensator, spec.period.seconds(), spec.delay_samples);
    IssModel::new(spec.device, spec.period, hprime_s)
        .is_ok_and(|m| m.check_boundary_form(RateBoundaryForm::Printed).is_ok())
}

/// Runs every combination for C1 and C2 on `scenario` (the paper's), in a fixed order:
/// controller, reading, boundary, start.
pub fn hypotheses(scenario: &ValidScenario) -> Result<Vec<Hypothesis>, ScenarioError> {
    let mut out = Vec::new();
    for obs in PAPER_OBSERVATIONS {
        let kind = if obs.controller == "c1" {
            ControllerKind::C1
        } else {
            ControllerKind::C2
        };
        for (reading, reference) in [
            ("measured", ReferenceToml::Measured),
            ("rendered", ReferenceToml::Rendered),
        ] {
            for (boundary, form) in [("exact", BoundaryToml::Exact), ("printed", BoundaryToml::Printed)] {
                for (start, rate_start) in [
                    ("zero", RateStartToml::Zero),
                    ("first-contact", RateStartToml::FirstContact),
                ] {
                    let mut sc = scenario.clone();
                    sc.controller.reference = reference;
                    sc.controller.boundary = form;
                    sc.controller.rate_start = rate_start;
                    let spec = sc.controller_spec(kind)?;
                    // The printed eqs 41/42 exist for the Omega.7 at 2 ms alone: on another
                    // loop that hypothesis is skipped, the others still run.
                    if form == BoundaryToml::Printed && !printed_applies(&spec) {
                        continue;
                    }
                    let mut c = AnyController::from_spec(&spec)
                        .map_err(|e| ScenarioError(format!("controller {}: {e}", obs.controller)))?;
                    let cap = match &c {
                        AnyController::Iss(i) => i.config().static_cap_n_per_m,
                        _ => None,
                    };
                    let run = simulate(&sc.setup, &mut c, true);
                    let span = climb_span(&run.trace, cap);
                    let climb_s = span.map_or(0.0, |(a, b)| b - a);
                    let m = run.metrics;
                    let sign_miss = if (m.stored_energy_j < 0.0) == (obs.stored_energy_j < 0.0) {
                        0.0
                    } else {
                        1.0
                    };
                    let distance = log_ratio(climb_s.max(sc.period.seconds()), obs.climb_s())
                        + log_ratio(m.force_rmse_n, obs.force_rmse_n)
                        + log_ratio(m.force_max_error_n, obs.force_max_error_n)
                        + sign_miss;
                    out.push(Hypothesis {
                        controller: obs.controller,
                        reading,
                        boundary,
                        start,
                        climb_s,
                        climb_start_s: span.map(|s| s.0),
                        climb_end_s: span.map(|s| s.1),
                        metrics: m,
                        distance,
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The closest hypothesis for `controller` (smallest [`Hypothesis::distance`]).
pub fn best<'a>(rows: &'a [Hypothesis], controller: &str) -> Option<&'a Hypothesis> {
    rows.iter()
        .filter(|h| h.controller == controller)
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
}

/// The combination (reading, boundary, start) with the smallest summed distance over C1 and C2.
pub fn best_combined(rows: &[Hypothesis]) -> Option<(&'static str, &'static str, &'static str, f64)> {
    let mut best: Option<(&'static str, &'static str, &'static str, f64)> = None;
    for h in rows.iter().filter(|h| h.controller == "c1") {
        let total: f64 = rows
            .iter()
            .filter(|o| o.reading == h.reading && o.boundary == h.boundary && o.start == h.start)
            .map(|o| o.distance)
            .sum();
        if best.is_none_or(|b| total < b.3) {
            best = Some((h.reading, h.boundary, h.start, total));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Off the paper's loop (another device mass) the printed-boundary hypotheses are
    /// skipped and the derived ones still run; on it, both.
    #[test]
    fn hypotheses_skip_only_the_printed_ones_off_the_papers_loop() {
        let paper = ValidScenario::builtin("paper").unwrap();
        let all = hypotheses(&paper).unwrap();
        assert_eq!(all.len(), 16);
        assert_eq!(all.iter().filter(|h| h.boundary == "printed").count(), 8);
        let text = haptic_iss_sim::scenario::builtin("paper")
            .unwrap()
            .replacen("mass_kg = 0.285", "mass_kg = 0.3", 1);
        assert_ne!(
            text,
            haptic_iss_sim::scenario::builtin("paper").unwrap(),
            "paper.toml names mass_kg = 0.285"
        );
        let heavier = ValidScenario::from_toml(&text, "heavier").unwrap();
        let some = hypotheses(&heavier).unwrap();
        assert_eq!(some.len(), 8);
        assert!(some.iter().all(|h| h.boundary == "exact"));
    }
}
