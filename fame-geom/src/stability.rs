//! The paper's static stability test (section "Functionality score of partial shapes", (ii)).
//!
//! Ground points are the mesh vertices with `z < z_min + f · d`, where `z_min` is the lowest
//! vertex, `d` the bounding-box diagonal and `f` = [`StabilityParams::ground_band_fraction`]
//! (1 %). The centre of mass is the mean of the parts' bounding-box centres
//! ([`Shape::center_of_mass`]). The shape is stable when the projection of the centre of
//! mass to the ground plane lies inside the 2D convex hull of the ground points (with a slack
//! of [`SUPPORT_TOLERANCE_FRACTION`] of the diagonal, so that points on the boundary count).
//!
//! Degenerate supports are values, not errors: when the ground points are collinear (two
//! legs, a rocker) the support is a [`SupportKind::Segment`]; when they coincide (one leg,
//! a cone tip) it is a [`SupportKind::Point`]. Such a shape is stable only if the centre of
//! mass projects onto the segment or point within that same tiny tolerance — an unstable
//! equilibrium at best, which is how the authors' code treats it too (fewer than three hull
//! points is invalid there). Non-finite vertices are ignored; a shape with no finite vertex,
//! or a non-finite centre of mass, has an [`SupportKind::Empty`] support and is unstable.

use crate::aabb::Aabb;
use crate::hull::{convex_hull_2d, convex_polygon_signed_distance};
use crate::math::{Real, Vector, Vector2};
use crate::part::PartId;
use crate::shape::Shape;

/// The slack, as a fraction of the bounding-box diagonal, within which the projected centre
/// of mass may lie outside the support and still count as supported.
pub const SUPPORT_TOLERANCE_FRACTION: Real = 1e-6;

/// Parameters of the stability test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityParams {
    /// The height of the ground band, as a fraction of the bounding-box diagonal (paper: 1 %).
    pub ground_band_fraction: Real,
}

impl Default for StabilityParams {
    fn default() -> Self {
        StabilityParams {
            ground_band_fraction: 0.01,
        }
    }
}

/// The shape of the support (the convex hull of the ground points).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SupportKind {
    /// A polygon with non-zero area.
    Polygon,
    /// The ground points are collinear: a segment.
    Segment,
    /// The ground points coincide: a single point.
    Point,
    /// No ground point at all (an empty shape, or no finite vertex).
    Empty,
}

/// The outcome of the stability test.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityVerdict {
    /// Whether the shape is statically stable.
    pub stable: bool,
    /// The kind of support.
    pub kind: SupportKind,
    /// The signed distance of the projected centre of mass to the support boundary: positive
    /// inside; minus the distance to a segment or point support; `-inf` for an empty one.
    pub margin: Real,
    /// The number of ground points (vertices in the ground band).
    pub ground_points: usize,
    /// The centre of mass (mean of the parts' bounding-box centres).
    pub center_of_mass: Vector,
    /// The support: the convex hull of the projected ground points, counter-clockwise.
    pub support: Vec<Vector2>,
}

impl StabilityVerdict {
    fn empty(center_of_mass: Vector) -> Self {
        StabilityVerdict {
            stable: false,
            kind: SupportKind::Empty,
            margin: Real::NEG_INFINITY,
            ground_points: 0,
            center_of_mass,
            support: Vec::new(),
        }
    }
}

/// Whether the shape is statically stable under the default parameters.
///
/// ```
/// use fame_geom::{is_stable, testutil};
///
/// assert!(is_stable(&testutil::box_chair()));
/// ```
pub fn is_stable(shape: &Shape) -> bool {
    stability(shape, &StabilityParams::default()).stable
}

/// The stability test of the whole shape.
pub fn stability(shape: &Shape, params: &StabilityParams) -> StabilityVerdict {
    let meshes: Vec<&[Vector]> = shape.parts.iter().map(|p| p.mesh.vertices()).collect();
    let boxes: Vec<Aabb> = shape.parts.iter().map(|p| p.aabb()).collect();
    verdict_of(&boxes, &meshes, params)
}

/// The stability test of the sub-shape made of the parts `part_ids` (unknown ids are
/// skipped), without building the sub-shape. See [`PartSupportCache`] for repeated queries.
pub fn stability_of(
    shape: &Shape,
    part_ids: &[PartId],
    params: &StabilityParams,
) -> StabilityVerdict {
    let parts = shape.parts.iter().filter(|p| part_ids.contains(&p.id));
    let (boxes, meshes): (Vec<Aabb>, Vec<&[Vector]>) =
        parts.map(|p| (p.aabb(), p.mesh.vertices())).unzip();
    verdict_of(&boxes, &meshes, params)
}

/// The mean of the non-empty boxes' centres (f64 accumulation, as in
/// [`Shape::center_of_mass`]), or `None` when there is none.
fn mean_center<'a>(boxes: impl Iterator<Item = &'a Aabb>) -> Option<Vector> {
    let mut sum = glam::DVec3::ZERO;
    let mut n = 0usize;
    for b in boxes.filter(|b| !b.is_empty()) {
        sum += b.center().as_dvec3();
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).as_vec3())
}

/// The verdict from the parts' boxes and vertex lists (any order, same length).
fn verdict_of(boxes: &[Aabb], meshes: &[&[Vector]], params: &StabilityParams) -> StabilityVerdict {
    let Some(com) = mean_center(boxes.iter()) else {
        return StabilityVerdict::empty(Vector::ZERO);
    };
    // The boxes of parts with only non-finite vertices are non-finite: skip them.
    let aabb = boxes
        .iter()
        .filter(|b| b.min.is_finite() && b.max.is_finite())
        .fold(Aabb::EMPTY, |a, b| a.union(*b));
    if aabb.is_empty() {
        return StabilityVerdict::empty(com);
    }
    let threshold = aabb.min.z + params.ground_band_fraction * aabb.diagonal();
    let mut ground: Vec<Vector2> = Vec::new();
    for (vertices, b) in meshes.iter().zip(boxes) {
        if b.min.z >= threshold {
            continue;
        }
        ground.extend(
            vertices
                .iter()
                .filter(|v| v.is_finite() && v.z < threshold)
                .map(|v| v.truncate()),
        );
    }
    finish(com, aabb.diagonal(), &ground)
}

fn finish(com: Vector, diagonal: Real, ground: &[Vector2]) -> StabilityVerdict {
    if ground.is_empty() || !com.is_finite() {
        let mut verdict = StabilityVerdict::empty(com);
        verdict.ground_points = ground.len();
        return verdict;
    }
    let support = convex_hull_2d(ground);
    let kind = match support.len() {
        0 => SupportKind::Empty,
        1 => SupportKind::Point,
        2 => SupportKind::Segment,
        _ => SupportKind::Polygon,
    };
    let margin = convex_polygon_signed_distance(com.truncate(), &support);
    let stable = kind != SupportKind::Empty && margin >= -SUPPORT_TOLERANCE_FRACTION * diagonal;
    StabilityVerdict {
        stable,
        kind,
        margin,
        ground_points: ground.len(),
        center_of_mass: com,
        support,
    }
}

/// Per-part data for fast stability tests of many subsets of one shape (the partial matching
/// beam search asks thousands of times).
///
/// For each part it keeps its bounding box and its low vertices: those within the ground band
/// of the *whole* shape above the part's own lowest vertex, sorted by height. A subset's band
/// is never higher than that (its diagonal is at most the whole shape's and its lowest point
/// is at most the part's), so a subset's ground points are prefixes of these lists.
#[derive(Clone, Debug)]
pub struct PartSupportCache {
    ids: Vec<PartId>,
    boxes: Vec<Aabb>,
    low_vertices: Vec<Vec<Vector>>,
    params: StabilityParams,
}

impl PartSupportCache {
    /// The cache of every part of `shape`.
    pub fn new(shape: &Shape, params: &StabilityParams) -> Self {
        let boxes: Vec<Aabb> = shape.parts.iter().map(|p| p.aabb()).collect();
        let whole = boxes
            .iter()
            .filter(|b| b.min.is_finite() && b.max.is_finite())
            .fold(Aabb::EMPTY, |a, b| a.union(*b));
        let band = params.ground_band_fraction * whole.diagonal();
        let low_vertices = shape
            .parts
            .iter()
            .zip(&boxes)
            .map(|(part, b)| {
                let top = b.min.z + band;
                let mut low: Vec<Vector> = part
                    .mesh
                    .vertices()
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite() && v.z <= top)
                    .collect();
                low.sort_by(|a, b| a.z.total_cmp(&b.z));
                low
            })
            .collect();
        PartSupportCache {
            ids: shape.part_ids().collect(),
            boxes,
            low_vertices,
            params: *params,
        }
    }

    /// The lowest vertex height of part `id`, if it is known and has vertices.
    pub fn min_z(&self, id: PartId) -> Option<Real> {
        let i = self.ids.iter().position(|&p| p == id)?;
        let b = &self.boxes[i];
        (!b.is_empty()).then_some(b.min.z)
    }

    /// The stability test of the sub-shape made of `part_ids` (unknown ids are skipped). Equal
    /// to [`stability_of`] on the shape the cache was built from.
    pub fn stability_of(&self, part_ids: &[PartId]) -> StabilityVerdict {
        let mut ground = Vec::new();
        self.stability_into(part_ids, &mut ground)
    }

    /// Whether the sub-shape made of `part_ids` is stable, reusing `scratch` for the ground
    /// points.
    pub fn is_stable_with(&self, part_ids: &[PartId], scratch: &mut Vec<Vector2>) -> bool {
        self.stability_into(part_ids, scratch).stable
    }

    fn stability_into(&self, part_ids: &[PartId], ground: &mut Vec<Vector2>) -> StabilityVerdict {
        ground.clear();
        let selected = || (0..self.ids.len()).filter(|&i| part_ids.contains(&self.ids[i]));
        let Some(com) = mean_center(selected().map(|i| &self.boxes[i])) else {
            return StabilityVerdict::empty(Vector::ZERO);
        };
        let aabb = selected()
            .map(|i| self.boxes[i])
            .filter(|b| b.min.is_finite() && b.max.is_finite())
            .fold(Aabb::EMPTY, |a, b| a.union(b));
        if aabb.is_empty() {
            return StabilityVerdict::empty(com);
        }
        let threshold = aabb.min.z + self.params.ground_band_fraction * aabb.diagonal();
        for i in selected() {
            ground.extend(
                self.low_vertices[i]
                    .iter()
                    .take_while(|v| v.z < threshold)
                    .map(|v| v.truncate()),
            );
        }
        finish(com, aabb.diagonal(), ground)
    }
}
