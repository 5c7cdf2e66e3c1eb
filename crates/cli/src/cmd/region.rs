//! `haptic-iss region`: conditions I–IV of Table 1 on a `(k, k̇)` grid (paper Figs 12
//! and 13) as CSV and heat maps, one per condition and one for the ISS region, with the
//! rate boundary g/h, α and the condition-II limit drawn on top; with `--certificate
//! weighted` also the weighted regions over the paper's and the exact Z-width, with
//! `--certificate sampled` also the sampled-loop certificate's rate range
//! (docs/CERTIFICATE.md). The computation is `haptic_iss_analysis::region::region`.

use crate::args::{library_error, CompensatorChoice, DeviceArgs, PeriodArgs};
use crate::cmd::limits::{BoundaryFormArg, CertificateChoice};
pub use haptic_iss_analysis::region::{compute_region, Grid};
use haptic_iss_analysis::region::{region, Region, RegionRequest, RegionSummary};
use haptic_iss_core::{DeviceParams, RateBoundaryForm, SamplingPeriod};
use std::path::{Path, PathBuf};

/// Flags of `region`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Compensator C(z) in the force path
    #[arg(long, value_enum, default_value_t = CompensatorChoice::None)]
    pub compensator: CompensatorChoice,
    /// Computation delay between sampling and force output, samples (0 to 4): H'(0) − D·T
    #[arg(long = "delay-samples", value_name = "D", default_value_t = 0)]
    pub delay_samples: usize,
    /// Smallest stiffness of the grid, N/m [default: 0]
    #[arg(long = "k-min-n-per-m", alias = "k-min", allow_negative_numbers = true)]
    pub k_min: Option<f64>,
    /// Largest stiffness, N/m [default: 600 without compensator (Fig 12), 15000 with (Fig 13); weighted/sampled: at least 1.1 × the Z-width]
    #[arg(long = "k-max-n-per-m", alias = "k-max", allow_negative_numbers = true)]
    pub k_max: Option<f64>,
    /// Smallest stiffness rate, N/(m·s) [default: −2000 (Fig 12) / −40000 (Fig 13)]
    #[arg(long = "rate-min-n-per-m-s", alias = "rate-min", allow_negative_numbers = true)]
    pub rate_min: Option<f64>,
    /// Largest stiffness rate, N/(m·s) [default: 2000 (Fig 12) / 40000 (Fig 13)]
    #[arg(long = "rate-max-n-per-m-s", alias = "rate-max", allow_negative_numbers = true)]
    pub rate_max: Option<f64>,
    /// Grid cells along each axis (2 to 4000)
    #[arg(long, default_value_t = 300)]
    pub resolution: usize,
    /// Rate-boundary form of the overlay curve
    #[arg(long, value_enum, default_value_t = BoundaryFormArg::Exact)]
    pub boundary: BoundaryFormArg,
    /// Output directory
    #[arg(long, default_value = "out/region")]
    pub out: PathBuf,
    /// Certificate: paper (Figs 12/13); weighted: also the weighted regions and the Z-width
    /// (region_<comp>_weighted.*); sampled: also the sampled loop's rate range (region_<comp>_sampled.*)
    #[arg(long, value_enum, default_value_t = CertificateChoice::Paper)]
    pub certificate: CertificateChoice,
    /// Weight λ of the weighted region, 1/s (> 0) [default: C3's λ = 0.05·b_d/m_d]
    #[arg(long = "lambda-per-s", value_name = "L", allow_negative_numbers = true)]
    pub lambda_per_s: Option<f64>,
    /// Print the JSON record instead of the text summary (files are still written)
    #[arg(long)]
    pub json: bool,
}

/// The request's fields and the flags that set them (for error messages).
const FLAGS: [(&str, &[&str]); 7] = [
    ("k_min_n_per_m", &["--k-min-n-per-m", "--k-min"]),
    ("k_max_n_per_m", &["--k-max-n-per-m", "--k-max"]),
    ("rate_min_n_per_m_s", &["--rate-min-n-per-m-s", "--rate-min"]),
    ("rate_max_n_per_m_s", &["--rate-max-n-per-m-s", "--rate-max"]),
    ("resolution", &["--resolution"]),
    ("lambda_per_s", &["--lambda-per-s"]),
    ("delay_samples", &["--delay-samples"]),
];

/// The paper's maps of one loop on a given grid (for `reproduce`).
#[derive(Debug, Clone, Copy)]
pub struct RegionOptions {
    pub device: DeviceParams,
    pub period: SamplingPeriod,
    pub compensator: CompensatorChoice,
    pub grid: Grid,
    pub boundary_form: RateBoundaryForm,
}

/// What was computed and written.
#[derive(Debug, Clone)]
pub struct RegionOutputs {
    pub summary: RegionSummary,
    pub iss_fraction: f64,
    pub alpha_n_per_m: Option<f64>,
    pub condition2_limit_n_per_m: Option<f64>,
    pub files: Vec<PathBuf>,
}

/// Computes the paper's maps of `opts` and writes them into `dir`.
pub fn write_region_outputs(dir: &Path, opts: &RegionOptions) -> anyhow::Result<RegionOutputs> {
    let g = opts.grid;
    let req = RegionRequest {
        device: opts.device,
        period: opts.period,
        compensator: opts.compensator.loop_compensator(),
        k_min_n_per_m: Some(g.k_range.0),
        k_max_n_per_m: Some(g.k_range.1),
        rate_min_n_per_m_s: Some(g.rate_range.0),
        rate_max_n_per_m_s: Some(g.rate_range.1),
        resolution: g.nk,
        boundary: opts.boundary_form,
        ..RegionRequest::default()
    };
    let r = region(&req).map_err(|e| library_error(e, &FLAGS))?;
    write_outputs(dir, &r, opts.compensator)
}

fn write_outputs(dir: &Path, r: &Region, comp: CompensatorChoice) -> anyhow::Result<RegionOutputs> {
    let files = haptic_iss_report::region::write_region_files(dir, r, comp.as_str())?;
    let s = &r.summary;
    Ok(RegionOutputs {
        summary: s.clone(),
        iss_fraction: s.iss_fraction,
        alpha_n_per_m: s.alpha_n_per_m,
        condition2_limit_n_per_m: s.condition2_limit_n_per_m,
        files,
    })
}

/// Runs `region`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let req = RegionRequest {
        device: args.device.resolve()?,
        period: args.period.resolve()?,
        compensator: args.compensator.loop_compensator(),
        delay_samples: args.delay_samples,
        k_min_n_per_m: args.k_min,
        k_max_n_per_m: args.k_max,
        rate_min_n_per_m_s: args.rate_min,
        rate_max_n_per_m_s: args.rate_max,
        resolution: args.resolution,
        boundary: args.boundary.into(),
        certificate: args.certificate.certificate(),
        lambda_per_s: args.lambda_per_s,
    };
    let r = region(&req).map_err(|e| library_error(e, &FLAGS))?;
    let out = write_outputs(&args.out, &r, args.compensator)?;
    if args.json {
        println!("{}", serde_json::to_string(&out.summary)?);
        return Ok(());
    }
    let n = |v: Option<f64>| match v {
        Some(a) if a.is_finite() => format!("{a:.2} N/m"),
        Some(_) => "unbounded".into(),
        None => "none".into(),
    };
    let s = &out.summary;
    if let Some(w) = &s.weighted {
        println!(
            "weighted (lambda = {:.4} 1/s): static limit {}, envelope {}, exact Z-width {}; grid covered: paper {:.1} %, weighted {:.1} %, envelope {:.1} %",
            w.lambda_per_s,
            n(w.static_limit_n_per_m),
            n(w.envelope_static_limit_n_per_m),
            n(s.zwidth_n_per_m),
            100.0 * w.paper_fraction,
            100.0 * w.weighted_fraction,
            100.0 * w.envelope_fraction,
        );
    }
    if let Some(k) = s.sampled_static_limit_n_per_m {
        println!(
            "sampled loop: static limit {} (exact Z-width {})",
            n(Some(k)),
            n(s.zwidth_n_per_m)
        );
    }
    println!(
        "ISS region ({}): {:.1} % of the grid; alpha = {}, condition-II limit = {}",
        s.compensator,
        100.0 * s.iss_fraction,
        n(s.alpha_n_per_m),
        n(s.condition2_limit_n_per_m),
    );
    for f in &out.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
