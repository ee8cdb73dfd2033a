//! Integration tests of the `fame` command and of the shipped data.

mod bad_inputs;
#[cfg(feature = "serve")]
mod browser;
mod cli;
mod commands;
mod crash;
mod fuzz_corpora;
mod gallery;
mod library;
mod shards;

use std::path::{Path, PathBuf};

/// The workspace root.
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The `shared/` folder beside the project root (override with `FAME_SHARED`), or `None`
/// with a printed reason.
pub(crate) fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared"));
    if dir.join("data").is_dir() {
        Some(dir)
    } else {
        assert!(
            !require_shared(),
            "FAME_REQUIRE_SHARED=1 but {} is missing (set FAME_SHARED to the shared folder)",
            dir.display()
        );
        eprintln!(
            "skipping: {} not found (set FAME_SHARED to the shared folder)",
            dir.display()
        );
        None
    }
}

/// Runs the `fame` binary with `args`, returning (exit code, stdout, stderr).
pub(crate) fn fame(args: &[&str]) -> (i32, String, String) {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_fame"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the fame binary runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// Whether tests that need `../shared` must fail instead of skipping when it is missing
/// (`FAME_REQUIRE_SHARED=1`, set by `.ci/run` whenever `../shared` is present).
pub(crate) fn require_shared() -> bool {
    std::env::var("FAME_REQUIRE_SHARED").is_ok_and(|v| v == "1")
}
