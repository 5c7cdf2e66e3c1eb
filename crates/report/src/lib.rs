//! # haptic-iss-report
//!
//! What every front-end of haptic-iss writes, shared so that the CLI (and any other
//! front-end) produces the same files from the same library records:
//!
//! - [`io`]: output files written whole or not at all (temporary file, sync, rename),
//!   sets of them renamed together ([`io::all_or_none`]),
//!   JSON and CSV;
//! - [`chart`]: line charts and heat maps (PNG or SVG by extension);
//! - [`bode`]: Bode figures (paper Figs 6 and 8) and logarithmic line charts;
//! - [`device`]: the device files of identified devices.
//!
//! Figures are drawn in memory with plotters and written through [`io::write_atomic`].

// `!(x > y)` is deliberate in range checks: it is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bode;
pub mod chart;
pub mod device;
mod fonts;
pub mod io;
pub mod region;
pub mod replay;
pub mod study;
pub mod trace;
pub mod zwidth;
