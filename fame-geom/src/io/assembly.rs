//! Assemblies (`fame-assembly/1`): a shape put together from one OBJ file per part, each
//! placed by its own rigid transform, as kits of separate part meshes ship (furniture-bench).
//!
//! The annotation is JSON, parsed by hand like the sidecar so that every error names the file
//! and the JSON path of the field:
//!
//! ```json
//! {"format": "fame-assembly/1", "name": "square_table", "categories": ["table"],
//!  "rotation": [1, 0, 0, 0, -1, 0, 0, 0, -1], "up": "y", "scale": 8, "max_triangles": 20000,
//!  "parts": [{"name": "top", "file": "square_table/square_table_top.obj", "label": "placement",
//!             "semantic": "top", "transform": [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]}],
//!  "symmetry": [["leg_1", "leg_2"]]}
//! ```
//!
//! Each part file's vertices `v` are placed at `T v` (`transform`: a 4 × 4 affine matrix,
//! row by row, whose last row is `0 0 0 1`), then the whole shape is turned by `rotation`,
//! converted from the `up` axis, scaled by `scale`, decimated to `max_triangles` if given,
//! centred at x = y = 0 and dropped onto z = 0, as an OBJ import is.

use std::path::Path;

use serde_json::Value;

use crate::contact::SymmetryGroup;
use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::io::frame::UpAxis;
use crate::io::obj::read_obj_mesh;
use crate::io::sidecar::Json;
use crate::label::{Category, Label, Semantic};
use crate::math::{Vector, glam};
use crate::part::{Part, PartId};
use crate::shape::Shape;
use crate::transform::PartTransform;

/// The format tag an assembly annotation must carry.
pub const ASSEMBLY_FORMAT: &str = "fame-assembly/1";

/// One part of an assembly.
#[derive(Clone, Debug, PartialEq)]
pub struct AssemblyPart {
    /// The part's name, unique in the shape.
    pub name: String,
    /// Its OBJ file, relative to the source folder.
    pub file: String,
    /// Its functionality label, if any.
    pub label: Option<Label>,
    /// Its semantic name, if any.
    pub semantic: Option<Semantic>,
    /// Where the file's vertices go: a 4 × 4 affine matrix, row by row.
    pub transform: [f32; 16],
}

/// A parsed `fame-assembly/1` annotation.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembly {
    /// The shape's name.
    pub name: String,
    /// The shape's categories.
    pub categories: Vec<Category>,
    /// A rotation of the assembled shape before the up conversion (3 × 3, row by row).
    pub rotation: Option<[f32; 9]>,
    /// The up axis of the assembled shape.
    pub up: UpAxis,
    /// A uniform scale factor (default 1).
    pub scale: f32,
    /// Decimate to at most about this many triangles (see [`crate::decimate_shape`]).
    pub max_triangles: Option<u32>,
    /// The parts.
    pub parts: Vec<AssemblyPart>,
    /// Symmetry groups, by part name.
    pub symmetry: Vec<Vec<String>>,
}

impl Assembly {
    /// Reads and parses an assembly annotation.
    pub fn read(path: &Path) -> Result<Assembly> {
        let limits = Limits {
            max_file_bytes: 16 << 20,
            ..Limits::default()
        };
        let bytes = read_file_limited(path, &limits)?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| GeomError::parse(path, "file", format!("not UTF-8: {e}")))?;
        Assembly::from_json_str(text, path)
    }

    /// Parses annotation text; `path` only names the file in errors.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Assembly> {
        let value: Value = serde_json::from_str(text).map_err(|e| {
            GeomError::parse(
                path,
                format!("line {}, column {}", e.line(), e.column()),
                e.to_string(),
            )
        })?;
        let json = Json { path };
        let root = json.object(&value, "")?;
        json.check_keys(
            root,
            "",
            &[
                "format",
                "name",
                "categories",
                "rotation",
                "up",
                "scale",
                "max_triangles",
                "parts",
                "symmetry",
            ],
        )?;
        match root.get("format") {
            Some(Value::String(format)) if format == ASSEMBLY_FORMAT => {}
            Some(other) => {
                return Err(json.err(
                    "format",
                    format!("is {other}, expected {ASSEMBLY_FORMAT:?}"),
                ));
            }
            None => {
                return Err(json.err("format", format!("missing; expected {ASSEMBLY_FORMAT:?}")));
            }
        }
        let name = json.req_string(root, "", "name")?;
        let mut categories = Vec::new();
        for (i, item) in json.opt_array(root, "", "categories")?.iter().enumerate() {
            let field = format!("categories[{i}]");
            let text = json.string(item, &field)?;
            categories.push(Category::try_new(text).map_err(|m| json.err(&field, m))?);
        }
        let rotation = match root.get("rotation") {
            Some(value) => {
                let m = matrix::<9>(&json, value, "rotation")?;
                let r = glam::Mat3::from_cols_array(&m).transpose();
                let orthonormal = (r * r.transpose()).abs_diff_eq(glam::Mat3::IDENTITY, 1e-3);
                if !orthonormal || (r.determinant() - 1.0).abs() > 1e-3 {
                    return Err(json.err("rotation", "is not a rotation matrix"));
                }
                Some(m)
            }
            None => None,
        };
        let up = match json.opt_string(root, "", "up")? {
            None => UpAxis::Z,
            Some(text) => text.parse::<UpAxis>().map_err(|e| json.err("up", e))?,
        };
        let scale = match root.get("scale") {
            Some(value) => {
                let scale = json.f32(value, "scale")?;
                if !(scale.is_finite() && scale > 0.0) {
                    return Err(json.err("scale", "must be positive and finite"));
                }
                scale
            }
            None => 1.0,
        };
        let max_triangles = match root.get("max_triangles") {
            Some(value) => {
                let n = json.u32(value, "max_triangles")?;
                if n < 4 {
                    return Err(json.err("max_triangles", "must be at least 4"));
                }
                Some(n)
            }
            None => None,
        };
        let mut parts: Vec<AssemblyPart> = Vec::new();
        for (i, item) in json.opt_array(root, "", "parts")?.iter().enumerate() {
            let field = format!("parts[{i}]");
            let object = json.object(item, &field)?;
            json.check_keys(
                object,
                &field,
                &["name", "file", "label", "semantic", "transform"],
            )?;
            let name = json.req_string(object, &field, "name")?;
            if parts.iter().any(|p| p.name == name) {
                return Err(json.err(
                    &format!("{field}.name"),
                    format!("a part named {name:?} comes earlier"),
                ));
            }
            let file = json.req_string(object, &field, "file")?;
            let label = match json.opt_string(object, &field, "label")? {
                Some(text) => Some(
                    Label::try_new(&text).map_err(|m| json.err(&format!("{field}.label"), m))?,
                ),
                None => None,
            };
            let semantic = match json.opt_string(object, &field, "semantic")? {
                Some(text) => Some(
                    Semantic::try_new(&text)
                        .map_err(|m| json.err(&format!("{field}.semantic"), m))?,
                ),
                None => None,
            };
            let transform_field = format!("{field}.transform");
            let transform = match object.get("transform") {
                Some(value) => {
                    let t = matrix::<16>(&json, value, &transform_field)?;
                    if t[12..] != [0.0, 0.0, 0.0, 1.0] {
                        return Err(json.err(&transform_field, "the last row must be 0 0 0 1"));
                    }
                    if glam::Mat3::from_cols_array(&[
                        t[0], t[4], t[8], t[1], t[5], t[9], t[2], t[6], t[10],
                    ])
                    .determinant()
                    .abs()
                        < 1e-6
                    {
                        return Err(json.err(&transform_field, "is singular"));
                    }
                    t
                }
                None => glam::Mat4::IDENTITY.transpose().to_cols_array(),
            };
            parts.push(AssemblyPart {
                name,
                file,
                label,
                semantic,
                transform,
            });
        }
        if parts.is_empty() {
            return Err(json.err("parts", "an assembly needs at least one part"));
        }
        let mut symmetry = Vec::new();
        for (i, item) in json.opt_array(root, "", "symmetry")?.iter().enumerate() {
            let field = format!("symmetry[{i}]");
            let names = json
                .array(item, &field)?
                .iter()
                .enumerate()
                .map(|(k, n)| json.string(n, &format!("{field}[{k}]")).map(str::to_owned))
                .collect::<Result<Vec<_>>>()?;
            if names.len() < 2 {
                return Err(json.err(&field, "a symmetry group needs at least two parts"));
            }
            for (k, n) in names.iter().enumerate() {
                if !parts.iter().any(|p| &p.name == n) {
                    return Err(json.err(&format!("{field}[{k}]"), format!("no part named {n:?}")));
                }
            }
            symmetry.push(names);
        }
        Ok(Assembly {
            name,
            categories,
            rotation,
            up,
            scale,
            max_triangles,
            parts,
            symmetry,
        })
    }
}

/// `N` numbers.
fn matrix<const N: usize>(json: &Json<'_>, value: &Value, field: &str) -> Result<[f32; N]> {
    let items = json.array(value, field)?;
    if items.len() != N {
        return Err(json.err(
            field,
            format!("expected {N} numbers (row by row), found {}", items.len()),
        ));
    }
    let mut out = [0.0f32; N];
    for (k, item) in items.iter().enumerate() {
        out[k] = json.f32(item, &format!("{field}[{k}]"))?;
    }
    Ok(out)
}

/// Reads an assembly annotation and builds its shape from the part files under
/// `source_dir` (no samples, no contacts).
pub fn read_assembly(annotation: &Path, source_dir: &Path) -> Result<Shape> {
    read_assembly_with_limits(annotation, source_dir, &Limits::default())
}

/// [`read_assembly`] with explicit resource limits (applied to each part file).
pub fn read_assembly_with_limits(
    annotation: &Path,
    source_dir: &Path,
    limits: &Limits,
) -> Result<Shape> {
    let assembly = Assembly::read(annotation)?;
    let rotation = assembly
        .rotation
        .map(|m| glam::Mat3::from_cols_array(&m).transpose());
    let up = crate::io::frame::orientation(assembly.up, None)
        .map_err(|e| GeomError::parse(annotation, "up", e))?;
    let up = crate::io::frame::Turn::new(&up);
    let orient = |v: Vector| up.apply(rotation.map_or(v, |r| r * v));
    let mut shape = Shape::new(assembly.name.clone());
    shape.categories = assembly.categories.clone();
    for (i, spec) in assembly.parts.iter().enumerate() {
        let file = source_dir.join(&spec.file);
        let mesh = read_obj_mesh(&file, limits)?;
        if mesh.triangles().is_empty() {
            return Err(GeomError::parse(
                annotation,
                format!("parts[{i}].file"),
                format!("{} has no triangle", file.display()),
            ));
        }
        let place = glam::Mat4::from_cols_array(&spec.transform).transpose();
        let vertices: Vec<Vector> = mesh
            .vertices()
            .iter()
            .map(|v| orient(place.transform_point3(*v)) * assembly.scale)
            .collect();
        let mesh = crate::mesh::Mesh::try_new(vertices, mesh.triangles().to_vec())
            .map_err(|e| GeomError::parse(&file, "vertices", e.to_string()))?;
        let mut part = Part::new(PartId(i as u32), spec.name.clone(), mesh);
        part.label = spec.label.clone();
        part.semantic = spec.semantic.clone();
        shape.parts.push(part);
    }
    if let Some(max_triangles) = assembly.max_triangles {
        crate::decimate::decimate_shape(&mut shape, max_triangles as usize);
    }
    let aabb = shape.aabb();
    let center = aabb.center();
    shape.transform(&PartTransform::from_translation(Vector::new(
        -center.x,
        -center.y,
        -aabb.min.z,
    )));
    for names in &assembly.symmetry {
        let ids: Vec<PartId> = names
            .iter()
            .filter_map(|n| shape.part_by_name(n).map(|p| p.id))
            .collect();
        shape.symmetry.push(SymmetryGroup::new(ids));
    }
    shape
        .validate()
        .map_err(|e| GeomError::parse(annotation, "shape", e.to_string()))?;
    Ok(shape)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Assembly> {
        Assembly::from_json_str(text, Path::new("kit.assembly.json"))
    }

    #[test]
    fn a_two_part_kit_is_placed_turned_scaled_and_dropped() {
        let dir = tempfile::tempdir().unwrap();
        // A unit square plate in its own frame, and a leg: a thin triangle along +y.
        std::fs::write(
            dir.path().join("plate.obj"),
            "o p\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4\n",
        )
        .unwrap();
        std::fs::write(
            dir.path().join("leg.obj"),
            "v 0 0 0\nv 0.1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        // Down is +y in the kit's frame: the leg hangs at +y under the plate, so a half turn
        // about x then the Y-up conversion put it under the plate with +z up.
        let annotation = dir.path().join("kit.assembly.json");
        std::fs::write(
            &annotation,
            r#"{"format": "fame-assembly/1", "name": "kit", "categories": ["table"],
                "rotation": [1, 0, 0, 0, -1, 0, 0, 0, -1], "up": "y", "scale": 2,
                "parts": [
                  {"name": "top", "file": "plate.obj", "label": "placement", "semantic": "top"},
                  {"name": "leg", "file": "leg.obj", "label": "support", "semantic": "leg",
                   "transform": [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1]}]}"#,
        )
        .unwrap();
        let shape = read_assembly(&annotation, dir.path()).unwrap();
        assert_eq!(shape.name, "kit");
        assert_eq!(shape.categories, vec![Category::TABLE]);
        let (top, leg) = (shape.parts[0].aabb(), shape.parts[1].aabb());
        assert_eq!(shape.aabb().min.z, 0.0);
        assert!((top.min.z - 2.0).abs() < 1e-6, "{top:?}");
        assert!(
            (leg.max.z - 2.0).abs() < 1e-6 && leg.min.z.abs() < 1e-6,
            "{leg:?}"
        );
        assert!((top.extent().x - 2.0).abs() < 1e-6 && (top.extent().y - 2.0).abs() < 1e-6);
        assert_eq!(shape.parts[1].semantic, Some(Semantic::LEG));
        assert_eq!(shape.parts[0].label, Some(Label::PLACEMENT));
        // A missing part file names the file.
        std::fs::remove_file(dir.path().join("leg.obj")).unwrap();
        let err = read_assembly(&annotation, dir.path())
            .unwrap_err()
            .to_string();
        assert!(err.contains("leg.obj"), "{err}");
    }

    #[test]
    fn errors_name_file_and_field() {
        let part = r#"{"name": "a", "file": "a.obj"}"#;
        let cases = [
            (r#"{"format": "fame-assembly/2"}"#.to_string(), "format"),
            (r#"{"format": "fame-assembly/1", "name": "k", "parts": []}"#.into(), "parts"),
            (
                format!(r#"{{"format": "fame-assembly/1", "name": "k", "parts": [{part}, {part}]}}"#),
                "parts[1].name",
            ),
            (
                r#"{"format": "fame-assembly/1", "name": "k", "parts": [{"name": "a", "file": "a.obj", "transform": [1, 0, 0]}]}"#.into(),
                "parts[0].transform",
            ),
            (
                r#"{"format": "fame-assembly/1", "name": "k", "parts": [{"name": "a", "file": "a.obj", "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1]}]}"#.into(),
                "parts[0].transform",
            ),
            (
                format!(r#"{{"format": "fame-assembly/1", "name": "k", "parts": [{part}], "symmetry": [["a", "b"]]}}"#),
                "symmetry[0][1]",
            ),
            (
                format!(r#"{{"format": "fame-assembly/1", "name": "k", "scale": -1, "parts": [{part}]}}"#),
                "scale",
            ),
            (
                r#"{"format": "fame-assembly/1", "name": "k", "parts": [{"name": "a", "file": "a.obj", "semantic": "sesat"}]}"#.into(),
                "parts[0].semantic",
            ),
            (
                format!(r#"{{"format": "fame-assembly/1", "name": "k", "colour": 1, "parts": [{part}]}}"#),
                "colour",
            ),
        ];
        for (text, field) in cases {
            let err = parse(&text).unwrap_err().to_string();
            assert!(
                err.starts_with("kit.assembly.json: ") && err.contains(&format!(": {field}")),
                "{field}: {err}"
            );
        }
    }
}
