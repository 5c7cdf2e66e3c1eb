//! Discretization, frequency responses and region maps for C: [`hiss_c2d`] (the CLI's
//! `c2d`, Python's `c2d`), [`hiss_bode`] (Python's `bode`), [`hiss_hold_taylor`]
//! (`H(0)`, `H'(0)`, `H''(0)` of eq 33, Python's `hold_taylor`) and [`hiss_region_map`]
//! (conditions I–IV on a grid, the CLI's `region` CSV, Python's `region`). Each is one
//! call of the typed library function; this file only converts the C arguments.
//!
//! Arrays of a size the caller cannot know beforehand follow [`crate::hiss_chirp`]: the
//! size is always written, and a NULL or short buffer returns
//! `HISS_STATUS_BUFFER_TOO_SMALL` with nothing else written.

use super::analysis::analysis_failure;
use super::{compensator, device_of, report, Failure, HissCompensator, HissDevice, HissStatus};
use super::{HISS_COMPENSATOR_EXACT_FOH, HISS_COMPENSATOR_NONE, HISS_COMPENSATOR_PAPER_ROUNDED};
use core::ffi::c_char;
use haptic_iss_analysis::c2d_report::c2d_report;
use haptic_iss_analysis::freq::bode_of_coefficients;
use haptic_iss_analysis::limits::LoopCompensator;
use haptic_iss_analysis::region::{region, Certificate, RegionRequest};
use haptic_iss_analysis::{hold_taylor, DiscreteTf, Method, TransferFunction};
use haptic_iss_core::registry::CompensatorKind;
use haptic_iss_core::SamplingPeriod;

/// Zero-order hold (step invariance).
pub const HISS_C2D_ZOH: i32 = 0;
/// First-order (triangle) hold: ramp invariance.
pub const HISS_C2D_FOH: i32 = 1;
/// Bilinear (Tustin) transform, optionally prewarped.
pub const HISS_C2D_TUSTIN: i32 = 2;
/// Impulse invariance scaled by `T`.
pub const HISS_C2D_IMPULSE: i32 = 3;
/// Zero-pole matching with the DC gain matched.
pub const HISS_C2D_MATCHED: i32 = 4;

/// A transfer function by its coefficients, in descending powers of `s` (or `z`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissTransferFunction {
    /// Numerator coefficients (`num_len` of them).
    pub num: *const f64,
    /// Number of numerator coefficients (≥ 1).
    pub num_len: usize,
    /// Denominator coefficients (`den_len` of them).
    pub den: *const f64,
    /// Number of denominator coefficients (≥ 1).
    pub den_len: usize,
}

/// The coefficients of `tf`.
///
/// # Safety
/// `tf.num` and `tf.den` are NULL or valid for their lengths.
unsafe fn coefficients(tf: &HissTransferFunction) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    // SAFETY: checked for NULL; validity is the caller's contract.
    let read = |p: *const f64, n: usize, name: &str| unsafe {
        if n == 0 {
            Err(Failure::invalid(format!(
                "{name}_len = 0 is invalid, expected at least one coefficient"
            )))
        } else if p.is_null() {
            Err(Failure(
                HissStatus::NullPointer,
                format!("{name} must not be NULL with {name}_len = {n}"),
            ))
        } else {
            Ok(core::slice::from_raw_parts(p, n).to_vec())
        }
    };
    Ok((read(tf.num, tf.num_len, "num")?, read(tf.den, tf.den_len, "den")?))
}

/// What [`hiss_c2d`] writes beside the coefficients (`haptic-iss c2d --json`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissC2d {
    /// Coefficients of the numerator of `H(z)`, descending powers of `z`.
    pub num_len: usize,
    /// Coefficients of the denominator (leading 1).
    pub den_len: usize,
    /// `H(1)`, the DC gain.
    pub dc_gain: f64,
    /// True when `1/H(z)` is causal.
    pub inverse_causal: bool,
    /// 1 when `1/H(z)` is stable (the zeros of `H` inside the unit circle), 0 when not,
    /// −1 when `H` has no inverse.
    pub inverse_stable: i32,
    /// `H(0)` of `ZOH·sampler·C(e^{sT})` with `C = 1/H(z)` (eq 33); `NAN` when `C` has a
    /// pole at `z = 1`.
    pub inverse_hold_dc_gain: f64,
    /// Its `H'(0)`, s (`NAN` as above).
    pub inverse_hprime_s: f64,
    /// Its `H''(0)`, s² (`NAN` as above).
    pub inverse_hsecond_s2: f64,
}

/// Discretizes `model` (NULL: the sampler/hold's Padé model `1/(T/2·s + 1)`, eq 31) with
/// period `period_s` and `method` (`HISS_C2D_*`; paper Table 2). `prewarp_hz` is Tustin's
/// prewarp frequency, below Nyquist (0: none; any other method refuses one). The numerator and
/// denominator of `H(z)` go to `num_out` and `den_out` (descending powers of `z`, the
/// denominator's leading coefficient 1), their lengths and the record to `*out`.
///
/// With `num_out` or `den_out` NULL or `capacity` below a length, only `*out` is written
/// and `HISS_STATUS_BUFFER_TOO_SMALL` is returned (the model's order plus one is always
/// enough). A bad model, period or method returns `HISS_STATUS_INVALID_ARGUMENT`
/// (`HISS_STATUS_NULL_POINTER` for a NULL coefficient array or `out`); a result the
/// coefficient form cannot hold (`1/(s⁶ + 1)` at 2 ms) or a matrix exponential that
/// overflows, `HISS_STATUS_NUMERICAL` with the library's reason.
///
/// # Safety
/// `model` is NULL or valid (its arrays valid for their lengths); `num_out` and `den_out`
/// are NULL or valid for `capacity` writes; `out` is NULL or valid; `err` is NULL or valid
/// for `err_len` bytes.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hiss_c2d(
    model: *const HissTransferFunction,
    period_s: f64,
    method: i32,
    prewarp_hz: f64,
    num_out: *mut f64,
    den_out: *mut f64,
    capacity: usize,
    out: *mut HissC2d,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            if out.is_null() {
                return Err(Failure(HissStatus::NullPointer, "out must not be NULL".into()));
            }
            let name = match method {
                HISS_C2D_ZOH => "zoh",
                HISS_C2D_FOH => "foh",
                HISS_C2D_TUSTIN => "tustin",
                HISS_C2D_IMPULSE => "impulse",
                HISS_C2D_MATCHED => "matched",
                other => {
                    return Err(Failure::invalid(format!(
                        "method = {other} is invalid, expected HISS_C2D_ZOH (0), FOH (1), TUSTIN (2), IMPULSE (3) \
                         or MATCHED (4)"
                    )))
                }
            };
            let method =
                Method::from_name(name, (prewarp_hz != 0.0).then_some(prewarp_hz)).map_err(analysis_failure)?;
            let model = match model.as_ref() {
                Some(tf) => {
                    let (num, den) = coefficients(tf)?;
                    Some(TransferFunction::new(&num, &den).map_err(analysis_failure)?)
                }
                None => None,
            };
            let r = c2d_report(model.as_ref(), period_s, method).map_err(analysis_failure)?;
            out.write(HissC2d {
                num_len: r.num.len(),
                den_len: r.den.len(),
                dc_gain: r.dc_gain,
                inverse_causal: r.inverse_causal,
                inverse_stable: r.inverse_stable.map_or(-1, i32::from),
                inverse_hold_dc_gain: r.inverse_hold_dc_gain.unwrap_or(f64::NAN),
                inverse_hprime_s: r.inverse_hprime_s.unwrap_or(f64::NAN),
                inverse_hsecond_s2: r.inverse_hsecond_s2.unwrap_or(f64::NAN),
            });
            let needed = r.num.len().max(r.den.len());
            if num_out.is_null() || den_out.is_null() || capacity < needed {
                return Err(Failure(
                    HissStatus::BufferTooSmall,
                    format!("num_out and den_out must hold {needed} coefficients (capacity = {capacity})"),
                ));
            }
            core::slice::from_raw_parts_mut(num_out, r.num.len()).copy_from_slice(&r.num);
            core::slice::from_raw_parts_mut(den_out, r.den.len()).copy_from_slice(&r.den);
            Ok(())
        })
    }
}

/// Bode data of `tf` at `count` frequencies `frequency_hz` (finite, ≥ 0 Hz): in `s` when
/// `period_s` is 0, in `z = e^{j2πfT}` when it is a period `T` (then `tf` may be improper,
/// as a compensator's inverse can be). Writes `magnitude_db[i] = 20·log₁₀|G|` and
/// `phase_deg[i]`, unwrapped along the array (Python's `bode`). A frequency at a pole
/// (an integrator at 0 Hz) is refused, naming it.
///
/// # Safety
/// `tf` is NULL or valid (its arrays valid for their lengths); `frequency_hz` is NULL or
/// valid for `count` reads, `magnitude_db` and `phase_deg` for `count` writes; `err` is
/// NULL or valid for `err_len` bytes.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hiss_bode(
    tf: *const HissTransferFunction,
    period_s: f64,
    frequency_hz: *const f64,
    count: usize,
    magnitude_db: *mut f64,
    phase_deg: *mut f64,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let Some(tf) = tf.as_ref() else {
                return Err(Failure(HissStatus::NullPointer, "tf must not be NULL".into()));
            };
            if count > 0 && (frequency_hz.is_null() || magnitude_db.is_null() || phase_deg.is_null()) {
                return Err(Failure(
                    HissStatus::NullPointer,
                    format!("frequency_hz, magnitude_db and phase_deg must not be NULL with count = {count}"),
                ));
            }
            let (num, den) = coefficients(tf)?;
            let f: &[f64] = if count == 0 {
                &[]
            } else {
                core::slice::from_raw_parts(frequency_hz, count)
            };
            let period = (period_s != 0.0).then_some(period_s);
            let b = bode_of_coefficients(&num, &den, period, f).map_err(analysis_failure)?;
            if count > 0 {
                core::slice::from_raw_parts_mut(magnitude_db, count).copy_from_slice(&b.magnitude_db);
                core::slice::from_raw_parts_mut(phase_deg, count).copy_from_slice(&b.phase_deg);
            }
            Ok(())
        })
    }
}

/// `H(0)`, `H'(0)` and `H''(0)` of `H(s) = ZOH(s)·sampler(s)·C(e^{sT})` (eq 33).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissHoldTaylor {
    /// `H(0) = C(1)`, the DC gain.
    pub dc_gain: f64,
    /// `H'(0)`, s (`−T/2` without a compensator, 0 for the exact FOH inverse).
    pub hprime_s: f64,
    /// `H''(0)`, s².
    pub hsecond_s2: f64,
}

/// The Taylor coefficients of the compensated hold at `s = 0` (eq 33) for `compensator`
/// (`HISS_COMPENSATOR_NONE`: the plain sampler and hold, `H'(0) = −T/2`) at `period_s`,
/// computed exactly (Python's `hold_taylor`, `haptic-iss bode`'s summary).
///
/// # Safety
/// `compensator` and `out` are NULL or valid; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_hold_taylor(
    period_s: f64,
    compensator: *const HissCompensator,
    out: *mut HissHoldTaylor,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(c), false) = (compensator.as_ref(), out.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "compensator and out must not be NULL".into(),
                ));
            };
            let t = SamplingPeriod::new(period_s)?.seconds();
            let tf = match self::compensator(c)? {
                Some(c) => Some(DiscreteTf::from_core_compensator(&c, t).map_err(analysis_failure)?),
                None => None,
            };
            let h = hold_taylor(tf.as_ref(), t).map_err(analysis_failure)?;
            out.write(HissHoldTaylor {
                dc_gain: h.dc_gain,
                hprime_s: h.hprime_s,
                hsecond_s2: h.hsecond_s2,
            });
            Ok(())
        })
    }
}

/// What [`hiss_region_map`] evaluates. Start from [`hiss_region_request_default`] (the
/// CLI's defaults: the Omega.7 at 2 ms, no compensator, Fig 12's axes, 300 × 300 cells).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HissRegionRequest {
    /// The device.
    pub device: HissDevice,
    /// Sampling period `T`, s (1e-6 ≤ T < 2).
    pub period_s: f64,
    /// The compensator in the force path (`HISS_COMPENSATOR_NONE` for C1's loop).
    pub compensator: HissCompensator,
    /// Samples of computation delay (0 to 4), in `H'(0)`.
    pub delay_samples: u32,
    /// Smallest stiffness of the axis, N/m (≥ 0); `NAN`: the paper's figure (Fig 12
    /// without a compensator, Fig 13 with one), as for the three below.
    pub k_min_n_per_m: f64,
    /// Largest stiffness, N/m (`NAN`: the figure's).
    pub k_max_n_per_m: f64,
    /// Smallest stiffness rate, N/(m·s) (`NAN`: the figure's).
    pub rate_min_n_per_m_s: f64,
    /// Largest stiffness rate, N/(m·s) (`NAN`: the figure's).
    pub rate_max_n_per_m_s: f64,
    /// Cells along each axis, 2 to 4000.
    pub resolution: u32,
}

/// The paper's four conditions at one cell (eqs 11, 14, 20, 21): each holds where its
/// value is > 0.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HissConditions {
    /// Condition I: `k + b_eff`.
    pub i: f64,
    /// Condition II: `A = b_eff − m_d`.
    pub ii: f64,
    /// Condition III: `C − ½ − (1 + D²)/(2A)`.
    pub iii: f64,
    /// Condition IV: `(1 + D²)/(2A) + ½`.
    pub iv: f64,
    /// All four hold: the cell is in the ISS region.
    pub iss: bool,
}

/// The grid [`hiss_region_map`] evaluated: cell `(i, j)` is at the centre
/// `k = k_min + (i + ½)(k_max − k_min)/nk`, `k̇ = rate_min + (j + ½)(rate_max − rate_min)/nr`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HissRegionGrid {
    /// Smallest stiffness of the axis, N/m.
    pub k_min_n_per_m: f64,
    /// Largest stiffness, N/m.
    pub k_max_n_per_m: f64,
    /// Smallest rate, N/(m·s).
    pub rate_min_n_per_m_s: f64,
    /// Largest rate, N/(m·s).
    pub rate_max_n_per_m_s: f64,
    /// Cells along `k`.
    pub nk: usize,
    /// Cells along `k̇`.
    pub nr: usize,
    /// Fraction of the cells in the ISS region.
    pub iss_fraction: f64,
}

/// Writes the defaults of [`HissRegionRequest`] into `*out`.
///
/// # Safety
/// `out` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn hiss_region_request_default(out: *mut HissRegionRequest) -> HissStatus {
    let d = RegionRequest::default();
    // SAFETY: forwarded from the caller.
    unsafe {
        super::write_default(out, || HissRegionRequest {
            device: HissDevice {
                mass_kg: d.device.mass_kg(),
                damping_ns_per_m: d.device.damping_ns_per_m(),
                coulomb_n: d.device.coulomb_n(),
            },
            period_s: d.period.seconds(),
            compensator: HissCompensator {
                kind: HISS_COMPENSATOR_NONE,
                zero: 0.0,
                den_z: 0.0,
                den_1: 0.0,
            },
            delay_samples: d.delay_samples as u32,
            k_min_n_per_m: f64::NAN,
            k_max_n_per_m: f64::NAN,
            rate_min_n_per_m_s: f64::NAN,
            rate_max_n_per_m_s: f64::NAN,
            resolution: d.resolution as u32,
        })
    }
}

/// Conditions I–IV on the grid of `request` (`haptic_iss_analysis::region::region`, the
/// CLI's `region` CSV): `cells[j·nk + i]` at `(k(i), k̇(j))`, row by row in `k̇`. The grid
/// goes to `*grid` and `nk·nr` to `*cells_len`.
///
/// With `cells` NULL or `capacity` below `nk·nr`, only `*grid` and `*cells_len` are
/// written and `HISS_STATUS_BUFFER_TOO_SMALL` is returned: call once with `cells` NULL to
/// learn the size.
///
/// # Safety
/// `request`, `grid` and `cells_len` are NULL or valid; `cells` is NULL or valid for
/// `capacity` writes; `err` is NULL or valid for `err_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn hiss_region_map(
    request: *const HissRegionRequest,
    cells: *mut HissConditions,
    capacity: usize,
    grid: *mut HissRegionGrid,
    cells_len: *mut usize,
    err: *mut c_char,
    err_len: usize,
) -> HissStatus {
    // SAFETY: pointers are checked for NULL; validity is the caller's contract.
    unsafe {
        report(err, err_len, || {
            let (Some(r), false, false) = (request.as_ref(), grid.is_null(), cells_len.is_null()) else {
                return Err(Failure(
                    HissStatus::NullPointer,
                    "request, grid and cells_len must not be NULL".into(),
                ));
            };
            let compensator = match r.compensator.kind {
                HISS_COMPENSATOR_NONE => LoopCompensator::Kind(CompensatorKind::None),
                HISS_COMPENSATOR_EXACT_FOH => LoopCompensator::Kind(CompensatorKind::Foh),
                HISS_COMPENSATOR_PAPER_ROUNDED => LoopCompensator::Kind(CompensatorKind::FohRounded),
                _ => match self::compensator(&r.compensator)? {
                    Some(c) => LoopCompensator::Custom(c),
                    None => LoopCompensator::Kind(CompensatorKind::None),
                },
            };
            let given = |v: f64| (!v.is_nan()).then_some(v);
            let req = RegionRequest {
                device: device_of(&r.device)?,
                period: SamplingPeriod::new(r.period_s)?,
                compensator,
                delay_samples: r.delay_samples as usize,
                k_min_n_per_m: given(r.k_min_n_per_m),
                k_max_n_per_m: given(r.k_max_n_per_m),
                rate_min_n_per_m_s: given(r.rate_min_n_per_m_s),
                rate_max_n_per_m_s: given(r.rate_max_n_per_m_s),
                resolution: r.resolution as usize,
                certificate: Certificate::Paper,
                ..RegionRequest::default()
            };
            let map = region(&req).map_err(analysis_failure)?.map;
            let g = map.grid;
            grid.write(HissRegionGrid {
                k_min_n_per_m: g.k_range.0,
                k_max_n_per_m: g.k_range.1,
                rate_min_n_per_m_s: g.rate_range.0,
                rate_max_n_per_m_s: g.rate_range.1,
                nk: g.nk,
                nr: g.nr,
                iss_fraction: map.iss_fraction(),
            });
            let n = map.values.len();
            cells_len.write(n);
            if cells.is_null() || capacity < n {
                return Err(Failure(
                    HissStatus::BufferTooSmall,
                    format!("cells must hold {n} cells (capacity = {capacity})"),
                ));
            }
            for (o, v) in core::slice::from_raw_parts_mut(cells, n).iter_mut().zip(&map.values) {
                *o = HissConditions {
                    i: v.i,
                    ii: v.ii,
                    iii: v.iii,
                    iv: v.iv,
                    iss: v.all_hold(),
                };
            }
            Ok(())
        })
    }
}
