//! Wavefront OBJ: import with a JSON sidecar (see [`Sidecar`]) and export.
//!
//! Import reads the file with tobj (polygons triangulated as fans, points and lines ignored),
//! collects its `o`/`g` groups (a group that tobj splits at a material change is merged back,
//! keeping the material of each triangle), applies the sidecar's splits, drops and part
//! definitions, converts to the canonical frame (up axis, then `size` or `scale`), and finally
//! centres the shape at x = y = 0 and drops it onto z = 0.

use std::fmt::Write as _;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use crate::aabb::Aabb;
use crate::contact::{Contact, SymmetryGroup};
use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited, write_atomic};
use crate::io::sidecar::{Sidecar, SplitBy, UpAxis, default_sidecar_path};
use crate::math::Vector;
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;
use crate::transform::PartTransform;

/// What an OBJ import found and decided, for the user to check.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjReport {
    /// The sidecar that was applied, if any.
    pub sidecar: Option<PathBuf>,
    /// The `o`/`g` groups of the file with at least one face, in file order.
    pub groups: Vec<String>,
    /// Groups that no sidecar part named and that became unlabelled parts of their own.
    pub unlisted_groups: Vec<String>,
    /// Things worth a look (for example a split that found a single component).
    pub warnings: Vec<String>,
}

/// The result of [`read_obj`]: the shape and the import report.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjImport {
    /// The imported shape (no samples; contacts only as the sidecar gives them).
    pub shape: Shape,
    /// What the import found.
    pub report: ObjReport,
}

/// One group of the OBJ file: its own vertices, triangles and per-triangle materials.
#[derive(Clone, Debug, Default)]
struct Group {
    name: String,
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    materials: Vec<Option<usize>>,
}

impl Group {
    /// The sub-group made of the triangles `selected`, with only the vertices they use.
    fn subset(&self, name: String, selected: &[usize]) -> Group {
        let mut remap = vec![u32::MAX; self.vertices.len()];
        let mut out = Group {
            name,
            ..Group::default()
        };
        for &t in selected {
            let triangle = self.triangles[t].map(|i| {
                let slot = &mut remap[i as usize];
                if *slot == u32::MAX {
                    *slot = out.vertices.len() as u32;
                    out.vertices.push(self.vertices[i as usize]);
                }
                *slot
            });
            out.triangles.push(triangle);
            out.materials.push(self.materials[t]);
        }
        out
    }

    /// Triangle index lists of the connected components (by shared vertices).
    fn components(&self) -> Vec<Vec<usize>> {
        let mut parent: Vec<u32> = (0..self.vertices.len() as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        for t in &self.triangles {
            let a = find(&mut parent, t[0]);
            for &other in &t[1..] {
                let b = find(&mut parent, other);
                if a != b {
                    parent[b as usize] = a;
                }
            }
        }
        let mut slot_of_root = vec![usize::MAX; self.vertices.len()];
        let mut components: Vec<Vec<usize>> = Vec::new();
        for (t, triangle) in self.triangles.iter().enumerate() {
            let root = find(&mut parent, triangle[0]) as usize;
            if slot_of_root[root] == usize::MAX {
                slot_of_root[root] = components.len();
                components.push(Vec::new());
            }
            components[slot_of_root[root]].push(t);
        }
        components
    }
}

/// Converts a point of the file's frame to the canonical (Z-up) frame.
fn to_canonical(up: UpAxis, v: Vector) -> Vector {
    match up {
        UpAxis::Y => Vector::new(v.x, -v.z, v.y),
        UpAxis::Z => v,
    }
}

/// Reads an OBJ file and applies its sidecar: `sidecar` if given, else `<stem>.fame.json`
/// beside the OBJ when that exists, else none (every group becomes an unlabelled part).
pub fn read_obj(path: &Path, sidecar: Option<&Path>) -> Result<ObjImport> {
    read_obj_with_limits(path, sidecar, &Limits::default())
}

/// [`read_obj`] with explicit resource limits.
pub fn read_obj_with_limits(
    path: &Path,
    sidecar: Option<&Path>,
    limits: &Limits,
) -> Result<ObjImport> {
    let (sidecar_path, sidecar) = match sidecar {
        Some(p) => (Some(p.to_path_buf()), Sidecar::read(p)?),
        None => {
            let p = default_sidecar_path(path);
            if p.is_file() {
                (Some(p.clone()), Sidecar::read(&p)?)
            } else {
                (None, Sidecar::default())
            }
        }
    };
    let bytes = read_file_limited(path, limits)?;
    read_obj_slice(
        &bytes,
        path,
        sidecar_path.as_deref().map(|p| (&sidecar, p)),
        limits,
    )
}

/// Parses OBJ bytes as [`read_obj_with_limits`] does, with an already parsed sidecar and the
/// path it came from (or none: every group becomes an unlabelled part). Nothing is read from
/// disk; `path` and the sidecar's path only name the sources in errors and the report.
pub fn read_obj_slice(
    bytes: &[u8],
    path: &Path,
    sidecar: Option<(&Sidecar, &Path)>,
    limits: &Limits,
) -> Result<ObjImport> {
    limits.check_file_size(path, bytes.len() as u64)?;
    let default_sidecar = Sidecar::default();
    let (sidecar, sidecar_path) = match sidecar {
        Some((s, p)) => (s, Some(p.to_path_buf())),
        None => (&default_sidecar, None),
    };
    let (groups, material_names) = parse_groups(bytes, path, limits)?;
    let mut report = ObjReport {
        sidecar: sidecar_path.clone(),
        groups: groups.iter().map(|g| g.name.clone()).collect(),
        ..ObjReport::default()
    };
    let sidecar_file = sidecar_path.unwrap_or_else(|| default_sidecar_path(path));
    let shape = build_shape(
        path,
        &sidecar_file,
        sidecar,
        groups,
        &material_names,
        &mut report,
    )?;
    shape
        .validate()
        .map_err(|e| GeomError::parse(path, "shape", e.to_string()))?;
    Ok(ObjImport { shape, report })
}

/// Parses the OBJ bytes into groups (merging tobj's material splits back by name).
fn parse_groups(bytes: &[u8], path: &Path, limits: &Limits) -> Result<(Vec<Group>, Vec<String>)> {
    let text = String::from_utf8_lossy(bytes);
    // tobj only splits at `usemtl` (and reports material ids) for materials it knows, so give
    // it a synthetic library naming every material the file uses; no .mtl file is read.
    let mut material_names: Vec<&str> = Vec::new();
    for line in text.lines() {
        if let Some(name) = line.trim_start().strip_prefix("usemtl") {
            let name = name.trim();
            if !name.is_empty() && !material_names.contains(&name) {
                material_names.push(name);
            }
        }
    }
    let mut library = String::new();
    for name in &material_names {
        let _ = writeln!(library, "newmtl {name}");
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // The loader is called at each `mtllib` line, so start with one.
    let text = format!("mtllib fame-synthetic.mtl\n{text}");
    let (models, loaded_materials) =
        tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &options, |_| {
            tobj::load_mtl_buf(&mut Cursor::new(library.as_bytes()))
        })
        .map_err(|e| GeomError::parse(path, "obj", format!("{e}")))?;
    let mut groups: Vec<Group> = Vec::new();
    let (mut n_vertices, mut n_triangles) = (0u64, 0u64);
    for model in models {
        let mesh = &model.mesh;
        if mesh.indices.len() < 3 {
            continue;
        }
        n_vertices += (mesh.positions.len() / 3) as u64;
        n_triangles += (mesh.indices.len() / 3) as u64;
        Limits::check(path, "vertices", n_vertices, limits.max_vertices)?;
        Limits::check(path, "triangles", n_triangles, limits.max_triangles)?;
        let slot = match groups.iter().position(|g| g.name == model.name) {
            Some(slot) => slot,
            None => {
                Limits::check(path, "groups", groups.len() as u64 + 1, limits.max_parts)?;
                groups.push(Group {
                    name: model.name.clone(),
                    ..Group::default()
                });
                groups.len() - 1
            }
        };
        let group = &mut groups[slot];
        let offset = group.vertices.len() as u32;
        for (k, p) in mesh.positions.chunks_exact(3).enumerate() {
            let v = Vector::new(p[0], p[1], p[2]);
            if !v.is_finite() {
                return Err(GeomError::parse(
                    path,
                    format!("group {:?}", model.name),
                    format!("vertex {k} is not finite"),
                ));
            }
            group.vertices.push(v);
        }
        let n_model_vertices = (mesh.positions.len() / 3) as u32;
        for t in mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i >= n_model_vertices) {
                return Err(GeomError::parse(
                    path,
                    format!("group {:?}", model.name),
                    "face index out of range",
                ));
            }
            group
                .triangles
                .push([t[0] + offset, t[1] + offset, t[2] + offset]);
            group.materials.push(mesh.material_id);
        }
    }
    if groups.is_empty() {
        return Err(GeomError::parse(
            path,
            "faces",
            "the file has no triangle or polygon face",
        ));
    }
    // Material ids index tobj's list, which repeats the synthetic library at every `mtllib`.
    let material_names = match loaded_materials {
        Ok(list) => list.into_iter().map(|m| m.name).collect(),
        Err(_) => Vec::new(),
    };
    Ok((groups, material_names))
}

fn build_shape(
    path: &Path,
    sidecar_path: &Path,
    sidecar: &Sidecar,
    mut groups: Vec<Group>,
    material_names: &[String],
    report: &mut ObjReport,
) -> Result<Shape> {
    let side_err = |field: String, message: String| GeomError::parse(sidecar_path, field, message);
    // Splits.
    for (i, rule) in sidecar.split.iter().enumerate() {
        let slot = groups
            .iter()
            .position(|g| g.name == rule.group)
            .ok_or_else(|| {
                side_err(
                    format!("split[{i}].group"),
                    format!("no group {:?} in {}", rule.group, path.display()),
                )
            })?;
        let group = groups.remove(slot);
        let mut pieces: Vec<(String, Vec<usize>)> = match rule.by {
            SplitBy::Components => {
                let mut components = group.components();
                let min_of = |c: &Vec<usize>| {
                    c.iter()
                        .flat_map(|&t| group.triangles[t])
                        .map(|i| to_canonical(sidecar.up, group.vertices[i as usize]))
                        .fold(Vector::INFINITY, Vector::min)
                };
                let mut keyed: Vec<(Vector, Vec<usize>)> =
                    components.drain(..).map(|c| (min_of(&c), c)).collect();
                keyed.sort_by(|(a, ca), (b, cb)| {
                    a.x.total_cmp(&b.x)
                        .then(a.y.total_cmp(&b.y))
                        .then(a.z.total_cmp(&b.z))
                        .then(ca[0].cmp(&cb[0]))
                });
                keyed
                    .into_iter()
                    .enumerate()
                    .map(|(k, (_, c))| (k.to_string(), c))
                    .collect()
            }
            SplitBy::Material => {
                let mut order: Vec<Option<usize>> = Vec::new();
                let mut pieces: Vec<Vec<usize>> = Vec::new();
                for (t, material) in group.materials.iter().enumerate() {
                    let k = order.iter().position(|m| m == material).unwrap_or_else(|| {
                        order.push(*material);
                        pieces.push(Vec::new());
                        order.len() - 1
                    });
                    pieces[k].push(t);
                }
                // Material pieces are named after their material (`none` for faces before
                // any `usemtl`), so annotations stay readable and stable.
                order
                    .iter()
                    .map(|m| match m {
                        Some(id) => material_names
                            .get(*id)
                            .cloned()
                            .unwrap_or_else(|| format!("material{id}")),
                        None => "none".to_string(),
                    })
                    .zip(pieces)
                    .collect()
            }
        };
        if pieces.len() == 1 {
            report.warnings.push(format!(
                "split of group {:?} found a single piece",
                rule.group
            ));
        }
        let new_groups: Vec<Group> = pieces
            .drain(..)
            .map(|(suffix, triangles)| group.subset(format!("{}.{suffix}", group.name), &triangles))
            .collect();
        for (k, new_group) in new_groups.into_iter().enumerate() {
            if groups.iter().any(|g| g.name == new_group.name) {
                return Err(side_err(
                    format!("split[{i}]"),
                    format!(
                        "the new part name {:?} is already a group name",
                        new_group.name
                    ),
                ));
            }
            groups.insert(slot + k, new_group);
        }
    }
    // Which group goes where.
    let mut used: Vec<Option<String>> = vec![None; groups.len()];
    let find_group = |name: &str| groups.iter().position(|g| g.name == name);
    for (i, name) in sidecar.drop.iter().enumerate() {
        let slot = find_group(name).ok_or_else(|| {
            side_err(
                format!("drop[{i}]"),
                format!("no group {name:?} in {}", path.display()),
            )
        })?;
        used[slot] = Some(format!("drop[{i}]"));
    }
    let mut shape = Shape::new(sidecar.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "shape".into())
    }));
    shape.categories = sidecar.categories.clone();
    for (i, spec) in sidecar.parts.iter().enumerate() {
        if shape.part_by_name(&spec.name).is_some() {
            return Err(side_err(
                format!("parts[{i}].name"),
                format!("a part named {:?} comes earlier", spec.name),
            ));
        }
        let mut mesh = Mesh::default();
        for (k, name) in spec.groups.iter().enumerate() {
            let field = format!("parts[{i}].groups[{k}]");
            let slot = find_group(name).ok_or_else(|| {
                let hint = if sidecar.split.iter().any(|r| &r.group == name) {
                    format!(" (it is split into {name}.0, {name}.1, ...)")
                } else {
                    String::new()
                };
                side_err(
                    field.clone(),
                    format!("no group {name:?} in {}{hint}", path.display()),
                )
            })?;
            if let Some(previous) = &used[slot] {
                return Err(side_err(
                    field,
                    format!("group {name:?} is already used by {previous}"),
                ));
            }
            used[slot] = Some(field);
            let group = &groups[slot];
            let group_mesh = Mesh::try_new(group.vertices.clone(), group.triangles.clone())
                .map_err(|e| GeomError::parse(path, format!("group {name:?}"), e.to_string()))?;
            mesh.append(&group_mesh);
        }
        if mesh.is_empty() {
            return Err(side_err(
                format!("parts[{i}]"),
                format!("part {:?} has no triangle", spec.name),
            ));
        }
        let mut part = Part::new(PartId(shape.parts.len() as u32), spec.name.clone(), mesh);
        part.label = spec.label.clone();
        shape.parts.push(part);
    }
    for (slot, group) in groups.iter().enumerate() {
        if used[slot].is_some() {
            continue;
        }
        if shape.part_by_name(&group.name).is_some() {
            return Err(side_err(
                "parts".into(),
                format!(
                    "group {:?} is listed nowhere but a sidecar part already has its name",
                    group.name
                ),
            ));
        }
        let mesh = Mesh::try_new(group.vertices.clone(), group.triangles.clone()).map_err(|e| {
            GeomError::parse(path, format!("group {:?}", group.name), e.to_string())
        })?;
        report.unlisted_groups.push(group.name.clone());
        shape.parts.push(Part::new(
            PartId(shape.parts.len() as u32),
            group.name.clone(),
            mesh,
        ));
    }
    if shape.parts.is_empty() {
        return Err(side_err(
            "drop".into(),
            "every group is dropped: the shape would be empty".into(),
        ));
    }
    // Frame: up axis, scale, centre and drop.
    for part in &mut shape.parts {
        let vertices: Vec<Vector> = part
            .mesh
            .vertices()
            .iter()
            .map(|v| to_canonical(sidecar.up, *v))
            .collect();
        part.mesh = Mesh::try_new(vertices, part.mesh.triangles().to_vec())
            .map_err(|e| GeomError::parse(path, format!("part {:?}", part.name), e.to_string()))?;
    }
    let aabb: Aabb = shape.aabb();
    let extent = aabb.extent();
    let scale = match (sidecar.size, sidecar.scale) {
        (Some(size), _) => {
            if sidecar.scale.is_some() {
                report
                    .warnings
                    .push("both size and scale are given: scale is ignored".into());
            }
            let mut scale = Vector::ONE;
            for axis in 0..3 {
                if extent[axis] > 0.0 {
                    scale[axis] = size[axis] / extent[axis];
                } else {
                    report.warnings.push(format!(
                        "the shape is flat along axis {axis}: size[{axis}] is ignored"
                    ));
                }
            }
            scale
        }
        (None, Some(s)) => Vector::splat(s),
        (None, None) => Vector::ONE,
    };
    let center = aabb.center() * scale;
    let transform = PartTransform {
        scale,
        translation: Vector::new(-center.x, -center.y, -aabb.min.z * scale.z),
    };
    for part in &mut shape.parts {
        part.mesh.transform(&transform);
    }
    // Symmetry and contacts, by part name.
    let id_of = |name: &str, field: String| {
        shape
            .part_by_name(name)
            .map(|p| p.id)
            .ok_or_else(|| side_err(field, format!("no part named {name:?}")))
    };
    let mut symmetry = Vec::new();
    for (i, names) in sidecar.symmetry.iter().enumerate() {
        let ids = names
            .iter()
            .enumerate()
            .map(|(k, n)| id_of(n, format!("symmetry[{i}][{k}]")))
            .collect::<Result<Vec<_>>>()?;
        symmetry.push(SymmetryGroup::new(ids));
    }
    let mut contacts = Vec::new();
    for (i, contact) in sidecar.contacts.iter().enumerate() {
        let a = id_of(&contact.parts[0], format!("contacts[{i}].parts[0]"))?;
        let b = id_of(&contact.parts[1], format!("contacts[{i}].parts[1]"))?;
        if a == b {
            return Err(side_err(
                format!("contacts[{i}].parts"),
                "a contact joins two different parts".into(),
            ));
        }
        contacts.push(Contact::new(Vector::from(contact.position), a, b));
    }
    shape.symmetry = symmetry;
    shape.contacts = contacts;
    Ok(shape)
}

/// The OBJ text of a shape: one `o` per part (named by the part), preceded by a comment with
/// its id and label. Coordinates are written in Rust's shortest round-trip form.
pub fn obj_to_string(shape: &Shape) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# fame-rs OBJ export of shape {:?}", shape.name);
    let categories: Vec<&str> = shape.categories.iter().map(|c| c.as_str()).collect();
    let _ = writeln!(out, "# categories: {}", categories.join(" "));
    let mut offset = 1u64;
    for part in &shape.parts {
        let label = part.label.as_ref().map_or("none", |l| l.as_str());
        let _ = writeln!(out, "# part {} label {label}", part.id.0);
        let _ = writeln!(out, "o {}", part.name);
        for v in part.mesh.vertices() {
            let _ = writeln!(out, "v {} {} {}", v.x, v.y, v.z);
        }
        for t in part.mesh.triangles() {
            let [a, b, c] = t.map(|i| u64::from(i) + offset);
            let _ = writeln!(out, "f {a} {b} {c}");
        }
        offset += part.mesh.vertices().len() as u64;
    }
    out
}

/// Writes a shape as OBJ (see [`obj_to_string`]), crash-safely.
pub fn write_obj(shape: &Shape, path: &Path) -> Result<()> {
    write_atomic(path, obj_to_string(shape).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_CUBES: &str = "o Block\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
        v 5 0 0\nv 6 0 0\nv 6 1 0\nf 5 6 7\nusemtl red\nv 5 5 5\nv 6 5 5\nv 6 6 5\nf 8 9 10\n\
        o Other\nv 0 0 2\nv 1 0 2\nv 1 1 2\nf 11 12 13\n";

    fn import(obj: &str, sidecar: Option<&str>) -> Result<ObjImport> {
        let dir = tempfile::tempdir().unwrap();
        let obj_path = dir.path().join("thing.obj");
        std::fs::write(&obj_path, obj).unwrap();
        if let Some(text) = sidecar {
            std::fs::write(dir.path().join("thing.fame.json"), text).unwrap();
        }
        read_obj(&obj_path, None)
    }

    #[test]
    fn the_slice_reader_equals_the_file_reader() {
        let sidecar =
            r#"{"format": "fame-sidecar/1", "parts": [{"name": "b", "groups": ["Block"]}]}"#;
        let from_file = import(TWO_CUBES, Some(sidecar)).unwrap();
        let parsed = Sidecar::from_json_str(sidecar, Path::new("thing.fame.json")).unwrap();
        let from_bytes = read_obj_slice(
            TWO_CUBES.as_bytes(),
            Path::new("thing.obj"),
            Some((&parsed, Path::new("thing.fame.json"))),
            &Limits::default(),
        )
        .unwrap();
        assert_eq!(from_bytes.shape, from_file.shape);
        assert_eq!(from_bytes.report.groups, from_file.report.groups);
        let small = Limits {
            max_file_bytes: 10,
            ..Limits::default()
        };
        let err = read_obj_slice(TWO_CUBES.as_bytes(), Path::new("big.obj"), None, &small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("big.obj") && err.contains("exceeds"), "{err}");
    }

    #[test]
    fn groups_become_parts_and_material_splits_merge_back() {
        let import = import(TWO_CUBES, None).unwrap();
        assert_eq!(import.report.groups, ["Block", "Other"]);
        assert_eq!(import.report.unlisted_groups, ["Block", "Other"]);
        let shape = &import.shape;
        assert_eq!(shape.parts.len(), 2);
        assert_eq!(shape.parts[0].mesh.triangles().len(), 4);
        let aabb = shape.aabb();
        assert_eq!(aabb.min.z, 0.0);
        assert!((aabb.min.x + aabb.max.x).abs() < 1e-6 && (aabb.min.y + aabb.max.y).abs() < 1e-6);
    }

    #[test]
    fn split_by_components_and_material() {
        let sidecar = r#"{"format": "fame-sidecar/1", "split": [{"group": "Block", "by": "components"}],
            "parts": [{"name": "far", "groups": ["Block.2"], "label": "support"}]}"#;
        let shape = import(TWO_CUBES, Some(sidecar)).unwrap().shape;
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["far", "Block.0", "Block.1", "Other"]);
        assert_eq!(shape.parts[1].mesh.triangles().len(), 2);
        // Block.2 is the component with the largest min (x = 5, y = 5 beats y = 0).
        let far = shape.parts[0].aabb();
        assert!(far.min.z > shape.parts[2].aabb().min.z);
        let sidecar =
            r#"{"format": "fame-sidecar/1", "split": [{"group": "Block", "by": "material"}]}"#;
        let shape = import(TWO_CUBES, Some(sidecar)).unwrap().shape;
        let counts: Vec<usize> = shape
            .parts
            .iter()
            .map(|p| p.mesh.triangles().len())
            .collect();
        assert_eq!(counts, [3, 1, 1]);
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["Block.none", "Block.red", "Other"]);
    }

    #[test]
    fn sidecar_reference_errors_name_the_field() {
        let cases = [
            (
                r#"{"format": "fame-sidecar/1", "parts": [{"name": "a", "groups": ["Nope"]}]}"#,
                "parts[0].groups[0]",
            ),
            (
                r#"{"format": "fame-sidecar/1", "parts": [{"name": "a", "groups": ["Block"]}, {"name": "b", "groups": ["Block"]}]}"#,
                "parts[1].groups[0]",
            ),
            (
                r#"{"format": "fame-sidecar/1", "symmetry": [["Block", "Missing"]]}"#,
                "symmetry[0][1]",
            ),
            (
                r#"{"format": "fame-sidecar/1", "contacts": [{"parts": ["Block", "x"], "position": [0,0,0]}]}"#,
                "contacts[0].parts[1]",
            ),
            (
                r#"{"format": "fame-sidecar/1", "drop": ["Block", "Other"]}"#,
                "drop",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "Gone", "by": "material"}]}"#,
                "split[0].group",
            ),
        ];
        for (text, field) in cases {
            let err = import(TWO_CUBES, Some(text)).unwrap_err().to_string();
            assert!(
                err.contains("thing.fame.json: ") && err.contains(&format!(": {field}: ")),
                "{field}: {err}"
            );
        }
    }

    #[test]
    fn export_round_trips_names_and_triangles() {
        let shape = crate::testutil::box_chair();
        let text = obj_to_string(&shape);
        assert!(text.contains("# part 0 label sitting\no seat\n"));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chair.obj");
        write_obj(&shape, &path).unwrap();
        let back = read_obj(&path, None).unwrap().shape;
        assert_eq!(back.parts.len(), shape.parts.len());
        // The chair spans [0, 0.5] in x and y, so the import centres it.
        let shift = Vector::new(-0.25, -0.25, 0.0);
        for (a, b) in shape.parts.iter().zip(&back.parts) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.mesh.triangles().len(), b.mesh.triangles().len());
            for (ta, tb) in a.mesh.triangle_corners().zip(b.mesh.triangle_corners()) {
                for (pa, pb) in ta.iter().zip(&tb) {
                    assert!((*pa + shift - *pb).length() < 1e-6, "{pa} {pb}");
                }
            }
        }
    }
}
