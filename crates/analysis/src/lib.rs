//! # haptic-iss-analysis
//!
//! Linear analysis of the sampled haptic loop of Kim & Lee (IEEE Access 2022):
//!
//! * [`mod@c2d`]: continuous-to-discrete conversion of any rational `G(s)`
//!   (`zoh`, `foh`, `tustin` with optional prewarp, `impulse`, `matched`;
//!   paper Table 2);
//! * [`freq`]: frequency responses and Bode data (paper Figs 6 and 8);
//! * [`compensator`]: `C(z)` as the inverse of a discretization, its causality
//!   and stability, and the exact Taylor coefficients `H'(0)`, `H''(0)` of
//!   `H(s) = ZOH·sampler·C(e^{sT})` (eq 33, docs/ERRATA.md item 3);
//! * [`budget`]: the largest stiffness of a device under the published passivity and
//!   stability conditions, the exact Z-width and the ISS certificates;
//! * [`zwidth`]: the exact discrete-time stability boundary (Z-width, Colgate &
//!   Brown 1994) of a linear spring–damper wall for pass-through, virtual
//!   coupling and the compensated spring of C2.
//!
//! Polynomials are coefficient vectors in descending powers (`scipy.signal`
//! convention); discrete denominators are normalised to a leading 1. SI units.
//!
//! # Absent limits
//!
//! "No limit" and "no stiffness at all" are opposite answers, and the `Option`s say
//! which one each function means:
//!
//! * the records (`limits`, `region`, `zwidth_report`, `certificates`): `Some(+∞)` is
//!   "unbounded" (serialised as the word), `None` is "none" (`null`), as core's
//!   `IssModel::alpha_n_per_m`;
//! * [`max_stable_stiffness_n_per_m`]: `None` is "stable up to the search cap",
//!   `Some(0.0)` "no positive stiffness is stable";
//! * [`Criterion::max_stiffness_n_per_m`] of the budget: `None` is "no limit", `Some(0.0)`
//!   "the criterion allows none".
//!
//! ```
//! use haptic_iss_analysis::{c2d, Method, TransferFunction};
//! let pade = TransferFunction::pade_sampler_hold(0.002).unwrap();
//! let h = c2d(&pade, 0.002, Method::Zoh).unwrap();
//! // Table 2: 0.86466/(z − 0.13534), pole e^{−2}.
//! assert!((h.den()[1] + (-2.0f64).exp()).abs() < 1e-12);
//! ```

pub mod budget;
pub mod c2d;
pub mod c2d_report;
pub mod certificates;
pub mod compensator;
pub mod error;
pub mod freq;
pub mod json;
pub mod limits;
pub mod poly;
pub mod region;
pub mod sampled;
pub mod tf;
pub mod zwidth;
pub mod zwidth_report;

pub use budget::{stiffness_budget, Budget, BudgetInput, Criterion, CriterionKind};
pub use c2d::{c2d, Method, COEFFICIENT_FORM_TOLERANCE};
pub use compensator::{design_compensator, hold_taylor, CompensatorReport, HoldTaylor};
pub use error::AnalysisError;
pub use freq::{bode, Bode};
pub use sampled::{sampled_certificate, SampledCertificateReport, SampledRatePoint};
pub use tf::{DiscreteTf, StateSpace, TransferFunction};
pub use zwidth::{
    max_stable_stiffness_for_wall_n_per_m, max_stable_stiffness_n_per_m, spectral_radius, VelocityEstimate, Wall,
    ZwidthLoop,
};

/// The README's example is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctest;
