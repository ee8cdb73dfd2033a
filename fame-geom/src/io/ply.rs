//! Labelled point clouds as binary little-endian PLY (for segmentation data sets and viewers).
//!
//! Each vertex has `float x y z nx ny nz`, `uint part_id`, `int label_id` and `int
//! semantic_id` (36 bytes). A label's id is its index in [`Label::KNOWN`] for the built-in
//! labels, and `KNOWN.len() + k` for the k-th custom label met in the points; `-1` means
//! unlabelled. Semantic names ([`Semantic`]) are numbered the same way from
//! [`Semantic::KNOWN`]. The header names every id used, one `comment label <id> <name>` or
//! `comment semantic <id> <name>` line each.

use std::path::Path;

use crate::error::Result;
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

/// Numbers names by a built-in vocabulary (`known`), custom names after it in order of first
/// appearance, `-1` for none; remembers which ids were used.
struct IdTable<'a> {
    known: &'static [&'static str],
    custom: Vec<&'a str>,
    used: Vec<(i32, &'a str)>,
}

impl<'a> IdTable<'a> {
    fn new(known: &'static [&'static str]) -> Self {
        Self {
            known,
            custom: Vec::new(),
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

/// The binary PLY bytes of a labelled point cloud (layout in the module docs).
pub fn points_ply_to_vec(points: &[LabelledPoint]) -> Vec<u8> {
    let mut labels = IdTable::new(Label::KNOWN);
    let mut semantics = IdTable::new(Semantic::KNOWN);
    let ids: Vec<(i32, i32)> = points
        .iter()
        .map(|point| {
            (
                labels.id(point.label.as_ref().map(Label::as_str)),
                semantics.id(point.semantic.as_ref().map(Semantic::as_str)),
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
         property float nx\nproperty float ny\nproperty float nz\n\
         property uint part_id\nproperty int label_id\nproperty int semantic_id\nend_header\n",
        points.len()
    ));
    let mut out = Vec::with_capacity(header.len() + points.len() * PLY_POINT_BYTES);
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
        out.extend_from_slice(&label_id.to_le_bytes());
        out.extend_from_slice(&semantic_id.to_le_bytes());
    }
    out
}

/// Writes a labelled point cloud as binary PLY, crash-safely.
pub fn write_points_ply(points: &[LabelledPoint], path: &Path) -> Result<()> {
    write_atomic(path, &points_ply_to_vec(points))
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
}
