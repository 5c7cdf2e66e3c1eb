//! Wall time per run of a scenario for one controller: the best of 150 batches of 5 runs,
//! the least noisy wall-clock figure on a shared machine (the criterion bench is the
//! reference; this also serves callgrind, `CALLGRIND=1` for 50 plain runs).
use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_sim::{simulate, ValidScenario};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let kind = std::env::args().nth(2).unwrap_or_else(|| "c2".into());
    let sc = ValidScenario::builtin(&name)?;
    let kind = ControllerKind::parse(&kind).ok_or("unknown controller")?;
    let mut c = AnyController::from_spec(&sc.controller_spec(kind)?)?;
    let (batches, per_batch) = if std::env::var_os("CALLGRIND").is_some() {
        (1, 50)
    } else {
        (150, 5)
    };
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..per_batch {
            acc += simulate(&sc.setup, &mut c, false).metrics.force_rmse_n;
        }
        best = best.min(t0.elapsed().as_secs_f64() / f64::from(per_batch));
    }
    let sim = sc.setup.loop_config.duration_s;
    println!(
        "{name}/{}: {:.1} µs per run, {:.0}x real time ({acc:.3})",
        kind.as_str(),
        best * 1e6,
        sim / best
    );
    Ok(())
}
