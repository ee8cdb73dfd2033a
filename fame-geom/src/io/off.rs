//! OFF meshes with optional per-face `.seg` segmentations (the Princeton Segmentation
//! Benchmark / COSEG convention).

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::math::Vector;
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;
use crate::transform::PartTransform;

/// Reads an ASCII OFF mesh, split into parts by an optional `.seg` file, as a [`Shape`].
///
/// The OFF header may be `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF` and the like (per-vertex
/// colours, normals and texture coordinates after the three coordinates are ignored, as are
/// face colours after the indices); the counts may follow the keyword on the same line, even
/// glued to it (`OFF1234 5678 0`, as some ModelNet files have). `#` starts a comment. Binary
/// OFF and 4D OFF are refused. Polygons are triangulated as fans from their first corner.
///
/// The seg file holds one integer label per OFF face, one per line (blank lines are skipped),
/// in face order; faces with the same label form one part named `seg<label>` (parts in
/// ascending label order). String labels are not accepted: convert them to integers first.
/// Without a seg file the whole mesh is one part named `whole`. Vertices no face uses are
/// dropped. A seg file whose label count
/// differs from the face count is an error naming both counts and the seg file.
///
/// The shape is named after the OFF file's stem and has no category. Axes are kept as they
/// are (no up-axis conversion); the shape is then centred at x = y = 0 and dropped to z = 0.
pub fn read_off(path: &Path, seg: Option<&Path>, limits: &Limits) -> Result<Shape> {
    let bytes = read_file_limited(path, limits)?;
    let seg_bytes = match seg {
        Some(seg_path) => Some((read_file_limited(seg_path, limits)?, seg_path)),
        None => None,
    };
    read_off_slice(
        &bytes,
        path,
        seg_bytes.as_ref().map(|(b, p)| (b.as_slice(), *p)),
        limits,
    )
}

/// Parses OFF bytes (and the bytes of a seg file with its path) as [`read_off`] does; nothing
/// is read from disk, and the paths only name the sources in errors and the shape's name.
pub fn read_off_slice(
    bytes: &[u8],
    path: &Path,
    seg: Option<(&[u8], &Path)>,
    limits: &Limits,
) -> Result<Shape> {
    let text = super::atomic::limited_text(bytes, path, limits, "OFF")?;
    let off = parse_off(text, path, limits)?;
    let labels = match seg {
        Some((seg_bytes, seg_path)) => Some(parse_seg(
            seg_bytes,
            seg_path,
            off.face_count,
            "face",
            limits,
        )?),
        None => None,
    };
    shape_from_faces(&off, labels, path, limits)
}

/// The shape of a face list split by per-face labels (one part `seg<label>` per label, in
/// ascending label order; one part `whole` without labels), centred and dropped to z = 0.
fn shape_from_faces(
    off: &Off,
    labels: Option<Vec<i64>>,
    path: &Path,
    limits: &Limits,
) -> Result<Shape> {
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut shape = Shape::new(name);
    match labels {
        None => {
            let triangles: Vec<[u32; 3]> = off.triangles.iter().map(|&(_, t)| t).collect();
            let mut remap = vec![u32::MAX; off.vertices.len()];
            let mesh = compact_mesh(&off.vertices, &triangles, &mut remap, path)?;
            shape.parts.push(Part::new(PartId(0), "whole", mesh));
        }
        Some(labels) => {
            let mut groups: BTreeMap<i64, Vec<[u32; 3]>> = BTreeMap::new();
            for &(face, triangle) in &off.triangles {
                groups
                    .entry(labels[face as usize])
                    .or_default()
                    .push(triangle);
            }
            Limits::check(path, "parts", groups.len() as u64, limits.max_parts)?;
            let mut remap = vec![u32::MAX; off.vertices.len()];
            for (part_idx, (label, triangles)) in groups.into_iter().enumerate() {
                let mesh = compact_mesh(&off.vertices, &triangles, &mut remap, path)?;
                shape.parts.push(Part::new(
                    PartId(part_idx as u32),
                    format!("seg{label}"),
                    mesh,
                ));
            }
        }
    }
    canonicalize_placement(&mut shape);
    shape.validate()?;
    Ok(shape)
}

/// Reads a Wavefront OBJ with a per-face label file (the `.seg` convention of OFF, one
/// integer per `f` line of the OBJ, in file order across every group), split into parts
/// `seg<label>` as [`read_off`] splits an OFF. Only `v` and `f` lines are read (groups,
/// materials, normals and texture coordinates are ignored; face corners may be `v`, `v/t`,
/// `v//n` or `v/t/n`, and negative indices count back from the last vertex); polygons are
/// fans from their first corner. Errors name the file and the line.
pub fn read_obj_seg(path: &Path, seg: &Path, limits: &Limits) -> Result<Shape> {
    let bytes = read_file_limited(path, limits)?;
    let text = super::atomic::limited_text(&bytes, path, limits, "OBJ")?;
    let off = parse_obj_faces(text, path, limits)?;
    let seg_bytes = read_file_limited(seg, limits)?;
    let labels = parse_seg(&seg_bytes, seg, off.face_count, "face", limits)?;
    shape_from_faces(&off, Some(labels), path, limits)
}

/// The `v` and `f` lines of an OBJ as a face list.
fn parse_obj_faces(text: &str, path: &Path, limits: &Limits) -> Result<Off> {
    let mut vertices: Vec<Vector> = Vec::new();
    let mut triangles: Vec<(u32, [u32; 3])> = Vec::new();
    let mut face_count = 0usize;
    let bad =
        |line: usize, message: String| GeomError::parse(path, format!("line {line}"), message);
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let mut c = [0.0f32; 3];
                for slot in &mut c {
                    let token = tokens
                        .next()
                        .ok_or_else(|| bad(line_no, "a vertex needs three coordinates".into()))?;
                    *slot = token
                        .parse::<f32>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| bad(line_no, format!("{token:?} is not a finite number")))?;
                }
                vertices.push(Vector::from_array(c));
                Limits::check(path, "vertices", vertices.len() as u64, limits.max_vertices)?;
            }
            Some("f") => {
                let mut corners: Vec<u32> = Vec::new();
                for token in tokens {
                    let index = token.split('/').next().unwrap_or("");
                    let index: i64 = index
                        .parse()
                        .map_err(|_| bad(line_no, format!("{token:?} is not a vertex index")))?;
                    let n = vertices.len() as i64;
                    let resolved = if index > 0 { index - 1 } else { n + index };
                    if index == 0 || !(0..n).contains(&resolved) {
                        return Err(bad(
                            line_no,
                            format!(
                                "vertex index {index} is out of range (1 to {n}, or -1 to -{n})"
                            ),
                        ));
                    }
                    corners.push(resolved as u32);
                }
                if corners.len() < 3 {
                    return Err(bad(line_no, "a face needs at least three corners".into()));
                }
                for j in 1..corners.len() - 1 {
                    triangles.push((face_count as u32, [corners[0], corners[j], corners[j + 1]]));
                }
                face_count += 1;
                Limits::check(
                    path,
                    "triangles",
                    triangles.len() as u64,
                    limits.max_triangles,
                )?;
            }
            _ => {}
        }
    }
    if triangles.is_empty() {
        return Err(GeomError::parse(path, "faces", "the OBJ has no face"));
    }
    Ok(Off {
        vertices,
        triangles,
        face_count,
    })
}

/// The mesh made of `triangles` over `vertices`, with only the vertices they use.
/// `remap` has one entry per vertex and is left all `u32::MAX` again on return.
fn compact_mesh(
    vertices: &[Vector],
    triangles: &[[u32; 3]],
    remap: &mut [u32],
    path: &Path,
) -> Result<Mesh> {
    let mut used: Vec<u32> = Vec::new();
    let mut local_vertices = Vec::new();
    let local_triangles = triangles
        .iter()
        .map(|t| {
            t.map(|i| {
                let slot = &mut remap[i as usize];
                if *slot == u32::MAX {
                    *slot = local_vertices.len() as u32;
                    local_vertices.push(vertices[i as usize]);
                    used.push(i);
                }
                *slot
            })
        })
        .collect();
    for i in used {
        remap[i as usize] = u32::MAX;
    }
    Mesh::try_new(local_vertices, local_triangles)
        .map_err(|e| GeomError::parse(path, "mesh", e.to_string()))
}

/// Centres the shape's bounding box at x = y = 0 and drops it to z = 0.
pub(crate) fn canonicalize_placement(shape: &mut Shape) {
    let aabb = shape.aabb();
    if aabb.is_empty() {
        return;
    }
    let center = aabb.center();
    let offset = Vector::new(-center.x, -center.y, -aabb.min.z);
    if offset != Vector::ZERO {
        shape.transform(&PartTransform::from_translation(offset));
    }
}

/// A parsed OFF file: vertices and triangles tagged with the face they came from.
#[derive(Debug)]
struct Off {
    vertices: Vec<Vector>,
    triangles: Vec<(u32, [u32; 3])>,
    face_count: usize,
}

/// The non-empty lines of `text` with comments removed, with their 1-based line numbers.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let line = line.split('#').next().unwrap_or("").trim();
        (!line.is_empty()).then_some((i + 1, line))
    })
}

fn parse_off(text: &str, path: &Path, limits: &Limits) -> Result<Off> {
    let mut lines = content_lines(text);
    let line_error = |line_no: usize, message: String| {
        GeomError::parse(path, format!("line {line_no}"), message)
    };
    let (header_no, header) = lines
        .next()
        .ok_or_else(|| GeomError::parse(path, "header", "empty OFF file"))?;
    let keyword_end = header.find("OFF").map(|i| i + 3).ok_or_else(|| {
        line_error(
            header_no,
            format!("expected an OFF header, found {header:?}"),
        )
    })?;
    let keyword = &header[..keyword_end];
    let prefix = &keyword[..keyword.len() - 3];
    if !prefix.chars().all(|c| matches!(c, 'S' | 'T' | 'C' | 'N')) {
        return Err(line_error(
            header_no,
            format!("unsupported OFF variant {keyword:?}"),
        ));
    }
    let rest = header[keyword_end..].trim();
    if rest.split_ascii_whitespace().next() == Some("BINARY") {
        return Err(line_error(header_no, "binary OFF is not supported".into()));
    }
    let (counts_no, counts) = if rest.is_empty() {
        lines
            .next()
            .ok_or_else(|| GeomError::parse(path, "header", "OFF file has no counts"))?
    } else {
        (header_no, rest)
    };
    let mut numbers = counts.split_ascii_whitespace();
    let mut count = |what: &str| -> Result<u64> {
        let token = numbers
            .next()
            .ok_or_else(|| line_error(counts_no, format!("missing the {what} count")))?;
        token
            .parse::<u64>()
            .map_err(|_| line_error(counts_no, format!("bad {what} count {token:?}")))
    };
    let n_vertices = count("vertex")?;
    let n_faces = count("face")?;
    Limits::check(path, "vertices", n_vertices, limits.max_vertices)?;
    Limits::check(path, "faces", n_faces, limits.max_triangles)?;

    // A claimed count within the limits still reserves no more than the text can hold
    // (a vertex line takes at least 6 bytes, a face line at least 8).
    let mut vertices = Vec::with_capacity(n_vertices.min(text.len() as u64 / 6) as usize);
    for vertex_idx in 0..n_vertices {
        let (line_no, line) = lines.next().ok_or_else(|| {
            GeomError::parse(
                path,
                "vertices",
                format!("file ends after {vertex_idx} of {n_vertices} vertices"),
            )
        })?;
        let mut tokens = line.split_ascii_whitespace();
        let mut xyz = [0.0f32; 3];
        for slot in &mut xyz {
            let token = tokens
                .next()
                .ok_or_else(|| line_error(line_no, "a vertex needs three coordinates".into()))?;
            *slot = token
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| line_error(line_no, format!("bad coordinate {token:?}")))?;
        }
        vertices.push(Vector::from_array(xyz));
    }

    let mut triangles = Vec::with_capacity(n_faces.min(text.len() as u64 / 8) as usize);
    let mut corners: Vec<u32> = Vec::new();
    for face_idx in 0..n_faces {
        let (line_no, line) = lines.next().ok_or_else(|| {
            GeomError::parse(
                path,
                "faces",
                format!("file ends after {face_idx} of {n_faces} faces"),
            )
        })?;
        let mut tokens = line.split_ascii_whitespace();
        let k_token = tokens.next().unwrap_or("");
        let k: usize = k_token
            .parse()
            .map_err(|_| line_error(line_no, format!("bad corner count {k_token:?}")))?;
        if k < 3 {
            return Err(line_error(
                line_no,
                format!("face {face_idx} has {k} corners, need 3"),
            ));
        }
        corners.clear();
        for _ in 0..k {
            let token = tokens.next().ok_or_else(|| {
                line_error(
                    line_no,
                    format!("face {face_idx} lists fewer than {k} corners"),
                )
            })?;
            let index = token
                .parse::<u64>()
                .ok()
                .filter(|&i| i < n_vertices)
                .ok_or_else(|| {
                    line_error(
                        line_no,
                        format!("bad vertex index {token:?} (there are {n_vertices} vertices)"),
                    )
                })?;
            corners.push(index as u32);
        }
        for j in 1..k - 1 {
            triangles.push((face_idx as u32, [corners[0], corners[j], corners[j + 1]]));
        }
        Limits::check(
            path,
            "triangles",
            triangles.len() as u64,
            limits.max_triangles,
        )?;
    }
    Ok(Off {
        vertices,
        triangles,
        face_count: n_faces as usize,
    })
}

/// Parses one integer label per `unit` (a face of a mesh, or a point of a point set) from the
/// bytes of a seg file, which must hold exactly `face_count` of them.
pub(crate) fn parse_seg(
    bytes: &[u8],
    path: &Path,
    face_count: usize,
    unit: &str,
    limits: &Limits,
) -> Result<Vec<i64>> {
    let text = super::atomic::limited_text(bytes, path, limits, "seg")?;
    let mut labels = Vec::with_capacity(face_count.min(bytes.len() / 2 + 1));
    for (line_idx, line) in text.lines().enumerate() {
        let token = line.trim();
        if token.is_empty() {
            continue;
        }
        let label = token.parse::<i64>().map_err(|_| {
            GeomError::parse(
                path,
                format!("line {}", line_idx + 1),
                format!("expected an integer {unit} label, found {token:?}"),
            )
        })?;
        labels.push(label);
        if labels.len() > face_count {
            break;
        }
    }
    if labels.len() != face_count {
        let found = if labels.len() > face_count {
            format!("more than {face_count}")
        } else {
            labels.len().to_string()
        };
        return Err(GeomError::parse(
            path,
            "labels",
            format!(
                "the seg file has {found} {unit} labels but the {} has {face_count} {unit}s",
                if unit == "face" { "mesh" } else { "point set" }
            ),
        ));
    }
    Ok(labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slice_reader_splits_by_seg_labels() {
        let off = b"OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
        let shape = read_off_slice(
            off,
            Path::new("s.off"),
            Some((b"7\n3\n", Path::new("s.seg"))),
            &Limits::default(),
        )
        .unwrap();
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["seg3", "seg7"]);
        assert_eq!(shape.name, "s");
        let err = read_off_slice(
            off,
            Path::new("s.off"),
            Some((b"7\n", Path::new("s.seg"))),
            &Limits::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("s.seg") && err.contains("1 face labels"),
            "{err}"
        );
    }

    #[test]
    fn glued_header_and_variants() {
        let text = "COFF4 2 0\n0 0 0 255 0 0\n1 0 0 1 2 3\n1 1 0 0 0 0\n0 1 0 0 0 0\n\
                    3 0 1 2\n3 0 2 3 255 0 0\n";
        let off = parse_off(text, Path::new("g.off"), &Limits::default()).unwrap();
        assert_eq!(off.vertices.len(), 4);
        assert_eq!(off.triangles.len(), 2);
        assert_eq!(off.face_count, 2);
        let err = parse_off("4OFF\n1 0 0\n", Path::new("h.off"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("h.off") && err.contains("4OFF"), "{err}");
    }

    #[test]
    fn bad_index_names_the_line() {
        let text = "OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
        let err = parse_off(text, Path::new("i.off"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("i.off") && err.contains("line 7") && err.contains("\"7\""),
            "{err}"
        );
    }

    #[test]
    fn face_count_over_limit_is_refused() {
        let text = "OFF\n3 999999999 0\n";
        let err = parse_off(text, Path::new("l.off"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("l.off") && err.contains("faces"), "{err}");
    }
}
