//! `chirp` and `identify` end to end: the profile has the closed-form values, a synthetic
//! log of a known device is identified within the bounds, the saved device file is
//! accepted by another command, and every malformed log or flag exits with 2 and a message
//! naming the line, column or flag.

mod support;
use std::path::{Path, PathBuf};
use support::*;

#[test]
fn chirp_profile_has_the_closed_form_values() {
    let dir = tmp("profile");
    let out = dir.join("force.csv");
    ok(&["chirp", "--duration-s", "2", "--out", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time_s,force_n"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (t, f) = l.split_once(',').unwrap();
            (t.parse().unwrap(), f.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 2000);
    // Linear chirp 0.1 → 30 Hz over D = 2 s: F = 1.5 sin 2π(0.1 t + 29.9 t²/(2·2)).
    for &(t, f) in rows.iter().step_by(97) {
        let expected = 1.5 * (std::f64::consts::TAU * (0.1 * t + 29.9 * t * t / 4.0)).sin();
        assert!((f - expected).abs() < 1e-12, "t = {t}: {f} vs {expected}");
    }
    assert!((rows[1].0 - 0.001).abs() < 1e-15);
    // Log sweep: phase 2π f0 D/ln(300)·(300^{t/D} − 1).
    ok(&["chirp", "--duration-s", "2", "--sweep", "log", "--out", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    let (t, f) = text.lines().nth(1501).unwrap().split_once(',').unwrap();
    let (t, f): (f64, f64) = (t.parse().unwrap(), f.parse().unwrap());
    let k: f64 = 300.0;
    let expected = 1.5 * (std::f64::consts::TAU * 0.1 * 2.0 / k.ln() * (k.powf(t / 2.0) - 1.0)).sin();
    assert!((f - expected).abs() < 1e-9, "{f} vs {expected}");
}

#[test]
fn synthetic_log_is_identified_and_the_device_file_works_elsewhere() {
    let dir = tmp("roundtrip");
    let log = dir.join("log.csv");
    let dev = dir.join("dev.toml");
    let plots = dir.join("plots");
    ok(&[
        "chirp",
        "--simulate-device",
        "--mass-kg",
        "0.5",
        "--damping-ns-per-m",
        "1.5",
        "--coulomb-n",
        "0.1",
        "--duration-s",
        "10",
        "--seed",
        "5",
        "--out",
        s(&log),
    ]);
    let header = std::fs::read_to_string(&log).unwrap();
    // The positional spelling of the log (older) still works and gives the same record.
    assert_eq!(
        ok(&["identify", s(&log), "--json"]),
        ok(&["identify", "--in", s(&log), "--json"])
    );
    assert!(header.starts_with("time_s,force_n,position_m\n"));
    let json = ok(&[
        "identify",
        "--in",
        s(&log),
        "--json",
        "--save-device",
        s(&dev),
        "--plot",
        s(&plots),
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_schema(&v);
    assert_eq!(v["method"], "equation-error");
    let m = v["mass_kg"].as_f64().unwrap();
    let b = v["damping_ns_per_m"].as_f64().unwrap();
    let fc = v["coulomb_n"].as_f64().unwrap();
    assert!((m / 0.5 - 1.0).abs() < 0.03, "{v}");
    assert!((b / 1.5 - 1.0).abs() < 0.15, "{v}");
    assert!((fc / 0.1 - 1.0).abs() < 0.2, "{v}");
    let rel = v["relative_error"].as_f64().unwrap();
    assert!(rel > 0.0 && rel < 0.2, "{v}");
    for key in ["mass_kg", "damping_ns_per_m", "coulomb_n"] {
        let se = v["std_errors"][key].as_f64().unwrap();
        assert!(se > 0.0 && se.is_finite(), "{key}: {v}");
        let ci = v["confidence_95"][key].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() < v[key].as_f64().unwrap());
    }
    assert!(v["condition_number"].as_f64().unwrap() >= 1.0);
    assert_eq!(v["sampling"]["samples"], 10_000);
    assert!(v["output_error"].is_null());
    // The plot is a PNG.
    let png = std::fs::read(plots.join("identify_force.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    // The device file is accepted by another command and carries the identified values.
    let limits: serde_json::Value = serde_json::from_str(&ok(&["limits", "--json", "--device-file", s(&dev)])).unwrap();
    assert_eq!(limits["device"]["mass_kg"].as_f64().unwrap(), m);
    assert_eq!(limits["device"]["damping_ns_per_m"].as_f64().unwrap(), b);
    assert_eq!(limits["device"]["coulomb_n"].as_f64().unwrap(), fc);
    let toml_text = std::fs::read_to_string(&dev).unwrap();
    assert!(toml_text.contains("[identification]") && toml_text.contains("method = \"equation-error\""));

    // Output error says so and is at least as close on the mass.
    let v2: serde_json::Value = serde_json::from_str(&ok(&[
        "identify",
        "--in",
        s(&log),
        "--json",
        "--method",
        "output-error",
    ]))
    .unwrap();
    assert_eq!(v2["method"], "output-error");
    assert!(v2["output_error"]["evaluations"].as_u64().unwrap() > 0);
    let m2 = v2["mass_kg"].as_f64().unwrap();
    assert!((m2 / 0.5 - 1.0).abs() < 0.005, "{v2}");
    assert_eq!(v2["equation_error"]["mass_kg"].as_f64().unwrap(), m);
    let d = v2["output_error"]["equation_error_relative_difference"]["mass_kg"]
        .as_f64()
        .unwrap();
    assert!((d - (m - m2) / m2).abs() < 1e-12, "{v2}");

    // Text output names the method and the paper's metric.
    let text = ok(&["identify", "--in", s(&log)]);
    assert!(
        text.contains("method equation-error") && text.contains("relative error"),
        "{text}"
    );
}

#[test]
fn other_column_names_are_selectable() {
    let dir = tmp("columns");
    let log = dir.join("log.csv");
    ok(&["chirp", "--simulate-device", "--duration-s", "5", "--out", s(&log)]);
    let text = std::fs::read_to_string(&log)
        .unwrap()
        .replacen("time_s,force_n,position_m", "t,F,z", 1);
    let renamed = dir.join("renamed.csv");
    std::fs::write(&renamed, text).unwrap();
    let err = usage_error(&["identify", s(&renamed)]);
    assert!(err.contains("line 1") && err.contains("time_s"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&ok(&[
        "identify",
        s(&renamed),
        "--json",
        "--time-column",
        "t",
        "--force-column",
        "F",
        "--position-column",
        "z",
    ]))
    .unwrap();
    assert!((v["mass_kg"].as_f64().unwrap() / 0.285 - 1.0).abs() < 0.03, "{v}");
}

/// Writes a small log with `rows` rows from `row(i)`.
fn write_log(dir: &Path, name: &str, header: &str, rows: usize, row: impl Fn(usize) -> String) -> PathBuf {
    let mut text = format!("{header}\n");
    for i in 0..rows {
        text += &row(i);
        text.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn good_row(i: usize) -> String {
    let t = i as f64 * 1e-3;
    format!("{t},{},{}", (40.0 * t).sin(), 1e-3 * (40.0 * t).cos())
}

#[test]
fn malformed_logs_exit_2_naming_line_and_column() {
    let dir = tmp("malformed");
    let h = "time_s,force_n,position_m";
    let cases: Vec<(PathBuf, Vec<&str>)> = vec![
        (
            write_log(&dir, "missing.csv", "time_s,force_n", 500, |i| format!("{},1", i)),
            vec!["line 1", "position_m", "not found"],
        ),
        (
            write_log(&dir, "nan.csv", h, 500, |i| {
                if i == 300 {
                    "0.3,NaN,0".into()
                } else {
                    good_row(i)
                }
            }),
            vec!["line 302", "force_n", "not finite"],
        ),
        (
            write_log(&dir, "text.csv", h, 500, |i| {
                if i == 10 {
                    "0.01,1,oops".into()
                } else {
                    good_row(i)
                }
            }),
            vec!["line 12", "position_m", "'oops' is not a number"],
        ),
        (
            write_log(&dir, "backwards.csv", h, 500, |i| {
                if i == 250 {
                    "0.2,0,0".into()
                } else {
                    good_row(i)
                }
            }),
            vec!["line 252", "time_s", "does not increase"],
        ),
        (
            write_log(&dir, "short.csv", h, 50, good_row),
            vec!["50 samples", "at least 200"],
        ),
        (
            write_log(&dir, "flat.csv", h, 500, |i| {
                format!("{},0.2,{}", i as f64 * 1e-3, 1e-6 * i as f64)
            }),
            vec!["force_n", "no excitation"],
        ),
        (
            write_log(&dir, "still.csv", h, 500, |i| {
                format!("{},{},0.05", i as f64 * 1e-3, (i as f64).sin())
            }),
            vec!["position_m", "did not move"],
        ),
        (
            write_log(&dir, "gap.csv", h, 500, |i| good_row(if i > 100 { i + 3 } else { i })),
            vec!["line 103", "time_s", "near-uniform"],
        ),
    ];
    for (path, needles) in cases {
        let err = usage_error(&["identify", s(&path)]);
        for n in needles {
            assert!(err.contains(n), "{}: '{n}' not in: {err}", path.display());
        }
    }
    let err = usage_error(&["identify", s(&dir.join("absent.csv"))]);
    assert!(err.contains("absent.csv"), "{err}");
}

#[test]
fn bad_flags_exit_2_naming_the_flag() {
    let dir = tmp("flags");
    let log = dir.join("log.csv");
    ok(&["chirp", "--simulate-device", "--duration-s", "2", "--out", s(&log)]);
    for (args, needle) in [
        (vec!["--cutoff-hz", "-5"], "--cutoff-hz"),
        (vec!["--cutoff-hz", "600"], "--cutoff-hz"),
        (vec!["--filter-order", "12"], "--filter-order"),
        (vec!["--highpass-hz", "-1"], "--highpass-hz"),
        (vec!["--stick-velocity-m-per-s", "nan"], "--stick-velocity-m-per-s"),
    ] {
        let mut a = vec!["identify", "--in", s(&log)];
        a.extend(args.iter());
        let err = usage_error(&a);
        assert!(err.contains(needle), "{a:?}: {err}");
    }
    let out = dir.join("x.csv");
    for (args, needle) in [
        (vec!["--f1-hz", "600"], "--f1-hz"),
        (vec!["--f0-hz", "0"], "--f0-hz"),
        (vec!["--amplitude-n", "nan"], "--amplitude-n"),
        (vec!["--duration-s", "-1"], "--duration-s"),
        (vec!["--mass-kg", "1", "--damping-ns-per-m", "1"], "--simulate-device"),
        (vec!["--simulate-device", "--force-noise-n", "-0.1"], "--force-noise-n"),
        (
            vec!["--simulate-device", "--mass-kg", "0", "--damping-ns-per-m", "1"],
            "--mass-kg = 0",
        ),
    ] {
        let mut a = vec!["chirp", "--out", s(&out)];
        a.extend(args.iter());
        let err = usage_error(&a);
        assert!(err.contains(needle), "{a:?}: {err}");
        assert!(!out.exists(), "{a:?} left a file behind");
    }
}

#[test]
fn frictionless_device_saves_a_valid_device_file() {
    // f_c = 0: the estimate scatters around 0 and may come out slightly negative; the saved
    // file must still be a valid device (f_c >= 0) that other commands accept.
    let dir = tmp("frictionless");
    let log = dir.join("log.csv");
    let dev = dir.join("dev.toml");
    ok(&[
        "chirp",
        "--simulate-device",
        "--mass-kg",
        "0.05",
        "--damping-ns-per-m",
        "5",
        "--coulomb-n",
        "0",
        "--duration-s",
        "10",
        "--out",
        s(&log),
    ]);
    for method in ["equation-error", "output-error"] {
        ok(&[
            "identify",
            "--in",
            s(&log),
            "--method",
            method,
            "--save-device",
            s(&dev),
        ]);
        let limits: serde_json::Value =
            serde_json::from_str(&ok(&["limits", "--json", "--device-file", s(&dev)])).unwrap();
        let fc = limits["device"]["coulomb_n"].as_f64().unwrap();
        assert!((0.0..0.005).contains(&fc), "{method}: {fc}");
        assert!((limits["device"]["mass_kg"].as_f64().unwrap() / 0.05 - 1.0).abs() < 0.03);
    }
}
