//! TDPA — the time-domain passivity approach: passivity observer (PO) and
//! passivity controller (PC) of B. Hannaford & J.-H. Ryu, "Time-domain passivity
//! control of haptic interfaces", IEEE Trans. Robotics and Automation 18(1), 2002
//! (paper ref \[4\]), in impedance causality: the environment takes the device
//! motion and returns a force, and the PC is a variable damper `α(n)` on the
//! measured velocity.
//!
//! Sign convention: power into the environment side is `F·ẋ` (`ẋ` = rate of
//! penetration, `F` pushing out), so a positive observed energy is energy absorbed
//! (the same sign as the paper's stored energy, eq 7).
//!
//! # Observer and controller (Hannaford & Ryu 2002, as widely reproduced)
//!
//! ```text
//! (T1)  E(n) = T·Σ_{k≤n} F(k)·v(k)                       passivity observer
//! (T2)  α(n) = −E_pred(n) / (T·v(n)²)  if E_pred(n) < 0, else 0
//! (T3)  F(n) = F_e(n) + α(n)·v(n)                          series PC (impedance causality)
//! ```
//!
//! Which force and velocity samples are conjugate under a zero-order hold is left
//! open by (T1); both readings are available ([`EnergyPairing`]):
//!
//! - [`EnergyPairing::HeldForce`] ([`TdpaConfig::new`]'s; the run-time `tdpa` uses the
//!   textbook form below unless [`TdpaVariant::HeldForce`] is chosen): the force `F(k−1)` commanded at step
//!   `k−1` is held while the device moves by `Δx(k)`, so the energy that really
//!   flowed in that interval is `F(k−1)·Δx(k)` — exact for a ZOH, no velocity
//!   estimate needed. The PC predicts the next interval with the velocity estimate,
//!   `E_pred(n) = E(n) + F_e(n)·v(n)·T`, and (T2)–(T3) make the prediction zero; the
//!   observed energy can then dip below zero only by that one-step prediction error,
//!   `E(n+1) ≥ −|F(n)|·|Δx(n+1) − v(n)T|`, which does not accumulate.
//! - [`EnergyPairing::Collocated`]: the textbook form `E(n) = E(n−1) + F(n)·v(n)·T`
//!   with the force commanded at the same step, i.e. `E_pred(n) = E(n−1) + F_e(n)v(n)T`
//!   and, after the PC, `E(n) = E_pred(n) + α(n)v(n)²T = 0`. With a backward-difference
//!   velocity this is an upper Riemann sum that books a held spring as dissipative
//!   (`docs/BASELINES.md` works it out), so it can miss the hold's energy.
//!
//! Later variants, as options:
//!
//! - a windowed observer ([`TdpaConfig::with_window`]): (T1) over the last `N`
//!   samples only, which bounds the memory effect to `N·T` but gives up the
//!   all-time passivity guarantee;
//! - an energy reference ([`EnergyReference::EnvironmentStorage`], after Ryu,
//!   Preusche, Hannaford & Hirzinger, "Time domain passivity control with reference
//!   energy following", IEEE T-CST 13(5), 2005): the PC keeps `E(n)` at or above the
//!   energy the ideal environment would have absorbed along the sampled path,
//!   `E_ref(n) = Σ ½(F_e(k) + F_e(k−1))·Δx(k)` (trapezoid), rather than above 0. The
//!   stored energy is then no credit, and the PC acts every step by small amounts
//!   (for a spring it adds about `kT/2` of damping, the negative damping of the
//!   hold, eq 5), instead of in bursts.
//!
//! The held-force form caps the PC damping at [`held_damper_limit`] `= m_d/T` (the
//! textbook form does not): above it
//! the held damper force reverses the device's motion within one period and the PC
//! feeds its own deficit (measured: the reference and windowed variants run away
//! without the cap, `docs/BASELINES.md`).
//!
//! Out of contact the force is 0 and positive credit is dropped (`E ← min(E, 0)`),
//! the project's contact rule; a deficit is kept. The PC never makes the wall pull
//! (`F ≥ 0`): when the clamp, the damping cap or `|v| < v_min` stops it, the
//! deficit stays in `E` and is worked off at later steps.

use crate::controller::{
    check_force_limit, finish_step, hold_on_nonfinite, ActiveLimit, Controller, Diagnostics, Sample,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::{positive, ParamError};

/// Largest window of the windowed observer, samples (0.512 s at 2 ms).
pub const MAX_WINDOW_SAMPLES: usize = 256;

/// Default speed below which the PC does not act (α would blow up), m/s.
pub const DEFAULT_MIN_SPEED_M_PER_S: f64 = 1e-6;

/// Largest PC damping whose held force cannot reverse the device's velocity within
/// one period, `α_max = m_d/T`, N·s/m.
///
/// Under a ZOH the damper force `−α·v(n)` is held for `T`; on the device mass alone
/// `v(n+1) ≈ (1 − αT/m_d)·v(n)`, so for `α > m_d/T` the held "damper" overshoots and
/// reverses the motion, and for `α > 2m_d/T` it pumps energy in — the PC then feeds
/// its own deficit. Hannaford & Ryu (2002) note that α must be limited in practice;
/// this is the limit the device's own dynamics set (derived here, `docs/BASELINES.md`).
pub fn held_damper_limit(device: DeviceParams, period: SamplingPeriod) -> f64 {
    device.mass_kg() / period.seconds()
}

/// Which samples (T1) pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnergyPairing {
    /// `F(k−1)·Δx(k)`: the held force with the displacement it acted over (default).
    #[default]
    HeldForce,
    /// `F(k)·v(k)·T`: the textbook collocated form.
    Collocated,
}

/// What the PC keeps the observed energy above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnergyReference {
    /// Zero: passivity of the environment port (Hannaford & Ryu 2002; default).
    #[default]
    Zero,
    /// The trapezoidal energy of the ideal environment along the sampled path
    /// (reference energy following, Ryu et al. 2005).
    EnvironmentStorage,
}

/// Immutable configuration of the PO/PC.
///
/// ```
/// use haptic_iss_core::controllers::{Tdpa, TdpaConfig};
/// use haptic_iss_core::{Controller, DeviceParams, Sample, SamplingPeriod};
///
/// let mut tdpa = Tdpa::new(TdpaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER));
/// // Pressing in: energy flows into the wall side, the PC stays idle.
/// assert_eq!(tdpa.step(&Sample::new(1e-3, 5.0).with_velocity(0.1)), 5.0);
/// // 5 N were held while the device moved out 0.4 mm: E = −2 mJ. The PC adds the damping
/// // α = −E_pred/(T·v²) that makes the predicted energy zero (capped at m_d/T), F ≥ 0.
/// let f = tdpa.step(&Sample::new(0.6e-3, 3.0).with_velocity(-0.01));
/// assert!((tdpa.observed_energy_j() + 2e-3).abs() < 1e-15);
/// assert!(f < 3.0 && f >= 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdpaConfig {
    /// Sampling period `T`, s.
    pub period_s: f64,
    /// Sample pairing of the observer.
    pub pairing: EnergyPairing,
    /// Reference the observed energy is kept above.
    pub reference: EnergyReference,
    /// Window of the observer, samples (`None` for the cumulative observer of (T1)).
    pub window_samples: Option<usize>,
    /// Cap on the PC damping `α`, N·s/m (`+∞` for none).
    pub max_damping_ns_per_m: f64,
    /// Speed below which the PC does not act, m/s.
    pub min_speed_m_per_s: f64,
    /// Saturation of the commanded force, N (`+∞` for none). Saturation can stop the
    /// PC from dissipating what it should; the deficit stays observed.
    pub force_limit_n: f64,
}

/// The two PO/PC forms of the run-time `tdpa` controller (`ControllerSpec::tdpa_variant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TdpaVariant {
    /// [`TdpaConfig::textbook`]: Hannaford & Ryu's (2002) PO/PC as widely reproduced
    /// (default; docs/BASELINES.md says which sources were read).
    #[default]
    Textbook,
    /// [`TdpaConfig::held_force`]: held force × displacement, `α ≤ m_d/T`.
    HeldForce,
}

impl TdpaVariant {
    /// Both variants.
    pub const ALL: [TdpaVariant; 2] = [TdpaVariant::Textbook, TdpaVariant::HeldForce];

    /// The name used in scenario files and on command lines.
    pub const fn as_str(self) -> &'static str {
        match self {
            TdpaVariant::Textbook => "textbook",
            TdpaVariant::HeldForce => "held-force",
        }
    }

    /// Parses [`Self::as_str`].
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.as_str() == name)
    }

    /// The configuration of this variant for `device` at `period`.
    pub fn config(self, device: DeviceParams, period: SamplingPeriod) -> TdpaConfig {
        match self {
            TdpaVariant::Textbook => TdpaConfig::textbook(period),
            TdpaVariant::HeldForce => TdpaConfig::held_force(device, period),
        }
    }
}

impl TdpaConfig {
    /// The textbook PO/PC of Hannaford & Ryu (2002) in impedance causality:
    /// `E(n) = T·Σ_{k≤n} F(k)·v(k)` with the force and velocity of the same sample
    /// ([`EnergyPairing::Collocated`], (T1)), the series damper `α(n) = −E(n)/(T·v(n)²)`
    /// whenever the observed energy would go negative ((T2)–(T3)), no cap on `α`, zero
    /// reference, cumulative observer, no saturation.
    ///
    /// With a backward-difference velocity this observer books the hold of a spring as
    /// dissipation and may never act (`docs/BASELINES.md`); [`Self::held_force`] is the
    /// variant that sees the hold.
    pub fn textbook(period: SamplingPeriod) -> Self {
        Self {
            period_s: period.seconds(),
            pairing: EnergyPairing::Collocated,
            reference: EnergyReference::Zero,
            window_samples: None,
            max_damping_ns_per_m: f64::INFINITY,
            min_speed_m_per_s: DEFAULT_MIN_SPEED_M_PER_S,
            force_limit_n: f64::INFINITY,
        }
    }

    /// The project's held-force PO/PC ([`Self::new`]).
    pub fn held_force(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self::new(device, period)
    }

    /// The held-force PO/PC for `device` at `period`: held-force pairing (`F(k−1)·Δx(k)`,
    /// exact for a ZOH), zero reference, cumulative observer, PC damping capped at
    /// [`held_damper_limit`] `= m_d/T`, no saturation. The run-time `tdpa` uses
    /// [`Self::textbook`] unless [`TdpaVariant::HeldForce`] is chosen.
    pub fn new(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self {
            period_s: period.seconds(),
            pairing: EnergyPairing::HeldForce,
            reference: EnergyReference::Zero,
            window_samples: None,
            max_damping_ns_per_m: held_damper_limit(device, period),
            min_speed_m_per_s: DEFAULT_MIN_SPEED_M_PER_S,
            force_limit_n: f64::INFINITY,
        }
    }

    /// With the given sample pairing.
    pub fn with_pairing(mut self, pairing: EnergyPairing) -> Self {
        self.pairing = pairing;
        self
    }

    /// With the given energy reference.
    pub fn with_reference(mut self, reference: EnergyReference) -> Self {
        self.reference = reference;
        self
    }

    /// Windowed observer over the last `samples` samples, `1 ≤ samples ≤` [`MAX_WINDOW_SAMPLES`].
    pub fn with_window(mut self, samples: usize) -> Result<Self, ParamError> {
        if (1..=MAX_WINDOW_SAMPLES).contains(&samples) {
            self.window_samples = Some(samples);
            Ok(self)
        } else {
            Err(ParamError::new(
                "tdpa_window_samples",
                samples as f64,
                "a window of 1 to 256 samples",
            ))
        }
    }

    /// With a cap `> 0` (may be `+∞`: the unlimited PC of the 2002 paper) on the PC damping, N·s/m.
    pub fn with_max_damping(mut self, max_damping_ns_per_m: f64) -> Result<Self, ParamError> {
        if max_damping_ns_per_m > 0.0 {
            self.max_damping_ns_per_m = max_damping_ns_per_m;
            Ok(self)
        } else {
            Err(ParamError::new(
                "tdpa_max_damping_ns_per_m",
                max_damping_ns_per_m,
                "a damping cap > 0 (may be infinite)",
            ))
        }
    }

    /// With the speed below which the PC does not act, finite `> 0`, m/s.
    pub fn with_min_speed(mut self, min_speed_m_per_s: f64) -> Result<Self, ParamError> {
        self.min_speed_m_per_s = positive("tdpa_min_speed_m_per_s", min_speed_m_per_s)?;
        Ok(self)
    }

    /// With a force saturation `> 0` (may be `+∞`).
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }
}

/// The observed energy: cumulative, or over a window of recent increments.
#[derive(Debug, Clone, Copy)]
struct Observer {
    cumulative_j: f64,
    increments_j: [f64; MAX_WINDOW_SAMPLES],
    window: usize,
    next: usize,
    filled: usize,
    window_sum_j: f64,
}

impl Observer {
    fn new(window: Option<usize>) -> Self {
        Self {
            cumulative_j: 0.0,
            increments_j: [0.0; MAX_WINDOW_SAMPLES],
            window: window.unwrap_or(0).min(MAX_WINDOW_SAMPLES),
            next: 0,
            filled: 0,
            window_sum_j: 0.0,
        }
    }

    fn windowed(&self) -> bool {
        self.window > 0
    }

    /// The energy the PC works on, J.
    fn value_j(&self) -> f64 {
        if self.windowed() {
            self.window_sum_j
        } else {
            self.cumulative_j
        }
    }

    /// Adds one step's increment (and drops the oldest one from a full window).
    fn push(&mut self, increment_j: f64) {
        self.cumulative_j += increment_j;
        if !self.windowed() {
            return;
        }
        if let Some(slot) = self.increments_j.get_mut(self.next) {
            let oldest = if self.filled == self.window { *slot } else { 0.0 };
            *slot = increment_j;
            self.window_sum_j += increment_j - oldest;
        }
        self.filled = (self.filled + 1).min(self.window);
        self.next += 1;
        if self.next >= self.window {
            self.next = 0;
            // Re-sum once per window so the running sum cannot drift.
            self.window_sum_j = self.increments_j.iter().take(self.filled).sum();
        }
    }

    /// Adds to the most recent increment (the PC's own dissipation, collocated form).
    fn amend_last(&mut self, extra_j: f64) {
        self.cumulative_j += extra_j;
        if self.windowed() {
            let last = if self.next == 0 { self.window - 1 } else { self.next - 1 };
            if let Some(slot) = self.increments_j.get_mut(last) {
                *slot += extra_j;
                self.window_sum_j += extra_j;
            }
        }
    }

    /// Drops positive credit, keeps a deficit.
    fn drop_credit(&mut self) {
        if self.value_j() > 0.0 {
            let keep = self.cumulative_j.min(0.0);
            *self = Self::new(if self.windowed() { Some(self.window) } else { None });
            self.cumulative_j = keep;
        }
    }
}

/// Passivity observer and controller.
#[derive(Debug, Clone, Copy)]
pub struct Tdpa {
    config: TdpaConfig,
    observer: Observer,
    reference_j: f64,
    previous_position_m: f64,
    previous_env_force_n: f64,
    has_previous: bool,
    damping_ns_per_m: f64,
    diag: Diagnostics,
}

impl Tdpa {
    /// A controller from a configuration, in its initial state.
    pub fn new(config: TdpaConfig) -> Self {
        Self {
            config,
            observer: Observer::new(config.window_samples),
            reference_j: 0.0,
            previous_position_m: 0.0,
            previous_env_force_n: 0.0,
            has_previous: false,
            damping_ns_per_m: 0.0,
            diag: Diagnostics::default(),
        }
    }

    /// Hannaford & Ryu's PO/PC with the defaults of [`TdpaConfig::new`].
    pub fn with_device(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self::new(TdpaConfig::new(device, period))
    }

    /// The configuration.
    pub fn config(&self) -> &TdpaConfig {
        &self.config
    }

    /// The energy the PC keeps at or above zero after the last step, J: the observed
    /// energy (T1), minus the reference when one is set, over the window when one is set.
    pub fn observed_energy_j(&self) -> f64 {
        self.observer.value_j()
    }

    /// The reference energy `E_ref(n)`, J (0 with [`EnergyReference::Zero`]).
    pub fn reference_energy_j(&self) -> f64 {
        self.reference_j
    }

    /// The PC damping `α(n)` of the last step, N·s/m.
    pub fn damping_ns_per_m(&self) -> f64 {
        self.damping_ns_per_m
    }
}

impl Controller for Tdpa {
    fn step(&mut self, sample: &Sample) -> f64 {
        let previous_force = self.diag.force_n;
        let out = self.step_observed(sample);
        if self.observer.value_j().is_finite() && self.observer.cumulative_j.is_finite() && self.reference_j.is_finite()
        {
            return out;
        }
        // An absurd but finite sample (a 1e200 m encoder glitch, a 1e300 N force) overflowed
        // the observer: +∞ would switch the PC off for good, NaN likewise. The observer
        // restarts from rest (as out of contact) and the previous force is held, as for a
        // non-finite input (the rule of `crate::controller`).
        self.observer = Observer::new(self.config.window_samples);
        self.reference_j = 0.0;
        self.damping_ns_per_m = 0.0;
        self.diag.observed_energy_j = 0.0;
        if self.diag.active_limit == ActiveLimit::NonFinite {
            return self.diag.force_n; // already held and counted this step
        }
        self.diag.force_n = previous_force;
        hold_on_nonfinite(&mut self.diag)
    }

    fn reset(&mut self) {
        *self = Self::new(self.config);
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "tdpa"
    }
}

impl Tdpa {
    /// One step of (T1)–(T3); [`Controller::step`] guards the observer against overflow.
    fn step_observed(&mut self, sample: &Sample) -> f64 {
        if !sample.is_valid() {
            return hold_on_nonfinite(&mut self.diag);
        }
        let c = self.config;
        let t = c.period_s;
        let x = sample.position_m;
        let v = sample.velocity_m_per_s;
        let in_contact = x > 0.0 && sample.env_force_n > 0.0;
        let f_e = if in_contact { sample.env_force_n } else { 0.0 };
        let previous_force = self.diag.force_n;

        // Observe the interval that just ended.
        let displacement_m = if self.has_previous {
            x - self.previous_position_m
        } else {
            0.0
        };
        let held_j = match c.pairing {
            EnergyPairing::HeldForce => previous_force * displacement_m,
            EnergyPairing::Collocated => 0.0,
        };
        let reference_increment_j = match c.reference {
            EnergyReference::Zero => 0.0,
            EnergyReference::EnvironmentStorage => 0.5 * (f_e + self.previous_env_force_n) * displacement_m,
        };
        self.reference_j += reference_increment_j;
        self.observer.push(held_j - reference_increment_j);
        self.previous_position_m = x;
        self.previous_env_force_n = f_e;
        self.has_previous = true;

        if !in_contact {
            self.observer.drop_credit();
            self.reference_j = 0.0;
            self.damping_ns_per_m = 0.0;
            let count = self.diag.nonfinite_inputs;
            self.diag = Diagnostics {
                nonfinite_inputs: count,
                observed_energy_j: self.observer.value_j(),
                ..Diagnostics::default()
            };
            return 0.0;
        }

        // (T2): predicted energy after the next interval (held force) or this step (collocated).
        let predicted_j = match (c.pairing, c.reference) {
            (_, EnergyReference::EnvironmentStorage) => self.observer.value_j(),
            (_, EnergyReference::Zero) => self.observer.value_j() + f_e * v * t,
        };
        let alpha = if predicted_j < 0.0 && libm::fabs(v) >= c.min_speed_m_per_s {
            (-predicted_j / (t * v * v)).min(c.max_damping_ns_per_m)
        } else {
            0.0
        };
        // (T3), never pulling.
        let force = (f_e + alpha * v).max(0.0);
        self.damping_ns_per_m = alpha;
        self.diag.in_contact = true;
        self.diag.displayed_stiffness_n_per_m = f_e / x;
        self.diag.rendered_stiffness_n_per_m = force / x;
        self.diag.max_stiffness_n_per_m = f64::INFINITY;
        self.diag.active_limit = if alpha > 0.0 {
            ActiveLimit::Passivity
        } else {
            ActiveLimit::None
        };
        self.diag.uncompensated_force_n = force;
        let out = finish_step(&mut self.diag, force, c.force_limit_n, previous_force);
        if c.pairing == EnergyPairing::Collocated {
            self.observer.amend_last(out * v * t);
        }
        self.diag.observed_energy_j = self.observer.value_j();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const T: f64 = 0.002;

    fn collocated() -> Tdpa {
        Tdpa::new(TdpaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER).with_pairing(EnergyPairing::Collocated))
    }

    #[test]
    fn collocated_pc_by_hand() {
        let mut c = collocated();
        // Moving in: E = 5·0.1·T = 1e-3 J, no PC.
        assert_eq!(c.step(&Sample::new(0.001, 5.0).with_velocity(0.1)), 5.0);
        assert_relative_eq!(c.observed_energy_j(), 1e-3, max_relative = 1e-12);
        // Moving out with a larger force (active): E_pred = 1e-3 − 8·0.1·T = −6e-4 J,
        // α = 6e-4/(T·0.01) = 30 N·s/m, F = 8 − 30·0.1 = 5 N, E after = 0.
        let f = c.step(&Sample::new(0.001, 8.0).with_velocity(-0.1));
        assert_relative_eq!(c.damping_ns_per_m(), 30.0, max_relative = 1e-9);
        assert_relative_eq!(f, 5.0, max_relative = 1e-9);
        assert!(c.observed_energy_j().abs() < 1e-15);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::Passivity);
    }

    #[test]
    fn held_force_pairing_by_hand() {
        let mut c = Tdpa::with_device(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        assert_eq!(c.step(&Sample::new(0.001, 5.0).with_velocity(0.1)), 5.0);
        // The 5 N were held while the device moved back 0.4 mm: E = −2e-3 J.
        // E_pred = −2e-3 + 6·(−0.2)·T = −4.4e-3 J, α = 4.4e-3/(T·0.04) = 55 N·s/m,
        // F = 6 − 55·0.2 < 0 → clamped to 0 (the wall never pulls).
        let f = c.step(&Sample::new(0.0006, 6.0).with_velocity(-0.2));
        assert_relative_eq!(c.observed_energy_j(), -2e-3, max_relative = 1e-12);
        assert_relative_eq!(c.damping_ns_per_m(), 55.0, max_relative = 1e-9);
        assert_eq!(f, 0.0);
    }

    #[test]
    fn windowed_observer_forgets() {
        let mut c = Tdpa::new(
            TdpaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER)
                .with_pairing(EnergyPairing::Collocated)
                .with_window(3)
                .unwrap(),
        );
        c.step(&Sample::new(0.001, 10.0).with_velocity(0.1)); // +2e-3 J
        for _ in 0..3 {
            c.step(&Sample::new(0.001, 1.0).with_velocity(0.0));
        }
        // The +2e-3 J left the window: an active step is now damped at once.
        c.step(&Sample::new(0.001, 1.0).with_velocity(-0.1));
        assert!(c.damping_ns_per_m() > 0.0);
        assert!(c.observed_energy_j().abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let cfg = TdpaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        assert_eq!(cfg.with_window(0).unwrap_err().field, "tdpa_window_samples");
        assert_eq!(cfg.with_window(257).unwrap_err().field, "tdpa_window_samples");
        assert_eq!(
            cfg.with_max_damping(0.0).unwrap_err().field,
            "tdpa_max_damping_ns_per_m"
        );
        assert_eq!(
            cfg.with_min_speed(f64::NAN).unwrap_err().field,
            "tdpa_min_speed_m_per_s"
        );
    }

    #[test]
    fn nonfinite_input_holds_previous_force() {
        let mut c = Tdpa::with_device(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let f = c.step(&Sample::new(0.001, 5.0).with_velocity(0.1));
        assert_eq!(c.step(&Sample::new(0.001, 5.0).with_velocity(f64::INFINITY)), f);
        assert_eq!(c.diagnostics().nonfinite_inputs, 1);
        assert_eq!(T, c.config().period_s);
    }
}
