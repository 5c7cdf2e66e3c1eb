//! The loop thread's clock: real-time scheduling, and waiting for an absolute deadline
//! by sleeping to just before it and spinning the rest.

use serde::Serialize;
use std::time::{Duration, Instant};

/// How the loop thread is scheduled.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "policy", rename_all = "snake_case")]
pub enum Scheduling {
    /// `SCHED_FIFO` at this priority.
    Fifo {
        /// 1–99.
        priority: i32,
    },
    /// The default time-sharing class: real-time scheduling was not asked for, or was
    /// refused (the reason says why: usually no `CAP_SYS_NICE` or `RLIMIT_RTPRIO`).
    Normal {
        /// Why not real-time.
        reason: String,
    },
}

impl Scheduling {
    /// The warning to show when real-time scheduling was asked for and refused.
    pub fn warning(&self) -> Option<String> {
        match self {
            Scheduling::Normal { reason } if !reason.starts_with("not requested") => Some(format!(
                "warning: real-time scheduling (SCHED_FIFO) is not permitted ({reason}); the loop runs in the \
                 normal class and its jitter will be larger"
            )),
            _ => None,
        }
    }
}

/// Puts the calling thread in `SCHED_FIFO` at `priority` (`None`: leaves it), and
/// shortens its timer slack to 1 ns so that a sleep ends when asked (the default slack
/// of a normal thread is 50 µs). The loop thread calls it; so does a bridge that must
/// answer within the loop's `stale_periods` (`haptic-iss-udp-peer`).
pub fn enter_realtime(priority: Option<i32>) -> Scheduling {
    #[cfg(target_os = "linux")]
    // SAFETY: prctl(PR_SET_TIMERSLACK) takes plain integers and changes only this thread.
    unsafe {
        libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0);
    }
    let Some(priority) = priority else {
        return Scheduling::Normal {
            reason: "not requested".into(),
        };
    };
    #[cfg(unix)]
    {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: `param` is a valid sched_param that outlives the call; the thread handle
        // is this thread's own.
        let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
        if rc == 0 {
            Scheduling::Fifo { priority }
        } else {
            Scheduling::Normal {
                reason: std::io::Error::from_raw_os_error(rc).to_string(),
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = priority;
        Scheduling::Normal {
            reason: "real-time scheduling is implemented for Unix only".into(),
        }
    }
}

/// How long [`wait_until`] sleeps with `ahead` left before the deadline: until `spin`
/// before it, but at least `min_sleep`, and never past the deadline.
#[inline]
fn sleep_time(ahead: Duration, spin: Duration, min_sleep: Duration) -> Duration {
    ahead.saturating_sub(spin).max(min_sleep.min(ahead))
}

/// Waits until `deadline`: sleeps until `spin` before it, then spins on the clock.
/// The sleep's wake-up is late by the scheduler's latency; the spin takes up that slack
/// on the CPU, so that the sample starts within the clock's resolution of its deadline
/// whenever the sleep woke within `spin`. The sleep lasts at least `min_sleep`, cutting
/// the spin short, or up to the deadline when less is left; past the deadline there is
/// no sleep. Returns the sleep asked for.
#[inline]
pub(crate) fn wait_until(deadline: Instant, spin: Duration, min_sleep: Duration) -> Duration {
    let now = Instant::now();
    let Some(ahead) = deadline.checked_duration_since(now) else {
        return Duration::ZERO;
    };
    let sleep = sleep_time(ahead, spin, min_sleep);
    if !sleep.is_zero() {
        std::thread::sleep(sleep);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
    sleep
}

#[cfg(test)]
mod tests {
    use super::sleep_time;
    use std::time::Duration;

    #[test]
    fn the_sleep_is_cut_to_the_minimum_never_past_the_deadline() {
        let us = Duration::from_micros;
        // A period of 1000 µs, spin 800, minimum sleep 100.
        assert_eq!(
            sleep_time(us(1000), us(800), us(100)),
            us(200),
            "no work: sleep until the spin"
        );
        assert_eq!(
            sleep_time(us(850), us(800), us(100)),
            us(100),
            "150 µs of work: the spin gives way"
        );
        assert_eq!(
            sleep_time(us(60), us(800), us(100)),
            us(60),
            "920 µs of work: sleep to the deadline"
        );
        assert_eq!(sleep_time(us(1000), us(0), us(100)), us(1000), "no spin");
        assert_eq!(sleep_time(us(0), us(800), us(100)), us(0), "late already");
    }
}
