//! Bad input to `simulate`, `sweep` and `faults`: exit code 2 and a message that names
//! the flag as typed (hidden aliases included), the value and what is expected.
mod support;
use support::*;

#[test]
fn every_bad_flag_of_the_simulation_commands_is_named_as_typed() {
    let out = tmp("bad");
    let o = s(&out);
    let cases: &[(&[&str], &[&str])] = &[
        (&["simulate", "--controller", "c9"], &["--controller", "c9", "c4-foh"]),
        (
            &["simulate", "--scenario", "nosuch", "--out", o],
            &["--scenario = nosuch", "paper"],
        ),
        (
            &["simulate", "--reference", "sideways"],
            &["--reference", "sideways", "measured"],
        ),
        (
            &["sweep", "--controller", "c1,zz", "--out", o],
            &["--controller = zz", "c2"],
        ),
        (&["sweep", "--controllers", "zz", "--out", o], &["--controllers = zz"]),
        (
            &["sweep", "--k-min-n-per-m", "-1", "--out", o],
            &["--k-min-n-per-m = -1", "expected"],
        ),
        (&["sweep", "--k-min", "0", "--out", o], &["--k-min = 0", "expected"]),
        (
            &["sweep", "--k-max", "50", "--out", o],
            &["--k-max = 50", "--k-min-n-per-m = 100"],
        ),
        (
            &["sweep", "--stiffness-n-per-m", "500,-3", "--out", o],
            &["--stiffness-n-per-m = -3", "expected"],
        ),
        (
            &["sweep", "--stiffness", "nan", "--out", o],
            &["--stiffness = NaN", "expected"],
        ),
        (
            &["sweep", "--initial-velocity-m-per-s", "inf", "--out", o],
            &["--initial-velocity-m-per-s = inf"],
        ),
        (
            &["sweep", "--delay-samples", "99", "--out", o],
            &["--delay-samples = 99", "expected 0 to 16"],
        ),
        (
            &["sweep", "--points", "1", "--out", o],
            &["--points = 1", "expected 2 to 10000"],
        ),
        (
            &["faults", "--controller", "c4,c5", "--out", o],
            &["--controller = c5", "c4-foh"],
        ),
        (
            &["faults", "--stiffness-n-per-m", "0", "--out", o],
            &["--stiffness-n-per-m = 0", "expected"],
        ),
        (
            &["faults", "--c4-model-tolerance", "0.7", "--out", o],
            &["--c4-model-tolerance = 0.7", "[0, 0.5)"],
        ),
        (
            &["faults", "--jitter-fraction", "-0.2", "--out", o],
            &["--jitter-fraction = -0.2", "[0, 1)"],
        ),
        (
            &["faults", "--delay-samples", "17", "--out", o],
            &["--delay-samples = 17", "1 to 16 samples"],
        ),
        (
            &["faults", "--duration-s", "nan", "--out", o],
            &["--duration-s = NaN", "expected"],
        ),
    ];
    for (args, needles) in cases {
        let err = usage_error(args);
        for n in *needles {
            assert!(err.contains(n), "{args:?}: expected '{n}' in: {err}");
        }
        // No internals: field names and Rust range syntax stay out of the messages.
        for leak in ["_n_per_m =", "_s =", "..="] {
            assert!(!err.contains(leak), "{args:?}: '{leak}' in: {err}");
        }
    }
}
