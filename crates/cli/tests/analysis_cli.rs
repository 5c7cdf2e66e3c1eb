//! Integration tests of `c2d`, `bode` and `zwidth` through the real binary.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

mod support;
use support::*;

use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hiss-analysis-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn c2d_reproduces_table2_to_four_decimals() {
    // paper Table 2 (T = 2 ms, model 1/(T/2·s + 1)).
    let table: [(&str, &[f64], &[f64]); 5] = [
        ("zoh", &[0.86466], &[1.0, -0.13534]),
        ("foh", &[0.56767, 0.29700], &[1.0, -0.13534]),
        ("tustin", &[0.5, 0.5], &[1.0, 0.0]),
        ("impulse", &[2.0, 0.0], &[1.0, -0.13534]),
        ("matched", &[0.86466], &[1.0, -0.13534]),
    ];
    for (method, num, den) in table {
        let v = json(&["c2d", "--method", method, "--json"]);
        assert_schema(&v);
        assert_eq!(v["method"], method);
        assert_eq!(v["period_s"].as_f64().unwrap(), 0.002);
        let (n, d) = (floats(&v["num"]), floats(&v["den"]));
        assert_eq!(n.len(), num.len(), "{method}: {n:?}");
        assert_eq!(d.len(), den.len(), "{method}: {d:?}");
        for (a, b) in n.iter().zip(num).chain(d.iter().zip(den)) {
            assert!((a - b).abs() < 5e-5, "{method}: {a} vs {b}");
        }
    }
}

#[test]
fn c2d_user_model_and_other_period() {
    // 5/(s + 5) at T = 0.1 s with ZOH: pole e^{−0.5}, gain 1 − e^{−0.5}.
    let v = json(&[
        "c2d",
        "--method",
        "zoh",
        "--period-s",
        "0.1",
        "--num",
        "5",
        "--den",
        "1",
        "5",
        "--json",
    ]);
    let e = (-0.5f64).exp();
    assert!((floats(&v["den"])[1] + e).abs() < 1e-12);
    assert!((floats(&v["num"])[0] - (1.0 - e)).abs() < 1e-12);
    // Comma-separated coefficients and a second-order model with a prewarped Tustin map.
    let v = json(&[
        "c2d",
        "--method",
        "tustin",
        "--prewarp-hz",
        "10",
        "--num",
        "1",
        "--den",
        "1,2,100",
        "--json",
    ]);
    assert_eq!(floats(&v["den"]).len(), 3);
    assert_eq!(v["prewarp_hz"].as_f64(), Some(10.0));
    // Text output names the method and prints H(z).
    let out = run(&["c2d", "--method", "foh"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("H(z) = (0.56767 z + 0.297) / (z - 0.13534)"), "{text}");
    assert!(text.contains("causal, stable"), "{text}");
}

#[test]
fn c2d_rejects_bad_input_with_exit_2() {
    fails_with_input_error(&["c2d", "--method", "zoh", "--num", "1", "--den", "0"], "denominator");
    fails_with_input_error(
        &["c2d", "--method", "zoh", "--num", "1", "0", "0", "--den", "1", "1"],
        "improper",
    );
    fails_with_input_error(
        &["c2d", "--method", "zoh", "--num", "nan", "--den", "1", "1"],
        "numerator",
    );
    fails_with_input_error(&["c2d", "--method", "zoh", "--period-s", "-0.002"], "--period-s");
    fails_with_input_error(&["c2d", "--method", "zoh", "--prewarp-hz", "5"], "--prewarp-hz = 5");
    fails_with_input_error(
        &["c2d", "--method", "tustin", "--prewarp-hz", "400"],
        "--prewarp-hz = 400",
    );
    fails_with_input_error(
        &["c2d", "--method", "impulse", "--num", "1", "0", "--den", "1", "1"],
        "strictly proper",
    );
    // clap usage errors also exit 2.
    assert_eq!(run(&["c2d", "--method", "euler"]).status.code(), Some(2));
    assert_eq!(run(&["c2d", "--method", "zoh", "--num", "1"]).status.code(), Some(2));
}

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect())
        .collect();
    (header, rows)
}

#[test]
fn bode_writes_fig6_and_fig8() {
    let dir = temp_dir("bode");
    let out = run(&["bode", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "fig6_bode.csv",
        "fig6_bode.png",
        "fig6_bode.svg",
        "fig8_bode.csv",
        "fig8_bode.png",
        "fig8_bode.svg",
        "bode_summary.json",
    ] {
        let p = dir.join(f);
        let bytes = std::fs::read(&p).unwrap_or_else(|_| panic!("missing {}", p.display()));
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        if f.ends_with(".svg") {
            assert!(String::from_utf8_lossy(&bytes).contains("<svg"));
        }
    }
    let (header, rows) = read_csv(&dir.join("fig6_bode.csv"));
    assert_eq!(header[0], "frequency_hz");
    assert_eq!(header.len(), 1 + 2 * 7, "{header:?}");
    // Exact sampler+ZOH at the last frequency f: |sinc(ωT/2)| and phase −ωT/2 (independent closed form).
    let last = rows.last().unwrap();
    let f = last[0];
    let x = std::f64::consts::PI * f * 0.002;
    assert!((f - 0.99 * 250.0).abs() < 1e-9);
    assert!((last[1] - 20.0 * (x.sin() / x).log10()).abs() < 1e-9);
    assert!((last[2] + x.to_degrees()).abs() < 1e-9);
    // Summary: exact FOH inverse, H'(0) = 0, and Table 2 inside.
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("bode_summary.json")).unwrap()).unwrap();
    assert_schema(&s);
    assert!(s["hprime_s"].as_f64().unwrap().abs() < 1e-15);
    assert_eq!(s["table2"].as_array().unwrap().len(), 5);
    // The rounded compensator: H'(0) = −5.75e-3·T (docs/ERRATA.md item 3).
    let dir2 = temp_dir("bode-rounded");
    let out = run(&["bode", "--compensator", "foh-rounded", "--out", dir2.to_str().unwrap()]);
    assert!(out.status.success());
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(dir2.join("bode_summary.json")).unwrap()).unwrap();
    let r = s["hprime_over_t"].as_f64().unwrap();
    assert!((r + 5.75e-3).abs() < 5e-6, "{r}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

/// A long period (Nyquist at or below the usual 1 Hz start) still gets its two decades up
/// to 99 % of Nyquist (it used to fail with "stop_hz = 0.99 is invalid").
#[test]
fn bode_at_a_long_period_spans_two_decades_below_nyquist() {
    for t in [0.5, 1.99] {
        let dir = temp_dir(&format!("bode-long-{t}"));
        let out = run(&["bode", "--period-s", &t.to_string(), "--out", dir.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "T = {t}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let csv = std::fs::read_to_string(dir.join("fig6_bode.csv")).unwrap();
        let f: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        let stop = 0.99 * 0.5 / t;
        assert!(
            (f[f.len() - 1] - stop).abs() < 1e-12 * stop,
            "T = {t}: last {}",
            f[f.len() - 1]
        );
        assert!((f[0] - 0.01 * stop).abs() < 1e-12 * stop, "T = {t}: first {}", f[0]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn zwidth_passthrough_json_beside_iss_limits() {
    let v = json(&["zwidth", "--controller", "passthrough", "--json"]);
    // Jury closed form for the Omega.7 at 2 ms: b_d(1 − E)/(τ(1 − E) − TE).
    let (m, b, t) = (0.285f64, 0.739f64, 0.002f64);
    let tau = m / b;
    let e = (-t / tau).exp();
    let want = b * (1.0 - e) / (tau * (1.0 - e) - t * e);
    let k = v["max_stiffness_n_per_m"].as_f64().unwrap();
    assert!((k - want).abs() < 1e-6 * want, "{k} vs {want}");
    assert!((v["two_bd_over_t_n_per_m"].as_f64().unwrap() - 739.0).abs() < 1e-9);
    assert!((v["iss_alpha_n_per_m"].as_f64().unwrap() - 452.80).abs() < 0.01);
    assert!((v["iss_condition2_limit_n_per_m"].as_f64().unwrap() - 454.0).abs() < 1e-6);
    assert_eq!(v["table"].as_array().unwrap().len(), 8);
}

#[test]
fn zwidth_vc_and_c2() {
    // The core's default coupling (0.995 of 2b_d/T) is passive: stable for every wall, null.
    let v = json(&["zwidth", "--controller", "vc", "--json"]);
    assert_schema(&v);
    assert_eq!(v["max_stiffness_n_per_m"], "unbounded");
    assert_eq!(v["compensator"], "none");
    assert!((v["vc_stiffness_n_per_m"].as_f64().unwrap() - 0.995 * 739.0).abs() < 1e-6);
    // Rounded C(z): H'(0) = −5.75e-3·T makes condition II bind near 39.5 kN/m (docs/ERRATA.md item 3).
    let v = json(&["zwidth", "--controller", "c2", "--compensator", "foh-rounded", "--json"]);
    let c2 = v["iss_condition2_limit_n_per_m"].as_f64().unwrap();
    assert!((c2 - 39_498.0).abs() < 1.0, "{c2}");
    let k = v["max_stiffness_n_per_m"].as_f64().unwrap();
    assert!(k > 739.0, "the compensator must widen the Z-width, got {k}");
    // Exact inverse: no ISS static limit.
    let v = json(&["zwidth", "--controller", "c2", "--json"]);
    assert_eq!(v["iss_alpha_n_per_m"], "unbounded");
    assert_eq!(v["compensator"], "foh");
}

#[test]
fn zwidth_writes_the_boundary() {
    let dir = temp_dir("zwidth");
    let out = run(&[
        "zwidth",
        "--controller",
        "passthrough",
        "--damping-points",
        "4",
        "--max-damping-ns-per-m",
        "0.3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("zwidth_passthrough.csv"));
    assert_eq!(header, vec!["wall_damping_ns_per_m", "max_stiffness_n_per_m"]);
    assert_eq!(rows.len(), 4);
    // To first order k_max = 2(b_d + b)/T for small b (backward-difference wall damping adds to b_d).
    for r in &rows {
        let want = 2.0 * (0.739 + r[0]) / 0.002;
        assert!((r[1] / want - 1.0).abs() < 0.01, "{r:?}");
    }
    for f in [
        "zwidth_passthrough.png",
        "zwidth_passthrough.svg",
        "zwidth_passthrough.json",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn zwidth_boundary_of_a_loop_stable_to_the_cap_has_empty_fields() {
    // VC's default coupling is passive: no wall damping makes it unstable, so every row
    // is "stable to the search cap", an empty field (it was `nan`), as JSON's "unbounded".
    let dir = temp_dir("zwidth-vc");
    let d = dir.to_str().unwrap();
    ok(&["zwidth", "--controller", "vc", "--damping-points", "3", "--out", d]);
    let text = std::fs::read_to_string(dir.join("zwidth_vc.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{text}");
    for row in rows {
        let (b, k) = row.split_once(',').unwrap();
        assert!(b.parse::<f64>().unwrap() >= 0.0 && k.is_empty(), "{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn zwidth_rejects_bad_input_with_exit_2() {
    fails_with_input_error(
        &["zwidth", "--controller", "c2", "--compensator", "none"],
        "--compensator = none",
    );
    fails_with_input_error(&["zwidth", "--delay-samples", "1000"], "--delay-samples = 1000");
    fails_with_input_error(
        &["zwidth", "--controller", "vc", "--vc-stiffness-n-per-m", "-5"],
        "--vc-stiffness-n-per-m = -5",
    );
    fails_with_input_error(
        &["zwidth", "--controller", "vc", "--vc-damping-ns-per-m", "1.0"],
        "b_vc < b_d",
    );
    fails_with_input_error(
        &["zwidth", "--mass-kg", "0", "--damping-ns-per-m", "1"],
        "--mass-kg = 0",
    );
    fails_with_input_error(&["zwidth", "--period-s", "nan"], "--period-s");
    let dir = temp_dir("zwidth-bad");
    fails_with_input_error(
        &["zwidth", "--damping-points", "1", "--out", dir.to_str().unwrap()],
        "--damping-points = 1",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn c2d_reports_the_inverse_as_a_compensator() {
    // FOH inverse: causal, stable, H'(0) = 0 (the values re-derived from Table 1 for the Omega.7 at 2 ms); Tustin inverse: pole at z = −1, not stable.
    let v = json(&["c2d", "--method", "foh", "--json"]);
    assert_eq!(v["inverse_causal"], true);
    assert_eq!(v["inverse_stable"], true);
    assert!(v["inverse_hprime_s"].as_f64().unwrap().abs() < 1e-15);
    let v = json(&["c2d", "--method", "tustin", "--json"]);
    assert_eq!(v["inverse_causal"], true);
    assert_eq!(v["inverse_stable"], false);
    // ZOH inverse (z − E)/(1 − E) is non-causal: the one-sample delay cannot be inverted.
    let v = json(&["c2d", "--method", "zoh", "--json"]);
    assert_eq!(v["inverse_causal"], false);
}

#[test]
fn bode_with_user_coefficients() {
    // The paper's rounded coefficients typed in by hand give the same H'(0) as --compensator foh-rounded:
    // T·((0.30 + 0.57·0.13)/0.87² − ½) (hand formula, the values re-derived from Table 1 for the Omega.7 at 2 ms).
    let dir = temp_dir("bode-user");
    let out = run(&[
        "bode",
        "--c-num",
        "1,-0.13",
        "--c-den",
        "0.57,0.30",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("bode_summary.json")).unwrap()).unwrap();
    assert_eq!(s["compensator"], "user");
    let want = 0.002 * (0.3741 / 0.7569 - 0.5);
    assert!((s["hprime_s"].as_f64().unwrap() - want).abs() < 1e-15);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    // An unstable C(z), 1/(z − 2), is analysed (H(0) = −1) with a warning on stderr: it
    // printed its figures as any other.
    let out = run(&[
        "bode",
        "--c-num",
        "1",
        "--c-den",
        "1,-2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning: C(z) is unstable"));
    let _ = std::fs::remove_dir_all(&dir);
    // An integrating C(z) has no Taylor series at s = 0, a non-causal one no realisation: exit 2.
    let dir = temp_dir("bode-user-bad");
    fails_with_input_error(
        &[
            "bode",
            "--c-num",
            "1,0",
            "--c-den",
            "1,-1",
            "--out",
            dir.to_str().unwrap(),
        ],
        "pole at z = 1",
    );
    fails_with_input_error(
        &[
            "bode",
            "--c-num",
            "1,0,0",
            "--c-den",
            "1,0.5",
            "--out",
            dir.to_str().unwrap(),
        ],
        "improper",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn limits_sampled_certificate_is_the_exact_zwidth_for_every_compensator_and_delay() {
    for comp in ["none", "foh", "foh-rounded"] {
        for d in ["0", "1", "2", "3"] {
            let v = json(&[
                "limits",
                "--certificate",
                "sampled",
                "--compensator",
                comp,
                "--delay-samples",
                d,
                "--json",
            ]);
            assert_eq!(v["certificate"], "sampled");
            assert_eq!(v["delay_samples"].as_u64().unwrap().to_string(), d);
            let s = v["static_limit_n_per_m"].as_f64().unwrap();
            let z = v["zwidth_n_per_m"].as_f64().unwrap();
            assert!(s <= z && s >= 0.995 * z, "{comp} D {d}: {s} vs {z}");
            let rows = v["rate_boundary"].as_array().unwrap();
            assert!(!rows.is_empty());
            for r in rows {
                let k = r["stiffness_n_per_m"].as_f64().unwrap();
                assert!(k < s, "default rows lie inside the static limit");
                assert!(r["max_rate_n_per_m_s"].as_f64().unwrap() >= 0.0, "{r}");
                assert!(r["min_rate_n_per_m_s"].as_f64().unwrap() < 0.0, "{r}");
            }
        }
    }
}

#[test]
fn limits_delay_is_a_loop_parameter_of_every_certificate() {
    // Condition II (eq 22) with H'(0) = −T/2 − D·T: k < (b_d − m_d)/(T/2 + D·T).
    for d in 0..=4 {
        let v = json(&["limits", "--delay-samples", &d.to_string(), "--json"]);
        assert_schema(&v);
        let h = 0.001 + d as f64 * 0.002;
        assert!(close(
            v["condition2_limit_n_per_m"].as_f64().unwrap(),
            (0.739 - 0.285) / h,
            1e-12
        ));
        // The weighted envelope's static limit is b_d/|H'(0)|.
        let w = json(&[
            "limits",
            "--certificate",
            "weighted",
            "--delay-samples",
            &d.to_string(),
            "--json",
        ]);
        assert!(close(w["static_limit_n_per_m"].as_f64().unwrap(), 0.739 / h, 1e-12));
        assert!(w["alpha_n_per_m"].is_null());
    }
    fails_with_input_error(
        &["limits", "--certificate", "sampled", "--delay-samples", "5"],
        "--delay-samples = 5 is invalid, expected at most 4",
    );
    fails_with_input_error(&["limits", "--delay-samples", "5"], "--delay-samples = 5 is invalid");
}

/// A run of 25 or more digits: a number written in full instead of in short form.
fn long_digit_run(text: &str) -> Option<&str> {
    text.split(|c: char| !c.is_ascii_digit()).find(|run| run.len() >= 25)
}

#[test]
fn accepted_extreme_values_are_printed_in_short_form() {
    // Each accepted value below printed 100 to 320 digits (`{}` of an f64 writes 1e-300
    // in full); shortest round-trip text in exponent form is what a reader can check.
    let dir = temp_dir("extreme-values");
    let chirp = dir.join("chirp.csv");
    let cases: [&[&str]; 5] = [
        &[
            "budget",
            "--encoder-quantum-m",
            "1e-300",
            "--wall-damping-ns-per-m",
            "5e-324",
        ],
        &["budget", "--velocity-filter-hz", "1e300"],
        &[
            "zwidth",
            "--velocity-filter-hz",
            "1e-300",
            "--wall-damping-ns-per-m",
            "1e-300",
        ],
        &["limits", "--certificate", "weighted", "--lambda-per-s", "1e300"],
        &["chirp", "--amplitude-n", "1e-300", "--out", chirp.to_str().unwrap()],
    ];
    for args in cases {
        let out = ok(args);
        assert_eq!(long_digit_run(&out), None, "{args:?} printed:\n{out}");
        assert!(
            out.contains("e-300") || out.contains("e300") || out.contains("5e-324"),
            "{args:?}:\n{out}"
        );
    }
    // Files: a region whose axis ends at 1e-300 N/m and a sweep started at 1e-300 m/s.
    let region = dir.join("region");
    ok(&[
        "region",
        "--k-max-n-per-m",
        "1e-300",
        "--resolution",
        "4",
        "--out",
        region.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(region.join("region_none.csv")).unwrap();
    assert_eq!(long_digit_run(&csv), None, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("1.25e-301,"), "{csv}");
    let sweep = dir.join("sweep");
    let s = sweep.to_str().unwrap();
    ok(&[
        "sweep",
        "--controller",
        "passthrough",
        "--points",
        "2",
        "--initial-velocity-m-per-s",
        "1e-300",
        "--out",
        s,
    ]);
    let csv = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    assert_eq!(long_digit_run(&csv), None, "{csv}");
    assert!(
        csv.lines().nth(1).unwrap().starts_with("passthrough,100,1e-300,"),
        "{csv}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
