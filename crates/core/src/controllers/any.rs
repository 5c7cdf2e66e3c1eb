//! Run-time choice of controller without allocation: [`AnyController`] is an enum
//! over every controller, built from a [`ControllerSpec`]. The CLI, the simulator,
//! the C ABI and Python all select controllers through it.

use crate::compensator::Compensator;
use crate::controller::{Controller, Diagnostics, Sample};
use crate::controllers::{
    c3_lambda_per_s, C4Config, Fba, FbaConfig, IssController, IssControllerConfig, PassThrough, RateReference,
    RateStart, Tdpa, TdpaVariant, VirtualCoupling, VirtualCouplingConfig, C4, PAPER_DAMPING_SCALE,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::environment::{AnyEnvironment, HuntCrossley};
use crate::error::ParamError;
use crate::iss::RateBoundaryForm;
use crate::sampled::LadderOptions;

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// No control.
    PassThrough,
    /// ISS rate limit + α cap (eqs 26–30).
    C1,
    /// FOH-inverse compensator + ISS rate limit (eqs 31–39).
    C2,
    /// C1's structure on the weighted certificate (docs/CERTIFICATE.md), no compensator.
    C3,
    /// C3 with C2's compensator `C(z)` in the force path (`ControllerSpec::compensator`).
    C3Compensated,
    /// The rendered stiffness on the sampled-loop certificate's ladder (docs/CERTIFICATE.md section 10).
    C4,
    /// C4 with C2's compensator `C(z)` in the force path (`ControllerSpec::compensator`).
    C4Compensated,
    /// Virtual coupling (eq 43).
    VirtualCoupling,
    /// Force-bounding approach with the memory-effect damping scale (paper ref \[9\]; docs/BASELINES.md).
    Fba,
    /// Time-domain passivity: observer + variable damper (Hannaford & Ryu 2002; docs/BASELINES.md).
    Tdpa,
}

impl ControllerKind {
    /// Every kind, in the order reports list them.
    pub const ALL: [ControllerKind; 10] = [
        ControllerKind::PassThrough,
        ControllerKind::VirtualCoupling,
        ControllerKind::Fba,
        ControllerKind::Tdpa,
        ControllerKind::C1,
        ControllerKind::C2,
        ControllerKind::C3,
        ControllerKind::C3Compensated,
        ControllerKind::C4,
        ControllerKind::C4Compensated,
    ];

    /// The short name used on command lines and in files.
    pub const fn as_str(self) -> &'static str {
        match self {
            ControllerKind::PassThrough => "passthrough",
            ControllerKind::C1 => "c1",
            ControllerKind::C2 => "c2",
            ControllerKind::C3 => "c3",
            ControllerKind::C3Compensated => "c3-foh",
            ControllerKind::C4 => "c4",
            ControllerKind::C4Compensated => "c4-foh",
            ControllerKind::VirtualCoupling => "vc",
            ControllerKind::Fba => "fba",
            ControllerKind::Tdpa => "tdpa",
        }
    }
}

/// Everything needed to build any controller; fields a kind does not use are ignored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// Device the controller is designed for.
    pub device: DeviceParams,
    /// Sampling period.
    pub period: SamplingPeriod,
    /// Compensator for C2 and C3Compensated (default: exact FOH inverse).
    pub compensator: Compensator,
    /// Previous-stiffness reading of the rate limit (C1/C2).
    pub reference: RateReference,
    /// Exact, linearised or printed boundary (C1/C2).
    pub boundary_form: RateBoundaryForm,
    /// `k(n−1)` at contact onset (C1/C2).
    pub rate_start: RateStart,
    /// Saturation of the commanded force, N (`+∞` for none).
    pub force_limit_n: f64,
    /// Virtual coupling damping `b_vc`, N·s/m.
    pub vc_damping_ns_per_m: f64,
    /// Virtual coupling stiffness, N/m; `None` for the passive default (0.995 × 2(b_d − |b_vc|)/T).
    pub vc_stiffness_n_per_m: Option<f64>,
    /// The environment model the virtual coupling's proxy lives in.
    pub environment: AnyEnvironment,
    /// Samples of computation delay of the loop the controller runs in (C4's ladder
    /// is built for it).
    pub delay_samples: usize,
    /// How C4's ladder is built.
    pub ladder: LadderOptions,
    /// FBA's damping scale `β ∈ (0, 1]` of (B1) (docs/BASELINES.md; default ½).
    pub fba_damping_scale: f64,
    /// Which PO/PC `tdpa` runs (default: the textbook one of Hannaford & Ryu 2002).
    pub tdpa_variant: TdpaVariant,
}

impl ControllerSpec {
    /// The paper's defaults for `kind` on the Omega.7 at 2 ms in the Hunt–Crossley environment.
    pub fn paper(kind: ControllerKind) -> Self {
        Self {
            kind,
            device: DeviceParams::OMEGA7,
            period: SamplingPeriod::PAPER,
            compensator: Compensator::exact_foh_inverse(),
            reference: RateReference::Measured,
            boundary_form: RateBoundaryForm::Exact,
            rate_start: RateStart::Zero,
            force_limit_n: f64::INFINITY,
            vc_damping_ns_per_m: 0.0,
            vc_stiffness_n_per_m: None,
            environment: AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
            delay_samples: 0,
            ladder: LadderOptions::default(),
            fba_damping_scale: PAPER_DAMPING_SCALE,
            tdpa_variant: TdpaVariant::Textbook,
        }
    }
}

/// Any controller of the toolkit (enum dispatch, no allocation).
///
/// Every variant lives inline, so the enum is as large as the largest one (C4 with its
/// stiffness ladder, about 25 kB); that is the price of selecting at run time without a
/// heap. [`AnyController::with_concrete_copy`] copies only the variant in use.
#[derive(Debug, Clone, Copy)]
#[allow(clippy::large_enum_variant)]
pub enum AnyController {
    /// Pass-through.
    PassThrough(PassThrough),
    /// C1, C2, C3 or C3 with compensator.
    Iss(IssController),
    /// Virtual coupling.
    VirtualCoupling(VirtualCoupling<AnyEnvironment>),
    /// Force-bounding approach.
    Fba(Fba),
    /// Time-domain passivity approach.
    Tdpa(Tdpa),
    /// C4 or C4 with compensator.
    C4(C4),
}

impl AnyController {
    /// Builds the controller a spec describes.
    pub fn from_spec(spec: &ControllerSpec) -> Result<Self, ParamError> {
        Ok(match spec.kind {
            ControllerKind::PassThrough => {
                AnyController::PassThrough(PassThrough::new().with_force_limit(spec.force_limit_n)?)
            }
            ControllerKind::C1 => AnyController::Iss(IssController::new(
                IssControllerConfig::c1_delayed(spec.device, spec.period, spec.delay_samples)?
                    .with_reference(spec.reference)
                    .with_start(spec.rate_start)
                    .with_checked_boundary_form_delayed(spec.boundary_form, spec.delay_samples)?
                    .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::C2 => AnyController::Iss(IssController::new(
                IssControllerConfig::c2_delayed(spec.device, spec.period, spec.compensator, spec.delay_samples)?
                    .with_reference(spec.reference)
                    .with_start(spec.rate_start)
                    .with_checked_boundary_form_delayed(spec.boundary_form, spec.delay_samples)?
                    .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::C3 => AnyController::Iss(IssController::new(
                IssControllerConfig::c3_delayed(
                    spec.device,
                    spec.period,
                    None,
                    c3_lambda_per_s(spec.device),
                    spec.delay_samples,
                )?
                .with_reference(spec.reference)
                .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::C3Compensated => AnyController::Iss(IssController::new(
                IssControllerConfig::c3_delayed(
                    spec.device,
                    spec.period,
                    Some(spec.compensator),
                    c3_lambda_per_s(spec.device),
                    spec.delay_samples,
                )?
                .with_reference(spec.reference)
                .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::C4 => AnyController::C4(C4::new(
                C4Config::new(spec.device, spec.period, spec.delay_samples, spec.ladder)?
                    .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::C4Compensated => AnyController::C4(C4::new(
                C4Config::compensated(
                    spec.device,
                    spec.period,
                    spec.compensator,
                    spec.delay_samples,
                    spec.ladder,
                )?
                .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::VirtualCoupling => {
                let cfg = match spec.vc_stiffness_n_per_m {
                    Some(k) => VirtualCouplingConfig::new(k, spec.vc_damping_ns_per_m, spec.period)?,
                    None => VirtualCouplingConfig::passive_default(spec.device, spec.period, spec.vc_damping_ns_per_m)?,
                };
                AnyController::VirtualCoupling(VirtualCoupling::new(
                    cfg.with_force_limit(spec.force_limit_n)?,
                    spec.environment,
                ))
            }
            ControllerKind::Fba => AnyController::Fba(Fba::new(
                FbaConfig::new(spec.device, spec.period)
                    .with_damping_scale(spec.fba_damping_scale)?
                    .with_force_limit(spec.force_limit_n)?,
            )),
            ControllerKind::Tdpa => AnyController::Tdpa(Tdpa::new(
                spec.tdpa_variant
                    .config(spec.device, spec.period)
                    .with_force_limit(spec.force_limit_n)?,
            )),
        })
    }
}

macro_rules! dispatch {
    ($self:ident, $c:ident => $e:expr) => {
        match $self {
            AnyController::PassThrough($c) => $e,
            AnyController::Iss($c) => $e,
            AnyController::VirtualCoupling($c) => $e,
            AnyController::Fba($c) => $e,
            AnyController::Tdpa($c) => $e,
            AnyController::C4($c) => $e,
        }
    };
}

/// Work to do with the concrete controller inside an [`AnyController`]:
/// [`AnyController::with_concrete`] chooses the variant once and calls
/// [`run`](Self::run) with it, so a loop of many steps is compiled for that controller
/// (its step inlined, no choice per sample) instead of for the enum.
pub trait WithController {
    /// What the work returns.
    type Output;
    /// Does the work with `controller`.
    fn run<C: Controller>(self, controller: &mut C) -> Self::Output;
}

impl AnyController {
    /// Calls `work` with the concrete controller (see [`WithController`]).
    #[inline]
    pub fn with_concrete<W: WithController>(&mut self, work: W) -> W::Output {
        dispatch!(self, c => work.run(c))
    }

    /// Calls `work` with a copy of the concrete controller, leaving `self` as it is: only
    /// the variant's own bytes are copied (a pass-through's few, not the size of the
    /// largest variant, C4 with its ladder), once per run of a sweep or fault matrix.
    #[inline]
    pub fn with_concrete_copy<W: WithController>(&self, work: W) -> W::Output {
        dispatch!(self, c => work.run(&mut { *c }))
    }
}

impl Controller for AnyController {
    #[inline]
    fn step(&mut self, sample: &Sample) -> f64 {
        dispatch!(self, c => c.step(sample))
    }
    fn reset(&mut self) {
        dispatch!(self, c => c.reset())
    }
    fn diagnostics(&self) -> Diagnostics {
        dispatch!(self, c => c.diagnostics())
    }
    fn name(&self) -> &'static str {
        dispatch!(self, c => c.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_build() {
        for k in ControllerKind::ALL {
            assert_eq!(ControllerKind::parse(k.as_str()), Some(k));
            let c = AnyController::from_spec(&ControllerSpec::paper(k)).unwrap();
            assert_eq!(c.name(), k.as_str());
        }
        assert_eq!(ControllerKind::parse("nope"), None);
    }

    /// C1 and C2 take the printed eqs 41/42 on the paper's loop and refuse them elsewhere
    /// (they would render with the Omega.7's boundary).
    #[test]
    fn printed_boundary_is_refused_off_the_papers_loop() {
        for kind in [ControllerKind::C1, ControllerKind::C2] {
            let paper = ControllerSpec {
                boundary_form: RateBoundaryForm::Printed,
                ..ControllerSpec::paper(kind)
            };
            assert!(AnyController::from_spec(&paper).is_ok(), "{kind:?}");
            let other = ControllerSpec {
                period: SamplingPeriod::new(0.001).unwrap(),
                ..paper
            };
            let e = AnyController::from_spec(&other).err().unwrap();
            assert_eq!(e.field, "period_s", "{kind:?}");
            let delayed = ControllerSpec {
                delay_samples: 1,
                ..paper
            };
            assert_eq!(AnyController::from_spec(&delayed).err().unwrap().field, "delay_samples");
        }
    }

    /// `with_concrete_copy` steps a copy: the same forces as a fresh controller, and the
    /// original keeps its initial state (C1–C4 render 0 N at contact onset, so a state
    /// carried over would show in the original's own steps afterwards).
    #[test]
    fn with_concrete_copy_steps_a_copy_and_leaves_the_original() {
        use crate::controller::Sample;
        struct Steps;
        impl WithController for Steps {
            type Output = [u64; 3];
            fn run<C: Controller>(self, c: &mut C) -> [u64; 3] {
                [0.004, 0.005, 0.006].map(|x| c.step(&Sample::new(x, 300.0 * x)).to_bits())
            }
        }
        for k in ControllerKind::ALL {
            let mut original = AnyController::from_spec(&ControllerSpec::paper(k)).unwrap();
            let mut fresh = original;
            let copied = original.with_concrete_copy(Steps);
            assert_eq!(copied, fresh.with_concrete(Steps), "{}", k.as_str());
            assert_eq!(
                original.with_concrete(Steps),
                copied,
                "{}: the original moved",
                k.as_str()
            );
        }
    }

    #[test]
    fn c3_foh_puts_the_compensator_in_the_force_path() {
        use crate::controller::Sample;
        // Contact onset renders 0 (r(0) = 0), then k_dis = 600 N/m < cap passes: C3 commands
        // 6 N; through C(z) = (z − e⁻²)/(½(1 + e⁻²)z + ½(1 − 3e⁻²)) from rest the first
        // nonzero output is 6/(½(1 + e⁻²)) = 10.5697 N.
        let mut plain = AnyController::from_spec(&ControllerSpec::paper(ControllerKind::C3)).unwrap();
        let mut comp = AnyController::from_spec(&ControllerSpec::paper(ControllerKind::C3Compensated)).unwrap();
        for c in [&mut plain, &mut comp] {
            assert_eq!(c.step(&Sample::new(0.01, 6.0)), 0.0);
        }
        assert!((plain.step(&Sample::new(0.01, 6.0)) - 6.0).abs() < 1e-12);
        let den_z = 0.5 * (1.0 + libm::exp(-2.0));
        assert!((comp.step(&Sample::new(0.01, 6.0)) - 6.0 / den_z).abs() < 1e-9);
    }
}
