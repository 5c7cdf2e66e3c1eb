//! Flags shared by several commands: device, period, compensator.

use crate::error::InputError;
use anyhow::{Context, Result};
use clap::ValueEnum;
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Built-in device presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DevicePreset {
    /// Force Dimension Omega.7, z axis (paper section V): 0.285 kg, 0.739 N·s/m, 0.243 N.
    Omega7,
}

/// The device: a preset, explicit parameters, or a device TOML file.
#[derive(Debug, Clone, clap::Args)]
pub struct DeviceArgs {
    /// Device preset [default: omega7]
    #[arg(long, value_enum, conflicts_with_all = ["mass_kg", "device_file"])]
    pub device: Option<DevicePreset>,
    /// Device mass m_d, kg (with --damping-ns-per-m instead of a preset)
    #[arg(
        long,
        requires = "damping_ns_per_m",
        conflicts_with = "device_file",
        allow_negative_numbers = true
    )]
    pub mass_kg: Option<f64>,
    /// Device viscous damping b_d, N·s/m
    #[arg(long, requires = "mass_kg", allow_negative_numbers = true)]
    pub damping_ns_per_m: Option<f64>,
    /// Device Coulomb friction f_c, N [default: 0 with explicit parameters]
    #[arg(long, requires = "mass_kg", allow_negative_numbers = true)]
    pub coulomb_n: Option<f64>,
    /// Device TOML file (as written by `haptic-iss identify --save-device`)
    #[arg(long, value_name = "FILE")]
    pub device_file: Option<PathBuf>,
}

impl DeviceArgs {
    /// The validated device.
    pub fn resolve(&self) -> Result<DeviceParams> {
        if let Some(path) = &self.device_file {
            return load_device_file(path);
        }
        match (self.mass_kg, self.damping_ns_per_m) {
            (Some(m), Some(b)) => DeviceParams::new(m, b, self.coulomb_n.unwrap_or(0.0))
                .map_err(|e| InputError::new(typed_flag_error(e)).into()),
            _ => Ok(match self.device.unwrap_or(DevicePreset::Omega7) {
                DevicePreset::Omega7 => DeviceParams::OMEGA7,
            }),
        }
    }
}

/// The sampling period.
#[derive(Debug, Clone, clap::Args)]
pub struct PeriodArgs {
    /// Sampling period T of the force loop, s (1e-6 <= T < 2)
    #[arg(long, default_value_t = 0.002, allow_negative_numbers = true)]
    pub period_s: f64,
}

impl PeriodArgs {
    /// The validated period.
    pub fn resolve(&self) -> Result<SamplingPeriod> {
        SamplingPeriod::new(self.period_s).map_err(|e| InputError::new(typed_flag_error(e)).into())
    }
}

/// Which compensator `C(z)` sits in the force path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CompensatorChoice {
    /// No compensator: H'(0) = −T/2
    #[default]
    None,
    /// Exact inverse of the FOH discretization of 1/(T/2·s+1): H'(0) = 0
    Foh,
    /// The paper's rounded (z − 0.13)/(0.57z + 0.30): H'(0) = −5.75e-3·T
    FohRounded,
}

impl CompensatorChoice {
    /// The compensator, or `None` (the registry's, [`Self::kind`]).
    pub fn compensator(self) -> Option<Compensator> {
        self.kind().compensator()
    }

    /// `H'(0)` in seconds for this choice at period `T`, without delay.
    pub fn hprime_s(self, period: SamplingPeriod) -> f64 {
        self.kind().hprime_s(period.seconds(), 0)
    }

    /// The name as typed on the command line.
    pub fn as_str(self) -> &'static str {
        self.kind().as_str()
    }
}

fn flag_error(e: haptic_iss_core::ParamError) -> String {
    format!(
        "{} = {} is invalid, expected {}",
        e.field,
        haptic_iss_core::error::ShortFloat(e.value),
        e.expected
    )
}

/// Loads and validates a device TOML file ([`haptic_iss_sim::device_file`]).
pub fn load_device_file(path: &Path) -> Result<DeviceParams> {
    use haptic_iss_sim::device_file::{DeviceFile, DeviceFileError};
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--device-file: cannot read {}", path.display()))
        .map_err(|e| InputError::new(format!("{e:#}")))?;
    let message = match DeviceFile::parse(&text) {
        Ok((_, device)) => return Ok(device),
        Err(DeviceFileError::Syntax(m)) => format!("--device-file {}:{m}", path.display()),
        Err(DeviceFileError::Param(e)) => format!("--device-file {}: [device] {}", path.display(), flag_error(e)),
    };
    Err(InputError::new(message).into())
}

/// Checks a finite value from a flag, naming the flag on error.
pub fn finite_flag(flag: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InputError::new(flag_value_error(flag, value, "a finite number")).into())
    }
}

/// Checks a finite, strictly positive value from a flag.
pub fn positive_flag(flag: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InputError::new(flag_value_error(flag, value, "a finite number > 0")).into())
    }
}

/// The environment model (for controllers that need one, e.g. virtual coupling's proxy).
#[derive(Debug, Clone, clap::Args)]
pub struct EnvironmentArgs {
    /// Environment model
    #[arg(long = "environment", value_enum, default_value_t = EnvironmentKind::HuntCrossley)]
    pub kind: EnvironmentKind,
    /// Environment stiffness: k_e of the linear wall, N/m (of Hunt–Crossley, N/m^n)
    #[arg(
        long = "env-stiffness-n-per-m",
        alias = "env-stiffness",
        default_value_t = 5000.0,
        allow_negative_numbers = true
    )]
    pub env_stiffness: f64,
    /// Environment damping: b_e of the linear wall, N·s/m (of Hunt–Crossley, N·s/m^(n+1))
    #[arg(
        long = "env-damping-ns-per-m",
        alias = "env-damping",
        default_value_t = 100.0,
        allow_negative_numbers = true
    )]
    pub env_damping: f64,
    /// Hunt–Crossley exponent n [default: 1.5]
    #[arg(long, allow_negative_numbers = true)]
    pub env_exponent: Option<f64>,
}

/// Which environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EnvironmentKind {
    /// F = k_e x^n + b_e x^n ẋ (paper eq 44; defaults as the paper)
    HuntCrossley,
    /// F = k x + b ẋ
    Linear,
}

impl EnvironmentArgs {
    /// The validated environment.
    pub fn resolve(&self) -> Result<haptic_iss_core::AnyEnvironment> {
        use haptic_iss_core::{AnyEnvironment, HuntCrossley, LinearWall};
        let bad = |e: haptic_iss_core::ParamError| {
            let flag = if e.field.contains("stiffness") {
                flag_as_typed(&["--env-stiffness-n-per-m", "--env-stiffness"])
            } else if e.field.contains("damping") {
                flag_as_typed(&["--env-damping-ns-per-m", "--env-damping"])
            } else if e.field.contains("exponent") {
                "--env-exponent"
            } else {
                "--environment"
            };
            InputError::new(flag_value_error(flag, e.value, e.expected))
        };
        Ok(match self.kind {
            EnvironmentKind::HuntCrossley => AnyEnvironment::HuntCrossley(
                HuntCrossley::new(
                    self.env_stiffness,
                    self.env_damping,
                    self.env_exponent.unwrap_or(HuntCrossley::PAPER.parameters().2),
                )
                .map_err(bad)?,
            ),
            EnvironmentKind::Linear if self.env_exponent.is_some() => {
                crate::input_error!("--env-exponent is invalid with --environment linear: only hunt-crossley reads it")
            }
            EnvironmentKind::Linear => {
                AnyEnvironment::Linear(LinearWall::new(self.env_stiffness, self.env_damping).map_err(bad)?)
            }
        })
    }
}

/// Which previous stiffness the ISS rate limit starts from (docs/ERRATA.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum ReferenceArg {
    /// The measured k_dis(n−1) (the paper's reading)
    #[default]
    Measured,
    /// The rendered k_c(n−1)
    Rendered,
}

/// Flags that choose and configure a controller.
#[derive(Debug, Clone, clap::Args)]
pub struct ControllerArgs {
    /// Controller: passthrough, vc, c1, c2 (and every other registered kind: fba, tdpa, c3, c3-foh, c4, c4-foh)
    #[arg(long, value_parser = parse_controller_kind)]
    pub controller: haptic_iss_core::controllers::ControllerKind,
    /// Compensator for c2, c3-foh and c4-foh (foh | foh-rounded) [default: foh]
    #[arg(long, value_enum)]
    pub compensator: Option<CompensatorChoice>,
    /// Previous stiffness of the rate limit (c1/c2) [default: measured]
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// Rate-boundary form (c1/c2) [default: exact]
    #[arg(long, value_enum)]
    pub boundary: Option<crate::cmd::limits::BoundaryFormArg>,
    /// Force saturation, N [default: none]
    #[arg(long, allow_negative_numbers = true)]
    pub force_limit_n: Option<f64>,
    /// Virtual coupling damping b_vc, N·s/m [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub vc_damping_ns_per_m: Option<f64>,
    /// Virtual coupling stiffness k_vc, N/m [default: 0.995 × 2(b_d − |b_vc|)/T]
    #[arg(long, allow_negative_numbers = true)]
    pub vc_stiffness_n_per_m: Option<f64>,
    /// FBA's damping scale β, 0 < β ≤ 1 [default: 0.5]
    #[arg(long, allow_negative_numbers = true)]
    pub fba_damping_scale: Option<f64>,
    /// TDPA's passivity observer/controller (textbook: Hannaford & Ryu 2002; held-force: F(k−1)Δx(k), α ≤ m_d/T) [default: textbook]
    #[arg(long, value_enum)]
    pub tdpa_variant: Option<TdpaVariantArg>,
}

/// TDPA variant on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum TdpaVariantArg {
    /// E = T·Σ F(k)v(k), α = −E/(T v²), no cap
    #[default]
    Textbook,
    /// E = Σ F(k−1)·Δx(k), α ≤ m_d/T
    HeldForce,
}

impl TdpaVariantArg {
    /// The core variant.
    pub fn variant(self) -> haptic_iss_core::controllers::TdpaVariant {
        match self {
            TdpaVariantArg::Textbook => haptic_iss_core::controllers::TdpaVariant::Textbook,
            TdpaVariantArg::HeldForce => haptic_iss_core::controllers::TdpaVariant::HeldForce,
        }
    }
}

/// Parses a controller name against the registered kinds.
pub fn parse_controller_kind(name: &str) -> std::result::Result<haptic_iss_core::controllers::ControllerKind, String> {
    use haptic_iss_core::controllers::ControllerKind;
    ControllerKind::parse(name).ok_or_else(|| {
        let names: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.as_str()).collect();
        format!("unknown controller '{name}', expected one of: {}", names.join(", "))
    })
}

impl ControllerArgs {
    /// The controller spec for this device, period and environment.
    pub fn spec(
        &self,
        device: DeviceParams,
        period: SamplingPeriod,
        environment: haptic_iss_core::AnyEnvironment,
    ) -> Result<haptic_iss_core::controllers::ControllerSpec> {
        use haptic_iss_core::controllers::{ControllerKind, ControllerSpec, RateReference};
        let mut spec = ControllerSpec::paper(self.controller);
        spec.device = device;
        spec.period = period;
        spec.environment = environment;
        if let Some(choice) = self.compensator {
            let name = self.controller.as_str();
            if !matches!(
                self.controller,
                ControllerKind::C2 | ControllerKind::C3Compensated | ControllerKind::C4Compensated
            ) {
                crate::input_error!(
                    "--compensator {} is invalid with --controller {name}: --compensator is only used by c2, c3-foh and c4-foh",
                    choice.as_str()
                )
            }
            match choice.compensator() {
                Some(c) => spec.compensator = c,
                None => crate::input_error!("--compensator none is invalid for {name}, expected foh or foh-rounded"),
            }
        }
        spec.reference = match self.reference.unwrap_or(ReferenceArg::Measured) {
            ReferenceArg::Measured => RateReference::Measured,
            ReferenceArg::Rendered => RateReference::Rendered,
        };
        spec.boundary_form = self
            .boundary
            .unwrap_or(crate::cmd::limits::BoundaryFormArg::Exact)
            .into();
        if let Some(f) = self.force_limit_n {
            spec.force_limit_n = positive_flag("--force-limit-n", f)?;
        }
        // An option this kind does not read is refused, as Python and C refuse it.
        use haptic_iss_core::registry::ControllerOption as O;
        for (given, option) in [
            (self.vc_damping_ns_per_m.is_some(), O::VcDamping),
            (self.vc_stiffness_n_per_m.is_some(), O::VcStiffness),
            (self.fba_damping_scale.is_some(), O::FbaDampingScale),
            (self.tdpa_variant.is_some(), O::TdpaVariant),
            (self.reference.is_some(), O::Reference),
            (self.boundary.is_some(), O::Boundary),
        ] {
            if given && !self.controller.accepts(option) {
                let readers: Vec<&str> = ControllerKind::ALL
                    .iter()
                    .filter(|k| k.accepts(option))
                    .map(|k| k.as_str())
                    .collect();
                crate::input_error!(
                    "--{} is invalid with --controller {}: only {} read it",
                    option.as_str(),
                    self.controller.as_str(),
                    readers.join(", ")
                );
            }
        }
        spec.vc_damping_ns_per_m = finite_flag("--vc-damping-ns-per-m", self.vc_damping_ns_per_m.unwrap_or(0.0))?;
        if let Some(k) = self.vc_stiffness_n_per_m {
            spec.vc_stiffness_n_per_m = Some(positive_flag("--vc-stiffness-n-per-m", k)?);
        }
        if let Some(beta) = self.fba_damping_scale {
            if !(beta > 0.0 && beta <= 1.0) {
                return Err(
                    InputError::new(flag_value_error("--fba-damping-scale", beta, "a scale 0 < beta <= 1")).into(),
                );
            }
            spec.fba_damping_scale = beta;
        }
        spec.tdpa_variant = self.tdpa_variant.unwrap_or_default().variant();
        haptic_iss_core::controllers::AnyController::from_spec(&spec).map_err(|e| {
            // A field that is one of the controller's options is named by its flag.
            let option = haptic_iss_core::registry::ControllerOption::parse(&e.field.replace('_', "-"));
            let what = match option {
                Some(o) => flag_value_error(&format!("--{}", o.as_str()), e.value, e.expected),
                None => flag_error(e),
            };
            InputError::new(format!("controller {}: {what}", self.controller.as_str()))
        })?;
        Ok(spec)
    }
}

/// The message for a rejected device or period flag (`DeviceArgs`, `PeriodArgs`): the flag
/// as typed, the value, and what is expected in words (not the library's field name or
/// its float limits). Files and other sources keep [`flag_error`]'s key names.
fn typed_flag_error(e: haptic_iss_core::ParamError) -> String {
    let (flag, expected) = match e.field {
        "mass_kg" => ("--mass-kg", "a mass in kg from 1e-6 to 1e6"),
        "damping_ns_per_m" => ("--damping-ns-per-m", "a damping in N·s/m from 1e-6 to 1e6"),
        "coulomb_n" => ("--coulomb-n", "a friction force in N of 0 or more and at most 1e6"),
        "period_s" => ("--period-s", "a sampling period in seconds with 1e-6 <= T < 2 s"),
        other => (other, e.expected),
    };
    flag_value_error(flag, e.value, expected)
}

/// `FLAG = VALUE is invalid, expected WHAT`: the one shape of a rejected flag.
pub(crate) fn flag_value_error(flag: &str, value: f64, expected: &str) -> String {
    format!(
        "{flag} = {} is invalid, expected {expected}",
        haptic_iss_core::error::ShortFloat(value)
    )
}

impl ReferenceArg {
    /// The scenario's value of this reading.
    pub fn toml(self) -> haptic_iss_sim::scenario::ReferenceToml {
        match self {
            ReferenceArg::Measured => haptic_iss_sim::scenario::ReferenceToml::Measured,
            ReferenceArg::Rendered => haptic_iss_sim::scenario::ReferenceToml::Rendered,
        }
    }

    /// The name as typed on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ReferenceArg::Measured => "measured",
            ReferenceArg::Rendered => "rendered",
        }
    }
}

/// The spelling of a flag the user typed (`names[0]` when none of them was typed):
/// messages name the flag as typed, hidden aliases included.
pub fn flag_as_typed(names: &[&'static str]) -> &'static str {
    let args: Vec<String> = std::env::args().collect();
    names
        .iter()
        .copied()
        .find(|n| args.iter().any(|a| a == n || a.starts_with(&format!("{n}="))))
        .unwrap_or(names[0])
}

/// A library error as a CLI error: an input error whose message starts with one of the
/// request's field names gets that field replaced by its flag (as typed).
pub fn study_flag_error(e: haptic_iss_sim::StudyError, flags: &[(&str, &str)]) -> anyhow::Error {
    match e {
        haptic_iss_sim::StudyError::Input(m) => {
            let named = flags.iter().find_map(|(field, flag)| {
                let rest = m.strip_prefix(field)?;
                rest.starts_with([' ', ':']).then(|| format!("{flag}{rest}"))
            });
            InputError::new(named.unwrap_or(m)).into()
        }
        haptic_iss_sim::StudyError::Failed(m) => anyhow::anyhow!(m),
    }
}

/// Controllers from a list flag (deduplicated; every kind when empty).
pub fn parse_controllers(flag: &str, names: &[String]) -> Result<Vec<haptic_iss_core::controllers::ControllerKind>> {
    use haptic_iss_core::controllers::ControllerKind;
    let mut kinds = Vec::new();
    for name in names {
        let k = parse_controller_kind(name.trim())
            .map_err(|e| InputError::new(format!("{flag} = {name} is invalid: {e}")))?;
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    Ok(if kinds.is_empty() {
        ControllerKind::ALL.to_vec()
    } else {
        kinds
    })
}

/// A library error as the CLI's: each request field of `fields` (`(field, [flag, aliases…])`)
/// named by the flag the user typed; an input error (exit 2) unless a numerical failure.
pub fn library_error(e: haptic_iss_analysis::AnalysisError, fields: &[(&str, &[&'static str])]) -> anyhow::Error {
    // The loop's own fields, which every analysis reads from the shared device and period
    // flags (e.g. the printed boundary's refusals, `IssModel::check_boundary_form`); whole
    // phrases, so that only a field's name is replaced, not the same word in the text.
    const LOOP_FIELDS: [(&str, &[&str]); 3] = [
        ("invalid mass_kg", &["invalid --mass-kg"]),
        ("invalid damping_ns_per_m", &["invalid --damping-ns-per-m"]),
        ("invalid period_s", &["invalid --period-s"]),
    ];
    let mut msg = e.to_string();
    for (field, flags) in fields.iter().chain(&LOOP_FIELDS) {
        msg = msg.replace(field, flag_as_typed(flags));
    }
    match e {
        haptic_iss_analysis::AnalysisError::Numerical(_) => anyhow::anyhow!(msg),
        _ => InputError::new(msg).into(),
    }
}

impl CompensatorChoice {
    /// The registry's kind of this choice.
    pub fn kind(self) -> haptic_iss_core::registry::CompensatorKind {
        use haptic_iss_core::registry::CompensatorKind;
        match self {
            CompensatorChoice::None => CompensatorKind::None,
            CompensatorChoice::Foh => CompensatorKind::Foh,
            CompensatorChoice::FohRounded => CompensatorKind::FohRounded,
        }
    }

    /// The loop compensator of this choice.
    pub fn loop_compensator(self) -> haptic_iss_analysis::limits::LoopCompensator {
        haptic_iss_analysis::limits::LoopCompensator::Kind(self.kind())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--device NAME` is the library's preset of that name, for every name the flag takes.
    #[test]
    fn every_device_flag_preset_is_the_librarys() {
        for preset in DevicePreset::value_variants() {
            let name = preset
                .to_possible_value()
                .map(|v| v.get_name().to_string())
                .unwrap_or_default();
            let args = DeviceArgs {
                device: Some(*preset),
                mass_kg: None,
                damping_ns_per_m: None,
                coulomb_n: None,
                device_file: None,
            };
            assert_eq!(args.resolve().ok(), DeviceParams::preset(&name), "{name}");
        }
        assert_eq!(DevicePreset::value_variants().len(), DeviceParams::PRESETS.len());
    }
}
