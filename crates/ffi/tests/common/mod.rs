//! Shared by the tests of the C ABI: the static library of this build, the C compiler
//! (`cc`, or `$CC`) with the examples' strict flags, the `key=value` lines the examples
//! print, and the status and message of a call through the rlib.
#![allow(dead_code, clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use haptic_iss_ffi::HissStatus;
use std::collections::HashMap;
use std::ffi::{c_char, CStr};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The value a `hiss_*_default` call writes (it must return `HISS_STATUS_OK`).
pub fn default_of<T>(write: unsafe extern "C" fn(*mut T) -> HissStatus) -> T {
    let mut v = std::mem::MaybeUninit::uninit();
    // SAFETY: the pointer is valid for one write; the call returned OK, so it wrote one.
    assert_eq!(unsafe { write(v.as_mut_ptr()) }, HissStatus::Ok);
    unsafe { v.assume_init() }
}

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `target/<profile>` of this test binary (`target/<profile>/deps/<test>-…`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

/// The static library of this build: `cargo test` leaves it in deps/; only `cargo
/// build` copies it up to the profile directory. The one of this build is preferred.
pub fn static_lib() -> PathBuf {
    let candidates = [
        profile_dir().join("deps/libhaptic_iss_ffi.a"),
        profile_dir().join("libhaptic_iss_ffi.a"),
    ];
    candidates.iter().find(|p| p.exists()).cloned().unwrap_or_else(|| {
        panic!(
            "static library not found at {} or {}",
            candidates[0].display(),
            candidates[1].display()
        )
    })
}

/// Compiles `source` (a path under the repository root, or C text when it does not end
/// in `.c`) with `-std=c99 -Wall -Wextra -Werror -pedantic -O1` and the header, plus
/// `extra` arguments before `-o`, into `CARGO_TARGET_TMPDIR/<output>`.
pub fn compile(source: &str, output: &str, extra: &[&str]) -> PathBuf {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let src = if source.ends_with(".c") {
        root().join(source)
    } else {
        let p = tmp.join(format!("{output}.c"));
        std::fs::write(&p, source).unwrap();
        p
    };
    let out = tmp.join(output);
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1", "-I"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("include"))
        .arg(&src)
        .args(extra)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(status.success(), "C compilation of {source} failed");
    out
}

/// A C example linked against the static library of this build.
pub fn compile_program(source: &str, output: &str) -> PathBuf {
    let lib = static_lib();
    let lib = lib.to_str().unwrap();
    compile(source, output, &[lib, "-lm", "-lpthread", "-ldl"])
}

/// `key=value` pairs separated by spaces (`message=` is always last and runs to the end
/// of the line).
pub fn fields(line: &str) -> HashMap<String, String> {
    let mut out = HashMap::new();
    let mut rest = line;
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].rsplit(' ').next().unwrap().to_string();
        let after = &rest[eq + 1..];
        let (value, next) = if key == "message" {
            (after.to_string(), "")
        } else {
            let end = after.find(' ').unwrap_or(after.len());
            (after[..end].to_string(), &after[end..])
        };
        out.insert(key, value);
        rest = next;
    }
    out
}

/// Runs the C example `source` (see [`compile_program`]) to success; returns its
/// standard output.
pub fn run_example(source: &str, output: &str) -> String {
    let exe = compile_program(source, output);
    let run = Command::new(&exe).output().unwrap();
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert!(
        run.status.success(),
        "{source} failed: {stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    stdout
}

/// The fields of the first line of `stdout` that starts with `prefix`.
pub fn line(stdout: &str, prefix: &str) -> HashMap<String, String> {
    fields(
        stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no line starting with {prefix:?} in\n{stdout}")),
    )
}

/// Runs `f` with a message buffer; returns its status and message (empty exactly when
/// the status is OK).
pub fn with_err(f: impl FnOnce(*mut c_char, usize) -> HissStatus) -> (HissStatus, String) {
    let mut err = [1 as c_char; 256];
    let st = f(err.as_mut_ptr(), err.len());
    // SAFETY: the ABI writes a NUL-terminated message into the buffer.
    let msg = unsafe { CStr::from_ptr(err.as_ptr()) }.to_str().unwrap().to_string();
    assert_eq!(st == HissStatus::Ok, msg.is_empty(), "{st:?}: {msg:?}");
    (st, msg)
}
