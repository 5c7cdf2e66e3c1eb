//! The sampled-loop certificate checked sample by sample (docs/CERTIFICATE.md,
//! section 10): [`CertificateMonitor`] wraps a controller and keeps, for the
//! stiffness it renders, the budget bookkeeping of C4's certificate with the exact
//! factors of the *true* loop (the simulated device, period, the controller's
//! compensator and the scenario's delay).
//!
//! Per contact: the first sample's `k_c` must be frozen-certified and fills the budget
//! `b = b_max`; every later sample updates
//! `b ← min(b_max, b − η·g(k_prev) − ln s(k_prev → k_c))` with the exact factors `s`
//! of `haptic_iss_core::sampled::SampledLoop`. A sample is a *violation* when `k_c` is
//! not frozen-certified or `b` would fall below 0 (it then restarts at 0). With no
//! violation in a contact, `ln V(n) ≤ ln V(m) + b_max − η Σ g` along it: the certificate
//! covers the rendered force, with a guaranteed decay `η·g` a sample.
//!
//! The decay `g` asked for is the true loop's own, `−ln σ²(k)`, or, for C4 (given its
//! ladder by [`CertificateMonitor::with_promise_of`]), the smaller of that and the
//! decay C4 promises at the rung, `−ln σ²` of the ladder (the worst of its device set):
//! a true device that decays faster than the set's worst is held to C4's promise, not
//! to its own faster decay, which C4's bookkeeping never claimed.

use crate::scenario::ValidScenario;
use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec};
use haptic_iss_core::sampled::{
    LyapunovSolution, Normalization, SampledLoop, StiffnessLadder, MAX_CERTIFIED_DELAY_SAMPLES,
};
use haptic_iss_core::{Controller, DeviceParams, Diagnostics, Sample};
use serde::Serialize;

/// Slack of the budget test for the rounding of sums of logarithms.
const BUDGET_SLACK: f64 = 1e-9;

/// What a monitor counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MonitorReport {
    /// Samples in contact that were checked.
    pub checked_samples: u64,
    /// Samples where the sampled-loop certificate's condition failed.
    pub certificate_violations: u64,
}

/// The last sample's stiffness: its Lyapunov matrix, `ln σ²` and the guaranteed decay
/// `η·g` asked for there.
#[derive(Debug, Clone, Copy)]
struct Previous {
    p: LyapunovSolution,
    ln_sigma2: f64,
    guaranteed: f64,
}

/// A controller whose rendered stiffness is checked against the sampled-loop certificate.
#[derive(Debug, Clone)]
pub struct CertificateMonitor<C> {
    inner: C,
    lp: SampledLoop,
    normalization: Normalization,
    guaranteed_fraction: f64,
    budget_max: f64,
    previous: Option<Previous>,
    budget: f64,
    report: MonitorReport,
    /// C4's ladder, whose decay the monitor asks for where it is the smaller.
    promise: Option<Box<StiffnessLadder>>,
}

impl<C: Controller> CertificateMonitor<C> {
    /// Monitors `inner` against `lp` with the ladder bookkeeping of `spec` (its
    /// normalisation, spend fraction and `b_max`).
    pub fn new(inner: C, lp: SampledLoop, spec: &ControllerSpec) -> Self {
        Self {
            inner,
            lp,
            normalization: spec.ladder.normalization,
            guaranteed_fraction: 1.0 - spec.ladder.spend_fraction,
            budget_max: spec.ladder.budget_max,
            previous: None,
            budget: 0.0,
            report: MonitorReport::default(),
            promise: None,
        }
    }

    /// Asks for at most the decay `controller` promises, where it is C4 (or C4-FOH): at
    /// a rung of its ladder, `η(−ln σ²)` of the ladder when that is less than the true
    /// loop's (see the module docs). Other controllers promise no decay of their own.
    pub fn with_promise_of(mut self, controller: &AnyController) -> Self {
        self.promise = match controller {
            AnyController::C4(c) => Some(Box::new(c.config().ladder)),
            _ => None,
        };
        self
    }

    /// `η·g` at `k`: the true loop's decay `−ln σ²`, or C4's promised one at its rung
    /// where that is less.
    fn guaranteed_decay(&self, k: f64, ln_sigma2: f64) -> f64 {
        let promised = self.promise.as_ref().and_then(|ladder| {
            let rung = ladder.nearest_rung(k);
            (ladder.stiffness_n_per_m(rung) == k)
                .then(|| ladder.stay_log_factor(rung))
                .flatten()
        });
        match promised {
            Some(stay) if -stay < -ln_sigma2 => self.guaranteed_fraction * -stay,
            _ => self.guaranteed_fraction * -ln_sigma2,
        }
    }

    /// The counts so far.
    pub fn report(&self) -> MonitorReport {
        self.report
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    fn observe(&mut self, d: &Diagnostics) {
        if !d.in_contact {
            self.previous = None;
            return;
        }
        self.report.checked_samples += 1;
        let k = d.rendered_stiffness_n_per_m;
        // The same stiffness as the last sample (most samples): the stay factor σ², kept
        // with its logarithm.
        if let Some(prev) = &self.previous {
            if prev.p.stiffness_n_per_m() == k {
                let b = self.budget - prev.guaranteed - prev.ln_sigma2;
                self.budget = self.checked_budget(b);
                return;
            }
        }
        let Some(p) = self.lp.lyapunov_solution(k, self.normalization) else {
            self.report.certificate_violations += 1;
            self.previous = None;
            return;
        };
        let ln_sigma2 = libm::log(self.lp.transition_factor(&p, &p));
        self.budget = match &self.previous {
            None => self.budget_max,
            Some(prev) => {
                let s = self.lp.transition_factor(&prev.p, &p);
                let b = self.budget - prev.guaranteed - libm::log(s);
                self.checked_budget(b)
            }
        };
        let guaranteed = self.guaranteed_decay(k, ln_sigma2);
        self.previous = Some(Previous {
            p,
            ln_sigma2,
            guaranteed,
        });
    }

    /// `min(b_max, b)`, counting a violation (and restarting at 0) below 0.
    fn checked_budget(&mut self, b: f64) -> f64 {
        let b = b.min(self.budget_max);
        if b < -BUDGET_SLACK {
            self.report.certificate_violations += 1;
            0.0
        } else {
            b.max(0.0)
        }
    }
}

impl<C: Controller> Controller for CertificateMonitor<C> {
    fn step(&mut self, sample: &Sample) -> f64 {
        let f = self.inner.step(sample);
        let d = self.inner.diagnostics();
        self.observe(&d);
        f
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.previous = None;
        self.budget = 0.0;
        self.report = MonitorReport::default();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.inner.diagnostics()
    }

    fn name(&self) -> &'static str {
        self.inner.name()
    }
}

/// The loop the sampled-loop certificate of `kind` is checked on in `scenario`: the
/// simulated device (its damping override included), the period, the controller's
/// compensator and the scenario's delay. `None` for controllers without an ISS
/// certificate (pass-through, VC, FBA, TDPA) or a delay beyond the certificate's.
pub fn certificate_loop(scenario: &ValidScenario, kind: ControllerKind, spec: &ControllerSpec) -> Option<SampledLoop> {
    let compensator = match kind {
        ControllerKind::C1 | ControllerKind::C3 | ControllerKind::C4 => None,
        ControllerKind::C2 | ControllerKind::C3Compensated | ControllerKind::C4Compensated => Some(spec.compensator),
        _ => return None,
    };
    let delay = scenario.setup.loop_config.compute_delay_samples;
    if delay > MAX_CERTIFIED_DELAY_SAMPLES {
        return None;
    }
    let d = scenario.setup.device;
    let damping = scenario
        .setup
        .device_damping_override_ns_per_m
        .unwrap_or(d.damping_ns_per_m());
    let device = DeviceParams::new(d.mass_kg(), damping, d.coulomb_n()).ok()?;
    SampledLoop::new(device, scenario.period, compensator, delay).ok()
}
