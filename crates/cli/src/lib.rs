//! The `haptic-iss` command-line tool as a library: every subcommand is a module
//! of [`cmd`] with an `Args` struct (clap) and a `run` function, so that commands
//! can reuse each other (e.g. `reproduce` calls `region`) and tests can call them.

// `!(x > y)` is deliberate in input checks: it is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod args;
pub mod cmd;
pub mod error;
