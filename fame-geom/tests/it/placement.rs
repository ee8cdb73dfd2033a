//! Part-group exchange and insertion.

use fame_geom::math::{Real, Vector};
use fame_geom::testutil::{box_cart, box_chair, box_part, box_table};
use fame_geom::{
    Aabb, Category, Contact, ExchangeParams, GeomError, InsertParams, Label, PartId, PartTransform,
    PlacementMode, Sample, Shape, exchange, insert, insertion_site, place_exchange,
};
use proptest::prelude::*;

fn ids(raw: &[u32]) -> Vec<PartId> {
    raw.iter().map(|&i| PartId(i)).collect()
}

/// The box of offspring part `id`.
fn aabb(shape: &Shape, id: PartId) -> Aabb {
    shape.part(id).expect("part exists").aabb()
}

fn new_id(new_ids: &[(PartId, PartId)], donor_id: u32) -> PartId {
    new_ids
        .iter()
        .find(|(d, _)| *d == PartId(donor_id))
        .expect("donor id mapped")
        .1
}

fn close(a: Vector, b: Vector, tolerance: Real) -> bool {
    (a - b).abs().max_element() <= tolerance
}

/// Gives every part samples at its mesh vertices (normal +Z), to check they move with it.
fn with_samples(mut shape: Shape) -> Shape {
    for part in &mut shape.parts {
        part.samples = part
            .mesh
            .vertices()
            .iter()
            .map(|&position| Sample {
                position,
                normal: Vector::Z,
                triangle: 0,
            })
            .collect();
    }
    shape
}

#[test]
fn chair_legs_go_under_the_table_top() {
    let table = box_table();
    let chair = box_chair();
    let params = ExchangeParams::default();
    let out = exchange(
        &table,
        &ids(&[1, 2, 3, 4]),
        &chair,
        &ids(&[2, 3, 4, 5]),
        &params,
    )
    .unwrap();
    assert_eq!(out.placement.mode, PlacementMode::Refined);
    let tolerance = params.revert_fraction * table.diagonal();
    let top = aabb(&out.shape, PartId(0));
    assert_eq!(out.new_ids.len(), 4);
    for &(_, id) in &out.new_ids {
        let leg = aabb(&out.shape, id);
        assert!(
            (leg.max.z - top.min.z).abs() < tolerance,
            "leg top {} vs underside {}",
            leg.max.z,
            top.min.z
        );
        assert!(leg.min.z.abs() < 1e-3, "leg min z {}", leg.min.z);
        assert!(leg.min.x >= top.min.x - tolerance && leg.max.x <= top.max.x + tolerance);
        assert!(leg.min.y >= top.min.y - tolerance && leg.max.y <= top.max.y + tolerance);
        // Re-attached to the top, at the underside.
        let contact = out
            .shape
            .contacts
            .iter()
            .find(|c| c.joins(id, PartId(0)))
            .expect("leg touches top");
        assert!((contact.position.z - top.min.z).abs() < tolerance);
    }
    // Every matched contact pair coincides.
    for m in &out.placement.matches {
        assert!(m.residual <= tolerance, "{m:?}");
    }
    // The four legs span the top's footprint, not the chair's.
    let legs = out
        .new_ids
        .iter()
        .fold(Aabb::EMPTY, |b, &(_, id)| b.union(aabb(&out.shape, id)));
    assert!(legs.extent().x > 1.0 && legs.extent().y > 0.6, "{legs:?}");
}

#[test]
fn exchanging_a_group_for_a_copy_of_itself_is_the_identity() {
    let chair = box_chair();
    for group in [vec![2, 3, 4, 5], vec![1], vec![0, 1]] {
        let group = ids(&group);
        let out = exchange(
            &chair,
            &group,
            &chair.clone(),
            &group,
            &ExchangeParams::default(),
        )
        .unwrap();
        let t = out.placement.transform;
        assert!(
            close(t.scale, Vector::ONE, 1e-5) && close(t.translation, Vector::ZERO, 1e-5),
            "{t:?}"
        );
        for &(old, new) in &out.new_ids {
            let (a, b) = (aabb(&chair, old), aabb(&out.shape, new));
            assert!(
                close(a.min, b.min, 1e-5) && close(a.max, b.max, 1e-5),
                "{a:?} vs {b:?}"
            );
            assert_eq!(
                chair.part(old).unwrap().name,
                out.shape.part(new).unwrap().name
            );
        }
        assert!(out.placement.restored.is_empty());
        assert_eq!(
            out.shape.contacts.len(),
            chair.contacts.len(),
            "group {group:?}"
        );
        assert_eq!(out.shape.symmetry.len(), chair.symmetry.len());
    }
}

/// A base with a bar on it; the bar touches the base at the given x positions.
fn bar_on_base(name: &str, contact_x: &[Real]) -> Shape {
    let mut shape = Shape::new(name);
    shape.categories = vec![Category::BENCH];
    shape
        .parts
        .push(box_part(0, "base", [0.0, 0.0, 0.0], [1.0, 1.0, 0.1], None));
    shape
        .parts
        .push(box_part(1, "bar", [0.0, 0.4, 0.1], [1.0, 0.6, 0.2], None));
    for &x in contact_x {
        shape
            .contacts
            .push(Contact::new(Vector::new(x, 0.5, 0.1), PartId(0), PartId(1)));
    }
    shape
}

#[test]
fn contacts_that_cannot_be_aligned_revert_to_the_initial_alignment() {
    let target = bar_on_base("target", &[0.0, 0.9, 1.0]);
    let donor = bar_on_base("donor", &[0.0, 0.1, 1.0]);
    let params = ExchangeParams::default();
    let out = exchange(&target, &ids(&[1]), &donor, &ids(&[1]), &params).unwrap();
    assert_eq!(out.placement.mode, PlacementMode::Initial);
    assert!(out.placement.refined_max_residual > params.revert_fraction * target.diagonal());
    // The initial alignment of identical boxes is the identity.
    let bar = aabb(&out.shape, out.new_ids[0].1);
    assert!(
        close(bar.min, Vector::new(0.0, 0.4, 0.1), 1e-5)
            && close(bar.max, Vector::new(1.0, 0.6, 0.2), 1e-5)
    );
    // Contacts are re-attached at their old positions.
    let positions: Vec<Vector> = out.shape.contacts.iter().map(|c| c.position).collect();
    let old: Vec<Vector> = target.contacts.iter().map(|c| c.position).collect();
    assert_eq!(positions, old);
    // The same contacts on both sides refine exactly.
    let same = place_exchange(&target, &ids(&[1]), &target, &ids(&[1]), &params).unwrap();
    assert_eq!(same.mode, PlacementMode::Refined);
}

/// A frame (id 0) under a labelled part (1) beside an unlabelled one (2), both unit cubes at
/// z ∈ [1, 2], touching the frame at four points whose z spread is `2 · half_z`.
fn stretch_fixture(name: &str, half_z: Real) -> Shape {
    let mut shape = Shape::new(name);
    shape.categories = vec![Category::SHELF];
    shape.parts.push(box_part(
        0,
        "frame",
        [-1.0, 0.0, 0.0],
        [3.0, 1.0, 0.1],
        None,
    ));
    shape.parts.push(box_part(
        1,
        "board",
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 2.0],
        Some(Label::PLACEMENT),
    ));
    shape
        .parts
        .push(box_part(2, "block", [1.0, 0.0, 1.0], [2.0, 1.0, 2.0], None));
    for (x, part, dz) in [(0.0, 1, -1.0), (2.0, 2, -1.0), (0.5, 1, 1.0), (1.5, 2, 1.0)] {
        let z = 1.5 + dz * half_z;
        shape.contacts.push(Contact::new(
            Vector::new(x, 0.5, z),
            PartId(0),
            PartId(part),
        ));
    }
    shape
}

#[test]
fn proportions_of_labelled_parts_are_restored_beyond_the_factor() {
    let donor = stretch_fixture("donor", 0.5);
    let group = ids(&[1, 2]);
    // Stretch 4 along z: the labelled board is restored, the unlabelled block is not.
    let target = stretch_fixture("target", 2.0);
    let out = exchange(&target, &group, &donor, &group, &ExchangeParams::default()).unwrap();
    assert_eq!(out.placement.mode, PlacementMode::Refined);
    assert!(
        (out.placement.transform.scale.z - 4.0).abs() < 1e-4,
        "{:?}",
        out.placement.transform
    );
    assert_eq!(out.placement.restored, ids(&[1]));
    let board = aabb(&out.shape, new_id(&out.new_ids, 1)).extent();
    let block = aabb(&out.shape, new_id(&out.new_ids, 2)).extent();
    assert!((board.z / board.x - 1.0).abs() < 1e-4, "{board:?}");
    assert!((block.z / block.x - 4.0).abs() < 1e-4, "{block:?}");
    // The restore keeps the board's box centre (up to the offspring's final shift onto
    // the ground).
    let unrestored = out
        .placement
        .transform
        .apply_aabb(&donor.part(PartId(1)).unwrap().aabb());
    assert!(close(
        aabb(&out.shape, new_id(&out.new_ids, 1)).center(),
        unrestored.center() + Vector::new(0.0, 0.0, out.ground_shift),
        1e-4
    ));
    assert_eq!(out.shape.aabb().min.z, 0.0);
    // Stretch 2.5: below the factor, nothing is restored.
    let target = stretch_fixture("target", 1.25);
    let out = exchange(&target, &group, &donor, &group, &ExchangeParams::default()).unwrap();
    assert!(out.placement.restored.is_empty());
    let board = aabb(&out.shape, new_id(&out.new_ids, 1)).extent();
    assert!((board.z / board.x - 2.5).abs() < 1e-4, "{board:?}");
}

/// A low, wide bench: a 2 × 0.6 top on four short legs (0.3 tall), contacts at the leg tops.
fn low_wide_bench() -> Shape {
    let mut shape = Shape::new("low_wide_bench");
    shape.categories = vec![Category::BENCH];
    shape.parts.push(box_part(
        0,
        "top",
        [0.0, 0.0, 0.3],
        [2.0, 0.6, 0.35],
        Some(Label::SITTING),
    ));
    for (i, (x, y)) in [(0.0, 0.0), (1.9, 0.0), (0.0, 0.5), (1.9, 0.5)]
        .into_iter()
        .enumerate()
    {
        let id = 1 + i as u32;
        shape.parts.push(box_part(
            id,
            &format!("leg_{i}"),
            [x, y, 0.0],
            [x + 0.1, y + 0.1, 0.3],
            Some(Label::SUPPORT),
        ));
        shape.contacts.push(Contact::new(
            Vector::new(x + 0.05, y + 0.05, 0.3),
            PartId(id),
            PartId(0),
        ));
    }
    shape
}

#[test]
fn restored_parts_stay_attached_where_they_meet_the_rest() {
    // The bench's legs under the chair's seat: x shrinks by 4 while z grows, so the labelled
    // legs' z scale is restored (factor > 3). They must still meet the seat.
    let chair = box_chair();
    let bench = low_wide_bench();
    let out = exchange(
        &chair,
        &ids(&[2, 3, 4, 5]),
        &bench,
        &ids(&[1, 2, 3, 4]),
        &ExchangeParams::default(),
    )
    .unwrap();
    assert_eq!(out.placement.restored.len(), 4, "{:?}", out.placement);
    let seat = aabb(&out.shape, PartId(0));
    let tolerance = 0.01 * out.shape.diagonal();
    for leg in 1..=4 {
        let leg_box = aabb(&out.shape, new_id(&out.new_ids, leg));
        assert!(
            (leg_box.max.z - seat.min.z).abs() < tolerance,
            "leg {leg} {leg_box:?} under seat {seat:?}"
        );
        assert!(
            leg_box.min.z.abs() < tolerance,
            "leg {leg} {leg_box:?} on the ground"
        );
    }
    assert_eq!(out.shape.aabb().min.z, 0.0);
    assert!(fame_geom::is_stable(&out.shape));
}

#[test]
fn offspring_validates_merges_categories_and_moves_samples() {
    let chair = with_samples(box_chair());
    let table = with_samples(box_table());
    // The table's legs replace the chair's back: their names collide with the chair's legs.
    let out = exchange(
        &chair,
        &ids(&[1]),
        &table,
        &ids(&[1, 2, 3, 4]),
        &ExchangeParams::default(),
    )
    .unwrap();
    out.shape.validate().unwrap();
    assert_eq!(out.shape.name, "box_chair+box_table");
    assert_eq!(out.shape.categories, vec![Category::CHAIR, Category::TABLE]);
    assert!(out.shape.part(PartId(1)).is_none());
    assert_eq!(out.shape.parts.len(), chair.parts.len() - 1 + 4);
    for &(old, new) in &out.new_ids {
        assert!(new.0 >= chair.next_part_id().0);
        let source = table.part(old).unwrap();
        let part = out.shape.part(new).unwrap();
        assert_eq!(part.origin.as_deref(), Some("box_table"));
        assert_eq!(part.name, format!("{}_2", source.name));
        let transform: PartTransform = *out.placement.part_transform(old).unwrap();
        assert_eq!(part.samples.len(), source.samples.len());
        for (s, t) in source.samples.iter().zip(&part.samples) {
            assert!(close(transform.apply(s.position), t.position, 1e-5));
        }
        let b = part.aabb();
        assert!(
            part.samples
                .iter()
                .all(|s| b.expanded(1e-5).contains(s.position))
        );
    }
    // The table's symmetry pairs come along with new ids.
    let new: Vec<PartId> = out.new_ids.iter().map(|(_, n)| *n).collect();
    assert_eq!(
        out.shape
            .symmetry
            .iter()
            .filter(|g| g.parts.iter().all(|p| new.contains(p)))
            .count(),
        2
    );
    // The back's contacts with the seat are re-attached to new parts.
    assert!(
        out.shape
            .contacts
            .iter()
            .filter(|c| c.involves(PartId(0)))
            .any(|c| new.iter().any(|&n| c.involves(n)))
    );
    // Custom name.
    let params = ExchangeParams {
        name: Some("child".into()),
        ..Default::default()
    };
    let named = exchange(&chair, &ids(&[1]), &table, &ids(&[0]), &params).unwrap();
    assert_eq!(named.shape.name, "child");
}

#[test]
fn bad_arguments_are_errors_not_panics() {
    let chair = box_chair();
    let table = box_table();
    let params = ExchangeParams::default();
    let missing = |r: Result<_, GeomError>| matches!(r, Err(GeomError::MissingPart { .. }));
    let invalid = |r: Result<_, GeomError>| matches!(r, Err(GeomError::InvalidArgument { .. }));
    assert!(missing(
        exchange(&table, &ids(&[99]), &chair, &ids(&[2]), &params).map(|_| ())
    ));
    assert!(missing(
        exchange(&table, &ids(&[1]), &chair, &ids(&[2, 77]), &params).map(|_| ())
    ));
    assert!(missing(
        place_exchange(&table, &ids(&[1]), &chair, &ids(&[42]), &params).map(|_| ())
    ));
    assert!(invalid(
        exchange(&table, &ids(&[1]), &chair, &[], &params).map(|_| ())
    ));
    match exchange(&table, &[], &chair, &ids(&[2]), &params) {
        Err(GeomError::InvalidArgument { message, .. }) => {
            assert!(message.contains("insert"), "{message}")
        }
        other => panic!("expected an InvalidArgument error, got {other:?}"),
    }
    let nan = ExchangeParams {
        revert_fraction: Real::NAN,
        ..Default::default()
    };
    assert!(invalid(
        exchange(&table, &ids(&[1]), &chair, &ids(&[2]), &nan).map(|_| ())
    ));
    let insert_params = InsertParams::default();
    assert!(missing(
        insert(&chair, &table, &ids(&[9]), &insert_params).map(|_| ())
    ));
    assert!(invalid(
        insert(&chair, &table, &[], &insert_params).map(|_| ())
    ));
    assert!(missing(
        insertion_site(&chair, &table, &ids(&[0, 9]), &insert_params).map(|_| ())
    ));
}

/// A stool on wheels: seat (`sitting`, id 0), four legs (`support`, 1–4) and a wheel
/// (`rolling`, 5–8) under each leg, touching it.
fn wheeled_stool() -> Shape {
    let mut shape = Shape::new("wheeled_stool");
    shape.categories = vec![Category::STOOL];
    shape.parts.push(box_part(
        0,
        "seat",
        [0.0, 0.0, 0.5],
        [0.6, 0.6, 0.55],
        Some(Label::SITTING),
    ));
    let corners = [(0.0, 0.0), (0.55, 0.0), (0.0, 0.55), (0.55, 0.55)];
    for (i, (x, y)) in corners.into_iter().enumerate() {
        let leg = 1 + i as u32;
        let wheel = 5 + i as u32;
        shape.parts.push(box_part(
            leg,
            &format!("leg_{i}"),
            [x, y, 0.15],
            [x + 0.05, y + 0.05, 0.5],
            Some(Label::SUPPORT),
        ));
        let (cx, cy) = (x + 0.025, y + 0.025);
        shape.parts.push(box_part(
            wheel,
            &format!("wheel_{i}"),
            [cx - 0.04, cy - 0.02, 0.0],
            [cx + 0.04, cy + 0.02, 0.15],
            Some(Label::ROLLING),
        ));
        shape.contacts.push(Contact::new(
            Vector::new(cx, cy, 0.5),
            PartId(0),
            PartId(leg),
        ));
        shape.contacts.push(Contact::new(
            Vector::new(cx, cy, 0.15),
            PartId(leg),
            PartId(wheel),
        ));
    }
    shape
}

#[test]
fn inserted_wheels_go_under_the_chair_legs() {
    let chair = box_chair();
    let stool = wheeled_stool();
    let wheels = ids(&[5, 6, 7, 8]);
    let out = insert(&chair, &stool, &wheels, &InsertParams::default()).unwrap();
    assert!(!out.fallback);
    assert!(out.site.grounded);
    assert!(out.site.occupied.is_empty(), "{:?}", out.site.occupied);
    assert_eq!(out.site.anchors, vec![(Label::SUPPORT, ids(&[2, 3, 4, 5]))]);
    assert_eq!(out.shape.categories, vec![Category::CHAIR, Category::STOOL]);
    out.shape.validate().unwrap();
    let legs: Vec<Aabb> = (2..6).map(|i| aabb(&chair, PartId(i))).collect();
    for &(_, id) in &out.new_ids {
        let wheel = aabb(&out.shape, id);
        assert!(wheel.min.z.abs() < 1e-6, "wheel min z {}", wheel.min.z);
        let bottom_distance = legs
            .iter()
            .map(|leg| {
                let bottom = Vector::new(leg.center().x, leg.center().y, leg.min.z);
                (wheel.center() - bottom).truncate().length()
            })
            .fold(Real::INFINITY, Real::min);
        assert!(
            bottom_distance < 0.1,
            "wheel {wheel:?} is {bottom_distance} from the nearest leg bottom"
        );
        // Each wheel touches a chair leg.
        assert!(
            out.shape
                .contacts
                .iter()
                .any(|c| c.involves(id) && (2..6).any(|l| c.involves(PartId(l))))
        );
    }
    // The site alone agrees with the insertion.
    let site = insertion_site(&chair, &stool, &wheels, &InsertParams::default()).unwrap();
    assert_eq!(site, out.site);
}

#[test]
fn cart_wheels_without_labelled_neighbours_fall_back_to_box_coordinates() {
    let chair = box_chair();
    let cart = box_cart();
    let out = insert(&chair, &cart, &ids(&[3, 4, 5, 6]), &InsertParams::default()).unwrap();
    assert!(out.fallback && out.site.fallback);
    assert!(out.site.grounded);
    out.shape.validate().unwrap();
    let wheels = out
        .new_ids
        .iter()
        .fold(Aabb::EMPTY, |b, &(_, id)| b.union(aabb(&out.shape, id)));
    assert!(wheels.min.z.abs() < 1e-6);
    // Centred in the chair's box like they are centred in the cart's (x, y).
    let chair_box = chair.aabb();
    let cart_box = cart.aabb();
    let u = (cart.aabb_of(&ids(&[3, 4, 5, 6])).center() - cart_box.min) / cart_box.extent();
    let expected = chair_box.min + u * chair_box.extent();
    assert!(close(
        wheels.center().truncate().extend(0.0),
        expected.truncate().extend(0.0),
        1e-5
    ));
    // The group is connected to the chair.
    let new: Vec<PartId> = out.new_ids.iter().map(|(_, n)| *n).collect();
    assert!(
        out.shape
            .contacts
            .iter()
            .any(|c| new.contains(&c.parts[0]) != new.contains(&c.parts[1]))
    );
}

#[test]
fn inserting_a_group_where_it_already_is_reports_the_site_occupied() {
    let chair = box_chair();
    let site = insertion_site(&chair, &chair, &ids(&[0]), &InsertParams::default()).unwrap();
    assert!(!site.fallback);
    assert!(
        close(site.location, aabb(&chair, PartId(0)).center(), 1e-5),
        "{site:?}"
    );
    assert!(site.occupied.contains(&PartId(0)));
    assert!(site.residual < 1e-5);
}

fn mask_ids(mask: u32, n: u32) -> Vec<PartId> {
    (0..n)
        .filter(|i| mask & (1 << i) != 0)
        .map(PartId)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// After the refined placement every matched pair coincides within the revert threshold,
    /// or the initial alignment was kept.
    #[test]
    fn refined_contacts_coincide_or_initial_is_kept(
        scale in (0.3f32..3.0, 0.3f32..3.0, 0.3f32..3.0),
        shift in (-2.0f32..2.0, -2.0f32..2.0, -1.0f32..1.0),
        removed_mask in 1u32..32,
        incoming_mask in 1u32..64,
        donor_is_chair in any::<bool>(),
    ) {
        let target = box_table();
        let mut donor = if donor_is_chair { box_chair() } else { box_cart() };
        donor.transform(&PartTransform {
            scale: Vector::new(scale.0, scale.1, scale.2),
            translation: Vector::new(shift.0, shift.1, shift.2),
        });
        let removed = mask_ids(removed_mask, 5);
        let n_donor = donor.parts.len() as u32;
        let incoming = mask_ids(incoming_mask % (1 << n_donor.min(6)), n_donor.min(6));
        prop_assume!(!incoming.is_empty());
        let params = ExchangeParams::default();
        let out = exchange(&target, &removed, &donor, &incoming, &params).unwrap();
        let placement = &out.placement;
        prop_assert!(placement.transform.is_valid());
        if placement.mode == PlacementMode::Refined {
            let threshold = params.revert_fraction * target.diagonal();
            for m in &placement.matches {
                prop_assert!(m.residual <= threshold + 1e-4, "{:?} > {}", m, threshold);
            }
        }
        for (_, t) in &placement.part_transforms {
            prop_assert!(t.is_valid());
        }
        prop_assert_eq!(out.new_ids.len(), incoming.len());
        prop_assert_eq!(out.shape.parts.len(), target.parts.len() - removed.len() + incoming.len());
    }
}
