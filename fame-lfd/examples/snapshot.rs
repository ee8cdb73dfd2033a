//! Prints the digest of the descriptors of every shape of the shipped library, the file
//! `tests/data/library-digests.txt` that the `snapshot` test compares against:
//!
//! ```sh
//! cargo run --release -p fame-lfd --example snapshot > /tmp/digests.txt
//! ```
//!
//! The test's file keeps the lines of the first library's 123 shapes only (see the test).
//!
//! One line per shape: its path under `data/library`, then the FNV-1a 64-bit hashes of the
//! ART, FD, circularity and eccentricity byte arrays (v1.8 layout).

use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let paths = fame_geom::io::find_glb_files(&root).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    for p in &paths {
        let rel = p.strip_prefix(&root).unwrap_or(p).display().to_string();
        let shape = match fame_geom::io::read_glb(p) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{}: {e}", p.display());
                std::process::exit(1);
            }
        };
        let line = match LightFieldDescriptor::from_shape(&shape) {
            Ok(d) => {
                let b = d.to_bytes();
                format!(
                    "{rel} {:016x} {:016x} {:016x} {:016x}",
                    fnv1a(&b.art),
                    fnv1a(&b.fd),
                    fnv1a(&b.cir),
                    fnv1a(&b.ecc)
                )
            }
            Err(e) => format!("{rel} error {e}"),
        };
        println!("{line}");
    }
}
