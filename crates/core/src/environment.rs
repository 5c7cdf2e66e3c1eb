//! Virtual environments: the wall is at `x = 0`, penetration is positive.

use crate::error::{non_negative, positive, within, ParamError};
use crate::math::{powf, sqrt};

/// Largest wall stiffness, N/m (N/mⁿ for [`HuntCrossley`]): ten times the Z-width
/// search's cap, far above what any device renders; beyond it a wall's forces overflow
/// the sums that judge a run (a 1e308 N/m wall gave an RMSE of inf).
pub const MAX_WALL_STIFFNESS_N_PER_M: f64 = 1e9;

/// Smallest Hunt–Crossley exponent `n`.
pub const MIN_HUNT_CROSSLEY_EXPONENT: f64 = 0.1;
/// Largest Hunt–Crossley exponent `n`.
pub const MAX_HUNT_CROSSLEY_EXPONENT: f64 = 10.0;

/// Largest wall damping, N·s/m (N·s/mⁿ⁺¹ for [`HuntCrossley`]): the bound of a device's
/// damping (`DeviceParams::MAX_PARAMETER`).
pub const MAX_WALL_DAMPING_NS_PER_M: f64 = 1e6;

/// A virtual environment: the force (N, positive pushing out of the wall) at a
/// penetration (m) and penetration rate (m/s). Out of contact (`penetration ≤ 0`)
/// the force is zero; a wall never pulls, so the force is never negative.
pub trait Environment {
    /// Force at `penetration_m` moving at `velocity_m_per_s`.
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64;

    /// The force and its partial derivatives, `(F, ∂F/∂x, ∂F/∂ẋ)` in N, N/m and
    /// N·s/m, at `penetration_m` moving at `velocity_m_per_s`, for solvers that can
    /// use a slope (the virtual coupling's proxy solve takes Newton steps with it).
    ///
    /// `F` must be exactly [`force_n`](Self::force_n). Where `F` has a kink (contact,
    /// the clamp at `F = 0`) either one-sided derivative will do. The provided
    /// implementation knows no slope and returns NaN partials; a solver then falls
    /// back to derivative-free steps, so an environment that implements only
    /// `force_n` still works, just more slowly.
    #[inline]
    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        (self.force_n(penetration_m, velocity_m_per_s), f64::NAN, f64::NAN)
    }

    /// Whether the force is cheaper and smoother in the root of the penetration,
    /// `w = √x`, than in `x`, so that a solver should take its steps in `w` with
    /// [`proxy_force_at_root`](Self::proxy_force_at_root). Hunt–Crossley
    /// with `n = 1.5` is `w³(k_e + b_e ẋ)`: a polynomial in `w`, where in `x` every
    /// evaluation takes a square root. The provided implementation says no.
    #[inline]
    fn smooth_in_root(&self) -> bool {
        false
    }

    /// The force on a proxy at penetration `x = w²` (`w ≥ 0`, in √m) that was at
    /// `previous_m` one period `T` before, so that it moves at `ẋ = (w² − x₋)/T`:
    /// `G(w) = F(w², (w² − x₋)/T)` and its derivatives in `w` ([`RootForce`]),
    ///
    /// ```text
    /// dG/dw = 2w·(∂F/∂x + (∂F/∂ẋ)/T)
    /// ```
    ///
    /// (NaN where [`force_and_partials`](Self::force_and_partials) gives no slope),
    /// and, where the override knows them, the derivatives of order 2 to 5 (a solver
    /// then takes higher-order steps). `G` equals [`force_n`](Self::force_n) there up to
    /// rounding: an override may evaluate it in another order. The provided
    /// implementation squares `w`, calls `force_and_partials` and knows no
    /// curvature.
    #[inline]
    fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
        proxy_force_from_partials(self, root, previous_m, inv_period_per_s)
    }
}

/// [`Environment::proxy_force_at_root`] from [`Environment::force_and_partials`].
#[inline]
fn proxy_force_from_partials<E: Environment + ?Sized>(
    environment: &E,
    root: f64,
    previous_m: f64,
    inv_period_per_s: f64,
) -> RootForce {
    let x = root * root;
    let (f, df_dx, df_dv) = environment.force_and_partials(x, (x - previous_m) * inv_period_per_s);
    RootForce {
        force_n: f,
        slope: 2.0 * root * (df_dx + df_dv * inv_period_per_s),
        higher: [f64::NAN; 4],
    }
}

/// `G(w)` and its derivatives in `w`, from [`Environment::proxy_force_at_root`].
/// The curvatures are promised only where `G` is smooth on all of `w ≥ 0` (no
/// clamp at `F = 0` within reach of a step), since a solver extrapolates with them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootForce {
    /// `G`, N.
    pub force_n: f64,
    /// `dG/dw` (NaN: unknown).
    pub slope: f64,
    /// `[d²G/dw², d³G/dw³, d⁴G/dw⁴, d⁵G/dw⁵]`: NaN where unknown, or where `G` may
    /// have a kink within reach. A solver takes higher-order steps only when all four
    /// are finite (for a polynomial of degree five they describe `G` completely).
    pub higher: [f64; 4],
}

/// A linear spring–damper wall `F = k·x + b·ẋ` for `x > 0`, clamped at `F ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearWall {
    stiffness_n_per_m: f64,
    damping_ns_per_m: f64,
}

impl LinearWall {
    /// Stiffness finite > 0 and at most [`MAX_WALL_STIFFNESS_N_PER_M`], damping finite
    /// ≥ 0 and at most [`MAX_WALL_DAMPING_NS_PER_M`].
    pub fn new(stiffness_n_per_m: f64, damping_ns_per_m: f64) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness_n_per_m: within(
                "stiffness_n_per_m",
                positive("stiffness_n_per_m", stiffness_n_per_m)?,
                0.0,
                MAX_WALL_STIFFNESS_N_PER_M,
                "a stiffness of at most 1e9 N/m",
            )?,
            damping_ns_per_m: within(
                "damping_ns_per_m",
                non_negative("damping_ns_per_m", damping_ns_per_m)?,
                0.0,
                MAX_WALL_DAMPING_NS_PER_M,
                "a damping of at most 1e6 N·s/m",
            )?,
        })
    }

    /// Stiffness, N/m.
    pub const fn stiffness_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m
    }

    /// Damping, N·s/m.
    pub const fn damping_ns_per_m(&self) -> f64 {
        self.damping_ns_per_m
    }
}

impl Environment for LinearWall {
    #[inline]
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
        if penetration_m > 0.0 {
            (self.stiffness_n_per_m * penetration_m + self.damping_ns_per_m * velocity_m_per_s).max(0.0)
        } else {
            0.0
        }
    }

    #[inline]
    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        let f = self.force_n(penetration_m, velocity_m_per_s);
        if f > 0.0 {
            (f, self.stiffness_n_per_m, self.damping_ns_per_m)
        } else {
            (f, 0.0, 0.0)
        }
    }
}

/// Hunt–Crossley contact `F = k_e xⁿ + b_e xⁿ ẋ` (paper eq 44), clamped at `F ≥ 0`.
/// The paper's experiment uses `k_e = 5000`, `b_e = 100`, `n = 1.5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HuntCrossley {
    stiffness: f64,
    damping: f64,
    exponent: f64,
}

impl HuntCrossley {
    /// The paper's environment (section V).
    pub const PAPER: HuntCrossley = HuntCrossley {
        stiffness: 5000.0,
        damping: 100.0,
        exponent: 1.5,
    };

    /// `k_e` finite > 0 (N/mⁿ) and at most [`MAX_WALL_STIFFNESS_N_PER_M`], `b_e` finite
    /// ≥ 0 (N·s/mⁿ⁺¹) and at most [`MAX_WALL_DAMPING_NS_PER_M`], `n` from [`MIN_HUNT_CROSSLEY_EXPONENT`] to [`MAX_HUNT_CROSSLEY_EXPONENT`].
    pub fn new(stiffness: f64, damping: f64, exponent: f64) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness: within(
                "hunt_crossley.stiffness",
                positive("hunt_crossley.stiffness", stiffness)?,
                0.0,
                MAX_WALL_STIFFNESS_N_PER_M,
                "a stiffness of at most 1e9 N/m^n",
            )?,
            damping: within(
                "hunt_crossley.damping",
                non_negative("hunt_crossley.damping", damping)?,
                0.0,
                MAX_WALL_DAMPING_NS_PER_M,
                "a damping of at most 1e6 N·s/m^(n+1)",
            )?,
            // 1 to 2 in the literature (1.5 for most tissue and the paper); 5e-324 made
            // the wall a force step, 1e300 a wall with no force below 1 m.
            exponent: within(
                "hunt_crossley.exponent",
                exponent,
                MIN_HUNT_CROSSLEY_EXPONENT,
                MAX_HUNT_CROSSLEY_EXPONENT,
                "an exponent from 0.1 to 10",
            )?,
        })
    }

    /// `(k_e, b_e, n)`.
    pub const fn parameters(&self) -> (f64, f64, f64) {
        (self.stiffness, self.damping, self.exponent)
    }

    /// `(xⁿ, n·xⁿ⁻¹)` for `x > 0`, `xⁿ` computed exactly as in `force_n`: for the
    /// paper's n = 1.5 `(x·√x, 1.5·√x)`, otherwise `xⁿ⁻¹ = xⁿ/x`.
    #[inline]
    fn power_and_slope(&self, penetration_m: f64) -> (f64, f64) {
        if self.exponent == 1.5 {
            let s = sqrt(penetration_m);
            (penetration_m * s, 1.5 * s)
        } else {
            let xn = powf(penetration_m, self.exponent);
            (xn, self.exponent * (xn / penetration_m))
        }
    }
}

impl Environment for HuntCrossley {
    #[inline]
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
        if penetration_m > 0.0 {
            // The paper's n = 1.5 is x·√x, a tenth of the cost of a general pow (the
            // virtual coupling's proxy solve evaluates this every step).
            let xn = if self.exponent == 1.5 {
                penetration_m * sqrt(penetration_m)
            } else {
                powf(penetration_m, self.exponent)
            };
            (xn * (self.stiffness + self.damping * velocity_m_per_s)).max(0.0)
        } else {
            0.0
        }
    }

    /// `∂F/∂x = n·xⁿ⁻¹(k_e + b_e ẋ)`, `∂F/∂ẋ = b_e xⁿ` where `F > 0`; zero where clamped.
    #[inline]
    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        if penetration_m > 0.0 {
            let (xn, dxn) = self.power_and_slope(penetration_m);
            let g = self.stiffness + self.damping * velocity_m_per_s;
            let f = (xn * g).max(0.0);
            if f > 0.0 {
                return (f, dxn * g, self.damping * xn);
            }
            (f, 0.0, 0.0)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// For the paper's `n = 1.5` only.
    #[inline]
    fn smooth_in_root(&self) -> bool {
        self.exponent == 1.5
    }

    /// For `n = 1.5`, `G = w³·(k_e + b_e ẋ) = c₀w³ + c₁w⁵` with `c₁ = b_e/T` and
    /// `c₀ = k_e − c₁x₋`: no square root, and the coefficients do not wait for `w`.
    ///
    /// ```text
    /// dG/dw = w²·(3g + 2c₁w²),  d²G/dw² = w·(6g + 14c₁w²),  d³G/dw³ = 6g + 54c₁w²,
    /// g = c₀ + c₁w²
    /// ```
    ///
    /// The curvatures are NaN where `c₀ < 0`: the force then clamps at 0 below
    /// `w = √(−c₀/c₁)`. Other exponents take the provided path.
    #[inline]
    fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
        if self.exponent != 1.5 {
            return proxy_force_from_partials(self, root, previous_m, inv_period_per_s);
        }
        let c1 = self.damping * inv_period_per_s;
        let c0 = self.stiffness - c1 * previous_m;
        // With `c₀ ≥ 0` no `w ≥ 0` has `G` clamped: a polynomial everywhere.
        let smooth = if c0 >= 0.0 { 1.0 } else { f64::NAN };
        if root > 0.0 {
            let w2 = root * root;
            let rate_term = c1 * w2;
            let g = c0 + rate_term;
            let f = (w2 * root * g).max(0.0);
            if f > 0.0 {
                return RootForce {
                    force_n: f,
                    slope: w2 * (3.0 * g + 2.0 * rate_term),
                    higher: [
                        smooth * root * (6.0 * g + 14.0 * rate_term),
                        smooth * (6.0 * g + 54.0 * rate_term),
                        smooth * 120.0 * c1 * root,
                        smooth * 120.0 * c1,
                    ],
                };
            }
        }
        RootForce {
            force_n: 0.0,
            slope: 0.0,
            higher: [0.0, 6.0 * c0, 0.0, 120.0 * c1].map(|d| smooth * d),
        }
    }
}

impl<E: Environment + ?Sized> Environment for &E {
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
        (**self).force_n(penetration_m, velocity_m_per_s)
    }

    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        (**self).force_and_partials(penetration_m, velocity_m_per_s)
    }

    fn smooth_in_root(&self) -> bool {
        (**self).smooth_in_root()
    }

    fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
        (**self).proxy_force_at_root(root, previous_m, inv_period_per_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    extern crate std;
    use std::format;

    #[test]
    fn a_hunt_crossley_exponent_is_between_a_tenth_and_ten() {
        for n in [0.1, 1.0, 1.5, 2.0, 10.0] {
            assert!(HuntCrossley::new(5000.0, 100.0, n).is_ok(), "{n}");
        }
        for n in [5e-324, 0.099, 10.5, 1e300, f64::NAN, 0.0, -1.5] {
            assert_eq!(
                HuntCrossley::new(5000.0, 100.0, n).unwrap_err().field,
                "hunt_crossley.exponent",
                "{n}"
            );
        }
    }

    #[test]
    fn walls_beyond_the_bounds_are_refused_naming_the_field() {
        assert!(LinearWall::new(MAX_WALL_STIFFNESS_N_PER_M, MAX_WALL_DAMPING_NS_PER_M).is_ok());
        assert!(HuntCrossley::new(MAX_WALL_STIFFNESS_N_PER_M, MAX_WALL_DAMPING_NS_PER_M, 1.5).is_ok());
        let e = LinearWall::new(1e308, 0.0).unwrap_err();
        assert_eq!((e.field, e.value), ("stiffness_n_per_m", 1e308));
        assert!(e.expected.contains("at most 1e9 N/m"), "{e}");
        let e = LinearWall::new(1e3, 2e6).unwrap_err();
        assert_eq!(e.field, "damping_ns_per_m");
        let e = HuntCrossley::new(2e9, 0.0, 1.5).unwrap_err();
        assert_eq!(e.field, "hunt_crossley.stiffness");
        let e = HuntCrossley::new(1e3, 1e300, 1.5).unwrap_err();
        assert_eq!(e.field, "hunt_crossley.damping");
    }

    #[test]
    fn hunt_crossley_by_hand() {
        let hc = HuntCrossley::PAPER;
        // 4 mm at rest: 5000 · 0.004^1.5 = 1.2649 N; displayed stiffness 316 N/m.
        let f = hc.force_n(0.004, 0.0);
        assert!((f - 5000.0 * 0.004f64 * 0.004f64.sqrt()).abs() < 1e-12);
        assert_eq!(hc.force_n(-0.001, 0.0), 0.0);
        assert_eq!(hc.force_n(0.001, -100.0), 0.0);
    }

    #[test]
    fn partials_match_the_force() {
        let envs = [
            AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
            AnyEnvironment::HuntCrossley(HuntCrossley::new(3000.0, 20.0, 1.3).unwrap()),
            AnyEnvironment::Linear(LinearWall::new(5000.0, 20.0).unwrap()),
        ];
        for env in envs {
            for x in [-0.001, 0.0, 1e-6, 0.004, 0.0159, 0.1] {
                for v in [-100.0, -0.5, 0.0, 0.5] {
                    let (f, fx, fv) = env.force_and_partials(x, v);
                    assert_eq!(f.to_bits(), env.force_n(x, v).to_bits(), "{env:?} {x} {v}");
                    if f > 0.0 {
                        let (hx, hv) = (1e-7 * x, 1e-6);
                        let fx_fd = (env.force_n(x + hx, v) - env.force_n(x - hx, v)) / (2.0 * hx);
                        let fv_fd = (env.force_n(x, v + hv) - env.force_n(x, v - hv)) / (2.0 * hv);
                        assert_relative_eq!(fx, fx_fd, max_relative = 1e-6);
                        assert_relative_eq!(fv, fv_fd, max_relative = 1e-6, epsilon = 1e-12);
                    } else {
                        assert_eq!((fx, fv), (0.0, 0.0), "{env:?} {x} {v}");
                    }
                }
            }
        }
        // An environment with only `force_n` gives no slope.
        let (f, fx, fv) = ForceOnly.force_and_partials(0.01, 0.0);
        assert!(f == 0.01 && fx.is_nan() && fv.is_nan());
    }

    /// An environment with `force_n` only: the provided methods know no slope.
    struct ForceOnly;

    impl Environment for ForceOnly {
        fn force_n(&self, penetration_m: f64, _: f64) -> f64 {
            penetration_m.max(0.0)
        }
    }

    /// `(k, b, n)` of a Hunt–Crossley contact, `(k, b, 1)` of a linear wall.
    fn env_parameters(env: &AnyEnvironment) -> (f64, f64, f64) {
        match env {
            AnyEnvironment::HuntCrossley(h) => h.parameters(),
            AnyEnvironment::Linear(w) => (w.stiffness_n_per_m(), w.damping_ns_per_m(), 1.0),
        }
    }

    #[test]
    fn proxy_force_at_root_is_the_force_at_the_square_with_its_derivatives() {
        let envs = [
            AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
            AnyEnvironment::HuntCrossley(HuntCrossley::new(3000.0, 20.0, 1.5).unwrap()),
            AnyEnvironment::HuntCrossley(HuntCrossley::new(2e5, 0.0, 1.5).unwrap()),
            AnyEnvironment::HuntCrossley(HuntCrossley::new(3000.0, 20.0, 1.3).unwrap()),
            AnyEnvironment::Linear(LinearWall::new(5000.0, 20.0).unwrap()),
        ];
        let mut checked = [0u32; 3];
        for env in envs {
            let root_form = matches!(env, AnyEnvironment::HuntCrossley(_)) && env_parameters(&env).2 == 1.5;
            assert_eq!(env.smooth_in_root(), root_form, "{env:?}");
            for w in [0.0, 1e-4, 0.01, 0.07, 0.126, 0.3] {
                for previous in [0.0, 1e-3, 0.0159, 0.05] {
                    for inv_t in [500.0, 1000.0, 1e4] {
                        let case = format!("{env:?}, w = {w}, x₋ = {previous}, 1/T = {inv_t}");
                        let at = |w: f64| env.proxy_force_at_root(w, previous, inv_t);
                        let g = at(w);
                        let x = w * w;
                        let rate = (x - previous) * inv_t;
                        let f = env.force_n(x, rate);
                        if root_form {
                            // The same force up to rounding, which is relative to the terms
                            // of `k_e + b_e ẋ` (they cancel where the proxy pulls out fast).
                            let (k, b, _) = env_parameters(&env);
                            let terms = x * w * (k + (b * rate).abs());
                            assert!(
                                (g.force_n - f).abs() <= 1e-14 * f + 8.0 * f64::EPSILON * terms,
                                "{case}"
                            );
                        } else {
                            // The provided path: `force_and_partials` at the square, exactly.
                            assert_eq!(g.force_n.to_bits(), f.to_bits(), "{case}");
                            assert!(g.higher.iter().all(|d| d.is_nan()), "{case}");
                        }
                        // `c₀ = k_e − b_e x₋/T < 0` clamps the force below some `w`: no
                        // curvature is promised there.
                        if root_form {
                            let (k, b, _) = env_parameters(&env);
                            let c1 = b * inv_t;
                            let c0 = k - c1 * previous;
                            assert!(g.higher.iter().all(|d| d.is_nan() == (c0 < 0.0)), "{case}");
                            if w == 0.0 && c0 >= 0.0 {
                                // `c₀w³ + c₁w⁵` at 0.
                                let expected = [0.0, 6.0 * c0, 0.0, 120.0 * c1];
                                assert_eq!((g.force_n, g.slope, g.higher), (0.0, 0.0, expected), "{case}");
                            }
                        }
                        // Through a reference, as a solver generic over `&E` sees it.
                        let reference: &AnyEnvironment = &env;
                        let by_reference =
                            <&AnyEnvironment as Environment>::proxy_force_at_root(&reference, w, previous, inv_t);
                        assert_eq!(format!("{by_reference:?}"), format!("{g:?}"), "{case}");
                        let smooth = <&AnyEnvironment as Environment>::smooth_in_root(&reference);
                        assert_eq!(smooth, root_form, "{case}");
                        if f <= 0.0 || w == 0.0 {
                            assert_eq!(g.slope, 0.0, "{case}");
                            continue;
                        }
                        // Central differences of the force and of each derivative.
                        let h = 1e-5 * w;
                        let fd = |q: fn(&RootForce) -> f64| (q(&at(w + h)) - q(&at(w - h))) / (2.0 * h);
                        assert_relative_eq!(g.slope, fd(|g| g.force_n), max_relative = 1e-7);
                        checked[0] += 1;
                        // A difference of `q` is good to the rounding of `q` over `h`.
                        let close = |exact: f64, q: fn(&RootForce) -> f64| {
                            (exact - fd(q)).abs() <= 1e-7 * exact.abs() + 1e-12 * q(&g).abs() / h
                        };
                        if g.higher[0].is_finite() {
                            assert!(close(g.higher[0], |g| g.slope), "{case}");
                            assert!(close(g.higher[1], |g| g.higher[0]), "{case}");
                            assert!(close(g.higher[2], |g| g.higher[1]), "{case}");
                            assert!(close(g.higher[3], |g| g.higher[2]), "{case}");
                            checked[1] += 1;
                        } else {
                            checked[2] += 1;
                        }
                    }
                }
            }
        }
        // Slopes on every environment, curvatures in the root form, and the cases without.
        assert!(checked[0] > 200 && checked[1] > 100 && checked[2] > 50, "{checked:?}");
        let g = ForceOnly.proxy_force_at_root(0.1, 0.0, 500.0);
        assert!(!ForceOnly.smooth_in_root());
        assert!(g.force_n == 0.1 * 0.1 && g.slope.is_nan() && g.higher.iter().all(|d| d.is_nan()));
    }

    #[test]
    fn linear_wall_never_pulls() {
        let w = LinearWall::new(1000.0, 10.0).unwrap();
        assert_eq!(w.force_n(0.01, 0.0), 10.0);
        assert_eq!(w.force_n(0.001, -1.0), 0.0);
        assert_eq!(w.force_n(0.0, 1.0), 0.0);
        assert!(LinearWall::new(0.0, 0.0).is_err());
    }
}

/// Any of the built-in environments, for callers that choose one at run time
/// (CLI, C ABI, Python) without generics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyEnvironment {
    /// A linear spring–damper wall.
    Linear(LinearWall),
    /// A Hunt–Crossley contact.
    HuntCrossley(HuntCrossley),
}

impl Environment for AnyEnvironment {
    #[inline]
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
        match self {
            AnyEnvironment::Linear(w) => w.force_n(penetration_m, velocity_m_per_s),
            AnyEnvironment::HuntCrossley(h) => h.force_n(penetration_m, velocity_m_per_s),
        }
    }

    #[inline]
    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        match self {
            AnyEnvironment::Linear(w) => w.force_and_partials(penetration_m, velocity_m_per_s),
            AnyEnvironment::HuntCrossley(h) => h.force_and_partials(penetration_m, velocity_m_per_s),
        }
    }

    #[inline]
    fn smooth_in_root(&self) -> bool {
        match self {
            AnyEnvironment::Linear(w) => w.smooth_in_root(),
            AnyEnvironment::HuntCrossley(h) => h.smooth_in_root(),
        }
    }

    #[inline]
    fn proxy_force_at_root(&self, root: f64, previous_m: f64, inv_period_per_s: f64) -> RootForce {
        match self {
            AnyEnvironment::Linear(w) => w.proxy_force_at_root(root, previous_m, inv_period_per_s),
            AnyEnvironment::HuntCrossley(h) => h.proxy_force_at_root(root, previous_m, inv_period_per_s),
        }
    }
}
