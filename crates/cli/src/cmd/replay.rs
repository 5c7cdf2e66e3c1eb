//! `haptic-iss replay`: runs a recorded trajectory through a controller.
//!
//! Input CSV (header required): `time_s,position_m,env_force_n`, optionally
//! `velocity_m_per_s` (otherwise the velocity is the backward difference of the
//! position, as a device estimates it; the first sample has velocity 0). Other
//! columns are ignored. `position_m` is the penetration (positive inside the
//! wall), `env_force_n` the environment's force at that position.
//!
//! Output CSV and `--json` record: `haptic_iss_study::replay::ReplayReport`, the input
//! columns, the velocity used, `rendered_force_n` and the controller's diagnostics under
//! the names Python uses (`displayed_stiffness_n_per_m`, `rendered_stiffness_n_per_m`, …;
//! docs/SCHEMAS.md, `replay`).

use crate::args::{ControllerArgs, DeviceArgs, EnvironmentArgs, PeriodArgs};
use crate::error::InputError;
use anyhow::Result;
use haptic_iss_report::replay::{read_trajectory, write_replay_csv};
use haptic_iss_study::replay::{replay, ReplayRequest};
use std::path::PathBuf;

/// Flags of `replay`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub controller: ControllerArgs,
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    #[command(flatten)]
    pub environment: EnvironmentArgs,
    /// Input trajectory CSV (time_s,position_m,env_force_n[,velocity_m_per_s])
    #[arg(long = "in", value_name = "IN.csv")]
    pub input: PathBuf,
    /// Output CSV
    #[arg(long = "out", value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Print the replay record as JSON instead of text (the CSV is still written)
    #[arg(long)]
    pub json: bool,
}

/// Runs `replay`.
pub fn run(args: &Args) -> Result<()> {
    let device = args.device.resolve()?;
    let period = args.period.resolve()?;
    let environment = args.environment.resolve()?;
    let spec = args.controller.spec(device, period, environment)?;
    let inputs = [
        ("--in", Some(&*args.input)),
        ("--device-file", args.device.device_file.as_deref()),
    ];
    haptic_iss_report::io::check_not_input("--out", &args.output, &inputs).map_err(InputError::new)?;
    let trajectory = read_trajectory(&args.input).map_err(InputError::new)?;
    // Both of replay's errors come from the input: the controller's options or the log.
    let r = replay(&ReplayRequest { spec, trajectory }).map_err(InputError::new)?;
    write_replay_csv(&args.output, &r)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "replayed {} samples through {}: {} limited; wrote {}",
            r.samples,
            r.controller,
            r.limited_samples,
            args.output.display()
        );
    }
    Ok(())
}
