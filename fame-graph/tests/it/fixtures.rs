//! The part groups of the fixture shapes, group by group.

use fame_geom::{Label, PartId, Shape, testutil};
use fame_graph::{GroupId, GroupKind, GroupParams, PartSet, RelationGraph, enumerate_groups};

use crate::render_all;

/// Enumerates part by part ([`GroupParams::per_part`]) and compares the rendered groups, in
/// order.
fn check(shape: &Shape, expect: &[&str]) {
    check_with(shape, &GroupParams::per_part(), expect);
}

fn check_with(shape: &Shape, params: &GroupParams, expect: &[&str]) {
    let groups = enumerate_groups(shape, params).unwrap();
    let got = render_all(shape, &groups);
    assert_eq!(got, expect, "groups of {}:\n{}", shape.name, got.join("\n"));
    assert!(!groups.truncated);
    for (i, group) in groups.groups.iter().enumerate() {
        assert_eq!(group.id, GroupId(i as u32));
    }
    println!(
        "{}: {} groups ({} base)",
        shape.name,
        groups.len(),
        groups.base_count
    );
}

#[test]
fn box_chair_groups() {
    // Labels: seat `sitting`, back `leaning`, four legs `support` (mirror pairs FL/FR and
    // BL/BR). The legs touch only the seat, so the same-label components are the back, the
    // seat and each leg alone; the pairs and their union are the symmetric bases; single legs
    // duplicate the per-leg components. Expansions: the back takes the seat (a `sitting`
    // neighbour); the seat takes the back (duplicate of back+seat) or, in the `support`
    // class, all legs, each mirror pair, each single leg. A leg (or pair, or all four) grows
    // only into the seat, which duplicates a seat expansion. Nothing holds three labels, so
    // seat+back+legs is not a group. Total: 18 with the null group.
    let chair = testutil::box_chair();
    check(
        &chair,
        &[
            "Null: ",
            "Base: back",
            "Base: seat",
            "Base: leg_front_left",
            "Base: leg_front_right",
            "Base: leg_back_left",
            "Base: leg_back_right",
            "Symmetric: leg_front_left+leg_front_right",
            "Symmetric: leg_back_left+leg_back_right",
            "Symmetric: leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: seat+back",
            "Expanded: seat+leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: seat+leg_front_left+leg_front_right",
            "Expanded: seat+leg_back_left+leg_back_right",
            "Expanded: seat+leg_front_left",
            "Expanded: seat+leg_front_right",
            "Expanded: seat+leg_back_left",
            "Expanded: seat+leg_back_right",
        ],
    );
    let groups = enumerate_groups(&chair, &GroupParams::per_part()).unwrap();
    assert_eq!(groups.base_count, 9);
    // The four single-leg SingleSymmetric candidates and back+seat from the seat's side.
    assert!(groups.duplicates >= 5, "{}", groups.duplicates);
    let seat_back = groups
        .groups
        .iter()
        .find(|g| g.part_ids == [PartId(0), PartId(1)])
        .unwrap();
    assert_eq!(seat_back.base, Some(GroupId(1)));
    assert_eq!(seat_back.depth, 1);
    // Its context: the four legs, each `support`, through the four leg contacts.
    assert_eq!(seat_back.adjacent_labels, vec![Some(Label::SUPPORT); 4]);
    assert_eq!(seat_back.contacts, [0, 1, 2, 3]);
    assert_eq!(seat_back.labels.len(), 2);
    assert!((seat_back.aabb.max.z - 0.9).abs() < 1e-6 && (seat_back.aabb.min.z - 0.4).abs() < 1e-6);
}

#[test]
fn box_table_groups() {
    // Top `placement`, four `support` legs in two mirror pairs: as for the chair without a
    // back, except that the top with all four legs is the whole table, which is no part
    // group. Total: 15.
    let table = testutil::box_table();
    check(
        &table,
        &[
            "Null: ",
            "Base: top",
            "Base: leg_front_left",
            "Base: leg_front_right",
            "Base: leg_back_left",
            "Base: leg_back_right",
            "Symmetric: leg_front_left+leg_front_right",
            "Symmetric: leg_back_left+leg_back_right",
            "Symmetric: leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: top+leg_front_left+leg_front_right",
            "Expanded: top+leg_back_left+leg_back_right",
            "Expanded: top+leg_front_left",
            "Expanded: top+leg_front_right",
            "Expanded: top+leg_back_left",
            "Expanded: top+leg_back_right",
        ],
    );
}

#[test]
fn box_cart_groups() {
    // Basket `storage` on an unlabelled frame, handle `holding` on the basket, four `rolling`
    // wheels under the frame (pairs 0/2 and 1/3). Labels in order holding < rolling <
    // storage. The handle grows into the basket; each wheel (pair, all four) into the frame,
    // the only unlabelled part, and no further since the frame's other neighbours are
    // labelled with another class; the basket grows into the frame (unlabelled class) or
    // the handle (duplicate). Unlabelled and labelled parts are never added together, so
    // basket+frame+wheels is not a group. Total: 19.
    let cart = testutil::box_cart();
    check(
        &cart,
        &[
            "Null: ",
            "Base: handle",
            "Base: wheel_0",
            "Base: wheel_1",
            "Base: wheel_2",
            "Base: wheel_3",
            "Base: basket",
            "Symmetric: wheel_0+wheel_2",
            "Symmetric: wheel_1+wheel_3",
            "Symmetric: wheel_0+wheel_1+wheel_2+wheel_3",
            "Expanded: basket+handle",
            "Expanded: frame+wheel_0",
            "Expanded: frame+wheel_1",
            "Expanded: frame+wheel_2",
            "Expanded: frame+wheel_3",
            "Expanded: basket+frame",
            "Expanded: frame+wheel_0+wheel_2",
            "Expanded: frame+wheel_1+wheel_3",
            "Expanded: frame+wheel_0+wheel_1+wheel_2+wheel_3",
        ],
    );
    let groups = enumerate_groups(&cart, &GroupParams::per_part()).unwrap();
    let wheels = groups.find(&PartSet::from_indices([3, 4, 5, 6])).unwrap();
    // Context for insertion: the wheels touch the frame four times.
    assert_eq!(wheels.adjacent_labels, [None]);
    assert_eq!(wheels.contacts, [0, 1, 2, 3]);
}

#[test]
fn deeper_search_reaches_second_layer() {
    // Relabel the cart's basket as unlabelled: the frame and the basket are then one
    // unlabelled region, and a wheel reaches the basket only in the second layer.
    let mut cart = testutil::box_cart();
    cart.parts[0].label = None;
    let shallow = GroupParams {
        max_depth: 1,
        ..GroupParams::per_part()
    };
    let graph = RelationGraph::from_shape(&cart).unwrap();
    let wheel_frame_basket = PartSet::from_indices([0, 1, 3]);
    assert!(
        graph
            .enumerate_groups(&shallow)
            .find(&wheel_frame_basket)
            .is_none()
    );
    let deep = graph.enumerate_groups(&GroupParams::per_part());
    let group = deep.find(&wheel_frame_basket).unwrap();
    assert_eq!((group.kind, group.depth), (GroupKind::Expanded, 2));
}

#[test]
fn bounds_truncate_and_options_drop_groups() {
    let chair = testutil::box_chair();
    let graph = RelationGraph::from_shape(&chair).unwrap();
    let tight = graph.enumerate_groups(&GroupParams {
        max_groups: 5,
        ..GroupParams::per_part()
    });
    assert_eq!(tight.len(), 5);
    assert!(tight.truncated);
    let per_base = graph.enumerate_groups(&GroupParams {
        max_groups_per_base: 2,
        ..GroupParams::per_part()
    });
    assert!(per_base.truncated);
    // The seat's expansions are cut after two (back+seat, a duplicate, does not count); the
    // single legs then make seat+leg themselves.
    let seat = GroupId(2);
    assert_eq!(
        per_base
            .groups
            .iter()
            .filter(|g| g.base == Some(seat))
            .count(),
        2
    );
    assert_eq!(per_base.of_kind(GroupKind::Expanded).count(), 8);
    // The bounds report a cut only when a new group is refused: the chair has 18 groups, the
    // seat base 7 new expansions.
    let exact = |max_groups, max_groups_per_base| {
        let params = GroupParams {
            max_groups,
            max_groups_per_base,
            ..GroupParams::per_part()
        };
        let groups = graph.enumerate_groups(&params);
        (groups.len(), groups.truncated)
    };
    assert_eq!(exact(18, 32), (18, false));
    assert_eq!(exact(17, 32), (17, true));
    assert_eq!(exact(512, 7), (18, false));
    assert!(exact(512, 6).1);
    let bare = graph.enumerate_groups(&GroupParams {
        null_group: false,
        symmetric_unions: false,
        single_symmetric: false,
        max_depth: 0,
        ..GroupParams::per_part()
    });
    assert!(!bare.truncated);
    assert_eq!(bare.len(), 8, "back, seat, four legs, two mirror pairs");
    assert!(
        bare.groups
            .iter()
            .all(|g| !g.is_null() && g.kind != GroupKind::Expanded)
    );
}

#[test]
fn label_queries_on_groups() {
    let chair = testutil::box_chair();
    let groups = enumerate_groups(&chair, &GroupParams::per_part()).unwrap();
    // Groups with `leaning`: the back alone and back+seat.
    assert_eq!(groups.with_label(&Label::LEANING).count(), 2);
    let null = groups.get(GroupId(0)).unwrap();
    assert!(null.is_null() && null.contacts.is_empty() && null.adjacent.is_empty());
    let back = groups.get(GroupId(1)).unwrap();
    assert_eq!(
        back.adjacent_label_set().into_iter().collect::<Vec<_>>(),
        [Label::SITTING]
    );
}

/// The default enumeration works on units: the four legs (two mirror pairs of one label)
/// move together, the whole shape is never a group, and one layer is offered whole.
#[test]
fn default_groups_are_made_of_units() {
    // The legs touch only the seat; the two mirror pairs of `support` are one unit, as the
    // paper's symmetric base group. Seat, back and legs are the bases; the seat grows by its
    // back or by the legs; the back by the seat and the legs by the seat (duplicates). Six
    // with the null group, against 18 part by part.
    check_with(
        &testutil::box_chair(),
        &GroupParams::default(),
        &[
            "Null: ",
            "Base: back",
            "Base: seat",
            "Base: leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: seat+back",
            "Expanded: seat+leg_front_left+leg_front_right+leg_back_left+leg_back_right",
        ],
    );
    // Without symmetric units and copies (the legs are equal boxes) each mirror pair is a
    // unit, and their union a symmetric group.
    check_with(
        &testutil::box_chair(),
        &GroupParams {
            symmetric_units: false,
            repeated_copies: false,
            ..GroupParams::default()
        },
        &[
            "Null: ",
            "Base: back",
            "Base: seat",
            "Base: leg_front_left+leg_front_right",
            "Base: leg_back_left+leg_back_right",
            "Symmetric: leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: seat+back",
            "Expanded: seat+leg_front_left+leg_front_right+leg_back_left+leg_back_right",
            "Expanded: seat+leg_front_left+leg_front_right",
            "Expanded: seat+leg_back_left+leg_back_right",
        ],
    );
}

fn shelf() -> Shape {
    fame_geom::io::read_glb(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/library/shelf/shelf_shelves.glb"),
    )
    .unwrap()
}

fn unit_names(shape: &Shape, params: &GroupParams) -> Vec<Vec<String>> {
    RelationGraph::from_shape(shape)
        .unwrap()
        .units(params)
        .iter()
        .map(|u| u.iter().map(|i| shape.parts[i].name.clone()).collect())
        .collect()
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Repeated copies of one label move together: the bookcase's top and bottom boards (0.79 ×
/// 0.39 × 0.04 each), its two dividers, its drawer and two boxes (0.34 × 0.36 × 0.345); the
/// middle board (0.71 × 0.39 × 0.015) is no copy of the others and stays alone (semantic
/// units, which would join it, are off here).
#[test]
fn repeated_copies_form_one_unit() {
    let shelf = shelf();
    let copies = GroupParams {
        semantic_units: false,
        ..GroupParams::default()
    };
    let units = unit_names(&shelf, &copies);
    for unit in [
        names(&["top", "bottom"]),
        names(&["shelf"]),
        names(&["side_right", "side_left"]),
        names(&["divider_lower", "divider_upper"]),
    ] {
        assert!(units.contains(&unit), "{unit:?} in {units:?}");
    }
    // Without them, each board and divider is its own unit.
    let apart = unit_names(
        &shelf,
        &GroupParams {
            repeated_copies: false,
            ..copies.clone()
        },
    );
    for unit in [
        names(&["top"]),
        names(&["bottom"]),
        names(&["divider_lower"]),
        names(&["divider_upper"]),
    ] {
        assert!(apart.contains(&unit), "{unit:?} in {apart:?}");
    }
    // A tolerance of zero joins only exact copies: the dividers (0.347 and 0.346 high) part.
    let exact = unit_names(
        &shelf,
        &GroupParams {
            copy_tolerance: 0.0,
            ..copies
        },
    );
    assert!(exact.contains(&names(&["top", "bottom"])), "{exact:?}");
    assert!(exact.contains(&names(&["divider_lower"])), "{exact:?}");
}

/// Units of one label whose parts share a semantic name move together: the shelf's three
/// boards (`top`, and `shelf` twice, though the middle one is thinner and shorter) and its
/// four upright boards (`side`: two walls and two dividers that do not touch them). Parts
/// without semantic names are not joined.
#[test]
fn semantic_kinds_form_one_unit() {
    let shelf = shelf();
    let units = unit_names(&shelf, &GroupParams::default());
    for unit in [
        names(&["top", "bottom", "shelf"]),
        names(&["side_right", "side_left", "divider_lower", "divider_upper"]),
    ] {
        assert!(units.contains(&unit), "{unit:?} in {units:?}");
    }
    assert_eq!(units.len(), 3, "{units:?}");
    let mut unnamed = shelf.clone();
    for part in &mut unnamed.parts {
        part.semantic = None;
    }
    let units = unit_names(&unnamed, &GroupParams::default());
    assert!(units.contains(&names(&["shelf"])), "{units:?}");
    assert!(
        units.contains(&names(&["divider_lower", "divider_upper"])),
        "{units:?}"
    );
    // A shared name does not join across labels: a `shelf` board relabelled as storage
    // stays out of the placement unit.
    let mut relabelled = shelf.clone();
    let middle = relabelled
        .parts
        .iter_mut()
        .find(|p| p.name == "shelf")
        .unwrap();
    middle.label = Some(fame_geom::Label::STORAGE);
    let units = unit_names(&relabelled, &GroupParams::default());
    assert!(units.contains(&names(&["top", "bottom"])), "{units:?}");
}

/// A small part that touches one unit only joins it (a knob on its drawer); one that is
/// not small (a leg under a top), or that would make the whole shape one unit, does not.
#[test]
fn small_attachments_join_their_unit() {
    let shelf = shelf();
    // Each knob touches only the storage unit (the drawer and its two copies) and joins it.
    let units = unit_names(&shelf, &GroupParams::default());
    assert!(
        units.contains(&names(&[
            "drawer",
            "box_left",
            "box_right",
            "knob_left",
            "knob_right"
        ])),
        "{units:?}"
    );
    // Without copies (and semantic units, which join the drawer and the boxes as well), each
    // knob joins its own box.
    let apart = unit_names(
        &shelf,
        &GroupParams {
            repeated_copies: false,
            semantic_units: false,
            ..GroupParams::default()
        },
    );
    assert!(
        apart.contains(&names(&["box_left", "knob_left"])),
        "{apart:?}"
    );
    assert!(apart.contains(&names(&["drawer"])), "{apart:?}");
    // Every part is in exactly one unit.
    let mut all: Vec<String> = units.concat();
    all.sort();
    let mut parts: Vec<String> = shelf.parts.iter().map(|p| p.name.clone()).collect();
    parts.sort();
    assert_eq!(all, parts);
    // The table's legs do not join its top even when the size bound allows it: they would
    // make the whole table one unit. The top, and the legs.
    let table = testutil::box_table();
    let units = RelationGraph::from_shape(&table)
        .unwrap()
        .units(&GroupParams {
            attachment_ratio: 0.99,
            ..GroupParams::default()
        });
    assert_eq!(units.len(), 2, "{units:?}");
    assert!(
        units
            .iter()
            .any(|u| u.len() == 1 && table.parts[u.first().unwrap()].name == "top")
    );
}
