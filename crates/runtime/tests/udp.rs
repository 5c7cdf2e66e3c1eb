//! The `udp` device on loopback: against `haptic-iss-udp-peer` (a second process
//! serving the paper scenario's device) with C2, and against a peer thread that falls
//! silent. Every wait is bounded (socket time-outs; the peer's own sample count).
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_core::controllers::{ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, LinearWall, SamplingPeriod};
use haptic_iss_runtime::udp::{Message, MAX_DATAGRAM};
use haptic_iss_runtime::{FaultKind, LogConfig, LoopHandle, RuntimeConfig, StopReason, UdpConfig, UdpDevice, Wall};
use haptic_iss_sim::ValidScenario;
use std::io::{BufRead, BufReader};
use std::net::{SocketAddr, UdpSocket};
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn a_peer_process_serves_the_paper_device_to_c2_and_the_loop_stops_when_it_leaves() {
    // 1.4 s of the paper scenario at its 2 ms: the hand reaches the wall after about 1 s.
    let samples = 700;
    let mut peer = Command::new(env!("CARGO_BIN_EXE_haptic-iss-udp-peer"))
        .args([
            "--scenario",
            "paper",
            "--samples",
            &samples.to_string(),
            "--timeout-s",
            "5",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(peer.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let addr: SocketAddr = line.trim().strip_prefix("listening on ").unwrap().parse().unwrap();

    let sc = ValidScenario::builtin("paper").unwrap();
    let spec = sc.controller_spec(ControllerKind::C2).unwrap();
    let mut udp = UdpConfig::new(addr);
    udp.bind = "127.0.0.1:0".parse().unwrap();
    // Generous bounds: a loaded machine may delay the peer by many periods.
    udp.stale_periods = 250.0;
    udp.timeout_s = 5.0;
    let device = UdpDevice::new(udp).unwrap();
    let mut cfg = RuntimeConfig::new(500.0);
    cfg.realtime_priority = None;
    cfg.watchdog_periods = 250.0;
    cfg.force_limit_n = 12.0;
    cfg.max_samples = Some(20 * samples);
    cfg.log = LogConfig {
        in_memory: true,
        ..LogConfig::default()
    };
    let wall = Wall::new(sc.setup.environment, 0.0).unwrap();
    let done = LoopHandle::start(cfg, device, &spec, wall).unwrap().wait().unwrap();

    let mut summary = String::new();
    out.read_line(&mut summary).unwrap();
    assert!(peer.wait().unwrap().success());
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();

    assert_eq!(done.stop_reason, StopReason::PeerGone);
    assert_eq!(done.controller, "c2");
    assert_eq!(done.stats.watchdog_trips, 0);
    assert_eq!(summary["samples"], samples);
    assert_eq!(summary["runtime_left"], false);
    let counters = done.device.counters();
    assert_eq!(counters.malformed, 0);
    // Every position the peer sent was taken once: the first, then one after each force
    // but the last (which ended its run).
    assert_eq!(counters.positions, samples);
    // The run's record carries them (`run --json`'s `udp`, Python's `stats()`).
    let record =
        serde_json::to_value(haptic_iss_runtime::summary::RunSummary::new(&done, None).with_udp(counters)).unwrap();
    assert_eq!(record["udp"]["positions"], samples);
    assert_eq!(record["udp"]["malformed"], 0);
    // C2 rendered the contact: the peer measured a press of several newtons.
    let peak = done.log.iter().map(|r| r.applied_force_n).fold(0.0, f64::max);
    assert!(peak > 1.0 && peak <= 12.0, "peak force {peak}");
    assert!(summary["metrics"]["contact_samples"].as_u64().unwrap() > 100);
    // The forces C2 wrote are what the device's positions call for: each row's
    // environment force is the Hunt–Crossley wall at its measured penetration.
    for r in &done.log {
        let x = r.measured_position_m;
        let expect = if x > 0.0 {
            (x * x.sqrt() * (5000.0 + 100.0 * r.velocity_estimate_m_per_s)).max(0.0)
        } else {
            0.0
        };
        assert!((r.env_force_n - expect).abs() <= 1e-12 * (1.0 + expect), "{r:?}");
    }
}

#[test]
fn a_silent_peer_trips_the_watchdog_then_the_loop_stops_with_zero_force() {
    let peer = UdpSocket::bind("127.0.0.1:0").unwrap();
    peer.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let addr = peer.local_addr().unwrap();
    // Answers 50 forces with a fixed position 1 cm inside, then only listens.
    let server = std::thread::spawn(move || {
        let mut buf = [0u8; 64];
        let mut forces = Vec::new();
        let mut seq = 0u64;
        let runtime = loop {
            let (n, from) = peer.recv_from(&mut buf).unwrap();
            if let Some(Message::Hello { .. }) = Message::decode(&buf[..n]) {
                break from;
            }
        };
        let send = |seq: u64| {
            let mut out = [0u8; MAX_DATAGRAM];
            let m = Message::Position {
                seq,
                time_s: seq as f64 * 0.002,
                position_m: 0.01,
            };
            let n = m.encode(&mut out);
            peer.send_to(&out[..n], runtime).unwrap();
        };
        send(0);
        loop {
            let Ok((n, _)) = peer.recv_from(&mut buf) else {
                return (forces, false);
            };
            match Message::decode(&buf[..n]) {
                Some(Message::Force { force_n, .. }) => {
                    forces.push(force_n);
                    seq += 1;
                    if seq <= 50 {
                        send(seq);
                    }
                }
                Some(Message::Bye { .. }) => return (forces, true),
                _ => {}
            }
        }
    });
    let mut udp = UdpConfig::new(addr);
    udp.bind = "127.0.0.1:0".parse().unwrap();
    udp.stale_periods = 5.0;
    udp.timeout_s = 0.3;
    let device = UdpDevice::new(udp).unwrap();
    let mut spec = ControllerSpec::paper(ControllerKind::PassThrough);
    spec.period = SamplingPeriod::from_rate_hz(500.0).unwrap();
    let mut cfg = RuntimeConfig::new(500.0);
    cfg.realtime_priority = None;
    cfg.max_samples = Some(5_000);
    let wall = Wall::new(AnyEnvironment::Linear(LinearWall::new(1000.0, 0.0).unwrap()), 0.0).unwrap();
    let done = LoopHandle::start(cfg, device, &spec, wall).unwrap().wait().unwrap();
    let (forces, bye) = server.join().unwrap();

    assert_eq!(done.stop_reason, StopReason::PeerGone);
    let fault = done.stats.fault.unwrap();
    assert_eq!(fault.kind, FaultKind::StaleSample);
    assert!(bye, "the runtime said bye");
    // 10 N while the peer answered (at least the first force), zero after the trip.
    assert_eq!(forces[0], 10.0);
    assert_eq!(*forces.last().unwrap(), 0.0);
    let first_zero = forces.iter().position(|f| *f == 0.0).unwrap();
    assert!(forces[first_zero..].iter().all(|f| *f == 0.0), "latched until the end");
    assert!(forces.iter().all(|f| *f == 0.0 || *f == 10.0));
}

/// A staleness bound at or beyond the timeout would render a stalled bridge's last
/// position until the bridge is taken as gone, with no fault: refused when the loop
/// opens the device (the period is known then), before anything is sent to the peer.
#[test]
fn a_staleness_bound_beyond_the_timeout_is_refused_at_open() {
    let peer = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut udp = UdpConfig::new(peer.local_addr().unwrap());
    udp.bind = "127.0.0.1:0".parse().unwrap();
    udp.stale_periods = 1000.0; // 2 s at 500 Hz
    udp.timeout_s = 0.5;
    let device = UdpDevice::new(udp).unwrap();
    let mut spec = ControllerSpec::paper(ControllerKind::PassThrough);
    spec.period = SamplingPeriod::from_rate_hz(500.0).unwrap();
    let mut cfg = RuntimeConfig::new(500.0);
    cfg.realtime_priority = None;
    let wall = Wall::new(AnyEnvironment::Linear(LinearWall::new(1000.0, 0.0).unwrap()), 0.0).unwrap();
    let err = match LoopHandle::start(cfg, device, &spec, wall) {
        Ok(_) => panic!("started with a staleness bound beyond the timeout"),
        Err(e) => e.0,
    };
    assert!(err.contains("stale_periods × T must be below timeout_s"), "{err}");
    peer.set_nonblocking(true).unwrap();
    let mut buf = [0u8; MAX_DATAGRAM];
    assert!(peer.recv(&mut buf).is_err(), "nothing was sent to the peer");
}

/// A timeout beyond a day is refused when the device is made, naming it in short form
/// (`1e300` overflowed the wait's `Duration` and panicked the loop thread).
#[test]
fn a_timeout_beyond_a_day_is_refused() {
    let peer = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut udp = UdpConfig::new(peer.local_addr().unwrap());
    udp.bind = "127.0.0.1:0".parse().unwrap();
    for bad in [1e300, 86_400.5, f64::INFINITY, f64::NAN, 0.0] {
        udp.timeout_s = bad;
        let Err(err) = UdpDevice::new(udp) else {
            panic!("{bad}: accepted");
        };
        assert!(
            err.contains("invalid timeout_s") && err.contains("at most 86400 s"),
            "{bad}: {err}"
        );
        assert!(err.len() < 120, "{err}");
    }
    udp.timeout_s = 86_400.0;
    assert!(UdpDevice::new(udp).is_ok());
}
