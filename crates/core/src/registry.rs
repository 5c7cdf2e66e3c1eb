//! The one registry of names: controllers (with the options each accepts),
//! compensators and rate-limit readings. The CLI, Python and the C ABI parse and list
//! names through it, so a name means the same everywhere and every front-end refuses
//! the same combinations.

use crate::compensator::Compensator;
use crate::controllers::{ControllerKind, RateReference};

/// Whether `typed` spells the registered `name`, ignoring ASCII case and `_` for `-`
/// (so a CLI flag value and a Python keyword spell the same thing).
fn same_name(name: &str, typed: &str) -> bool {
    let norm = |c: u8| if c == b'_' { b'-' } else { c.to_ascii_lowercase() };
    name.len() == typed.len() && name.bytes().zip(typed.bytes()).all(|(a, b)| norm(a) == norm(b))
}

/// A controller option a front-end may set (the CLI flag is `--` + the name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerOption {
    /// `compensator`: `C(z)` in the force path.
    Compensator,
    /// `reference`: which previous stiffness the rate limit starts from.
    Reference,
    /// `boundary`: exact, linearised or printed rate boundary.
    Boundary,
    /// `force-limit-n`: saturation of the commanded force.
    ForceLimit,
    /// `vc-damping-ns-per-m`: the coupling damper `b_vc`.
    VcDamping,
    /// `vc-stiffness-n-per-m`: the coupling spring `k_vc`.
    VcStiffness,
    /// `fba-damping-scale`: FBA's β.
    FbaDampingScale,
    /// `tdpa-variant`: textbook or held-force observer.
    TdpaVariant,
    /// `delay-samples`: computation delay of the loop the controller is designed for.
    DelaySamples,
    /// `rate-start`: `k(n−1)` at contact onset (C1/C2).
    RateStart,
    /// `encoder-resolution-m`: the loop's encoder resolution, for C4's noise-aware cap.
    EncoderResolution,
    /// `model-tolerance`: the relative error of `m_d`, `b_d` C4's ladder is checked for.
    ModelTolerance,
    /// `cap-margin`: how far C4's cap sits below the static limit.
    CapMargin,
}

impl ControllerOption {
    /// The option's name, as the CLI flag (without `--`) and the Python keyword (with `_`).
    pub const fn as_str(self) -> &'static str {
        match self {
            ControllerOption::Compensator => "compensator",
            ControllerOption::Reference => "reference",
            ControllerOption::Boundary => "boundary",
            ControllerOption::ForceLimit => "force-limit-n",
            ControllerOption::VcDamping => "vc-damping-ns-per-m",
            ControllerOption::VcStiffness => "vc-stiffness-n-per-m",
            ControllerOption::FbaDampingScale => "fba-damping-scale",
            ControllerOption::TdpaVariant => "tdpa-variant",
            ControllerOption::DelaySamples => "delay-samples",
            ControllerOption::RateStart => "rate-start",
            ControllerOption::EncoderResolution => "encoder-resolution-m",
            ControllerOption::ModelTolerance => "model-tolerance",
            ControllerOption::CapMargin => "cap-margin",
        }
    }

    /// Every option.
    pub const ALL: [ControllerOption; 13] = [
        ControllerOption::Compensator,
        ControllerOption::Reference,
        ControllerOption::Boundary,
        ControllerOption::ForceLimit,
        ControllerOption::VcDamping,
        ControllerOption::VcStiffness,
        ControllerOption::FbaDampingScale,
        ControllerOption::TdpaVariant,
        ControllerOption::DelaySamples,
        ControllerOption::RateStart,
        ControllerOption::EncoderResolution,
        ControllerOption::ModelTolerance,
        ControllerOption::CapMargin,
    ];

    /// Parses an option name as a flag (`delay-samples`) or a keyword (`delay_samples`).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|o| same_name(o.as_str(), name))
    }
}

impl ControllerKind {
    /// Other accepted spellings of [`Self::as_str`].
    pub const fn aliases(self) -> &'static [&'static str] {
        match self {
            ControllerKind::PassThrough => &["pass-through", "none"],
            ControllerKind::VirtualCoupling => &["virtual-coupling"],
            _ => &[],
        }
    }

    /// Parses a name or alias, ignoring ASCII case and `_` versus `-`.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| same_name(k.as_str(), name) || k.aliases().iter().any(|a| same_name(a, name)))
    }

    /// One line saying what the controller is.
    pub const fn summary(self) -> &'static str {
        match self {
            ControllerKind::PassThrough => "no control: renders the environment's force",
            ControllerKind::VirtualCoupling => "virtual coupling, passive spring-damper to a proxy (eq 43)",
            ControllerKind::Fba => "force-bounding approach (paper ref [9])",
            ControllerKind::Tdpa => "time-domain passivity observer and controller (Hannaford & Ryu 2002)",
            ControllerKind::C1 => "ISS rate limit + alpha cap (eqs 26-30)",
            ControllerKind::C2 => "FOH-inverse compensator + ISS rate limit (eqs 31-39)",
            ControllerKind::C3 => "C1 on the weighted certificate (docs/CERTIFICATE.md)",
            ControllerKind::C3Compensated => "C3 with C2's compensator",
            ControllerKind::C4 => "rendered stiffness on the sampled-loop certificate (docs/CERTIFICATE.md)",
            ControllerKind::C4Compensated => "C4 with C2's compensator",
        }
    }

    /// Whether a compensator `C(z)` sits in this controller's force path.
    pub const fn uses_compensator(self) -> bool {
        matches!(
            self,
            ControllerKind::C2 | ControllerKind::C3Compensated | ControllerKind::C4Compensated
        )
    }

    /// Whether this controller renders on the sampled-loop certificate's ladder (C4 and
    /// `c4-foh`): its rendered force is guaranteed by construction, so studies monitor
    /// these runs by default (the other ISS controllers on request).
    pub const fn sampled_loop_certified(self) -> bool {
        matches!(self, ControllerKind::C4 | ControllerKind::C4Compensated)
    }

    /// The options this controller reads; a front-end refuses any other.
    pub const fn options(self) -> &'static [ControllerOption] {
        use ControllerOption as O;
        match self {
            ControllerKind::PassThrough => &[O::ForceLimit],
            ControllerKind::VirtualCoupling => &[O::ForceLimit, O::VcDamping, O::VcStiffness],
            ControllerKind::Fba => &[O::ForceLimit, O::FbaDampingScale],
            ControllerKind::Tdpa => &[O::ForceLimit, O::TdpaVariant],
            ControllerKind::C1 => &[O::ForceLimit, O::Reference, O::Boundary, O::RateStart, O::DelaySamples],
            ControllerKind::C2 => &[
                O::ForceLimit,
                O::Reference,
                O::Boundary,
                O::RateStart,
                O::Compensator,
                O::DelaySamples,
            ],
            ControllerKind::C3 => &[O::ForceLimit, O::Reference, O::DelaySamples],
            ControllerKind::C3Compensated => &[O::ForceLimit, O::Reference, O::Compensator, O::DelaySamples],
            ControllerKind::C4 => &[
                O::ForceLimit,
                O::DelaySamples,
                O::EncoderResolution,
                O::ModelTolerance,
                O::CapMargin,
            ],
            ControllerKind::C4Compensated => &[
                O::ForceLimit,
                O::Compensator,
                O::DelaySamples,
                O::EncoderResolution,
                O::ModelTolerance,
                O::CapMargin,
            ],
        }
    }

    /// Whether this controller reads `option`.
    pub fn accepts(self, option: ControllerOption) -> bool {
        self.options().contains(&option)
    }
}

/// Which compensator `C(z)` a loop has, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompensatorKind {
    /// No compensator: `H'(0) = −T/2`.
    #[default]
    None,
    /// The exact inverse of the FOH discretization of `1/(T/2·s + 1)`: `H'(0) = 0`.
    Foh,
    /// The paper's rounded `(z − 0.13)/(0.57z + 0.30)` (eq 35 as printed).
    FohRounded,
}

impl CompensatorKind {
    /// Every kind.
    pub const ALL: [CompensatorKind; 3] = [CompensatorKind::None, CompensatorKind::Foh, CompensatorKind::FohRounded];

    /// The name used on command lines, in files and in JSON.
    pub const fn as_str(self) -> &'static str {
        match self {
            CompensatorKind::None => "none",
            CompensatorKind::Foh => "foh",
            CompensatorKind::FohRounded => "foh-rounded",
        }
    }

    /// Parses a name (ASCII case and `_`/`-` ignored).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| same_name(k.as_str(), name))
    }

    /// The compensator, or `None` for [`CompensatorKind::None`].
    pub fn compensator(self) -> Option<Compensator> {
        match self {
            CompensatorKind::None => None,
            CompensatorKind::Foh => Some(Compensator::exact_foh_inverse()),
            CompensatorKind::FohRounded => Some(Compensator::paper_rounded()),
        }
    }

    /// `H'(0)` of the loop with this compensator and `delay_samples` samples of
    /// computation delay, s: `−T/2 − D·T` without a compensator, the compensator's own
    /// `H'(0) − D·T` with one (a delay of `D` samples adds `−D·T` to the slope at 0).
    pub fn hprime_s(self, period_s: f64, delay_samples: usize) -> f64 {
        Compensator::loop_hprime_s(self.compensator().as_ref(), period_s, delay_samples)
    }
}

impl RateReference {
    /// Every reading.
    pub const ALL: [RateReference; 2] = [RateReference::Measured, RateReference::Rendered];

    /// The name used on command lines, in files and in JSON.
    pub const fn as_str(self) -> &'static str {
        match self {
            RateReference::Measured => "measured",
            RateReference::Rendered => "rendered",
        }
    }

    /// Parses a name (ASCII case ignored).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|r| same_name(r.as_str(), name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_and_alias_parses_back_to_its_kind() {
        for k in ControllerKind::ALL {
            assert_eq!(ControllerKind::parse(k.as_str()), Some(k));
            assert_eq!(ControllerKind::parse(&k.as_str().to_uppercase()), Some(k));
            for a in k.aliases() {
                assert_eq!(ControllerKind::parse(a), Some(k));
            }
            assert!(k.accepts(ControllerOption::ForceLimit));
            assert_eq!(k.accepts(ControllerOption::Compensator), k.uses_compensator());
            // The ladder's options belong to the certified kinds alone.
            assert_eq!(k.accepts(ControllerOption::ModelTolerance), k.sampled_loop_certified());
        }
        assert_eq!(ControllerKind::parse("c4_foh"), Some(ControllerKind::C4Compensated));
        for o in ControllerOption::ALL {
            assert_eq!(ControllerOption::parse(o.as_str()), Some(o));
            assert_eq!(ControllerOption::parse(&o.as_str().replace('-', "_")), Some(o));
        }
        assert_eq!(ControllerKind::parse("c9"), None);
        for c in CompensatorKind::ALL {
            assert_eq!(CompensatorKind::parse(c.as_str()), Some(c));
        }
        assert_eq!(CompensatorKind::parse("FOH_rounded"), Some(CompensatorKind::FohRounded));
        assert_eq!(RateReference::parse("Rendered"), Some(RateReference::Rendered));
    }

    #[test]
    fn delay_adds_minus_d_t_to_the_slope_at_zero() {
        let t = 0.002;
        assert_eq!(CompensatorKind::None.hprime_s(t, 0), -0.001);
        assert!((CompensatorKind::None.hprime_s(t, 1) + 0.003).abs() < 1e-18);
        assert!(CompensatorKind::Foh.hprime_s(t, 0).abs() < 1e-15);
        assert!((CompensatorKind::Foh.hprime_s(t, 2) + 0.004).abs() < 1e-15);
    }
}
