//! The relation graph of a shape and connectivity queries over subsets of its parts.

use std::collections::BTreeSet;

use fame_geom::{Aabb, Label, PartId, Semantic, Shape};
use petgraph::stable_graph::{EdgeIndex, NodeIndex, StableUnGraph};
use petgraph::visit::{EdgeRef, IntoEdgeReferences};

use crate::error::{GraphError, Result};
use crate::partset::PartSet;

/// The relation graph of the paper's "Shape representation": a node per part and an edge
/// between two parts that share at least one contact point.
///
/// The petgraph [`StableUnGraph`] (see [`RelationGraph::graph`]) has node weight [`PartId`]
/// and edge weight the indices, in `shape.contacts`, of the contacts the two parts share
/// (ascending). Node `i` is part `shape.parts[i]` when the graph is built, and node indices
/// stay valid when parts are removed with [`RelationGraph::remove_parts`].
///
/// Beside the petgraph graph, it caches per part index the adjacency as a [`PartSet`], the
/// label, the semantic name, the bounding box and the symmetry group, so that connectivity queries
/// ([`RelationGraph::is_connected`], [`RelationGraph::components`],
/// [`RelationGraph::adjacent_to`]) are bit-parallel and allocation-free, and so that
/// [`RelationGraph::enumerate_groups`] needs nothing else.
///
/// After a crossover changes the shape, call [`RelationGraph::rebuild`]: it redoes the graph
/// from the shape, reusing the allocations. Rebuilding is linear in parts + contacts plus one
/// pass over the mesh vertices for the bounding boxes (a few microseconds for box-like
/// shapes, see the `groups` bench); an incremental update would have to renumber part
/// indices anyway, since exchange removes and appends parts.
#[derive(Clone, Debug)]
pub struct RelationGraph {
    shape_name: String,
    graph: StableUnGraph<PartId, Vec<usize>>,
    /// By part index: the node, the id, the neighbours, the label, the semantic name, the box,
    /// the symmetry group.
    nodes: Vec<NodeIndex>,
    ids: Vec<PartId>,
    adjacency: Vec<PartSet>,
    labels: Vec<Option<Label>>,
    semantics: Vec<Option<Semantic>>,
    boxes: Vec<Aabb>,
    symmetry_of: Vec<Option<usize>>,
    /// `(id, index)` sorted by id, for lookups.
    by_id: Vec<(PartId, usize)>,
    /// The parts still present (all of them unless [`RelationGraph::remove_parts`] ran).
    present: PartSet,
    /// Per distinct label in `Label` order: the parts carrying it.
    label_sets: Vec<(Label, PartSet)>,
    unlabelled: PartSet,
    /// Per symmetry group of the shape: its parts.
    symmetry: Vec<PartSet>,
    /// Per contact of the shape: the part indices of its two ends.
    contact_ends: Vec<[u8; 2]>,
}

impl RelationGraph {
    /// Builds the relation graph of `shape`.
    ///
    /// Errors when the shape has more than [`PartSet::CAPACITY`] parts, two parts with one
    /// id, a contact or symmetry group naming an unknown part, or a contact joining a part to
    /// itself. (A part listed in two symmetry groups, which [`Shape::validate`] refuses, is
    /// kept in the first.)
    pub fn from_shape(shape: &Shape) -> Result<Self> {
        let mut graph = RelationGraph {
            shape_name: String::new(),
            graph: StableUnGraph::default(),
            nodes: Vec::new(),
            ids: Vec::new(),
            adjacency: Vec::new(),
            labels: Vec::new(),
            semantics: Vec::new(),
            boxes: Vec::new(),
            symmetry_of: Vec::new(),
            by_id: Vec::new(),
            present: PartSet::EMPTY,
            label_sets: Vec::new(),
            unlabelled: PartSet::EMPTY,
            symmetry: Vec::new(),
            contact_ends: Vec::new(),
        };
        graph.rebuild(shape)?;
        Ok(graph)
    }

    /// Rebuilds the graph from `shape` (after an exchange or insertion changed it), reusing
    /// the allocations. On error the graph is left empty.
    pub fn rebuild(&mut self, shape: &Shape) -> Result<()> {
        self.clear();
        let result = self.fill(shape);
        if result.is_err() {
            self.clear();
        }
        result
    }

    fn clear(&mut self) {
        self.shape_name.clear();
        self.graph.clear();
        self.nodes.clear();
        self.ids.clear();
        self.adjacency.clear();
        self.labels.clear();
        self.semantics.clear();
        self.boxes.clear();
        self.symmetry_of.clear();
        self.by_id.clear();
        self.present = PartSet::EMPTY;
        self.label_sets.clear();
        self.unlabelled = PartSet::EMPTY;
        self.symmetry.clear();
        self.contact_ends.clear();
    }

    fn fill(&mut self, shape: &Shape) -> Result<()> {
        self.shape_name.push_str(&shape.name);
        let n_parts = shape.parts.len();
        if n_parts > PartSet::CAPACITY {
            return Err(GraphError::TooManyParts {
                shape: shape.name.clone(),
                parts: n_parts,
                capacity: PartSet::CAPACITY,
            });
        }
        for (part_idx, part) in shape.parts.iter().enumerate() {
            self.nodes.push(self.graph.add_node(part.id));
            self.ids.push(part.id);
            self.by_id.push((part.id, part_idx));
            self.labels.push(part.label.clone());
            self.semantics.push(part.semantic.clone());
            self.boxes.push(part.aabb());
            self.adjacency.push(PartSet::EMPTY);
            self.symmetry_of.push(None);
            match &part.label {
                Some(label) => match self.label_sets.binary_search_by(|(l, _)| l.cmp(label)) {
                    Ok(pos) => {
                        self.label_sets[pos].1.insert(part_idx);
                    }
                    Err(pos) => self
                        .label_sets
                        .insert(pos, (label.clone(), PartSet::single(part_idx))),
                },
                None => {
                    self.unlabelled.insert(part_idx);
                }
            }
        }
        self.present = PartSet::first_n(n_parts);
        self.by_id.sort_unstable();
        if let Some(pair) = self.by_id.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(GraphError::DuplicatePart {
                shape: shape.name.clone(),
                part: pair[0].0,
            });
        }
        for (contact_idx, contact) in shape.contacts.iter().enumerate() {
            let what = || format!("contact {contact_idx}");
            let a = self.require(contact.parts[0], what)?;
            let b = self.require(contact.parts[1], what)?;
            if a == b {
                return Err(GraphError::SelfContact {
                    shape: shape.name.clone(),
                    contact: contact_idx,
                    part: contact.parts[0],
                });
            }
            // Indices are below the capacity (128), so they fit a byte.
            self.contact_ends.push([a as u8, b as u8]);
            self.adjacency[a].insert(b);
            self.adjacency[b].insert(a);
            match self.graph.find_edge(self.nodes[a], self.nodes[b]) {
                Some(edge) => {
                    if let Some(contacts) = self.graph.edge_weight_mut(edge) {
                        contacts.push(contact_idx);
                    }
                }
                None => {
                    self.graph
                        .add_edge(self.nodes[a], self.nodes[b], vec![contact_idx]);
                }
            }
        }
        for (group_idx, group) in shape.symmetry.iter().enumerate() {
            let mut set = PartSet::EMPTY;
            for &id in &group.parts {
                let part_idx = self.require(id, || format!("symmetry group {group_idx}"))?;
                if self.symmetry_of[part_idx].is_none() {
                    self.symmetry_of[part_idx] = Some(self.symmetry.len());
                    set.insert(part_idx);
                }
            }
            self.symmetry.push(set);
        }
        Ok(())
    }

    fn require(&self, id: PartId, what: impl FnOnce() -> String) -> Result<usize> {
        self.index_of(id).ok_or_else(|| GraphError::UnknownPart {
            shape: self.shape_name.clone(),
            what: what(),
            part: id,
        })
    }

    /// The name of the shape the graph was built from.
    pub fn shape_name(&self) -> &str {
        &self.shape_name
    }

    /// The petgraph graph: node weight the part id, edge weight the shared contacts'
    /// indices in `shape.contacts`.
    pub fn graph(&self) -> &StableUnGraph<PartId, Vec<usize>> {
        &self.graph
    }

    /// The number of parts present.
    pub fn part_count(&self) -> usize {
        self.present.len()
    }

    /// The number of edges (pairs of parts in contact).
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// The number of parts of the shape the graph was built from, removed ones included:
    /// part indices are below it.
    pub fn index_bound(&self) -> usize {
        self.ids.len()
    }

    /// Every part present.
    pub fn parts(&self) -> PartSet {
        self.present
    }

    /// The index (position in `shape.parts`) of part `id`, if present.
    pub fn index_of(&self, id: PartId) -> Option<usize> {
        let pos = self.by_id.binary_search_by(|(i, _)| i.cmp(&id)).ok()?;
        let part_idx = self.by_id[pos].1;
        self.present.contains(part_idx).then_some(part_idx)
    }

    /// The id of the part at `index`, if present.
    pub fn part_id(&self, index: usize) -> Option<PartId> {
        self.present.contains(index).then(|| self.ids[index])
    }

    /// The petgraph node of part `id`, if present.
    pub fn node(&self, id: PartId) -> Option<NodeIndex> {
        self.index_of(id).map(|i| self.nodes[i])
    }

    /// The label of the part at `index` (`None` when it is unlabelled or absent).
    pub fn label(&self, index: usize) -> Option<&Label> {
        if self.present.contains(index) {
            self.labels[index].as_ref()
        } else {
            None
        }
    }

    /// The semantic name of the part at `index` (`None` when it has none or is absent).
    pub fn semantic(&self, index: usize) -> Option<&Semantic> {
        if self.present.contains(index) {
            self.semantics[index].as_ref()
        } else {
            None
        }
    }

    /// The bounding box of the part at `index` ([`Aabb::EMPTY`] when absent).
    pub fn part_aabb(&self, index: usize) -> Aabb {
        if self.present.contains(index) {
            self.boxes[index]
        } else {
            Aabb::EMPTY
        }
    }

    /// The bounding box of the parts of `set`.
    pub fn aabb(&self, set: &PartSet) -> Aabb {
        (*set & self.present)
            .iter()
            .fold(Aabb::EMPTY, |b, i| b.union(self.boxes[i]))
    }

    /// The parts present that carry `label`.
    pub fn parts_with_label(&self, label: &Label) -> PartSet {
        match self.label_sets.binary_search_by(|(l, _)| l.cmp(label)) {
            Ok(pos) => self.label_sets[pos].1 & self.present,
            Err(_) => PartSet::EMPTY,
        }
    }

    /// The unlabelled parts present.
    pub fn unlabelled(&self) -> PartSet {
        self.unlabelled & self.present
    }

    /// The distinct labels of the parts present, in `Label` order, with their parts.
    pub fn label_sets(&self) -> impl Iterator<Item = (&Label, PartSet)> + '_ {
        self.label_sets
            .iter()
            .map(|(l, s)| (l, *s & self.present))
            .filter(|(_, s)| !s.is_empty())
    }

    /// The labels carried by the parts of `set`.
    pub fn labels_of(&self, set: &PartSet) -> BTreeSet<Label> {
        self.label_sets()
            .filter(|(_, s)| s.intersects(set))
            .map(|(l, _)| l.clone())
            .collect()
    }

    /// The number of distinct labels among the parts of `set` (allocation-free).
    pub fn label_count(&self, set: &PartSet) -> usize {
        self.label_sets().filter(|(_, s)| s.intersects(set)).count()
    }

    /// The symmetry groups as part sets, in shape order (members removed with
    /// [`RelationGraph::remove_parts`] are left out).
    pub fn symmetry_groups(&self) -> impl Iterator<Item = PartSet> + '_ {
        self.symmetry.iter().map(|s| *s & self.present)
    }

    /// The symmetry group of the part at `index` (its members present, itself included),
    /// or `None` when it has none.
    pub fn symmetry_of(&self, index: usize) -> Option<PartSet> {
        if !self.present.contains(index) {
            return None;
        }
        self.symmetry_of[index].map(|g| self.symmetry[g] & self.present)
    }

    /// The parts in contact with the part at `index`.
    pub fn adjacency(&self, index: usize) -> PartSet {
        if self.present.contains(index) {
            self.adjacency[index] & self.present
        } else {
            PartSet::EMPTY
        }
    }

    /// The parts in contact with part `id`, in index order (empty for an unknown id).
    pub fn neighbors(&self, id: PartId) -> impl Iterator<Item = PartId> + '_ {
        let set = self
            .index_of(id)
            .map_or(PartSet::EMPTY, |i| self.adjacency(i));
        set.iter().map(|i| self.ids[i])
    }

    /// The number of parts in contact with part `id` (0 for an unknown id).
    pub fn degree(&self, id: PartId) -> usize {
        self.index_of(id).map_or(0, |i| self.adjacency(i).len())
    }

    /// The edges: the two parts (smaller index first) and their shared contacts' indices.
    pub fn edges(&self) -> impl Iterator<Item = (PartId, PartId, &[usize])> + '_ {
        (&self.graph).edge_references().map(|e| {
            let (a, b) = (self.graph[e.source()], self.graph[e.target()]);
            (a, b, e.weight().as_slice())
        })
    }

    /// The indices of the contacts between parts `a` and `b` (empty when they do not touch).
    pub fn contacts_between(&self, a: PartId, b: PartId) -> &[usize] {
        let edge: Option<EdgeIndex> = match (self.node(a), self.node(b)) {
            (Some(na), Some(nb)) => self.graph.find_edge(na, nb),
            _ => None,
        };
        edge.and_then(|e| self.graph.edge_weight(e))
            .map_or(&[], |c| c.as_slice())
    }

    /// The ids of the parts of `set`, in index order.
    pub fn ids_of<'a>(&'a self, set: &PartSet) -> impl Iterator<Item = PartId> + 'a {
        (*set & self.present).iter().map(|i| self.ids[i])
    }

    /// The set of the given parts; errors on an id that is not present.
    pub fn set_of(&self, ids: &[PartId]) -> Result<PartSet> {
        let mut set = PartSet::EMPTY;
        for &id in ids {
            set.insert(self.require(id, || "the query".to_owned())?);
        }
        Ok(set)
    }

    /// Whether the parts of `set` form a connected subgraph. The empty set and single parts
    /// are connected; absent parts make a set disconnected. Bit-parallel breadth-first
    /// search, no heap allocation.
    pub fn is_connected(&self, set: &PartSet) -> bool {
        if !set.is_subset(&self.present) {
            return false;
        }
        match set.first() {
            None => true,
            Some(start) => self.component_of(start, set) == *set,
        }
    }

    /// The connected component of `set` that holds the part at `start` (empty when `start`
    /// is not in `set`). Allocation-free.
    pub fn component_of(&self, start: usize, set: &PartSet) -> PartSet {
        let within = *set & self.present;
        if !within.contains(start) {
            return PartSet::EMPTY;
        }
        let mut reached = PartSet::single(start);
        let mut frontier = reached;
        while !frontier.is_empty() {
            let mut next = PartSet::EMPTY;
            for i in frontier {
                next |= self.adjacency[i];
            }
            frontier = (next & within) - reached;
            reached |= frontier;
        }
        reached
    }

    /// The connected components of `set`, each as a part set, ordered by their smallest
    /// index. The iterator does not allocate. Use [`RelationGraph::parts`] for the whole shape.
    pub fn components(&self, set: &PartSet) -> Components<'_> {
        Components {
            graph: self,
            remaining: *set & self.present,
        }
    }

    /// The parts outside `set` that touch it.
    pub fn adjacent_to(&self, set: &PartSet) -> PartSet {
        let mut touching = PartSet::EMPTY;
        for i in *set & self.present {
            touching |= self.adjacency[i];
        }
        (touching - *set) & self.present
    }

    /// The indices (in `shape.contacts`) of the contacts between a part of `set` and a part
    /// outside it, ascending.
    pub fn boundary_contacts<'a>(&'a self, set: &PartSet) -> impl Iterator<Item = usize> + 'a {
        let set = *set & self.present;
        let present = self.present;
        self.contact_ends
            .iter()
            .enumerate()
            .filter_map(move |(c, &[a, b])| {
                let (a, b) = (a as usize, b as usize);
                let ends_present = present.contains(a) && present.contains(b);
                (ends_present && set.contains(a) != set.contains(b)).then_some(c)
            })
    }

    /// The indices of the contacts with both ends in `set`, ascending.
    pub fn internal_contacts<'a>(&'a self, set: &PartSet) -> impl Iterator<Item = usize> + 'a {
        let set = *set & self.present;
        self.contact_ends
            .iter()
            .enumerate()
            .filter_map(move |(c, &[a, b])| {
                (set.contains(a as usize) && set.contains(b as usize)).then_some(c)
            })
    }

    /// Removes the given parts from the graph (unknown ids are skipped): their nodes and
    /// edges go, the other nodes keep their indices, and part indices keep referring to the
    /// shape the graph was built from. Returns the set of parts removed.
    pub fn remove_parts(&mut self, ids: &[PartId]) -> PartSet {
        let mut removed = PartSet::EMPTY;
        for &id in ids {
            if let Some(part_idx) = self.index_of(id) {
                self.graph.remove_node(self.nodes[part_idx]);
                self.present.remove(part_idx);
                removed.insert(part_idx);
            }
        }
        removed
    }
}

/// The connected components of a part set (see [`RelationGraph::components`]).
#[derive(Clone, Debug)]
pub struct Components<'a> {
    graph: &'a RelationGraph,
    remaining: PartSet,
}

impl Iterator for Components<'_> {
    type Item = PartSet;

    fn next(&mut self) -> Option<PartSet> {
        let start = self.remaining.first()?;
        let component = self.graph.component_of(start, &self.remaining);
        self.remaining -= component;
        Some(component)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fame_geom::testutil;

    #[test]
    fn chair_graph_is_a_star_around_the_seat() {
        let chair = testutil::box_chair();
        let graph = RelationGraph::from_shape(&chair).unwrap();
        assert_eq!(graph.part_count(), 6);
        assert_eq!(graph.edge_count(), 5);
        assert_eq!(graph.degree(PartId(0)), 5);
        assert_eq!(graph.contacts_between(PartId(0), PartId(1)), &[4, 5, 6]);
        assert!(graph.is_connected(&graph.parts()));
        let legs = graph
            .set_of(&[PartId(2), PartId(3), PartId(4), PartId(5)])
            .unwrap();
        assert!(!graph.is_connected(&legs));
        assert_eq!(graph.components(&legs).count(), 4);
        assert_eq!(graph.adjacent_to(&legs), PartSet::single(0));
        assert_eq!(
            graph.boundary_contacts(&legs).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
    }

    #[test]
    fn removal_keeps_node_indices() {
        let chair = testutil::box_chair();
        let mut graph = RelationGraph::from_shape(&chair).unwrap();
        let back_node = graph.node(PartId(1)).unwrap();
        assert_eq!(graph.remove_parts(&[PartId(0)]), PartSet::single(0));
        assert_eq!(graph.node(PartId(1)), Some(back_node));
        assert_eq!(graph.node(PartId(0)), None);
        assert_eq!(graph.edge_count(), 0);
        assert_eq!(graph.components(&graph.parts()).count(), 5);
        assert_eq!(graph.boundary_contacts(&PartSet::single(1)).count(), 0);
        graph.rebuild(&chair).unwrap();
        assert_eq!(graph.edge_count(), 5);
    }

    #[test]
    fn bad_shapes_are_refused() {
        let mut chair = testutil::box_chair();
        chair.contacts[0].parts[1] = PartId(99);
        let err = RelationGraph::from_shape(&chair).unwrap_err();
        assert!(
            matches!(
                err,
                GraphError::UnknownPart {
                    part: PartId(99),
                    ..
                }
            ),
            "{err}"
        );
        let mut chair = testutil::box_chair();
        chair.parts[1].id = PartId(0);
        assert!(matches!(
            RelationGraph::from_shape(&chair),
            Err(GraphError::DuplicatePart { .. })
        ));
        let mut big = Shape::new("big");
        for i in 0..=PartSet::CAPACITY as u32 {
            big.parts.push(testutil::box_part(
                i,
                &format!("p{i}"),
                [0.0; 3],
                [1.0; 3],
                None,
            ));
        }
        assert!(matches!(
            RelationGraph::from_shape(&big),
            Err(GraphError::TooManyParts { parts: 129, .. })
        ));
    }
}
