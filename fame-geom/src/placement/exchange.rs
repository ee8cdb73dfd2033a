//! Part-group exchange (paper, "Part group exchange"): initial box alignment, refined
//! contact alignment, revert to the initial alignment, proportion restore of labelled parts.

use crate::aabb::Aabb;
use crate::contact::Contact;
use crate::error::{GeomError, Result};
use crate::math::{Real, Vector};
use crate::part::PartId;
use crate::shape::Shape;
use crate::transform::PartTransform;

use super::{
    add_transformed_group, check_positive, checked_group, in_group, merge_categories,
    point_box_distance, rest_on_ground, touches_ground,
};

const OPERATION: &str = "exchange";

/// Parameters of [`exchange`] and [`place_exchange`]. Fractions are of the bounding-box
/// diagonal of the shape named in each field's doc.
#[derive(Clone, Debug, PartialEq)]
pub struct ExchangeParams {
    /// The refined alignment is reverted to the initial one when a matched contact ends
    /// farther than this fraction of the target shape's diagonal from its match (paper: 5 %).
    pub revert_fraction: Real,
    /// A labelled part whose y or z scale relative to its x scale changed by more than this
    /// factor (either way) has that axis restored (paper: 3).
    pub proportion_limit: Real,
    /// Boundary contact points closer than this fraction of their shape's diagonal to an
    /// earlier one are dropped before matching. The authors' code drops points within an
    /// absolute 0.02 of an earlier one (NOTES §3.1 item 2); 0.01 of the diagonal is about the
    /// same in their unit frame.
    pub duplicate_fraction: Real,
    /// A per-axis refined scale (relative to the initial alignment) above this factor or
    /// below its inverse is considered absurd and replaced by 1 (the code clamps at 10 and
    /// 0.1, NOTES §3.1 item 6).
    pub max_relative_scale: Real,
    /// Contact offsets from their centroid shorter than this fraction of the target diagonal
    /// do not take part in the per-axis scale estimate (their ratio is noise).
    pub negligible_offset_fraction: Real,
    /// A group touches the ground when its min z is within this fraction of its shape's
    /// diagonal of z = 0.
    pub ground_fraction: Real,
    /// When both groups touch the ground, add the pair (bottom centre of the incoming box) ↔
    /// (ground point under the removed box centre) to the refined alignment, as the authors'
    /// code does (NOTES §3.1 item 5). Unlike the code, the pair also takes part in the scale
    /// estimate: with contacts on top only (legs under a table top) it is the only constraint
    /// on the height, and without it legs float or sink.
    pub ground_pair: bool,
    /// After the paper's alignment, an incoming group that stops short of a part the
    /// removed group touched is moved (translated) to meet it, when the gap is at most this
    /// fraction of the target's diagonal (at most three moves, each kept only when it
    /// brings the group closer); `0.0` keeps the paper's placement alone.
    pub snap_fraction: Real,
    /// Parts within this fraction of the target's diagonal of each other touch (the
    /// detached-part filter's tolerance); snapping leaves a quarter of it.
    pub attach_fraction: Real,
    /// The offspring's name; `"{target}+{donor}"` when `None`.
    pub name: Option<String>,
}

impl Default for ExchangeParams {
    fn default() -> Self {
        ExchangeParams {
            revert_fraction: 0.05,
            proportion_limit: 3.0,
            duplicate_fraction: 0.01,
            max_relative_scale: 10.0,
            negligible_offset_fraction: 0.01,
            ground_fraction: 0.01,
            ground_pair: true,
            snap_fraction: 0.2,
            attach_fraction: 0.02,
            name: None,
        }
    }
}

/// Which alignment an exchange used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum PlacementMode {
    /// The refined (contact) alignment.
    Refined,
    /// The initial (box) alignment: the refined one was reverted, or there was no contact
    /// pair to refine on.
    Initial,
}

/// One matched pair of contact points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactMatch {
    /// The incoming contact point, in the donor's frame.
    pub incoming: Vector,
    /// The incoming point after the final group transform.
    pub placed: Vector,
    /// The target contact point it is matched to.
    pub target: Vector,
    /// `|placed − target|`.
    pub residual: Real,
    /// Whether this is the ground pair rather than a pair of contacts.
    pub ground: bool,
}

/// The placement of an incoming group.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The group transform (initial alignment, then the refined one unless reverted).
    pub transform: PartTransform,
    /// The final transform of each incoming part (donor ids, ascending), including the
    /// proportion restore.
    pub part_transforms: Vec<(PartId, PartTransform)>,
    /// Which alignment was used.
    pub mode: PlacementMode,
    /// The matched pairs, with residuals under [`Placement::transform`].
    pub matches: Vec<ContactMatch>,
    /// The largest residual of the refined alignment (zero when there was none), which
    /// decided the revert.
    pub refined_max_residual: Real,
    /// The incoming parts (donor ids) whose proportions were restored.
    pub restored: Vec<PartId>,
}

impl Placement {
    /// The final transform of incoming part `id` (donor id).
    pub fn part_transform(&self, id: PartId) -> Option<&PartTransform> {
        self.part_transforms
            .iter()
            .find(|(p, _)| *p == id)
            .map(|(_, t)| t)
    }
}

/// The result of [`exchange`].
#[derive(Clone, Debug, PartialEq)]
pub struct Exchange {
    /// The offspring.
    pub shape: Shape,
    /// How the incoming group was placed.
    pub placement: Placement,
    /// `(donor id, id in the offspring)` of every incoming part.
    pub new_ids: Vec<(PartId, PartId)>,
    /// The vertical translation applied to the whole offspring after placement so that it
    /// rests on z = 0 (the canonical frame), for example when longer incoming legs reach
    /// below the ground. The placement's transforms do not include it.
    pub ground_shift: Real,
}

/// Everything [`exchange`] needs beyond the public placement.
struct Computed {
    placement: Placement,
    /// Indices in `target.contacts` of the boundary contacts of the removed group.
    boundary: Vec<usize>,
    /// For each boundary contact, the placed incoming point it was matched to in refined
    /// mode.
    reattach_at: Vec<Option<Vector>>,
}

/// Boundary contact points of `group` (sorted) in `shape`, near-duplicates merged: returns
/// the contact indices, the distinct points and, per contact, the index of its point.
fn boundary_points(
    shape: &Shape,
    group: &[PartId],
    merge_distance: Real,
) -> (Vec<usize>, Vec<Vector>, Vec<usize>) {
    let mut contacts = Vec::new();
    let mut points: Vec<Vector> = Vec::new();
    let mut representative = Vec::new();
    let merge_sq = merge_distance * merge_distance;
    for (i, contact) in shape.contacts.iter().enumerate() {
        if in_group(group, contact.parts[0]) == in_group(group, contact.parts[1]) {
            continue;
        }
        contacts.push(i);
        let found = points
            .iter()
            .position(|p| p.distance_squared(contact.position) < merge_sq);
        representative.push(found.unwrap_or_else(|| {
            points.push(contact.position);
            points.len() - 1
        }));
    }
    (contacts, points, representative)
}

/// Greedy closest-pair matching without replacement: `min(|sources|, |targets|)` pairs
/// `(source, target)`, taken in increasing distance, ties by source then target index.
fn greedy_match(sources: &[Vector], targets: &[Vector]) -> Vec<(usize, usize)> {
    let mut candidates: Vec<(Real, usize, usize)> =
        Vec::with_capacity(sources.len() * targets.len());
    for (i, s) in sources.iter().enumerate() {
        for (j, t) in targets.iter().enumerate() {
            candidates.push((s.distance_squared(*t), i, j));
        }
    }
    candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let n = sources.len().min(targets.len());
    let mut used_source = vec![false; sources.len()];
    let mut used_target = vec![false; targets.len()];
    let mut pairs = Vec::with_capacity(n);
    for (_, i, j) in candidates {
        if pairs.len() == n {
            break;
        }
        if !used_source[i] && !used_target[j] {
            used_source[i] = true;
            used_target[j] = true;
            pairs.push((i, j));
        }
    }
    pairs
}

/// The paper's initial alignment: `g_A`'s box centre onto `g_B`'s, uniformly scaled so that
/// its longest axis matches `g_B`'s extent on that axis. Empty boxes give the identity;
/// a zero extent on either side gives scale 1.
fn initial_alignment(incoming_box: &Aabb, removed_box: &Aabb) -> PartTransform {
    if incoming_box.is_empty() || removed_box.is_empty() {
        return PartTransform::IDENTITY;
    }
    let axis = incoming_box.longest_axis();
    let from = incoming_box.extent()[axis];
    let to = removed_box.extent()[axis];
    let ratio = to / from;
    let scale = if from > Real::EPSILON && to > Real::EPSILON && ratio.is_finite() {
        ratio
    } else {
        1.0
    };
    let scale = Vector::splat(scale);
    PartTransform {
        scale,
        translation: removed_box.center() - scale * incoming_box.center(),
    }
}

/// The paper's refined alignment of the (initially aligned) `sources` onto `targets`: the
/// centroids are matched, then each axis is scaled about them by the mean of the per-pair
/// ratios `(t_i − t̄)_a / (s_i − s̄)_a` over pairs whose source offset is not negligible.
/// An axis with no usable offset, or whose scale is non-positive, non-finite or outside
/// `[1/max_scale, max_scale]`, keeps scale 1 (the code clamps such values, NOTES §3.1
/// item 6; keeping 1 is the conservative choice). One pair gives a translation only.
fn refined_alignment(
    sources: &[Vector],
    targets: &[Vector],
    negligible: Real,
    max_scale: Real,
) -> PartTransform {
    let n = sources.len();
    if n == 0 {
        return PartTransform::IDENTITY;
    }
    let mean = |points: &[Vector]| {
        (points.iter().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / n as f64).as_vec3()
    };
    let source_centroid = mean(sources);
    let target_centroid = mean(targets);
    let mut scale = Vector::ONE;
    if n >= 2 {
        for axis in 0..3 {
            let mut sum = 0.0f64;
            let mut count = 0usize;
            for (s, t) in sources.iter().zip(targets) {
                let source_offset = s[axis] - source_centroid[axis];
                if source_offset.abs() > negligible {
                    sum += f64::from((t[axis] - target_centroid[axis]) / source_offset);
                    count += 1;
                }
            }
            if count > 0 {
                let value = (sum / count as f64) as Real;
                if value.is_finite() && value <= max_scale && value >= 1.0 / max_scale {
                    scale[axis] = value;
                }
            }
        }
    }
    PartTransform {
        scale,
        translation: target_centroid - scale * source_centroid,
    }
}

fn compute(
    target: &Shape,
    removed: &[PartId],
    donor: &Shape,
    incoming: &[PartId],
    params: &ExchangeParams,
) -> Result<Computed> {
    check_positive(OPERATION, "revert_fraction", params.revert_fraction)?;
    check_positive(OPERATION, "proportion_limit", params.proportion_limit)?;
    check_positive(OPERATION, "max_relative_scale", params.max_relative_scale)?;
    for (name, value) in [
        ("duplicate_fraction", params.duplicate_fraction),
        (
            "negligible_offset_fraction",
            params.negligible_offset_fraction,
        ),
        ("ground_fraction", params.ground_fraction),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(GeomError::InvalidArgument {
                operation: OPERATION,
                message: format!("{name} must be finite and non-negative, got {value}"),
            });
        }
    }
    let target_diagonal = target.diagonal();
    let donor_diagonal = donor.diagonal();
    let removed_box = target.aabb_of(removed);
    let incoming_box = donor.aabb_of(incoming);
    let initial = initial_alignment(&incoming_box, &removed_box);

    let (boundary, target_points, target_rep) =
        boundary_points(target, removed, params.duplicate_fraction * target_diagonal);
    let (_, incoming_points, _) =
        boundary_points(donor, incoming, params.duplicate_fraction * donor_diagonal);
    let aligned: Vec<Vector> = incoming_points.iter().map(|p| initial.apply(*p)).collect();
    let pairs = greedy_match(&aligned, &target_points);

    // Pair lists: donor-frame source, initially aligned source, target, target point index.
    let mut originals: Vec<Vector> = pairs.iter().map(|&(i, _)| incoming_points[i]).collect();
    let mut sources: Vec<Vector> = pairs.iter().map(|&(i, _)| aligned[i]).collect();
    let mut targets: Vec<Vector> = pairs.iter().map(|&(_, j)| target_points[j]).collect();
    let mut target_index: Vec<Option<usize>> = pairs.iter().map(|&(_, j)| Some(j)).collect();
    if params.ground_pair
        && touches_ground(&removed_box, target_diagonal, params.ground_fraction)
        && touches_ground(&incoming_box, donor_diagonal, params.ground_fraction)
    {
        let c = incoming_box.center();
        let bottom = Vector::new(c.x, c.y, incoming_box.min.z);
        let ground = removed_box.center();
        originals.push(bottom);
        sources.push(initial.apply(bottom));
        targets.push(Vector::new(ground.x, ground.y, 0.0));
        target_index.push(None);
    }

    let threshold = params.revert_fraction * target_diagonal;
    let (transform, mode, refined_max_residual) = if sources.is_empty() {
        (initial, PlacementMode::Initial, 0.0)
    } else {
        let refined = refined_alignment(
            &sources,
            &targets,
            params.negligible_offset_fraction * target_diagonal,
            params.max_relative_scale,
        );
        let max_residual = sources
            .iter()
            .zip(&targets)
            .map(|(s, t)| refined.apply(*s).distance(*t))
            .fold(0.0, Real::max);
        let combined = refined.after(&initial);
        if max_residual <= threshold && combined.is_valid() {
            (combined, PlacementMode::Refined, max_residual)
        } else {
            (initial, PlacementMode::Initial, max_residual)
        }
    };

    let matches: Vec<ContactMatch> = originals
        .iter()
        .zip(&targets)
        .zip(&target_index)
        .map(|((incoming, target), index)| {
            let placed = transform.apply(*incoming);
            ContactMatch {
                incoming: *incoming,
                placed,
                target: *target,
                residual: placed.distance(*target),
                ground: index.is_none(),
            }
        })
        .collect();

    // Proportion restore (paper: factor 3 on the y or z scale relative to x). Axis-aligned
    // scaling maps extents e to s ∘ e, so the change of the ratio e_a / e_x is s_a / s_x; using
    // the scales keeps flat parts (e_x = 0) well defined. The restored axis is rescaled so
    // that its ratio is the original one, about the part's anchor: the centroid of its placed
    // contacts with parts outside the group (where it attaches to the rest of the offspring),
    // or its placed box centre when it has none. Rescaling about the box centre would detach
    // a restored leg from the seat it was placed under; the paper does not say about which
    // point to restore.
    let mut part_transforms = Vec::with_capacity(incoming.len());
    let mut restored = Vec::new();
    for &id in incoming {
        let Some(part) = donor.part(id) else { continue };
        let mut part_transform = transform;
        if part.label.is_some() {
            let s = transform.scale;
            let mut fix = Vector::ONE;
            for axis in [1, 2] {
                let relative = s[axis] / s.x;
                if relative > params.proportion_limit || relative * params.proportion_limit < 1.0 {
                    fix[axis] = s.x / s[axis];
                }
            }
            if fix != Vector::ONE {
                let anchors: Vec<Vector> = donor
                    .contacts
                    .iter()
                    .filter(|c| c.involves(id))
                    .filter(|c| c.other(id).is_some_and(|other| !in_group(incoming, other)))
                    .map(|c| transform.apply(c.position))
                    .collect();
                let placed_box = transform.apply_aabb(&part.aabb());
                let center = if !anchors.is_empty() {
                    anchors.iter().copied().sum::<Vector>() / anchors.len() as Real
                } else if placed_box.is_empty() {
                    Vector::ZERO
                } else {
                    placed_box.center()
                };
                part_transform = PartTransform::from_scale_about(fix, center).after(&transform);
                restored.push(id);
            }
        }
        part_transforms.push((id, part_transform));
    }

    let mut reattach_at = vec![None; boundary.len()];
    if mode == PlacementMode::Refined {
        for (k, &rep) in target_rep.iter().enumerate() {
            reattach_at[k] = target_index
                .iter()
                .position(|index| *index == Some(rep))
                .map(|m| matches[m].placed);
        }
    }

    Ok(Computed {
        placement: Placement {
            transform,
            part_transforms,
            mode,
            matches,
            refined_max_residual,
            restored,
        },
        boundary,
        reattach_at,
    })
}

impl Computed {
    /// Moves the placement by `shift` (the snap): the group transform, every part's, the
    /// placed contact points and the points contacts re-attach at.
    fn shift(&mut self, shift: Vector) {
        let by = PartTransform::from_translation(shift);
        let p = &mut self.placement;
        p.transform = by.after(&p.transform);
        for (_, t) in &mut p.part_transforms {
            *t = by.after(t);
        }
        for m in &mut p.matches {
            m.placed += shift;
            m.residual = m.placed.distance(m.target);
        }
        for point in self.reattach_at.iter_mut().flatten() {
            *point += shift;
        }
    }
}

/// The offspring of an exchange placed as `computed` says, before it is put back on the
/// ground: the target without `removed`, the incoming parts placed, the contacts of the
/// removed group re-attached to the nearest incoming part, the categories merged.
fn assemble(
    target: &Shape,
    removed: &[PartId],
    donor: &Shape,
    incoming: &[PartId],
    computed: &Computed,
    params: &ExchangeParams,
) -> (Shape, Vec<(PartId, PartId)>) {
    let placement = &computed.placement;
    let mut shape = target.clone();
    shape.name = params
        .name
        .clone()
        .unwrap_or_else(|| format!("{}+{}", target.name, donor.name));
    shape.remove_parts(removed);
    let transforms: Vec<PartTransform> =
        placement.part_transforms.iter().map(|(_, t)| *t).collect();
    let new_ids = add_transformed_group(
        &mut shape,
        donor,
        incoming,
        &transforms,
        &placement.transform,
    );

    let new_boxes: Vec<(PartId, Aabb)> = new_ids
        .iter()
        .filter_map(|&(_, id)| shape.part(id).map(|p| (id, p.aabb())))
        .collect();
    for (k, &contact_index) in computed.boundary.iter().enumerate() {
        let old = target.contacts[contact_index];
        let outside = if in_group(removed, old.parts[0]) {
            old.parts[1]
        } else {
            old.parts[0]
        };
        let position = computed.reattach_at[k].unwrap_or(old.position);
        let nearest = new_boxes
            .iter()
            .map(|(id, b)| (point_box_distance(position, b), *id))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some((_, new_id)) = nearest {
            let contact = Contact::new(position, outside, new_id);
            if !shape.contacts.contains(&contact) {
                shape.contacts.push(contact);
            }
        }
    }
    merge_categories(&mut shape, donor);
    (shape, new_ids)
}

/// Checks the groups of an exchange, returning them sorted and deduplicated.
fn checked_groups(
    target: &Shape,
    removed: &[PartId],
    donor: &Shape,
    incoming: &[PartId],
) -> Result<(Vec<PartId>, Vec<PartId>)> {
    if incoming.is_empty() {
        return Err(GeomError::InvalidArgument {
            operation: OPERATION,
            message: "the incoming group is empty".into(),
        });
    }
    if removed.is_empty() {
        return Err(GeomError::InvalidArgument {
            operation: OPERATION,
            message: "the removed group is empty: that is an insertion, use `insert`".into(),
        });
    }
    let removed = checked_group(target, removed, "removed group")?;
    let incoming = checked_group(donor, incoming, "incoming group")?;
    Ok((removed, incoming))
}

/// The placement of group `incoming` of `donor` in place of group `removed` of `target`
/// (paper, "Part group exchange"), without building the offspring.
///
/// Errors: [`GeomError::InvalidArgument`] for an empty group (an empty `removed` group is an
/// insertion: use [`crate::insert`]) or a bad parameter, [`GeomError::MissingPart`] for an
/// id that is not in its shape.
pub fn place_exchange(
    target: &Shape,
    removed: &[PartId],
    donor: &Shape,
    incoming: &[PartId],
    params: &ExchangeParams,
) -> Result<Placement> {
    let (removed, incoming) = checked_groups(target, removed, donor, incoming)?;
    Ok(compute(target, &removed, donor, &incoming, params)?.placement)
}

/// The offspring of replacing group `removed` of `target` by group `incoming` of `donor`.
///
/// The incoming parts are placed by [`place_exchange`], given fresh ids (from
/// [`Shape::next_part_id`]) and unique names, and keep their origin (the donor's name when
/// unset). Their internal contacts and symmetry groups come along. Each contact that joined
/// a removed part to a kept one is re-attached to the incoming part whose placed box is
/// nearest (ties by id), at the matched incoming point when the refined alignment was used,
/// else at its old position. The categories are the union (the target's first).
///
/// Errors: as [`place_exchange`], and [`GeomError::InvalidShape`] if the offspring does not
/// validate.
///
/// ```
/// use fame_geom::{exchange, testutil, ExchangeParams, PartId, PlacementMode};
///
/// let table = testutil::box_table();
/// let chair = testutil::box_chair();
/// let legs_of = |ids: std::ops::Range<u32>| ids.map(PartId).collect::<Vec<_>>();
/// let child = exchange(&table, &legs_of(1..5), &chair, &legs_of(2..6), &ExchangeParams::default())?;
/// assert_eq!(child.placement.mode, PlacementMode::Refined);
/// assert_eq!(child.shape.parts.len(), 5);
/// # Ok::<(), fame_geom::GeomError>(())
/// ```
pub fn exchange(
    target: &Shape,
    removed: &[PartId],
    donor: &Shape,
    incoming: &[PartId],
    params: &ExchangeParams,
) -> Result<Exchange> {
    let (removed, incoming) = checked_groups(target, removed, donor, incoming)?;
    let mut computed = compute(target, &removed, donor, &incoming, params)?;
    let (mut shape, mut new_ids) = assemble(target, &removed, donor, &incoming, &computed, params);
    if params.snap_fraction > 0.0 {
        let diagonal = target.diagonal();
        let neighbours: Vec<PartId> = computed
            .boundary
            .iter()
            .map(|&c| {
                let parts = target.contacts[c].parts;
                if in_group(&removed, parts[0]) {
                    parts[1]
                } else {
                    parts[0]
                }
            })
            .collect();
        let group: Vec<PartId> = new_ids.iter().map(|&(_, id)| id).collect();
        let shift = super::snap_group(
            &shape,
            &group,
            &neighbours,
            params.attach_fraction * diagonal,
            params.snap_fraction * diagonal,
        );
        if shift != Vector::ZERO {
            computed.shift(shift);
            (shape, new_ids) = assemble(target, &removed, donor, &incoming, &computed, params);
        }
    }
    let placement = computed.placement;
    merge_categories(&mut shape, donor);
    let ground_shift = rest_on_ground(&mut shape);
    shape.validate()?;
    Ok(Exchange {
        shape,
        placement,
        new_ids,
        ground_shift,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greedy_match_is_closest_first_without_replacement() {
        let sources = [Vector::ZERO, Vector::X];
        let targets = [
            Vector::new(0.9, 0.0, 0.0),
            Vector::new(0.2, 0.0, 0.0),
            Vector::splat(9.0),
        ];
        assert_eq!(greedy_match(&sources, &targets), vec![(1, 0), (0, 1)]);
    }

    #[test]
    fn refined_alignment_translates_for_one_pair_and_rejects_absurd_scales() {
        let one = refined_alignment(&[Vector::ZERO], &[Vector::ONE], 1e-3, 10.0);
        assert_eq!(one, PartTransform::from_translation(Vector::ONE));
        // x needs a scale of 20 (absurd: kept at 1), y a scale of 2, z has no offset.
        let sources = [Vector::new(-0.1, -1.0, 0.0), Vector::new(0.1, 1.0, 0.0)];
        let targets = [Vector::new(-2.0, -2.0, 0.0), Vector::new(2.0, 2.0, 0.0)];
        let t = refined_alignment(&sources, &targets, 1e-3, 10.0);
        assert_eq!(t.scale, Vector::new(1.0, 2.0, 1.0));
        // A mirrored pair (negative scale) also keeps 1.
        let flipped = [targets[1], targets[0]];
        assert_eq!(
            refined_alignment(&sources, &flipped, 1e-3, 10.0).scale,
            Vector::ONE
        );
    }

    #[test]
    fn initial_alignment_keeps_aspect_ratio() {
        let a = Aabb::new(Vector::ZERO, Vector::new(2.0, 1.0, 1.0));
        let b = Aabb::new(Vector::ONE, Vector::new(5.0, 2.0, 9.0));
        let t = initial_alignment(&a, &b);
        assert_eq!(t.scale, Vector::splat(2.0));
        assert!((t.apply(a.center()) - b.center()).length() < 1e-6);
        let point = Aabb::new(Vector::ONE, Vector::ONE);
        assert_eq!(initial_alignment(&point, &b).scale, Vector::ONE);
    }
}
