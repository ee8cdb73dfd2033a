//! Speed of functionality partial matching of a library chair against the default knowledge
//! base: scored by its own category's model (the default, as offspring are), by every model,
//! and with the proto-patch fields predicted instead of taken from the labels; next to the
//! implementation before the caches (`fame_func::baseline`, every model) measured in the
//! same run. Per-offspring timing is `cargo bench -p fame-evolve --bench generation`
//! (group `fitness`).
//!
//! Also: parsing the built-in knowledge base (`KnowledgeBase::default_model`, what a program
//! pays once at start) and reading it from a file as `fame train` writes it.
//!
//! `cargo bench -p fame-func --bench partial`

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fame_func::descriptor::{ShapePoints, point_descriptors, point_descriptors_all_pairs};
use fame_func::{Categories, KnowledgeBase, PartialParams, Patches, SubsetScorer, baseline};
use fame_geom::Shape;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let files = fame_geom::io::find_glb_files(&root.join("data/library")).unwrap_or_default();
    if files.is_empty() {
        eprintln!("skipping: no shipped library");
        return;
    }
    let shapes: Vec<Shape> = files
        .iter()
        .filter_map(|p| fame_geom::io::read_glb(p).ok())
        .collect();
    let kb = KnowledgeBase::default_model().expect("the built-in knowledge base parses");
    let Some(shape) = shapes.iter().find(|s| s.name == "chair_agam_0005") else {
        eprintln!("skipping: chair_agam_0005 is not in the library");
        return;
    };
    let params = PartialParams::default();
    let m = kb.partial_match(shape, &params).expect("partial match");
    eprintln!(
        "{}: {} parts, {} samples, {} models, {} subsets evaluated",
        shape.name,
        shape.parts.len(),
        shape.parts.iter().map(|p| p.samples.len()).sum::<usize>(),
        kb.models.len(),
        m.subsets_scored
    );
    let mut g = c.benchmark_group("partial");
    g.sample_size(10);
    let mut all = params.clone();
    all.score.categories = Categories::All;
    let mut predicted = params.clone();
    predicted.score.patches = Patches::Predicted;
    g.bench_function("partial_match_chair_10_parts_own_category", |b| {
        b.iter(|| kb.partial_match(shape, &params).expect("partial match"))
    });
    g.bench_function("partial_match_chair_10_parts_own_category_predicted", |b| {
        b.iter(|| kb.partial_match(shape, &predicted).expect("partial match"))
    });
    g.bench_function("partial_match_chair_10_parts_all_categories", |b| {
        b.iter(|| kb.partial_match(shape, &all).expect("partial match"))
    });
    g.bench_function(
        "baseline_partial_match_chair_10_parts_all_categories",
        |b| b.iter(|| baseline::partial_match(&kb, shape, &all).expect("partial match")),
    );
    g.bench_function("subset_scorer_new", |b| {
        b.iter(|| SubsetScorer::new(&kb, shape))
    });
    let points = ShapePoints::from_shape(shape, None);
    g.bench_function("point_descriptors_grid", |b| {
        b.iter(|| point_descriptors(&points))
    });
    g.bench_function("point_descriptors_all_pairs", |b| {
        b.iter(|| point_descriptors_all_pairs(&points))
    });
    // A spread of library shapes (every 8th), per iteration all of them.
    let spread: Vec<&Shape> = shapes.iter().step_by(8).collect();
    let total_parts: usize = spread.iter().map(|s| s.parts.len()).sum();
    eprintln!(
        "spread: {} shapes, {:.1} parts on average",
        spread.len(),
        total_parts as f64 / spread.len() as f64
    );
    g.bench_function("partial_match_library_spread_all_shapes", |b| {
        b.iter(|| {
            for s in &spread {
                let _ = kb.partial_match(s, &params);
            }
        })
    });
    g.finish();
}

/// Parsing and checking the built-in knowledge base, and loading it from a file.
fn knowledge_base(c: &mut Criterion) {
    let mut g = c.benchmark_group("knowledge_base");
    g.sample_size(20);
    g.bench_function("default_model", |b| {
        b.iter(|| KnowledgeBase::default_model().expect("the built-in knowledge base parses"))
    });
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("model/default-kb.json");
    g.bench_function("load_file", |b| {
        b.iter(|| KnowledgeBase::load(&path).expect("the shipped knowledge base loads"))
    });
    g.finish();
}

criterion_group!(benches, bench, knowledge_base);
criterion_main!(benches);
