//! Shapes: named sets of parts with their contacts, symmetry groups and categories.

use std::collections::{BTreeSet, HashSet};

use crate::aabb::Aabb;
use crate::contact::{Contact, SymmetryGroup};
use crate::error::{GeomError, Result};
use crate::label::{Category, Label};
use crate::math::{Real, Vector};
use crate::part::{Part, PartId};
use crate::transform::PartTransform;

/// A segmented 3D object in the canonical frame (+Z up, resting on z = 0).
///
/// Fields are public for construction; [`Shape::validate`] checks the invariants (loaders and
/// operators call it): part ids and names are unique, contacts and symmetry groups name
/// existing parts, contacts join two different parts at finite positions, every
/// symmetry group has at least two parts and no part is in two groups, and every sample field
/// has one value per sample.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Shape {
    /// The shape's name (unique within a population, by convention).
    pub name: String,
    /// Its functional categories: one for an input shape, the union of the parents' for an
    /// offspring.
    pub categories: Vec<Category>,
    /// The parts.
    pub parts: Vec<Part>,
    /// The contact points.
    pub contacts: Vec<Contact>,
    /// The symmetry groups.
    pub symmetry: Vec<SymmetryGroup>,
}

impl Shape {
    /// An empty shape with a name.
    pub fn new(name: impl Into<String>) -> Self {
        Shape {
            name: name.into(),
            ..Default::default()
        }
    }

    /// Checks the invariants listed on [`Shape`].
    pub fn validate(&self) -> Result<()> {
        let invalid = |message: String| GeomError::InvalidShape {
            shape: self.name.clone(),
            message,
        };
        let mut ids = HashSet::new();
        let mut names = HashSet::new();
        for part in &self.parts {
            if !ids.insert(part.id) {
                return Err(invalid(format!("two parts have the id {}", part.id)));
            }
            if !names.insert(part.name.as_str()) {
                return Err(invalid(format!("two parts are named {:?}", part.name)));
            }
            for (field, values) in &part.sample_fields {
                if values.len() != part.samples.len() {
                    return Err(invalid(format!(
                        "part {:?}: sample field {field:?} has {} values for {} samples",
                        part.name,
                        values.len(),
                        part.samples.len()
                    )));
                }
            }
        }
        let missing = |what: String, part: PartId| GeomError::MissingPart {
            shape: self.name.clone(),
            what,
            part,
        };
        for (i, contact) in self.contacts.iter().enumerate() {
            for id in contact.parts {
                if !ids.contains(&id) {
                    return Err(missing(format!("contact {i}"), id));
                }
            }
            if contact.parts[0] == contact.parts[1] {
                return Err(invalid(format!(
                    "contact {i} joins part {} to itself",
                    contact.parts[0]
                )));
            }
            if !contact.position.is_finite() {
                return Err(invalid(format!("contact {i} has a non-finite position")));
            }
        }
        let mut grouped = HashSet::new();
        for (i, group) in self.symmetry.iter().enumerate() {
            if group.parts.len() < 2 {
                return Err(invalid(format!(
                    "symmetry group {i} has fewer than two parts"
                )));
            }
            for &id in &group.parts {
                if !ids.contains(&id) {
                    return Err(missing(format!("symmetry group {i}"), id));
                }
                if !grouped.insert(id) {
                    return Err(invalid(format!("part {id} is in two symmetry groups")));
                }
            }
        }
        Ok(())
    }

    /// The part with id `id`.
    pub fn part(&self, id: PartId) -> Option<&Part> {
        self.parts.iter().find(|p| p.id == id)
    }

    /// The part with id `id`, mutably.
    pub fn part_mut(&mut self, id: PartId) -> Option<&mut Part> {
        self.parts.iter_mut().find(|p| p.id == id)
    }

    /// The position of part `id` in [`Shape::parts`].
    pub fn part_index(&self, id: PartId) -> Option<usize> {
        self.parts.iter().position(|p| p.id == id)
    }

    /// The part named `name`.
    pub fn part_by_name(&self, name: &str) -> Option<&Part> {
        self.parts.iter().find(|p| p.name == name)
    }

    /// The part ids in storage order.
    pub fn part_ids(&self) -> impl ExactSizeIterator<Item = PartId> + '_ {
        self.parts.iter().map(|p| p.id)
    }

    /// An id no part has yet (one more than the largest).
    pub fn next_part_id(&self) -> PartId {
        PartId(self.parts.iter().map(|p| p.id.0 + 1).max().unwrap_or(0))
    }

    /// The bounding box of all parts.
    pub fn aabb(&self) -> Aabb {
        self.parts
            .iter()
            .fold(Aabb::EMPTY, |b, p| b.union(p.aabb()))
    }

    /// The bounding box of the given parts (unknown ids are skipped).
    pub fn aabb_of(&self, ids: &[PartId]) -> Aabb {
        self.parts
            .iter()
            .filter(|p| ids.contains(&p.id))
            .fold(Aabb::EMPTY, |b, p| b.union(p.aabb()))
    }

    /// The length of the bounding-box diagonal: the unit of the paper's relative thresholds.
    pub fn diagonal(&self) -> Real {
        self.aabb().diagonal()
    }

    /// Whether every part is a point set ([`Part::is_point_set`]) and there is at least one.
    pub fn is_point_set(&self) -> bool {
        !self.parts.is_empty() && self.parts.iter().all(Part::is_point_set)
    }

    /// The set of functionality labels the parts carry.
    pub fn labels(&self) -> BTreeSet<Label> {
        self.parts.iter().filter_map(|p| p.label.clone()).collect()
    }

    /// The contacts that touch part `id`.
    pub fn contacts_of(&self, id: PartId) -> impl Iterator<Item = &Contact> + '_ {
        self.contacts.iter().filter(move |c| c.involves(id))
    }

    /// The symmetry group part `id` belongs to, if any.
    pub fn symmetry_group_of(&self, id: PartId) -> Option<&SymmetryGroup> {
        self.symmetry.iter().find(|g| g.contains(id))
    }

    /// The paper's centre of mass: the mean of the parts' bounding-box centres.
    pub fn center_of_mass(&self) -> Vector {
        let centers: Vec<Vector> = self
            .parts
            .iter()
            .map(|p| p.aabb())
            .filter(|b| !b.is_empty())
            .map(|b| b.center())
            .collect();
        if centers.is_empty() {
            return Vector::ZERO;
        }
        let sum: glam::DVec3 = centers.iter().map(|c| c.as_dvec3()).sum();
        (sum / centers.len() as f64).as_vec3()
    }

    /// The total number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.mesh.triangles().len()).sum()
    }

    /// Applies `transform` to every part (meshes and samples) and contact.
    pub fn transform(&mut self, transform: &PartTransform) {
        for part in &mut self.parts {
            part.transform(transform);
        }
        for contact in &mut self.contacts {
            contact.position = transform.apply(contact.position);
        }
    }

    /// Translates the shape vertically so that it rests on z = 0.
    pub fn drop_to_ground(&mut self) {
        let aabb = self.aabb();
        if !aabb.is_empty() && aabb.min.z != 0.0 {
            self.transform(&PartTransform::from_translation(Vector::new(
                0.0,
                0.0,
                -aabb.min.z,
            )));
        }
    }

    /// Removes the given parts, with their contacts and their places in symmetry groups
    /// (groups left with fewer than two parts are dropped). Returns the removed parts in
    /// storage order.
    pub fn remove_parts(&mut self, ids: &[PartId]) -> Vec<Part> {
        let (removed, kept): (Vec<Part>, Vec<Part>) = std::mem::take(&mut self.parts)
            .into_iter()
            .partition(|p| ids.contains(&p.id));
        self.parts = kept;
        self.contacts
            .retain(|c| !ids.contains(&c.parts[0]) && !ids.contains(&c.parts[1]));
        for group in &mut self.symmetry {
            group.parts.retain(|id| !ids.contains(id));
        }
        self.symmetry.retain(|g| g.parts.len() >= 2);
        removed
    }

    /// The sub-shape made of the given parts, with the contacts and symmetry among them.
    pub fn subshape(&self, ids: &[PartId]) -> Shape {
        let mut sub = self.clone();
        let others: Vec<PartId> = self.part_ids().filter(|id| !ids.contains(id)).collect();
        sub.remove_parts(&others);
        sub
    }
}
