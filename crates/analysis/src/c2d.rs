//! Continuous-to-discrete conversion of a rational transfer function of any
//! order (paper section IV-B, Table 2), through a state-space
//! realisation and the matrix exponential, with the same conventions as
//! `scipy.signal.cont2discrete` / MATLAB `c2d`:
//!
//! | method | construction |
//! |---|---|
//! | `zoh` | `exp([[A, B], [0, 0]]·T) = [[Φ, Γ], [0, 1]]`; `(Φ, Γ, C, D)` |
//! | `foh` (triangle hold) | `exp([[A, B, 0], [0, 0, I], [0, 0, 0]]·T) = [[Φ, Γ₁, Γ₂], …]`; `(Φ, Γ₁ − Γ₂ + ΦΓ₂, C, D + CΓ₂)` |
//! | `tustin` | `s = (2/T')·(z − 1)/(z + 1)`, `T' = T`, or `T' = 2·tan(ωT/2)/ω` prewarped at `ω` |
//! | `impulse` | `h[n] = T·g(nT)`: `(Φ, ΦB·T, C, CB·T)`; only for strictly proper `G` |
//! | `matched` | poles and finite zeros mapped by `z = e^{sT}`, gain matched at DC |
//!
//! For the Padé model `1/(T/2·s + 1)` of sampler + hold the pole is `−2/T`, so
//! every result depends on `e^{−2}` only (paper Table 2):
//! ZOH `0.86466/(z − 0.13534)`, FOH `(0.56767z + 0.29700)/(z − 0.13534)`,
//! Tustin `(0.5z + 0.5)/z`, impulse `2z/(z − 0.13534)`, matched = ZOH.

use crate::error::{finite, positive, AnalysisError};
use crate::poly::{self, C64};
use crate::tf::{DiscreteTf, StateSpace, TransferFunction};
use nalgebra::{DMatrix, DVector};

/// A discretization method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Zero-order hold (step invariance).
    Zoh,
    /// First-order (triangle, non-causal) hold: ramp invariance.
    Foh,
    /// Bilinear (Tustin) transform, optionally prewarped so that the response
    /// matches exactly at `prewarp_hz` (must lie below the Nyquist frequency).
    Tustin {
        /// Prewarp frequency in Hz, or `None` for the plain transform.
        prewarp_hz: Option<f64>,
    },
    /// Impulse invariance scaled by `T` (as MATLAB and scipy do): `h[n] = T·g(nT)`.
    Impulse,
    /// Zero-pole matching with the DC gain matched.
    Matched,
}

impl Method {
    /// All five methods without prewarp, in Table 2 order.
    pub const ALL: [Method; 5] = [
        Method::Zoh,
        Method::Foh,
        Method::Tustin { prewarp_hz: None },
        Method::Impulse,
        Method::Matched,
    ];

    /// The method called `name` (`zoh`, `foh`, `tustin`, `impulse`, `matched`), with
    /// Tustin's prewarp frequency; a prewarp with another method is refused (it would be
    /// ignored). The parsing Python's `c2d` and C's `hiss_c2d` share.
    pub fn from_name(name: &str, prewarp_hz: Option<f64>) -> Result<Self, AnalysisError> {
        let method = match name {
            "tustin" => return Ok(Method::Tustin { prewarp_hz }),
            "zoh" => Method::Zoh,
            "foh" => Method::Foh,
            "impulse" => Method::Impulse,
            "matched" => Method::Matched,
            other => {
                return Err(AnalysisError::Input {
                    name: "method",
                    value: format!("'{other}'"),
                    expected: "'zoh', 'foh', 'tustin', 'impulse' or 'matched'".into(),
                })
            }
        };
        match prewarp_hz {
            None => Ok(method),
            Some(p) => Err(AnalysisError::Input {
                name: "prewarp_hz",
                value: haptic_iss_core::error::ShortFloat(p).to_string(),
                expected: format!("no prewarp with method = '{name}' (only 'tustin' prewarps)"),
            }),
        }
    }

    /// The method's name as used on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Zoh => "zoh",
            Method::Foh => "foh",
            Method::Tustin { .. } => "tustin",
            Method::Impulse => "impulse",
            Method::Matched => "matched",
        }
    }
}

/// Discretizes `tf` with sampling period `period_s` (Table 2 for the Padé model).
///
/// Errors: a non-positive or non-finite period, an impulse-invariant
/// discretization of a model with a direct feed-through (`D ≠ 0`), a prewarp
/// frequency at or above Nyquist, a Tustin map singular at a pole `s = 2/T'`,
/// a matched discretization whose gain cannot be matched, or a result whose
/// coefficients do not represent the discretized model (see below).
///
/// `H(z)` in coefficients can lose the model: the `n` poles of a model with small
/// `|p|·T` crowd within `|p|·T` of `z = 1`, and near there the polynomial's value is a
/// difference of coefficients some `(|p|·T)⁻ⁿ` times larger (for `1/(s⁶ + 1)` at 2 ms,
/// `den(1) ≈ 6·10⁻¹⁷` from coefficients of order 20, below their rounding). The
/// result is therefore evaluated against the discrete model it was converted from
/// (the state-space model, or the mapped poles and zeros for `matched`) at
/// `z = e^{jθ}`, `θ ∈ {0, π/256, π/16, π/2, π}`, and refused when the two differ by
/// more than [`COEFFICIENT_FORM_TOLERANCE`] of the response anywhere (points next to a
/// pole are left out): as MATLAB warns for such a `tf`, the remedy is a larger period or
/// a lower order.
pub fn c2d(tf: &TransferFunction, period_s: f64, method: Method) -> Result<DiscreteTf, AnalysisError> {
    // A loop's shortest period, as everywhere (1e-300 s printed a T of 300 digits).
    let t = positive("period_s", period_s)?;
    if t < haptic_iss_core::SamplingPeriod::MIN_SECONDS {
        return Err(AnalysisError::InvalidValue {
            name: "period_s",
            value: t,
            expected: "a period of at least 1e-6 s",
        });
    }
    if tf.order() == 0 {
        // A static gain is the same in every discretization.
        let gain = tf.num().last().copied().unwrap_or(0.0);
        if method == Method::Impulse && gain != 0.0 {
            return Err(impulse_error());
        }
        return DiscreteTf::new(&[gain], &[1.0], t);
    }
    if method == Method::Matched {
        return matched(tf, t);
    }
    let ss = tf.state_space();
    let discrete = match method {
        Method::Zoh => zoh(&ss, t)?,
        Method::Foh => foh(&ss, t)?,
        Method::Tustin { prewarp_hz } => tustin(&ss, t, prewarp_hz)?,
        Method::Impulse => impulse(&ss, t)?,
        Method::Matched => return matched(tf, t),
    };
    let (num, den) = discrete.to_tf()?;
    let h = DiscreteTf::from_parts(num, den, t);
    let poles = poly::eigenvalues(&discrete.a)?;
    check_coefficient_form(&h, method, &poles, |z| state_space_response(&discrete, z))?;
    Ok(h)
}

/// Largest relative difference [`c2d`] accepts between `H(z)` in coefficients and the
/// discrete model it came from, at its check points: four digits, what every front-end
/// prints at least (a well-conditioned model agrees to ~10⁻¹²).
pub const COEFFICIENT_FORM_TOLERANCE: f64 = 1e-4;

/// `C(zI − A)⁻¹B + D`, `None` where `zI − A` is singular to working precision (a pole).
fn state_space_response(ss: &StateSpace, z: C64) -> Option<C64> {
    let n = ss.order();
    let m = DMatrix::from_fn(n, n, |i, j| {
        let a = C64::new(-ss.a[(i, j)], 0.0);
        if i == j {
            a + z
        } else {
            a
        }
    });
    let b = DVector::from_fn(n, |i, _| C64::new(ss.b[i], 0.0));
    let x = m.lu().solve(&b)?;
    let y = (0..n).fold(C64::new(ss.d, 0.0), |acc, i| acc + x[i] * ss.c[i]);
    (y.re.is_finite() && y.im.is_finite()).then_some(y)
}

/// [`c2d`]'s test of its result `h` against `reference` (the discrete model `h` was
/// computed from, whose poles are `poles`) on the unit circle. Points within 10⁻³ of a
/// pole, where both forms are large and their difference measures the pole's rounding
/// rather than the coefficients, are skipped, and so are points near a zero of the
/// reference (below 10⁻⁶ of its largest value there).
fn check_coefficient_form(
    h: &DiscreteTf,
    method: Method,
    poles: &[C64],
    reference: impl Fn(C64) -> Option<C64>,
) -> Result<(), AnalysisError> {
    let pi = std::f64::consts::PI;
    let points: Vec<(f64, C64)> = [0.0, pi / 256.0, pi / 16.0, pi / 2.0, pi]
        .iter()
        .map(|&theta| (theta, C64::from_polar(1.0, theta)))
        .filter(|(_, z)| poles.iter().all(|p| (z - p).norm() > 1e-3))
        .filter_map(|(theta, z)| reference(z).map(|r| (theta, r)))
        .collect();
    let largest = points.iter().fold(0.0_f64, |m, (_, r)| m.max(r.norm()));
    for &(theta, want) in &points {
        // `<=`: a reference that is 0 everywhere (a zero numerator) has nothing to compare.
        if want.norm() <= 1e-6 * largest {
            continue;
        }
        let got = h.eval(C64::from_polar(1.0, theta));
        let error = (got - want).norm() / want.norm();
        if error.is_nan() || error > COEFFICIENT_FORM_TOLERANCE {
            return Err(AnalysisError::Numerical(format!(
                "the coefficients of H(z) ({} at T = {} s, order {}) do not represent the discretized model: \
                 at z = e^(j{theta:.4}) they give {:.6e}{:+.6e}j against {:.6e}{:+.6e}j (relative error {error:.1e}, \
                 at most {COEFFICIENT_FORM_TOLERANCE:e} accepted): the polynomial's coefficients cannot place its poles \
                 in double precision (poles that crowd together, as those of a small |p|·T do near z = 1): use a \
                 larger period or a lower-order model",
                method.name(),
                h.period_s(),
                h.den().len() - 1,
                got.re,
                got.im,
                want.re,
                want.im,
            )));
        }
    }
    Ok(())
}

fn impulse_error() -> AnalysisError {
    AnalysisError::InvalidModel {
        name: "impulse discretization",
        reason: "impulse invariance needs a strictly proper model (deg num < deg den)".into(),
    }
}

/// Largest 1-norm of `A·T` (with its input column) whose exponential is taken. The
/// companion form's last column holds the denominator's coefficients, about `|p|ⁿ` for
/// poles of size `|p|`, so the bound is not on `|p|·T` (a 4th-order Butterworth at
/// 100 Hz has a norm of about 1.6e9 at T = 1 ms); nalgebra's exponential did not return
/// from norms of about 1e90.
const MAX_EXPONENT_NORM: f64 = 1e60;

fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(AnalysisError::Numerical(
            "matrix exponential of a non-finite matrix".into(),
        ));
    }
    let norm = (0..m.ncols())
        .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if norm > MAX_EXPONENT_NORM {
        return Err(AnalysisError::InvalidModel {
            name: "the continuous model",
            reason: format!(
                "its poles are too fast for the period: |A·T| = {} (1-norm of the companion form), expected at most {MAX_EXPONENT_NORM:e}",
                haptic_iss_core::error::ShortFloat(norm)
            ),
        });
    }
    let e = m.exp();
    if e.iter().all(|v| v.is_finite()) {
        Ok(e)
    } else {
        Err(AnalysisError::Numerical(
            "the matrix exponential overflowed (|pole|·T too large)".into(),
        ))
    }
}

/// ZOH: `Φ = e^{AT}`, `Γ = ∫₀ᵀ e^{Aτ}dτ·B` from one block exponential.
pub(crate) fn zoh(ss: &StateSpace, t: f64) -> Result<StateSpace, AnalysisError> {
    let n = ss.order();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(&(&ss.a * t));
    m.view_mut((0, n), (n, 1)).copy_from(&(&ss.b * t));
    let e = expm(&m)?;
    Ok(StateSpace {
        a: e.view((0, 0), (n, n)).into_owned(),
        b: DVector::from_fn(n, |i, _| e[(i, n)]),
        c: ss.c.clone(),
        d: ss.d,
    })
}

/// Triangle hold (Franklin, Powell & Workman, *Digital Control*, §6.3.2).
fn foh(ss: &StateSpace, t: f64) -> Result<StateSpace, AnalysisError> {
    let n = ss.order();
    let mut m = DMatrix::zeros(n + 2, n + 2);
    m.view_mut((0, 0), (n, n)).copy_from(&(&ss.a * t));
    m.view_mut((0, n), (n, 1)).copy_from(&(&ss.b * t));
    m[(n, n + 1)] = 1.0;
    let e = expm(&m)?;
    let phi = e.view((0, 0), (n, n)).into_owned();
    let g1 = DVector::from_fn(n, |i, _| e[(i, n)]);
    let g2 = DVector::from_fn(n, |i, _| e[(i, n + 1)]);
    let b = &g1 - &g2 + &phi * &g2;
    let d = ss.d + ss.c.dot(&g2);
    Ok(StateSpace {
        a: phi,
        b,
        c: ss.c.clone(),
        d,
    })
}

/// Bilinear transform in state space (`scipy` `gbt` with α = ½).
fn tustin(ss: &StateSpace, t: f64, prewarp_hz: Option<f64>) -> Result<StateSpace, AnalysisError> {
    let n = ss.order();
    let t_eff = match prewarp_hz {
        None => t,
        Some(f) => {
            let f = positive("prewarp_hz", f)?;
            let w = 2.0 * std::f64::consts::PI * f;
            if w * t >= std::f64::consts::PI {
                return Err(AnalysisError::InvalidValue {
                    name: "prewarp_hz",
                    value: f,
                    expected: "a frequency below the Nyquist frequency 1/(2T)",
                });
            }
            2.0 * (0.5 * w * t).tan() / w
        }
    };
    let eye = DMatrix::<f64>::identity(n, n);
    let ima = &eye - &ss.a * (0.5 * t_eff);
    let lu = ima.clone().lu();
    let singular = || AnalysisError::InvalidModel {
        name: "tustin discretization",
        reason: format!(
            "the model has a pole at s = 2/T' = {} 1/s, where the bilinear map is singular",
            2.0 / t_eff
        ),
    };
    let a = lu.solve(&(&eye + &ss.a * (0.5 * t_eff))).ok_or_else(singular)?;
    let b = lu.solve(&(&ss.b * t_eff)).ok_or_else(singular)?;
    let c = ima.transpose().lu().solve(&ss.c).ok_or_else(singular)?;
    let d = ss.d + 0.5 * ss.c.dot(&b);
    Ok(StateSpace { a, b, c, d })
}

/// Impulse invariance scaled by `T`.
fn impulse(ss: &StateSpace, t: f64) -> Result<StateSpace, AnalysisError> {
    if ss.d != 0.0 {
        return Err(impulse_error());
    }
    let phi = expm(&(&ss.a * t))?;
    let b = &phi * &ss.b * t;
    let d = ss.c.dot(&ss.b) * t;
    Ok(StateSpace {
        a: phi,
        b,
        c: ss.c.clone(),
        d,
    })
}

/// Number of roots at the origin (|r| tiny against the scale of the roots).
fn split_origin(roots: &[C64]) -> (usize, Vec<C64>) {
    let scale = roots.iter().fold(0.0_f64, |m, r| m.max(r.norm()));
    let tiny = 1e-12 * scale.max(1.0);
    let at_origin = roots.iter().filter(|r| r.norm() <= tiny).count();
    (at_origin, roots.iter().copied().filter(|r| r.norm() > tiny).collect())
}

/// Zero-pole matching: `z = e^{sT}` for poles and finite zeros; no zeros are
/// added for the zeros at infinity (as python-control). The gain is matched at
/// DC; factors `s^k` at the origin map to `((z − 1)/T)^k`, so the low-frequency
/// asymptote `g₀sᵏ` is matched instead when `G` has poles or zeros at `s = 0`.
fn matched(tf: &TransferFunction, t: f64) -> Result<DiscreteTf, AnalysisError> {
    let (zo, zeros) = split_origin(&tf.zeros()?);
    let (po, poles) = split_origin(&tf.poles()?);
    let lead = tf.num().first().copied().unwrap_or(0.0);
    if lead == 0.0 {
        return DiscreteTf::new(&[0.0], &[1.0], t);
    }
    // Continuous gain of the part without origin factors: lead·Π(−zᵢ)/Π(−pᵢ).
    let prod = |rs: &[C64], f: &dyn Fn(C64) -> C64| rs.iter().fold(C64::new(1.0, 0.0), |acc, &r| acc * f(r));
    let g_cont = lead * prod(&zeros, &|r| -r) / prod(&poles, &|r| -r);
    let zz: Vec<C64> = zeros.iter().map(|r| (r * t).exp()).collect();
    let zp: Vec<C64> = poles.iter().map(|r| (r * t).exp()).collect();
    let g_disc = prod(&zz, &|r| 1.0 - r) / prod(&zp, &|r| 1.0 - r);
    let origin_scale = t.powi(po as i32 - zo as i32);
    let gain = (g_cont / g_disc).re * origin_scale;
    if !gain.is_finite() {
        return Err(AnalysisError::InvalidModel {
            name: "matched discretization",
            reason: "the gain cannot be matched (a mapped pole or zero lies at z = 1)".into(),
        });
    }
    let one = C64::new(1.0, 0.0);
    let mut num_roots = zz;
    num_roots.extend(std::iter::repeat_n(one, zo));
    let mut den_roots = zp;
    den_roots.extend(std::iter::repeat_n(one, po));
    let num = poly::scale(&poly::from_roots(&num_roots), gain);
    let den = poly::from_roots(&den_roots);
    finite("matched gain", gain)?;
    let h = DiscreteTf::new(&num, &den, t)?;
    let factored = |z: C64| {
        let y = gain * prod(&num_roots, &|r| z - r) / prod(&den_roots, &|r| z - r);
        (y.re.is_finite() && y.im.is_finite()).then_some(y)
    };
    check_coefficient_form(&h, Method::Matched, &den_roots, factored)?;
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_gain_is_kept() {
        let g = TransferFunction::new(&[3.0], &[2.0]).unwrap();
        let h = c2d(&g, 0.01, Method::Zoh).unwrap();
        assert_eq!(h.num(), &[1.5]);
        assert!(c2d(&g, 0.01, Method::Impulse).is_err());
    }

    #[test]
    fn bad_period_and_prewarp() {
        let g = TransferFunction::pade_sampler_hold(0.002).unwrap();
        assert!(c2d(&g, 0.0, Method::Zoh).is_err());
        assert!(c2d(&g, f64::NAN, Method::Zoh).is_err());
        let e = c2d(&g, 1e-300, Method::Zoh).unwrap_err().to_string();
        assert!(
            e.contains("period_s = 1e-300 is invalid") && e.contains("1e-6 s"),
            "{e}"
        );
        let e = c2d(
            &g,
            0.002,
            Method::Tustin {
                prewarp_hz: Some(300.0),
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("prewarp_hz = 300"), "{e}");
    }

    #[test]
    fn poles_far_beyond_the_sampling_rate_are_refused_at_once() {
        // 1/(s² + 3s + c): |A·T| ≈ c·T. Ordinary models are taken (these poles at
        // ±j·1e5 rad/s alias, but the map is exact; a 4th-order Butterworth at 100 Hz,
        // T = 1 ms, has a companion norm of 1.6e9); from c ≈ 1e90 the exponential did
        // not return, and such models are refused.
        let w = 2.0 * std::f64::consts::PI * 100.0;
        let (a1, a2) = (0.7653668647301796, 1.8477590650225735);
        // (s² + a1·w·s + w²)(s² + a2·w·s + w²)
        let butterworth = [
            1.0,
            (a1 + a2) * w,
            (2.0 + a1 * a2) * w * w,
            (a1 + a2) * w.powi(3),
            w.powi(4),
        ];
        for (den, t) in [(&[1.0, 3.0, 1e10][..], 0.002), (&butterworth[..], 0.001)] {
            let ok = TransferFunction::new(&[den[den.len() - 1]], den).unwrap();
            for m in [Method::Zoh, Method::Foh, Method::Impulse] {
                let h = c2d(&ok, t, m).unwrap();
                assert!(h.den().iter().all(|v| v.is_finite()), "{m:?}");
            }
        }
        for c in [1e90, 1e140, -1e300] {
            let g = TransferFunction::new(&[1.0], &[1.0, 3.0, c]).unwrap();
            for m in [Method::Zoh, Method::Foh, Method::Impulse] {
                let e = c2d(&g, 0.002, m).unwrap_err();
                assert!(matches!(e, AnalysisError::InvalidModel { .. }), "{c} {m:?}: {e}");
                assert!(e.to_string().contains("too fast for the period"), "{e}");
            }
        }
    }
}
