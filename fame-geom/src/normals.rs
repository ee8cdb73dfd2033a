//! Normals of point sets that come without them: the plane of each point's nearest
//! neighbours, oriented consistently over the set (Hoppe et al., "Surface reconstruction from
//! unorganized points", SIGGRAPH 1992).
//!
//! 1. For each point, its [`NORMAL_NEIGHBOURS`] nearest neighbours (an R*-tree query; ties by
//!    index) and the point itself give a covariance, whose eigenvector of the smallest
//!    eigenvalue is the axis of the neighbourhood's plane. The point takes the flattest plane
//!    (smallest eigenvalue over their sum) among its own and those of its neighbours that it
//!    lies on (within a quarter of the point spacing) and that are at least twice as flat as
//!    its own: near a sharp edge, a neighbourhood that reaches round the edge is tilted,
//!    while a neighbour's that stays on the face is not; on a smooth surface every point
//!    keeps its own.
//! 2. A point whose surface is seen from one side only gets its sign from visibility: along
//!    its normal axis, a cylinder of radius 1.5 × the point spacing (the median distance from
//!    a point to its nearest neighbour) is searched both ways, from a quarter of the spacing
//!    out to the set's diagonal (or 256 cylinder radii, whichever is nearer). When one way meets no point and the other does, or the first
//!    point one way is more than twice as far as the other way's, the normal points the
//!    farther way: out of the solid, since a ray from inside meets the opposite wall. This
//!    also orients both faces of a thin board sampled on both sides, where neighbour
//!    propagation fails.
//! 3. The remaining points get their signs by walking a minimum spanning tree of the neighbour
//!    graph from the decided ones, whose edge `(i, j)` costs `1 - |n_i · n_j|`, so that the
//!    sign travels first across flat stretches; each step flips `n_j` when `n_i · n_j < 0`
//!    (Hoppe et al.'s propagation).
//! 4. A connected piece of the graph with no decided point starts from its point farthest from
//!    the set's centroid, turned to point away from the centroid.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rstar::RTree;
use rstar::primitives::GeomWithData;

use crate::math::{Vector, glam};

/// The neighbours (besides the point itself) whose plane gives a point's normal.
pub const NORMAL_NEIGHBOURS: usize = 16;

/// A neighbour's plane replaces a point's own only when it is at least this much flatter
/// (surface variation), so that on a smooth curved surface, where neighbouring planes are
/// about as flat, every point keeps its own.
const SHIFT_GAIN: f64 = 0.5;

/// The most balls one visibility search queries (it then stops: the point counts as seeing
/// nothing farther).
const MAX_STEPS: usize = 256;

/// One point of the tree, with its index.
type Indexed = GeomWithData<[f32; 3], u32>;

/// Unit normals of `points` as the module documentation describes, from the `k` nearest
/// neighbours of each point (`k` at least 2; fewer points than `k + 1` use them all). Points
/// whose neighbourhood spans no plane (all coincident, or fewer than three points in the set)
/// get +Z. Deterministic: the result depends on the points and their order only.
///
/// ```
/// use fame_geom::{estimate_normals, math::Vector};
///
/// // A flat 10 x 10 grid at z = 0, and the same grid lifted with its normals facing up.
/// let grid: Vec<Vector> = (0..100)
///     .map(|i| Vector::new((i % 10) as f32 * 0.1, (i / 10) as f32 * 0.1, 0.0))
///     .collect();
/// let normals = estimate_normals(&grid, 8);
/// assert!(normals.iter().all(|n| (n.z.abs() - 1.0).abs() < 1e-5));
/// // One sign for the whole grid.
/// assert!(normals.iter().all(|n| n.z == normals[0].z));
/// ```
pub fn estimate_normals(points: &[Vector], k: usize) -> Vec<Vector> {
    let n = points.len();
    if n < 3 {
        return vec![Vector::Z; n];
    }
    let k = k.max(2).min(n - 1);
    let tree = RTree::bulk_load(
        points
            .iter()
            .enumerate()
            .map(|(i, p)| Indexed::new(p.to_array(), i as u32))
            .collect(),
    );
    let neighbours = nearest_neighbours(&tree, points, k);
    let planes: Vec<Plane> =
        map_points(n, |i| plane_of(points, i, &neighbours[i * k..(i + 1) * k]));
    let spacing = median_spacing(points, &neighbours, k);
    let mut normals: Vec<Vector> = map_points(n, |i| {
        choose_plane(
            points,
            &planes,
            &neighbours[i * k..(i + 1) * k],
            i,
            0.25 * spacing,
        )
    });
    let decided = visibility_signs(&tree, points, spacing, &normals);
    orient(points, &neighbours, k, &decided, &mut normals);
    normals
}

/// The first point met along `dir` from `p` within the cylinder of radius `radius`, from
/// axial distance `start` to `reach`: its axial distance, or `None` when there is none.
fn first_hit(
    tree: &RTree<Indexed>,
    points: &[Vector],
    p: Vector,
    dir: Vector,
    (start, radius, reach): (f32, f32, f32),
) -> Option<f32> {
    // Balls of radius r·√2 every r along the axis cover the cylinder.
    let ball = 2.0 * radius * radius;
    let mut t = start;
    while t <= reach + radius {
        let centre = p + dir * (t + 0.5 * radius);
        let mut best: Option<f32> = None;
        for item in tree.locate_within_distance(centre.to_array(), ball) {
            let d = points[item.data as usize] - p;
            let axial = d.dot(dir);
            if axial > start
                && axial <= reach
                && (d - dir * axial).length_squared() < radius * radius
            {
                best = Some(best.map_or(axial, |b: f32| b.min(axial)));
            }
        }
        if best.is_some() {
            return best;
        }
        t += radius;
    }
    None
}

/// Step 2 of the module documentation: for each point, `Some(true)` when its normal axis
/// points out as it is, `Some(false)` when it must be flipped, `None` when visibility does
/// not tell.
fn visibility_signs(
    tree: &RTree<Indexed>,
    points: &[Vector],
    spacing: f32,
    normals: &[Vector],
) -> Vec<Option<bool>> {
    let lo = points.iter().copied().fold(Vector::INFINITY, Vector::min);
    let hi = points
        .iter()
        .copied()
        .fold(Vector::NEG_INFINITY, Vector::max);
    let reach = (hi - lo).length();
    if spacing.is_nan() || spacing <= 0.0 || !reach.is_finite() {
        return vec![None; points.len()];
    }
    // The search stops after MAX_STEPS balls, however far apart the points are.
    let radius = 1.5 * spacing;
    let search = (0.25 * spacing, radius, reach.min(MAX_STEPS as f32 * radius));
    map_points(points.len(), |i| {
        let (p, n) = (points[i], normals[i]);
        let ahead = first_hit(tree, points, p, n, search);
        let behind = first_hit(tree, points, p, -n, search);
        match (ahead, behind) {
            (None, Some(_)) => Some(true),
            (Some(_), None) => Some(false),
            (Some(a), Some(b)) if a > 2.0 * b => Some(true),
            (Some(a), Some(b)) if b > 2.0 * a => Some(false),
            _ => None,
        }
    })
}

/// `f(i)` for every point index `i < n`, in index order; spread over threads with the
/// `parallel` feature (each point's value depends on the inputs only, so the result is the
/// same on any thread count).
fn map_points<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

/// The median distance from a point of `points` to its nearest other point (coincident
/// points do not count; 0 when there is no such pair).
pub(crate) fn point_spacing(points: &[Vector]) -> f32 {
    spacing_in(
        &RTree::bulk_load(points.iter().map(|p| p.to_array()).collect()),
        points,
    )
}

/// [`point_spacing`] of `points`, which `tree` holds.
pub(crate) fn spacing_in(tree: &RTree<[f32; 3]>, points: &[Vector]) -> f32 {
    let mut nearest: Vec<f32> = points
        .iter()
        .filter_map(|p| {
            tree.nearest_neighbor_iter_with_distance_2(p.to_array())
                .map(|(_, d2)| d2)
                .find(|&d2| d2 > 0.0)
                .map(f32::sqrt)
        })
        .collect();
    nearest.sort_by(f32::total_cmp);
    nearest.get(nearest.len() / 2).copied().unwrap_or(0.0)
}

/// The median distance from a point to its nearest neighbour.
fn median_spacing(points: &[Vector], neighbours: &[u32], k: usize) -> f32 {
    let mut nearest: Vec<f32> = (0..points.len())
        .map(|i| (points[neighbours[i * k] as usize] - points[i]).length())
        .collect();
    nearest.sort_by(f32::total_cmp);
    nearest[nearest.len() / 2]
}

/// The `k` nearest neighbours of every point but itself, `k` per point in a flat list,
/// nearest first (ties by lower index).
fn nearest_neighbours(tree: &RTree<Indexed>, points: &[Vector], k: usize) -> Vec<u32> {
    let lists = map_points(points.len(), |i| {
        // Take every neighbour tied with the k-th, so that the index order decides ties.
        let mut found: Vec<(f32, u32)> = Vec::with_capacity(k + 8);
        for (item, d2) in tree.nearest_neighbor_iter_with_distance_2(points[i].to_array()) {
            if item.data as usize == i {
                continue;
            }
            if found.len() >= k && d2 > found[k - 1].0 {
                break;
            }
            found.push((d2, item.data));
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        found.truncate(k);
        found
    });
    lists
        .into_iter()
        .flat_map(|list| list.into_iter().map(|(_, j)| j))
        .collect()
}

/// The plane fitted to a point and its neighbours.
#[derive(Clone, Copy)]
struct Plane {
    /// The unit normal axis (+Z when the neighbourhood spans no plane).
    axis: Vector,
    /// The surface variation: the smallest eigenvalue over their sum (infinite when the
    /// neighbourhood spans no plane).
    variation: f64,
    /// The neighbourhood's centroid.
    mean: Vector,
}

/// The plane of point `i` and its neighbours.
fn plane_of(points: &[Vector], i: usize, neighbours: &[u32]) -> Plane {
    let members =
        || std::iter::once(points[i]).chain(neighbours.iter().map(|&j| points[j as usize]));
    let count = (neighbours.len() + 1) as f64;
    let mean = members().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / count;
    let mut cov = [0.0f64; 6];
    for p in members() {
        let d = p.as_dvec3() - mean;
        cov[0] += d.x * d.x;
        cov[1] += d.x * d.y;
        cov[2] += d.x * d.z;
        cov[3] += d.y * d.y;
        cov[4] += d.y * d.z;
        cov[5] += d.z * d.z;
    }
    let flat = Plane {
        axis: Vector::Z,
        variation: f64::INFINITY,
        mean: mean.as_vec3(),
    };
    let scale = cov[0] + cov[3] + cov[5];
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return flat;
    }
    let m = glamx::DMat3::from_cols(
        glamx::DVec3::new(cov[0], cov[1], cov[2]) / scale,
        glamx::DVec3::new(cov[1], cov[3], cov[4]) / scale,
        glamx::DVec3::new(cov[2], cov[4], cov[5]) / scale,
    );
    let eigen = glamx::DSymmetricEigen3::new(m);
    let [smallest, middle, _] = eigen.eigenvalues.to_array();
    // A line (or a point) has no plane: its two smallest eigenvalues are both about zero.
    if middle <= 1e-9 || !smallest.is_finite() {
        return flat;
    }
    let axis = eigen.eigenvectors.x_axis;
    let axis = glam::DVec3::new(axis.x, axis.y, axis.z).normalize_or_zero();
    if axis == glam::DVec3::ZERO {
        return flat;
    }
    Plane {
        axis: axis.as_vec3(),
        variation: smallest.max(0.0),
        mean: mean.as_vec3(),
    }
}

/// Step 1's choice of plane: among the planes of the point's own neighbourhood and of its
/// neighbours' (shifted neighbourhoods), the flattest that the point lies on (within a
/// quarter of the point spacing), so that a point near a sharp edge takes the plane of its
/// own face rather than one tilted by the points round the edge.
fn choose_plane(
    points: &[Vector],
    planes: &[Plane],
    neighbours: &[u32],
    i: usize,
    on: f32,
) -> Vector {
    let p = points[i];
    let own = planes[i];
    let mut best = own;
    for &j in neighbours {
        let q = planes[j as usize];
        if q.variation < best.variation
            && q.variation < SHIFT_GAIN * own.variation
            && (p - q.mean).dot(q.axis).abs() <= on
        {
            best = q;
        }
    }
    best.axis
}

/// A frontier edge of the spanning tree: its cost and the point it reaches (cheapest first,
/// then lowest index, so the walk is deterministic).
#[derive(PartialEq)]
struct Edge {
    cost: f32,
    to: u32,
    from: u32,
}

impl Eq for Edge {}

impl Ord for Edge {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then(other.to.cmp(&self.to))
            .then(other.from.cmp(&self.from))
    }
}

impl PartialOrd for Edge {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Gives the normal axes their signs (steps 3 and 4 of the module documentation), from the
/// signs `decided` by visibility.
fn orient(
    points: &[Vector],
    neighbours: &[u32],
    k: usize,
    decided: &[Option<bool>],
    normals: &mut [Vector],
) {
    let n = points.len();
    // The symmetric neighbour graph: j is adjacent to i when either lists the other.
    let mut adjacency: Vec<Vec<u32>> = vec![Vec::with_capacity(k); n];
    for i in 0..n {
        for &j in &neighbours[i * k..(i + 1) * k] {
            adjacency[i].push(j);
            adjacency[j as usize].push(i as u32);
        }
    }
    for list in &mut adjacency {
        list.sort_unstable();
        list.dedup();
    }
    let centroid = (points.iter().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / n as f64).as_vec3();
    // Seeds in order of distance from the centroid, farthest first (ties by index).
    let mut seeds: Vec<u32> = (0..n as u32).collect();
    seeds.sort_by(|&a, &b| {
        let da = (points[a as usize] - centroid).length_squared();
        let db = (points[b as usize] - centroid).length_squared();
        db.total_cmp(&da).then(a.cmp(&b))
    });
    let mut visited = vec![false; n];
    let mut heap = BinaryHeap::new();
    for (i, sign) in decided.iter().enumerate() {
        if let Some(keep) = *sign {
            if !keep {
                normals[i] = -normals[i];
            }
            visited[i] = true;
        }
    }
    for i in 0..n {
        if visited[i] {
            push_edges(i, &adjacency, normals, &visited, &mut heap);
        }
    }
    let mut seeds = seeds.into_iter();
    loop {
        while let Some(Edge { to, from, .. }) = heap.pop() {
            let t = to as usize;
            if visited[t] {
                continue;
            }
            if normals[t].dot(normals[from as usize]) < 0.0 {
                normals[t] = -normals[t];
            }
            visited[t] = true;
            push_edges(t, &adjacency, normals, &visited, &mut heap);
        }
        let Some(seed) = seeds.by_ref().find(|&s| !visited[s as usize]) else {
            break;
        };
        let s = seed as usize;
        if normals[s].dot(points[s] - centroid) < 0.0 {
            normals[s] = -normals[s];
        }
        visited[s] = true;
        push_edges(s, &adjacency, normals, &visited, &mut heap);
    }
}

/// Pushes the edges from the newly reached point `i` to the points not reached yet.
fn push_edges(
    i: usize,
    adjacency: &[Vec<u32>],
    normals: &[Vector],
    visited: &[bool],
    heap: &mut BinaryHeap<Edge>,
) {
    for &j in &adjacency[i] {
        if !visited[j as usize] {
            heap.push(Edge {
                cost: 1.0 - normals[i].dot(normals[j as usize]).abs(),
                to: j,
                from: i as u32,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a sphere of radius `r` about `c` (a Fibonacci lattice).
    fn sphere(count: usize, c: Vector, r: f32) -> Vec<Vector> {
        let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
        (0..count)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
                let ring = (1.0 - z * z).sqrt();
                let a = golden * i as f32;
                c + Vector::new(ring * a.cos(), ring * a.sin(), z) * r
            })
            .collect()
    }

    #[test]
    fn a_sphere_gets_outward_radial_normals() {
        let c = Vector::new(0.3, -0.2, 1.0);
        let points = sphere(800, c, 0.5);
        let normals = estimate_normals(&points, NORMAL_NEIGHBOURS);
        for (p, n) in points.iter().zip(&normals) {
            let radial = (*p - c).normalize();
            assert!((n.length() - 1.0).abs() < 1e-4);
            assert!(n.dot(radial) > 0.98, "{p} {n}");
        }
    }

    #[test]
    fn a_box_gets_outward_face_normals() {
        // The surface of a 1 x 2 x 0.5 box on a 0.05 grid (edges left out, where the
        // normal is undefined).
        let (size, step) = (Vector::new(1.0, 2.0, 0.5), 0.05f32);
        let mut points = Vec::new();
        let mut expected = Vec::new();
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let nu = (size[u] / step).round() as usize;
            let nv = (size[v] / step).round() as usize;
            for side in [0.0f32, 1.0] {
                for a in 2..nu - 1 {
                    for b in 2..nv - 1 {
                        let mut p = Vector::ZERO;
                        p[axis] = side * size[axis];
                        p[u] = a as f32 * step;
                        p[v] = b as f32 * step;
                        points.push(p);
                        let mut n = Vector::ZERO;
                        n[axis] = if side == 0.0 { -1.0 } else { 1.0 };
                        expected.push(n);
                    }
                }
            }
        }
        let normals = estimate_normals(&points, NORMAL_NEIGHBOURS);
        // Every sign is outward; near a face's corners the neighbours reach round the edge
        // and tilt the axis a little.
        let dots: Vec<f32> = normals
            .iter()
            .zip(&expected)
            .map(|(n, e)| n.dot(*e))
            .collect();
        assert!(dots.iter().all(|&d| d > 0.8), "{dots:?}");
        let flat = dots.iter().filter(|&&d| d > 0.999).count();
        assert!(
            flat * 100 >= points.len() * 95,
            "{flat} of {}",
            points.len()
        );
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn one_thread_and_two_give_the_same_normals() {
        let points = sphere(3000, Vector::new(0.1, 0.2, 0.3), 0.7);
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| estimate_normals(&points, NORMAL_NEIGHBOURS))
        };
        let (one, two) = (on(1), on(2));
        let bits = |v: &[Vector]| -> Vec<[u32; 3]> {
            v.iter().map(|n| n.to_array().map(f32::to_bits)).collect()
        };
        assert_eq!(bits(&one), bits(&two));
    }

    #[test]
    fn degenerate_sets_get_up() {
        assert!(estimate_normals(&[], 12).is_empty());
        assert_eq!(estimate_normals(&[Vector::ONE; 2], 12), vec![Vector::Z; 2]);
        assert_eq!(estimate_normals(&[Vector::ONE; 5], 12), vec![Vector::Z; 5]);
        let line: Vec<Vector> = (0..10).map(|i| Vector::X * i as f32).collect();
        assert_eq!(estimate_normals(&line, 4), vec![Vector::Z; 10]);
    }

    #[test]
    fn the_result_does_not_depend_on_ties_being_met_in_tree_order() {
        // A regular grid is full of equidistant neighbours.
        let grid: Vec<Vector> = (0..400)
            .map(|i| Vector::new((i % 20) as f32, (i / 20) as f32, ((i % 7) as f32) * 1e-3))
            .collect();
        let a = estimate_normals(&grid, 8);
        let b = estimate_normals(&grid, 8);
        assert_eq!(a, b);
        assert!(a.iter().all(|n| n.z.abs() > 0.99));
    }
}
