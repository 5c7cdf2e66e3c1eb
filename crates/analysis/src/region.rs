//! `region`: the certified `(k, k̇)` regions of one loop on a grid (paper Figs 12 and
//! 13): conditions I–IV of Table 1 at every cell, the weighted certificate's region at
//! one `λ` and its envelope over `λ` (docs/CERTIFICATE.md), and the sampled-loop
//! certificate's rate range at each stiffness ([`crate::sampled`]), with the lines a
//! figure draws over them (the rate boundaries, α, the static limits, the Z-width).

use crate::error::{input, shown, AnalysisError};
use crate::json::SCHEMA_VERSION;
use crate::limits::{optional_limit, LoopCompensator, SampledRate};
use crate::sampled::sampled_certificate;
use crate::zwidth::{max_stable_stiffness_n_per_m, ZwidthLoop};
use haptic_iss_core::controllers::c3_lambda_per_s;
use haptic_iss_core::iss::ConditionValues;
use haptic_iss_core::sampled::{TransitionOptions, MAX_CERTIFIED_DELAY_SAMPLES};
use haptic_iss_core::weighted::{WeightedCertificate, WeightedEnvelope};
use haptic_iss_core::{DeviceParams, IssModel, RateBoundaryForm, SamplingPeriod};
use rayon::prelude::*;
use serde::Serialize;

pub use crate::limits::Certificate;

/// Largest number of cells along an axis.
pub const MAX_RESOLUTION: usize = 4000;

/// Points of each drawn curve.
pub const CURVE_POINTS: usize = 800;

/// Stiffnesses at which the sampled certificate's rate range is evaluated.
pub const SAMPLED_POINTS: usize = 60;

/// A rectangular grid of `(k, k̇)` cell centres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid {
    /// `(min, max)` stiffness, N/m.
    pub k_range: (f64, f64),
    /// `(min, max)` rate, N/(m·s).
    pub rate_range: (f64, f64),
    /// Cells along k.
    pub nk: usize,
    /// Cells along k̇.
    pub nr: usize,
}

impl Grid {
    /// Paper defaults: Fig 12 without compensator, Fig 13 with one.
    pub fn paper(compensated: bool, resolution: usize) -> Self {
        let (k, r) = if compensated {
            (15_000.0, 40_000.0)
        } else {
            (600.0, 2000.0)
        };
        Self {
            k_range: (0.0, k),
            rate_range: (-r, r),
            nk: resolution,
            nr: resolution,
        }
    }

    /// Stiffness at the centre of column `i`.
    pub fn k(&self, i: usize) -> f64 {
        self.k_range.0 + (i as f64 + 0.5) * (self.k_range.1 - self.k_range.0) / self.nk as f64
    }

    /// Rate at the centre of row `j`.
    pub fn rate(&self, j: usize) -> f64 {
        self.rate_range.0 + (j as f64 + 0.5) * (self.rate_range.1 - self.rate_range.0) / self.nr as f64
    }

    /// `points + 1` stiffnesses evenly from `k_min` to `k_max`.
    pub fn k_line(&self, points: usize) -> Vec<f64> {
        (0..=points)
            .map(|i| self.k_range.0 + (self.k_range.1 - self.k_range.0) * i as f64 / points as f64)
            .collect()
    }
}

/// Condition values on a grid, row-major: `values[j * nk + i]` at `(k(i), rate(j))`.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionMap {
    /// The grid.
    pub grid: Grid,
    /// The four condition values at each cell.
    pub values: Vec<ConditionValues>,
}

impl RegionMap {
    /// Fraction of cells where all four conditions hold.
    pub fn iss_fraction(&self) -> f64 {
        let n = self.values.iter().filter(|c| c.all_hold()).count();
        n as f64 / self.values.len().max(1) as f64
    }
}

/// Evaluates conditions I–IV on every cell, in parallel (rayon's indexed collect
/// writes each cell once, with no prefill).
pub fn compute_region(model: &IssModel, grid: Grid) -> RegionMap {
    let nk = grid.nk.max(1);
    let values = (0..grid.nk * grid.nr)
        .into_par_iter()
        .map(|idx| model.conditions(grid.k(idx % nk), grid.rate(idx / nk)))
        .collect();
    RegionMap { grid, values }
}

/// Which certificates cover one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Coverage {
    /// Conditions I–IV of Table 1 hold.
    pub paper: bool,
    /// The weighted conditions (a′), (b), (c′) hold at the chosen λ.
    pub weighted: bool,
    /// Some λ > 0 certifies the cell.
    pub envelope: bool,
}

impl Coverage {
    /// Colour class: 3 paper, 2 weighted at λ (not paper), 1 envelope only, `None` uncovered.
    pub fn class(&self) -> Option<f64> {
        if self.paper {
            Some(3.0)
        } else if self.weighted {
            Some(2.0)
        } else if self.envelope {
            Some(1.0)
        } else {
            None
        }
    }
}

/// Coverage of every cell, row-major (`[j * nk + i]`).
pub fn coverage(
    paper: &IssModel,
    weighted: &WeightedCertificate,
    env: &WeightedEnvelope,
    grid: &Grid,
) -> Vec<Coverage> {
    let nk = grid.nk.max(1);
    (0..grid.nk * grid.nr)
        .into_par_iter()
        .map(|idx| {
            let (k, r) = (grid.k(idx % nk), grid.rate(idx / nk));
            Coverage {
                paper: paper.conditions(k, r).all_hold(),
                weighted: weighted.conditions(k, r).all_hold(),
                envelope: env.certifies(k, r),
            }
        })
        .collect()
}

/// What `region` evaluates. `None` ranges take the paper's figure (Fig 12 without
/// compensator, Fig 13 with one).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRequest {
    /// The device.
    pub device: DeviceParams,
    /// The sampling period.
    pub period: SamplingPeriod,
    /// The compensator in the force path.
    pub compensator: LoopCompensator,
    /// Samples of computation delay (0 to 4), in `H'(0)` and the sampled loop.
    pub delay_samples: usize,
    /// Smallest stiffness, N/m (≥ 0).
    pub k_min_n_per_m: Option<f64>,
    /// Largest stiffness, N/m. Unset with the weighted or the sampled certificate, the
    /// axis reaches 1.1 × the Z-width so that the static limits are on it.
    pub k_max_n_per_m: Option<f64>,
    /// Smallest rate, N/(m·s).
    pub rate_min_n_per_m_s: Option<f64>,
    /// Largest rate, N/(m·s).
    pub rate_max_n_per_m_s: Option<f64>,
    /// Cells along each axis, 2 to [`MAX_RESOLUTION`].
    pub resolution: usize,
    /// Form of the paper's rate boundary.
    pub boundary: RateBoundaryForm,
    /// `paper`: conditions I–IV only; `weighted`: also the weighted regions; `sampled`:
    /// also the weighted regions and the sampled certificate's rate range.
    pub certificate: Certificate,
    /// Weight λ of the weighted region, 1/s; `None`: C3's `0.05·b_d/m_d`.
    pub lambda_per_s: Option<f64>,
}

impl Default for RegionRequest {
    fn default() -> Self {
        Self {
            device: DeviceParams::OMEGA7,
            period: SamplingPeriod::PAPER,
            compensator: LoopCompensator::default(),
            delay_samples: 0,
            k_min_n_per_m: None,
            k_max_n_per_m: None,
            rate_min_n_per_m_s: None,
            rate_max_n_per_m_s: None,
            resolution: 300,
            boundary: RateBoundaryForm::Exact,
            certificate: Certificate::Paper,
            lambda_per_s: None,
        }
    }
}

/// A named curve `(k, value)`; non-finite values where the curve does not exist.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// What it is.
    pub name: String,
    /// Its points.
    pub points: Vec<(f64, f64)>,
}

/// A named stiffness, N/m (a vertical line of the figure).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mark {
    /// What it is.
    pub name: String,
    /// The stiffness, N/m.
    pub stiffness_n_per_m: f64,
}

/// The weighted certificate's region over the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedRegion {
    /// `λ`, 1/s.
    pub lambda_per_s: f64,
    /// The grid (its k axis may reach beyond the paper's, see [`RegionRequest::k_max_n_per_m`]).
    pub grid: Grid,
    /// Coverage of each cell.
    pub cells: Vec<Coverage>,
    /// The paper's, the weighted and the envelope's rate boundaries.
    pub curves: Vec<Curve>,
    /// α, the weighted static limit, the envelope's, the exact Z-width.
    pub marks: Vec<Mark>,
    /// The record.
    pub summary: WeightedSummary,
}

/// Numbers of the weighted region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightedSummary {
    /// `λ`, 1/s.
    pub lambda_per_s: f64,
    /// The weighted certificate's static limit at `λ`, N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub static_limit_n_per_m: Option<f64>,
    /// The envelope's, N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub envelope_static_limit_n_per_m: Option<f64>,
    /// Fraction of the grid the paper's certificate covers.
    pub paper_fraction: f64,
    /// … the weighted one at `λ`.
    pub weighted_fraction: f64,
    /// … the envelope.
    pub envelope_fraction: f64,
}

/// The record of `region` (docs/SCHEMAS.md, `region`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionSummary {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `paper`, `weighted` or `sampled`.
    pub certificate: Certificate,
    /// `none`, `foh`, `foh-rounded` or `custom`.
    pub compensator: &'static str,
    /// Samples of computation delay.
    pub delay_samples: usize,
    /// `H'(0)`, s.
    pub hprime_s: f64,
    /// α (eq 25), N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub alpha_n_per_m: Option<f64>,
    /// The condition-II limit (eq 22), N/m.
    #[serde(serialize_with = "optional_limit::serialize")]
    pub condition2_limit_n_per_m: Option<f64>,
    /// Fraction of the paper's grid where conditions I–IV hold.
    pub iss_fraction: f64,
    /// The exact Z-width of the loop, N/m (`null` for `paper`, which does not compute it).
    #[serde(serialize_with = "optional_limit::serialize")]
    pub zwidth_n_per_m: Option<f64>,
    /// The weighted region's numbers (`null` for `paper`).
    pub weighted: Option<WeightedSummary>,
    /// The sampled certificate's static limit, N/m (`null` unless `sampled`).
    #[serde(serialize_with = "optional_limit::serialize")]
    pub sampled_static_limit_n_per_m: Option<f64>,
    /// The sampled certificate's rate range (`[]` unless `sampled`).
    pub sampled_rate_boundary: Vec<SampledRate>,
}

/// Everything `region` draws and writes.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The paper's conditions on the grid.
    pub map: RegionMap,
    /// The paper's rate boundary `g`/`h`.
    pub boundary: Curve,
    /// α and the condition-II limit.
    pub marks: Vec<Mark>,
    /// The weighted region (`weighted`, `sampled`).
    pub weighted: Option<WeightedRegion>,
    /// The record.
    pub summary: RegionSummary,
}

/// Largest stiffness a region map's axis may reach, N/m (the simulator's largest wall).
pub const MAX_GRID_STIFFNESS_N_PER_M: f64 = 1e9;

/// Largest stiffness rate a region map's axis may reach in size, N/(m·s).
pub const MAX_GRID_RATE_N_PER_M_S: f64 = 1e12;

/// The validated grid of a request (before any widening to the Z-width).
pub fn grid(req: &RegionRequest) -> Result<Grid, AnalysisError> {
    if !(2..=MAX_RESOLUTION).contains(&req.resolution) {
        return Err(input("resolution", req.resolution, "2 to 4000 cells per axis"));
    }
    let compensated = req.compensator.compensator().is_some();
    let mut g = Grid::paper(compensated, req.resolution);
    // Bounded so that the grid's width and every cell are finite numbers (a range of
    // ±1e308 overflowed its width to inf and never finished).
    let pick = |name: &'static str, v: Option<f64>, default: f64, limit: f64, unit: &str| match v {
        Some(x) if x.is_finite() && x.abs() <= limit => Ok(x),
        Some(x) => Err(input(
            name,
            shown(x),
            format!("a finite number with |value| <= {limit:e} {unit}"),
        )),
        None => Ok(default),
    };
    let (k_limit, rate_limit) = (MAX_GRID_STIFFNESS_N_PER_M, MAX_GRID_RATE_N_PER_M_S);
    g.k_range = (
        pick("k_min_n_per_m", req.k_min_n_per_m, g.k_range.0, k_limit, "N/m")?,
        pick("k_max_n_per_m", req.k_max_n_per_m, g.k_range.1, k_limit, "N/m")?,
    );
    g.rate_range = (
        pick(
            "rate_min_n_per_m_s",
            req.rate_min_n_per_m_s,
            g.rate_range.0,
            rate_limit,
            "N/(m·s)",
        )?,
        pick(
            "rate_max_n_per_m_s",
            req.rate_max_n_per_m_s,
            g.rate_range.1,
            rate_limit,
            "N/(m·s)",
        )?,
    );
    if g.k_range.0 < 0.0 {
        return Err(input("k_min_n_per_m", shown(g.k_range.0), "a stiffness >= 0 N/m"));
    }
    ordered(
        ("k_min_n_per_m", "k_max_n_per_m"),
        g.k_range,
        req.k_max_n_per_m.is_some(),
    )?;
    ordered(
        ("rate_min_n_per_m_s", "rate_max_n_per_m_s"),
        g.rate_range,
        req.rate_max_n_per_m_s.is_some(),
    )?;
    Ok(g)
}

/// Checks `lo < hi` and names the bound the user gave: the maximum when it was given,
/// else the minimum, which then passed the default maximum.
fn ordered(names: (&'static str, &'static str), (lo, hi): (f64, f64), hi_given: bool) -> Result<(), AnalysisError> {
    if hi > lo {
        Ok(())
    } else if hi_given {
        Err(input(
            names.1,
            shown(hi),
            format!("a value > {} = {}", names.0, shown(lo)),
        ))
    } else {
        Err(input(
            names.0,
            shown(lo),
            format!("a value < {} = {} (its default)", names.1, shown(hi)),
        ))
    }
}

/// Checks the request and evaluates it.
pub fn region(req: &RegionRequest) -> Result<Region, AnalysisError> {
    let grid = grid(req)?;
    if req.delay_samples > MAX_CERTIFIED_DELAY_SAMPLES {
        return Err(input("delay_samples", req.delay_samples, "at most 4 samples of delay"));
    }
    if let Some(l) = req.lambda_per_s {
        if !(l.is_finite() && l > 0.0) {
            return Err(input("lambda_per_s", shown(l), "a finite weight > 0 (1/s)"));
        }
        if req.certificate == Certificate::Paper {
            return Err(input(
                "lambda_per_s",
                shown(l),
                "no weight with the paper's certificate",
            ));
        }
    }
    let (device, period) = (req.device, req.period);
    let hprime_s = req.compensator.hprime_s(period, req.delay_samples);
    let model = IssModel::new(device, period, hprime_s)?;
    model.check_boundary_form_delayed(req.boundary, req.delay_samples)?;
    let map = compute_region(&model, grid);
    let compensated = req.compensator.compensator().is_some();
    let boundary = Curve {
        name: if compensated {
            "h(k) rate boundary"
        } else {
            "g(k) rate boundary"
        }
        .into(),
        points: grid
            .k_line(CURVE_POINTS)
            .into_iter()
            .map(|k| (k, model.rate_boundary(k, req.boundary).unwrap_or(f64::NAN)))
            .collect(),
    };
    let mut marks = Vec::new();
    if let Some(a) = model.alpha_n_per_m().filter(|a| a.is_finite()) {
        marks.push(Mark {
            name: format!("alpha = {a:.1} N/m"),
            stiffness_n_per_m: a,
        });
    }
    if let Some(c2) = model.condition2_limit_n_per_m().filter(|c| c.is_finite()) {
        marks.push(Mark {
            name: format!("condition II limit = {c2:.1} N/m"),
            stiffness_n_per_m: c2,
        });
    }
    let mut summary = RegionSummary {
        schema_version: SCHEMA_VERSION,
        certificate: req.certificate,
        compensator: req.compensator.name(),
        delay_samples: req.delay_samples,
        hprime_s,
        alpha_n_per_m: model.alpha_n_per_m(),
        condition2_limit_n_per_m: model.condition2_limit_n_per_m(),
        iss_fraction: map.iss_fraction(),
        zwidth_n_per_m: None,
        weighted: None,
        sampled_static_limit_n_per_m: None,
        sampled_rate_boundary: Vec::new(),
    };
    let mut weighted = None;
    if req.certificate != Certificate::Paper {
        let lp = match req.compensator.compensator() {
            Some(c) => ZwidthLoop::Compensated(c),
            None => ZwidthLoop::PassThrough,
        };
        let zwidth = max_stable_stiffness_n_per_m(&device, period, &lp, 0.0, req.delay_samples)?;
        summary.zwidth_n_per_m = Some(zwidth.unwrap_or(f64::INFINITY));
        let mut wgrid = grid;
        if let (None, Some(z)) = (req.k_max_n_per_m, zwidth) {
            wgrid.k_range.1 = wgrid.k_range.1.max(1.1 * z);
        }
        let lambda = req.lambda_per_s.unwrap_or_else(|| c3_lambda_per_s(device));
        let w = weighted_region(&model, compensated, lambda, wgrid, zwidth)?;
        summary.weighted = Some(w.summary.clone());
        weighted = Some(w);
    }
    if let (Certificate::Sampled, Some(w)) = (req.certificate, weighted.as_mut()) {
        let ks: Vec<f64> = w.grid.k_line(SAMPLED_POINTS).into_iter().filter(|k| *k > 0.0).collect();
        let r = sampled_certificate(
            device,
            period,
            req.compensator.compensator(),
            req.delay_samples,
            TransitionOptions::default(),
            &ks,
        )?;
        let rates: Vec<SampledRate> = r
            .rate_boundary
            .iter()
            .map(|p| SampledRate {
                stiffness_n_per_m: p.stiffness_n_per_m,
                max_rate_n_per_m_s: p.max_rate_n_per_m_s,
                min_rate_n_per_m_s: p.min_rate_n_per_m_s,
            })
            .collect();
        let line = |f: fn(&SampledRate) -> Option<f64>| -> Vec<(f64, f64)> {
            rates
                .iter()
                .map(|p| (p.stiffness_n_per_m, f(p).unwrap_or(f64::NAN)))
                .collect()
        };
        w.curves.push(Curve {
            name: "sampled loop, max rate".into(),
            points: line(|p| p.max_rate_n_per_m_s),
        });
        w.curves.push(Curve {
            name: "sampled loop, min rate".into(),
            points: line(|p| p.min_rate_n_per_m_s),
        });
        let stat = r.static_limit_n_per_m.unwrap_or(f64::INFINITY);
        if stat.is_finite() {
            w.marks.push(Mark {
                name: format!("sampled static limit = {stat:.1} N/m"),
                stiffness_n_per_m: stat,
            });
        }
        summary.sampled_static_limit_n_per_m = Some(stat);
        summary.sampled_rate_boundary = rates;
    }
    Ok(Region {
        map,
        boundary,
        marks,
        weighted,
        summary,
    })
}

fn weighted_region(
    paper: &IssModel,
    compensated: bool,
    lambda: f64,
    grid: Grid,
    zwidth: Option<f64>,
) -> Result<WeightedRegion, AnalysisError> {
    let weighted = WeightedCertificate::for_model(*paper, lambda)?;
    let env = WeightedEnvelope::for_model(*paper);
    let cells = coverage(paper, &weighted, &env, &grid);
    let ks = grid.k_line(CURVE_POINTS);
    let curve = |name: String, f: &dyn Fn(f64) -> Option<f64>| Curve {
        name,
        points: ks
            .iter()
            .map(|&k| (k, f(k).filter(|v| v.is_finite()).unwrap_or(f64::NAN)))
            .collect(),
    };
    let curves = vec![
        curve(if compensated { "paper h(k)" } else { "paper g(k)" }.into(), &|k| {
            paper.rate_boundary(k, RateBoundaryForm::Exact)
        }),
        curve(format!("weighted, lambda = {lambda:.3} 1/s"), &|k| {
            weighted.rate_boundary(k)
        }),
        curve("weighted envelope (sup over lambda)".into(), &|k| {
            env.rate_boundary(k).map(|p| p.rate_n_per_m_s)
        }),
    ];
    let mut marks = Vec::new();
    let mut mark = |name: &str, v: Option<f64>| {
        if let Some(v) = v {
            marks.push(Mark {
                name: format!("{name} = {v:.1} N/m"),
                stiffness_n_per_m: v,
            });
        }
    };
    mark("paper alpha", paper.alpha_n_per_m().filter(|a| a.is_finite()));
    mark("weighted static limit", weighted.static_limit());
    mark("envelope static limit", env.static_limit_sup());
    mark("exact Z-width", zwidth);
    let frac = |f: fn(&Coverage) -> bool| cells.iter().filter(|c| f(c)).count() as f64 / cells.len().max(1) as f64;
    let summary = WeightedSummary {
        lambda_per_s: lambda,
        static_limit_n_per_m: weighted.static_interval().upper_limit(),
        envelope_static_limit_n_per_m: Some(env.static_limit_sup().unwrap_or(f64::INFINITY)),
        paper_fraction: frac(|c| c.paper),
        weighted_fraction: frac(|c| c.weighted),
        envelope_fraction: frac(|c| c.envelope),
    };
    Ok(WeightedRegion {
        lambda_per_s: lambda,
        grid,
        cells,
        curves,
        marks,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_membership_matches_boundary() {
        // A cell is ISS exactly when k̇ lies in the certified rate interval at k.
        let model = IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let map = compute_region(&model, Grid::paper(false, 60));
        for (idx, c) in map.values.iter().enumerate() {
            let (i, j) = (idx % 60, idx / 60);
            let (k, r) = (map.grid.k(i), map.grid.rate(j));
            let inside = model.rate_interval(k).is_some_and(|(lo, hi)| r > lo && r < hi);
            assert_eq!(c.all_hold(), inside, "k={k}, r={r}");
        }
    }

    #[test]
    fn coverage_nests_as_the_theory_says() {
        // Every weighted-at-λ cell is in the envelope; at λ = 1 the paper's region is
        // inside the weighted one (no Young loss).
        let (d, p) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let paper = IssModel::uncompensated(d, p);
        let w1 = WeightedCertificate::uncompensated(d, p, 1.0).unwrap();
        let env = WeightedEnvelope::uncompensated(d, p);
        let grid = Grid {
            k_range: (0.0, 800.0),
            rate_range: (-2000.0, 2000.0),
            nk: 80,
            nr: 80,
        };
        let cells = coverage(&paper, &w1, &env, &grid);
        assert!(cells.iter().all(|c| !c.weighted || c.envelope));
        assert!(cells.iter().all(|c| !c.paper || c.weighted));
        // Nothing at or beyond 2b_d/T = 739 N/m is certified by any weight.
        for (idx, c) in cells.iter().enumerate() {
            if grid.k(idx % grid.nk) >= 739.0 {
                assert!(!c.envelope);
            }
        }
    }

    #[test]
    fn sampled_region_reaches_the_zwidth_and_delay_shrinks_it() {
        let r = region(&RegionRequest {
            certificate: Certificate::Sampled,
            resolution: 20,
            ..RegionRequest::default()
        })
        .unwrap();
        let z = r.summary.zwidth_n_per_m.unwrap();
        // Z-width = 2b/T(1 + δ/6 + …) ≈ 739.64 N/m for the Omega.7.
        assert!((z - 739.64).abs() < 0.05, "{z}");
        let s = r.summary.sampled_static_limit_n_per_m.unwrap();
        assert!(s <= z && s >= 0.995 * z, "{s} vs {z}");
        assert!(!r.summary.sampled_rate_boundary.is_empty());
        let w = r.summary.weighted.unwrap();
        assert!(w.envelope_fraction > w.paper_fraction);
        let d1 = region(&RegionRequest {
            certificate: Certificate::Weighted,
            delay_samples: 1,
            resolution: 20,
            ..RegionRequest::default()
        })
        .unwrap();
        // One sample of delay: exact limit 246.7 N/m (issue 17); H'(0) = −3T/2.
        assert!((d1.summary.zwidth_n_per_m.unwrap() - 246.69).abs() < 0.01);
        assert!((d1.summary.hprime_s + 0.003).abs() < 1e-15);
    }
}
