//! A simulated Z-width (`haptic-iss sweep`): environment stiffness × controller →
//! stable or not, and the largest stable stiffness per controller. The base scenario's
//! environment is replaced by a linear wall `k_e` (with the request's wall damping);
//! with a force-source operator pressing at t = 0, each run starts at the static
//! equilibrium `F_op(0)/k_e`, perturbed by the scenario's initial velocity (or by each
//! of the request's, to map how the boundary depends on the perturbation: with Coulomb
//! friction a small one sticks where a large one grows). The ISS controllers run under
//! the sampled-loop certificate's monitor ([`crate::monitor`]).

use crate::cache::ControllerCache;
use crate::metrics::Verdict;
use crate::operator::Operator;
use crate::study::{controller_spec, invalid, run_monitored, wall_stiffness_in_range, StudyError};
use crate::ValidScenario;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::{AnyEnvironment, LinearWall, SCHEMA_VERSION};
use rayon::prelude::*;
use serde::Serialize;

/// `points` stiffnesses from `k_min` to `k_max`, geometric (`[k_min]` for fewer than 2).
pub fn geometric_grid(k_min: f64, k_max: f64, points: usize) -> Vec<f64> {
    if points < 2 {
        return vec![k_min];
    }
    let r = libm::log(k_max / k_min) / (points - 1) as f64;
    (0..points).map(|i| k_min * libm::exp(r * i as f64)).collect()
}

/// What the sweep runs.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    /// Base scenario; its environment is replaced by the swept wall.
    pub scenario: ValidScenario,
    /// Controllers to sweep.
    pub controllers: Vec<ControllerKind>,
    /// Wall stiffnesses, N/m, increasing.
    pub stiffnesses_n_per_m: Vec<f64>,
    /// Wall damping, N·s/m (≥ 0).
    pub wall_damping_ns_per_m: f64,
    /// Initial velocity perturbations, m/s: one sweep per value (empty: the scenario's).
    pub initial_velocities_m_per_s: Vec<f64>,
    /// Monitor every ISS controller's runs against the sampled-loop certificate; by
    /// default only C4's, whose guarantee it is.
    pub monitor_every_iss: bool,
}

impl SweepRequest {
    /// The defaults of `haptic-iss sweep` on `scenario`: every controller, 40 walls from
    /// 100 to 20 000 N/m, no wall damping, the scenario's perturbation.
    pub fn new(scenario: ValidScenario) -> Self {
        Self {
            scenario,
            controllers: ControllerKind::ALL.to_vec(),
            stiffnesses_n_per_m: geometric_grid(100.0, 20_000.0, 40),
            wall_damping_ns_per_m: 0.0,
            initial_velocities_m_per_s: Vec::new(),
            monitor_every_iss: false,
        }
    }
}

/// One run of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Controller name.
    pub controller: String,
    /// Wall stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Initial velocity perturbation of the run, m/s.
    pub initial_velocity_m_per_s: f64,
    /// The simulator's verdict.
    pub verdict: Verdict,
    /// Envelope growth rate, 1/s (`None` with fewer than 4 peaks above the floor).
    pub growth_rate_per_s: Option<f64>,
    /// Max |ẋ| over the last quarter of the stability window, m/s.
    pub final_velocity_amplitude_m_per_s: f64,
    /// RMSE of `F_r − F_e` in contact, N.
    pub force_rmse_n: f64,
    /// Samples that broke the sampled-loop certificate (`None`: no ISS certificate).
    pub certificate_violations: Option<u64>,
}

/// Per controller and perturbation: the largest stiffness below which every grid
/// value was stable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZwidthRow {
    /// Controller name.
    pub controller: String,
    /// Initial velocity perturbation of these runs, m/s.
    pub initial_velocity_m_per_s: f64,
    /// Largest stable k_e of the grid with every smaller value stable too, N/m (`None`:
    /// the first failed).
    pub max_stable_stiffness_n_per_m: Option<f64>,
    /// The whole grid was stable.
    pub stable_to_grid_end: bool,
}

/// The sweep result (`sweep.json`, `haptic-iss sweep --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Base scenario name.
    pub scenario: String,
    /// Wall damping, N·s/m.
    pub wall_damping_ns_per_m: f64,
    /// The stiffness grid, N/m.
    pub stiffness_grid_n_per_m: Vec<f64>,
    /// The Z-width per controller and perturbation.
    pub zwidth: Vec<ZwidthRow>,
    /// Every run.
    pub cells: Vec<Cell>,
}

/// Runs the sweep (in parallel, rayon) without progress reports.
pub fn run_sweep(request: &SweepRequest) -> Result<SweepReport, StudyError> {
    run_sweep_with_progress(request, &|| {})
}

/// Runs the sweep, calling `tick` after each run (a progress bar).
pub fn run_sweep_with_progress(request: &SweepRequest, tick: &(dyn Fn() + Sync)) -> Result<SweepReport, StudyError> {
    let base = &request.scenario;
    let ks = &request.stiffnesses_n_per_m;
    let b = request.wall_damping_ns_per_m;
    if !(b.is_finite() && (0.0..=haptic_iss_analysis::zwidth::MAX_WALL_DAMPING_NS_PER_M).contains(&b)) {
        return Err(invalid(
            "wall_damping_ns_per_m",
            b,
            "a finite damping >= 0 and at most 1e6 N·s/m",
        ));
    }
    for &k in ks {
        wall_stiffness_in_range("stiffness_n_per_m", k)?;
    }
    let n = request.initial_velocities_m_per_s.len();
    if n > 100 {
        let why = format!("initial_velocity_m_per_s given {n} values is invalid, expected at most 100 values");
        return Err(StudyError::Input(why));
    }
    if let Some(v) = request
        .initial_velocities_m_per_s
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= crate::scenario::MAX_INITIAL_SPEED_M_PER_S))
    {
        return Err(invalid(
            "initial_velocity_m_per_s",
            v,
            "a velocity of at most 1e6 m/s in size",
        ));
    }
    let velocities = if request.initial_velocities_m_per_s.is_empty() {
        vec![base.setup.initial.velocity_m_per_s]
    } else {
        request.initial_velocities_m_per_s.clone()
    };
    // The set-ups and controllers first, each controller configuration built once
    // (`ControllerCache`: C3's cap alone is a few hundred evaluations of the loop's
    // resonance), then the runs in parallel.
    let mut cache = ControllerCache::new();
    let mut runs = Vec::new();
    for &kind in &request.controllers {
        for &v0 in &velocities {
            for &k in ks {
                let mut sc = base.clone();
                let wall = LinearWall::new(k, b).map_err(|e| invalid("stiffness_n_per_m", k, e.expected))?;
                sc.setup.environment = AnyEnvironment::Linear(wall);
                sc.setup.initial.velocity_m_per_s = v0;
                // A force-source press starts at the static equilibrium of the swept wall,
                // x = F_op(0)/k, perturbed by the initial velocity: the excitation is then the
                // same small perturbation for every k, and a bounce cannot come from the
                // start-up alone.
                if let Operator::Force(profile) = &sc.setup.operator {
                    let f0 = profile.at(0.0);
                    if f0 > 0.0 {
                        sc.setup.initial.position_m = f0 / k;
                    }
                }
                let spec = controller_spec(&sc, kind)?;
                let controller = cache
                    .index(&spec)
                    .map_err(|e| crate::study::controller_error(&e, kind.as_str()))?;
                runs.push((kind, v0, k, sc, spec, controller));
            }
        }
    }
    let cells: Vec<Cell> = runs
        .into_par_iter()
        .map(|(kind, v0, k, sc, spec, controller)| {
            let controller = cache.get(controller).expect("an index the cache gave");
            let (out, certificate) = run_monitored(&sc, kind, &spec, controller, false, request.monitor_every_iss);
            tick();
            let m = out.metrics;
            Cell {
                controller: kind.as_str().into(),
                stiffness_n_per_m: k,
                initial_velocity_m_per_s: v0,
                verdict: m.verdict,
                growth_rate_per_s: m.growth_rate_per_s,
                final_velocity_amplitude_m_per_s: m.final_velocity_amplitude_m_per_s,
                force_rmse_n: m.force_rmse_n,
                certificate_violations: certificate.map(|c| c.certificate_violations),
            }
        })
        .collect();
    let zwidth = request
        .controllers
        .iter()
        .flat_map(|kind| velocities.iter().map(move |&v| (kind, v)))
        .map(|(kind, v0)| {
            let mine: Vec<&Cell> = cells
                .iter()
                .filter(|c| c.controller == kind.as_str() && c.initial_velocity_m_per_s.to_bits() == v0.to_bits())
                .collect();
            let first_bad = mine.iter().position(|c| c.verdict != Verdict::Stable);
            let max = match first_bad {
                Some(0) => None,
                Some(i) => mine.get(i - 1).map(|c| c.stiffness_n_per_m),
                None => mine.last().map(|c| c.stiffness_n_per_m),
            };
            ZwidthRow {
                controller: kind.as_str().into(),
                initial_velocity_m_per_s: v0,
                max_stable_stiffness_n_per_m: max,
                stable_to_grid_end: first_bad.is_none(),
            }
        })
        .collect();
    Ok(SweepReport {
        schema_version: SCHEMA_VERSION,
        scenario: base.name.clone(),
        wall_damping_ns_per_m: b,
        stiffness_grid_n_per_m: ks.clone(),
        zwidth,
        cells,
    })
}

impl SweepReport {
    /// Markdown table of the Z-width rows (with a column of the perturbation when the
    /// rows have more than one).
    pub fn zwidth_markdown(&self) -> String {
        let first = self.zwidth.first().map(|r| r.initial_velocity_m_per_s.to_bits());
        let perturbed = self
            .zwidth
            .iter()
            .any(|r| Some(r.initial_velocity_m_per_s.to_bits()) != first);
        let mut s = if perturbed {
            String::from("| controller | initial velocity (m/s) | max stable k_e (N/m) |\n|---|---|---|\n")
        } else {
            String::from("| controller | max stable k_e (N/m) |\n|---|---|\n")
        };
        for r in &self.zwidth {
            let v = match (r.max_stable_stiffness_n_per_m, r.stable_to_grid_end) {
                (Some(k), true) => format!("≥ {k:.0} (stable over the whole grid)"),
                (Some(k), false) => format!("{k:.0}"),
                (None, _) => "below the grid".into(),
            };
            if perturbed {
                s += &format!("| {} | {} | {} |\n", r.controller, r.initial_velocity_m_per_s, v);
            } else {
                s += &format!("| {} | {} |\n", r.controller, v);
            }
        }
        s
    }
}

impl SweepReport {
    /// `sweep.csv`: one row per run (an absent growth rate or certificate count empty).
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "controller,stiffness_n_per_m,initial_velocity_m_per_s,verdict,growth_rate_per_s,\
             final_velocity_amplitude_m_per_s,force_rmse_n,certificate_violations\n",
        );
        use crate::study::csv_number as num;
        for c in &self.cells {
            s += &format!(
                "{},{},{},{},{},{},{},{}\n",
                c.controller,
                num(c.stiffness_n_per_m),
                num(c.initial_velocity_m_per_s),
                c.verdict.as_str(),
                c.growth_rate_per_s.map_or(String::new(), num),
                num(c.final_velocity_amplitude_m_per_s),
                num(c.force_rmse_n),
                crate::study::csv_count(c.certificate_violations),
            );
        }
        s
    }
}

/// The geometric grid of `points` stiffnesses from `k_min_n_per_m` to `k_max_n_per_m`,
/// checked: both finite, > 0 and at most `MAX_WALL_STIFFNESS_N_PER_M`, `k_max > k_min`,
/// 2 to 10 000 points.
pub fn checked_grid(k_min_n_per_m: f64, k_max_n_per_m: f64, points: usize) -> Result<Vec<f64>, StudyError> {
    for (field, k) in [("k_min_n_per_m", k_min_n_per_m), ("k_max_n_per_m", k_max_n_per_m)] {
        wall_stiffness_in_range(field, k)?;
    }
    if k_max_n_per_m <= k_min_n_per_m {
        let what = format!("a value > k_min_n_per_m = {}", ShortFloat(k_min_n_per_m));
        return Err(invalid("k_max_n_per_m", k_max_n_per_m, &what));
    }
    if !(2..=10_000).contains(&points) {
        return Err(invalid("points", points, "2 to 10000 values"));
    }
    Ok(geometric_grid(k_min_n_per_m, k_max_n_per_m, points))
}
