//! FBA — the force-bounding approach (J.-P. Kim, S.-Y. Baek & J. Ryu, IEEE/ASME
//! Trans. Mechatronics 20(3), 2015; paper ref \[9\]), the passivity baseline of the
//! experiment (paper section V, Fig. 15, Table 4).
//!
//! The full text of \[9\] was not reachable while this was written, so its equation
//! numbers cannot be quoted; the bound below is *reconstructed* from what Kim &
//! Lee (2022, section I) state about it — "the maximum environment force is
//! computed based on the TDPA", "the environment force is transmitted faithfully
//! if it is less than the computed maximum force", "the memory effect occurs … since
//! the system energy is observed in the time domain", "a more conservative condition
//! from scaling down the device damping" — and from the energy-bounding idea it
//! refines (Kim & Ryu 2004: the energy the hold generates must be dissipated by the
//! device's physical damping). `docs/BASELINES.md` lists what was followed and what
//! was reconstructed; the labels (B1)–(B4) below are that document's.
//!
//! # The bound
//!
//! The force `F(k−1)` is held (ZOH) over the interval `[(k−1)T, kT]`, during which
//! the device moves by `Δx(k) = x(k) − x(k−1)`. The work the actuator takes from the
//! operator side in that interval is exactly `F(k−1)·Δx(k)`, and the device's viscous
//! damping dissipates `b_d∫ẋ²dt ≥ b_d·Δx(k)²/T` (Cauchy–Schwarz). The observed
//! energy of the haptic interface is therefore
//!
//! ```text
//! (B1)  E(n) = Σ_{k≤n} [ F(k−1)·Δx(k) + β·b_d·Δx(k)²/T + f_c·|Δx(k)| ]
//! ```
//!
//! with `β ∈ (0, 1]` the damping scale ("scaling down the device damping") and `f_c`
//! the Coulomb friction (0 unless enabled; the friction credit is the refinement of
//! Baek, Park & Ryu 2017, ref \[10\]). The operator's input energy is at least
//! `½m_d·ẋ² + E(n)`, so `E(n) ≥ 0` for all `n` makes the loop passive for *any*
//! environment. The next force `F(n)` is chosen before `Δx(n+1)` is known; the worst
//! case over every displacement is
//!
//! ```text
//! (B2)  min_Δx [F·Δx + β b_d Δx²/T + f_c|Δx|] = −(|F| − f_c)²·T/(4β b_d)   (|F| > f_c),
//! ```
//!
//! so `E(n+1) ≥ 0` holds for every motion when
//!
//! ```text
//! (B3)  |F(n)| ≤ F_max(n) = f_c + 2·√(β·b_d·E(n)/T)      (F_max = 0 when E(n) < 0),
//! (B4)  F(n) = min{F_e(n), F_max(n)}.
//! ```
//!
//! When the bound is active while pressing, `dE = F·dx` and `F = F_max` give
//! `dF/dx = 2β b_d/T`: a bounded contact feels like a spring at `β` times the
//! Colgate passivity limit `2b_d/T` (paper eq 43) — the conservatism of FBA.
//!
//! # Memory
//!
//! `E(n)` accumulates the damping credit of all past motion, including free space,
//! so a long free motion lets a later contact be more active (the memory effect,
//! paper section I). By default ([`FbaMemory::ResetOutOfContact`]) the credit is
//! dropped out of contact, as the project's contact rule resets every controller's
//! memory ([`crate::controller`]); [`FbaMemory::Persistent`] keeps it, as a literal
//! time-domain observer does. Dropping credit never breaks (B3)'s guarantee.

use crate::controller::{
    check_force_limit, finish_step, hold_on_nonfinite, ActiveLimit, Controller, Diagnostics, Sample,
};
use crate::device::{DeviceParams, SamplingPeriod};
use crate::error::{non_negative, ParamError};
use crate::math::sqrt;

/// What happens to the observed energy `E(n)` of (B1) out of contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FbaMemory {
    /// Out of contact, positive credit is dropped (`E ← min(E, 0)`), so every contact
    /// starts from rest (the project's contact rule; default).
    #[default]
    ResetOutOfContact,
    /// `E(n)` runs from the first sample on, through free space: the literal
    /// time-domain observer, with the memory effect.
    Persistent,
}

/// Damping scale of [`FbaConfig::paper`]: `β = ½`.
///
/// Kim & Lee (2022) use "a more conservative condition from scaling down the device
/// damping" but print no value, and \[9\] was not reachable. `½` is chosen because
/// (a) with `β = 1` a bounded contact is a nearly lossless oscillation in an exact
/// mass–damper model (`crates/core/tests/baselines.rs`), and (b) it makes the bounded
/// stiffness `b_d/T`, the bound of the per-sample energy-bounding condition
/// `ΔF·Δx ≤ b_d·Δx²/T` (`docs/BASELINES.md`, section FBA).
pub const PAPER_DAMPING_SCALE: f64 = 0.5;

/// Immutable configuration of the force-bounding approach.
///
/// ```
/// use haptic_iss_core::controllers::{Fba, FbaConfig};
/// use haptic_iss_core::{Controller, DeviceParams, Sample, SamplingPeriod};
///
/// let cfg = FbaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
/// // A contact bounded from its first sample feels like 2·b_d/T = 739 N/m (eq 43).
/// assert!((cfg.bounded_stiffness_n_per_m() - 739.0).abs() < 1e-9);
/// let mut fba = Fba::new(cfg);
/// fba.step(&Sample::new(-1e-3, 0.0)); // free space
/// // 2 mm in one period: E = b_d·Δx²/T, so F ≤ 2·b_d·Δx/T = 1.478 N whatever the wall asks.
/// let f = fba.step(&Sample::new(1e-3, 20.0));
/// assert!((f - 2.0 * 0.739 * 2e-3 / 0.002).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FbaConfig {
    /// Device viscous damping `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// Sampling period `T`, s.
    pub period_s: f64,
    /// Damping scale `β ∈ (0, 1]` of (B1): `β < 1` credits only part of the device
    /// damping (the conservative condition of \[9\]); default 1.
    pub damping_scale: f64,
    /// Coulomb friction credited in (B1)–(B3), N (0 unless enabled).
    pub coulomb_n: f64,
    /// Treatment of the observed energy out of contact.
    pub memory: FbaMemory,
    /// Saturation of the commanded force, N (`+∞` for none).
    pub force_limit_n: f64,
}

impl FbaConfig {
    /// FBA for `device` at `period`: full device damping (`β = 1`), no friction
    /// credit, memory reset out of contact, no saturation.
    pub fn new(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self {
            damping_ns_per_m: device.damping_ns_per_m(),
            period_s: period.seconds(),
            damping_scale: 1.0,
            coulomb_n: 0.0,
            memory: FbaMemory::ResetOutOfContact,
            force_limit_n: f64::INFINITY,
        }
    }

    /// The variant of the paper's experiment: [`Self::new`] with the damping scaled
    /// down to [`PAPER_DAMPING_SCALE`] (paper section V: "the FBA method considering the
    /// memory effect \[9\]").
    pub fn paper(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self {
            damping_scale: PAPER_DAMPING_SCALE,
            ..Self::new(device, period)
        }
    }

    /// With damping scale `β`, `0 < β ≤ 1` ("scaling down the device damping").
    pub fn with_damping_scale(mut self, damping_scale: f64) -> Result<Self, ParamError> {
        if damping_scale > 0.0 && damping_scale <= 1.0 {
            self.damping_scale = damping_scale;
            Ok(self)
        } else {
            Err(ParamError::new(
                "fba_damping_scale",
                damping_scale,
                "a scale 0 < beta <= 1 of the device damping",
            ))
        }
    }

    /// Credits Coulomb friction `f_c ≥ 0` (N) in the bound (ref \[10\]); pass
    /// `device.coulomb_n()` for the identified value.
    pub fn with_coulomb_friction(mut self, coulomb_n: f64) -> Result<Self, ParamError> {
        self.coulomb_n = non_negative("fba_coulomb_n", coulomb_n)?;
        Ok(self)
    }

    /// With the given treatment of the observed energy out of contact.
    pub fn with_memory(mut self, memory: FbaMemory) -> Self {
        self.memory = memory;
        self
    }

    /// With a force saturation `> 0` (may be `+∞`). Saturation only lowers `|F|`,
    /// so the bound (B3) still holds.
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }

    /// Energy credited for one observation (B1): force `force_n` held while the
    /// device moved `displacement_m` over `intervals` sampling periods,
    /// `F·Δx + β b_d Δx²/(intervals·T) + f_c|Δx|`, J.
    #[inline]
    pub fn interval_energy_j(&self, force_n: f64, displacement_m: f64, intervals: u32) -> f64 {
        let duration_s = self.period_s * f64::from(intervals.max(1));
        force_n * displacement_m
            + self.damping_scale * self.damping_ns_per_m * displacement_m * displacement_m / duration_s
            + self.coulomb_n * libm::fabs(displacement_m)
    }

    /// The force bound (B3) for observed energy `energy_j`:
    /// `F_max = f_c + 2√(β b_d E/T)`, and 0 when `E < 0`, N.
    #[inline]
    pub fn force_bound_n(&self, energy_j: f64) -> f64 {
        if energy_j >= 0.0 {
            self.coulomb_n + 2.0 * sqrt(self.damping_scale * self.damping_ns_per_m * energy_j / self.period_s)
        } else {
            0.0
        }
    }

    /// Stiffness a contact bounded from the start renders, `2β b_d/T`, N/m
    /// (from (B3) with `dE = F dx`; the Colgate limit of eq 43 when `β = 1`).
    pub fn bounded_stiffness_n_per_m(&self) -> f64 {
        2.0 * self.damping_scale * self.damping_ns_per_m / self.period_s
    }
}

/// The force-bounding controller: configuration plus the observed energy of (B1).
#[derive(Debug, Clone, Copy)]
pub struct Fba {
    config: FbaConfig,
    energy_j: f64,
    previous_position_m: f64,
    has_previous_position: bool,
    intervals_since_valid: u32,
    diag: Diagnostics,
}

impl Fba {
    /// A controller from a configuration, in its initial state.
    pub fn new(config: FbaConfig) -> Self {
        Self {
            config,
            energy_j: 0.0,
            previous_position_m: 0.0,
            has_previous_position: false,
            intervals_since_valid: 1,
            diag: Diagnostics::default(),
        }
    }

    /// FBA with the defaults of [`FbaConfig::new`].
    pub fn with_device(device: DeviceParams, period: SamplingPeriod) -> Self {
        Self::new(FbaConfig::new(device, period))
    }

    /// The configuration.
    pub fn config(&self) -> &FbaConfig {
        &self.config
    }

    /// Observed energy `E(n)` of (B1) after the last step, J.
    pub fn observed_energy_j(&self) -> f64 {
        self.energy_j
    }
}

impl Controller for Fba {
    fn step(&mut self, sample: &Sample) -> f64 {
        // FBA uses positions only; a bad velocity estimate does not matter to it.
        if !sample.position_and_force_valid() {
            self.intervals_since_valid = self.intervals_since_valid.saturating_add(1);
            return hold_on_nonfinite(&mut self.diag);
        }
        let c = self.config;
        let x = sample.position_m;
        let f_e = sample.env_force_n;
        let previous_force = self.diag.force_n;
        // (B1): the interval(s) since the last valid sample, all under the held force.
        if self.has_previous_position {
            let energy_j = self.energy_j
                + c.interval_energy_j(previous_force, x - self.previous_position_m, self.intervals_since_valid);
            if !energy_j.is_finite() {
                // An absurd but finite sample (a 1e200 m encoder glitch) overflowed (B1):
                // E = +∞ would lift the bound for the rest of the contact (or for good with
                // persistent memory), NaN would zero it for good. Treat it as a non-finite
                // input: hold the force, keep the state.
                self.intervals_since_valid = self.intervals_since_valid.saturating_add(1);
                return hold_on_nonfinite(&mut self.diag);
            }
            self.energy_j = energy_j;
        }
        self.previous_position_m = x;
        self.has_previous_position = true;
        self.intervals_since_valid = 1;

        if !(x > 0.0 && f_e > 0.0) {
            if c.memory == FbaMemory::ResetOutOfContact {
                self.energy_j = self.energy_j.min(0.0);
            }
            let count = self.diag.nonfinite_inputs;
            self.diag = Diagnostics {
                nonfinite_inputs: count,
                observed_energy_j: self.energy_j,
                ..Diagnostics::default()
            };
            return 0.0;
        }
        // (B3)–(B4).
        let bound = c.force_bound_n(self.energy_j);
        let (force, active) = if f_e > bound {
            (bound, ActiveLimit::Passivity)
        } else {
            (f_e, ActiveLimit::None)
        };
        self.diag.in_contact = true;
        self.diag.displayed_stiffness_n_per_m = f_e / x;
        self.diag.rendered_stiffness_n_per_m = force / x;
        self.diag.max_stiffness_n_per_m = bound / x;
        self.diag.active_limit = active;
        self.diag.uncompensated_force_n = force;
        self.diag.observed_energy_j = self.energy_j;
        finish_step(&mut self.diag, force, c.force_limit_n, previous_force)
    }

    fn reset(&mut self) {
        *self = Self::new(self.config);
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "fba"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn fba() -> Fba {
        Fba::with_device(DeviceParams::OMEGA7, SamplingPeriod::PAPER)
    }

    #[test]
    fn bound_by_hand() {
        let cfg = FbaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        // E = 1 mJ: 2·sqrt(0.739·1e-3/0.002) = 2·sqrt(0.3695) = 1.2157302332
        assert_relative_eq!(cfg.force_bound_n(1e-3), 1.215_730_233_2, max_relative = 1e-9);
        assert_eq!(cfg.force_bound_n(-1e-9), 0.0);
        assert_relative_eq!(cfg.bounded_stiffness_n_per_m(), 739.0, max_relative = 1e-12);
        // Interval energy: 2 N over +1 mm at full damping: 2e-3 + 0.739·1e-6/0.002.
        assert_relative_eq!(
            cfg.interval_energy_j(2.0, 1e-3, 1),
            2e-3 + 3.695e-4,
            max_relative = 1e-12
        );
        // Two periods under the same held force: the damping credit halves, b·Δx²/(2T).
        assert_relative_eq!(
            cfg.interval_energy_j(0.0, 1e-3, 2),
            0.739e-6 / 0.004,
            max_relative = 1e-12
        );
        // Friction credit (ref [10]): f_c|Δx| per interval, and F_max(0) = f_c.
        let fr = cfg.with_coulomb_friction(0.243).unwrap();
        assert_eq!(fr.force_bound_n(0.0), 0.243);
        assert_relative_eq!(
            fr.interval_energy_j(0.0, -1e-3, 1),
            3.695e-4 + 2.43e-4,
            max_relative = 1e-12
        );
        // The paper preset: β = ½, bounded stiffness b/T.
        let p = FbaConfig::paper(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        assert_relative_eq!(p.bounded_stiffness_n_per_m(), 369.5, max_relative = 1e-12);
    }

    #[test]
    fn first_contact_sample_is_bounded_by_approach_dissipation() {
        let mut c = fba();
        assert_eq!(c.step(&Sample::new(-1e-4, 0.0)), 0.0);
        // Entering 1.1 mm in one period: E = 0.739·(1.1e-3)²/0.002 = 4.4709e-4 J,
        // F_max = 2·sqrt(0.739·E/0.002) = 2·0.739·1.1e-3/0.002 = 0.8129 N.
        let f = c.step(&Sample::new(1e-3, 5.0));
        assert_relative_eq!(f, 2.0 * 0.739 * 1.1e-3 / 0.002, max_relative = 1e-9);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::Passivity);
    }

    #[test]
    fn small_force_passes_unchanged() {
        let mut c = fba();
        c.step(&Sample::new(-1e-3, 0.0));
        let f = c.step(&Sample::new(1e-3, 0.1)); // bound ≈ 1.478 N
        assert_eq!(f, 0.1);
        assert_eq!(c.diagnostics().active_limit, ActiveLimit::None);
    }

    #[test]
    fn memory_modes_differ_after_free_motion() {
        let free = |memory| {
            let mut c = Fba::new(FbaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER).with_memory(memory));
            for i in 0..100 {
                c.step(&Sample::new(-0.1 + 1e-3 * f64::from(i), 0.0)); // 0.5 m/s in free space
            }
            c.step(&Sample::new(1e-4, 100.0))
        };
        let reset = free(FbaMemory::ResetOutOfContact);
        let persistent = free(FbaMemory::Persistent);
        // Reset: E = b·(1.1e-3)²/T only, F = 2b·1.1e-3/T = 0.813 N. Persistent: plus the
        // free-space credit 99·b·(1e-3)²/T = 0.0366 J, F = 2·sqrt(b·0.0370/T) = 7.40 N.
        assert_relative_eq!(reset, 0.812_9, max_relative = 1e-4);
        assert_relative_eq!(persistent, 7.40, max_relative = 2e-3);
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let cfg = FbaConfig::new(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        for bad in [0.0, -0.5, 1.5, f64::NAN] {
            assert_eq!(cfg.with_damping_scale(bad).unwrap_err().field, "fba_damping_scale");
        }
        assert_eq!(cfg.with_coulomb_friction(-1.0).unwrap_err().field, "fba_coulomb_n");
        assert_eq!(cfg.with_force_limit(0.0).unwrap_err().field, "force_limit_n");
    }

    #[test]
    fn nonfinite_input_holds_previous_force() {
        let mut c = fba();
        c.step(&Sample::new(-1e-3, 0.0));
        let f = c.step(&Sample::new(1e-3, 0.1));
        let e = c.observed_energy_j();
        assert_eq!(c.step(&Sample::new(f64::NAN, 0.1)), f);
        assert_eq!(c.observed_energy_j(), e);
        assert_eq!(c.diagnostics().nonfinite_inputs, 1);
    }
}
