//! Times the LFD distance over every ordered pair of library shapes, on one thread, and
//! prints a checksum of the distances (to check that a faster distance is bit-identical):
//!
//! ```sh
//! cargo run --release -p fame-lfd --example pairs -- 40
//! ```
//!
//! The first argument is the number of library shapes, spread evenly over the sorted list
//! of `data/library` (default 40); the second the number of timed passes over all pairs
//! (default 5; the best is reported). The criterion figure is `distance/400_library_pairs`
//! in `benches/lfd.rs`.

use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(40)
        .max(2);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let paths = fame_geom::io::find_glb_files(&root).expect("library");
    let step = (paths.len() / n).max(1);
    let ds: Vec<LightFieldDescriptor> = paths
        .iter()
        .step_by(step)
        .take(n)
        .map(|p| {
            LightFieldDescriptor::from_shape(&fame_geom::io::read_glb(p).expect("glb"))
                .expect("lfd")
        })
        .collect();
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5)
        .max(1);
    let mut best = f64::MAX;
    let mut sum = 0u64;
    let mut hash = 0u64;
    for _ in 0..reps {
        sum = 0;
        hash = 0;
        let t = Instant::now();
        for a in &ds {
            for b in &ds {
                let d = a.distance(b);
                sum += u64::from(d);
                hash = hash.rotate_left(5) ^ u64::from(d);
            }
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    let pairs = (ds.len() * ds.len()) as f64;
    println!(
        "{} shapes, {} pairs: {:.2} us a pair (best of {reps}); sum {sum} hash {hash:016x}",
        ds.len(),
        pairs,
        best / pairs * 1e6
    );
}
