//! `haptic-iss c2d`: discretize a continuous transfer function (paper Table 2).
//! The record is `haptic_iss_analysis::c2d_report::c2d_report`'s. Default model: the Padé sampler/hold `1/(T/2·s + 1)`.

use crate::args::PeriodArgs;
use crate::error::InputError;
use anyhow::Result;
use clap::ValueEnum;
pub use haptic_iss_analysis::c2d_report::{c2d_report, C2dReport, ComplexJson};
use haptic_iss_analysis::{AnalysisError, Method, TransferFunction};
use haptic_iss_core::error::ShortFloat;

/// Discretization method (as `scipy.signal.cont2discrete` / MATLAB `c2d`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Zero-order hold (step invariance)
    Zoh,
    /// First-order (triangle) hold (ramp invariance)
    Foh,
    /// Bilinear transform, optionally prewarped (--prewarp-hz)
    Tustin,
    /// Impulse invariance scaled by T
    Impulse,
    /// Zero-pole matching, DC gain matched
    Matched,
}

impl MethodArg {
    /// The analysis method.
    pub fn method(self, prewarp_hz: Option<f64>) -> Method {
        match self {
            MethodArg::Zoh => Method::Zoh,
            MethodArg::Foh => Method::Foh,
            MethodArg::Tustin => Method::Tustin { prewarp_hz },
            MethodArg::Impulse => Method::Impulse,
            MethodArg::Matched => Method::Matched,
        }
    }
}

/// Flags of `c2d`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Discretization method
    #[arg(long, value_enum)]
    pub method: MethodArg,
    #[command(flatten)]
    pub period: PeriodArgs,
    /// Numerator of G(s), descending powers of s (space or comma separated) [default: Padé model 1]
    #[arg(long, num_args = 1.., value_delimiter = ',', allow_negative_numbers = true, requires = "den")]
    pub num: Vec<f64>,
    /// Denominator of G(s), descending powers of s [default: Padé model T/2, 1]
    #[arg(long, num_args = 1.., value_delimiter = ',', allow_negative_numbers = true, requires = "num")]
    pub den: Vec<f64>,
    /// Tustin prewarp frequency, Hz (below the Nyquist frequency 1/(2T))
    #[arg(long, allow_negative_numbers = true)]
    pub prewarp_hz: Option<f64>,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
}

/// Turns an analysis error into an input error (exit 2) unless it is a numerical failure.
pub fn analysis_error(context: &str, e: AnalysisError) -> anyhow::Error {
    match e {
        AnalysisError::Numerical(_) => anyhow::anyhow!("{context}: {e}"),
        _ => InputError::new(format!("{context}: {e}")).into(),
    }
}

/// Discretizes `model` (the Padé sampler/hold when `None`).
pub fn compute(
    model: Option<(&[f64], &[f64])>,
    period_s: f64,
    method: MethodArg,
    prewarp_hz: Option<f64>,
) -> Result<C2dReport> {
    if let Some(f) = prewarp_hz {
        if method != MethodArg::Tustin {
            let name = method
                .to_possible_value()
                .map_or_else(String::new, |v| v.get_name().to_string());
            crate::input_error!(
                "--prewarp-hz = {} is invalid with --method {name}, expected --method tustin",
                haptic_iss_core::error::ShortFloat(f)
            );
        }
    }
    let tf = match model {
        Some((num, den)) => Some(TransferFunction::new(num, den).map_err(|e| analysis_error("--num/--den", e))?),
        None => None,
    };
    c2d_report(tf.as_ref(), period_s, method.method(prewarp_hz))
        .map_err(|e| crate::args::library_error(e, &[("prewarp_hz", &["--prewarp-hz"])]))
}

/// Runs `c2d`.
pub fn run(args: &Args) -> Result<()> {
    let period = args.period.resolve()?;
    let model = if args.num.is_empty() {
        None
    } else {
        Some((args.num.as_slice(), args.den.as_slice()))
    };
    let r = compute(model, period.seconds(), args.method, args.prewarp_hz)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        print!("{}", render_text(&r));
    }
    Ok(())
}

/// `a₀xⁿ + … + aₙ` as text in variable `var`.
pub fn poly_text(p: &[f64], var: &str) -> String {
    let n = p.len().saturating_sub(1);
    let mut terms = Vec::new();
    for (i, &c) in p.iter().enumerate() {
        if c == 0.0 {
            continue;
        }
        let power = n - i;
        let mag = c.abs();
        let coef = if power > 0 && (mag - 1.0).abs() < 1e-15 {
            String::new()
        } else {
            format!("{}", ShortFloat(round_sig(mag)))
        };
        let body = match power {
            0 => coef,
            1 => format!("{coef}{}{var}", if coef.is_empty() { "" } else { " " }),
            _ => format!("{coef}{}{var}^{power}", if coef.is_empty() { "" } else { " " }),
        };
        let sign = if c < 0.0 { "-" } else { "+" };
        terms.push((sign, body));
    }
    if terms.is_empty() {
        return "0".into();
    }
    let mut s = String::new();
    for (i, (sign, body)) in terms.iter().enumerate() {
        if i == 0 {
            if *sign == "-" {
                s.push('-');
            }
        } else {
            s += &format!(" {sign} ");
        }
        s += body;
    }
    s
}

/// Five significant digits for display.
fn round_sig(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 5 - 1 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

/// Human-readable report.
pub fn render_text(r: &C2dReport) -> String {
    let mut s = String::new();
    s += &format!(
        "G(s) = ({}) / ({})\n",
        poly_text(&r.model_num, "s"),
        poly_text(&r.model_den, "s")
    );
    s += &format!("method {}, T = {} s", r.method, r.period_s);
    if let Some(f) = r.prewarp_hz {
        s += &format!(", prewarp at {f} Hz");
    }
    s += "\n";
    s += &format!("H(z) = ({}) / ({})\n", poly_text(&r.num, "z"), poly_text(&r.den, "z"));
    s += &format!("num (descending z): {:?}\nden (descending z): {:?}\n", r.num, r.den);
    let fmt = |v: &[ComplexJson]| {
        v.iter()
            .map(|[re, im]| {
                if *im == 0.0 {
                    format!("{re:.6}")
                } else {
                    format!("{re:.6}{im:+.6}j")
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    s += &format!(
        "poles: [{}]  zeros: [{}]  DC gain: {:.6}\n",
        fmt(&r.poles),
        fmt(&r.zeros),
        r.dc_gain
    );
    s += &format!(
        "inverse 1/H(z): {}, {}\n",
        if r.inverse_causal { "causal" } else { "non-causal" },
        match r.inverse_stable {
            Some(true) => "stable",
            Some(false) => "not stable",
            None => "does not exist",
        }
    );
    if let (Some(h0), Some(h1), Some(h2)) = (r.inverse_hold_dc_gain, r.inverse_hprime_s, r.inverse_hsecond_s2) {
        s += &format!(
            "with C = 1/H(z): H(0) = {h0:.6}, H'(0) = {h1:.6e} s ({:.4e}·T), H''(0) = {h2:.6e} s²\n",
            h1 / r.period_s
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_text() {
        assert_eq!(poly_text(&[0.56767, 0.297], "z"), "0.56767 z + 0.297");
        assert_eq!(poly_text(&[1.0, -0.1353352832], "z"), "z - 0.13534");
        assert_eq!(poly_text(&[2.0, 0.0], "z"), "2 z");
        assert_eq!(poly_text(&[-1.0, 0.0, 3.0], "s"), "-s^2 + 3");
        // Short form outside [1e-4, 1e16) (1e59 printed 60 digits).
        assert_eq!(poly_text(&[1.0, 3.0, 1e59], "s"), "s^2 + 3 s + 1e59");
        assert_eq!(poly_text(&[2.5e-7, 1.0], "z"), "2.5e-7 z + 1");
    }
}
