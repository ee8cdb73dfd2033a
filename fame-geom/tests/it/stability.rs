//! The 2D convex hull and the static stability test.

use fame_geom::math::{Vector, Vector2};
use fame_geom::{
    PartId, PartSupportCache, PartTransform, Shape, StabilityParams, SupportKind, convex_hull_2d,
    convex_hull_2d_idx, is_stable, point_in_convex_polygon, stability, stability_of, testutil,
};
use proptest::prelude::*;

fn fixtures() -> Vec<Shape> {
    vec![
        testutil::cube(),
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ]
}

fn params() -> StabilityParams {
    StabilityParams::default()
}

fn ids(shape: &Shape, names: &[&str]) -> Vec<PartId> {
    names
        .iter()
        .map(|n| shape.part_by_name(n).unwrap().id)
        .collect()
}

#[test]
fn box_fixtures_are_stable() {
    for shape in fixtures() {
        let verdict = stability(&shape, &params());
        assert!(
            verdict.stable,
            "{} should be stable: {verdict:?}",
            shape.name
        );
        assert_eq!(verdict.kind, SupportKind::Polygon, "{}", shape.name);
        assert!(verdict.margin > 0.0, "{}", shape.name);
        assert!(is_stable(&shape));
    }
}

#[test]
fn chair_support_is_the_leg_footprint() {
    let chair = testutil::box_chair();
    let verdict = stability(&chair, &params());
    // Four legs, each with four bottom vertices; the hull is the 0.5 × 0.5 square.
    assert_eq!(verdict.ground_points, 16);
    assert_eq!(verdict.support.len(), 4);
    assert!((verdict.center_of_mass - chair.center_of_mass()).length() < 1e-6);
    let com = verdict.center_of_mass.truncate();
    let expected = com.x.min(com.y).min(0.5 - com.x).min(0.5 - com.y);
    assert!(
        (verdict.margin - expected).abs() < 1e-5,
        "{} vs {expected}",
        verdict.margin
    );
}

#[test]
fn chair_without_two_legs_on_one_side_is_unstable() {
    let mut chair = testutil::box_chair();
    // Remove both back legs: the remaining front legs form a segment along y = 0..0.05,
    // while the centre of mass sits near the middle.
    let back = ids(&chair, &["leg_back_left", "leg_back_right"]);
    chair.remove_parts(&back);
    let verdict = stability(&chair, &params());
    assert!(!verdict.stable, "{verdict:?}");
    assert!(verdict.margin < 0.0);
    // Removing the two left legs likewise.
    let mut chair = testutil::box_chair();
    let left = ids(&chair, &["leg_front_left", "leg_back_left"]);
    chair.remove_parts(&left);
    assert!(!is_stable(&chair));
}

#[test]
fn degenerate_supports() {
    // One thin leg under the seat: the leg's bottom is a tiny square, so a polygon, but the
    // centre of mass is far off it.
    let chair = testutil::box_chair();
    let one = ids(&chair, &["seat", "leg_front_left"]);
    let verdict = stability_of(&chair, &one, &params());
    assert!(!verdict.stable);
    assert!(verdict.margin < 0.0);

    // A single vertex touching the ground: a point support.
    let tip = fame_geom::Mesh::try_new(
        vec![
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(-1.0, -1.0, 1.0),
            Vector::new(1.0, -1.0, 1.0),
            Vector::new(0.0, 1.0, 1.0),
        ],
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    )
    .unwrap();
    let mut cone = Shape::new("tip");
    cone.parts.push(fame_geom::Part::new(PartId(0), "tip", tip));
    let verdict = stability(&cone, &params());
    assert_eq!(verdict.kind, SupportKind::Point);
    assert_eq!(verdict.ground_points, 1);
    // The box centre is at (0, 0): exactly over the tip, so balanced.
    assert!(verdict.stable, "{verdict:?}");

    // Two knife-edge legs (zero-thickness plates) in a line: a segment support.
    let plate = |id: u32, x: f32| {
        let mesh = fame_geom::Mesh::try_new(
            vec![
                Vector::new(x, 0.0, 0.0),
                Vector::new(x + 0.1, 0.0, 0.0),
                Vector::new(x, 0.0, 0.5),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap();
        fame_geom::Part::new(PartId(id), format!("plate{id}"), mesh)
    };
    let mut bench = Shape::new("knife");
    bench.parts.push(plate(0, 0.0));
    bench.parts.push(plate(1, 1.0));
    let verdict = stability(&bench, &params());
    assert_eq!(verdict.kind, SupportKind::Segment);
    assert_eq!(verdict.support.len(), 2);
    // The centre of mass is on y = 0, over the segment: balanced.
    assert!(verdict.stable, "{verdict:?}");
    bench.parts.push(testutil::box_part(
        2,
        "weight",
        [0.4, 0.2, 0.5],
        [0.6, 0.4, 0.6],
        None,
    ));
    let verdict = stability(&bench, &params());
    assert_eq!(verdict.kind, SupportKind::Segment);
    assert!(!verdict.stable);

    // Nothing at all.
    let verdict = stability(&Shape::new("empty"), &params());
    assert_eq!(verdict.kind, SupportKind::Empty);
    assert!(!verdict.stable);
    let verdict = stability_of(&chair, &[], &params());
    assert_eq!(verdict.kind, SupportKind::Empty);
}

#[test]
fn non_finite_input_does_not_panic() {
    let mut chair = testutil::box_chair();
    chair.parts[0].transform(&PartTransform::from_translation(Vector::new(
        f32::INFINITY,
        0.0,
        0.0,
    )));
    let verdict = stability(&chair, &params());
    assert!(!verdict.stable || verdict.center_of_mass.is_finite());
    let mut chair = testutil::box_chair();
    chair.transform(&PartTransform {
        scale: Vector::splat(f32::NAN),
        translation: Vector::ZERO,
    });
    let verdict = stability(&chair, &params());
    assert!(!verdict.stable);
    let nan_params = StabilityParams {
        ground_band_fraction: f32::NAN,
    };
    assert!(!stability(&testutil::box_chair(), &nan_params).stable);
    let _ = PartSupportCache::new(&chair, &params()).stability_of(&ids(&chair, &["seat"]));
}

#[test]
fn cache_agrees_with_direct_test() {
    for shape in fixtures() {
        let cache = PartSupportCache::new(&shape, &params());
        let all: Vec<PartId> = shape.part_ids().collect();
        // Every subset of up to the first 7 parts.
        let n = all.len().min(7);
        let mut scratch = Vec::new();
        for mask in 0u32..(1 << n) {
            let subset: Vec<PartId> = (0..n)
                .filter(|i| mask & (1 << i) != 0)
                .map(|i| all[i])
                .collect();
            let direct = stability_of(&shape, &subset, &params());
            let cached = cache.stability_of(&subset);
            assert_eq!(direct, cached, "{} subset {subset:?}", shape.name);
            assert_eq!(direct.stable, cache.is_stable_with(&subset, &mut scratch));
        }
        assert_eq!(cache.min_z(all[0]), Some(shape.parts[0].aabb().min.z));
    }
}

fn point() -> impl Strategy<Value = Vector2> {
    (-10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y)| Vector2::new(x, y))
}

/// Points with many exact duplicates and collinear runs (coordinates on a coarse grid).
fn grid_point() -> impl Strategy<Value = Vector2> {
    (-4i32..4, -4i32..4).prop_map(|(x, y)| Vector2::new(x as f32 * 0.5, y as f32 * 0.5))
}

fn check_hull(points: &[Vector2]) -> Result<(), TestCaseError> {
    let hull = convex_hull_2d(points);
    let idx = convex_hull_2d_idx(points);
    prop_assert_eq!(hull.len(), idx.len());
    for (h, &i) in hull.iter().zip(&idx) {
        prop_assert_eq!(*h, points[i]);
    }
    // No duplicates.
    for i in 0..hull.len() {
        for j in 0..i {
            prop_assert_ne!(hull[i], hull[j]);
        }
    }
    // Strictly convex and counter-clockwise.
    if hull.len() >= 3 {
        for i in 0..hull.len() {
            let (a, b, c) = (
                hull[i],
                hull[(i + 1) % hull.len()],
                hull[(i + 2) % hull.len()],
            );
            let turn = (b - a).perp_dot(c - b);
            prop_assert!(turn > 0.0, "turn {turn} at {i} in {hull:?}");
        }
    }
    for p in points {
        prop_assert!(
            point_in_convex_polygon(*p, &hull, 1e-4),
            "{p:?} outside {hull:?}"
        );
    }
    if !points.is_empty() {
        prop_assert!(!hull.is_empty());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn hull_contains_all_points_and_is_convex(points in prop::collection::vec(point(), 0..40)) {
        check_hull(&points)?;
    }

    #[test]
    fn hull_of_grid_points(points in prop::collection::vec(grid_point(), 0..30)) {
        check_hull(&points)?;
    }

    #[test]
    fn hull_of_collinear_points(
        t in prop::collection::vec(-50i32..50, 1..20),
        (dx, dy) in (-7i32..7, -7i32..7),
        origin in grid_point(),
    ) {
        // Integer coordinates keep the points exactly collinear in f32.
        let dir = Vector2::new(dx as f32, dy as f32);
        let points: Vec<Vector2> = t.iter().map(|&t| origin + dir * t as f32).collect();
        let hull = convex_hull_2d(&points);
        prop_assert!(hull.len() <= 2);
        check_hull(&points)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn stability_is_invariant_under_translation_and_uniform_scale(
        which in 0usize..4,
        dx in -50.0f32..50.0, dy in -50.0f32..50.0, dz in -50.0f32..50.0,
        s in 0.05f32..20.0,
    ) {
        let shape = fixtures().swap_remove(which);
        let before = stability(&shape, &params());
        let mut moved = shape.clone();
        moved.transform(&PartTransform { scale: Vector::splat(s), translation: Vector::new(dx, dy, dz) });
        let after = stability(&moved, &params());
        prop_assert_eq!(before.stable, after.stable);
        prop_assert_eq!(before.kind, after.kind);
        prop_assert_eq!(before.ground_points, after.ground_points);
        let tolerance = 1e-3 * s.max(1.0) + 1e-4 * (dx.abs() + dy.abs());
        prop_assert!((before.margin * s - after.margin).abs() < tolerance,
            "{} * {s} vs {}", before.margin, after.margin);
    }

    #[test]
    fn pushing_the_centre_of_mass_out_flips_stability(
        which in 0usize..4,
        angle in 0.0f32..std::f32::consts::TAU,
        lift in 0.1f32..2.0,
    ) {
        let mut shape = fixtures().swap_remove(which);
        prop_assert!(is_stable(&shape));
        // A heavy-looking far part: n copies of a small box far out to the side, above the
        // ground, so the support polygon stays the same while the mean centre moves out.
        let aabb = shape.aabb();
        let n = shape.parts.len() as f32;
        let reach = aabb.diagonal() * (n + 2.0) * 2.0;
        let dir = Vector2::new(angle.cos(), angle.sin());
        let c = aabb.center().truncate() + dir * reach;
        let id = shape.next_part_id().0;
        for k in 0..(shape.parts.len() as u32 + 1) {
            let z = aabb.max.z + lift;
            shape.parts.push(testutil::box_part(id + k, &format!("weight{k}"),
                [c.x - 0.01, c.y - 0.01, z], [c.x + 0.01, c.y + 0.01, z + 0.02], None));
        }
        let verdict = stability(&shape, &params());
        prop_assert!(!verdict.stable, "{verdict:?}");
        prop_assert!(verdict.margin < 0.0);
    }

    #[test]
    fn moving_one_part_sideways_far_flips_stability(which in 1usize..4, dx in 1.5f32..2.5) {
        // Moving the top part to the side by 1.5-2.5 times the part count drags the centre of
        // mass (a mean over parts) out of the footprint, while the ground band (1 % of the
        // grown diagonal) stays below the moved part.
        let mut shape = fixtures().swap_remove(which);
        let n = shape.parts.len() as f32;
        shape.parts[0].transform(&PartTransform::from_translation(Vector::new(dx * n, 0.0, 0.0)));
        prop_assert!(!is_stable(&shape));
    }
}
