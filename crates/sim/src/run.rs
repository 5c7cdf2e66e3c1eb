//! The sampled-data loop: sampler (period `T`, optional jitter) → encoder
//! (noise, quantisation) → velocity estimate (backward difference of the quantised
//! position, optional first-order low-pass) → environment → controller → delay /
//! missed samples → amplifier saturation → zero-order hold → plant.
//!
//! Every fault of issue 8 is a field of [`LoopConfig`]; all randomness comes from
//! one seeded generator, so a run is deterministic for a given seed.

use crate::metrics::{in_box, Metrics, MetricsAccumulator, SampleRecord, VerdictConfig};
use crate::operator::Operator;
use crate::plant::{ExactPropagator, NonlinearForcing, Plant, Rk4, State};
use crate::rng::Rng;
use haptic_iss_core::controllers::{AnyController, WithController};
use haptic_iss_core::{Controller, DeviceParams, Environment, Sample, SamplingPeriod};
use serde::Serialize;

/// Which propagator advances the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Closed form with friction events (linear operator models only).
    Exact,
    /// Fixed-step RK4 with the given sub-steps per sample.
    Rk4 {
        /// Sub-steps per sample.
        substeps: u32,
    },
}

/// Largest compute delay, samples.
pub const MAX_DELAY_SAMPLES: usize = 16;

/// Most RK4 sub-steps per sample: 16 times the default of 64 (the exact propagator's
/// reference agrees with 64 to the last digits a run reports); 10⁹ made a 19 s run
/// take hours.
pub const MAX_RK4_SUBSTEPS: u32 = 1024;

/// Most samples one run may have (`duration_s / period_s`): 5.6 h at 2 ms. A trace of
/// that many rows is about 1 GB; a longer request is refused rather than left to
/// exhaust memory or run for days.
pub const MAX_RUN_SAMPLES: u64 = 10_000_000;

/// Largest position noise σ of a loop, m: the simulator stops a run at 1 m from the
/// wall, so a larger σ measures nothing.
pub const MAX_POSITION_NOISE_M: f64 = 1.0;

/// Largest encoder resolution of a loop, m: within the 1 m the simulator keeps, a
/// coarser quantum reads every position as 0.
pub const MAX_ENCODER_RESOLUTION_M: f64 = 1.0;

/// Loop timing, sensing and actuation, including the fault-injection knobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopConfig {
    /// Nominal sampling period `T`, s.
    pub period_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Sample-instant jitter: each interval is `T(1 + j·u)`, `u` uniform in [−1, 1].
    pub jitter_fraction: f64,
    /// Probability that a sample's force update is lost (the device holds the last force).
    pub missed_sample_probability: f64,
    /// Samples between measuring and applying the force (0 = applied at once).
    pub compute_delay_samples: usize,
    /// Standard deviation of Gaussian position noise before quantisation, m.
    pub position_noise_m: f64,
    /// Encoder resolution, m (0 = no quantisation).
    pub encoder_resolution_m: f64,
    /// Cut-off of the first-order velocity low-pass, Hz (`None` = raw backward difference).
    pub velocity_filter_hz: Option<f64>,
    /// Amplifier saturation, N (`+∞` = none).
    pub force_limit_n: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// Propagator.
    pub integrator: Integrator,
}

impl LoopConfig {
    /// An ideal loop: no jitter, faults, noise, quantisation or saturation; exact propagation.
    pub fn ideal(period: SamplingPeriod, duration_s: f64) -> Self {
        Self {
            period_s: period.seconds(),
            duration_s,
            jitter_fraction: 0.0,
            missed_sample_probability: 0.0,
            compute_delay_samples: 0,
            position_noise_m: 0.0,
            encoder_resolution_m: 0.0,
            velocity_filter_hz: None,
            force_limit_n: f64::INFINITY,
            seed: 1,
            integrator: Integrator::Exact,
        }
    }

    /// Number of samples in the run.
    pub fn samples(&self) -> u64 {
        (self.duration_s / self.period_s).round().max(0.0) as u64
    }

    /// `Err(expected)` when the run would have more than [`MAX_RUN_SAMPLES`] samples:
    /// the longest duration at this period, for a message naming `duration_s`.
    pub fn check_length(&self) -> Result<(), String> {
        if self.samples() <= MAX_RUN_SAMPLES {
            Ok(())
        } else {
            // Rounded to the microsecond (10⁷·T in floating point is not a round number).
            let longest_s = libm::round(MAX_RUN_SAMPLES as f64 * self.period_s * 1e6) / 1e6;
            Err(format!(
                "at most {longest_s} s at T = {} s ({MAX_RUN_SAMPLES} samples a run)",
                self.period_s
            ))
        }
    }
}

/// The physical set-up of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup<E> {
    /// The true device (the controller may be designed for another one).
    pub device: DeviceParams,
    /// Override of the device damping (e.g. 0 for the energy test), N·s/m.
    pub device_damping_override_ns_per_m: Option<f64>,
    /// The operator.
    pub operator: Operator,
    /// The virtual environment.
    pub environment: E,
    /// Initial device state.
    pub initial: State,
    /// Loop.
    pub loop_config: LoopConfig,
    /// Stability-window thresholds.
    pub verdict: VerdictConfig,
}

/// One recorded sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceRow {
    /// Sample instant, s.
    pub t_s: f64,
    /// True penetration, m.
    pub position_m: f64,
    /// True velocity, m/s.
    pub velocity_m_per_s: f64,
    /// Measured (noisy, quantised) penetration, m.
    pub measured_position_m: f64,
    /// Velocity estimate, m/s.
    pub velocity_estimate_m_per_s: f64,
    /// Environment force from the measurement (what the controller and indicator see), N.
    pub env_force_n: f64,
    /// Environment force at the true state, N.
    pub true_env_force_n: f64,
    /// Controller output this sample, N (held previous on a missed sample).
    pub command_force_n: f64,
    /// Force held over this interval, N.
    pub applied_force_n: f64,
    /// Displayed stiffness `k_dis(n)`, N/m.
    pub displayed_stiffness_n_per_m: f64,
    /// Rendered stiffness `k_c(n)`, N/m.
    pub rendered_stiffness_n_per_m: f64,
    /// Force of the operator on the device, N.
    pub operator_force_n: f64,
    /// Intent position (hand), m.
    pub intent_m: f64,
}

/// CSV header matching [`TraceRow::values`].
pub const TRACE_HEADER: [&str; 13] = [
    "t_s",
    "position_m",
    "velocity_m_per_s",
    "measured_position_m",
    "velocity_estimate_m_per_s",
    "env_force_n",
    "true_env_force_n",
    "command_force_n",
    "applied_force_n",
    "displayed_stiffness_n_per_m",
    "rendered_stiffness_n_per_m",
    "operator_force_n",
    "intent_m",
];

impl TraceRow {
    /// The fields in [`TRACE_HEADER`] order.
    pub fn values(&self) -> Vec<f64> {
        vec![
            self.t_s,
            self.position_m,
            self.velocity_m_per_s,
            self.measured_position_m,
            self.velocity_estimate_m_per_s,
            self.env_force_n,
            self.true_env_force_n,
            self.command_force_n,
            self.applied_force_n,
            self.displayed_stiffness_n_per_m,
            self.rendered_stiffness_n_per_m,
            self.operator_force_n,
            self.intent_m,
        ]
    }
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Metrics.
    pub metrics: Metrics,
    /// Trace (empty unless recording was asked for).
    pub trace: Vec<TraceRow>,
    /// Final true state.
    pub final_state: State,
}

/// The plant a set-up moves: device plus the operator's impedance.
pub fn plant_of<E>(setup: &Setup<E>) -> Plant {
    let (m_h, b_h, k_h) = setup.operator.impedance();
    let b_d = setup
        .device_damping_override_ns_per_m
        .unwrap_or(setup.device.damping_ns_per_m());
    Plant {
        mass_kg: setup.device.mass_kg() + m_h,
        damping_ns_per_m: b_d + b_h,
        spring_n_per_m: k_h,
        coulomb_n: setup.device.coulomb_n(),
    }
}

/// The gain `α = 1 − e^{−2π f_c T}` of the first-order velocity low-pass
/// `v̂(n) = v̂(n−1) + α (v(n) − v̂(n−1))` at cut-off `f_c` (Hz) and period `T` (s): the
/// simulator's and the real-time loop's, one formula.
pub fn velocity_filter_gain(cutoff_hz: f64, period_s: f64) -> f64 {
    1.0 - libm::exp(-2.0 * core::f64::consts::PI * cutoff_hz * period_s)
}

/// The last value of a pure function of two floats, reused when both arguments repeat
/// to the bit: while friction holds the device still (most samples of a contact), the
/// encoder and the environment see the same numbers sample after sample.
#[derive(Debug, Clone, Copy)]
struct Memo2 {
    a: u64,
    b: u64,
    filled: bool,
    value: f64,
}

impl Memo2 {
    const EMPTY: Self = Self {
        a: 0,
        b: 0,
        filled: false,
        value: 0.0,
    };

    #[inline(always)]
    fn get(&mut self, a: f64, b: f64, f: impl FnOnce(f64, f64) -> f64) -> f64 {
        let (ka, kb) = (a.to_bits(), b.to_bits());
        if !(self.filled && ka == self.a && kb == self.b) {
            self.value = f(a, b);
            (self.a, self.b, self.filled) = (ka, kb, true);
        }
        self.value
    }
}

/// The loop's stop: a non-finite state, or the device more than a metre from the wall
/// (outside [`in_box`], the test the metrics apply to a sample).
#[inline(always)]
pub fn diverged(s: &State) -> bool {
    !in_box(s.position_m, s.velocity_m_per_s)
}

/// The amplifier: `f` clamped to `±limit_n` (`limit_n > 0`, validated), counting the
/// samples it did not pass unchanged. A NaN (from a controller that breaks the safe-output
/// rule) passes, as with `f64::clamp`, and counts, as it always has.
#[inline(always)]
fn saturate(f: f64, limit_n: f64, count: &mut u64) -> f64 {
    if f > limit_n {
        *count += 1;
        limit_n
    } else if f < -limit_n {
        *count += 1;
        -limit_n
    } else {
        if f.is_nan() {
            *count += 1;
        }
        f
    }
}

enum Propagator {
    Exact(ExactPropagator),
    Rk4(Rk4),
}

/// Runs the loop with `controller` (reset first). With `record`, every sample is
/// kept in [`Outcome::trace`].
///
/// A run without fault knobs, trace or RK4 takes a loop compiled without them, and a run
/// with them reuses the encoder's and the environment's last value when their inputs
/// repeat to the bit; both change nothing: the outcome, and the controller's state at
/// the end, are the same to the bit as [`simulate_reference`]'s.
pub fn simulate<C: Controller, E: Environment>(setup: &Setup<E>, controller: &mut C, record: bool) -> Outcome {
    let cfg = &setup.loop_config;
    let lean = cfg.position_noise_m == 0.0
        && cfg.jitter_fraction == 0.0
        && cfg.missed_sample_probability == 0.0
        && cfg.compute_delay_samples == 0
        && !record
        && cfg.integrator == Integrator::Exact;
    if lean {
        run_loop::<C, E, true>(setup, controller, record, true)
    } else {
        run_loop::<C, E, false>(setup, controller, record, true)
    }
}

/// [`simulate`] with the concrete controller inside `controller`: the loop is compiled
/// for it (its step inlined) rather than for the enum's choice at every sample. The
/// same outcome to the bit.
pub fn simulate_any<E: Environment>(setup: &Setup<E>, controller: &mut AnyController, record: bool) -> Outcome {
    struct Run<'a, E> {
        setup: &'a Setup<E>,
        record: bool,
    }
    impl<E: Environment> WithController for Run<'_, E> {
        type Output = Outcome;
        fn run<C: Controller>(self, controller: &mut C) -> Outcome {
            simulate(self.setup, controller, self.record)
        }
    }
    controller.with_concrete(Run { setup, record })
}

/// [`simulate`] through the general loop, every knob read at run time and every
/// encoder and environment evaluation made, compiled for the target's baseline
/// instructions (no run-time choice of AVX2): the reference `simulate` is tested against.
pub fn simulate_reference<C: Controller, E: Environment>(
    setup: &Setup<E>,
    controller: &mut C,
    record: bool,
) -> Outcome {
    run_loop_body::<C, E, false>(setup, controller, record, false)
}

/// The loop; with `LEAN` the fault knobs, the trace and RK4 are off (see [`simulate`]),
/// with `reuse` the encoder's and environment's values are reused when their inputs repeat.
///
/// On an x86-64 CPU with AVX2 and FMA the loop is compiled for them (detected at run
/// time, so the binary still runs on one without): the VEX forms take three operands and
/// save the register copies of SSE2, and the encoder's `f64::round` is an instruction
/// sequence rather than the library call it is without SSE4.1 (docs/PERFORMANCE.md). The results are the same to
/// the bit: the compiler keeps every floating-point operation's IEEE rounding whatever
/// the target features and fuses none without being asked (`mul_add` is one correctly
/// rounded operation in either build). [`simulate_reference`] runs the baseline build
/// and the tests compare the two.
fn run_loop<C: Controller, E: Environment, const LEAN: bool>(
    setup: &Setup<E>,
    controller: &mut C,
    record: bool,
    reuse: bool,
) -> Outcome {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: this CPU has the features `run_loop_avx2` is compiled for.
            return unsafe { run_loop_avx2::<C, E, LEAN>(setup, controller, record, reuse) };
        }
    }
    run_loop_body::<C, E, LEAN>(setup, controller, record, reuse)
}

/// [`run_loop_body`] compiled for AVX2 and FMA.
///
/// # Safety
///
/// The CPU must have AVX2 and FMA (`is_x86_feature_detected!` for both). An `unsafe fn`
/// because a safe one with `#[target_feature]` needs Rust 1.86, above the workspace's 1.85.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_loop_avx2<C: Controller, E: Environment, const LEAN: bool>(
    setup: &Setup<E>,
    controller: &mut C,
    record: bool,
    reuse: bool,
) -> Outcome {
    run_loop_body::<C, E, LEAN>(setup, controller, record, reuse)
}

/// The loop itself, inlined into each caller so that each compiles it for its own
/// instruction set.
#[inline(always)]
fn run_loop_body<C: Controller, E: Environment, const LEAN: bool>(
    setup: &Setup<E>,
    controller: &mut C,
    record: bool,
    reuse: bool,
) -> Outcome {
    let cfg = &setup.loop_config;
    let t_nom = cfg.period_s;
    let plant = plant_of(setup);
    let cubic = match &setup.operator {
        Operator::Hand(h) => h.cubic_n_per_m3,
        Operator::Force(_) => 0.0,
    };
    let mut prop = match cfg.integrator {
        Integrator::Exact => Propagator::Exact(ExactPropagator::new(plant, t_nom)),
        Integrator::Rk4 { substeps } => Propagator::Rk4(Rk4::new(plant, substeps)),
    };
    // The device rests (and the encoder and environment see repeated inputs) only
    // where friction holds it: without friction the look-ups would never hit.
    let reuse = reuse && plant.coulomb_n > 0.0;
    controller.reset();
    let mut rng = Rng::new(cfg.seed);
    let mut acc = MetricsAccumulator::new(setup.verdict);
    let n_samples = cfg.samples();
    let mut trace = if record {
        Vec::with_capacity(usize::try_from(n_samples).unwrap_or(0))
    } else {
        Vec::new()
    };
    let alpha = cfg.velocity_filter_hz.map(|fc| velocity_filter_gain(fc, t_nom));
    let delay = cfg.compute_delay_samples.min(MAX_DELAY_SAMPLES);
    let mut queue = [None::<f64>; MAX_DELAY_SAMPLES + 1];
    let mut q_head = 0usize;
    let mut s = setup.initial;
    let mut op_state = setup.operator.initial_state();
    let mut t = 0.0;
    let mut prev_meas: Option<f64> = None;
    let mut v_filt = 0.0;
    let mut applied = 0.0;
    let mut command = 0.0;
    let q = cfg.encoder_resolution_m;
    let inv_q = if q > 0.0 { 1.0 / q } else { 0.0 };
    let inv_t = 1.0 / t_nom;
    let (mut encoder, mut env_measured, mut env_true) = (Memo2::EMPTY, Memo2::EMPTY, Memo2::EMPTY);
    let quantise = |x: f64, _: f64| if q > 0.0 { q * (x * inv_q).round() } else { x };
    let mut done = 0u64;
    while done < n_samples {
        done += 1;
        // Sensor.
        let x_meas = if !LEAN && cfg.position_noise_m > 0.0 {
            quantise(s.position_m + cfg.position_noise_m * rng.normal(), 0.0)
        } else if reuse {
            encoder.get(s.position_m, 0.0, quantise)
        } else {
            quantise(s.position_m, 0.0)
        };
        let v_raw = prev_meas.map_or(0.0, |p| (x_meas - p) * inv_t);
        prev_meas = Some(x_meas);
        let v_est = match alpha {
            Some(a) => {
                v_filt += a * (v_raw - v_filt);
                v_filt
            }
            None => v_raw,
        };
        let f_e = if reuse {
            env_measured.get(x_meas, v_est, |x, v| setup.environment.force_n(x, v))
        } else {
            setup.environment.force_n(x_meas, v_est)
        };
        // Controller (skipped on a missed sample: the device keeps the last force).
        let missed = !LEAN && cfg.missed_sample_probability > 0.0 && rng.uniform() < cfg.missed_sample_probability;
        let new_cmd = if missed {
            acc.missed += 1;
            None
        } else {
            command = controller.step(&Sample::new(x_meas, f_e).with_velocity(v_est));
            Some(command)
        };
        let out = if LEAN || delay == 0 {
            new_cmd
        } else {
            let slot = queue.get_mut(q_head).and_then(|v| core::mem::replace(v, new_cmd));
            q_head = (q_head + 1) % delay;
            slot
        };
        if let Some(f) = out {
            applied = saturate(f, cfg.force_limit_n, &mut acc.saturated);
        }
        // Interval.
        let h = if !LEAN && cfg.jitter_fraction > 0.0 {
            t_nom * (1.0 + cfg.jitter_fraction * (2.0 * rng.uniform() - 1.0))
        } else {
            t_nom
        };
        let op = setup
            .operator
            .input(&mut op_state, t, h, f_e, s.position_m, s.velocity_m_per_s);
        let forcing = op.forcing_against(applied);
        let next = match &mut prop {
            Propagator::Exact(p) => p.step(s, forcing, h),
            Propagator::Rk4(r) => r.step(
                s,
                &NonlinearForcing {
                    affine: forcing,
                    cubic_n_per_m3: cubic,
                    intent_m: op.intent_m,
                    intent_rate_m_per_s: op.intent_rate_m_per_s,
                },
                h,
            ),
        };
        let true_env = if reuse {
            env_true.get(s.position_m, s.velocity_m_per_s, |x, v| setup.environment.force_n(x, v))
        } else {
            setup.environment.force_n(s.position_m, s.velocity_m_per_s)
        };
        let op_force = op.device_force_n;
        let sample = SampleRecord {
            t_s: t,
            x_m: s.position_m,
            v_m_per_s: s.velocity_m_per_s,
            env_force_n: true_env,
            applied_n: applied,
            operator_n: op_force,
            h_s: h,
            next_x_m: next.position_m,
        };
        // `push` tests the state it is given; after the first sample the loop has tested
        // `s` (it stops below on a diverged state), and `next` passes when `stop` is false.
        let stop = diverged(&next);
        if stop || done == 1 {
            acc.push(&sample);
        } else {
            acc.push_finite(&sample);
        }
        if !LEAN && record {
            let d = controller.diagnostics();
            trace.push(TraceRow {
                t_s: t,
                position_m: s.position_m,
                velocity_m_per_s: s.velocity_m_per_s,
                measured_position_m: x_meas,
                velocity_estimate_m_per_s: v_est,
                env_force_n: f_e,
                true_env_force_n: true_env,
                command_force_n: command,
                applied_force_n: applied,
                displayed_stiffness_n_per_m: d.displayed_stiffness_n_per_m,
                rendered_stiffness_n_per_m: d.rendered_stiffness_n_per_m,
                operator_force_n: op_force,
                intent_m: op.intent_m,
            });
        }
        s = next;
        t += h;
        if stop {
            acc.mark_diverged();
            break;
        }
    }
    let crossings = match &prop {
        Propagator::Exact(p) => p.events.zero_crossings,
        Propagator::Rk4(_) => 0,
    };
    Outcome {
        metrics: acc.finish(crossings),
        trace,
        final_state: s,
    }
}
