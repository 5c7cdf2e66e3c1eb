//! `haptic-iss zwidth`: the exact discrete-time stability boundary (Z-width, Colgate &
//! Brown 1994) of a linear spring–damper wall rendered through the loop of a registered
//! controller, beside the ISS limits α and condition II of the same loop (with its
//! delay) and `2b_d/T`. The computation is `haptic_iss_analysis::zwidth_report`.

use crate::args::{library_error, parse_controller_kind, CompensatorChoice, DeviceArgs, PeriodArgs};
use anyhow::Result;
use haptic_iss_analysis::zwidth_report::{
    check_damping_boundary, damping_boundary, hprime_for, loop_name, resolve_loop, zwidth, ZwidthReport, ZwidthRequest,
};
use haptic_iss_analysis::{VelocityEstimate, Wall, ZwidthLoop};
use haptic_iss_core::controllers::ControllerKind;
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;
use haptic_iss_core::{DeviceParams, IssModel, SamplingPeriod};
use haptic_iss_report::io::write_json;
use std::path::{Path, PathBuf};

/// Flags of `zwidth`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Controller whose loop renders the wall: passthrough, vc, c1, c3, c4 (the spring), c2, c3-foh, c4-foh (C(z) in the path)
    #[arg(long, value_parser = parse_controller_kind, default_value = "passthrough")]
    pub controller: ControllerKind,
    /// Compensator of c2, c3-foh, c4-foh (foh: exact FOH inverse, foh-rounded: the paper's) [default: foh]
    #[arg(long, value_enum)]
    pub compensator: Option<CompensatorChoice>,
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Virtual-coupling stiffness k_vc, N/m (vc only) [default: 0.995 × 2(b_d − |b_vc|)/T, as the core's VC]
    #[arg(long, allow_negative_numbers = true)]
    pub vc_stiffness_n_per_m: Option<f64>,
    /// Virtual-coupling damping b_vc, N·s/m (vc only) [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub vc_damping_ns_per_m: Option<f64>,
    /// Computation delay between sampling and force output, samples (0 to 50)
    #[arg(long, default_value_t = 0)]
    pub delay_samples: usize,
    /// Wall damping B of F = k·x + B·v̂, N·s/m (v̂: backward difference, or --velocity-filter-hz)
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping_ns_per_m: f64,
    /// Cut-off of the first-order low-pass on the wall's velocity estimate, Hz [default: none, raw backward difference]
    #[arg(long, allow_negative_numbers = true)]
    pub velocity_filter_hz: Option<f64>,
    /// Largest wall damping of the (k, b) boundary, N·s/m [default: 2·m_d/T + b_d, where it closes for pass-through]
    #[arg(long, allow_negative_numbers = true)]
    pub max_damping_ns_per_m: Option<f64>,
    /// Wall dampings of the boundary (2 to 2000)
    #[arg(long, default_value_t = 41)]
    pub damping_points: usize,
    /// Print the JSON record instead of text (files of --out are still written)
    #[arg(long)]
    pub json: bool,
    /// Write the (k, b) boundary (zwidth_<loop>.csv/.png/.svg) and the record (.json) into this directory
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The request's fields and the flags that set them (for error messages).
const FLAGS: [(&str, &[&str]); 9] = [
    ("vc_stiffness_n_per_m", &["--vc-stiffness-n-per-m"]),
    ("vc_damping_ns_per_m", &["--vc-damping-ns-per-m"]),
    ("wall_damping_ns_per_m", &["--wall-damping-ns-per-m"]),
    ("velocity_filter_hz", &["--velocity-filter-hz"]),
    ("max_damping_ns_per_m", &["--max-damping-ns-per-m"]),
    ("damping_points", &["--damping-points"]),
    ("delay_samples", &["--delay-samples"]),
    ("compensator", &["--compensator"]),
    ("controller", &["--controller"]),
];

/// The wall damper of `--wall-damping-ns-per-m` and `--velocity-filter-hz`.
pub fn wall_for(wall_damping_ns_per_m: f64, velocity_filter_hz: Option<f64>) -> Result<Wall> {
    Ok(Wall {
        damping_ns_per_m: wall_damping_ns_per_m,
        velocity: velocity_filter_hz.map_or(VelocityEstimate::BackwardDifference, |cutoff_hz| {
            VelocityEstimate::LowPass { cutoff_hz }
        }),
    })
}

impl Args {
    /// The library request of these flags.
    pub fn request(&self) -> Result<ZwidthRequest> {
        Ok(ZwidthRequest {
            device: self.device.resolve()?,
            period: self.period.resolve()?,
            controller: self.controller,
            compensator: self.compensator.map(CompensatorChoice::kind),
            vc_stiffness_n_per_m: self.vc_stiffness_n_per_m,
            vc_damping_ns_per_m: self.vc_damping_ns_per_m,
            delay_samples: self.delay_samples,
            wall: wall_for(self.wall_damping_ns_per_m, self.velocity_filter_hz)?,
        })
    }
}

/// The `(k, b)` boundary written by [`write_zwidth_outputs`] (`None`: stable up to the cap).
#[derive(Debug, Clone)]
pub struct BoundaryOutputs {
    pub wall_damping_ns_per_m: Vec<f64>,
    pub max_stiffness_n_per_m: Vec<Option<f64>>,
    pub files: Vec<PathBuf>,
}

/// Computes the `(k, b)` boundary for `b` in `[0, max_damping]` (`damping_points` values) and writes
/// `zwidth_<name>.csv` (`wall_damping_ns_per_m, max_stiffness_n_per_m`; empty = stable up to the cap),
/// `.png` and `.svg` into `dir`, with the ISS limits α and condition II at b = 0 drawn for reference.
#[allow(clippy::too_many_arguments)]
pub fn write_zwidth_outputs(
    dir: &Path,
    name: &str,
    device: &DeviceParams,
    period: SamplingPeriod,
    loop_kind: &ZwidthLoop,
    velocity: VelocityEstimate,
    delay_samples: usize,
    max_damping_ns_per_m: f64,
    damping_points: usize,
) -> Result<BoundaryOutputs> {
    let b = damping_boundary(
        device,
        period,
        loop_kind,
        velocity,
        delay_samples,
        max_damping_ns_per_m,
        damping_points,
    )
    .map_err(|e| library_error(e, &FLAGS))?;
    let iss = IssModel::new(*device, period, hprime_for(loop_kind, period, delay_samples))?;
    let files = haptic_iss_report::zwidth::write_boundary_files(
        dir,
        name,
        device,
        period,
        &iss,
        &b,
        delay_samples,
        max_damping_ns_per_m,
    )?;
    Ok(BoundaryOutputs {
        max_stiffness_n_per_m: b
            .max_stiffness_n_per_m
            .iter()
            .map(|k| k.is_finite().then_some(*k))
            .collect(),
        wall_damping_ns_per_m: b.wall_damping_ns_per_m,
        files,
    })
}

fn opt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.2}"),
        Some(_) => "unbounded".into(),
        None => "none".into(),
    }
}

/// [`opt`] with the unit on numbers only ("452.80 N/m", "unbounded", "none").
fn opt_n_per_m(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.2} N/m"),
        _ => opt(v),
    }
}

/// Human-readable report.
pub fn render_text(r: &ZwidthReport, files: &[PathBuf]) -> String {
    let d = &r.device;
    let mut s = format!(
        "device: m_d = {} kg, b_d = {} N·s/m (Coulomb friction ignored: linear loop); T = {} s; delay {} samples\n",
        d.mass_kg, d.damping_ns_per_m, r.period_s, r.delay_samples
    );
    let what = match r.compensator {
        "none" => r.controller.to_string(),
        c => format!("{} with C(z) = {c}", r.controller),
    };
    let estimate = r.velocity_filter_hz.map_or_else(
        || "backward difference".into(),
        |f| format!("backward difference through a {} Hz low-pass", ShortFloat(f)),
    );
    let k = r.max_stiffness_n_per_m;
    let cap = if k.is_finite() {
        String::new()
    } else {
        format!(" (stable up to the search cap {:.0e} N/m)", r.search_cap_n_per_m)
    };
    s += &format!(
        "{what}: max stable stiffness at b = {} N·s/m ({estimate}): {}{cap}\n",
        ShortFloat(r.wall_damping_ns_per_m),
        opt_n_per_m(Some(k))
    );
    s += &if r.delay_samples > MAX_CERTIFIED_DELAY_SAMPLES {
        format!(
            "ISS: H'(0) = {:.4e} s, no certificate beyond {MAX_CERTIFIED_DELAY_SAMPLES} samples of delay; 2b_d/T = {:.2} N/m\n\n",
            r.hprime_s, r.two_bd_over_t_n_per_m
        )
    } else {
        format!(
            "ISS: H'(0) = {:.4e} s, alpha = {}, condition II = {}; 2b_d/T = {:.2} N/m\n\n",
            r.hprime_s,
            opt_n_per_m(r.iss_alpha_n_per_m),
            opt_n_per_m(r.iss_condition2_limit_n_per_m),
            r.two_bd_over_t_n_per_m
        )
    };
    s += "controller       delay  Z-width k_max [N/m]  ISS alpha [N/m]  ISS cond. II [N/m]  H'(0)/T\n";
    for row in &r.table {
        let k = row.max_stiffness_n_per_m;
        let k = if k.is_finite() {
            format!("{k:.2}")
        } else {
            format!("> {:.0e}", r.search_cap_n_per_m)
        };
        s += &format!(
            "{:<16} {:>5}  {:>19}  {:>15}  {:>18}  {:>8.4}\n",
            row.controller,
            row.delay_samples,
            k,
            opt(row.iss_alpha_n_per_m),
            opt(row.iss_condition2_limit_n_per_m),
            row.hprime_s / r.period_s
        );
    }
    for f in files {
        s += &format!("wrote {}\n", f.display());
    }
    s
}

/// Runs `zwidth`.
pub fn run(args: &Args) -> Result<()> {
    let req = args.request()?;
    let (lp, comp, _) = resolve_loop(&req).map_err(|e| library_error(e, &FLAGS))?;
    let max_b = args
        .max_damping_ns_per_m
        .unwrap_or(2.0 * req.device.mass_kg() / req.period.seconds() + req.device.damping_ns_per_m());
    // Checked up front, so that they are refused even without --out (where they are used).
    check_damping_boundary(max_b, args.damping_points).map_err(|e| library_error(e, &FLAGS))?;
    let report = zwidth(&req).map_err(|e| library_error(e, &FLAGS))?;
    let mut files = Vec::new();
    if let Some(dir) = &args.out {
        let name = loop_name(&lp, comp);
        let v = req.wall.velocity;
        let out = write_zwidth_outputs(
            dir,
            &name,
            &req.device,
            req.period,
            &lp,
            v,
            req.delay_samples,
            max_b,
            args.damping_points,
        )?;
        files = out.files;
        let json = dir.join(format!("zwidth_{name}.json"));
        write_json(&json, &report)?;
        files.push(json);
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", render_text(&report, &files));
    }
    Ok(())
}
