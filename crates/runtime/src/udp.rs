//! The `udp` device: positions in, forces out, over datagrams to a device bridge or an
//! external simulator (docs/RUNTIME.md has the protocol with a worked example).
//!
//! Every datagram starts with a 16-byte header, little-endian:
//! `magic "HISS" | version u8 = 1 | kind u8 | reserved u16 = 0 | seq u64`.
//!
//! | kind | name | from | body after the header |
//! |---|---|---|---|
//! | 1 | hello | runtime | `period_s f64` |
//! | 2 | position | bridge | `time_s f64, position_m f64` |
//! | 3 | force | runtime | `answers u64, time_s f64, force_n f64, env_force_n f64` |
//! | 4 | bye | either | — |
//!
//! The runtime opens with `hello` (repeated every 50 ms until a `position` arrives), then
//! each sample takes the newest `position` (a higher `seq` than any before; older and
//! repeated ones are dropped) and answers with one `force`, whose `answers` is the
//! position's `seq` and `time_s` its time stamp. A sample without a new position reuses
//! the last; after `stale_periods` periods without one the read fails as
//! [`DeviceError::Stale`] (the watchdog trips), and after `timeout_s`, or on `bye`, or
//! when the bridge's port is closed (ICMP port unreachable), as
//! [`DeviceError::Disconnected`] (the loop stops). Closing sends `bye`.

use crate::device::{Actuation, Device, DeviceError, Reading};
use haptic_iss_core::SamplingPeriod;
use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// The protocol's magic bytes.
pub const MAGIC: [u8; 4] = *b"HISS";
/// The protocol's version.
pub const VERSION: u8 = 1;
/// Largest datagram, bytes.
pub const MAX_DATAGRAM: usize = 48;

/// One datagram of the protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    /// Runtime → bridge: the loop starts at this period.
    Hello {
        /// Sequence number.
        seq: u64,
        /// The loop's period, s.
        period_s: f64,
    },
    /// Bridge → runtime: the device's position.
    Position {
        /// Sequence number (increasing).
        seq: u64,
        /// The bridge's time stamp, s.
        time_s: f64,
        /// Position, m (positive towards the wall).
        position_m: f64,
    },
    /// Runtime → bridge: the force to hold.
    Force {
        /// The runtime's sample number.
        seq: u64,
        /// The `seq` of the position this force answers.
        answers: u64,
        /// The answered position's time stamp, s.
        time_s: f64,
        /// Force, N (positive pushes out of the wall).
        force_n: f64,
        /// The rendered environment force (a force indicator's reading), N.
        env_force_n: f64,
    },
    /// Either way: the sender is leaving.
    Bye {
        /// Sequence number.
        seq: u64,
    },
}

fn put(buf: &mut [u8], at: usize, bytes: &[u8]) {
    if let Some(dst) = buf.get_mut(at..at + bytes.len()) {
        dst.copy_from_slice(bytes);
    }
}

fn get(buf: &[u8], at: usize) -> Option<[u8; 8]> {
    buf.get(at..at + 8).and_then(|s| s.try_into().ok())
}

impl Message {
    /// Encodes into `buf`, returning the datagram's length.
    pub fn encode(&self, buf: &mut [u8; MAX_DATAGRAM]) -> usize {
        let (kind, seq) = match *self {
            Message::Hello { seq, .. } => (1u8, seq),
            Message::Position { seq, .. } => (2, seq),
            Message::Force { seq, .. } => (3, seq),
            Message::Bye { seq } => (4, seq),
        };
        put(buf, 0, &MAGIC);
        put(buf, 4, &[VERSION, kind, 0, 0]);
        put(buf, 8, &seq.to_le_bytes());
        match *self {
            Message::Hello { period_s, .. } => {
                put(buf, 16, &period_s.to_le_bytes());
                24
            }
            Message::Position { time_s, position_m, .. } => {
                put(buf, 16, &time_s.to_le_bytes());
                put(buf, 24, &position_m.to_le_bytes());
                32
            }
            Message::Force {
                answers,
                time_s,
                force_n,
                env_force_n,
                ..
            } => {
                put(buf, 16, &answers.to_le_bytes());
                put(buf, 24, &time_s.to_le_bytes());
                put(buf, 32, &force_n.to_le_bytes());
                put(buf, 40, &env_force_n.to_le_bytes());
                48
            }
            Message::Bye { .. } => 16,
        }
    }

    /// Decodes one datagram; `None` for anything that is not exactly a message of this
    /// protocol version (wrong magic, version, kind or length).
    pub fn decode(d: &[u8]) -> Option<Message> {
        if d.get(..4)? != MAGIC || *d.get(4)? != VERSION || d.get(6..8)? != [0, 0] {
            return None;
        }
        let seq = u64::from_le_bytes(get(d, 8)?);
        let f = |at| get(d, at).map(f64::from_le_bytes);
        match (*d.get(5)?, d.len()) {
            (1, 24) => Some(Message::Hello { seq, period_s: f(16)? }),
            (2, 32) => Some(Message::Position {
                seq,
                time_s: f(16)?,
                position_m: f(24)?,
            }),
            (3, 48) => Some(Message::Force {
                seq,
                answers: u64::from_le_bytes(get(d, 16)?),
                time_s: f(24)?,
                force_n: f(32)?,
                env_force_n: f(40)?,
            }),
            (4, 16) => Some(Message::Bye { seq }),
            _ => None,
        }
    }
}

/// Settings of a [`UdpDevice`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UdpConfig {
    /// The bridge's address.
    pub peer: SocketAddr,
    /// The local address to bind (port 0: any).
    pub bind: SocketAddr,
    /// Periods without a new position before a read is stale (finite, ≥ 1).
    pub stale_periods: f64,
    /// Silence after which the bridge is taken as gone, s (> 0, at most
    /// [`MAX_TIMEOUT_S`]); also the wait for its first position.
    pub timeout_s: f64,
}

/// Longest [`UdpConfig::timeout_s`], s: a day. (A longer wait is no watchdog, and
/// `1e300` overflowed the wait's `Duration`, a panic of the loop thread.)
pub const MAX_TIMEOUT_S: f64 = 86_400.0;

impl UdpConfig {
    /// Defaults for a bridge at `peer`: bound on the unspecified address of its family,
    /// stale after 3 periods, gone after 0.5 s of silence.
    pub fn new(peer: SocketAddr) -> Self {
        let bind = match peer {
            SocketAddr::V4(_) => SocketAddr::from(([0, 0, 0, 0], 0)),
            SocketAddr::V6(_) => SocketAddr::from(([0u16; 8], 0)),
        };
        Self {
            peer,
            bind,
            stale_periods: 3.0,
            timeout_s: 0.5,
        }
    }
}

/// Counters of a [`UdpDevice`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct UdpCounters {
    /// Positions taken.
    pub positions: u64,
    /// Positions dropped as older than or equal to one taken.
    pub out_of_order: u64,
    /// Datagrams that were not messages of the protocol.
    pub malformed: u64,
    /// Samples that reused the last position (none new had arrived).
    pub reused: u64,
    /// Forces sent.
    pub forces: u64,
}

/// A device across a UDP socket (see the module docs).
#[derive(Debug)]
pub struct UdpDevice {
    config: UdpConfig,
    socket: UdpSocket,
    period_s: f64,
    last: Option<(u64, f64, f64)>,
    fresh_at: Instant,
    seq: u64,
    counters: UdpCounters,
}

/// What draining the socket found.
enum Drained {
    Nothing,
    Fresh,
    Gone,
}

impl UdpDevice {
    /// Binds the socket and checks the settings (the bridge is first contacted in `open`).
    pub fn new(config: UdpConfig) -> Result<Self, String> {
        if !(config.stale_periods.is_finite() && config.stale_periods >= 1.0) {
            return Err(format!(
                "invalid stale_periods: got {}, expected a finite number of periods >= 1",
                haptic_iss_core::error::ShortFloat(config.stale_periods)
            ));
        }
        if !(config.timeout_s > 0.0 && config.timeout_s <= MAX_TIMEOUT_S) {
            return Err(format!(
                "invalid timeout_s: got {}, expected a time > 0 s and at most {MAX_TIMEOUT_S} s (a day)",
                haptic_iss_core::error::ShortFloat(config.timeout_s)
            ));
        }
        let socket = UdpSocket::bind(config.bind).map_err(|e| format!("udp: cannot bind {}: {e}", config.bind))?;
        socket
            .connect(config.peer)
            .map_err(|e| format!("udp: cannot address the peer {}: {e}", config.peer))?;
        Ok(Self {
            config,
            socket,
            period_s: 0.0,
            last: None,
            fresh_at: Instant::now(),
            seq: 0,
            counters: UdpCounters::default(),
        })
    }

    /// The local address (to tell a bridge where the runtime is).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The counters so far.
    pub fn counters(&self) -> UdpCounters {
        self.counters
    }

    fn send(&mut self, m: &Message) -> Result<(), DeviceError> {
        let mut buf = [0u8; MAX_DATAGRAM];
        let n = m.encode(&mut buf);
        match self.socket.send(buf.get(..n).unwrap_or(&[])) {
            Ok(_) => Ok(()),
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Err(DeviceError::Disconnected),
            // A full send buffer loses this datagram only; the next sample sends again.
            Err(e) if e.kind() == ErrorKind::WouldBlock => Ok(()),
            Err(e) => Err(DeviceError::Io(e.kind())),
        }
    }

    /// Takes every datagram waiting, keeping the newest position.
    fn drain(&mut self) -> Result<Drained, DeviceError> {
        let mut buf = [0u8; 64];
        let mut found = Drained::Nothing;
        loop {
            let n = match self.socket.recv(&mut buf) {
                Ok(n) => n,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(found),
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => return Ok(Drained::Gone),
                Err(e) => return Err(DeviceError::Io(e.kind())),
            };
            match Message::decode(buf.get(..n).unwrap_or(&[])) {
                Some(Message::Position {
                    seq,
                    time_s,
                    position_m,
                }) => {
                    if self.last.is_none_or(|(s, _, _)| seq > s) {
                        self.last = Some((seq, time_s, position_m));
                        self.counters.positions += 1;
                        found = Drained::Fresh;
                    } else {
                        self.counters.out_of_order += 1;
                    }
                }
                Some(Message::Bye { .. }) => return Ok(Drained::Gone),
                Some(_) | None => self.counters.malformed += 1,
            }
        }
    }
}

/// The address of a bridge given as `HOST:PORT` (a host name is resolved; its first
/// address is taken), or why it is not one.
pub fn resolve_peer(text: &str) -> Result<SocketAddr, String> {
    use std::net::ToSocketAddrs;
    let mut addrs = text.to_socket_addrs().map_err(|e| e.to_string())?;
    addrs.next().ok_or_else(|| "the host has no address".into())
}

impl Device for UdpDevice {
    fn name(&self) -> &'static str {
        "udp"
    }

    /// Says hello until the bridge's first position arrives (within `timeout_s`).
    fn open(&mut self, period: SamplingPeriod) -> Result<(), DeviceError> {
        self.period_s = period.seconds();
        if self.config.stale_periods * self.period_s >= self.config.timeout_s {
            // The bridge would be taken as gone before a read is stale: a stalled bridge's
            // last position would be rendered until the timeout, with no fault.
            return Err(DeviceError::Other(
                "stale_periods × T must be below timeout_s (a stalled bridge must trip the watchdog before it is taken as gone)",
            ));
        }
        self.socket
            .set_nonblocking(true)
            .map_err(|e| DeviceError::Io(e.kind()))?;
        let start = Instant::now();
        let timeout = Duration::from_secs_f64(self.config.timeout_s);
        while start.elapsed() < timeout {
            self.send(&Message::Hello {
                seq: 0,
                period_s: self.period_s,
            })
            .or_else(|e| if e == DeviceError::Disconnected { Ok(()) } else { Err(e) })?;
            let until = Instant::now() + Duration::from_millis(50);
            while Instant::now() < until {
                if let Drained::Fresh = self.drain()? {
                    self.fresh_at = Instant::now();
                    return Ok(());
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        Err(DeviceError::Other("no position from the peer within timeout_s"))
    }

    fn read(&mut self) -> Result<Reading, DeviceError> {
        match self.drain()? {
            Drained::Gone => return Err(DeviceError::Disconnected),
            Drained::Fresh => self.fresh_at = Instant::now(),
            Drained::Nothing => {
                let age = self.fresh_at.elapsed().as_secs_f64();
                if age > self.config.timeout_s {
                    return Err(DeviceError::Disconnected);
                }
                if age > self.config.stale_periods * self.period_s {
                    return Err(DeviceError::Stale);
                }
                self.counters.reused += 1;
            }
        }
        let (_, time_s, position_m) = self.last.ok_or(DeviceError::Stale)?;
        Ok(Reading {
            position_m,
            device_time_s: time_s,
        })
    }

    fn write(&mut self, a: &Actuation<'_>) -> Result<(), DeviceError> {
        let (answers, time_s, _) = self.last.unwrap_or((0, f64::NAN, 0.0));
        self.seq += 1;
        let m = Message::Force {
            seq: self.seq,
            answers,
            time_s,
            force_n: a.force_n,
            env_force_n: a.env_force_n,
        };
        self.send(&m)?;
        self.counters.forces += 1;
        Ok(())
    }

    fn close(&mut self) {
        self.seq += 1;
        let _ = self.send(&Message::Bye { seq: self.seq });
    }
}

pub mod peer {
    //! The bridge's side with a simulated device: what `haptic-iss-udp-peer` runs, and
    //! a template for a real bridge (receive a force, apply it, send the position).

    use super::{Message, MAX_DATAGRAM};
    use crate::device::{Actuation, Device, Wall};
    use crate::sim_device::SimDevice;
    use haptic_iss_sim::{Metrics, ValidScenario};
    use std::net::{SocketAddr, UdpSocket};
    use std::time::Duration;

    /// What a served run did.
    #[derive(Debug, Clone, serde::Serialize)]
    pub struct PeerSummary {
        /// Forces applied (plant samples advanced).
        pub samples: u64,
        /// The period the runtime asked for, s.
        pub period_s: f64,
        /// The runtime said bye (else the peer ended the run).
        pub runtime_left: bool,
        /// The simulator's metrics of the run.
        pub metrics: Metrics,
    }

    /// Serves `scenario`'s device on `socket` to the first runtime that says hello, at
    /// the runtime's period, for at most `max_samples` forces; then says bye. Each
    /// force applies once: a force answering an older position (the runtime reused
    /// it) is dropped. Waits at most `timeout` for any datagram.
    pub fn serve_sim(
        socket: &UdpSocket,
        scenario: &ValidScenario,
        max_samples: u64,
        timeout: Duration,
    ) -> Result<PeerSummary, String> {
        socket
            .set_read_timeout(Some(timeout))
            .map_err(|e| format!("udp peer: {e}"))?;
        let mut buf = [0u8; 64];
        let recv = |buf: &mut [u8; 64]| -> Result<(Option<Message>, SocketAddr), String> {
            let (n, from) = socket
                .recv_from(buf)
                .map_err(|e| format!("udp peer: nothing from the runtime within {timeout:?}: {e}"))?;
            Ok((Message::decode(buf.get(..n).unwrap_or(&[])), from))
        };
        let (period_s, runtime) = loop {
            if let (Some(Message::Hello { period_s, .. }), from) = recv(&mut buf)? {
                break (period_s, from);
            }
        };
        let mut sc = scenario.clone();
        sc.period = haptic_iss_core::SamplingPeriod::new(period_s).map_err(|e| format!("udp peer: hello: {e}"))?;
        sc.setup.loop_config.period_s = period_s;
        let mut sim = SimDevice::new(&sc, max_samples).map_err(|e| e.0)?;
        sim.open(sc.period).map_err(|e| e.to_string())?;
        let wall = Wall::new(sc.setup.environment, 0.0).map_err(|e| e.to_string())?;
        let send = |m: Message| -> Result<(), String> {
            let mut out = [0u8; MAX_DATAGRAM];
            let n = m.encode(&mut out);
            socket
                .send_to(out.get(..n).unwrap_or(&[]), runtime)
                .map(|_| ())
                .map_err(|e| format!("udp peer: send: {e}"))
        };
        let mut seq = 0u64;
        let position = |sim: &mut SimDevice, seq: u64| {
            sim.read().map(|r| Message::Position {
                seq,
                time_s: r.device_time_s,
                position_m: r.position_m,
            })
        };
        let first = position(&mut sim, seq).map_err(|e| e.to_string())?;
        send(first)?;
        let mut runtime_left = false;
        while sim.samples() < max_samples {
            match recv(&mut buf)? {
                (
                    Some(Message::Force {
                        answers,
                        force_n,
                        env_force_n,
                        ..
                    }),
                    from,
                ) if from == runtime => {
                    if answers != seq {
                        continue;
                    }
                    sim.write(&Actuation {
                        force_n,
                        env_force_n,
                        saturated: false,
                        wall: &wall,
                    })
                    .map_err(|e| e.to_string())?;
                    seq += 1;
                    match position(&mut sim, seq) {
                        Ok(m) => send(m)?,
                        Err(_) => break,
                    }
                }
                // The first position was lost: the runtime is still saying hello.
                (Some(Message::Hello { .. }), from) if from == runtime && seq == 0 => send(first)?,
                (Some(Message::Bye { .. }), from) if from == runtime => {
                    runtime_left = true;
                    break;
                }
                _ => {}
            }
        }
        if !runtime_left {
            send(Message::Bye { seq: seq + 1 })?;
        }
        Ok(PeerSummary {
            samples: sim.samples(),
            period_s,
            runtime_left,
            metrics: sim.metrics(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_round_trips_and_anything_else_is_refused() {
        let msgs = [
            Message::Hello {
                seq: 1,
                period_s: 0.001,
            },
            Message::Position {
                seq: u64::MAX,
                time_s: 1.5,
                position_m: -0.003,
            },
            Message::Force {
                seq: 7,
                answers: 6,
                time_s: 0.25,
                force_n: -2.5,
                env_force_n: 3.0,
            },
            Message::Bye { seq: 9 },
        ];
        for m in msgs {
            let mut buf = [0u8; MAX_DATAGRAM];
            let n = m.encode(&mut buf);
            assert_eq!(Message::decode(&buf[..n]), Some(m));
            // One byte short or long, another version, another magic: refused.
            assert_eq!(Message::decode(&buf[..n - 1]), None);
            let mut long = buf.to_vec();
            long.truncate(n);
            long.push(0);
            assert_eq!(Message::decode(&long), None);
            let mut v = buf;
            v[4] = 2;
            assert_eq!(Message::decode(&v[..n]), None);
            let mut g = buf;
            g[0] = b'X';
            assert_eq!(Message::decode(&g[..n]), None);
        }
        // The documented layout of a position: header, then time and position.
        let mut buf = [0u8; MAX_DATAGRAM];
        let n = Message::Position {
            seq: 2,
            time_s: 0.5,
            position_m: 0.25,
        }
        .encode(&mut buf);
        assert_eq!(n, 32);
        assert_eq!(&buf[..8], b"HISS\x01\x02\x00\x00");
        assert_eq!(buf[8..16], 2u64.to_le_bytes());
        assert_eq!(buf[16..24], 0.5f64.to_le_bytes());
        assert_eq!(buf[24..32], 0.25f64.to_le_bytes());
    }
}
