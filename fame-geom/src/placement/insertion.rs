//! Part-group insertion (paper, "Part group insertion"): place a group where the target has
//! no counterpart, at the location whose translation vectors to labelled parts best match
//! the group's context in its source shape.

use std::collections::BTreeMap;

use crate::aabb::Aabb;
use crate::contact::Contact;
use crate::error::{GeomError, Result};
use crate::label::Label;
use crate::math::{Real, Vector};
use crate::part::PartId;
use crate::shape::Shape;
use crate::transform::PartTransform;

use super::{
    add_transformed_group, box_closest_midpoint, checked_group, in_group, merge_categories,
    point_box_distance, rest_on_ground, touches_ground,
};

const OPERATION: &str = "insert";

/// Parameters of [`insert`] and [`insertion_site`].
#[derive(Clone, Debug, PartialEq)]
pub struct InsertParams {
    /// At most this many combinations of anchor candidates (one per label) are scored; the
    /// enumeration is in a fixed order, so the cap keeps the result deterministic. With at
    /// most 8 labelled parts per label and 4 labels there are at most 9^4 = 6561
    /// combinations; 4096 covers every realistic case.
    pub max_combinations: usize,
    /// A group touches the ground when its min z is within this fraction of its shape's
    /// diagonal of z = 0; such a group is kept on the ground (min z = 0) in the target.
    pub ground_fraction: Real,
    /// A target part "occupies" the site when its box overlaps the placed group box by more
    /// than this fraction of the group box's volume.
    pub occupied_fraction: Real,
    /// After placement, a group that stops short of the parts it was placed against (the
    /// site's anchors) is moved to meet them, when the gap is at most this fraction of the
    /// target's diagonal (at most three moves, each kept only when it brings the group
    /// closer); `0.0` keeps the paper's placement alone.
    pub snap_fraction: Real,
    /// Parts within this fraction of the target's diagonal of each other touch; snapping
    /// leaves a quarter of it.
    pub attach_fraction: Real,
    /// The offspring's name; `"{target}+{donor}"` when `None`.
    pub name: Option<String>,
}

impl Default for InsertParams {
    fn default() -> Self {
        InsertParams {
            max_combinations: 4096,
            ground_fraction: 0.01,
            occupied_fraction: 0.5,
            snap_fraction: 0.2,
            attach_fraction: 0.02,
            name: None,
        }
    }
}

/// Where an inserted group goes.
#[derive(Clone, Debug, PartialEq)]
pub struct InsertionSite {
    /// The position of the group's box centre in the target.
    pub location: Vector,
    /// The transform applied to the group (a translation: the paper places, it does not
    /// deform, an inserted group).
    pub transform: PartTransform,
    /// The RMS mismatch between the recorded translation vectors and those at the location
    /// (zero for the fallback).
    pub residual: Real,
    /// The target parts chosen for each label of the group's labelled neighbours.
    pub anchors: Vec<(Label, Vec<PartId>)>,
    /// Target parts whose boxes overlap the placed group box by more than
    /// [`InsertParams::occupied_fraction`] of its volume: when not empty, the site is taken
    /// and the caller may exchange those parts for the group instead (paper).
    pub occupied: Vec<PartId>,
    /// Whether no label of the group's neighbours exists in the target (or the group has no
    /// labelled neighbour), so that the group was placed by its normalised position in the
    /// source shape's box instead.
    pub fallback: bool,
    /// Whether the group touched the ground in its source and was kept on it.
    pub grounded: bool,
}

/// The result of [`insert`].
#[derive(Clone, Debug, PartialEq)]
pub struct Insertion {
    /// The offspring.
    pub shape: Shape,
    /// Where the group went.
    pub site: InsertionSite,
    /// `(donor id, id in the offspring)` of every inserted part.
    pub new_ids: Vec<(PartId, PartId)>,
    /// Whether the fallback placement was used (see [`InsertionSite::fallback`]).
    pub fallback: bool,
    /// The vertical translation applied to the whole offspring after insertion so that it
    /// rests on z = 0 (the canonical frame); the site's transform does not include it.
    pub ground_shift: Real,
}

/// The outcome of [`search`].
struct Found {
    location: Vector,
    residual: Real,
    anchors: Vec<(Label, Vec<PartId>)>,
}

/// One candidate anchor for a label: one target part or all of the label's parts.
struct Candidate {
    parts: Vec<PartId>,
    center: Vector,
}

/// The location search of the paper. For each label `l` the group's neighbours carry, `d_l`
/// is the mean translation from the group's box centre to those neighbours' box centres. A
/// combination picks an anchor `c_l` per label present in the target; the best location for
/// it is `p = mean_l(c_l − d_l)` (least squares), and its residual is
/// `sqrt(mean_l |c_l − p − d_l|²)`: with `p` free, the averages themselves always agree, so the
/// per-label spread is what tells combinations apart.
///
/// Anchor candidates per label are each target part with the label and, when there are
/// several, all of them together (centre = mean of centres): wheels under four legs are
/// placed under the four legs, not under one. Combinations are ranked by the mismatch of
/// part counts (candidate vs source neighbours, summed over labels: the structure most like
/// the source context), then by the residual, then by enumeration order.
fn search(
    target: &Shape,
    neighbours: &BTreeMap<Label, (Vector, usize)>,
    max_combinations: usize,
) -> Option<Found> {
    let mut labels: Vec<(&Label, Vector, usize, Vec<Candidate>)> = Vec::new();
    for (label, &(offset, count)) in neighbours {
        let parts: Vec<(PartId, Vector)> = target
            .parts
            .iter()
            .filter(|p| p.has_label(label))
            .filter_map(|p| {
                let b = p.aabb();
                (!b.is_empty()).then(|| (p.id, b.center()))
            })
            .collect();
        if parts.is_empty() {
            continue;
        }
        let mut candidates: Vec<Candidate> = parts
            .iter()
            .map(|&(id, center)| Candidate {
                parts: vec![id],
                center,
            })
            .collect();
        if parts.len() > 1 {
            let mean = parts.iter().map(|(_, c)| *c).sum::<Vector>() / parts.len() as Real;
            candidates.push(Candidate {
                parts: parts.iter().map(|(id, _)| *id).collect(),
                center: mean,
            });
        }
        labels.push((label, offset, count, candidates));
    }
    if labels.is_empty() {
        return None;
    }
    let total: usize = labels
        .iter()
        .map(|l| l.3.len())
        .fold(1usize, |a, n| a.saturating_mul(n));
    let n_combinations = total.min(max_combinations.max(1));
    let n_labels = labels.len() as Real;
    let mut choice = vec![0usize; labels.len()];
    let mut best: Option<(usize, Real, Vec<usize>, Vector)> = None;
    for _ in 0..n_combinations {
        let mut location = Vector::ZERO;
        let mut mismatch = 0usize;
        for (k, (_, offset, count, candidates)) in labels.iter().enumerate() {
            let candidate = &candidates[choice[k]];
            location += candidate.center - *offset;
            mismatch += candidate.parts.len().abs_diff(*count);
        }
        location /= n_labels;
        let squared: Real = labels
            .iter()
            .enumerate()
            .map(|(k, (_, offset, _, candidates))| {
                (candidates[choice[k]].center - location - *offset).length_squared()
            })
            .sum();
        let residual = (squared / n_labels).sqrt();
        let better = match &best {
            None => true,
            Some((m, r, _, _)) => mismatch < *m || (mismatch == *m && residual < *r),
        };
        if better {
            best = Some((mismatch, residual, choice.clone(), location));
        }
        // Next combination (mixed radix, last label fastest).
        for k in (0..choice.len()).rev() {
            choice[k] += 1;
            if choice[k] < labels[k].3.len() {
                break;
            }
            choice[k] = 0;
        }
    }
    let (_, residual, choice, location) = best?;
    let anchors = labels
        .iter()
        .zip(&choice)
        .map(|((label, _, _, candidates), &c)| ((*label).clone(), candidates[c].parts.clone()))
        .collect();
    Some(Found {
        location,
        residual,
        anchors,
    })
}

/// The volume of a box (zero when empty).
fn volume(aabb: &Aabb) -> Real {
    let e = aabb.extent();
    e.x * e.y * e.z
}

/// The volume of the intersection of two boxes.
fn overlap_volume(a: &Aabb, b: &Aabb) -> Real {
    let e = (a.max.min(b.max) - a.min.max(b.min)).max(Vector::ZERO);
    if a.is_empty() || b.is_empty() {
        0.0
    } else {
        e.x * e.y * e.z
    }
}

/// Checks the arguments of an insertion; returns the sorted group.
fn checked(donor: &Shape, incoming: &[PartId], params: &InsertParams) -> Result<Vec<PartId>> {
    if incoming.is_empty() {
        return Err(GeomError::InvalidArgument {
            operation: OPERATION,
            message: "the incoming group is empty".into(),
        });
    }
    for (name, value) in [
        ("ground_fraction", params.ground_fraction),
        ("occupied_fraction", params.occupied_fraction),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(GeomError::InvalidArgument {
                operation: OPERATION,
                message: format!("{name} must be finite and non-negative, got {value}"),
            });
        }
    }
    checked_group(donor, incoming, "incoming group")
}

fn site(
    target: &Shape,
    donor: &Shape,
    incoming: &[PartId],
    params: &InsertParams,
) -> Result<InsertionSite> {
    let group_box = donor.aabb_of(incoming);
    if group_box.is_empty() {
        return Err(GeomError::InvalidArgument {
            operation: OPERATION,
            message: "the incoming group has no geometry".into(),
        });
    }
    let group_center = group_box.center();

    // Labelled neighbours of the group in the donor, by label: (sum of offsets, count).
    let mut seen: Vec<PartId> = Vec::new();
    let mut neighbours: BTreeMap<Label, (Vector, usize)> = BTreeMap::new();
    for contact in &donor.contacts {
        let outside = match (
            in_group(incoming, contact.parts[0]),
            in_group(incoming, contact.parts[1]),
        ) {
            (true, false) => contact.parts[1],
            (false, true) => contact.parts[0],
            _ => continue,
        };
        if seen.contains(&outside) {
            continue;
        }
        seen.push(outside);
        let Some(part) = donor.part(outside) else {
            continue;
        };
        let Some(label) = &part.label else { continue };
        let b = part.aabb();
        if b.is_empty() {
            continue;
        }
        let entry = neighbours.entry(label.clone()).or_insert((Vector::ZERO, 0));
        entry.0 += b.center() - group_center;
        entry.1 += 1;
    }
    for entry in neighbours.values_mut() {
        entry.0 /= entry.1 as Real;
    }

    let (mut location, residual, anchors, fallback) =
        match search(target, &neighbours, params.max_combinations) {
            Some(found) => (found.location, found.residual, found.anchors, false),
            None => {
                // Fallback: the group's normalised position in the donor's box, mapped into
                // the target's box (the authors' code maps contacts into an anchor's box in
                // the same way, NOTES §3.3 item 2).
                let from = donor.aabb();
                let to = target.aabb();
                let location = if to.is_empty() {
                    group_center
                } else {
                    let extent = from.extent();
                    let mut u = Vector::splat(0.5);
                    for axis in 0..3 {
                        if extent[axis] > Real::EPSILON {
                            u[axis] = (group_center[axis] - from.min[axis]) / extent[axis];
                        }
                    }
                    to.min + u * to.extent()
                };
                (location, 0.0, Vec::new(), true)
            }
        };
    let grounded = touches_ground(&group_box, donor.diagonal(), params.ground_fraction);
    if grounded {
        location.z = group_center.z - group_box.min.z;
    }
    let transform = PartTransform::from_translation(location - group_center);
    let placed = transform.apply_aabb(&group_box);
    let group_volume = volume(&placed);
    let occupied = if group_volume > 0.0 {
        target
            .parts
            .iter()
            .filter(|p| {
                overlap_volume(&p.aabb(), &placed) > params.occupied_fraction * group_volume
            })
            .map(|p| p.id)
            .collect()
    } else {
        Vec::new()
    };
    Ok(InsertionSite {
        location,
        transform,
        residual,
        anchors,
        occupied,
        fallback,
        grounded,
    })
}

/// Where group `incoming` of `donor` would be inserted into `target` (paper, "Part group
/// insertion"), and which target parts occupy that place.
///
/// The group is translated (never scaled) so that its box centre is at the location found
/// by matching translation vectors to labelled parts (see [`InsertionSite`]); a group that
/// touched the ground in its source stays on it.
///
/// Errors: [`GeomError::InvalidArgument`] for an empty group, a group without geometry or a
/// bad parameter; [`GeomError::MissingPart`] for an id that is not in `donor`.
pub fn insertion_site(
    target: &Shape,
    donor: &Shape,
    incoming: &[PartId],
    params: &InsertParams,
) -> Result<InsertionSite> {
    let incoming = checked(donor, incoming, params)?;
    site(target, donor, &incoming, params)
}

/// The offspring of inserting group `incoming` of `donor` into `target` at
/// [`insertion_site`].
///
/// The parts get fresh ids and unique names, keep their origin (the donor's name when
/// unset), and bring their internal contacts and symmetry groups. Each contact of the group
/// with a labelled neighbour is recreated, translated, with the nearest anchor part of that
/// label (ties by id); an anchor left without contact, or the whole group when none was
/// made (fallback), is joined to the nearest part at the midpoint of the closest points of
/// their boxes. The site is not checked for occupation: callers that want the paper's
/// "exchange instead" rule look at [`InsertionSite::occupied`] first.
///
/// Errors: as [`insertion_site`], and [`GeomError::InvalidShape`] if the offspring does not
/// validate.
pub fn insert(
    target: &Shape,
    donor: &Shape,
    incoming: &[PartId],
    params: &InsertParams,
) -> Result<Insertion> {
    let incoming = checked(donor, incoming, params)?;
    let mut site = site(target, donor, &incoming, params)?;
    if params.snap_fraction > 0.0 {
        let mut provisional = target.clone();
        let transforms = vec![site.transform; incoming.len()];
        let new_ids = add_transformed_group(
            &mut provisional,
            donor,
            &incoming,
            &transforms,
            &site.transform,
        );
        let group: Vec<PartId> = new_ids.iter().map(|&(_, id)| id).collect();
        let anchors: Vec<PartId> = site
            .anchors
            .iter()
            .flat_map(|(_, ids)| ids.iter().copied())
            .collect();
        let diagonal = target.diagonal();
        let shift = super::snap_group(
            &provisional,
            &group,
            &anchors,
            params.attach_fraction * diagonal,
            params.snap_fraction * diagonal,
        );
        if shift != Vector::ZERO {
            site.transform = PartTransform::from_translation(shift).after(&site.transform);
            site.location += shift;
        }
    }
    let mut shape = target.clone();
    shape.name = params
        .name
        .clone()
        .unwrap_or_else(|| format!("{}+{}", target.name, donor.name));
    let transforms = vec![site.transform; incoming.len()];
    let new_ids = add_transformed_group(&mut shape, donor, &incoming, &transforms, &site.transform);
    let new_id = |id: PartId| {
        new_ids
            .iter()
            .find(|(old, _)| *old == id)
            .map(|(_, new)| *new)
    };
    let target_boxes: Vec<(PartId, Aabb)> = target.parts.iter().map(|p| (p.id, p.aabb())).collect();
    let target_box = |id: PartId| target_boxes.iter().find(|(p, _)| *p == id).map(|(_, b)| *b);
    let new_boxes: Vec<(PartId, Aabb)> = new_ids
        .iter()
        .filter_map(|&(_, id)| shape.part(id).map(|p| (id, p.aabb())))
        .collect();
    let first_new = shape.contacts.len();

    let add = |shape: &mut Shape, contact: Contact| {
        if !shape.contacts.contains(&contact) {
            shape.contacts.push(contact);
        }
    };
    for contact in &donor.contacts {
        let (inside, outside) = match (
            in_group(&incoming, contact.parts[0]),
            in_group(&incoming, contact.parts[1]),
        ) {
            (true, false) => (contact.parts[0], contact.parts[1]),
            (false, true) => (contact.parts[1], contact.parts[0]),
            _ => continue,
        };
        let Some(label) = donor.part(outside).and_then(|p| p.label.as_ref()) else {
            continue;
        };
        let Some((_, anchor_parts)) = site.anchors.iter().find(|(l, _)| l == label) else {
            continue;
        };
        let (Some(inside_new), position) = (new_id(inside), site.transform.apply(contact.position))
        else {
            continue;
        };
        let nearest = anchor_parts
            .iter()
            .filter_map(|&id| target_box(id).map(|b| (point_box_distance(position, &b), id)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some((_, anchor)) = nearest {
            add(&mut shape, Contact::new(position, inside_new, anchor));
        }
    }
    // The nearest new part to a target box, by box distance, ties by id.
    let nearest_new = |b: &Aabb| {
        new_boxes
            .iter()
            .map(|(id, nb)| (nb.distance(b), *id, *nb))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
    };
    for (_, anchor_parts) in &site.anchors {
        for &anchor in anchor_parts {
            let touched = shape.contacts[first_new..]
                .iter()
                .any(|c| c.involves(anchor));
            let Some(anchor_box) = target_box(anchor) else {
                continue;
            };
            if let (false, Some((_, id, nb))) = (touched, nearest_new(&anchor_box)) {
                add(
                    &mut shape,
                    Contact::new(box_closest_midpoint(&anchor_box, &nb), id, anchor),
                );
            }
        }
    }
    let connected = shape.contacts[first_new..]
        .iter()
        .any(|c| new_id_in(&new_ids, c.parts[0]) != new_id_in(&new_ids, c.parts[1]));
    if !connected {
        let nearest = target_boxes
            .iter()
            .filter(|(_, b)| !b.is_empty())
            .filter_map(|(tid, tb)| nearest_new(tb).map(|(d, nid, nb)| (d, *tid, nid, *tb, nb)))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        if let Some((_, tid, nid, tb, nb)) = nearest {
            add(
                &mut shape,
                Contact::new(box_closest_midpoint(&tb, &nb), nid, tid),
            );
        }
    }
    merge_categories(&mut shape, donor);
    let ground_shift = rest_on_ground(&mut shape);
    shape.validate()?;
    let fallback = site.fallback;
    Ok(Insertion {
        shape,
        site,
        new_ids,
        fallback,
        ground_shift,
    })
}

/// Whether `id` is one of the new ids.
fn new_id_in(new_ids: &[(PartId, PartId)], id: PartId) -> bool {
    new_ids.iter().any(|(_, new)| *new == id)
}
