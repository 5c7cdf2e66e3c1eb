//! The one controller trait, its input sample and its per-step diagnostics.
//!
//! # Rules every stiffness controller follows
//!
//! - **Contact**: in contact when the penetration `x_h(n) > 0` *and* the
//!   environment force `F_e(n) > 0`. Out of contact the commanded force is 0 and
//!   the stiffness memory (`k(n−1)`, compensator state) resets to 0, so every
//!   contact starts from rest.
//! - **Displayed stiffness** `k_dis(n) = F_e(n)/x_h(n)` (eq 1), and the rendered
//!   stiffness `k_c(n)` is clamped at ≥ 0. Without a compensator the force `k_c·x_h`
//!   then never pulls; through C2's `C(z)` it can, briefly: the compensator's output
//!   goes below 0 when the force falls below about 0.43 of its previous value within
//!   one sample (a fast withdrawal; the paper's C2 has no clamp there, and the loop
//!   model of the analysis and of C4-FOH's certificate is the linear `C(z)`).
//! - **Safe output**: if an input is NaN or infinite, or a position or velocity is
//!   beyond a reading's bounds ([`Sample::is_valid`]: 1e3 m, 1e6 m/s; a glitch of the
//!   sensor chain, not a measurement), or the displayed stiffness `F_e/x_h` overflows
//!   (a finite force over a penetration of a few 1e-324 m), or the computed force is
//!   not finite, the
//!   controller holds the force it commanded at the previous step
//!   (as a device does on a missed sample), leaves its state untouched, and
//!   counts the event in [`Diagnostics::nonfinite_inputs`]. The commanded force is
//!   always finite and within `±force_limit_n` (default: unlimited).

/// One sample of the haptic loop, as the controller sees it at step `n`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Penetration of the device into the wall, m (positive inside).
    pub position_m: f64,
    /// Velocity estimate of the device, m/s (positive moving into the wall).
    pub velocity_m_per_s: f64,
    /// Force of the virtual environment at `position_m`, N (positive pushing out).
    pub env_force_n: f64,
}

impl Sample {
    /// A sample from penetration and environment force, with zero velocity.
    pub const fn new(position_m: f64, env_force_n: f64) -> Self {
        Self {
            position_m,
            velocity_m_per_s: 0.0,
            env_force_n,
        }
    }

    /// The same sample with a velocity estimate.
    pub const fn with_velocity(mut self, velocity_m_per_s: f64) -> Self {
        self.velocity_m_per_s = velocity_m_per_s;
        self
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.position_m.is_finite() && self.velocity_m_per_s.is_finite() && self.env_force_n.is_finite()
    }

    /// Largest speed a step takes as a measurement, m/s.
    pub const MAX_VELOCITY_M_PER_S: f64 = 1e6;

    /// True when the position is a reading a device can give, at most
    /// [`DeviceParams::MAX_RECORDED_POSITION_M`] in size (beyond, a 1e300 m encoder
    /// glitch made a compensator ring with it for seconds; the step holds instead), and
    /// the environment force is finite. The force is the virtual wall's `k_e·x`, not a
    /// sensor's: a 1e9 N/m wall that a limited controller lets the device sink into
    /// passes 1e6 N legitimately, so only its finiteness is a rule.
    ///
    /// [`DeviceParams::MAX_RECORDED_POSITION_M`]: crate::DeviceParams::MAX_RECORDED_POSITION_M
    #[inline]
    pub fn position_and_force_valid(&self) -> bool {
        crate::DeviceParams::is_recordable_position(self.position_m) && self.env_force_n.is_finite()
    }

    /// [`Self::position_and_force_valid`], and a velocity of at most
    /// [`Self::MAX_VELOCITY_M_PER_S`] in size (NaN fails every test).
    #[inline]
    pub fn is_valid(&self) -> bool {
        self.position_and_force_valid() && self.velocity_m_per_s.abs() <= Self::MAX_VELOCITY_M_PER_S
    }
}

/// Which limit shaped the output of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActiveLimit {
    /// Out of contact: force 0, memory reset.
    #[default]
    OutOfContact,
    /// In contact, the measured stiffness passed unchanged.
    None,
    /// The condition-III rate boundary (eq 27 / 38) bound `k_c`.
    Rate,
    /// The static cap α (eq 28) bound `k_c`.
    StaticCap,
    /// The rate boundary does not exist at `k(n−1)` (condition II fails there);
    /// the static cap, or `k(n−1)` when there is none, bound `k_c`.
    NoBoundary,
    /// A passivity bound (virtual coupling, FBA, TDPA) changed the force.
    Passivity,
    /// The force saturation bound the output.
    Saturation,
    /// A non-finite input or result: the previous force was held.
    NonFinite,
}

impl ActiveLimit {
    /// A short lower-case name for tables and CSV files.
    pub const fn as_str(self) -> &'static str {
        match self {
            ActiveLimit::OutOfContact => "out_of_contact",
            ActiveLimit::None => "none",
            ActiveLimit::Rate => "rate",
            ActiveLimit::StaticCap => "static_cap",
            ActiveLimit::NoBoundary => "no_boundary",
            ActiveLimit::Passivity => "passivity",
            ActiveLimit::Saturation => "saturation",
            ActiveLimit::NonFinite => "non_finite",
        }
    }
}

/// What happened in the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// In contact at this step.
    pub in_contact: bool,
    /// Measured displayed stiffness `k_dis(n) = F_e(n)/x_h(n)`, N/m (0 out of contact).
    pub displayed_stiffness_n_per_m: f64,
    /// Rendered stiffness `k_c(n)`, N/m.
    pub rendered_stiffness_n_per_m: f64,
    /// The limit `max k(n)` in force this step, N/m (`+∞` when none).
    pub max_stiffness_n_per_m: f64,
    /// Which limit was active.
    pub active_limit: ActiveLimit,
    /// Force before any compensator, `F_c(n) = k_c(n)·x_h(n)`, N.
    pub uncompensated_force_n: f64,
    /// The commanded force, N.
    pub force_n: f64,
    /// Energy observed by a passivity observer, J (0 for controllers without one).
    pub observed_energy_j: f64,
    /// Number of steps so far whose input or result was non-finite and replaced.
    pub nonfinite_inputs: u64,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            in_contact: false,
            displayed_stiffness_n_per_m: 0.0,
            rendered_stiffness_n_per_m: 0.0,
            max_stiffness_n_per_m: f64::INFINITY,
            active_limit: ActiveLimit::OutOfContact,
            uncompensated_force_n: 0.0,
            force_n: 0.0,
            observed_energy_j: 0.0,
            nonfinite_inputs: 0,
        }
    }
}

/// A haptic force controller: one sample in, one force out (N, positive pushing
/// out of the wall). Implementations never allocate or panic in [`step`](Self::step).
pub trait Controller {
    /// Computes the force to command for this sample and advances the state.
    fn step(&mut self, sample: &Sample) -> f64;

    /// Returns to the initial state (as before the first step).
    fn reset(&mut self);

    /// Diagnostics of the last step.
    fn diagnostics(&self) -> Diagnostics;

    /// Short name (`"c1"`, `"vc"` …).
    fn name(&self) -> &'static str;

    /// Runs `samples` through the controller, writing one force per sample into `forces`
    /// (stops at the shorter of the two).
    fn process_block(&mut self, samples: &[Sample], forces: &mut [f64]) {
        for (s, f) in samples.iter().zip(forces.iter_mut()) {
            *f = self.step(s);
        }
    }
}

impl<C: Controller + ?Sized> Controller for &mut C {
    fn step(&mut self, sample: &Sample) -> f64 {
        (**self).step(sample)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn diagnostics(&self) -> Diagnostics {
        (**self).diagnostics()
    }
    fn name(&self) -> &'static str {
        (**self).name()
    }
}

/// Shared end of every step: saturation, and the safe output for non-finite results.
///
/// Returns the force to command and updates `diag` (force, active limit, counter).
#[inline]
pub(crate) fn finish_step(diag: &mut Diagnostics, force_n: f64, force_limit_n: f64, previous_force_n: f64) -> f64 {
    if !force_n.is_finite() {
        diag.nonfinite_inputs = diag.nonfinite_inputs.saturating_add(1);
        diag.active_limit = ActiveLimit::NonFinite;
        diag.force_n = previous_force_n;
        return previous_force_n;
    }
    let out = if force_n > force_limit_n {
        diag.active_limit = ActiveLimit::Saturation;
        force_limit_n
    } else if force_n < -force_limit_n {
        diag.active_limit = ActiveLimit::Saturation;
        -force_limit_n
    } else {
        force_n
    };
    diag.force_n = out;
    out
}

/// What a stiffness controller decided for one contact sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StiffnessDecision {
    pub displayed_n_per_m: f64,
    pub rendered_n_per_m: f64,
    pub max_n_per_m: f64,
    pub active: ActiveLimit,
}

/// The tail of C1–C4's step: `F_c = k_c·x` (eq 30), through the compensator `C(z)`
/// (eq 32) when there is one, saturated, with the diagnostics filled in. Returns the
/// force and the compensator state to keep; the caller commits its own state only when
/// the diagnostics do not say `NonFinite` (then the previous force was held).
#[inline]
pub(crate) fn render_stiffness(
    diag: &mut Diagnostics,
    decision: StiffnessDecision,
    position_m: f64,
    compensator: Option<&crate::Compensator>,
    compensator_state: crate::compensator::CompensatorState,
    force_limit_n: f64,
) -> (f64, crate::compensator::CompensatorState) {
    let previous_force = diag.force_n;
    let f_c = decision.rendered_n_per_m * position_m;
    let mut state = compensator_state;
    let force = match compensator {
        Some(c) => c.step(&mut state, f_c),
        None => f_c,
    };
    diag.in_contact = true;
    diag.displayed_stiffness_n_per_m = decision.displayed_n_per_m;
    diag.rendered_stiffness_n_per_m = decision.rendered_n_per_m;
    diag.max_stiffness_n_per_m = decision.max_n_per_m;
    diag.active_limit = decision.active;
    diag.uncompensated_force_n = f_c;
    (finish_step(diag, force, force_limit_n, previous_force), state)
}

/// The safe output for a non-finite input: hold the previous force, count it.
#[inline]
pub(crate) fn hold_on_nonfinite(diag: &mut Diagnostics) -> f64 {
    diag.nonfinite_inputs = diag.nonfinite_inputs.saturating_add(1);
    diag.active_limit = ActiveLimit::NonFinite;
    diag.force_n
}

/// Validates a force limit: `> 0` (may be `+∞`), not NaN.
pub(crate) fn check_force_limit(force_limit_n: f64) -> Result<f64, crate::ParamError> {
    if force_limit_n > 0.0 {
        Ok(force_limit_n)
    } else {
        Err(crate::ParamError::new(
            "force_limit_n",
            force_limit_n,
            "a value > 0 (may be infinite)",
        ))
    }
}
