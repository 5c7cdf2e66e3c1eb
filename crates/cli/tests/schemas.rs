//! Every `--json` output and every JSON file a command writes carries the current
//! `schema_version` as its first key (docs/SCHEMAS.md), for every command.

mod support;
use std::path::Path;
use support::*;

/// The first key of a JSON object as written (serde_json's map sorts keys, so read text).
fn first_key(text: &str) -> String {
    let start = text.find('"').expect("a key");
    let end = text[start + 1..].find('"').expect("a closing quote") + start + 1;
    text[start + 1..end].to_string()
}

fn check_text(what: &str, text: &str) {
    assert_eq!(first_key(text), "schema_version", "{what}: first key");
    let v: serde_json::Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_schema(&v);
}

fn check_stdout(args: &[&str]) {
    check_text(&args.join(" "), &ok(args));
}

fn check_json_files(dir: &Path) -> usize {
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            n += check_json_files(&p);
        } else if p.extension().is_some_and(|e| e == "json") {
            check_text(&p.display().to_string(), &std::fs::read_to_string(&p).unwrap());
            n += 1;
        }
    }
    n
}

#[test]
fn every_json_output_and_file_has_the_schema_version_first() {
    let dir = tmp("schemas");
    let out = |name: &str| dir.join(name);
    check_stdout(&["c2d", "--method", "zoh", "--json"]);
    check_stdout(&["limits", "--json"]);
    check_stdout(&["limits", "--certificate", "weighted", "--json"]);
    check_stdout(&["limits", "--certificate", "sampled", "--json"]);
    check_stdout(&["zwidth", "--json"]);
    check_stdout(&["budget", "--json"]);
    check_stdout(&["region", "--resolution", "20", "--json", "--out", s(&out("region"))]);
    check_stdout(&["simulate", "--controller", "c4", "--json", "--out", s(&out("simulate"))]);
    check_stdout(&[
        "sweep",
        "--controller",
        "c1,c4",
        "--stiffness-n-per-m",
        "300,3000",
        "--json",
        "--out",
        s(&out("sweep")),
    ]);
    check_stdout(&[
        "faults",
        "--controller",
        "c4",
        "--stiffness-n-per-m",
        "1000",
        "--json",
        "--out",
        s(&out("faults")),
    ]);
    let log = out("log.csv");
    check_stdout(&[
        "chirp",
        "--duration-s",
        "4",
        "--simulate-device",
        "--out",
        s(&log),
        "--json",
    ]);
    check_stdout(&["identify", "--in", s(&log), "--json"]);
    let traj = out("traj.csv");
    std::fs::write(
        &traj,
        "time_s,position_m,env_force_n\n0,0.001,1\n0.002,0.002,2\n0.004,0.003,3\n",
    )
    .unwrap();
    check_stdout(&[
        "replay",
        "--controller",
        "c2",
        "--in",
        s(&traj),
        "--out",
        s(&out("replay.csv")),
        "--json",
    ]);
    check_stdout(&[
        "run",
        "--device",
        "sim",
        "--duration-s",
        "0.2",
        "--realtime-priority",
        "0",
        "--watchdog-periods",
        "1000",
        "--json",
    ]);
    ok(&["bode", "--out", s(&out("bode"))]);
    // The JSON files written above: metrics.json, sweep.json, faults.json, bode_summary.json, …
    assert!(check_json_files(&dir) >= 4);
}

#[test]
fn reproduce_writes_only_versioned_json() {
    let dir = tmp("schemas-reproduce");
    ok(&["reproduce", "--region-resolution", "20", "--out", s(&dir)]);
    assert!(check_json_files(&dir) >= 2);
}
