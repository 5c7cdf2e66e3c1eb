//! One line per user workload (docs/PERFORMANCE.md): CPU time per run, ns per simulated
//! sample and real-time factor per core.
//!
//! `cargo run --release -p haptic-iss --example workloads [FILTER [REPEATS]]`: each
//! workload whose name contains FILTER runs REPEATS times (default 10) after one warm-up;
//! every workload runs on a one-thread pool (the sweep and the fault matrix use rayon),
//! timed by that thread's own CPU clock, so the time is one core's. Prints the best run
//! and the spread (median, worst): on a shared machine the best is the least disturbed.
use std::time::Instant;

#[path = "../benches/common/workloads.rs"]
mod workloads;

/// CPU time of the calling thread so far, s (wall time since `start` where the clock is
/// not available).
///
/// The thread's own clock, read on the pool's one worker thread around the workload: the
/// process clock read from the waiting main thread lags the worker's time by up to a
/// scheduler tick while the worker still runs (the kernel updates a running thread's time
/// on another CPU only at ticks), which made a 0.7 ms run read as 0.01 ms.
fn thread_cpu_s(start: Instant) -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `ts` is a valid timespec for the call to write.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    start.elapsed().as_secs_f64()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let filter = args.first().cloned().unwrap_or_default();
    let repeats: usize = match args.get(1) {
        Some(r) => r
            .parse()
            .map_err(|_| format!("REPEATS = {r} is invalid, expected a count >= 1"))?,
        None => 10,
    };
    if repeats == 0 {
        return Err("REPEATS = 0 is invalid, expected a count >= 1".into());
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let start = Instant::now();
    for (_, build) in workloads::all().into_iter().filter(|(name, _)| name.contains(&filter)) {
        let w = build();
        let mut keep = pool.install(|| (w.run)());
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let (value, cpu) = pool.install(|| {
                let t0 = thread_cpu_s(start);
                let value = (w.run)();
                (value, thread_cpu_s(start) - t0)
            });
            keep += value;
            times.push(cpu);
        }
        times.sort_by(f64::total_cmp);
        let best = times[0];
        println!(
            "{}: {} samples, {} s simulated; CPU {:.3} ms (median {:.3}, worst {:.3}, {repeats} runs): {:.1} ns/sample, {:.0}x real time per core [{keep:.3e}]",
            w.name,
            w.samples,
            w.simulated_s,
            best * 1e3,
            times[repeats / 2] * 1e3,
            times[repeats - 1] * 1e3,
            best * 1e9 / w.samples as f64,
            w.simulated_s / best,
        );
    }
    Ok(())
}
