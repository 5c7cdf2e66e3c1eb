//! Real polynomials as coefficient vectors in *descending* powers
//! (`[a₀, a₁, …, aₙ]` is `a₀xⁿ + a₁xⁿ⁻¹ + … + aₙ`), the convention of
//! `scipy.signal` and MATLAB, plus the small linear-algebra helpers built on
//! nalgebra (eigenvalues, characteristic polynomial, spectral radius).

use crate::error::AnalysisError;
use nalgebra::{Complex, DMatrix};

/// Complex number type used throughout the crate.
pub type C64 = Complex<f64>;

/// Relative size below which a leading coefficient counts as zero after a
/// computation (cancellation of two monic polynomials leaves ~1e-16).
pub const RELATIVE_ZERO: f64 = 1e-12;

/// Iteration cap of the Schur (QR) eigenvalue iteration.
const SCHUR_MAX_ITERATIONS: usize = 100_000;

/// Horner evaluation at a complex point.
pub fn eval(p: &[f64], x: C64) -> C64 {
    p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * x + c)
}

/// Degree of `p` after dropping exactly-zero leading coefficients (`0` for a constant or the zero polynomial).
pub fn degree(p: &[f64]) -> usize {
    let lead = p.iter().take_while(|&&c| c == 0.0).count();
    p.len().saturating_sub(lead + 1)
}

/// `p` without exactly-zero leading coefficients; the zero polynomial is `[0.0]`.
pub fn trim(p: &[f64]) -> Vec<f64> {
    let lead = p.iter().take_while(|&&c| c == 0.0).count();
    if lead >= p.len() {
        vec![0.0]
    } else {
        p.iter().skip(lead).copied().collect()
    }
}

/// Sets to exactly zero the coefficients smaller than [`RELATIVE_ZERO`] times
/// the largest one (round-off left by cancellations), then [`trim`]s.
pub fn clean(p: &[f64]) -> Vec<f64> {
    let scale = p.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
    let cleaned: Vec<f64> = p
        .iter()
        .map(|&c| if c.abs() <= RELATIVE_ZERO * scale { 0.0 } else { c })
        .collect();
    trim(&cleaned)
}

/// Product of two polynomials.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return vec![0.0];
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            if let Some(o) = out.get_mut(i + j) {
                *o += ai * bj;
            }
        }
    }
    out
}

/// Sum of two polynomials (aligned on the constant term).
pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let pad = |p: &[f64]| -> Vec<f64> { std::iter::repeat_n(0.0, n - p.len()).chain(p.iter().copied()).collect() };
    pad(a).iter().zip(pad(b).iter()).map(|(x, y)| x + y).collect()
}

/// `p` multiplied by a scalar.
pub fn scale(p: &[f64], factor: f64) -> Vec<f64> {
    p.iter().map(|c| c * factor).collect()
}

/// `p` padded with leading zeros to `len` coefficients (unchanged when already longer).
pub fn pad_to(p: &[f64], len: usize) -> Vec<f64> {
    std::iter::repeat_n(0.0, len.saturating_sub(p.len()))
        .chain(p.iter().copied())
        .collect()
}

/// Monic polynomial with the given roots; complex roots are expected in
/// conjugate pairs, and the (round-off) imaginary parts of the result are dropped.
pub fn from_roots(roots: &[C64]) -> Vec<f64> {
    let mut acc: Vec<C64> = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); acc.len() + 1];
        for (i, &a) in acc.iter().enumerate() {
            if let Some(n) = next.get_mut(i) {
                *n += a;
            }
            if let Some(n) = next.get_mut(i + 1) {
                *n -= a * r;
            }
        }
        acc = next;
    }
    acc.iter().map(|c| c.re).collect()
}

/// Roots of `p` (eigenvalues of its companion matrix), in no particular order.
pub fn roots(p: &[f64]) -> Result<Vec<C64>, AnalysisError> {
    let p = trim(p);
    let n = p.len().saturating_sub(1);
    let lead = p.first().copied().unwrap_or(0.0);
    if n == 0 {
        return Ok(Vec::new());
    }
    if !p.iter().all(|c| c.is_finite()) {
        return Err(AnalysisError::Numerical(
            "polynomial with a non-finite coefficient".into(),
        ));
    }
    // Roots at zero exactly: trailing zero coefficients.
    let zeros_at_origin = p.iter().rev().take_while(|&&c| c == 0.0).count();
    let core_len = p.len() - zeros_at_origin;
    let core: Vec<f64> = p.iter().take(core_len).copied().collect();
    let m = core_len.saturating_sub(1);
    let mut out = vec![C64::new(0.0, 0.0); zeros_at_origin];
    if m > 0 {
        let companion = DMatrix::from_fn(m, m, |i, j| {
            if i == 0 {
                -core.get(j + 1).copied().unwrap_or(0.0) / lead
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        out.extend(eigenvalues(&companion)?);
    }
    Ok(out)
}

/// Eigenvalues of a real square matrix (real Schur form, nalgebra).
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<C64>, AnalysisError> {
    if m.nrows() != m.ncols() {
        return Err(AnalysisError::Numerical(format!(
            "eigenvalues of a non-square {}x{} matrix",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    if !m.iter().all(|v| v.is_finite()) {
        return Err(AnalysisError::Numerical("matrix with a non-finite entry".into()));
    }
    // The shifted QR iteration can stall where every eigenvalue has the same modulus
    // (the companion matrix of zⁿ + 1 is a signed permutation). The eigenvalues are
    // those of M + σI less σ, whose moduli differ; σ of the size of M costs ~ε·|M|.
    // Each is tried with the budget a converging iteration needs (a few steps an
    // eigenvalue), then the shifted one with the full budget.
    let sigma = 0.5 * m.iter().fold(0.0_f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let shifted = m + DMatrix::identity(m.nrows(), m.ncols()) * sigma;
    let quick = 50 * m.nrows() + 100;
    let schur = |a: &DMatrix<f64>, budget: usize| nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, budget);
    if let Some(s) = schur(m, quick) {
        return Ok(s.complex_eigenvalues().iter().copied().collect());
    }
    let s = schur(&shifted, quick)
        .or_else(|| schur(&shifted, SCHUR_MAX_ITERATIONS))
        .ok_or_else(|| AnalysisError::Numerical("the Schur eigenvalue iteration did not converge".into()))?;
    Ok(s.complex_eigenvalues().iter().map(|l| l - sigma).collect())
}

/// Spectral radius `max |λᵢ|` of a real square matrix.
pub fn spectral_radius(m: &DMatrix<f64>) -> Result<f64, AnalysisError> {
    Ok(eigenvalues(m)?.iter().fold(0.0_f64, |r, l| r.max(l.norm())))
}

/// Characteristic polynomial `det(xI − M)` (monic, from the eigenvalues, as `numpy.poly`).
pub fn char_poly(m: &DMatrix<f64>) -> Result<Vec<f64>, AnalysisError> {
    Ok(from_roots(&eigenvalues(m)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn roots_of_known_polynomials() {
        // (x − 1)(x + 2)(x² + 1) = x⁴ + x³ − x² + x − 2
        let mut r = roots(&[1.0, 1.0, -1.0, 1.0, -2.0]).unwrap();
        r.sort_by(|a, b| (a.re, a.im).partial_cmp(&(b.re, b.im)).unwrap());
        assert_relative_eq!(r[0].re, -2.0, epsilon = 1e-12);
        assert_relative_eq!(r[1].im, -1.0, epsilon = 1e-12);
        assert_relative_eq!(r[2].im, 1.0, epsilon = 1e-12);
        assert_relative_eq!(r[3].re, 1.0, epsilon = 1e-12);
        assert_eq!(roots(&[2.0, 0.0, 0.0]).unwrap().len(), 2);
        assert!(roots(&[3.0]).unwrap().is_empty());
    }

    /// `zⁿ ± 1`: roots of unity (or their rotation by π/n), every one of modulus 1, where
    /// the plain QR iteration stalls.
    #[test]
    fn roots_of_equal_modulus() {
        for n in 2..=12usize {
            for sign in [1.0, -1.0] {
                let mut p = vec![0.0; n + 1];
                p[0] = 1.0;
                p[n] = sign;
                let r = roots(&p).unwrap();
                assert_eq!(r.len(), n);
                for z in &r {
                    // zⁿ = −sign, |z| = 1
                    let zn = z.powu(n as u32);
                    assert!((zn.re + sign).abs() < 1e-12 && zn.im.abs() < 1e-12, "n = {n}, z = {z}");
                }
                let mut sorted: Vec<f64> = r.iter().map(|z| z.arg()).collect();
                sorted.sort_by(f64::total_cmp);
                assert!(
                    sorted.windows(2).all(|w| w[1] - w[0] > 0.5 / n as f64),
                    "n = {n}: distinct roots"
                );
            }
        }
    }

    #[test]
    fn from_roots_and_arithmetic_by_hand() {
        let p = from_roots(&[C64::new(0.5, 0.0), C64::new(-3.0, 0.0)]);
        assert_eq!(p, vec![1.0, 2.5, -1.5]);
        assert_eq!(mul(&[1.0, 1.0], &[1.0, -1.0]), vec![1.0, 0.0, -1.0]);
        assert_eq!(add(&[1.0, 0.0, 0.0], &[2.0, 3.0]), vec![1.0, 2.0, 3.0]);
        assert_eq!(clean(&[1e-18, 1.0, 1e-17, 2.0]), vec![1.0, 0.0, 2.0]);
        assert_eq!(degree(&[0.0, 0.0, 3.0, 1.0]), 1);
        assert_eq!(eval(&[1.0, 0.0, -1.0], C64::new(0.0, 1.0)), C64::new(-2.0, 0.0));
    }

    #[test]
    fn spectral_radius_of_a_rotation_scaled() {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -0.9, 0.9, 0.0]);
        assert_relative_eq!(spectral_radius(&m).unwrap(), 0.9, epsilon = 1e-14);
        let cp = char_poly(&m).unwrap();
        assert_relative_eq!(cp[2], 0.81, epsilon = 1e-14);
    }
}
