//! # haptic-iss-study
//!
//! The studies built on the simulator (`haptic-iss-sim`), each one typed library call
//! that the CLI, Python and the report share:
//!
//! - [`paper`]: the paper's experiment (section V, Table 4, Figs 12/13) for every
//!   controller on the built-in `paper` scenario and its variants, compared with the
//!   printed figures ([`paper::reproduce`], `haptic-iss reproduce`), and its markdown
//!   ([`paper_markdown`]);
//! - [`hardware`]: the hypotheses about which implementation the paper's hardware ran,
//!   each simulated and ranked against the paper's observations;
//! - [`limits_check`]: the simulated check of the ISS certificates in the paper scenario
//!   and a linear-wall impact (`haptic-iss limits --simulate`);
//! - [`replay`]: a recorded trajectory through a controller, sample by sample
//!   (`haptic-iss replay`).
//!
//! The simulator itself — closed loop, scenarios, metrics, sweeps, fault matrices — is
//! `haptic-iss-sim`; this crate only composes its runs.
//!
//! ```
//! use haptic_iss_sim::ValidScenario;
//! use haptic_iss_study::hardware::hypotheses;
//!
//! let rows = hypotheses(&ValidScenario::builtin("paper").unwrap()).unwrap();
//! assert!(rows.len() > 1);
//! ```

pub mod hardware;
pub mod limits_check;
pub mod paper;
pub mod paper_markdown;
pub mod replay;

/// This crate's README examples, compiled and run as doctests so they cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
