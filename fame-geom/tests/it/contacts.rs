//! Automatic contact detection.

use std::collections::BTreeMap;

use fame_geom::math::Vector;
use fame_geom::{
    Contact, ContactParams, PartId, Shape, add_detected_contacts, detect_contacts, part_distance,
    sample_surface, testutil,
};
use proptest::prelude::*;

/// The detected contacts grouped by pair.
fn by_pair(contacts: &[Contact]) -> BTreeMap<[PartId; 2], Vec<Vector>> {
    let mut map: BTreeMap<[PartId; 2], Vec<Vector>> = BTreeMap::new();
    for c in contacts {
        map.entry(c.parts).or_default().push(c.position);
    }
    map
}

fn pair(shape: &Shape, a: &str, b: &str) -> [PartId; 2] {
    Contact::new(
        Vector::ZERO,
        shape.part_by_name(a).unwrap().id,
        shape.part_by_name(b).unwrap().id,
    )
    .parts
}

/// Every contact lies within `tol` of both its parts' surfaces.
fn check_near_both(shape: &Shape, contacts: &[Contact], tol: f32) -> Result<(), TestCaseError> {
    for c in contacts {
        for id in c.parts {
            let part = shape.part(id).unwrap();
            let single = fame_geom::Part::new(PartId(999), "probe", tiny_box(c.position));
            let d = part_distance(part, &single);
            prop_assert!(
                d <= tol * 1.001 + 1e-6,
                "contact {c:?} is {d} from {id} (tol {tol})"
            );
        }
    }
    Ok(())
}

/// A degenerate "box" at a point, to measure point-to-mesh distances with part_distance.
fn tiny_box(p: Vector) -> fame_geom::Mesh {
    fame_geom::Mesh::try_new(
        vec![p, p + Vector::X * 1e-7, p + Vector::Y * 1e-7],
        vec![[0, 1, 2]],
    )
    .unwrap()
}

#[test]
fn box_chair_adjacencies_are_found_with_four_points() {
    let mut chair = testutil::box_chair();
    chair.contacts.clear();
    let contacts = detect_contacts(&chair, &ContactParams::default());
    let pairs = by_pair(&contacts);
    let mut expected = vec![pair(&chair, "seat", "back")];
    for leg in [
        "leg_front_left",
        "leg_front_right",
        "leg_back_left",
        "leg_back_right",
    ] {
        expected.push(pair(&chair, "seat", leg));
    }
    expected.sort();
    assert_eq!(pairs.keys().copied().collect::<Vec<_>>(), expected);
    for (p, points) in &pairs {
        assert_eq!(points.len(), 4, "pair {p:?}: {points:?}");
    }
    // Leg tops: the four points are on the leg's top face (z = 0.4) inside its square.
    let leg = chair.part_by_name("leg_front_left").unwrap().aabb();
    for p in &pairs[&pair(&chair, "seat", "leg_front_left")] {
        assert!((p.z - 0.4).abs() < 1e-5);
        assert!(leg.expanded(1e-5).contains(*p), "{p:?} outside {leg:?}");
        assert!(
            p.x > 0.0 && p.x < 0.05 && p.y > 0.0 && p.y < 0.05,
            "corner not pulled in: {p:?}"
        );
    }
    // Seat and back: on z = 0.45, along the back's footprint.
    for p in &pairs[&pair(&chair, "seat", "back")] {
        assert!((p.z - 0.45).abs() < 1e-5 && p.y >= 0.45 - 1e-5, "{p:?}");
    }
    let tol = 0.01 * chair.diagonal();
    check_near_both(&chair, &contacts, tol).unwrap();
}

#[test]
fn other_fixtures() {
    // Table: four legs under the top, nothing between legs.
    let mut table = testutil::box_table();
    table.contacts.clear();
    let pairs = by_pair(&detect_contacts(&table, &ContactParams::default()));
    assert_eq!(pairs.len(), 4);
    assert!(pairs.keys().all(|p| p[0] == PartId(0)));
    // Cube: a single part has no pair.
    assert!(detect_contacts(&testutil::cube(), &ContactParams::default()).is_empty());
}

#[test]
fn edge_and_point_patterns() {
    // Two boxes sharing an edge (touching along a line) give two contacts at its ends.
    let mut shape = Shape::new("edge");
    shape.parts.push(testutil::box_part(
        0,
        "a",
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        None,
    ));
    shape.parts.push(testutil::box_part(
        1,
        "b",
        [1.0, 1.0, 0.0],
        [2.0, 2.0, 1.0],
        None,
    ));
    let contacts = detect_contacts(&shape, &ContactParams::default());
    assert_eq!(contacts.len(), 2, "{contacts:?}");
    for c in &contacts {
        assert!(
            (c.position.x - 1.0).abs() < 1e-4 && (c.position.y - 1.0).abs() < 1e-4,
            "{c:?}"
        );
    }
    assert!((contacts[0].position.z - contacts[1].position.z).abs() > 0.5);
    // Two boxes touching at a corner give one.
    let mut shape = Shape::new("corner");
    shape.parts.push(testutil::box_part(
        0,
        "a",
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        None,
    ));
    shape.parts.push(testutil::box_part(
        1,
        "b",
        [1.0, 1.0, 1.0],
        [2.0, 2.0, 2.0],
        None,
    ));
    let contacts = detect_contacts(&shape, &ContactParams::default());
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    assert!((contacts[0].position - Vector::ONE).length() < 1e-4);
    // A small gap (below the tolerance) still counts; the point is the closest-pair midpoint.
    let mut shape = Shape::new("gap");
    shape.parts.push(testutil::box_part(
        0,
        "a",
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        None,
    ));
    shape.parts.push(testutil::box_part(
        1,
        "b",
        [1.01, 1.01, 1.01],
        [2.0, 2.0, 2.0],
        None,
    ));
    let contacts = detect_contacts(&shape, &ContactParams::default());
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    assert!((contacts[0].position - Vector::splat(1.005)).length() < 1e-4);
}

#[test]
fn far_parts_get_none() {
    let mut shape = Shape::new("far");
    shape
        .parts
        .push(testutil::box_part(0, "a", [0.0; 3], [1.0; 3], None));
    shape.parts.push(testutil::box_part(
        1,
        "b",
        [1.2, 0.0, 0.0],
        [2.0, 1.0, 1.0],
        None,
    ));
    assert!(detect_contacts(&shape, &ContactParams::default()).is_empty());
    assert!((part_distance(&shape.parts[0], &shape.parts[1]) - 0.2).abs() < 1e-5);
    // A tolerance of 10 % of the diagonal reaches it.
    let wide = ContactParams {
        tolerance_fraction: 0.1,
        ..Default::default()
    };
    assert_eq!(by_pair(&detect_contacts(&shape, &wide)).len(), 1);
}

#[test]
fn given_contacts_are_kept() {
    let mut chair = testutil::box_chair();
    let seat = chair.part_by_name("seat").unwrap().id;
    let back = chair.part_by_name("back").unwrap().id;
    // Drop the leg contacts, keep the three hand-placed seat-back ones.
    chair.contacts.retain(|c| c.joins(seat, back));
    let given = chair.contacts.clone();
    let added = add_detected_contacts(&mut chair, &ContactParams::default());
    assert_eq!(added, 16);
    assert_eq!(&chair.contacts[..3], &given[..]);
    assert_eq!(
        chair
            .contacts
            .iter()
            .filter(|c| c.joins(seat, back))
            .count(),
        3
    );
    chair.validate().unwrap();
    // Running it again adds nothing.
    assert_eq!(
        add_detected_contacts(&mut chair, &ContactParams::default()),
        0
    );
}

#[test]
fn detection_is_deterministic_and_uses_samples() {
    let mut chair = testutil::box_chair();
    chair.contacts.clear();
    let a = detect_contacts(&chair, &ContactParams::default());
    let b = detect_contacts(&chair.clone(), &ContactParams::default());
    assert_eq!(a, b);
    // With surface samples the region is denser but the pattern stays.
    sample_surface(&mut chair, 2000, 5);
    let c = detect_contacts(&chair, &ContactParams::default());
    assert_eq!(c, detect_contacts(&chair, &ContactParams::default()));
    let pairs = by_pair(&c);
    assert_eq!(pairs.len(), 5);
    assert!(pairs.values().all(|v| v.len() == 4), "{pairs:?}");
    check_near_both(&chair, &c, 0.01 * chair.diagonal()).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn detected_contacts_lie_within_tolerance_of_both_parts(
        boxes in prop::collection::vec(
            ((0i32..6, 0i32..6, 0i32..6), (1i32..4, 1i32..4, 1i32..4), 0.0f32..0.02),
            2..7,
        ),
    ) {
        // Boxes on a coarse grid, so that many touch along faces, edges or corners, shrunk by
        // a small random gap.
        let mut shape = Shape::new("grid");
        for (i, ((x, y, z), (w, d, h), gap)) in boxes.iter().enumerate() {
            let min = [*x as f32 * 0.5 + gap, *y as f32 * 0.5 + gap, *z as f32 * 0.5 + gap];
            let max = [min[0] + *w as f32 * 0.5 - gap, min[1] + *d as f32 * 0.5 - gap, min[2] + *h as f32 * 0.5 - gap];
            shape.parts.push(testutil::box_part(i as u32, &format!("b{i}"), min, max, None));
        }
        let params = ContactParams::default();
        let contacts = detect_contacts(&shape, &params);
        let tol = params.tolerance_fraction * shape.diagonal();
        check_near_both(&shape, &contacts, tol)?;
        // Pairs with contacts are exactly the pairs within the tolerance.
        let pairs = by_pair(&contacts);
        for i in 0..shape.parts.len() {
            for j in i + 1..shape.parts.len() {
                let d = part_distance(&shape.parts[i], &shape.parts[j]);
                let has = pairs.contains_key(&[shape.parts[i].id, shape.parts[j].id]);
                if d < tol * 0.999 {
                    prop_assert!(has, "pair {i} {j} at {d} < {tol} has no contact");
                } else if d > tol * 1.001 {
                    prop_assert!(!has, "pair {i} {j} at {d} > {tol} has contacts");
                }
                // Boxes that touch at a corner, along an edge or over a face meet at 1, 2 or
                // 4 points. Boxes the grid lets interpenetrate (a volume in common) have no
                // such count: their contacts are checked above only.
                let (a, b) = (shape.parts[i].aabb(), shape.parts[j].aabb());
                let inside = (0..3).all(|k| a.max[k].min(b.max[k]) - a.min[k].max(b.min[k]) > 1e-4);
                if has && !inside {
                    let n = pairs[&[shape.parts[i].id, shape.parts[j].id]].len();
                    prop_assert!(n == 1 || n == 2 || n == 4, "pair {i} {j}: {n} contacts");
                }
            }
        }
    }
}
