//! `.pts` + `.seg` point sets: library shapes sampled as ShapeNet-Part writes them (Y up,
//! one label per point), read back through `read_any`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use fame_geom::io::{Axis, FrameOptions, UpSource, read_any, read_any_with, read_glb};
use fame_geom::math::Vector;
use fame_geom::{ContactParams, PartId, Shape, detect_contacts};

/// The library's chairs and tables, the ShapeNet-Part categories FAME has.
fn library_shapes() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let mut out = Vec::new();
    for category in ["chair", "table"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(category))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "glb"))
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

/// `shape` sampled with `count` points and written as `<dir>/<stem>.pts` + `.seg`
/// ([`fame_geom::testutil::point_set_files`]). Returns the points' path and the samples'
/// true normals in file order.
fn write_pts(
    dir: &Path,
    stem: &str,
    shape: &Shape,
    count: usize,
    normals: bool,
) -> (PathBuf, Vec<Vector>) {
    let (pts, seg, truth) = fame_geom::testutil::point_set_files(shape, count, 3, normals);
    let path = dir.join(format!("{stem}.pts"));
    std::fs::write(&path, pts).unwrap();
    std::fs::write(path.with_extension("seg"), seg).unwrap();
    (path, truth)
}

/// The part pairs that have contacts.
fn pairs(shape: &Shape) -> BTreeSet<[PartId; 2]> {
    detect_contacts(shape, &ContactParams::default())
        .into_iter()
        .map(|c| c.parts)
        .collect()
}

#[test]
fn a_y_up_point_set_reads_standing_with_its_parts() {
    let dir = tempfile::tempdir().unwrap();
    let chair = read_glb(&library_shapes()[0]).unwrap();
    let (path, _) = write_pts(dir.path(), "chair", &chair, 2500, true);
    let loaded = read_any(&path).unwrap();
    assert_eq!(loaded.up, UpSource::Convention(Axis::Y));
    let shape = loaded.shape;
    assert!(shape.is_point_set());
    assert_eq!(shape.parts.len(), chair.parts.len());
    assert_eq!(
        shape.parts.iter().map(|p| p.samples.len()).sum::<usize>(),
        2500
    );
    let (a, b) = (shape.aabb(), chair.aabb());
    assert!(a.min.z.abs() < 1e-6, "{a:?}");
    // Standing: the heights agree (samples lie inside the surface's box).
    let (ha, hb) = (a.extent(), b.extent());
    assert!((ha.z - hb.z).abs() < 0.05 * hb.z, "{ha} {hb}");
    assert!(ha.x <= hb.x * 1.001 && ha.y <= hb.y * 1.001, "{ha} {hb}");
    // --up z says the file's z is up: the chair then lies on its back.
    let options = FrameOptions {
        up: Some(Axis::Z),
        ..FrameOptions::default()
    };
    let lying = read_any_with(&path, &options).unwrap();
    assert!((lying.shape.aabb().extent().y - hb.z).abs() < 0.05 * hb.z);
    let framed = read_any_with(&path, &FrameOptions::default()).unwrap();
    assert_eq!(framed.shape.aabb(), a);
    let notes = &framed.notes;
    assert!(
        notes.iter().any(|n| n.contains("no guess of the up axis")),
        "{notes:?}"
    );
}

/// Measured over every library chair and table sampled at ShapeNet-Part's 2,500 points,
/// without normals: how often the estimated normal's axis and sign agree with the surface,
/// and how the contact pairs detected on the points compare with those on the surfaces.
#[test]
fn estimated_normals_and_point_contacts_agree_with_the_surfaces() {
    let dir = tempfile::tempdir().unwrap();
    let (mut points, mut axis_right, mut sign_right) = (0usize, 0usize, 0usize);
    let (mut found, mut true_pairs, mut right_pairs) = (0usize, 0usize, 0usize);
    let files = library_shapes();
    for (i, file) in files.iter().enumerate() {
        let shape = read_glb(file).unwrap();
        let (path, truth) = write_pts(dir.path(), &format!("s{i}"), &shape, 2500, false);
        let read = read_any(&path).unwrap().shape;
        let estimated: Vec<Vector> = read
            .parts
            .iter()
            .flat_map(|p| p.samples.iter().map(|s| s.normal))
            .collect();
        assert_eq!(estimated.len(), truth.len());
        for (e, t) in estimated.iter().zip(&truth) {
            points += 1;
            let dot = e.dot(*t);
            axis_right += usize::from(dot.abs() > 0.9);
            sign_right += usize::from(dot > 0.9);
        }
        // Parts keep their order (seg label = index + 1), so ids compare directly.
        let surface = pairs(&shape);
        let on_points = pairs(&read);
        found += on_points.len();
        true_pairs += surface.len();
        right_pairs += on_points.intersection(&surface).count();
    }
    let share = |a: usize, b: usize| a as f64 / b.max(1) as f64;
    let (axis, sign) = (share(axis_right, points), share(sign_right, points));
    let (precision, recall) = (share(right_pairs, found), share(right_pairs, true_pairs));
    println!(
        "{} shapes, {points} points: normal axis within 26° {:.1} %, and its sign right {:.1} %; \
         contact pairs: {found} on points, {true_pairs} on surfaces, precision {:.1} %, recall {:.1} %",
        files.len(),
        100.0 * axis,
        100.0 * sign,
        100.0 * precision,
        100.0 * recall
    );
    // Floors under the figures measured when point sets came in (68.8 %, 58.0 %, 98.0 %,
    // 97.7 %). Library parts are often thinner than the spacing of 2,500 points, where no
    // neighbourhood shows the surface's side; the box chair's test shows the estimate where
    // it does.
    assert!(axis >= 0.64, "{axis}");
    assert!(sign >= 0.54, "{sign}");
    assert!(precision >= 0.95 && recall >= 0.95, "{precision} {recall}");
}

/// The box chair's faces have known outward normals: the estimate at 10,000 points (the
/// count of ShapeNet-Part's normal variant), without normals in the file.
#[test]
fn estimated_normals_of_the_box_chair_point_out() {
    let dir = tempfile::tempdir().unwrap();
    let chair = fame_geom::testutil::box_chair();
    let (path, truth) = write_pts(dir.path(), "box_chair", &chair, 10_000, false);
    let read = read_any(&path).unwrap().shape;
    let estimated: Vec<Vector> = read
        .parts
        .iter()
        .flat_map(|p| p.samples.iter().map(|s| s.normal))
        .collect();
    let right = estimated
        .iter()
        .zip(&truth)
        .filter(|(e, t)| e.dot(**t) > 0.9)
        .count();
    println!("box chair, 10,000 points: {right} normals within 26° of the face's, sign right");
    // Measured 92.6 % when normals came in.
    assert!(
        right * 100 >= truth.len() * 88,
        "{right} of {}",
        truth.len()
    );
}

/// The worked example of `docs/formats.md` ("Point sets"): a top on a leg, Y up.
#[test]
fn the_documented_example_reads_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("table.pts");
    std::fs::write(
        &path,
        "-0.5 1 -0.5\n0.5 1 -0.5\n0.5 1 0.5\n-0.5 1 0.5\n0 0 0\n0 0.5 0\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("table.seg"), "1\n1\n1\n1\n2\n2\n").unwrap();
    let shape = read_any(&path).unwrap().shape;
    let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["seg1", "seg2"]);
    let top = shape.parts[0].aabb();
    assert_eq!((top.min.z, top.max.z), (1.0, 1.0));
    assert_eq!(shape.aabb().min.z, 0.0);
    let contacts = detect_contacts(&shape, &ContactParams::default());
    assert!(!contacts.is_empty());
    assert!(contacts.iter().all(|c| c.parts == [PartId(0), PartId(1)]));
}

/// ShapeNet-Part's normal variant: `<synset>/<id>.txt`, lines `x y z nx ny nz label`, Y up.
#[test]
fn the_normal_variant_reads_its_labels_normals_and_category() {
    let dir = tempfile::tempdir().unwrap();
    let synset = dir.path().join("04379243");
    std::fs::create_dir_all(&synset).unwrap();
    let table = read_glb(library_shapes().last().unwrap()).unwrap();
    let (pts, seg, truth) = fame_geom::testutil::point_set_files(&table, 2000, 9, true);
    // Global labels, written as floats, as the variant's files have them.
    let text: String = pts
        .lines()
        .zip(seg.lines())
        .map(|(p, s)| format!("{p} {}.000000\n", 46 + s.parse::<usize>().unwrap()))
        .collect();
    let path = synset.join("t1.txt");
    std::fs::write(&path, text).unwrap();
    let loaded = read_any(&path).unwrap();
    assert_eq!(loaded.up, UpSource::Convention(Axis::Y));
    let notes = loaded.notes.join("; ");
    assert!(
        notes.contains("split by the labels on its lines"),
        "{notes}"
    );
    assert!(notes.contains("ShapeNet-Part category Table"), "{notes}");
    let shape = loaded.shape;
    assert_eq!(shape.parts.len(), table.parts.len());
    assert_eq!(shape.parts[0].name, "seg47");
    // The file's normals are kept (turned to Z up), not estimated.
    let normals: Vec<Vector> = shape
        .parts
        .iter()
        .flat_map(|p| p.samples.iter().map(|s| s.normal))
        .collect();
    assert!(normals.iter().zip(&truth).all(|(n, t)| n.dot(*t) > 0.999));
    assert!((shape.aabb().extent().z - table.aabb().extent().z).abs() < 0.05);
}

/// The canonical GLB stores a point set as it is (points, normals, no triangles), and reads
/// it back as a point set, as `docs/formats.md` says.
#[test]
fn a_point_set_survives_a_glb_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let chair = fame_geom::testutil::box_chair();
    let (path, _) = write_pts(dir.path(), "chair", &chair, 1500, false);
    let shape = read_any(&path).unwrap().shape;
    let bytes = fame_geom::io::glb_to_vec(&shape).unwrap();
    let back = fame_geom::io::read_glb_slice(&bytes, Path::new("chair.glb")).unwrap();
    assert!(back.is_point_set());
    assert_eq!(back.parts, shape.parts);
}
