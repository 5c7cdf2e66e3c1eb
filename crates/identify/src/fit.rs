//! The two fits of `F = m_d ẍ + b_d ẋ + f_c·sgn(ẋ)` (paper eq 40, friction sign of docs/ERRATA.md item 5).
//!
//! * **Equation error** (default, the paper's method): the force is regressed on the
//!   zero-phase-filtered acceleration, velocity and `sgn(velocity)` ([`crate::derivatives`]).
//!   The model is linear in `θ = (m_d, b_d, f_c)` once `sgn(ẋ)` is taken from the data, so the
//!   Levenberg–Marquardt iteration the paper uses converges in one step to the linear
//!   least-squares solution; it is computed here directly (column-scaled normal equations).
//!   In stick phases (runs of samples at or below a stick speed) the static friction force is
//!   whatever balances `F`, not `f_c·sgn(ẋ)`: there force and friction regressor are set to 0,
//!   and force and `sgn(ẋ)` go through the same zero-phase filter as velocity and acceleration,
//!   so the filtered equation holds wherever the unfiltered one does.
//! * **Output error**: the model is simulated exactly under the logged, held force
//!   ([`crate::simulate`]) and `(ln m_d, ln b_d, f_c)` are fitted to the high-passed measured
//!   *positions* with Levenberg–Marquardt (`levenberg-marquardt` crate). No derivative of
//!   measured data enters, so the bias of differentiated, filtered data goes away; the
//!   equation-error estimate is the starting point.

use crate::error::IdentifyError;
use crate::filter::Butterworth;
use crate::simulate::{check_simulable, simulate_into, ModelParams, State};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, Dyn, Matrix3, OMatrix, OVector, Vector3, U3};

/// Result of one fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Estimated `m_d`, `b_d`, `f_c`.
    pub params: ModelParams,
    /// Standard errors of the three estimates (same units), from `σ²(JᵀJ)⁻¹` with
    /// `σ² = RSS/(N − p)`: they assume white residuals.
    pub std_errors: ModelParams,
    /// Condition number of the column-normalised regressor (equation error) or Jacobian of
    /// `(m_d, b_d, f_c)` (output error): large values mean poorly separable parameters.
    pub condition_number: f64,
    /// Samples that entered the fit.
    pub samples_used: usize,
}

/// The regression data of the equation-error fit, all filtered with the same zero-phase filter.
pub(crate) struct Regression<'a> {
    pub acceleration: &'a [f64],
    pub velocity: &'a [f64],
    /// Filtered friction regressor: `sgn(v)` while moving, 0 while sticking.
    pub friction: &'a [f64],
    /// Filtered force: `F̄` while moving, 0 while sticking (then static friction balances it).
    pub force: &'a [f64],
    /// Samples `[skip, len − skip)` are used.
    pub skip: usize,
}

impl Regression<'_> {
    /// `((a, v, s), F)` over the used samples.
    fn rows(&self) -> impl Iterator<Item = (Vector3<f64>, f64)> + '_ {
        let n = self.force.len();
        self.acceleration
            .iter()
            .zip(self.velocity)
            .zip(self.friction)
            .zip(self.force)
            .take(n.saturating_sub(self.skip))
            .skip(self.skip)
            .map(|(((&a, &v), &s), &f)| (Vector3::new(a, v, s), f))
    }
}

/// `sgn(v)` with a dead band: 0 when `|v| ≤ threshold`.
pub(crate) fn sign_with_deadband(v: f64, threshold: f64) -> f64 {
    if v > threshold {
        1.0
    } else if v < -threshold {
        -1.0
    } else {
        0.0
    }
}

/// Condition number `σ_max/σ_min` of a matrix whose Gram matrix (columns normalised) is `g`.
fn condition_from_gram(g: &Matrix3<f64>) -> f64 {
    let eig = g.symmetric_eigenvalues();
    let max = eig.iter().fold(0.0f64, |m, &v| m.max(v));
    let min = eig.iter().fold(f64::INFINITY, |m, &v| m.min(v));
    if min > 0.0 {
        (max / min).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Normalises a Gram matrix to unit diagonal; returns it and the column norms.
fn normalise(g: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let norms = Vector3::new(g.m11.sqrt(), g.m22.sqrt(), g.m33.sqrt());
    let out = Matrix3::from_fn(|i, j| {
        let d = norms.get(i).copied().unwrap_or(0.0) * norms.get(j).copied().unwrap_or(0.0);
        let v = g.get((i, j)).copied().unwrap_or(0.0);
        if d > 0.0 {
            v / d
        } else {
            0.0
        }
    });
    (out, norms)
}

/// Largest condition number accepted before the fit is declared unidentifiable.
pub const MAX_CONDITION_NUMBER: f64 = 1e6;

/// Equation-error least squares: `F̄ = m·a + b·v + f_c·sgn(v)` over the moving samples.
pub(crate) fn equation_error(r: &Regression<'_>) -> Result<Estimate, IdentifyError> {
    let mut g = Matrix3::<f64>::zeros();
    let mut rhs = Vector3::<f64>::zeros();
    let mut used = 0usize;
    for (row, f) in r.rows() {
        g += row * row.transpose();
        rhs += row * f;
        used += 1;
    }
    if used < 10 {
        return Err(IdentifyError::Data(format!(
            "only {used} samples are left after the filter edges: the log is too short"
        )));
    }
    let (gn, norms) = normalise(&g);
    let condition_number = condition_from_gram(&gn);
    if condition_number.is_nan() || condition_number >= MAX_CONDITION_NUMBER {
        return Err(IdentifyError::Data(format!(
            "the regressors (acceleration, velocity, sgn velocity) are nearly collinear: condition number {condition_number:.3e}, expected < {MAX_CONDITION_NUMBER:e}; the excitation does not separate mass, damping and friction"
        )));
    }
    let inv_n = gn
        .try_inverse()
        .ok_or_else(|| IdentifyError::Fit("singular normal equations".into()))?;
    // Solve in scaled variables θ_s = θ ∘ norms.
    let rhs_n = Vector3::new(
        safe_div(rhs.x, norms.x),
        safe_div(rhs.y, norms.y),
        safe_div(rhs.z, norms.z),
    );
    let theta_s = inv_n * rhs_n;
    let theta = Vector3::new(
        safe_div(theta_s.x, norms.x),
        safe_div(theta_s.y, norms.y),
        safe_div(theta_s.z, norms.z),
    );
    // Residual sum of squares.
    let mut rss = 0.0;
    for (row, f) in r.rows() {
        let e = f - theta.dot(&row);
        rss += e * e;
    }
    let sigma2 = rss / (used as f64 - 3.0);
    let se = |i: usize| {
        let var = inv_n.get((i, i)).copied().unwrap_or(f64::NAN);
        safe_div((sigma2 * var).max(0.0).sqrt(), norms.get(i).copied().unwrap_or(0.0))
    };
    Ok(Estimate {
        params: ModelParams {
            mass_kg: theta.x,
            damping_ns_per_m: theta.y,
            coulomb_n: theta.z,
        },
        std_errors: ModelParams {
            mass_kg: se(0),
            damping_ns_per_m: se(1),
            coulomb_n: se(2),
        },
        condition_number,
        samples_used: used,
    })
}

fn safe_div(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        0.0
    }
}

/// Output-error fit result.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorFit {
    /// The estimate.
    pub estimate: Estimate,
    /// Initial state used: measured first position, filtered velocity there.
    pub initial: State,
    /// RMS of the raw position residual `x_sim − x_meas`, m.
    pub position_rms_m: f64,
    /// RMS of the high-passed position residual that was minimised, m.
    pub filtered_position_rms_m: f64,
    /// Cutoff of the residual high-pass, Hz (`None`: raw positions were fitted).
    pub highpass_hz: Option<f64>,
    /// Residual evaluations used by Levenberg–Marquardt.
    pub evaluations: usize,
    /// Why Levenberg–Marquardt stopped.
    pub termination: String,
}

/// Parameters `p = (ln m, ln b, f_c)`; the initial state is fixed: `x₀` the first measured
/// position, `v₀` the filtered velocity there (a log should start at rest). `v₀` is not
/// fitted: its effect on the high-passed positions is a short transient, so it is nearly
/// unidentifiable and makes Levenberg–Marquardt take huge first steps.
///
/// The residual is `L(x_sim(p) − x_meas)` with `L = 1 − |H_lp|²` a zero-phase high-pass
/// (complement of a forward–backward Butterworth low-pass). Force disturbances integrate into
/// a slow random walk of the position (`σ_x(t) ≈ σ_F·sqrt(T·t)/b_d`, millimetres over a 20 s
/// log with 10 mN of noise); the high-pass removes it from the cost while keeping the chirp's
/// band, a prefiltered output-error criterion (Ljung, System Identification, §7.2). It also
/// removes constant offsets, which is why `x₀` is not a parameter.
struct OutputErrorProblem<'a> {
    time_s: &'a [f64],
    force_n: &'a [f64],
    position_m: &'a [f64],
    initial: State,
    lowpass: Option<Butterworth>,
    p: Vector3<f64>,
    /// Last `(p, residuals)` computed, reused as the base point of the next Jacobian.
    cache: std::cell::RefCell<Option<(Vector3<f64>, Vec<f64>)>>,
}

impl OutputErrorProblem<'_> {
    fn model(&self, p: &Vector3<f64>) -> (ModelParams, State) {
        (
            ModelParams {
                mass_kg: p.x.exp(),
                damping_ns_per_m: p.y.exp(),
                coulomb_n: p.z,
            },
            self.initial,
        )
    }

    /// Raw residuals `x_sim − x_meas` at `p`; `None` when non-finite.
    fn raw_residuals(&self, p: &Vector3<f64>) -> Option<Vec<f64>> {
        let (m, s) = self.model(p);
        if !(m.mass_kg.is_finite() && m.damping_ns_per_m.is_finite() && m.coulomb_n.is_finite()) {
            return None;
        }
        let mut out = Vec::with_capacity(self.time_s.len());
        simulate_into(self.time_s, self.force_n, &m, s, &mut out);
        for (x, &meas) in out.iter_mut().zip(self.position_m) {
            *x -= meas;
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// The minimised (high-passed) residuals at `p`.
    fn residuals_at(&self, p: &Vector3<f64>) -> Option<Vec<f64>> {
        let mut r = self.raw_residuals(p)?;
        if let Some(lp) = &self.lowpass {
            let slow = lp.filtfilt(&r);
            for (v, s) in r.iter_mut().zip(slow) {
                *v -= s;
            }
        }
        Some(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, U3> for OutputErrorProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U3>;
    type ParameterStorage = Owned<f64, U3>;

    fn set_params(&mut self, p: &Vector3<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> Vector3<f64> {
        self.p
    }

    fn residuals(&self) -> Option<OVector<f64, Dyn>> {
        let r = self.residuals_at(&self.p)?;
        let out = OVector::<f64, Dyn>::from_column_slice(&r);
        if let Ok(mut c) = self.cache.try_borrow_mut() {
            *c = Some((self.p, r));
        }
        Some(out)
    }

    /// Forward differences, steps `10⁻⁶` in `ln m`, `ln b` and `10⁻⁶·max(|f_c|, 10⁻³)` in `f_c`.
    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U3>> {
        let cached = self
            .cache
            .try_borrow_mut()
            .ok()
            .and_then(|mut c| c.take())
            .and_then(|(p, r)| (p == self.p).then_some(r));
        let base = match cached {
            Some(r) => r,
            None => self.residuals_at(&self.p)?,
        };
        let mut jac = OMatrix::<f64, Dyn, U3>::zeros(base.len());
        for j in 0..3 {
            let scale = match j {
                0 | 1 => 1.0,
                _ => self.p.get(j).map_or(1.0, |v| v.abs().max(1e-3)),
            };
            let h = 1e-6 * scale;
            let mut q = self.p;
            if let Some(v) = q.get_mut(j) {
                *v += h;
            }
            let r1 = self.residuals_at(&q)?;
            for ((dst, a), b) in jac.column_mut(j).iter_mut().zip(&r1).zip(&base) {
                *dst = (a - b) / h;
            }
        }
        Some(jac)
    }
}

/// Output-error fit of the positions, started from `start` (needs `m_d, b_d > 0`) and the
/// initial state `initial`; `highpass_hz` = cutoff of the residual high-pass (`None`: raw).
pub(crate) fn output_error(
    time_s: &[f64],
    force_n: &[f64],
    position_m: &[f64],
    start: ModelParams,
    initial: State,
    highpass_hz: Option<f64>,
) -> Result<OutputErrorFit, IdentifyError> {
    check_simulable(&start).map_err(|e| {
        IdentifyError::Fit(format!(
            "the equation-error start for the output-error fit is non-physical ({e})"
        ))
    })?;
    let rate_hz = match (time_s.first(), time_s.last()) {
        (Some(a), Some(b)) if b > a => (time_s.len() - 1) as f64 / (b - a),
        _ => return Err(IdentifyError::Data("the log has no time span".into())),
    };
    // The filter names its cut-off `cutoff_hz`; here it is the high-pass option.
    let lowpass = highpass_hz
        .map(|f| Butterworth::new(2, f, rate_hz))
        .transpose()
        .map_err(|e| match e {
            IdentifyError::Option {
                field: "cutoff_hz",
                value,
                expected,
            } => IdentifyError::Option {
                field: "output_error_highpass_hz",
                value,
                expected,
            },
            other => other,
        })?;
    let problem = OutputErrorProblem {
        time_s,
        force_n,
        position_m,
        initial,
        lowpass,
        p: Vector3::new(start.mass_kg.ln(), start.damping_ns_per_m.ln(), start.coulomb_n),
        cache: std::cell::RefCell::new(None),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-9)
        .with_xtol(1e-8)
        .with_patience(100)
        .minimize(problem);
    if !report.termination.was_successful() {
        return Err(IdentifyError::Fit(format!(
            "Levenberg–Marquardt did not converge on the positions: {}",
            why_not_converged(&report.termination)
        )));
    }
    let p = problem.p;
    let (params, state) = problem.model(&p);
    let jac = problem
        .jacobian()
        .ok_or_else(|| IdentifyError::Fit("non-finite Jacobian at the output-error solution".into()))?;
    let res = problem
        .residuals_at(&p)
        .ok_or_else(|| IdentifyError::Fit("non-finite residuals at the output-error solution".into()))?;
    let raw = problem
        .raw_residuals(&p)
        .ok_or_else(|| IdentifyError::Fit("non-finite residuals at the output-error solution".into()))?;
    let n = res.len();
    let rss: f64 = res.iter().map(|v| v * v).sum();
    let raw_ss: f64 = raw.iter().map(|v| v * v).sum();
    let jtj = jac.transpose() * &jac;
    let cov_unscaled = jtj
        .try_inverse()
        .ok_or_else(|| IdentifyError::Fit("singular Jacobian at the output-error solution".into()))?;
    let sigma2 = rss / (n as f64 - 3.0);
    let se = |i: usize| {
        (sigma2 * cov_unscaled.get((i, i)).copied().unwrap_or(f64::NAN))
            .max(0.0)
            .sqrt()
    };
    // Condition number of the Jacobian with columns normalised.
    let (gn, _) = normalise(&jtj);
    Ok(OutputErrorFit {
        estimate: Estimate {
            params,
            std_errors: ModelParams {
                // Delta method: se(m) = m·se(ln m).
                mass_kg: params.mass_kg * se(0),
                damping_ns_per_m: params.damping_ns_per_m * se(1),
                coulomb_n: se(2),
            },
            condition_number: condition_from_gram(&gn),
            samples_used: n,
        },
        initial: state,
        position_rms_m: (raw_ss / n as f64).sqrt(),
        filtered_position_rms_m: (rss / n as f64).sqrt(),
        highpass_hz,
        evaluations: report.number_of_evaluations,
        termination: format!("{:?}", report.termination),
    })
}

/// Why the output-error fit stopped, in words (the solver's `Debug` text read
/// `User("residuals")` for a simulated trajectory that left the finite numbers).
fn why_not_converged(t: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason as R;
    match t {
        R::User(what) => format!(
            "the simulated positions' {what} were not finite at a trial estimate (a log without \
             enough motion or force to fit, or one far from the model)"
        ),
        R::LostPatience => "no convergence within the solver's evaluation budget".into(),
        R::Numerical(what) | R::NoImprovementPossible(what) => format!("no improvement possible ({what})"),
        other => format!("{other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::why_not_converged;
    use levenberg_marquardt::TerminationReason as R;

    #[test]
    fn a_stopped_fit_says_why_in_words() {
        let text = why_not_converged(&R::User("residuals"));
        assert!(
            !text.contains("User(") && text.contains("residuals were not finite"),
            "{text}"
        );
        assert!(why_not_converged(&R::LostPatience).contains("evaluation budget"));
    }
}
