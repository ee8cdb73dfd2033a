//! Surface sampling: 2000 points on the box chair and on a 10k-triangle sphere.

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::math::Vector;
use fame_geom::{Mesh, sample_mesh, sample_surface, testutil};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

/// A UV sphere with about `2 · rings · segments` triangles.
fn sphere(rings: u32, segments: u32) -> Mesh {
    let mut vertices = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            vertices.push(Vector::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ));
        }
    }
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * segments + s, r * segments + (s + 1) % segments);
            let (c, d) = (a + segments, b + segments);
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    Mesh::try_new(vertices, triangles).expect("valid sphere")
}

fn bench(c: &mut Criterion) {
    let mut chair = testutil::box_chair();
    c.bench_function("sample_surface box_chair 2000", |b| {
        b.iter(|| sample_surface(black_box(&mut chair), 2000, 1))
    });
    let ball = sphere(50, 100);
    assert_eq!(ball.triangles().len(), 10_000);
    c.bench_function("sample_mesh sphere 10k tris 2000", |b| {
        b.iter(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            sample_mesh(black_box(&ball), 2000, &mut rng)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
