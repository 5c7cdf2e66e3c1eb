//! Operator models: what pushes the device.
//!
//! - [`Operator::Force`]: an ideal force source `F_op(t)` (piecewise linear in
//!   time; press–hold–release). No hand impedance: the harshest case for stability
//!   (the paper's analysis assumes it, section II).
//! - [`Operator::Hand`]: a hand impedance — mass `m_h` moving with the device,
//!   spring `k_h` and damper `b_h` to an intent position `x_i(t)` —
//!   `F_h = k_h (x_i − x) + b_h (ẋ_i − ẋ)` (the lumped second-order hand model of
//!   Hajian & Howe 1997 and Kuchenbecker, Park & Niemeyer 2003). The intent is a
//!   piecewise-linear trajectory, or a visual force-regulation loop: the operator
//!   watches the environment-force indicator (as in the paper's experiment, section
//!   V) and moves the intent at `ẋ_i = gain·(F*(t) − F_e(n))`, speed-limited.
//!
//! Operator inputs are evaluated at sample instants and interpolated linearly in
//! between, so the forcing of the plant is affine over each interval.

use crate::plant::Forcing;

/// A piecewise-linear function of time from `(t, value)` points (sorted by `t`),
/// constant before the first and after the last point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    points: Vec<(f64, f64)>,
}

impl Profile {
    /// A profile from points; the caller validates that times are finite and non-decreasing.
    pub fn new(points: Vec<(f64, f64)>) -> Self {
        Self { points }
    }

    /// The points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// Value at `t_s` (linear interpolation).
    pub fn at(&self, t_s: f64) -> f64 {
        let mut segment = 0;
        self.at_from(t_s, &mut segment)
    }

    /// [`Profile::at`], starting the segment search at `*segment` and leaving there the
    /// segment used: O(1) per call while the times increase, as in a run (the loop calls
    /// this every sample). Any `*segment` gives the same value as [`Profile::at`].
    #[inline]
    pub fn at_from(&self, t_s: f64, segment: &mut usize) -> f64 {
        let pts = &self.points;
        let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
            return 0.0;
        };
        if t_s <= first.0 {
            return first.1;
        }
        // At or past the end, and NaN (which no segment holds): the last value.
        if t_s >= last.0 || t_s.is_nan() {
            return last.1;
        }
        // Here t[0] < t_s < t[last], so there are two points or more. The segment `at`
        // uses is the first `i` with `t_s <= t[i+1]`; a hint past it (time went back) or
        // out of range restarts the search.
        let n = pts.len();
        let mut i = *segment;
        if i >= n - 1 || (i > 0 && t_s <= pts[i].0) {
            i = 0;
        }
        while i + 2 < n && t_s > pts[i + 1].0 {
            i += 1;
        }
        *segment = i;
        let (Some(&a), Some(&b)) = (pts.get(i), pts.get(i + 1)) else {
            return last.1;
        };
        let span = b.0 - a.0;
        if span > 0.0 {
            a.1 + (b.1 - a.1) * (t_s - a.0) / span
        } else {
            b.1
        }
    }

    /// [`Profile::at`] through a cursor: inside the segment of the last call this is the
    /// interpolation alone (three comparisons guard it), otherwise [`Profile::at_from`]
    /// finds the segment and the cursor keeps it. The same value as `at` for any times.
    #[inline(always)]
    pub fn at_cursor(&self, t_s: f64, cursor: &mut ProfileCursor) -> f64 {
        if let Some(c) = &cursor.segment {
            // Inside (t_lo, t_hi] and before the last point, `at` takes this segment
            // (every earlier one ends at or before t_lo < t) and its span is > 0.
            if c.serves(t_s) {
                return c.value(t_s);
            }
        }
        self.at_cursor_search(t_s, cursor)
    }

    /// [`Profile::at_cursor`] outside the cursor's segment.
    #[cold]
    #[inline(never)]
    fn at_cursor_search(&self, t_s: f64, cursor: &mut ProfileCursor) -> f64 {
        let v = self.at_from(t_s, &mut cursor.hint);
        let i = cursor.hint;
        cursor.segment = match (self.points.get(i), self.points.get(i + 1), self.points.last()) {
            (Some(&a), Some(&b), Some(&end)) if a.0 < t_s && t_s <= b.0 && t_s < end.0 => Some(Segment {
                t_lo_s: a.0,
                t_hi_s: b.0,
                t_end_s: end.0,
                v_lo: a.1,
                dv: b.1 - a.1,
                span_s: b.0 - a.0,
            }),
            _ => None,
        };
        v
    }

    /// Largest value.
    pub fn max_value(&self) -> f64 {
        self.points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The segment a [`ProfileCursor`] holds, with the numbers of its interpolation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t_lo_s: f64,
    t_hi_s: f64,
    t_end_s: f64,
    v_lo: f64,
    dv: f64,
    span_s: f64,
}

impl Segment {
    /// The interpolation of [`Profile::at`] on this segment.
    #[inline(always)]
    fn value(&self, t_s: f64) -> f64 {
        self.v_lo + self.dv * (t_s - self.t_lo_s) / self.span_s
    }

    /// True when [`Profile::at_cursor`] reads `t_s` on this segment (the profile's
    /// interpolation there is this segment's).
    #[inline(always)]
    fn serves(&self, t_s: f64) -> bool {
        self.t_lo_s < t_s && t_s <= self.t_hi_s && t_s < self.t_end_s
    }
}

/// Where [`Profile::at_cursor`] looked last (a hint only: any cursor gives the same values).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProfileCursor {
    hint: usize,
    segment: Option<Segment>,
}

/// How the hand's intent position moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Intent {
    /// A prescribed trajectory `x_i(t)`, m.
    Trajectory(Profile),
    /// Visual force regulation: `ẋ_i = gain·(F*(t) − F_e(n))`, `|ẋ_i| ≤ max speed`;
    /// from `retract_at_s` on, the intent moves to `retract_to_m` at the max speed.
    ForceRegulation {
        /// Target indicator force `F*(t)`, N.
        target_n: Profile,
        /// Gain, m/(N·s).
        gain_m_per_ns: f64,
        /// Speed limit of the intent, m/s.
        max_speed_m_per_s: f64,
        /// Start of the intent, m.
        start_m: f64,
        /// Time the operator stops regulating and retracts, s.
        retract_at_s: f64,
        /// Where the intent retracts to, m (out of contact: < 0).
        retract_to_m: f64,
    },
}

/// The hand impedance and its intent.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    /// Hand mass `m_h` moving with the device, kg.
    pub mass_kg: f64,
    /// Hand damping `b_h`, N·s/m.
    pub damping_ns_per_m: f64,
    /// Hand stiffness `k_h`, N/m.
    pub stiffness_n_per_m: f64,
    /// Cubic stiffening `k₃`, N/m³ (needs the RK4 integrator; 0 for linear).
    pub cubic_n_per_m3: f64,
    /// Intent.
    pub intent: Intent,
}

/// The operator.
#[derive(Debug, Clone, PartialEq)]
pub enum Operator {
    /// Ideal force source `F_op(t)`, N (positive into the wall).
    Force(Profile),
    /// Hand impedance with an intent.
    Hand(Hand),
}

/// Run-time state of the operator (the intent position).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OperatorState {
    /// Intent position at the current sample, m.
    pub intent_m: f64,
    /// Intent rate over the current interval, m/s.
    pub intent_rate_m_per_s: f64,
    /// Where the profile (force or target) was read at the last sample: a hint only.
    pub cursor: ProfileCursor,
}

/// What the operator does over one interval.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OperatorInput {
    /// Affine forcing contributed by the operator (force source, or `k_h x_i + b_h ẋ_i`), N and N/s.
    pub forcing: Forcing,
    /// Intent at the interval start and its rate (hand only).
    pub intent_m: f64,
    /// Intent rate, m/s.
    pub intent_rate_m_per_s: f64,
    /// Force of the operator on the device at the interval start, N (positive into the
    /// wall): the force source's value, or [`Hand::force`] at the state given to
    /// [`Operator::input`].
    pub device_force_n: f64,
}

impl OperatorInput {
    /// A force source's input from its values `f₀` at the interval's start and `f₁` at
    /// its end: the interpolation's slope, and `f₀` on the device.
    #[inline(always)]
    fn from_force(f0: f64, f1: f64, h_s: f64) -> Self {
        Self {
            forcing: Forcing {
                f0_n: f0,
                f1_n_per_s: (f1 - f0) / h_s,
            },
            intent_m: 0.0,
            intent_rate_m_per_s: 0.0,
            device_force_n: f0,
        }
    }

    /// The plant's affine forcing over the interval with the held force `F_r` against
    /// the operator's: `f₀ − F_r`, `f₁`.
    #[inline(always)]
    pub fn forcing_against(&self, held_n: f64) -> Forcing {
        Forcing {
            f0_n: self.forcing.f0_n - held_n,
            f1_n_per_s: self.forcing.f1_n_per_s,
        }
    }
}

impl Operator {
    /// Mass, damping and spring the operator adds to the plant.
    pub fn impedance(&self) -> (f64, f64, f64) {
        match self {
            Operator::Force(_) => (0.0, 0.0, 0.0),
            Operator::Hand(h) => (h.mass_kg, h.damping_ns_per_m, h.stiffness_n_per_m),
        }
    }

    /// Initial operator state.
    pub fn initial_state(&self) -> OperatorState {
        match self {
            Operator::Force(_) => OperatorState::default(),
            Operator::Hand(h) => OperatorState {
                intent_m: match &h.intent {
                    Intent::Trajectory(p) => p.at(0.0),
                    Intent::ForceRegulation { start_m, .. } => *start_m,
                },
                intent_rate_m_per_s: 0.0,
                cursor: ProfileCursor::default(),
            },
        }
    }

    /// The operator's input over `[t0, t0 + h]`, given the indicator force `F_e(n)` at `t0`
    /// and the device state `(x, ẋ)` at `t0`; advances `state` to `t0 + h`.
    #[inline(always)]
    pub fn input(
        &self,
        state: &mut OperatorState,
        t0_s: f64,
        h_s: f64,
        indicator_n: f64,
        x_m: f64,
        v_m_per_s: f64,
    ) -> OperatorInput {
        match self {
            Operator::Force(p) => {
                let f0 = p.at_cursor(t0_s, &mut state.cursor);
                let f1 = p.at_cursor(t0_s + h_s, &mut state.cursor);
                OperatorInput::from_force(f0, f1, h_s)
            }
            Operator::Hand(hand) => {
                let x0 = state.intent_m;
                let rate = match &hand.intent {
                    Intent::Trajectory(p) => (p.at_cursor(t0_s + h_s, &mut state.cursor) - x0) / h_s,
                    Intent::ForceRegulation {
                        target_n,
                        gain_m_per_ns,
                        max_speed_m_per_s,
                        retract_at_s,
                        retract_to_m,
                        ..
                    } => {
                        let v = if t0_s >= *retract_at_s {
                            let d = retract_to_m - x0;
                            (d / h_s).clamp(-max_speed_m_per_s, *max_speed_m_per_s)
                        } else {
                            gain_m_per_ns * (target_n.at_cursor(t0_s, &mut state.cursor) - indicator_n)
                        };
                        v.clamp(-max_speed_m_per_s, *max_speed_m_per_s)
                    }
                };
                HandNumbers::of(hand).input(state, x0, rate, h_s, x_m, v_m_per_s)
            }
        }
    }
}

/// The operator while the device rests (velocity `+0`) over a stretch of samples in which
/// its profile stays on one segment and its model on one branch: [`Operator::input`]
/// with those checks and that choice made once ([`Operator::at_rest`]).
pub(crate) trait AtRest: Copy {
    /// True when the sample at `t0_s` lies in the stretch.
    fn serves(&self, t0_s: f64, h_s: f64) -> bool;
    /// The later samples it serves, after a first one that [`AtRest::serves`] accepted:
    /// with times increasing, the lower ends of `serves` hold from then on and its upper
    /// ends are one bound of each kind on `t` or on `t + h` ([`Span`]).
    fn span(&self) -> Span;
    /// [`Operator::input`] at `t0_s` (in the stretch) with `v = +0`.
    fn input(&self, state: &mut OperatorState, t0_s: f64, h_s: f64, indicator_n: f64, x_m: f64) -> OperatorInput;
}

/// The samples an [`AtRest`] serves after its first: those with `τ ≤ last_s` and
/// `τ < before_s`, for `τ` the sample's time `t`, or `t + h` with `on_next`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    pub(crate) on_next: bool,
    pub(crate) last_s: f64,
    pub(crate) before_s: f64,
}

impl Segment {
    /// The upper ends of [`Segment::serves`] as a [`Span`].
    fn span(&self, on_next: bool) -> Span {
        Span {
            on_next,
            last_s: self.t_hi_s,
            before_s: self.t_end_s,
        }
    }
}

/// [`AtRest`] for a force source on one segment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ForceAtRest {
    segment: Segment,
}

impl AtRest for ForceAtRest {
    #[inline(always)]
    fn serves(&self, t0_s: f64, h_s: f64) -> bool {
        // Both reads, at t and t + h, on the segment.
        self.segment.serves(t0_s) && self.segment.serves(t0_s + h_s)
    }

    fn span(&self) -> Span {
        // t ≤ t + h: the upper ends for t + h cover t's.
        self.segment.span(true)
    }

    #[inline(always)]
    fn input(&self, _: &mut OperatorState, t0_s: f64, h_s: f64, _: f64, _: f64) -> OperatorInput {
        OperatorInput::from_force(self.segment.value(t0_s), self.segment.value(t0_s + h_s), h_s)
    }
}

/// The hand's numbers that [`Operator::input`] reads.
#[derive(Debug, Clone, Copy)]
struct HandNumbers {
    stiffness_n_per_m: f64,
    damping_ns_per_m: f64,
    cubic_n_per_m3: f64,
}

impl HandNumbers {
    #[inline(always)]
    fn of(h: &Hand) -> Self {
        Self {
            stiffness_n_per_m: h.stiffness_n_per_m,
            damping_ns_per_m: h.damping_ns_per_m,
            cubic_n_per_m3: h.cubic_n_per_m3,
        }
    }

    /// [`Hand::force`].
    #[inline(always)]
    fn force(&self, intent_m: f64, intent_rate_m_per_s: f64, x_m: f64, v_m_per_s: f64) -> f64 {
        let d = intent_m - x_m;
        self.stiffness_n_per_m * d
            + self.damping_ns_per_m * (intent_rate_m_per_s - v_m_per_s)
            + self.cubic_n_per_m3 * d * d * d
    }

    /// [`Operator::input`]'s hand part from the intent `x0` and its rate.
    #[inline(always)]
    fn input(
        &self,
        state: &mut OperatorState,
        x0: f64,
        rate: f64,
        h_s: f64,
        x_m: f64,
        v_m_per_s: f64,
    ) -> OperatorInput {
        state.intent_m = x0 + rate * h_s;
        state.intent_rate_m_per_s = rate;
        let k = self.stiffness_n_per_m;
        OperatorInput {
            forcing: Forcing {
                f0_n: k * x0 + self.damping_ns_per_m * rate,
                f1_n_per_s: k * rate,
            },
            intent_m: x0,
            intent_rate_m_per_s: rate,
            device_force_n: self.force(x0, rate, x_m, v_m_per_s),
        }
    }
}

/// [`AtRest`] for a hand following a trajectory on one segment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TrajectoryAtRest {
    hand: HandNumbers,
    segment: Segment,
}

impl AtRest for TrajectoryAtRest {
    #[inline(always)]
    fn serves(&self, t0_s: f64, h_s: f64) -> bool {
        self.segment.serves(t0_s + h_s)
    }

    fn span(&self) -> Span {
        self.segment.span(true)
    }

    #[inline(always)]
    fn input(&self, state: &mut OperatorState, t0_s: f64, h_s: f64, _: f64, x_m: f64) -> OperatorInput {
        let x0 = state.intent_m;
        let rate = (self.segment.value(t0_s + h_s) - x0) / h_s;
        self.hand.input(state, x0, rate, h_s, x_m, 0.0)
    }
}

/// [`AtRest`] for a force-regulating hand, before it retracts, with its target on one segment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RegulatingAtRest {
    hand: HandNumbers,
    segment: Segment,
    retract_at_s: f64,
    gain_m_per_ns: f64,
    max_speed_m_per_s: f64,
}

impl AtRest for RegulatingAtRest {
    #[inline(always)]
    fn serves(&self, t0_s: f64, _: f64) -> bool {
        self.segment.serves(t0_s) && t0_s < self.retract_at_s
    }

    fn span(&self) -> Span {
        let mut span = self.segment.span(false);
        span.before_s = span.before_s.min(self.retract_at_s);
        span
    }

    #[inline(always)]
    fn input(&self, state: &mut OperatorState, t0_s: f64, h_s: f64, indicator_n: f64, x_m: f64) -> OperatorInput {
        let x0 = state.intent_m;
        let max = self.max_speed_m_per_s;
        let v = self.gain_m_per_ns * (self.segment.value(t0_s) - indicator_n);
        self.hand.input(state, x0, v.clamp(-max, max), h_s, x_m, 0.0)
    }
}

/// [`AtRest`] for a force-regulating hand that retracts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RetractingAtRest {
    hand: HandNumbers,
    retract_at_s: f64,
    retract_to_m: f64,
    max_speed_m_per_s: f64,
}

impl AtRest for RetractingAtRest {
    #[inline(always)]
    fn serves(&self, t0_s: f64, _: f64) -> bool {
        t0_s >= self.retract_at_s
    }

    fn span(&self) -> Span {
        Span {
            on_next: false,
            last_s: f64::INFINITY,
            before_s: f64::INFINITY,
        }
    }

    #[inline(always)]
    fn input(&self, state: &mut OperatorState, _: f64, h_s: f64, _: f64, x_m: f64) -> OperatorInput {
        let x0 = state.intent_m;
        let max = self.max_speed_m_per_s;
        // `input` clamps twice here; the second clamp of a clamped value changes nothing.
        let v = ((self.retract_to_m - x0) / h_s).clamp(-max, max);
        self.hand.input(state, x0, v, h_s, x_m, 0.0)
    }
}

/// Runs something with the operator's [`AtRest`] (see [`Operator::at_rest`]).
pub(crate) trait WithAtRest {
    /// What it gives.
    type Output;
    /// Runs with `at_rest`.
    fn run<A: AtRest>(self, at_rest: A) -> Self::Output;
}

impl Operator {
    /// Runs `w` with the operator's [`AtRest`] for the stretch that starts with the next
    /// sample, with the cursor of the state after [`Operator::input`] at the sample before;
    /// `None` (without running `w`) when that left the cursor on no segment. Which samples
    /// the stretch serves (the segment's, before the regulating hand retracts) is
    /// [`AtRest::serves`]'s to say.
    pub(crate) fn at_rest<W: WithAtRest>(&self, cursor: &ProfileCursor, t0_s: f64, w: W) -> Option<W::Output> {
        if let Operator::Hand(Hand {
            intent:
                Intent::ForceRegulation {
                    max_speed_m_per_s,
                    retract_at_s,
                    retract_to_m,
                    ..
                },
            ..
        }) = self
        {
            if t0_s >= *retract_at_s {
                return Some(w.run(RetractingAtRest {
                    hand: self.hand_numbers()?,
                    retract_at_s: *retract_at_s,
                    retract_to_m: *retract_to_m,
                    max_speed_m_per_s: *max_speed_m_per_s,
                }));
            }
        }
        let segment = cursor.segment?;
        Some(match self {
            Operator::Force(_) => w.run(ForceAtRest { segment }),
            Operator::Hand(h) => {
                let hand = self.hand_numbers()?;
                match &h.intent {
                    Intent::Trajectory(_) => w.run(TrajectoryAtRest { hand, segment }),
                    Intent::ForceRegulation {
                        gain_m_per_ns,
                        max_speed_m_per_s,
                        retract_at_s,
                        ..
                    } => w.run(RegulatingAtRest {
                        hand,
                        segment,
                        retract_at_s: *retract_at_s,
                        gain_m_per_ns: *gain_m_per_ns,
                        max_speed_m_per_s: *max_speed_m_per_s,
                    }),
                }
            }
        })
    }
}

impl Operator {
    /// The numbers of a hand operator.
    fn hand_numbers(&self) -> Option<HandNumbers> {
        match self {
            Operator::Hand(h) => Some(HandNumbers::of(h)),
            Operator::Force(_) => None,
        }
    }
}

impl Hand {
    /// `F_h = k_h d + b_h (ẋ_i − ẋ) + k₃ d³`, `d = x_i − x`: the hand's force on the device, N.
    #[inline]
    pub fn force(&self, intent_m: f64, intent_rate_m_per_s: f64, x_m: f64, v_m_per_s: f64) -> f64 {
        HandNumbers::of(self).force(intent_m, intent_rate_m_per_s, x_m, v_m_per_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition `at_from` must reproduce: the first segment `[a, b]` with `t ≤ b.t`.
    fn at_by_scan(points: &[(f64, f64)], t: f64) -> f64 {
        let (Some(first), Some(last)) = (points.first(), points.last()) else {
            return 0.0;
        };
        if t <= first.0 {
            return first.1;
        }
        if t >= last.0 {
            return last.1;
        }
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            if t <= b.0 {
                let span = b.0 - a.0;
                return if span > 0.0 {
                    a.1 + (b.1 - a.1) * (t - a.0) / span
                } else {
                    b.1
                };
            }
        }
        last.1
    }

    /// Runs an [`AtRest`] beside [`Operator::input`] while it serves, comparing to the bit.
    struct Beside<'a> {
        operator: &'a Operator,
        state: OperatorState,
        t0_s: f64,
        h_s: f64,
        indicator_n: f64,
        x_m: f64,
    }

    impl WithAtRest for Beside<'_> {
        type Output = usize;

        fn run<A: AtRest>(self, at_rest: A) -> usize {
            let (mut general, mut fast) = (self.state, self.state);
            let mut t = self.t0_s;
            let mut served = 0;
            let span = at_rest.span();
            let within = |t: f64| {
                let tau = if span.on_next { t + self.h_s } else { t };
                tau <= span.last_s && tau < span.before_s
            };
            while served < 400 && at_rest.serves(t, self.h_s) {
                // After the first sample, the span says what `serves` says.
                assert!(served == 0 || within(t), "t = {t}");
                let want = self
                    .operator
                    .input(&mut general, t, self.h_s, self.indicator_n, self.x_m, 0.0);
                let got = at_rest.input(&mut fast, t, self.h_s, self.indicator_n, self.x_m);
                assert_eq!(format!("{want:?} {general:?}"), format!("{got:?} {fast:?}"), "t = {t}");
                t += self.h_s;
                served += 1;
            }
            assert!(served == 0 || served == 400 || !within(t), "t = {t}");
            served
        }
    }

    /// Every operator's [`AtRest`] gives [`Operator::input`]'s inputs and state, to the bit,
    /// for every sample it serves, after any earlier sample placed the cursor.
    #[test]
    fn at_rest_equals_input_where_it_serves() {
        let profile = Profile::new(vec![(0.0, 0.0), (0.5, 0.0), (3.0, 10.0), (15.0, 10.0), (17.0, -1.0)]);
        let hand = |intent| {
            Operator::Hand(Hand {
                mass_kg: 0.1,
                damping_ns_per_m: 2.0,
                stiffness_n_per_m: 400.0,
                cubic_n_per_m3: 3e5,
                intent,
            })
        };
        let operators = [
            Operator::Force(profile.clone()),
            hand(Intent::Trajectory(Profile::new(vec![
                (0.0, -0.01),
                (2.0, 0.004),
                (9.0, -0.002),
            ]))),
            hand(Intent::ForceRegulation {
                target_n: profile.clone(),
                gain_m_per_ns: 0.01,
                max_speed_m_per_s: 0.05,
                start_m: -0.005,
                retract_at_s: 16.0,
                retract_to_m: -0.01,
            }),
        ];
        let mut served = [0usize; 3];
        for (which, operator) in operators.iter().enumerate() {
            let mut state = operator.initial_state();
            let h = 0.002;
            let mut t = 0.0;
            for n in 0..9500 {
                // A moving sample places the cursor; then, every 7th, a stretch at rest.
                let x = 0.001 * (n as f64 * 0.01).sin();
                operator.input(&mut state, t, h, 3.0 + x * 1000.0, x, 0.01);
                t += h;
                if n % 7 == 0 {
                    let beside = Beside {
                        operator,
                        state,
                        t0_s: t,
                        h_s: h,
                        indicator_n: 9.5,
                        x_m: x,
                    };
                    served[which] += operator.at_rest(&state.cursor, t, beside).unwrap_or(0);
                }
            }
        }
        // Each kind served most of its stretches (not only the checks' refusals).
        assert!(served.iter().all(|&n| n > 100_000), "{served:?}");
    }

    #[test]
    fn at_from_equals_the_scan_for_any_hint_and_any_order_of_times() {
        let profiles = [
            vec![],
            vec![(1.0, 3.0)],
            vec![(0.0, 0.0), (0.5, 0.0), (3.0, 10.0), (15.0, 10.0), (17.0, 0.0)],
            // A step (repeated time) and a flat end.
            vec![(0.0, 1.0), (1.0, 2.0), (1.0, 5.0), (2.0, 5.0), (2.0, -1.0), (4.0, -1.0)],
        ];
        for pts in profiles {
            let p = Profile::new(pts.clone());
            let mut hint = 0usize;
            // Increasing times (the loop's case), then jumps back and forth.
            let times: Vec<f64> = (0..2500)
                .map(|i| -0.5 + 0.002 * i as f64)
                .chain([3.0, 0.7, 1.0, 2.0, 16.9, 0.0, 1.0, -1.0, 17.0, 1.0000001, 0.9999999])
                .chain([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 2.5])
                .collect();
            let mut cursor = ProfileCursor::default();
            for &t in &times {
                let want = at_by_scan(&pts, t);
                assert_eq!(p.at_from(t, &mut hint).to_bits(), want.to_bits(), "t = {t}, {pts:?}");
                assert_eq!(
                    p.at_cursor(t, &mut cursor).to_bits(),
                    want.to_bits(),
                    "cursor, t = {t}, {pts:?}"
                );
                assert_eq!(p.at(t).to_bits(), want.to_bits());
                for start in (0..pts.len() + 2).chain([usize::MAX - 1, usize::MAX]) {
                    let mut h = start;
                    assert_eq!(p.at_from(t, &mut h).to_bits(), want.to_bits(), "t = {t}, hint {start}");
                }
            }
        }
    }
}
