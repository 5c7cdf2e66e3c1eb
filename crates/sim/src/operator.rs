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
        // The segment after the cursor's first: where a run goes when it leaves the
        // cursor's, every sample for a trajectory with a point per sample. If it serves
        // `t_s`, it is the one `at_from` finds (every earlier segment ends at or before
        // its start, which is < t), so the value is the same.
        if cursor.segment.is_some() {
            if let Some(segment) = self.segment_serving(cursor.hint + 1, t_s) {
                cursor.hint += 1;
                cursor.segment = Some(segment);
                return segment.value(t_s);
            }
        }
        let v = self.at_from(t_s, &mut cursor.hint);
        cursor.segment = self.segment_serving(cursor.hint, t_s);
        v
    }

    /// Segment `i` (from point `i` to `i + 1`) when [`Segment::serves`] holds for `t_s`.
    #[inline(always)]
    fn segment_serving(&self, i: usize, t_s: f64) -> Option<Segment> {
        match (
            self.points.get(i),
            self.points.get(i.wrapping_add(1)),
            self.points.last(),
        ) {
            (Some(&a), Some(&b), Some(&end)) if a.0 < t_s && t_s <= b.0 && t_s < end.0 => Some(Segment {
                t_lo_s: a.0,
                t_hi_s: b.0,
                t_end_s: end.0,
                v_lo: a.1,
                dv: b.1 - a.1,
                span_s: b.0 - a.0,
            }),
            _ => None,
        }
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

/// Run-time state of the operator (the intent position). A state belongs to the operator
/// whose [`Operator::initial_state`] made it: its cursor and its last force value are
/// that operator's profile's, and another operator would read them as its own.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OperatorState {
    /// Intent position at the current sample, m.
    pub intent_m: f64,
    /// Intent rate over the current interval, m/s.
    pub intent_rate_m_per_s: f64,
    /// Where the profile (force or target) was read at the last sample: a hint only.
    pub cursor: ProfileCursor,
    /// A force source's value at the end of the last interval, with that time's bits:
    /// the next interval's start value when it starts where this one ended (the loop's
    /// `t += h` is the same sum as the end `t₀ + h`, with or without jitter).
    force_at_end: Option<(u64, f64)>,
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
                force_at_end: None,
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
                // The profile is a function of time alone, so its value at the time the
                // last interval ended, to the bit, is the one it would give again.
                let f0 = match state.force_at_end {
                    Some((t_bits, f)) if t_bits == t0_s.to_bits() => f,
                    _ => p.at_cursor(t0_s, &mut state.cursor),
                };
                let t1_s = t0_s + h_s;
                let f1 = p.at_cursor(t1_s, &mut state.cursor);
                state.force_at_end = Some((t1_s.to_bits(), f1));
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

    #[test]
    fn at_from_equals_the_scan_for_any_hint_and_any_order_of_times() {
        let profiles = [
            vec![],
            vec![(1.0, 3.0)],
            vec![(0.0, 0.0), (0.5, 0.0), (3.0, 10.0), (15.0, 10.0), (17.0, 0.0)],
            // A step (repeated time) and a flat end.
            vec![(0.0, 1.0), (1.0, 2.0), (1.0, 5.0), (2.0, 5.0), (2.0, -1.0), (4.0, -1.0)],
            // A point per sample (and some per half sample, and repeated times): the cursor
            // steps to the next segment nearly every call.
            (0..3000)
                .map(|i| {
                    let t = if i % 97 == 0 {
                        (i - 1) as f64 * 0.001
                    } else {
                        i as f64 * 0.001
                    };
                    (t, libm::sin(i as f64 * 0.37))
                })
                .collect(),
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

    /// A force source's input over any sequence of intervals — stepping on by `h` (the
    /// loop's case, where the start value is carried over), jittered, jumping back, a
    /// repeated start — is the profile's value at each end, to the bit.
    #[test]
    fn force_input_is_the_profile_at_both_ends_for_any_sequence_of_intervals() {
        let pts = vec![(0.0, 0.0), (0.5, 2.0), (3.0, 10.0), (15.0, 10.0), (17.0, 0.0)];
        let op = Operator::Force(Profile::new(pts.clone()));
        let mut state = op.initial_state();
        let mut t = 0.0;
        let mut intervals = Vec::new();
        for i in 0..4000 {
            let h = if i % 7 == 0 { 0.0031 } else { 0.002 };
            intervals.push((t, h));
            t += h;
        }
        intervals.extend([
            (3.0, 0.002),
            (0.7, 0.01),
            (0.7, 0.01),
            (0.71, 0.002),
            (16.0, 2.0),
            (0.0, 0.5),
        ]);
        for (t0, h) in intervals {
            let input = op.input(&mut state, t0, h, 0.0, 0.0, 0.0);
            let (f0, f1) = (at_by_scan(&pts, t0), at_by_scan(&pts, t0 + h));
            assert_eq!(input.forcing.f0_n.to_bits(), f0.to_bits(), "t0 = {t0}, h = {h}");
            assert_eq!(input.device_force_n.to_bits(), f0.to_bits(), "t0 = {t0}");
            assert_eq!(
                input.forcing.f1_n_per_s.to_bits(),
                ((f1 - f0) / h).to_bits(),
                "t0 = {t0}, h = {h}"
            );
        }
    }
}
