//! Controllers C1 and C2: the ISS rate limit on the displayed stiffness.
//!
//! Both follow the same steps (eqs 26–30 and 38–39):
//!
//! 1. `k_dis(n) = F_e(n)/x_h(n)` (eq 1); `k̇_dis(n)` by backward Euler (eq 26).
//! 2. `max k(n) = k(n−1) + b(k(n−1))·T` (eq 27 / 38), with `b = g` (C1) or `h` (C2)
//!    the condition-III rate boundary of [`IssModel::rate_boundary`]; C1 also
//!    takes `min{…, α}` (eqs 28–29).
//! 3. `k_c(n) = max k(n)` if `k_dis(n) ≥ max k(n)`, else `k_dis(n)` (eq 30 / 39),
//!    clamped at `k_c ≥ 0`.
//! 4. `F_c(n) = k_c(n)·x_h(n)`; C2 passes it through `C(z)` (eq 32) before the hold.
//!
//! `k(n−1)` is the *measured* `k_dis(n−1)` by default, as the paper reads; the
//! previously *rendered* `k_c(n−1)` is available as [`RateReference::Rendered`].
//! The two behave very differently (docs/ERRATA.md §7): since `g(0) < 0`, a limit on the
//! rendered stiffness never lifts `k_c` off zero at contact onset.

use crate::compensator::{Compensator, CompensatorState};
use crate::controller::{
    check_force_limit, hold_on_nonfinite, render_stiffness, ActiveLimit, Controller, Diagnostics, Sample,
    StiffnessDecision,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::iss::{IssModel, RateBoundaryForm};
use crate::weighted::WeightedCertificate;
use crate::ParamError;

/// Which stiffness `k(n−1)` the rate limit of eq 27/38 starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RateReference {
    /// The measured `k_dis(n−1)` (the paper's reading; default).
    #[default]
    Measured,
    /// The rendered `k_c(n−1)` (a strict rate limit on what the device renders).
    Rendered,
}

/// `k(n−1)` at the first sample of a contact, where there is no previous sample in contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RateStart {
    /// 0: the contact starts from free space (default; the paper's `k(0) = 0`).
    #[default]
    Zero,
    /// The first contact sample's own `k_dis`: the limit then acts from the second
    /// sample on, relative to where the contact started (a reading of the paper's
    /// hardware figures, docs/ERRATA.md).
    FirstContact,
}

/// Immutable configuration of C1/C2: everything precomputed from the device,
/// period and compensator. One configuration can drive many states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IssControllerConfig {
    /// The ISS model (device, period, `H'(0)`).
    pub model: IssModel,
    /// Exact or linearised boundary.
    pub boundary_form: RateBoundaryForm,
    /// Static cap on `k_c` (α for C1), N/m; `None` for no cap (C2).
    pub static_cap_n_per_m: Option<f64>,
    /// Which previous stiffness the rate limit starts from.
    pub reference: RateReference,
    /// What `k(n−1)` is at the first sample of a contact.
    pub start: RateStart,
    /// Compensator `C(z)` in the force path (C2), or none (C1).
    pub compensator: Option<Compensator>,
    /// Saturation of the commanded force, N (`+∞` for none).
    pub force_limit_n: f64,
    /// When set, the rate boundary comes from this weighted certificate instead of
    /// `model` (C3, `crate::weighted`); `model` then only describes the same loop.
    weighted: Option<WeightedCertificate>,
    name: &'static str,
}

impl IssControllerConfig {
    /// C1 (eqs 26–30): no compensator, `H'(0) = −T/2`, cap at α.
    pub fn c1(device: DeviceParams, period: SamplingPeriod) -> Self {
        let model = IssModel::uncompensated(device, period);
        Self::c1_on(model)
    }

    /// C1 for a loop with `delay_samples` samples of computation delay: the model's
    /// `H'(0) = −T/2 − D·T` (a delay of `D` samples adds `−D·T` to the slope of the
    /// sampled loop's `H` at 0), so α and `g(k)` are those of the delayed loop.
    /// `D = 0` is [`Self::c1`].
    pub fn c1_delayed(device: DeviceParams, period: SamplingPeriod, delay_samples: usize) -> Result<Self, ParamError> {
        let model = IssModel::new(device, period, delayed_hprime_s(None, period, delay_samples)?)?;
        Ok(Self::c1_on(model))
    }

    fn c1_on(model: IssModel) -> Self {
        Self {
            model,
            boundary_form: RateBoundaryForm::Exact,
            static_cap_n_per_m: alpha_cap(&model),
            reference: RateReference::Measured,
            start: RateStart::Zero,
            compensator: None,
            force_limit_n: f64::INFINITY,
            weighted: None,
            name: "c1",
        }
    }

    /// C2 (eqs 31–39): compensator `C(z)` in the force path, `H'(0)` computed from
    /// the compensator actually used (docs/ERRATA.md: the printed coefficients do not
    /// give `H'(0) = 0`), rate limit `h(k)`, no cap.
    pub fn c2(device: DeviceParams, period: SamplingPeriod, compensator: Compensator) -> Result<Self, ParamError> {
        Self::c2_delayed(device, period, compensator, 0)
    }

    /// C2 for a loop with `delay_samples` samples of computation delay:
    /// `H'(0)` is the compensator's minus `D·T`. With a delay `H'(0)` is usually `< 0`, so
    /// the model has a finite α, which then caps `k_c` as in C1 (without a cap the
    /// first-order model would certify stiffnesses the delayed loop cannot hold). A lead
    /// compensator can keep `H'(0) ≥ 0`; α is then unbounded and, as without a delay,
    /// there is no cap ([`alpha_cap`]).
    pub fn c2_delayed(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Compensator,
        delay_samples: usize,
    ) -> Result<Self, ParamError> {
        let model = IssModel::new(
            device,
            period,
            delayed_hprime_s(Some(&compensator), period, delay_samples)?,
        )?;
        let static_cap_n_per_m = if delay_samples == 0 { None } else { alpha_cap(&model) };
        Ok(Self {
            model,
            boundary_form: RateBoundaryForm::Exact,
            static_cap_n_per_m,
            reference: RateReference::Measured,
            start: RateStart::Zero,
            compensator: Some(compensator),
            force_limit_n: f64::INFINITY,
            weighted: None,
            name: "c2",
        })
    }

    /// A rate-limited controller on any model (used by C3 and by tests).
    pub fn custom(
        name: &'static str,
        model: IssModel,
        static_cap_n_per_m: Option<f64>,
        compensator: Option<Compensator>,
    ) -> Self {
        Self {
            model,
            boundary_form: RateBoundaryForm::Exact,
            static_cap_n_per_m,
            reference: RateReference::Measured,
            start: RateStart::Zero,
            compensator,
            force_limit_n: f64::INFINITY,
            weighted: None,
            name,
        }
    }

    /// A rate-limited controller whose rate boundary is the weighted certificate's
    /// (`WeightedCertificate::rate_boundary`, docs/CERTIFICATE.md); used by C3.
    pub fn custom_weighted(
        name: &'static str,
        certificate: WeightedCertificate,
        static_cap_n_per_m: Option<f64>,
        compensator: Option<Compensator>,
    ) -> Self {
        let mut config = Self::custom(name, *certificate.model(), static_cap_n_per_m, compensator);
        config.weighted = Some(certificate);
        config
    }

    /// The weighted certificate behind the rate boundary, if any (C3).
    pub fn weighted(&self) -> Option<&WeightedCertificate> {
        self.weighted.as_ref()
    }

    /// Rate boundary at `k(n−1)`: the weighted certificate's when set, else the
    /// paper's `g`/`h` (eqs 24/37) in the configured form.
    #[inline]
    fn rate_boundary(&self, previous_n_per_m: f64) -> Option<f64> {
        match &self.weighted {
            Some(w) => w.rate_boundary(previous_n_per_m),
            None => self.model.rate_boundary(previous_n_per_m, self.boundary_form),
        }
    }

    /// With the given previous-stiffness reading.
    pub fn with_reference(mut self, reference: RateReference) -> Self {
        self.reference = reference;
        self
    }

    /// With the given start of the rate limit at contact onset.
    pub fn with_start(mut self, start: RateStart) -> Self {
        self.start = start;
        self
    }

    /// With the given boundary form.
    pub fn with_boundary_form(mut self, form: RateBoundaryForm) -> Self {
        self.boundary_form = form;
        self
    }

    /// [`Self::with_boundary_form`], refusing a form that does not apply to the loop
    /// ([`IssModel::check_boundary_form`]: the printed eqs 41/42 belong to the Omega.7 at
    /// 2 ms alone).
    pub fn with_checked_boundary_form(self, form: RateBoundaryForm) -> Result<Self, ParamError> {
        self.model.check_boundary_form(form)?;
        Ok(self.with_boundary_form(form))
    }

    /// [`Self::with_checked_boundary_form`] for a configuration built with
    /// `delay_samples` of delay, which the printed boundary refuses by that name.
    pub fn with_checked_boundary_form_delayed(
        self,
        form: RateBoundaryForm,
        delay_samples: usize,
    ) -> Result<Self, ParamError> {
        self.model.check_boundary_form_delayed(form, delay_samples)?;
        Ok(self.with_boundary_form(form))
    }

    /// With a force saturation `> 0` (may be `+∞`).
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }

    /// `max k(n)` from `k(n−1)` (eqs 27–29 / 38) and which limit set it.
    #[inline]
    pub fn max_stiffness(&self, previous_n_per_m: f64) -> (f64, ActiveLimit) {
        let t = self.model.period_s();
        match (self.rate_boundary(previous_n_per_m), self.static_cap_n_per_m) {
            (Some(rate), Some(cap)) => {
                let by_rate = previous_n_per_m + rate * t;
                if by_rate <= cap {
                    (by_rate, ActiveLimit::Rate)
                } else {
                    (cap, ActiveLimit::StaticCap)
                }
            }
            (Some(rate), None) => (previous_n_per_m + rate * t, ActiveLimit::Rate),
            (None, Some(cap)) => (cap, ActiveLimit::NoBoundary),
            (None, None) => (previous_n_per_m, ActiveLimit::NoBoundary),
        }
    }
}

/// α as a static cap on `k_c`: 0 when no stiffness is certified (nothing may be
/// rendered), none when α is unbounded (`H'(0) ≥ 0`: the rate boundary alone limits
/// `k_c`). A cap of `+∞` would not do: where the rate boundary does not exist,
/// [`IssControllerConfig::max_stiffness`] returns the cap itself, which would let the
/// whole wall through.
fn alpha_cap(model: &IssModel) -> Option<f64> {
    match model.alpha_n_per_m() {
        None => Some(0.0),
        Some(a) => a.is_finite().then_some(a),
    }
}

/// `H'(0)` of the sampled loop with `compensator` (or none: `−T/2`) and
/// `delay_samples` samples of computation delay: `H'(0) − D·T`. At most
/// [`crate::sampled::MAX_CERTIFIED_DELAY_SAMPLES`] samples, as every certificate.
pub(crate) fn delayed_hprime_s(
    compensator: Option<&Compensator>,
    period: SamplingPeriod,
    delay_samples: usize,
) -> Result<f64, ParamError> {
    if delay_samples > crate::sampled::MAX_CERTIFIED_DELAY_SAMPLES {
        return Err(ParamError::new(
            "delay_samples",
            delay_samples as f64,
            "at most 4 samples of computation delay",
        ));
    }
    Ok(Compensator::loop_hprime_s(compensator, period.seconds(), delay_samples))
}

/// C1 or C2 with its state. See the module docs for the algorithm.
#[derive(Debug, Clone, Copy)]
pub struct IssController {
    config: IssControllerConfig,
    previous_measured_n_per_m: f64,
    previous_rendered_n_per_m: f64,
    compensator_state: CompensatorState,
    diag: Diagnostics,
}

impl IssController {
    /// A controller from a configuration, in its initial state.
    pub fn new(config: IssControllerConfig) -> Self {
        Self {
            config,
            previous_measured_n_per_m: 0.0,
            previous_rendered_n_per_m: 0.0,
            compensator_state: CompensatorState::default(),
            diag: Diagnostics::default(),
        }
    }

    /// C1 with the paper's defaults.
    pub fn c1(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self::new(IssControllerConfig::c1(device, period))
    }

    /// C2 with the given compensator and the paper's defaults.
    pub fn c2(device: DeviceParams, period: SamplingPeriod, compensator: Compensator) -> Result<Self, ParamError> {
        Ok(Self::new(IssControllerConfig::c2(device, period, compensator)?))
    }

    /// The configuration.
    pub fn config(&self) -> &IssControllerConfig {
        &self.config
    }

    fn leave_contact(&mut self) {
        self.previous_measured_n_per_m = 0.0;
        self.previous_rendered_n_per_m = 0.0;
        self.compensator_state = CompensatorState::default();
    }
}

impl Controller for IssController {
    fn step(&mut self, sample: &Sample) -> f64 {
        if !sample.position_and_force_valid() {
            return hold_on_nonfinite(&mut self.diag);
        }
        let x = sample.position_m;
        let f_e = sample.env_force_n;
        if !(x > 0.0 && f_e > 0.0) {
            self.leave_contact();
            let count = self.diag.nonfinite_inputs;
            self.diag = Diagnostics {
                nonfinite_inputs: count,
                ..Diagnostics::default()
            };
            return 0.0;
        }
        let k_dis = f_e / x;
        if !k_dis.is_finite() {
            // A finite force over a penetration of a few 1e-324 m: no stiffness to limit.
            return hold_on_nonfinite(&mut self.diag);
        }
        if self.config.start == RateStart::FirstContact && !self.diag.in_contact {
            // Contact onset: the rate limit starts from this sample's k_dis, not from 0.
            self.previous_measured_n_per_m = k_dis;
            self.previous_rendered_n_per_m = k_dis;
        }
        let previous = match self.config.reference {
            RateReference::Measured => self.previous_measured_n_per_m,
            RateReference::Rendered => self.previous_rendered_n_per_m,
        };
        let (max_k, limit) = self.config.max_stiffness(previous);
        // k_c = min(k_dis, max k) clamped at 0. Here k_dis > 0 (F_e > 0, x > 0), so the
        // clamp acts on the limit alone, which does not wait for this sample's k_dis.
        let (k_c, active) = if k_dis >= max_k {
            (max_k.max(0.0), limit)
        } else {
            (k_dis, ActiveLimit::None)
        };
        let decision = StiffnessDecision {
            displayed_n_per_m: k_dis,
            rendered_n_per_m: k_c,
            max_n_per_m: max_k,
            active,
        };
        let (out, comp_state) = render_stiffness(
            &mut self.diag,
            decision,
            x,
            self.config.compensator.as_ref(),
            self.compensator_state,
            self.config.force_limit_n,
        );
        if self.diag.active_limit != ActiveLimit::NonFinite {
            self.previous_measured_n_per_m = k_dis;
            self.previous_rendered_n_per_m = k_c;
            self.compensator_state = comp_state;
        }
        out
    }

    fn reset(&mut self) {
        *self = Self::new(self.config);
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        self.config.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn c1() -> IssController {
        IssController::c1(DeviceParams::OMEGA7, SamplingPeriod::PAPER)
    }

    #[test]
    fn first_contact_sample_renders_zero_then_follows() {
        let mut c = c1();
        // k_dis = 100 N/m at x = 1 mm. Step 1: k(n−1) = 0, g(0)·T < 0 ⇒ k_c = 0.
        assert_eq!(c.step(&Sample::new(0.001, 0.1)), 0.0);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::Rate);
        // Step 2: k(n−1) = k_dis(1) = 100; max k = 100 + g(100)·T ≈ 100.39 > 100 ⇒ k_c = k_dis.
        let f = c.step(&Sample::new(0.001, 0.1));
        assert_relative_eq!(f, 0.1, max_relative = 1e-12);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::None);
    }

    #[test]
    fn alpha_caps_c1() {
        let mut c = c1();
        let alpha = c.config().model.alpha_n_per_m().unwrap();
        for _ in 0..5 {
            c.step(&Sample::new(0.01, 10.0)); // k_dis = 1000 N/m
        }
        assert_relative_eq!(c.diagnostics().rendered_stiffness_n_per_m, alpha, max_relative = 1e-12);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::NoBoundary);
    }

    /// A lead compensator can leave `H'(0) − D·T > 0` (here 8.5·T − T): α is unbounded and
    /// delayed C2 keeps no static cap. Where the rate boundary does not exist (at k = 0 on
    /// 1 kg with 0.5 N·s/m: condition II, `b_d − m_d + H'(0)k > 0`, needs k > 33 N/m),
    /// `max k(n)` stays at `k(n−1) = 0`, as without a delay; a cap of `+∞` returned `+∞`
    /// there and rendered the whole wall at first contact.
    #[test]
    fn delayed_c2_with_an_unbounded_alpha_has_no_cap() {
        let weak = DeviceParams::new(1.0, 0.5, 0.0).unwrap();
        let lead = Compensator::new(0.9, 1.0, 0.0).unwrap();
        let t = SamplingPeriod::PAPER;
        assert!(Compensator::loop_hprime_s(Some(&lead), t.seconds(), 1) > 0.0);
        let delayed = IssControllerConfig::c2_delayed(weak, t, lead, 1).unwrap();
        assert_eq!(delayed.static_cap_n_per_m, None);
        assert_eq!(delayed.max_stiffness(0.0), (0.0, ActiveLimit::NoBoundary));
        let mut c = IssController::new(delayed);
        assert_eq!(c.step(&Sample::new(0.01, 10.0)), 0.0);
        // Nothing certified at all (no compensator, 1 kg with 0.5 N·s/m): a cap of 0.
        let none = IssControllerConfig::c1_delayed(weak, t, 1).unwrap();
        assert_eq!(none.static_cap_n_per_m, Some(0.0));
    }

    #[test]
    fn leaving_contact_resets_memory() {
        let mut c = c1();
        c.step(&Sample::new(0.001, 0.1));
        c.step(&Sample::new(0.001, 0.1));
        assert_eq!(c.step(&Sample::new(-0.001, 0.0)), 0.0);
        assert_eq!(c.step(&Sample::new(0.001, 0.1)), 0.0);
    }

    #[test]
    fn nonfinite_input_holds_previous_force() {
        let mut c = c1();
        c.step(&Sample::new(0.001, 0.1));
        let f = c.step(&Sample::new(0.001, 0.1));
        assert_eq!(c.step(&Sample::new(f64::NAN, 0.1)), f);
        assert_eq!(c.diagnostics().nonfinite_inputs, 1);
    }
}
