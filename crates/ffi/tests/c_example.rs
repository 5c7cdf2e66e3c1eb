//! Builds `examples/c/haptic_loop.c` against the static library with the system C
//! compiler (`cc`, or `$CC`), runs it and checks its output against values known
//! independently of the code: the static equilibrium of the fake device on the
//! Hunt–Crossley wall, the ISS limits re-derived from Table 1 (α of eq 25, the condition-II limit of eq 22), and the error paths.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

mod common;
use common::fields;
use haptic_iss_core::controllers::ControllerKind;
use std::collections::HashMap;
use std::process::Command;

fn num(f: &HashMap<String, String>, key: &str) -> f64 {
    f.get(key)
        .unwrap_or_else(|| panic!("missing {key} in {f:?}"))
        .parse()
        .unwrap()
}

#[test]
fn c_loop_builds_runs_and_settles_on_the_wall() {
    let exe = common::compile_program("examples/c/haptic_loop.c", "haptic_loop");
    let run = Command::new(&exe).output().unwrap();
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert!(
        run.status.success(),
        "example failed: {stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let line = |prefix: &str| {
        fields(
            stdout
                .lines()
                .find(|l| l.starts_with(prefix))
                .unwrap_or_else(|| panic!("no line starting with {prefix:?} in\n{stdout}")),
        )
    };

    assert_eq!(line("haptic_iss ")["version"], env!("CARGO_PKG_VERSION"));
    // The linked library is the one just built: it knows every registered kind.
    let kinds: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.as_str()).collect();
    assert_eq!(line("kinds ")["names"], kinds.join(","));

    // Re-derived from Table 1 for the Omega.7 at 2 ms (docs/ERRATA.md §1).
    let lim = line("limits ");
    assert!((num(&lim, "alpha_n_per_m") - 452.80).abs() < 0.005 * 452.80);
    assert!((num(&lim, "condition2_limit_n_per_m") - 2.0 * (0.739 - 0.285) / 0.002).abs() < 1e-3);
    assert!((num(&lim, "vc_limit_n_per_m") - 739.0).abs() < 1e-3);

    // Static equilibrium: operator 2 N = 5000·x^1.5 ⇒ x = (2/5000)^(2/3).
    let x_eq = (2.0f64 / 5000.0).powf(2.0 / 3.0);
    let k_eq = 2.0 / x_eq;
    for kind in ["c1", "c2"] {
        let r = line(&format!("controller={kind} "));
        assert_eq!(num(&r, "steps"), 6000.0);
        assert!(num(&r, "contact_steps") > 5000.0, "{kind}: {r:?}");
        assert!((num(&r, "mean_force_last_s_n") - 2.0).abs() < 0.02, "{kind}: {r:?}");
        assert!(
            (num(&r, "final_position_m") - x_eq).abs() < 0.03 * x_eq,
            "{kind}: {r:?}"
        );
        assert!((num(&r, "k_dis_n_per_m") - k_eq).abs() < 0.05 * k_eq, "{kind}: {r:?}");
        // Bounded: the impact transient stays within a few times the operator force.
        assert!(num(&r, "max_force_n") < 6.0, "{kind}: {r:?}");
        assert_eq!(r["nonfinite"], "0");
    }

    // Three axes, press along z: x and y exactly zero, z the wall force at the last
    // sample (k_dis grows slowly enough there for the rate limit to pass it).
    let m = line("multi_axis ");
    assert_eq!(num(&m, "off_axis_max_n"), 0.0);
    let z_last = 5000.0 * (0.004f64 * 499.0 / 500.0).powf(1.5);
    assert!((num(&m, "z_force_n") - z_last).abs() < 1e-5, "{m:?}");

    // Errors: codes of HissStatus and messages naming the value.
    let bad = line("bad_mass ");
    assert_eq!(bad["status"], "3");
    assert_eq!(bad["handle_null"], "1");
    assert!(
        bad["message"].contains("mass_kg") && bad["message"].contains("-1"),
        "{bad:?}"
    );
    let kind = line("bad_kind ");
    assert_eq!(kind["status"], "4");
    assert!(
        kind["message"].contains("c9") && kind["message"].contains("c2"),
        "{kind:?}"
    );
    assert_eq!(line("null_handle ")["status"], "1");
}
