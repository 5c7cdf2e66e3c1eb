//! `haptic-iss budget`: the largest virtual-wall stiffness of a device under every
//! published passivity and stability condition, the exact Z-width and the ISS
//! certificates, and a recommended cap. The criteria are computed by
//! `haptic_iss_analysis::budget`; this file parses, calls it and renders.

use crate::args::{library_error, CompensatorChoice, DeviceArgs, PeriodArgs};
use crate::cmd::zwidth::wall_for;
use anyhow::Result;
use haptic_iss_analysis::budget::{stiffness_budget, Budget, BudgetInput};
use haptic_iss_analysis::{Criterion, CriterionKind};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::sampled::MAX_CERTIFIED_DELAY_SAMPLES;

/// Flags of `budget`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Computation delay between sampling and force output, samples (0 to 50; the
    /// certificates up to 4)
    #[arg(long, default_value_t = 0)]
    pub delay_samples: usize,
    /// Compensator C(z) in the force path (foh: exact FOH inverse, foh-rounded: the paper's coefficients)
    #[arg(long, value_enum, default_value_t = CompensatorChoice::None)]
    pub compensator: CompensatorChoice,
    /// Wall damping B of F = k·x + B·v̂, N·s/m
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping_ns_per_m: f64,
    /// Cut-off of the first-order low-pass on the wall's velocity estimate, Hz [default: none]
    #[arg(long, allow_negative_numbers = true)]
    pub velocity_filter_hz: Option<f64>,
    /// Encoder quantum Δ, m (0: no quantization)
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub encoder_quantum_m: f64,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
}

/// The request's fields and the flags that set them (for error messages).
const FLAGS: [(&str, &[&str]); 4] = [
    ("wall_damping_ns_per_m", &["--wall-damping-ns-per-m"]),
    ("velocity_filter_hz", &["--velocity-filter-hz"]),
    ("encoder_quantum_m", &["--encoder-quantum-m"]),
    ("delay_samples", &["--delay-samples"]),
];

/// Validates the flags and computes the budget.
pub fn compute(args: &Args) -> Result<Budget> {
    let device = args.device.resolve()?;
    let period = args.period.resolve()?;
    let input = BudgetInput {
        device,
        period,
        delay_samples: args.delay_samples,
        compensator: args.compensator.compensator(),
        wall: wall_for(args.wall_damping_ns_per_m, args.velocity_filter_hz)?,
        encoder_quantum_m: args.encoder_quantum_m,
    };
    stiffness_budget(&input).map_err(|e| library_error(e, &FLAGS))
}

fn kind_name(k: CriterionKind) -> &'static str {
    match k {
        CriterionKind::Passivity => "passivity",
        CriterionKind::Stability => "stability",
        CriterionKind::Certificate => "certificate",
    }
}

fn stiffness(v: Option<f64>) -> String {
    v.map_or_else(|| "no limit".into(), |k| format!("{k:.2}"))
}

/// Human-readable table.
pub fn render_text(b: &Budget) -> String {
    let mut s = format!(
        "device: m_d = {} kg, b_d = {} N·s/m, f_c = {} N; T = {} s; delay {} samples; compensator: {}\n",
        b.mass_kg, b.damping_ns_per_m, b.coulomb_n, b.period_s, b.delay_samples, b.compensator
    );
    s += &format!(
        "wall damping B = {} N·s/m ({}); encoder quantum {} m; H'(0) = {:.4e} s\n\n",
        ShortFloat(b.wall_damping_ns_per_m),
        b.velocity_filter_hz.map_or_else(
            || "backward difference".into(),
            |f| format!("{} Hz low-pass", ShortFloat(f))
        ),
        ShortFloat(b.encoder_quantum_m),
        b.hprime_s
    );
    // The free-text condition last, so that a long one does not push the columns apart.
    let ignores = |c: &Criterion| {
        if c.ignores.is_empty() {
            "-".into()
        } else {
            c.ignores.join(", ")
        }
    };
    let width = |f: &dyn Fn(&Criterion) -> String, title: &str| {
        b.criteria
            .iter()
            .map(|c| f(c).chars().count())
            .fold(title.len(), usize::max)
    };
    let name_w = width(&|c| c.criterion.to_string(), "criterion");
    let ignores_w = width(&ignores, "ignores");
    s += &format!(
        "{:<name_w$} {:<11} {:>14}  {:<ignores_w$}  {}\n",
        "criterion", "kind", "max k [N/m]", "ignores", "condition"
    );
    for c in &b.criteria {
        s += &format!(
            "{:<name_w$} {:<11} {:>14}  {:<ignores_w$}  {}\n",
            c.criterion,
            kind_name(c.kind),
            stiffness(c.max_stiffness_n_per_m),
            ignores(c),
            c.condition,
        );
    }
    let rec = &b.recommended;
    s += &match (rec.criterion, rec.max_stiffness_n_per_m) {
        (Some(name), Some(k)) => format!(
            "\nrecommended cap: {k:.2} N/m ({name}){}\n",
            rec.margin_to_exact_zwidth.map_or_else(String::new, |m| format!(
                ", {:.1} % below the exact Z-width",
                100.0 * m / (1.0 + m)
            ))
        ),
        _ if b.delay_samples > MAX_CERTIFIED_DELAY_SAMPLES => format!(
            "\nrecommended cap: none (the certificates cover at most {MAX_CERTIFIED_DELAY_SAMPLES} samples of delay)\n"
        ),
        _ => "\nrecommended cap: none (no certificate lies below the exact Z-width of this loop)\n".into(),
    };
    s
}

/// Runs `budget`.
pub fn run(args: &Args) -> Result<()> {
    let r = compute(args)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        print!("{}", render_text(&r));
    }
    Ok(())
}
