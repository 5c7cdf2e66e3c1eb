//! The stiffness budget of a device: the largest virtual-wall stiffness under every
//! published condition a haptics engineer already uses, beside the exact Z-width of
//! the sampled loop ([`crate::zwidth`]) and the ISS certificates of Kim & Lee (2022).
//!
//! # Criteria
//!
//! The wall renders `F = K·x + B·v̂` (`v̂` the loop's velocity estimate) on a device
//! `m_d ẍ + b_d ẋ + f_c sgn ẋ = −F`, sampled every `T`, with a computation delay of
//! `d` samples (`t_d = d·T`) and an encoder quantum `Δ`:
//!
//! | criterion | kind | condition | source |
//! |---|---|---|---|
//! | `colgate-schenkel` | passivity | `b_d > KT/2 + \|B\|` | Colgate & Schenkel 1997 |
//! | `gil-avello-rubio` | stability | `K < 2(b_d + B)/T` (no delay) | Gil, Avello, Rubio & Flórez 2004 |
//! | `hulin` | stability | `K < (b_d + B)/(T/2 + t_d)` | Hulin et al. (2014, linearised) |
//! | `abbott-okamura` | passivity | `K ≤ min(2b_d/T, 2f_c/Δ)` | Abbott & Okamura 2005 |
//! | `exact-zwidth` | stability | spectral radius of the sampled loop `< 1` | [`crate::zwidth`] |
//! | `iss-alpha` | certificate | `α` of eq 25 (conditions I–IV) | Kim & Lee 2022, eq 25/28 |
//! | `weighted-envelope` | certificate | `sup_λ` of the weighted static limit, `b_d/\|H'(0)\|` (approached as λ → 0, not reached: no operating point) | docs/CERTIFICATE.md |
//! | `weighted-c3` | certificate | the weighted static limit at C3's `λ = (1 − ρ)b_d/m_d`, `ρ = 0.95` | docs/CERTIFICATE.md |
//!
//! The published conditions are evaluated exactly as published: Colgate & Schenkel,
//! Gil et al. and Abbott & Okamura have no delay term, Abbott & Okamura no wall
//! damping, and none of them a velocity filter or a compensator. The ISS
//! certificates use the loop's `H'(0)`: the hold `−T/2` (eq 4) or C2's compensator,
//! minus `d·T` for the delay (`e^{−sdT} = 1 − sdT + …`); they do not model the wall
//! damping. docs/ANALYSIS.md says where each is exact, conservative or optimistic.
//!
//! # Recommended cap
//!
//! C4's certified ladder top where the sampled-loop certificate applies; else the
//! largest *certified* stiffness that the exact Z-width confirms (a certificate above
//! the exact boundary is not one for this loop), with its margin to the exact boundary,
//! `k_zwidth/k_cap − 1`. The envelope's supremum is never recommended: at
//! `b_d/|H'(0)|` the weight is 0 and nothing is certified.

use crate::error::AnalysisError;
use crate::zwidth::{max_stable_stiffness_for_wall_n_per_m, VelocityEstimate, Wall, ZwidthLoop};
use haptic_iss_core::controllers::c3_lambda_per_s;
use haptic_iss_core::sampled::{LadderOptions, SampledLoop, StiffnessLadder, MAX_CERTIFIED_DELAY_SAMPLES};
use haptic_iss_core::weighted::{WeightedCertificate, WeightedEnvelope};
use haptic_iss_core::{Compensator, DeviceParams, IssModel, SamplingPeriod};
use serde::Serialize;

/// What a criterion guarantees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CriterionKind {
    /// Passivity of the rendered wall (sufficient for stability with any passive operator).
    Passivity,
    /// Asymptotic stability of the linear sampled loop (necessary and, for the exact one, sufficient).
    Stability,
    /// A sufficient ISS certificate (Kim & Lee's α or the weighted envelope).
    Certificate,
}

/// One criterion of the budget.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// Short name (`colgate-schenkel`, `gil-avello-rubio`, `hulin`, `abbott-okamura`,
    /// `exact-zwidth`, `iss-alpha`, `weighted-envelope`).
    pub criterion: &'static str,
    /// Passivity, stability or certificate.
    pub kind: CriterionKind,
    /// Largest stiffness the criterion allows, N/m (0: none); `None`: no limit (or, for
    /// `exact-zwidth`, stable up to [`crate::zwidth::STIFFNESS_SEARCH_CAP_N_PER_M`]).
    pub max_stiffness_n_per_m: Option<f64>,
    /// The condition, as published.
    pub condition: &'static str,
    /// Where it comes from.
    pub source: &'static str,
    /// What the condition leaves out of this loop (delay, wall damping, filter, compensator, friction).
    pub ignores: Vec<&'static str>,
}

/// The recommended stiffness cap.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recommendation {
    /// The certificate it comes from (`None`: no certificate is confirmed by the exact Z-width).
    pub criterion: Option<&'static str>,
    /// The cap, N/m.
    pub max_stiffness_n_per_m: Option<f64>,
    /// `k_zwidth/k_cap − 1`: how far the exact stability boundary lies above the cap (`None`
    /// without a cap, or when the exact loop is stable up to the search cap).
    pub margin_to_exact_zwidth: Option<f64>,
}

/// What the budget is computed for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BudgetInput {
    /// The device (`m_d`, `b_d`, `f_c`).
    pub device: DeviceParams,
    /// The sampling period `T`.
    pub period: SamplingPeriod,
    /// Computation delay between sampling and force output, samples.
    pub delay_samples: usize,
    /// C2's compensator `C(z)` in the force path, or none.
    pub compensator: Option<Compensator>,
    /// The wall damper `B` and the velocity estimate it acts on.
    pub wall: Wall,
    /// Encoder quantum `Δ`, m (0: no quantization).
    pub encoder_quantum_m: f64,
}

impl BudgetInput {
    /// The paper's loop: Omega.7, 2 ms, no delay, no compensator, no wall damping, no quantum.
    pub fn paper() -> Self {
        Self {
            device: DeviceParams::OMEGA7,
            period: SamplingPeriod::PAPER,
            delay_samples: 0,
            compensator: None,
            wall: Wall::default(),
            encoder_quantum_m: 0.0,
        }
    }
}

/// The stiffness budget.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Budget {
    /// [`crate::json::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The compensator's name: `none`, `foh`, `foh-rounded`, or `custom` for other coefficients.
    pub compensator: &'static str,
    /// Device mass `m_d`, kg.
    pub mass_kg: f64,
    /// Device damping `b_d`, N·s/m.
    pub damping_ns_per_m: f64,
    /// Device Coulomb friction `f_c`, N.
    pub coulomb_n: f64,
    /// Sampling period `T`, s.
    pub period_s: f64,
    /// Delay, samples.
    pub delay_samples: usize,
    /// C2's compensator sits in the force path (its `H'(0)` is in `hprime_s`).
    pub compensated: bool,
    /// Wall damping `B`, N·s/m.
    pub wall_damping_ns_per_m: f64,
    /// Low-pass cut-off of the wall's velocity estimate, Hz (`None`: backward difference).
    pub velocity_filter_hz: Option<f64>,
    /// Encoder quantum `Δ`, m.
    pub encoder_quantum_m: f64,
    /// `H'(0)` of hold, compensator and delay used by the certificates, s.
    pub hprime_s: f64,
    /// Every criterion, in the order of the module docs.
    pub criteria: Vec<Criterion>,
    /// The recommended cap.
    pub recommended: Recommendation,
}

impl Budget {
    /// The entry of one criterion.
    pub fn criterion(&self, name: &str) -> Option<&Criterion> {
        self.criteria.iter().find(|c| c.criterion == name)
    }
}

/// `H'(0)` of the loop: hold `−T/2` or hold + compensator, minus `d·T` for a delay of `d` samples.
pub fn loop_hprime_s(compensator: Option<&Compensator>, period: SamplingPeriod, delay_samples: usize) -> f64 {
    let t = period.seconds();
    let base = compensator.map_or(-0.5 * t, |c| c.hprime_s(t));
    base - delay_samples as f64 * t
}

/// Largest allowed delay of [`stiffness_budget`], samples.
pub const MAX_BUDGET_DELAY_SAMPLES: usize = 50;

/// The stiffness budget of `input` (module docs).
pub fn stiffness_budget(input: &BudgetInput) -> Result<Budget, AnalysisError> {
    let dev = input.device;
    let t = input.period.seconds();
    let bd = dev.damping_ns_per_m();
    let fc = dev.coulomb_n();
    let wall_b = input.wall.damping_ns_per_m;
    if !wall_b.is_finite() {
        return Err(AnalysisError::InvalidValue {
            name: "wall_damping_ns_per_m",
            value: wall_b,
            expected: "a finite number",
        });
    }
    // As C4's encoder and a scenario's: at most 1 m (1e300 made Abbott–Okamura's 0 N/m).
    let quantum = input.encoder_quantum_m;
    if !(0.0..=1.0).contains(&quantum) {
        return Err(AnalysisError::InvalidValue {
            name: "encoder_quantum_m",
            value: quantum,
            expected: "a quantum from 0 to 1 m (0: none)",
        });
    }
    if input.delay_samples > MAX_BUDGET_DELAY_SAMPLES {
        return Err(AnalysisError::InvalidValue {
            name: "delay_samples",
            value: input.delay_samples as f64,
            expected: "at most 50 samples",
        });
    }
    let d = input.delay_samples;
    let t_d = d as f64 * t;
    let filtered = matches!(input.wall.velocity, VelocityEstimate::LowPass { .. });
    let mut common: Vec<&'static str> = Vec::new();
    if filtered {
        common.push("velocity filter");
    }
    if input.compensator.is_some() {
        common.push("compensator");
    }
    let with = |mut v: Vec<&'static str>, extra: &[&'static str]| {
        v.extend_from_slice(extra);
        v
    };
    let delay_ignored: &[&'static str] = if d > 0 { &["delay"] } else { &[] };
    let b_ignored: &[&'static str] = if wall_b != 0.0 { &["wall damping"] } else { &[] };
    let clamp = |k: f64| k.max(0.0);
    let mut criteria = vec![
        Criterion {
            criterion: "colgate-schenkel",
            kind: CriterionKind::Passivity,
            max_stiffness_n_per_m: Some(clamp(2.0 * (bd - wall_b.abs()) / t)),
            condition: "b > KT/2 + |B|",
            source: "Colgate & Schenkel 1997, J. Robotic Systems 14(1)",
            ignores: with(with(common.clone(), delay_ignored), &["Coulomb friction"]),
        },
        Criterion {
            criterion: "gil-avello-rubio",
            kind: CriterionKind::Stability,
            max_stiffness_n_per_m: Some(clamp(2.0 * (bd + wall_b) / t)),
            condition: "K < 2(b + B)/T",
            source: "Gil, Avello, Rubio & Florez 2004 (Routh-Hurwitz stability of a 1-DOF haptic interface, IEEE T-CST 12(4))",
            ignores: with(with(common.clone(), delay_ignored), &["Coulomb friction"]),
        },
        Criterion {
            criterion: "hulin",
            kind: CriterionKind::Stability,
            max_stiffness_n_per_m: Some(clamp((bd + wall_b) / (0.5 * t + t_d))),
            condition: "K < (b + B)/(T/2 + t_d)",
            source: "Hulin, Albu-Schaeffer & Hirzinger 2014, IEEE T-CST (linearised boundary with delay)",
            ignores: with(common.clone(), &["Coulomb friction"]),
        },
        Criterion {
            criterion: "abbott-okamura",
            kind: CriterionKind::Passivity,
            max_stiffness_n_per_m: Some({
                let viscous = 2.0 * bd / t;
                if quantum > 0.0 {
                    viscous.min(2.0 * fc / quantum)
                } else {
                    viscous
                }
            }),
            condition: "K <= min(2b/T, 2f_c/Δ)",
            source: "Abbott & Okamura 2005, IEEE Trans. Robotics 21(5)",
            ignores: with(with(common.clone(), delay_ignored), b_ignored),
        },
    ];
    let loop_kind = match input.compensator {
        Some(c) => ZwidthLoop::Compensated(c),
        None => ZwidthLoop::PassThrough,
    };
    let exact = max_stable_stiffness_for_wall_n_per_m(&dev, input.period, &loop_kind, &input.wall, d)?;
    criteria.push(Criterion {
        criterion: "exact-zwidth",
        kind: CriterionKind::Stability,
        max_stiffness_n_per_m: exact,
        condition: "spectral radius of the sampled loop < 1",
        source: "Colgate & Brown 1994 (Z-width); docs/ANALYSIS.md",
        ignores: vec!["Coulomb friction", "quantization"],
    });
    let hprime_s = loop_hprime_s(input.compensator.as_ref(), input.period, d);
    let model = IssModel::new(dev, input.period, hprime_s)?;
    let cert_ignores = with(vec!["Coulomb friction", "quantization"], b_ignored);
    // The ISS certificates cover at most MAX_CERTIFIED_DELAY_SAMPLES, as everywhere else.
    if d <= MAX_CERTIFIED_DELAY_SAMPLES {
        criteria.push(Criterion {
            criterion: "iss-alpha",
            kind: CriterionKind::Certificate,
            // No stiffness certified: the criterion allows 0 N/m (`None` is "no limit" here).
            max_stiffness_n_per_m: match model.alpha_n_per_m() {
                None => Some(0.0),
                Some(a) => Some(a).filter(|a| a.is_finite()),
            },
            condition: "alpha: largest constant k of conditions I-IV",
            source: "Kim & Lee 2022, eqs 25 and 28",
            ignores: with(cert_ignores.clone(), if filtered { &["velocity filter"] } else { &[] }),
        });
        let envelope = WeightedEnvelope::for_model(model);
        criteria.push(Criterion {
            criterion: "weighted-envelope",
            kind: CriterionKind::Certificate,
            max_stiffness_n_per_m: envelope.static_limit_sup(),
            condition: "sup over lambda of the static limit, b/|H'(0)| (not reached: no operating point)",
            source: "docs/CERTIFICATE.md",
            ignores: with(cert_ignores.clone(), if filtered { &["velocity filter"] } else { &[] }),
        });
        let c3 = WeightedCertificate::for_model(model, c3_lambda_per_s(dev))?;
        criteria.push(Criterion {
            criterion: "weighted-c3",
            kind: CriterionKind::Certificate,
            // Nothing certified at this weight: 0 N/m, as for alpha.
            max_stiffness_n_per_m: if c3.static_interval().is_empty() {
                Some(0.0)
            } else {
                c3.static_limit()
            },
            condition: "weighted static limit at C3's lambda = 0.05 b_d/m_d",
            source: "docs/CERTIFICATE.md",
            ignores: with(cert_ignores, if filtered { &["velocity filter"] } else { &[] }),
        });
    }
    // The sampled-loop certificate models F = k·x without wall damping or filter.
    if wall_b == 0.0 && !filtered && d <= MAX_CERTIFIED_DELAY_SAMPLES {
        let lp = SampledLoop::new(dev, input.period, input.compensator, d)?;
        criteria.push(Criterion {
            criterion: "sampled-loop",
            kind: CriterionKind::Certificate,
            max_stiffness_n_per_m: lp.static_limit_n_per_m(),
            condition: "discrete Lyapunov equation of the sampled loop solvable (frozen k)",
            source: "docs/CERTIFICATE.md, section 10",
            ignores: vec!["Coulomb friction", "quantization"],
        });
        let ladder = StiffnessLadder::build(dev, input.period, input.compensator, d, LadderOptions::default())?;
        criteria.push(Criterion {
            criterion: "sampled-loop-c4-cap",
            kind: CriterionKind::Certificate,
            max_stiffness_n_per_m: Some(ladder.cap_n_per_m()),
            condition: "top of C4's certified ladder: 5 % inside the static limit of the weakest device within +-5 % of m_d and b_d (varying k)",
            source: "docs/CERTIFICATE.md, section 10",
            ignores: vec!["Coulomb friction", "quantization"],
        });
    }
    let recommended = recommend(&criteria, exact);
    let compensator = haptic_iss_core::registry::CompensatorKind::ALL
        .iter()
        .find(|k| k.compensator() == input.compensator)
        .map_or("custom", |k| k.as_str());
    Ok(Budget {
        schema_version: crate::json::SCHEMA_VERSION,
        compensator,
        mass_kg: dev.mass_kg(),
        damping_ns_per_m: bd,
        coulomb_n: fc,
        period_s: t,
        delay_samples: d,
        compensated: input.compensator.is_some(),
        wall_damping_ns_per_m: wall_b,
        velocity_filter_hz: match input.wall.velocity {
            VelocityEstimate::LowPass { cutoff_hz } => Some(cutoff_hz),
            VelocityEstimate::BackwardDifference => None,
        },
        encoder_quantum_m: quantum,
        hprime_s,
        criteria,
        recommended,
    })
}

/// The recommended cap: C4's certified ladder top when the sampled-loop certificate
/// applies (it covers a varying rendered stiffness, with its 5 % margin), else the
/// largest certificate the exact Z-width confirms (module docs). The frozen-stiffness
/// `sampled-loop` limit is the Z-width itself, no operating point.
fn recommend(criteria: &[Criterion], exact: Option<f64>) -> Recommendation {
    if let Some(k) = criteria
        .iter()
        .find(|c| c.criterion == "sampled-loop-c4-cap")
        .and_then(|c| c.max_stiffness_n_per_m)
    {
        return Recommendation {
            criterion: Some("sampled-loop-c4-cap"),
            max_stiffness_n_per_m: Some(k),
            margin_to_exact_zwidth: exact.map(|z| z / k - 1.0),
        };
    }
    let confirmed = |k: f64| exact.is_none_or(|z| k <= z);
    let best = criteria
        .iter()
        // Neither a frozen-stiffness limit (the Z-width itself) nor a supremum that is
        // not reached is an operating point.
        .filter(|c| {
            c.kind == CriterionKind::Certificate && !matches!(c.criterion, "sampled-loop" | "weighted-envelope")
        })
        .filter_map(|c| c.max_stiffness_n_per_m.map(|k| (c.criterion, k)))
        .filter(|&(_, k)| k > 0.0 && confirmed(k))
        .fold(None::<(&'static str, f64)>, |acc, (n, k)| match acc {
            Some((_, best)) if best >= k => acc,
            _ => Some((n, k)),
        });
    match best {
        Some((name, k)) => Recommendation {
            criterion: Some(name),
            max_stiffness_n_per_m: Some(k),
            margin_to_exact_zwidth: exact.map(|z| z / k - 1.0),
        },
        None => Recommendation {
            criterion: None,
            max_stiffness_n_per_m: None,
            margin_to_exact_zwidth: None,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ISS certificates (and the sampled loop's) are in the budget up to 4 samples
    /// of delay, as everywhere else; the published conditions and the exact Z-width
    /// beyond.
    #[test]
    fn certificates_only_within_the_certified_delay() {
        let names = |d: usize| -> Vec<&'static str> {
            let b = stiffness_budget(&BudgetInput {
                delay_samples: d,
                ..BudgetInput::paper()
            })
            .unwrap();
            b.criteria.iter().map(|c| c.criterion).collect()
        };
        let four = names(MAX_CERTIFIED_DELAY_SAMPLES);
        for c in [
            "iss-alpha",
            "weighted-envelope",
            "sampled-loop",
            "exact-zwidth",
            "hulin",
        ] {
            assert!(four.contains(&c), "{c} at 4 samples: {four:?}");
        }
        let five = names(MAX_CERTIFIED_DELAY_SAMPLES + 1);
        for c in [
            "iss-alpha",
            "weighted-envelope",
            "weighted-c3",
            "sampled-loop",
            "sampled-loop-c4-cap",
        ] {
            assert!(!five.contains(&c), "{c} at 5 samples: {five:?}");
        }
        assert!(five.contains(&"exact-zwidth") && five.contains(&"hulin"), "{five:?}");
    }

    /// Where C4's ladder does not apply (a wall damping), the cap is a stiffness some
    /// weight certifies: C3's, `(b_d − m_dλ)/|H'(0)|` at `λ = 0.05·b_d/m_d`, i.e.
    /// `0.95·2b_d/T` = 702.05 N/m without delay and `0.95·b_d/(3T/2)` at one sample. The
    /// envelope's `b_d/|H'(0)|` (739 N/m, 246.33) was recommended, which no weight
    /// certifies (it is approached as λ → 0).
    #[test]
    fn the_recommended_cap_is_certified_by_a_weight_not_the_envelopes_supremum() {
        let (b, t) = (0.739, 0.002);
        for (d, want) in [(0, 0.95 * 2.0 * b / t), (1, 0.95 * b / (1.5 * t))] {
            for wall in [1e-6, 2.0] {
                let r = stiffness_budget(&BudgetInput {
                    delay_samples: d,
                    wall: Wall {
                        damping_ns_per_m: wall,
                        ..BudgetInput::paper().wall
                    },
                    ..BudgetInput::paper()
                })
                .unwrap()
                .recommended;
                assert_eq!(r.criterion, Some("weighted-c3"), "d = {d}, B = {wall}");
                let k = r.max_stiffness_n_per_m.unwrap();
                assert!(
                    (k / want - 1.0).abs() < 1e-12,
                    "d = {d}, B = {wall}: {k} against {want}"
                );
            }
        }
    }

    /// 1 kg with 0.5 N·s/m: condition II (eq 22, `b_d − m_d + H'(0)k > 0`) holds for no
    /// stiffness, so α allows 0 N/m; it once read as "no limit", the opposite answer.
    /// The exact FOH inverse of the Omega.7 (`H'(0) = 0`) has no α limit at all.
    #[test]
    fn alpha_allows_nothing_where_no_stiffness_is_certified() {
        let alpha = |input: BudgetInput| {
            let b = stiffness_budget(&input).unwrap();
            b.criterion("iss-alpha").unwrap().max_stiffness_n_per_m
        };
        let weak = DeviceParams::new(1.0, 0.5, 0.0).unwrap();
        assert_eq!(
            alpha(BudgetInput {
                device: weak,
                ..BudgetInput::paper()
            }),
            Some(0.0)
        );
        let foh = BudgetInput {
            compensator: Some(Compensator::exact_foh_inverse()),
            ..BudgetInput::paper()
        };
        assert_eq!(alpha(foh), None);
        let paper = alpha(BudgetInput::paper()).unwrap();
        assert!((paper - 452.8).abs() < 0.005 * 452.8, "{paper}");
    }
}
