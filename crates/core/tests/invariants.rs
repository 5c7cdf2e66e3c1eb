//! Controller invariants under random, hostile input sequences (issue #8, part 1).
//!
//! Every controller of [`ControllerKind::ALL`] (new kinds are covered as they are
//! registered) is driven through random sequences of *segments*: free motion,
//! long stiff contacts, contact/no-contact toggling, force sign flips, and wild
//! samples (penetrations 1e-300 … 1e3, forces up to 1e300, ±0, subnormals, NaN,
//! ±∞). After every step the rules of `crates/core/src/controller.rs` are checked:
//!
//! 1. the commanded force is finite and `|F| ≤ force_limit_n`;
//! 2. a NaN/∞ position or environment force, or a position beyond a reading's
//!    bound (|x| > 1e3 m), holds the previous force and adds
//!    exactly one to `Diagnostics::nonfinite_inputs`; the counter never moves by
//!    more than one per step, and whenever it moves the previous force is held;
//! 3. out of contact (`x ≤ 0`, or `F_e ≤ 0` for controllers that read `F_e`) the
//!    force is exactly 0;
//! 4. per-controller bounds known independently of the code: pass-through commands
//!    `min(F_e, limit)`; C1/C2 render `0 ≤ k_c ≤ k_dis` (eq 30/39); C1 stays below
//!    α = 452.80 N/m (condition III at k̇ = 0; the cap of eq 28) so `0 ≤ F ≤ α·x`; C2 with the exact
//!    FOH inverse obeys the rate limit of eq 38 with the closed form
//!    `h(k) = 2k − 1 − (1 + m_d²)/(b_d − m_d)` (`H'(0) = 0`, Table 1 at k̇ = 0 with b_eff = b_d).
//!
//! Step count: `HISS_INVARIANT_STEPS` per controller (default [`CI_STEPS_PER_CONTROLLER`],
//! sized for CI); `HISS_INVARIANT_STEPS=1000000 cargo test --release -p haptic-iss-core
//! --test invariants` runs the full count, [`FULL_STEPS_PER_CONTROLLER`].
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    dead_code
)]

use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec, RateReference};
use haptic_iss_core::{Compensator, Controller, Sample};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestError, TestRunner};
use std::cell::Cell;

/// Steps per controller when `HISS_INVARIANT_STEPS` is not set (CI size).
pub const CI_STEPS_PER_CONTROLLER: u64 = 20_000;
/// Steps per controller of the full run (issue #8: ≥ 10⁶).
pub const FULL_STEPS_PER_CONTROLLER: u64 = 1_000_000;

/// α of the Omega.7 at T = 2 ms: 452.80 N/m (condition III of Table 1 at k̇ = 0), with a margin for its ±0.5 % statement.
const ALPHA_BOUND_N_PER_M: f64 = 452.80 * 1.005;
const T_S: f64 = 0.002;
const MASS_KG: f64 = 0.285;
const DAMPING_NS_PER_M: f64 = 0.739;

/// `h(k)` of the exact FOH compensator (`H'(0) = 0`), typed from the closed form of
/// condition III with `A = b_d − m_d`: `h(k) = 2k − 1 − (1 + m_d²)/(b_d − m_d)`.
fn h_exact_foh(k_n_per_m: f64) -> f64 {
    2.0 * k_n_per_m - 1.0 - (1.0 + MASS_KG * MASS_KG) / (DAMPING_NS_PER_M - MASS_KG)
}

/// Steps per controller from `HISS_INVARIANT_STEPS`, or the CI default.
pub fn steps_from_env() -> u64 {
    std::env::var("HISS_INVARIANT_STEPS")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .filter(|&n| n > 0)
        .unwrap_or(CI_STEPS_PER_CONTROLLER)
}

/// One stretch of a random input sequence.
#[derive(Debug, Clone)]
pub enum Segment {
    /// Out of contact: `x ≤ 0`, `F_e = 0`.
    Free {
        len: u32,
        position_m: f64,
        velocity_m_per_s: f64,
    },
    /// A long contact with a stiff linear wall, `F_e = k·x`, `x` oscillating around `x0`.
    Stiff {
        len: u32,
        x0_m: f64,
        stiffness_n_per_m: f64,
        wobble: f64,
        wobble_rad_per_step: f64,
    },
    /// Contact and no contact on alternate samples.
    Toggle {
        len: u32,
        x_m: f64,
        force_n: f64,
        negative_force: bool,
    },
    /// Positive penetration, the force flipping sign every sample.
    SignFlip { len: u32, x_m: f64, force_n: f64 },
    /// Arbitrary samples, non-finite values included.
    Wild { samples: Vec<Sample> },
}

impl Segment {
    /// Appends this segment's samples to `out`.
    pub fn expand(&self, out: &mut Vec<Sample>) {
        match *self {
            Segment::Free {
                len,
                position_m,
                velocity_m_per_s,
            } => out.extend((0..len).map(|_| Sample::new(position_m, 0.0).with_velocity(velocity_m_per_s))),
            Segment::Stiff {
                len,
                x0_m,
                stiffness_n_per_m,
                wobble,
                wobble_rad_per_step,
            } => {
                let mut previous = x0_m;
                for i in 0..len {
                    let x = x0_m * (1.0 + wobble * (f64::from(i) * wobble_rad_per_step).sin());
                    out.push(Sample::new(x, stiffness_n_per_m * x).with_velocity((x - previous) / T_S));
                    previous = x;
                }
            }
            Segment::Toggle {
                len,
                x_m,
                force_n,
                negative_force,
            } => {
                for i in 0..len {
                    out.push(if i % 2 == 0 {
                        Sample::new(x_m, force_n)
                    } else if negative_force {
                        Sample::new(x_m, -force_n)
                    } else {
                        Sample::new(-x_m, 0.0)
                    });
                }
            }
            Segment::SignFlip { len, x_m, force_n } => out.extend(
                (0..len).map(|i| Sample::new(x_m, if i % 2 == 0 { force_n } else { -force_n }).with_velocity(0.0)),
            ),
            Segment::Wild { ref samples } => out.extend_from_slice(samples),
        }
    }
}

/// Log-uniform magnitudes `10^lo … 10^hi`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e| 10f64.powf(e))
}

/// Any f64 a broken sensor or a bug upstream could deliver.
fn wild_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => (log_uniform(-300.0, 3.0), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m }),
        3 => (log_uniform(-3.0, 300.0), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m }),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(5e-324),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

fn wild_sample() -> impl Strategy<Value = Sample> {
    (wild_value(), wild_value(), wild_value()).prop_map(|(x, v, f)| Sample::new(x, f).with_velocity(v))
}

/// Penetrations 1e-300 … 1e3 m.
fn penetration() -> impl Strategy<Value = f64> {
    prop_oneof![4 => log_uniform(-6.0, -1.0), 1 => log_uniform(-300.0, 3.0)]
}

/// Forces 1e-3 … 1e300 N, mostly in the haptic range.
fn force() -> impl Strategy<Value = f64> {
    prop_oneof![4 => log_uniform(-3.0, 2.0), 1 => log_uniform(-3.0, 300.0)]
}

fn segment() -> impl Strategy<Value = Segment> {
    prop_oneof![
        2 => (1u32..50, log_uniform(-300.0, 0.0), -1.0f64..1.0).prop_map(|(len, d, v)| Segment::Free {
            len,
            position_m: -d,
            velocity_m_per_s: v,
        }),
        4 => (
            50u32..1500,
            penetration(),
            log_uniform(-2.0, 9.0),
            0.0f64..0.9,
            0.0f64..0.5
        )
            .prop_map(|(len, x0_m, stiffness_n_per_m, wobble, wobble_rad_per_step)| Segment::Stiff {
                len,
                x0_m,
                stiffness_n_per_m,
                wobble,
                wobble_rad_per_step,
            }),
        2 => (2u32..100, penetration(), force(), any::<bool>()).prop_map(|(len, x_m, force_n, negative_force)| {
            Segment::Toggle {
                len,
                x_m,
                force_n,
                negative_force,
            }
        }),
        1 => (2u32..100, penetration(), force()).prop_map(|(len, x_m, force_n)| Segment::SignFlip {
            len,
            x_m,
            force_n,
        }),
        3 => proptest::collection::vec(wild_sample(), 1..60).prop_map(|samples| Segment::Wild { samples }),
    ]
}

/// The per-case controller options that vary: saturation, rate reference, C2 compensator.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    pub force_limit_n: f64,
    pub rendered_reference: bool,
    pub rounded_compensator: bool,
}

fn variant() -> impl Strategy<Value = Variant> {
    (
        prop_oneof![Just(f64::INFINITY), log_uniform(-3.0, 4.0)],
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(force_limit_n, rendered_reference, rounded_compensator)| Variant {
            force_limit_n,
            rendered_reference,
            rounded_compensator,
        })
}

/// A random case: one controller configuration and one input sequence.
pub fn case() -> impl Strategy<Value = (Variant, Vec<Segment>)> {
    (variant(), proptest::collection::vec(segment(), 1..10))
}

/// The spec a case builds for `kind`.
pub fn spec_for(kind: ControllerKind, v: &Variant) -> ControllerSpec {
    let mut spec = ControllerSpec::paper(kind);
    spec.force_limit_n = v.force_limit_n;
    if v.rendered_reference {
        spec.reference = RateReference::Rendered;
    }
    if v.rounded_compensator {
        spec.compensator = Compensator::paper_rounded();
    }
    spec
}

fn fail<T>(msg: String) -> Result<T, TestCaseError> {
    Err(TestCaseError::fail(msg))
}

/// Runs one case through `kind`, checking every rule of the module docs after every
/// step. Returns the number of steps run.
pub fn check_case(kind: ControllerKind, v: &Variant, segments: &[Segment]) -> Result<u64, TestCaseError> {
    let spec = spec_for(kind, v);
    let mut c = AnyController::from_spec(&spec).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
    let mut samples = Vec::new();
    for s in segments {
        s.expand(&mut samples);
    }
    check_sequence(&mut c, &Rules::for_kind(kind, v), &samples)
}

/// Which rules apply to a controller.
#[derive(Debug, Clone)]
pub struct Rules {
    /// Name for messages.
    pub name: String,
    /// Saturation of the controller, N.
    pub force_limit_n: f64,
    /// Out of contact also when `F_e ≤ 0` (every controller that reads `F_e`; not VC,
    /// whose proxy lives in its own environment model).
    pub reads_env_force: bool,
    /// Pass-through: `F = min(F_e, limit)` in contact.
    pub pass_through: bool,
    /// Rate-limited stiffness without a compensator in the force path: `0 ≤ k_c ≤ k_dis`, `F ≥ 0`.
    pub stiffness_limited: bool,
    /// Compensator after the limiter (C2): `0 ≤ k_c ≤ k_dis` only.
    pub compensated: bool,
    /// C1: `k_c ≤ α`.
    pub alpha_cap: bool,
    /// C2 with the exact FOH inverse and the measured reference: the eq-38 limit with the closed-form `h`.
    pub exact_c2_rate: bool,
}

impl Rules {
    /// Only the rules every controller follows.
    pub fn generic(name: &str, force_limit_n: f64) -> Self {
        Self {
            name: name.into(),
            force_limit_n,
            reads_env_force: true,
            pass_through: false,
            stiffness_limited: false,
            compensated: false,
            alpha_cap: false,
            exact_c2_rate: false,
        }
    }

    /// The rules of `kind` built with `v`.
    pub fn for_kind(kind: ControllerKind, v: &Variant) -> Self {
        let mut r = Self::generic(kind.as_str(), v.force_limit_n);
        r.reads_env_force = kind != ControllerKind::VirtualCoupling;
        r.pass_through = kind == ControllerKind::PassThrough;
        // By name, so that kinds registered later (e.g. "c3-foh") get their rules.
        r.stiffness_limited = matches!(kind.as_str(), "c1" | "c3");
        r.compensated = matches!(kind.as_str(), "c2" | "c3-foh");
        r.alpha_cap = kind == ControllerKind::C1;
        r.exact_c2_rate = kind == ControllerKind::C2 && !v.rounded_compensator && !v.rendered_reference;
        r
    }
}

/// Steps `c` through `samples`, checking every rule of `rules` after every step.
pub fn check_sequence(c: &mut impl Controller, rules: &Rules, samples: &[Sample]) -> Result<u64, TestCaseError> {
    let limit = rules.force_limit_n;
    let mut previous_force = 0.0f64;
    let mut previous_count = 0u64;
    // Last k(n−1) the rate limit of eq 38 starts from, tracked independently.
    let mut reference_k = 0.0f64;
    for (n, s) in samples.iter().enumerate() {
        let f = c.step(s);
        let d = c.diagnostics();
        let ctx = || format!("{} step {n}, sample {s:?}, diag {d:?}", rules.name);
        if !f.is_finite() {
            return fail(format!("non-finite force {f} at {}", ctx()));
        }
        if f.abs() > limit {
            return fail(format!("|F| = {} above force_limit_n = {limit} at {}", f.abs(), ctx()));
        }
        if d.force_n.to_bits() != f.to_bits() {
            return fail(format!("diagnostics force {} != returned {f} at {}", d.force_n, ctx()));
        }
        if d.observed_energy_j.is_nan() {
            // A NaN observer silently switches a passivity controller off.
            return fail(format!("observed energy turned NaN at {}", ctx()));
        }
        let count = d.nonfinite_inputs;
        if count < previous_count || count > previous_count + 1 {
            return fail(format!("nonfinite_inputs {previous_count} -> {count} at {}", ctx()));
        }
        let held = count == previous_count + 1;
        if held && f.to_bits() != previous_force.to_bits() {
            return fail(format!(
                "counter moved but the force {f} is not the held {previous_force} at {}",
                ctx()
            ));
        }
        // Independently of `Sample::position_and_force_valid`: the documented bounds.
        let bad_input = !(s.position_m.abs() <= 1e3 && s.env_force_n.is_finite());
        if bad_input && !held {
            return fail(format!("non-finite input not counted/held at {}", ctx()));
        }
        let x = s.position_m;
        let f_e = s.env_force_n;
        if !bad_input && !held {
            let out_of_contact = !(x > 0.0) || (rules.reads_env_force && !(f_e > 0.0));
            if out_of_contact && s.velocity_m_per_s.is_finite() && f != 0.0 {
                return fail(format!("force {f} out of contact at {}", ctx()));
            }
            if rules.pass_through && !out_of_contact && f != f_e.min(limit) {
                return fail(format!(
                    "pass-through commanded {f}, expected min(F_e, limit) at {}",
                    ctx()
                ));
            }
            if (rules.stiffness_limited || rules.compensated) && !out_of_contact {
                let k_dis = f_e / x;
                let k_c = d.rendered_stiffness_n_per_m;
                if !(k_c >= 0.0 && k_c <= k_dis * (1.0 + 1e-12)) {
                    return fail(format!("k_c = {k_c} outside [0, k_dis = {k_dis}] at {}", ctx()));
                }
                // No compensator: the force is k_c·x (then saturated), within [0, F_e] — up to the
                // rounding of k_dis = F_e/x, which is coarse when k_dis is subnormal (x ≈ 1e308).
                let f_e_bound = f_e.max(k_dis * x) * (1.0 + 1e-12);
                if rules.stiffness_limited && !(f >= 0.0 && f <= f_e_bound) {
                    return fail(format!("force {f} outside [0, F_e] at {}", ctx()));
                }
                if rules.alpha_cap {
                    if k_c > ALPHA_BOUND_N_PER_M {
                        return fail(format!("C1 k_c = {k_c} above alpha at {}", ctx()));
                    }
                    if !(f <= ALPHA_BOUND_N_PER_M * x * (1.0 + 1e-12)) {
                        return fail(format!("C1 force {f} above alpha·x at {}", ctx()));
                    }
                }
                if rules.exact_c2_rate {
                    let max_k = reference_k + h_exact_foh(reference_k) * T_S;
                    let allowed = max_k.max(0.0) * (1.0 + 1e-9) + 1e-9;
                    if !(k_c <= allowed) {
                        return fail(format!(
                            "C2 k_c = {k_c} above the eq-38 limit {max_k} from k(n-1) = {reference_k} at {}",
                            ctx()
                        ));
                    }
                }
            }
            // Mirror the state rule: measured k(n−1) is k_dis in contact, 0 out of contact.
            reference_k = if out_of_contact { 0.0 } else { f_e / x };
        }
        previous_force = f;
        previous_count = count;
    }
    Ok(samples.len() as u64)
}

/// Runs random cases through `kind` until at least `target_steps` steps have been
/// checked; returns the steps run, or the (shrunk) failing case.
pub fn run_kind(kind: ControllerKind, target_steps: u64) -> Result<u64, String> {
    run_with(kind.as_str(), target_steps, |v, segments| check_case(kind, v, segments))
}

/// Runs random cases through `check` until at least `target_steps` steps have been
/// checked (used by [`run_kind`] and for controllers built outside `AnyController`).
pub fn run_with(
    name: &str,
    target_steps: u64,
    check: impl Fn(&Variant, &[Segment]) -> Result<u64, TestCaseError>,
) -> Result<u64, String> {
    let total = Cell::new(0u64);
    // A case expands to ≈ 3000 steps on average (5 segments, stiff ones up to 1500).
    const AVERAGE_STEPS_PER_CASE: u64 = 3000;
    while total.get() < target_steps {
        let remaining = target_steps - total.get();
        let cases = (remaining / AVERAGE_STEPS_PER_CASE).clamp(1, 4096) as u32;
        let config = Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner = TestRunner::new(config);
        let result = runner.run(&case(), |(v, segments)| {
            let steps = check(&v, &segments)?;
            total.set(total.get() + steps);
            Ok(())
        });
        match result {
            Ok(()) => {}
            Err(TestError::Fail(why, (v, segments))) => {
                return Err(format!("{name}: {why}\nminimal case: {v:?}\n{segments:?}"))
            }
            Err(TestError::Abort(why)) => return Err(format!("{name}: aborted: {why}")),
        }
    }
    Ok(total.get())
}

#[test]
fn every_controller_keeps_its_invariants_under_random_sequences() {
    let target = steps_from_env();
    let mut failures = Vec::new();
    for kind in ControllerKind::ALL {
        match run_kind(kind, target) {
            Ok(steps) => assert!(steps >= target, "{}: only {steps} steps", kind.as_str()),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// A controller that breaks one rule on purpose, to show the checker can fail.
struct Broken {
    inner: AnyController,
    fault: Fault,
    steps: u32,
}

#[derive(Clone, Copy, PartialEq)]
enum Fault {
    NanAtStep3,
    IgnoreLimit,
    ForceOutOfContact,
    SkipRateLimit,
}

impl Controller for Broken {
    fn step(&mut self, s: &Sample) -> f64 {
        self.steps += 1;
        let f = self.inner.step(s);
        match self.fault {
            Fault::NanAtStep3 if self.steps == 3 => f64::NAN,
            Fault::IgnoreLimit => s.env_force_n,
            Fault::ForceOutOfContact if !(s.position_m > 0.0) => 0.1,
            _ => f,
        }
    }
    fn reset(&mut self) {}
    fn diagnostics(&self) -> haptic_iss_core::Diagnostics {
        let mut d = self.inner.diagnostics();
        if self.fault == Fault::SkipRateLimit {
            d.rendered_stiffness_n_per_m = d.displayed_stiffness_n_per_m;
        }
        d
    }
    fn name(&self) -> &'static str {
        "broken"
    }
}

#[test]
fn checker_rejects_controllers_that_break_the_rules() {
    let v = Variant {
        force_limit_n: 1.0,
        rendered_reference: false,
        rounded_compensator: false,
    };
    let mut samples = Vec::new();
    // 10 N at 10 mm (1000 N/m): above the 1 N limit and above what C2 may render at onset.
    Segment::Stiff {
        len: 10,
        x0_m: 0.01,
        stiffness_n_per_m: 1000.0,
        wobble: 0.0,
        wobble_rad_per_step: 0.0,
    }
    .expand(&mut samples);
    Segment::Free {
        len: 3,
        position_m: -0.01,
        velocity_m_per_s: 0.0,
    }
    .expand(&mut samples);
    for (kind, fault) in [
        (ControllerKind::PassThrough, Fault::NanAtStep3),
        (ControllerKind::PassThrough, Fault::IgnoreLimit),
        (ControllerKind::PassThrough, Fault::ForceOutOfContact),
        (ControllerKind::C2, Fault::SkipRateLimit),
    ] {
        let inner = AnyController::from_spec(&spec_for(kind, &v)).unwrap();
        // The honest controller passes …
        let mut honest = inner;
        let rules = Rules::for_kind(kind, &v);
        assert_eq!(check_sequence(&mut honest, &rules, &samples).unwrap(), 13);
        // … the broken one is caught.
        let mut broken = Broken { inner, fault, steps: 0 };
        assert!(check_sequence(&mut broken, &rules, &samples).is_err());
    }
}

#[test]
fn nonfinite_inputs_hold_the_previous_force_and_are_counted() {
    for kind in ControllerKind::ALL {
        let mut c = AnyController::from_spec(&ControllerSpec::paper(kind)).unwrap();
        // Stiff contact at 200 N/m, 5 mm (below α, so C1 passes it): after a few steps
        // every controller commands some force.
        let good = Sample::new(0.005, 1.0).with_velocity(0.0);
        let mut f = 0.0;
        for _ in 0..20 {
            f = c.step(&good);
        }
        for (i, bad) in [
            Sample::new(f64::NAN, 1.0),
            Sample::new(0.005, f64::INFINITY),
            Sample::new(f64::NEG_INFINITY, f64::NAN),
            // Finite but beyond a reading: a sensor glitch, held like NaN (a 1e300 m
            // sample made C4-FOH's compensator ring at ±1e302 N for two seconds).
            Sample::new(1e300, 1.0),
            Sample::new(1000.5, 1.0),
            Sample::new(-f64::MAX, -1e7),
        ]
        .iter()
        .enumerate()
        {
            assert_eq!(c.step(bad).to_bits(), f.to_bits(), "{} {bad:?}", kind.as_str());
            assert_eq!(c.diagnostics().nonfinite_inputs, i as u64 + 1, "{}", kind.as_str());
        }
        // A stiff wall's force is a reading, however large: 1e9 N/m at 1 cm is 1e7 N.
        let counted = c.diagnostics().nonfinite_inputs;
        c.step(&Sample::new(0.01, 1e7).with_velocity(0.0));
        assert_eq!(c.diagnostics().nonfinite_inputs, counted, "{}", kind.as_str());
    }
}

/// Regressions found by the random run (issue #8): one absurd but finite sample overflowed
/// the energy observer of FBA / TDPA to ±∞ or NaN, which switched the passivity bound off
/// (or zeroed it) for the rest of the session. Now the sample is held like a NaN, and
/// the bound works again on the next ordinary samples.
#[test]
fn an_absurd_finite_sample_does_not_poison_an_energy_observer() {
    for name in ["fba", "tdpa"] {
        let Some(kind) = ControllerKind::parse(name) else {
            continue; // not registered in this build
        };
        let mut c = AnyController::from_spec(&ControllerSpec::paper(kind)).unwrap();
        let mut samples = vec![
            Sample::new(1.0, 1.0).with_velocity(1.0),
            Sample::new(f64::MAX, f64::MAX).with_velocity(1.0),
            Sample::new(1.0, 5e-324).with_velocity(1.0),
            Sample::new(-1.2e223, 1.0).with_velocity(1.0),
        ];
        // Then a long ordinary press: 2 mm at 1000 N/m.
        for _ in 0..200 {
            samples.push(Sample::new(0.002, 2.0).with_velocity(0.0));
        }
        let rules = Rules::generic(name, f64::INFINITY);
        check_sequence(&mut c, &rules, &samples).unwrap();
        assert!(
            c.diagnostics().observed_energy_j.is_finite(),
            "{name}: {:?}",
            c.diagnostics()
        );
    }
}
