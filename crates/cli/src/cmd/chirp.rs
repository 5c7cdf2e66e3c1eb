//! `haptic-iss chirp`: the excitation for device identification (paper section V: a
//! 0.1–30 Hz, 1.5 N chirp) as a `time_s,force_n` CSV to play on the device, or, with
//! `--simulate-device`, a synthetic log `time_s,force_n,position_m` of a model device
//! (exact stick-slip simulation, force noise, encoder quantisation) to try `identify` on.

use crate::args::DeviceArgs;
use crate::error::InputError;
use anyhow::Result;
use clap::ValueEnum;
use haptic_iss_core::error::ShortFloat;
use haptic_iss_identify::{chirp, ChirpReport, ChirpRequest, IdentifyError, LogNoise, Sweep};
use haptic_iss_report::io::write_atomic_with;
use std::path::PathBuf;

/// Frequency sweep law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum SweepArg {
    /// f(t) = f0 + (f1 − f0)·t/D: equal time per Hz
    #[default]
    Linear,
    /// f(t) = f0·(f1/f0)^(t/D): equal time per octave
    Log,
}

impl From<SweepArg> for Sweep {
    fn from(s: SweepArg) -> Self {
        match s {
            SweepArg::Linear => Sweep::Linear,
            SweepArg::Log => Sweep::Log,
        }
    }
}

/// Flags of `chirp`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Start frequency, Hz
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub f0_hz: f64,
    /// End frequency, Hz (at most rate/2)
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub f1_hz: f64,
    /// Force amplitude, N
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    pub amplitude_n: f64,
    /// Duration, s
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub duration_s: f64,
    /// Sampling rate of the force loop, Hz (each sample is held until the next)
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub rate_hz: f64,
    /// Sweep law
    #[arg(long, value_enum, default_value_t = SweepArg::Linear)]
    pub sweep: SweepArg,
    /// Output CSV file
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Also simulate a device under the chirp and write its positions (a synthetic log)
    #[arg(long)]
    pub simulate_device: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
    /// With --simulate-device: std. dev. of a white force disturbance on the device, N [default: 0.01]
    #[arg(long, allow_negative_numbers = true)]
    pub force_noise_n: Option<f64>,
    /// With --simulate-device: encoder resolution (positions are rounded to it), m; 0 = exact [default: 1e-6]
    #[arg(long, allow_negative_numbers = true)]
    pub encoder_resolution_m: Option<f64>,
    /// With --simulate-device: seed of the noise generator [default: 1]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print a JSON summary instead of text
    #[arg(long)]
    pub json: bool,
}

/// Maps a chirp validation error to the flag that caused it.
fn chirp_flag_error(e: IdentifyError) -> anyhow::Error {
    match e {
        IdentifyError::Option { field, value, expected } => {
            let flag = match field {
                "f0_hz" => "--f0-hz",
                "f1_hz" => "--f1-hz",
                "amplitude_n" => "--amplitude-n",
                "duration_s" => "--duration-s",
                "rate_hz" => "--rate-hz",
                "force_std_n" => "--force-noise-n",
                "encoder_resolution_m" => "--encoder-resolution-m",
                other => other,
            };
            let expected = expected.replace("rate_hz", "--rate-hz");
            InputError::new(format!(
                "{flag} = {} is invalid, expected {expected}",
                haptic_iss_core::error::ShortFloat(value)
            ))
            .into()
        }
        other => InputError::new(other.to_string()).into(),
    }
}

/// The library request from the flags (device and noise only with --simulate-device).
pub fn request(args: &Args) -> Result<ChirpRequest> {
    let device_given =
        args.device.device.is_some() || args.device.mass_kg.is_some() || args.device.device_file.is_some();
    let noise_given = args.force_noise_n.is_some() || args.encoder_resolution_m.is_some() || args.seed.is_some();
    let simulate = if args.simulate_device {
        let noise = LogNoise {
            force_std_n: args.force_noise_n.unwrap_or(LogNoise::TYPICAL.force_std_n),
            encoder_resolution_m: args
                .encoder_resolution_m
                .unwrap_or(LogNoise::TYPICAL.encoder_resolution_m),
            seed: args.seed.unwrap_or(LogNoise::TYPICAL.seed),
        };
        Some((args.device.resolve()?, noise))
    } else if device_given {
        crate::input_error!("device flags (--device, --mass-kg, --device-file) only apply with --simulate-device");
    } else if noise_given {
        crate::input_error!("--force-noise-n, --encoder-resolution-m and --seed only apply with --simulate-device");
    } else {
        None
    };
    Ok(ChirpRequest {
        f0_hz: args.f0_hz,
        f1_hz: args.f1_hz,
        amplitude_n: args.amplitude_n,
        duration_s: args.duration_s,
        rate_hz: args.rate_hz,
        sweep: args.sweep.into(),
        simulate,
    })
}

/// Builds the chirp through the library and writes the CSV; returns the record.
pub fn compute(args: &Args) -> Result<ChirpReport> {
    let (mut report, data) = chirp(&request(args)?).map_err(chirp_flag_error)?;
    let inputs = [("--device-file", args.device.device_file.as_deref())];
    haptic_iss_report::io::check_not_input("--out", &args.out, &inputs).map_err(InputError::new)?;
    write_atomic_with(&args.out, |w| data.write_csv(w).map_err(Into::into))?;
    report.out = Some(args.out.display().to_string());
    Ok(report)
}

/// Runs `chirp`.
pub fn run(args: &Args) -> Result<()> {
    let s = compute(args)?;
    if args.json {
        println!("{}", serde_json::to_string(&s)?);
        return Ok(());
    }
    println!(
        "wrote {}: {} samples at {} Hz, {} chirp {} → {} Hz, {} N, {} s",
        args.out.display(),
        s.samples,
        1.0 / s.period_s,
        s.sweep,
        ShortFloat(s.f0_hz),
        ShortFloat(s.f1_hz),
        ShortFloat(s.amplitude_n),
        ShortFloat(s.duration_s)
    );
    if let Some(d) = &s.device {
        println!(
            "simulated device m_d = {} kg, b_d = {} N·s/m, f_c = {} N; force noise {} N, encoder {} m, seed {}",
            d.mass_kg,
            d.damping_ns_per_m,
            d.coulomb_n,
            ShortFloat(s.force_noise_n.unwrap_or(0.0)),
            ShortFloat(s.encoder_resolution_m.unwrap_or(0.0)),
            s.seed.unwrap_or(0)
        );
    }
    Ok(())
}
