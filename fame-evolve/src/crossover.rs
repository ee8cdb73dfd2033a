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
use crate::generation::EvolveConfig;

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

    /// The operation named by [`Operation::as_str`], if any.
    pub fn parse(name: &str) -> Option<Operation> {
        [
            Operation::Exchange,
            Operation::Insertion,
            Operation::InsertionAsExchange,
        ]
        .into_iter()
        .find(|o| o.as_str() == name)
    }
}

/// One further insertion, made when an offspring still missed a user label after its first
/// operation (paper, "User-in-the-loop modeling": "for each missing functionality in S_A, we
/// randomly select a part group g that possesses the missing functionality, from the pool of
/// all part groups derived from the parent shapes").
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The parent the group came from.
    pub donor: String,
    /// [`Operation::Insertion`] or [`Operation::InsertionAsExchange`].
    pub operation: Operation,
    /// Names of the parts (of the offspring so far) that were removed (empty for an
    /// insertion).
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// How the exchanged group was placed (`None` for a plain insertion).
    pub placement: Option<PlacementMode>,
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
    /// Further insertions, in order, for user labels still missing after the first
    /// operation (empty unless two or more labels were missing).
    pub further: Vec<Step>,
    /// Whether the offspring breaks a symmetry group (the paper's structure breaking): a
    /// removed set takes some but not all parts of one of the receiving shape's symmetry
    /// groups, or an incoming set some but not all parts of one of the donor's.
    pub breaks_symmetry: bool,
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
    /// The placement operator failed on it, or it has more parts than a relation graph
    /// indexes (`fame_graph::PartSet::CAPACITY`), so that no partial matching could judge
    /// it (reported in the counts, not an error).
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
    /// Kept offspring that break a symmetry group ([`Lineage::breaks_symmetry`]).
    #[serde(default)]
    pub symmetry_breaking: usize,
    /// Kept offspring made with more than one insertion ([`Lineage::further`]).
    #[serde(default)]
    pub multi_insertion: usize,
}

impl CrossoverCounts {
    /// Counts one offspring removed for `rejection`.
    pub(crate) fn count(&mut self, rejection: Rejection) {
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Candidate {
    /// Position in the full enumeration (seeds the random picks of further insertions).
    pub(crate) index: usize,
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
    pub(crate) seed: u64,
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
                                index: out.len(),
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
                            index: out.len(),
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

/// Whether `ids` take some but not all parts of one of `shape`'s symmetry groups.
fn splits_symmetry(shape: &Shape, ids: &[PartId]) -> bool {
    shape.symmetry.iter().any(|group| {
        let taken = group.parts.iter().filter(|p| ids.contains(p)).count();
        taken > 0 && taken < group.parts.len()
    })
}

/// An operation applied to resolved parts.
struct Applied {
    shape: Shape,
    incoming_ids: Vec<PartId>,
    placement: Option<PlacementMode>,
}

/// Applies `operation`: an exchange of `removed` (of `target`) for `incoming` (of `donor`),
/// or an insertion of `incoming`.
fn apply(
    target: &Shape,
    donor: &Shape,
    operation: Operation,
    removed: &[PartId],
    incoming: &[PartId],
    exchange: &ExchangeParams,
    insert: &InsertParams,
) -> fame_geom::Result<Applied> {
    match operation {
        Operation::Exchange | Operation::InsertionAsExchange => {
            let made = fame_geom::exchange(target, removed, donor, incoming, exchange)?;
            Ok(Applied {
                shape: made.shape,
                incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                placement: Some(made.placement.mode),
            })
        }
        Operation::Insertion => {
            let made = fame_geom::insert(target, donor, incoming, insert)?;
            Ok(Applied {
                shape: made.shape,
                incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                placement: None,
            })
        }
    }
}

/// How a group with a missing label goes into `target`: inserted, or exchanged for the
/// target parts its site occupies when none of them carries a user label (paper, "Part
/// group insertion"). `None` when no site is found.
fn insertion_operation(
    target: &Shape,
    donor: &Shape,
    incoming: &[PartId],
    settings: &CrossoverSettings<'_>,
) -> Option<(Operation, Vec<PartId>)> {
    let site = fame_geom::insertion_site(target, donor, incoming, settings.insert).ok()?;
    let occupied_free = !site.occupied.is_empty()
        && site.occupied.iter().all(|id| {
            target.part(*id).is_none_or(|p| {
                p.label
                    .as_ref()
                    .is_none_or(|l| !settings.user_labels.contains(l))
            })
        });
    Some(if occupied_free {
        (Operation::InsertionAsExchange, site.occupied)
    } else {
        (Operation::Insertion, Vec::new())
    })
}

/// A stable 64-bit mix of the generation seed, a candidate and a label (SplitMix64 over
/// FNV-1a of the label), for the random picks of further insertions.
fn pick_seed(seed: u64, index: usize, label: &Label) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.as_str().bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fame_geom::seed::derive(seed ^ h, index as u64)
}

/// Performs one crossover, then one further insertion per user label still missing.
fn perform(
    candidate: &Candidate,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> std::result::Result<Offspring, Rejection> {
    let target = &parents[candidate.target];
    let donor = &parents[candidate.donor];
    let incoming = &groups[candidate.donor].groups[candidate.incoming].part_ids;
    let (operation, removed) = match candidate.removed {
        Some(ga) => (
            Operation::Exchange,
            groups[candidate.target].groups[ga].part_ids.clone(),
        ),
        None => insertion_operation(target, donor, incoming, settings).ok_or(Rejection::Failed)?,
    };
    let applied = apply(
        target,
        donor,
        operation,
        &removed,
        incoming,
        settings.exchange,
        settings.insert,
    )
    .map_err(|_| Rejection::Failed)?;
    let mut lineage = Lineage {
        target: target.name.clone(),
        donor: donor.name.clone(),
        operation,
        removed: names(target, &removed),
        incoming: names(donor, incoming),
        incoming_ids: applied.incoming_ids,
        placement: applied.placement,
        further: Vec::new(),
        breaks_symmetry: splits_symmetry(target, &removed) || splits_symmetry(donor, incoming),
    };
    let mut shape = applied.shape;
    if operation != Operation::Exchange {
        for label in settings.user_labels {
            if shape.parts.iter().any(|p| p.has_label(label)) {
                continue;
            }
            let pool: Vec<(usize, usize)> = groups
                .iter()
                .enumerate()
                .filter(|(p, _)| *p != candidate.target)
                .flat_map(|(p, e)| {
                    e.groups
                        .iter()
                        .enumerate()
                        .filter(|(_, g)| g.labels.contains(label))
                        .map(move |(g, _)| (p, g))
                })
                .collect();
            if pool.is_empty() {
                return Err(Rejection::MissingLabel);
            }
            let pick = pick_seed(settings.seed, candidate.index, label) % pool.len() as u64;
            let (p, g) = pool[pick as usize];
            let donor = &parents[p];
            let incoming = &groups[p].groups[g].part_ids;
            let (operation, removed) =
                insertion_operation(&shape, donor, incoming, settings).ok_or(Rejection::Failed)?;
            let applied = apply(
                &shape,
                donor,
                operation,
                &removed,
                incoming,
                settings.exchange,
                settings.insert,
            )
            .map_err(|_| Rejection::Failed)?;
            lineage.breaks_symmetry |=
                splits_symmetry(&shape, &removed) || splits_symmetry(donor, incoming);
            lineage.further.push(Step {
                donor: donor.name.clone(),
                operation,
                removed: names(&shape, &removed),
                incoming: names(donor, incoming),
                placement: applied.placement,
            });
            lineage.incoming_ids.extend(applied.incoming_ids);
            shape = applied.shape;
        }
    }
    lineage.incoming_ids.retain(|id| shape.part(*id).is_some());
    Ok(Offspring { shape, lineage })
}

/// Resolves part names of `shape` to ids; an unknown name is an error naming it.
fn resolve(shape: &Shape, names: &[String], what: &str) -> Result<Vec<PartId>> {
    names
        .iter()
        .map(|name| {
            shape
                .part_by_name(name)
                .map(|p| p.id)
                .ok_or_else(|| EvolveError::Invalid {
                    message: format!("{what}: {:?} has no part named {name:?}", shape.name),
                })
        })
        .collect()
}

/// Re-applies an offspring's recorded lineage to its parents and returns the offspring it
/// gives: the same operations on the same parts, by name (the part groups exchanged or
/// inserted, in order), with the placement recomputed. For an offspring of
/// [`crate::evolve_generation`] on `parents` with `config`, the result equals the offspring
/// (shape and lineage); a lineage whose recorded placement mode differs from the one
/// recomputed is an error, as is a parent or part name that is not found.
pub fn replay(lineage: &Lineage, parents: &[Shape], config: &EvolveConfig) -> Result<Offspring> {
    let parent = |name: &str| {
        parents
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| EvolveError::Invalid {
                message: format!("lineage: no parent is named {name:?}"),
            })
    };
    let target = parent(&lineage.target)?;
    let first = Step {
        donor: lineage.donor.clone(),
        operation: lineage.operation,
        removed: lineage.removed.clone(),
        incoming: lineage.incoming.clone(),
        placement: lineage.placement,
    };
    let mut shape = target.clone();
    let mut incoming_ids = Vec::new();
    let mut breaks_symmetry = false;
    for (k, step) in std::iter::once(&first).chain(&lineage.further).enumerate() {
        let donor = parent(&step.donor)?;
        let removed = resolve(&shape, &step.removed, "lineage removed")?;
        let incoming = resolve(donor, &step.incoming, "lineage incoming")?;
        if k > 0 && step.operation == Operation::Exchange {
            return Err(EvolveError::Invalid {
                message: "lineage: a further step must be an insertion".to_owned(),
            });
        }
        let applied = apply(
            &shape,
            donor,
            step.operation,
            &removed,
            &incoming,
            &config.exchange,
            &config.insert,
        )?;
        if applied.placement != step.placement {
            return Err(EvolveError::Invalid {
                message: format!(
                    "lineage: step {k} recorded placement {:?}, replay gives {:?}",
                    step.placement, applied.placement
                ),
            });
        }
        breaks_symmetry |= splits_symmetry(&shape, &removed) || splits_symmetry(donor, &incoming);
        incoming_ids.extend(applied.incoming_ids);
        shape = applied.shape;
    }
    incoming_ids.retain(|id| shape.part(*id).is_some());
    Ok(Offspring {
        shape,
        lineage: Lineage {
            incoming_ids,
            breaks_symmetry,
            ..lineage.clone()
        },
    })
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
    part: &fame_geom::Part,
    other: &TriMesh,
    other_box: &fame_geom::Aabb,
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

/// The triangle mesh of part `i`, built on first use.
fn mesh_of<'a>(
    shape: &Shape,
    meshes: &'a [std::cell::OnceCell<Option<TriMesh>>],
    i: usize,
) -> Option<&'a TriMesh> {
    meshes[i]
        .get_or_init(|| shape.parts[i].mesh.to_trimesh())
        .as_ref()
}

/// Whether two parts of `shape` intersect beyond the tolerance: at least
/// [`ValidityParams::overlap_share`] of either part's samples lie inside the other part
/// deeper than [`ValidityParams::overlap_margin_fraction`] of the diagonal. Parts that meet
/// at a joint, or nest slightly, pass.
fn deep_overlap(
    shape: &Shape,
    meshes: &[std::cell::OnceCell<Option<TriMesh>>],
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
    let scale = 2.0 * diagonal;
    let share = params.overlap_share;
    let (Some(mesh_a), Some(mesh_b)) = (mesh_of(shape, meshes, a), mesh_of(shape, meshes, b))
    else {
        return false;
    };
    deep_enough(pa, mesh_b, &box_b, margin, scale, share)
        || deep_enough(pb, mesh_a, &box_a, margin, scale, share)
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
    let meshes: Vec<std::cell::OnceCell<Option<TriMesh>>> = shape
        .parts
        .iter()
        .map(|_| std::cell::OnceCell::new())
        .collect();
    for &i in &incoming {
        for j in 0..shape.parts.len() {
            if !incoming.contains(&j) && deep_overlap(shape, &meshes, i, j, params) {
                return Some(Rejection::Intersecting);
            }
        }
    }
    if !attached_and_connected(shape, &meshes, params) {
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
fn attached_and_connected(
    shape: &Shape,
    meshes: &[std::cell::OnceCell<Option<TriMesh>>],
    params: &ValidityParams,
) -> bool {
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
        if boxes[a].distance(&boxes[b]) <= tolerance
            && within(shape, meshes, &boxes, a, b, tolerance)
        {
            parent[ra] = rb;
        }
    }
    let root = find(&mut parent, 0);
    (1..n).all(|i| find(&mut parent, i) == root)
}

/// Whether the meshes of parts `a` and `b` come within `tolerance` of each other (the exact
/// mesh distance of [`fame_geom::part_distance`], with the part meshes built once per
/// offspring). A sample of one part within `tolerance` of the other's surface proves it
/// quickly, since samples lie on their part's surface; only pairs without such a sample pay
/// for the full mesh-to-mesh distance.
fn within(
    shape: &Shape,
    meshes: &[std::cell::OnceCell<Option<TriMesh>>],
    boxes: &[fame_geom::Aabb],
    a: usize,
    b: usize,
    tolerance: f32,
) -> bool {
    let (Some(mesh_a), Some(mesh_b)) = (mesh_of(shape, meshes, a), mesh_of(shape, meshes, b))
    else {
        return false;
    };
    for (from, onto, onto_box) in [(a, mesh_b, &boxes[b]), (b, mesh_a, &boxes[a])] {
        let near = onto_box.expanded(tolerance);
        let proven = shape.parts[from]
            .samples
            .iter()
            .map(|s| s.position)
            .filter(|p| near.contains(*p))
            .any(|p| onto.distance_to_local_point(p, false) <= tolerance);
        if proven {
            return true;
        }
    }
    let id = fame_geom::math::Pose::IDENTITY;
    parry3d::query::distance(&id, mesh_a, &id, mesh_b).is_ok_and(|d| d.distance <= tolerance)
}

/// One step of a duplicate key: the donor, the sorted names removed and brought in.
pub(crate) type StepKey = (String, Vec<String>, Vec<String>);

/// The key by which duplicates are recognised: the parents and the sorted names of the
/// parts that came in and went out (the authors reject duplicates by part-name set).
pub(crate) fn duplicate_key(lineage: &Lineage) -> (String, Vec<StepKey>) {
    let sorted = |names: &[String]| {
        let mut names = names.to_vec();
        names.sort();
        names
    };
    let mut steps = vec![(
        lineage.donor.clone(),
        sorted(&lineage.removed),
        sorted(&lineage.incoming),
    )];
    steps.extend(
        lineage
            .further
            .iter()
            .map(|s| (s.donor.clone(), sorted(&s.removed), sorted(&s.incoming))),
    );
    (lineage.target.clone(), steps)
}

/// The crossovers of one generation, enumerated and capped, with the parents' part groups
/// they draw on.
pub(crate) struct Plan {
    /// Every parent's part groups, in parent order.
    pub(crate) groups: Vec<Enumeration>,
    /// The crossovers to perform, in enumeration order.
    pub(crate) candidates: Vec<Candidate>,
    /// The counts so far: candidates, cap and generated.
    pub(crate) counts: CrossoverCounts,
}

/// Enumerates the crossovers of one generation and applies the cap.
pub(crate) fn plan(parents: &[Shape], settings: &CrossoverSettings<'_>) -> Result<Plan> {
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
    Ok(Plan {
        groups,
        candidates: all,
        counts,
    })
}

/// Performs one crossover and applies the label and validity filters (not the duplicate
/// filter, which depends on the offspring before it; see [`Tally`]).
pub(crate) fn make_valid(
    candidate: &Candidate,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> std::result::Result<Offspring, Rejection> {
    let offspring = perform(candidate, parents, groups, settings)?;
    if offspring.shape.parts.len() > fame_graph::PartSet::CAPACITY {
        return Err(Rejection::Failed);
    }
    let labels = offspring.shape.labels();
    if settings.user_labels.iter().any(|l| !labels.contains(l)) {
        return Err(Rejection::MissingLabel);
    }
    match check_validity(&offspring, settings.validity) {
        Some(rejection) => Err(rejection),
        None => Ok(offspring),
    }
}

/// Makes again the offspring of a crossover that passed [`make_valid`] with `lineage`:
/// crossover is a pure function of the crossover, the parents and the settings, so this gives
/// the same shape. A different outcome is reported as an error, not hidden.
pub(crate) fn rebuild(
    candidate: &Candidate,
    lineage: &Lineage,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> Result<Offspring> {
    match perform(candidate, parents, groups, settings) {
        Ok(offspring) if offspring.lineage == *lineage => Ok(offspring),
        Ok(_) => Err(EvolveError::Invalid {
            message: format!(
                "crossover {}: made again, it gives a different lineage",
                candidate.index
            ),
        }),
        Err(rejection) => Err(EvolveError::Invalid {
            message: format!(
                "crossover {}: made again, it is rejected ({rejection:?})",
                candidate.index
            ),
        }),
    }
}

/// The filter counts of a generation, fed the crossovers' outcomes in enumeration order: it
/// removes duplicates (the same parts from the same parents as an earlier offspring).
pub(crate) struct Tally {
    seen: HashSet<(String, Vec<StepKey>)>,
    /// The counts.
    pub(crate) counts: CrossoverCounts,
}

impl Tally {
    /// A tally that continues `counts`.
    pub(crate) fn new(counts: CrossoverCounts) -> Self {
        Tally {
            seen: HashSet::new(),
            counts,
        }
    }

    /// Counts the next outcome; whether the offspring is kept (valid and no duplicate).
    pub(crate) fn admit(&mut self, outcome: std::result::Result<&Lineage, Rejection>) -> bool {
        match outcome {
            Ok(lineage) => {
                if self.seen.insert(duplicate_key(lineage)) {
                    self.counts.symmetry_breaking += usize::from(lineage.breaks_symmetry);
                    self.counts.multi_insertion += usize::from(!lineage.further.is_empty());
                    self.counts.kept += 1;
                    true
                } else {
                    self.counts.count(Rejection::Duplicate);
                    false
                }
            }
            Err(rejection) => {
                self.counts.count(rejection);
                false
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fame_geom::PartTransform;
    use fame_geom::math::Vector;

    fn library_shape(category: &str, name: &str) -> Option<Shape> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/library")
            .join(category)
            .join(format!("{name}.glb"));
        fame_geom::io::read_glb(&path).ok()
    }

    /// The sample shortcut of [`within`] agrees with the exact mesh distance, on the mixed
    /// set's contact pairs with one part moved away by 0 to 6 % of the diagonal.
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
                    let exact = fame_geom::part_distance(&moved.parts[a], &moved.parts[b]);
                    if (exact - tolerance).abs() < 1e-4 * diagonal {
                        continue;
                    }
                    let meshes: Vec<std::cell::OnceCell<Option<TriMesh>>> =
                        moved.parts.iter().map(|_| Default::default()).collect();
                    let boxes: Vec<fame_geom::Aabb> =
                        moved.parts.iter().map(|p| p.aabb()).collect();
                    let fast = within(&moved, &meshes, &boxes, a, b, tolerance);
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
}
