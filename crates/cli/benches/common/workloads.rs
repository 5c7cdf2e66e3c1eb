//! The workloads users run, shared by the criterion bench (`benches/workloads.rs`) and the
//! timing example (`examples/workloads.rs`); docs/PERFORMANCE.md lists their figures.
//!
//! Each run of a workload does everything the command does but write files: set-up
//! (scenarios, controllers), every simulation and the verdicts.

use haptic_iss::cmd::faults::{self, FaultOptions};
use haptic_iss::cmd::sweep;
use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_sim::{simulate_any, ValidScenario};

/// One workload: what it simulates and how to run it once.
pub struct Workload {
    /// Name (bench id).
    pub name: String,
    /// Simulated samples per run (every run at its full length).
    pub samples: u64,
    /// Simulated time per run, s.
    pub simulated_s: f64,
    /// Runs it once; returns a number that depends on every result (kept from the optimiser).
    pub run: Box<dyn Fn() -> f64 + Send + Sync>,
}

/// `haptic-iss sweep` with its defaults: the zwidth scenario, every controller, 40
/// stiffnesses from 100 to 20 000 N/m.
pub fn sweep_default() -> Workload {
    let base = ValidScenario::builtin("zwidth").expect("built-in zwidth");
    let ks = sweep::geometric_grid(100.0, 20_000.0, 40);
    let kinds = ControllerKind::ALL.to_vec();
    let runs = (kinds.len() * ks.len()) as u64;
    let lc = base.setup.loop_config;
    Workload {
        name: "sweep_default".into(),
        samples: runs * lc.samples(),
        simulated_s: runs as f64 * lc.duration_s,
        run: Box::new(move || {
            let r = sweep::compute(&base, &kinds, &ks, 0.0, false).expect("sweep");
            r.cells.iter().map(|c| c.force_rmse_n).sum()
        }),
    }
}

/// `haptic-iss faults` with its defaults: the paper scenario, every controller × 11
/// faults × 3 wall stiffnesses.
pub fn faults_default() -> Workload {
    let options = FaultOptions::paper().expect("default matrix");
    let runs = (options.controllers.len() * options.faults.len() * options.stiffnesses.len()) as u64;
    let lc = options.scenario.setup.loop_config;
    Workload {
        name: "faults_default".into(),
        samples: runs * lc.samples(),
        simulated_s: runs as f64 * lc.duration_s,
        run: Box::new(move || {
            let r = faults::compute(&options).expect("faults");
            r.rows.iter().map(|row| row.force_rmse_n).sum()
        }),
    }
}

/// One run of `scenario` with `kind`, the controller built once (its set-up is the
/// sweep's and the matrix's business).
fn single(name: String, scenario: ValidScenario, kind: ControllerKind) -> Workload {
    let spec = scenario.controller_spec(kind).expect("controller spec");
    let controller = AnyController::from_spec(&spec).expect("controller");
    let lc = scenario.setup.loop_config;
    Workload {
        name,
        samples: lc.samples(),
        simulated_s: lc.duration_s,
        run: Box::new(move || {
            let mut c = controller;
            simulate_any(&scenario.setup, &mut c, false).metrics.force_rmse_n
        }),
    }
}

/// The paper scenario (19 s) with `kind`.
pub fn paper(kind: ControllerKind) -> Workload {
    let sc = ValidScenario::builtin("paper").expect("built-in paper");
    single(format!("paper/{}", kind.as_str()), sc, kind)
}

/// The tremor of [`moving_hand_toml`]: 8 Hz, ±0.2 mm (physiological tremor).
const TREMOR_HZ: f64 = 8.0;
const TREMOR_M: f64 = 2e-4;

/// A 60 s scenario with a moving hand: the paper's device and wall, a hand impedance
/// whose intent presses 12 mm into the wall and back out every 4 s (raised cosine from
/// 3 mm outside), with an 8 Hz ±0.2 mm tremor throughout; the intent is given every
/// sample period.
pub fn moving_hand_toml() -> String {
    let paper = ValidScenario::builtin("paper").expect("built-in paper");
    let period_s = paper.setup.loop_config.period_s;
    let duration_s = 60.0;
    let steps = (duration_s / period_s).round() as usize;
    let mut points = String::new();
    for i in 0..=steps {
        let t = i as f64 * period_s;
        let press = 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / 4.0).cos());
        let tremor = TREMOR_M * (2.0 * std::f64::consts::PI * TREMOR_HZ * t).sin();
        let x = -0.003 + 0.015 * press + tremor;
        points += &format!("[{t}, {x}], ");
    }
    format!(
        r#"name = "moving-hand"
description = "Omega.7, Hunt-Crossley wall, hand pressing in and out every 4 s with an 8 Hz tremor, 60 s"
duration_s = {duration_s}
seed = 1

[device]
mass_kg = 0.285
damping_ns_per_m = 0.739
coulomb_n = 0.243

[initial]
position_m = -0.003
velocity_m_per_s = 0.0

[environment]
kind = "hunt-crossley"
stiffness = 5000.0
damping = 100.0
exponent = 1.5

[operator]
kind = "hand"
mass_kg = 0.1
damping_ns_per_m = 2.0
stiffness_n_per_m = 400.0
trajectory = [{points}]

[loop]
period_s = {period_s}
encoder_resolution_m = 1e-5
force_limit_n = 12.0
integrator = "exact"

[controller]
reference = "measured"
compensator = "foh"
boundary = "exact"

[metrics]
window_start_s = 4.0
window_end_s = 56.0
"#
    )
}

/// The moving-hand scenario (60 s) with `kind`.
pub fn moving_hand(kind: ControllerKind) -> Workload {
    let sc = ValidScenario::from_toml(&moving_hand_toml(), "moving-hand").expect("moving-hand scenario");
    single(format!("moving_hand_60s/{}", kind.as_str()), sc, kind)
}

/// A workload's name and how to set it up (set-up can be costly: the moving hand's
/// scenario file has an intent point per sample).
pub type Builder = (String, Box<dyn Fn() -> Workload>);

/// Every workload, in the order of docs/PERFORMANCE.md, not yet set up.
pub fn all() -> Vec<Builder> {
    let mut w: Vec<Builder> = vec![
        ("sweep_default".into(), Box::new(sweep_default)),
        ("faults_default".into(), Box::new(faults_default)),
    ];
    for kind in ControllerKind::ALL {
        w.push((format!("paper/{}", kind.as_str()), Box::new(move || paper(kind))));
    }
    for kind in ControllerKind::ALL {
        w.push((
            format!("moving_hand_60s/{}", kind.as_str()),
            Box::new(move || moving_hand(kind)),
        ));
    }
    w
}
