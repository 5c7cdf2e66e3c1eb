//! # haptic-iss-core
//!
//! `no_std`, allocation-free building blocks for stable haptic rendering with
//! input-to-state stability (ISS), after Kim & Lee, "Control of Haptic Systems
//! Based on Input-to-State Stability", IEEE Access 10, 2022.
//!
//! The data path reads in one direction:
//! [`device`] parameters → [`iss`] model (conditions I–IV, boundaries) →
//! [`controller`] implementations → the force to command.
//!
//! Sign convention used everywhere: the wall surface is at `x = 0`,
//! `position_m` is the *penetration* (positive inside the wall), and forces are
//! positive when they push the device out of the wall.
//!
//! Nothing in a controller step allocates or panics; invalid inputs inside a
//! step produce the documented safe output (see [`controller::Controller`]).
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub mod compensator;
pub mod controller;
pub mod controllers;
pub mod device;
pub mod environment;
pub mod error;
pub mod iss;
mod math;
pub mod multi_dof;
pub mod registry;
pub mod rng;
pub mod sampled;
pub mod weighted;

pub use compensator::Compensator;
pub use controller::{ActiveLimit, Controller, Diagnostics, Sample};
pub use device::{DeviceParams, SamplingPeriod};
pub use environment::{AnyEnvironment, Environment, HuntCrossley, LinearWall};
pub use error::ParamError;
pub use iss::{IssModel, RateBoundaryForm, StiffnessInterval};

/// Version of every JSON record the toolkit writes (CLI `--json`, JSON files, Python
/// dicts built from the same records). Each record's first key is `schema_version`;
/// it is raised when a key is renamed, removed or changes meaning (docs/SCHEMAS.md).
pub const SCHEMA_VERSION: u32 = 1;
