//! `haptic-iss-udp-peer`: a simulated device behind the runtime's UDP protocol
//! (docs/RUNTIME.md), for trying `haptic-iss run --device udp` without hardware and for
//! the runtime's loopback tests. Prints `listening on ADDR` once bound, then, when the
//! run ends, the simulator's metrics as one JSON line.
//!
//! ```text
//! haptic-iss-udp-peer [--bind ADDR] [--scenario NAME|FILE] [--samples N] [--timeout-s S]
//! ```

use haptic_iss_runtime::timing::enter_realtime;
use haptic_iss_runtime::udp::peer::serve_sim;
use haptic_iss_sim::ValidScenario;
use std::io::Write;
use std::net::UdpSocket;
use std::time::Duration;

/// `SCHED_FIFO` priority of the bridge thread: real time, below the loop's default 80.
const PEER_PRIORITY: i32 = 70;

fn value<'a>(args: &'a [String], i: usize, flag: &str) -> Result<&'a str, String> {
    args.get(i + 1)
        .map(String::as_str)
        .ok_or_else(|| format!("{flag} needs a value"))
}

fn main_inner() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut bind, mut scenario, mut samples, mut timeout_s) =
        ("127.0.0.1:0".to_string(), "paper".to_string(), None::<u64>, 2.0f64);
    let mut i = 0;
    while i < args.len() {
        let flag = args.get(i).map(String::as_str).unwrap_or("");
        match flag {
            "--bind" => bind = value(&args, i, flag)?.to_string(),
            "--scenario" => scenario = value(&args, i, flag)?.to_string(),
            "--samples" => {
                let v = value(&args, i, flag)?;
                samples = Some(
                    v.parse()
                        .map_err(|_| format!("--samples = {v} is invalid, expected a whole number of samples"))?,
                );
            }
            "--timeout-s" => {
                let v = value(&args, i, flag)?;
                timeout_s = v
                    .parse::<f64>()
                    .ok()
                    .filter(|t| t.is_finite() && *t > 0.0)
                    .ok_or_else(|| format!("--timeout-s = {v} is invalid, expected a finite time > 0 s"))?;
            }
            other => {
                return Err(format!(
                    "unknown flag {other}; flags: --bind --scenario --samples --timeout-s"
                ))
            }
        }
        i += 2;
    }
    let sc = if std::path::Path::new(&scenario).exists() {
        let text = std::fs::read_to_string(&scenario).map_err(|e| format!("--scenario {scenario}: {e}"))?;
        ValidScenario::from_toml(&text, &scenario).map_err(|e| e.0)?
    } else {
        ValidScenario::builtin(&scenario).map_err(|e| e.0)?
    };
    let samples = samples.unwrap_or_else(|| sc.setup.loop_config.samples());
    // The loop trips its stale watchdog when a position is `stale_periods` periods late
    // (6 ms by default at 500 Hz): a bridge in the normal class on a busy machine is,
    // and the loop then holds zero force for the rest of the run. Below the loop's 80.
    let scheduling = enter_realtime(Some(PEER_PRIORITY));
    if let Some(w) = scheduling.warning() {
        eprintln!("haptic-iss-udp-peer: {w}");
    }
    let socket = UdpSocket::bind(&bind).map_err(|e| format!("--bind {bind}: {e}"))?;
    let addr = socket.local_addr().map_err(|e| e.to_string())?;
    let mut out = std::io::stdout();
    writeln!(out, "listening on {addr}")
        .and_then(|_| out.flush())
        .map_err(|e| e.to_string())?;
    let summary = serve_sim(&socket, &sc, samples, Duration::from_secs_f64(timeout_s))?;
    let json = serde_json::to_string(&summary).map_err(|e| e.to_string())?;
    writeln!(out, "{json}").map_err(|e| e.to_string())
}

fn main() {
    if let Err(e) = main_inner() {
        eprintln!("haptic-iss-udp-peer: {e}");
        std::process::exit(2);
    }
}
