//! Automatic contact detection (paper, "Shape representation": "for each pair of parts, we
//! detect the pair of closest points on each part and take the midpoint of these points as
//! the contact point"), extended to the paper's three patterns of four, two or one contact
//! points per pair.
//!
//! The exact rule is documented on [`detect_contacts`].

use parry3d::query::{ClosestPoints, PointQuery};
use parry3d::shape::TriMesh;
use rstar::RTree;

use crate::aabb::Aabb;
use crate::contact::Contact;
use crate::hull::convex_hull_2d;
use crate::math::{Pose, Real, Vector, Vector2};
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;

/// Parameters of [`detect_contacts`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactParams {
    /// The proximity tolerance, as a fraction of the shape's bounding-box diagonal (1 %).
    pub tolerance_fraction: Real,
    /// The smallest ratio of the region's width to its length for a patch (4 contacts);
    /// thinner regions are edges (2 contacts).
    pub min_patch_aspect: Real,
    /// How far corners and ends are pulled in, as a fraction of the region's extent on each
    /// side (0 keeps them on the region's bounding rectangle).
    pub corner_inset: Real,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            tolerance_fraction: 0.01,
            min_patch_aspect: 0.05,
            corner_inset: 0.1,
        }
    }
}

/// The true closest distance between the two parts' meshes (0 when they touch or overlap,
/// infinity when either has no triangle).
pub fn part_distance(a: &Part, b: &Part) -> Real {
    match (a.mesh.to_trimesh(), b.mesh.to_trimesh()) {
        (Some(ta), Some(tb)) => mesh_distance(&ta, &tb),
        _ => Real::INFINITY,
    }
}

fn mesh_distance(a: &TriMesh, b: &TriMesh) -> Real {
    let id = Pose::IDENTITY;
    parry3d::query::distance(&id, a, &id, b)
        .map(|d| d.distance)
        .unwrap_or(Real::INFINITY)
}

/// What detection needs of a point-set part ([`Part::is_point_set`]): its points in a tree,
/// and their spacing.
struct PointGeom {
    tree: RTree<[Real; 3]>,
    /// The median distance from a point to its nearest other point.
    spacing: Real,
}

impl PointGeom {
    fn new(points: &[Vector]) -> Option<Self> {
        if points.is_empty() {
            return None;
        }
        let tree = RTree::bulk_load(points.iter().map(|p| p.to_array()).collect());
        let spacing = crate::normals::spacing_in(&tree, points);
        Some(PointGeom { tree, spacing })
    }

    /// The distance from `p` to the nearest point.
    fn distance(&self, p: Vector) -> Real {
        self.tree
            .nearest_neighbor_iter_with_distance_2(p.to_array())
            .next()
            .map_or(Real::INFINITY, |(_, d2)| d2.sqrt())
    }
}

/// What detection needs of one part, computed once.
struct PartGeom<'a> {
    id: PartId,
    source: &'a Mesh,
    aabb: Aabb,
    mesh: Option<TriMesh>,
    probes: Vec<Vector>,
    /// The tree of a point-set part's points (`None` for surfaces).
    points: Option<PointGeom>,
}

impl<'a> PartGeom<'a> {
    fn new(part: &'a Part) -> Self {
        let mut probes: Vec<Vector> = part.mesh.vertices().to_vec();
        if !part.is_point_set() {
            // A point set's samples are its vertices.
            probes.extend(part.samples.iter().map(|s| s.position));
        }
        probes.retain(|p| p.is_finite());
        let points = if part.is_point_set() {
            PointGeom::new(&probes)
        } else {
            None
        };
        PartGeom {
            id: part.id,
            source: &part.mesh,
            aabb: part.aabb(),
            mesh: part.mesh.to_trimesh(),
            probes,
            points,
        }
    }

    /// Whether the distance from `p` to the part's surface is at most `band`, decided by the same closest point, but with the
    /// search of the mesh's tree pruned at (just over) `band`: most probe points are far,
    /// and their search then stops at the first level instead of reaching the nearest
    /// triangle.
    fn within(&self, p: Vector, band: Real) -> bool {
        let Some(m) = &self.mesh else { return false };
        // The bound is loosened a little so that rounding in the box distances never prunes
        // the closest triangle of a point at `band`; the test itself is exact.
        let bound = band * (1.0 + 1e-4) + Real::MIN_POSITIVE;
        match m.project_local_point_with_max_dist(p, false, bound) {
            Some(proj) => {
                let d = (p - proj.point).length();
                (if proj.is_inside { -d } else { d }) <= band
            }
            None => false,
        }
    }
}

/// The contact points between every pair of parts of `shape` closer than the tolerance,
/// following the rule below. Pairs come in storage order (`(i, j)` with `i < j`), each
/// pair's points in a fixed order; the result is the same with or without the `parallel`
/// feature.
///
/// # The rule
///
/// Let `tol` = [`ContactParams::tolerance_fraction`] × the shape's bounding-box diagonal.
///
/// 1. Pairs whose bounding boxes are farther apart than `tol` are skipped; for the others the
///    exact mesh distance ([`part_distance`]) must be at most `tol`.
/// 2. The *contact region* of the pair is the set of points of either part that lie within
///    `band` = min(gap + ¼·`tol`, `tol`) of the other part's surface (gap = the pair's
///    distance): its probe points (mesh vertices and surface samples) and a barycentric
///    lattice of spacing about `band` on its triangles that reach the other part (at most
///    64 subdivisions per triangle), plus the closest point pair when the parts are apart.
/// 3. The region is projected to its PCA plane and its minimum-area bounding rectangle
///    (along an edge of its 2D convex hull) gives its extents `l1 ≥ l2`:
///    - `l1 ≤ 2·tol`: a **point** contact, one contact at the midpoint of the closest pair
///      (for touching or overlapping parts, the region's centroid).
///    - `l2 ≤ 2·tol` or `l2 < min_patch_aspect · l1`: an **edge**, two contacts at the ends of
///      the rectangle's long axis (through the middle of its width).
///    - otherwise a **patch** (face to face), four contacts at the rectangle's corners.
///
///    The ends and corners are pulled in by [`ContactParams::corner_inset`] of the extent on
///    each side. Any emitted point farther than `tol` from either part (the region need not
///    be rectangular) is replaced by the nearest region point, so every contact lies within
///    `tol` of both parts; coincident points are merged.
///
/// Surface samples (see [`crate::sample_surface`]) refine the region of curved parts; box
/// parts need none.
///
/// # Point sets
///
/// Two point-set parts ([`Part::is_point_set`]) have no surfaces to measure: the same rule
/// runs on their points, with the distance to a part the distance to its nearest point and
/// `tol` widened by the larger of the two parts' point spacings (the median distance from a
/// point to its nearest neighbour), since touching surfaces sampled apart are still that far
/// apart. The closest pair is the closest pair of points; the region is the points within
/// `band` of the other part; ends and corners move to the nearest region point. A point-set
/// part and a surface part get no contacts.
pub fn detect_contacts(shape: &Shape, params: &ContactParams) -> Vec<Contact> {
    let tol = params.tolerance_fraction * shape.diagonal();
    if !tol.is_finite() || tol < 0.0 {
        return Vec::new();
    }
    let geoms = build_geoms(&shape.parts);
    let pairs: Vec<(usize, usize)> = (0..geoms.len())
        .flat_map(|i| (i + 1..geoms.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            let (a, b) = (&geoms[i], &geoms[j]);
            match (&a.points, &b.points) {
                (Some(pa), Some(pb)) => {
                    a.aabb.distance(&b.aabb) <= tol + pa.spacing.max(pb.spacing)
                }
                _ => a.mesh.is_some() && b.mesh.is_some() && a.aabb.distance(&b.aabb) <= tol,
            }
        })
        .collect();
    let detect = |&(i, j): &(usize, usize)| {
        let (a, b) = (&geoms[i], &geoms[j]);
        match (&a.points, &b.points) {
            (Some(pa), Some(pb)) => point_pair_contacts(a, pa, b, pb, tol, params),
            _ => pair_contacts(a, b, tol, params),
        }
    };
    #[cfg(feature = "parallel")]
    let found: Vec<Vec<Contact>> = {
        use rayon::prelude::*;
        pairs.par_iter().map(detect).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let found: Vec<Vec<Contact>> = pairs.iter().map(detect).collect();
    found.into_iter().flatten().collect()
}

fn build_geoms(parts: &[Part]) -> Vec<PartGeom<'_>> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        parts.par_iter().map(PartGeom::new).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        parts.iter().map(PartGeom::new).collect()
    }
}

/// Adds detected contacts for every pair of parts that has none yet; pairs that already
/// have contacts (given by hand or by the file) keep exactly those. Returns the number of
/// contacts added.
pub fn add_detected_contacts(shape: &mut Shape, params: &ContactParams) -> usize {
    let detected = detect_contacts(shape, params);
    let given: std::collections::HashSet<[PartId; 2]> =
        shape.contacts.iter().map(|c| c.parts).collect();
    let before = shape.contacts.len();
    shape
        .contacts
        .extend(detected.into_iter().filter(|c| !given.contains(&c.parts)));
    shape.contacts.len() - before
}

/// The most lattice subdivisions per triangle edge when densifying large triangles.
const MAX_LATTICE: usize = 64;

/// Points of `from` near `to` within `band`: probes, plus a barycentric lattice (spacing about
/// `band`) on the triangles of `from` that reach `to`'s box, so large triangles are covered.
fn near_points(from: &PartGeom, to: &PartGeom, band: Real, out: &mut Vec<Vector>) {
    let zone = to.aabb.expanded(band);
    let near = |p: Vector| zone.contains(p) && to.within(p, band);
    out.extend(from.probes.iter().copied().filter(|&p| near(p)));
    let spacing = band.max(Real::MIN_POSITIVE);
    for [a, b, c] in from.source.triangle_corners() {
        let tri = Aabb::from_points(&[a, b, c]);
        if tri.distance(&zone) > 0.0 {
            continue;
        }
        let longest = (b - a).length().max((c - a).length()).max((c - b).length());
        let k = ((longest / spacing).ceil() as usize).clamp(1, MAX_LATTICE);
        if k == 1 {
            continue; // The vertices are already probes.
        }
        let (ab, ac) = ((b - a) / k as Real, (c - a) / k as Real);
        for i in 0..=k {
            for j in 0..=(k - i) {
                let p = a + ab * i as Real + ac * j as Real;
                if (i, j) != (0, 0) && (i, j) != (k, 0) && (i, j) != (0, k) && near(p) {
                    out.push(p);
                }
            }
        }
    }
}

fn pair_contacts(a: &PartGeom, b: &PartGeom, tol: Real, params: &ContactParams) -> Vec<Contact> {
    let (Some(ma), Some(mb)) = (&a.mesh, &b.mesh) else {
        return Vec::new();
    };
    let id = Pose::IDENTITY;
    let closest = parry3d::query::closest_points(&id, ma, &id, mb, tol);
    let closest_pair = match closest {
        Ok(ClosestPoints::WithinMargin(pa, pb)) => Some((pa, pb)),
        Ok(ClosestPoints::Intersecting) => None,
        Ok(ClosestPoints::Disjoint) | Err(_) => return Vec::new(),
    };
    let gap = closest_pair.map_or(0.0, |(pa, pb)| (pa - pb).length());
    // Region membership: within the gap plus a quarter of the tolerance of the other part.
    let band = (gap + REGION_BAND * tol).min(tol);
    let mut region: Vec<Vector> = Vec::new();
    near_points(a, b, band, &mut region);
    near_points(b, a, band, &mut region);
    if let Some((pa, pb)) = closest_pair {
        region.push(pa);
        region.push(pb);
    }
    let within = |p: Vector| a.within(p, tol) && b.within(p, tol);
    // A point moved to the midpoint of its projections onto both surfaces (onto the shared
    // plane of touching faces), or, if that is not within the tolerance of both, the nearest
    // region point that is.
    let snap = |p: Vector| -> Option<Vector> {
        let on_a = ma.project_local_point(p, false).point;
        let on_b = mb.project_local_point(p, false).point;
        let refined = (on_a + on_b) * 0.5;
        if refined.is_finite() && within(refined) {
            return Some(refined);
        }
        if within(p) {
            return Some(p);
        }
        region
            .iter()
            .copied()
            .filter(|&q| within(q))
            .min_by(|x, y| {
                (*x - p)
                    .length_squared()
                    .total_cmp(&(*y - p).length_squared())
            })
    };
    let midpoint = match closest_pair {
        Some((pa, pb)) => Some((pa + pb) * 0.5),
        None if !region.is_empty() => {
            let sum: glam::DVec3 = region.iter().map(|p| p.as_dvec3()).sum();
            Some((sum / region.len() as f64).as_vec3())
        }
        None => {
            // Overlapping with no point found near both surfaces: the deepest contact pair.
            parry3d::query::contact(&id, ma, &id, mb, tol)
                .ok()
                .flatten()
                .map(|c| (c.point1 + c.point2) * 0.5)
        }
    };
    let mut points: Vec<Vector> = Vec::with_capacity(4);
    match classify(&region, tol, params) {
        Pattern::Point => points.extend(midpoint.and_then(snap).or(midpoint)),
        Pattern::Edge(ends) => points.extend(ends.into_iter().filter_map(snap)),
        Pattern::Patch(corners) => points.extend(corners.into_iter().filter_map(snap)),
    }
    finish_contacts(points, midpoint, tol, a.id, b.id)
}

/// The contacts of one pair from its emitted points: coincident points merged, the midpoint
/// when none is left, non-finite points dropped.
fn finish_contacts(
    points: Vec<Vector>,
    midpoint: Option<Vector>,
    tol: Real,
    a: PartId,
    b: PartId,
) -> Vec<Contact> {
    let mut unique: Vec<Vector> = Vec::with_capacity(points.len());
    for p in points {
        if !unique
            .iter()
            .any(|q| (*q - p).length() <= 1e-6 * tol.max(Real::MIN_POSITIVE))
        {
            unique.push(p);
        }
    }
    if unique.is_empty() {
        unique.extend(midpoint);
    }
    unique
        .into_iter()
        .filter(|p| p.is_finite())
        .map(|p| Contact::new(p, a, b))
        .collect()
}

/// [`pair_contacts`] for two point-set parts (see "Point sets" on [`detect_contacts`]).
fn point_pair_contacts(
    a: &PartGeom,
    pa: &PointGeom,
    b: &PartGeom,
    pb: &PointGeom,
    tol: Real,
    params: &ContactParams,
) -> Vec<Contact> {
    let reach = tol + pa.spacing.max(pb.spacing);
    // Every point's distance to the other part, and the closest pair (first found wins).
    let to_b: Vec<Real> = a.probes.iter().map(|&p| pb.distance(p)).collect();
    let to_a: Vec<Real> = b.probes.iter().map(|&p| pa.distance(p)).collect();
    let Some((i, gap)) = to_b
        .iter()
        .copied()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
    else {
        return Vec::new();
    };
    if gap.is_nan() || gap > reach {
        return Vec::new();
    }
    let near_a = a.probes[i];
    let near_b = b
        .probes
        .iter()
        .copied()
        .min_by(|x, y| {
            (*x - near_a)
                .length_squared()
                .total_cmp(&(*y - near_a).length_squared())
        })
        .unwrap_or(near_a);
    let band = (gap + REGION_BAND * reach).min(reach);
    let region: Vec<Vector> = a
        .probes
        .iter()
        .zip(&to_b)
        .chain(b.probes.iter().zip(&to_a))
        .filter(|&(_, &d)| d <= band)
        .map(|(&p, _)| p)
        .collect();
    let midpoint = Some((near_a + near_b) * 0.5);
    let nearest_region = |p: Vector| {
        region.iter().copied().min_by(|x, y| {
            (*x - p)
                .length_squared()
                .total_cmp(&(*y - p).length_squared())
        })
    };
    let points: Vec<Vector> = match classify(&region, reach, params) {
        Pattern::Point => midpoint.into_iter().collect(),
        Pattern::Edge(ends) => ends.into_iter().filter_map(nearest_region).collect(),
        Pattern::Patch(corners) => corners.into_iter().filter_map(nearest_region).collect(),
    };
    finish_contacts(points, midpoint, reach, a.id, b.id)
}

/// The region band beyond the gap, as a fraction of the tolerance.
const REGION_BAND: Real = 0.25;

enum Pattern {
    Point,
    Edge([Vector; 2]),
    Patch([Vector; 4]),
}

/// The region's principal frame: centroid and the two main unit axes.
fn principal_axes(region: &[Vector]) -> (Vector, Vector, Vector) {
    let n = region.len() as f64;
    let centroid = (region.iter().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / n).as_vec3();
    let mut cov = glam::Mat3::ZERO;
    for p in region {
        let d = *p - centroid;
        cov += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let eigen = parry3d::utils::SymmetricEigen3::new(cov * (1.0 / n as Real));
    // Eigenvalues ascend: the largest is the third column.
    let e1 = eigen
        .eigenvectors
        .z_axis
        .try_normalize()
        .unwrap_or(Vector::X);
    let e2 = eigen
        .eigenvectors
        .y_axis
        .reject_from_normalized(e1)
        .try_normalize()
        .unwrap_or_else(|| e1.any_orthonormal_vector());
    (centroid, e1, e2)
}

fn classify(region: &[Vector], tol: Real, params: &ContactParams) -> Pattern {
    if region.len() < 2 {
        return Pattern::Point;
    }
    let (c, u, v) = principal_axes(region);
    let flat: Vec<Vector2> = region
        .iter()
        .map(|p| Vector2::new((*p - c).dot(u), (*p - c).dot(v)))
        .collect();
    let hull = convex_hull_2d(&flat);
    // The minimum-area rectangle has a side along a hull edge (for a segment, along it).
    let mut best: Option<(Real, Vector2, [Real; 4])> = None;
    for i in 0..hull.len() {
        let Some(dir) = (hull[(i + 1) % hull.len()] - hull[i]).try_normalize() else {
            continue;
        };
        let perp = dir.perp();
        let (mut s0, mut s1, mut t0, mut t1) = (
            Real::INFINITY,
            Real::NEG_INFINITY,
            Real::INFINITY,
            Real::NEG_INFINITY,
        );
        for q in &hull {
            let (s, t) = (q.dot(dir), q.dot(perp));
            s0 = s0.min(s);
            s1 = s1.max(s);
            t0 = t0.min(t);
            t1 = t1.max(t);
        }
        let area = (s1 - s0) * (t1 - t0);
        if best.is_none_or(|(a, _, _)| area < a * (1.0 - 1e-6)) {
            best = Some((area, dir, [s0, s1, t0, t1]));
        }
    }
    let Some((_, mut dir, [mut s0, mut s1, mut t0, mut t1])) = best else {
        return Pattern::Point;
    };
    if t1 - t0 > s1 - s0 {
        // Make the first axis the longer one.
        (dir, s0, s1, t0, t1) = (dir.perp(), t0, t1, -s1, -s0);
    }
    let (l1, l2) = (s1 - s0, t1 - t0);
    if !(l1.is_finite() && l2.is_finite()) || l1 <= 2.0 * tol {
        return Pattern::Point;
    }
    let perp = dir.perp();
    let to_3d = |s: Real, t: Real| {
        let q = dir * s + perp * t;
        c + u * q.x + v * q.y
    };
    let inset = params.corner_inset.clamp(0.0, 0.5);
    let (a0, a1) = (s0 + inset * l1, s1 - inset * l1);
    if l2 <= 2.0 * tol || l2 < params.min_patch_aspect * l1 {
        let mid = (t0 + t1) * 0.5;
        return Pattern::Edge([to_3d(a0, mid), to_3d(a1, mid)]);
    }
    let (b0, b1) = (t0 + inset * l2, t1 - inset * l2);
    Pattern::Patch([to_3d(a0, b0), to_3d(a1, b0), to_3d(a1, b1), to_3d(a0, b1)])
}
