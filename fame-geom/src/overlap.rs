//! Mesh queries between the parts of one shape: whether two parts intersect deeply, and
//! whether they come within a distance of each other, and how much of one rests against
//! others. Each part's triangle mesh (a parry3d
//! `TriMesh` with its bounding-volume tree) is built on first use and kept for later queries,
//! so checking one offspring's pairs builds every mesh at most once.

use std::sync::OnceLock;

use parry3d::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry3d::shape::TriMesh;

use crate::math::{Pose, Vector};
use crate::{Aabb, Part, Shape};

/// The parts of one shape with their triangle meshes, built lazily, for pairwise queries
/// ([`Self::deep_overlap`], [`Self::within`]). Part indices are positions in
/// `shape.parts`. Threads may share one: a mesh is built once, by the first that needs it.
///
/// ```
/// use fame_geom::{PartMeshes, testutil};
///
/// let mut chair = testutil::box_chair();
/// fame_geom::sample_surface(&mut chair, 400, 1);
/// let meshes = PartMeshes::new(&chair);
/// // The seat (part 0) and a leg (part 2) touch but do not intersect.
/// assert!(meshes.within(0, 2, 0.01 * chair.diagonal()));
/// assert!(!meshes.deep_overlap(0, 2, 0.01 * chair.diagonal(), 0.2));
/// ```
#[derive(Debug)]
pub struct PartMeshes<'s> {
    shape: &'s Shape,
    meshes: Vec<OnceLock<Option<TriMesh>>>,
    boxes: Vec<Aabb>,
    diagonal: f32,
}

impl<'s> PartMeshes<'s> {
    /// The parts of `shape`; no mesh is built yet.
    pub fn new(shape: &'s Shape) -> Self {
        let boxes: Vec<Aabb> = shape.parts.iter().map(Part::aabb).collect();
        let diagonal = boxes
            .iter()
            .fold(Aabb::EMPTY, |a, b| a.union(*b))
            .diagonal();
        PartMeshes {
            shape,
            meshes: shape.parts.iter().map(|_| OnceLock::new()).collect(),
            boxes,
            diagonal,
        }
    }

    /// The shape.
    pub fn shape(&self) -> &'s Shape {
        self.shape
    }

    /// The bounding box of part `i`.
    pub fn aabb(&self, i: usize) -> Aabb {
        self.boxes[i]
    }

    /// The triangle mesh of part `i` (`None` when it has no triangle), built on first use.
    fn mesh(&self, i: usize) -> Option<&TriMesh> {
        self.meshes[i]
            .get_or_init(|| self.shape.parts[i].mesh.to_trimesh())
            .as_ref()
    }

    /// Whether parts `a` and `b` intersect beyond a tolerance: at least `share` of either
    /// part's samples lie inside the other part (a closed surface, by ray-crossing parity)
    /// deeper than `margin` from its surface. Parts that meet at a joint, or nest slightly,
    /// pass; a part without samples or triangles never counts as intersecting.
    pub fn deep_overlap(&self, a: usize, b: usize, margin: f32, share: f32) -> bool {
        let (box_a, box_b) = (self.boxes[a], self.boxes[b]);
        if box_a.is_empty()
            || box_b.is_empty()
            || box_a.expanded(-margin).distance(&box_b.expanded(-margin)) > 0.0
        {
            return false;
        }
        let scale = 2.0 * self.diagonal;
        let (Some(mesh_a), Some(mesh_b)) = (self.mesh(a), self.mesh(b)) else {
            return false;
        };
        let (pa, pb) = (&self.shape.parts[a], &self.shape.parts[b]);
        deep_enough(pa, mesh_b, &box_b, margin, scale, share)
            || deep_enough(pb, mesh_a, &box_a, margin, scale, share)
    }

    /// Whether the meshes of parts `a` and `b` come within `tolerance` of each other: the
    /// exact mesh distance of [`crate::part_distance`], with the meshes built once. A sample
    /// of one part within `tolerance` of the other's surface proves it quickly, since samples
    /// lie on their part's surface; only pairs without such a sample pay for the full
    /// mesh-to-mesh distance.
    pub fn within(&self, a: usize, b: usize, tolerance: f32) -> bool {
        if self.boxes[a].distance(&self.boxes[b]) > tolerance {
            return false;
        }
        let (Some(mesh_a), Some(mesh_b)) = (self.mesh(a), self.mesh(b)) else {
            return false;
        };
        for (from, onto, onto_box) in [(a, mesh_b, &self.boxes[b]), (b, mesh_a, &self.boxes[a])] {
            let near = onto_box.expanded(tolerance);
            let proven = self.shape.parts[from]
                .samples
                .iter()
                .map(|s| s.position)
                .filter(|p| near.contains(*p))
                .any(|p| onto.distance_to_local_point(p, false) <= tolerance);
            if proven {
                return true;
            }
        }
        let id = Pose::IDENTITY;
        parry3d::query::distance(&id, mesh_a, &id, mesh_b).is_ok_and(|d| d.distance <= tolerance)
    }

    /// How many of part `from`'s surface samples lie within `tolerance` of the surface of
    /// any part in `onto` (`from` itself is skipped): how much of `from` rests against them,
    /// in samples, which are spread by area. 0 when `from` has no samples.
    pub fn samples_near(&self, from: usize, onto: &[usize], tolerance: f32) -> usize {
        let targets: Vec<(&TriMesh, Aabb)> = onto
            .iter()
            .filter(|&&j| j != from && self.boxes[from].distance(&self.boxes[j]) <= tolerance)
            .filter_map(|&j| Some((self.mesh(j)?, self.boxes[j].expanded(tolerance))))
            .collect();
        if targets.is_empty() {
            return 0;
        }
        self.shape.parts[from]
            .samples
            .iter()
            .filter(|s| {
                targets.iter().any(|(mesh, near)| {
                    near.contains(s.position)
                        && mesh.distance_to_local_point(s.position, false) <= tolerance
                })
            })
            .count()
    }

    /// The positions of part `from`'s samples within `tolerance` of part `onto`'s surface,
    /// each with its index in `from`'s samples, its distance and the triangle of `onto`
    /// nearest to it.
    pub fn samples_within_at(
        &self,
        from: usize,
        onto: usize,
        tolerance: f32,
    ) -> Vec<(usize, f32, u32)> {
        if from == onto || self.boxes[from].distance(&self.boxes[onto]) > tolerance {
            return Vec::new();
        }
        let Some(mesh) = self.mesh(onto) else {
            return Vec::new();
        };
        let near = self.boxes[onto].expanded(tolerance);
        self.shape.parts[from]
            .samples
            .iter()
            .enumerate()
            .filter(|(_, s)| near.contains(s.position))
            .filter_map(|(k, s)| {
                let (proj, (triangle, _)) =
                    mesh.project_local_point_and_get_location(s.position, false);
                let d = (proj.point - s.position).length();
                (d <= tolerance).then_some((k, d, triangle))
            })
            .collect()
    }

    /// Whether `point` lies inside part `i`'s surface (closed, by ray-crossing parity voted
    /// over three directions) farther than `margin` from it. `false` for a part without
    /// triangles.
    pub fn is_inside(&self, i: usize, point: Vector, margin: f32) -> bool {
        let Some(mesh) = self.mesh(i) else {
            return false;
        };
        let scale = 2.0 * self.diagonal;
        // The distance is one tree query, the parity vote several ray walks: the first
        // decides most points.
        mesh.distance_to_local_point(point, false) > margin && inside(mesh, point, scale)
    }

    /// The part whose surface the ray from `origin` along the unit vector `direction` meets
    /// first within `reach`, skipping the parts `skip` says to, with the distance.
    pub fn first_hit(
        &self,
        origin: Vector,
        direction: Vector,
        reach: f32,
        skip: impl Fn(usize) -> bool,
    ) -> Option<(usize, f32)> {
        let end = origin + direction * reach;
        let span = Aabb::new(origin, end);
        let ray = Ray::new(origin, direction);
        let mut best: Option<(usize, f32)> = None;
        for j in 0..self.boxes.len() {
            if self.boxes[j].is_empty() || self.boxes[j].distance(&span) > 0.0 || skip(j) {
                continue;
            }
            let limit = best.map_or(reach, |(_, t)| t);
            if let Some(t) = self
                .mesh(j)
                .and_then(|m| m.cast_local_ray(&ray, limit, false))
            {
                best = Some((j, t));
            }
        }
        best
    }

    /// Whether the ray from `origin` along the unit vector `direction` meets any part's
    /// surface within `reach`.
    pub fn ray_hits(&self, origin: Vector, direction: Vector, reach: f32) -> bool {
        let end = origin + direction * reach;
        let span = Aabb::new(origin, end);
        let ray = Ray::new(origin, direction);
        (0..self.boxes.len()).any(|j| {
            !self.boxes[j].is_empty()
                && self.boxes[j].distance(&span) <= 0.0
                && self
                    .mesh(j)
                    .is_some_and(|m| m.cast_local_ray(&ray, reach, false).is_some())
        })
    }
}

/// Whether `point` is inside the closed surface `mesh`, by the parity of ray crossings,
/// voted over three skew directions (open or sloppy meshes then still give a sensible answer).
fn inside(mesh: &TriMesh, point: Vector, max_length: f32) -> bool {
    const DIRECTIONS: [Vector; 3] = [
        Vector::new(0.8017, 0.5345, 0.2673),
        Vector::new(-0.3015, 0.9045, -0.3015),
        Vector::new(0.2182, -0.4364, 0.8729),
    ];
    let votes = DIRECTIONS
        .iter()
        .filter(|dir| {
            let step = 1e-5 * max_length;
            let mut origin = point;
            let mut crossings = 0u32;
            while crossings < 64 {
                let ray = Ray::new(origin, **dir);
                match mesh.cast_local_ray(&ray, max_length, false) {
                    Some(t) => {
                        crossings += 1;
                        origin = ray.point_at(t) + **dir * step;
                    }
                    None => break,
                }
            }
            crossings % 2 == 1
        })
        .count();
    votes >= 2
}

/// Whether at least `share` of `part`'s samples lie inside `other` (a closed mesh) farther
/// than `margin` from its surface. Stops as soon as the answer is known.
fn deep_enough(
    part: &Part,
    other: &TriMesh,
    other_box: &Aabb,
    margin: f32,
    scale: f32,
    share: f32,
) -> bool {
    let total = part.samples.len();
    if total == 0 {
        return false;
    }
    let needed = (share * total as f32).ceil() as usize;
    if needed == 0 {
        return true;
    }
    let inner = other_box.expanded(-margin);
    // Samples outside the shrunken box cannot count: only those inside are tested.
    let candidates: Vec<Vector> = part
        .samples
        .iter()
        .map(|s| s.position)
        .filter(|p| inner.contains(*p))
        .collect();
    if candidates.len() < needed {
        return false;
    }
    let mut deep = 0;
    for (k, p) in candidates.iter().enumerate() {
        if inside(other, *p, scale) && other.distance_to_local_point(*p, false) > margin {
            deep += 1;
            if deep >= needed {
                return true;
            }
        }
        if deep + (candidates.len() - k - 1) < needed {
            return false;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PartTransform;

    fn library_shape(category: &str, name: &str) -> Option<Shape> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/library")
            .join(category)
            .join(format!("{name}.glb"));
        crate::io::read_glb(&path).ok()
    }

    /// The sample shortcut of [`PartMeshes::within`] agrees with the exact mesh distance, on
    /// the mixed set's contact pairs with one part moved away by 0 to 6 % of the diagonal.
    #[test]
    fn within_agrees_with_the_exact_mesh_distance() {
        let shapes: Vec<Shape> = [
            ("chair", "chair_balser_0115"),
            ("shelf", "shelf_shelves"),
            ("handcart", "handcart_wheelbarrow"),
            ("table", "table_lack_0825"),
        ]
        .iter()
        .filter_map(|(c, n)| library_shape(c, n))
        .collect();
        assert_eq!(
            shapes.len(),
            4,
            "the mixed set's shapes load from data/library"
        );
        let mut compared = 0;
        let mut near = 0;
        for shape in &shapes {
            let diagonal = shape.diagonal();
            let tolerance = 0.02 * diagonal;
            for contact in shape.contacts.iter().take(12) {
                let (Some(a), Some(b)) = (
                    shape.part_index(contact.parts[0]),
                    shape.part_index(contact.parts[1]),
                ) else {
                    continue;
                };
                for (k, offset) in [0.0, 0.01, 0.015, 0.019, 0.021, 0.03, 0.06]
                    .iter()
                    .enumerate()
                {
                    let mut moved = shape.clone();
                    let direction = [Vector::X, Vector::Y, Vector::Z, Vector::NEG_Z][k % 4];
                    moved.parts[b].transform(&PartTransform {
                        scale: Vector::ONE,
                        translation: direction * (offset * diagonal),
                    });
                    let exact = crate::part_distance(&moved.parts[a], &moved.parts[b]);
                    if (exact - tolerance).abs() < 1e-4 * diagonal {
                        continue;
                    }
                    let fast = PartMeshes::new(&moved).within(a, b, tolerance);
                    assert_eq!(
                        fast,
                        exact <= tolerance,
                        "{} parts {a} and {b} moved by {offset}: distance {exact}, tolerance {tolerance}",
                        shape.name
                    );
                    compared += 1;
                    near += usize::from(fast);
                }
            }
        }
        // Both answers occur, so the comparison covers the shortcut and the fallback.
        assert!(
            compared > 100 && near > 20 && near < compared,
            "{near} of {compared}"
        );
    }

    #[test]
    fn a_part_pushed_into_another_overlaps_deeply() {
        use crate::testutil::box_part;
        let mut shape = Shape::new("boxes");
        shape
            .parts
            .push(box_part(0, "big", [0.0; 3], [1.0; 3], None));
        // Half inside the big box, half out: every sample of the small box's inner half is
        // deep inside.
        shape
            .parts
            .push(box_part(1, "into", [0.5, 0.3, 0.3], [1.5, 0.7, 0.7], None));
        // Touching the big box face to face, not inside it.
        shape.parts.push(box_part(
            2,
            "beside",
            [1.0, 0.0, 0.0],
            [1.4, 0.2, 0.2],
            None,
        ));
        crate::sample_surface(&mut shape, 3000, 5);
        let margin = 0.01 * shape.diagonal();
        let meshes = PartMeshes::new(&shape);
        assert!(meshes.deep_overlap(0, 1, margin, 0.2));
        assert!(meshes.deep_overlap(1, 0, margin, 0.2));
        assert!(!meshes.deep_overlap(0, 2, margin, 0.2));
        // Most of the small box is outside: it does not count at a larger share.
        assert!(!meshes.deep_overlap(0, 1, margin, 0.9));
        assert!(meshes.within(0, 2, 1e-4) && !meshes.within(1, 2, 0.05));
    }
}
