//! The simulated check of the ISS certificates: C1, C2, C3 and C3 with compensator in
//! the built-in `paper` scenario and in a linear-wall impact scenario (built as a typed
//! [`Scenario`], not from text), with and without Coulomb friction (docs/CERTIFICATE.md).

use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_core::SCHEMA_VERSION;
use haptic_iss_sim::scenario::{
    DeviceToml, EnvironmentToml, InitialToml, IntegratorToml, LoopToml, MetricsToml, OperatorToml, Scenario,
};
use haptic_iss_sim::{simulate, ScenarioError, ValidScenario};
use serde::Serialize;

/// Linear-wall stiffnesses of the impact sweep, N/m: below α, between α and C3's cap,
/// above the uncompensated Z-width, and around the compensated one.
pub const SWEEP_WALLS_N_PER_M: [f64; 7] = [300.0, 600.0, 742.0, 5000.0, 20_000.0, 22_000.0, 40_000.0];

/// The impact scenario: the Omega.7 as identified (Coulomb friction `coulomb_n`), a force
/// source that hits a linear wall of stiffness `stiffness_n_per_m` at 50 mm/s and presses
/// with 5 N from 0.2 s on, for `duration_s`; the stability window starts at 0.5 s.
pub fn impact_scenario(stiffness_n_per_m: f64, coulomb_n: f64, duration_s: f64) -> Scenario {
    Scenario {
        name: "c3-sweep".into(),
        description: "Omega.7, linear wall, 50 mm/s impact then a 5 N force-source press".into(),
        duration_s,
        seed: 1,
        device: Some(DeviceToml {
            mass_kg: 0.285,
            damping_ns_per_m: 0.739,
            coulomb_n,
        }),
        initial: InitialToml {
            position_m: 0.0,
            velocity_m_per_s: 0.05,
        },
        environment: EnvironmentToml::Linear {
            stiffness_n_per_m,
            damping_ns_per_m: 0.0,
        },
        operator: OperatorToml::Force {
            force_profile: vec![[0.0, 0.0], [0.2, 5.0], [duration_s, 5.0]],
        },
        loop_: LoopToml {
            period_s: 0.002,
            encoder_resolution_m: 1e-5,
            force_limit_n: 12.0,
            integrator: IntegratorToml::Exact,
            ..LoopToml::default()
        },
        controller: Default::default(),
        metrics: MetricsToml {
            window_start_s: 0.5,
            window_end_s: duration_s,
        },
    }
}

/// One simulated run of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulatedRun {
    /// `paper`, `wall K N/m` or `wall K N/m, no friction`.
    pub scenario: String,
    /// The controller's registered name.
    pub controller: String,
    /// RMS force error, N.
    pub force_rmse_n: f64,
    /// Largest force error, N.
    pub force_max_error_n: f64,
    /// Energy stored at the end, J.
    pub stored_energy_j: f64,
    /// Envelope growth rate of the velocity oscillation, 1/s (`null`: too few peaks).
    pub growth_rate_per_s: Option<f64>,
    /// Times the device entered the wall: more than a few is an impact that bounces.
    pub contact_entries: u64,
    /// `stable`, `unstable`, ….
    pub verdict: String,
}

/// The record of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulatedComparison {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Every run.
    pub runs: Vec<SimulatedRun>,
}

fn run_all(name: &str, sc: &ValidScenario, with_passthrough: bool) -> Result<Vec<SimulatedRun>, ScenarioError> {
    let mut kinds = vec![
        ControllerKind::C1,
        ControllerKind::C2,
        ControllerKind::C3,
        ControllerKind::C3Compensated,
    ];
    if with_passthrough {
        kinds.insert(0, ControllerKind::PassThrough);
    }
    let mut out = Vec::with_capacity(kinds.len());
    for kind in kinds {
        let spec = sc.controller_spec(kind)?;
        let mut c = AnyController::from_spec(&spec).map_err(|e| ScenarioError(e.to_string()))?;
        let m = simulate(&sc.setup, &mut c, false).metrics;
        out.push(SimulatedRun {
            scenario: name.to_string(),
            controller: kind.as_str().to_string(),
            force_rmse_n: m.force_rmse_n,
            force_max_error_n: m.force_max_error_n,
            stored_energy_j: m.stored_energy_j,
            growth_rate_per_s: m.growth_rate_per_s,
            contact_entries: m.contact_entries,
            verdict: m.verdict.as_str().to_string(),
        });
    }
    Ok(out)
}

/// Simulates C1, C2, C3 and `c3-foh` in the built-in `paper` scenario (Hunt–Crossley,
/// hand pressing to 10 N); then in [`impact_scenario`] on the walls
/// [`SWEEP_WALLS_N_PER_M`] with Coulomb friction as identified (3 s, scenarios
/// `wall K N/m`) and without it (10 s, with pass-through, `wall K N/m, no friction`),
/// where the growth rate shows the linear stability margin.
pub fn simulated_comparison() -> Result<SimulatedComparison, ScenarioError> {
    let paper = ValidScenario::builtin("paper")?;
    let mut runs = run_all("paper", &paper, false)?;
    for (coulomb_n, duration_s, suffix, pt) in [(0.243, 3.0, "", false), (0.0, 10.0, ", no friction", true)] {
        for k in SWEEP_WALLS_N_PER_M {
            let sc = impact_scenario(k, coulomb_n, duration_s).validate()?;
            runs.extend(run_all(&format!("wall {k} N/m{suffix}"), &sc, pt)?);
        }
    }
    Ok(SimulatedComparison {
        schema_version: SCHEMA_VERSION,
        runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c3_beats_c1_in_the_paper_scenario_and_stays_stable_on_walls() {
        let runs = simulated_comparison().unwrap().runs;
        let get = |sc: &str, c: &str| runs.iter().find(|r| r.scenario == sc && r.controller == c).unwrap();
        let (c1, c3) = (get("paper", "c1"), get("paper", "c3"));
        assert_eq!(c3.verdict, "stable");
        // C1 saturates at α ≈ 452.8 N/m while the Hunt–Crossley wall at 10 N is ≈ 630 N/m:
        // an error of order (630 − 453)·x ≈ 2–3 N. C3 renders it (cap 702 N/m).
        assert!(c1.force_rmse_n > 1.0 && c3.force_rmse_n < 0.1);
        for k in SWEEP_WALLS_N_PER_M {
            // With friction, C3 (cap 702 N/m < Z-width 739.6 N/m) is stable on every wall.
            assert_eq!(get(&format!("wall {k} N/m"), "c3").verdict, "stable", "c3 at {k} N/m");
            if k <= 5000.0 {
                assert_eq!(
                    get(&format!("wall {k} N/m"), "c3-foh").verdict,
                    "stable",
                    "c3-foh at {k}"
                );
            }
            // Without friction the linear margin shows: C3's oscillation decays on every wall.
            let r = get(&format!("wall {k} N/m, no friction"), "c3");
            assert!(r.growth_rate_per_s.is_some_and(|g| g < 0.0), "c3 at {k}");
        }
        // The simulator agrees with the exact bound: pass-through decays at 600 N/m and grows
        // at 742 N/m (> 739.6 N/m); C2 has no cap and fails above the compensated bound.
        let pt = |k: f64| get(&format!("wall {k} N/m, no friction"), "passthrough").growth_rate_per_s;
        assert!(pt(600.0).is_some_and(|g| g < 0.0) && pt(742.0).is_none_or(|g| g > 0.0));
        assert_ne!(get("wall 40000 N/m", "c2").verdict, "stable");
    }
}
