//! How long [`fame_geom::estimate_normals`] takes on point sets of a library shape, at
//! ShapeNet-Part's 2,500 points, its normal variant's 10,000 and at 100,000, on the threads
//! rayon is given: `cargo run --release -p fame-geom --example point_normals --
//! data/library/chair/chair_agam_0005.glb` (`RAYON_NUM_THREADS=1` for one thread).
//! Prints the best of three runs per size, and a digest of the normals, which is the same
//! on any thread count.

use std::time::Instant;

use fame_geom::{NORMAL_NEIGHBOURS, estimate_normals, io::read_glb, math::Vector, sample_surface};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/library/chair/chair_agam_0005.glb".into());
    let shape = read_glb(std::path::Path::new(&path))?;
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "all".into());
    println!("{path}: RAYON_NUM_THREADS={threads}, {NORMAL_NEIGHBOURS} neighbours");
    for count in [2_500, 10_000, 100_000] {
        let mut sampled = shape.clone();
        sample_surface(&mut sampled, count, 1);
        let parts: Vec<Vec<Vector>> = sampled
            .parts
            .iter()
            .map(|p| p.samples.iter().map(|s| s.position).collect())
            .collect();
        let mut best = f64::INFINITY;
        let mut digest = 0u64;
        for _ in 0..3 {
            let start = Instant::now();
            let normals: Vec<Vec<Vector>> = parts
                .iter()
                .map(|p| estimate_normals(p, NORMAL_NEIGHBOURS))
                .collect();
            best = best.min(start.elapsed().as_secs_f64());
            digest = normals
                .iter()
                .flatten()
                .fold(0xcbf2_9ce4_8422_2325, |h, n| {
                    n.to_array().iter().fold(h, |h, x| {
                        (h ^ u64::from(x.to_bits())).wrapping_mul(0x100_0000_01b3)
                    })
                });
        }
        println!(
            "{count:>7} points: {:>8.1} ms ({:.2} µs a point), digest {digest:016x}",
            best * 1e3,
            best * 1e6 / count as f64
        );
    }
    Ok(())
}
