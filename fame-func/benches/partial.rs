//! Speed of functionality partial matching against every category of a knowledge base
//! trained on the shipped library (check 4 of the issue).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fame_func::{KnowledgeBase, PartialParams, SubsetScorer, TrainParams};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let files = fame_geom::io::find_glb_files(&root).unwrap_or_default();
    if files.is_empty() {
        eprintln!("skipping: no shipped library");
        return;
    }
    let shapes: Vec<_> = files
        .iter()
        .filter_map(|p| fame_geom::io::read_glb(p).ok())
        .collect();
    let t = std::time::Instant::now();
    let (kb, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("training");
    eprintln!(
        "trained {} models on {} shapes in {:.2?}",
        kb.models.len(),
        shapes.len(),
        t.elapsed()
    );
    let Some(shape) = shapes.iter().find(|s| s.name == "chair_agam_0005") else {
        return;
    };
    let params = PartialParams::default();
    let m = kb.partial_match(shape, &params).expect("partial match");
    eprintln!(
        "{}: {} parts, {} subsets scored",
        shape.name,
        shape.parts.len(),
        m.subsets_scored
    );
    let mut g = c.benchmark_group("partial");
    g.sample_size(10);
    g.bench_function("partial_match_chair_10_parts_all_categories", |b| {
        b.iter(|| kb.partial_match(shape, &params).expect("partial match"))
    });
    g.bench_function("subset_scorer_new", |b| {
        b.iter(|| SubsetScorer::new(&kb, shape))
    });
    let scorer = SubsetScorer::new(&kb, shape);
    let subset: Vec<usize> = (0..shape.parts.len() - 1).collect();
    g.bench_function("raw_scores_one_subset_all_categories", |b| {
        b.iter(|| scorer.raw_scores(&subset))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
