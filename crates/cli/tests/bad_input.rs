//! Bad input everywhere (issue #8, part 3): every case runs the real binary and
//! checks the exit code (2 for bad usage or input, 1 for a runtime failure), that
//! the message names the flag / field / line, the bad value and what was expected,
//! and that nothing was written to the output directory.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_haptic-iss");

/// The paper scenario, as shipped, to derive broken scenario files from.
const PAPER_SCENARIO: &str = include_str!("../../sim/src/builtin/paper.toml");

/// A fresh scratch directory for one case.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hiss-bad-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Files in `dir` (recursively) that are not hidden temporaries.
fn visible_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(visible_files(&p));
            } else if !e.file_name().to_string_lossy().starts_with('.') {
                out.push(p);
            }
        }
    }
    out
}

/// One bad-input case.
struct Case {
    name: &'static str,
    /// Arguments; `{dir}` is replaced by the case's scratch directory.
    args: Vec<String>,
    /// Files to create in the scratch directory first: (name, contents).
    files: Vec<(&'static str, String)>,
    /// Expected exit code.
    code: i32,
    /// Substrings the error message must contain (flag/field, bad value, expectation).
    needles: Vec<&'static str>,
}

fn case(name: &'static str, args: &str, code: i32, needles: &[&'static str]) -> Case {
    Case {
        name,
        args: args.split_whitespace().map(String::from).collect(),
        files: Vec::new(),
        code,
        needles: needles.to_vec(),
    }
}

impl Case {
    fn with_file(mut self, name: &'static str, contents: impl Into<String>) -> Self {
        self.files.push((name, contents.into()));
        self
    }
}

/// Runs one case; returns a description of what went wrong, if anything.
fn check(c: &Case) -> Option<String> {
    let dir = scratch(c.name);
    for (name, text) in &c.files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let out_dir = dir.join("out");
    let args: Vec<String> = c
        .args
        .iter()
        .map(|a| {
            a.replace("{dir}", &dir.to_string_lossy())
                .replace("{out}", &out_dir.to_string_lossy())
        })
        .collect();
    let output = Command::new(BIN).args(&args).current_dir(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let mut problems = Vec::new();
    if output.status.code() != Some(c.code) {
        problems.push(format!("exit code {:?}, expected {}", output.status.code(), c.code));
    }
    for needle in &c.needles {
        if !stderr.contains(needle) {
            problems.push(format!("message lacks {needle:?}"));
        }
    }
    if !stderr.starts_with("error") {
        problems.push("message does not start with 'error'".into());
    }
    // A refused command leaves its inputs as they were (none is an output over an input).
    for (name, text) in &c.files {
        if std::fs::read_to_string(dir.join(name)).ok().as_deref() != Some(text.as_str()) {
            problems.push(format!("input {name} was changed"));
        }
    }
    let written = visible_files(&out_dir);
    if !written.is_empty() {
        problems.push(format!("wrote files on failure: {written:?}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    if problems.is_empty() {
        None
    } else {
        Some(format!(
            "{}: `haptic-iss {}`: {}\n  stderr: {stderr}",
            c.name,
            args.join(" "),
            problems.join("; ")
        ))
    }
}

fn scenario_with(old: &str, new: &str) -> String {
    assert!(PAPER_SCENARIO.contains(old), "paper.toml lacks {old:?}");
    PAPER_SCENARIO.replacen(old, new, 1)
}

/// A valid device file.
const DEVICE_FILE: &str = "[device]\nmass_kg = 0.3\ndamping_ns_per_m = 0.7\n";

const TRAJECTORY_HEADER: &str = "time_s,position_m,env_force_n\n";

fn trajectory(rows: &str) -> String {
    format!("{TRAJECTORY_HEADER}{rows}")
}

fn cases() -> Vec<Case> {
    let ok_traj = trajectory("0,0.001,1\n0.002,0.001,1\n");
    let replay = |extra: &str| format!("replay --controller c1 --in traj.csv --out {{out}}/o.csv {extra}");
    vec![
        // --- shared flags (limits) ---
        case(
            "period-zero",
            "limits --period-s 0",
            2,
            &["--period-s", "= 0", "expected", "1e-6 <= T < 2 s"],
        ),
        // A period below a microsecond: refused in short form, not analysed (α printed
        // 300 digits at 1e-300 s and zwidth failed on an infinite coefficient).
        case(
            "period-tiny",
            "zwidth --period-s 1e-300",
            2,
            &["--period-s = 1e-300 is invalid", "1e-6 <= T < 2 s"],
        ),
        case(
            "period-nan",
            "limits --period-s nan",
            2,
            &["--period-s", "NaN", "expected"],
        ),
        case(
            "period-too-long",
            "limits --period-s 2.5",
            2,
            &["--period-s", "2.5", "expected"],
        ),
        case(
            "period-not-a-number",
            "limits --period-s abc",
            2,
            &["--period-s", "abc"],
        ),
        case(
            "mass-zero",
            "limits --mass-kg 0 --damping-ns-per-m 1",
            2,
            &["--mass-kg = 0", "expected a mass in kg"],
        ),
        case(
            "damping-negative",
            "limits --mass-kg 1 --damping-ns-per-m -1",
            2,
            &["--damping-ns-per-m = -1", "expected a damping"],
        ),
        case(
            "coulomb-negative",
            "limits --mass-kg 1 --damping-ns-per-m 1 --coulomb-n -0.1",
            2,
            &["--coulomb-n = -0.1", "expected a friction force"],
        ),
        case("mass-without-damping", "limits --mass-kg 1", 2, &["--damping-ns-per-m"]),
        case(
            "stiffness-negative",
            "limits --stiffness -5",
            2,
            &["--stiffness = -5", "expected"],
        ),
        case(
            "stiffness-infinite",
            "limits --stiffness inf",
            2,
            &["--stiffness = inf", "expected"],
        ),
        case("unknown-flag", "limits --bogus", 2, &["--bogus"]),
        case("unknown-preset", "limits --device omega8", 2, &["omega8", "omega7"]),
        case("unknown-subcommand", "frobnicate", 2, &["frobnicate"]),
        // --- device TOML ---
        case(
            "toml-unknown-key",
            "limits --device-file dev.toml",
            2,
            &["dev.toml", "unknown field `foo`"],
        )
        .with_file("dev.toml", "[device]\nmass_kg = 0.3\ndamping_ns_per_m = 0.7\nfoo = 1\n"),
        case(
            "toml-unknown-table",
            "limits --device-file dev.toml",
            2,
            &["unknown field `extra`"],
        )
        .with_file(
            "dev.toml",
            "[device]\nmass_kg = 0.3\ndamping_ns_per_m = 0.7\n[extra]\na = 1\n",
        ),
        case(
            "toml-negative-mass",
            "limits --device-file dev.toml",
            2,
            &["dev.toml", "mass_kg = -0.3", "expected"],
        )
        .with_file("dev.toml", "[device]\nmass_kg = -0.3\ndamping_ns_per_m = 0.7\n"),
        case(
            "toml-nan-damping",
            "limits --device-file dev.toml",
            2,
            &["damping_ns_per_m = NaN", "expected"],
        )
        .with_file("dev.toml", "[device]\nmass_kg = 0.3\ndamping_ns_per_m = nan\n"),
        case(
            "toml-wrong-type",
            "limits --device-file dev.toml",
            2,
            &["dev.toml", "line 2", "\"x\"", "expected f64"],
        )
        .with_file("dev.toml", "[device]\nmass_kg = \"x\"\ndamping_ns_per_m = 0.7\n"),
        case(
            "toml-missing-field",
            "limits --device-file dev.toml",
            2,
            &["damping_ns_per_m"],
        )
        .with_file("dev.toml", "[device]\nmass_kg = 0.3\n"),
        case(
            "toml-syntax",
            "limits --device-file dev.toml",
            2,
            &["dev.toml", "line 1"],
        )
        .with_file("dev.toml", "[device\n"),
        case(
            "toml-missing-file",
            "limits --device-file nope.toml",
            2,
            &["--device-file", "nope.toml"],
        ),
        // --- region ---
        case(
            "region-resolution",
            "region --resolution 1 --out {out}",
            2,
            &["--resolution = 1", "expected"],
        ),
        case(
            "region-k-order",
            "region --k-min 10 --k-max 5 --out {out}",
            2,
            &["--k-max = 5", "--k-min = 10"],
        ),
        case(
            "region-k-nan",
            "region --k-max nan --out {out}",
            2,
            &["--k-max = NaN", "expected"],
        ),
        case(
            "region-k-negative",
            "region --k-min -5 --out {out}",
            2,
            &["--k-min = -5", "expected"],
        ),
        // --- replay: CSV columns and controller flags ---
        case(
            "csv-missing-column",
            &replay(""),
            2,
            &["traj.csv", "missing column 'env_force_n'"],
        )
        .with_file("traj.csv", "time_s,position_m\n0,0.001\n"),
        case("csv-not-a-number", &replay(""), 2, &["line 2", "position_m", "'abc'"])
            .with_file("traj.csv", trajectory("0,abc,1\n")),
        case(
            "csv-nan",
            &replay(""),
            2,
            &["line 3", "env_force_n", "NaN", "expected a finite number"],
        )
        .with_file("traj.csv", trajectory("0,0.001,1\n0.002,0.001,nan\n")),
        case(
            "csv-time-not-increasing",
            &replay(""),
            2,
            &["line 3", "time_s", "expected a time greater"],
        )
        .with_file("traj.csv", trajectory("0,0.001,1\n0,0.001,1\n")),
        case("csv-no-rows", &replay(""), 2, &["traj.csv", "no data rows"]).with_file("traj.csv", TRAJECTORY_HEADER),
        case("csv-ragged", &replay(""), 2, &["traj.csv", "line 2"]).with_file("traj.csv", trajectory("0,0.001\n")),
        case("csv-missing-file", &replay(""), 2, &["--in", "traj.csv"]),
        case(
            "force-limit-zero",
            &replay("--force-limit-n 0"),
            2,
            &["--force-limit-n = 0", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "force-limit-infinite",
            &replay("--force-limit-n inf"),
            2,
            &["--force-limit-n = inf", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "unknown-controller",
            "replay --controller c9 --in traj.csv --out {out}/o.csv",
            2,
            &["c9", "expected one of", "c1"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "c2-without-compensator",
            "replay --controller c2 --compensator none --in traj.csv --out {out}/o.csv",
            2,
            &["--compensator none", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "vc-stiffness-negative",
            "replay --controller vc --vc-stiffness-n-per-m -3 --in traj.csv --out {out}/o.csv",
            2,
            &["--vc-stiffness-n-per-m = -3", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "vc-damping-above-device",
            "replay --controller vc --vc-damping-ns-per-m 5 --in traj.csv --out {out}/o.csv",
            2,
            &["--vc-damping-ns-per-m = 5", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "env-stiffness-negative",
            &replay("--env-stiffness -1"),
            2,
            &["--env-stiffness = -1", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "env-damping-negative",
            &replay("--env-damping-ns-per-m -2"),
            2,
            &["--env-damping-ns-per-m = -2", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "env-exponent-nan",
            &replay("--env-exponent nan"),
            2,
            &["exponent = NaN", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        // A runtime failure (the output's directory cannot be made: a file stands in its
        // place) exits with 1, not 2. A missing directory is created, as for every command.
        case(
            "output-dir-blocked",
            "replay --controller c1 --in traj.csv --out {dir}/blocker/o.csv",
            1,
            &["cannot create", "blocker/o.csv"],
        )
        .with_file("traj.csv", ok_traj.clone())
        .with_file("blocker", "a file, not a directory\n"),
        // --- c2d, zwidth ---
        case(
            "c2d-zero-denominator",
            "c2d --method zoh --num 1 --den 0",
            2,
            &["--num/--den", "denominator"],
        ),
        case(
            "c2d-nan-coefficient",
            "c2d --method zoh --num 1 --den nan,1",
            2,
            &["denominator", "NaN"],
        ),
        case(
            "c2d-improper",
            "c2d --method zoh --num 1,2,3 --den 1,1",
            2,
            &["improper", "expected a proper"],
        ),
        case(
            "c2d-prewarp-above-nyquist",
            "c2d --method tustin --prewarp-hz 1000",
            2,
            &["--prewarp-hz = 1000", "Nyquist"],
        ),
        case(
            "c2d-prewarp-wrong-method",
            "c2d --method zoh --prewarp-hz 5",
            2,
            &["--prewarp-hz = 5", "with --method zoh", "tustin"],
        ),
        // A flag that would be ignored is refused (CLI audit).
        case(
            "limits-normalization-paper",
            "limits --normalization energy",
            2,
            &["--normalization is invalid", "sampled certificate"],
        ),
        case(
            "sweep-list-and-grid",
            "sweep --stiffness-n-per-m 100 --points 5 --out {out}",
            2,
            &["--stiffness-n-per-m", "cannot be used with", "--points"],
        ),
        case(
            "replay-option-of-another-controller",
            &replay("--vc-stiffness-n-per-m 100"),
            2,
            &[
                "--vc-stiffness-n-per-m is invalid with --controller c1",
                "only vc read it",
            ],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "replay-exponent-with-linear-wall",
            &replay("--environment linear --env-exponent 2"),
            2,
            &[
                "--env-exponent is invalid with --environment linear",
                "only hunt-crossley",
            ],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "identify-highpass-with-equation-error",
            "identify --in log.csv --highpass-hz 5",
            2,
            &["--highpass-hz = ", "only the output-error fit reads it"],
        ),
        case(
            "run-udp-timeout-with-sim",
            "run --device sim --timeout-s 2",
            2,
            &["--timeout-s is invalid with --device sim", "--device udp"],
        ),
        case(
            "run-peer-unresolvable",
            "run --device udp --peer no-such-host.invalid:5555",
            2,
            &["--peer = no-such-host.invalid:5555 is invalid", "HOST:PORT"],
        ),
        // Nothing listens on port 9 of loopback: the message names the bridge and the time.
        case(
            "run-peer-silent",
            "run --device udp --peer 127.0.0.1:9 --timeout-s 0.2",
            1,
            &[
                "peer 127.0.0.1:9 (127.0.0.1:9)",
                "--timeout-s = 0.2 s",
                "is the bridge running",
            ],
        ),
        case(
            "run-peer-with-sim",
            "run --device sim --peer 127.0.0.1:9",
            2,
            &["--peer is invalid with --device sim", "--device udp"],
        ),
        // Settings named by their flags, not the library's fields (CLI audit).
        case(
            "run-udp-timeout",
            "run --device udp --peer 127.0.0.1:9 --timeout-s 0",
            2,
            &["--timeout-s", "got 0"],
        ),
        case(
            "zwidth-delay",
            "zwidth --delay-samples 1000000",
            2,
            &["--delay-samples = 1000000", "expected"],
        ),
        case(
            "zwidth-damping-points",
            "zwidth --damping-points 1",
            2,
            &["--damping-points = 1", "expected"],
        ),
        case(
            "zwidth-max-damping",
            "zwidth --max-damping-ns-per-m -1",
            2,
            &["--max-damping-ns-per-m = -1", "expected"],
        ),
        // --- chirp, identify ---
        case(
            "chirp-f0-zero",
            "chirp --f0-hz 0 --out {out}/c.csv",
            2,
            &["--f0-hz = 0", "expected"],
        ),
        case(
            "chirp-above-nyquist",
            "chirp --f1-hz 1000 --rate-hz 500 --out {out}/c.csv",
            2,
            &["--f1-hz = 1000", "Nyquist"],
        ),
        case(
            "chirp-amplitude",
            "chirp --amplitude-n -1 --out {out}/c.csv",
            2,
            &["--amplitude-n = -1", "expected"],
        ),
        case(
            "identify-cutoff",
            "identify traj.csv --cutoff-hz 0",
            2,
            &["--cutoff-hz = 0", "expected"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "identify-missing-column",
            "identify traj.csv",
            2,
            &["traj.csv", "force_n", "column"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        // --- simulate, sweep: scenario TOML and flags ---
        case(
            "scenario-unknown-key",
            "simulate --scenario s.toml --out {out}",
            2,
            &["s.toml", "unknown field `colour`"],
        )
        .with_file("s.toml", scenario_with("seed = 1", "seed = 1\ncolour = \"red\"")),
        case(
            "scenario-wrong-type",
            "simulate --scenario s.toml --out {out}",
            2,
            &["s.toml", "line", "\"one\""],
        )
        .with_file("s.toml", scenario_with("seed = 1", "seed = \"one\"")),
        case(
            "scenario-jitter-huge-is-short",
            "simulate --scenario s.toml --out {out}",
            2,
            &["loop.jitter_fraction = 1e300 is invalid", "[0, 1)"],
        )
        .with_file(
            "s.toml",
            scenario_with("period_s = 0.002", "period_s = 0.002\njitter_fraction = 1e300"),
        ),
        case(
            "scenario-jitter",
            "simulate --scenario s.toml --out {out}",
            2,
            &["loop.jitter_fraction = 1.5", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with("period_s = 0.002", "period_s = 0.002\njitter_fraction = 1.5"),
        ),
        case(
            "scenario-missed-probability",
            "simulate --scenario s.toml --out {out}",
            2,
            &["loop.missed_sample_probability = 1.5", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with("period_s = 0.002", "period_s = 0.002\nmissed_sample_probability = 1.5"),
        ),
        case(
            "scenario-delay",
            "simulate --scenario s.toml --out {out}",
            2,
            &["loop.compute_delay_samples = 1000", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with("period_s = 0.002", "period_s = 0.002\ncompute_delay_samples = 1000"),
        ),
        case(
            "scenario-noise-nan",
            "simulate --scenario s.toml --out {out}",
            2,
            &["loop.position_noise_m = NaN", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with("period_s = 0.002", "period_s = 0.002\nposition_noise_m = nan"),
        ),
        case(
            "scenario-design-mass",
            "simulate --scenario s.toml --out {out}",
            2,
            &["controller.design_mass_scale = 0", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with(
                "reference = \"measured\"",
                "reference = \"measured\"\ndesign_mass_scale = 0",
            ),
        ),
        case(
            "scenario-profile-order",
            "simulate --scenario s.toml --out {out}",
            2,
            &["operator.target_force", "expected"],
        )
        .with_file(
            "s.toml",
            scenario_with("[3.0, 10.0], [15.0, 10.0]", "[15.0, 10.0], [3.0, 10.0]"),
        ),
        case(
            "scenario-unknown-name",
            "simulate --scenario nosuch --out {out}",
            2,
            &["--scenario = nosuch", "paper"],
        ),
        case(
            "sweep-points",
            "sweep --points 0 --out {out}",
            2,
            &["--points = 0", "expected"],
        ),
        case(
            "sweep-k-order",
            "sweep --k-min-n-per-m 100 --k-max-n-per-m 10 --out {out}",
            2,
            &["--k-max-n-per-m = 10", "--k-min-n-per-m = 100"],
        ),
        case(
            "sweep-wall-damping",
            "sweep --wall-damping-ns-per-m nan --out {out}",
            2,
            &["--wall-damping-ns-per-m = NaN", "expected"],
        ),
        // --- bode, reproduce ---
        case(
            "bode-period",
            "bode --period-s 3 --out {out}",
            2,
            &["--period-s = 3", "expected a sampling period"],
        ),
        case(
            "bode-compensator",
            "bode --compensator bogus --out {out}",
            2,
            &["bogus", "foh"],
        ),
        case(
            "reproduce-resolution-zero",
            "reproduce --region-resolution 0 --out {out}",
            2,
            &["--region-resolution = 0", "expected 2 to 4000 cells per axis"],
        ),
        case(
            "reproduce-resolution-huge",
            "reproduce --region-resolution 100000 --out {out}",
            2,
            &["--region-resolution = 100000", "expected"],
        ),
        case(
            "reproduce-scenario",
            "reproduce --scenario nosuch --out {out}",
            2,
            &["--scenario = nosuch"],
        ),
        case(
            "identify-missing-file",
            "identify nope.csv",
            2,
            &["nope.csv", "cannot open"],
        ),
        // --- faults ---
        case(
            "faults-jitter",
            "faults --jitter-fraction 1.5 --out {out}",
            2,
            &["--jitter-fraction = 1.5", "[0, 1)"],
        ),
        case(
            "faults-missed",
            "faults --missed-probability -0.1 --out {out}",
            2,
            &["--missed-probability = -0.1"],
        ),
        case(
            "faults-delay",
            "faults --delay-samples 0 --out {out}",
            2,
            &["--delay-samples = 0", "expected 1 to"],
        ),
        case(
            "faults-noise",
            "faults --noise-m 0 --out {out}",
            2,
            &["--noise-m = 0", "expected"],
        ),
        case(
            "faults-encoder",
            "faults --encoder-resolution-m nan --out {out}",
            2,
            &["--encoder-resolution-m = NaN"],
        ),
        case(
            "faults-force-limit",
            "faults --force-limit-n -1 --out {out}",
            2,
            &["--force-limit-n = -1", "expected"],
        ),
        case(
            "faults-model-error",
            "faults --model-error 1 --out {out}",
            2,
            &["--model-error = 1", "0 < e < 1"],
        ),
        case(
            "faults-stiffness",
            "faults --stiffness 5000,-5 --out {out}",
            2,
            &["--stiffness = -5", "expected"],
        ),
        case(
            "faults-controller",
            "faults --controllers c1,zz --out {out}",
            2,
            &["--controllers = zz", "c2"],
        ),
        case(
            "faults-duration",
            "faults --duration-s 0.001 --out {out}",
            2,
            &["--duration-s = 0.001", "expected"],
        ),
        case(
            "faults-scenario",
            "faults --scenario nosuch --out {out}",
            2,
            &["--scenario = nosuch"],
        ),
        // --- sizes that ran for hours, exhausted memory or overflowed (CLI audit) ---
        case(
            "simulate-duration-huge",
            "simulate --scenario long.toml --out {out}",
            2,
            &["duration_s", "1e308", "at most 20000 s", "samples a run"],
        )
        .with_file("long.toml", scenario_with("duration_s = 19.0", "duration_s = 1e308")),
        case(
            "faults-duration-huge",
            "faults --controllers c2 --duration-s 1e12 --out {out}",
            2,
            &["--duration-s = 1000000000000", "at most 20000 s"],
        ),
        case(
            "sweep-stiffness-huge",
            "sweep --controller passthrough --stiffness-n-per-m 1e308 --out {out}",
            2,
            &["stiffness", "1e308", "at most 1e9 N/m"],
        ),
        case(
            "sweep-k-max-huge",
            "sweep --controller passthrough --k-max-n-per-m 2e9 --out {out}",
            2,
            &["--k-max-n-per-m = 2000000000 is invalid", "at most 1e9 N/m"],
        ),
        case(
            "sweep-k-min-subnormal",
            "sweep --controller passthrough --k-min-n-per-m 5e-324 --out {out}",
            2,
            &["--k-min-n-per-m = 5e-324 is invalid", "at least 1e-6"],
        ),
        case(
            "faults-stiffness-huge",
            "faults --controllers c2 --duration-s 1 --stiffness-n-per-m 1e308 --out {out}",
            2,
            &["stiffness", "1e308", "at most 1e9 N/m"],
        ),
        case(
            "faults-noise-huge",
            "faults --controllers c2 --duration-s 1 --noise-m 1e308 --out {out}",
            2,
            &["noise", "1e308", "at most 1 m"],
        ),
        case(
            "chirp-f0-above-nyquist",
            "chirp --f0-hz 1e308 --out {out}/c.csv",
            2,
            &["f0", "1e308", "Nyquist"],
        ),
        case(
            "limits-damping-huge",
            "limits --mass-kg 0.285 --damping-ns-per-m 1e308",
            2,
            &["--damping-ns-per-m", "1e308", "from 1e-6 to 1e6"],
        ),
        case(
            "limits-damping-subnormal",
            "limits --mass-kg 0.285 --damping-ns-per-m 5e-324",
            2,
            &["--damping-ns-per-m = 5e-324 is invalid", "from 1e-6 to 1e6"],
        ),
        // replay: a log of another period, and an output over the input (CLI audit).
        case(
            "replay-period-mismatch",
            &replay("--period-s 0.001"),
            2,
            &["time_s median step = 0.002 s is invalid", "period_s = 0.001"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "replay-out-is-in",
            "replay --controller c1 --in traj.csv --out traj.csv",
            2,
            &["--out = traj.csv is the --in file"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        // A wall damping beyond a device's (the Z-width said "numerator is invalid: inf").
        case(
            "zwidth-wall-damping-huge",
            "zwidth --wall-damping-ns-per-m 1e308",
            2,
            &["--wall-damping-ns-per-m = 1e308 is invalid", "at most 1e6"],
        ),
        case(
            "sweep-wall-damping-huge",
            "sweep --controller c2 --points 3 --wall-damping-ns-per-m 1e308 --out {out}",
            2,
            &["--wall-damping-ns-per-m = 1e308 is invalid", "at most 1e6"],
        ),
        // A delay the controller cannot take is the flag's fault: exit 2, named (was exit 1).
        case(
            "sweep-delay-beyond-c2",
            "sweep --controller c2 --delay-samples 5 --out {out}",
            2,
            &["--delay-samples = 5 is invalid for controller c2", "at most 4"],
        ),
        case(
            "faults-delay-beyond-c2",
            "faults --controller c2 --delay-samples 16 --out {out}",
            2,
            &["--delay-samples = 16 is invalid for controller c2"],
        ),
        // An encoder coarser than the simulator's 1 m box (was labelled "encoder inf mm").
        case(
            "faults-encoder-huge",
            "faults --encoder-resolution-m 1e308 --out {out}",
            2,
            &["--encoder-resolution-m = 1e308 is invalid", "at most 1 m"],
        ),
        case(
            "scenario-encoder-huge",
            "simulate --scenario s.toml --controller c2 --out {out}",
            2,
            &["loop.encoder_resolution_m", "to 1 m"],
        )
        .with_file(
            "s.toml",
            scenario_with("encoder_resolution_m = ", "encoder_resolution_m = 2.0 #"),
        ),
        // Options the controller does not read are refused, not ignored (a review).
        case(
            "replay-vc-reference",
            &replay("--reference rendered").replace("c1", "vc"),
            2,
            &["--reference is invalid with --controller vc", "c1, c2"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        case(
            "replay-vc-boundary",
            &replay("--boundary linearised").replace("c1", "vc"),
            2,
            &["--boundary is invalid with --controller vc"],
        )
        .with_file("traj.csv", ok_traj.clone()),
        // An output over any other input file (a review: each used to replace its input).
        case(
            "replay-out-is-device-file",
            "replay --controller c1 --in traj.csv --device-file dev.toml --out dev.toml",
            2,
            &["--out = dev.toml is the --device-file file"],
        )
        .with_file("traj.csv", ok_traj.clone())
        .with_file("dev.toml", DEVICE_FILE),
        case(
            "identify-save-device-is-in",
            "identify --in log.csv --save-device log.csv",
            2,
            &["--save-device = log.csv is the --in file"],
        )
        .with_file("log.csv", "time_s,force_n,position_m\n0,0,0\n"),
        case(
            "run-log-is-scenario",
            "run --scenario p.toml --log p.toml --duration-s 0.2",
            2,
            &["--log = p.toml is the --scenario file"],
        )
        .with_file("p.toml", PAPER_SCENARIO),
        case(
            "chirp-out-is-device-file",
            "chirp --simulate-device --device-file dev.toml --out dev.toml",
            2,
            &["--out = dev.toml is the --device-file file"],
        )
        .with_file("dev.toml", DEVICE_FILE),
        // A negative number reaches the value's check (clap alone said "unexpected argument").
        case(
            "run-duration-negative",
            "run --duration-s -1",
            2,
            &["--duration-s = -1 is invalid", "expected"],
        ),
        // Shorter than half a period: no sample would run (it used to run one).
        case(
            "run-duration-below-a-sample",
            "run --duration-s 1e-9",
            2,
            &[
                "--duration-s = 1e-9 is invalid",
                "at least half a period (0.001 s at 500 Hz)",
            ],
        ),
        case(
            "sweep-stiffness-negative",
            "sweep --stiffness-n-per-m -5 --out {out}",
            2,
            &["--stiffness-n-per-m = -5 is invalid", "expected"],
        ),
        case(
            "limits-delay-negative",
            "limits --delay-samples -1",
            2,
            &["'-1'", "--delay-samples"],
        ),
        case(
            "limits-period-huge-is-short",
            "limits --period-s 1e300",
            2,
            &["--period-s = 1e300 is invalid"],
        ),
        // The bound the user moved is the one named: only the minimum was given here,
        // and it passed the default maximum.
        case(
            "region-min-above-default-max",
            "region --rate-min-n-per-m-s 5000 --out {dir}",
            2,
            &[
                "--rate-min-n-per-m-s = 5000 is invalid",
                "< --rate-max-n-per-m-s = 2000 (its default)",
            ],
        ),
        case(
            "region-max-below-given-min",
            "region --k-min-n-per-m 100 --k-max-n-per-m 10 --out {dir}",
            2,
            &["--k-max-n-per-m = 10 is invalid", "> --k-min-n-per-m = 100"],
        ),
        // A rate boundary at a stiffness no wall has (1e300 printed 300 digits).
        case(
            "limits-stiffness-beyond-walls",
            "limits --stiffness-n-per-m 2e9",
            2,
            &["--stiffness-n-per-m = 2000000000 is invalid", "0 to 1e9 N/m"],
        ),
        case(
            "sampled-limits-stiffness-beyond-walls",
            "limits --certificate sampled --stiffness-n-per-m 1e300",
            2,
            &["--stiffness-n-per-m = 1e300 is invalid", "0 to 1e9 N/m"],
        ),
        case(
            "sweep-initial-velocity-huge",
            "sweep --initial-velocity-m-per-s 1e300 --out {dir}",
            2,
            &["--initial-velocity-m-per-s = 1e300 is invalid", "at most 1e6 m/s"],
        ),
        // Rejected values in short form on every path (these printed 300 digits).
        case(
            "zwidth-coupling-for-passthrough-is-short",
            "zwidth --vc-stiffness-n-per-m 1e300",
            2,
            &["--vc-stiffness-n-per-m = 1e300 is invalid", "only vc has one"],
        ),
        case(
            "vc-stiffness-negative-is-short",
            "zwidth --controller vc --vc-stiffness-n-per-m -1e300",
            2,
            &["--vc-stiffness-n-per-m = -1e300 is invalid", "from 1e-6 to 1e9 N/m"],
        ),
        case(
            "zwidth-coupling-below-a-micro-newton-per-metre",
            "zwidth --controller vc --vc-stiffness-n-per-m 1e-300",
            2,
            &["--vc-stiffness-n-per-m = 1e-300 is invalid", "from 1e-6 to 1e9 N/m"],
        ),
        case(
            "zwidth-coupling-beyond-a-wall",
            "zwidth --controller vc --vc-stiffness-n-per-m 2e9",
            2,
            &["--vc-stiffness-n-per-m = 2000000000 is invalid", "from 1e-6 to 1e9 N/m"],
        ),
        case(
            "budget-quantum-beyond-a-metre",
            "budget --encoder-quantum-m 1.5",
            2,
            &["--encoder-quantum-m = 1.5 is invalid", "from 0 to 1 m"],
        ),
        case(
            "sweep-negative-stiffness-is-short",
            "sweep --k-min-n-per-m -1e300 --out {dir}",
            2,
            &["--k-min-n-per-m = -1e300 is invalid", "> 0"],
        ),
        case(
            "budget-quantum-negative-is-short",
            "budget --encoder-quantum-m -1e300",
            2,
            &["--encoder-quantum-m = -1e300 is invalid", "from 0 to 1 m"],
        ),
        case(
            "sweep-range-reversed-is-short",
            "sweep --k-min-n-per-m 1e9 --k-max-n-per-m 1e-6 --out {dir}",
            2,
            &["--k-max-n-per-m = 1e-6 is invalid", "> --k-min-n-per-m = 1000000000"],
        ),
        case(
            "c2d-prewarp-zero-names-the-flag",
            "c2d --method tustin --prewarp-hz 0",
            2,
            &["--prewarp-hz = 0 is invalid", "> 0"],
        ),
        // The C4 cap's ±5 % model box leaves the device bounds: the nominal value is named.
        case(
            "budget-mass-at-the-bound-names-the-model-box",
            "budget --mass-kg 1e6 --damping-ns-per-m 1",
            2,
            &["--mass-kg", "1000000", "model box"],
        ),
        case(
            "chirp-duration-huge-is-short",
            "chirp --duration-s 1e300 --out {dir}/c.csv",
            2,
            &["--duration-s = 1e300 is invalid", "(got 1e303)"],
        ),
    ]
}

#[test]
fn every_bad_input_is_refused_clearly() {
    let all = cases();
    assert!(all.len() >= 25, "only {} cases", all.len());
    let failures: Vec<String> = all.iter().filter_map(check).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
}

#[test]
fn good_input_still_succeeds() {
    // The same command lines with the bad value replaced: each must succeed, so the
    // cases above fail because of the value, not because of something else.
    let dir = scratch("good");
    std::fs::write(dir.join("traj.csv"), trajectory("0,0.001,1\n0.002,0.001,1\n")).unwrap();
    std::fs::write(
        dir.join("dev.toml"),
        "[device]\nmass_kg = 0.3\ndamping_ns_per_m = 0.7\n",
    )
    .unwrap();
    for args in [
        "limits --period-s 0.001",
        "limits --mass-kg 1 --damping-ns-per-m 1 --coulomb-n 0.1 --stiffness 5",
        "limits --device-file dev.toml",
        "replay --controller c1 --in traj.csv --out o.csv --force-limit-n 5",
        "replay --controller vc --vc-damping-ns-per-m 0.5 --in traj.csv --out o.csv",
        "c2d --method tustin --prewarp-hz 10",
        "zwidth --damping-points 2",
        // A single-file output into a directory that does not exist yet (made, as the
        // directory-writing commands make theirs).
        "replay --controller c1 --in traj.csv --out new/dir/o.csv",
        "chirp --out new/chirp/c.csv",
    ] {
        let out = Command::new(BIN)
            .args(args.split_whitespace())
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "`{args}` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A directory where one of a command's files goes: the command fails before it writes
/// any of its files, so a set of old results is not left half replaced (CLI audit).
#[test]
fn a_blocked_target_leaves_the_old_results_untouched() {
    for (name, args, blocked, old) in [
        (
            "sim",
            "simulate --controller passthrough --out {out}",
            "trace_stiffness.png",
            "trace.csv",
        ),
        (
            "sweep",
            "sweep --controller passthrough --points 2 --out {out}",
            "sweep.png",
            "sweep.csv",
        ),
        (
            "region",
            "region --resolution 20 --out {out}",
            "region_none_iss.png",
            "region_none.csv",
        ),
        (
            "region-sampled",
            "region --resolution 20 --certificate sampled --out {out}",
            "region_none_sampled.csv",
            "region_none.csv",
        ),
        ("bode", "bode --out {out}", "bode_summary.json", "fig6_bode.csv"),
        (
            "faults",
            "faults --controllers c2 --duration-s 1 --out {out}",
            "faults.json",
            "faults.md",
        ),
    ] {
        let dir = scratch(&format!("blocked-{name}"));
        let out = dir.join("out");
        std::fs::create_dir_all(out.join(blocked)).unwrap();
        std::fs::write(out.join(old), "an old result\n").unwrap();
        let args: Vec<String> = args
            .split_whitespace()
            .map(|a| a.replace("{out}", &out.to_string_lossy()))
            .collect();
        let run = Command::new(BIN).args(&args).current_dir(&dir).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(blocked) && stderr.contains("is a directory"),
            "{name}: {stderr}"
        );
        assert_eq!(
            std::fs::read_to_string(out.join(old)).unwrap(),
            "an old result\n",
            "{name}"
        );
        let mut entries: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        entries.sort();
        let mut want = vec![blocked.to_string(), old.to_string()];
        want.sort();
        assert_eq!(entries, want, "{name}: files written before the failure");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

// --- No lost or half data (issue #8, part 4) ---

/// PNG files end with the IEND chunk (length 0, type, CRC).
const PNG_END: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];

/// Whether `path` is a complete output file, judged by its format; `None` when
/// complete, else why not. `csv_rows` is the data-row count a complete CSV has, if known.
fn incomplete(path: &Path, csv_rows: Option<usize>) -> Option<String> {
    let bytes = std::fs::read(path).unwrap();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    match ext.as_str() {
        "png" => (!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.ends_with(&PNG_END)))
            .then(|| "PNG without its IEND end chunk".into()),
        "svg" => (!String::from_utf8_lossy(&bytes).trim_end().ends_with("</svg>")).then(|| "SVG without </svg>".into()),
        "json" => serde_json::from_slice::<serde_json::Value>(&bytes)
            .err()
            .map(|e| format!("JSON: {e}")),
        "csv" => {
            if !bytes.ends_with(b"\n") {
                return Some("CSV not ending in a newline".into());
            }
            let mut reader = csv::Reader::from_reader(bytes.as_slice());
            let mut rows = 0usize;
            for r in reader.records() {
                if let Err(e) = r {
                    return Some(format!("CSV: {e}"));
                }
                rows += 1;
            }
            match csv_rows {
                Some(want) if rows != want => Some(format!("CSV with {rows} rows, a complete one has {want}")),
                _ => None,
            }
        }
        _ => (bytes.is_empty() || !bytes.ends_with(b"\n")).then(|| "empty or not ending in a newline".into()),
    }
}

/// Starts `args`, SIGKILLs it once `kill_after_temp` distinct temporary files have
/// appeared in `out` (i.e. in the middle of writing the next one, or the run ends),
/// and returns the visible files and hidden leftovers found afterwards.
#[cfg(unix)]
fn kill_midway(args: &[&str], out: &Path, kill_after_temp: usize) -> (Vec<PathBuf>, Vec<String>, bool) {
    use std::collections::BTreeSet;
    use std::time::{Duration, Instant};
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut seen = BTreeSet::new();
    let start = Instant::now();
    let mut finished = false;
    while start.elapsed() < Duration::from_secs(120) {
        if child.try_wait().unwrap().is_some() {
            finished = true;
            break;
        }
        seen.extend(hidden_files(out));
        if seen.len() >= kill_after_temp {
            break;
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    if !finished {
        child.kill().unwrap(); // SIGKILL: no chance to clean up
    }
    child.wait().unwrap();
    (visible_files(out), hidden_files(out), finished)
}

/// Names (with their directory) of the hidden files under `dir`, recursively.
fn hidden_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(hidden_files(&p));
            } else if e.file_name().to_string_lossy().starts_with('.') {
                out.push(p.to_string_lossy().into_owned());
            }
        }
    }
    out
}

#[cfg(unix)]
#[test]
fn a_writer_killed_midway_leaves_only_complete_files() {
    const RESOLUTION: usize = 250;
    let dir = scratch("kill-region");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let csv = out.join("region_none.csv");
    // An old, complete result: a killed run must leave it or a complete new one.
    let old = "stiffness_n_per_m,rate_n_per_m_s,condition1,condition2,condition3,condition4,iss\n0,0,1,1,1,1,1\n";
    std::fs::write(&csv, old).unwrap();
    let res = RESOLUTION.to_string();
    let args = ["region", "--resolution", res.as_str(), "--out", out.to_str().unwrap()];
    let mut killed_mid_write = 0;
    // Kill while the 1st, 2nd, 4th … temporary file is being written (CSV, then the PNGs).
    for kill_after in [1, 2, 4, 6] {
        let (files, hidden, finished) = kill_midway(&args, &out, kill_after);
        if !finished {
            killed_mid_write += 1;
        }
        // The set is renamed into place only when all six files are written: a kill with at
        // least two figures still to draw leaves the old set, not the first new files.
        if !finished && kill_after <= 4 {
            assert_eq!(
                files,
                std::slice::from_ref(&csv),
                "kill after {kill_after} temp files: new files appeared"
            );
            assert_eq!(
                std::fs::read_to_string(&csv).unwrap(),
                old,
                "kill after {kill_after}: the CSV is new"
            );
        }
        for f in &files {
            if f == &csv && std::fs::read_to_string(f).map(|t| t == old).unwrap_or(false) {
                continue; // the old file, untouched
            }
            let rows = (f == &csv).then_some(RESOLUTION * RESOLUTION);
            if let Some(why) = incomplete(f, rows) {
                panic!(
                    "kill after {kill_after} temp files: {} is incomplete: {why}",
                    f.display()
                );
            }
        }
        for h in &hidden {
            assert!(h.contains(".tmp-"), "unexpected hidden leftover {h}");
        }
    }
    assert!(
        killed_mid_write >= 1,
        "the writer always finished before it could be killed"
    );
    // The killed runs' staged files are removed by the next run that writes the set.
    let status = Command::new(BIN)
        .args(args)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(
        hidden_files(&out),
        Vec::<String>::new(),
        "abandoned temporary files remain"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_completeness_check_catches_truncated_files() {
    let dir = scratch("truncated");
    let out = dir.join("out");
    let status = Command::new(BIN)
        .args(["region", "--resolution", "10", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let files = visible_files(&out);
    assert!(files.iter().any(|f| f.extension().is_some_and(|e| e == "png")));
    for f in &files {
        let is_csv = f.extension().is_some_and(|e| e == "csv");
        let rows = is_csv.then_some(100);
        assert_eq!(incomplete(f, rows), None, "{} complete", f.display());
        // Cut at two thirds, and at a line end for the CSV: both must be caught.
        let bytes = std::fs::read(f).unwrap();
        let mut cut = bytes.len() * 2 / 3;
        if is_csv {
            cut = bytes[..cut].iter().rposition(|&b| b == b'\n').unwrap() + 1;
        }
        std::fs::write(f, &bytes[..cut]).unwrap();
        assert!(
            incomplete(f, rows).is_some(),
            "{} truncated but judged complete",
            f.display()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `reproduce` (a long run writing ~100 files in several directories, REPORT.md
/// last) killed midway leaves only complete files: the old REPORT.md or a complete
/// new one, and no partial CSV, PNG, SVG or JSON anywhere (all of them are renamed
/// into place at the end, so a kill before then leaves only the old REPORT.md).
#[cfg(unix)]
#[test]
fn reproduce_killed_midway_leaves_no_partial_file() {
    let dir = scratch("kill-reproduce");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let report = out.join("REPORT.md");
    let old = "# old report\n";
    std::fs::write(&report, old).unwrap();
    let args = ["reproduce", "--region-resolution", "40", "--out", out.to_str().unwrap()];
    let mut killed_mid_write = 0;
    for kill_after in [3, 15, 40] {
        let (files, hidden, finished) = kill_midway(&args, &out, kill_after);
        if !finished {
            killed_mid_write += 1;
            // Tens of files were still to come: nothing new is visible yet.
            assert_eq!(
                files,
                std::slice::from_ref(&report),
                "kill after {kill_after} temp files: new files appeared"
            );
            assert_eq!(
                std::fs::read_to_string(&report).unwrap(),
                old,
                "kill after {kill_after}: REPORT.md is new"
            );
        }
        for f in &files {
            if f == &report && std::fs::read_to_string(f).map(|t| t == old).unwrap_or(false) {
                continue;
            }
            if let Some(why) = incomplete(f, None) {
                panic!(
                    "kill after {kill_after} temp files: {} is incomplete: {why}",
                    f.display()
                );
            }
        }
        for h in &hidden {
            assert!(h.contains(".tmp-"), "unexpected hidden leftover {h}");
        }
    }
    assert!(
        killed_mid_write >= 1,
        "reproduce always finished before it could be killed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
