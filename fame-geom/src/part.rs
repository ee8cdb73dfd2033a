//! Parts: a mesh, an optional functionality label, and the part's own surface samples.

use std::collections::BTreeMap;
use std::fmt;

use crate::aabb::Aabb;
use crate::label::{Label, Semantic};
use crate::math::{Real, Vector};
use crate::mesh::Mesh;
use crate::transform::PartTransform;

/// The id of a part within its shape (in the manner of petgraph's `NodeIndex`).
///
/// Ids are unique within a shape but need not be dense: parts keep their ids when other
/// parts are removed or replaced.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(transparent)
)]
pub struct PartId(pub u32);

impl PartId {
    /// The id as an index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for PartId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PartId({})", self.0)
    }
}

impl fmt::Display for PartId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// One surface sample: a point on the part's mesh with the normal of its triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sample {
    /// The point.
    pub position: Vector,
    /// The unit normal of the triangle it lies on.
    pub normal: Vector,
    /// The index of that triangle in the part's mesh; [`Sample::NO_TRIANGLE`] for a point
    /// of a point set, which lies on no triangle.
    pub triangle: u32,
}

impl Sample {
    /// The [`Sample::triangle`] of a point set's points (see [`Part::is_point_set`]).
    pub const NO_TRIANGLE: u32 = u32::MAX;
}

/// A part of a shape.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Part {
    /// The id, unique within the shape.
    pub id: PartId,
    /// A human-readable name, unique within the shape (`seat`, `leg_front_left`).
    pub name: String,
    /// The geometry.
    pub mesh: Mesh,
    /// The functionality label, if the part has one.
    pub label: Option<Label>,
    /// The semantic name (what a person would call the part: `seat`, `leg`), if known. It
    /// travels with the part through crossovers, like the label.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub semantic: Option<Semantic>,
    /// The part's surface samples (see [`crate::sample_surface`]). Samples are transformed
    /// with the part: offspring are never re-sampled.
    pub samples: Vec<Sample>,
    /// The name of the shape this part first came from (kept through crossovers).
    pub origin: Option<String>,
    /// Named per-sample scalar fields, one value per sample (for example a functionality
    /// model's proto-patch weights, keyed `"<category>/<patch>"`). Like the samples, they
    /// travel with the part through crossovers; [`crate::Shape::validate`] checks that each
    /// has one value per sample.
    pub sample_fields: BTreeMap<String, Vec<f32>>,
}

impl Part {
    /// A part with no label, semantic name, samples, origin or sample fields.
    pub fn new(id: PartId, name: impl Into<String>, mesh: Mesh) -> Self {
        Part {
            id,
            name: name.into(),
            mesh,
            label: None,
            semantic: None,
            samples: Vec::new(),
            origin: None,
            sample_fields: BTreeMap::new(),
        }
    }

    /// This part with `label`.
    pub fn with_label(mut self, label: Label) -> Self {
        self.label = Some(label);
        self
    }

    /// This part with the semantic name `semantic`.
    pub fn with_semantic(mut self, semantic: Semantic) -> Self {
        self.semantic = Some(semantic);
        self
    }

    /// Whether the part is a point set (read from a `.pts` file, see
    /// [`crate::io::read_pts`]) rather than a surface: its mesh has vertices (the points) but
    /// no triangles, and it has samples, every one of them [`Sample::NO_TRIANGLE`] (the
    /// points with their normals). Point sets can be scored and exported as points, but have
    /// no surface to sample, render or cut. (A mesh left with no triangles and no samples is
    /// an empty surface, not a point set.)
    pub fn is_point_set(&self) -> bool {
        self.mesh.triangles().is_empty()
            && !self.mesh.vertices().is_empty()
            && !self.samples.is_empty()
            && self
                .samples
                .iter()
                .all(|s| s.triangle == Sample::NO_TRIANGLE)
    }

    /// The spacing of a point set's points: the median distance from a point to its nearest
    /// other point (0 for a surface, or a point set of coincident points).
    pub fn point_spacing(&self) -> Real {
        if !self.is_point_set() {
            return 0.0;
        }
        crate::normals::point_spacing(self.mesh.vertices())
    }

    /// The bounding box of the mesh (of its points, for a point set).
    pub fn aabb(&self) -> Aabb {
        if self.is_point_set() {
            Aabb::from_points(self.mesh.vertices())
        } else {
            self.mesh.aabb()
        }
    }

    /// Whether the part has `label`.
    pub fn has_label(&self, label: &Label) -> bool {
        self.label.as_ref() == Some(label)
    }

    /// Applies `transform` to the mesh and the samples (positions and normals).
    pub fn transform(&mut self, transform: &PartTransform) {
        self.mesh.transform(transform);
        for sample in &mut self.samples {
            sample.position = transform.apply(sample.position);
            sample.normal = transform.apply_normal(sample.normal);
        }
    }
}
