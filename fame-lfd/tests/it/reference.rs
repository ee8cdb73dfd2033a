//! The regenerated camera sets and rotation table against v1.8's data files.

use fame_lfd::{CAMERA_SETS, ROTATIONS, align_table, camera_faces, camera_sets};

#[test]
fn camera_sets_match_reference_files() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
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
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let bytes = std::fs::read(shared.join("reference/fame-icon-data/lfd/align10.txt"))
        .expect("align10.txt");
    let ours: Vec<u8> = align_table().iter().flatten().copied().collect();
    assert_eq!(ours.len(), ROTATIONS * 20);
    assert_eq!(ours, bytes);
}
