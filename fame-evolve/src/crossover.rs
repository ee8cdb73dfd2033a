//! One generation's crossovers, exactly as the paper's Algorithm 1 enumerates them, and the
//! validity filters applied to their offspring.

use std::collections::{BTreeSet, HashSet};

use fame_geom::math::Vector;
use fame_geom::{
    ExchangeParams, InsertParams, Label, PartId, PlacementMode, Shape, StabilityParams,
};
use fame_graph::{Enumeration, GroupParams, PartGroup};
use parry3d::query::{PointQuery, Ray, RayCast};
use parry3d::shape::TriMesh;

use crate::error::{EvolveError, Result};
use crate::generation::map_in_order;

/// How an offspring was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Operation {
    /// Part-group exchange: a group of the target replaced by a group of the donor.
    Exchange,
    /// Part-group insertion: a donor group carrying a missing label added to the target.
    Insertion,
    /// An insertion whose location was occupied by target parts carrying no user label, so
    /// those were exchanged for the group instead (paper, "Part group insertion").
    InsertionAsExchange,
}

impl Operation {
    /// A short lowercase name (`exchange`, `insertion`, `insertion-as-exchange`).
    pub fn as_str(self) -> &'static str {
        match self {
            Operation::Exchange => "exchange",
            Operation::Insertion => "insertion",
            Operation::InsertionAsExchange => "insertion-as-exchange",
        }
    }
}

/// Where an offspring came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Lineage {
    /// The parent that received the group (S_A in Algorithm 1).
    pub target: String,
    /// The parent that gave it (S_B).
    pub donor: String,
    /// The operation.
    pub operation: Operation,
    /// Names of the target's parts that were removed (empty for an insertion).
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// Ids, in the offspring, of the parts that came in.
    pub incoming_ids: Vec<PartId>,
    /// How the exchanged group was placed (`None` for a plain insertion).
    pub placement: Option<PlacementMode>,
}

/// An offspring and its lineage.
#[derive(Clone, Debug, PartialEq)]
pub struct Offspring {
    /// The offspring shape (upright on z = 0, categories of both parents).
    pub shape: Shape,
    /// Where it came from.
    pub lineage: Lineage,
}

/// Thresholds of the validity filters that every offspring passes before scoring.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidityParams {
    /// The stability test's parameters.
    pub stability: StabilityParams,
    /// An incoming part and another part intersect when at least this share of either's
    /// samples lies inside the other deeper than the margin.
    pub overlap_share: f32,
    /// The depth (fraction of the offspring's diagonal) a sample must reach inside the other
    /// part to count, so that parts that merely touch or nest at a joint pass.
    pub overlap_margin_fraction: f32,
    /// A contact joins its two parts only when they come this close (fraction of the
    /// offspring's diagonal); otherwise the offspring has a detached part.
    pub attach_fraction: f32,
}

impl Default for ValidityParams {
    fn default() -> Self {
        ValidityParams {
            stability: StabilityParams::default(),
            overlap_share: 0.2,
            overlap_margin_fraction: 0.01,
            attach_fraction: 0.02,
        }
    }
}

/// Why an offspring was not kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rejection {
    /// The placement operator failed on it (reported in the counts, not an error).
    Failed,
    /// It still lacks a label the user asked for.
    MissingLabel,
    /// The same parts from the same parents already make an offspring of this generation.
    Duplicate,
    /// An incoming part intersects another part beyond the tolerance.
    Intersecting,
    /// Its relation graph is not connected, counting only contacts whose parts touch (a
    /// detached part).
    Disconnected,
    /// It is not statically stable.
    Unstable,
}

/// How many offspring were generated and how many each filter removed.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CrossoverCounts {
    /// Candidate crossovers enumerated (before the cap).
    pub candidates: usize,
    /// Whether [`crate::EvolveConfig::max_offspring`] cut the enumeration.
    pub capped: bool,
    /// Offspring made (after the cap).
    pub generated: usize,
    /// Placement failures.
    pub failed: usize,
    /// Removed for lacking a user label.
    pub missing_label: usize,
    /// Removed as duplicates.
    pub duplicate: usize,
    /// Removed for intersecting parts.
    pub intersecting: usize,
    /// Removed for a disconnected relation graph.
    pub disconnected: usize,
    /// Removed for being unstable.
    pub unstable: usize,
    /// Kept.
    pub kept: usize,
}

impl CrossoverCounts {
    fn count(&mut self, rejection: Rejection) {
        match rejection {
            Rejection::Failed => self.failed += 1,
            Rejection::MissingLabel => self.missing_label += 1,
            Rejection::Duplicate => self.duplicate += 1,
            Rejection::Intersecting => self.intersecting += 1,
            Rejection::Disconnected => self.disconnected += 1,
            Rejection::Unstable => self.unstable += 1,
        }
    }
}

/// One crossover to perform.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    target: usize,
    donor: usize,
    /// Index of the target's group to replace; `None` for an insertion.
    removed: Option<usize>,
    incoming: usize,
}

/// The settings crossover needs (a view of [`crate::EvolveConfig`]).
pub(crate) struct CrossoverSettings<'a> {
    pub(crate) user_labels: &'a BTreeSet<Label>,
    pub(crate) groups: &'a GroupParams,
    pub(crate) exchange: &'a ExchangeParams,
    pub(crate) insert: &'a InsertParams,
    pub(crate) validity: &'a ValidityParams,
    pub(crate) max_offspring: usize,
}

fn has_user_label(group: &PartGroup, user: &BTreeSet<Label>) -> bool {
    group.labels.iter().any(|l| user.contains(l))
}

/// Enumerates the crossovers of Algorithm 1 over every ordered pair of distinct parents.
fn candidates(parents: &[Shape], groups: &[Enumeration], user: &BTreeSet<Label>) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (a, target) in parents.iter().enumerate() {
        let labels = target.labels();
        let missing: BTreeSet<&Label> = user.iter().filter(|l| !labels.contains(*l)).collect();
        for (b, _) in parents.iter().enumerate() {
            if a == b {
                continue;
            }
            if missing.is_empty() {
                // Exchange every group of S_A that carries no user label for every group of
                // S_B (null groups take no part in exchange).
                for (ga, group_a) in groups[a].groups.iter().enumerate() {
                    if group_a.is_null() || has_user_label(group_a, user) {
                        continue;
                    }
                    for (gb, group_b) in groups[b].groups.iter().enumerate() {
                        if !group_b.is_null() {
                            out.push(Candidate {
                                target: a,
                                donor: b,
                                removed: Some(ga),
                                incoming: gb,
                            });
                        }
                    }
                }
            } else {
                // Insert each group of S_B that carries a missing label.
                for (gb, group_b) in groups[b].groups.iter().enumerate() {
                    if group_b.labels.iter().any(|l| missing.contains(l)) {
                        out.push(Candidate {
                            target: a,
                            donor: b,
                            removed: None,
                            incoming: gb,
                        });
                    }
                }
            }
        }
    }
    out
}

fn names(shape: &Shape, ids: &[PartId]) -> Vec<String> {
    ids.iter()
        .filter_map(|id| shape.part(*id))
        .map(|p| p.name.clone())
        .collect()
}

/// Performs one crossover; `None` when the placement operator refuses it.
fn perform(
    candidate: &Candidate,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> Option<Offspring> {
    let target = &parents[candidate.target];
    let donor = &parents[candidate.donor];
    let incoming = &groups[candidate.donor].groups[candidate.incoming].part_ids;
    let exchange_with = |removed: &[PartId], operation: Operation| {
        let made = fame_geom::exchange(target, removed, donor, incoming, settings.exchange).ok()?;
        Some(Offspring {
            lineage: Lineage {
                target: target.name.clone(),
                donor: donor.name.clone(),
                operation,
                removed: names(target, removed),
                incoming: names(donor, incoming),
                incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                placement: Some(made.placement.mode),
            },
            shape: made.shape,
        })
    };
    match candidate.removed {
        Some(ga) => exchange_with(
            &groups[candidate.target].groups[ga].part_ids,
            Operation::Exchange,
        ),
        None => {
            let site = fame_geom::insertion_site(target, donor, incoming, settings.insert).ok()?;
            let occupied_free = !site.occupied.is_empty()
                && site.occupied.iter().all(|id| {
                    target.part(*id).is_none_or(|p| {
                        p.label
                            .as_ref()
                            .is_none_or(|l| !settings.user_labels.contains(l))
                    })
                });
            if occupied_free {
                exchange_with(&site.occupied, Operation::InsertionAsExchange)
            } else {
                let made = fame_geom::insert(target, donor, incoming, settings.insert).ok()?;
                Some(Offspring {
                    lineage: Lineage {
                        target: target.name.clone(),
                        donor: donor.name.clone(),
                        operation: Operation::Insertion,
                        removed: Vec::new(),
                        incoming: names(donor, incoming),
                        incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                        placement: None,
                    },
                    shape: made.shape,
                })
            }
        }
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

/// The share of `part`'s samples that lie inside `other` (a closed mesh) farther than
/// `margin` from its surface.
fn deep_share(
    part: &fame_geom::Part,
    other: &TriMesh,
    other_box: &fame_geom::Aabb,
    margin: f32,
    scale: f32,
) -> f32 {
    if part.samples.is_empty() {
        return 0.0;
    }
    let deep = part
        .samples
        .iter()
        .filter(|s| other_box.expanded(-margin).contains(s.position))
        .filter(|s| {
            inside(other, s.position, scale)
                && other.distance_to_local_point(s.position, false) > margin
        })
        .count();
    deep as f32 / part.samples.len() as f32
}

/// Whether two parts of `shape` intersect beyond the tolerance: at least
/// [`ValidityParams::overlap_share`] of either part's samples lie inside the other part
/// deeper than [`ValidityParams::overlap_margin_fraction`] of the diagonal. Parts that meet
/// at a joint, or nest slightly, pass.
fn deep_overlap(
    shape: &Shape,
    meshes: &[Option<TriMesh>],
    a: usize,
    b: usize,
    params: &ValidityParams,
) -> bool {
    let diagonal = shape.diagonal();
    let margin = params.overlap_margin_fraction * diagonal;
    let (pa, pb) = (&shape.parts[a], &shape.parts[b]);
    let (box_a, box_b) = (pa.aabb(), pb.aabb());
    if box_a.is_empty()
        || box_b.is_empty()
        || box_a.expanded(-margin).distance(&box_b.expanded(-margin)) > 0.0
    {
        return false;
    }
    let (Some(mesh_a), Some(mesh_b)) = (&meshes[a], &meshes[b]) else {
        return false;
    };
    let scale = 2.0 * diagonal;
    deep_share(pa, mesh_b, &box_b, margin, scale) >= params.overlap_share
        || deep_share(pb, mesh_a, &box_a, margin, scale) >= params.overlap_share
}

/// The validity verdict of an offspring (paper: connected, stable; plus no intersecting
/// parts), or `None` when it is valid.
pub fn check_validity(offspring: &Offspring, params: &ValidityParams) -> Option<Rejection> {
    let shape = &offspring.shape;
    let incoming: Vec<usize> = offspring
        .lineage
        .incoming_ids
        .iter()
        .filter_map(|id| shape.part_index(*id))
        .collect();
    let meshes: Vec<Option<TriMesh>> = shape.parts.iter().map(|p| p.mesh.to_trimesh()).collect();
    for &i in &incoming {
        for j in 0..shape.parts.len() {
            if !incoming.contains(&j) && deep_overlap(shape, &meshes, i, j, params) {
                return Some(Rejection::Intersecting);
            }
        }
    }
    if !attached_and_connected(shape, params) {
        return Some(Rejection::Disconnected);
    }
    if !fame_geom::stability(shape, &params.stability).stable {
        return Some(Rejection::Unstable);
    }
    None
}

/// Whether the offspring's relation graph is connected when only contacts whose two parts
/// really touch count (the parts come within [`ValidityParams::attach_fraction`] of the
/// diagonal of each other). Placement re-attaches the target's old contacts to the nearest
/// incoming part, which may be far away: such a contact records an intent, not a joint (the
/// authors' `hasDetachedParts` makes the same check with 0.04 of the unit frame).
fn attached_and_connected(shape: &Shape, params: &ValidityParams) -> bool {
    let n = shape.parts.len();
    if n <= 1 {
        return n == 1;
    }
    let tolerance = params.attach_fraction * shape.diagonal();
    let boxes: Vec<fame_geom::Aabb> = shape.parts.iter().map(|p| p.aabb()).collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut checked = HashSet::new();
    for contact in &shape.contacts {
        let (Some(a), Some(b)) = (
            shape.part_index(contact.parts[0]),
            shape.part_index(contact.parts[1]),
        ) else {
            continue;
        };
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra == rb || !checked.insert((a.min(b), a.max(b))) {
            continue;
        }
        let touching = boxes[a].distance(&boxes[b]) <= tolerance
            && fame_geom::part_distance(&shape.parts[a], &shape.parts[b]) <= tolerance;
        if touching {
            parent[ra] = rb;
        }
    }
    let root = find(&mut parent, 0);
    (1..n).all(|i| find(&mut parent, i) == root)
}

/// The key by which duplicates are recognised: the parents and the sorted names of the
/// parts that came in and went out (the authors reject duplicates by part-name set).
fn duplicate_key(offspring: &Offspring) -> (String, String, Vec<String>, Vec<String>) {
    let mut removed = offspring.lineage.removed.clone();
    removed.sort();
    let mut incoming = offspring.lineage.incoming.clone();
    incoming.sort();
    (
        offspring.lineage.target.clone(),
        offspring.lineage.donor.clone(),
        removed,
        incoming,
    )
}

/// Runs every crossover of one generation and the validity filters; returns the kept
/// offspring in enumeration order and the counts.
pub(crate) fn crossovers(
    parents: &[Shape],
    settings: &CrossoverSettings<'_>,
) -> Result<(Vec<Offspring>, CrossoverCounts)> {
    if parents.len() < 2 {
        return Err(EvolveError::Invalid {
            message: format!(
                "a generation needs at least two parents, got {}",
                parents.len()
            ),
        });
    }
    let groups: Vec<Enumeration> = parents
        .iter()
        .map(|p| fame_graph::enumerate_groups(p, settings.groups))
        .collect::<std::result::Result<_, _>>()?;
    let mut all = candidates(parents, &groups, settings.user_labels);
    let mut counts = CrossoverCounts {
        candidates: all.len(),
        ..Default::default()
    };
    if all.len() > settings.max_offspring {
        // Keep an evenly spread subset, so that every parent pair keeps its share.
        counts.capped = true;
        tracing::warn!(
            candidates = all.len(),
            cap = settings.max_offspring,
            "offspring capped"
        );
        let n = all.len();
        let cap = settings.max_offspring;
        all = (0..cap).map(|i| all[i * n / cap]).collect();
    }
    counts.generated = all.len();
    let made: Vec<std::result::Result<Offspring, Rejection>> = map_in_order(&all, |candidate| {
        let offspring = perform(candidate, parents, &groups, settings).ok_or(Rejection::Failed)?;
        let labels = offspring.shape.labels();
        if settings.user_labels.iter().any(|l| !labels.contains(l)) {
            return Err(Rejection::MissingLabel);
        }
        match check_validity(&offspring, settings.validity) {
            Some(rejection) => Err(rejection),
            None => Ok(offspring),
        }
    });
    let mut seen = HashSet::new();
    let mut kept = Vec::new();
    for result in made {
        match result {
            Ok(offspring) => {
                if seen.insert(duplicate_key(&offspring)) {
                    kept.push(offspring);
                } else {
                    counts.count(Rejection::Duplicate);
                }
            }
            Err(rejection) => counts.count(rejection),
        }
    }
    counts.kept = kept.len();
    Ok((kept, counts))
}
