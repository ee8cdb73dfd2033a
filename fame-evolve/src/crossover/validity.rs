//! The validity filters every offspring passes before scoring (no deep intersection, a
//! connected relation graph counting only real joints, no part of the receiving parent
//! severed from what came in, no incoming group balanced loose on top of the others, static
//! stability), and the counts of what each removed. The mesh queries are fame-geom's ([`fame_geom::PartMeshes`]).

use std::collections::{BTreeSet, HashSet};

use fame_geom::{Aabb, Label, PartMeshes, Shape, StabilityParams};
use fame_graph::GroupParams;

use super::Offspring;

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
    /// An incoming group that rests on top of the parts it touches (touching nothing beside
    /// or above its own bottom) is loose when it would tip over at a smaller tilt than this:
    /// the tangent of the tipping angle, its centre of mass's distance inside its footprint
    /// over its height above it ([`tipping_ratio`]). 0.2 is about 11°: a board standing on
    /// its edge (ratio about thickness over height) is loose, a box or a board lying flat is
    /// not. `0.0` turns the filter off.
    pub min_tipping_ratio: f32,
    /// A part of the receiving shape that rested against the exchanged-out group is
    /// *severed* when it keeps less than this share of that contact with the incoming group:
    /// its surface samples within [`ValidityParams::attach_fraction`] of the incoming parts,
    /// against those within it of the removed parts in the receiving parent (a side board
    /// whose shelves came in too short, left standing apart, held by the tip of a handle).
    /// Parts that touched the removed group with fewer than
    /// [`ValidityParams::min_severed_samples`] samples are not judged. `0.0` turns the
    /// filter off.
    pub min_kept_contact: f32,
    /// See [`ValidityParams::min_kept_contact`].
    pub min_severed_samples: usize,
    /// The tests of every part doing its job where it sits, and of what a person sees at a
    /// glance ([`fame_func::check`]: function in place, interpenetration, perched, rooted,
    /// key part, clutter), applied after the filters above with the fitness's models
    /// ([`crate::Fitness::check`]). `checks.tests` empty leaves the paper's filters alone
    /// ([`ValidityParams::paper`]).
    pub checks: fame_func::check::CheckParams,
}

impl ValidityParams {
    /// The paper's filters and this crate's earlier ones alone (intersecting, detached,
    /// severed, loose, unstable), without the tests of [`fame_func::check`].
    pub fn paper() -> Self {
        ValidityParams {
            checks: fame_func::check::CheckParams::only([]),
            ..ValidityParams::default()
        }
    }
}

impl Default for ValidityParams {
    fn default() -> Self {
        ValidityParams {
            stability: StabilityParams::default(),
            overlap_share: 0.2,
            overlap_margin_fraction: 0.01,
            attach_fraction: 0.02,
            min_tipping_ratio: 0.2,
            min_kept_contact: 0.25,
            min_severed_samples: 4,
            checks: fame_func::check::CheckParams::default(),
        }
    }
}

/// Why an offspring was not kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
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
    /// An incoming group stands loose on top of the others: resting on them without being
    /// held at its side, it would tip over at a small tilt (a board upright on its edge;
    /// [`ValidityParams::min_tipping_ratio`]).
    Loose,
    /// A part of the receiving parent that leaned on the exchanged-out group keeps almost
    /// none of that contact with the group that came in
    /// ([`ValidityParams::min_kept_contact`]).
    Severed,
    /// A space its functions need is filled ([`crate::Fitness::is_obstructed`]; only when
    /// the fitness checks it, as [`crate::FunctionalFitness::space_filter`] asks).
    Obstructed,
    /// A part cannot serve its label where it sits ([`fame_func::check::Test::FunctionInPlace`]).
    DeadPart,
    /// Two parts run through each other ([`fame_func::check::Test::Interpenetration`]).
    Interpenetrating,
    /// A group rests off its centre of mass on small contacts ([`fame_func::check::Test::Perched`]).
    Perched,
    /// A piece of a part has no path of contacts to the ground ([`fame_func::check::Test::Rooted`]).
    Unrooted,
    /// None of its categories keeps its functional core ([`fame_func::check::Test::KeyPart`]).
    NoKeyPart,
    /// A doubled seat is stacked on another ([`fame_func::check::Test::Clutter`]).
    Clutter,
}

impl Rejection {
    /// The rejection of a failed [`fame_func::check`] test.
    pub fn of_test(test: fame_func::check::Test) -> Self {
        use fame_func::check::Test;
        match test {
            Test::FunctionInPlace => Rejection::DeadPart,
            Test::Interpenetration => Rejection::Interpenetrating,
            Test::Perched => Rejection::Perched,
            Test::Rooted => Rejection::Unrooted,
            Test::KeyPart => Rejection::NoKeyPart,
            Test::Clutter => Rejection::Clutter,
        }
    }
}

/// A crossover whose offspring a filter removed, as a generation records it
/// ([`crate::CompactGeneration::rejected`], `run.json`): enough to make it again
/// ([`crate::run::Run::rejected_offspring`]) and to say why.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RejectedCrossover {
    /// The crossover's position in the generation's full enumeration.
    pub crossover: usize,
    /// The filter that removed it.
    pub rejection: Rejection,
    /// What a test of [`fame_func::check`] found (the part and the measured value), for the
    /// tests that say; `None` for the paper's filters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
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
    /// Removed for an incoming group standing loose on top of the others.
    #[serde(default)]
    pub loose: usize,
    /// Removed for a part severed from the incoming group ([`Rejection::Severed`]).
    #[serde(default)]
    pub severed: usize,
    /// Removed for an obstructed functional space ([`Rejection::Obstructed`]).
    #[serde(default)]
    pub obstructed: usize,
    /// Removed for a part that cannot serve its label where it sits ([`Rejection::DeadPart`]).
    #[serde(default)]
    pub dead_part: usize,
    /// Removed for parts running through each other ([`Rejection::Interpenetrating`]).
    #[serde(default)]
    pub interpenetrating: usize,
    /// Removed for a perched group ([`Rejection::Perched`]).
    #[serde(default)]
    pub perched: usize,
    /// Removed for a floating piece ([`Rejection::Unrooted`]).
    #[serde(default)]
    pub unrooted: usize,
    /// Removed for a lost functional core ([`Rejection::NoKeyPart`]).
    #[serde(default)]
    pub no_key_part: usize,
    /// Removed for a doubled, stacked seat ([`Rejection::Clutter`]).
    #[serde(default)]
    pub clutter: usize,
    /// Kept.
    pub kept: usize,
    /// Kept offspring that break a symmetry group ([`crate::Lineage::breaks_symmetry`]).
    #[serde(default)]
    pub symmetry_breaking: usize,
    /// Kept offspring made with more than one insertion ([`crate::Lineage::further`]).
    #[serde(default)]
    pub multi_insertion: usize,
}

impl CrossoverCounts {
    /// How many offspring the filters removed, every filter's count summed:
    /// [`Self::generated`] is this plus [`Self::kept`].
    pub fn removed(&self) -> usize {
        self.failed
            + self.missing_label
            + self.duplicate
            + self.intersecting
            + self.disconnected
            + self.unstable
            + self.loose
            + self.severed
            + self.obstructed
            + self.dead_part
            + self.interpenetrating
            + self.perched
            + self.unrooted
            + self.no_key_part
            + self.clutter
    }

    /// Counts one offspring removed for `rejection`.
    pub(crate) fn count(&mut self, rejection: Rejection) {
        match rejection {
            Rejection::Failed => self.failed += 1,
            Rejection::MissingLabel => self.missing_label += 1,
            Rejection::Duplicate => self.duplicate += 1,
            Rejection::Intersecting => self.intersecting += 1,
            Rejection::Disconnected => self.disconnected += 1,
            Rejection::Unstable => self.unstable += 1,
            Rejection::Loose => self.loose += 1,
            Rejection::Severed => self.severed += 1,
            Rejection::Obstructed => self.obstructed += 1,
            Rejection::DeadPart => self.dead_part += 1,
            Rejection::Interpenetrating => self.interpenetrating += 1,
            Rejection::Perched => self.perched += 1,
            Rejection::Unrooted => self.unrooted += 1,
            Rejection::NoKeyPart => self.no_key_part += 1,
            Rejection::Clutter => self.clutter += 1,
        }
    }
}

/// The validity verdict of an offspring (paper: connected, stable; plus no intersecting
/// parts and no loose group), or `None` when it is valid. Strict about loose groups: every
/// tippy incoming group is loose ([`check_validity_among`] allows what the parents do).
pub fn check_validity(offspring: &Offspring, params: &ValidityParams) -> Option<Rejection> {
    check_validity_among(offspring, params, &RestingLabels::default())
}

/// [`check_validity`] for an offspring of parents whose own tippy resting units are
/// `resting` ([`RestingLabels::of_shapes`]): an incoming group that would tip at a small tilt
/// is loose unless it carries a label that rests that way on a part of the same label in a
/// parent (a chair's back on its seat), so that only configurations no parent has are
/// refused (a shelf's side board standing on a shelf top).
pub fn check_validity_among(
    offspring: &Offspring,
    params: &ValidityParams,
    resting: &RestingLabels,
) -> Option<Rejection> {
    check_validity_from(offspring, None, params, resting)
}

/// [`check_validity_among`] that also knows the receiving parent (`target`, the shape
/// [`crate::Lineage::target`] names), so that it can tell a part the exchange left severed
/// ([`Rejection::Severed`], [`severed_parts`]). The generation checks every offspring so.
pub fn check_validity_from(
    offspring: &Offspring,
    target: Option<&Shape>,
    params: &ValidityParams,
    resting: &RestingLabels,
) -> Option<Rejection> {
    let target = target.map(PartMeshes::new);
    check_validity_meshes(
        offspring,
        &PartMeshes::new(&offspring.shape),
        target.as_ref(),
        params,
        resting,
    )
}

/// [`check_validity_from`] on part meshes the caller holds: `meshes` of the offspring's
/// shape (which the tests of [`fame_func::check`] then reuse) and `target`'s of the receiving
/// parent (shared by every crossover of a generation).
pub(crate) fn check_validity_meshes(
    offspring: &Offspring,
    meshes: &PartMeshes<'_>,
    target: Option<&PartMeshes<'_>>,
    params: &ValidityParams,
    resting: &RestingLabels,
) -> Option<Rejection> {
    let shape = &offspring.shape;
    let incoming = incoming_indices(offspring);
    let margin = params.overlap_margin_fraction * shape.diagonal();
    for &i in &incoming {
        for j in 0..shape.parts.len() {
            if !incoming.contains(&j) && meshes.deep_overlap(i, j, margin, params.overlap_share) {
                return Some(Rejection::Intersecting);
            }
        }
    }
    if !attached_and_connected(meshes, params) {
        return Some(Rejection::Disconnected);
    }
    if let Some(target) = target
        && params.min_kept_contact > 0.0
        && !severed_in(meshes, &incoming, offspring, target, params).is_empty()
    {
        return Some(Rejection::Severed);
    }
    if params.min_tipping_ratio > 0.0 {
        let tolerance = params.attach_fraction * shape.diagonal();
        for group in attached_groups(meshes, &incoming, tolerance) {
            let loose = resting_on_top(
                meshes,
                &group,
                tolerance,
                &params.stability,
                params.min_tipping_ratio,
            )
            .is_some_and(|(_, touched)| !resting.allows(shape, &group, &touched));
            if loose {
                return Some(Rejection::Loose);
            }
        }
    }
    if !fame_geom::stability(shape, &params.stability).stable {
        return Some(Rejection::Unstable);
    }
    None
}

/// The (resting label, supporting label) pairs of the tippy units that rest on top of other
/// parts in a set of shapes (the parents of a generation): what [`check_validity_among`]
/// lets an incoming group do. A chair gives (`leaning`, `sitting`): its back stands on its
/// seat, held by its joint, not by its footprint.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RestingLabels {
    pairs: BTreeSet<(Label, Label)>,
}

impl RestingLabels {
    /// The pairs of `shapes`' units ([`fame_graph::RelationGraph::units`] under `groups`)
    /// whose [`tipping_ratio`] is below [`ValidityParams::min_tipping_ratio`]. A shape whose
    /// relation graph cannot be built contributes nothing.
    pub fn of_shapes(shapes: &[Shape], params: &ValidityParams, groups: &GroupParams) -> Self {
        let mut pairs = BTreeSet::new();
        for shape in shapes {
            let Ok(graph) = fame_graph::RelationGraph::from_shape(shape) else {
                continue;
            };
            let meshes = PartMeshes::new(shape);
            let tolerance = params.attach_fraction * shape.diagonal();
            for unit in graph.units(groups) {
                let group: Vec<usize> = unit.iter().collect();
                let Some((_, touched)) = resting_on_top(
                    &meshes,
                    &group,
                    tolerance,
                    &params.stability,
                    params.min_tipping_ratio,
                ) else {
                    continue;
                };
                for a in labels_of(shape, &group) {
                    for b in labels_of(shape, &touched) {
                        pairs.insert((a.clone(), b.clone()));
                    }
                }
            }
        }
        RestingLabels { pairs }
    }

    /// The pairs, (resting label, supporting label), in order.
    pub fn pairs(&self) -> impl Iterator<Item = &(Label, Label)> + '_ {
        self.pairs.iter()
    }

    /// Whether a group (`group`, indices into `shape`) resting on `touched` does what a
    /// parent does: one of its labels rests on one of theirs in a parent.
    fn allows(&self, shape: &Shape, group: &[usize], touched: &[usize]) -> bool {
        let below = labels_of(shape, touched);
        labels_of(shape, group).iter().any(|a| {
            below
                .iter()
                .any(|b| self.pairs.contains(&(a.clone(), b.clone())))
        })
    }
}

/// A part that an exchange left severed ([`severed_parts`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeveredPart {
    /// The part's id (the same in the receiving parent and in the offspring).
    pub part: fame_geom::PartId,
    /// Its surface samples within the attach distance of the removed group, in the parent.
    pub held: usize,
    /// Its surface samples within the attach distance of the incoming parts, in the
    /// offspring.
    pub kept: usize,
}

/// The parts of the offspring that the exchange left severed: parts of the receiving
/// parent `target` that rested against the removed group with at least
/// [`ValidityParams::min_severed_samples`] surface samples and keep less than
/// [`ValidityParams::min_kept_contact`] of that count against the incoming parts. Empty
/// for an insertion (nothing was removed) or a `target` that is not the offspring's.
pub fn severed_parts(
    offspring: &Offspring,
    target: &Shape,
    params: &ValidityParams,
) -> Vec<SeveredPart> {
    let shape = &offspring.shape;
    let incoming = incoming_indices(offspring);
    severed_in(
        &PartMeshes::new(shape),
        &incoming,
        offspring,
        &PartMeshes::new(target),
        params,
    )
}

fn severed_in(
    meshes: &PartMeshes<'_>,
    incoming: &[usize],
    offspring: &Offspring,
    before: &PartMeshes<'_>,
    params: &ValidityParams,
) -> Vec<SeveredPart> {
    let target = before.shape();
    let lineage = &offspring.lineage;
    if lineage.operation != super::Operation::Exchange
        || lineage.removed.is_empty()
        || target.name != lineage.target
    {
        return Vec::new();
    }
    let removed: Vec<usize> = lineage
        .removed
        .iter()
        .filter_map(|name| target.parts.iter().position(|p| &p.name == name))
        .collect();
    let (tol_before, tol_after) = (
        params.attach_fraction * target.diagonal(),
        params.attach_fraction * offspring.shape.diagonal(),
    );
    let mut severed = Vec::new();
    for (i, part) in target.parts.iter().enumerate() {
        if removed.contains(&i) {
            continue;
        }
        let Some(j) = offspring.shape.part_index(part.id) else {
            continue;
        };
        if incoming.contains(&j) {
            continue;
        }
        let held = before.samples_near(i, &removed, tol_before);
        if held < params.min_severed_samples.max(1) {
            continue;
        }
        let kept = meshes.samples_near(j, incoming, tol_after);
        if (kept as f32) < params.min_kept_contact * held as f32 {
            severed.push(SeveredPart {
                part: part.id,
                held,
                kept,
            });
        }
    }
    severed
}

/// The indices in the offspring of the parts that came in.
fn incoming_indices(offspring: &Offspring) -> Vec<usize> {
    offspring
        .lineage
        .incoming_ids
        .iter()
        .filter_map(|id| offspring.shape.part_index(*id))
        .collect()
}

/// The distinct labels of the parts `parts` (indices into `shape`).
fn labels_of(shape: &Shape, parts: &[usize]) -> BTreeSet<Label> {
    parts
        .iter()
        .filter_map(|&i| shape.parts[i].label.clone())
        .collect()
}

/// Whether the offspring's relation graph is connected when only contacts whose two parts
/// really touch count (the parts come within [`ValidityParams::attach_fraction`] of the
/// diagonal of each other). Placement re-attaches the target's old contacts to the nearest
/// incoming part, which may be far away: such a contact records an intent, not a joint (the
/// authors' `hasDetachedParts` makes the same check with 0.04 of the unit frame).
fn attached_and_connected(meshes: &PartMeshes<'_>, params: &ValidityParams) -> bool {
    let shape = meshes.shape();
    let n = shape.parts.len();
    if n <= 1 {
        return n == 1;
    }
    let tolerance = params.attach_fraction * shape.diagonal();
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
        if meshes.within(a, b, tolerance) {
            parent[ra] = rb;
        }
    }
    let root = find(&mut parent, 0);
    (1..n).all(|i| find(&mut parent, i) == root)
}

/// The connected pieces of `parts` (indices), joining two parts when they come within
/// `tolerance` of each other; each piece sorted, pieces in order of their first part.
fn attached_groups(meshes: &PartMeshes<'_>, parts: &[usize], tolerance: f32) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut sorted = parts.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    for &p in &sorted {
        let joined: Vec<usize> = (0..groups.len())
            .filter(|&g| groups[g].iter().any(|&q| meshes.within(p, q, tolerance)))
            .collect();
        let mut group = vec![p];
        for &g in joined.iter().rev() {
            group.extend(groups.remove(g));
        }
        group.sort_unstable();
        groups.push(group);
    }
    groups.sort_by_key(|g| g[0]);
    groups
}

/// How far the group of parts `group` (indices into the shape) can tilt before it tips, when
/// it rests on top of the other parts: the signed distance of its centre of mass's projection
/// inside the footprint of its lowest band (fame-geom's sub-shape stability test) over the
/// centre's height above its bottom, the tangent of the tipping angle. `None` when the group
/// does not rest on top: it stands on the ground, touches nothing (a detached part, another
/// filter), touches a part that rises above its bottom (held at its side, or hanging from
/// above), or is flat (its centre lies within `tolerance` of its bottom).
pub fn tipping_ratio(
    meshes: &PartMeshes<'_>,
    group: &[usize],
    tolerance: f32,
    stability: &StabilityParams,
) -> Option<f32> {
    resting_on_top(meshes, group, tolerance, stability, f32::INFINITY).map(|(ratio, _)| ratio)
}

/// [`tipping_ratio`] and the parts the group rests on, or `None` also when the ratio is at
/// least `stop_at`: the footprint test needs no mesh, so it runs first, and only a tippy group
/// pays for the mesh queries that find what it touches.
fn resting_on_top(
    meshes: &PartMeshes<'_>,
    group: &[usize],
    tolerance: f32,
    stability: &StabilityParams,
    stop_at: f32,
) -> Option<(f32, Vec<usize>)> {
    let shape: &Shape = meshes.shape();
    let bottom = group
        .iter()
        .map(|&i| meshes.aabb(i))
        .filter(|b| !b.is_empty())
        .fold(Aabb::EMPTY, Aabb::union);
    if bottom.is_empty() {
        return None;
    }
    let ground = shape.aabb().min.z;
    if bottom.min.z <= ground + tolerance {
        return None;
    }
    let ids: Vec<fame_geom::PartId> = group.iter().map(|&i| shape.parts[i].id).collect();
    let verdict = fame_geom::stability_of(shape, &ids, stability);
    let height = verdict.center_of_mass.z - bottom.min.z;
    if height <= tolerance {
        return None;
    }
    let ratio = verdict.margin / height;
    if ratio >= stop_at {
        return None;
    }
    let mut touched = Vec::new();
    for j in (0..shape.parts.len()).filter(|j| !group.contains(j)) {
        if meshes.aabb(j).distance(&bottom) > tolerance {
            continue;
        }
        if group.iter().any(|&i| meshes.within(i, j, tolerance)) {
            if meshes.aabb(j).max.z > bottom.min.z + tolerance {
                return None;
            }
            touched.push(j);
        }
    }
    if touched.is_empty() {
        return None;
    }
    Some((ratio, touched))
}
