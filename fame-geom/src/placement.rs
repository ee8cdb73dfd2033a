//! Part-group placement: the two crossover operators of the paper's "Part group exchange" and
//! "Part group insertion".
//!
//! - [`exchange`] replaces a group of parts of one shape by a group of another shape, placed by
//!   an initial (box) alignment refined on the contact points, with the paper's revert rule
//!   (5 % of the diagonal) and proportion restore (factor 3) for labelled parts;
//!   [`place_exchange`] computes the placement alone.
//! - [`insert`] adds a group where the target has no counterpart, at the location whose
//!   translation vectors to labelled parts best match the group's context in its source;
//!   [`insertion_site`] computes the location alone (and which target parts it occupies).
//!
//! A part group is a set of [`PartId`]s of a shape; no rotation is ever applied, since input
//! shapes are pre-aligned. Both operators return an offspring in the canonical frame: when
//! the placed group reaches below the ground or lifts the shape off it, the whole offspring
//! is translated vertically to rest on z = 0 (`ground_shift` in the results).

mod exchange;
mod insertion;

pub use self::exchange::{
    ContactMatch, Exchange, ExchangeParams, Placement, PlacementMode, exchange, place_exchange,
};
pub use self::insertion::{InsertParams, Insertion, InsertionSite, insert, insertion_site};

use std::collections::HashSet;

use crate::aabb::Aabb;
use crate::contact::SymmetryGroup;
use crate::error::{GeomError, Result};
use crate::math::{Real, Vector};
use crate::part::PartId;
use crate::shape::Shape;
use crate::transform::PartTransform;

/// Checks that every id of `group` is a part of `shape`, and returns the ids sorted, without
/// duplicates.
fn checked_group(shape: &Shape, group: &[PartId], what: &str) -> Result<Vec<PartId>> {
    let mut ids = group.to_vec();
    ids.sort_unstable();
    ids.dedup();
    for &id in &ids {
        if shape.part(id).is_none() {
            return Err(GeomError::MissingPart {
                shape: shape.name.clone(),
                what: what.to_string(),
                part: id,
            });
        }
    }
    Ok(ids)
}

/// Whether `id` is in the sorted slice `ids`.
fn in_group(ids: &[PartId], id: PartId) -> bool {
    ids.binary_search(&id).is_ok()
}

/// The point midway between the closest points of two boxes; for overlapping boxes, the
/// centre of their intersection.
fn box_closest_midpoint(a: &Aabb, b: &Aabb) -> Vector {
    let lo = a.min.max(b.min);
    let hi = a.max.min(b.max);
    (lo + hi) * 0.5
}

/// The distance from a point to a box (zero inside; infinite for an empty box).
fn point_box_distance(point: Vector, aabb: &Aabb) -> Real {
    if aabb.is_empty() {
        return Real::INFINITY;
    }
    let gap = (aabb.min - point).max(point - aabb.max).max(Vector::ZERO);
    gap.length()
}

/// A name not in `taken`: `name` itself, else `name_2`, `name_3`, ...
fn unique_name(name: &str, taken: &HashSet<String>) -> String {
    if !taken.contains(name) {
        return name.to_string();
    }
    (2u32..)
        .map(|k| format!("{name}_{k}"))
        .find(|candidate| !taken.contains(candidate))
        .unwrap_or_else(|| name.to_string())
}

/// Copies the parts `incoming` (sorted) of `donor` into `shape`, each transformed by its
/// entry in `transforms` (parallel to `incoming`), with fresh ids from
/// [`Shape::next_part_id`] up, unique names, `origin` kept (the donor's name when unset), the
/// group's internal contacts moved by `contact_transform`, and the group's symmetry groups.
/// Returns the `(donor id, new id)` pairs, in the order of `incoming`.
fn add_transformed_group(
    shape: &mut Shape,
    donor: &Shape,
    incoming: &[PartId],
    transforms: &[PartTransform],
    contact_transform: &PartTransform,
) -> Vec<(PartId, PartId)> {
    let mut taken: HashSet<String> = shape.parts.iter().map(|p| p.name.clone()).collect();
    let first = shape.next_part_id().0;
    let mut new_ids = Vec::with_capacity(incoming.len());
    shape.parts.reserve(incoming.len());
    for (k, (&donor_id, transform)) in incoming.iter().zip(transforms).enumerate() {
        let Some(source) = donor.part(donor_id) else {
            continue;
        };
        let mut part = source.clone();
        let new_id = PartId(first + k as u32);
        part.id = new_id;
        part.name = unique_name(&source.name, &taken);
        taken.insert(part.name.clone());
        if part.origin.is_none() {
            part.origin = Some(donor.name.clone());
        }
        part.transform(transform);
        shape.parts.push(part);
        new_ids.push((donor_id, new_id));
    }
    let map = |id: PartId| {
        new_ids
            .iter()
            .find(|(old, _)| *old == id)
            .map(|(_, new)| *new)
    };
    for contact in &donor.contacts {
        if let (Some(a), Some(b)) = (map(contact.parts[0]), map(contact.parts[1])) {
            shape.contacts.push(crate::contact::Contact::new(
                contact_transform.apply(contact.position),
                a,
                b,
            ));
        }
    }
    for group in &donor.symmetry {
        let mapped: Vec<PartId> = group.parts.iter().filter_map(|&id| map(id)).collect();
        if mapped.len() >= 2 {
            shape.symmetry.push(SymmetryGroup::new(mapped));
        }
    }
    new_ids
}

/// Appends the donor's categories that `shape` does not have yet.
fn merge_categories(shape: &mut Shape, donor: &Shape) {
    for category in &donor.categories {
        if !shape.categories.contains(category) {
            shape.categories.push(category.clone());
        }
    }
}

/// Whether a group box touches the ground: its min z is within `fraction` of the shape's
/// diagonal of z = 0.
fn touches_ground(group_box: &Aabb, diagonal: Real, fraction: Real) -> bool {
    !group_box.is_empty() && group_box.min.z.abs() <= fraction * diagonal
}

/// Checks that a parameter is finite and positive.
fn check_positive(operation: &'static str, name: &str, value: Real) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeomError::InvalidArgument {
            operation,
            message: format!("{name} must be finite and positive, got {value}"),
        })
    }
}

/// The shortest vector from a sample of the parts `group` (moved by `shift`) to the surface
/// of `mesh` (a part of `shape`), among samples within `reach` of the part's box.
fn gap_to_mesh(
    shape: &Shape,
    group: &[usize],
    other_box: &Aabb,
    mesh: &parry3d::shape::TriMesh,
    shift: Vector,
    reach: Real,
) -> Option<Vector> {
    use parry3d::query::PointQuery;
    let near = other_box.expanded(reach);
    let mut best: Option<(Real, Vector)> = None;
    for &i in group {
        for s in &shape.parts[i].samples {
            let p = s.position + shift;
            if near.contains(p) {
                let v = mesh.project_local_point(p, false).point - p;
                let d = v.length();
                if d <= reach && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, v));
                }
            }
        }
    }
    best.map(|(_, v)| v)
}

/// The smallest distance between a sample of the parts `group` (moved by `shift`) and a
/// sample of part `other`, among samples within `reach` of the other's box: an upper bound of
/// the distance between their surfaces. Infinite when no pair is that close.
fn sample_gap(shape: &Shape, group: &[usize], other: usize, shift: Vector, reach: Real) -> Real {
    let group_box = group
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.union(shape.parts[i].aabb()))
        .expanded(reach);
    let mine: Vec<Vector> = shape.parts[other]
        .samples
        .iter()
        .map(|s| s.position - shift)
        .filter(|p| group_box.contains(*p))
        .collect();
    if mine.is_empty() {
        return Real::INFINITY;
    }
    let near = shape.parts[other].aabb().expanded(reach);
    let mut best = Real::INFINITY;
    for &i in group {
        for s in &shape.parts[i].samples {
            if !near.contains(s.position + shift) {
                continue;
            }
            for q in &mine {
                best = best.min(s.position.distance_squared(*q));
            }
        }
    }
    best.sqrt()
}

/// The translation that brings the parts `group` (ids in `shape`) into touch with more of
/// the parts `neighbours` (ids; the parts a removed group touched), where they stop short.
/// Up to three times, the group is moved along its shortest gap (from its samples to the
/// neighbour's surface) to the nearest neighbour it does not touch, a gap of at most
/// `reach`, to within a quarter of `attach` of it; a move is kept only when the group then
/// touches more of the neighbours (within `attach`) and loses none. Zero when the group
/// already touches every neighbour, or no move helps. The paper's placement aligns boxes and
/// contact points; this closes what they leave open, along the contact's own direction.
///
/// Two parts surely touch when two of their samples lie within `attach` (the surfaces are
/// no farther apart than any two of their points); only a neighbour that does not pass that
/// test has its mesh built.
pub(crate) fn snap_group(
    shape: &Shape,
    group: &[PartId],
    neighbours: &[PartId],
    attach: Real,
    reach: Real,
) -> Vector {
    let mut others: Vec<usize> = neighbours
        .iter()
        .filter(|id| !group.contains(id))
        .filter_map(|id| shape.part_index(*id))
        .collect();
    others.sort_unstable();
    others.dedup();
    let group: Vec<usize> = group
        .iter()
        .filter_map(|id| shape.part_index(*id))
        .collect();
    // NaN limits fail the comparisons too.
    let limits_ok = attach > 0.0 && reach > attach;
    if others.is_empty() || group.is_empty() || !limits_ok {
        return Vector::ZERO;
    }
    let mut meshes: Vec<Option<Option<parry3d::shape::TriMesh>>> = vec![None; others.len()];
    // Whether the group moved by `shift` touches each neighbour: surely by two samples, else
    // by the neighbour's mesh when it has been built.
    let touching = |shift: Vector, meshes: &[Option<Option<parry3d::shape::TriMesh>>]| {
        others
            .iter()
            .zip(meshes)
            .map(|(&k, mesh)| {
                sample_gap(shape, &group, k, shift, attach) <= attach
                    || matches!(mesh, Some(Some(m)) if gap_to_mesh(shape, &group, &shape.parts[k].aabb(), m, shift, attach)
                        .is_some_and(|v| v.length() <= attach))
            })
            .collect::<Vec<bool>>()
    };
    let mut shift = Vector::ZERO;
    let mut touched = touching(shift, &meshes);
    for _ in 0..3 {
        if touched.iter().all(|t| *t) {
            break;
        }
        // The nearest neighbour not touched, by the sample bound.
        let nearest = (0..others.len())
            .filter(|&k| !touched[k])
            .map(|k| (sample_gap(shape, &group, others[k], shift, reach), k))
            .filter(|(d, _)| d.is_finite())
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((_, k)) = nearest else { break };
        let mesh = meshes[k].get_or_insert_with(|| shape.parts[others[k]].mesh.to_trimesh());
        let Some(mesh) = mesh.as_ref() else { break };
        let Some(v) = gap_to_mesh(
            shape,
            &group,
            &shape.parts[others[k]].aabb(),
            mesh,
            shift,
            reach,
        ) else {
            break;
        };
        let length = v.length();
        if length <= attach {
            // It touches already by its mesh: record it and look again.
            touched = touching(shift, &meshes);
            continue;
        }
        let step = v * ((length - 0.25 * attach) / length);
        let next = touching(shift + step, &meshes);
        let gains = next.iter().filter(|t| **t).count() > touched.iter().filter(|t| **t).count();
        let keeps = touched
            .iter()
            .zip(&next)
            .all(|(before, after)| !before || *after);
        if !(gains && keeps) {
            break;
        }
        shift += step;
        touched = next;
    }
    shift
}

/// Translates `shape` vertically so that it rests on z = 0; returns the translation.
fn rest_on_ground(shape: &mut Shape) -> Real {
    let aabb = shape.aabb();
    if aabb.is_empty() || aabb.min.z == 0.0 {
        return 0.0;
    }
    let shift = -aabb.min.z;
    shape.drop_to_ground();
    shift
}
