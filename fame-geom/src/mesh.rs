//! Triangle meshes (polygon soups are fine: nothing here needs watertightness).

use crate::aabb::Aabb;
use crate::error::{GeomError, Result};
use crate::math::{Real, Vector};
use crate::transform::PartTransform;

/// A triangle mesh: vertex positions and triangles as indices into them.
///
/// Invariants (checked by [`Mesh::try_new`]): every coordinate is finite and every index is in
/// range. Zero-area triangles are allowed; sampling gives them no weight.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mesh {
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh from vertices and triangles, checking the invariants.
    pub fn try_new(vertices: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(GeomError::InvalidMesh {
                part: None,
                message: format!("vertex {i} has a non-finite coordinate {:?}", vertices[i]),
            });
        }
        if vertices.len() > u32::MAX as usize {
            return Err(GeomError::InvalidMesh {
                part: None,
                message: "more than 2^32 vertices".into(),
            });
        }
        let n = vertices.len() as u32;
        if let Some(t) = triangles.iter().position(|t| t.iter().any(|&i| i >= n)) {
            return Err(GeomError::InvalidMesh {
                part: None,
                message: format!(
                    "triangle {t} has index {:?} but there are only {n} vertices",
                    triangles[t]
                ),
            });
        }
        Ok(Mesh {
            vertices,
            triangles,
        })
    }

    /// A closed box with outward-facing triangles (12 triangles, 8 vertices).
    pub fn cuboid(aabb: &Aabb) -> Mesh {
        let vertices = aabb.corners().to_vec();
        // Corner i has bit 0 = x, bit 1 = y, bit 2 = z set to max.
        let triangles = vec![
            [0, 2, 1],
            [1, 2, 3], // z = min, facing -z
            [4, 5, 6],
            [5, 7, 6], // z = max, facing +z
            [0, 1, 4],
            [1, 5, 4], // y = min, facing -y
            [2, 6, 3],
            [3, 6, 7], // y = max, facing +y
            [0, 4, 2],
            [2, 4, 6], // x = min, facing -x
            [1, 3, 5],
            [3, 7, 5], // x = max, facing +x
        ];
        Mesh {
            vertices,
            triangles,
        }
    }

    /// The vertex positions.
    pub fn vertices(&self) -> &[Vector] {
        &self.vertices
    }

    /// The triangles, as indices into [`Mesh::vertices`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Whether the mesh has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The three corners of triangle `index`.
    pub fn triangle(&self, index: usize) -> [Vector; 3] {
        let [a, b, c] = self.triangles[index];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Iterates over the triangles' corners.
    pub fn triangle_corners(&self) -> impl ExactSizeIterator<Item = [Vector; 3]> + '_ {
        (0..self.triangles.len()).map(|i| self.triangle(i))
    }

    /// The area of triangle `index`.
    pub fn triangle_area(&self, index: usize) -> Real {
        let [a, b, c] = self.triangle(index);
        0.5 * (b - a).cross(c - a).length()
    }

    /// The unit normal of triangle `index` (counter-clockwise winding), or zero when the
    /// triangle is degenerate.
    pub fn triangle_normal(&self, index: usize) -> Vector {
        let [a, b, c] = self.triangle(index);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// The total surface area (accumulated in f64).
    pub fn area(&self) -> Real {
        (0..self.triangles.len())
            .map(|i| f64::from(self.triangle_area(i)))
            .sum::<f64>() as Real
    }

    /// The bounding box of the vertices that triangles use ([`Aabb::EMPTY`] when empty).
    pub fn aabb(&self) -> Aabb {
        if self.triangles.is_empty() {
            return Aabb::EMPTY;
        }
        Aabb::from_points(&self.vertices)
    }

    /// The area-weighted centroid of the surface (for open meshes, where a volume centroid
    /// is undefined); the vertex mean when every triangle is degenerate.
    pub fn surface_centroid(&self) -> Vector {
        let mut sum = glam::DVec3::ZERO;
        let mut total = 0.0f64;
        for [a, b, c] in self.triangle_corners() {
            let area = f64::from(0.5 * (b - a).cross(c - a).length());
            sum += ((a + b + c) / 3.0).as_dvec3() * area;
            total += area;
        }
        if total > 0.0 {
            (sum / total).as_vec3()
        } else if !self.vertices.is_empty() {
            let mean = self
                .vertices
                .iter()
                .map(|v| v.as_dvec3())
                .sum::<glam::DVec3>()
                / self.vertices.len() as f64;
            mean.as_vec3()
        } else {
            Vector::ZERO
        }
    }

    /// Applies `transform` to every vertex in place.
    pub fn transform(&mut self, transform: &PartTransform) {
        for v in &mut self.vertices {
            *v = transform.apply(*v);
        }
    }

    /// Replaces every vertex `v` by `f(v)` (the triangles are kept).
    pub(crate) fn map_vertices(&mut self, f: impl Fn(Vector) -> Vector) {
        for v in &mut self.vertices {
            *v = f(*v);
        }
    }

    /// A transformed copy.
    pub fn transformed(&self, transform: &PartTransform) -> Mesh {
        let mut out = self.clone();
        out.transform(transform);
        out
    }

    /// Appends `other`'s triangles (and vertices) to this mesh.
    pub fn append(&mut self, other: &Mesh) {
        let offset = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
    }

    /// Flips the winding of every triangle (turns an inside-out mesh right).
    pub fn flip_winding(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// A parry triangle mesh (for distance, ray and intersection queries), or `None` when the
    /// mesh has no non-degenerate triangle.
    pub fn to_trimesh(&self) -> Option<parry3d::shape::TriMesh> {
        if self.triangles.is_empty() {
            return None;
        }
        parry3d::shape::TriMesh::new(self.vertices.clone(), self.triangles.clone()).ok()
    }
}
