//! Shared helpers of the CLI integration tests: run the real binary, read its JSON,
//! expect a usage error, make a scratch directory. Each test file includes this module
//! with `mod support;` and uses what it needs.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `haptic-iss` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_haptic-iss"))
}

/// Runs the binary with `args` and returns its output, whatever the exit code.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run haptic-iss")
}

/// Runs and expects success; returns stdout as text.
pub fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 stdout")
}

/// Runs and expects success; parses stdout as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(args)).expect("valid JSON on stdout")
}

/// Reads a JSON file.
pub fn json_file(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read JSON file")).expect("valid JSON file")
}

/// Runs and expects exit code 2 (bad input); returns stderr.
pub fn usage_error(args: &[&str]) -> String {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

/// Runs, expects exit code 2 and `needle` in stderr.
pub fn fails_with_input_error(args: &[&str], needle: &str) {
    let err = usage_error(args);
    assert!(err.contains(needle), "{args:?}: expected '{needle}' in: {err}");
}

/// A fresh, empty scratch directory unique to this process and `name`.
pub fn tmp(name: &str) -> PathBuf {
    let exe = std::env::current_exe().ok();
    let stem = exe
        .as_deref()
        .and_then(Path::file_stem)
        .and_then(|s| s.to_str())
        .unwrap_or("cli")
        .to_owned();
    let dir = std::env::temp_dir().join(format!("hiss-{stem}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch directory");
    dir
}

/// The path as `&str` (test paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// An array of JSON numbers as `f64`.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("JSON array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// `|a − b| ≤ rel·|b|`.
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// Asserts that a JSON document carries the current schema version.
pub fn assert_schema(v: &serde_json::Value) {
    assert_eq!(
        v["schema_version"].as_u64(),
        Some(u64::from(haptic_iss_core::SCHEMA_VERSION)),
        "schema_version missing or wrong in {v}"
    );
}
