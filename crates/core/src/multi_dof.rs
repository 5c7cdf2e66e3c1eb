//! Multi-DOF rendering: the paper's "straightforward" extension (section V) of the
//! 1-DOF controllers to 3-DOF positions and forces.
//!
//! # What the per-axis reading assumes
//!
//! The ISS certificate of [`crate::iss`] is derived for one axis with its own
//! `m_d`, `b_d`. Applying it to N axes means:
//!
//! - **One controller per axis.** Axis `i` measures its own displayed stiffness
//!   `k_dis,i(n) = F_e,i(n)/x_i(n)` (eq 1 per component) and is limited by its own
//!   rate boundary (eqs 27–29 / 38) and compensator state. [`MultiAxis`] does this.
//! - **Cross-coupling is ignored.** The device is assumed diagonal (no inertia or
//!   damping coupling between axes) and the environment force of axis `i` is
//!   assumed to depend on `x_i` only. That is exact for walls aligned with the
//!   axes; for a tilted wall it holds once the motion is decomposed along the
//!   contact normal, which [`NormalAxis`] does: one 1-DOF controller along the
//!   unit normal `n̂`, with `x_n = p·n̂`, `ẋ_n = v·n̂`, `F_n = F_e·n̂`.
//! - **Each axis is sign-symmetric.** The 1-DOF convention has the wall at `x = 0`
//!   with penetration positive. Per axis, a negative penetration component with a
//!   negative force component is a contact from the other side: the axis runs its
//!   controller on the mirrored sample (`−x_i`, `−ẋ_i`, `−F_e,i`) and mirrors the
//!   force back. Every other sample is passed unchanged, so a positive-side
//!   trajectory sees exactly the 1-DOF controller. Controllers that carry their own
//!   environment model instead of using `F_e` (virtual coupling's proxy) render that
//!   model on the positive side of each axis only.
//!
//! For an axis-aligned wall the per-axis reading gives on the contact axis exactly
//! the 1-DOF result and zero on the others. For a wall tilted in the `x–y` plane
//! with `p = d·n̂` and `F_e = f·n̂` every axis measures the same `k_dis = f/d`, so
//! the per-axis force is again `k_c·d·n̂`, the 1-DOF result along the normal —
//! as long as the per-axis limits see the same history (same device on every axis).

use crate::controller::{Controller, Diagnostics, Sample};
use crate::error::ParamError;
use crate::math::sqrt;

/// One sample of an `N`-axis loop: vectors of penetration, velocity and environment force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VectorSample<const N: usize> {
    /// Penetration vector, m (per axis: positive or negative side of the wall).
    pub penetration_m: [f64; N],
    /// Velocity vector, m/s.
    pub velocity_m_per_s: [f64; N],
    /// Environment force vector, N.
    pub env_force_n: [f64; N],
}

impl<const N: usize> Default for VectorSample<N> {
    fn default() -> Self {
        Self {
            penetration_m: [0.0; N],
            velocity_m_per_s: [0.0; N],
            env_force_n: [0.0; N],
        }
    }
}

impl<const N: usize> VectorSample<N> {
    /// The 1-DOF sample of axis `i` (no mirroring), or `None` past the last axis.
    pub fn axis(&self, i: usize) -> Option<Sample> {
        Some(Sample {
            position_m: *self.penetration_m.get(i)?,
            velocity_m_per_s: *self.velocity_m_per_s.get(i)?,
            env_force_n: *self.env_force_n.get(i)?,
        })
    }

    /// The per-axis samples (no mirroring).
    pub fn axes(&self) -> [Sample; N] {
        core::array::from_fn(|i| Sample {
            position_m: self.penetration_m.get(i).copied().unwrap_or(0.0),
            velocity_m_per_s: self.velocity_m_per_s.get(i).copied().unwrap_or(0.0),
            env_force_n: self.env_force_n.get(i).copied().unwrap_or(0.0),
        })
    }
}

/// Mirrors a contact from the negative side of an axis (`x < 0` and `F_e < 0`) to the
/// positive side: `(−x, −ẋ, −F_e)`, and returns the sign to apply to the controller's
/// force. Every other sample (positive side, out of contact, zero, NaN) passes as it
/// is (sign +1), so a positive-side trajectory sees exactly the 1-DOF controller.
#[inline]
fn mirror(sample: &Sample) -> (Sample, f64) {
    if sample.position_m < 0.0 && sample.env_force_n < 0.0 {
        (
            Sample {
                position_m: -sample.position_m,
                velocity_m_per_s: -sample.velocity_m_per_s,
                env_force_n: -sample.env_force_n,
            },
            -1.0,
        )
    } else {
        (*sample, 1.0)
    }
}

/// `N` independent 1-DOF controllers, one per axis (the per-axis `k_dis` reading;
/// see the module docs for its assumptions).
///
/// ```
/// use haptic_iss_core::controllers::IssController;
/// use haptic_iss_core::multi_dof::MultiAxis;
/// use haptic_iss_core::{DeviceParams, Sample, SamplingPeriod};
///
/// let c1 = IssController::c1(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
/// let mut three = MultiAxis::<_, 3>::replicate(c1);
/// // A wall normal to z: only z is in contact (k_dis = 100 N/m at 1 mm).
/// let touch = [Sample::new(0.0, 0.0), Sample::new(0.0, 0.0), Sample::new(0.001, 0.1)];
/// three.step(&touch); // first contact sample: the rate limit renders 0
/// let f = three.step(&touch);
/// assert_eq!(f[0], 0.0);
/// assert_eq!(f[1], 0.0);
/// assert!((f[2] - 0.1).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct MultiAxis<C, const N: usize> {
    axes: [C; N],
}

impl<C: Controller, const N: usize> MultiAxis<C, N> {
    /// One controller per axis, as given (axes may differ, e.g. per-axis device parameters).
    pub fn new(axes: [C; N]) -> Self {
        Self { axes }
    }

    /// The same controller (configuration and initial state) on every axis.
    pub fn replicate(controller: C) -> Self
    where
        C: Clone,
    {
        Self {
            axes: core::array::from_fn(|_| controller.clone()),
        }
    }

    /// One step on every axis: axis `i` runs its controller on the mirrored sample
    /// `i` (module docs) and returns its force, N.
    #[inline]
    pub fn step(&mut self, samples: &[Sample; N]) -> [f64; N] {
        let mut out = [0.0; N];
        for ((c, s), f) in self.axes.iter_mut().zip(samples.iter()).zip(out.iter_mut()) {
            let (m, sign) = mirror(s);
            *f = sign * c.step(&m);
        }
        out
    }

    /// [`Self::step`] from penetration, velocity and force vectors.
    #[inline]
    pub fn step_vectors(&mut self, sample: &VectorSample<N>) -> [f64; N] {
        self.step(&sample.axes())
    }

    /// Replay: runs every sample vector, writing one force vector per sample into
    /// `forces` (stops at the shorter of the two).
    pub fn process_block(&mut self, samples: &[[Sample; N]], forces: &mut [[f64; N]]) {
        for (s, f) in samples.iter().zip(forces.iter_mut()) {
            *f = self.step(s);
        }
    }

    /// Resets every axis.
    pub fn reset(&mut self) {
        for c in &mut self.axes {
            c.reset();
        }
    }

    /// Diagnostics of the last step of every axis (of the mirrored sample: stiffnesses
    /// are ≥ 0, the forces are those of the positive side).
    pub fn diagnostics(&self) -> [Diagnostics; N] {
        let mut out = [Diagnostics::default(); N];
        for (c, d) in self.axes.iter().zip(out.iter_mut()) {
            *d = c.diagnostics();
        }
        out
    }

    /// The controller of axis `i`.
    pub fn axis(&self, i: usize) -> Option<&C> {
        self.axes.get(i)
    }
}

/// A validated unit normal of a 3-D wall (pointing *into* the wall, so that the
/// penetration `x_n = p·n̂` is positive inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitNormal([f64; 3]);

impl UnitNormal {
    /// Normalises `direction`; it must be finite and non-zero.
    pub fn new(direction: [f64; 3]) -> Result<Self, ParamError> {
        let [a, b, c] = direction;
        let norm = sqrt(a * a + b * b + c * c);
        if norm.is_finite() && norm >= f64::MIN_POSITIVE {
            return Ok(Self([a / norm, b / norm, c / norm]));
        }
        // Only where the squared length over- or underflows, scaled by the largest
        // component first: (1e300, 1e300, 0) and (1e-200, 1e-200, 0) are directions too.
        let finite = direction.iter().all(|v| v.is_finite());
        let largest = direction.iter().fold(0.0_f64, |m, v| m.max(libm::fabs(*v)));
        if !(finite && largest > 0.0) {
            return Err(ParamError::new(
                "normal",
                if finite { largest } else { norm },
                "a finite, non-zero direction vector",
            ));
        }
        let [a, b, c] = direction.map(|v| v / largest);
        let norm = sqrt(a * a + b * b + c * c);
        Ok(Self([a / norm, b / norm, c / norm]))
    }

    /// The unit vector.
    pub const fn components(&self) -> [f64; 3] {
        self.0
    }

    /// `v·n̂`.
    #[inline]
    pub fn dot(&self, v: &[f64; 3]) -> f64 {
        let [a, b, c] = self.0;
        let [x, y, z] = *v;
        a * x + b * y + c * z
    }
}

/// A 1-DOF controller along the contact normal of a 3-D wall: `x_n = p·n̂`,
/// `ẋ_n = v·n̂`, `F_n = F_e·n̂` go through the controller, which returns `F_c,n`;
/// the commanded force is `F_c,n·n̂ + F_t`, where `F_t = F_e − F_n·n̂` is the
/// tangential part of the environment force, passed through unchanged (friction
/// and tangential coupling are outside the paper's certificate).
#[derive(Debug, Clone, Copy)]
pub struct NormalAxis<C> {
    normal: UnitNormal,
    controller: C,
}

impl<C: Controller> NormalAxis<C> {
    /// A controller along `normal`.
    pub fn new(normal: UnitNormal, controller: C) -> Self {
        Self { normal, controller }
    }

    /// The normal.
    pub const fn normal(&self) -> UnitNormal {
        self.normal
    }

    /// The 1-DOF sample along the normal.
    pub fn normal_sample(&self, sample: &VectorSample<3>) -> Sample {
        Sample {
            position_m: self.normal.dot(&sample.penetration_m),
            velocity_m_per_s: self.normal.dot(&sample.velocity_m_per_s),
            env_force_n: self.normal.dot(&sample.env_force_n),
        }
    }

    /// One step; returns the force vector, N: the controller's normal force `f_n·n̂`
    /// plus the environment's tangential force `F_e − (F_e·n̂)n̂`, passed unchanged.
    ///
    /// Safe output: the vector is always finite. A non-finite input holds the normal
    /// force (the controller's rule: a NaN in any component of the position or velocity
    /// makes its projection NaN). The tangential part is dropped where it is not finite
    /// (a non-finite environment force, or a sum that overflows near `f64::MAX`),
    /// leaving the finite normal force alone; a bad position or velocity with a finite
    /// `F_e` keeps passing `F_e`'s tangential part.
    pub fn step(&mut self, sample: &VectorSample<3>) -> [f64; 3] {
        let s = self.normal_sample(sample);
        let f_n = self.controller.step(&s);
        let [nx, ny, nz] = self.normal.0;
        let [fx, fy, fz] = sample.env_force_n;
        let f_en = s.env_force_n;
        let normal = [f_n * nx, f_n * ny, f_n * nz];
        let t = [fx - f_en * nx, fy - f_en * ny, fz - f_en * nz];
        let out = [normal[0] + t[0], normal[1] + t[1], normal[2] + t[2]];
        if out.iter().all(|x| x.is_finite()) {
            out
        } else {
            normal
        }
    }

    /// Resets the controller.
    pub fn reset(&mut self) {
        self.controller.reset();
    }

    /// Diagnostics of the normal axis.
    pub fn diagnostics(&self) -> Diagnostics {
        self.controller.diagnostics()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::{AnyController, ControllerKind, ControllerSpec, IssController};
    use crate::environment::{Environment, HuntCrossley};
    use crate::{Compensator, DeviceParams, SamplingPeriod};

    /// A press into a Hunt–Crossley wall and release: penetration 0 → 5 mm → −1 mm.
    fn press(n: usize) -> impl Iterator<Item = Sample> {
        let hc = HuntCrossley::PAPER;
        let t = 0.002;
        (0..n).map(move |i| {
            let s = i as f64 / n as f64;
            let x = 0.006 * libm::sin(core::f64::consts::PI * s) - 0.001;
            let v = 0.006 * core::f64::consts::PI / (n as f64 * t) * libm::cos(core::f64::consts::PI * s);
            Sample {
                position_m: x,
                velocity_m_per_s: v,
                env_force_n: hc.force_n(x, v),
            }
        })
    }

    /// The paper's controllers (for the tilted-wall test, which needs `F_e` to be used).
    fn controllers() -> [AnyController; 3] {
        let mk = |k| AnyController::from_spec(&ControllerSpec::paper(k)).unwrap();
        [
            mk(ControllerKind::C1),
            mk(ControllerKind::C2),
            mk(ControllerKind::PassThrough),
        ]
    }

    #[test]
    fn single_axis_trajectory_gives_the_1dof_result_and_zero_elsewhere() {
        // Every registered kind, including those added later.
        for kind in ControllerKind::ALL {
            let c = AnyController::from_spec(&ControllerSpec::paper(kind)).unwrap();
            for axis in 0..3 {
                let mut one = c;
                let mut three = MultiAxis::<_, 3>::replicate(c);
                let mut contacts = 0;
                for s in press(400) {
                    let want = one.step(&s);
                    let mut v = [Sample::default(); 3];
                    v[axis] = s;
                    let got = three.step(&v);
                    for (i, g) in got.iter().enumerate() {
                        if i == axis {
                            assert_eq!(*g, want, "{} axis {axis}", c.name());
                        } else {
                            assert_eq!(*g, 0.0);
                        }
                    }
                    contacts += usize::from(want > 0.0);
                }
                assert!(contacts > 100, "the trajectory must touch the wall");
            }
        }
    }

    #[test]
    fn negative_side_is_the_mirror_image() {
        let c = IssController::c2(
            DeviceParams::OMEGA7,
            SamplingPeriod::PAPER,
            Compensator::paper_rounded(),
        )
        .unwrap();
        let mut one = c;
        let mut three = MultiAxis::<_, 3>::replicate(c);
        for s in press(300) {
            let want = one.step(&s);
            let neg = Sample {
                position_m: -s.position_m,
                velocity_m_per_s: -s.velocity_m_per_s,
                env_force_n: -s.env_force_n,
            };
            let got = three.step(&[Sample::default(), neg, Sample::default()]);
            assert_eq!(got, [0.0, -want, 0.0]);
        }
    }

    #[test]
    fn tilted_wall_per_axis_equals_normal_decomposition() {
        // Wall normal (3, 4, 0)/5: p = d·n̂, F = f·n̂ ⇒ k_dis = f/d on x and y alike,
        // so per-axis force = k_c·d·n̂ = the 1-DOF force along n̂ times n̂.
        let n = UnitNormal::new([3.0, 4.0, 0.0]).unwrap();
        let [nx, ny, nz] = n.components();
        assert!((nx - 0.6).abs() < 1e-15 && (ny - 0.8).abs() < 1e-15 && nz == 0.0);
        for c in controllers() {
            let mut one = c;
            let mut per_axis = MultiAxis::<_, 3>::replicate(c);
            let mut normal = NormalAxis::new(n, c);
            for s in press(300) {
                let vs = VectorSample {
                    penetration_m: [s.position_m * nx, s.position_m * ny, 0.0],
                    velocity_m_per_s: [s.velocity_m_per_s * nx, s.velocity_m_per_s * ny, 0.0],
                    env_force_n: [s.env_force_n * nx, s.env_force_n * ny, 0.0],
                };
                let f1 = one.step(&s);
                let fa = per_axis.step_vectors(&vs);
                let fnrm = normal.step(&vs);
                let want = [f1 * nx, f1 * ny, 0.0];
                for i in 0..3 {
                    assert!((fnrm[i] - want[i]).abs() <= 1e-9 * (1.0 + f1.abs()), "{}", c.name());
                }
                // Per axis, the components are scaled copies of the same history: equal
                // to the normal result up to rounding of k_dis = (f·n_i)/(d·n_i).
                for i in 0..3 {
                    assert!((fa[i] - want[i]).abs() <= 1e-9 * (1.0 + f1.abs()), "{}", c.name());
                }
            }
        }
    }

    #[test]
    fn normal_axis_passes_tangential_force_and_limits_normal_force() {
        // Normal along z; an environment force with a tangential x part of 0.5 N.
        let n = UnitNormal::new([0.0, 0.0, 2.0]).unwrap();
        let mut c = NormalAxis::new(n, IssController::c1(DeviceParams::OMEGA7, SamplingPeriod::PAPER));
        let s = VectorSample {
            penetration_m: [0.0, 0.0, 0.01],
            velocity_m_per_s: [0.0; 3],
            env_force_n: [0.5, 0.0, 10.0], // k_dis = 1000 N/m along z, above α
        };
        for _ in 0..10 {
            c.step(&s);
        }
        let f = c.step(&s);
        let alpha = crate::IssModel::uncompensated(DeviceParams::OMEGA7, SamplingPeriod::PAPER)
            .alpha_n_per_m()
            .unwrap();
        assert_eq!(f[0], 0.5);
        assert_eq!(f[1], 0.0);
        assert!(
            (f[2] - alpha * 0.01).abs() < 1e-9,
            "z force {} vs α·x {}",
            f[2],
            alpha * 0.01
        );
    }

    /// Inputs near `f64::MAX` whose normal force and tangential part are each finite but
    /// whose sum overflows: the output stays finite, the normal force alone.
    #[test]
    fn normal_axis_output_is_finite_when_the_sum_would_overflow() {
        let n = UnitNormal::new([2.0, 2.0, 2.0]).unwrap();
        let c2 = AnyController::from_spec(&ControllerSpec::paper(ControllerKind::C2)).unwrap();
        let mut c = NormalAxis::new(n, c2);
        let rest = VectorSample {
            penetration_m: [0.002; 3],
            velocity_m_per_s: [0.0; 3],
            env_force_n: [2.0; 3],
        };
        for _ in 0..3 {
            c.step(&rest);
        }
        // The normal component of this force overflows (the controller holds it as a
        // glitch), and with it the tangential part.
        let huge = VectorSample {
            penetration_m: [0.002, 0.002, 1.0],
            velocity_m_per_s: [0.0; 3],
            env_force_n: [1.7e308, 1.7e308, 1.0],
        };
        // The same step by hand: the normal force and the tangential part.
        let mut twin = c;
        let s = twin.normal_sample(&huge);
        let f_n = twin.controller.step(&s);
        let normal = n.0.map(|ni| f_n * ni);
        let raw: [f64; 3] = core::array::from_fn(|i| normal[i] + (huge.env_force_n[i] - s.env_force_n * n.0[i]));
        assert!(normal.iter().all(|x| x.is_finite()), "{normal:?}");
        assert!(raw.iter().any(|x| !x.is_finite()), "the case must overflow: {raw:?}");
        assert_eq!(c.step(&huge), normal);
    }

    #[test]
    fn bad_normal_is_rejected() {
        assert_eq!(UnitNormal::new([0.0; 3]).unwrap_err().field, "normal");
        assert!(UnitNormal::new([f64::NAN, 1.0, 0.0]).is_err());
        assert!(UnitNormal::new([f64::INFINITY, 1.0, 0.0]).is_err());
        assert!(UnitNormal::new([1.0, f64::NAN, 0.0]).is_err());
        // An ordinary direction: the plain formula, to the bit.
        let (a, b, c) = (-0.8f64, 0.7f64, 0.5f64);
        let norm = (a * a + b * b + c * c).sqrt();
        assert_eq!(
            UnitNormal::new([a, b, c]).unwrap().components(),
            [a / norm, b / norm, c / norm]
        );
        // Finite, non-zero directions whose squared length over- or underflows.
        let h = core::f64::consts::FRAC_1_SQRT_2;
        for scale in [1e300, 1e-200, 5e-324] {
            let n = UnitNormal::new([scale, scale, 0.0]).unwrap().components();
            assert!(
                (n[0] - h).abs() < 1e-15 && (n[1] - h).abs() < 1e-15 && n[2] == 0.0,
                "{scale}: {n:?}"
            );
        }
    }

    #[test]
    fn reset_and_block_replay() {
        let c = IssController::c1(DeviceParams::OMEGA7, SamplingPeriod::PAPER);
        let mut a = MultiAxis::<_, 2>::replicate(c);
        let samples: [[Sample; 2]; 3] = [[Sample::new(0.001, 0.1), Sample::new(0.002, 0.4)]; 3];
        let mut forces = [[f64::NAN; 2]; 3];
        a.process_block(&samples, &mut forces);
        // First contact sample renders 0 (g(0) < 0), then k_dis passes: 100 and 200 N/m.
        assert_eq!(forces[0], [0.0, 0.0]);
        assert!((forces[2][0] - 0.1).abs() < 1e-12 && (forces[2][1] - 0.4).abs() < 1e-12);
        a.reset();
        assert_eq!(a.step(&samples[0]), [0.0, 0.0]);
        assert_eq!(a.diagnostics()[1].displayed_stiffness_n_per_m, 200.0);
        assert!(a.axis(2).is_none());
    }
}
