//! Bad input of the analysis commands (limits, region, zwidth, budget): exit 2 and a
//! message that names the flag as the user typed it, the value, and what is expected.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests may panic

mod support;
use support::*;

#[test]
fn limits_names_the_flag_as_typed() {
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["limits", "--stiffness-n-per-m", "-5"],
            &["--stiffness-n-per-m = -5", "expected"],
        ),
        (&["limits", "--stiffness", "-5"], &["--stiffness = -5", "expected"]),
        (
            &["limits", "--stiffness-n-per-m", "100,nan"],
            &["--stiffness-n-per-m = NaN"],
        ),
        (
            &["limits", "--delay-samples", "5"],
            &["--delay-samples = 5", "at most 4"],
        ),
        (
            &["limits", "--certificate", "weighted", "--lambda-per-s", "0"],
            &["--lambda-per-s = 0", "weight > 0"],
        ),
        (&["limits", "--lambda-per-s", "1"], &["--lambda-per-s = 1", "weighted"]),
        (
            &["limits", "--certificate", "weighted", "--boundary", "linearised"],
            &["boundary", "exact"],
        ),
    ];
    for (args, needles) in cases {
        let err = usage_error(args);
        for n in needles {
            assert!(err.contains(n), "{args:?}: expected '{n}' in: {err}");
        }
    }
}

#[test]
fn region_names_the_flag_as_typed_and_says_what_is_expected_in_words() {
    let dir = tmp("bad-region");
    let out = s(&dir);
    let cases: [(&[&str], &[&str]); 8] = [
        (
            &["region", "--resolution", "0", "--out", out],
            &["--resolution = 0", "2 to 4000 cells"],
        ),
        (
            &["region", "--k-min-n-per-m", "10", "--k-max-n-per-m", "5", "--out", out],
            &["--k-max-n-per-m = 5", "--k-min-n-per-m = 10"],
        ),
        (
            &["region", "--k-min", "-5", "--out", out],
            &["--k-min = -5", "expected"],
        ),
        (
            &[
                "region",
                "--rate-min-n-per-m-s",
                "5",
                "--rate-max-n-per-m-s",
                "1",
                "--out",
                out,
            ],
            &["--rate-max-n-per-m-s = 1"],
        ),
        (
            &["region", "--delay-samples", "9", "--out", out],
            &["--delay-samples = 9"],
        ),
        (
            &["region", "--lambda-per-s", "1", "--out", out],
            &["--lambda-per-s = 1"],
        ),
        // A range whose width overflowed to inf used to run forever; inf/NaN cells.
        (
            &[
                "region",
                "--rate-min-n-per-m-s=-1e308",
                "--rate-max-n-per-m-s",
                "1e308",
                "--resolution",
                "3",
                "--out",
                out,
            ],
            &["--rate-min-n-per-m-s = -1e308", "|value| <= 1e12"],
        ),
        (
            &["region", "--k-max-n-per-m", "1e308", "--out", out],
            &["--k-max-n-per-m = 1e308", "|value| <= 1e9 N/m"],
        ),
    ];
    for (args, needles) in cases {
        let err = usage_error(args);
        assert!(!err.contains("..="), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: expected '{n}' in: {err}");
        }
    }
}

#[test]
fn zwidth_refuses_what_the_controller_does_not_take() {
    fails_with_input_error(
        &["zwidth", "--controller", "c1", "--compensator", "foh"],
        "--compensator = foh",
    );
    fails_with_input_error(
        &["zwidth", "--controller", "c2", "--vc-stiffness-n-per-m", "100"],
        "--vc-stiffness-n-per-m = 100",
    );
    fails_with_input_error(&["zwidth", "--controller", "fba"], "--controller = fba");
    fails_with_input_error(&["zwidth", "--controller", "c9"], "c9");
    fails_with_input_error(&["zwidth", "--delay-samples", "51"], "--delay-samples = 51");
    fails_with_input_error(&["zwidth", "--damping-points", "1"], "--damping-points = 1");
    fails_with_input_error(&["budget", "--wall-damping-ns-per-m", "nan"], "--wall-damping-ns-per-m");
}

#[test]
fn bode_refuses_a_compensator_whose_response_overflows_and_writes_nothing() {
    let dir = tmp("bad-bode");
    let out = dir.join("b");
    // |C(e^{jωT})| ≈ 1e308 · |1 + e^{−jωT}·1e-308| / |1 + e^{−jωT}| overflows to inf.
    let err = usage_error(&["bode", "--c-num", "1e308,1", "--c-den", "1,1", "--out", s(&out)]);
    for n in ["compensator", "overflows", "comparable size"] {
        assert!(err.contains(n), "expected '{n}' in: {err}");
    }
    assert!(!out.exists(), "a refused bode created {}", out.display());
}
