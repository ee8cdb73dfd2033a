//! Part-group enumeration (the paper's "Part groups", section "Evolution Setup").

use std::collections::{BTreeMap, BTreeSet, HashSet, VecDeque};
use std::fmt;

use fame_geom::{Aabb, Label, PartId, Shape};

use crate::error::Result;
use crate::graph::RelationGraph;
use crate::partset::PartSet;

/// The index of a part group in its [`Enumeration`] (in the manner of petgraph's
/// `NodeIndex`).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct GroupId(pub u32);

impl GroupId {
    /// The id as an index into [`Enumeration::groups`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for GroupId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "GroupId({})", self.0)
    }
}

impl fmt::Display for GroupId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "g{}", self.0)
    }
}

/// How a part group came about. When two rules produce the same part set, the group keeps
/// the kind of the first (in the order of this enum's variants, bar `Expanded`, which comes
/// last).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum GroupKind {
    /// The empty group, which stands for insertion.
    Null,
    /// A maximal set of adjacent parts with one label (a connected component of the
    /// same-label subgraph).
    Base,
    /// A set of symmetric parts: one symmetry group of the shape, or the union of the
    /// symmetry groups whose parts all carry one label (or are all unlabelled). May be
    /// disconnected.
    Symmetric,
    /// One part of a symmetry group on its own, so that structure can break (one arm rest).
    SingleSymmetric,
    /// A base group (of any of the kinds above) grown breadth-first with adjacent parts that
    /// are all unlabelled or all share one label.
    Expanded,
}

/// One candidate part group of a shape.
#[derive(Clone, Debug, PartialEq)]
pub struct PartGroup {
    /// Its position in [`Enumeration::groups`].
    pub id: GroupId,
    /// How it came about.
    pub kind: GroupKind,
    /// The parts, as indices into `shape.parts`.
    pub parts: PartSet,
    /// The parts' ids, in index order (ascending indices, not necessarily ascending ids).
    pub part_ids: Vec<PartId>,
    /// The labels the parts carry: at most two.
    pub labels: BTreeSet<Label>,
    /// The bounding box of the parts ([`Aabb::EMPTY`] for the null group).
    pub aabb: Aabb,
    /// The contacts between the group and the rest of the shape, as indices into
    /// `shape.contacts`, ascending.
    pub contacts: Vec<usize>,
    /// The parts outside the group that touch it.
    pub adjacent: PartSet,
    /// The labels of the parts of [`PartGroup::adjacent`], one per part in index order
    /// (`None` for an unlabelled part): the group's context, which insertion matches.
    pub adjacent_labels: Vec<Option<Label>>,
    /// The base group it was expanded from (`None` unless the kind is `Expanded`).
    pub base: Option<GroupId>,
    /// The number of breadth-first layers added to the base (0 unless `Expanded`).
    pub depth: usize,
}

impl PartGroup {
    fn new(graph: &RelationGraph, id: GroupId, kind: GroupKind, parts: PartSet) -> Self {
        let adjacent = graph.adjacent_to(&parts);
        PartGroup {
            id,
            kind,
            parts,
            part_ids: graph.ids_of(&parts).collect(),
            labels: graph.labels_of(&parts),
            aabb: graph.aabb(&parts),
            contacts: graph.boundary_contacts(&parts).collect(),
            adjacent,
            adjacent_labels: adjacent.iter().map(|i| graph.label(i).cloned()).collect(),
            base: None,
            depth: 0,
        }
    }

    /// Whether this is the null (empty) group.
    pub fn is_null(&self) -> bool {
        self.parts.is_empty()
    }

    /// The number of parts.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether the group has no part (the null group).
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// Whether a part of the group carries `label`.
    pub fn has_label(&self, label: &Label) -> bool {
        self.labels.contains(label)
    }

    /// The distinct labels of the adjacent parts.
    pub fn adjacent_label_set(&self) -> BTreeSet<Label> {
        self.adjacent_labels.iter().flatten().cloned().collect()
    }
}

/// The bounds of [`RelationGraph::enumerate_groups`].
#[derive(Clone, Debug, PartialEq)]
pub struct GroupParams {
    /// The largest number of breadth-first layers added to a base group.
    pub max_depth: usize,
    /// The largest number of new expanded groups per base group.
    pub max_groups_per_base: usize,
    /// The largest number of groups in all, the null group included.
    pub max_groups: usize,
    /// Whether to emit the null group (first, as group 0).
    pub null_group: bool,
    /// Whether the symmetry groups whose parts all carry one label (or all are unlabelled)
    /// form one more symmetric base group together, when there are two or more of them (the
    /// four legs of a chair stored as two mirror pairs; with [`GroupParams::symmetric_units`]
    /// the labelled ones are one unit already, and this adds only unlabelled unions).
    pub symmetric_unions: bool,
    /// Whether each symmetric part forms a base group on its own (structure breaking: one
    /// arm rest), even when it belongs to a larger unit. Off by default: with units, the
    /// pool then stays near the paper's size.
    pub single_symmetric: bool,
    /// Whether groups are made of *units* rather than single parts
    /// ([`RelationGraph::units`]): adjacent parts that share a label, and a small part
    /// attached to one unit only (a knob on its drawer), move together, so that no group
    /// holds a fragment a person would not swap alone. Off, every part is its own unit (the
    /// enumeration of earlier versions).
    pub units: bool,
    /// With [`GroupParams::units`]: whether *repeated copies* also move together: units of one
    /// label, with the same number of parts, whose bounding boxes have the same extents on
    /// every axis within [`GroupParams::copy_tolerance`] (the boards of a bookcase, the
    /// drawers of a chest, two dividers), the translational repetitions that a symmetry
    /// detector finds beside mirror pairs. Off, only annotated symmetric copies join.
    pub repeated_copies: bool,
    /// With [`GroupParams::repeated_copies`]: how far two extents may differ, as a fraction of
    /// the longer of the two units' longest extents.
    pub copy_tolerance: f32,
    /// With [`GroupParams::units`]: whether units of one label whose parts share a semantic
    /// name also move together, even when they differ in size and do not touch: the boards
    /// of a shelf (`shelf`), its side walls and inner dividers (`side`), the wheels of a
    /// stroller (`wheel`). The library names the *kind* of a part, so two parts of one kind
    /// and one function are what a person swaps as one. Parts without a semantic name (an
    /// imported shape's) are unaffected.
    pub semantic_units: bool,
    /// With [`GroupParams::units`]: whether the symmetric components of one label form one
    /// unit together (the four legs of a chair, annotated as a front and a back mirror pair),
    /// as the paper's symmetric base group does. Off, each mirror pair is its own unit, and
    /// their union is a symmetric group of its own ([`GroupParams::symmetric_unions`]).
    pub symmetric_units: bool,
    /// With [`GroupParams::units`]: a unit that touches exactly one other unit joins it when
    /// its bounding-box diagonal is at most this fraction of the other's (a quarter: a knob
    /// on a drawer, not a leg under a top).
    pub attachment_ratio: f32,
    /// Whether a breadth-first layer is also offered one unit at a time (besides the whole
    /// layer and its symmetric subsets). Off, a seat grows by all its legs or by a mirror pair,
    /// never by one leg of four.
    pub single_frontier_units: bool,
}

impl Default for GroupParams {
    fn default() -> Self {
        GroupParams {
            max_depth: 1,
            max_groups_per_base: 32,
            max_groups: 512,
            null_group: true,
            symmetric_unions: true,
            single_symmetric: false,
            units: true,
            attachment_ratio: 0.25,
            repeated_copies: true,
            copy_tolerance: 0.05,
            semantic_units: true,
            symmetric_units: true,
            single_frontier_units: false,
        }
    }
}

impl GroupParams {
    /// The enumeration over single parts of earlier versions: no units, two breadth-first
    /// layers offered also one part at a time, and every symmetric part alone as a base
    /// (structure breaking). It gives about five times the groups of the default (mixed4:
    /// 117 against 22; `cargo run -p fame-examples --example groups`).
    pub fn per_part() -> Self {
        GroupParams {
            max_depth: 2,
            single_symmetric: true,
            units: false,
            semantic_units: false,
            single_frontier_units: true,
            ..GroupParams::default()
        }
    }
}

/// The part groups of a shape, with what the enumeration left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Enumeration {
    /// The groups: the null group first (when asked for), then the base groups, then the
    /// expansions, base by base. `groups[i].id == GroupId(i)`. No two have the same parts.
    pub groups: Vec<PartGroup>,
    /// How many of the groups are base groups (the null group excluded).
    pub base_count: usize,
    /// Whether [`GroupParams::max_groups`] or [`GroupParams::max_groups_per_base`] cut the
    /// enumeration.
    pub truncated: bool,
    /// How many candidates were dropped because an earlier group has the same parts.
    pub duplicates: usize,
    /// How many candidate base groups were dropped because they carry more than two labels
    /// (only a symmetry group with parts of three labels can).
    pub over_label_cap: usize,
}

impl Enumeration {
    /// The number of groups.
    pub fn len(&self) -> usize {
        self.groups.len()
    }

    /// Whether there is no group at all.
    pub fn is_empty(&self) -> bool {
        self.groups.is_empty()
    }

    /// The group with id `id`.
    pub fn get(&self, id: GroupId) -> Option<&PartGroup> {
        self.groups.get(id.index())
    }

    /// The group with exactly these parts.
    pub fn find(&self, parts: &PartSet) -> Option<&PartGroup> {
        self.groups.iter().find(|g| g.parts == *parts)
    }

    /// The groups of a kind.
    pub fn of_kind(&self, kind: GroupKind) -> impl Iterator<Item = &PartGroup> + '_ {
        self.groups.iter().filter(move |g| g.kind == kind)
    }

    /// The groups that carry `label`.
    pub fn with_label<'a>(&'a self, label: &'a Label) -> impl Iterator<Item = &'a PartGroup> + 'a {
        self.groups.iter().filter(move |g| g.has_label(label))
    }
}

/// The part groups of `shape` (builds its relation graph, then
/// [`RelationGraph::enumerate_groups`]).
pub fn enumerate_groups(shape: &Shape, params: &GroupParams) -> Result<Enumeration> {
    Ok(RelationGraph::from_shape(shape)?.enumerate_groups(params))
}

/// The growing enumeration, with its de-duplication set.
struct Builder<'a> {
    graph: &'a RelationGraph,
    params: &'a GroupParams,
    out: Enumeration,
    seen: HashSet<PartSet>,
    /// Whether a group may hold the whole shape: only when the shape is a single unit (it
    /// then has no other group); otherwise exchanging it would give the donor back.
    whole_allowed: bool,
}

/// A partition of the parts into units: every group is a union of units.
struct Units {
    /// By part index: the parts of its unit (empty for an index no present part has).
    of: Vec<PartSet>,
}

impl Units {
    fn new(graph: &RelationGraph, units: &[PartSet]) -> Self {
        let mut of = vec![PartSet::EMPTY; graph.index_bound()];
        for unit in units {
            for i in *unit {
                of[i] = *unit;
            }
        }
        Units { of }
    }

    /// The union of the units that meet `set`.
    fn close(&self, set: PartSet) -> PartSet {
        set.iter().fold(PartSet::EMPTY, |a, i| a | self.of[i])
    }

    /// The units that lie in `set`, in order of their smallest part index.
    fn within(&self, set: PartSet) -> impl Iterator<Item = PartSet> + '_ {
        set.iter()
            .filter(move |&i| self.of[i].first() == Some(i) && self.of[i].is_subset(&set))
            .map(move |i| self.of[i])
    }
}

impl Builder<'_> {
    /// Adds a group unless a group has the same parts or the bound is reached; returns its
    /// id when added.
    fn push(&mut self, parts: PartSet, kind: GroupKind) -> Option<GroupId> {
        if !self.whole_allowed && parts == self.graph.parts() {
            return None;
        }
        if self.seen.contains(&parts) {
            self.out.duplicates += 1;
            return None;
        }
        if self.out.groups.len() >= self.params.max_groups {
            self.out.truncated = true;
            return None;
        }
        self.seen.insert(parts);
        let id = GroupId(self.out.groups.len() as u32);
        self.out
            .groups
            .push(PartGroup::new(self.graph, id, kind, parts));
        Some(id)
    }

    fn full(&self) -> bool {
        self.out.groups.len() >= self.params.max_groups
    }
}

impl RelationGraph {
    /// Enumerates the part groups of the shape, as the paper's "Part groups" defines them.
    ///
    /// With [`GroupParams::units`] (the default) every group below is a union of whole
    /// [units](Self::units): connected same-label parts with their symmetric copies, small
    /// attachments joined to their host. Where the text says "parts", read "units"; a
    /// symmetry group is closed to the units it touches. Without it
    /// ([`GroupParams::per_part`]), the enumeration works on single parts. Either way the
    /// whole shape is never a group, unless it is a single unit.
    ///
    /// **Base groups**, in this order: for each label (in `Label` order) the connected
    /// components of its parts ([`GroupKind::Base`]); each symmetry group of the shape, and,
    /// with [`GroupParams::symmetric_unions`], the union of the symmetry groups whose parts
    /// all share a label (or are all unlabelled), when there are two or more
    /// ([`GroupKind::Symmetric`]; these may be disconnected); with
    /// [`GroupParams::single_symmetric`], each symmetric part alone
    /// ([`GroupKind::SingleSymmetric`]). Candidates with more than two labels are dropped.
    /// Every base group is a part group by itself, and all of them are emitted (after the
    /// null group) before any expansion, so the bounds never starve a base.
    ///
    /// **Expansion**: each base group `B` then grows breadth-first, once per *class* of its
    /// neighbours (the unlabelled parts, then each label in `Label` order, skipping a label
    /// that would give the group a third one): the added parts must all belong to that class,
    /// as the paper asks ("either all unlabeled or share a same label"). Layer `k` is the set
    /// `F` of class parts adjacent to the group and not yet offered in an earlier layer; the
    /// group grows by one of these subsets of `F`, in this order: the whole `F`; each set of
    /// parts of `F` that lie in one symmetry group (symmetric parts are added together), when
    /// it is not all of `F`; each single part of `F`, when `F` has more than one. Layers stop
    /// at [`GroupParams::max_depth`]; each new set is an [`GroupKind::Expanded`] group.
    /// Since every added part touches the group, each connected component of a group
    /// contains a part of its base, so a group is connected unless its base is symmetric.
    ///
    /// Groups are de-duplicated by part set, keeping the first. The result is deterministic.
    ///
    /// The authors' code differs (reference NOTES §2): it makes one group of *all* parts of a
    /// label, adjacent or not, grows it only through unlabelled parts, replaces the base by
    /// its one maximal expansion, and adds "support" and "human" groups with three labels. We
    /// follow the paper, borrowing only the idea that parts of one label spread over mirror
    /// pairs (the four legs) form one group, restricted here to symmetric parts.
    pub fn enumerate_groups(&self, params: &GroupParams) -> Enumeration {
        let units = if params.units {
            self.units(params)
        } else {
            self.parts().iter().map(PartSet::single).collect()
        };
        let whole_allowed = units.len() <= 1;
        let units = Units::new(self, &units);
        let mut builder = Builder {
            graph: self,
            params,
            whole_allowed,
            out: Enumeration {
                groups: Vec::new(),
                base_count: 0,
                truncated: false,
                duplicates: 0,
                over_label_cap: 0,
            },
            seen: HashSet::new(),
        };
        if params.null_group {
            builder.push(PartSet::EMPTY, GroupKind::Null);
        }
        let mut bases: Vec<GroupId> = Vec::new();
        for (kind, parts) in self.base_candidates(params, &units) {
            if self.label_count(&parts) > 2 {
                builder.out.over_label_cap += 1;
                continue;
            }
            if let Some(id) = builder.push(parts, kind) {
                bases.push(id);
            }
        }
        builder.out.base_count = bases.len();
        let mut queue = VecDeque::new();
        let mut choices = Vec::new();
        for base_id in bases {
            let base = builder.out.groups[base_id.index()].parts;
            self.expand(
                &mut builder,
                &units,
                base_id,
                base,
                &mut queue,
                &mut choices,
            );
        }
        builder.out
    }

    /// The units that groups are made of (see [`GroupParams::units`]), ordered by their
    /// smallest part index; every present part is in exactly one.
    ///
    /// First the parts of each label are split into their connected components (the base
    /// groups of the paper), and components of one label whose parts are symmetric copies of
    /// each other's become one unit (the four legs of a table move together), and so do, with
    /// [`GroupParams::repeated_copies`], components of one label that are repeated copies of
    /// each other (same part count, same box extents within [`GroupParams::copy_tolerance`]:
    /// the boards of a bookcase), with [`GroupParams::semantic_units`], units of one label
    /// whose parts share a semantic name (a shelf's boards of two sizes), and, with
    /// [`GroupParams::symmetric_units`], all symmetric
    /// components of one label (a chair's front and back pairs of legs); unlabelled parts
    /// stay alone. Then a unit that touches exactly one other unit, and whose bounding-box
    /// diagonal is at most [`GroupParams::attachment_ratio`] of the other's, joins it (a knob and its drawer, a cushion and its seat frame, a wheel's hub
    /// and its wheel), unless the two would carry more than two labels or make up the whole
    /// shape. Joins are tried in unit order (labels in `Label` order, then unlabelled parts),
    /// the size and contact tests on the components, the label cap on what the join would
    /// hold; if the joins would make the whole shape one unit, none is made.
    pub fn units(&self, params: &GroupParams) -> Vec<PartSet> {
        let attachment_ratio = params.attachment_ratio;
        let mut units: Vec<PartSet> = Vec::new();
        for (_, parts) in self.label_sets() {
            units.extend(self.components(&parts));
        }
        if params.repeated_copies {
            // Repeated copies move together: each component joins the first earlier one of its
            // label that it copies (compared with that first one only, so that the tolerance
            // does not drift along a row of slightly growing boards).
            let components = std::mem::take(&mut units);
            let mut class: Vec<usize> = (0..components.len()).collect();
            for b in 0..components.len() {
                class[b] = (0..b)
                    .find(|&a| {
                        class[a] == a
                            && self.label_count(&(components[a] | components[b])) == 1
                            && self.are_copies(
                                &components[a],
                                &components[b],
                                params.copy_tolerance,
                            )
                    })
                    .unwrap_or(b);
            }
            for (b, component) in components.iter().enumerate() {
                if class[b] == b {
                    units.push(*component);
                } else {
                    let first = components[class[b]];
                    if let Some(unit) = units.iter_mut().find(|u| first.is_subset(u)) {
                        *unit |= *component;
                    }
                }
            }
        }
        if params.semantic_units {
            // Units of one label that share a semantic name move together (transitively:
            // the first join can bring in a name that a third unit shares).
            let mut joined = true;
            while joined {
                joined = false;
                'semantic: for a in 0..units.len() {
                    for b in a + 1..units.len() {
                        let shares_kind = units[a].iter().any(|i| {
                            self.semantic(i).is_some_and(|s| {
                                units[b].iter().any(|j| self.semantic(j) == Some(s))
                            })
                        });
                        if shares_kind && self.label_count(&(units[a] | units[b])) == 1 {
                            let b_parts = units.remove(b);
                            units[a] |= b_parts;
                            joined = true;
                            break 'semantic;
                        }
                    }
                }
            }
        }
        // Symmetric copies move together: components whose parts are mirrors of each other
        // and carry one label become one unit (the four legs of a table).
        let mut joined = true;
        while joined {
            joined = false;
            'outer: for a in 0..units.len() {
                for b in a + 1..units.len() {
                    let mirrored = units[a]
                        .iter()
                        .filter_map(|i| self.symmetry_of(i))
                        .any(|sym| sym.intersects(&units[b]));
                    let symmetric = |u: &PartSet| {
                        u.iter()
                            .any(|i| self.symmetry_of(i).is_some_and(|s| s.len() >= 2))
                    };
                    let both_symmetric =
                        params.symmetric_units && symmetric(&units[a]) && symmetric(&units[b]);
                    if (mirrored || both_symmetric) && self.label_count(&(units[a] | units[b])) == 1
                    {
                        let b_parts = units.remove(b);
                        units[a] |= b_parts;
                        joined = true;
                        break 'outer;
                    }
                }
            }
        }
        units.extend(self.unlabelled().iter().map(PartSet::single));
        let index_of = |units: &[PartSet], part: usize| units.iter().position(|u| u.contains(part));
        // Joins in unit order; `root[u]` is the unit that now holds `u`'s parts, `merged[r]`
        // what a root holds. The size and contact tests look at the components; the label
        // cap at what the join would hold.
        let all = self.parts();
        let mut root: Vec<usize> = (0..units.len()).collect();
        let mut merged = units.clone();
        let find = |root: &[usize], mut u: usize| {
            while root[u] != u {
                u = root[u];
            }
            u
        };
        for (u, unit) in units.iter().enumerate() {
            let touching = self.adjacent_to(unit);
            let Some(first) = touching.first() else {
                continue;
            };
            let Some(v) = index_of(&units, first) else {
                continue;
            };
            let host = units[v];
            let small =
                self.aabb(unit).diagonal() <= attachment_ratio * self.aabb(&host).diagonal();
            if !touching.is_subset(&host) || !small {
                continue;
            }
            let (ru, rv) = (find(&root, u), find(&root, v));
            if ru == rv {
                continue;
            }
            let joined = merged[ru] | merged[rv];
            if self.label_count(&joined) <= 2 {
                merged[rv] = joined;
                merged[ru] = PartSet::EMPTY;
                root[ru] = rv;
            }
        }
        if units.len() > 1 && merged.contains(&all) {
            // Everything hangs on one unit (a table top with its legs): no joins at all, or
            // the shape would have nothing to exchange.
            merged = units;
        }
        let mut out: Vec<PartSet> = merged.into_iter().filter(|u| !u.is_empty()).collect();
        out.sort_by_key(|u| u.first());
        out
    }

    /// Whether `a` and `b` are repeated copies: the same number of parts, and, part by part
    /// (sorted by extent), box extents equal on every axis within `tolerance` of the longest
    /// extent of either.
    fn are_copies(&self, a: &PartSet, b: &PartSet, tolerance: f32) -> bool {
        if a.len() != b.len() {
            return false;
        }
        let extents = |set: &PartSet| {
            let mut e: Vec<[f32; 3]> = set
                .iter()
                .map(|i| self.aabb(&PartSet::single(i)).extent().to_array())
                .collect();
            e.sort_by(|p, q| p.partial_cmp(q).unwrap_or(std::cmp::Ordering::Equal));
            e
        };
        let (ea, eb) = (extents(a), extents(b));
        let longest = ea
            .iter()
            .chain(&eb)
            .flat_map(|e| e.iter().copied())
            .fold(0.0f32, f32::max);
        let slack = tolerance * longest;
        ea.iter()
            .zip(&eb)
            .all(|(p, q)| p.iter().zip(q).all(|(x, y)| (x - y).abs() <= slack))
    }

    /// The candidate base groups, in the documented order.
    fn base_candidates(&self, params: &GroupParams, units: &Units) -> Vec<(GroupKind, PartSet)> {
        let mut candidates = Vec::new();
        for (_, parts) in self.label_sets() {
            // The units that carry the label (a unit with two labels is a candidate of both;
            // the second is a duplicate).
            candidates.extend(
                units
                    .within(units.close(parts))
                    .filter(|u| u.intersects(&parts))
                    .map(|u| (GroupKind::Base, u)),
            );
        }
        // Symmetry groups as unions of units; one that lies in a single unit adds nothing.
        let symmetric: Vec<PartSet> = self
            .symmetry_groups()
            .filter(|s| s.len() >= 2)
            .map(|s| units.close(s))
            .filter(|s| units.within(*s).nth(1).is_some())
            .collect();
        candidates.extend(symmetric.iter().map(|&s| (GroupKind::Symmetric, s)));
        if params.symmetric_unions {
            // The symmetry groups as unions of units, each once (a unit may hold a whole
            // mirror pair).
            let mut closed: Vec<PartSet> = Vec::new();
            for set in self.symmetry_groups().filter(|s| s.len() >= 2) {
                let set = units.close(set);
                if !closed.contains(&set) {
                    closed.push(set);
                }
            }
            // `None` (unlabelled) sorts first, then labels in `Label` order.
            let mut by_class: BTreeMap<Option<&Label>, (usize, PartSet)> = BTreeMap::new();
            for set in &closed {
                let mut classes = set.iter().map(|i| self.label(i));
                let Some(first) = classes.next() else {
                    continue;
                };
                if classes.all(|c| c == first) {
                    let entry = by_class.entry(first).or_insert((0, PartSet::EMPTY));
                    entry.0 += 1;
                    entry.1 |= *set;
                }
            }
            candidates.extend(
                by_class
                    .into_values()
                    .filter(|(n, _)| *n >= 2)
                    .map(|(_, s)| (GroupKind::Symmetric, s)),
            );
        }
        if params.single_symmetric {
            // Structure breaking takes one part of a symmetry group, even out of its unit
            // (one leg of a mirror pair).
            let all: PartSet = self
                .symmetry_groups()
                .filter(|s| s.len() >= 2)
                .fold(PartSet::EMPTY, |a, s| a | s);
            candidates.extend(
                all.iter()
                    .map(|i| (GroupKind::SingleSymmetric, PartSet::single(i))),
            );
        }
        candidates
    }

    /// The breadth-first expansions of one base group.
    fn expand(
        &self,
        builder: &mut Builder<'_>,
        units: &Units,
        base_id: GroupId,
        base: PartSet,
        queue: &mut VecDeque<(PartSet, PartSet, usize)>,
        choices: &mut Vec<PartSet>,
    ) {
        let params = builder.params;
        if params.max_depth == 0 {
            return;
        }
        let neighbours = self.adjacent_to(&base);
        // A class is a set of whole units: the unlabelled ones, or those carrying a label.
        let unlabelled_units: PartSet = units
            .within(units.close(self.unlabelled()))
            .filter(|u| u.is_subset(&self.unlabelled()))
            .fold(PartSet::EMPTY, |a, u| a | u);
        let mut classes: Vec<PartSet> = Vec::new();
        if neighbours.intersects(&unlabelled_units) {
            classes.push(unlabelled_units);
        }
        for (_, parts) in self.label_sets() {
            let class = units.close(parts);
            let touching = neighbours & class;
            if let Some(one) = touching.first()
                && self.label_count(&(base | units.close(PartSet::single(one)))) <= 2
            {
                classes.push(class);
            }
        }
        let mut added = 0usize;
        for class in classes {
            queue.clear();
            queue.push_back((base, base, 0));
            while let Some((group, offered, depth)) = queue.pop_front() {
                if depth >= params.max_depth {
                    continue;
                }
                let frontier = units.close(self.adjacent_to(&group) & class) - offered;
                if frontier.is_empty() {
                    continue;
                }
                let offered = offered | frontier;
                self.frontier_choices(frontier, units, params, choices);
                for &choice in choices.iter() {
                    let grown = group | choice;
                    if self.label_count(&grown) > 2
                        || (!builder.whole_allowed && grown == self.parts())
                    {
                        continue;
                    }
                    if builder.seen.contains(&grown) {
                        builder.out.duplicates += 1;
                        continue;
                    }
                    // A bound only counts as cutting the enumeration when a new group is
                    // refused.
                    if added >= params.max_groups_per_base || builder.full() {
                        builder.out.truncated = true;
                        return;
                    }
                    if let Some(id) = builder.push(grown, GroupKind::Expanded) {
                        let group = &mut builder.out.groups[id.index()];
                        group.base = Some(base_id);
                        group.depth = depth + 1;
                        added += 1;
                        queue.push_back((grown, offered, depth + 1));
                    }
                }
            }
        }
    }

    /// The subsets of a breadth-first layer to add, in the documented order, de-duplicated.
    fn frontier_choices(
        &self,
        frontier: PartSet,
        units: &Units,
        params: &GroupParams,
        choices: &mut Vec<PartSet>,
    ) {
        choices.clear();
        choices.push(frontier);
        let mut covered = PartSet::EMPTY;
        for i in frontier {
            if covered.contains(i) {
                continue;
            }
            if let Some(symmetric) = self.symmetry_of(i) {
                let mirrored = units.close(symmetric) & frontier;
                covered |= mirrored;
                if units.within(mirrored).nth(1).is_some() && mirrored != frontier {
                    choices.push(mirrored);
                }
            }
        }
        if params.single_frontier_units && units.within(frontier).nth(1).is_some() {
            choices.extend(units.within(frontier));
        }
    }
}
