//! Benchmarks: descriptor extraction, one distance, and a distance matrix.

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::testutil::{box_chair, box_table};
use fame_lfd::{LightFieldDescriptor, distance_matrix};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let chair = box_chair();
    let table = box_table();
    c.bench_function("descriptor/box_chair", |b| {
        b.iter(|| LightFieldDescriptor::from_shape(black_box(&chair)))
    });
    let a = LightFieldDescriptor::from_shape(&chair).expect("chair descriptor");
    let t = LightFieldDescriptor::from_shape(&table).expect("table descriptor");
    c.bench_function("distance/chair_table", |b| {
        b.iter(|| black_box(&a).distance(black_box(&t)))
    });
    let set: Vec<LightFieldDescriptor> = (0..20)
        .map(|i| if i % 2 == 0 { a.clone() } else { t.clone() })
        .collect();
    let mut g = c.benchmark_group("matrix");
    g.sample_size(10);
    g.bench_function("20_shapes", |b| b.iter(|| distance_matrix(black_box(&set))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
