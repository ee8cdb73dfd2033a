//! Benchmarks: the descriptor of a real IKEA mesh and of the 35k-triangle library chair
//! `stool_agne_0007` (the size of an evolved offspring), one distance and 400 distances
//! between library shapes (single thread), the
//! distance matrix of 100 shapes of the shipped library, and farthest-point selection of
//! half of them through the matrix and with capped distances.
//!
//! `FAME_SHARED` overrides the shared folder (default `../shared` from the workspace); the
//! box-chair fixture stands in for the IKEA mesh when it is absent.

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::Shape;
use fame_geom::testutil::{box_chair, box_table};
use fame_lfd::{
    LightFieldDescriptor, distance_matrix, farthest_point_selection, farthest_point_selection_of,
};
use std::hint::black_box;
use std::path::PathBuf;

fn shared() -> PathBuf {
    std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"))
}

/// The IKEA chair `chair_agam_0005`, or the box-chair fixture.
fn ikea_chair() -> (String, Shape) {
    let path = shared().join("data/ikea-furniture/objects/chair_agam_0005.xml");
    match fame_geom::io::read_mjcf(&path) {
        Ok(import) => ("chair_agam_0005".into(), import.shape),
        Err(e) => {
            eprintln!("{}: {e}; using the box chair", path.display());
            ("box_chair".into(), box_chair())
        }
    }
}

/// Descriptors of the first 100 shapes of the shipped library (repeated if fewer).
fn library_descriptors() -> Vec<LightFieldDescriptor> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let paths = fame_geom::io::find_glb_files(&root).unwrap_or_default();
    let mut ds: Vec<LightFieldDescriptor> = paths
        .iter()
        .take(100)
        .filter_map(|p| fame_geom::io::read_glb(p).ok())
        .filter_map(|s| LightFieldDescriptor::from_shape(&s).ok())
        .collect();
    if ds.is_empty() {
        for s in [box_chair(), box_table()] {
            ds.push(LightFieldDescriptor::from_shape(&s).expect("fixture descriptor"));
        }
    }
    let n = ds.len();
    for i in n..100 {
        ds.push(ds[i % n].clone());
    }
    ds
}

fn bench(c: &mut Criterion) {
    let (name, chair) = ikea_chair();
    let mut g = c.benchmark_group("descriptor");
    g.sample_size(10);
    g.bench_function(&name, |b| {
        b.iter(|| LightFieldDescriptor::from_shape(black_box(&chair)))
    });
    let agne =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library/stool/stool_agne_0007.glb");
    match fame_geom::io::read_glb(&agne) {
        Ok(shape) => {
            g.bench_function("stool_agne_0007", |b| {
                b.iter(|| LightFieldDescriptor::from_shape(black_box(&shape)))
            });
        }
        Err(e) => eprintln!("{}: {e}; skipping its descriptor bench", agne.display()),
    }
    g.finish();

    let a = LightFieldDescriptor::from_shape(&chair).expect("chair descriptor");
    let t = LightFieldDescriptor::from_shape(&box_table()).expect("table descriptor");
    c.bench_function("distance/pair_single_thread", |b| {
        b.iter(|| black_box(&a).distance(black_box(&t)))
    });

    let set = library_descriptors();
    // 20 × 20 = 400 pairs of different library shapes: the time per pair is the iteration
    // time over 400 (`scripts/bench.sh` divides it).
    c.bench_function("distance/400_library_pairs", |b| {
        b.iter(|| {
            let mut sum = 0u64;
            for x in &set[..20] {
                for y in &set[50..70] {
                    sum += u64::from(black_box(x).distance(black_box(y)));
                }
            }
            sum
        })
    });
    let mut g = c.benchmark_group("matrix");
    g.sample_size(10);
    g.bench_function("100_library_shapes", |b| {
        b.iter(|| distance_matrix(black_box(&set)))
    });
    g.finish();

    // Diversity selection keeping half: through the matrix (the baseline) and from the
    // descriptors with capped distances; both pick the same shapes.
    let mut g = c.benchmark_group("farthest_point_half");
    g.sample_size(10);
    g.bench_function("100_library_shapes_via_matrix", |b| {
        b.iter(|| farthest_point_selection(&distance_matrix(black_box(&set)), 0.5, 1))
    });
    g.bench_function("100_library_shapes_capped", |b| {
        b.iter(|| farthest_point_selection_of(black_box(&set), 0.5, 1))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
