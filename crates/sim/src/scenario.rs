//! Scenario files (TOML). Unknown fields are rejected, every value is validated
//! with a message naming its field. The built-in scenarios are the same texts as
//! the files shipped in `scenarios/` (a test checks it).

use crate::metrics::VerdictConfig;
use crate::operator::{Hand, Intent, Operator, Profile};
use crate::plant::State;
use crate::run::{Integrator, LoopConfig, Setup, MAX_DELAY_SAMPLES, MAX_POSITION_NOISE_M, MAX_RK4_SUBSTEPS};
use haptic_iss_core::controllers::{ControllerKind, ControllerSpec, RateReference, RateStart, TdpaVariant};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::SamplingPeriod;
use haptic_iss_core::{AnyEnvironment, Compensator, DeviceParams, HuntCrossley, LinearWall, RateBoundaryForm};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A scenario error: the field (dotted TOML path), the value, and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError(pub String);

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ScenarioError {}

/// `FIELD = VALUE is invalid, expected …`; a float in short form (`1e300`).
fn bad(field: &str, value: impl crate::study::Shown, expected: &str) -> ScenarioError {
    ScenarioError(format!("{field} = {} is invalid, expected {expected}", value.shown()))
}

fn finite(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(field, ShortFloat(v), "a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(field, ShortFloat(v), "a finite number > 0"))
    }
}

/// `v` when it is at most `max`, else an error naming `field`.
fn at_most(field: &str, v: f64, max: f64, unit: &str) -> Result<f64, ScenarioError> {
    if v <= max {
        Ok(v)
    } else {
        Err(bad(field, ShortFloat(v), &format!("at most {max} {unit}")))
    }
}

/// `v` when it is finite and at most `max` in size, else an error naming `field`.
fn at_most_in_size(field: &str, v: f64, max: f64, unit: &str) -> Result<f64, ScenarioError> {
    at_most(field, finite(field, v)?.abs(), max, &format!("{unit} in size")).map(|_| v)
}

fn non_negative(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(bad(field, ShortFloat(v), "a finite number >= 0"))
    }
}

/// 0 (no quantisation) or a resolution whose inverse is finite (a subnormal quantum
/// would put every reading at ±∞) and at most [`crate::run::MAX_ENCODER_RESOLUTION_M`].
fn encoder_resolution(v: f64) -> Result<f64, ScenarioError> {
    let field = "loop.encoder_resolution_m";
    let q = non_negative(field, v)?;
    if q == 0.0 || (f64::MIN_POSITIVE..=crate::run::MAX_ENCODER_RESOLUTION_M).contains(&q) {
        Ok(q)
    } else {
        Err(bad(
            field,
            format!("{v:e}"),
            "0 (no quantisation) or a resolution from 2.3e-308 m (with a finite inverse) to 1 m",
        ))
    }
}

/// Largest initial speed of a run, m/s: a speed a device can have.
pub const MAX_INITIAL_SPEED_M_PER_S: f64 = 1e6;

/// The paper's scenario (section V): Omega.7, Hunt–Crossley, hand pressing to 10 N on the indicator.
pub const PAPER_TOML: &str = include_str!("builtin/paper.toml");
/// A pure force source pressing to 10 N (no hand impedance).
pub const FORCE_SOURCE_TOML: &str = include_str!("builtin/force-source.toml");
/// The base of the Z-width sweep: a force source pressing a linear wall.
pub const ZWIDTH_TOML: &str = include_str!("builtin/zwidth.toml");

/// Names and texts of the built-in scenarios.
pub const BUILTIN: [(&str, &str); 3] = [
    ("paper", PAPER_TOML),
    ("force-source", FORCE_SOURCE_TOML),
    ("zwidth", ZWIDTH_TOML),
];

/// The text of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// What it models (free text).
    #[serde(default)]
    pub description: String,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Seed of the generator.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// True device (default: Omega.7).
    #[serde(default)]
    pub device: Option<DeviceToml>,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialToml,
    /// Environment.
    pub environment: EnvironmentToml,
    /// Operator.
    pub operator: OperatorToml,
    /// Loop.
    #[serde(default, rename = "loop")]
    pub loop_: LoopToml,
    /// Controller design options.
    #[serde(default)]
    pub controller: ControllerToml,
    /// Stability window.
    pub metrics: MetricsToml,
}

fn default_seed() -> u64 {
    1
}

/// `[device]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceToml {
    /// m_d, kg.
    pub mass_kg: f64,
    /// b_d, N·s/m.
    pub damping_ns_per_m: f64,
    /// f_c, N.
    #[serde(default)]
    pub coulomb_n: f64,
}

/// `[initial]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct InitialToml {
    /// Initial penetration, m (negative: in free space).
    #[serde(default)]
    pub position_m: f64,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity_m_per_s: f64,
}

/// `[environment]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EnvironmentToml {
    /// `F = k x + b ẋ`.
    Linear {
        /// N/m.
        stiffness_n_per_m: f64,
        /// N·s/m.
        #[serde(default)]
        damping_ns_per_m: f64,
    },
    /// `F = k_e xⁿ + b_e xⁿ ẋ` (eq 44).
    HuntCrossley {
        /// k_e, N/mⁿ.
        stiffness: f64,
        /// b_e, N·s/mⁿ⁺¹.
        damping: f64,
        /// n.
        exponent: f64,
    },
}

/// `[operator]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum OperatorToml {
    /// Ideal force source.
    Force {
        /// `[[t_s, force_n], …]`, piecewise linear.
        force_profile: Vec<[f64; 2]>,
    },
    /// Hand impedance driven by an intent.
    Hand {
        /// m_h, kg.
        mass_kg: f64,
        /// b_h, N·s/m.
        damping_ns_per_m: f64,
        /// k_h, N/m.
        stiffness_n_per_m: f64,
        /// Cubic stiffening k₃, N/m³ (needs `loop.integrator = "rk4"`).
        #[serde(default)]
        cubic_n_per_m3: f64,
        /// `[[t_s, position_m], …]`: a prescribed intent (exclusive with `target_force`).
        #[serde(default)]
        trajectory: Option<Vec<[f64; 2]>>,
        /// `[[t_s, force_n], …]`: the indicator force the operator regulates to.
        #[serde(default)]
        target_force: Option<Vec<[f64; 2]>>,
        /// Visual-regulation gain, m/(N·s).
        #[serde(default)]
        gain_m_per_ns: Option<f64>,
        /// Intent speed limit, m/s.
        #[serde(default)]
        max_speed_m_per_s: Option<f64>,
        /// Intent start, m.
        #[serde(default)]
        start_m: Option<f64>,
        /// When regulation stops and the hand retracts, s.
        #[serde(default)]
        retract_at_s: Option<f64>,
        /// Where the intent retracts to, m.
        #[serde(default)]
        retract_to_m: Option<f64>,
    },
}

/// `[loop]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoopToml {
    /// T, s.
    pub period_s: f64,
    /// ± fraction of T.
    pub jitter_fraction: f64,
    /// Probability of a lost force update.
    pub missed_sample_probability: f64,
    /// Compute delay, samples.
    pub compute_delay_samples: usize,
    /// Position noise σ, m.
    pub position_noise_m: f64,
    /// Encoder resolution, m (0 = none).
    pub encoder_resolution_m: f64,
    /// Velocity low-pass cut-off, Hz (0 = none).
    pub velocity_filter_hz: f64,
    /// Amplifier saturation, N (0 = none).
    pub force_limit_n: f64,
    /// `"exact"` or `"rk4"`.
    pub integrator: IntegratorToml,
    /// RK4 sub-steps per sample.
    pub rk4_substeps: u32,
}

impl Default for LoopToml {
    fn default() -> Self {
        Self {
            period_s: 0.002,
            jitter_fraction: 0.0,
            missed_sample_probability: 0.0,
            compute_delay_samples: 0,
            position_noise_m: 0.0,
            encoder_resolution_m: 0.0,
            velocity_filter_hz: 0.0,
            force_limit_n: 0.0,
            integrator: IntegratorToml::Exact,
            rk4_substeps: 64,
        }
    }
}

/// Integrator name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorToml {
    /// Closed form.
    Exact,
    /// RK4.
    Rk4,
}

/// `[controller]`: design options shared by every controller kind.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerToml {
    /// `"measured"` (paper) or `"rendered"`.
    pub reference: ReferenceToml,
    /// `"foh"` (exact) or `"foh-rounded"` (paper's coefficients), for C2.
    pub compensator: CompensatorToml,
    /// `"exact"`, `"linearised"` or `"printed"` (eqs 41/42 as printed) rate boundary.
    pub boundary: BoundaryToml,
    /// `"zero"` or `"first-contact"`: `k(n−1)` at contact onset (C1/C2).
    pub rate_start: RateStartToml,
    /// The controller is designed for `m_d × scale` (fault injection: wrong model).
    pub design_mass_scale: f64,
    /// The controller is designed for `b_d × scale`.
    pub design_damping_scale: f64,
    /// Virtual coupling damping b_vc, N·s/m.
    pub vc_damping_ns_per_m: f64,
    /// Virtual coupling stiffness, N/m (0 = the passive default, 0.995·2(b_d − b_vc)/T).
    pub vc_stiffness_n_per_m: f64,
    /// FBA's damping scale β, 0 < β ≤ 1 (docs/BASELINES.md).
    pub fba_damping_scale: f64,
    /// `"textbook"` (Hannaford & Ryu 2002) or `"held-force"` PO/PC for `tdpa`.
    pub tdpa_variant: TdpaVariantToml,
}

/// TDPA variant name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TdpaVariantToml {
    /// `E = T·Σ F(k)v(k)`, `α = −E/(Tv²)`, no cap.
    #[default]
    Textbook,
    /// `E = Σ F(k−1)Δx(k)`, `α ≤ m_d/T`.
    HeldForce,
}

impl Default for ControllerToml {
    fn default() -> Self {
        Self {
            reference: ReferenceToml::Measured,
            compensator: CompensatorToml::Foh,
            boundary: BoundaryToml::Exact,
            rate_start: RateStartToml::Zero,
            design_mass_scale: 1.0,
            design_damping_scale: 1.0,
            vc_damping_ns_per_m: 0.0,
            vc_stiffness_n_per_m: 0.0,
            fba_damping_scale: haptic_iss_core::controllers::PAPER_DAMPING_SCALE,
            tdpa_variant: TdpaVariantToml::Textbook,
        }
    }
}

/// Rate-limit reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceToml {
    /// k_dis(n−1).
    Measured,
    /// k_c(n−1).
    Rendered,
}

/// Compensator choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CompensatorToml {
    /// Exact FOH inverse.
    Foh,
    /// Paper's rounded coefficients.
    FohRounded,
}

/// Boundary form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryToml {
    /// Exact root.
    Exact,
    /// Eq 37 form.
    Linearised,
    /// Eqs 41/42 with the printed coefficients.
    Printed,
}

/// Start of the rate limit at contact onset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RateStartToml {
    /// `k(n−1) = 0`.
    #[default]
    Zero,
    /// The first contact sample's `k_dis`.
    FirstContact,
}

/// `[metrics]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsToml {
    /// Stability window start, s.
    pub window_start_s: f64,
    /// Stability window end, s.
    pub window_end_s: f64,
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScenario {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Physical set-up and loop.
    pub setup: Setup<AnyEnvironment>,
    /// Controller design options.
    pub controller: ControllerToml,
    /// The sampling period.
    pub period: SamplingPeriod,
}

fn profile(field: &str, pts: &[[f64; 2]]) -> Result<Profile, ScenarioError> {
    if pts.is_empty() {
        return Err(bad(field, "[]", "at least one [time_s, value] point"));
    }
    let mut last = f64::NEG_INFINITY;
    let mut out = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let [t, v] = *p;
        let t = finite(&format!("{field}[{i}][0]"), t)?;
        let v = finite(&format!("{field}[{i}][1]"), v)?;
        if t < last {
            return Err(bad(&format!("{field}[{i}][0]"), t, "times in non-decreasing order"));
        }
        last = t;
        out.push((t, v));
    }
    Ok(Profile::new(out))
}

/// A TOML parse error as `" line N (`the line`): message"`: `message()` alone does not
/// say which field has the wrong type, and some messages ("duplicate key") name no key.
pub fn toml_error_message(text: &str, error: &toml::de::Error) -> String {
    let Some(span) = error.span() else {
        return format!(" {}", error.message());
    };
    let before = text.get(..span.start).unwrap_or("");
    let line_no = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text.get(line_start..).unwrap_or("").lines().next().unwrap_or("").trim();
    let shown: String = line.chars().take(60).collect();
    let ellipsis = if line.chars().count() > 60 { "…" } else { "" };
    format!(" line {line_no} (`{shown}{ellipsis}`): {}", error.message())
}

impl Scenario {
    /// Parses a TOML text (`origin` names the file in messages).
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError(format!("{origin}:{}", toml_error_message(text, &e))))
    }

    /// Validates every field.
    pub fn validate(&self) -> Result<ValidScenario, ScenarioError> {
        let duration_s = positive("duration_s", self.duration_s)?;
        let device = match self.device {
            Some(d) => DeviceParams::new(d.mass_kg, d.damping_ns_per_m, d.coulomb_n)
                .map_err(|e| bad(&format!("device.{}", e.field), ShortFloat(e.value), e.expected))?,
            None => DeviceParams::OMEGA7,
        };
        let initial = State {
            // Inside the box a run is judged in (1 m from the wall), at a speed a device
            // can have: a start at 1e300 m stopped at once and reported nothing.
            position_m: at_most_in_size("initial.position_m", self.initial.position_m, 1.0, "m")?,
            velocity_m_per_s: at_most_in_size(
                "initial.velocity_m_per_s",
                self.initial.velocity_m_per_s,
                MAX_INITIAL_SPEED_M_PER_S,
                "m/s",
            )?,
        };
        let environment = match self.environment {
            EnvironmentToml::Linear {
                stiffness_n_per_m,
                damping_ns_per_m,
            } => AnyEnvironment::Linear(
                LinearWall::new(stiffness_n_per_m, damping_ns_per_m)
                    .map_err(|e| bad(&format!("environment.{}", e.field), ShortFloat(e.value), e.expected))?,
            ),
            EnvironmentToml::HuntCrossley {
                stiffness,
                damping,
                exponent,
            } => AnyEnvironment::HuntCrossley(HuntCrossley::new(stiffness, damping, exponent).map_err(|e| {
                // The core names the fields `hunt_crossley.*`; the file's are `environment.*`.
                let key = e.field.trim_start_matches("hunt_crossley.");
                bad(&format!("environment.{key}"), ShortFloat(e.value), e.expected)
            })?),
        };
        let l = &self.loop_;
        // (`SamplingPeriod` keeps T ≥ 1 µs: a subnormal T would make 1/T overflow and every
        // velocity estimate NaN.)
        let period =
            SamplingPeriod::new(l.period_s).map_err(|e| bad("loop.period_s", ShortFloat(e.value), e.expected))?;
        let jitter = non_negative("loop.jitter_fraction", l.jitter_fraction)?;
        if jitter >= 1.0 {
            return Err(bad("loop.jitter_fraction", jitter, "a fraction of T in [0, 1)"));
        }
        let p_miss = non_negative("loop.missed_sample_probability", l.missed_sample_probability)?;
        if p_miss >= 1.0 {
            return Err(bad("loop.missed_sample_probability", p_miss, "a probability in [0, 1)"));
        }
        if l.compute_delay_samples > MAX_DELAY_SAMPLES {
            return Err(bad(
                "loop.compute_delay_samples",
                l.compute_delay_samples,
                &format!("at most {MAX_DELAY_SAMPLES} samples"),
            ));
        }
        let filter = non_negative("loop.velocity_filter_hz", l.velocity_filter_hz)?;
        let limit = non_negative("loop.force_limit_n", l.force_limit_n)?;
        let integrator = match l.integrator {
            IntegratorToml::Exact => Integrator::Exact,
            IntegratorToml::Rk4 => {
                if !(1..=MAX_RK4_SUBSTEPS).contains(&l.rk4_substeps) {
                    return Err(bad(
                        "loop.rk4_substeps",
                        l.rk4_substeps,
                        &format!("1 to {MAX_RK4_SUBSTEPS} sub-steps per sample"),
                    ));
                }
                Integrator::Rk4 {
                    substeps: l.rk4_substeps,
                }
            }
        };
        let loop_config = LoopConfig {
            period_s: period.seconds(),
            duration_s,
            jitter_fraction: jitter,
            missed_sample_probability: p_miss,
            compute_delay_samples: l.compute_delay_samples,
            position_noise_m: at_most(
                "loop.position_noise_m",
                non_negative("loop.position_noise_m", l.position_noise_m)?,
                MAX_POSITION_NOISE_M,
                "m",
            )?,
            encoder_resolution_m: encoder_resolution(l.encoder_resolution_m)?,
            velocity_filter_hz: if filter > 0.0 { Some(filter) } else { None },
            force_limit_n: if limit > 0.0 { limit } else { f64::INFINITY },
            seed: self.seed,
            integrator,
        };
        loop_config
            .check_length()
            .map_err(|e| bad("duration_s", ShortFloat(duration_s), &e))?;
        let operator = self.operator(integrator)?;
        let c = &self.controller;
        positive("controller.design_mass_scale", c.design_mass_scale)?;
        positive("controller.design_damping_scale", c.design_damping_scale)?;
        non_negative("controller.vc_damping_ns_per_m", c.vc_damping_ns_per_m)?;
        non_negative("controller.vc_stiffness_n_per_m", c.vc_stiffness_n_per_m)?;
        let beta = c.fba_damping_scale;
        if !(beta > 0.0 && beta <= 1.0) {
            return Err(bad("controller.fba_damping_scale", beta, "a scale 0 < beta <= 1"));
        }
        let m = &self.metrics;
        let w0 = non_negative("metrics.window_start_s", m.window_start_s)?;
        let w1 = positive("metrics.window_end_s", m.window_end_s)?;
        if w1 <= w0 || w1 > duration_s {
            return Err(bad(
                "metrics.window_end_s",
                w1,
                &format!("a time after metrics.window_start_s = {w0} and at most duration_s = {duration_s}"),
            ));
        }
        let valid = ValidScenario {
            name: self.name.clone(),
            description: self.description.clone(),
            setup: Setup {
                device,
                device_damping_override_ns_per_m: None,
                operator,
                environment,
                initial,
                loop_config,
                verdict: VerdictConfig::for_window(w0, w1),
            },
            controller: *c,
            period,
        };
        // The design device must be valid too.
        valid.design_device()?;
        Ok(valid)
    }

    fn operator(&self, integrator: Integrator) -> Result<Operator, ScenarioError> {
        Ok(match &self.operator {
            OperatorToml::Force { force_profile } => Operator::Force(profile("operator.force_profile", force_profile)?),
            OperatorToml::Hand {
                mass_kg,
                damping_ns_per_m,
                stiffness_n_per_m,
                cubic_n_per_m3,
                trajectory,
                target_force,
                gain_m_per_ns,
                max_speed_m_per_s,
                start_m,
                retract_at_s,
                retract_to_m,
            } => {
                let cubic = non_negative("operator.cubic_n_per_m3", *cubic_n_per_m3)?;
                if cubic > 0.0 && integrator == Integrator::Exact {
                    return Err(bad(
                        "operator.cubic_n_per_m3",
                        cubic,
                        "0 with loop.integrator = \"exact\" (a nonlinear hand needs \"rk4\")",
                    ));
                }
                let intent = match (trajectory, target_force) {
                    (Some(tr), None) => Intent::Trajectory(profile("operator.trajectory", tr)?),
                    (None, Some(tf)) => {
                        let need = |name: &str, v: Option<f64>| {
                            v.ok_or_else(|| {
                                ScenarioError(format!("operator.{name} is missing, it is required with target_force"))
                            })
                        };
                        let max_speed = positive(
                            "operator.max_speed_m_per_s",
                            need("max_speed_m_per_s", *max_speed_m_per_s)?,
                        )?;
                        Intent::ForceRegulation {
                            target_n: profile("operator.target_force", tf)?,
                            gain_m_per_ns: positive("operator.gain_m_per_ns", need("gain_m_per_ns", *gain_m_per_ns)?)?,
                            max_speed_m_per_s: max_speed,
                            start_m: finite("operator.start_m", need("start_m", *start_m)?)?,
                            retract_at_s: non_negative("operator.retract_at_s", need("retract_at_s", *retract_at_s)?)?,
                            retract_to_m: finite("operator.retract_to_m", need("retract_to_m", *retract_to_m)?)?,
                        }
                    }
                    _ => {
                        return Err(ScenarioError(
                            "operator: exactly one of trajectory or target_force is required for kind = \"hand\""
                                .into(),
                        ))
                    }
                };
                // A hand within a device's and a wall's bounds (a 1e300 N/m hand printed a
                // 135-digit RMSE).
                let max = DeviceParams::MAX_PARAMETER;
                let stiff = haptic_iss_core::environment::MAX_WALL_STIFFNESS_N_PER_M;
                Operator::Hand(Hand {
                    mass_kg: at_most(
                        "operator.mass_kg",
                        non_negative("operator.mass_kg", *mass_kg)?,
                        max,
                        "kg",
                    )?,
                    damping_ns_per_m: at_most(
                        "operator.damping_ns_per_m",
                        non_negative("operator.damping_ns_per_m", *damping_ns_per_m)?,
                        max,
                        "N·s/m",
                    )?,
                    stiffness_n_per_m: at_most(
                        "operator.stiffness_n_per_m",
                        non_negative("operator.stiffness_n_per_m", *stiffness_n_per_m)?,
                        stiff,
                        "N/m",
                    )?,
                    cubic_n_per_m3: cubic,
                    intent,
                })
            }
        })
    }
}

impl ValidScenario {
    /// Parses and validates a text.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Scenario::parse(text, origin)?.validate()
    }

    /// A built-in scenario by name.
    pub fn builtin(name: &str) -> Result<Self, ScenarioError> {
        let text = builtin(name).ok_or_else(|| {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            ScenarioError(format!(
                "scenario = {name} is invalid, expected a file or one of the built-in names {}",
                names.join(", ")
            ))
        })?;
        Self::from_toml(text, name)
    }

    /// The device the controllers are designed for (true device × design scales).
    pub fn design_device(&self) -> Result<DeviceParams, ScenarioError> {
        let d = self.setup.device;
        DeviceParams::new(
            d.mass_kg() * self.controller.design_mass_scale,
            d.damping_ns_per_m() * self.controller.design_damping_scale,
            d.coulomb_n(),
        )
        .map_err(|e| bad(&format!("controller design device {}", e.field), e.value, e.expected))
    }

    /// The controller spec for `kind` in this scenario.
    pub fn controller_spec(&self, kind: ControllerKind) -> Result<ControllerSpec, ScenarioError> {
        let c = &self.controller;
        let mut spec = ControllerSpec::paper(kind);
        spec.device = self.design_device()?;
        spec.period = self.period;
        spec.compensator = match c.compensator {
            CompensatorToml::Foh => Compensator::exact_foh_inverse(),
            CompensatorToml::FohRounded => Compensator::paper_rounded(),
        };
        spec.reference = match c.reference {
            ReferenceToml::Measured => RateReference::Measured,
            ReferenceToml::Rendered => RateReference::Rendered,
        };
        spec.boundary_form = match c.boundary {
            BoundaryToml::Exact => RateBoundaryForm::Exact,
            BoundaryToml::Linearised => RateBoundaryForm::Linearised,
            BoundaryToml::Printed => RateBoundaryForm::Printed,
        };
        spec.rate_start = match c.rate_start {
            RateStartToml::Zero => RateStart::Zero,
            RateStartToml::FirstContact => RateStart::FirstContact,
        };
        spec.vc_damping_ns_per_m = c.vc_damping_ns_per_m;
        spec.vc_stiffness_n_per_m = if c.vc_stiffness_n_per_m > 0.0 {
            Some(c.vc_stiffness_n_per_m)
        } else {
            None
        };
        spec.environment = self.setup.environment;
        spec.delay_samples = self.setup.loop_config.compute_delay_samples;
        // C4 caps where the loop's encoder noise stays small (`LadderOptions`).
        spec.ladder.encoder_resolution_m = self.setup.loop_config.encoder_resolution_m;
        spec.fba_damping_scale = c.fba_damping_scale;
        spec.tdpa_variant = match c.tdpa_variant {
            TdpaVariantToml::Textbook => TdpaVariant::Textbook,
            TdpaVariantToml::HeldForce => TdpaVariant::HeldForce,
        };
        Ok(spec)
    }
}
