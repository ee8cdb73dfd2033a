//! A small timing loop to run under a profiler (`perf record`), one thread:
//!
//! ```sh
//! cargo build --release -p fame-lfd --example profile
//! RAYON_NUM_THREADS=1 perf record target/release/examples/profile desc 20
//! target/release/examples/profile dist 20
//! ```
//!
//! `desc N` times N descriptors of the IKEA chair `chair_agam_0005` (the box chair when the
//! shared folder is absent; `FAME_SHARED` overrides it), `dist N` times 500 N distances
//! between it and the box table; no mode does both. A third argument names a `.glb` shape
//! to use instead of the IKEA chair, for example the 35k-triangle library chair:
//!
//! ```sh
//! target/release/examples/profile desc 20 data/library/stool/stool_agne_0007.glb
//! ```

use fame_geom::testutil::{box_chair, box_table};
use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let shared = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    let shape = match std::env::args().nth(3) {
        Some(glb) => match fame_geom::io::read_glb(std::path::Path::new(&glb)) {
            Ok(shape) => shape,
            Err(e) => {
                eprintln!("{glb}: {e}");
                std::process::exit(1);
            }
        },
        None => {
            let path = shared.join("data/ikea-furniture/objects/chair_agam_0005.xml");
            match fame_geom::io::read_mjcf(&path) {
                Ok(import) => import.shape,
                Err(e) => {
                    eprintln!("{}: {e}; using the box chair", path.display());
                    box_chair()
                }
            }
        }
    };
    let triangles: usize = shape.parts.iter().map(|p| p.mesh.triangles().len()).sum();
    eprintln!("{} triangles", triangles);
    let mode = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20)
        .max(1);
    let d = LightFieldDescriptor::from_shape(&shape).expect("descriptor");
    let t = LightFieldDescriptor::from_shape(&box_table()).expect("descriptor");
    if mode != "dist" {
        let s = Instant::now();
        for _ in 0..n {
            std::hint::black_box(LightFieldDescriptor::from_shape(&shape).expect("descriptor"));
        }
        let ms = s.elapsed().as_secs_f64() * 1e3 / n as f64;
        println!("descriptor: {ms:.2} ms");
    }
    if mode != "desc" {
        let m = n * 500;
        let s = Instant::now();
        let mut sum = 0u64;
        for _ in 0..m {
            sum += u64::from(std::hint::black_box(&d).distance(std::hint::black_box(&t)));
        }
        let us = s.elapsed().as_secs_f64() * 1e6 / m as f64;
        println!("distance: {us:.2} us (checksum {sum})");
    }
}
