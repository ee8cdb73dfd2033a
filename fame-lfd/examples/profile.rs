//! Scratch timing: descriptor and distance on one IKEA mesh (or a fixture).

use fame_lfd::LightFieldDescriptor;
use std::time::Instant;

fn main() {
    let path = std::path::Path::new("/work/shared/data/ikea-furniture/objects/chair_agam_0005.xml");
    let shape = match fame_geom::io::read_mjcf(path) {
        Ok(imp) => imp.shape,
        Err(_) => fame_geom::testutil::box_chair(),
    };
    let table = fame_geom::testutil::box_table();
    eprintln!(
        "triangles: {}, vertices: {}",
        tri_count(&shape),
        shape
            .parts
            .iter()
            .map(|p| p.mesh.vertices().len())
            .sum::<usize>()
    );
    let mode = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let d = LightFieldDescriptor::from_shape(&shape).expect("descriptor");
    let t = LightFieldDescriptor::from_shape(&table).expect("descriptor");
    if mode == "stats" {
        let ds = library();
        let mut sums = vec![0f64; 47];
        let mut cnt = 0f64;
        for a in &ds {
            for b in &ds {
                for s in 0..10 {
                    for v in 0..10 {
                        for s2 in 0..10 {
                            for v2 in 0..10 {
                                let mut k = 0;
                                for (x, y) in a.art(s, v).iter().zip(b.art(s2, v2)) {
                                    sums[k] += f64::from(x.abs_diff(*y));
                                    k += 1;
                                }
                                for (x, y) in a.fourier(s, v).iter().zip(b.fourier(s2, v2)) {
                                    sums[k] += 2.0 * f64::from(x.abs_diff(*y));
                                    k += 1;
                                }
                                sums[k] += 2.0
                                    * f64::from(
                                        a.circularity(s, v).abs_diff(b.circularity(s2, v2)),
                                    );
                                sums[k + 1] += f64::from(
                                    a.eccentricity(s, v).abs_diff(b.eccentricity(s2, v2)),
                                );
                                cnt += 1.0;
                            }
                        }
                    }
                }
            }
        }
        for (k, s) in sums.iter().enumerate() {
            println!("{k}: {:.1}", s / cnt);
        }
        let s = Instant::now();
        let mut acc = 0u64;
        for a in &ds {
            for b in &ds {
                acc += u64::from(a.distance(b));
            }
        }
        println!(
            "library distance: {:.2} us ({acc})",
            s.elapsed().as_secs_f64() * 1e6 / (ds.len() * ds.len()) as f64
        );
        return;
    }
    if mode != "dist" {
        let s = Instant::now();
        for _ in 0..n {
            std::hint::black_box(LightFieldDescriptor::from_shape(&shape).expect("d"));
        }
        println!(
            "descriptor: {:.2} ms",
            s.elapsed().as_secs_f64() * 1e3 / n as f64
        );
    }
    if mode != "desc" {
        let m = n * 500;
        let s = Instant::now();
        let mut acc = 0u64;
        for _ in 0..m {
            acc += u64::from(std::hint::black_box(&d).distance(std::hint::black_box(&t)));
        }
        println!(
            "distance: {:.2} us ({acc})",
            s.elapsed().as_secs_f64() * 1e6 / m as f64
        );
    }
}

#[allow(dead_code)]
fn library() -> Vec<LightFieldDescriptor> {
    let mut paths = Vec::new();
    for e in std::fs::read_dir("data/library").expect("lib") {
        let d = e.expect("e").path();
        if d.is_dir() {
            for f in std::fs::read_dir(&d).expect("d") {
                let p = f.expect("f").path();
                if p.extension().is_some_and(|x| x == "glb") {
                    paths.push(p);
                }
            }
        }
    }
    paths.sort();
    paths.truncate(24);
    paths
        .iter()
        .filter_map(|p| fame_geom::io::read_glb(p).ok())
        .filter_map(|s| LightFieldDescriptor::from_shape(&s).ok())
        .collect()
}
#[allow(dead_code)]
fn tri_count(s: &fame_geom::Shape) -> usize {
    s.parts.iter().map(|p| p.mesh.triangles().len()).sum()
}
