//! Descriptors of the shipped library stay byte-identical to a saved snapshot.
//!
//! `tests/data/library-digests.txt` was written by the `snapshot` example before the
//! speed work on the feature code; a changed byte in any descriptor changes a hash. It lists
//! the 123 shapes of the first library (at their current paths): when the library's second
//! wave came in, 111 of them kept their digests and the 12 whose geometry changed (decimated,
//! or IKEA models brought to real size) were regenerated; the other shapes are left out so
//! that the test does not get slower as the library grows.

use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn library_descriptors_match_the_snapshot() {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.join("../data/library");
    let digests = std::fs::read_to_string(manifest.join("tests/data/library-digests.txt"))
        .expect("snapshot file");
    let lines: Vec<&str> = digests.lines().collect();
    assert!(lines.len() >= 100, "{} snapshot lines", lines.len());
    let check = |line: &&str| -> Option<String> {
        let mut f = line.split(' ');
        let rel = f.next().expect("path");
        let expected: Vec<&str> = f.collect();
        let shape = fame_geom::io::read_glb(&root.join(rel)).expect("library shape");
        let b = LightFieldDescriptor::from_shape(&shape)
            .expect("descriptor")
            .to_bytes();
        let got: Vec<String> = [&b.art, &b.fd, &b.cir, &b.ecc]
            .iter()
            .map(|a| format!("{:016x}", fnv1a(a)))
            .collect();
        (got != expected).then(|| format!("{rel}: expected {expected:?}, got {got:?}"))
    };
    #[cfg(feature = "parallel")]
    let bad: Vec<String> = {
        use rayon::prelude::*;
        lines.par_iter().filter_map(check).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let bad: Vec<String> = lines.iter().filter_map(check).collect();
    assert!(bad.is_empty(), "{} changed:\n{}", bad.len(), bad.join("\n"));
}
