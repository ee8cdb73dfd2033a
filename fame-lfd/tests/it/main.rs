//! Integration tests of fame-lfd: reference camera data, descriptors, the distance, selection.

mod chen;
mod descriptor;
mod distance;
mod reference;
mod select;
mod snapshot;

use fame_geom::Shape;
use fame_geom::testutil::{box_chair, box_part, box_table};
use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The shared folder, or `None` (with the reason printed) when it is absent.
pub(crate) fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    if dir.join("reference/fame-icon-data/lfd").is_dir() {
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

pub(crate) fn chair2() -> Shape {
    // A chair with a taller back and shorter legs than the box chair.
    let mut s = Shape::new("chair2");
    s.parts
        .push(box_part(0, "seat", [0.0, 0.0, 0.3], [0.5, 0.5, 0.35], None));
    s.parts.push(box_part(
        1,
        "back",
        [0.0, 0.45, 0.35],
        [0.5, 0.5, 1.0],
        None,
    ));
    for (i, (x, y)) in [(0.0, 0.0), (0.45, 0.0), (0.0, 0.45), (0.45, 0.45)]
        .into_iter()
        .enumerate()
    {
        s.parts.push(box_part(
            2 + i as u32,
            "leg",
            [x, y, 0.0],
            [x + 0.05, y + 0.05, 0.3],
            None,
        ));
    }
    s
}

pub(crate) fn descriptors() -> &'static [LightFieldDescriptor; 3] {
    static D: OnceLock<[LightFieldDescriptor; 3]> = OnceLock::new();
    D.get_or_init(|| {
        [box_chair(), chair2(), box_table()]
            .map(|s| LightFieldDescriptor::from_shape(&s).expect("descriptor"))
    })
}

/// Whether tests that need `../shared` must fail instead of skipping when it is missing
/// (`FAME_REQUIRE_SHARED=1`, set by `.ci/run` whenever `../shared` is present).
pub(crate) fn require_shared() -> bool {
    std::env::var("FAME_REQUIRE_SHARED").is_ok_and(|v| v == "1")
}
