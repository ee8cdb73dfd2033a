//! Integration tests of fame-lfd: reference camera data, distance properties, ranking.

use fame_geom::math::Vector;
use fame_geom::testutil::{box_chair, box_part, box_table};
use fame_geom::{PartTransform, Shape};
use fame_lfd::{
    CAMERA_SETS, DescriptorBytes, LightFieldDescriptor, ROTATIONS, align_table, camera_faces,
    camera_sets, distance_matrix, farthest_point_selection, kmeans_selection,
};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The shared folder, or `None` (with the reason printed) when it is absent.
fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    if dir.join("reference/fame-icon-data/lfd").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipping: {} not found (set FAME_SHARED to the shared folder)",
            dir.display()
        );
        None
    }
}

fn chair2() -> Shape {
    // A chair with a taller back and shorter legs than the box chair.
    let mut s = Shape::new("chair2");
    s.parts
        .push(box_part(0, "seat", [0.0, 0.0, 0.3], [0.5, 0.5, 0.35], None));
    s.parts.push(box_part(
        1,
        "back",
        [0.0, 0.45, 0.35],
        [0.5, 0.5, 1.0],
        None,
    ));
    for (i, (x, y)) in [(0.0, 0.0), (0.45, 0.0), (0.0, 0.45), (0.45, 0.45)]
        .into_iter()
        .enumerate()
    {
        s.parts.push(box_part(
            2 + i as u32,
            "leg",
            [x, y, 0.0],
            [x + 0.05, y + 0.05, 0.3],
            None,
        ));
    }
    s
}

fn descriptors() -> &'static [LightFieldDescriptor; 3] {
    static D: OnceLock<[LightFieldDescriptor; 3]> = OnceLock::new();
    D.get_or_init(|| {
        [box_chair(), chair2(), box_table()]
            .map(|s| LightFieldDescriptor::from_shape(&s).expect("descriptor"))
    })
}

#[test]
fn camera_sets_match_reference_files() {
    let Some(shared) = shared_dir() else { return };
    let dir = shared.join("reference/fame-icon-data/lfd");
    let mut exact = 0;
    for (k, set) in camera_sets().iter().enumerate() {
        let text = std::fs::read_to_string(dir.join(format!("12_{k}.OBJ"))).expect("camera file");
        let verts: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| l.starts_with("v "))
            .map(|l| {
                l.split_whitespace()
                    .skip(1)
                    .map(|t| t.parse().expect("number"))
                    .collect()
            })
            .collect();
        let faces: Vec<Vec<usize>> = text
            .lines()
            .filter(|l| l.starts_with("f "))
            .map(|l| {
                l.split_whitespace()
                    .skip(1)
                    .map(|t| t.parse::<usize>().expect("index") - 1)
                    .collect()
            })
            .collect();
        assert_eq!(verts.len(), 20);
        let ours: Vec<Vec<usize>> = camera_faces().iter().map(|f| f.to_vec()).collect();
        assert_eq!(faces, ours, "faces of set {k}");
        for (v, r) in set.iter().zip(&verts) {
            for c in 0..3 {
                let err = (v[c] - r[c]).abs();
                // Set 0 is exact; the others are within the file's last printed digit.
                let tol = if k == 0 { 1e-12 } else { 1.5e-6 };
                assert!(err <= tol, "set {k}: {v:?} vs {r:?}");
                exact += usize::from(err < 1e-9);
            }
        }
    }
    eprintln!(
        "camera coordinates equal to the files: {exact} of {}",
        CAMERA_SETS * 60
    );
    assert!(exact >= 560, "{exact}");
}

#[test]
fn align_table_matches_reference_file() {
    let Some(shared) = shared_dir() else { return };
    let bytes = std::fs::read(shared.join("reference/fame-icon-data/lfd/align10.txt"))
        .expect("align10.txt");
    let ours: Vec<u8> = align_table().iter().flatten().copied().collect();
    assert_eq!(ours.len(), ROTATIONS * 20);
    assert_eq!(ours, bytes);
}

#[test]
fn distance_to_itself_is_zero_and_symmetric() {
    let d = descriptors();
    for a in d {
        assert_eq!(a.distance(a), 0);
        for b in d {
            assert_eq!(a.distance(b), b.distance(a));
        }
    }
    assert!(d[0].distance(&d[1]) > 0);
}

#[test]
fn chair_is_nearer_a_chair_than_a_table() {
    let [chair, chair2, table] = descriptors();
    let (cc, ct, c2t) = (
        chair.distance(chair2),
        chair.distance(table),
        chair2.distance(table),
    );
    eprintln!("chair-chair2 {cc}, chair-table {ct}, chair2-table {c2t}");
    assert!(cc < ct && cc < c2t);
}

#[test]
fn exact_translation_and_scale_give_the_same_descriptor() {
    let chair = box_chair();
    let mut moved = chair.clone();
    moved.transform(&PartTransform {
        scale: Vector::splat(2.0),
        translation: Vector::new(1.0, -3.0, 0.5),
    });
    let a = &descriptors()[0];
    let b = LightFieldDescriptor::from_shape(&moved).expect("descriptor");
    assert_eq!(a, &b);
    let mut scaled = chair;
    scaled.transform(&PartTransform {
        scale: Vector::splat(3.7),
        translation: Vector::new(0.3, 0.7, -1.1),
    });
    let c = LightFieldDescriptor::from_shape(&scaled).expect("descriptor");
    eprintln!("d(chair, chair x3.7 moved) = {}", a.distance(&c));
    assert_eq!(a.distance(&c), 0);
}

#[test]
fn bytes_and_serde_round_trip() {
    let a = &descriptors()[0];
    let bytes: DescriptorBytes = a.to_bytes();
    assert_eq!(
        (
            bytes.art.len(),
            bytes.fd.len(),
            bytes.cir.len(),
            bytes.ecc.len()
        ),
        (3500, 1000, 100, 100)
    );
    assert_eq!(&LightFieldDescriptor::from_bytes(&bytes).expect("valid"), a);
    let json = serde_json::to_string(a).expect("serialise");
    let back: LightFieldDescriptor = serde_json::from_str(&json).expect("deserialise");
    assert_eq!(&back, a);
    let mut bad = bytes;
    bad.fd.pop();
    assert!(LightFieldDescriptor::from_bytes(&bad).is_err());
}

#[test]
fn features_are_plausible() {
    let a = &descriptors()[0];
    // Every view of a chair covers pixels: some circularity and a first ART coefficient.
    for set in 0..10 {
        for view in 0..10 {
            assert!(a.circularity(set, view) > 0, "set {set} view {view}");
            assert!(a.art(set, view).iter().any(|&v| v > 0));
        }
    }
}

#[test]
fn empty_and_flat_inputs() {
    assert!(LightFieldDescriptor::from_shape(&Shape::new("empty")).is_err());
    // A flat square: some views see it edge-on (nothing, or a line) and must not panic.
    let mut flat = Shape::new("flat");
    flat.parts
        .push(box_part(0, "sheet", [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], None));
    let d = LightFieldDescriptor::from_shape(&flat).expect("descriptor");
    assert_eq!(d.distance(&d), 0);
}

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
