//! Properties of connectivity queries and group enumeration on random shapes.

use std::collections::{HashSet, VecDeque};

use fame_geom::{Contact, Label, PartId, Shape, SymmetryGroup, math::Vector, testutil};
use fame_graph::{GroupKind, GroupParams, PartSet, RelationGraph};
use proptest::prelude::*;

const LABELS: [Option<Label>; 5] = [
    None,
    Some(Label::SUPPORT),
    Some(Label::SITTING),
    Some(Label::LEANING),
    Some(Label::ROLLING),
];

/// A random shape: `labels.len()` unit boxes in a row with ids in descending, sparse order
/// (so that ids and indices differ), the given contacts (self-contacts skipped) and the
/// given symmetry pairs (pairs reusing a part skipped).
fn build(labels: &[u8], contacts: &[(usize, usize)], pairs: &[(usize, usize)]) -> Shape {
    let n = labels.len();
    let id = |i: usize| PartId(3 * (n - i) as u32 + 7);
    let mut shape = Shape::new("random");
    for (i, &label) in labels.iter().enumerate() {
        let x = i as f32;
        let label = LABELS[label as usize % LABELS.len()].clone();
        shape.parts.push(testutil::box_part(
            id(i).0,
            &format!("p{i}"),
            [x, 0.0, 0.0],
            [x + 1.0, 1.0, 1.0],
            label,
        ));
    }
    for &(a, b) in contacts {
        let (a, b) = (a % n, b % n);
        if a != b {
            shape.contacts.push(Contact::new(
                Vector::new(a as f32, b as f32, 0.5),
                id(a),
                id(b),
            ));
        }
    }
    let mut used = HashSet::new();
    for &(a, b) in pairs {
        let (a, b) = (a % n, b % n);
        if a != b && !used.contains(&a) && !used.contains(&b) {
            used.extend([a, b]);
            shape.symmetry.push(SymmetryGroup::new([id(a), id(b)]));
        }
    }
    shape.validate().unwrap();
    shape
}

fn shapes() -> impl Strategy<Value = Shape> {
    (1usize..=12).prop_flat_map(|n| {
        (
            prop::collection::vec(0u8..5, n),
            prop::collection::vec((0..n, 0..n), 0..=2 * n),
            prop::collection::vec((0..n, 0..n), 0..=3),
        )
            .prop_map(|(labels, contacts, pairs)| build(&labels, &contacts, &pairs))
    })
}

/// The reference: adjacency as `Vec<Vec<bool>>` from the contacts, by part index.
fn reference_adjacency(shape: &Shape) -> Vec<Vec<bool>> {
    let n = shape.parts.len();
    let mut adjacency = vec![vec![false; n]; n];
    for contact in &shape.contacts {
        let a = shape.part_index(contact.parts[0]).unwrap();
        let b = shape.part_index(contact.parts[1]).unwrap();
        adjacency[a][b] = true;
        adjacency[b][a] = true;
    }
    adjacency
}

/// The reference connectivity: a plain BFS over `Vec<bool>`.
fn reference_connected(adjacency: &[Vec<bool>], member: &[bool]) -> bool {
    let Some(start) = member.iter().position(|&m| m) else {
        return true;
    };
    let mut seen = vec![false; member.len()];
    seen[start] = true;
    let mut queue = VecDeque::from([start]);
    while let Some(i) = queue.pop_front() {
        for j in 0..member.len() {
            if member[j] && adjacency[i][j] && !seen[j] {
                seen[j] = true;
                queue.push_back(j);
            }
        }
    }
    member.iter().zip(&seen).all(|(m, s)| !m || *s)
}

fn subset(mask: u64, n: usize) -> (PartSet, Vec<bool>) {
    let member: Vec<bool> = (0..n).map(|i| mask >> i & 1 == 1).collect();
    (PartSet::from_indices((0..n).filter(|&i| member[i])), member)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn connectivity_matches_reference_bfs(shape in shapes(), masks in prop::collection::vec(any::<u64>(), 8)) {
        let graph = RelationGraph::from_shape(&shape).unwrap();
        let adjacency = reference_adjacency(&shape);
        let n = shape.parts.len();
        for mask in masks {
            let (set, member) = subset(mask, n);
            prop_assert_eq!(graph.is_connected(&set), reference_connected(&adjacency, &member));
            // The components partition the set, each connected, none touching another.
            let components: Vec<PartSet> = graph.components(&set).collect();
            prop_assert_eq!(components.iter().fold(PartSet::EMPTY, |a, c| a | *c), set);
            prop_assert_eq!(components.iter().map(|c| c.len()).sum::<usize>(), set.len());
            for c in &components {
                prop_assert!(graph.is_connected(c));
                prop_assert!(!graph.adjacent_to(c).intersects(&set));
            }
            // adjacent_to and boundary_contacts against brute force.
            let adjacent: PartSet = (0..n).filter(|&j| !member[j] && (0..n).any(|i| member[i] && adjacency[i][j])).collect();
            prop_assert_eq!(graph.adjacent_to(&set), adjacent);
            let boundary: Vec<usize> = shape.contacts.iter().enumerate().filter(|(_, c)| {
                let a = shape.part_index(c.parts[0]).unwrap();
                let b = shape.part_index(c.parts[1]).unwrap();
                member[a] != member[b]
            }).map(|(k, _)| k).collect();
            prop_assert_eq!(graph.boundary_contacts(&set).collect::<Vec<_>>(), boundary);
        }
        // Graph bookkeeping: ids round-trip, degrees match the reference.
        for (i, part) in shape.parts.iter().enumerate() {
            prop_assert_eq!(graph.index_of(part.id), Some(i));
            prop_assert_eq!(graph.part_id(i), Some(part.id));
            prop_assert_eq!(graph.degree(part.id), adjacency[i].iter().filter(|&&a| a).count());
        }
    }

    #[test]
    fn groups_obey_the_paper_rules(shape in shapes()) {
        let graph = RelationGraph::from_shape(&shape).unwrap();
        let params = GroupParams::per_part();
        let groups = graph.enumerate_groups(&params);
        // Deterministic, also from a fresh graph of a clone.
        prop_assert_eq!(&groups, &graph.enumerate_groups(&params));
        prop_assert_eq!(&groups, &RelationGraph::from_shape(&shape.clone()).unwrap().enumerate_groups(&params));
        // De-duplicated; the null group first.
        let distinct: HashSet<PartSet> = groups.groups.iter().map(|g| g.parts).collect();
        prop_assert_eq!(distinct.len(), groups.len());
        prop_assert_eq!(groups.groups[0].kind, GroupKind::Null);
        for (i, group) in groups.groups.iter().enumerate() {
            prop_assert_eq!(group.id.index(), i);
            prop_assert!(group.labels.len() <= 2, "{:?}", group);
            prop_assert_eq!(&group.labels, &graph.labels_of(&group.parts));
            prop_assert_eq!(&group.part_ids, &graph.ids_of(&group.parts).collect::<Vec<_>>());
            prop_assert_eq!(group.adjacent_labels.len(), group.adjacent.len());
            prop_assert_eq!(group.is_null(), group.kind == GroupKind::Null);
            // Connected, or each component holds a part whose whole symmetry group is in.
            if !graph.is_connected(&group.parts) {
                for component in graph.components(&group.parts) {
                    let anchored = component.iter().any(|p| {
                        graph.symmetry_of(p).is_some_and(|s| s.is_subset(&group.parts))
                    });
                    prop_assert!(anchored, "component {:?} of {:?}", component, group);
                }
            }
            // Expanded parts are all unlabelled or all share one label.
            if group.kind == GroupKind::Expanded {
                let base = &groups.groups[group.base.unwrap().index()];
                prop_assert!(base.parts.is_subset(&group.parts) && base.parts != group.parts);
                prop_assert!(group.depth >= 1 && group.depth <= params.max_depth);
                let added = group.parts - base.parts;
                let first = graph.label(added.first().unwrap());
                prop_assert!(added.iter().all(|p| graph.label(p) == first), "{:?}", group);
            } else {
                prop_assert!(group.base.is_none() && group.depth == 0);
            }
        }
        prop_assert!(groups.len() <= params.max_groups);
        // Every labelled part is in a group (base groups are never starved at these sizes).
        for (i, part) in shape.parts.iter().enumerate() {
            if part.label.is_some() {
                prop_assert!(groups.groups.iter().any(|g| g.parts.contains(i)), "part {}", part.name);
            }
        }
    }
}

proptest! {
    /// The default enumeration over units: units partition the parts, every group is a union
    /// of units, none is the whole shape, at most two labels each, de-duplicated, and every
    /// labelled part is in a group.
    #[test]
    fn default_groups_are_unions_of_units(shape in shapes()) {
        let graph = RelationGraph::from_shape(&shape).unwrap();
        let params = GroupParams::default();
        let units = graph.units(&params);
        let mut covered = PartSet::EMPTY;
        for unit in &units {
            prop_assert!(!unit.is_empty() && !unit.intersects(&covered), "{:?}", units);
            covered |= *unit;
        }
        prop_assert_eq!(covered, graph.parts());
        let groups = graph.enumerate_groups(&params);
        prop_assert_eq!(&groups, &graph.enumerate_groups(&params));
        let distinct: HashSet<PartSet> = groups.groups.iter().map(|g| g.parts).collect();
        prop_assert_eq!(distinct.len(), groups.len());
        for group in &groups.groups {
            prop_assert!(group.labels.len() <= 2, "{:?}", group);
            prop_assert!(group.parts != graph.parts() || units.len() == 1, "{:?}", group);
            for unit in &units {
                prop_assert!(
                    unit.is_subset(&group.parts) || !unit.intersects(&group.parts),
                    "{:?} cuts unit {:?}", group, unit
                );
            }
        }
        for (i, part) in shape.parts.iter().enumerate() {
            if part.label.is_some() {
                prop_assert!(groups.groups.iter().any(|g| g.parts.contains(i)), "part {}", part.name);
            }
        }
    }
}

#[test]
fn a_symmetry_group_with_three_labels_is_dropped() {
    let mut shape = build(&[1, 2, 3], &[(0, 1), (1, 2)], &[]);
    shape.symmetry.push(SymmetryGroup::new(shape.part_ids()));
    let groups = RelationGraph::from_shape(&shape)
        .unwrap()
        .enumerate_groups(&GroupParams::per_part());
    assert_eq!(groups.over_label_cap, 1);
    assert!(groups.groups.iter().all(|g| g.labels.len() <= 2));
}
