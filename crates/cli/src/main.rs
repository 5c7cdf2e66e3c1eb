use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use haptic_iss::cmd;
use haptic_iss::error::exit_code;

/// Stable haptic rendering with input-to-state stability (Kim & Lee, IEEE Access 2022):
/// ISS limits and region maps, discretization and Bode plots, Z-width, device
/// identification, closed-loop simulation and the paper's reproduction.
///
/// Units are SI everywhere (m, s, N, kg). Defaults are the paper's Omega.7 at T = 2 ms.
#[derive(Parser)]
#[command(name = "haptic-iss", version, about, long_about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Static and rate limits of the ISS certificate (α, condition II, g/h) for a device
    Limits(cmd::limits::Args),
    /// ISS region maps of conditions I–IV on a (k, k̇) grid: CSV and PNG heat maps
    Region(cmd::region::Args),
    /// Run a recorded trajectory (CSV) through a controller
    Replay(cmd::replay::Args),
    /// Discretize G(s) (zoh, foh, tustin, impulse, matched); default the Padé sampler/hold (Table 2)
    C2d(cmd::c2d::Args),
    /// Bode data and plots of Figs 6 and 8 (sampler/hold, discretizations, compensated hold)
    Bode(cmd::bode::Args),
    /// Exact Z-width (max stable wall stiffness) beside the ISS limits and 2b_d/T
    Zwidth(cmd::zwidth::Args),
    /// Stiffness budget: the largest wall stiffness under each published passivity/stability condition, the exact Z-width and the ISS certificates
    Budget(cmd::budget::Args),
    /// Chirp force profile for identification (CSV); with --simulate-device a synthetic log
    Chirp(cmd::chirp::Args),
    /// Identify m_d, b_d, f_c from a chirp log (CSV): estimates, errors, plots, device TOML
    Identify(cmd::identify::Args),
    /// Closed-loop simulation of a scenario with one controller: trace CSV, metrics.json, plots
    Simulate(cmd::simulate::Args),
    /// Simulated Z-width: wall stiffness × controller → stable or not (parallel)
    Sweep(cmd::sweep::Args),
    /// Reproduce the paper's results in one command: REPORT.md with tables, figures and data
    Reproduce(cmd::reproduce::Args),
    /// Fault injection: controller × fault × wall stiffness → stable or not, error degradation (table + plot)
    Faults(cmd::faults::Args),
    /// Run a controller in a real-time loop on a device (sim, udp, c): timing, watchdog, metrics
    Run(cmd::run::Args),
}

/// The CLI, every option allowed a value that starts with `-`: `--duration-s -1` then
/// reaches the value's own check, which names the flag and what is expected, where
/// clap would stop at "unexpected argument '-1'".
fn command() -> clap::Command {
    Cli::command().mut_subcommands(|sub| {
        sub.mut_args(|a| {
            let takes_values = a.get_action().takes_values();
            a.allow_negative_numbers(takes_values)
        })
    })
}

fn main() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        // Rust ignores SIGPIPE, which turns a closed pipe (`… | head`) into a panic in println!.
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::from_arg_matches(&command().get_matches()).unwrap_or_else(|e| e.exit());
    haptic_iss_report::io::remove_temps_on_interrupt();
    // Every file a command writes is renamed into place only when all of them are written
    // (`io::all_or_none`): a command that fails part-way leaves its old outputs as they were.
    let result = haptic_iss_report::io::all_or_none(|| match cli.command {
        Command::Limits(a) => cmd::limits::run(&a),
        Command::Region(a) => cmd::region::run(&a),
        Command::Replay(a) => cmd::replay::run(&a),
        Command::C2d(a) => cmd::c2d::run(&a),
        Command::Bode(a) => cmd::bode::run(&a),
        Command::Zwidth(a) => cmd::zwidth::run(&a),
        Command::Budget(a) => cmd::budget::run(&a),
        Command::Chirp(a) => cmd::chirp::run(&a),
        Command::Identify(a) => cmd::identify::run(&a),
        Command::Simulate(a) => cmd::simulate::run(&a),
        Command::Sweep(a) => cmd::sweep::run(&a),
        Command::Reproduce(a) => cmd::reproduce::run(&a),
        Command::Faults(a) => cmd::faults::run(&a),
        Command::Run(a) => cmd::run::run(&a),
    });
    if let Err(err) = result {
        eprintln!("error: {err:#}");
        std::process::exit(exit_code(&err));
    }
}
