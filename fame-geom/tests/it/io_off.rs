//! OFF + `.seg` import on small files written here.

use std::path::{Path, PathBuf};

use fame_geom::io::{Limits, read_off};
use fame_geom::math::Vector;

/// Two unit squares side by side: one quad (face 0, label 3) and two triangles (faces 1
/// and 2, labels 1 and 3), lifted to z = 5 and shifted in x, y.
const OFF: &str = "OFF
# two squares
6 3 0
10 20 5
11 20 5
11 21 5
10 21 5
12 20 5.5
12 21 5.5
4 0 1 2 3
3 1 4 5
3 1 5 2 0.5 0.5 0.5
";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn off_with_seg_gives_one_part_per_label() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(dir.path(), "squares.off", OFF);
    let seg = write(dir.path(), "squares.seg", "3\n1\n3\n");
    let shape = read_off(&off, Some(&seg), &Limits::default()).unwrap();
    assert_eq!(shape.name, "squares");
    let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["seg1", "seg3"]);
    let seg1 = &shape.parts[0].mesh;
    assert_eq!(seg1.triangles().len(), 1);
    assert_eq!(seg1.vertices().len(), 3, "only the vertices the part uses");
    let seg3 = &shape.parts[1].mesh;
    assert_eq!(seg3.triangles().len(), 3, "the quad is split in two");
    let expected = 1.0 + 0.5 * 1.25f32.sqrt();
    assert!((seg3.area() - expected).abs() < 1e-5, "{}", seg3.area());
    // Canonical placement: centred at x = y = 0, resting on z = 0.
    let aabb = shape.aabb();
    assert!(
        (aabb.min - Vector::new(-1.0, -0.5, 0.0)).length() < 1e-6,
        "{aabb:?}"
    );
    assert!(
        (aabb.max - Vector::new(1.0, 0.5, 0.5)).length() < 1e-6,
        "{aabb:?}"
    );
    shape.validate().unwrap();
}

#[test]
fn off_without_seg_is_one_part() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(dir.path(), "squares.off", OFF);
    let shape = read_off(&off, None, &Limits::default()).unwrap();
    assert_eq!(shape.parts.len(), 1);
    assert_eq!(shape.parts[0].mesh.triangles().len(), 4);
    assert_eq!(shape.parts[0].mesh.vertices().len(), 6);
}

#[test]
fn unused_vertices_are_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(
        dir.path(),
        "stray.off",
        "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n50 50 50\n3 0 1 2\n",
    );
    let shape = read_off(&off, None, &Limits::default()).unwrap();
    assert_eq!(shape.parts[0].mesh.vertices().len(), 3);
    assert!((shape.aabb().extent() - Vector::new(1.0, 1.0, 0.0)).length() < 1e-6);
}

#[test]
fn seg_count_mismatch_names_both_counts_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(dir.path(), "squares.off", OFF);
    for (labels, found) in [("3\n1\n", "2"), ("3\n1\n3\n4\n", "more than 3")] {
        let seg = write(dir.path(), "short.seg", labels);
        let err = read_off(&off, Some(&seg), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("short.seg"), "{err}");
        assert!(
            err.contains(&format!("has {found} face labels")) && err.contains("3 faces"),
            "{err}"
        );
    }
}

#[test]
fn seg_labels_must_be_integers() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(dir.path(), "squares.off", OFF);
    let seg = write(dir.path(), "words.seg", "3\nleg\n3\n");
    let err = read_off(&off, Some(&seg), &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("words.seg") && err.contains("line 2") && err.contains("leg"),
        "{err}"
    );
}

#[test]
fn malformed_off_files_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("empty.off", ""),
        ("header.off", "PLY\n"),
        ("short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"),
        ("nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
        ("corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"),
        ("binary.off", "OFF BINARY\n"),
    ];
    for (name, text) in cases {
        let off = write(dir.path(), name, text);
        let err = read_off(&off, None, &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains(name), "{name}: {err}");
    }
}

#[test]
fn limits_are_enforced_before_reading_faces() {
    let dir = tempfile::tempdir().unwrap();
    let off = write(dir.path(), "squares.off", OFF);
    let limits = Limits {
        max_triangles: 3,
        ..Limits::default()
    };
    let err = read_off(&off, None, &limits).unwrap_err().to_string();
    assert!(
        err.contains("squares.off") && err.contains("triangles"),
        "{err}"
    );
    let limits = Limits {
        max_vertices: 5,
        ..Limits::default()
    };
    let err = read_off(&off, None, &limits).unwrap_err().to_string();
    assert!(err.contains("vertices"), "{err}");
}
