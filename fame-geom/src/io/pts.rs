//! Point sets: `.pts` files (ShapeNet-Part, Yi et al. 2016) with an optional per-point `.seg`
//! segmentation, and the `.txt` files of ShapeNet-Part's normal variant, whose lines carry
//! the labels.
//!
//! A point set has no surface: its parts are [point sets](crate::Part::is_point_set), good
//! for scoring (every descriptor FAME computes comes from points and normals) and for export
//! as labelled points, not for evolution, rendering or a library.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::math::Vector;
use crate::mesh::Mesh;
use crate::normals::{NORMAL_NEIGHBOURS, estimate_normals};
use crate::part::{Part, PartId, Sample};
use crate::shape::Shape;

/// The ShapeNet-Part synsets and their category names (the parent folder of `points/` in
/// the benchmark's layout is the synset).
pub const SHAPENET_PART_SYNSETS: [(&str, &str); 16] = [
    ("02691156", "Airplane"),
    ("02773838", "Bag"),
    ("02954340", "Cap"),
    ("02958343", "Car"),
    ("03001627", "Chair"),
    ("03261776", "Earphone"),
    ("03467517", "Guitar"),
    ("03624134", "Knife"),
    ("03636649", "Lamp"),
    ("03642806", "Laptop"),
    ("03790512", "Motorbike"),
    ("03797390", "Mug"),
    ("03948459", "Pistol"),
    ("04099429", "Rocket"),
    ("04225987", "Skateboard"),
    ("04379243", "Table"),
];

/// The segmentation of a `.pts` file, if there is one: `<stem>.seg` beside it, else, in
/// ShapeNet-Part's layout (`<synset>/points/<id>.pts`), `<synset>/points_label/<id>.seg`.
pub fn pts_seg_path(path: &Path) -> Option<PathBuf> {
    let beside = path.with_extension("seg");
    if beside.is_file() {
        return Some(beside);
    }
    let parent = path.parent()?;
    if parent.file_name()? != "points" {
        return None;
    }
    let other = parent
        .parent()?
        .join("points_label")
        .join(path.file_name()?)
        .with_extension("seg");
    other.is_file().then_some(other)
}

/// The ShapeNet-Part category of a point-set file in the benchmark's layout
/// (`<synset>/points/<id>.pts`) or its normal variant's (`<synset>/<id>.txt`), by its
/// synset folder.
pub fn shapenet_part_category(path: &Path) -> Option<&'static str> {
    let parent = path.parent()?;
    let folder = if parent.file_name()? == "points" {
        parent.parent()?
    } else {
        parent
    };
    let synset = folder.file_name()?.to_str()?;
    SHAPENET_PART_SYNSETS
        .iter()
        .find(|(id, _)| *id == synset)
        .map(|&(_, name)| name)
}

/// Reads a point set from a `.pts` file, split into parts by an optional per-point `.seg`
/// file, as a [`Shape`] of [point-set parts](crate::Part::is_point_set).
///
/// The file holds one point per line: `x y z`, or `x y z nx ny nz` with its normal, either
/// optionally followed by the point's integer part label (`x y z nx ny nz label` is the
/// layout of ShapeNet-Part's normal variant, `<synset>/<id>.txt`; the label may be written
/// as a float such as `12.000000`). Every line has the same count, separated by spaces or
/// tabs; blank lines and `#` comments are skipped. Without normals, they are estimated from the points of each part
/// ([`crate::estimate_normals`], [`NORMAL_NEIGHBOURS`] neighbours). The seg file holds one
/// integer label per point, one per line, in point order (labels on the lines and a seg file
/// together are an error); points with the same label form
/// one part named `seg<label>` (ascending label order), as in [`super::read_off`], so
/// [`super::rename_seg_parts`] names them. Without a seg file the points are one part named
/// `whole`.
///
/// Each part's mesh has the points as vertices and no triangles, and its samples are the
/// points with their normals ([`Sample::NO_TRIANGLE`]). Axes are kept as the file has them;
/// the shape is centred at x = y = 0 and dropped to z = 0. Errors name the file and the
/// line.
pub fn read_pts(path: &Path, seg: Option<&Path>, limits: &Limits) -> Result<Shape> {
    let bytes = read_file_limited(path, limits)?;
    let seg_bytes = match seg {
        Some(seg_path) => Some((read_file_limited(seg_path, limits)?, seg_path)),
        None => None,
    };
    read_pts_slice(
        &bytes,
        path,
        seg_bytes.as_ref().map(|(b, p)| (b.as_slice(), *p)),
        limits,
    )
}

/// Parses `.pts` bytes (and the bytes of a seg file with its path) as [`read_pts`] does;
/// nothing is read from disk, and the paths only name the sources in errors and the shape.
pub fn read_pts_slice(
    bytes: &[u8],
    path: &Path,
    seg: Option<(&[u8], &Path)>,
    limits: &Limits,
) -> Result<Shape> {
    let text = super::atomic::limited_text(bytes, path, limits, "pts")?;
    let Parsed {
        points,
        normals,
        labels,
    } = parse_pts(text, path, limits)?;
    let labels = match (seg, labels) {
        (Some(_), Some(_)) => {
            return Err(GeomError::parse(
                path,
                "labels",
                "every point has a label on its line, and a seg file is given too: use one",
            ));
        }
        (Some((seg_bytes, seg_path)), None) => Some(super::off::parse_seg(
            seg_bytes,
            seg_path,
            points.len(),
            "point",
            limits,
        )?),
        (None, inline) => inline,
    };
    let mut groups: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
    match &labels {
        Some(labels) => {
            for (i, &label) in labels.iter().enumerate() {
                groups.entry(label).or_default().push(i);
            }
        }
        None => {
            groups.insert(0, (0..points.len()).collect());
        }
    }
    Limits::check(path, "parts", groups.len() as u64, limits.max_parts)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut shape = Shape::new(name);
    for (part_idx, (label, members)) in groups.into_iter().enumerate() {
        let positions: Vec<Vector> = members.iter().map(|&i| points[i]).collect();
        let part_normals = match &normals {
            Some(normals) => members.iter().map(|&i| normals[i]).collect(),
            None => estimate_normals(&positions, NORMAL_NEIGHBOURS),
        };
        let samples = positions
            .iter()
            .zip(&part_normals)
            .map(|(&position, &normal)| Sample {
                position,
                normal,
                triangle: Sample::NO_TRIANGLE,
            })
            .collect();
        let mesh = Mesh::try_new(positions, Vec::new())
            .map_err(|e| GeomError::parse(path, "points", e.to_string()))?;
        let part_name = if labels.is_some() {
            format!("seg{label}")
        } else {
            "whole".to_owned()
        };
        let mut part = Part::new(PartId(part_idx as u32), part_name, mesh);
        part.samples = samples;
        shape.parts.push(part);
    }
    super::off::canonicalize_placement(&mut shape);
    shape.validate()?;
    Ok(shape)
}

/// What a point-set text holds: its points, their normals when the lines give them, and
/// their labels when the lines end in one.
struct Parsed {
    points: Vec<Vector>,
    normals: Option<Vec<Vector>>,
    labels: Option<Vec<i64>>,
}

/// The line layouts a point set may have: `(count, has normal, has label)`.
const LAYOUTS: [(usize, bool, bool); 4] = [
    (3, false, false),
    (4, false, true),
    (6, true, false),
    (7, true, true),
];

/// The points, normals and labels of a point-set text (see [`read_pts`]).
fn parse_pts(text: &str, path: &Path, limits: &Limits) -> Result<Parsed> {
    const WHAT: &str = "a point is x y z, x y z label, x y z nx ny nz or x y z nx ny nz label";
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let mut labels = Vec::new();
    let mut layout: Option<(usize, bool, bool)> = None;
    let mut values = [0.0f64; 7];
    for (line_idx, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let line_error =
            |message: String| GeomError::parse(path, format!("line {}", line_idx + 1), message);
        let mut count = 0usize;
        for token in line.split_ascii_whitespace() {
            if count == 7 {
                return Err(line_error(format!(
                    "more than seven numbers ({WHAT}): {line:?}"
                )));
            }
            values[count] = token
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && v.abs() <= f64::from(f32::MAX))
                .ok_or_else(|| line_error(format!("bad number {token:?}")))?;
            count += 1;
        }
        let Some(&this) = LAYOUTS.iter().find(|l| l.0 == count) else {
            return Err(line_error(format!("{count} numbers: {WHAT}")));
        };
        match layout {
            None => layout = Some(this),
            Some(first) if first != this => {
                return Err(line_error(format!(
                    "{count} numbers, but the first point has {}: every line needs the same",
                    first.0
                )));
            }
            Some(_) => {}
        }
        let (_, has_normal, has_label) = this;
        let v = |i: usize| values[i] as f32;
        points.push(Vector::new(v(0), v(1), v(2)));
        if has_normal {
            let normal = Vector::new(v(3), v(4), v(5));
            let unit = normal.normalize_or_zero();
            if unit == Vector::ZERO {
                return Err(line_error(format!("the normal {normal} has no direction")));
            }
            normals.push(unit);
        }
        if has_label {
            let label = values[count - 1];
            if label.fract() != 0.0 || label.abs() > 1e15 {
                return Err(line_error(format!(
                    "the last number {label} is a part label and must be an integer"
                )));
            }
            labels.push(label as i64);
        }
        Limits::check(path, "points", points.len() as u64, limits.max_vertices)?;
    }
    if points.is_empty() {
        return Err(GeomError::parse(path, "points", "the file has no point"));
    }
    let (has_normal, has_label) = layout.map_or((false, false), |l| (l.1, l.2));
    Ok(Parsed {
        points,
        normals: has_normal.then_some(normals),
        labels: has_label.then_some(labels),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, seg: Option<&str>) -> Result<Shape> {
        read_pts_slice(
            text.as_bytes(),
            Path::new("p.pts"),
            seg.map(|s| (s.as_bytes(), Path::new("p.seg"))),
            &Limits::default(),
        )
    }

    #[test]
    fn points_split_by_seg_labels_with_their_normals() {
        let text = "0 0 0 0 0 1\n1 0 0 0 0 1\n\n# a comment\n1 1 2 1 0 0\n0 1 2 0 2 0\n";
        let shape = read(text, Some("2\n2\n1\n1\n")).unwrap();
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["seg1", "seg2"]);
        assert!(shape.is_point_set());
        let top = &shape.parts[0];
        assert_eq!(top.samples.len(), 2);
        assert_eq!(top.samples[1].normal, Vector::Y, "normals are made unit");
        assert_eq!(top.samples[0].triangle, Sample::NO_TRIANGLE);
        // Centred at x = y = 0 and dropped to the ground.
        let aabb = shape.aabb();
        assert_eq!(aabb.min, Vector::new(-0.5, -0.5, 0.0));
        assert_eq!(aabb.max, Vector::new(0.5, 0.5, 2.0));
        assert_eq!(top.samples[0].position, Vector::new(0.5, 0.5, 2.0));
    }

    #[test]
    fn without_seg_or_normals_one_part_with_estimated_normals() {
        let text: String = (0..64)
            .map(|i| format!("{} {} 3\n", i % 8, i / 8))
            .collect();
        let shape = read(&text, None).unwrap();
        assert_eq!(shape.parts.len(), 1);
        assert_eq!(shape.parts[0].name, "whole");
        let normals: Vec<f32> = shape.parts[0].samples.iter().map(|s| s.normal.z).collect();
        assert!(normals.iter().all(|z| (z.abs() - 1.0).abs() < 1e-5));
    }

    #[test]
    fn errors_name_the_line_and_the_count() {
        let err = |text: &str, seg: Option<&str>| read(text, seg).unwrap_err().to_string();
        let e = err("0 0 0\n1 x 0\n", None);
        assert!(
            e.contains("p.pts") && e.contains("line 2") && e.contains("\"x\""),
            "{e}"
        );
        let e = err("0 0 0\n1 0\n", None);
        assert!(e.contains("line 2") && e.contains("2 numbers"), "{e}");
        let e = err("0 0 0\n1 0 0 0 0 1\n", None);
        assert!(
            e.contains("line 2") && e.contains("the first point has 3"),
            "{e}"
        );
        let e = err("0 0 0 0 0 0\n", None);
        assert!(e.contains("line 1") && e.contains("no direction"), "{e}");
        let e = err("0 0 0 1 2 3 4 5\n", None);
        assert!(e.contains("more than seven"), "{e}");
        let e = err("0 0 0 1 0 0 2.5\n", None);
        assert!(
            e.contains("line 1") && e.contains("must be an integer"),
            "{e}"
        );
        let e = err("0 0 0 3\n1 0 0 3\n", Some("1\n1\n"));
        assert!(
            e.contains("p.pts") && e.contains("seg file is given too"),
            "{e}"
        );
        let e = err("# nothing\n", None);
        assert!(e.contains("no point"), "{e}");
        let e = err("0 0 0\n1 0 0\n", Some("1\n"));
        assert!(
            e.contains("p.seg") && e.contains("1 point labels") && e.contains("2 points"),
            "{e}"
        );
        let e = err("0 0 0\n", Some("leg\n"));
        assert!(
            e.contains("p.seg") && e.contains("line 1") && e.contains("point label"),
            "{e}"
        );
        let e = err("nan 0 0\n", None);
        assert!(e.contains("bad number"), "{e}");
    }

    #[test]
    fn labels_on_the_lines_split_the_points() {
        // ShapeNet-Part's normal variant: x y z nx ny nz label, the label written as a float.
        let text = "0 0 0 0 0 1 12.000000\n1 0 0 0 0 1 12\n0 0 1 1 0 0 1.3e+01\n";
        let shape = read(text, None).unwrap();
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["seg12", "seg13"]);
        assert_eq!(shape.parts[1].samples[0].normal, Vector::X);
        let shape = read("0 0 0 2\n1 0 0 1\n0 1 0 2\n", None).unwrap();
        assert_eq!(shape.parts[0].samples.len(), 1);
        assert_eq!(shape.parts[1].samples.len(), 2);
    }

    #[test]
    fn the_shapenet_part_layout_finds_its_seg_and_category() {
        let dir = tempfile::tempdir().unwrap();
        let synset = dir.path().join("03001627");
        std::fs::create_dir_all(synset.join("points")).unwrap();
        std::fs::create_dir_all(synset.join("points_label")).unwrap();
        let pts = synset.join("points").join("1a2b.pts");
        std::fs::write(&pts, "0 0 0\n").unwrap();
        assert_eq!(pts_seg_path(&pts), None);
        std::fs::write(synset.join("points_label").join("1a2b.seg"), "1\n").unwrap();
        assert_eq!(
            pts_seg_path(&pts),
            Some(synset.join("points_label").join("1a2b.seg"))
        );
        assert_eq!(shapenet_part_category(&pts), Some("Chair"));
        // A seg file beside the points wins.
        std::fs::write(synset.join("points").join("1a2b.seg"), "1\n").unwrap();
        assert_eq!(
            pts_seg_path(&pts),
            Some(synset.join("points").join("1a2b.seg"))
        );
        assert_eq!(shapenet_part_category(&dir.path().join("x.pts")), None);
        // The normal variant keeps its files in the synset folder itself.
        assert_eq!(
            shapenet_part_category(&synset.join("1a2b.txt")),
            Some("Chair")
        );
    }
}
