//! The committed header must be what cbindgen generates from `src/lib.rs` today.
//! Regenerate it with `HISS_UPDATE_HEADER=1 cargo test -p haptic-iss-ffi --test header`.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .unwrap();
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let header = dir.join("include/haptic_iss.h");
    if std::env::var_os("HISS_UPDATE_HEADER").is_some() {
        let tmp = dir.join("include/.haptic_iss.h.tmp");
        std::fs::write(&tmp, &generated).unwrap();
        std::fs::rename(&tmp, &header).unwrap();
        return;
    }
    let committed = std::fs::read(&header).unwrap_or_default();
    assert!(
        committed == generated,
        "crates/ffi/include/haptic_iss.h is stale; regenerate it with \
         HISS_UPDATE_HEADER=1 cargo test -p haptic-iss-ffi --test header"
    );
    // The header declares every entry point of the ABI.
    let text = String::from_utf8(generated).unwrap();
    for f in [
        "hiss_controller_new",
        "hiss_controller_step",
        "hiss_controller_step_block",
        "hiss_controller_reset",
        "hiss_controller_diagnostics",
        "hiss_controller_destroy",
        "hiss_multi_axis_new",
        "hiss_multi_axis_step",
        "hiss_iss_limits",
        "hiss_zwidth_request_default",
        "hiss_zwidth",
        "hiss_budget_request_default",
        "hiss_budget",
        "hiss_sampled_certificate",
    ] {
        assert!(text.contains(&format!(" {f}(")), "{f} missing from the header");
    }
}
