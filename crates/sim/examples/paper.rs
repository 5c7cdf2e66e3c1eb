//! Runs a scenario (built-in name or file, default `paper`) for every controller and prints the metrics.
use haptic_iss_core::controllers::{AnyController, ControllerKind};
use haptic_iss_sim::simulate;
use haptic_iss_sim::study::load_scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let sc = load_scenario(&arg)?;
    println!(
        "controller   rmse_N  max_err_N  energy_J    max_pen_mm  contact_s  verdict  sigma_1/s  F_e_mean  F_r_mean"
    );
    for kind in ControllerKind::ALL {
        let mut c = AnyController::from_spec(&sc.controller_spec(kind)?)?;
        let m = simulate(&sc.setup, &mut c, false).metrics;
        println!(
            "{:<12} {:>6.3} {:>9.3} {:>10.3e} {:>11.2} {:>10.2}  {:<8} {:>9} {:>8.2} {:>8.2}",
            kind.as_str(),
            m.force_rmse_n,
            m.force_max_error_n,
            m.stored_energy_j,
            m.max_penetration_m * 1e3,
            m.time_in_contact_s,
            m.verdict.as_str(),
            m.growth_rate_per_s.map_or("-".into(), |g| format!("{g:.3}")),
            m.window_mean_env_force_n,
            m.window_mean_applied_force_n,
        );
    }
    Ok(())
}
