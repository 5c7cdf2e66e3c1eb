//! `zwidth` with wall damping and `budget` through the real binary, checked against an
//! independent derivation (the characteristic polynomial by hand, Schur–Cohn) and the
//! published closed forms; `sweep` with the same wall damping against the exact limit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

use haptic_iss::cmd::simulate::load_scenario;
use haptic_iss::cmd::sweep::{compute as sweep, geometric_grid};
use haptic_iss_core::controllers::ControllerKind;
mod support;
use support::{fails_with_input_error, json, run};

/// Schur–Cohn: all roots of `Σ aᵢ zⁱ` (ascending) strictly inside the unit circle.
fn schur_stable(ascending: &[f64]) -> bool {
    let mut a = ascending.to_vec();
    while a.len() > 1 {
        let n = a.len() - 1;
        let (lead, last) = (a[n], a[0]);
        if last.abs() >= lead.abs() {
            return false;
        }
        a = (0..n).map(|i| lead * a[i + 1] - last * a[n - 1 - i]).collect();
    }
    true
}

/// Pass-through on `F = kx + B(x(n) − x(n−1))/T`, delay `d`: with the ZOH image
/// `P(z) = (a₁z + a₀)/(b(z − 1)(z − E))` of `1/(s(ms + b))`, the loop closes on
/// `b(z − 1)(z − E)z^{d+1} + (a₁z + a₀)((k + B/T)z − B/T) = 0` (ascending coefficients).
fn char_poly(m: f64, b: f64, t: f64, k: f64, wall_b: f64, d: usize) -> Vec<f64> {
    let tau = m / b;
    let e = (-t / tau).exp();
    let a1 = t - tau * (1.0 - e);
    let a0 = tau * (1.0 - e) - t * e;
    let mut p = vec![0.0; d + 4];
    for (i, c) in [b * e, -b * (1.0 + e), b].iter().enumerate() {
        p[i + d + 1] += c;
    }
    let (n1, n0) = (k + wall_b / t, -wall_b / t);
    p[0] += a0 * n0;
    p[1] += a0 * n1 + a1 * n0;
    p[2] += a1 * n1;
    p
}

fn independent_k_max(m: f64, b: f64, t: f64, wall_b: f64, d: usize) -> f64 {
    let stable = |k: f64| schur_stable(&char_poly(m, b, t, k, wall_b, d));
    let (mut lo, mut hi) = (1.0, 1.01);
    while stable(hi) {
        lo = hi;
        hi *= 1.01;
        assert!(hi < 1e7);
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

const M: f64 = 0.285;
const BD: f64 = 0.739;
const T: f64 = 0.002;

#[test]
fn zwidth_wall_damping_and_delay_agree_with_the_hand_derived_polynomial_to_half_a_percent() {
    for d in 0..=2usize {
        for wall_b in [0.0, 0.5, 1.0, 2.0] {
            let (bs, ds) = (wall_b.to_string(), d.to_string());
            let v = json(&[
                "zwidth",
                "--controller",
                "passthrough",
                "--wall-damping-ns-per-m",
                &bs,
                "--delay-samples",
                &ds,
                "--json",
            ]);
            assert_eq!(v["wall_damping_ns_per_m"].as_f64().unwrap(), wall_b);
            let k = v["max_stiffness_n_per_m"].as_f64().unwrap();
            let ind = independent_k_max(M, BD, T, wall_b, d);
            assert!((k - ind).abs() < 0.005 * ind, "B = {wall_b}, d = {d}: {k} vs {ind}");
            // The rows of the comparison table use the same wall.
            let row = v["table"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["controller"] == "passthrough" && r["delay_samples"].as_u64() == Some(d as u64))
                .unwrap();
            assert!((row["max_stiffness_n_per_m"].as_f64().unwrap() - k).abs() < 1e-9 * k);
        }
    }
}

#[test]
fn sampled_certificate_with_delay_reaches_the_hand_derived_zwidth() {
    // Issue 17: the sampled certificate's static limit is 99.5–100 % of the exact Z-width of
    // the same loop, here for pass-through with D = 0, 1, 2 samples of delay; region draws it.
    for d in 0..=2usize {
        let ds = d.to_string();
        let v = json(&["limits", "--certificate", "sampled", "--delay-samples", &ds, "--json"]);
        let ind = independent_k_max(M, BD, T, 0.0, d);
        let k = v["static_limit_n_per_m"].as_f64().unwrap();
        assert!(k <= ind * 1.000_001 && k >= 0.995 * ind, "d = {d}: {k} vs {ind}");
        let z = json(&["zwidth", "--controller", "c1", "--delay-samples", &ds, "--json"]);
        assert!((z["max_stiffness_n_per_m"].as_f64().unwrap() - ind).abs() < 0.005 * ind);
        assert_eq!(z["compensator"], "none");
    }
    let dir = support::tmp("region-sampled");
    let v = json(&[
        "region",
        "--certificate",
        "sampled",
        "--delay-samples",
        "1",
        "--resolution",
        "20",
        "--out",
        support::s(&dir),
        "--json",
    ]);
    let ind = independent_k_max(M, BD, T, 0.0, 1);
    assert!((v["zwidth_n_per_m"].as_f64().unwrap() - ind).abs() < 0.005 * ind);
    for f in [
        "region_none_sampled.csv",
        "region_none_sampled.png",
        "region_none_weighted.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // Below the certified static limit every stiffness has its rate range; above it none,
    // an empty field (as the JSON's null), not `nan`.
    let limit = v["sampled_static_limit_n_per_m"].as_f64().unwrap();
    let text = std::fs::read_to_string(dir.join("region_none_sampled.csv")).unwrap();
    let (mut inside, mut beyond) = (0, 0);
    for row in text.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let k: f64 = f[0].parse().unwrap();
        if k < limit {
            assert!(f[1].parse::<f64>().is_ok() && f[2].parse::<f64>().is_ok(), "{row}");
            inside += 1;
        } else if k > limit {
            assert_eq!((f[1], f[2]), ("", ""), "{row}");
            beyond += 1;
        }
    }
    assert!(inside > 0 && beyond > 0, "{text}");
}

#[test]
fn sweep_with_wall_damping_finds_the_exact_boundary_within_one_grid_step() {
    for (wall_b, d) in [(1.0, 0usize), (2.0, 0), (2.0, 1)] {
        let exact = independent_k_max(M, BD, T, wall_b, d);
        let ks = geometric_grid(0.85 * exact, 1.15 * exact, 31);
        let step = ks[1] / ks[0];
        let mut base = load_scenario("zwidth").unwrap();
        base.setup.loop_config.compute_delay_samples = d;
        let r = sweep(&base, &[ControllerKind::PassThrough], &ks, wall_b, false).unwrap();
        let found = r.zwidth[0].max_stable_stiffness_n_per_m.unwrap();
        assert!(!r.zwidth[0].stable_to_grid_end, "B = {wall_b}, d = {d}");
        assert!(
            found <= exact * step && found >= exact / step / step,
            "B = {wall_b}, d = {d}: simulated {found} vs exact {exact} (grid ratio {step})"
        );
    }
}

fn criterion<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    v["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["criterion"] == name)
        .unwrap_or_else(|| panic!("no criterion {name} in {v}"))
}

fn close(v: &serde_json::Value, name: &str, expected: f64, rel: f64) {
    let k = criterion(v, name)["max_stiffness_n_per_m"].as_f64().unwrap();
    assert!((k - expected).abs() <= rel * expected, "{name}: {k} vs {expected}");
}

#[test]
fn budget_lists_every_criterion_with_its_source_for_the_omega7() {
    let v = json(&["budget", "--json"]);
    let names = [
        ("colgate-schenkel", "passivity"),
        ("gil-avello-rubio", "stability"),
        ("hulin", "stability"),
        ("abbott-okamura", "passivity"),
        ("exact-zwidth", "stability"),
        ("iss-alpha", "certificate"),
        ("weighted-envelope", "certificate"),
    ];
    for (n, kind) in names {
        let c = criterion(&v, n);
        assert_eq!(c["kind"], kind, "{n}");
        assert!(!c["source"].as_str().unwrap().is_empty(), "{n}");
    }
    // No damping, no delay, no quantum: every published bound is 2b_d/T = 739 N/m.
    for n in [
        "colgate-schenkel",
        "gil-avello-rubio",
        "hulin",
        "abbott-okamura",
        "weighted-envelope",
    ] {
        close(&v, n, 2.0 * BD / T, 1e-12);
    }
    close(&v, "exact-zwidth", independent_k_max(M, BD, T, 0.0, 0), 1e-6);
    close(&v, "iss-alpha", 452.80, 5e-4);
    // The sampled-loop certificate's static limit is the exact boundary; the recommended
    // cap is C4's ladder top, 5 % inside the exact limit of the weakest device of its
    // default model margin (m_d + 5 %, b_d − 5 %).
    let sampled = criterion(&v, "sampled-loop")["max_stiffness_n_per_m"].as_f64().unwrap();
    let exact = independent_k_max(M, BD, T, 0.0, 0);
    assert!(sampled <= exact * (1.0 + 1e-9) && sampled >= 0.995 * exact, "{sampled}");
    assert_eq!(v["recommended"]["criterion"], "sampled-loop-c4-cap");
    let margin = v["recommended"]["margin_to_exact_zwidth"].as_f64().unwrap();
    let weakest = independent_k_max(1.05 * M, 0.95 * BD, T, 0.0, 0);
    assert!((margin - (exact / (0.95 * weakest) - 1.0)).abs() < 1e-5, "{margin}");
}

#[test]
fn budget_for_a_device_given_by_flags_follows_each_published_formula() {
    let (m, b, fc, t, wall_b, q) = (0.1, 2.0, 0.05, 0.001, 0.5, 4e-5);
    let v = json(&[
        "budget",
        "--mass-kg",
        "0.1",
        "--damping-ns-per-m",
        "2",
        "--coulomb-n",
        "0.05",
        "--period-s",
        "0.001",
        "--delay-samples",
        "1",
        "--wall-damping-ns-per-m",
        "0.5",
        "--encoder-quantum-m",
        "4e-5",
        "--json",
    ]);
    close(&v, "colgate-schenkel", 2.0 * (b - wall_b) / t, 1e-12);
    close(&v, "gil-avello-rubio", 2.0 * (b + wall_b) / t, 1e-12);
    close(&v, "hulin", (b + wall_b) / (t / 2.0 + t), 1e-12);
    // 2f_c/Δ = 2500 N/m binds before 2b/T = 4000 N/m.
    assert!(2.0 * fc / q < 2.0 * b / t);
    close(&v, "abbott-okamura", 2.0 * fc / q, 1e-12);
    close(&v, "exact-zwidth", independent_k_max(m, b, t, wall_b, 1), 1e-6);
    // With one sample of delay H'(0) = −3T/2: the envelope is b/(3T/2), Hulin's bound at B = 0.
    close(&v, "weighted-envelope", b / (1.5 * t), 1e-12);
    // C3's weight λ = 0.05·b/m keeps 95 % of it, and that is the recommended cap (the
    // envelope itself is a supremum no weight reaches; α is lower here).
    close(&v, "weighted-c3", 0.95 * b / (1.5 * t), 1e-12);
    assert_eq!(v["recommended"]["criterion"], "weighted-c3");
    let cap = v["recommended"]["max_stiffness_n_per_m"].as_f64().unwrap();
    let exact = criterion(&v, "exact-zwidth")["max_stiffness_n_per_m"].as_f64().unwrap();
    assert!(cap <= exact);
    // On the Omega.7 a coarse encoder makes the friction term bind as well.
    let v = json(&["budget", "--encoder-quantum-m", "1e-3", "--json"]);
    close(&v, "abbott-okamura", 2.0 * 0.243 / 1e-3, 1e-12);
}

#[test]
fn budget_and_zwidth_refuse_bad_values_by_name() {
    fails_with_input_error(&["budget", "--encoder-quantum-m=-1e-5"], "--encoder-quantum-m");
    fails_with_input_error(&["budget", "--wall-damping-ns-per-m", "nan"], "--wall-damping-ns-per-m");
    fails_with_input_error(&["budget", "--velocity-filter-hz", "0"], "--velocity-filter-hz");
    fails_with_input_error(&["budget", "--delay-samples", "51"], "--delay-samples");
    fails_with_input_error(&["zwidth", "--wall-damping-ns-per-m", "inf"], "--wall-damping-ns-per-m");
    fails_with_input_error(&["zwidth", "--velocity-filter-hz", "-5"], "--velocity-filter-hz");
}

#[test]
fn budget_text_names_the_recommended_cap() {
    let out = run(&["budget"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let cap = json(&["budget", "--json"])["recommended"]["max_stiffness_n_per_m"]
        .as_f64()
        .unwrap();
    let line = format!("recommended cap: {cap:.2} N/m (sampled-loop-c4-cap)");
    assert!(text.contains(&line), "{line} not in {text}");
    assert!(text.contains("abbott-okamura"), "{text}");
}

#[test]
fn sweep_maps_the_friction_boundary_against_the_initial_perturbation() {
    // The zwidth base with the Omega.7's Coulomb friction, a 20 N press (the oscillation
    // stays in contact) and no saturation. Beyond 2b/T a perturbation v0 dies below
    // v* = 4f_c/(π(KT/2 − b)), i.e. the loop holds up to K(v0) = 2(b + 4f_c/(πv0))/T:
    // 2.29 kN/m for 0.2 m/s, 16.2 kN/m for 0.02 m/s.
    let text = haptic_iss_sim::scenario::ZWIDTH_TOML
        .replace("coulomb_n = 0.0", "coulomb_n = 0.243")
        .replace("[[0.0, 5.0], [4.0, 5.0]]", "[[0.0, 20.0], [4.0, 20.0]]")
        .replace("force_limit_n = 12.0", "force_limit_n = 0.0");
    assert!(text.contains("coulomb_n = 0.243") && text.contains("20.0]]"));
    let dir = std::env::temp_dir().join(format!("hiss-literature-cli-{}-friction", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("friction.toml");
    std::fs::write(&file, text).unwrap();
    let out_dir = dir.join("sweep");
    let out = run(&[
        "sweep",
        "--scenario",
        file.to_str().unwrap(),
        "--controller",
        "passthrough",
        "--k-min-n-per-m",
        "500",
        "--k-max-n-per-m",
        "30000",
        "--points",
        "30",
        "--initial-velocity-m-per-s",
        "0.2",
        "--initial-velocity-m-per-s",
        "0.02",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(out_dir.join("sweep.json")).unwrap()).unwrap();
    let row = |v0: f64| {
        v["zwidth"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["initial_velocity_m_per_s"].as_f64() == Some(v0))
            .unwrap()["max_stable_stiffness_n_per_m"]
            .as_f64()
            .unwrap()
    };
    let predicted = |v0: f64| 2.0 * (BD + 4.0 * 0.243 / (std::f64::consts::PI * v0)) / T;
    for v0 in [0.2, 0.02] {
        let k = row(v0);
        assert!(
            k > 0.7 * predicted(v0) && k < 1.4 * predicted(v0),
            "v0 = {v0}: {k} vs {}",
            predicted(v0)
        );
    }
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 60);
    fails_with_input_error(
        &["sweep", "--initial-velocity-m-per-s", "nan"],
        "--initial-velocity-m-per-s",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
