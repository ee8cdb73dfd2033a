//! Distance matrices and diversity selection.

use crate::descriptors;
use fame_lfd::{distance_matrix, farthest_point_selection, kmeans_selection};

#[test]
fn selection_is_deterministic_and_diverse() {
    let [chair, chair2, table] = descriptors().clone();
    let set = vec![chair.clone(), chair2.clone(), table.clone(), chair.clone()];
    let m = distance_matrix(&set);
    for i in 0..4 {
        assert_eq!(m.get(i, i), 0);
        for j in 0..4 {
            assert_eq!(m.get(i, j), m.get(j, i));
            assert_eq!(m.get(i, j), set[i].distance(&set[j]));
        }
    }
    let a = farthest_point_selection(&m, 0.5, 3).expect("fraction");
    assert_eq!(a, farthest_point_selection(&m, 0.5, 3).expect("fraction"));
    assert_eq!(a.len(), 2);
    // The two duplicates of the chair are never both kept.
    assert!(!(a.contains(&0) && a.contains(&3)));
    assert!(farthest_point_selection(&m, 0.0, 3).is_err());
    let k = kmeans_selection(&m, 2, 1, 5).expect("clusters");
    assert_eq!(k, kmeans_selection(&m, 2, 1, 5).expect("clusters"));
    assert!(!k.is_empty() && k.len() <= 2);
}

/// Descriptors of about 31 shipped library shapes spread over all categories (every n-th file).
fn library_sample() -> Vec<fame_lfd::LightFieldDescriptor> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let files = fame_geom::io::find_glb_files(&root).expect("the shipped library");
    // A fixed count, so the test does not slow down as the library grows.
    let step = files.len().div_ceil(31).max(1);
    files
        .iter()
        .step_by(step)
        .map(|f| {
            let shape = fame_geom::io::read_glb(f).expect("library shape");
            fame_lfd::LightFieldDescriptor::from_shape(&shape).expect("descriptor")
        })
        .collect()
}

#[test]
fn capped_distance_is_the_distance_cut_at_the_cap() {
    let ds = library_sample();
    assert!(ds.len() >= 30);
    for (i, a) in ds.iter().enumerate().step_by(3) {
        for b in ds.iter().skip(i % 5).step_by(4) {
            let d = a.distance(b);
            assert_eq!(b.distance(a), d, "the distance is symmetric");
            for cap in [
                0,
                1,
                d / 2,
                d.saturating_sub(1),
                d,
                d + 1,
                2 * d + 7,
                u32::MAX,
            ] {
                assert_eq!(
                    a.distance_capped(b, cap),
                    d.min(cap),
                    "d = {d}, cap = {cap}"
                );
            }
        }
    }
}

#[test]
fn farthest_points_from_descriptors_equal_those_from_the_matrix() {
    let ds = library_sample();
    let matrix = distance_matrix(&ds);
    for (fraction, seed) in [
        (0.5, 0),
        (0.5, 7),
        (0.25, 3),
        (0.9, 11),
        (1.0, 5),
        (0.01, 2),
    ] {
        let from_matrix = farthest_point_selection(&matrix, fraction, seed).expect("fraction");
        let lazy = fame_lfd::farthest_point_selection_of(&ds, fraction, seed).expect("fraction");
        assert_eq!(lazy, from_matrix, "fraction {fraction}, seed {seed}");
        let via = fame_lfd::Selection::FarthestPoint { fraction }
            .select_descriptors(&ds, seed)
            .expect("fraction");
        assert_eq!(via, from_matrix);
    }
    // Duplicates (distance 0) and a set of one.
    let twice: Vec<_> = ds
        .iter()
        .take(6)
        .chain(ds.iter().take(6))
        .cloned()
        .collect();
    assert_eq!(
        fame_lfd::farthest_point_selection_of(&twice, 0.5, 1).expect("fraction"),
        farthest_point_selection(&distance_matrix(&twice), 0.5, 1).expect("fraction")
    );
    assert_eq!(
        fame_lfd::farthest_point_selection_of(&ds[..1], 0.5, 9).expect("fraction"),
        vec![0]
    );
    assert!(fame_lfd::farthest_point_selection_of(&ds, 0.0, 1).is_err());
}
