//! Labelled point clouds as binary little-endian PLY (for segmentation data sets and viewers).
//!
//! Each vertex has `float x y z nx ny nz`, `uint part_id` and `int label_id` (32 bytes). A
//! label's id is its index in [`Label::KNOWN`] for the built-in labels, and `KNOWN.len() + k`
//! for the k-th custom label met in the points; `-1` means unlabelled. The header names every
//! label id used, one `comment label <id> <name>` line each.

use std::path::Path;

use crate::error::Result;
use crate::io::atomic::write_atomic;
use crate::label::Label;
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
}

/// The size of one PLY vertex record in bytes.
pub const PLY_POINT_BYTES: usize = 32;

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
            })
        })
        .collect()
}

/// The binary PLY bytes of a labelled point cloud (layout in the module docs).
pub fn points_ply_to_vec(points: &[LabelledPoint]) -> Vec<u8> {
    let mut custom: Vec<&str> = Vec::new();
    let mut used: Vec<(i32, &str)> = Vec::new();
    let mut ids = Vec::with_capacity(points.len());
    for point in points {
        let id = match &point.label {
            None => -1,
            Some(label) => {
                let name = label.as_str();
                let id = match Label::KNOWN.iter().position(|k| *k == name) {
                    Some(k) => k,
                    None => {
                        Label::KNOWN.len()
                            + custom.iter().position(|c| *c == name).unwrap_or_else(|| {
                                custom.push(name);
                                custom.len() - 1
                            })
                    }
                } as i32;
                if !used.iter().any(|(u, _)| *u == id) {
                    used.push((id, name));
                }
                id
            }
        };
        ids.push(id);
    }
    used.sort_unstable();
    let mut header = String::from(
        "ply\nformat binary_little_endian 1.0\ncomment fame-rs labelled point cloud\n",
    );
    for (id, name) in &used {
        header.push_str(&format!("comment label {id} {name}\n"));
    }
    header.push_str(&format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         property uint part_id\nproperty int label_id\nend_header\n",
        points.len()
    ));
    let mut out = Vec::with_capacity(header.len() + points.len() * PLY_POINT_BYTES);
    out.extend_from_slice(header.as_bytes());
    for (point, id) in points.iter().zip(ids) {
        for x in point
            .position
            .to_array()
            .into_iter()
            .chain(point.normal.to_array())
        {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&point.part.0.to_le_bytes());
        out.extend_from_slice(&id.to_le_bytes());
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
            },
            LabelledPoint {
                position: Vector::Y,
                normal: Vector::Z,
                part: PartId(4),
                label: None,
            },
            LabelledPoint {
                position: Vector::ZERO,
                normal: Vector::X,
                part: PartId(5),
                label: Some(Label::try_new("propeller").unwrap()),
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
        assert_eq!(bytes.len() - end, 3 * PLY_POINT_BYTES);
        let record = &bytes[end + PLY_POINT_BYTES..end + 2 * PLY_POINT_BYTES];
        assert_eq!(f32::from_le_bytes(record[4..8].try_into().unwrap()), 1.0);
        assert_eq!(u32::from_le_bytes(record[24..28].try_into().unwrap()), 4);
        assert_eq!(i32::from_le_bytes(record[28..32].try_into().unwrap()), -1);
    }
}
