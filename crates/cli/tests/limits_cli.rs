//! `limits` prints the values re-derived from Table 1 for the Omega.7 at 2 ms's values, and its JSON has exactly the documented keys.

mod support;
use support::*;

fn limits(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["limits", "--json"];
    a.extend_from_slice(args);
    let v = json(&a);
    assert_schema(&v);
    v
}

#[test]
fn reference_values_through_the_cli() {
    let v = limits(&[]);
    assert!(close(v["alpha_n_per_m"].as_f64().unwrap(), 452.80, 5e-3));
    assert!(close(v["condition2_limit_n_per_m"].as_f64().unwrap(), 454.0, 5e-3));
    assert!(close(v["vc_limit_n_per_m"].as_f64().unwrap(), 739.0, 1e-9));
    assert!(close(v["hprime_s"].as_f64().unwrap(), -0.001, 1e-12));
    let want = [-3.37, 195.3, 392.9, 587.0, 759.5];
    let got = v["rate_boundary"].as_array().unwrap();
    assert_eq!(got.len(), 5);
    for (p, w) in got.iter().zip(want) {
        assert!(close(p["max_rate_n_per_m_s"].as_f64().unwrap(), w, 5e-3), "{p} vs {w}");
    }
    for key in [
        "device",
        "period_s",
        "compensator",
        "hprime_s",
        "alpha_n_per_m",
        "condition2_limit_n_per_m",
        "vc_limit_n_per_m",
        "rate_boundary",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
}

#[test]
fn other_device_and_period_by_independent_formulas() {
    // Condition II: k < 2(b − m)/T; VC: 2b/T. α: upper root of 2(b − m − Tk/2)(k − ½) − 1 − m² = 0.
    let (m, b, t) = (0.1, 2.0, 0.001);
    let v = limits(&["--mass-kg", "0.1", "--damping-ns-per-m", "2", "--period-s", "0.001"]);
    assert!(close(
        v["condition2_limit_n_per_m"].as_f64().unwrap(),
        2.0 * (b - m) / t,
        1e-9
    ));
    assert!(close(v["vc_limit_n_per_m"].as_f64().unwrap(), 2.0 * b / t, 1e-9));
    let (qa, qb, qc) = (-t, 2.0 * (b - m) + t / 2.0, -(b - m) - 1.0 - m * m);
    let alpha = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    assert!(close(v["alpha_n_per_m"].as_f64().unwrap(), alpha, 1e-9));
}

#[test]
fn compensators_and_nulls() {
    // H'(0) = 0: nothing bounds α or condition II, which is "unbounded" (not null).
    let v = limits(&["--compensator", "foh"]);
    assert_eq!(v["alpha_n_per_m"], "unbounded");
    assert_eq!(v["condition2_limit_n_per_m"], "unbounded");
    assert_eq!(v["compensator"], "foh");
    let v = limits(&["--compensator", "foh-rounded"]);
    // docs/ERRATA.md item 3: (b − m)/|H'(0)| with H'(0) = −5.75e-3·T ≈ 39.5 kN/m.
    assert!(close(v["condition2_limit_n_per_m"].as_f64().unwrap(), 39.5e3, 2e-3));
    let v = limits(&["--stiffness", "500"]);
    assert!(v["rate_boundary"][0]["max_rate_n_per_m_s"].is_null());
    // Lists: comma-separated and repeated are the same.
    let a = limits(&["--stiffness-n-per-m", "100,200"]);
    let b = limits(&["--stiffness", "100", "--stiffness-n-per-m", "200"]);
    assert_eq!(a, b);
    assert_eq!(a["rate_boundary"].as_array().unwrap().len(), 2);
}

#[test]
fn weighted_has_its_own_keys_and_sampled_a_schema() {
    let v = limits(&["--certificate", "weighted", "--lambda-per-s", "1"]);
    // λ = 1: static (b − mλ)/(T/2) = 454 N/m (docs/CERTIFICATE.md).
    assert!(close(v["static_limit_n_per_m"].as_f64().unwrap(), 454.0, 1e-12));
    assert!(v["alpha_n_per_m"].is_null() && v["condition2_limit_n_per_m"].is_null());
    assert_eq!(v["lambda_per_s"], 1.0);
    let s = limits(&["--certificate", "sampled", "--stiffness-n-per-m", "100,300"]);
    assert_eq!(s["certificate"], "sampled");
    assert_eq!(s["rate_boundary"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_flags_exit_2_naming_the_value() {
    for (args, want) in [
        (&["--period-s", "0"][..], "--period-s"),
        (&["--period-s", "-1"][..], "--period-s"),
        (&["--mass-kg", "-1", "--damping-ns-per-m", "1"][..], "mass"),
        (&["--mass-kg", "1", "--damping-ns-per-m", "inf"][..], "damping"),
        (&["--stiffness", "nan"][..], "--stiffness"),
        (&["--compensator", "tustin"][..], "--compensator"),
        (&["--device-file", "/nonexistent/device.toml"][..], "--device-file"),
    ] {
        let out = bin().arg("limits").args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
