//! The hypotheses for the paper's hardware figures (Figs 16/17): what each reading,
//! boundary and start of the rate limit does on the paper's scenario.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss_core::iss::{printed_eq41, printed_eq42};
use haptic_iss_sim::ValidScenario;
use haptic_iss_study::hardware::{hypotheses, Hypothesis};

fn rows() -> Vec<Hypothesis> {
    hypotheses(&ValidScenario::builtin("paper").unwrap()).unwrap()
}

fn find<'a>(rows: &'a [Hypothesis], c: &str, reading: &str, boundary: &str, start: &str) -> &'a Hypothesis {
    rows.iter()
        .find(|h| h.controller == c && h.reading == reading && h.boundary == boundary && h.start == start)
        .unwrap()
}

#[test]
fn printed_boundaries_have_the_positive_constants_the_errata_name() {
    assert!((printed_eq41(0.0) - 5.06).abs() < 0.01, "{}", printed_eq41(0.0));
    assert!((printed_eq42(0.0) - 1.54e10 / 4.54e9).abs() < 1e-12);
    assert!((printed_eq41(400.0) - 785.69).abs() < 0.05, "{}", printed_eq41(400.0));
}

#[test]
fn every_combination_is_simulated_once_for_c1_and_c2() {
    let r = rows();
    assert_eq!(r.len(), 16);
    for h in &r {
        eprintln!(
            "{} {} {} {}: climb {:.3} ({:?}–{:?}) rmse {:.3} max {:.3} E {:.3e} {} d {:.2}",
            h.controller,
            h.reading,
            h.boundary,
            h.start,
            h.climb_s,
            h.climb_start_s,
            h.climb_end_s,
            h.metrics.force_rmse_n,
            h.metrics.force_max_error_n,
            h.metrics.stored_energy_j,
            h.metrics.verdict.as_str(),
            h.distance
        );
        assert!(h.distance.is_finite());
    }
}

#[test]
fn measured_reading_cannot_produce_a_climb_of_a_second() {
    // k_c(n) ≤ k_dis(n−1) + g(k_dis(n−1))·T only caps one-sample jumps of the measured
    // stiffness: the limited span is far shorter than the paper's 1.4–1.7 s.
    let r = rows();
    for c in ["c1", "c2"] {
        for b in ["exact", "printed"] {
            let h = find(&r, c, "measured", b, "zero");
            assert!(h.climb_s < 0.5, "{c} {b}: climb {} s", h.climb_s);
        }
    }
}

#[test]
fn rendered_reading_with_the_exact_boundary_never_lifts_off_zero() {
    // g(0), h(0) < 0: from k_c = 0 the limit only allows a decrease, so C1 and C2 render
    // nothing in contact (no climb, no energy) and the error is the whole press.
    let r = rows();
    for c in ["c1", "c2"] {
        let h = find(&r, c, "rendered", "exact", "zero");
        assert!(h.metrics.force_rmse_n > 5.0, "{c}: {}", h.metrics.force_rmse_n);
        assert_eq!(h.climb_s, 0.0, "{c}");
        assert_eq!(h.metrics.stored_energy_j, 0.0, "{c}");
    }
}

#[test]
fn printed_boundary_lifts_the_rendered_reading_into_a_gradual_climb() {
    // g(0) = +5.06: k_c leaves 0 and climbs at about 2k + 5 per second, for over a second.
    let r = rows();
    for c in ["c1", "c2"] {
        let h = find(&r, c, "rendered", "printed", "zero");
        assert!(h.climb_s > 1.0, "{c}: climb {} s", h.climb_s);
    }
}
