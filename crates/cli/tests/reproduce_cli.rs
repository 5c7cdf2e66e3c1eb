//! `reproduce` end to end: `report.json` carries the schema version and numbers that are
//! checked here against the paper (Table 4 and its headline reductions, section V), the
//! re-derived reference values of the Omega.7 at 2 ms (eqs 24, 25, 33, 37 and the exact
//! Z-width), an independent `simulate` run, and `REPORT.md` shows those computed numbers.

mod support;
use support::*;

#[test]
fn report_json_matches_the_paper_the_reference_values_and_simulate() {
    let out = tmp("reproduce");
    ok(&["reproduce", "--region-resolution", "20", "--out", s(&out)]);
    let r = json_file(&out.join("report.json"));
    assert_schema(&r);
    assert!(
        r["missing_sections"].as_array().unwrap().is_empty(),
        "{}",
        r["missing_sections"]
    );

    // Table 4: the simulation must keep the paper's ordering C2 < C1 < best passivity method.
    let rmse = |name: &str| {
        r["paper"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["controller"] == name)
            .unwrap()["metrics"]["force_rmse_n"]
            .as_f64()
            .unwrap()
    };
    let best = rmse("vc").min(rmse("fba"));
    assert!(rmse("c2") < rmse("c1") && rmse("c1") < best);
    assert_eq!(r["table4"]["ordering_holds"], true);
    let red = r["table4"]["simulated"]["rmse_vs_best_passivity_percent"]
        .as_f64()
        .unwrap();
    assert!(close(red, 100.0 * (1.0 - rmse("c2") / best), 1e-12), "{red}");
    // The paper's headline (section V): 85.76 % and 49.90 % against the passivity methods,
    // recomputed from the report's copy of Table 4.
    let paper = &r["table4"]["paper"];
    assert!((paper["rmse_vs_best_passivity_percent"].as_f64().unwrap() - 85.76).abs() < 0.005);
    assert!((paper["max_error_vs_best_passivity_percent"].as_f64().unwrap() - 49.90).abs() < 0.005);
    for (c, rmse_paper, max_paper) in [
        ("vc", 3.26, 4.88),
        ("fba", 3.02, 4.79),
        ("c1", 1.95, 3.03),
        ("c2", 0.43, 2.40),
    ] {
        let row = r["table4"]["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["controller"] == c)
            .unwrap();
        assert_eq!(row["paper"]["force_rmse_n"].as_f64().unwrap(), rmse_paper);
        assert_eq!(row["paper"]["force_max_error_n"].as_f64().unwrap(), max_paper);
    }

    // Reference values of the Omega.7 at T = 2 ms, typed here from the derivation.
    let limits = r["limits"].as_array().unwrap();
    let none = limits.iter().find(|l| l["compensator"] == "none").unwrap();
    let foh = limits.iter().find(|l| l["compensator"] == "foh").unwrap();
    assert!((none["alpha_n_per_m"].as_f64().unwrap() - 452.80).abs() < 0.005);
    assert!(close(
        none["condition2_limit_n_per_m"].as_f64().unwrap(),
        2.0 * (0.739 - 0.285) / 0.002,
        1e-12
    ));
    assert_eq!(foh["condition2_limit_n_per_m"], "unbounded");
    let g: Vec<f64> = none["rate_boundary"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["max_rate_n_per_m_s"].as_f64().unwrap())
        .collect();
    for (got, want) in g.iter().zip([-3.37, 195.3, 392.9, 587.0, 759.5]) {
        assert!((got - want).abs() <= 0.005 * want.abs().max(4.0), "g = {got} vs {want}");
    }
    let zw = |name: &str, d: u64| {
        r["exact_zwidth"]
            .as_array()
            .unwrap()
            .iter()
            .find(|z| z["loop_name"] == name && z["delay_samples"] == d)
            .unwrap()["max_stiffness_n_per_m"]
            .as_f64()
            .unwrap()
    };
    assert!(close(zw("passthrough", 0), 739.64, 1e-3));
    assert!(close(zw("passthrough", 1), 246.69, 1e-3));
    assert!(close(zw("c2_foh", 0), 21_869.6, 1e-3));
    assert!(close(zw("c2_foh_rounded", 0), 18_795.4, 1e-3));
    assert!((r["errata"]["h0_n_per_m_s"].as_f64().unwrap() + 3.38).abs() < 0.02);
    assert!((r["errata"]["hprime_rounded_over_t"].as_f64().unwrap() + 5.75e-3).abs() < 0.03e-3);
    for c in r["reference_checks"].as_array().unwrap() {
        assert_eq!(c["holds"], true, "{c}");
    }

    // An independent front-end: `simulate` of C2 on the same scenario gives the same metrics.
    let sim = tmp("reproduce-simulate");
    ok(&[
        "simulate",
        "--controller",
        "c2",
        "--scenario",
        "paper",
        "--out",
        s(&sim),
    ]);
    let m = json_file(&sim.join("metrics.json"));
    assert_eq!(m["metrics"]["force_rmse_n"].as_f64().unwrap(), rmse("c2"));

    // REPORT.md renders the computed numbers.
    let md = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        md.contains(&format!("| c2 | {:.3} |", rmse("c2"))),
        "REPORT.md lacks C2's RMSE"
    );
    assert!(
        md.contains(&format!("**{red:.2} %**")),
        "REPORT.md lacks the reduction {red:.2}"
    );
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&sim).unwrap();
}

#[test]
fn bad_region_resolution_names_the_flag_and_writes_nothing() {
    let out = tmp("reproduce-bad");
    std::fs::remove_dir_all(&out).unwrap();
    fails_with_input_error(
        &["reproduce", "--region-resolution", "0", "--out", s(&out)],
        "--region-resolution = 0",
    );
    assert!(!out.exists());
}
