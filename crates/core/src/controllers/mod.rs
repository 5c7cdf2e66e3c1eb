//! Every controller of the toolkit, behind [`Controller`](crate::Controller).
//!
//! | name | what | paper |
//! |---|---|---|
//! | [`PassThrough`] | `F = F_e`, no control (the unstable reference) | – |
//! | [`IssController::c1`] | rate limit + α cap | eqs 26–30 |
//! | [`IssController::c2`] | FOH-inverse compensator + rate limit | eqs 31–39 |
//! | [`IssController::c3`] | C1 on the weighted certificate | docs/CERTIFICATE.md |
//! | [`VirtualCoupling`] | spring–damper coupling to a proxy | eq 43 |
//! | [`Fba`] | force bound from the observed energy with device damping | ref \[9\], `docs/BASELINES.md` |
//! | [`Tdpa`] | passivity observer + variable-damper controller (textbook or held-force, [`TdpaVariant`]) | ref \[4\], `docs/BASELINES.md` |

mod any;
mod c3;
mod c4;
mod fba;
mod iss_limiter;
mod passthrough;
mod tdpa;
mod virtual_coupling;

pub use any::{AnyController, ControllerKind, ControllerSpec, WithController};
pub use c3::{c3_lambda_per_s, C3_STATIC_FRACTION};
pub use c4::{C4Config, C4, C4_MAX_RUNGS_PER_STEP};
pub use fba::{Fba, FbaConfig, FbaMemory, PAPER_DAMPING_SCALE};
pub use iss_limiter::{IssController, IssControllerConfig, RateReference, RateStart};
pub use passthrough::PassThrough;
pub use tdpa::{held_damper_limit, EnergyPairing, EnergyReference, Tdpa, TdpaConfig, TdpaVariant, MAX_WINDOW_SAMPLES};
pub use virtual_coupling::{
    checked_coupling_stiffness, VirtualCoupling, VirtualCouplingConfig, MIN_COUPLING_STIFFNESS_N_PER_M,
};
