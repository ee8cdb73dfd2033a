//! Area-weighted surface sampling.

use fame_geom::math::Vector;
use fame_geom::{
    DEFAULT_SAMPLES_PER_SHAPE, Mesh, Part, PartId, Sample, Shape, sample_mesh, sample_surface,
    testutil,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Checks that `sample` lies on its triangle of `mesh` (plane distance within 1e-4 of the
/// triangle's size, barycentric coordinates >= -1e-4) and carries its unit normal.
fn check_on_triangle(mesh: &Mesh, sample: &Sample) -> Result<(), TestCaseError> {
    let t = sample.triangle as usize;
    prop_assert!(t < mesh.triangles().len());
    let [a, b, c] = mesh.triangle(t);
    let n = mesh.triangle_normal(t);
    prop_assert!(n.length() > 0.5, "sampled a degenerate triangle");
    prop_assert!((sample.normal - n).length() < 1e-6);
    let size = (b - a).length().max((c - a).length()).max((c - b).length());
    let p = sample.position;
    prop_assert!(
        (p - a).dot(n).abs() <= 1e-4 * size,
        "off plane: {}",
        (p - a).dot(n)
    );
    // Barycentric coordinates from areas.
    let area = (b - a).cross(c - a).dot(n);
    let wa = (b - p).cross(c - p).dot(n) / area;
    let wb = (c - p).cross(a - p).dot(n) / area;
    let wc = (a - p).cross(b - p).dot(n) / area;
    for w in [wa, wb, wc] {
        prop_assert!(w >= -1e-4, "outside: {wa} {wb} {wc}");
    }
    Ok(())
}

fn counts(shape: &Shape) -> Vec<usize> {
    shape.parts.iter().map(|p| p.samples.len()).collect()
}

#[test]
fn chair_gets_exactly_the_requested_samples() {
    let mut chair = testutil::box_chair();
    sample_surface(&mut chair, DEFAULT_SAMPLES_PER_SHAPE, 1);
    assert_eq!(
        counts(&chair).iter().sum::<usize>(),
        DEFAULT_SAMPLES_PER_SHAPE
    );
    for part in &chair.parts {
        for s in &part.samples {
            check_on_triangle(&part.mesh, s).unwrap();
        }
    }
    // The seat (0.5 × 0.5 × 0.05) has far more area than a leg (0.05 × 0.05 × 0.4).
    let seat = chair.part_by_name("seat").unwrap().samples.len();
    let leg = chair.part_by_name("leg_front_left").unwrap().samples.len();
    assert!(seat > 2 * leg, "{seat} vs {leg}");
}

#[test]
fn resampling_replaces_and_small_budgets_reach_every_part() {
    let mut chair = testutil::box_chair();
    sample_surface(&mut chair, 100, 1);
    sample_surface(&mut chair, 6, 2);
    assert_eq!(counts(&chair), vec![1; 6]);
    sample_surface(&mut chair, 0, 2);
    assert_eq!(counts(&chair), vec![0; 6]);
}

#[test]
fn zero_area_parts_get_no_samples() {
    let mut chair = testutil::box_chair();
    let flat = Mesh::try_new(
        vec![Vector::ZERO, Vector::X, Vector::X * 2.0],
        vec![[0, 1, 2]],
    )
    .unwrap();
    chair.parts.push(Part::new(PartId(10), "sliver", flat));
    chair
        .parts
        .push(Part::new(PartId(11), "nothing", Mesh::default()));
    sample_surface(&mut chair, 500, 3);
    let c = counts(&chair);
    assert_eq!(&c[6..], &[0, 0]);
    assert_eq!(c.iter().sum::<usize>(), 500);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert!(sample_mesh(&chair.parts[6].mesh, 10, &mut rng).is_empty());
}

#[test]
fn samples_of_a_part_do_not_depend_on_other_parts_order() {
    let mut chair = testutil::box_chair();
    sample_surface(&mut chair, 2000, 9);
    let mut reversed = testutil::box_chair();
    reversed.parts.reverse();
    sample_surface(&mut reversed, 2000, 9);
    // Ties in the apportionment go to the lower storage index, so counts of equal-area parts
    // may differ by one; each part's own stream gives the same leading samples.
    for part in &chair.parts {
        let other = reversed.part(part.id).unwrap();
        let (a, b) = (part.samples.len(), other.samples.len());
        assert!(a.abs_diff(b) <= 1, "{}: {a} vs {b}", part.name);
        let n = a.min(b);
        assert!(
            part.samples[..n] == other.samples[..n],
            "{} samples differ",
            part.name
        );
    }
}

/// A random mesh: a few triangles with random corners (some nearly degenerate).
fn mesh_strategy() -> impl Strategy<Value = Mesh> {
    let corner =
        (-5.0f32..5.0, -5.0f32..5.0, -5.0f32..5.0).prop_map(|(x, y, z)| Vector::new(x, y, z));
    prop::collection::vec([corner.clone(), corner.clone(), corner], 1..12).prop_map(|tris| {
        let vertices: Vec<Vector> = tris.iter().flatten().copied().collect();
        let triangles = (0..tris.len() as u32)
            .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
            .collect();
        Mesh::try_new(vertices, triangles).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn samples_lie_on_their_triangles(mesh in mesh_strategy(), n in 0usize..300, seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let samples = sample_mesh(&mesh, n, &mut rng);
        prop_assert_eq!(samples.len(), if mesh.area() > 0.0 { n } else { 0 });
        for s in &samples {
            check_on_triangle(&mesh, s)?;
        }
    }

    #[test]
    fn shape_sampling_is_exact_proportional_and_seeded(
        sizes in prop::collection::vec((0.01f32..2.0, 0.01f32..2.0, 0.01f32..2.0), 1..8),
        total in 0usize..3000,
        seed in any::<u64>(),
    ) {
        let mut shape = Shape::new("boxes");
        for (i, (x, y, z)) in sizes.iter().enumerate() {
            let o = i as f32 * 3.0;
            shape.parts.push(testutil::box_part(i as u32, &format!("b{i}"), [o, 0.0, 0.0], [o + x, *y, *z], None));
        }
        sample_surface(&mut shape, total, seed);
        let c = counts(&shape);
        prop_assert_eq!(c.iter().sum::<usize>(), total);
        let areas: Vec<f64> = shape.parts.iter().map(|p| f64::from(p.mesh.area())).collect();
        let sum: f64 = areas.iter().sum();
        for (i, part) in shape.parts.iter().enumerate() {
            let quota = total as f64 * areas[i] / sum;
            // Largest remainders are within one of the quota; the at-least-one rule can move
            // one sample per part.
            let slack = 1.0 + shape.parts.len() as f64;
            prop_assert!((c[i] as f64 - quota).abs() <= slack, "part {i}: {} vs {quota}", c[i]);
            if total >= shape.parts.len() {
                prop_assert!(c[i] >= 1);
            }
            for s in &part.samples {
                check_on_triangle(&part.mesh, s)?;
            }
        }
        let mut again = shape.clone();
        sample_surface(&mut again, total, seed);
        prop_assert_eq!(&again, &shape);
        if total > 20 {
            let mut other = shape.clone();
            sample_surface(&mut other, total, seed.wrapping_add(1));
            prop_assert_ne!(&other, &shape);
        }
    }
}
