//! Two of the rules every stiffness controller follows (`haptic_iss_core::controller`),
//! at their edges, with hand-computed references:
//!
//! - a displayed stiffness `F_e/x_h` that overflows (a finite force over a penetration of
//!   a few 1e-324 m) is a bad input: the force is held and the state left untouched;
//! - `k_c ≥ 0` keeps C1's force ≥ 0, but C2's compensator output can go below 0 for a
//!   sample when the force falls fast within a contact, as the linear `C(z)` says.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test code

use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec, IssController};
use haptic_iss_core::{Compensator, Controller, DeviceParams, Sample, SamplingPeriod};

/// The Hunt–Crossley force of the paper's wall at rest, `5000·x^1.5` N.
fn wall(x: f64) -> f64 {
    5000.0 * x.powf(1.5)
}

/// Free space, a tiny penetration under a huge finite force, then a press: the glitch
/// leaves every ISS controller as if it never came (C1/C2 took k_dis = ∞ as their last
/// stiffness, which lifted the rate limit for the next sample; C4 read it as the top rung).
#[test]
fn an_overflowing_displayed_stiffness_is_held_and_leaves_the_state_untouched() {
    let glitch = Sample::new(5e-324, 1e300);
    let press: Vec<Sample> = (1..=30)
        .map(|i| Sample::new(1e-4 * i as f64, wall(1e-4 * i as f64)))
        .collect();
    for kind in [
        ControllerKind::C1,
        ControllerKind::C2,
        ControllerKind::C3,
        ControllerKind::C4,
        ControllerKind::C4Compensated,
    ] {
        let spec = ControllerSpec::paper(kind);
        let (mut clean, mut hit) = (
            AnyController::from_spec(&spec).unwrap(),
            AnyController::from_spec(&spec).unwrap(),
        );
        clean.step(&Sample::new(-1e-3, 0.0));
        hit.step(&Sample::new(-1e-3, 0.0));
        assert_eq!(hit.step(&glitch), 0.0, "{kind:?}: the held force (free space: 0)");
        assert_eq!(hit.diagnostics().nonfinite_inputs, 1, "{kind:?}");
        for s in &press {
            let (a, b) = (clean.step(s), hit.step(s));
            assert_eq!(a.to_bits(), b.to_bits(), "{kind:?} at x = {}", s.position_m);
        }
    }
}

/// C2 with the exact FOH inverse `C(z) = (z − z₀)/(c₁z + c₀)`: after a hold at 3 mm the
/// penetration halves in one sample, still in contact; the compensator's output
/// `y = (u − z₀u₋ − c₀y₋)/c₁` is then negative (about −0.12 N), where C1 without a
/// compensator renders `k_c·x ≥ 0`.
#[test]
fn c2s_compensator_can_pull_for_a_sample_where_c1_cannot() {
    let device = DeviceParams::OMEGA7;
    let period = SamplingPeriod::PAPER;
    let comp = Compensator::exact_foh_inverse();
    let mut c2 = IssController::c2(device, period, comp).unwrap();
    let mut c1 = IssController::c1(device, period);
    let path = [3e-3, 3e-3, 3e-3, 3e-3, 3e-3, 3e-3, 1.5e-3];
    let mut last = (0.0, 0.0);
    for &x in &path {
        last = (c1.step(&Sample::new(x, wall(x))), c2.step(&Sample::new(x, wall(x))));
    }
    assert!(last.0 >= 0.0, "C1: {}", last.0);
    assert!(last.1 < -0.05, "C2: {}", last.1);
    // The same output from the recursion, on the forces C2 rendered before its output stage.
    let mut reference = IssController::c2(device, period, comp).unwrap();
    let (z0, c1, c0) = comp.coefficients();
    let (mut u_prev, mut y_prev) = (0.0, 0.0);
    let mut y = 0.0;
    for &x in &path {
        reference.step(&Sample::new(x, wall(x)));
        let u = reference.diagnostics().rendered_stiffness_n_per_m * x;
        y = (u - z0 * u_prev - c0 * y_prev) / c1;
        (u_prev, y_prev) = (u, y);
    }
    assert!((y - last.1).abs() < 1e-9, "recursion {y} against C2 {}", last.1);
}
