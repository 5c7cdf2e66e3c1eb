//! Skipping controller steps that would repeat themselves, exactly.
//!
//! A controller step is a function `(S(n), y(n)) = G(S(n−1), s(n))` of its state and
//! the sample. While friction holds the device still the sample repeats to the bit (the
//! same quantised position, a zero velocity estimate, the same environment force): in
//! the paper's run that is 73 % of the samples. If then `S(n) = S(n−1)`, every further
//! step with the same sample returns `y(n)` and leaves the state alone; if
//! `S(n) = S(n−2)` (and steps n−1 and n saw the sample), the state and the output
//! alternate with period 2: C2's compensator settles into a 2-cycle of its last bit
//! more often than into a fixed point (in the paper run 5 180 of its skipped steps are
//! in 2-cycles, 1 118 at fixed points). States are compared with
//! [`Controller::state_bits`], to the bit; a controller that gives none is stepped
//! every sample.
//!
//! Once a cycle is found the steps are skipped and the output (and the diagnostics, for
//! the trace) is read off the cycle. When the sample changes, or the run ends, the
//! controller is brought to the state it would have had: for period 2 after an odd
//! number of skips that is one step more with the repeated sample. The result is the
//! same to the bit as stepping every sample (the tests of `run` compare both).

use haptic_iss_core::{Controller, Diagnostics, Sample, StateBits};

fn same_sample(a: &Sample, b: &Sample) -> bool {
    a.position_m.to_bits() == b.position_m.to_bits()
        && a.velocity_m_per_s.to_bits() == b.velocity_m_per_s.to_bits()
        && a.env_force_n.to_bits() == b.env_force_n.to_bits()
}

/// A cycle found while the sample repeats.
#[derive(Debug, Clone, Copy)]
struct Cycle {
    /// 1 or 2.
    period: u8,
    /// Outputs and diagnostics of the cycle's steps, in the order the skipped steps take them.
    outputs: [f64; 2],
    diagnostics: [Diagnostics; 2],
    /// Index of the next skipped step's output.
    phase: usize,
    /// Steps skipped since the cycle was found.
    skips: u64,
}

/// The run-time state of the skipping (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Repeats {
    enabled: bool,
    /// The sample of the controller's last step.
    last_sample: Option<Sample>,
    /// States after the last two steps with the repeated sample, their outputs and
    /// diagnostics: step n at index `newer`, step n−1 at the other (the newest entry
    /// overwrites the oldest, instead of both moving).
    states: [Option<StateBits>; 2],
    outputs: [f64; 2],
    diagnostics: [Diagnostics; 2],
    newer: usize,
    /// Output of the controller's last step.
    last_output: f64,
    /// Inside a run of repeated samples (its first state is taken).
    in_run: bool,
    cycle: Option<Cycle>,
}

impl Repeats {
    /// Skipping on (`enabled`) or off (every sample stepped).
    pub(crate) fn new(enabled: bool) -> Self {
        Self {
            enabled,
            last_sample: None,
            states: [None; 2],
            outputs: [0.0; 2],
            diagnostics: [Diagnostics::default(); 2],
            newer: 1,
            last_output: 0.0,
            in_run: false,
            cycle: None,
        }
    }

    /// The controller's force for `sample`: a step, or the cycle's output.
    #[inline(always)]
    pub(crate) fn step<C: Controller>(&mut self, controller: &mut C, sample: &Sample) -> f64 {
        if !self.enabled {
            return controller.step(sample);
        }
        let repeated = self.last_sample.as_ref().is_some_and(|l| same_sample(l, sample));
        if repeated {
            if let Some(c) = &mut self.cycle {
                let i = c.phase;
                if c.period == 2 {
                    c.phase ^= 1;
                }
                c.skips += 1;
                return c.outputs.get(i).copied().unwrap_or(0.0);
            }
            return self.step_and_look(controller, sample);
        }
        self.leave(controller);
        self.last_sample = Some(*sample);
        self.last_output = controller.step(sample);
        self.last_output
    }

    /// A step inside a run of repeated samples, looking for a cycle.
    #[cold]
    fn step_and_look<C: Controller>(&mut self, controller: &mut C, sample: &Sample) -> f64 {
        if !self.in_run {
            // The state before this step came from a step with this same sample.
            self.in_run = true;
            let n = self.newer;
            self.states[n] = controller.state_bits();
            self.outputs[n] = self.last_output;
            self.diagnostics[n] = controller.diagnostics();
            if self.states[n].is_none() {
                // No state bits: step every sample from here on.
                self.enabled = false;
                self.last_output = controller.step(sample);
                return self.last_output;
            }
        }
        let y = controller.step(sample);
        let d = controller.diagnostics();
        // A cycle found at this step shows in the outputs one or two steps later
        // (period 1: y(n+1) = y(n); period 2: y(n+2) = y(n)), so the state is read only
        // when the output repeats one of the last two: the converging steps before a
        // cycle skip the copy, and a cycle is still found at most three steps after it
        // begins (the states it compares must both have been read).
        let (newer, older) = (self.newer, self.newer ^ 1);
        let maybe = y.to_bits() == self.outputs[newer].to_bits() || y.to_bits() == self.outputs[older].to_bits();
        let bits = if maybe { controller.state_bits() } else { None };
        let cycle = if bits.is_some() && bits == self.states[newer] {
            Some(Cycle {
                period: 1,
                outputs: [y, y],
                diagnostics: [d, d],
                phase: 0,
                skips: 0,
            })
        } else if bits.is_some() && bits == self.states[older] {
            // S(n) = S(n−2): the next step returns y(n−1), then y(n), and so on.
            Some(Cycle {
                period: 2,
                outputs: [self.outputs[newer], y],
                diagnostics: [self.diagnostics[newer], d],
                phase: 0,
                skips: 0,
            })
        } else {
            None
        };
        // This step's entry replaces the oldest and becomes the newer.
        self.states[older] = bits;
        self.outputs[older] = y;
        self.diagnostics[older] = d;
        self.newer = older;
        self.cycle = cycle;
        self.last_output = y;
        y
    }

    /// When every further step with `sample` would be skipped: the cycle's outputs, its
    /// period and the index of the next output (for a loop that keeps them in registers
    /// and reports back with [`Repeats::skipped_steps`]).
    #[inline]
    pub(crate) fn cycle_for(&self, sample: &Sample) -> Option<([f64; 2], u8, usize)> {
        match (&self.cycle, &self.last_sample) {
            (Some(c), Some(l)) if self.enabled && same_sample(l, sample) => Some((c.outputs, c.period, c.phase)),
            _ => None,
        }
    }

    /// Records `n` steps skipped by such a loop: the same as `n` calls of
    /// [`Repeats::step`] with the cycle's sample.
    #[inline]
    pub(crate) fn skipped_steps(&mut self, n: u64) {
        if let Some(c) = &mut self.cycle {
            if c.period == 2 && n % 2 == 1 {
                c.phase ^= 1;
            }
            c.skips += n;
        }
    }

    /// Diagnostics of the last step (skipped or not).
    pub(crate) fn diagnostics<C: Controller>(&self, controller: &C) -> Diagnostics {
        match &self.cycle {
            // The step just skipped used the entry before `phase` (period 1: the only one).
            Some(c) if c.skips > 0 => c.diagnostics[(c.phase + usize::from(c.period) - 1) % 2],
            _ => controller.diagnostics(),
        }
    }

    /// Ends a run of repeated samples: the controller gets the state it would have had.
    #[inline(always)]
    pub(crate) fn leave<C: Controller>(&mut self, controller: &mut C) {
        if self.in_run {
            self.leave_run(controller);
        }
    }

    #[cold]
    #[inline(never)]
    fn leave_run<C: Controller>(&mut self, controller: &mut C) {
        if let (Some(c), Some(s)) = (&self.cycle, &self.last_sample) {
            if c.period == 2 && c.phase == 1 {
                controller.step(s);
            }
        }
        self.cycle = None;
        self.states = [None; 2];
        self.in_run = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller whose state cycles with a period set by the sample (1 to 4) beside a
    /// value that converges to the sample's position in its last bits; with `counter`
    /// only the cycle (so a state of one run of samples recurs in another).
    #[derive(Debug, Clone, Copy, Default)]
    struct Cycler {
        counter: bool,
        k: u64,
        acc: f64,
        diag: Diagnostics,
        /// Steps taken (written only: not part of the behaviour, so not of the bits).
        steps: u64,
    }

    impl Controller for Cycler {
        fn step(&mut self, s: &Sample) -> f64 {
            self.steps += 1;
            let period = 1 + (s.position_m * 10.0) as u64 % 4;
            self.k = (self.k + 1) % period;
            if !self.counter {
                self.acc = 0.5 * (self.acc + s.position_m);
            }
            let y = self.acc + self.k as f64;
            self.diag.force_n = y;
            self.diag.displayed_stiffness_n_per_m = self.k as f64;
            y
        }
        fn reset(&mut self) {
            *self = Self {
                counter: self.counter,
                steps: self.steps,
                ..Self::default()
            };
        }
        fn diagnostics(&self) -> Diagnostics {
            self.diag
        }
        fn name(&self) -> &'static str {
            "cycler"
        }
        fn state_bits(&self) -> Option<StateBits> {
            StateBits::new()
                .word(self.k)
                .float(self.acc)
                .diagnostics(&self.diag)
                .finish()
        }
    }

    /// Skipped or not, every output, diagnostic and the final state equal plain stepping,
    /// over runs of repeated samples of random lengths, periods 1–4 and missed steps.
    #[test]
    fn repeats_equal_stepping_every_sample() {
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move |n: u64| {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z % n
        };
        let mut skipped = 0;
        for case in 0..600 {
            let c = Cycler {
                counter: case % 2 == 1,
                ..Cycler::default()
            };
            let (mut fast, mut plain) = (c, c);
            let mut r = Repeats::new(true);
            for _run in 0..20 {
                let s = Sample::new(0.1 * next(8) as f64 + 0.05, 1.0);
                let longest = if next(2) == 0 { 4 } else { 120 };
                for _ in 0..next(longest) {
                    if next(10) == 0 {
                        continue; // a missed sample: neither steps
                    }
                    let a = r.step(&mut fast, &s);
                    let b = plain.step(&s);
                    assert_eq!(a.to_bits(), b.to_bits());
                    assert_eq!(r.diagnostics(&fast), plain.diagnostics());
                }
            }
            r.leave(&mut fast);
            assert_eq!(fast.state_bits(), plain.state_bits());
            skipped += plain.steps - fast.steps;
        }
        assert!(skipped > 10_000, "the test skipped only {skipped} steps");
    }
}
