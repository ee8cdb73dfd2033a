//! The stability test of the box chair, whole and for a subset (as partial matching asks).

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::{PartId, PartSupportCache, StabilityParams, stability, stability_of, testutil};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let params = StabilityParams::default();
    let chair = testutil::box_chair();
    c.bench_function("stability box_chair", |b| {
        b.iter(|| stability(black_box(&chair), &params))
    });
    let subset: Vec<PartId> = chair.part_ids().filter(|id| id.0 != 3).collect();
    c.bench_function("stability_of box_chair subset", |b| {
        b.iter(|| stability_of(black_box(&chair), &subset, &params))
    });
    let cache = PartSupportCache::new(&chair, &params);
    let mut scratch = Vec::new();
    c.bench_function("PartSupportCache::is_stable_with subset", |b| {
        b.iter(|| cache.is_stable_with(black_box(&subset), &mut scratch))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
