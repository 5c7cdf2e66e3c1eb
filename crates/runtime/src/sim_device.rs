//! The `sim` device: the simulator's exact plant and operator (`haptic_iss_sim`),
//! advanced one sample per loop sample.
//!
//! Each `write` holds the loop's force over one nominal period `T` (zero-order hold)
//! and propagates the device and the operator exactly as `simulate` does: the plant
//! of eq 40 with the operator's impedance, stick–slip friction and the operator's
//! intent driven by the force indicator ([`Actuation::env_force_n`]). The plant sees
//! the nominal `T`, not the measured interval: the run is then reproducible, and with
//! no watchdog trip it is `simulate`'s run to the bit, its metrics included. The real
//! intervals are what the loop's statistics measure.

use crate::device::{Actuation, Device, DeviceError, Reading};
use haptic_iss_core::AnyEnvironment;
use haptic_iss_core::SamplingPeriod;
use haptic_iss_sim::metrics::{MetricsAccumulator, SampleRecord};
use haptic_iss_sim::operator::OperatorState;
use haptic_iss_sim::plant::{ExactPropagator, State};
use haptic_iss_sim::rng::Rng;
use haptic_iss_sim::run::{plant_of, Integrator};
use haptic_iss_sim::Setup;
use haptic_iss_sim::{Metrics, ValidScenario};

/// A scenario field the `sim` device cannot honour, with why.
#[derive(Debug, Clone, PartialEq)]
pub struct SimDeviceError(pub String);

impl core::fmt::Display for SimDeviceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SimDeviceError {}

/// A simulated device running a scenario (see the module docs).
#[derive(Debug, Clone)]
pub struct SimDevice {
    setup: Setup<AnyEnvironment>,
    propagator: ExactPropagator,
    operator_state: OperatorState,
    state: State,
    t_s: f64,
    period_s: f64,
    samples: u64,
    max_samples: u64,
    rng: Rng,
    metrics: MetricsAccumulator,
    diverged: bool,
    /// A read came since the last write: the next write is a loop sample's. A write
    /// without one is the loop's clean-stop zero, which ends the run rather than
    /// simulating a sample the loop never ran.
    read_since_write: bool,
}

impl SimDevice {
    /// The device of `scenario`, for `samples` loop samples at the scenario's period.
    ///
    /// The timing faults of a scenario (jitter, missed samples, compute delay) are the
    /// real loop's here, so a scenario that sets them is refused, as is the RK4
    /// integrator (the exact propagator is the one that is fast enough for every rate).
    pub fn new(scenario: &ValidScenario, samples: u64) -> Result<Self, SimDeviceError> {
        let cfg = &scenario.setup.loop_config;
        let refuse = |field: &str, value: String| {
            Err(SimDeviceError(format!(
                "scenario {}: loop.{field} = {value} is not supported by the sim device (expected the default; the \
                 real-time loop brings its own timing)",
                scenario.name
            )))
        };
        if cfg.jitter_fraction != 0.0 {
            return refuse("jitter_fraction", cfg.jitter_fraction.to_string());
        }
        if cfg.missed_sample_probability != 0.0 {
            return refuse("missed_sample_probability", cfg.missed_sample_probability.to_string());
        }
        if cfg.compute_delay_samples != 0 {
            return refuse("compute_delay_samples", cfg.compute_delay_samples.to_string());
        }
        if cfg.integrator != Integrator::Exact {
            return refuse("integrator", "\"rk4\"".into());
        }
        let setup = scenario.setup.clone();
        Ok(Self {
            propagator: ExactPropagator::new(plant_of(&setup), cfg.period_s),
            operator_state: setup.operator.initial_state(),
            state: setup.initial,
            t_s: 0.0,
            period_s: cfg.period_s,
            samples: 0,
            max_samples: samples,
            rng: Rng::new(cfg.seed),
            metrics: MetricsAccumulator::new(setup.verdict),
            diverged: false,
            read_since_write: false,
            setup,
        })
    }

    /// `scenario` at `rate_hz` (its device, operator and wall; the loop's period `1/rate_hz`
    /// for the plant and the controller design alike).
    pub fn retimed(scenario: &ValidScenario, rate_hz: f64) -> Result<ValidScenario, SimDeviceError> {
        let period = SamplingPeriod::from_rate_hz(rate_hz).map_err(|e| SimDeviceError(e.to_string()))?;
        let mut sc = scenario.clone();
        sc.period = period;
        sc.setup.loop_config.period_s = period.seconds();
        Ok(sc)
    }

    /// The scenario's own length in samples (`duration_s / T`).
    pub fn scenario_samples(scenario: &ValidScenario) -> u64 {
        scenario.setup.loop_config.samples()
    }

    /// The simulator's metrics of the samples run so far (force error against the
    /// environment at the true state, energy, verdict: `docs/SIMULATOR.md`).
    pub fn metrics(&self) -> Metrics {
        let mut acc = self.metrics.clone();
        if self.diverged {
            acc.mark_diverged();
        }
        acc.finish(self.propagator.events.zero_crossings)
    }

    /// The true state now.
    pub fn state(&self) -> State {
        self.state
    }

    /// Samples advanced.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

impl Device for SimDevice {
    fn name(&self) -> &'static str {
        "sim"
    }

    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError> {
        if period.seconds() == self.period_s {
            Ok(())
        } else {
            Err(DeviceError::Other(
                "the loop's period differs from the scenario's loop.period_s",
            ))
        }
    }

    /// The encoder: position noise, then quantisation (half away from zero), as the
    /// simulator's sensor.
    fn read(&mut self) -> Result<Reading, DeviceError> {
        self.read_since_write = true;
        if self.samples >= self.max_samples || self.diverged {
            return Err(DeviceError::Finished);
        }
        let cfg = &self.setup.loop_config;
        let mut x = self.state.position_m;
        if cfg.position_noise_m > 0.0 {
            x += cfg.position_noise_m * self.rng.normal();
        }
        let q = cfg.encoder_resolution_m;
        if q > 0.0 {
            x = q * (x * (1.0 / q)).round();
        }
        Ok(Reading {
            position_m: x,
            device_time_s: self.t_s,
        })
    }

    fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
        if self.samples >= self.max_samples || self.diverged {
            return Err(DeviceError::Finished);
        }
        if !core::mem::replace(&mut self.read_since_write, false) {
            return Ok(());
        }
        let h = self.period_s;
        let s = self.state;
        let op = self.setup.operator.input(
            &mut self.operator_state,
            self.t_s,
            h,
            a.env_force_n,
            s.position_m,
            s.velocity_m_per_s,
        );
        let next = self.propagator.step(s, op.forcing_against(a.force_n), h);
        let true_env = a.wall.force_n(s.position_m, s.velocity_m_per_s);
        if a.saturated {
            self.metrics.saturated += 1;
        }
        self.metrics.push(&SampleRecord {
            t_s: self.t_s,
            x_m: a.wall.penetration_m(s.position_m),
            v_m_per_s: s.velocity_m_per_s,
            env_force_n: true_env,
            applied_n: a.force_n,
            operator_n: op.device_force_n,
            h_s: h,
            next_x_m: a.wall.penetration_m(next.position_m),
        });
        self.state = next;
        self.t_s += h;
        self.samples += 1;
        if haptic_iss_sim::run::diverged(&next) {
            self.diverged = true;
        }
        Ok(())
    }

    fn close(&mut self) {}
}
