//! Benchmarks of relation-graph building, part-group enumeration and connectivity queries.
//!
//! Run by hand with `cargo bench -p fame-graph`; CI only compiles them.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fame_geom::math::Vector;
use fame_geom::{Contact, Label, PartId, Shape, SymmetryGroup, testutil};
use fame_graph::{GroupParams, PartSet, RelationGraph};
use std::hint::black_box;

/// A 40-part bench: four unlabelled beams in a row, six seats on them, a back on each seat,
/// a pair of arm rests on each seat and six pairs of legs under the beams.
fn bench_40() -> Shape {
    let mut shape = Shape::new("bench_40");
    let mut next = 0u32;
    let mut add = |shape: &mut Shape, name: String, x: f32, z: f32, label: Option<Label>| {
        let id = next;
        next += 1;
        shape.parts.push(testutil::box_part(
            id,
            &name,
            [x, 0.0, z],
            [x + 0.5, 0.5, z + 0.1],
            label,
        ));
        PartId(id)
    };
    let contact = |shape: &mut Shape, a: PartId, b: PartId| {
        shape
            .contacts
            .push(Contact::new(Vector::new(a.0 as f32, b.0 as f32, 0.0), a, b));
    };
    let beams: Vec<PartId> = (0..4)
        .map(|i| add(&mut shape, format!("beam_{i}"), i as f32, 0.4, None))
        .collect();
    for pair in beams.windows(2) {
        contact(&mut shape, pair[0], pair[1]);
    }
    for i in 0..6 {
        let x = i as f32 * 0.6;
        let seat = add(
            &mut shape,
            format!("seat_{i}"),
            x,
            0.5,
            Some(Label::SITTING),
        );
        contact(&mut shape, seat, beams[i * 4 / 6]);
        let back = add(
            &mut shape,
            format!("back_{i}"),
            x,
            0.8,
            Some(Label::LEANING),
        );
        contact(&mut shape, seat, back);
        let arms = [0, 1].map(|s| {
            add(
                &mut shape,
                format!("arm_{i}_{s}"),
                x,
                0.6,
                Some(Label::HOLDING),
            )
        });
        for &arm in &arms {
            contact(&mut shape, seat, arm);
        }
        shape.symmetry.push(SymmetryGroup::new(arms));
        let legs = [0, 1].map(|s| {
            add(
                &mut shape,
                format!("leg_{i}_{s}"),
                x,
                0.0,
                Some(Label::SUPPORT),
            )
        });
        for &leg in &legs {
            contact(&mut shape, leg, beams[i * 4 / 6]);
        }
        shape.symmetry.push(SymmetryGroup::new(legs));
    }
    assert_eq!(shape.parts.len(), 40);
    shape.validate().unwrap();
    shape
}

fn enumeration(c: &mut Criterion) {
    let params = GroupParams::default();
    let mut group = c.benchmark_group("enumerate_groups");
    for shape in [
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
        bench_40(),
    ] {
        let graph = RelationGraph::from_shape(&shape).unwrap();
        let n_groups = graph.enumerate_groups(&params).len();
        group.bench_function(BenchmarkId::new(&shape.name, n_groups), |b| {
            b.iter(|| black_box(&graph).enumerate_groups(&params))
        });
    }
    group.finish();
}

/// The enumeration over every shape of the shipped library (skipped when it is absent).
fn library(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let mut graphs = Vec::new();
    let mut stack = vec![root];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "glb")
                && let Ok(shape) = fame_geom::io::read_glb(&path)
                && let Ok(graph) = RelationGraph::from_shape(&shape)
            {
                graphs.push(graph);
            }
        }
    }
    if graphs.is_empty() {
        return;
    }
    let params = GroupParams::default();
    c.bench_function(
        &format!("enumerate_groups/library ({} shapes)", graphs.len()),
        |b| {
            b.iter(|| {
                graphs
                    .iter()
                    .map(|g| g.enumerate_groups(&params).len())
                    .sum::<usize>()
            })
        },
    );
}

fn building(c: &mut Criterion) {
    let shape = bench_40();
    let mut graph = RelationGraph::from_shape(&shape).unwrap();
    c.bench_function("rebuild/bench_40", |b| {
        b.iter(|| graph.rebuild(black_box(&shape)).unwrap())
    });
}

fn connectivity(c: &mut Criterion) {
    let shape = bench_40();
    let graph = RelationGraph::from_shape(&shape).unwrap();
    // Fixed xorshift stream: 1024 random subsets of the 40 parts, about half of each.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let subsets: Vec<PartSet> = (0..1024)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            PartSet::from_indices((0..40).filter(|i| state >> i & 1 == 1))
        })
        .collect();
    c.bench_function("is_connected/bench_40 x1024", |b| {
        b.iter(|| {
            subsets
                .iter()
                .filter(|s| graph.is_connected(black_box(s)))
                .count()
        })
    });
    let whole = graph.parts();
    c.bench_function("is_connected/bench_40 whole", |b| {
        b.iter(|| graph.is_connected(black_box(&whole)))
    });
}

criterion_group!(benches, enumeration, library, building, connectivity);
criterion_main!(benches);
