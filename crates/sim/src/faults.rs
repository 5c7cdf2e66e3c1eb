//! The fault-injection matrix: controller × fault × environment stiffness (issue #8,
//! part 2; `haptic-iss faults`). Each run is the scenario (default: the paper's,
//! `crates/sim/src/builtin/paper.toml`) with exactly one fault switched on, using the
//! simulator's own fault knobs (`[loop]` and `[controller]` of a scenario):
//!
//! | fault | knob | default size |
//! |---|---|---|
//! | `jitter` | `loop.jitter_fraction`: each interval is `T(1 + j·u)`, `u ∈ [−1, 1]` | ±10 % of T |
//! | `missed` | `loop.missed_sample_probability`: the device holds the last force | 5 % of samples |
//! | `delay` | `loop.compute_delay_samples` (the controllers are designed for it) | 1 sample |
//! | `noise` | `loop.position_noise_m`: Gaussian σ before the encoder | 5 µm |
//! | `quantisation` | `loop.encoder_resolution_m` | 0.1 mm |
//! | `saturation` | `loop.force_limit_n` | 8 N (the press is about 10 N) |
//! | `mass+30%` … `damping-30%` | `controller.design_mass_scale` / `design_damping_scale`: the controller is designed for a wrong device | ±30 % |
//!
//! Every run reports the simulator's stability verdict, whether it stayed *bounded*
//! (not diverged, finite forces), how the error metrics degrade against the same
//! controller and stiffness without fault (RMSE and max error of the rendered force
//! against the environment force, stored energy `∫F_r ẋ dt`, paper Table 4), and, for
//! the ISS controllers, the samples where the rendered stiffness broke the sampled-loop
//! certificate of the *true* loop ([`crate::monitor`]).
//!
//! C4's certificate (docs/CERTIFICATE.md section 10) models the sampled loop of a device
//! known to a relative error `LadderOptions::model_tolerance` of `m_d` and `b_d`, with
//! the controller's compensator and up to `MAX_CERTIFIED_DELAY_SAMPLES` of computation
//! delay. [`Fault::within_c4_model_margin`] says which faults stay inside that model:
//! none, a certified delay, and a design error within the tolerance. Jitter, lost
//! updates, noise, a coarse encoder and saturation are outside it.

use crate::cache::ControllerCache;
use crate::metrics::Verdict;
use crate::study::{controller_error, controller_spec, invalid, run_monitored, wall_stiffness_in_range, StudyError};
use crate::ValidScenario;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;
use haptic_iss_core::{AnyEnvironment, HuntCrossley, LinearWall, SCHEMA_VERSION};
use rayon::prelude::*;
use serde::Serialize;

/// One injected fault.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "fault", rename_all = "snake_case")]
pub enum Fault {
    /// The scenario as it is.
    None,
    /// Sampling jitter, ± fraction of T.
    Jitter { fraction: f64 },
    /// Lost force updates (the last force is held).
    Missed { probability: f64 },
    /// Computation delay.
    Delay { samples: usize },
    /// Gaussian position noise.
    Noise { sigma_m: f64 },
    /// Encoder quantisation.
    Quantisation { resolution_m: f64 },
    /// Amplifier saturation.
    Saturation { limit_n: f64 },
    /// Controller designed for `m_d × scale`.
    DesignMass { scale: f64 },
    /// Controller designed for `b_d × scale`.
    DesignDamping { scale: f64 },
}

impl Fault {
    /// Short label for tables and plots.
    pub fn label(&self) -> String {
        match *self {
            Fault::None => "none".into(),
            Fault::Jitter { fraction } => format!("jitter ±{}%", fmt_pct(fraction)),
            Fault::Missed { probability } => format!("missed {}%", fmt_pct(probability)),
            Fault::Delay { samples } => format!("delay {samples}T"),
            // Short form: a label of 1e-300 µm is otherwise 300 digits.
            Fault::Noise { sigma_m } => format!("noise {} µm", ShortFloat(sigma_m * 1e6)),
            Fault::Quantisation { resolution_m } => format!("encoder {} mm", ShortFloat(resolution_m * 1e3)),
            Fault::Saturation { limit_n } => format!("saturation {} N", ShortFloat(limit_n)),
            Fault::DesignMass { scale } => format!("m_d {}%", signed_pct(scale - 1.0)),
            Fault::DesignDamping { scale } => format!("b_d {}%", signed_pct(scale - 1.0)),
        }
    }

    /// A few letters, for plot axes.
    pub fn short(&self) -> &'static str {
        match *self {
            Fault::None => "none",
            Fault::Jitter { .. } => "jitter",
            Fault::Missed { .. } => "missed",
            Fault::Delay { .. } => "delay",
            Fault::Noise { .. } => "noise",
            Fault::Quantisation { .. } => "encoder",
            Fault::Saturation { .. } => "sat",
            Fault::DesignMass { scale } if scale >= 1.0 => "m+",
            Fault::DesignMass { .. } => "m-",
            Fault::DesignDamping { scale } if scale >= 1.0 => "b+",
            Fault::DesignDamping { .. } => "b-",
        }
    }

    /// Whether this fault stays inside the model of C4's sampled-loop certificate when
    /// the ladder covers a relative error `model_tolerance` of `m_d` and `b_d`: the true
    /// device differs from the design one by `1/scale − 1` (inside the box of devices
    /// the ladder is built for, whose nominal device and corners the proof covers and
    /// whose inside it samples: docs/CERTIFICATE.md), a delay is certified up to
    /// `MAX_CERTIFIED_DELAY_SAMPLES` (the controllers are designed for it); jitter, lost
    /// updates, noise, quantisation and saturation are not modelled.
    pub fn within_c4_model_margin(&self, model_tolerance: f64) -> bool {
        let covered = |scale: f64| (1.0 / scale - 1.0).abs() <= model_tolerance;
        match *self {
            Fault::None => true,
            Fault::Delay { samples } => samples <= MAX_CERTIFIED_DELAY_SAMPLES,
            Fault::DesignMass { scale } | Fault::DesignDamping { scale } => covered(scale),
            Fault::Jitter { .. }
            | Fault::Missed { .. }
            | Fault::Noise { .. }
            | Fault::Quantisation { .. }
            | Fault::Saturation { .. } => false,
        }
    }

    /// The scenario with this fault switched on.
    pub fn apply(&self, base: &ValidScenario) -> ValidScenario {
        let mut s = base.clone();
        let lc = &mut s.setup.loop_config;
        match *self {
            Fault::None => {}
            Fault::Jitter { fraction } => lc.jitter_fraction = fraction,
            Fault::Missed { probability } => lc.missed_sample_probability = probability,
            Fault::Delay { samples } => lc.compute_delay_samples = samples,
            Fault::Noise { sigma_m } => lc.position_noise_m = sigma_m,
            Fault::Quantisation { resolution_m } => lc.encoder_resolution_m = resolution_m,
            Fault::Saturation { limit_n } => lc.force_limit_n = lc.force_limit_n.min(limit_n),
            Fault::DesignMass { scale } => s.controller.design_mass_scale = scale,
            Fault::DesignDamping { scale } => s.controller.design_damping_scale = scale,
        }
        s
    }
}

fn signed_pct(fraction: f64) -> String {
    let p = fmt_pct(fraction);
    if fraction >= 0.0 {
        format!("+{p}")
    } else {
        p
    }
}

fn fmt_pct(fraction: f64) -> String {
    let p = fraction * 100.0;
    if (p - p.round()).abs() < 1e-9 {
        format!("{}", ShortFloat(p.round()))
    } else {
        format!("{}", ShortFloat(p))
    }
}

/// The size of each fault of the default matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultSizes {
    /// Sampling jitter, fraction of T, in [0, 1).
    pub jitter_fraction: f64,
    /// Probability that a force update is lost, in [0, 1).
    pub missed_probability: f64,
    /// Computation delay, samples (1 to `run::MAX_DELAY_SAMPLES`).
    pub delay_samples: usize,
    /// Position noise σ, m (> 0).
    pub noise_m: f64,
    /// Coarse encoder resolution, m (> 0).
    pub encoder_resolution_m: f64,
    /// Force saturation, N (> 0).
    pub force_limit_n: f64,
    /// Relative error of the design `m_d` and `b_d`, in (0, 1): ±e each.
    pub model_error: f64,
}

impl Default for FaultSizes {
    /// ±10 % jitter, 5 % lost updates, 1 sample of delay, 5 µm noise, a 0.1 mm encoder,
    /// 8 N saturation, ±30 % design error.
    fn default() -> Self {
        Self {
            jitter_fraction: 0.1,
            missed_probability: 0.05,
            delay_samples: 1,
            noise_m: 5e-6,
            encoder_resolution_m: 1e-4,
            force_limit_n: 8.0,
            model_error: 0.3,
        }
    }
}

impl FaultSizes {
    /// The single-fault list, [`Fault::None`] first; an input error names the first
    /// invalid size by its field name.
    pub fn faults(&self) -> Result<Vec<Fault>, StudyError> {
        let fraction = |field: &str, v: f64, what: &str| {
            if v.is_finite() && (0.0..1.0).contains(&v) {
                Ok(v)
            } else {
                Err(invalid(field, v, &format!("{what} in [0, 1)")))
            }
        };
        let positive = |field: &str, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(invalid(field, v, &format!("a finite value > 0 {unit}")))
            }
        };
        let jitter = fraction("jitter_fraction", self.jitter_fraction, "a fraction of T")?;
        let missed = fraction("missed_probability", self.missed_probability, "a probability")?;
        let max_delay = crate::run::MAX_DELAY_SAMPLES;
        if !(1..=max_delay).contains(&self.delay_samples) {
            return Err(invalid(
                "delay_samples",
                self.delay_samples,
                &format!("1 to {max_delay} samples"),
            ));
        }
        let noise = positive("noise_m", self.noise_m, "m")?;
        if noise > crate::run::MAX_POSITION_NOISE_M {
            return Err(invalid(
                "noise_m",
                noise,
                &format!("at most {} m", crate::run::MAX_POSITION_NOISE_M),
            ));
        }
        let encoder = positive("encoder_resolution_m", self.encoder_resolution_m, "m")?;
        if encoder > crate::run::MAX_ENCODER_RESOLUTION_M {
            return Err(invalid(
                "encoder_resolution_m",
                encoder,
                &format!("at most {} m", crate::run::MAX_ENCODER_RESOLUTION_M),
            ));
        }
        let limit = positive("force_limit_n", self.force_limit_n, "N")?;
        let e = self.model_error;
        if !(e.is_finite() && e > 0.0 && e < 1.0) {
            return Err(invalid("model_error", e, "a relative error 0 < e < 1"));
        }
        Ok(vec![
            Fault::None,
            Fault::Jitter { fraction: jitter },
            Fault::Missed { probability: missed },
            Fault::Delay {
                samples: self.delay_samples,
            },
            Fault::Noise { sigma_m: noise },
            Fault::Quantisation { resolution_m: encoder },
            Fault::Saturation { limit_n: limit },
            Fault::DesignMass { scale: 1.0 + e },
            Fault::DesignMass { scale: 1.0 - e },
            Fault::DesignDamping { scale: 1.0 + e },
            Fault::DesignDamping { scale: 1.0 - e },
        ])
    }
}

/// The stiffness `k_e` of a wall (N/m^n for Hunt–Crossley, N/m for a linear wall).
pub fn wall_stiffness(env: &AnyEnvironment) -> f64 {
    match env {
        AnyEnvironment::HuntCrossley(h) => h.parameters().0,
        AnyEnvironment::Linear(w) => w.stiffness_n_per_m(),
    }
}

/// The same wall with stiffness `k_e`.
pub fn with_wall_stiffness(env: &AnyEnvironment, stiffness: f64) -> Result<AnyEnvironment, StudyError> {
    let bad = |e: haptic_iss_core::ParamError| invalid("stiffness", stiffness, e.expected);
    Ok(match env {
        AnyEnvironment::HuntCrossley(h) => {
            let (_, b, n) = h.parameters();
            AnyEnvironment::HuntCrossley(HuntCrossley::new(stiffness, b, n).map_err(bad)?)
        }
        AnyEnvironment::Linear(w) => {
            AnyEnvironment::Linear(LinearWall::new(stiffness, w.damping_ns_per_m()).map_err(bad)?)
        }
    })
}

/// What the matrix runs.
#[derive(Debug, Clone)]
pub struct FaultMatrixRequest {
    /// The base scenario.
    pub scenario: ValidScenario,
    /// Controllers to run.
    pub controllers: Vec<ControllerKind>,
    /// Environment stiffnesses (the scenario wall's `k_e`).
    pub stiffnesses: Vec<f64>,
    /// Faults, the first being [`Fault::None`] (the reference of the ratios).
    pub faults: Vec<Fault>,
    /// `LadderOptions::model_tolerance` of C4 and `c4-foh` (the relative error of `m_d`
    /// and `b_d` their ladder covers; 0 = the device they are designed for; default the
    /// ladder's default, 5 %).
    pub c4_model_tolerance: f64,
    /// Monitor every ISS controller's runs against the sampled-loop certificate; by
    /// default only C4's, whose guarantee it is (the monitor solves a Lyapunov equation
    /// for every new rendered stiffness, which C1–C3 produce every sample).
    pub monitor_every_iss: bool,
}

impl FaultMatrixRequest {
    /// The default matrix on `scenario`: every controller, the faults of `sizes`, and
    /// `k_e` = 0.4, 1 and 4 × the scenario's.
    pub fn new(scenario: ValidScenario, sizes: &FaultSizes) -> Result<Self, StudyError> {
        let k = wall_stiffness(&scenario.setup.environment);
        Ok(Self {
            scenario,
            controllers: ControllerKind::ALL.to_vec(),
            stiffnesses: vec![0.4 * k, k, 4.0 * k],
            faults: sizes.faults()?,
            c4_model_tolerance: haptic_iss_core::sampled::LadderOptions::default().model_tolerance,
            monitor_every_iss: false,
        })
    }

    /// The default matrix on the paper scenario (`k_e` = 2000, 5000 and 20000 N/m^1.5).
    pub fn paper() -> Result<Self, StudyError> {
        let scenario = ValidScenario::builtin("paper").map_err(|e| StudyError::Failed(e.0))?;
        Self::new(scenario, &FaultSizes::default())
    }
}

/// One run of the matrix.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRow {
    /// Controller name.
    pub controller: String,
    /// Fault label (as in [`FaultMatrixReport::faults`]).
    pub fault: String,
    /// The fault and its size.
    pub fault_spec: Fault,
    /// The wall's `k_e` (N/m^n for Hunt–Crossley, N/m for a linear wall).
    pub env_stiffness: f64,
    /// The simulator's verdict.
    pub verdict: Verdict,
    /// Not diverged and every force finite.
    pub bounded: bool,
    /// RMSE of `F_r − F_e` in contact, N.
    pub force_rmse_n: f64,
    /// Max |F_r − F_e| in contact, N.
    pub force_max_error_n: f64,
    /// `∫F_r ẋ dt`, J.
    pub stored_energy_j: f64,
    /// Largest |F_r| applied, N.
    pub max_applied_force_n: f64,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// RMSE over the RMSE of the same controller and stiffness without fault (`None`
    /// when that run is absent or had no error).
    pub rmse_ratio: Option<f64>,
    /// Max error over the fault-free max error (`None` as above).
    pub max_error_ratio: Option<f64>,
    /// Force updates lost.
    pub missed_samples: u64,
    /// Samples the amplifier saturated.
    pub saturated_samples: u64,
    /// The fault stays inside the model of C4's certificate ([`Fault::within_c4_model_margin`]).
    pub within_c4_model_margin: bool,
    /// Contact samples checked by the certificate's monitor (`None`: no ISS certificate).
    pub certificate_checked_samples: Option<u64>,
    /// Samples that broke the sampled-loop certificate of the true loop (`None` as above).
    pub certificate_violations: Option<u64>,
}

/// The whole matrix (`faults.json`, `haptic-iss faults --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultMatrixReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Sampling period, s.
    pub period_s: f64,
    /// Simulated time per run, s.
    pub duration_s: f64,
    /// Seed of every run.
    pub seed: u64,
    /// C4's `model_tolerance` in these runs.
    pub c4_model_tolerance: f64,
    /// Controller names.
    pub controllers: Vec<String>,
    /// Fault labels.
    pub faults: Vec<String>,
    /// Short names of the faults (plot axes), in the order of `faults`.
    pub fault_codes: Vec<String>,
    /// Labels of the faults outside C4's model margin, in the order of `faults`.
    pub faults_outside_c4_model_margin: Vec<String>,
    /// Wall stiffnesses `k_e`.
    pub stiffnesses: Vec<f64>,
    /// Every run.
    pub rows: Vec<FaultRow>,
    /// Runs that were not stable, as "controller / fault / k_e = …".
    pub not_stable: Vec<String>,
    /// Runs that were not bounded.
    pub not_bounded: Vec<String>,
    /// Runs with certificate violations, as "controller / fault / k_e = …: n".
    pub certificate_violated: Vec<String>,
}

impl FaultMatrixReport {
    /// The row of one run.
    pub fn row(&self, controller: &str, fault: &str, stiffness: f64) -> Option<&FaultRow> {
        self.rows
            .iter()
            .find(|r| r.controller == controller && r.fault == fault && r.env_stiffness == stiffness)
    }
}

/// Runs the matrix (in parallel, rayon).
pub fn run_fault_matrix(request: &FaultMatrixRequest) -> Result<FaultMatrixReport, StudyError> {
    let base = &request.scenario;
    let tolerance = request.c4_model_tolerance;
    if !(0.0..0.5).contains(&tolerance) {
        return Err(invalid("c4_model_tolerance", tolerance, "a relative error in [0, 0.5)"));
    }
    let mut jobs = Vec::new();
    // Each controller configuration is built once (most faults leave the design alone).
    let mut cache = ControllerCache::new();
    for &k in &request.stiffnesses {
        wall_stiffness_in_range("stiffness", k)?;
        let mut sk = base.clone();
        sk.setup.environment = with_wall_stiffness(&base.setup.environment, k)?;
        for &kind in &request.controllers {
            for fault in &request.faults {
                let s = fault.apply(&sk);
                let what = |e: &dyn std::fmt::Display| format!("{} with {}: {e}", kind.as_str(), fault.label());
                let mut spec = controller_spec(&s, kind).map_err(|e| StudyError::Input(what(&e)))?;
                if kind.sampled_loop_certified() {
                    spec.ladder.model_tolerance = tolerance;
                }
                let controller = cache
                    .index(&spec)
                    .map_err(|e| controller_error(&e, &format!("{} with {}", kind.as_str(), fault.label())))?;
                jobs.push((kind, *fault, k, s, spec, controller));
            }
        }
    }
    let outcomes: Vec<_> = jobs
        .into_par_iter()
        .map(|(kind, fault, k, s, spec, c)| {
            let c = cache.get(c).expect("an index the cache gave");
            let (out, certificate) = run_monitored(&s, kind, &spec, c, false, request.monitor_every_iss);
            (kind, fault, k, out.metrics, certificate)
        })
        .collect();
    let mut rows = Vec::with_capacity(outcomes.len());
    for (kind, fault, k, m, certificate) in &outcomes {
        let clean = outcomes
            .iter()
            .find(|(k2, f2, s2, _, _)| k2 == kind && *f2 == Fault::None && s2 == k)
            .map(|o| &o.3);
        let ratio = |v: f64, base: Option<f64>| base.filter(|b| *b > 0.0).map(|b| v / b);
        let bounded = m.verdict != Verdict::Diverged
            && m.max_applied_force_n.is_finite()
            && m.force_rmse_n.is_finite()
            && m.max_penetration_m.is_finite();
        rows.push(FaultRow {
            controller: kind.as_str().into(),
            fault: fault.label(),
            fault_spec: *fault,
            env_stiffness: *k,
            verdict: m.verdict,
            bounded,
            force_rmse_n: m.force_rmse_n,
            force_max_error_n: m.force_max_error_n,
            stored_energy_j: m.stored_energy_j,
            max_applied_force_n: m.max_applied_force_n,
            max_penetration_m: m.max_penetration_m,
            rmse_ratio: ratio(m.force_rmse_n, clean.map(|c| c.force_rmse_n)),
            max_error_ratio: ratio(m.force_max_error_n, clean.map(|c| c.force_max_error_n)),
            missed_samples: m.missed_samples,
            saturated_samples: m.saturated_samples,
            within_c4_model_margin: fault.within_c4_model_margin(tolerance),
            certificate_checked_samples: certificate.map(|c| c.checked_samples),
            certificate_violations: certificate.map(|c| c.certificate_violations),
        });
    }
    let tag = |r: &FaultRow| format!("{} / {} / k_e = {}", r.controller, r.fault, ShortFloat(r.env_stiffness));
    let lc = &base.setup.loop_config;
    Ok(FaultMatrixReport {
        schema_version: SCHEMA_VERSION,
        scenario: base.name.clone(),
        period_s: lc.period_s,
        duration_s: lc.duration_s,
        seed: lc.seed,
        c4_model_tolerance: tolerance,
        controllers: request.controllers.iter().map(|k| k.as_str().to_string()).collect(),
        faults: request.faults.iter().map(Fault::label).collect(),
        fault_codes: request.faults.iter().map(|f| f.short().to_string()).collect(),
        faults_outside_c4_model_margin: request
            .faults
            .iter()
            .filter(|f| !f.within_c4_model_margin(tolerance))
            .map(Fault::label)
            .collect(),
        stiffnesses: request.stiffnesses.clone(),
        not_stable: rows.iter().filter(|r| r.verdict != Verdict::Stable).map(tag).collect(),
        not_bounded: rows.iter().filter(|r| !r.bounded).map(tag).collect(),
        certificate_violated: rows
            .iter()
            .filter_map(|r| {
                r.certificate_violations
                    .filter(|n| *n > 0)
                    .map(|n| format!("{}: {n}", tag(r)))
            })
            .collect(),
        rows,
    })
}

fn fmt_sig(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e4) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

impl FaultMatrixReport {
    /// The markdown tables (`faults.md`): one per stiffness, rows = fault, columns =
    /// controller, each cell `verdict, RMSE (×ratio)`; then the runs that were not
    /// stable, the faults outside C4's model margin and the certificate violations.
    pub fn markdown(&self) -> String {
        let r = self;
        let mut s = format!(
            "### Fault injection ({} scenario, T = {} s, {} s, seed {})\n\n",
            r.scenario, r.period_s, r.duration_s, r.seed
        );
        s += "Each run switches on one fault. Cell: verdict, force RMSE in N and its ratio to the fault-free run \
              of the same controller and wall; **bold** = not stable, ✗ = diverged (unbounded).\n\n";
        for &k in &r.stiffnesses {
            s += &format!("#### k_e = {}\n\n| fault |", ShortFloat(k));
            for c in &r.controllers {
                s += &format!(" {c} |");
            }
            s += "\n|---|";
            for _ in &r.controllers {
                s += "---|";
            }
            s += "\n";
            for f in &r.faults {
                s += &format!("| {f} |");
                for c in &r.controllers {
                    let cell = match r.row(c, f, k) {
                        Some(row) => {
                            let ratio = if f == "none" {
                                String::new()
                            } else {
                                format!(" (×{})", fmt_sig(row.rmse_ratio.unwrap_or(f64::NAN)))
                            };
                            let text = format!("{} {}{ratio}", row.verdict.as_str(), fmt_sig(row.force_rmse_n));
                            if !row.bounded {
                                format!("✗ **{text}**")
                            } else if row.verdict != Verdict::Stable {
                                format!("**{text}**")
                            } else {
                                text
                            }
                        }
                        None => "–".into(),
                    };
                    s += &format!(" {cell} |");
                }
                s += "\n";
            }
            s += "\n";
        }
        let n = r.rows.len();
        s += &format!(
            "{} of {n} runs stable, {} of {n} bounded.\n",
            n - r.not_stable.len(),
            n - r.not_bounded.len(),
        );
        if !r.not_stable.is_empty() {
            s += &format!("\nNot stable: {}.\n", r.not_stable.join("; "));
        }
        s += &format!(
            "\nOutside the model of C4's certificate (model tolerance {}): {}.\n",
            ShortFloat(r.c4_model_tolerance),
            if r.faults_outside_c4_model_margin.is_empty() {
                "none".to_string()
            } else {
                r.faults_outside_c4_model_margin.join(", ")
            }
        );
        if !r.certificate_violated.is_empty() {
            s += &format!("\nCertificate violations: {}.\n", r.certificate_violated.join("; "));
        }
        s
    }
}

impl FaultMatrixReport {
    /// The columns of [`Self::csv`].
    pub const CSV_HEADER: [&'static str; 18] = [
        "controller",
        "fault",
        "env_stiffness",
        "stable",
        "bounded",
        "force_rmse_n",
        "force_max_error_n",
        "stored_energy_j",
        "max_applied_force_n",
        "max_penetration_m",
        "rmse_ratio",
        "max_error_ratio",
        "missed_samples",
        "saturated_samples",
        "diverged",
        "within_c4_model_margin",
        "certificate_checked_samples",
        "certificate_violations",
    ];

    /// `faults.csv`: one row per run, controller and fault by name, flags as 0/1, an
    /// absent ratio as `nan`, an absent certificate count empty.
    pub fn csv(&self) -> String {
        use crate::study::{csv_count, csv_number as num};
        let flag = |b: bool| u8::from(b).to_string();
        let mut s = Self::CSV_HEADER.join(",") + "\n";
        for row in &self.rows {
            let fields = [
                row.controller.clone(),
                row.fault.clone(),
                num(row.env_stiffness),
                flag(row.verdict == Verdict::Stable),
                flag(row.bounded),
                num(row.force_rmse_n),
                num(row.force_max_error_n),
                num(row.stored_energy_j),
                num(row.max_applied_force_n),
                num(row.max_penetration_m),
                num(row.rmse_ratio.unwrap_or(f64::NAN)),
                num(row.max_error_ratio.unwrap_or(f64::NAN)),
                row.missed_samples.to_string(),
                row.saturated_samples.to_string(),
                flag(row.verdict == Verdict::Diverged),
                flag(row.within_c4_model_margin),
                csv_count(row.certificate_checked_samples),
                csv_count(row.certificate_violations),
            ];
            s += &fields.join(",");
            s += "\n";
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_of_the_default_faults_read_as_written_and_extreme_ones_stay_short() {
        let labels: Vec<String> = [
            Fault::Noise { sigma_m: 5e-6 },
            Fault::Quantisation { resolution_m: 1e-4 },
            Fault::Saturation { limit_n: 6.0 },
            Fault::Jitter { fraction: 0.1 },
            Fault::DesignMass { scale: 0.8 },
        ]
        .iter()
        .map(Fault::label)
        .collect();
        assert_eq!(
            labels,
            [
                "noise 5 µm",
                "encoder 0.1 mm",
                "saturation 6 N",
                "jitter ±10%",
                "m_d -20%"
            ]
        );
        // `{}` writes 1e-300 with 300 digits: tables, plots and messages read the short form.
        for (f, want) in [
            (Fault::Noise { sigma_m: 1e-300 }, "noise 1e-294 µm"),
            (Fault::Saturation { limit_n: 1e300 }, "saturation 1e300 N"),
            (Fault::Quantisation { resolution_m: 1e-300 }, "encoder 1e-297 mm"),
        ] {
            assert_eq!(f.label(), want);
        }
    }
}
