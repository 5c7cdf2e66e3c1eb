//! C1's α, C2's cap and C3's cap for a loop with computation delay: the first-order
//! model's `H'(0) = −T/2 − D·T` (or the compensator's `H'(0) − D·T`), checked against
//! the closed form of condition III at `k̇ = 0` and against the exact static limit of
//! the delayed sampled loop, which every cap must stay below.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::unreachable)] // tests may panic

use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec, IssControllerConfig};
use haptic_iss_core::sampled::SampledLoop;
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};

/// α from condition III at `k̇ = 0` (Table 1): with `A = b_d − m_d − h·k`, `h = −H'(0) > 0`,
/// `k − ½ = (1 + m_d²)/(2A)`, i.e. `−2h·k² + (2(b_d − m_d) + h)·k − (b_d − m_d) − (1 + m_d²) = 0`;
/// α is the larger root.
fn alpha_closed_form(m: f64, b: f64, h: f64) -> f64 {
    let (qa, qb, qc) = (-2.0 * h, 2.0 * (b - m) + h, -(b - m) - (1.0 + m * m));
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    ((-qb - disc) / (2.0 * qa)).max((-qb + disc) / (2.0 * qa))
}

fn cap(kind: ControllerKind, delay: usize, device: DeviceParams, period: SamplingPeriod) -> f64 {
    let mut spec = ControllerSpec::paper(kind);
    spec.device = device;
    spec.period = period;
    spec.delay_samples = delay;
    match AnyController::from_spec(&spec).unwrap() {
        AnyController::Iss(c) => c.config().static_cap_n_per_m.unwrap(),
        _ => unreachable!(),
    }
}

#[test]
fn c1_alpha_is_condition_three_of_the_delayed_model_and_inside_the_exact_limit() {
    for (device, period) in [
        (DeviceParams::OMEGA7, SamplingPeriod::PAPER),
        (
            DeviceParams::new(1.2, 5.0, 0.0).unwrap(),
            SamplingPeriod::new(0.001).unwrap(),
        ),
    ] {
        let (m, b, t) = (device.mass_kg(), device.damping_ns_per_m(), period.seconds());
        for d in 0..=4 {
            let alpha = cap(ControllerKind::C1, d, device, period);
            let expected = alpha_closed_form(m, b, t / 2.0 + d as f64 * t);
            assert!(
                (alpha - expected).abs() <= 1e-9 * expected,
                "D = {d}: {alpha} vs {expected}"
            );
            let exact = SampledLoop::new(device, period, None, d)
                .unwrap()
                .static_limit_n_per_m()
                .unwrap();
            assert!(alpha < exact, "D = {d}: α = {alpha} above the exact limit {exact}");
        }
        // D = 0 is C1 itself.
        let plain = IssControllerConfig::c1(device, period).static_cap_n_per_m.unwrap();
        assert_eq!(cap(ControllerKind::C1, 0, device, period), plain);
    }
    // The Omega.7 at 2 ms with one sample of delay: α falls from 452.8 to about 150 N/m.
    let a1 = cap(ControllerKind::C1, 1, DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    assert!((149.0..151.0).contains(&a1), "{a1}");
}

#[test]
fn c2_gets_a_cap_with_delay_and_none_without() {
    let (device, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let spec = ControllerSpec::paper(ControllerKind::C2);
    assert!(matches!(AnyController::from_spec(&spec).unwrap(),
        AnyController::Iss(c) if c.config().static_cap_n_per_m.is_none()));
    let t = period.seconds();
    for d in 1..=4 {
        let k = cap(ControllerKind::C2, d, device, period);
        // The exact FOH inverse has H'(0) = 0, so the delayed loop's is −D·T.
        let h = -(Compensator::exact_foh_inverse().hprime_s(t) - d as f64 * t);
        let expected = alpha_closed_form(device.mass_kg(), device.damping_ns_per_m(), h);
        assert!((k - expected).abs() <= 1e-6 * expected, "D = {d}: {k} vs {expected}");
        let exact = SampledLoop::new(device, period, Some(Compensator::exact_foh_inverse()), d)
            .unwrap()
            .static_limit_n_per_m()
            .unwrap();
        assert!(k < exact, "D = {d}: {k} ≥ {exact}");
    }
}

#[test]
fn c3_caps_stay_inside_the_exact_limit_of_the_delayed_loop() {
    let (device, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    for (kind, comp) in [
        (ControllerKind::C3, None),
        (ControllerKind::C3Compensated, Some(Compensator::exact_foh_inverse())),
    ] {
        for d in 0..=3 {
            let k = cap(kind, d, device, period);
            let exact = SampledLoop::new(device, period, comp, d)
                .unwrap()
                .static_limit_n_per_m()
                .unwrap();
            assert!(
                k > 0.0 && k <= 0.95 * exact * (1.0 + 1e-9),
                "{kind:?} D = {d}: {k} vs {exact}"
            );
        }
    }
    // Without compensator and with one sample: the weighted static limit ρ·b_d/|H'(0)|
    // = 0.95·0.739/0.003 = 234.0 N/m.
    let k = cap(ControllerKind::C3, 1, device, period);
    assert!((k - 0.95 * 0.739 / 0.003).abs() < 0.5, "{k}");
}

#[test]
fn more_delay_than_certified_is_refused() {
    let mut spec = ControllerSpec::paper(ControllerKind::C1);
    spec.delay_samples = 5;
    let e = AnyController::from_spec(&spec).unwrap_err();
    assert_eq!(e.field, "delay_samples");
}
