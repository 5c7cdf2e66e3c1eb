//! The start-up analyses of `haptic-iss-analysis` for C: the exact Z-width of the loop a
//! controller renders a wall through ([`hiss_zwidth`], the CLI's `zwidth`), the
//! per-device stiffness budget ([`hiss_budget`], the CLI's `budget`) and the
//! sampled-loop certificate ([`hiss_sampled_certificate`], `limits --certificate
//! sampled`). Each is one call of the typed library function; this file only converts
//! the C structs and the library's `Option`s (no maths of its own).
//!
//! Limits that the library reports as absent are written as numbers: `INFINITY` for
//! "unbounded" (stable or certified up to the search cap of 10⁸ N/m, or no limit at
//! all) and 0 for "none" (no stiffness certified, or a certificate that does not
//! apply), each with a flag where both can occur. A stiffness limit of 0 fails closed
//! in a loop's clamp (`fmin(k, limit)` renders nothing), where `NaN` would pass every
//! stiffness (`fmin(k, NaN)` is `k`). `NaN` is kept for values that are not limits (a
//! margin, the rates of an uncertified stiffness, the coupling of another loop).

use super::{compensator, device_of, report, write_default, Failure, HissCompensator, HissDevice, HissStatus};
use super::{
    HISS_COMPENSATOR_CUSTOM, HISS_COMPENSATOR_EXACT_FOH, HISS_COMPENSATOR_NONE, HISS_COMPENSATOR_PAPER_ROUNDED,
};
use core::ffi::{c_char, CStr};
use haptic_iss_analysis::budget::{stiffness_budget, BudgetInput};
use haptic_iss_analysis::zwidth::STIFFNESS_SEARCH_CAP_N_PER_M;
use haptic_iss_analysis::zwidth_report::{loop_name, resolve_loop, row, ZwidthRequest};
use haptic_iss_analysis::{AnalysisError, CriterionKind, VelocityEstimate, Wall};
use haptic_iss_core::registry::{CompensatorKind, ControllerOption};
use haptic_iss_core::sampled::{Normalization, TransitionOptions};
use haptic_iss_core::SamplingPeriod;

/// The status and message of a library error (its message names the value and what
/// was expected).
pub(super) fn analysis_failure(e: AnalysisError) -> Failure {
    match e {
        AnalysisError::Param(p) => Failure::from(p),
        AnalysisError::Numerical(_) => Failure(HissStatus::Numerical, e.to_string()),
        other => Failure::invalid(other.to_string()),
    }
}

/// The wall damper `B` on the backward difference, or on its low-pass of cut-off `f_c`
/// (0: none); the library checks both values.
fn wall_of(damping_ns_per_m: f64, velocity_filter_hz: f64) -> Wall {
    Wall {
        damping_ns_per_m,
        velocity: if velocity_filter_hz == 0.0 {
            VelocityEstimate::BackwardDifference
        } else {
            VelocityEstimate::LowPass {
                cutoff_hz: velocity_filter_hz,
            }
        },
    }
}

/// `Some(k)` as `k`, `None` as `none`.
fn or(v: Option<f64>, none: f64) -> f64 {
    v.unwrap_or(none)
}

/// A named compensator as the C struct.
fn compensator_code(k: CompensatorKind) -> HissCompensator {
    HissCompensator {
        kind: match k {
            CompensatorKind::None => HISS_COMPENSATOR_NONE,
            CompensatorKind::Foh => HISS_COMPENSATOR_EXACT_FOH,
            CompensatorKind::FohRounded => HISS_COMPENSATOR_PAPER_ROUNDED,
        },
        zero: 0.0,
        den_z: 0.0,
        den_1: 0.0,
    }
}

// ---------------------------------------------------------------------------
// Z-width (docs/ANALYSIS.md §4)

/// What [`hiss_zwidth`] computes. Start from [`hiss_zwidth_request_default`] (the CLI's
/// and Python's defaults) and change what you need.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissZwidthRequest {
    /// NUL-terminated controller name whose loop renders the wall: `"passthrough"`,
    /// `"c1"`, `"c3"`, `"c4"` (the spring `k·x`), `"vc"` (the coupling), `"c2"`,
    /// `"c3-foh"`, `"c4-foh"` (`C(z)` in the force path, eq 32). The force-bounding and
    /// passivity controllers are not linear loops and are refused.
    pub controller: *const c_char,
    /// The device (its Coulomb friction is ignored: the loop is linear).
    pub device: HissDevice,
    /// Sampling period `T`, s (1e-6 ≤ T < 2).
    pub period_s: f64,
    /// `HISS_COMPENSATOR_NONE` for the uncompensated controllers; `EXACT_FOH` (the CLI's
    /// default) or `PAPER_ROUNDED` for `c2`, `c3-foh`, `c4-foh`. `CUSTOM` is refused,
    /// as by the CLI's and Python's `zwidth`.
    pub compensator: HissCompensator,
    /// `k_vc` of `"vc"`, N/m; 0 selects the core's passive default 0.995·2(b_d − b_vc)/T.
    /// Non-zero with another controller is refused.
    pub vc_stiffness_n_per_m: f64,
    /// `b_vc` of `"vc"`, N·s/m (≥ 0; 0 by default). Non-zero with another controller is refused.
    pub vc_damping_ns_per_m: f64,
    /// Wall damping `B` of `F = k·x + B·v̂`, N·s/m (finite; negative allowed for analysis).
    pub wall_damping_ns_per_m: f64,
    /// Cut-off of a first-order low-pass on the wall's velocity estimate `v̂`, Hz;
    /// 0 selects the raw backward difference (no filter).
    pub velocity_filter_hz: f64,
    /// Samples of computation delay between sampling and force output (0..=50; the ISS
    /// limits of the same loop are given up to 4).
    pub delay_samples: u32,
}

/// The exact Z-width of one loop (docs/ANALYSIS.md §4): the stable stiffnesses are the
/// interval `(0, max_stiffness_n_per_m)`, beside the ISS limits of the same loop.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissZwidth {
    /// False when no positive stiffness is stable (the library's "no interval"; then
    /// `max_stiffness_n_per_m` is 0).
    pub has_stable_interval: bool,
    /// Largest stable wall stiffness `k_max`, N/m (spectral radius of the closed loop
    /// `< 1` below it); `INFINITY` when stable up to `search_cap_n_per_m` ("unbounded").
    pub max_stiffness_n_per_m: f64,
    /// Upper end of the stiffness search, N/m (10⁸).
    pub search_cap_n_per_m: f64,
    /// `H'(0)` of hold, compensator and delay (eq 33, minus `D·T`), s.
    pub hprime_s: f64,
    /// True when the ISS certificates cover the delay (at most 4 samples); otherwise
    /// both ISS limits are 0.
    pub iss_certified: bool,
    /// `α` of the same loop (eq 25), N/m; `INFINITY` when unbounded, 0 when no
    /// stiffness satisfies conditions I–IV (or not certified).
    pub iss_alpha_n_per_m: f64,
    /// The condition-II limit of the same loop (eq 22), N/m; `INFINITY`/0 as above.
    pub iss_condition2_limit_n_per_m: f64,
    /// Colgate's `2b_d/T`, N/m.
    pub two_bd_over_t_n_per_m: f64,
    /// `k_vc` the loop used, N/m (`NaN` unless `"vc"`).
    pub vc_stiffness_n_per_m: f64,
    /// `b_vc` the loop used, N·s/m (`NaN` unless `"vc"`).
    pub vc_damping_ns_per_m: f64,
}

/// `0` as "not given" (the C spec's convention for optional values).
fn given(v: f64) -> Option<f64> {
    (v != 0.0).then_some(v)
}

/// Fills `out` with the defaults of `haptic-iss zwidth` and Python's `zwidth()`:
/// `"passthrough"`, the Omega.7 (0.285 kg, 0.739 N·s/m, 0.243 N), T = 2 ms, no
/// compensator, the passive default coupling, no wall damping, the backward
/// difference, no delay.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_zwidth_request_default(out: *mut HissZwidthRequest) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let r = ZwidthRequest::default();
            HissZwidthRequest {
                controller: c"passthrough".as_ptr(),
                device: r.device.into(),
                period_s: r.period.seconds(),
                compensator: compensator_code(r.compensator.unwrap_or_default()),
                vc_stiffness_n_per_m: r.vc_stiffness_n_per_m.unwrap_or(0.0),
                vc_damping_ns_per_m: r.vc_damping_ns_per_m.unwrap_or(0.0),
                wall_damping_ns_per_m: r.wall.damping_ns_per_m,
                velocity_filter_hz: match r.wall.velocity {
                    VelocityEstimate::LowPass { cutoff_hz } => cutoff_hz,
                    VelocityEstimate::BackwardDifference => 0.0,
                },
                delay_samples: r.delay_samples as u32,
            }
        })
    }
}

/// The exact discrete-time stability boundary (Z-width, Colgate & Brown 1994;
/// docs/ANALYSIS.md §4) of a spring–damper wall `F = k·x + B·v̂` rendered through the
/// loop of `request->controller`, and the ISS limits α (eq 25) and condition II (eq 22)
/// of the same loop with its delay (`H'(0) − D·T`): the main line of `haptic-iss
/// zwidth` and Python's `zwidth()` (`haptic_iss_analysis::zwidth_report::row`).
///
/// The device `m_d ẍ + b_d ẋ = −F` is discretised exactly with a zero-order hold; the
/// loop is stable at `k` iff the spectral radius of its closed-loop matrix is `< 1`,
/// searched on `k > 0` by a geometric scan and a bisection to 10⁻¹² relative width.
/// "Unbounded" (stable up to 10⁸ N/m) is `max_stiffness_n_per_m = INFINITY`; "no stable
/// stiffness" is `has_stable_interval = false` with `max_stiffness_n_per_m = 0`.
///
/// Returns `HISS_STATUS_UNKNOWN_KIND` for an unknown controller name and
/// `HISS_STATUS_INVALID_ARGUMENT` for a bad value or combination (the message names it,
/// e.g. `delay_samples = 51 is invalid, expected at most 50 samples`).
///
/// # Safety
/// `request` and `out` are NULL or valid; `request->controller` is NULL or
/// NUL-terminated; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_zwidth(
    request: *const HissZwidthRequest,
    out: *mut HissZwidth,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(r), false) = (request.as_ref(), out.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "request and out must not be NULL".into(),
                ));
            };
            let controller = super::kind_from(r.controller, "request.controller")?;
            let compensator = match r.compensator.kind {
                // None means none: refused by the library for the compensated controllers.
                HISS_COMPENSATOR_NONE => controller
                    .accepts(ControllerOption::Compensator)
                    .then_some(CompensatorKind::None),
                HISS_COMPENSATOR_EXACT_FOH => Some(CompensatorKind::Foh),
                HISS_COMPENSATOR_PAPER_ROUNDED => Some(CompensatorKind::FohRounded),
                HISS_COMPENSATOR_CUSTOM => {
                    return Err(Failure::invalid(
                        "compensator.kind = HISS_COMPENSATOR_CUSTOM is invalid for hiss_zwidth, expected \
                         HISS_COMPENSATOR_NONE (0), EXACT_FOH (1) or PAPER_ROUNDED (2), as the CLI's zwidth",
                    ))
                }
                other => {
                    return Err(Failure::invalid(format!(
                        "compensator.kind = {other} is invalid, expected HISS_COMPENSATOR_NONE (0), EXACT_FOH (1) \
                         or PAPER_ROUNDED (2)"
                    )))
                }
            };
            let req = ZwidthRequest {
                device: device_of(&r.device)?,
                period: SamplingPeriod::new(r.period_s)?,
                controller,
                compensator,
                vc_stiffness_n_per_m: given(r.vc_stiffness_n_per_m),
                vc_damping_ns_per_m: given(r.vc_damping_ns_per_m),
                delay_samples: r.delay_samples as usize,
                wall: wall_of(r.wall_damping_ns_per_m, r.velocity_filter_hz),
            };
            let (lp, comp, vc) = resolve_loop(&req).map_err(analysis_failure)?;
            let main = row(
                &loop_name(&lp, comp),
                &lp,
                &req.device,
                req.period,
                &req.wall,
                req.delay_samples,
            )
            .map_err(analysis_failure)?;
            let certified = req.delay_samples <= haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;
            out.write(HissZwidth {
                has_stable_interval: main.max_stiffness_n_per_m > 0.0,
                max_stiffness_n_per_m: main.max_stiffness_n_per_m,
                search_cap_n_per_m: STIFFNESS_SEARCH_CAP_N_PER_M,
                hprime_s: main.hprime_s,
                iss_certified: certified,
                iss_alpha_n_per_m: or(main.iss_alpha_n_per_m, 0.0),
                iss_condition2_limit_n_per_m: or(main.iss_condition2_limit_n_per_m, 0.0),
                two_bd_over_t_n_per_m: 2.0 * req.device.damping_ns_per_m() / req.period.seconds(),
                vc_stiffness_n_per_m: or(vc.map(|v| v.0), f64::NAN),
                vc_damping_ns_per_m: or(vc.map(|v| v.1), f64::NAN),
            });
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------
// Stiffness budget (docs/ANALYSIS.md, "The stiffness budget")

/// Budget criterion kind: passivity of the rendered wall.
pub const HISS_CRITERION_PASSIVITY: i32 = 0;
/// Budget criterion kind: asymptotic stability of the linear sampled loop.
pub const HISS_CRITERION_STABILITY: i32 = 1;
/// Budget criterion kind: a sufficient ISS certificate.
pub const HISS_CRITERION_CERTIFICATE: i32 = 2;

/// Capacity of [`HissBudget::criteria`] (the library lists at most 10 today).
pub const HISS_BUDGET_MAX_CRITERIA: usize = 16;
/// Capacity of the NUL-terminated names of [`HissBudget`] and [`HissBudgetCriterion`].
pub const HISS_NAME_LEN: usize = 32;

/// What [`hiss_budget`] computes. Start from [`hiss_budget_request_default`] (the CLI's
/// and Python's defaults) and change what you need.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissBudgetRequest {
    /// The device (`m_d`, `b_d`, `f_c`; the friction enters Abbott & Okamura's bound).
    pub device: HissDevice,
    /// Sampling period `T`, s (1e-6 ≤ T < 2).
    pub period_s: f64,
    /// C2's compensator `C(z)` in the force path, or `HISS_COMPENSATOR_NONE` (default).
    pub compensator: HissCompensator,
    /// Samples of computation delay (0..=50; the certificates up to 4).
    pub delay_samples: u32,
    /// Wall damping `B` of `F = K·x + B·v̂`, N·s/m (finite).
    pub wall_damping_ns_per_m: f64,
    /// Cut-off of a first-order low-pass on `v̂`, Hz; 0 selects the raw backward difference.
    pub velocity_filter_hz: f64,
    /// Encoder quantum `Δ`, m (≥ 0; 0: no quantization).
    pub encoder_quantum_m: f64,
}

/// One criterion of the stiffness budget.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissBudgetCriterion {
    /// NUL-terminated name: `"colgate-schenkel"`, `"gil-avello-rubio"`, `"hulin"`,
    /// `"abbott-okamura"`, `"exact-zwidth"`, `"iss-alpha"`, `"weighted-envelope"`,
    /// `"weighted-c3"`, `"sampled-loop"`, `"sampled-loop-c4-cap"` (docs/ANALYSIS.md, "The
    /// stiffness budget").
    pub name: [c_char; HISS_NAME_LEN],
    /// `HISS_CRITERION_PASSIVITY`, `_STABILITY` or `_CERTIFICATE`.
    pub kind: i32,
    /// Largest stiffness the criterion allows, N/m; `INFINITY` when the library reports
    /// no limit (for `exact-zwidth`: stable up to the search cap of 10⁸ N/m), 0 when it
    /// allows none (`iss-alpha` of a loop where no stiffness meets conditions I–IV, e.g.
    /// `b_d ≤ m_d·1 s⁻¹` without compensator).
    pub max_stiffness_n_per_m: f64,
}

/// The stiffness budget of a device (`haptic-iss budget`): every published criterion,
/// the exact Z-width and the ISS certificates, in the library's order, and the
/// recommended cap. The full record (conditions, sources, what each ignores) is
/// `haptic-iss budget --json`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissBudget {
    /// `"none"`, `"foh"`, `"foh-rounded"` or `"custom"`, NUL-terminated.
    pub compensator: [c_char; HISS_NAME_LEN],
    /// `H'(0)` of hold, compensator and delay used by the certificates, s.
    pub hprime_s: f64,
    /// Entries of `criteria` in use (5 to 10 today; criteria beyond depend on the delay
    /// and the wall: the certificates only up to 4 samples, the sampled loop only
    /// without wall damping or filter).
    pub criteria_count: usize,
    /// The criteria; `criteria[criteria_count..]` are zeroed.
    pub criteria: [HissBudgetCriterion; HISS_BUDGET_MAX_CRITERIA],
    /// Name of the criterion the recommended cap comes from; `""` when there is none.
    pub recommended_criterion: [c_char; HISS_NAME_LEN],
    /// The recommended cap, N/m; 0 when there is none (no certificate is confirmed).
    pub recommended_max_stiffness_n_per_m: f64,
    /// `k_zwidth/k_cap − 1`; `NaN` without a cap or when the exact loop is stable up to
    /// the search cap.
    pub recommended_margin_to_exact_zwidth: f64,
}

/// A `&str` as a NUL-terminated `char[N]`, truncated at `N − 1` bytes.
fn fixed_name<const N: usize>(s: &str) -> [c_char; N] {
    let mut out = [0 as c_char; N];
    for (o, b) in out.iter_mut().take(N.saturating_sub(1)).zip(s.bytes()) {
        *o = b as c_char;
    }
    out
}

/// Fills `out` with the defaults of `haptic-iss budget` and Python's `budget()`
/// (`BudgetInput::paper`): the Omega.7 (0.285 kg, 0.739 N·s/m, 0.243 N), T = 2 ms, no
/// compensator, no delay, no wall damping, the backward difference, no encoder quantum.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_budget_request_default(out: *mut HissBudgetRequest) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let b = BudgetInput::paper();
            let comp = CompensatorKind::ALL
                .iter()
                .copied()
                .find(|k| k.compensator() == b.compensator)
                .unwrap_or_default();
            HissBudgetRequest {
                device: b.device.into(),
                period_s: b.period.seconds(),
                compensator: compensator_code(comp),
                delay_samples: b.delay_samples as u32,
                wall_damping_ns_per_m: b.wall.damping_ns_per_m,
                velocity_filter_hz: match b.wall.velocity {
                    VelocityEstimate::LowPass { cutoff_hz } => cutoff_hz,
                    VelocityEstimate::BackwardDifference => 0.0,
                },
                encoder_quantum_m: b.encoder_quantum_m,
            }
        })
    }
}

/// The stiffness budget of a device (`haptic_iss_analysis::budget::stiffness_budget`;
/// `haptic-iss budget`, Python's `budget()`; docs/ANALYSIS.md, "The stiffness
/// budget"): the largest wall stiffness under Colgate & Schenkel's passivity condition
/// `b_d > KT/2 + |B|`, Gil, Avello & Rubio's `K < 2(b_d + B)/T`, Hulin et al.'s
/// `K < (b_d + B)/(T/2 + t_d)`, Abbott & Okamura's `K ≤ min(2b_d/T, 2f_c/Δ)`, the exact
/// Z-width, Kim & Lee's α (eqs 25 and 28), the weighted envelope `b_d/|H'(0)|` and the
/// sampled-loop certificate (docs/CERTIFICATE.md §10), with the recommended cap: the
/// largest certified stiffness that the exact Z-width confirms.
///
/// If the library ever lists more than `HISS_BUDGET_MAX_CRITERIA` criteria, the first
/// ones are written and `HISS_STATUS_BUFFER_TOO_SMALL` is returned.
///
/// # Safety
/// `request` and `out` are NULL or valid; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_budget(
    request: *const HissBudgetRequest,
    out: *mut HissBudget,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(r), false) = (request.as_ref(), out.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "request and out must not be NULL".into(),
                ));
            };
            let input = BudgetInput {
                device: device_of(&r.device)?,
                period: SamplingPeriod::new(r.period_s)?,
                delay_samples: r.delay_samples as usize,
                compensator: compensator(&r.compensator)?,
                wall: wall_of(r.wall_damping_ns_per_m, r.velocity_filter_hz),
                encoder_quantum_m: r.encoder_quantum_m,
            };
            let b = stiffness_budget(&input).map_err(analysis_failure)?;
            let empty = HissBudgetCriterion {
                name: [0; HISS_NAME_LEN],
                kind: 0,
                max_stiffness_n_per_m: 0.0,
            };
            let mut criteria = [empty; HISS_BUDGET_MAX_CRITERIA];
            for (slot, c) in criteria.iter_mut().zip(&b.criteria) {
                *slot = HissBudgetCriterion {
                    name: fixed_name(c.criterion),
                    kind: match c.kind {
                        CriterionKind::Passivity => HISS_CRITERION_PASSIVITY,
                        CriterionKind::Stability => HISS_CRITERION_STABILITY,
                        CriterionKind::Certificate => HISS_CRITERION_CERTIFICATE,
                    },
                    max_stiffness_n_per_m: or(c.max_stiffness_n_per_m, f64::INFINITY),
                };
            }
            let rec = &b.recommended;
            out.write(HissBudget {
                compensator: fixed_name(b.compensator),
                hprime_s: b.hprime_s,
                criteria_count: b.criteria.len().min(HISS_BUDGET_MAX_CRITERIA),
                criteria,
                recommended_criterion: fixed_name(rec.criterion.unwrap_or("")),
                recommended_max_stiffness_n_per_m: or(rec.max_stiffness_n_per_m, 0.0),
                recommended_margin_to_exact_zwidth: or(rec.margin_to_exact_zwidth, f64::NAN),
            });
            if b.criteria.len() > HISS_BUDGET_MAX_CRITERIA {
                return Err(Failure(
                    HissStatus::BufferTooSmall,
                    format!(
                        "the budget has {} criteria, HISS_BUDGET_MAX_CRITERIA = {HISS_BUDGET_MAX_CRITERIA} were written",
                        b.criteria.len()
                    ),
                ));
            }
            Ok(())
        })
    }
}

/// A static NUL-terminated name of a `HissBudgetCriterion.kind` (`"passivity"`,
/// `"stability"`, `"certificate"`; `"unknown"` for other codes).
#[no_mangle]
pub extern "C" fn hiss_criterion_kind_name(kind: i32) -> *const c_char {
    let s: &CStr = match kind {
        HISS_CRITERION_PASSIVITY => c"passivity",
        HISS_CRITERION_STABILITY => c"stability",
        HISS_CRITERION_CERTIFICATE => c"certificate",
        _ => c"unknown",
    };
    s.as_ptr()
}

// ---------------------------------------------------------------------------
// Sampled-loop certificate (docs/CERTIFICATE.md §10)

/// Sampled-loop certificate normalisation `β = 1`: the energy over `k/K` (default).
pub const HISS_NORMALIZATION_ENERGY_PER_STIFFNESS: i32 = 0;
/// Sampled-loop certificate normalisation `β = 0`: the loop's energy at `k`.
pub const HISS_NORMALIZATION_ENERGY: i32 = 1;

/// The sampled-loop certificate of one loop (docs/CERTIFICATE.md §10).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissSampledCertificate {
    /// Largest frozen stiffness certified, N/m; `INFINITY` when every stiffness up to
    /// 10⁸ N/m is, 0 when none is.
    pub static_limit_n_per_m: f64,
    /// The exact Z-width of the same loop (no wall damping), N/m; `INFINITY` when stable
    /// up to 10⁸ N/m.
    pub zwidth_n_per_m: f64,
    /// The decrease `μ` per sample of the transition test.
    pub decrease: f64,
}

/// The certified one-sample rate range at one stiffness.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissSampledRate {
    /// `k`, N/m.
    pub stiffness_n_per_m: f64,
    /// False where `k` itself is not certified (then both rates are `NaN`).
    pub certified: bool,
    /// `(k_down − k)/T`, N/(m·s), ≤ 0: the fastest certified decrease.
    pub min_rate_n_per_m_s: f64,
    /// `(k_up − k)/T`, N/(m·s): the fastest certified increase.
    pub max_rate_n_per_m_s: f64,
}

/// The sampled-loop certificate (`haptic_iss_analysis::sampled::sampled_certificate`;
/// `haptic-iss limits --certificate sampled`, Python's `sampled_certificate()`;
/// docs/CERTIFICATE.md §10): the largest frozen stiffness for which the discrete
/// Lyapunov equation of the sampled loop (device, hold, compensator, `delay_samples` ≤ 4)
/// is solvable, beside the exact Z-width of the same loop, and the certified one-sample
/// rate range at each of the `count` stiffnesses `stiffness_n_per_m[i]` (finite, ≥ 0),
/// written to `rates[i]`. With `count` = 0 both arrays may be NULL and only `out` is
/// written. `normalization` is `HISS_NORMALIZATION_*` (the decrease `μ` is the
/// library's default, 0.5).
///
/// # Safety
/// `device`, `compensator` and `out` are NULL or valid; `stiffness_n_per_m` and `rates`
/// are NULL or valid for `count` elements; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_sampled_certificate(
    device: *const HissDevice,
    period_s: f64,
    compensator: *const HissCompensator,
    delay_samples: u32,
    normalization: i32,
    stiffness_n_per_m: *const f64,
    rates: *mut HissSampledRate,
    count: usize,
    out: *mut HissSampledCertificate,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(d), Some(c), false) = (device.as_ref(), compensator.as_ref(), out.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "device, compensator and out must not be NULL".into(),
                ));
            };
            if count > 0 && (stiffness_n_per_m.is_null() || rates.is_null()) {
                return Err(Failure(
                    HissStatus::NullPointer,
                    format!("stiffness_n_per_m and rates must not be NULL with count = {count}"),
                ));
            }
            let normalization = match normalization {
                HISS_NORMALIZATION_ENERGY_PER_STIFFNESS => Normalization::EnergyPerStiffness,
                HISS_NORMALIZATION_ENERGY => Normalization::Energy,
                other => {
                    return Err(Failure::invalid(format!(
                        "normalization = {other} is invalid, expected HISS_NORMALIZATION_ENERGY_PER_STIFFNESS (0) \
                         or ENERGY (1)"
                    )))
                }
            };
            let ks: &[f64] = if count == 0 {
                &[]
            } else {
                core::slice::from_raw_parts(stiffness_n_per_m, count)
            };
            let options = TransitionOptions {
                normalization,
                ..TransitionOptions::default()
            };
            let r = haptic_iss_analysis::sampled::sampled_certificate(
                device_of(d)?,
                SamplingPeriod::new(period_s)?,
                self::compensator(c)?,
                delay_samples as usize,
                options,
                ks,
            )
            .map_err(analysis_failure)?;
            if count > 0 {
                let dst = core::slice::from_raw_parts_mut(rates, count);
                for (o, p) in dst.iter_mut().zip(&r.rate_boundary) {
                    *o = HissSampledRate {
                        stiffness_n_per_m: p.stiffness_n_per_m,
                        certified: p.max_rate_n_per_m_s.is_some() && p.min_rate_n_per_m_s.is_some(),
                        min_rate_n_per_m_s: or(p.min_rate_n_per_m_s, f64::NAN),
                        max_rate_n_per_m_s: or(p.max_rate_n_per_m_s, f64::NAN),
                    };
                }
            }
            out.write(HissSampledCertificate {
                static_limit_n_per_m: or(r.static_limit_n_per_m, f64::INFINITY),
                zwidth_n_per_m: or(r.zwidth_n_per_m, f64::INFINITY),
                decrease: r.decrease,
            });
            Ok(())
        })
    }
}
