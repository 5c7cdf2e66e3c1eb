//! # haptic-iss-sim
//!
//! Closed-loop simulator of a sampled-data haptic system (see `docs/SIMULATOR.md`):
//! the device (mass, damping, Coulomb friction with stick–slip) is propagated
//! **exactly** between samples ([`plant`]), the loop models the sampler, encoder,
//! velocity estimate, zero-order hold and saturation with fault-injection knobs
//! ([`run`]), the operator is a force source or a hand impedance ([`operator`]),
//! and every run yields force-error, energy and stability metrics ([`metrics`]).
//! Scenarios are TOML files ([`scenario`]); the paper's is built in. Devices can be
//! read from and saved to their own TOML files ([`device_file`]).
//!
//! The data path reads one way: scenario → set-up → loop (plant, operator,
//! environment, any [`haptic_iss_core::Controller`]) → metrics.
//!
//! ```
//! use haptic_iss_core::controllers::{AnyController, ControllerKind};
//! use haptic_iss_sim::{scenario::ValidScenario, run::simulate};
//!
//! let sc = ValidScenario::builtin("paper").unwrap();
//! let mut c2 = AnyController::from_spec(&sc.controller_spec(ControllerKind::C2).unwrap()).unwrap();
//! let out = simulate(&sc.setup, &mut c2, false);
//! assert!(out.metrics.force_rmse_n < 2.0);
//! ```

pub mod cache;
pub mod device_file;
pub mod faults;
pub mod metrics;
pub mod monitor;
pub mod operator;
pub mod plant;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod study;
pub mod sweep;

pub use cache::ControllerCache;
pub use faults::{run_fault_matrix, Fault, FaultMatrixReport, FaultMatrixRequest, FaultSizes};
pub use metrics::{Metrics, Verdict};
pub use monitor::{certificate_loop, CertificateMonitor, MonitorReport};
pub use run::{simulate, simulate_any, simulate_reference, LoopConfig, Outcome, Setup, TraceRow};
pub use scenario::{Scenario, ScenarioError, ValidScenario};

/// The README's Rust examples, compiled and run as doctests so they cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
pub use study::{RunRecord, StudyError};
pub use sweep::{run_sweep, SweepReport, SweepRequest};
