//! Contact detection on the box chair and on a generated 20-part shape.

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::{ContactParams, Shape, detect_contacts, testutil};
use std::hint::black_box;

/// A 20-part shelf-like shape: a 4 × 5 stack of touching boxes.
fn stack() -> Shape {
    let mut shape = Shape::new("stack");
    for i in 0..20u32 {
        let (x, z) = ((i % 4) as f32 * 0.3, (i / 4) as f32 * 0.2);
        shape.parts.push(testutil::box_part(
            i,
            &format!("b{i}"),
            [x, 0.0, z],
            [x + 0.3, 0.4, z + 0.2],
            None,
        ));
    }
    shape
}

fn bench(c: &mut Criterion) {
    let params = ContactParams::default();
    let mut chair = testutil::box_chair();
    chair.contacts.clear();
    c.bench_function("detect_contacts box_chair", |b| {
        b.iter(|| detect_contacts(black_box(&chair), &params))
    });
    let shape = stack();
    c.bench_function("detect_contacts 20 parts", |b| {
        b.iter(|| detect_contacts(black_box(&shape), &params))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
