//! Integration tests of fame-func.

mod determinism;
mod embed;
mod judged;
mod library;
mod partial;
mod partial_props;
mod plugin;
mod points;
mod predict;
mod quality;
mod reference;
mod regression;
mod spaces;
mod units;

use std::path::PathBuf;

/// The shared folder (`../shared` or `$FAME_SHARED`), or `None` with a printed skip reason.
pub(crate) fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    if dir.join("reference").is_dir() {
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

/// Whether tests that need `../shared` must fail instead of skipping when it is missing
/// (`FAME_REQUIRE_SHARED=1`, set by `.ci/run` whenever `../shared` is present).
pub(crate) fn require_shared() -> bool {
    std::env::var("FAME_REQUIRE_SHARED").is_ok_and(|v| v == "1")
}
