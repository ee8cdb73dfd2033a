//! Integration tests of fame-geom.

mod contacts;
mod io_glb;
mod io_ikea;
mod io_obj;
mod io_off;
mod placement;
mod sampling;
mod shapes;
mod stability;

use std::path::PathBuf;

/// The `shared/` folder beside the project root (override with `FAME_SHARED`), or `None`
/// with a printed reason, so that tests reading it skip on a fresh clone.
pub(crate) fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    if dir.join("data").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipping: {} not found (set FAME_SHARED to the shared folder)",
            dir.display()
        );
        None
    }
}
