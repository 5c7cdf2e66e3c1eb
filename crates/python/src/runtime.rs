//! `haptic_iss.Loop`: the real-time loop of `haptic-iss-runtime` (docs/RUNTIME.md) as a
//! context manager. Entering starts the loop thread; `set_environment` and
//! `set_controller` hand a change to it without waiting (applied at its next sample
//! boundary); leaving stops it (zero force, device closed). `stats()` and `log()` are
//! the runtime's own counters and rows.

use crate::{spec_from, value_error};
use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, HuntCrossley, LinearWall, ParamError};
use haptic_iss_runtime::{
    LogConfig, LogRow, LoopHandle, Params, RunSummary, RuntimeConfig, SimDevice, UdpConfig, UdpDevice, Wall,
};
use haptic_iss_sim::ValidScenario;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

enum Running {
    Sim(LoopHandle<SimDevice>),
    Udp(LoopHandle<UdpDevice>),
}

/// Held once, until `start` moves it into the loop thread.
enum DeviceChoice {
    Sim(Box<SimDevice>),
    Udp(UdpDevice),
}

/// What a finished run left.
struct Done {
    summary: String,
    log: Vec<LogRow>,
}

/// The real-time loop on a device (`"sim"`: the scenario's simulated device; `"udp"`: a
/// bridge at `peer`).
#[pyclass(module = "haptic_iss._native")]
pub(crate) struct Loop {
    config: RuntimeConfig,
    spec: ControllerSpec,
    wall: Wall,
    device: Option<DeviceChoice>,
    params: Option<Params>,
    running: Option<Running>,
    done: Option<Done>,
    scenario: ValidScenario,
}

fn runtime_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A wall from keywords.
fn wall_from(kind: &str, stiffness: f64, damping: f64, exponent: f64, position_m: f64) -> PyResult<Wall> {
    // The core names the wall's fields (`hunt_crossley.stiffness`, …); say the keyword.
    let keyword_error = |e: ParamError| {
        let keyword = ["stiffness", "damping", "exponent", "position_m"]
            .into_iter()
            .find(|k| e.field.contains(k.trim_end_matches("_m")))
            .unwrap_or(e.field);
        PyValueError::new_err(format!(
            "{keyword} = {} is invalid, expected {}",
            haptic_iss_core::error::ShortFloat(e.value),
            e.expected
        ))
    };
    let env = match kind {
        "linear" => AnyEnvironment::Linear(LinearWall::new(stiffness, damping).map_err(keyword_error)?),
        "hunt-crossley" => {
            AnyEnvironment::HuntCrossley(HuntCrossley::new(stiffness, damping, exponent).map_err(keyword_error)?)
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "kind = '{other}' is invalid, expected 'linear' or 'hunt-crossley'"
            )))
        }
    };
    Wall::new(env, position_m).map_err(keyword_error)
}

impl Loop {
    /// The controller spec for `kind`: the scenario's design with no options, else the
    /// toolkit's defaults with `options`; the period is always the loop's, and a
    /// `period_s` option that differs from it is refused (it was silently replaced).
    fn spec(&self, kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<ControllerSpec> {
        if let Some(t) = options.map(|o| o.get_item("period_s")).transpose()?.flatten() {
            let t: f64 = t.extract()?;
            let loop_t = self.scenario.period.seconds();
            if t != loop_t {
                return Err(PyValueError::new_err(format!(
                    "period_s = {t} is invalid, expected the loop's period {loop_t} s (1/rate_hz): a controller runs at its loop's rate"
                )));
            }
        }
        let mut spec = match options {
            Some(o) if !o.is_empty() => spec_from(kind, Some(o))?,
            _ => {
                let k = crate::parse_kind(kind)?;
                self.scenario
                    .controller_spec(k)
                    .map_err(|e| PyValueError::new_err(e.0))?
            }
        };
        spec.period = self.scenario.period;
        Ok(spec)
    }

    fn live(&self) -> PyResult<&Params> {
        self.params
            .as_ref()
            .filter(|_| self.running.is_some())
            .ok_or_else(|| PyRuntimeError::new_err("the loop is not running (use it as `with Loop(...) as lp:`)"))
    }

    fn finish(&mut self, stop: bool) -> PyResult<()> {
        let Some(run) = self.running.take() else {
            return Ok(());
        };
        let (summary, log) = match run {
            Running::Sim(h) => {
                let f = if stop { h.stop() } else { h.wait() }.map_err(runtime_error)?;
                let m = f.device.metrics();
                (RunSummary::new(&f, Some(m)), f.log)
            }
            Running::Udp(h) => {
                let f = if stop { h.stop() } else { h.wait() }.map_err(runtime_error)?;
                (RunSummary::new(&f, None).with_udp(f.device.counters()), f.log)
            }
        };
        let summary = serde_json::to_string(&summary).map_err(runtime_error)?;
        self.done = Some(Done { summary, log });
        Ok(())
    }
}

fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Loop {
    #[new]
    #[pyo3(signature = (device = "sim", controller = "c2", rate_hz = None, scenario = "paper", duration_s = None,
        peer = None, force_limit_n = None, watchdog_periods = 3.0, realtime_priority = 0, stale_periods = None,
        timeout_s = None, log = true, spin_us = None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        device: &str,
        controller: &str,
        rate_hz: Option<f64>,
        scenario: &str,
        duration_s: Option<f64>,
        peer: Option<&str>,
        force_limit_n: Option<f64>,
        watchdog_periods: f64,
        realtime_priority: i32,
        stale_periods: Option<f64>,
        timeout_s: Option<f64>,
        log: bool,
        spin_us: Option<f64>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut sc = match std::path::Path::new(scenario).exists() {
            true => {
                let text = std::fs::read_to_string(scenario).map_err(runtime_error)?;
                ValidScenario::from_toml(&text, scenario).map_err(|e| PyValueError::new_err(e.0))?
            }
            false => ValidScenario::builtin(scenario).map_err(|e| PyValueError::new_err(e.0))?,
        };
        if let Some(r) = rate_hz {
            sc = SimDevice::retimed(&sc, r).map_err(runtime_error)?;
        }
        let rate = 1.0 / sc.period.seconds();
        let mut config = RuntimeConfig::new(rate);
        config.watchdog_periods = watchdog_periods;
        config.realtime_priority = (realtime_priority != 0).then_some(realtime_priority);
        config.spin_us = spin_us;
        config.velocity_filter_hz = sc.setup.loop_config.velocity_filter_hz;
        let limit = sc.setup.loop_config.force_limit_n;
        config.force_limit_n = force_limit_n.unwrap_or(if limit.is_finite() { limit } else { 20.0 });
        if let Some(d) = duration_s {
            config.set_duration_s(d).map_err(|e| PyValueError::new_err(e.0))?;
        }
        config.log = LogConfig {
            in_memory: log,
            ..LogConfig::default()
        };
        config.validate().map_err(runtime_error)?;
        for (name, given) in [
            ("peer", peer.is_some()),
            ("stale_periods", stale_periods.is_some()),
            ("timeout_s", timeout_s.is_some()),
        ] {
            if device != "udp" && given {
                return Err(PyValueError::new_err(format!(
                    "{name} is invalid with device = '{device}': only device = 'udp' reads it"
                )));
            }
        }
        let device = match device {
            "sim" => {
                let n = config.max_samples.unwrap_or_else(|| SimDevice::scenario_samples(&sc));
                config.max_samples = Some(n);
                DeviceChoice::Sim(Box::new(SimDevice::new(&sc, n).map_err(runtime_error)?))
            }
            "udp" => {
                let peer = peer.ok_or_else(|| PyValueError::new_err("device = 'udp' needs peer = 'host:port'"))?;
                let addr = haptic_iss_runtime::udp::resolve_peer(peer).map_err(|why| {
                    PyValueError::new_err(format!("peer = '{peer}' is invalid, expected 'host:port': {why}"))
                })?;
                let mut u = UdpConfig::new(addr);
                u.stale_periods = stale_periods.unwrap_or(u.stale_periods);
                u.timeout_s = timeout_s.unwrap_or(u.timeout_s);
                DeviceChoice::Udp(UdpDevice::new(u).map_err(PyValueError::new_err)?)
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "device = '{other}' is invalid, expected 'sim' or 'udp'"
                )))
            }
        };
        let wall = Wall::new(sc.setup.environment, 0.0).map_err(value_error)?;
        let mut lp = Self {
            config,
            spec: ControllerSpec::paper(ControllerKind::C2),
            wall,
            device: Some(device),
            params: None,
            running: None,
            done: None,
            scenario: sc,
        };
        lp.spec = lp.spec(controller, options)?;
        Ok(lp)
    }

    /// Starts the loop thread (once). Opening the device (a udp bridge's handshake, up
    /// to its `timeout_s`) runs with the GIL released, so other Python threads (a bridge
    /// in the same process, a GUI) keep running.
    fn start(&mut self, py: Python<'_>) -> PyResult<()> {
        let device = self
            .device
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the loop was started already"))?;
        let cfg = self.config.clone();
        let (spec, wall) = (&self.spec, self.wall);
        let (run, params, warning) = match device {
            DeviceChoice::Sim(d) => {
                let h = py
                    .allow_threads(|| LoopHandle::start(cfg, *d, spec, wall))
                    .map_err(runtime_error)?;
                let (p, w) = (h.params().clone(), h.scheduling().warning());
                (Running::Sim(h), p, w)
            }
            DeviceChoice::Udp(d) => {
                let h = py
                    .allow_threads(|| LoopHandle::start(cfg, d, spec, wall))
                    .map_err(runtime_error)?;
                let (p, w) = (h.params().clone(), h.scheduling().warning());
                (Running::Udp(h), p, w)
            }
        };
        if let Some(w) = warning {
            eprintln!("{w}");
        }
        self.running = Some(run);
        self.params = Some(params);
        Ok(())
    }

    /// Stops the loop after its current sample (zero force, device closed).
    fn stop(&mut self) -> PyResult<()> {
        self.finish(true)
    }

    /// Waits until the loop ends by itself (duration, device), releasing the GIL. A
    /// signal (Ctrl-C: KeyboardInterrupt) stops the loop (zero force, device closed) and
    /// is raised.
    fn wait(&mut self, py: Python<'_>) -> PyResult<()> {
        // Poll with the GIL released so that other Python threads (setters) run.
        while self.params.as_ref().is_some_and(|p| p.is_running()) {
            py.allow_threads(|| std::thread::sleep(std::time::Duration::from_millis(2)));
            // Without this, Ctrl-C waited for the run's end (never, for udp).
            if let Err(e) = py.check_signals() {
                self.finish(true)?;
                return Err(e);
            }
        }
        self.finish(false)
    }

    fn __enter__(mut slf: PyRefMut<'_, Self>) -> PyResult<PyRefMut<'_, Self>> {
        let py = slf.py();
        slf.start(py)?;
        Ok(slf)
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&mut self, _exc: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.finish(true)?;
        Ok(false)
    }

    /// Renders a new wall from the next sample on: `kind` 'linear' (stiffness N/m,
    /// damping N·s/m) or 'hunt-crossley' (k_e, b_e, exponent n), surface at `position_m`.
    #[pyo3(signature = (kind = "linear", stiffness = 1000.0, damping = 0.0, exponent = 1.5, position_m = 0.0))]
    fn set_environment(
        &self,
        kind: &str,
        stiffness: f64,
        damping: f64,
        exponent: f64,
        position_m: f64,
    ) -> PyResult<()> {
        let wall = wall_from(kind, stiffness, damping, exponent, position_m)?;
        self.live()?.set_wall(wall);
        Ok(())
    }

    /// Runs another controller (the same options as `Controller`; the period is the
    /// loop's) from the next sample on, starting from rest.
    #[pyo3(signature = (kind = "c2", **options))]
    fn set_controller(&self, kind: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let spec = self.spec(kind, options)?;
        self.live()?.set_controller(&spec).map_err(runtime_error)
    }

    /// Clears a latched fault at the next sample boundary.
    fn reset_fault(&self) -> PyResult<()> {
        self.live()?.reset_fault();
        Ok(())
    }

    /// True while the loop runs.
    #[getter]
    fn running(&self) -> bool {
        self.running.is_some() && self.params.as_ref().is_some_and(|p| p.is_running())
    }

    /// The loop's counters as a dict (while running, or the run's summary after it:
    /// with `stop_reason`, `scheduling` and, for the sim device, simulate's `metrics`).
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if let Some(d) = &self.done {
            return json_to_py(py, &d.summary);
        }
        let p = self
            .params
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the loop has not started"))?;
        json_to_py(py, &serde_json::to_string(&p.stats()).map_err(runtime_error)?)
    }

    /// The rows of the finished run as numpy arrays (the CSV log's columns).
    fn log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self
            .done
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the log is available once the loop has stopped"))?;
        let out = PyDict::new(py);
        let col = |f: fn(&LogRow) -> f64| d.log.iter().map(f).collect::<Vec<f64>>().into_pyarray(py);
        out.set_item("t_s", col(|r| r.t_s))?;
        out.set_item("measured_position_m", col(|r| r.measured_position_m))?;
        out.set_item("velocity_estimate_m_per_s", col(|r| r.velocity_estimate_m_per_s))?;
        out.set_item("env_force_n", col(|r| r.env_force_n))?;
        out.set_item("command_force_n", col(|r| r.command_force_n))?;
        out.set_item("applied_force_n", col(|r| r.applied_force_n))?;
        out.set_item("displayed_stiffness_n_per_m", col(|r| r.displayed_stiffness_n_per_m))?;
        out.set_item("rendered_stiffness_n_per_m", col(|r| r.rendered_stiffness_n_per_m))?;
        out.set_item("device_time_s", col(|r| r.device_time_s))?;
        out.set_item("interval_s", col(|r| r.interval_s))?;
        out.set_item(
            "sample",
            d.log.iter().map(|r| r.sample).collect::<Vec<u64>>().into_pyarray(py),
        )?;
        out.set_item(
            "step_ns",
            d.log.iter().map(|r| r.step_ns).collect::<Vec<u64>>().into_pyarray(py),
        )?;
        out.set_item(
            "fault",
            d.log.iter().map(|r| r.fault).collect::<Vec<bool>>().into_pyarray(py),
        )?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Loop(rate_hz={}, controller='{}', running={})",
            self.config.rate_hz,
            self.spec.kind.as_str(),
            self.running()
        )
    }
}
