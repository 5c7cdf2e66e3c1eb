//! Bad input to `identify`, `chirp`, `replay`, `run` and `reproduce`: each exits with 2 and
//! a message that names the flag as typed, the value, and what is expected in words (never
//! a library field name like `mass_kg` or a float limit like `T >= 2.3e-308`).

mod support;
use support::*;

/// `args` fails with exit code 2; stderr contains every `want` and none of `never`.
fn check(args: &[&str], want: &[&str], never: &[&str]) {
    let err = usage_error(args);
    for w in want {
        assert!(err.contains(w), "{args:?}: '{w}' not in: {err}");
    }
    for n in never {
        assert!(!err.contains(n), "{args:?}: '{n}' should not be in: {err}");
    }
}

const INTERNALS: [&str; 5] = ["mass_kg", "damping_ns_per_m", "period_s", "2.3e-308", "..="];

#[test]
fn identify_and_chirp() {
    let dir = tmp("identify");
    let log = dir.join("log.csv");
    let out = dir.join("c.csv");
    ok(&["chirp", "--simulate-device", "--duration-s", "2", "--out", s(&log)]);
    let l = s(&log);
    check(&["identify"], &["--in"], &[]);
    check(&["identify", "--in", s(&dir.join("nope.csv"))], &["nope.csv"], &[]);
    check(&["identify", "--in", l, l], &["--in"], &[]);
    check(
        &["identify", "--in", l, "--cutoff-hz", "-5"],
        &["--cutoff-hz = -5", "expected"],
        &INTERNALS,
    );
    check(
        &["identify", "--in", l, "--highpass-hz", "-1"],
        &["--highpass-hz = -1", "expected"],
        &INTERNALS,
    );
    check(
        &["identify", "--in", l, "--stick-velocity-m-per-s", "nan"],
        &["--stick-velocity-m-per-s"],
        &[],
    );
    check(
        &["identify", "--in", l, "--method", "magic"],
        &["--method", "magic"],
        &[],
    );
    let o = s(&out);
    check(
        &["chirp", "--duration-s", "-1", "--out", o],
        &["--duration-s = -1", "expected"],
        &[],
    );
    check(
        &["chirp", "--f1-hz", "600", "--out", o],
        &["--f1-hz = 600", "--rate-hz"],
        &["rate_hz"],
    );
    check(
        &[
            "chirp",
            "--simulate-device",
            "--mass-kg",
            "-1",
            "--damping-ns-per-m",
            "1",
            "--out",
            o,
        ],
        &["--mass-kg = -1", "expected a mass in kg"],
        &INTERNALS,
    );
    check(
        &["chirp", "--force-noise-n", "0.1", "--out", o],
        &["--simulate-device"],
        &[],
    );
    assert!(!out.exists(), "a failed chirp left a file behind");
}

#[test]
fn replay() {
    let dir = tmp("replay");
    let traj = dir.join("t.csv");
    std::fs::write(&traj, "time_s,position_m,env_force_n\n0,0.001,1\n0.002,0.001,1\n").unwrap();
    let out = dir.join("o.csv");
    let base = ["replay", "--controller", "c1", "--in", s(&traj), "--out", s(&out)];
    let with = |extra: &[&'static str]| -> Vec<&str> { base.iter().copied().chain(extra.iter().copied()).collect() };
    check(
        &with(&["--period-s", "0"]),
        &["--period-s = 0", "1e-6 <= T < 2 s"],
        &INTERNALS,
    );
    check(
        &with(&["--mass-kg", "-1", "--damping-ns-per-m", "1"]),
        &["--mass-kg = -1"],
        &INTERNALS,
    );
    check(
        &with(&["--mass-kg", "1", "--damping-ns-per-m", "0"]),
        &["--damping-ns-per-m = 0"],
        &INTERNALS,
    );
    check(
        &with(&["--mass-kg", "1", "--damping-ns-per-m", "1", "--coulomb-n", "-0.1"]),
        &["--coulomb-n = -0.1"],
        &INTERNALS,
    );
    check(
        &["replay", "--controller", "bogus", "--in", s(&traj), "--out", s(&out)],
        &["--controller", "bogus"],
        &[],
    );
    check(
        &[
            "replay",
            "--controller",
            "c1",
            "--in",
            s(&dir.join("none.csv")),
            "--out",
            s(&out),
        ],
        &["--in", "none.csv"],
        &[],
    );
    assert!(!out.exists(), "a failed replay left a file behind");
}

#[test]
fn run() {
    check(&["run", "--controller", "c9"], &["--controller", "c9"], &[]);
    check(&["run", "--duration-s", "0"], &["--duration-s = 0", "expected"], &[]);
    check(&["run", "--rate-hz", "1"], &["--rate-hz"], &["rate_hz"]);
    check(&["run", "--device", "udp"], &["--peer"], &[]);
    check(&["run", "--scenario", "nosuch"], &["--scenario = nosuch"], &[]);
}

#[test]
fn reproduce() {
    let dir = tmp("reproduce");
    let out = dir.join("r");
    let o = s(&out);
    check(
        &["reproduce", "--region-resolution", "0", "--out", o],
        &["--region-resolution = 0", "2 to 4000"],
        &INTERNALS,
    );
    check(
        &["reproduce", "--scenario", "nosuch", "--out", o],
        &["--scenario = nosuch"],
        &[],
    );
    assert!(!out.exists(), "a refused reproduce created its directory");
}
