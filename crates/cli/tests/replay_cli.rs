//! `replay` on hand-checkable sequences through C1 and C2: the expected values are
//! worked out here from Table 1 and eq 32 directly, not from the library.

mod support;
use support::*;

const M: f64 = 0.285;
const B: f64 = 0.739;
const T: f64 = 0.002;

/// Condition III of Table 1 without compensator, typed from the paper:
/// b_eff = b − T/2·k, k_eff = k − T/2·k̇, ḃ_eff = −T/2·k̇.
fn condition3_uncompensated(k: f64, r: f64) -> f64 {
    let b_eff = B - T / 2.0 * k;
    let k_eff = k - T / 2.0 * r;
    let a = b_eff - M;
    let c = k_eff - 0.5 * r - 0.5 * (-T / 2.0 * r);
    let d = M - k_eff + k;
    -(1.0 + d * d) / (2.0 * a) + c - 0.5
}

/// g(k) by bisection on condition III (it decreases in k̇ near the boundary).
fn g_by_bisection(k: f64) -> f64 {
    let (mut lo, mut hi) = (-1e4, 1e4);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if condition3_uncompensated(k, mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn run_replay(dir: &std::path::Path, controller: &str, extra: &[&str], rows: &[(f64, f64)]) -> Vec<Vec<String>> {
    let input = dir.join(format!("{controller}-in.csv"));
    let output = dir.join(format!("{controller}-out.csv"));
    let mut text = String::from("time_s,position_m,env_force_n\n");
    for (i, (x, f)) in rows.iter().enumerate() {
        text += &format!("{},{x},{f}\n", i as f64 * T);
    }
    std::fs::write(&input, text).unwrap();
    let out = bin()
        .args(["replay", "--controller", controller, "--in"])
        .arg(&input)
        .arg("--out")
        .arg(&output)
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let body = std::fs::read_to_string(&output).unwrap();
    let mut lines = body.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The record's key names, the same as Python's (`displayed_stiffness_n_per_m`, ...).
    assert_eq!(
        header,
        [
            "time_s",
            "position_m",
            "env_force_n",
            "velocity_m_per_s",
            "rendered_force_n",
            "in_contact",
            "displayed_stiffness_n_per_m",
            "rendered_stiffness_n_per_m",
            "max_stiffness_n_per_m",
            "active_limit",
            "uncompensated_force_n",
            "observed_energy_j",
            "nonfinite_inputs"
        ]
    );
    lines.map(|l| l.split(',').map(String::from).collect()).collect()
}

/// Columns of the output CSV.
const FORCE: usize = 4;
const LIMIT: usize = 9;

fn force(row: &[String]) -> f64 {
    row[FORCE].parse().unwrap()
}

#[test]
fn c1_by_hand() {
    let dir = tmp("c1");
    // x = 1 mm; k_dis = 100, 200, 200, 1000 N/m; then out of contact.
    let rows = [(0.001, 0.1), (0.001, 0.2), (0.001, 0.2), (0.001, 1.0), (-0.001, 0.0)];
    let out = run_replay(&dir, "c1", &[], &rows);
    // n=1: k(n−1) = 0 and g(0) < 0 ⇒ max k < 0 ⇒ k_c = 0.
    assert!(g_by_bisection(0.0) < 0.0);
    assert_eq!(force(&out[0]), 0.0);
    // n=2: k(n−1) = k_dis(1) = 100 ⇒ max k = 100 + g(100)·T < 200 ⇒ k_c = max k.
    let max2 = 100.0 + g_by_bisection(100.0) * T;
    assert!(
        (force(&out[1]) - max2 * 0.001).abs() < 1e-12,
        "{} vs {}",
        force(&out[1]),
        max2 * 0.001
    );
    assert_eq!(out[1][LIMIT], "rate");
    // n=3: k(n−1) = 200 ⇒ max k = 200 + g(200)·T > 200 ⇒ k_c = k_dis = 200.
    assert!((force(&out[2]) - 0.2).abs() < 1e-15);
    // n=4: k(n−1) = 200 ⇒ min{200 + g(200)·T, α} = 200 + g(200)·T (< α) while k_dis = 1000.
    let max4 = 200.0 + g_by_bisection(200.0) * T;
    assert!((force(&out[3]) - max4 * 0.001).abs() < 1e-12);
    // n=5: out of contact ⇒ 0.
    assert_eq!(force(&out[4]), 0.0);
    assert_eq!(out[4][LIMIT], "out_of_contact");
}

#[test]
fn c1_caps_at_alpha_where_no_boundary() {
    let dir = tmp("c1alpha");
    // k_dis = 1000 N/m repeatedly: from n=3 on k(n−1) = 1000 > condition-II limit ⇒ cap α.
    let rows = [(0.002, 2.0); 3];
    let out = run_replay(&dir, "c1", &[], &rows);
    // α: the k̇ = 0 root of condition III: 2(b − m − Tk/2)(k − ½) − 1 − m² = 0, upper root.
    let (qa, qb, qc) = (-T, 2.0 * (B - M) + T / 2.0, -(B - M) - 1.0 - M * M);
    let alpha = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    assert!((alpha - 452.80).abs() < 0.01, "{alpha}");
    assert!((force(&out[2]) - alpha * 0.002).abs() < 1e-9);
    assert_eq!(out[2][LIMIT], "no_boundary");
}

#[test]
fn c2_by_hand_with_exact_foh_inverse() {
    let dir = tmp("c2");
    let rows = [(0.001, 0.1), (0.001, 0.2), (0.001, 0.2)];
    let out = run_replay(&dir, "c2", &["--compensator", "foh"], &rows);
    // Exact FOH inverse ⇒ H'(0) = 0 ⇒ A = b − m and condition III is linear in k̇:
    // h(k) = 2k − 1 − (1 + m²)/(b − m).
    let h = |k: f64| 2.0 * k - 1.0 - (1.0 + M * M) / (B - M);
    // C(z) = (z − E)/(c1 z + c0), E = e^{−2}, c1 = (1+E)/2, c0 = (1−3E)/2.
    let e = (-2.0f64).exp();
    let (c1, c0) = ((1.0 + e) / 2.0, (1.0 - 3.0 * e) / 2.0);
    // n=1: k_c = 0 ⇒ F_c = 0 ⇒ y = 0.
    assert_eq!(force(&out[0]), 0.0);
    // n=2: max k = 100 + h(100)·T < 200 ⇒ F_c = max k · x; y = F_c / c1 (zero state).
    let fc2 = (100.0 + h(100.0) * T) * 0.001;
    let y2 = fc2 / c1;
    assert!((force(&out[1]) - y2).abs() < 1e-12);
    // n=3: k(n−1) = 200 ⇒ max k > 200 ⇒ F_c = 0.2; y = (F_c − E·F_c(2) − c0·y2)/c1.
    let y3 = (0.2 - e * fc2 - c0 * y2) / c1;
    assert!((force(&out[2]) - y3).abs() < 1e-12);
}

#[test]
fn rendered_reading_never_lifts_off_zero() {
    // docs/ERRATA.md item 7: with k(n−1) = k_c(n−1) and g(0) < 0, k_c stays 0 for the whole contact.
    let dir = tmp("rendered");
    let rows = [(0.001, 0.1); 50];
    let out = run_replay(&dir, "c1", &["--reference", "rendered"], &rows);
    assert!(out.iter().all(|r| force(r) == 0.0));
}

#[test]
fn bad_inputs_name_line_and_column() {
    let dir = tmp("bad");
    let cases = [
        ("time_s,position_m\n0,0\n", "missing column 'env_force_n'"),
        ("time_s,position_m,env_force_n\n0,0,1\n0,0,1\n", "line 3, column time_s"),
        ("time_s,position_m,env_force_n\n0,NaN,1\n", "line 2, column position_m"),
        ("time_s,position_m,env_force_n\n0,abc,1\n", "'abc' is not a number"),
        ("time_s,position_m,env_force_n\n", "no data rows"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let input = dir.join(format!("bad{i}.csv"));
        let output = dir.join(format!("bad{i}-out.csv"));
        std::fs::write(&input, text).unwrap();
        let out = bin()
            .args(["replay", "--controller", "c1", "--in"])
            .arg(&input)
            .arg("--out")
            .arg(&output)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "case {i}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "case {i}: {err}");
        assert!(!output.exists(), "no output file on error");
    }
    let out = bin()
        .args(["replay", "--controller", "bogus", "--in", "a", "--out", "b"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown controller 'bogus'"));
}
