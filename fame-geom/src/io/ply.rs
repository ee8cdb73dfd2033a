//! Labelled point clouds as binary little-endian PLY (for segmentation data sets and viewers).
//!
//! Each vertex has `float x y z nx ny nz`, `uint part_id`, `int label_id` and `int
//! semantic_id` (36 bytes). A label's id is its index in [`Label::KNOWN`] for the built-in
//! labels, and `KNOWN.len() + k` for the k-th custom label met in the points; `-1` means
//! unlabelled. Semantic names ([`Semantic`]) are numbered the same way from
//! [`Semantic::KNOWN`]. The header names every id used, one `comment label <id> <name>` or
//! `comment semantic <id> <name>` line each.

use std::path::Path;

use crate::error::{GeomError, Result};
use crate::io::atomic::write_atomic;
use crate::label::{Label, Semantic};
use crate::math::Vector;
use crate::part::PartId;
use crate::shape::Shape;

/// A surface point with its normal, its part and the part's label.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelledPoint {
    /// The point.
    pub position: Vector,
    /// The unit normal of the surface there.
    pub normal: Vector,
    /// The part it lies on.
    pub part: PartId,
    /// The part's label, if any.
    pub label: Option<Label>,
    /// The part's semantic name, if any.
    pub semantic: Option<Semantic>,
}

/// The size of one PLY vertex record in bytes.
pub const PLY_POINT_BYTES: usize = 36;

/// The labelled points of a shape: every part's surface samples, in part order.
pub fn shape_points(shape: &Shape) -> Vec<LabelledPoint> {
    shape
        .parts
        .iter()
        .flat_map(|part| {
            part.samples.iter().map(move |s| LabelledPoint {
                position: s.position,
                normal: s.normal,
                part: part.id,
                label: part.label.clone(),
                semantic: part.semantic.clone(),
            })
        })
        .collect()
}

/// Which label columns a labelled point cloud carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PointLabels {
    /// `label_id` and `semantic_id` (36-byte records).
    #[default]
    Both,
    /// `label_id` only: the functionality labels (32-byte records).
    Functionality,
    /// `semantic_id` only: the semantic part names (32-byte records).
    Semantic,
}

impl PointLabels {
    /// Whether `label_id` is written.
    pub fn functionality(self) -> bool {
        self != PointLabels::Semantic
    }

    /// Whether `semantic_id` is written.
    pub fn semantic(self) -> bool {
        self != PointLabels::Functionality
    }

    /// The size of one vertex record in bytes.
    pub fn record_bytes(self) -> usize {
        match self {
            PointLabels::Both => PLY_POINT_BYTES,
            _ => PLY_POINT_BYTES - 4,
        }
    }
}

/// How [`points_ply_to_vec_with`] writes a labelled point cloud.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PlyOptions {
    /// Which label columns to write.
    pub labels: PointLabels,
    /// Custom (not built-in) labels numbered first after [`Label::KNOWN`], in this order, so
    /// that every file of a data set numbers them alike. Others met in the points follow.
    pub custom_labels: Vec<String>,
    /// The same for semantic names, after [`Semantic::KNOWN`].
    pub custom_semantics: Vec<String>,
}

/// Numbers names by a built-in vocabulary (`known`), preset custom names after it, then
/// other names in order of first appearance, `-1` for none; remembers which ids were used.
struct IdTable<'a> {
    known: &'static [&'static str],
    custom: Vec<&'a str>,
    used: Vec<(i32, &'a str)>,
}

impl<'a> IdTable<'a> {
    fn new(known: &'static [&'static str], preset: &'a [String]) -> Self {
        Self {
            known,
            custom: preset.iter().map(String::as_str).collect(),
            used: Vec::new(),
        }
    }

    fn id(&mut self, name: Option<&'a str>) -> i32 {
        let Some(name) = name else { return -1 };
        let id = match self.known.iter().position(|k| *k == name) {
            Some(k) => k,
            None => {
                self.known.len()
                    + self
                        .custom
                        .iter()
                        .position(|c| *c == name)
                        .unwrap_or_else(|| {
                            self.custom.push(name);
                            self.custom.len() - 1
                        })
            }
        } as i32;
        if !self.used.iter().any(|(u, _)| *u == id) {
            self.used.push((id, name));
        }
        id
    }

    /// One `comment <what> <id> <name>` line per used id, ascending.
    fn comments(mut self, what: &str, header: &mut String) {
        self.used.sort_unstable();
        for (id, name) in &self.used {
            header.push_str(&format!("comment {what} {id} {name}\n"));
        }
    }
}

/// The binary PLY bytes of a labelled point cloud (layout in the module docs), with both
/// label columns.
pub fn points_ply_to_vec(points: &[LabelledPoint]) -> Vec<u8> {
    points_ply_to_vec_with(points, &PlyOptions::default())
}

/// The binary PLY bytes of a labelled point cloud, with the label columns and the custom
/// numbering of `options`.
pub fn points_ply_to_vec_with(points: &[LabelledPoint], options: &PlyOptions) -> Vec<u8> {
    let mut labels = IdTable::new(Label::KNOWN, &options.custom_labels);
    let mut semantics = IdTable::new(Semantic::KNOWN, &options.custom_semantics);
    let which = options.labels;
    let ids: Vec<(i32, i32)> = points
        .iter()
        .map(|point| {
            (
                if which.functionality() {
                    labels.id(point.label.as_ref().map(Label::as_str))
                } else {
                    -1
                },
                if which.semantic() {
                    semantics.id(point.semantic.as_ref().map(Semantic::as_str))
                } else {
                    -1
                },
            )
        })
        .collect();
    let mut header = String::from(
        "ply\nformat binary_little_endian 1.0\ncomment fame-rs labelled point cloud\n",
    );
    labels.comments("label", &mut header);
    semantics.comments("semantic", &mut header);
    header.push_str(&format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\nproperty uint part_id\n",
        points.len()
    ));
    if which.functionality() {
        header.push_str("property int label_id\n");
    }
    if which.semantic() {
        header.push_str("property int semantic_id\n");
    }
    header.push_str("end_header\n");
    let mut out = Vec::with_capacity(header.len() + points.len() * which.record_bytes());
    out.extend_from_slice(header.as_bytes());
    for (point, (label_id, semantic_id)) in points.iter().zip(ids) {
        for x in point
            .position
            .to_array()
            .into_iter()
            .chain(point.normal.to_array())
        {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&point.part.0.to_le_bytes());
        if which.functionality() {
            out.extend_from_slice(&label_id.to_le_bytes());
        }
        if which.semantic() {
            out.extend_from_slice(&semantic_id.to_le_bytes());
        }
    }
    out
}

/// Writes a labelled point cloud as binary PLY with both label columns, crash-safely.
pub fn write_points_ply(points: &[LabelledPoint], path: &Path) -> Result<()> {
    write_atomic(path, &points_ply_to_vec(points))
}

/// Writes a labelled point cloud as binary PLY as `options` say, crash-safely.
pub fn write_points_ply_with(
    points: &[LabelledPoint],
    path: &Path,
    options: &PlyOptions,
) -> Result<()> {
    write_atomic(path, &points_ply_to_vec_with(points, options))
}

/// Reads a labelled point cloud written by [`write_points_ply`] or
/// [`write_points_ply_with`] (either label column, or both). Label and semantic ids are
/// named by the header's comments; a column that is absent reads as `None`.
///
/// # Errors
/// [`GeomError::Io`] when the file cannot be read; [`GeomError::Parse`] naming the header
/// line or the point and field at fault otherwise.
pub fn read_points_ply(path: &Path) -> Result<Vec<LabelledPoint>> {
    let bytes = std::fs::read(path).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    points_ply_from_slice(&bytes, path)
}

/// [`read_points_ply`] of bytes in memory (`path` names them in errors).
pub fn points_ply_from_slice(bytes: &[u8], path: &Path) -> Result<Vec<LabelledPoint>> {
    let err = |field: String, message: String| GeomError::Parse {
        path: path.to_path_buf(),
        field,
        message,
    };
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .ok_or_else(|| err("header".into(), "no `end_header` line".into()))?
        + 11;
    let header = std::str::from_utf8(&bytes[..end])
        .map_err(|_| err("header".into(), "not UTF-8 text".into()))?;
    let mut lines = header.lines().enumerate();
    if lines.next().map(|(_, l)| l) != Some("ply") {
        return Err(err(
            "line 1".into(),
            "the file does not start with `ply`".into(),
        ));
    }
    let mut count = None;
    let mut properties = Vec::new();
    let mut label_names = std::collections::BTreeMap::new();
    let mut semantic_names = std::collections::BTreeMap::new();
    for (i, line) in lines {
        let at = || format!("line {}", i + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "binary_little_endian", "1.0"] | ["end_header"] => {}
            ["format", ..] => {
                return Err(err(
                    at(),
                    format!("{line:?}: only binary_little_endian 1.0 is read"),
                ));
            }
            ["comment", kind @ ("label" | "semantic"), id, name] => {
                let id: i32 = id
                    .parse()
                    .map_err(|_| err(at(), format!("{id:?} is not an id")))?;
                let names = if *kind == "label" {
                    &mut label_names
                } else {
                    &mut semantic_names
                };
                names.insert(id, name.to_string());
            }
            ["comment", ..] => {}
            ["element", "vertex", n] => {
                count = Some(
                    n.parse::<usize>()
                        .map_err(|_| err(at(), format!("{n:?} is not a vertex count")))?,
                );
            }
            ["property", kind, name] => properties.push((kind.to_string(), name.to_string())),
            _ => {
                return Err(err(
                    at(),
                    format!("{line:?} is not part of a labelled point cloud"),
                ));
            }
        }
    }
    let count = count.ok_or_else(|| err("header".into(), "no `element vertex` line".into()))?;
    let base = ["x", "y", "z", "nx", "ny", "nz"];
    let mut expected: Vec<(String, String)> = base
        .iter()
        .map(|n| ("float".to_string(), n.to_string()))
        .collect();
    expected.push(("uint".into(), "part_id".into()));
    let has = |name: &str| properties.iter().any(|(_, n)| n == name);
    let (functionality, semantic) = (has("label_id"), has("semantic_id"));
    if functionality {
        expected.push(("int".into(), "label_id".into()));
    }
    if semantic {
        expected.push(("int".into(), "semantic_id".into()));
    }
    if properties != expected {
        return Err(err(
            "properties".into(),
            format!(
                "expected {} in this order, found {}",
                expected
                    .iter()
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                properties
                    .iter()
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let record = 28 + 4 * (usize::from(functionality) + usize::from(semantic));
    let body = &bytes[end..];
    if body.len() != count * record {
        return Err(err(
            "element vertex".into(),
            format!(
                "{count} points of {record} bytes need {} bytes after the header, found {}",
                count * record,
                body.len()
            ),
        ));
    }
    let word =
        |r: &[u8], k: usize| -> [u8; 4] { [r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]] };
    body.chunks_exact(record)
        .enumerate()
        .map(|(i, r)| {
            let f = |k: usize| f32::from_le_bytes(word(r, k));
            let mut next = 7;
            let mut column =
                |on: bool, names: &std::collections::BTreeMap<i32, String>, field: &str| {
                    if !on {
                        return Ok(None);
                    }
                    let id = i32::from_le_bytes(word(r, next));
                    next += 1;
                    if id < 0 {
                        return Ok(None);
                    }
                    names.get(&id).cloned().map(Some).ok_or_else(|| {
                        err(
                            format!("point {i}.{field}"),
                            format!("id {id} is not named by a comment"),
                        )
                    })
                };
            let label = column(functionality, &label_names, "label_id")?
                .map(|n| Label::try_new(&n).map_err(|m| err(format!("point {i}.label_id"), m)))
                .transpose()?;
            let semantic_name = column(semantic, &semantic_names, "semantic_id")?
                .map(|n| {
                    Semantic::try_new(&n).map_err(|m| err(format!("point {i}.semantic_id"), m))
                })
                .transpose()?;
            Ok(LabelledPoint {
                position: Vector::new(f(0), f(1), f(2)),
                normal: Vector::new(f(3), f(4), f(5)),
                part: PartId(u32::from_le_bytes(word(r, 6))),
                label,
                semantic: semantic_name,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_records() {
        let points = vec![
            LabelledPoint {
                position: Vector::X,
                normal: Vector::Z,
                part: PartId(3),
                label: Some(Label::ROLLING),
                semantic: Some(Semantic::WHEEL),
            },
            LabelledPoint {
                position: Vector::Y,
                normal: Vector::Z,
                part: PartId(4),
                label: None,
                semantic: Some(Semantic::try_new("spoke").unwrap()),
            },
            LabelledPoint {
                position: Vector::ZERO,
                normal: Vector::X,
                part: PartId(5),
                label: Some(Label::try_new("propeller").unwrap()),
                semantic: None,
            },
        ];
        let bytes = points_ply_to_vec(&points);
        let end = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap()
            + 11;
        let header = std::str::from_utf8(&bytes[..end]).unwrap();
        assert!(header.contains("comment label 5 rolling\n"), "{header}");
        assert!(
            header.contains(&format!("comment label {} propeller\n", Label::KNOWN.len())),
            "{header}"
        );
        assert!(header.contains("element vertex 3\n"));
        assert!(header.contains("comment semantic 9 wheel\n"), "{header}");
        assert!(
            header.contains(&format!(
                "comment semantic {} spoke\n",
                Semantic::KNOWN.len()
            )),
            "{header}"
        );
        assert!(header.ends_with("property int label_id\nproperty int semantic_id\nend_header\n"));
        assert_eq!(bytes.len() - end, 3 * PLY_POINT_BYTES);
        let record = &bytes[end + PLY_POINT_BYTES..end + 2 * PLY_POINT_BYTES];
        assert_eq!(f32::from_le_bytes(record[4..8].try_into().unwrap()), 1.0);
        assert_eq!(u32::from_le_bytes(record[24..28].try_into().unwrap()), 4);
        assert_eq!(i32::from_le_bytes(record[28..32].try_into().unwrap()), -1);
        assert_eq!(
            i32::from_le_bytes(record[32..36].try_into().unwrap()),
            Semantic::KNOWN.len() as i32
        );
        let last = &bytes[end + 2 * PLY_POINT_BYTES..];
        assert_eq!(i32::from_le_bytes(last[32..36].try_into().unwrap()), -1);
    }

    fn sample_points() -> Vec<LabelledPoint> {
        vec![
            LabelledPoint {
                position: Vector::new(1.0, -2.0, 0.5),
                normal: Vector::Z,
                part: PartId(3),
                label: Some(Label::ROLLING),
                semantic: Some(Semantic::WHEEL),
            },
            LabelledPoint {
                position: Vector::Y,
                normal: Vector::X,
                part: PartId(4),
                label: Some(Label::try_new("propeller").unwrap()),
                semantic: Some(Semantic::try_new("spoke").unwrap()),
            },
            LabelledPoint {
                position: Vector::ZERO,
                normal: Vector::NEG_Y,
                part: PartId(5),
                label: None,
                semantic: None,
            },
        ]
    }

    #[test]
    fn every_column_choice_round_trips() {
        let points = sample_points();
        let path = Path::new("cloud.ply");
        for labels in [
            PointLabels::Both,
            PointLabels::Functionality,
            PointLabels::Semantic,
        ] {
            let options = PlyOptions {
                labels,
                ..PlyOptions::default()
            };
            let bytes = points_ply_to_vec_with(&points, &options);
            let back = points_ply_from_slice(&bytes, path).unwrap();
            assert_eq!(back.len(), points.len());
            for (a, b) in points.iter().zip(&back) {
                assert_eq!(
                    (a.position, a.normal, a.part),
                    (b.position, b.normal, b.part)
                );
                let label = if labels.functionality() {
                    a.label.clone()
                } else {
                    None
                };
                let semantic = if labels.semantic() {
                    a.semantic.clone()
                } else {
                    None
                };
                assert_eq!(
                    (label, semantic),
                    (b.label.clone(), b.semantic.clone()),
                    "{labels:?}"
                );
            }
            let header_end = bytes
                .windows(11)
                .position(|w| w == b"end_header\n")
                .unwrap()
                + 11;
            assert_eq!(bytes.len() - header_end, 3 * labels.record_bytes());
        }
        assert_eq!(
            points_ply_to_vec(&points),
            points_ply_to_vec_with(&points, &PlyOptions::default())
        );
    }

    #[test]
    fn preset_custom_names_number_every_file_alike() {
        let points = sample_points();
        let options = PlyOptions {
            custom_labels: vec!["kite".into(), "propeller".into()],
            custom_semantics: vec!["spoke".into()],
            ..PlyOptions::default()
        };
        let bytes = points_ply_to_vec_with(&points, &options);
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains(&format!(
            "comment label {} propeller\n",
            Label::KNOWN.len() + 1
        )));
        assert!(text.contains(&format!(
            "comment semantic {} spoke\n",
            Semantic::KNOWN.len()
        )));
        assert!(!text.contains("kite"), "unused names are not listed");
    }

    #[test]
    fn bad_clouds_name_the_field() {
        let path = Path::new("bad.ply");
        let good = points_ply_to_vec(&sample_points());
        let e = points_ply_from_slice(&good[..good.len() - 1], path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.ply") && e.contains("element vertex"), "{e}");
        let end = good.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let edit = |from: &str, to: &str| {
            let header = std::str::from_utf8(&good[..end]).unwrap().replace(from, to);
            let mut bytes = header.into_bytes();
            bytes.extend_from_slice(&good[end..]);
            bytes
        };
        let text = edit("comment label 5 rolling\n", "comment x\n");
        let e = points_ply_from_slice(&text, path).unwrap_err().to_string();
        assert!(e.contains("point 0.label_id"), "{e}");
        let e = points_ply_from_slice(b"ply\nformat ascii 1.0\nend_header\n", path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
        let swapped = edit(
            "property float nx\nproperty float ny",
            "property float ny\nproperty float nx",
        );
        let e = points_ply_from_slice(&swapped, path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("properties"), "{e}");
        assert!(read_points_ply(Path::new("/nonexistent/x.ply")).is_err());
    }
}
