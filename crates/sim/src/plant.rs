//! The continuous plant between two samples: device (and hand) mass, damping,
//! spring to the operator's intent, and Coulomb friction, under a force that is
//! affine in time over the interval (the held force `F_r` is constant, the
//! operator input is interpolated linearly between sample instants).
//!
//! ```text
//! M ẍ + B ẋ + K x = f₀ + f₁·τ − f_c·sgn(ẋ),   0 ≤ τ ≤ h          (device eq 40 + hand)
//! ```
//!
//! Between velocity zero crossings the sign of the friction term is fixed, so the
//! motion is a linear ODE with affine forcing and is propagated **exactly**:
//! particular solution + `e^{Ah}` of `A = [[0, 1], [−K/M, −B/M]]` in closed form.
//! A velocity zero crossing is an event: it is located by a bracketed root search
//! on the closed-form velocity, then the stick check runs — the device stays stuck
//! while the non-friction force `|f₀ + f₁τ − Kx|` is ≤ `f_c` (breakaway time solved
//! exactly, it is affine in τ) and otherwise moves off in the direction of that force.
//! Without friction (`f_c = 0`, the Z-width sweep's device) there are no events: every
//! interval is the linear response. There is no integration error, and one call per
//! sample suffices.
//!
//! [`Rk4`] integrates the same model (and nonlinear hand springs) with fixed
//! sub-steps and the same event logic; tests check both paths agree to 1e-9.

/// Lumped parameters of what moves: device plus (optionally) the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    /// Moving mass `M = m_d + m_h`, kg (> 0).
    pub mass_kg: f64,
    /// Viscous damping `B = b_d + b_h`, N·s/m (≥ 0).
    pub damping_ns_per_m: f64,
    /// Spring to the operator's intent `K = k_h`, N/m (≥ 0; 0 for a force-source operator).
    pub spring_n_per_m: f64,
    /// Coulomb friction `f_c`, N (≥ 0).
    pub coulomb_n: f64,
}

/// Position and velocity of the device, m and m/s (positive into the wall).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Penetration, m.
    pub position_m: f64,
    /// Velocity, m/s.
    pub velocity_m_per_s: f64,
}

/// The affine forcing over one interval: `f(τ) = f₀ + f₁·τ` (everything but
/// friction and the plant's own `B ẋ + K x`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forcing {
    /// `f₀`, N.
    pub f0_n: f64,
    /// `f₁`, N/s.
    pub f1_n_per_s: f64,
}

impl Forcing {
    /// The forcing shifted to start at `tau_s` into the interval.
    fn shifted(self, tau_s: f64) -> Self {
        Self {
            f0_n: self.f0_n + self.f1_n_per_s * tau_s,
            f1_n_per_s: self.f1_n_per_s,
        }
    }
}

/// What `e^{Ah}` of `A = [[0, 1], [−K/M, −B/M]]` needs of the plant alone: `s = −B/(2M)`
/// (half the trace), `det = K/M`, `q = s² − det` and `√|q|`, computed once per plant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Modes {
    s: f64,
    det: f64,
    q: f64,
    root: f64,
}

impl Modes {
    fn new(p: &Plant) -> Self {
        let m = p.mass_kg;
        let s = -p.damping_ns_per_m / (2.0 * m);
        let det = p.spring_n_per_m / m;
        let q = s * s - det;
        Self {
            s,
            det,
            q,
            root: if q > 0.0 { q.sqrt() } else { (-q).sqrt() },
        }
    }

    /// `e^{Ah}`, as `[[a, b], [c, d]]`:
    /// `e^{Ah} = e^{sh}[C·I + S·(A − sI)]`, `C = cosh(√q h)`, `S = sinh(√q h)/√q`
    /// (cos/sin when `q < 0`, a series when `|q|h²` is tiny).
    fn exp_a(&self, h: f64) -> [[f64; 2]; 2] {
        let Self { s, det, q, root } = *self;
        let z = q * h * h;
        let (c, sh) = if z.abs() < 1e-4 {
            (
                1.0 + z / 2.0 + z * z / 24.0 + z * z * z / 720.0,
                h * (1.0 + z / 6.0 + z * z / 120.0 + z * z * z / 5040.0),
            )
        } else if q > 0.0 {
            (libm::cosh(root * h), libm::sinh(root * h) / root)
        } else {
            (libm::cos(root * h), libm::sin(root * h) / root)
        };
        let e = libm::exp(s * h);
        // A − sI = [[−s, 1], [−det, −B/M − s]] = [[−s, 1], [−det, s]].
        [[e * (c - s * sh), e * sh], [-e * det * sh, e * (c + s * sh)]]
    }
}

/// Particular solution `(x_p(τ), v_p(τ))` of `M ẍ + B ẋ + K x = g₀ + g₁τ`.
fn particular(p: &Plant, g0: f64, g1: f64, tau: f64) -> (f64, f64) {
    let (m, b, k) = (p.mass_kg, p.damping_ns_per_m, p.spring_n_per_m);
    if k > 0.0 {
        let p1 = g1 / k;
        let p0 = (g0 - b * p1) / k;
        (p0 + p1 * tau, p1)
    } else if b > 0.0 {
        let q1 = g1 / b;
        let q0 = (g0 - m * q1) / b;
        (q0 * tau + 0.5 * q1 * tau * tau, q0 + q1 * tau)
    } else {
        (
            g0 * tau * tau / (2.0 * m) + g1 * tau * tau * tau / (6.0 * m),
            g0 * tau / m + g1 * tau * tau / (2.0 * m),
        )
    }
}

/// Exact solution after `h` of `M ẍ + B ẋ + K x = g₀ + g₁τ` (no friction switching).
pub fn linear_response(p: &Plant, s0: State, g0: f64, g1: f64, h: f64) -> State {
    Response::new(p, &Modes::new(p), s0, g0, g1).at(h)
}

/// The motion from `s0` under `g₀ + g₁τ`, for evaluation at any `τ` (the general path
/// evaluates one motion at several times): the particular solution's start taken off once.
#[derive(Debug, Clone, Copy)]
struct Response<'a> {
    plant: &'a Plant,
    modes: &'a Modes,
    g0: f64,
    g1: f64,
    /// `s0` less the particular solution at 0.
    y0: f64,
    w0: f64,
}

impl<'a> Response<'a> {
    fn new(plant: &'a Plant, modes: &'a Modes, s0: State, g0: f64, g1: f64) -> Self {
        let (xp0, vp0) = particular(plant, g0, g1, 0.0);
        Self {
            plant,
            modes,
            g0,
            g1,
            y0: s0.position_m - xp0,
            w0: s0.velocity_m_per_s - vp0,
        }
    }

    /// The state at `τ = h`.
    fn at(&self, h: f64) -> State {
        let (xph, vph) = particular(self.plant, self.g0, self.g1, h);
        let e = self.modes.exp_a(h);
        State {
            position_m: e[0][0] * self.y0 + e[0][1] * self.w0 + xph,
            velocity_m_per_s: e[1][0] * self.y0 + e[1][1] * self.w0 + vph,
        }
    }
}

/// The response over a fixed `h` as a linear map, precomputed once:
/// `[x, v](h) = Φ·[x, v](0) + Γ₀·g₀ + Γ₁·g₁`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LinearMap {
    h: f64,
    phi: [[f64; 2]; 2],
    gamma0: [f64; 2],
    gamma1: [f64; 2],
}

impl LinearMap {
    fn new(p: &Plant, h: f64) -> Self {
        let col = |s: State, g0: f64, g1: f64| {
            let r = linear_response(p, s, g0, g1, h);
            [r.position_m, r.velocity_m_per_s]
        };
        let zero = State::default();
        let cx = col(
            State {
                position_m: 1.0,
                velocity_m_per_s: 0.0,
            },
            0.0,
            0.0,
        );
        let cv = col(
            State {
                position_m: 0.0,
                velocity_m_per_s: 1.0,
            },
            0.0,
            0.0,
        );
        Self {
            h,
            phi: [[cx[0], cv[0]], [cx[1], cv[1]]],
            gamma0: col(zero, 1.0, 0.0),
            gamma1: col(zero, 0.0, 1.0),
        }
    }

    #[inline]
    fn apply(&self, s: State, g0: f64, g1: f64) -> State {
        State {
            position_m: self.phi[0][0] * s.position_m
                + self.phi[0][1] * s.velocity_m_per_s
                + self.gamma0[0] * g0
                + self.gamma1[0] * g1,
            velocity_m_per_s: self.phi[1][0] * s.position_m
                + self.phi[1][1] * s.velocity_m_per_s
                + self.gamma0[1] * g0
                + self.gamma1[1] * g1,
        }
    }
}

/// Time after which a stuck device breaks away: `|n₀ + slope·τ|` reaches `f_c` (∞ when
/// the net force does not change; NaN when the slope is).
#[inline]
fn breakaway_s(n0: f64, slope: f64, fc: f64) -> f64 {
    if slope > 0.0 {
        (fc - n0) / slope
    } else if slope < 0.0 {
        (-fc - n0) / slope
    } else {
        f64::INFINITY
    }
}

/// Largest number of friction events handled inside one interval; beyond it the
/// rest of the interval is propagated with the last friction sign (never reached
/// in practice: the plant's natural period is far longer than a sample).
const MAX_EVENTS: usize = 16;

/// A finite slope `f₁` (`!(|f₁| < ∞)` also catches NaN) and an interval `h > 0`: where
/// the fast paths of [`ExactPropagator::step`] equal its general path.
#[inline(always)]
fn ordinary(forcing: Forcing, h: f64) -> bool {
    forcing.f1_n_per_s.abs() < f64::INFINITY && h > 0.0
}

/// The plant's numbers of [`ExactPropagator::dip_excluded`]'s bounds over a nominal
/// interval: `ω = √(K/M)` (1 without a spring), the growth `e^{Λh}`, `Λ = max(ω,
/// K/(Mω) + B/M)`, and reciprocals, all with a factor `up` of 1 + 10⁻⁹ on the products
/// that must not round low.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DipBound {
    /// The bounds hold for `B ≥ 0`, `K ≥ 0` only (Grönwall with the signed damping): a
    /// negative damping override or spring leaves every dip to the general path.
    usable: bool,
    omega: f64,
    inv_omega: f64,
    growth: f64,
    inv_mass: f64,
    inv_damping: f64,
    inv_spring: f64,
    up: f64,
}

impl DipBound {
    fn new(p: &Plant, h: f64) -> Self {
        let (m, b, k) = (p.mass_kg, p.damping_ns_per_m, p.spring_n_per_m);
        let up = 1.0 + 1e-9;
        let omega = if k > 0.0 { (k / m).sqrt() } else { 1.0 };
        let lambda = omega.max(k / (m * omega) + b / m);
        Self {
            usable: b >= 0.0 && k >= 0.0,
            omega,
            inv_omega: up / omega,
            growth: libm::exp(lambda * h) * up,
            inv_mass: up / m,
            inv_damping: up / b,
            inv_spring: up / k,
            up,
        }
    }

    /// Upper bounds of `|x_p(0)|` and of `|v_p(τ)|` on `[0, h]` for the particular
    /// solution of `particular`.
    #[inline(always)]
    fn particular_bound(&self, p: &Plant, g0: f64, g1: f64, h: f64) -> (f64, f64) {
        let (m, b, k) = (p.mass_kg, p.damping_ns_per_m, p.spring_n_per_m);
        if k > 0.0 {
            let p1 = g1.abs() * self.inv_spring;
            ((g0.abs() + b * p1) * self.inv_spring * self.up, p1)
        } else if b > 0.0 {
            let q1 = g1.abs() * self.inv_damping;
            let q0 = (g0.abs() + m * q1) * self.inv_damping * self.up;
            (0.0, (q0 + q1 * h) * self.up)
        } else {
            (0.0, (g0.abs() * h + g1.abs() * h * h) * self.inv_mass)
        }
    }
}

/// Counters of what the propagator did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EventCounts {
    /// Velocity zero crossings located.
    pub zero_crossings: u64,
    /// Intervals (or parts) spent stuck.
    pub sticks: u64,
}

/// Exact propagator of [`Plant`] (see the module docs), with the response over
/// the nominal period precomputed so that a sample without events costs a 2×2 map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactPropagator {
    plant: Plant,
    modes: Modes,
    dip: DipBound,
    nominal: LinearMap,
    /// `f_c(1 − 10⁻¹²)` for a finite `f_c ≥ 10⁻²⁰⁰`, else −1 (see `stick_holds`: the
    /// margin `10⁻¹²f_c` then stays far above the absolute rounding of subnormal numbers).
    sure_stick_n: f64,
    /// Event counters.
    pub events: EventCounts,
}

impl ExactPropagator {
    /// A propagator for `plant`, fast for intervals of exactly `nominal_h_s`.
    pub fn new(plant: Plant, nominal_h_s: f64) -> Self {
        Self {
            plant,
            modes: Modes::new(&plant),
            dip: DipBound::new(&plant, nominal_h_s),
            nominal: LinearMap::new(&plant, nominal_h_s),
            sure_stick_n: if (1e-200..f64::INFINITY).contains(&plant.coulomb_n) {
                plant.coulomb_n * (1.0 - 1e-12)
            } else {
                -1.0
            },
            events: EventCounts::default(),
        }
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    fn response(&self, s: State, g0: f64, g1: f64, h: f64) -> State {
        if h == self.nominal.h {
            self.nominal.apply(s, g0, g1)
        } else {
            self.motion(s, g0, g1).at(h)
        }
    }

    /// The motion from `s` under `g₀ + g₁τ`.
    fn motion(&self, s: State, g0: f64, g1: f64) -> Response<'_> {
        Response::new(&self.plant, &self.modes, s, g0, g1)
    }

    /// Net non-friction force at rest at `x`: `f₀ + f₁τ − K x`.
    #[inline]
    fn rest_force(&self, f: Forcing, x: f64, tau: f64) -> f64 {
        f.f0_n + f.f1_n_per_s * tau - self.plant.spring_n_per_m * x
    }

    /// Acceleration at a state under forcing (friction sign `sign`).
    #[inline]
    fn accel(&self, f: Forcing, s: State, tau: f64, sign: f64) -> f64 {
        let p = &self.plant;
        (f.f0_n + f.f1_n_per_s * tau
            - sign * p.coulomb_n
            - p.damping_ns_per_m * s.velocity_m_per_s
            - p.spring_n_per_m * s.position_m)
            / p.mass_kg
    }

    /// Propagates `s0` over `h` seconds under `forcing` (see the module docs).
    ///
    /// Most samples have no event: the device moves, the velocity keeps its sign to the
    /// end of a nominal interval and cannot have dipped through zero inside it. That case
    /// is the precomputed 2×2 map and is decided here with the same tests as the general
    /// path (the sign of the acceleration is that of its numerator, `M > 0`), so the
    /// result is the same to the bit. So is the other common case, stuck for the whole
    /// interval. Everything else goes to the general path.
    #[inline(always)]
    pub fn step(&mut self, s0: State, forcing: Forcing, h: f64) -> State {
        let v0 = s0.velocity_m_per_s;
        // A non-finite slope or a non-positive interval is left to the general path,
        // which the fast paths equal only where `f₁·τ` and the interval are ordinary.
        if !ordinary(forcing, h) {
            return self.step_general(s0, forcing, h);
        }
        if self.plant.coulomb_n == 0.0 {
            // No friction, no events: the general path's first case.
            return self.response(s0, forcing.f0_n, forcing.f1_n_per_s, h);
        }
        if v0 != 0.0 && h == self.nominal.h {
            let p = &self.plant;
            let sign = if v0 > 0.0 { 1.0 } else { -1.0 };
            let g0 = forcing.f0_n - sign * p.coulomb_n;
            let end = self.nominal.apply(s0, g0, forcing.f1_n_per_s);
            if sign * end.velocity_m_per_s >= 0.0 {
                // `moving`'s dip test: a deceleration at the start that has turned into an
                // acceleration at the end may hide a zero crossing inside the interval.
                let net0 =
                    forcing.f0_n - sign * p.coulomb_n - p.damping_ns_per_m * v0 - p.spring_n_per_m * s0.position_m;
                let decelerating = sign * net0 < 0.0;
                if !decelerating {
                    return end;
                }
                let net1 = forcing.f0_n + forcing.f1_n_per_s * h
                    - sign * p.coulomb_n
                    - p.damping_ns_per_m * end.velocity_m_per_s
                    - p.spring_n_per_m * end.position_m;
                let accelerating_at_end = sign * net1 > 0.0;
                if !accelerating_at_end || self.dip_excluded(s0, forcing, end, sign, (net0, net1)) {
                    return end;
                }
            }
        } else if v0 == 0.0 && self.stick_holds(s0.position_m, forcing, h) {
            self.events.sticks += 1;
            return State {
                position_m: s0.position_m,
                velocity_m_per_s: 0.0,
            };
        }
        self.step_general(s0, forcing, h)
    }

    /// The general path's dip test without its closed form, where a bound decides.
    ///
    /// The test (`moving`) evaluates `u = sign·v` at a time `t_m` inside the interval and
    /// finds a zero crossing only if the computed `u(t_m)` is negative; a nominal interval
    /// that decelerates at the start (`a₀ = sign·net₀/M < 0`) and accelerates at the end
    /// (`a₁ > 0`) reaches it about 770 times in the paper run, with 7 crossings, and the
    /// closed form costs `sin`, `cos` and `exp` on the loop's chain. Here, with `|u''| ≤ J`
    /// on the interval, Taylor's theorem from either end bounds `u(τ)` below by
    /// `P₀(τ) = u₀ + a₀τ − ½Jτ²` (falling) and by `P₁(τ) = u₁ − a₁(h − τ) − ½J(h − τ)²`
    /// (rising), so `max(P₀(t_hi), P₁(t_lo))` bounds `u` on `[t_lo, t_hi] ∋ t_m`.
    /// When that is above a margin for the rounding of the closed form (10⁻¹² of the
    /// magnitudes it adds, some 10⁴ times its error), the computed `u(t_m)` is positive
    /// as well and the general path would return `end`: true. False leaves the decision
    /// to the general path. Reciprocals stand in for divisions: everything here is a bound.
    ///
    /// `J`: differentiating the motion, `M·a' = g₁ − B·a − K·v`, so `|u''| ≤ (|g₁| + B|a| +
    /// K|v|)/M`; in `z = (ωv, a)` the motion is `z' = [[0, ω], [−K/(Mω), −B/M]]z + (0, g₁/M)`,
    /// whose ∞-norm is at most `Λ`, so `‖z(τ)‖ ≤ e^{Λτ}(‖z(0)‖ + τ|g₁|/M)` (Grönwall).
    #[inline(always)]
    fn dip_excluded(&self, s0: State, forcing: Forcing, end: State, sign: f64, nets: (f64, f64)) -> bool {
        let p = &self.plant;
        let d = &self.dip;
        let h = self.nominal.h;
        let g0 = forcing.f0_n - sign * p.coulomb_n;
        let g1 = forcing.f1_n_per_s;
        let (a0, a1) = (sign * nets.0 * d.inv_mass, sign * nets.1 * d.inv_mass);
        let (u0, u1) = (sign * s0.velocity_m_per_s, sign * end.velocity_m_per_s);
        let (b, k) = (p.damping_ns_per_m, p.spring_n_per_m);
        let z = d.growth * ((d.omega * s0.velocity_m_per_s.abs()).max(a0.abs()) + h * g1.abs() * d.inv_mass);
        let jerk = (g1.abs() + b * z + k * z * d.inv_omega) * d.inv_mass * d.up;
        // `moving` takes t_m = h·a₀/(a₀ − a₁) (M cancels), rounded a few times: within
        // [t_lo, t_hi], where P₀ is least at t_hi and P₁ at t_lo.
        let tm = h * nets.0 / (nets.0 - nets.1);
        let (t_lo, t_hi) = ((tm * (1.0 - 1e-12)).max(0.0), (tm * (1.0 + 1e-12)).min(h));
        let r_hi = h - t_lo;
        let low = (u0 + a0 * t_hi - 0.5 * jerk * t_hi * t_hi).max(u1 - a1 * r_hi - 0.5 * jerk * r_hi * r_hi);
        // The closed form adds e₁₀·y₀ + e₁₁·w₀ + v_p(t_m) with |e₁₀| ≤ G²·(K/M)·h and
        // |e₁₁| ≤ G²(1 + |s|h) (G the growth bound), y₀ = x₀ − x_p(0), w₀ = v₀ − v_p(0).
        let (xp, vp) = d.particular_bound(p, g0, g1, h);
        let g2 = d.growth * d.growth;
        let magnitudes = g2 * self.modes.det * h * (s0.position_m.abs() + xp)
            + g2 * (1.0 + self.modes.s.abs() * h) * (s0.velocity_m_per_s.abs() + vp)
            + vp
            + u0
            + u1
            + (a0.abs() + a1.abs()) * h
            + jerk * h * h
            // The rounding of net₀ and net₁ (sums of these terms) in a₀ and a₁.
            + (forcing.f0_n.abs()
                + g1.abs() * h
                + p.coulomb_n
                + b * (s0.velocity_m_per_s.abs() + end.velocity_m_per_s.abs())
                + k * (s0.position_m.abs() + end.position_m.abs()))
                * h
                * d.inv_mass;
        // The floor of 10⁻²⁹⁰ stands for the absolute rounding of subnormal numbers (down to
        // 2⁻¹⁰⁷⁵ an operation), which a relative margin misses: velocities and forces that
        // small are left to the general path.
        d.usable && a0 < 0.0 && a1 > 0.0 && low > 1e-12 * magnitudes + 1e-290
    }

    /// At rest at `x`: friction holds the device for the whole interval when the net force
    /// stays within ±f_c (the general path's stick check, same arithmetic). For an
    /// ordinary slope and interval (see [`ExactPropagator::step`]).
    ///
    /// The breakaway time is a division; most samples at rest are far from breaking away,
    /// and for them a product decides instead: with `s = f₁h`, `|n₀ + s| ≤ f_c(1 − 10⁻¹²)`
    /// leaves `f_c ∓ n₀ ≥ |s| + 10⁻¹²f_c` on the side the force moves to, so the breakaway
    /// time, rounding included (errors of a few 10⁻¹⁶ f_c), is ≥ h (∞ for `f₁ = 0`). For
    /// `f_c ≥ 10⁻²⁰⁰` only (near the subnormals rounding is absolute, not relative).
    #[inline(always)]
    fn stick_holds(&self, x_m: f64, forcing: Forcing, h: f64) -> bool {
        let p = &self.plant;
        let fc = p.coulomb_n;
        let n0 = forcing.f0_n - p.spring_n_per_m * x_m;
        if n0.abs() <= fc {
            if (n0 + forcing.f1_n_per_s * h).abs() <= self.sure_stick_n {
                return true;
            }
            let t_break = breakaway_s(n0, forcing.f1_n_per_s, fc);
            t_break.is_nan() || t_break >= h
        } else {
            false
        }
    }

    /// The general path of [`ExactPropagator::step`]: friction events and stick checks.
    #[inline(never)]
    fn step_general(&mut self, s0: State, forcing: Forcing, h: f64) -> State {
        let fc = self.plant.coulomb_n;
        if fc == 0.0 && h > 0.0 {
            // Without friction the motion is linear over the whole interval: a velocity
            // zero crossing changes nothing, so none is located.
            return self.response(s0, forcing.f0_n, forcing.f1_n_per_s, h);
        }
        let mut s = s0;
        let mut tau = 0.0;
        for _ in 0..MAX_EVENTS {
            let rest = h - tau;
            if rest <= 0.0 {
                return s;
            }
            let f = forcing.shifted(tau);
            let sign = if s.velocity_m_per_s > 0.0 {
                1.0
            } else if s.velocity_m_per_s < 0.0 {
                -1.0
            } else {
                // At rest: stick check (friction can hold |net| ≤ f_c).
                let n0 = self.rest_force(f, s.position_m, 0.0);
                if n0.abs() <= fc {
                    let slope = f.f1_n_per_s;
                    let t_break = breakaway_s(n0, slope, fc);
                    self.events.sticks += 1;
                    if t_break.is_nan() || t_break >= rest {
                        return State {
                            position_m: s.position_m,
                            velocity_m_per_s: 0.0,
                        };
                    }
                    tau += t_break.max(0.0);
                    let f_b = forcing.shifted(tau);
                    let sgn = if slope > 0.0 { 1.0 } else { -1.0 };
                    // Move off over the rest with the friction opposing the breakaway direction.
                    let (s_next, t_used) = self.moving(s, f_b, h - tau, sgn);
                    s = s_next;
                    tau += t_used;
                    continue;
                }
                n0.signum()
            };
            let (s_next, t_used) = self.moving(s, f, rest, sign);
            s = s_next;
            tau += t_used;
        }
        // Event budget spent (never seen in practice): finish the interval without event detection.
        let rest = h - tau;
        if rest > 0.0 {
            let f = forcing.shifted(tau);
            let sign = if s.velocity_m_per_s != 0.0 {
                s.velocity_m_per_s.signum()
            } else {
                self.rest_force(f, s.position_m, 0.0).signum()
            };
            s = self.response(s, f.f0_n - sign * fc, f.f1_n_per_s, rest);
        }
        s
    }

    /// Moves with friction sign `sign` for up to `rest` s; stops early at a velocity
    /// zero crossing (returning the state there with `v = 0` and the time used).
    fn moving(&mut self, s: State, f: Forcing, rest: f64, sign: f64) -> (State, f64) {
        let g0 = f.f0_n - sign * self.plant.coulomb_n;
        let g1 = f.f1_n_per_s;
        let end = self.response(s, g0, g1, rest);
        let v_end = sign * end.velocity_m_per_s;
        // `bracket_end`: a time where sign·v ≤ 0, if any.
        let bracket_end = if v_end < 0.0 {
            Some(rest)
        } else {
            // Sign·v may dip below zero and recover inside the interval: look at the
            // minimum when the acceleration changes from decelerating to accelerating.
            let a0 = sign * self.accel(f, s, 0.0, sign);
            // (a1 only matters when the start decelerates.)
            let a1 = if a0 < 0.0 {
                sign * self.accel(f, end, rest, sign)
            } else {
                0.0
            };
            if a0 < 0.0 && a1 > 0.0 && s.velocity_m_per_s != 0.0 {
                // Minimum of the cubic Hermite velocity is near the zero of the linear acceleration.
                let tm = rest * a0 / (a0 - a1);
                let sm = self.motion(s, g0, g1).at(tm);
                if sign * sm.velocity_m_per_s < 0.0 {
                    Some(tm)
                } else {
                    None
                }
            } else {
                None
            }
        };
        match bracket_end {
            None => (end, rest),
            Some(hi) => {
                // Starting at rest is fine too: the motion leaves zero in the direction of `sign`
                // (|net| > f_c), so sign·v > 0 just after 0 and the bracket is valid.
                self.events.zero_crossings += 1;
                let tz = self.find_zero(s, g0, g1, sign, hi);
                let sz = self.motion(s, g0, g1).at(tz);
                (
                    State {
                        position_m: sz.position_m,
                        velocity_m_per_s: 0.0,
                    },
                    tz,
                )
            }
        }
    }

    /// Root of `sign·v(τ)` in `(0, hi]` with `sign·v(0) > 0 ≥ sign·v(hi)` (Illinois).
    fn find_zero(&self, s: State, g0: f64, g1: f64, sign: f64, hi: f64) -> f64 {
        let motion = self.motion(s, g0, g1);
        let v = |t: f64| sign * motion.at(t).velocity_m_per_s;
        let (mut a, mut fa) = (0.0, sign * s.velocity_m_per_s);
        let (mut b, mut fb) = (hi, v(hi));
        let mut side = 0i8;
        for _ in 0..100 {
            if (b - a).abs() <= 1e-15 * hi.max(1e-300) {
                break;
            }
            let c = if fa != fb {
                (a * fb - b * fa) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            let c = if c > a && c < b { c } else { 0.5 * (a + b) };
            let fcv = v(c);
            if fcv == 0.0 {
                return c;
            }
            if fcv > 0.0 {
                a = c;
                fa = fcv;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            } else {
                b = c;
                fb = fcv;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            }
        }
        b
    }
}

/// Force law for the RK4 path: everything but Coulomb friction,
/// `φ(τ, x, v) = f₀ + f₁τ − B v − K x + k₃·(x_i(τ) − x)³`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NonlinearForcing {
    /// The affine part.
    pub affine: Forcing,
    /// Cubic hand stiffening `k₃`, N/m³ (0 for a linear hand).
    pub cubic_n_per_m3: f64,
    /// Intent at the start of the interval, m.
    pub intent_m: f64,
    /// Intent rate over the interval, m/s.
    pub intent_rate_m_per_s: f64,
}

/// Fine fixed-step RK4 path with the same stick–slip events (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    plant: Plant,
    substeps: u32,
}

impl Rk4 {
    /// RK4 with `substeps` ≥ 1 per interval.
    pub fn new(plant: Plant, substeps: u32) -> Self {
        Self {
            plant,
            substeps: substeps.max(1),
        }
    }

    fn phi(&self, f: &NonlinearForcing, tau: f64, x: f64, v: f64) -> f64 {
        let p = &self.plant;
        let d = f.intent_m + f.intent_rate_m_per_s * tau - x;
        f.affine.f0_n + f.affine.f1_n_per_s * tau - p.damping_ns_per_m * v - p.spring_n_per_m * x
            + f.cubic_n_per_m3 * d * d * d
    }

    fn rk4(&self, f: &NonlinearForcing, tau: f64, s: State, dt: f64, sign: f64) -> State {
        let m = self.plant.mass_kg;
        let fc = sign * self.plant.coulomb_n;
        let acc = |t: f64, x: f64, v: f64| (self.phi(f, t, x, v) - fc) / m;
        let (x, v) = (s.position_m, s.velocity_m_per_s);
        let k1x = v;
        let k1v = acc(tau, x, v);
        let k2x = v + 0.5 * dt * k1v;
        let k2v = acc(tau + 0.5 * dt, x + 0.5 * dt * k1x, k2x);
        let k3x = v + 0.5 * dt * k2v;
        let k3v = acc(tau + 0.5 * dt, x + 0.5 * dt * k2x, k3x);
        let k4x = v + dt * k3v;
        let k4v = acc(tau + dt, x + dt * k3x, k4x);
        State {
            position_m: x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            velocity_m_per_s: v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        }
    }

    /// Propagates over `h` with fixed sub-steps; a velocity sign change inside a
    /// sub-step is located by bisection on the sub-step length, then the stick check runs.
    pub fn step(&self, s0: State, f: &NonlinearForcing, h: f64) -> State {
        let dt = h / f64::from(self.substeps);
        let fc = self.plant.coulomb_n;
        let mut s = s0;
        let mut tau = 0.0;
        let mut guard = 0u32;
        while h - tau > 1e-15 * h && guard < 64 * self.substeps {
            guard += 1;
            let step = dt.min(h - tau);
            let sign = if s.velocity_m_per_s > 0.0 {
                1.0
            } else if s.velocity_m_per_s < 0.0 {
                -1.0
            } else {
                let n0 = self.phi(f, tau, s.position_m, 0.0);
                if n0.abs() <= fc {
                    // Stuck: find where |φ(τ, x, 0)| first exceeds f_c in this sub-step.
                    let x = s.position_m;
                    let n1 = self.phi(f, tau + step, x, 0.0);
                    if n1.abs() <= fc {
                        tau += step;
                        continue;
                    }
                    let (mut lo, mut hi) = (0.0, step);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if self.phi(f, tau + mid, x, 0.0).abs() <= fc {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                        if hi - lo <= 1e-16 * h {
                            break;
                        }
                    }
                    tau += hi;
                    let n = self.phi(f, tau, x, 0.0);
                    let sgn = n.signum();
                    let rest = dt.min(h - tau);
                    let trial = self.rk4(f, tau, s, rest, sgn);
                    if sgn * trial.velocity_m_per_s >= 0.0 {
                        s = trial;
                        tau += rest;
                    }
                    continue;
                }
                n0.signum()
            };
            let trial = self.rk4(f, tau, s, step, sign);
            if sign * trial.velocity_m_per_s >= 0.0 {
                s = trial;
                tau += step;
                continue;
            }
            // Locate the zero crossing inside this sub-step.
            let (mut lo, mut hi) = (0.0, step);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if sign * self.rk4(f, tau, s, mid, sign).velocity_m_per_s > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-16 * h {
                    break;
                }
            }
            let sz = self.rk4(f, tau, s, hi, sign);
            s = State {
                position_m: sz.position_m,
                velocity_m_per_s: 0.0,
            };
            tau += hi;
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without friction a step is the linear response over the whole interval (the
    /// closed form of `M ẍ + B ẋ + K x = g₀ + g₁τ`), also when the velocity changes
    /// sign inside it, and no event is counted; with friction the same motion stops at
    /// the zero crossing.
    #[test]
    fn frictionless_steps_are_the_linear_response() {
        let plant = Plant {
            mass_kg: 0.285,
            damping_ns_per_m: 0.739,
            spring_n_per_m: 0.0,
            coulomb_n: 0.0,
        };
        let h = 0.002;
        // Moving out at 20 mm/s against 30 N: v changes sign about 0.19 ms in.
        let s0 = State {
            position_m: 0.005,
            velocity_m_per_s: 0.02,
        };
        let f = Forcing {
            f0_n: -30.0,
            f1_n_per_s: 100.0,
        };
        for hi in [h, 0.7 * h] {
            let mut p = ExactPropagator::new(plant, h);
            let end = p.step(s0, f, hi);
            let exact = linear_response(&plant, s0, f.f0_n, f.f1_n_per_s, hi);
            // The nominal interval takes the precomputed map: equal to rounding.
            assert!((end.position_m - exact.position_m).abs() <= 1e-12 * exact.position_m.abs());
            assert!((end.velocity_m_per_s - exact.velocity_m_per_s).abs() <= 1e-12 * exact.velocity_m_per_s.abs());
            assert!(end.velocity_m_per_s < 0.0);
            assert_eq!(p.events, EventCounts::default());
            let mut with_friction = ExactPropagator::new(
                Plant {
                    coulomb_n: 0.1,
                    ..plant
                },
                h,
            );
            with_friction.step(s0, f, hi);
            assert_eq!(with_friction.events.zero_crossings, 1);
        }
    }

    /// `step` and the general path from `s`: the same state to the bit and the same event
    /// counts.
    fn same_step(fast: &mut ExactPropagator, general: &mut ExactPropagator, s: State, f: Forcing, h: f64) -> State {
        let a = fast.step(s, f, h);
        let b = general.step_general(s, f, h);
        let at = format!("state {s:?}, forcing {f:?}, h = {h}");
        assert_eq!(
            (a.position_m.to_bits(), a.velocity_m_per_s.to_bits()),
            (b.position_m.to_bits(), b.velocity_m_per_s.to_bits()),
            "{at}"
        );
        assert_eq!(fast.events, general.events, "{at}");
        a
    }

    /// Where the dip bound decides (`dip_excluded`), the velocity keeps its sign over the
    /// whole interval (checked on a fine grid of the closed form) and `step` equals the
    /// general path to the bit; near-crossings (minima of either sign within a hair of
    /// zero) are left to the general path. For plants with and without a spring and damping.
    #[test]
    fn dip_bound_holds_and_changes_nothing() {
        let plants = [
            (0.385, 2.739, 400.0, 0.243),
            (0.285, 0.739, 0.0, 0.243),
            (0.3, 0.0, 50.0, 0.1),
            (0.3, 0.0, 0.0, 0.5),
            (2.0, 40.0, 5000.0, 1.0),
        ];
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        let mut unit = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            (z >> 11) as f64 / (1u64 << 53) as f64
        };
        let h = 0.002;
        let (mut excluded, mut left) = (0, 0);
        for &(m, b, k, fc) in &plants {
            let (mut fast, mut general) = pair(m, b, k, fc, h);
            for _ in 0..40_000 {
                // Moving forward and decelerating at the start (net force below −f_c by up
                // to 2 f_c), with a slope that turns it around within the interval: the
                // minimum of v lands on either side of zero, often within a hair of it.
                let sign = if unit() < 0.5 { 1.0 } else { -1.0 };
                let x = 0.02 * (unit() - 0.5);
                let decel = (0.2 + 2.0 * unit()) * fc / m;
                let v = sign * decel * h * unit() * 0.6;
                let f0 = k * x + b * v + sign * fc - sign * decel * m;
                let f1 = sign * (decel * m / h) * (0.5 + 3.0 * unit());
                let s0 = State {
                    position_m: x,
                    velocity_m_per_s: v,
                };
                let f = Forcing {
                    f0_n: f0,
                    f1_n_per_s: f1,
                };
                let end = fast.nominal.apply(s0, f0 - sign * fc, f1);
                let net = |st: State, t: f64| f0 + f1 * t - sign * fc - b * st.velocity_m_per_s - k * st.position_m;
                if fast.dip_excluded(s0, f, end, sign, (net(s0, 0.0), net(end, h))) {
                    excluded += 1;
                    let motion = fast.motion(s0, f0 - sign * fc, f1);
                    for i in 0..=400 {
                        let u = sign * motion.at(h * f64::from(i) / 400.0).velocity_m_per_s;
                        assert!(
                            u > 0.0,
                            "plant {m} {b} {k} {fc}: s0 {s0:?}, f {f:?}, u({i}/400 h) = {u:e}"
                        );
                    }
                } else {
                    left += 1;
                }
                same_step(&mut fast, &mut general, s0, f, h);
            }
        }
        assert!(excluded > 10_000 && left > 10_000, "excluded {excluded}, left {left}");
        // Subnormal velocities and forces (a review's counterexample: a frictionless device
        // at 3·2⁻¹⁰⁷⁴ m/s under −1068·2⁻¹⁰⁷⁴ N rising to 248·2⁻¹⁰⁷⁴ N over the interval,
        // where a relative margin underflowed and the bound skipped a real crossing).
        for &(m, b, k, fc) in &[
            (0.285, 0.739, 0.0, 0.0),
            (0.385, 2.739, 400.0, 0.243),
            (0.3, 0.0, 0.0, 0.0),
        ] {
            let (mut fast, mut general) = pair(m, b, k, fc, h);
            for v_units in [1u64, 2, 3, 5, 17, 1000, 1 << 40] {
                for (f0_units, f1_units) in [(1068u64, 248u64), (1, 1), (5000, 100), (1 << 30, 1 << 20)] {
                    for sign in [1.0, -1.0] {
                        let s0 = State {
                            position_m: -0.005,
                            velocity_m_per_s: sign * f64::from_bits(v_units),
                        };
                        let f0 = -sign * f64::from_bits(f0_units);
                        let f = Forcing {
                            f0_n: f0,
                            f1_n_per_s: (sign * f64::from_bits(f1_units) - f0) / h,
                        };
                        same_step(&mut fast, &mut general, s0, f, h);
                    }
                }
            }
        }
    }

    /// Two propagators of one plant (mass, damping, spring, Coulomb force), for `same_step`.
    fn pair(m: f64, b: f64, k: f64, fc: f64, h: f64) -> (ExactPropagator, ExactPropagator) {
        let p = ExactPropagator::new(
            Plant {
                mass_kg: m,
                damping_ns_per_m: b,
                spring_n_per_m: k,
                coulomb_n: fc,
            },
            h,
        );
        (p, p)
    }

    /// The fast paths of `step` (moving without an event, stuck for the whole interval)
    /// return the general path's state to the bit, and leave the same event counts.
    #[test]
    fn fast_paths_equal_the_general_path_to_the_bit() {
        let plant = Plant {
            mass_kg: 0.385,
            damping_ns_per_m: 2.739,
            spring_n_per_m: 400.0,
            coulomb_n: 0.243,
        };
        let h = 0.002;
        let mut fast = ExactPropagator::new(plant, h);
        let mut general = fast;
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut moving, mut stuck) = (0, 0);
        for i in 0..200_000 {
            let v = match i % 4 {
                0 => 0.0,
                1 => 1e-6 * next(),
                _ => 0.05 * next(),
            };
            let s = State {
                position_m: 0.02 * next(),
                velocity_m_per_s: v,
            };
            let f = Forcing {
                f0_n: if i % 8 < 4 { 8.0 } else { 0.4 } * next() + 400.0 * s.position_m,
                f1_n_per_s: if i % 7 == 0 { 0.0 } else { 300.0 * next() },
            };
            let hi = if i % 11 == 0 { h * (1.0 + 0.1 * next()) } else { h };
            let a = same_step(&mut fast, &mut general, s, f, hi);
            if v != 0.0 && fast.events.zero_crossings == general.events.zero_crossings {
                moving += 1;
            }
            if v == 0.0 && a.velocity_m_per_s == 0.0 {
                stuck += 1;
            }
        }
        // Special values: every combination of NaN, ±∞, ±0 and ordinary numbers.
        let special = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1e-300,
            0.1,
            -0.2,
            3.0,
        ];
        // Also for a Coulomb force past validation (infinite, subnormal, zero), where the
        // product tests must stand aside.
        for fc in [plant.coulomb_n, f64::INFINITY, 5e-324, 0.0] {
            let mut fast = ExactPropagator::new(Plant { coulomb_n: fc, ..plant }, h);
            let mut general = fast;
            for &x in &special {
                for &v in &special {
                    for &f0 in &special {
                        for &f1 in &special {
                            for &hi in &[h, 0.0, -h, f64::NAN, 0.5 * h] {
                                let s = State {
                                    position_m: x,
                                    velocity_m_per_s: v,
                                };
                                let f = Forcing {
                                    f0_n: f0,
                                    f1_n_per_s: f1,
                                };
                                same_step(&mut fast, &mut general, s, f, hi);
                            }
                        }
                    }
                }
            }
        }
        // Both fast paths and the general one were exercised.
        assert!(moving > 50_000 && stuck > 5_000, "moving {moving}, stuck {stuck}");
        assert!(
            fast.events.zero_crossings > 1_000 && fast.events.sticks > 5_000,
            "{:?}",
            fast.events
        );
    }
}

#[cfg(test)]
mod negative_damping {
    use super::*;

    /// A damping override below zero (unvalidated) leaves every dip to the general path: the
    /// bound's Grönwall step needs `B ≥ 0` (a review found B = −300 N·s/m, h|B|/M ≈ 2, where it
    /// did not hold).
    #[test]
    fn dips_go_to_the_general_path() {
        let plant = Plant {
            mass_kg: 0.285,
            damping_ns_per_m: -300.0,
            spring_n_per_m: 0.0,
            coulomb_n: 0.243,
        };
        let p = ExactPropagator::new(plant, 0.002);
        let s0 = State {
            position_m: 0.001,
            velocity_m_per_s: 0.01,
        };
        let f = Forcing {
            f0_n: -1.0,
            f1_n_per_s: 2000.0,
        };
        let end = p.nominal.apply(s0, f.f0_n - plant.coulomb_n, f.f1_n_per_s);
        assert!(!p.dip_excluded(s0, f, end, 1.0, (-1.0, 1.0)));
    }
}
