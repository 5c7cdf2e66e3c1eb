//! The sampled-loop certificate (`haptic_iss_core::sampled`) against independent
//! computations: its static limit against the exact Z-width of `zwidth` (a
//! transfer-function realisation and its eigenvalues) and Jury's closed form, and its
//! varying-stiffness condition against a simulation of the loop written here from
//! scratch (matrix exponential, the compensator's direct form, a delay queue).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss_analysis::sampled::sampled_certificate;
use haptic_iss_analysis::zwidth::{max_stable_stiffness_n_per_m, passthrough_closed_form_n_per_m, ZwidthLoop};
use haptic_iss_core::compensator::CompensatorState;
use haptic_iss_core::rng::SplitMix64;
use haptic_iss_core::sampled::{Normalization, SampledLoop, TransitionOptions};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
use nalgebra::DMatrix;
use proptest::prelude::*;
use std::collections::VecDeque;

fn compensators() -> [Option<Compensator>; 3] {
    [
        None,
        Some(Compensator::exact_foh_inverse()),
        Some(Compensator::paper_rounded()),
    ]
}

fn ratio_to_zwidth(device: DeviceParams, period: SamplingPeriod, c: Option<Compensator>, d: usize) -> f64 {
    let lp = SampledLoop::new(device, period, c, d).unwrap();
    let certified = lp.static_limit_n_per_m().unwrap();
    let lk = match c {
        Some(c) => ZwidthLoop::Compensated(c),
        None => ZwidthLoop::PassThrough,
    };
    let exact = max_stable_stiffness_n_per_m(&device, period, &lk, 0.0, d)
        .unwrap()
        .unwrap();
    certified / exact
}

#[test]
fn static_limit_is_the_exact_zwidth_for_the_omega7_with_every_compensator_and_delay() {
    for c in compensators() {
        for d in 0..=3 {
            let r = ratio_to_zwidth(DeviceParams::OMEGA7, SamplingPeriod::PAPER, c, d);
            assert!(
                (0.995..=1.0 + 1e-9).contains(&r),
                "compensator {c:?}, D = {d}: ratio {r}"
            );
        }
    }
}

#[test]
fn static_limit_is_the_exact_zwidth_for_light_and_heavy_devices_at_fast_and_slow_rates() {
    let cases = [
        (0.05, 0.2, 0.25e-3),
        (2.0, 5.0, 4e-3),
        (0.5, 1.5, 1e-3),
        (0.1, 0.05, 0.5e-3),
    ];
    for (m, b, t) in cases {
        let dev = DeviceParams::new(m, b, 0.1).unwrap();
        let period = SamplingPeriod::new(t).unwrap();
        for c in [None, Some(Compensator::exact_foh_inverse())] {
            for d in [0, 2] {
                let r = ratio_to_zwidth(dev, period, c, d);
                assert!(
                    (0.995..=1.0 + 1e-9).contains(&r),
                    "m {m} b {b} T {t} {c:?} D {d}: ratio {r}"
                );
            }
        }
    }
}

#[test]
fn static_limit_matches_jury_closed_form_without_delay() {
    for (m, b, t) in [(0.285, 0.739, 2e-3), (0.05, 0.2, 0.25e-3), (2.0, 5.0, 4e-3)] {
        let dev = DeviceParams::new(m, b, 0.0).unwrap();
        let period = SamplingPeriod::new(t).unwrap();
        let lp = SampledLoop::new(dev, period, None, 0).unwrap();
        let k = lp.static_limit_n_per_m().unwrap();
        let jury = passthrough_closed_form_n_per_m(&dev, period);
        assert!((k / jury - 1.0).abs() < 1e-6, "m {m}: {k} vs Jury {jury}");
    }
}

#[test]
fn report_gives_rates_of_both_signs_inside_and_none_beyond_the_static_limit() {
    let r = sampled_certificate(
        DeviceParams::OMEGA7,
        SamplingPeriod::PAPER,
        None,
        1,
        TransitionOptions::default(),
        &[100.0, 240.0, 250.0],
    )
    .unwrap();
    let (s, z) = (r.static_limit_n_per_m.unwrap(), r.zwidth_n_per_m.unwrap());
    assert!(s <= z * (1.0 + 1e-9) && s >= 0.995 * z);
    // One sample of delay: the exact limit is 246.69 N/m, so 250 N/m is not certified.
    assert!((s - 246.69).abs() < 0.01, "{s}");
    let p = r.rate_boundary;
    for q in &p[..2] {
        assert!(
            q.max_rate_n_per_m_s.unwrap() > 0.0 && q.min_rate_n_per_m_s.unwrap() < 0.0,
            "{q:?}"
        );
    }
    assert!(p[2].max_rate_n_per_m_s.is_none() && p[2].min_rate_n_per_m_s.is_none());
    let bad = TransitionOptions {
        decrease: 1.5,
        ..TransitionOptions::default()
    };
    assert!(sampled_certificate(DeviceParams::OMEGA7, SamplingPeriod::PAPER, None, 0, bad, &[]).is_err());
}

/// The loop of `haptic_iss_core::sampled`, written independently: device by the block
/// matrix exponential, `C(z)` in its direct form, a queue for the delay.
struct Loop {
    phi: DMatrix<f64>,
    gamma: [f64; 2],
    compensator: Option<(Compensator, CompensatorState)>,
    queue: VecDeque<f64>,
    x: f64,
    v: f64,
    prev_force: f64,
}

impl Loop {
    fn new(device: DeviceParams, period: SamplingPeriod, c: Option<Compensator>, d: usize, x: f64, v: f64) -> Self {
        let (m, b, t) = (device.mass_kg(), device.damping_ns_per_m(), period.seconds());
        // d/dt (x, v, u) = [[0, 1, 0], [0, −b/m, −1/m], [0, 0, 0]] (x, v, u): u pushes out of the wall.
        let blk = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, -b / m, -1.0 / m, 0.0, 0.0, 0.0]) * t;
        let e = blk.exp();
        Self {
            phi: e.view((0, 0), (2, 2)).into_owned(),
            gamma: [e[(0, 2)], e[(1, 2)]],
            compensator: c.map(|c| (c, CompensatorState::default())),
            queue: VecDeque::from(vec![0.0; d]),
            x,
            v,
            prev_force: 0.0,
        }
    }

    /// `[x, v, q, r₁ … r_d]` in the core's realisation (its docs): `q` from the direct
    /// form's `(F(n−1), y(n−1))` through `u_c = (F + (p − z₀)q)/c₁`.
    fn state(&self) -> Vec<f64> {
        let mut s = vec![self.x, self.v];
        if let Some((c, st)) = &self.compensator {
            let (z0, den_z, den_1) = c.coefficients();
            let (f_prev, y_prev) = st.values();
            let pole = -den_1 / den_z;
            s.push((-z0 * f_prev - den_1 * y_prev) / (pole - z0));
        }
        s.extend(self.queue.iter().copied());
        s
    }

    fn step(&mut self, k: f64) {
        let f = k * self.x;
        self.prev_force = f;
        let uc = match &mut self.compensator {
            Some((c, st)) => c.step(st, f),
            None => f,
        };
        let u = if self.queue.is_empty() {
            uc
        } else {
            self.queue.push_front(uc);
            self.queue.pop_back().unwrap()
        };
        let (x, v) = (self.x, self.v);
        self.x = self.phi[(0, 0)] * x + self.phi[(0, 1)] * v + self.gamma[0] * u;
        self.v = self.phi[(1, 0)] * x + self.phi[(1, 1)] * v + self.gamma[1] * u;
    }

    fn norm(&self) -> f64 {
        self.state().iter().map(|s| s * s).sum::<f64>().sqrt()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random devices, periods, delays, compensators, normalisations and stiffness
    /// sequences whose every transition is certified: the Lyapunov function never rises
    /// along the independent simulation, and the state decays.
    #[test]
    fn certified_sequences_never_raise_the_lyapunov_function(
        m in 0.05f64..2.0, b in 0.05f64..5.0, t in 0.25e-3f64..4e-3, d in 0usize..=3,
        comp in 0usize..3, per_stiffness in any::<bool>(), start in 0.05f64..0.9, seed in any::<u64>(),
    ) {
        let device = DeviceParams::new(m, b, 0.0).unwrap();
        let period = SamplingPeriod::new(t).unwrap();
        let c = compensators()[comp];
        let lp = SampledLoop::new(device, period, c, d).unwrap();
        let top = lp.static_limit_n_per_m().unwrap_or(1e8);
        let normalization = if per_stiffness { Normalization::EnergyPerStiffness } else { Normalization::Energy };
        let options = TransitionOptions { normalization, ..TransitionOptions::default() };
        let mut rng = SplitMix64::new(seed);
        let mut k = start * top;
        let mut sim = Loop::new(device, period, c, d, 1e-3, 0.05);
        let mut v = lp.lyapunov_value(k, normalization, &sim.state()).unwrap();
        let v0 = v;
        let mut moved = 0;
        for _ in 0..200 {
            // Propose a step of up to ±5 %, then smaller ones down to 1/256 of it, else stay
            // (always certified): a lightly damped loop certifies only small steps.
            let proposal = (k * (1.0 + 0.1 * (rng.uniform_closed_open() - 0.5))).clamp(0.02 * top, 0.95 * top);
            let next = [1.0, 0.25, 1.0 / 16.0, 1.0 / 256.0]
                .map(|f| k + f * (proposal - k))
                .into_iter()
                .find(|&kn| lp.transition_certified(k, kn, options))
                .unwrap_or(k);
            if next != k { moved += 1; }
            sim.step(k);
            k = next;
            let v_next = lp.lyapunov_value(k, normalization, &sim.state()).unwrap();
            prop_assert!(v_next <= v * (1.0 + 1e-9) + 1e-300, "V rose from {v} to {v_next} at k = {k}");
            v = v_next;
        }
        prop_assert!(v < v0);
        prop_assert!(moved > 0 || top < 1.0, "no certified move in 200 samples");
    }
}

#[test]
fn switching_outside_the_certificate_grows_although_both_stiffnesses_are_stable() {
    // Both 0.1 and 0.9 of the Z-width are stable when frozen; switching between them
    // every 22 samples pumps the loop (parametric resonance). The certificate rejects
    // the jumps, and the loop grows: the varying-stiffness condition is not vacuous.
    let (device, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let lp = SampledLoop::new(device, period, None, 0).unwrap();
    let zw = lp.static_limit_n_per_m().unwrap();
    let (lo, hi) = (0.1 * zw, 0.9 * zw);
    assert!(lp.frozen_certified(lo) && lp.frozen_certified(hi));
    let options = TransitionOptions::default();
    assert!(!lp.transition_certified(lo, hi, options) || !lp.transition_certified(hi, lo, options));
    for normalization in [Normalization::Energy, Normalization::EnergyPerStiffness] {
        let o = TransitionOptions {
            normalization,
            ..options
        };
        assert!(
            !lp.transition_certified(lo, hi, o) || !lp.transition_certified(hi, lo, o),
            "{normalization:?}"
        );
    }
    let mut sim = Loop::new(device, period, None, 0, 1e-3, 0.0);
    let start = sim.norm();
    for n in 0..1500 {
        sim.step(if (n / 22) % 2 == 0 { lo } else { hi });
    }
    assert!(sim.norm() > 100.0 * start, "{} vs {start}", sim.norm());
}

mod c4 {
    use super::*;
    use haptic_iss_core::controllers::{C4Config, C4};
    use haptic_iss_core::sampled::LadderOptions;
    use haptic_iss_core::{Controller, Sample};

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// C4 driven by a random measured stiffness: along the independent simulation of
        /// the loop it renders, `ln V(n) ≤ ln V(m) + b_max` for every `m ≤ n` (the
        /// ladder's budgeted certificate), and its budget never goes negative.
        #[test]
        fn c4_sequences_keep_the_budgeted_lyapunov_bound(
            m in 0.05f64..2.0, b in 0.2f64..5.0, t in 0.25e-3f64..4e-3, d in 0usize..=2,
            compensated in any::<bool>(), seed in any::<u64>(),
        ) {
            let device = DeviceParams::new(m, b, 0.0).unwrap();
            let period = SamplingPeriod::new(t).unwrap();
            let options = LadderOptions::default();
            let cfg = if compensated {
                C4Config::compensated(device, period, Compensator::exact_foh_inverse(), d, options)
            } else {
                C4Config::new(device, period, d, options)
            }.unwrap();
            let ladder = cfg.ladder;
            let c = if compensated { Some(Compensator::exact_foh_inverse()) } else { None };
            let lp = SampledLoop::new(device, period, c, d).unwrap();
            let mut ctl = C4::new(cfg);
            let mut rng = SplitMix64::new(seed);
            let mut sim = Loop::new(device, period, c, d, 1e-3, 0.05);
            let mut target = ladder.cap_n_per_m() * rng.uniform_closed_open();
            let mut lowest_log_v = f64::INFINITY;
            for n in 0..300 {
                // The measured stiffness jumps to a new random level now and then.
                if rng.uniform_closed_open() < 0.02 {
                    target = 1.2 * ladder.cap_n_per_m() * rng.uniform_closed_open();
                }
                ctl.step(&Sample::new(1e-3, (target * 1e-3).max(1e-9)));
                let k = ctl.diagnostics().rendered_stiffness_n_per_m;
                prop_assert!(ctl.budget() >= 0.0 && ctl.budget() <= ladder.budget_max());
                prop_assert!(k >= ladder.stiffness_n_per_m(0) && k <= ladder.cap_n_per_m());
                let log_v = lp.lyapunov_value(k, options.normalization, &sim.state()).unwrap().ln();
                lowest_log_v = lowest_log_v.min(log_v);
                prop_assert!(
                    log_v <= lowest_log_v + ladder.budget_max() + 1e-9,
                    "sample {n}: ln V = {log_v}, lowest so far {lowest_log_v}, b_max {}", ladder.budget_max()
                );
                sim.step(k);
            }
        }
    }

    #[test]
    fn c4_renders_from_the_first_contact_sample_and_caps_inside_the_static_limit() {
        let exact_model = LadderOptions {
            model_tolerance: 0.0,
            ..LadderOptions::default()
        };
        let l0 = C4Config::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0, exact_model)
            .unwrap()
            .ladder;
        // For the exact device model the cap is 5 % inside the exact Z-width (739.64 N/m) …
        assert!((l0.cap_n_per_m() / l0.static_limit_n_per_m() - 0.95).abs() < 1e-9);
        // … and by default 5 % inside the static limit of the weakest device within ±5 %
        // of m_d and b_d.
        let cfg = C4Config::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 0, LadderOptions::default()).unwrap();
        let l = cfg.ladder;
        let weak = DeviceParams::new(0.285 * 1.05, 0.739 * 0.95, 0.0).unwrap();
        let weak_limit = SampledLoop::new(weak, SamplingPeriod::PAPER, None, 0)
            .unwrap()
            .static_limit_n_per_m()
            .unwrap();
        assert!(
            (l.cap_n_per_m() / weak_limit - 0.95).abs() < 1e-6,
            "{} vs {weak_limit}",
            l.cap_n_per_m()
        );
        assert!((l.static_limit_n_per_m() - 739.64).abs() < 0.01);
        let mut c = C4::new(cfg);
        // k_dis = 100 N/m at the first contact sample: rendered at once, to the ladder's 1 % rungs.
        let f = c.step(&Sample::new(0.001, 0.1));
        assert!((f / 0.1 - 1.0).abs() < 0.006, "{f}");
        // A wall stiffer than the cap: rendered at most at the cap, however long.
        for _ in 0..20_000 {
            c.step(&Sample::new(0.01, 50.0));
        }
        let k = c.diagnostics().rendered_stiffness_n_per_m;
        assert!((k - l.cap_n_per_m()).abs() < 1e-9, "{k}");
        // NaN holds the force; leaving contact resets to rest.
        let held = c.diagnostics().force_n;
        assert_eq!(c.step(&Sample::new(f64::NAN, 1.0)), held);
        assert_eq!(c.step(&Sample::new(-0.001, 0.0)), 0.0);
        assert_eq!(c.budget(), 0.0);
    }

    #[test]
    fn c4_with_one_sample_of_delay_caps_below_the_delayed_zwidth() {
        let cfg = C4Config::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER, 1, LadderOptions::default()).unwrap();
        assert!((cfg.ladder.static_limit_n_per_m() - 246.69).abs() < 0.01);
        assert!(cfg.ladder.cap_n_per_m() < 0.95 * 246.69 + 1e-6);
    }
}

mod c4_model_error {
    use super::*;
    use haptic_iss_core::controllers::{C4Config, C4};
    use haptic_iss_core::sampled::LadderOptions;
    use haptic_iss_core::{Controller, Sample};

    /// C4 built for the Omega.7 with `model_tolerance = δ`, run on devices whose mass and
    /// damping are off by up to δ: along the true device's trajectory its own Lyapunov
    /// function keeps the budgeted bound. The ladder's factors are the worst over the
    /// nominal device and the four corners, each in its own family, so for those five the
    /// bound is a theorem; the devices inside the box are samples.
    fn worst_excess(delta: f64, dm: f64, db: f64) -> f64 {
        let (nominal, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let options = LadderOptions {
            model_tolerance: delta,
            ..LadderOptions::default()
        };
        let cfg = C4Config::new(nominal, period, 0, options).unwrap();
        {
            let truth = DeviceParams::new(
                nominal.mass_kg() * (1.0 + dm),
                nominal.damping_ns_per_m() * (1.0 + db),
                0.0,
            )
            .unwrap();
            let lp = SampledLoop::new(truth, period, None, 0).unwrap();
            let mut ctl = C4::new(cfg);
            let mut sim = Loop::new(truth, period, None, 0, 1e-3, 0.05);
            let mut rng = SplitMix64::new(7);
            let mut target = cfg.ladder.cap_n_per_m();
            let (mut lowest, mut worst) = (f64::INFINITY, f64::NEG_INFINITY);
            for _ in 0..3000 {
                if rng.uniform_closed_open() < 0.01 {
                    target = 1.2 * cfg.ladder.cap_n_per_m() * rng.uniform_closed_open();
                }
                ctl.step(&Sample::new(1e-3, target * 1e-3));
                let k = ctl.diagnostics().rendered_stiffness_n_per_m;
                let log_v = lp.lyapunov_value(k, options.normalization, &sim.state()).unwrap().ln();
                lowest = lowest.min(log_v);
                worst = worst.max(log_v - lowest - cfg.ladder.budget_max());
                sim.step(k);
            }
            worst
        }
    }

    #[test]
    fn c4_certifies_the_devices_inside_its_model_margin() {
        for delta in [0.02, 0.1] {
            for (dm, db) in [
                (-1.0, -1.0),
                (-1.0, 1.0),
                (1.0, -1.0),
                (1.0, 1.0),
                (0.5, -0.75),
                (0.0, 0.0),
            ] {
                let e = worst_excess(delta, dm * delta, db * delta);
                assert!(
                    e <= 1e-9,
                    "δ {delta}, Δm {dm}δ, Δb {db}δ: ln V exceeded its bound by {e}"
                );
            }
        }
    }

    #[test]
    fn the_margin_costs_little_stiffness_and_ends_below_the_weakest_device() {
        let (nominal, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let cap = |delta: f64| {
            let o = LadderOptions {
                model_tolerance: delta,
                ..LadderOptions::default()
            };
            C4Config::new(nominal, period, 0, o).unwrap().ladder.cap_n_per_m()
        };
        let exact = cap(0.0);
        for delta in [0.02, 0.1, 0.2] {
            // The weakest device of the box has b_d(1 − δ): its exact static limit bounds the cap.
            let weak = DeviceParams::new(
                nominal.mass_kg() * (1.0 + delta),
                nominal.damping_ns_per_m() * (1.0 - delta),
                0.0,
            )
            .unwrap();
            let limit = SampledLoop::new(weak, period, None, 0)
                .unwrap()
                .static_limit_n_per_m()
                .unwrap();
            let c = cap(delta);
            assert!(
                c <= 0.95 * limit * (1.0 + 1e-9),
                "δ {delta}: cap {c} above 95 % of {limit}"
            );
            assert!(c >= 0.9 * 0.95 * limit, "δ {delta}: cap {c} far below 95 % of {limit}");
            assert!(c < exact);
        }
    }
}
