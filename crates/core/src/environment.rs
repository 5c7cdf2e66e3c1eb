//! Virtual environments: the wall is at `x = 0`, penetration is positive.

use crate::error::{non_negative, positive, ParamError};
use crate::math::{powf, sqrt};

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
}

/// A linear spring–damper wall `F = k·x + b·ẋ` for `x > 0`, clamped at `F ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearWall {
    stiffness_n_per_m: f64,
    damping_ns_per_m: f64,
}

impl LinearWall {
    /// Stiffness finite > 0, damping finite ≥ 0.
    pub fn new(stiffness_n_per_m: f64, damping_ns_per_m: f64) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness_n_per_m: positive("stiffness_n_per_m", stiffness_n_per_m)?,
            damping_ns_per_m: non_negative("damping_ns_per_m", damping_ns_per_m)?,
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

    /// `k_e` finite > 0 (N/mⁿ), `b_e` finite ≥ 0 (N·s/mⁿ⁺¹), `n` finite > 0.
    pub fn new(stiffness: f64, damping: f64, exponent: f64) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness: positive("hunt_crossley.stiffness", stiffness)?,
            damping: non_negative("hunt_crossley.damping", damping)?,
            exponent: positive("hunt_crossley.exponent", exponent)?,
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
}

impl<E: Environment + ?Sized> Environment for &E {
    fn force_n(&self, penetration_m: f64, velocity_m_per_s: f64) -> f64 {
        (**self).force_n(penetration_m, velocity_m_per_s)
    }

    fn force_and_partials(&self, penetration_m: f64, velocity_m_per_s: f64) -> (f64, f64, f64) {
        (**self).force_and_partials(penetration_m, velocity_m_per_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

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
        struct ForceOnly;
        impl Environment for ForceOnly {
            fn force_n(&self, penetration_m: f64, _: f64) -> f64 {
                penetration_m.max(0.0)
            }
        }
        let (f, fx, fv) = ForceOnly.force_and_partials(0.01, 0.0);
        assert!(f == 0.01 && fx.is_nan() && fv.is_nan());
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
}
