//! `zwidth`: the exact Z-width of the loop a registered controller renders a wall
//! through, beside the ISS limits of the same loop (with its delay), as one typed
//! request and one serde record (docs/SCHEMAS.md, `zwidth`).
//!
//! A controller's loop at a frozen stiffness: pass-through for `passthrough`, `c1`, `c3`,
//! `c4` (the spring `k·x`), the coupling for `vc`, `C(z)` in the force path for `c2`,
//! `c3-foh`, `c4-foh` (eq 32). The force-bounding and passivity controllers are not
//! linear loops and have no Z-width here.

use crate::error::{input, shown, AnalysisError};
use crate::json::SCHEMA_VERSION;
use crate::limits::{optional_limit, DeviceRecord};
use crate::zwidth::{max_stable_stiffness_for_wall_n_per_m, STIFFNESS_SEARCH_CAP_N_PER_M};
use crate::{VelocityEstimate, Wall, ZwidthLoop};
use haptic_iss_core::controllers::{checked_coupling_stiffness, ControllerKind, VirtualCouplingConfig};
use haptic_iss_core::registry::{CompensatorKind, ControllerOption};
use haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;
use haptic_iss_core::{Compensator, DeviceParams, IssModel, SamplingPeriod};
use serde::Serialize;

pub use crate::zwidth::MAX_DELAY_SAMPLES;

/// What `zwidth` computes.
#[derive(Debug, Clone, PartialEq)]
pub struct ZwidthRequest {
    /// The device.
    pub device: DeviceParams,
    /// The sampling period.
    pub period: SamplingPeriod,
    /// The controller whose loop renders the wall.
    pub controller: ControllerKind,
    /// Its compensator; `None`: `foh` for a compensated controller, none otherwise.
    pub compensator: Option<CompensatorKind>,
    /// `k_vc` of `vc`, N/m; `None`: 0.995·2(b_d − b_vc)/T, as the core's coupling.
    pub vc_stiffness_n_per_m: Option<f64>,
    /// `b_vc` of `vc`, N·s/m; `None`: 0.
    pub vc_damping_ns_per_m: Option<f64>,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// The wall's damper.
    pub wall: Wall,
}

impl Default for ZwidthRequest {
    /// Pass-through on a pure spring, the Omega.7 at 2 ms, no delay.
    fn default() -> Self {
        Self {
            device: DeviceParams::OMEGA7,
            period: SamplingPeriod::PAPER,
            controller: ControllerKind::PassThrough,
            compensator: None,
            vc_stiffness_n_per_m: None,
            vc_damping_ns_per_m: None,
            delay_samples: 0,
            wall: Wall::default(),
        }
    }
}

/// One line of the comparison table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonRow {
    /// Loop name (`passthrough`, `vc`, `c2-foh`, `c2-foh-rounded`).
    pub controller: String,
    /// Samples of delay.
    pub delay_samples: usize,
    /// Exact Z-width at the wall damping, N/m; `"unbounded"`: stable up to the search cap.
    #[serde(with = "crate::json::unbounded")]
    pub max_stiffness_n_per_m: f64,
    /// `H'(0)` of hold, compensator and delay, s.
    pub hprime_s: f64,
    /// α (eq 25) of the same loop, N/m (`"unbounded"`/`null` as in `limits`).
    #[serde(serialize_with = "optional_limit::serialize")]
    pub iss_alpha_n_per_m: Option<f64>,
    /// The condition-II limit (eq 22), N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub iss_condition2_limit_n_per_m: Option<f64>,
}

/// The record of `zwidth`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZwidthReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The controller's registered name.
    pub controller: &'static str,
    /// `none`, `foh` or `foh-rounded`.
    pub compensator: &'static str,
    /// The device.
    pub device: DeviceRecord,
    /// `T`, s.
    pub period_s: f64,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// Wall damping `B`, N·s/m.
    pub wall_damping_ns_per_m: f64,
    /// Low-pass cut-off on the wall's velocity estimate, Hz (`null`: backward difference).
    pub velocity_filter_hz: Option<f64>,
    /// `k_vc`, N/m (`null` unless `vc`).
    pub vc_stiffness_n_per_m: Option<f64>,
    /// `b_vc`, N·s/m (`null` unless `vc`).
    pub vc_damping_ns_per_m: Option<f64>,
    /// Exact Z-width, N/m; `"unbounded"`: stable up to `search_cap_n_per_m`.
    #[serde(with = "crate::json::unbounded")]
    pub max_stiffness_n_per_m: f64,
    /// The search cap, N/m.
    pub search_cap_n_per_m: f64,
    /// `H'(0)` of the loop, s.
    pub hprime_s: f64,
    /// α of the loop, N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub iss_alpha_n_per_m: Option<f64>,
    /// The condition-II limit of the loop, N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub iss_condition2_limit_n_per_m: Option<f64>,
    /// Colgate's `2b_d/T`, N/m.
    pub two_bd_over_t_n_per_m: f64,
    /// Every loop with 0 and 1 (and the requested) samples of delay.
    pub table: Vec<ComparisonRow>,
}

/// A request's loop, its compensator and `(k_vc, b_vc)` for `vc`.
pub type ResolvedLoop = (ZwidthLoop, CompensatorKind, Option<(f64, f64)>);

/// The loop of a request, its compensator's name and `(k_vc, b_vc)` for `vc`.
pub fn resolve_loop(req: &ZwidthRequest) -> Result<ResolvedLoop, AnalysisError> {
    let c = req.controller;
    let name = c.as_str();
    if req.delay_samples > MAX_DELAY_SAMPLES {
        return Err(input("delay_samples", req.delay_samples, "at most 50 samples"));
    }
    let compensated: Vec<&str> = ControllerKind::ALL
        .iter()
        .filter(|k| k.uses_compensator())
        .map(|k| k.as_str())
        .collect();
    if let Some(comp) = req.compensator {
        if !c.accepts(ControllerOption::Compensator) {
            return Err(input(
                "compensator",
                comp.as_str(),
                format!(
                    "no compensator with controller {name} (only {} take one)",
                    compensated.join(", ")
                ),
            ));
        }
        if comp == CompensatorKind::None {
            return Err(input(
                "compensator",
                "none",
                format!("foh or foh-rounded for controller {name}"),
            ));
        }
    }
    let vc = c.accepts(ControllerOption::VcStiffness);
    for (field, v) in [
        ("vc_stiffness_n_per_m", req.vc_stiffness_n_per_m),
        ("vc_damping_ns_per_m", req.vc_damping_ns_per_m),
    ] {
        if let (Some(v), false) = (v, vc) {
            return Err(input(
                field,
                shown(v),
                format!("no coupling with controller {name} (only vc has one)"),
            ));
        }
    }
    let comp = match req.compensator {
        Some(k) => k,
        None if c.uses_compensator() => CompensatorKind::Foh,
        None => CompensatorKind::None,
    };
    Ok(match c {
        ControllerKind::PassThrough | ControllerKind::C1 | ControllerKind::C3 | ControllerKind::C4 => {
            (ZwidthLoop::PassThrough, comp, None)
        }
        ControllerKind::VirtualCoupling => {
            let b = req.vc_damping_ns_per_m.unwrap_or(0.0);
            if !(0.0..=haptic_iss_core::environment::MAX_WALL_DAMPING_NS_PER_M).contains(&b) {
                return Err(input("vc_damping_ns_per_m", shown(b), "a damping from 0 to 1e6 N·s/m"));
            }
            let k = match req.vc_stiffness_n_per_m {
                // A coupling's bounds are a wall's, as the controller's.
                Some(k) => checked_coupling_stiffness(k).map_err(|e| input(e.field, shown(k), e.expected))?,
                None => {
                    VirtualCouplingConfig::passive_default(req.device, req.period, b)
                        .map_err(|_| {
                            input(
                                "vc_damping_ns_per_m",
                                shown(b),
                                format!(
                                    "b_vc < b_d = {} N·s/m without a coupling stiffness (no passive k_vc exists)",
                                    req.device.damping_ns_per_m()
                                ),
                            )
                        })?
                        .stiffness_n_per_m
                }
            };
            (
                ZwidthLoop::VirtualCoupling {
                    coupling_stiffness_n_per_m: k,
                    coupling_damping_ns_per_m: b,
                },
                comp,
                Some((k, b)),
            )
        }
        k if k.uses_compensator() => match comp.compensator() {
            Some(cz) => (ZwidthLoop::Compensated(cz), comp, None),
            None => {
                return Err(input(
                    "compensator",
                    "none",
                    format!("foh or foh-rounded for controller {name}"),
                ))
            }
        },
        other => {
            return Err(input(
                "controller",
                other.as_str(),
                "a linear loop: passthrough, vc, c1, c2, c3, c3-foh, c4 or c4-foh",
            ))
        }
    })
}

/// `H'(0)` the ISS model uses for a loop (eq 33) with `delay_samples` of delay: the
/// hold `−T/2` (eq 4) or the compensator's, minus `D·T` (`e^{−sDT} = 1 − DT·s + …`).
pub fn hprime_for(lp: &ZwidthLoop, period: SamplingPeriod, delay_samples: usize) -> f64 {
    let kind = match lp {
        ZwidthLoop::Compensated(c) => return c.hprime_s(period.seconds()) - delay_samples as f64 * period.seconds(),
        _ => CompensatorKind::None,
    };
    kind.hprime_s(period.seconds(), delay_samples)
}

/// One row: the Z-width and the ISS limits of `lp` with `delay` samples.
pub fn row(
    name: &str,
    lp: &ZwidthLoop,
    device: &DeviceParams,
    period: SamplingPeriod,
    wall: &Wall,
    delay: usize,
) -> Result<ComparisonRow, AnalysisError> {
    let hprime_s = hprime_for(lp, period, delay);
    let iss = IssModel::new(*device, period, hprime_s)?;
    // The ISS certificates cover at most MAX_CERTIFIED_DELAY_SAMPLES (as `limits` and
    // the controllers); the exact Z-width any delay of the request.
    let certified = delay <= MAX_CERTIFIED_DELAY_SAMPLES;
    Ok(ComparisonRow {
        controller: name.to_string(),
        delay_samples: delay,
        max_stiffness_n_per_m: max_stable_stiffness_for_wall_n_per_m(device, period, lp, wall, delay)?
            .unwrap_or(f64::INFINITY),
        hprime_s,
        iss_alpha_n_per_m: iss.alpha_n_per_m().filter(|_| certified),
        iss_condition2_limit_n_per_m: iss.condition2_limit_n_per_m().filter(|_| certified),
    })
}

fn check_wall(wall: &Wall) -> Result<(), AnalysisError> {
    if !wall.damping_ns_per_m.is_finite() {
        return Err(input(
            "wall_damping_ns_per_m",
            shown(wall.damping_ns_per_m),
            "a finite damping (N·s/m)",
        ));
    }
    if let VelocityEstimate::LowPass { cutoff_hz } = wall.velocity {
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(input("velocity_filter_hz", shown(cutoff_hz), "a finite cut-off > 0 Hz"));
        }
    }
    Ok(())
}

/// The loop's name in the table and in file names (`c2-foh` for a compensated loop).
pub fn loop_name(lp: &ZwidthLoop, compensator: CompensatorKind) -> String {
    match lp {
        ZwidthLoop::Compensated(_) => format!("c2-{}", compensator.as_str()),
        other => other.name().to_string(),
    }
}

/// Evaluates the request.
pub fn zwidth(req: &ZwidthRequest) -> Result<ZwidthReport, AnalysisError> {
    check_wall(&req.wall)?;
    let (lp, comp, vc) = resolve_loop(req)?;
    let (device, period, wall) = (req.device, req.period, req.wall);
    let (k_vc, b_vc) = vc.unwrap_or_else(|| {
        let b = 0.0;
        let k = VirtualCouplingConfig::passive_default(device, period, b).map_or(f64::NAN, |c| c.stiffness_n_per_m);
        (k, b)
    });
    let loops = [
        ("passthrough", ZwidthLoop::PassThrough),
        (
            "vc",
            ZwidthLoop::VirtualCoupling {
                coupling_stiffness_n_per_m: k_vc,
                coupling_damping_ns_per_m: b_vc,
            },
        ),
        ("c2-foh", ZwidthLoop::Compensated(Compensator::exact_foh_inverse())),
        ("c2-foh-rounded", ZwidthLoop::Compensated(Compensator::paper_rounded())),
    ];
    let mut delays = vec![0usize, 1];
    if !delays.contains(&req.delay_samples) {
        delays.push(req.delay_samples);
    }
    let mut table = Vec::with_capacity(delays.len() * loops.len());
    for &d in &delays {
        for (n, l) in &loops {
            table.push(row(n, l, &device, period, &wall, d)?);
        }
    }
    let main = row(&loop_name(&lp, comp), &lp, &device, period, &wall, req.delay_samples)?;
    Ok(ZwidthReport {
        schema_version: SCHEMA_VERSION,
        controller: req.controller.as_str(),
        compensator: comp.as_str(),
        device: device.into(),
        period_s: period.seconds(),
        delay_samples: req.delay_samples,
        wall_damping_ns_per_m: wall.damping_ns_per_m,
        velocity_filter_hz: match wall.velocity {
            VelocityEstimate::LowPass { cutoff_hz } => Some(cutoff_hz),
            VelocityEstimate::BackwardDifference => None,
        },
        vc_stiffness_n_per_m: vc.map(|v| v.0),
        vc_damping_ns_per_m: vc.map(|v| v.1),
        max_stiffness_n_per_m: main.max_stiffness_n_per_m,
        search_cap_n_per_m: STIFFNESS_SEARCH_CAP_N_PER_M,
        hprime_s: main.hprime_s,
        iss_alpha_n_per_m: main.iss_alpha_n_per_m,
        iss_condition2_limit_n_per_m: main.iss_condition2_limit_n_per_m,
        two_bd_over_t_n_per_m: 2.0 * device.damping_ns_per_m() / period.seconds(),
        table,
    })
}

/// The `(b, k_max)` boundary of a loop for `points` wall dampings in `[0, max_damping]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DampingBoundary {
    /// Wall dampings, N·s/m.
    pub wall_damping_ns_per_m: Vec<f64>,
    /// Exact Z-width at each, N/m (`+∞`: stable up to the search cap).
    pub max_stiffness_n_per_m: Vec<f64>,
}

/// Checks the range of a [`damping_boundary`]: 2 to 2000 points up to a finite damping > 0.
pub fn check_damping_boundary(max_damping_ns_per_m: f64, points: usize) -> Result<(), AnalysisError> {
    if !(2..=2000).contains(&points) {
        return Err(input("damping_points", points, "2 to 2000 points"));
    }
    if !(max_damping_ns_per_m.is_finite() && max_damping_ns_per_m > 0.0) {
        return Err(input(
            "max_damping_ns_per_m",
            shown(max_damping_ns_per_m),
            "a finite damping > 0 N·s/m",
        ));
    }
    Ok(())
}

/// The Z-width of `lp` at `points` (2 to 2000) wall dampings from 0 to `max_damping_ns_per_m`.
pub fn damping_boundary(
    device: &DeviceParams,
    period: SamplingPeriod,
    lp: &ZwidthLoop,
    velocity: VelocityEstimate,
    delay_samples: usize,
    max_damping_ns_per_m: f64,
    points: usize,
) -> Result<DampingBoundary, AnalysisError> {
    if !(2..=2000).contains(&points) {
        return Err(input("damping_points", points, "2 to 2000 points"));
    }
    if !(max_damping_ns_per_m.is_finite() && max_damping_ns_per_m > 0.0) {
        return Err(input(
            "max_damping_ns_per_m",
            shown(max_damping_ns_per_m),
            "a finite damping > 0 N·s/m",
        ));
    }
    let bs: Vec<f64> = (0..points)
        .map(|i| max_damping_ns_per_m * i as f64 / (points - 1) as f64)
        .collect();
    let ks = bs
        .iter()
        .map(|&b| {
            let wall = Wall {
                damping_ns_per_m: b,
                velocity,
            };
            max_stable_stiffness_for_wall_n_per_m(device, period, lp, &wall, delay_samples)
                .map(|k| k.unwrap_or(f64::INFINITY))
        })
        .collect::<Result<_, _>>()?;
    Ok(DampingBoundary {
        wall_damping_ns_per_m: bs,
        max_stiffness_n_per_m: ks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_linear_controller_has_a_loop_and_c1_refuses_a_compensator() {
        for k in ControllerKind::ALL {
            let r = zwidth(&ZwidthRequest {
                controller: k,
                ..ZwidthRequest::default()
            });
            match k {
                ControllerKind::Fba | ControllerKind::Tdpa => assert!(r.is_err()),
                _ => assert!(r.is_ok(), "{}", k.as_str()),
            }
        }
        let e = zwidth(&ZwidthRequest {
            controller: ControllerKind::C1,
            compensator: Some(CompensatorKind::Foh),
            ..ZwidthRequest::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("compensator = foh is invalid"), "{e}");
    }

    #[test]
    fn vc_stiffness_is_derived_from_the_device() {
        let d = DeviceParams::new(0.1, 2.0, 0.0).unwrap();
        let p = SamplingPeriod::new(0.001).unwrap();
        let r = zwidth(&ZwidthRequest {
            device: d,
            period: p,
            controller: ControllerKind::VirtualCoupling,
            ..ZwidthRequest::default()
        })
        .unwrap();
        assert!((r.vc_stiffness_n_per_m.unwrap() - 0.995 * 2.0 * 2.0 / 0.001).abs() < 1e-9);
    }

    /// The ISS limits are given up to the certificates' 4 samples of delay and not
    /// beyond (where `limits` and the controllers refuse the delay); the exact Z-width
    /// for every delay up to 50, and no further.
    #[test]
    fn iss_limits_only_within_the_certified_delay() {
        let at = |delay_samples| {
            zwidth(&ZwidthRequest {
                controller: ControllerKind::C1,
                delay_samples,
                ..ZwidthRequest::default()
            })
        };
        let four = at(MAX_CERTIFIED_DELAY_SAMPLES).unwrap();
        assert!(four.iss_alpha_n_per_m.is_some() && four.iss_condition2_limit_n_per_m.is_some());
        let five = at(MAX_CERTIFIED_DELAY_SAMPLES + 1).unwrap();
        assert_eq!(
            (five.iss_alpha_n_per_m, five.iss_condition2_limit_n_per_m),
            (None, None)
        );
        assert!(five.max_stiffness_n_per_m.is_finite() && five.max_stiffness_n_per_m > 0.0);
        // The table's rows of 0 and 1 samples keep theirs.
        assert!(five
            .table
            .iter()
            .filter(|r| r.delay_samples <= 1)
            .all(|r| r.iss_alpha_n_per_m.is_some()));
        assert!(at(MAX_DELAY_SAMPLES + 1).is_err());
        let e = max_stable_stiffness_for_wall_n_per_m(
            &DeviceParams::OMEGA7,
            SamplingPeriod::PAPER,
            &ZwidthLoop::PassThrough,
            &Wall::default(),
            MAX_DELAY_SAMPLES + 1,
        )
        .unwrap_err();
        assert!(e.to_string().contains("delay_samples"), "{e}");
    }
}
