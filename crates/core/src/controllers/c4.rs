//! Controller C4: the rendered stiffness moves on a certified ladder of the sampled
//! loop (`crate::sampled`, docs/CERTIFICATE.md section 10).
//!
//! 1. `k_dis(n) = F_e(n)/x_h(n)` (eq 1) and its nearest rung `j*`.
//! 2. At the first contact sample the rung is `j*` itself and the budget is full,
//!    `b = b_max`: any certified stiffness may start a contact.
//! 3. Afterwards the rung moves from `i(n−1)` towards `j*` as far as the budget of
//!    [`StiffnessLadder::budget_after`] stays `≥ 0`: a sample at a rung earns the part
//!    `1 − η` of its Lyapunov decrease, a move spends its one-sample factor.
//! 4. `k_c(n) = k_{i(n)}`, `F_c(n) = k_c(n)·x_h(n)`, through C2's `C(z)` (eq 32) for `c4-foh`.
//!
//! The limit acts on what is rendered, so the certificate's condition holds for the
//! rendered force at every sample; the top rung sits `cap_margin` below the smallest
//! static limit of the device set the ladder was checked for.

use crate::compensator::{Compensator, CompensatorState};
use crate::controller::{
    check_force_limit, hold_on_nonfinite, render_stiffness, ActiveLimit, Controller, Diagnostics, Sample,
    StiffnessDecision,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::sampled::{LadderOptions, StiffnessLadder};
use crate::ParamError;

/// Rungs a step may climb or descend, at most (bounds the step's time).
pub const C4_MAX_RUNGS_PER_STEP: usize = 64;

/// Immutable configuration of C4: the ladder of its loop, the compensator and the saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct C4Config {
    /// The certified ladder of the loop C4 runs in.
    pub ladder: StiffnessLadder,
    /// Compensator `C(z)` in the force path (`c4-foh`), or none.
    pub compensator: Option<Compensator>,
    /// Saturation of the commanded force, N (`+∞` for none).
    pub force_limit_n: f64,
    name: &'static str,
}

impl C4Config {
    /// C4 for `device` at `period` with `delay_samples` of computation delay and no compensator.
    pub fn new(
        device: DeviceParams,
        period: SamplingPeriod,
        delay_samples: usize,
        options: LadderOptions,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            ladder: StiffnessLadder::build(device, period, None, delay_samples, options)?,
            compensator: None,
            force_limit_n: f64::INFINITY,
            name: "c4",
        })
    }

    /// `c4-foh`: C4 with `compensator` in the force path, the ladder built for that loop.
    pub fn compensated(
        device: DeviceParams,
        period: SamplingPeriod,
        compensator: Compensator,
        delay_samples: usize,
        options: LadderOptions,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            ladder: StiffnessLadder::build(device, period, Some(compensator), delay_samples, options)?,
            compensator: Some(compensator),
            force_limit_n: f64::INFINITY,
            name: "c4-foh",
        })
    }

    /// With a force saturation `> 0` (may be `+∞`).
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }
}

/// C4 with its state. See the module docs for the algorithm.
#[derive(Debug, Clone, Copy)]
pub struct C4 {
    config: C4Config,
    rung: usize,
    budget: f64,
    in_contact: bool,
    /// The last sample's nearest rung `j*`: where this sample's search starts (only its
    /// speed depends on it).
    target_hint: usize,
    compensator_state: CompensatorState,
    diag: Diagnostics,
}

impl C4 {
    /// A controller from a configuration, in its initial state.
    pub fn new(config: C4Config) -> Self {
        Self {
            config,
            rung: 0,
            budget: 0.0,
            in_contact: false,
            target_hint: 0,
            compensator_state: CompensatorState::default(),
            diag: Diagnostics::default(),
        }
    }

    /// The initial state, the configuration kept in place (it holds the ladder, tens of
    /// kB: a free-space sample must not copy it).
    fn clear_state(&mut self) {
        // Every field named: a new one must be cleared here too (or it does not compile).
        let Self {
            config: _,
            rung,
            budget,
            in_contact,
            target_hint,
            compensator_state,
            diag,
        } = self;
        *rung = 0;
        *budget = 0.0;
        *in_contact = false;
        *target_hint = 0;
        *compensator_state = CompensatorState::default();
        *diag = Diagnostics::default();
    }

    /// The configuration.
    pub fn config(&self) -> &C4Config {
        &self.config
    }

    /// The budget left after the last step (ln V).
    pub fn budget(&self) -> f64 {
        self.budget
    }

    /// The rung rendered at the last step.
    pub fn rung(&self) -> usize {
        self.rung
    }

    /// The rung after this sample: the one nearest `target` (from the rung of the last
    /// sample, towards `target`, at most [`C4_MAX_RUNGS_PER_STEP`] rungs) whose move keeps
    /// the budget `≥ 0`; returns it, the new budget and whether the budget stopped it
    /// short of `target`.
    #[inline]
    fn climb(&self, target: usize) -> (usize, f64, bool) {
        let from = self.rung;
        let far = if target > from {
            target.min(from + C4_MAX_RUNGS_PER_STEP)
        } else {
            target.max(from.saturating_sub(C4_MAX_RUNGS_PER_STEP))
        };
        let (rung, budget) = self.config.ladder.furthest_move(self.budget, from, far);
        (rung, budget.max(0.0), rung != target)
    }
}

impl Controller for C4 {
    fn step(&mut self, sample: &Sample) -> f64 {
        if !sample.position_and_force_valid() {
            return hold_on_nonfinite(&mut self.diag);
        }
        let x = sample.position_m;
        let f_e = sample.env_force_n;
        if !(x > 0.0 && f_e > 0.0) {
            let count = self.diag.nonfinite_inputs;
            self.clear_state();
            self.diag.nonfinite_inputs = count;
            return 0.0;
        }
        let ladder = &self.config.ladder;
        let k_dis = f_e / x;
        if !k_dis.is_finite() {
            // A finite force over a penetration of a few 1e-324 m: no stiffness to render.
            return hold_on_nonfinite(&mut self.diag);
        }
        let target = ladder.nearest_rung_from(k_dis, self.target_hint);
        let (rung, budget, blocked) = if self.in_contact {
            self.climb(target)
        } else {
            (target, ladder.budget_max(), false)
        };
        let k_c = ladder.stiffness_n_per_m(rung);
        let active = if blocked {
            ActiveLimit::Rate
        } else if target + 1 == ladder.rungs() && k_dis > k_c {
            ActiveLimit::StaticCap
        } else {
            ActiveLimit::None
        };
        let decision = StiffnessDecision {
            displayed_n_per_m: k_dis,
            rendered_n_per_m: k_c,
            max_n_per_m: if blocked { k_c } else { ladder.cap_n_per_m() },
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
            self.rung = rung;
            self.budget = budget;
            self.in_contact = true;
            self.target_hint = target;
            self.compensator_state = comp_state;
        }
        out
    }

    fn reset(&mut self) {
        self.clear_state();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        self.config.name
    }
}
