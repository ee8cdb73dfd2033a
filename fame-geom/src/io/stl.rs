//! STL reading (binary and ASCII), with identical corners merged into indexed vertices.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::math::Vector;
use crate::mesh::Mesh;

/// The size of a binary STL header plus its triangle count.
const BINARY_HEADER_BYTES: u64 = 84;
/// The size of one binary STL triangle record (normal, three corners, attribute word).
const BINARY_TRIANGLE_BYTES: u64 = 50;

/// Reads an STL file (binary or ASCII) into an indexed [`Mesh`].
///
/// The format is detected as binary STL specifies it: a file is binary when its size is
/// exactly `84 + 50 * n` for the triangle count `n` in bytes 80..84. A file that does not
/// match that size and starts with `solid` is read as ASCII; any other size mismatch is an
/// error (truncated or padded file). The triangle count is checked against the file size and
/// against [`Limits::max_triangles`] before anything is allocated.
///
/// Corners with bit-identical coordinates become one vertex (`-0.0` counts as `0.0`), so
/// the mesh is indexed; triangles that collapse to fewer than three distinct vertices are
/// dropped. Stored facet normals are ignored (winding defines the normal).
pub fn read_stl(path: &Path, limits: &Limits) -> Result<Mesh> {
    let bytes = read_file_limited(path, limits)?;
    parse_stl(&bytes, path, limits)
}

/// Parses STL bytes as [`read_stl`] does; `path` only names the source in errors.
pub fn parse_stl(bytes: &[u8], path: &Path, limits: &Limits) -> Result<Mesh> {
    let len = bytes.len() as u64;
    let binary_count = if len >= BINARY_HEADER_BYTES {
        Some(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]))
    } else {
        None
    };
    let binary_size_matches = binary_count
        .is_some_and(|n| BINARY_HEADER_BYTES + BINARY_TRIANGLE_BYTES * u64::from(n) == len);
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid");
    if looks_ascii && !binary_size_matches {
        return parse_ascii(bytes, path, limits);
    }
    let Some(count) = binary_count else {
        return Err(GeomError::parse(
            path,
            "header",
            format!("binary STL is truncated: {len} bytes, a header alone needs 84"),
        ));
    };
    Limits::check(path, "triangles", u64::from(count), limits.max_triangles)?;
    if !binary_size_matches {
        let expected = BINARY_HEADER_BYTES + BINARY_TRIANGLE_BYTES * u64::from(count);
        return Err(GeomError::parse(
            path,
            "triangle count",
            format!(
                "header claims {count} triangles, which need {expected} bytes, but the file \
                 has {len} bytes (truncated or corrupt)"
            ),
        ));
    }
    let mut builder = MeshBuilder::with_capacity(count as usize);
    for (index, record) in bytes[BINARY_HEADER_BYTES as usize..]
        .chunks_exact(50)
        .enumerate()
    {
        let mut corners = [Vector::ZERO; 3];
        for (corner, slot) in corners.iter_mut().enumerate() {
            let offset = 12 + corner * 12;
            let coordinate = |axis: usize| {
                let at = offset + axis * 4;
                f32::from_le_bytes([record[at], record[at + 1], record[at + 2], record[at + 3]])
            };
            *slot = Vector::new(coordinate(0), coordinate(1), coordinate(2));
        }
        builder.push_triangle(corners, || format!("triangle {index}"), path)?;
    }
    builder.finish(path, limits)
}

/// Parses an ASCII STL (`solid` / `facet` / `outer loop` / `vertex x y z` ...).
fn parse_ascii(bytes: &[u8], path: &Path, limits: &Limits) -> Result<Mesh> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| GeomError::parse(path, "text", format!("ASCII STL is not UTF-8: {e}")))?;
    let mut builder = MeshBuilder::with_capacity(0);
    let mut corners: Vec<Vector> = Vec::with_capacity(3);
    let mut in_loop = false;
    let mut n_triangles: u64 = 0;
    for (line_idx, line) in text.lines().enumerate() {
        let line_no = line_idx + 1;
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            "outer" => {
                if in_loop {
                    return Err(ascii_error(path, line_no, "`outer loop` inside a loop"));
                }
                in_loop = true;
                corners.clear();
            }
            "vertex" => {
                if !in_loop {
                    return Err(ascii_error(path, line_no, "`vertex` outside `outer loop`"));
                }
                let mut xyz = [0.0f32; 3];
                for slot in &mut xyz {
                    let token = tokens.next().ok_or_else(|| {
                        ascii_error(path, line_no, "`vertex` needs three coordinates")
                    })?;
                    *slot = token.parse().map_err(|_| {
                        ascii_error(path, line_no, &format!("bad coordinate {token:?}"))
                    })?;
                }
                if corners.len() == 3 {
                    return Err(ascii_error(
                        path,
                        line_no,
                        "a facet has more than three vertices",
                    ));
                }
                corners.push(Vector::from_array(xyz));
            }
            "endloop" => {
                if !in_loop || corners.len() != 3 {
                    return Err(ascii_error(
                        path,
                        line_no,
                        &format!("a facet loop has {} vertices, expected 3", corners.len()),
                    ));
                }
                in_loop = false;
                n_triangles += 1;
                Limits::check(path, "triangles", n_triangles, limits.max_triangles)?;
                let triangle = [corners[0], corners[1], corners[2]];
                builder.push_triangle(triangle, || format!("line {line_no}"), path)?;
            }
            "solid" | "facet" | "endfacet" | "endsolid" => {}
            other => {
                return Err(ascii_error(
                    path,
                    line_no,
                    &format!("unexpected keyword {other:?}"),
                ));
            }
        }
    }
    if in_loop {
        return Err(GeomError::parse(
            path,
            "end of file",
            "ASCII STL ends inside a facet loop",
        ));
    }
    builder.finish(path, limits)
}

fn ascii_error(path: &Path, line_no: usize, message: &str) -> GeomError {
    GeomError::parse(path, format!("line {line_no}"), message)
}

/// The merge key of a point: its coordinates' bits, with `-0.0` counted as `0.0`.
fn vertex_key(point: Vector) -> [u32; 3] {
    let point = point + Vector::ZERO;
    [point.x.to_bits(), point.y.to_bits(), point.z.to_bits()]
}

/// Builds an indexed mesh from triangle soup, merging bit-identical corners.
pub(crate) struct MeshBuilder {
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    index_of: HashMap<[u32; 3], u32>,
}

impl MeshBuilder {
    /// A builder with room for `n_triangles` triangles.
    pub(crate) fn with_capacity(n_triangles: usize) -> Self {
        MeshBuilder {
            vertices: Vec::with_capacity(n_triangles / 2 + 3),
            triangles: Vec::with_capacity(n_triangles),
            index_of: HashMap::with_capacity(n_triangles / 2 + 3),
        }
    }

    /// The index of `point`, adding it when new.
    fn vertex(&mut self, point: Vector) -> u32 {
        let next = self.vertices.len() as u32;
        *self.index_of.entry(vertex_key(point)).or_insert_with(|| {
            // Stored as `+ 0.0` too, so a merged -0.0 reads back as 0.0 whichever came first.
            self.vertices.push(point + Vector::ZERO);
            next
        })
    }

    /// Adds a triangle; `field` names it in the error when a corner is not finite.
    pub(crate) fn push_triangle(
        &mut self,
        corners: [Vector; 3],
        field: impl FnOnce() -> String,
        path: &Path,
    ) -> Result<()> {
        if let Some(bad) = corners.iter().find(|c| !c.is_finite()) {
            return Err(GeomError::parse(
                path,
                field(),
                format!("non-finite vertex coordinate {bad:?}"),
            ));
        }
        // A triangle with two bit-identical corners is dropped before its corners are added,
        // so that no vertex is left unused.
        let keys = corners.map(vertex_key);
        if keys[0] == keys[1] || keys[1] == keys[2] || keys[0] == keys[2] {
            return Ok(());
        }
        let triangle = corners.map(|p| self.vertex(p));
        self.triangles.push(triangle);
        Ok(())
    }

    /// The mesh, checking the vertex count against the limits.
    pub(crate) fn finish(self, path: &Path, limits: &Limits) -> Result<Mesh> {
        Limits::check(
            path,
            "vertices",
            self.vertices.len() as u64,
            limits.max_vertices,
        )?;
        Mesh::try_new(self.vertices, self.triangles)
            .map_err(|e| GeomError::parse(path, "mesh", e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut bytes = vec![0u8; 80];
        bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for triangle in triangles {
            bytes.extend_from_slice(&[0u8; 12]);
            for corner in triangle {
                for coordinate in corner {
                    bytes.extend_from_slice(&coordinate.to_le_bytes());
                }
            }
            bytes.extend_from_slice(&[0u8; 2]);
        }
        bytes
    }

    /// Two triangles of a unit square sharing an edge.
    const SQUARE: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];

    #[test]
    fn binary_square_is_indexed() {
        let bytes = binary_stl(&SQUARE);
        let mesh = parse_stl(&bytes, Path::new("sq.stl"), &Limits::default()).unwrap();
        assert_eq!(mesh.vertices().len(), 4);
        assert_eq!(mesh.triangles().len(), 2);
        assert!((mesh.area() - 1.0).abs() < 1e-6);
        assert_eq!(mesh.triangle_normal(0), Vector::Z);
    }

    #[test]
    fn binary_with_solid_header_is_still_binary() {
        let mut bytes = binary_stl(&SQUARE);
        bytes[..5].copy_from_slice(b"solid");
        let mesh = parse_stl(&bytes, Path::new("sq.stl"), &Limits::default()).unwrap();
        assert_eq!(mesh.triangles().len(), 2);
    }

    #[test]
    fn negative_zero_merges_with_zero() {
        let mut square = SQUARE;
        square[1][0] = [-0.0, 0.0, -0.0];
        let mesh = parse_stl(
            &binary_stl(&square),
            Path::new("sq.stl"),
            &Limits::default(),
        )
        .unwrap();
        assert_eq!(mesh.vertices().len(), 4);
    }

    #[test]
    fn ascii_square() {
        let text = "solid square\n\
            facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n \
            endloop\nendfacet\n\
            facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n \
            endloop\nendfacet\nendsolid square\n";
        let mesh = parse_stl(text.as_bytes(), Path::new("a.stl"), &Limits::default()).unwrap();
        assert_eq!(mesh.vertices().len(), 4);
        assert_eq!(mesh.triangles().len(), 2);
        assert_eq!(mesh.triangle_normal(1), Vector::Z);
    }

    #[test]
    fn ascii_errors_name_file_and_line() {
        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 x\n";
        let err = parse_stl(text.as_bytes(), Path::new("bad.stl"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("bad.stl") && err.contains("line 4"), "{err}");
        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n";
        let err = parse_stl(text.as_bytes(), Path::new("two.stl"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("two.stl") && err.contains("2 vertices"),
            "{err}"
        );
    }

    #[test]
    fn truncated_binary_is_an_error() {
        let mut bytes = binary_stl(&SQUARE);
        bytes.truncate(bytes.len() - 10);
        let err = parse_stl(&bytes, Path::new("cut.stl"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("cut.stl") && err.contains("2 triangles"),
            "{err}"
        );
        let err = parse_stl(&bytes[..40], Path::new("tiny.stl"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("tiny.stl") && err.contains("truncated"),
            "{err}"
        );
    }

    #[test]
    fn huge_triangle_count_is_refused() {
        let mut bytes = binary_stl(&SQUARE);
        bytes[80..84].copy_from_slice(&(1u32 << 31).to_le_bytes());
        let err = parse_stl(&bytes, Path::new("huge.stl"), &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("huge.stl") && err.contains("2147483648"),
            "{err}"
        );
        // Within a generous limit the size mismatch is what refuses it.
        let limits = Limits {
            max_triangles: u64::MAX,
            ..Limits::default()
        };
        let err = parse_stl(&bytes, Path::new("huge.stl"), &limits)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("huge.stl") && err.contains("truncated"),
            "{err}"
        );
    }

    #[test]
    fn non_finite_coordinates_are_refused() {
        let mut square = SQUARE;
        square[1][2][1] = f32::NAN;
        let err = parse_stl(
            &binary_stl(&square),
            Path::new("nan.stl"),
            &Limits::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("nan.stl") && err.contains("triangle 1"),
            "{err}"
        );
    }

    #[test]
    fn read_stl_reads_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sq.stl");
        std::fs::write(&path, binary_stl(&SQUARE)).unwrap();
        assert_eq!(
            read_stl(&path, &Limits::default())
                .unwrap()
                .triangles()
                .len(),
            2
        );
        let missing = dir.path().join("missing.stl");
        let err = read_stl(&missing, &Limits::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("missing.stl"), "{err}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// Parsing a binary STL keeps every non-degenerate triangle, in order, and makes one
        /// vertex per distinct corner of those triangles.
        #[test]
        fn binary_round_trip(
            raw in proptest::collection::vec(proptest::array::uniform9(0u8..4), 0..40)
        ) {
            let triangles: Vec<[[f32; 3]; 3]> = raw
                .iter()
                .map(|t| {
                    let c = |i: usize| [f32::from(t[i]), f32::from(t[i + 1]) * 0.5, -f32::from(t[i + 2])];
                    [c(0), c(3), c(6)]
                })
                .collect();
            let mesh = parse_stl(&binary_stl(&triangles), Path::new("p.stl"), &Limits::default()).unwrap();
            let kept: Vec<&[[f32; 3]; 3]> = triangles
                .iter()
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .collect();
            proptest::prop_assert_eq!(mesh.triangles().len(), kept.len());
            for (i, t) in kept.iter().enumerate() {
                let corners = mesh.triangle(i).map(|v| v.to_array());
                proptest::prop_assert_eq!(&corners, *t);
            }
            let mut distinct: Vec<[u32; 3]> = kept
                .iter()
                .copied()
                .flatten()
                .map(|c| c.map(|x| (x + 0.0).to_bits()))
                .collect();
            distinct.sort_unstable();
            distinct.dedup();
            proptest::prop_assert_eq!(mesh.vertices().len(), distinct.len());
        }
    }
}
