//! The sampled-loop certificate's monitor on whole simulated runs: C4 keeps the
//! certificate at every contact sample of the paper's and the force-source scenarios,
//! with and without a sample of delay; controllers that render what the certificate
//! rejects are counted.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic
#![allow(clippy::disallowed_methods)] // references from the platform libm, independent of the simulator's

use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_core::{Controller, Diagnostics, Sample};
use haptic_iss_sim::{certificate_loop, simulate, CertificateMonitor, MonitorReport, ValidScenario};

fn spec_cap(spec: &haptic_iss_core::controllers::ControllerSpec) -> f64 {
    match haptic_iss_core::controllers::AnyController::from_spec(spec).unwrap() {
        haptic_iss_core::controllers::AnyController::C4(c) => c.config().ladder.cap_n_per_m(),
        _ => panic!("not C4"),
    }
}

fn monitored(scenario: &ValidScenario, kind: ControllerKind) -> (haptic_iss_sim::Outcome, MonitorReport) {
    let spec = scenario.controller_spec(kind).unwrap();
    let lp = certificate_loop(scenario, kind, &spec).expect("an ISS controller");
    let mut c = CertificateMonitor::new(AnyController::from_spec(&spec).unwrap(), lp, &spec);
    let out = simulate(&scenario.setup, &mut c, false);
    (out, c.report())
}

#[test]
fn c4_keeps_the_sampled_certificate_at_every_contact_sample_of_the_paper_runs() {
    for name in ["paper", "force-source"] {
        let scenario = ValidScenario::builtin(name).unwrap();
        for kind in [ControllerKind::C4, ControllerKind::C4Compensated] {
            let (out, r) = monitored(&scenario, kind);
            assert!(r.checked_samples > 5000, "{name} {kind:?}: {r:?}");
            assert_eq!(r.certificate_violations, 0, "{name} {kind:?}");
            assert!(
                out.metrics.force_rmse_n <= 0.43,
                "{name} {kind:?}: {}",
                out.metrics.force_rmse_n
            );
            assert!(out.metrics.force_max_error_n <= 2.40, "{name} {kind:?}");
        }
    }
}

#[test]
fn c4_with_a_sample_of_delay_keeps_the_certificate_of_the_delayed_loop() {
    let mut scenario = ValidScenario::builtin("paper").unwrap();
    scenario.setup.loop_config.compute_delay_samples = 1;
    let (out, r) = monitored(&scenario, ControllerKind::C4);
    assert_eq!(r.certificate_violations, 0);
    assert_eq!(out.metrics.verdict.as_str(), "stable");
    // Its cap is below the delayed loop's 246.7 N/m, so the 630 N/m of the hold is not rendered.
    assert!(out.metrics.force_rmse_n > 1.0);
}

#[test]
fn c1_renders_zero_at_contact_onset_which_the_certificate_does_not_cover() {
    // C1 (measured reading) renders k_c = 0 at the first contact sample (g(0)·T < 0):
    // k = 0 is not frozen-certified, one violation per contact at least.
    let scenario = ValidScenario::builtin("paper").unwrap();
    let (_, r) = monitored(&scenario, ControllerKind::C1);
    assert!(r.certificate_violations >= 1, "{r:?}");
}

/// A controller that renders a given stiffness sequence (and k·x as force).
struct Sequence {
    k: Vec<f64>,
    n: usize,
    diag: Diagnostics,
}

impl Controller for Sequence {
    fn step(&mut self, s: &Sample) -> f64 {
        let k = self.k[self.n % self.k.len()];
        self.n += 1;
        self.diag = Diagnostics {
            in_contact: true,
            rendered_stiffness_n_per_m: k,
            force_n: k * s.position_m,
            ..Diagnostics::default()
        };
        self.diag.force_n
    }
    fn reset(&mut self) {
        self.n = 0;
    }
    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
    fn name(&self) -> &'static str {
        "sequence"
    }
}

#[test]
fn switching_between_two_stable_stiffnesses_is_flagged_and_holding_one_is_not() {
    let scenario = ValidScenario::builtin("paper").unwrap();
    let spec = scenario.controller_spec(ControllerKind::C4).unwrap();
    let lp = certificate_loop(&scenario, ControllerKind::C4, &spec).unwrap();
    let zw = lp.static_limit_n_per_m().unwrap();
    let mut pump: Vec<f64> = vec![0.1 * zw; 22];
    pump.extend(vec![0.9 * zw; 22]);
    for (seq, expect_violations) in [(pump, true), (vec![0.5 * zw], false)] {
        let mut m = CertificateMonitor::new(
            Sequence {
                k: seq,
                n: 0,
                diag: Diagnostics::default(),
            },
            lp,
            &spec,
        );
        for _ in 0..2000 {
            m.step(&Sample::new(1e-3, 1.0));
        }
        let r = m.report();
        assert_eq!(r.checked_samples, 2000);
        assert_eq!(r.certificate_violations > 0, expect_violations, "{r:?}");
    }
}

#[test]
fn c4_is_stable_on_every_wall_of_the_zwidth_sweep_with_and_without_delay() {
    use haptic_iss_core::{AnyEnvironment, LinearWall};
    use haptic_iss_sim::operator::Operator;
    let base = ValidScenario::builtin("zwidth").unwrap();
    // Walls from 100 N/m to 30 kN/m, geometric: far beyond the Z-width of either loop.
    let walls: Vec<f64> = (0..10).map(|i| 100.0 * 300f64.powf(i as f64 / 9.0)).collect();
    for delay in [0, 1] {
        for kind in [ControllerKind::C4, ControllerKind::C4Compensated] {
            for &k in &walls {
                let mut sc = base.clone();
                sc.setup.loop_config.compute_delay_samples = delay;
                sc.setup.environment = AnyEnvironment::Linear(LinearWall::new(k, 0.0).unwrap());
                if let Operator::Force(profile) = &sc.setup.operator {
                    sc.setup.initial.position_m = profile.at(0.0) / k;
                }
                let (out, r) = monitored(&sc, kind);
                assert_eq!(r.certificate_violations, 0, "{kind:?} D {delay} wall {k}");
                let spec = sc.controller_spec(kind).unwrap();
                let zw = certificate_loop(&sc, kind, &spec)
                    .unwrap()
                    .static_limit_n_per_m()
                    .unwrap();
                // C4 keeps its cap where the encoder's quantisation noise stays small
                // (`LadderOptions::encoder_resolution_m`, from the scenario), so even the
                // compensated loop, whose 95 % of the Z-width would buzz, is quiet on every wall.
                assert_eq!(out.metrics.verdict.as_str(), "stable", "{kind:?} D {delay} wall {k}");
                let cap = spec_cap(&spec);
                assert!(
                    cap <= 0.95 * zw * (1.0 + 1e-9),
                    "{kind:?} D {delay}: cap {cap} vs Z-width {zw}"
                );
                // Bounded everywhere: the penetration stays within twice the press's at the cap.
                assert!(
                    out.metrics.max_penetration_m < 2.0 * 5.0 / k.min(cap) + 1e-3,
                    "{kind:?} D {delay} wall {k}"
                );
            }
        }
    }
}

/// C4-FOH designed for the Omega.7 (±5 % ladder) on a true device at a corner of its
/// set, 0.95·m_d and 0.95·b_d, under a random walk of `k_dis` (an independent audit's
/// run that found this): the corner decays faster than the set's worst device, so held to
/// its own decay the monitor counted violations where C4's certificate holds (C4's own
/// budget, with the set's factors, has no violation to count: it only moves where the
/// budget allows); held to C4's promised decay (`with_promise_of`) it counts none.
#[test]
fn a_device_of_the_set_is_held_to_c4s_promised_decay_not_to_its_own() {
    use haptic_iss_core::controllers::{C4Config, ControllerSpec, C4};
    use haptic_iss_core::sampled::SampledLoop;
    use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
    let design = DeviceParams::OMEGA7;
    let t = SamplingPeriod::new(0.002).unwrap();
    let comp = Compensator::exact_foh_inverse();
    let spec = ControllerSpec::paper(ControllerKind::C4Compensated);
    let cfg = C4Config::compensated(design, t, comp, 0, spec.ladder).unwrap();
    let corner = DeviceParams::new(
        0.95 * design.mass_kg(),
        0.95 * design.damping_ns_per_m(),
        design.coulomb_n(),
    )
    .unwrap();
    let lp = SampledLoop::new(corner, t, Some(comp), 0).unwrap();
    let (k0, cap) = (cfg.ladder.stiffness_n_per_m(0), cfg.ladder.cap_n_per_m());
    // The audit's profile: xorshift64, a log-k random walk with drift and rare jumps.
    let mut z = 0x9E37_79B9_7F4A_7C15u64 ^ 52u64.wrapping_mul(0x2545_F491_4F6C_DD1D);
    let mut u = move || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut lk = (k0.ln() + (cap.ln() - k0.ln()) * u()).min(cap.ln());
    let step = 0.001 + 0.03 * u();
    let drift = (u() - 0.5) * step;
    let mut profile = Vec::with_capacity(600);
    for _ in 0..600 {
        let r = u();
        if r < 0.002 {
            lk = k0.ln() + (cap.ln() * 1.1 - k0.ln()) * u();
        } else {
            lk += drift + step * (u() - 0.5);
        }
        lk = lk.clamp(k0.ln() - 0.5, cap.ln() + 0.5);
        profile.push(lk.exp());
    }
    let run = |promised: bool| {
        let mut m = CertificateMonitor::new(C4::new(cfg), lp, &spec);
        if promised {
            m = m.with_promise_of(&AnyController::C4(C4::new(cfg)));
        }
        m.reset();
        let x = 1e-3;
        for &k in &profile {
            m.step(&Sample::new(x, k * x));
        }
        m.report()
    };
    let (own, promised) = (run(false), run(true));
    assert_eq!(own.checked_samples, 600);
    assert!(own.certificate_violations >= 1, "{own:?}");
    assert_eq!(promised.certificate_violations, 0, "{promised:?}");
}
