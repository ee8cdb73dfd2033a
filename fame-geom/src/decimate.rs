//! Mesh decimation by vertex clustering (Rossignac and Borrel, 1993): deterministic and
//! simple, for importing very dense source meshes.
//!
//! The mesh's bounding box is cut into a grid of cubic cells; the vertices in each cell merge
//! into one at their mean, triangles whose corners fall into fewer than three cells vanish,
//! and repeated triangles are kept once. The grid is the finest whose result has at most the
//! target number of triangles (found by bisection over the number of cells along the longest
//! axis). Nothing depends on hashing order or on threads: the same mesh and target always
//! give the same result.

use std::collections::{HashMap, HashSet};

use crate::math::Vector;
use crate::mesh::Mesh;
use crate::shape::Shape;

/// Parts with at most this many triangles are never decimated (a grid coarse enough to halve
/// a few hundred triangles spread over a whole shape would erase thin parts such as posts).
pub const DECIMATE_KEEP_SMALL: usize = 256;

/// The finest grid tried: cells along the longest axis of a mesh's bounding box.
const MAX_RESOLUTION: u32 = 1 << 20;

/// What [`decimate_shape`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DecimateReport {
    /// Triangles before.
    pub triangles_before: usize,
    /// Triangles after.
    pub triangles_after: usize,
    /// Per decimated part (by name): its grid resolution (cells along its longest axis).
    pub resolutions: Vec<(String, u32)>,
}

/// Clusters the vertices of `mesh` on a grid of `resolution` cells along its longest axis.
fn cluster(mesh: &Mesh, resolution: u32) -> Mesh {
    let aabb = mesh.aabb();
    let extent = aabb.extent();
    let longest = extent.max_element();
    if longest.is_nan() || longest <= 0.0 {
        return mesh.clone();
    }
    let cell = f64::from(longest) / f64::from(resolution);
    let cells_along = |e: f32| ((f64::from(e) / cell).floor() as u64 + 1).min(u64::from(u32::MAX));
    let counts = [
        cells_along(extent.x),
        cells_along(extent.y),
        cells_along(extent.z),
    ];
    let cell_of = |v: Vector| -> u64 {
        let mut key = 0u64;
        for axis in 0..3 {
            let offset = f64::from(v[axis]) - f64::from(aabb.min[axis]);
            let index = ((offset / cell).floor().max(0.0) as u64).min(counts[axis] - 1);
            key = key * counts[axis] + index;
        }
        key
    };
    // Cluster ids in order of first appearance, so the output never depends on hashing.
    let mut cluster_of_cell: HashMap<u64, u32> = HashMap::new();
    let mut sums: Vec<([f64; 3], u32)> = Vec::new();
    let vertex_cluster: Vec<u32> = mesh
        .vertices()
        .iter()
        .map(|v| {
            let next = sums.len() as u32;
            let id = *cluster_of_cell.entry(cell_of(*v)).or_insert(next);
            if id == next {
                sums.push(([0.0; 3], 0));
            }
            let (sum, n) = &mut sums[id as usize];
            for axis in 0..3 {
                sum[axis] += f64::from(v[axis]);
            }
            *n += 1;
            id
        })
        .collect();
    let mut seen: HashSet<[u32; 3]> = HashSet::new();
    let mut triangles = Vec::new();
    for t in mesh.triangles() {
        let c = t.map(|i| vertex_cluster[i as usize]);
        if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] {
            continue;
        }
        let mut key = c;
        key.sort_unstable();
        if seen.insert(key) {
            triangles.push(c);
        }
    }
    // Keep only the clusters the triangles use, renumbered in order of use.
    let mut remap = vec![u32::MAX; sums.len()];
    let mut vertices = Vec::new();
    for t in &mut triangles {
        for corner in t.iter_mut() {
            let slot = &mut remap[*corner as usize];
            if *slot == u32::MAX {
                *slot = vertices.len() as u32;
                let (sum, n) = sums[*corner as usize];
                let n = f64::from(n);
                vertices.push(Vector::new(
                    (sum[0] / n) as f32,
                    (sum[1] / n) as f32,
                    (sum[2] / n) as f32,
                ));
            }
            *corner = *slot;
        }
    }
    Mesh::try_new(vertices, triangles).expect("cluster means of finite vertices are finite")
}

/// Decimates `mesh` by vertex clustering to at most `target` triangles: the finest grid
/// whose result has between 1 and `target` triangles, with that grid's resolution. Returns
/// `None` when the mesh already has at most `target` triangles, or when no grid gives a
/// result in that range (the mesh is then best kept as it is).
pub fn decimate_mesh(mesh: &Mesh, target: usize) -> Option<(Mesh, u32)> {
    if mesh.triangles().len() <= target || target == 0 {
        return None;
    }
    // Bisection for the largest resolution whose result fits. The count is not strictly
    // monotonic in the resolution, but the search is deterministic all the same.
    let (mut lo, mut hi) = (1u32, MAX_RESOLUTION);
    let mut best: Option<(Mesh, u32)> = None;
    while lo <= hi {
        let mid = lo + (hi - lo) / 2;
        let candidate = cluster(mesh, mid);
        let n = candidate.triangles().len();
        if n <= target {
            if n > 0 {
                best = Some((candidate, mid));
            }
            lo = mid + 1;
        } else {
            hi = mid - 1;
        }
    }
    best
}

/// Decimates the dense parts of `shape` in proportion, so that the shape keeps about
/// `max_triangles` triangles: parts with at most [`DECIMATE_KEEP_SMALL`] triangles are kept
/// as they are, and a larger part with `n` of the `big` triangles of the larger parts is
/// reduced to `max(⌊n · budget / big⌋, DECIMATE_KEEP_SMALL)`, where `budget` is
/// `max_triangles` less the kept triangles (a part that no grid reduces to that range is kept
/// too). Samples and contacts are not touched, so decimate before sampling; the shape may no
/// longer rest exactly on z = 0 (see [`Shape::drop_to_ground`]).
pub fn decimate_shape(shape: &mut Shape, max_triangles: usize) -> DecimateReport {
    let total = shape.triangle_count();
    let mut report = DecimateReport {
        triangles_before: total,
        triangles_after: total,
        resolutions: Vec::new(),
    };
    if total <= max_triangles {
        return report;
    }
    let kept: usize = shape
        .parts
        .iter()
        .map(|p| p.mesh.triangles().len())
        .filter(|n| *n <= DECIMATE_KEEP_SMALL)
        .sum();
    let big = total - kept;
    let ratio = max_triangles.saturating_sub(kept) as f64 / big.max(1) as f64;
    for part in &mut shape.parts {
        let n = part.mesh.triangles().len();
        if n <= DECIMATE_KEEP_SMALL {
            continue;
        }
        let target = ((n as f64 * ratio).floor() as usize).max(DECIMATE_KEEP_SMALL);
        if let Some((mesh, resolution)) = decimate_mesh(&part.mesh, target) {
            part.mesh = mesh;
            report.resolutions.push((part.name.clone(), resolution));
        }
    }
    report.triangles_after = shape.triangle_count();
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aabb::Aabb;
    use crate::part::{Part, PartId};

    /// A finely tessellated unit sphere (UV grid), `n` rings.
    fn sphere(n: u32) -> Mesh {
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..=n {
            let theta = std::f32::consts::PI * i as f32 / n as f32;
            for j in 0..2 * n {
                let phi = std::f32::consts::PI * j as f32 / n as f32;
                vertices.push(Vector::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
            }
        }
        let at = |i: u32, j: u32| i * 2 * n + j % (2 * n);
        for i in 0..n {
            for j in 0..2 * n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Mesh::try_new(vertices, triangles).unwrap()
    }

    #[test]
    fn decimation_meets_the_target_keeps_the_shape_and_is_deterministic() {
        let mesh = sphere(120);
        assert_eq!(mesh.triangles().len(), 57_600);
        let (small, resolution) = decimate_mesh(&mesh, 5_000).unwrap();
        let n = small.triangles().len();
        assert!(
            n <= 5_000 && n > 2_000,
            "{n} triangles at resolution {resolution}"
        );
        // Vertices stay on (near) the sphere and the box is nearly the same.
        let cell = 2.0 / resolution as f32;
        for v in small.vertices() {
            assert!((v.length() - 1.0).abs() < cell, "{v}");
        }
        let (a, b) = (mesh.aabb(), small.aabb());
        assert!((a.min - b.min).abs().max_element() < cell);
        assert!((a.max - b.max).abs().max_element() < cell);
        assert!((small.area() - mesh.area()).abs() < 0.05 * mesh.area());
        // Same input, same bytes.
        assert_eq!(decimate_mesh(&mesh, 5_000).unwrap().0, small);
        // Nothing to do below the target, and no result of zero triangles.
        assert!(decimate_mesh(&mesh, 60_000).is_none());
        let tiny = decimate_mesh(&mesh, 1).map(|(m, _)| m.triangles().len());
        assert!(tiny.is_none_or(|n| n == 1), "{tiny:?}");
    }

    #[test]
    fn shape_decimation_is_proportional_and_keeps_small_parts() {
        let mut shape = Shape::new("balls");
        shape.parts.push(Part::new(PartId(0), "big", sphere(100)));
        shape.parts.push(Part::new(PartId(1), "medium", sphere(40)));
        let cube = Mesh::cuboid(&Aabb::new(Vector::splat(2.0), Vector::splat(3.0)));
        shape.parts.push(Part::new(PartId(2), "cube", cube.clone()));
        let before = shape.triangle_count();
        let report = decimate_shape(&mut shape, before / 4);
        assert_eq!(report.triangles_before, before);
        assert_eq!(report.triangles_after, shape.triangle_count());
        assert!(report.triangles_after <= before / 4 + 2 * DECIMATE_KEEP_SMALL);
        assert_eq!(shape.parts[2].mesh, cube);
        assert_eq!(report.resolutions.len(), 2);
        let (big, medium) = (
            shape.parts[0].mesh.triangles().len(),
            shape.parts[1].mesh.triangles().len(),
        );
        assert!(big > 4 * medium, "{big} {medium}");
        // A shape under the budget is left alone.
        let copy = shape.clone();
        assert_eq!(decimate_shape(&mut shape, before).resolutions.len(), 0);
        assert_eq!(shape, copy);
    }
}
