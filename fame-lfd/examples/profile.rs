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
//! to use instead of the IKEA chair (any file `fame_geom::io::read_any` reads), for example
//! the 35k-triangle library chair, or a folder, whose supported files are all described in
//! each pass (the baseline example's 58 meshes are in `IN` under its output folder):
//!
//! ```sh
//! target/release/examples/profile desc 20 data/library/stool/stool_agne_0007.glb
//! RAYON_NUM_THREADS=1 target/release/examples/profile desc 5 target/bench/lfd-compare/in
//! ```

use fame_geom::io::SUPPORTED_EXTENSIONS;
use fame_geom::testutil::{box_chair, box_table};
use fame_lfd::LightFieldDescriptor;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let shared = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    let shapes: Vec<fame_geom::Shape> = match std::env::args().nth(3).map(PathBuf::from) {
        Some(path) => {
            let mut files = vec![path.clone()];
            if path.is_dir() {
                files = std::fs::read_dir(&path)
                    .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
                    .unwrap_or_default();
                files.retain(|f| {
                    f.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                        SUPPORTED_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str())
                    })
                });
                files.sort();
            }
            files
                .iter()
                .map(|f| match fame_geom::io::read_any(f) {
                    Ok(loaded) => loaded.shape,
                    Err(e) => {
                        eprintln!("{}: {e}", f.display());
                        std::process::exit(1);
                    }
                })
                .collect()
        }
        None => vec![{
            let path = shared.join("data/ikea-furniture/objects/chair_agam_0005.xml");
            match fame_geom::io::read_mjcf(&path) {
                Ok(import) => import.shape,
                Err(e) => {
                    eprintln!("{}: {e}; using the box chair", path.display());
                    box_chair()
                }
            }
        }],
    };
    if shapes.is_empty() {
        eprintln!("no shapes to describe");
        std::process::exit(1);
    }
    let triangles: usize = shapes
        .iter()
        .flat_map(|s| &s.parts)
        .map(|p| p.mesh.triangles().len())
        .sum();
    eprintln!("{} shapes, {triangles} triangles", shapes.len());
    let shape = &shapes[0];
    let mode = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20)
        .max(1);
    let d = LightFieldDescriptor::from_shape(shape).expect("descriptor");
    let t = LightFieldDescriptor::from_shape(&box_table()).expect("descriptor");
    if mode != "dist" {
        let s = Instant::now();
        for _ in 0..n {
            for shape in &shapes {
                std::hint::black_box(LightFieldDescriptor::from_shape(shape).expect("descriptor"));
            }
        }
        let ms = s.elapsed().as_secs_f64() * 1e3 / (n * shapes.len()) as f64;
        println!("descriptor: {ms:.2} ms per shape");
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
