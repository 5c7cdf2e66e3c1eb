//! Stopping a loop on Ctrl-C or SIGTERM as its duration would: the runner asks the loop
//! to stop (zero force written, the device closed, a `udp` peer told `bye`, the log
//! renamed into place). Killed without it, a process leaves the last force on the
//! device and loses the log. A second signal ends the process at once.
//!
//! ```no_run
//! haptic_iss_runtime::interrupt::stop_on_interrupt();
//! // ... start a loop; while it runs:
//! if haptic_iss_runtime::interrupt::interrupted() {
//!     // handle.params().request_stop();
//! }
//! ```

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by SIGINT or SIGTERM once [`stop_on_interrupt`] is installed.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_interrupt(signal: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // SAFETY: signal(2) is async-signal-safe; the next such signal ends the process.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
    }
}

/// Installs the SIGINT and SIGTERM handlers that set [`interrupted`] (Unix; elsewhere
/// the default handling stays).
pub fn stop_on_interrupt() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic and calls signal(2), both async-signal-safe.
    unsafe {
        let handler = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// True once SIGINT or SIGTERM arrived after [`stop_on_interrupt`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
