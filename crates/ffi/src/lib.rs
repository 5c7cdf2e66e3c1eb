//! # haptic-iss-ffi
//!
//! The C ABI of haptic-iss, for haptic loops written in C or C++ (CHAI3D, the Force
//! Dimension SDK, ROS). The header `include/haptic_iss.h` is generated from this file
//! by cbindgen and committed; a test fails when it is stale.
//!
//! # Conventions
//!
//! - **Opaque handles**: [`HissController`] (one axis) and [`HissMultiAxis3`] (three
//!   axes) are created by `*_new`, used by `*_step`, `*_reset`, `*_diagnostics` and
//!   freed by `*_destroy`. A handle is used by one thread at a time.
//! - **Status codes**: every function that can fail returns a [`HissStatus`]; `HISS_STATUS_OK`
//!   is 0. Creation functions also write a NUL-terminated message naming the bad value
//!   and what was expected into `err` (`err_len` bytes, truncated; `err` may be NULL).
//! - **No panic crosses the boundary**: every entry point runs under `catch_unwind` and
//!   reports `HISS_STATUS_PANIC` instead (none is expected).
//! - **Handles are checked**: a NULL, misaligned or foreign pointer gives
//!   `HISS_STATUS_NULL_POINTER` or `HISS_STATUS_INVALID_HANDLE` (a destroyed handle is
//!   caught as long as its memory was not reused; do not rely on it).
//! - **Controllers are chosen by name** (`"c1"`, `"c2"`, `"vc"`, `"passthrough"`, and
//!   every kind added to the toolkit later): a new kind needs no new C function. List
//!   them with [`hiss_controller_kind_count`] / [`hiss_controller_kind_name`].
//! - **Optional inputs** are 0 for "not given" where 0 is not a valid value (a virtual
//!   coupling's stiffness, a velocity filter's cut-off), and `NAN` where it is
//!   ([`HissIdentifyOptions`]: no stick detection, no high-pass).
//! - Step functions never allocate; the real-time loop calls only `*_step`.
//!
//! Units are SI (m, s, N, kg). Sign convention: penetration positive inside the wall,
//! forces positive pushing out (see `haptic_iss_core`).
#![warn(missing_docs)]

use core::ffi::{c_char, CStr};
use haptic_iss_core::controllers::{
    AnyController, ControllerKind, ControllerSpec, RateReference, RateStart, TdpaVariant,
};
use haptic_iss_core::iss::virtual_coupling_limit;
use haptic_iss_core::multi_dof::{MultiAxis, VectorSample};
use haptic_iss_core::sampled::LadderOptions;
use haptic_iss_core::{
    ActiveLimit, AnyEnvironment, Compensator, Controller, DeviceParams, Diagnostics, HuntCrossley, IssModel,
    LinearWall, RateBoundaryForm, Sample, SamplingPeriod,
};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod analysis;
mod frequency;
mod identify;
mod plugin;
mod runtime;
mod simulate;
pub use analysis::*;
pub use frequency::*;
pub use identify::*;
pub use plugin::{load_device_plugin, HissDevicePluginFn, PluginDevice, HISS_DEVICE_PLUGIN_SYMBOL};
pub use runtime::*;
pub use simulate::*;

/// Result of every fallible call. `HISS_STATUS_OK` (0) is success.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HissStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL.
    NullPointer = 1,
    /// A handle pointer does not point to a live handle of the expected type.
    InvalidHandle = 2,
    /// A parameter is out of range (the message names it and what was expected).
    InvalidArgument = 3,
    /// The controller kind name is not known (the message lists the known ones).
    UnknownKind = 4,
    /// A buffer is too small: a name was truncated to it, or (for arrays) nothing but the
    /// size needed was written (each function says which).
    BufferTooSmall = 5,
    /// An internal panic was caught (a bug: please report it).
    Panic = 6,
    /// An analysis failed numerically (an iteration did not converge or gave a
    /// non-finite value; the message says where).
    Numerical = 7,
}

/// No compensator (`H'(0) = −T/2`, eq 4). Only valid for the ISS limits, not for C2.
pub const HISS_COMPENSATOR_NONE: i32 = 0;
/// The exact inverse of the FOH discretization of `1/(T/2·s + 1)` (`H'(0) = 0`; paper Table 2).
pub const HISS_COMPENSATOR_EXACT_FOH: i32 = 1;
/// The paper's rounded `(z − 0.13)/(0.57z + 0.30)` (eq 32; `H'(0) = −5.75e-3·T`, docs/ERRATA.md §3).
pub const HISS_COMPENSATOR_PAPER_ROUNDED: i32 = 2;
/// User coefficients `(z − zero)/(den_z·z + den_1)`.
pub const HISS_COMPENSATOR_CUSTOM: i32 = 3;

/// Rate limit from the measured `k_dis(n−1)` (the paper's reading; default).
pub const HISS_REFERENCE_MEASURED: i32 = 0;
/// Rate limit from the rendered `k_c(n−1)`.
pub const HISS_REFERENCE_RENDERED: i32 = 1;

/// The exact upper root of the condition-III quadratic (default).
pub const HISS_BOUNDARY_EXACT: i32 = 0;
/// The paper's eq 37 form (the `k̇²` term dropped).
pub const HISS_BOUNDARY_LINEARISED: i32 = 1;
/// The numeric eqs 41/42 as printed: the Omega.7 at `T = 2 ms` without delay only (any
/// other loop is refused, naming the value that differs).
pub const HISS_BOUNDARY_PRINTED: i32 = 2;

/// C1/C2's `k(n−1)` at contact onset is 0: the contact starts from free space (default;
/// the paper's `k(0) = 0`).
pub const HISS_RATE_START_ZERO: i32 = 0;
/// C1/C2's `k(n−1)` at contact onset is the first contact sample's own `k_dis`.
pub const HISS_RATE_START_FIRST_CONTACT: i32 = 1;

/// TDPA's passivity observer and controller as printed by Hannaford & Ryu (2002) (default).
pub const HISS_TDPA_TEXTBOOK: i32 = 0;
/// TDPA on the held force × displacement, `α ≤ m_d/T` (docs/BASELINES.md).
pub const HISS_TDPA_HELD_FORCE: i32 = 1;

/// Hunt–Crossley contact `F = k_e xⁿ + b_e xⁿ ẋ` (eq 44).
pub const HISS_ENVIRONMENT_HUNT_CROSSLEY: i32 = 0;
/// Linear spring–damper wall `F = k x + b ẋ`.
pub const HISS_ENVIRONMENT_LINEAR: i32 = 1;

/// Device model of eq 40: `F = m_d ẍ + b_d ẋ + f_c·sgn(ẋ)`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissDevice {
    /// Mass `m_d`, kg (> 0).
    pub mass_kg: f64,
    /// Viscous damping `b_d`, N·s/m (> 0).
    pub damping_ns_per_m: f64,
    /// Coulomb friction `f_c`, N (≥ 0).
    pub coulomb_n: f64,
}

/// A compensator choice `C(z)` for C2 and the ISS limits.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissCompensator {
    /// One of `HISS_COMPENSATOR_*`.
    pub kind: i32,
    /// `zero` of `(z − zero)/(den_z·z + den_1)` (`HISS_COMPENSATOR_CUSTOM` only). Each
    /// coefficient is at most 1e6 in size, `zero` ≠ 1 and the pole `−den_1/den_z`
    /// inside the unit circle.
    pub zero: f64,
    /// `den_z` (custom only).
    pub den_z: f64,
    /// `den_1` (custom only).
    pub den_1: f64,
}

/// An environment model (used by virtual coupling's proxy).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissEnvironment {
    /// One of `HISS_ENVIRONMENT_*`.
    pub kind: i32,
    /// `k_e` (N/mⁿ) or `k` (N/m).
    pub stiffness: f64,
    /// `b_e` (N·s/mⁿ⁺¹) or `b` (N·s/m).
    pub damping: f64,
    /// Hunt–Crossley exponent `n`, from 0.1 to 10 (ignored for the linear wall).
    pub exponent: f64,
}

/// Everything needed to build any controller. Start from
/// [`hiss_controller_spec_default`] and change what you need; fields a kind does not
/// use are ignored.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissControllerSpec {
    /// NUL-terminated kind name: `"passthrough"`, `"c1"`, `"c2"`, `"vc"`, … (see
    /// [`hiss_controller_kind_name`]). Only read during creation.
    pub kind: *const c_char,
    /// The device the controller is designed for.
    pub device: HissDevice,
    /// Sampling period `T`, s (1e-6 ≤ T < 2).
    pub period_s: f64,
    /// Compensator of C2 (`HISS_COMPENSATOR_NONE` is rejected for C2).
    pub compensator: HissCompensator,
    /// `HISS_REFERENCE_*` (C1/C2).
    pub reference: i32,
    /// `HISS_BOUNDARY_*` (C1/C2).
    pub boundary_form: i32,
    /// Saturation of the commanded force, N (> 0; `INFINITY` for none).
    pub force_limit_n: f64,
    /// Virtual coupling damping `b_vc`, N·s/m (≥ 0).
    pub vc_damping_ns_per_m: f64,
    /// Virtual coupling stiffness, N/m; 0 selects the passive default 0.995·2(b_d − b_vc)/T.
    pub vc_stiffness_n_per_m: f64,
    /// The environment virtual coupling's proxy lives in.
    pub environment: HissEnvironment,
    /// Samples of computation delay of the loop the controller runs in (0..=4):
    /// C1's α, C2's and C3's caps use `H'(0) − D·T`, C4's ladder is built for it.
    pub delay_samples: u32,
    /// Encoder resolution of the loop, m (0: not modelled): C4 keeps its cap where the
    /// quantisation noise stays small (docs/CERTIFICATE.md, "Encoder noise").
    pub encoder_resolution_m: f64,
    /// Relative error of `m_d` and `b_d` C4's ladder is checked for, in [0, 0.5).
    pub model_tolerance: f64,
    /// `HISS_RATE_START_*`: C1/C2's `k(n−1)` at contact onset.
    pub rate_start: i32,
    /// FBA's damping scale `β` of (B1), in (0, 1] (docs/BASELINES.md).
    pub fba_damping_scale: f64,
    /// `HISS_TDPA_*`: which passivity observer and controller TDPA runs.
    pub tdpa_variant: i32,
    /// How far C4's top rung sits below the static limit of the device set, in [0, 1).
    pub cap_margin: f64,
}

/// One sample of the loop (1 DOF).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HissSample {
    /// Penetration into the wall, m (positive inside).
    pub position_m: f64,
    /// Velocity, m/s (positive moving into the wall).
    pub velocity_m_per_s: f64,
    /// Environment force at the penetration, N (positive pushing out).
    pub env_force_n: f64,
}

/// One sample of a 3-axis loop: per-axis penetration, velocity and environment force.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HissSample3 {
    /// Penetration vector, m.
    pub penetration_m: [f64; 3],
    /// Velocity vector, m/s.
    pub velocity_m_per_s: [f64; 3],
    /// Environment force vector, N.
    pub env_force_n: [f64; 3],
}

/// What happened in the last step.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissDiagnostics {
    /// In contact at this step.
    pub in_contact: bool,
    /// Measured `k_dis(n) = F_e/x_h` (eq 1), N/m.
    pub displayed_stiffness_n_per_m: f64,
    /// Rendered `k_c(n)`, N/m.
    pub rendered_stiffness_n_per_m: f64,
    /// The limit `max k(n)` (eqs 27–29 / 38), N/m; `INFINITY` when none.
    pub max_stiffness_n_per_m: f64,
    /// Which limit shaped the output; name it with [`hiss_active_limit_name`].
    pub active_limit: i32,
    /// `F_c = k_c·x_h` before the compensator, N.
    pub uncompensated_force_n: f64,
    /// The commanded force, N.
    pub force_n: f64,
    /// Energy of a passivity observer, J (0 without one).
    pub observed_energy_j: f64,
    /// Steps so far whose input or result was non-finite, or whose position (or, where
    /// read, velocity) was beyond 1e3 m (1e6 m/s): previous force held.
    pub nonfinite_inputs: u64,
}

/// ISS limits of one device, period and compensator (Table 1; eqs 22 and 25).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissLimits {
    /// `H'(0)` of the sampler, hold and compensator (eq 33), s.
    pub hprime_s: f64,
    /// `α` (eq 25), N/m; `INFINITY` when there is no static cap, 0 when no stiffness
    /// satisfies conditions I–IV at all (e.g. `b_d ≤ m_d·1 s⁻¹`).
    pub alpha_n_per_m: f64,
    /// Condition-II limit (eq 22), N/m; `INFINITY` when no stiffness is too stiff, 0
    /// when none satisfies it.
    pub condition2_limit_n_per_m: f64,
    /// Virtual coupling passivity bound `2b_d/T` (eq 43, `b_vc = 0`), N/m.
    pub vc_limit_n_per_m: f64,
}

const CONTROLLER_MAGIC: u64 = 0x4849_5353_4354_524C; // "HISSCTRL"
const MULTI_MAGIC: u64 = 0x4849_5353_4D55_4C33; // "HISSMUL3"

/// Opaque handle of one controller (create with [`hiss_controller_new`]).
///
/// `repr(C)` keeps `magic` at offset 0, which the handle check reads before anything
/// else: without it the compiler may place the word after the controller.
#[repr(C)]
pub struct HissController {
    magic: u64,
    inner: AnyController,
}

/// Opaque handle of three per-axis controllers (create with [`hiss_multi_axis_new`]).
#[repr(C)]
pub struct HissMultiAxis3 {
    magic: u64,
    inner: MultiAxis<AnyController, 3>,
}

// ---------------------------------------------------------------------------
// Helpers (not exported)

/// Runs `f`, turning a panic into `HissStatus::Panic`.
fn guard(f: impl FnOnce() -> HissStatus) -> HissStatus {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(HissStatus::Panic)
}

/// The body of every `*_default` function: `HISS_STATUS_NULL_POINTER` when `out` is
/// NULL, else `value()` written to it, under [`guard`].
///
/// # Safety
/// `out` is NULL or valid for writes.
unsafe fn write_default<T>(out: *mut T, value: impl FnOnce() -> T) -> HissStatus {
    guard(|| {
        if out.is_null() {
            return HissStatus::NullPointer;
        }
        let v = value();
        // SAFETY: non-null; validity is the caller's contract.
        unsafe { out.write(v) };
        HissStatus::Ok
    })
}

/// Writes `msg` NUL-terminated into `err[..len]`, truncated at a UTF-8 boundary.
///
/// # Safety
/// `err` is NULL or valid for `len` bytes of writes.
unsafe fn write_str(err: *mut c_char, len: usize, msg: &str) -> bool {
    if err.is_null() || len == 0 {
        return msg.is_empty();
    }
    let mut n = msg.len().min(len - 1);
    while !msg.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: the caller guarantees `len` writable bytes; n + 1 <= len.
    unsafe {
        core::ptr::copy_nonoverlapping(msg.as_ptr().cast::<c_char>(), err, n);
        *err.add(n) = 0;
    }
    n == msg.len()
}

/// An error: its status and message.
struct Failure(HissStatus, String);

impl Failure {
    fn invalid(msg: impl Into<String>) -> Self {
        Failure(HissStatus::InvalidArgument, msg.into())
    }
}

impl From<haptic_iss_core::ParamError> for Failure {
    fn from(e: haptic_iss_core::ParamError) -> Self {
        Failure::invalid(format!(
            "{} = {} is invalid, expected {}",
            e.field,
            haptic_iss_core::error::ShortFloat(e.value),
            e.expected
        ))
    }
}

/// Runs a fallible creation step and reports its error through `err`.
///
/// # Safety
/// As [`write_str`].
unsafe fn report(err: *mut c_char, err_len: usize, f: impl FnOnce() -> Result<(), Failure>) -> HissStatus {
    let status = guard(|| match f() {
        Ok(()) => {
            // SAFETY: forwarded from the caller.
            unsafe { write_str(err, err_len, "") };
            HissStatus::Ok
        }
        Err(Failure(status, msg)) => {
            // SAFETY: forwarded from the caller.
            unsafe { write_str(err, err_len, &msg) };
            status
        }
    });
    if status == HissStatus::Panic {
        // SAFETY: forwarded from the caller.
        unsafe { write_str(err, err_len, "internal panic caught at the C boundary") };
    }
    status
}

fn kind_names() -> String {
    ControllerKind::ALL
        .iter()
        .map(|k| k.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The controller kind a NUL-terminated name gives (`field` names it in the message).
///
/// # Safety
/// `name` is NULL or a NUL-terminated string.
unsafe fn kind_from(name: *const c_char, field: &str) -> Result<ControllerKind, Failure> {
    if name.is_null() {
        return Err(Failure(
            HissStatus::NullPointer,
            format!("{field} is NULL, expected a kind name"),
        ));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    let name = unsafe { CStr::from_ptr(name) };
    let name = name.to_str().map_err(|_| {
        Failure(
            HissStatus::UnknownKind,
            format!("{field} is not UTF-8, expected one of {}", kind_names()),
        )
    })?;
    ControllerKind::parse(name).ok_or_else(|| {
        Failure(
            HissStatus::UnknownKind,
            format!("{field} = \"{name}\" is unknown, expected one of {}", kind_names()),
        )
    })
}

fn device_of(d: &HissDevice) -> Result<DeviceParams, Failure> {
    Ok(DeviceParams::new(d.mass_kg, d.damping_ns_per_m, d.coulomb_n)?)
}

impl From<DeviceParams> for HissDevice {
    fn from(d: DeviceParams) -> Self {
        Self {
            mass_kg: d.mass_kg(),
            damping_ns_per_m: d.damping_ns_per_m(),
            coulomb_n: d.coulomb_n(),
        }
    }
}

fn compensator(c: &HissCompensator) -> Result<Option<Compensator>, Failure> {
    match c.kind {
        HISS_COMPENSATOR_NONE => Ok(None),
        HISS_COMPENSATOR_EXACT_FOH => Ok(Some(Compensator::exact_foh_inverse())),
        HISS_COMPENSATOR_PAPER_ROUNDED => Ok(Some(Compensator::paper_rounded())),
        HISS_COMPENSATOR_CUSTOM => Ok(Some(Compensator::new(c.zero, c.den_z, c.den_1)?)),
        other => Err(Failure::invalid(format!(
            "compensator.kind = {other} is invalid, expected HISS_COMPENSATOR_NONE (0), EXACT_FOH (1), \
             PAPER_ROUNDED (2) or CUSTOM (3)"
        ))),
    }
}

fn environment(e: &HissEnvironment) -> Result<AnyEnvironment, Failure> {
    // The core's field names (`hunt_crossley.stiffness`, `stiffness_n_per_m`) as this
    // struct's (`environment.stiffness`).
    let named = |p: haptic_iss_core::ParamError| {
        let field = match p.field {
            f if f.contains("stiffness") => "environment.stiffness",
            f if f.contains("damping") => "environment.damping",
            f if f.contains("exponent") => "environment.exponent",
            f => f,
        };
        Failure::from(haptic_iss_core::ParamError { field, ..p })
    };
    match e.kind {
        HISS_ENVIRONMENT_HUNT_CROSSLEY => Ok(AnyEnvironment::HuntCrossley(
            HuntCrossley::new(e.stiffness, e.damping, e.exponent).map_err(named)?,
        )),
        HISS_ENVIRONMENT_LINEAR => Ok(AnyEnvironment::Linear(
            LinearWall::new(e.stiffness, e.damping).map_err(named)?,
        )),
        other => Err(Failure::invalid(format!(
            "environment.kind = {other} is invalid, expected HISS_ENVIRONMENT_HUNT_CROSSLEY (0) or LINEAR (1)"
        ))),
    }
}

/// The core spec a C spec describes.
///
/// # Safety
/// `spec.kind` is NULL or a NUL-terminated string.
unsafe fn core_spec(spec: &HissControllerSpec) -> Result<ControllerSpec, Failure> {
    // SAFETY: forwarded from the caller.
    let kind = unsafe { kind_from(spec.kind, "spec.kind") }?;
    let mut out = ControllerSpec::paper(kind);
    out.device = device_of(&spec.device)?;
    out.period = SamplingPeriod::new(spec.period_s)?;
    match compensator(&spec.compensator)? {
        Some(c) => out.compensator = c,
        None if kind == ControllerKind::C2 => {
            return Err(Failure::invalid(
                "compensator.kind = HISS_COMPENSATOR_NONE is invalid for c2, expected a compensator",
            ))
        }
        None => {}
    }
    out.reference = match spec.reference {
        HISS_REFERENCE_MEASURED => RateReference::Measured,
        HISS_REFERENCE_RENDERED => RateReference::Rendered,
        other => {
            return Err(Failure::invalid(format!(
                "reference = {other} is invalid, expected HISS_REFERENCE_MEASURED (0) or RENDERED (1)"
            )))
        }
    };
    out.boundary_form = boundary_form(spec.boundary_form)?;
    out.force_limit_n = spec.force_limit_n;
    out.vc_damping_ns_per_m = spec.vc_damping_ns_per_m;
    out.vc_stiffness_n_per_m = (spec.vc_stiffness_n_per_m != 0.0).then_some(spec.vc_stiffness_n_per_m);
    out.environment = environment(&spec.environment)?;
    out.delay_samples = spec.delay_samples as usize;
    out.ladder.encoder_resolution_m = spec.encoder_resolution_m;
    out.ladder.model_tolerance = spec.model_tolerance;
    out.ladder.cap_margin = spec.cap_margin;
    out.rate_start = match spec.rate_start {
        HISS_RATE_START_ZERO => RateStart::Zero,
        HISS_RATE_START_FIRST_CONTACT => RateStart::FirstContact,
        other => {
            return Err(Failure::invalid(format!(
                "rate_start = {other} is invalid, expected HISS_RATE_START_ZERO (0) or FIRST_CONTACT (1)"
            )))
        }
    };
    out.fba_damping_scale = spec.fba_damping_scale;
    out.tdpa_variant = match spec.tdpa_variant {
        HISS_TDPA_TEXTBOOK => TdpaVariant::Textbook,
        HISS_TDPA_HELD_FORCE => TdpaVariant::HeldForce,
        other => {
            return Err(Failure::invalid(format!(
                "tdpa_variant = {other} is invalid, expected HISS_TDPA_TEXTBOOK (0) or HELD_FORCE (1)"
            )))
        }
    };
    Ok(out)
}

fn rate_start_code(start: RateStart) -> i32 {
    match start {
        RateStart::Zero => HISS_RATE_START_ZERO,
        RateStart::FirstContact => HISS_RATE_START_FIRST_CONTACT,
    }
}

fn tdpa_variant_code(variant: TdpaVariant) -> i32 {
    match variant {
        TdpaVariant::Textbook => HISS_TDPA_TEXTBOOK,
        TdpaVariant::HeldForce => HISS_TDPA_HELD_FORCE,
    }
}

fn boundary_form(code: i32) -> Result<RateBoundaryForm, Failure> {
    match code {
        HISS_BOUNDARY_EXACT => Ok(RateBoundaryForm::Exact),
        HISS_BOUNDARY_LINEARISED => Ok(RateBoundaryForm::Linearised),
        HISS_BOUNDARY_PRINTED => Ok(RateBoundaryForm::Printed),
        other => Err(Failure::invalid(format!(
            "boundary_form = {other} is invalid, expected HISS_BOUNDARY_EXACT (0), LINEARISED (1) or PRINTED (2)"
        ))),
    }
}

fn active_limit_code(limit: ActiveLimit) -> i32 {
    match limit {
        ActiveLimit::OutOfContact => 0,
        ActiveLimit::None => 1,
        ActiveLimit::Rate => 2,
        ActiveLimit::StaticCap => 3,
        ActiveLimit::NoBoundary => 4,
        ActiveLimit::Passivity => 5,
        ActiveLimit::Saturation => 6,
        ActiveLimit::NonFinite => 7,
    }
}

impl From<Diagnostics> for HissDiagnostics {
    fn from(d: Diagnostics) -> Self {
        Self {
            in_contact: d.in_contact,
            displayed_stiffness_n_per_m: d.displayed_stiffness_n_per_m,
            rendered_stiffness_n_per_m: d.rendered_stiffness_n_per_m,
            max_stiffness_n_per_m: d.max_stiffness_n_per_m,
            active_limit: active_limit_code(d.active_limit),
            uncompensated_force_n: d.uncompensated_force_n,
            force_n: d.force_n,
            observed_energy_j: d.observed_energy_j,
            nonfinite_inputs: d.nonfinite_inputs,
        }
    }
}

impl From<&HissSample> for Sample {
    fn from(s: &HissSample) -> Self {
        Sample {
            position_m: s.position_m,
            velocity_m_per_s: s.velocity_m_per_s,
            env_force_n: s.env_force_n,
        }
    }
}

/// The per-axis samples of a C sample vector (the core's [`VectorSample::axes`]).
fn axes3(s: &HissSample3) -> [Sample; 3] {
    VectorSample {
        penetration_m: s.penetration_m,
        velocity_m_per_s: s.velocity_m_per_s,
        env_force_n: s.env_force_n,
    }
    .axes()
}

/// An opaque handle of the C ABI: a boxed struct that starts with its magic word.
trait Handle {
    /// The magic word of a live handle (0 after destroy).
    const MAGIC: u64;

    /// Reads the magic word.
    ///
    /// # Safety
    /// `ptr` is non-null, aligned, and its `magic` field is readable.
    unsafe fn magic(ptr: *const Self) -> u64;
}

impl Handle for HissController {
    const MAGIC: u64 = CONTROLLER_MAGIC;
    unsafe fn magic(ptr: *const Self) -> u64 {
        // SAFETY: the caller's contract.
        unsafe { core::ptr::addr_of!((*ptr).magic).read() }
    }
}

impl Handle for HissMultiAxis3 {
    const MAGIC: u64 = MULTI_MAGIC;
    unsafe fn magic(ptr: *const Self) -> u64 {
        // SAFETY: the caller's contract.
        unsafe { core::ptr::addr_of!((*ptr).magic).read() }
    }
}

/// A handle pointer checked for NULL, alignment and magic.
///
/// # Safety
/// `ptr` is NULL or points to readable memory of at least 8 bytes if aligned.
unsafe fn handle_ref<'a, H: Handle>(ptr: *const H) -> Result<&'a H, HissStatus> {
    if ptr.is_null() {
        return Err(HissStatus::NullPointer);
    }
    if !ptr.is_aligned() {
        return Err(HissStatus::InvalidHandle);
    }
    // SAFETY: non-null and aligned; the caller guarantees readability of the magic field.
    if unsafe { H::magic(ptr) } != H::MAGIC {
        return Err(HissStatus::InvalidHandle);
    }
    // SAFETY: the magic identifies a handle made by this library's `_new` function.
    Ok(unsafe { &*ptr })
}

/// # Safety
/// As [`handle_ref`]; the handle is not used elsewhere during the borrow.
unsafe fn handle_mut<'a, H: Handle>(ptr: *mut H) -> Result<&'a mut H, HissStatus> {
    // SAFETY: forwarded.
    unsafe { handle_ref(ptr) }?;
    // SAFETY: checked above; exclusive use is the caller's contract.
    Ok(unsafe { &mut *ptr })
}

fn status_of(r: Result<(), HissStatus>) -> HissStatus {
    match r {
        Ok(()) => HissStatus::Ok,
        Err(s) => s,
    }
}

// ---------------------------------------------------------------------------
// Library information

/// The library version, a static NUL-terminated string (e.g. `"0.1.0"`).
#[no_mangle]
pub extern "C" fn hiss_version() -> *const c_char {
    const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// A static NUL-terminated description of a status code (`"unknown status"` for a
/// value that is not a `HissStatus`). Takes an `int` so that any value is safe to pass.
#[no_mangle]
pub extern "C" fn hiss_status_name(status: i32) -> *const c_char {
    let s: &CStr = match status {
        0 => c"ok",
        1 => c"null pointer",
        2 => c"invalid handle",
        3 => c"invalid argument",
        4 => c"unknown controller kind",
        5 => c"buffer too small",
        6 => c"internal panic",
        7 => c"numerical failure",
        _ => c"unknown status",
    };
    s.as_ptr()
}

/// A static NUL-terminated name of a `HissDiagnostics.active_limit` code
/// (`"out_of_contact"`, `"none"`, `"rate"`, `"static_cap"`, `"no_boundary"`,
/// `"passivity"`, `"saturation"`, `"non_finite"`; `"unknown"` for other codes).
#[no_mangle]
pub extern "C" fn hiss_active_limit_name(code: i32) -> *const c_char {
    let s: &CStr = match code {
        0 => c"out_of_contact",
        1 => c"none",
        2 => c"rate",
        3 => c"static_cap",
        4 => c"no_boundary",
        5 => c"passivity",
        6 => c"saturation",
        7 => c"non_finite",
        _ => c"unknown",
    };
    s.as_ptr()
}

/// Number of controller kinds this library knows.
#[no_mangle]
pub extern "C" fn hiss_controller_kind_count() -> usize {
    ControllerKind::ALL.len()
}

/// Writes the name of kind `index` (0 ≤ index < [`hiss_controller_kind_count`]) into `buf`.
///
/// # Safety
/// `buf` is NULL or valid for `buf_len` bytes of writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_kind_name(index: usize, buf: *mut c_char, buf_len: usize) -> HissStatus {
    guard(|| {
        let Some(kind) = ControllerKind::ALL.get(index) else {
            return HissStatus::InvalidArgument;
        };
        if buf.is_null() {
            return HissStatus::NullPointer;
        }
        // SAFETY: caller's contract.
        if unsafe { write_str(buf, buf_len, kind.as_str()) } {
            HissStatus::Ok
        } else {
            HissStatus::BufferTooSmall
        }
    })
}

// ---------------------------------------------------------------------------
// ISS limits

/// The ISS limits of a device at period `period_s` with a compensator
/// (`HISS_COMPENSATOR_NONE` for C1's model). Same values as `haptic-iss limits`.
///
/// # Safety
/// `device`, `compensator` and `out` are NULL or valid; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_iss_limits(
    device: *const HissDevice,
    period_s: f64,
    compensator: *const HissCompensator,
    out: *mut HissLimits,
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
            let model = model_of(d, period_s, c)?;
            let period = SamplingPeriod::new(period_s)?;
            out.write(HissLimits {
                hprime_s: model.hprime_s(),
                alpha_n_per_m: model.alpha_n_per_m().unwrap_or(0.0),
                condition2_limit_n_per_m: model.condition2_limit_n_per_m().unwrap_or(0.0),
                vc_limit_n_per_m: virtual_coupling_limit(device_of(d)?, period, 0.0),
            });
            Ok(())
        })
    }
}

fn model_of(d: &HissDevice, period_s: f64, c: &HissCompensator) -> Result<IssModel, Failure> {
    let dev = device_of(d)?;
    let period = SamplingPeriod::new(period_s)?;
    let hprime = match compensator(c)? {
        Some(comp) => comp.hprime_s(period.seconds()),
        None => -0.5 * period.seconds(),
    };
    Ok(IssModel::new(dev, period, hprime)?)
}

/// The condition-III rate boundary `g(k)` (no compensator, eq 24) or `h(k)`
/// (eq 37) at stiffness `stiffness_n_per_m`, N/(m·s), written to `out`; NaN where the
/// boundary does not exist (condition I or II fails there). Corrected per docs/ERRATA.md §1–2.
///
/// # Safety
/// As [`hiss_iss_limits`].
#[no_mangle]
pub unsafe extern "C" fn hiss_rate_boundary(
    device: *const HissDevice,
    period_s: f64,
    compensator: *const HissCompensator,
    boundary_form: i32,
    stiffness_n_per_m: f64,
    out: *mut f64,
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
            let model = model_of(d, period_s, c)?;
            let form = self::boundary_form(boundary_form)?;
            // The printed eqs 41/42 are the Omega.7's at 2 ms: another loop is refused.
            model.check_boundary_form(form)?;
            haptic_iss_analysis::limits::check_stiffnesses([&stiffness_n_per_m])
                .map_err(|e| Failure::invalid(e.to_string()))?;
            out.write(model.rate_boundary(stiffness_n_per_m, form).unwrap_or(f64::NAN));
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------
// Controllers

/// Fills `out` with the paper's defaults: kind `"c2"`, the Omega.7 (0.285 kg,
/// 0.739 N·s/m, 0.243 N), T = 2 ms, the exact FOH-inverse compensator, measured
/// reference, exact boundary, no saturation, passive virtual coupling with `b_vc = 0`,
/// the Hunt–Crossley environment `k_e = 5000, b_e = 100, n = 1.5`, no delay, and C4's
/// ladder checked for ±5 % in `m_d` and `b_d` without an encoder model: the defaults of
/// the CLI and of Python, so the same kind renders the same forces from all three.
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_spec_default(out: *mut HissControllerSpec) -> HissStatus {
    // SAFETY: `out` is NULL or valid for writes, the caller's contract.
    unsafe {
        write_default(out, || {
            let d = DeviceParams::OMEGA7;
            let (k_e, b_e, n) = HuntCrossley::PAPER.parameters();
            let ladder = LadderOptions::default();
            let paper = ControllerSpec::paper(ControllerKind::C2);
            HissControllerSpec {
                kind: c"c2".as_ptr(),
                device: HissDevice {
                    mass_kg: d.mass_kg(),
                    damping_ns_per_m: d.damping_ns_per_m(),
                    coulomb_n: d.coulomb_n(),
                },
                period_s: SamplingPeriod::PAPER.seconds(),
                compensator: HissCompensator {
                    kind: HISS_COMPENSATOR_EXACT_FOH,
                    zero: 0.0,
                    den_z: 0.0,
                    den_1: 0.0,
                },
                reference: HISS_REFERENCE_MEASURED,
                boundary_form: HISS_BOUNDARY_EXACT,
                force_limit_n: f64::INFINITY,
                vc_damping_ns_per_m: 0.0,
                vc_stiffness_n_per_m: 0.0,
                environment: HissEnvironment {
                    kind: HISS_ENVIRONMENT_HUNT_CROSSLEY,
                    stiffness: k_e,
                    damping: b_e,
                    exponent: n,
                },
                delay_samples: 0,
                // The library's defaults (the CLI's and Python's), not numbers of their own.
                encoder_resolution_m: ladder.encoder_resolution_m,
                model_tolerance: ladder.model_tolerance,
                rate_start: rate_start_code(paper.rate_start),
                fba_damping_scale: paper.fba_damping_scale,
                tdpa_variant: tdpa_variant_code(paper.tdpa_variant),
                cap_margin: ladder.cap_margin,
            }
        })
    }
}

/// Creates a controller from `spec`. On success `*out` holds a new handle (free it
/// with [`hiss_controller_destroy`]); on failure `*out` is NULL and `err` names the
/// bad value and what was expected.
///
/// # Safety
/// `spec` and `out` are NULL or valid; `spec->kind` is NULL or NUL-terminated; `err`
/// is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_new(
    spec: *const HissControllerSpec,
    out: *mut *mut HissController,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        if !out.is_null() {
            out.write(core::ptr::null_mut());
        }
        report(err, err_len, || {
            let (Some(spec), false) = (spec.as_ref(), out.is_null()) else {
                return Err(Failure(HissStatus::NullPointer, "spec and out must not be NULL".into()));
            };
            let inner = AnyController::from_spec(&core_spec(spec)?)?;
            let handle = Box::new(HissController {
                magic: CONTROLLER_MAGIC,
                inner,
            });
            out.write(Box::into_raw(handle));
            Ok(())
        })
    }
}

/// One step: the force to command for `sample`, N, written to `force_n`.
/// Never allocates; a non-finite input, or a position beyond 1e3 m (a velocity beyond
/// 1e6 m/s where the controller reads it), holds the previous force (counted in the
/// diagnostics).
///
/// # Safety
/// `controller` is NULL or a handle from [`hiss_controller_new`] not used by another
/// thread; `sample` and `force_n` are NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_step(
    controller: *mut HissController,
    sample: *const HissSample,
    force_n: *mut f64,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; pointers checked for NULL.
        status_of(unsafe {
            handle_mut(controller).and_then(|c| {
                let (Some(s), false) = (sample.as_ref(), force_n.is_null()) else {
                    return Err(HissStatus::NullPointer);
                };
                force_n.write(c.inner.step(&Sample::from(s)));
                Ok(())
            })
        })
    })
}

/// Replay: runs `count` samples and writes `count` forces (N).
///
/// # Safety
/// As [`hiss_controller_step`]; `samples` and `forces_n` valid for `count` elements.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_step_block(
    controller: *mut HissController,
    samples: *const HissSample,
    forces_n: *mut f64,
    count: usize,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; slices built from the caller's (non-NULL) buffers.
        status_of(unsafe {
            handle_mut(controller).and_then(|c| {
                if count == 0 {
                    return Ok(());
                }
                if samples.is_null() || forces_n.is_null() {
                    return Err(HissStatus::NullPointer);
                }
                let input = core::slice::from_raw_parts(samples, count);
                let output = core::slice::from_raw_parts_mut(forces_n, count);
                for (s, f) in input.iter().zip(output.iter_mut()) {
                    *f = c.inner.step(&Sample::from(s));
                }
                Ok(())
            })
        })
    })
}

/// Returns the controller to its initial state.
///
/// # Safety
/// As [`hiss_controller_step`].
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_reset(controller: *mut HissController) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle.
        status_of(unsafe { handle_mut(controller) }.map(|c| c.inner.reset()))
    })
}

/// Diagnostics of the last step.
///
/// # Safety
/// As [`hiss_controller_step`]; `out` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_diagnostics(
    controller: *const HissController,
    out: *mut HissDiagnostics,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; out checked for NULL.
        status_of(unsafe {
            handle_ref(controller).and_then(|c| {
                if out.is_null() {
                    return Err(HissStatus::NullPointer);
                }
                out.write(c.inner.diagnostics().into());
                Ok(())
            })
        })
    })
}

/// Writes the controller's kind name (`"c1"` …) into `buf`.
///
/// # Safety
/// As [`hiss_controller_step`]; `buf` NULL or valid for `buf_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_name(
    controller: *const HissController,
    buf: *mut c_char,
    buf_len: usize,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; buffer per the caller's contract.
        status_of(unsafe {
            handle_ref(controller).and_then(|c| {
                if buf.is_null() {
                    return Err(HissStatus::NullPointer);
                }
                if write_str(buf, buf_len, c.inner.name()) {
                    Ok(())
                } else {
                    Err(HissStatus::BufferTooSmall)
                }
            })
        })
    })
}

/// Frees a controller. NULL is accepted (no-op, `HISS_STATUS_OK`); a foreign pointer
/// gives `HISS_STATUS_INVALID_HANDLE` and is not freed.
///
/// # Safety
/// `controller` is NULL or a handle from [`hiss_controller_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hiss_controller_destroy(controller: *mut HissController) -> HissStatus {
    guard(|| {
        if controller.is_null() {
            return HissStatus::Ok;
        }
        // SAFETY: checked handle, made by Box::into_raw in hiss_controller_new.
        status_of(unsafe {
            handle_mut(controller).map(|c| {
                c.magic = 0;
                drop(Box::from_raw(controller));
            })
        })
    })
}

// ---------------------------------------------------------------------------
// Three axes (per-axis k_dis, paper section V; see haptic_iss_core::multi_dof)

/// Creates three per-axis controllers, each built from `spec` (the per-axis reading
/// of the paper's section V: one `k_dis`, rate limit and compensator state per axis,
/// cross-coupling ignored; each axis is sign-symmetric).
///
/// # Safety
/// As [`hiss_controller_new`].
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_new(
    spec: *const HissControllerSpec,
    out: *mut *mut HissMultiAxis3,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        if !out.is_null() {
            out.write(core::ptr::null_mut());
        }
        report(err, err_len, || {
            let (Some(spec), false) = (spec.as_ref(), out.is_null()) else {
                return Err(Failure(HissStatus::NullPointer, "spec and out must not be NULL".into()));
            };
            let one = AnyController::from_spec(&core_spec(spec)?)?;
            let handle = Box::new(HissMultiAxis3 {
                magic: MULTI_MAGIC,
                inner: MultiAxis::replicate(one),
            });
            out.write(Box::into_raw(handle));
            Ok(())
        })
    }
}

/// One step on the three axes; writes three forces (N) into `forces_n`.
///
/// # Safety
/// `multi` a handle from [`hiss_multi_axis_new`]; `sample` valid; `forces_n` valid for 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_step(
    multi: *mut HissMultiAxis3,
    sample: *const HissSample3,
    forces_n: *mut f64,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; pointers checked for NULL.
        status_of(unsafe {
            handle_mut(multi).and_then(|m| {
                let (Some(s), false) = (sample.as_ref(), forces_n.is_null()) else {
                    return Err(HissStatus::NullPointer);
                };
                forces_n.cast::<[f64; 3]>().write_unaligned(m.inner.step(&axes3(s)));
                Ok(())
            })
        })
    })
}

/// Replay on three axes: `count` samples in, `3·count` forces out (x, y, z per sample).
///
/// # Safety
/// As [`hiss_multi_axis_step`]; `samples` valid for `count`, `forces_n` for `3·count` doubles.
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_step_block(
    multi: *mut HissMultiAxis3,
    samples: *const HissSample3,
    forces_n: *mut f64,
    count: usize,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; slices from the caller's buffers.
        status_of(unsafe {
            handle_mut(multi).and_then(|m| {
                if count == 0 {
                    return Ok(());
                }
                if samples.is_null() || forces_n.is_null() {
                    return Err(HissStatus::NullPointer);
                }
                let Some(n_out) = count.checked_mul(3) else {
                    return Err(HissStatus::InvalidArgument);
                };
                let input = core::slice::from_raw_parts(samples, count);
                let output = core::slice::from_raw_parts_mut(forces_n, n_out);
                for (s, f) in input.iter().zip(output.chunks_exact_mut(3)) {
                    f.copy_from_slice(&m.inner.step(&axes3(s)));
                }
                Ok(())
            })
        })
    })
}

/// Resets the three axes.
///
/// # Safety
/// As [`hiss_multi_axis_step`].
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_reset(multi: *mut HissMultiAxis3) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle.
        status_of(unsafe { handle_mut(multi) }.map(|m| m.inner.reset()))
    })
}

/// Diagnostics of the last step of the three axes, written to `out[0..3]`.
///
/// # Safety
/// As [`hiss_multi_axis_step`]; `out` valid for 3 elements.
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_diagnostics(
    multi: *const HissMultiAxis3,
    out: *mut HissDiagnostics,
) -> HissStatus {
    guard(|| {
        // SAFETY: checked handle; out checked for NULL and valid for 3 per the contract.
        status_of(unsafe {
            handle_ref(multi).and_then(|m| {
                if out.is_null() {
                    return Err(HissStatus::NullPointer);
                }
                for (i, d) in m.inner.diagnostics().into_iter().enumerate() {
                    out.add(i).write(d.into());
                }
                Ok(())
            })
        })
    })
}

/// Frees a three-axis handle (NULL accepted).
///
/// # Safety
/// `multi` NULL or a handle from [`hiss_multi_axis_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hiss_multi_axis_destroy(multi: *mut HissMultiAxis3) -> HissStatus {
    guard(|| {
        if multi.is_null() {
            return HissStatus::Ok;
        }
        // SAFETY: checked handle, made by Box::into_raw.
        status_of(unsafe {
            handle_mut(multi).map(|m| {
                m.magic = 0;
                drop(Box::from_raw(multi));
            })
        })
    })
}
