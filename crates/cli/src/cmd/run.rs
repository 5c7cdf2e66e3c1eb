//! `haptic-iss run`: a controller in the real-time loop of `haptic-iss-runtime` on a
//! device (`sim`: the scenario's simulated device; `udp`: a bridge speaking the
//! protocol of docs/RUNTIME.md). Parsing and rendering only: the loop, its statistics
//! and the metrics are the runtime's.

use crate::args::parse_controller_kind;
use crate::cmd::simulate::load_scenario;
use crate::error::InputError;
use anyhow::{Context, Result};
use clap::ValueEnum;
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_runtime::{
    Device, LogConfig, LoopHandle, RunSummary, RuntimeConfig, SimDevice, StopReason, UdpConfig, UdpDevice, Wall,
};
use std::io::IsTerminal;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Which device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DeviceArg {
    /// The scenario's simulated device, advanced one period per sample
    Sim,
    /// A device bridge or external simulator over UDP (--peer)
    Udp,
    /// A device plugin: a shared library exporting `hiss_device_plugin` (--device-lib;
    /// examples/c/device_plugin.c)
    C,
}

/// Flags of `run`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Device
    #[arg(long, value_enum, default_value = "sim")]
    pub device: DeviceArg,
    /// Controller: passthrough, vc, c1, c2, … (every kind the core offers)
    #[arg(long, default_value = "c2", value_parser = parse_controller_kind)]
    pub controller: ControllerKind,
    /// Scenario (TOML file or built-in name): the wall, the controller's design device
    /// and, for --device sim, the simulated device and operator
    #[arg(long, default_value = "paper")]
    pub scenario: String,
    /// Loop rate, Hz (500–10000); default: the scenario's 1/loop.period_s
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Run time, s; default: the scenario's duration (sim), until the peer leaves (udp)
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Largest force written, N; default: the scenario's loop.force_limit_n, else 20
    #[arg(long)]
    pub force_limit_n: Option<f64>,
    /// A device call or controller step longer than this many periods trips the watchdog (a force held one period more, twice in a row, too)
    #[arg(long, default_value_t = 3.0)]
    pub watchdog_periods: f64,
    /// SCHED_FIFO priority to ask for (1–99; 0: stay in the normal class)
    #[arg(long, default_value_t = 80)]
    pub realtime_priority: i32,
    /// Spin on the clock for this long before each deadline, µs (below the period);
    /// default: the last 80 % of the period (cut short to sleep 10 % when the sample's work
    /// leaves it). Less saves CPU but lets an idle CPU fall asleep and wake late
    /// (docs/RUNTIME.md)
    #[arg(long)]
    pub spin_us: Option<f64>,
    /// Position of the wall's surface on the device axis, m
    #[arg(long, default_value_t = 0.0)]
    pub wall_position_m: f64,
    /// C: the device plugin, a shared library exporting hiss_device_plugin
    #[arg(long, value_name = "FILE")]
    pub device_lib: Option<PathBuf>,
    /// C: the string handed to the plugin's entry point
    #[arg(long, default_value = "")]
    pub device_args: String,
    /// UDP: the bridge's address (host:port; a host name is resolved)
    #[arg(long)]
    pub peer: Option<String>,
    /// UDP: local address to bind
    #[arg(long)]
    pub bind: Option<SocketAddr>,
    /// UDP: periods without a new position before the watchdog trips [default: 3]
    #[arg(long)]
    pub stale_periods: Option<f64>,
    /// UDP: silence after which the peer is gone and the loop stops, s [default: 0.5]
    #[arg(long)]
    pub timeout_s: Option<f64>,
    /// Write every sample to this CSV file (simulate's trace columns where they apply)
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Print the run record as JSON instead of text (the --log file is still written)
    #[arg(long)]
    pub json: bool,
}

fn input(e: impl std::fmt::Display) -> anyhow::Error {
    InputError::new(e.to_string()).into()
}

/// Runs `run`.
pub fn run(args: &Args) -> Result<()> {
    // Ctrl-C and SIGTERM stop the loop (zero force, device closed, log kept).
    haptic_iss_runtime::interrupt::stop_on_interrupt();
    // A device's own flags with another device would be ignored: refused instead.
    let device_name = match args.device {
        DeviceArg::Sim => "sim",
        DeviceArg::Udp => "udp",
        DeviceArg::C => "c",
    };
    for (given, flag, owner) in [
        (args.peer.is_some(), "--peer", DeviceArg::Udp),
        (args.bind.is_some(), "--bind", DeviceArg::Udp),
        (args.stale_periods.is_some(), "--stale-periods", DeviceArg::Udp),
        (args.timeout_s.is_some(), "--timeout-s", DeviceArg::Udp),
        (args.device_lib.is_some(), "--device-lib", DeviceArg::C),
        (!args.device_args.is_empty(), "--device-args", DeviceArg::C),
    ] {
        if given && args.device != owner {
            return Err(input(format!(
                "{flag} is invalid with --device {device_name}: only --device {} reads it",
                if owner == DeviceArg::Udp { "udp" } else { "c" }
            )));
        }
    }
    let kind = args.controller;
    let mut scenario = load_scenario(&args.scenario)?;
    if let Some(r) = args.rate_hz {
        use haptic_iss_runtime::{MAX_RATE_HZ, MIN_RATE_HZ};
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&r) {
            return Err(input(format!(
                "--rate-hz = {} is invalid, expected a rate from {MIN_RATE_HZ} to {MAX_RATE_HZ} Hz",
                haptic_iss_core::error::ShortFloat(r)
            )));
        }
        scenario = SimDevice::retimed(&scenario, r).map_err(|e| input(format!("--rate-hz: {e}")))?;
    }
    if let Some(log) = &args.log {
        // A bad flag, refused as one (exit 2) before the device is opened.
        haptic_iss_report::io::check_targets(&[log]).map_err(|e| input(format!("--log: {e:#}")))?;
        haptic_iss_report::io::check_not_input("--log", log, &[("--scenario", Some(Path::new(&args.scenario)))])
            .map_err(input)?;
    }
    let rate_hz = 1.0 / scenario.period.seconds();
    let mut cfg = RuntimeConfig::new(rate_hz);
    cfg.watchdog_periods = args.watchdog_periods;
    cfg.realtime_priority = (args.realtime_priority != 0).then_some(args.realtime_priority);
    cfg.spin_us = args.spin_us;
    cfg.velocity_filter_hz = scenario.setup.loop_config.velocity_filter_hz;
    let scenario_limit = scenario.setup.loop_config.force_limit_n;
    cfg.force_limit_n = args.force_limit_n.unwrap_or(if scenario_limit.is_finite() {
        scenario_limit
    } else {
        20.0
    });
    if let Some(d) = args.duration_s {
        cfg.set_duration_s(d)
            .map_err(|e| input(e.0.replacen("duration_s", "--duration-s", 1)))?;
    }
    if let Some(path) = &args.log {
        cfg.log = LogConfig {
            csv: Some(path.clone()),
            ..LogConfig::default()
        };
    }
    // Flag names for the library's field names.
    let flagged = |e: haptic_iss_runtime::RuntimeError| {
        input(
            e.0.replace("invalid rate_hz", "invalid --rate-hz")
                .replace("invalid force_limit_n", "invalid --force-limit-n")
                .replace("invalid watchdog_periods", "invalid --watchdog-periods")
                .replace("invalid realtime_priority", "invalid --realtime-priority")
                .replace("invalid spin_us", "invalid --spin-us"),
        )
    };
    cfg.validate().map_err(flagged)?;
    let spec = scenario.controller_spec(kind).map_err(|e| input(e.0))?;
    let wall = Wall::new(scenario.setup.environment, args.wall_position_m)
        .map_err(|e| input(format!("--wall-position-m: {e}")))?;
    match args.device {
        DeviceArg::Sim => {
            let samples = cfg
                .max_samples
                .unwrap_or_else(|| SimDevice::scenario_samples(&scenario));
            cfg.max_samples = Some(samples);
            let device = SimDevice::new(&scenario, samples).map_err(input)?;
            let done = drive(args, cfg, device, &spec, wall)?;
            let metrics = done.device.metrics();
            render(args, &RunSummary::new(&done, Some(metrics)))
        }
        DeviceArg::Udp => {
            let Some(peer_text) = &args.peer else {
                return Err(input("--device udp needs --peer HOST:PORT (the bridge's address)"));
            };
            let peer = haptic_iss_runtime::udp::resolve_peer(peer_text).map_err(|why| {
                input(format!(
                    "--peer = {peer_text} is invalid, expected HOST:PORT (e.g. 127.0.0.1:5555): {why}"
                ))
            })?;
            let mut udp = UdpConfig::new(peer);
            if let Some(b) = args.bind {
                udp.bind = b;
            }
            if let Some(s) = args.stale_periods {
                udp.stale_periods = s;
            }
            if let Some(t) = args.timeout_s {
                udp.timeout_s = t;
            }
            let timeout_s = udp.timeout_s;
            // The runtime names its settings by field; here they are flags.
            let device = UdpDevice::new(udp).map_err(|e| {
                input(
                    e.replace("invalid stale_periods", "invalid --stale-periods")
                        .replace("invalid timeout_s", "invalid --timeout-s"),
                )
            })?;
            // The runtime's message names its field; say which bridge did not answer.
            let named = format!("{peer_text} ({peer}) within --timeout-s = {timeout_s} s; is the bridge running?");
            let done = drive(args, cfg, device, &spec, wall)
                .map_err(|e| anyhow::anyhow!("{}", format!("{e:#}").replace("within timeout_s", &named)))?;
            render(args, &RunSummary::new(&done, None).with_udp(done.device.counters()))
        }
        DeviceArg::C => {
            let Some(lib) = &args.device_lib else {
                return Err(input(
                    "--device c needs --device-lib FILE (a plugin exporting hiss_device_plugin)",
                ));
            };
            // SAFETY: the user names the plugin to run; it is built against haptic_iss.h.
            let device = unsafe { haptic_iss_ffi::load_device_plugin(lib, &args.device_args) }
                .map_err(|e| input(format!("--device-lib: {e}")))?;
            let done = drive(args, cfg, device, &spec, wall)?;
            render(args, &RunSummary::new(&done, None))
        }
    }
}

/// Starts the loop, shows a progress line on a terminal, and waits for the end.
fn drive<D: Device + 'static>(
    args: &Args,
    cfg: RuntimeConfig,
    device: D,
    spec: &haptic_iss_core::controllers::ControllerSpec,
    wall: Wall,
) -> Result<haptic_iss_runtime::Finished<D>> {
    let total = cfg.max_samples;
    let handle = LoopHandle::start(cfg, device, spec, wall).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(w) = handle.scheduling().warning() {
        eprintln!("{w}");
    }
    let tty = std::io::stderr().is_terminal() && !args.json;
    let mut polls = 0u64;
    while handle.is_running() {
        if haptic_iss_runtime::interrupt::interrupted() {
            handle.params().request_stop(); // before the sleep: a Ctrl-C during `open` stops at once
        }
        std::thread::sleep(Duration::from_millis(20));
        polls += 1;
        if tty && polls % 10 == 0 {
            let s = handle.stats();
            let of = total.map_or(String::new(), |t| format!("/{t}"));
            eprint!(
                "\r{}{of} samples, {:.1} Hz, jitter p99 {:.1} µs, {} misses, {} trips   ",
                s.samples, s.achieved_rate_hz, s.jitter_us.p99, s.deadline_misses, s.watchdog_trips
            );
        }
    }
    if tty {
        eprintln!();
    }
    if haptic_iss_runtime::interrupt::interrupted() {
        eprintln!("interrupted: the loop stopped (zero force written, device closed)");
    }
    handle.wait().map_err(|e| anyhow::anyhow!("{e}")).context("the loop")
}

fn render(args: &Args, s: &RunSummary) -> Result<()> {
    // The record is shown either way; a log that was not written then fails the command.
    let log_written = || match &s.log_error {
        Some(e) => Err(anyhow::anyhow!("--log was not written (the record is shown): {e}")),
        None => Ok(()),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(s)?);
        return log_written();
    }
    let st = &s.stats;
    println!(
        "{} / {}: {} samples at {:.2} Hz (nominal {} Hz), jitter p50 {} µs, p99 {} µs, max {:.1} µs; {} deadline \
         misses ({} deadlines skipped, {} short sleeps); {} watchdog trips; max step {} ns; stopped: {:?}",
        s.device,
        s.controller,
        st.samples,
        st.achieved_rate_hz,
        st.rate_hz,
        st.jitter_us.p50,
        st.jitter_us.p99,
        st.jitter_us.max,
        st.deadline_misses,
        st.skipped_deadlines,
        st.short_sleeps,
        st.watchdog_trips,
        st.max_step_ns,
        s.stop_reason,
    );
    match &s.scheduling {
        haptic_iss_runtime::Scheduling::Fifo { priority } => println!("scheduling: SCHED_FIFO, priority {priority}"),
        haptic_iss_runtime::Scheduling::Normal { reason } => println!("scheduling: normal class ({reason})"),
    }
    if let Some(f) = st.fault {
        println!("fault latched: {} at sample {}", f.kind.as_str(), f.sample);
    }
    if let Some(u) = &s.udp {
        let (p, o, m, r) = (u.positions, u.out_of_order, u.malformed, u.reused);
        println!("udp: {p} positions taken, {o} out of order and {m} malformed dropped, {r} samples reused one");
    }
    if let Some(m) = &s.metrics {
        println!(
            "metrics: RMSE {:.3} N, max error {:.3} N, stored energy {:.3e} J, max penetration {:.2} mm, {}",
            m.force_rmse_n,
            m.force_max_error_n,
            m.stored_energy_j,
            m.max_penetration_m * 1e3,
            m.verdict.as_str()
        );
    }
    if s.stop_reason == StopReason::PeerGone {
        println!("the peer went away; the loop stopped");
    }
    log_written()?;
    if let Some(p) = &args.log {
        println!("wrote {}", p.display());
    }
    Ok(())
}
