//! Integration tests of fame-func.

mod determinism;
mod library;
mod partial;
mod partial_props;
mod predict;
mod quality;
mod reference;
mod regression;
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
        eprintln!(
            "skipping: {} not found (set FAME_SHARED to the shared folder)",
            dir.display()
        );
        None
    }
}
