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
use crate::io::sidecar::{Sidecar, SplitBy, SplitRule, default_sidecar_path};
use crate::math::{Vector, glam};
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

/// [`read_obj_with_limits`] with the sidecar beside the OBJ (if any), whose missing `up` and
/// `front` are taken from `up` and `front`. Returns whether the sidecar gave the up axis
/// (or a rotation) and whether it gave a size or scale.
pub(crate) fn read_obj_with_frame(
    path: &Path,
    up: Option<crate::io::Axis>,
    front: Option<crate::io::Axis>,
    limits: &Limits,
) -> Result<(ObjImport, bool, bool)> {
    let sidecar_path = default_sidecar_path(path);
    let found = sidecar_path.is_file();
    let mut sidecar = if found {
        Sidecar::read(&sidecar_path)?
    } else {
        Sidecar::default()
    };
    let frame_given = sidecar.up.is_some() || sidecar.rotation.is_some();
    let size_given = sidecar.size.is_some() || sidecar.scale.is_some();
    if !frame_given {
        sidecar.up = up;
        if sidecar.front.is_none() {
            sidecar.front = front;
        }
        crate::io::frame::orientation(sidecar.up.unwrap_or_default(), sidecar.front)
            .map_err(|e| GeomError::parse(path, "--front", e))?;
    }
    let bytes = read_file_limited(path, limits)?;
    let mut import = read_obj_slice(
        &bytes,
        path,
        Some((&sidecar, sidecar_path.as_path())),
        limits,
    )?;
    if !found {
        import.report.sidecar = None;
    }
    Ok((import, frame_given, size_given))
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

/// Every triangle of an OBJ file as one mesh, in the file's own coordinates (groups merged in
/// file order; no sidecar, no frame change): how assemblies read their part files.
pub(crate) fn read_obj_mesh(path: &Path, limits: &Limits) -> Result<Mesh> {
    let bytes = read_file_limited(path, limits)?;
    let (groups, _) = parse_groups(&bytes, path, limits)?;
    let mut mesh = Mesh::default();
    for group in groups {
        let part = Mesh::try_new(group.vertices, group.triangles).map_err(|e| {
            GeomError::parse(path, format!("group {:?}", group.name), e.to_string())
        })?;
        mesh.append(&part);
    }
    Ok(mesh)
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
    // The canonical orientation (rotation, then up axis), before any scaling; split targets
    // are boxes in the file's bounding box in that orientation, normalised to [0, 1].
    let rotation = sidecar
        .rotation
        .map(|m| glam::Mat3::from_cols_array(&m).transpose());
    let up = crate::io::frame::orientation(sidecar.up.unwrap_or_default(), sidecar.front)
        .map_err(|e| side_err("front".into(), e))?;
    let up = crate::io::frame::Turn::new(&up);
    let orient = |v: Vector| up.apply(rotation.map_or(v, |r| r * v));
    let file_box = groups
        .iter()
        .flat_map(|g| g.vertices.iter())
        .fold(Aabb::EMPTY, |b, v| b.with_point(orient(*v)));
    let frame = NormalisedFrame::new(&file_box);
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
            SplitBy::Components | SplitBy::Faces if !rule.into.is_empty() => {
                split_into(&group, rule, &orient, &frame)
                    .map_err(|(field, message)| side_err(format!("split[{i}]{field}"), message))?
            }
            SplitBy::Faces => {
                return Err(side_err(
                    format!("split[{i}].into"),
                    "a split by faces needs at least one target".into(),
                ));
            }
            SplitBy::Components => {
                let mut components = group.components();
                let min_of = |c: &Vec<usize>| {
                    c.iter()
                        .flat_map(|&t| group.triangles[t])
                        .map(|i| orient(group.vertices[i as usize]))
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
        part.semantic = spec.semantic.clone();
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
        let vertices: Vec<Vector> = part.mesh.vertices().iter().map(|v| orient(*v)).collect();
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
    if let Some(max_triangles) = sidecar.max_triangles {
        // Scale, decimate, then centre and drop what is left.
        let scaling = PartTransform {
            scale,
            translation: Vector::ZERO,
        };
        for part in &mut shape.parts {
            part.mesh.transform(&scaling);
        }
        let decimated = crate::decimate::decimate_shape(&mut shape, max_triangles as usize);
        report.warnings.push(format!(
            "decimated from {} to {} triangles (max_triangles {max_triangles})",
            decimated.triangles_before, decimated.triangles_after
        ));
        let aabb = shape.aabb();
        let center = aabb.center();
        let centring =
            PartTransform::from_translation(Vector::new(-center.x, -center.y, -aabb.min.z));
        for part in &mut shape.parts {
            part.mesh.transform(&centring);
        }
    } else {
        let center = aabb.center() * scale;
        let transform = PartTransform {
            scale,
            translation: Vector::new(-center.x, -center.y, -aabb.min.z * scale.z),
        };
        for part in &mut shape.parts {
            part.mesh.transform(&transform);
        }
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

/// Maps points of the canonical orientation to the file's normalised box, `[0, 1]` per axis.
struct NormalisedFrame {
    min: Vector,
    extent: Vector,
}

impl NormalisedFrame {
    fn new(file_box: &Aabb) -> Self {
        Self {
            min: file_box.min,
            extent: file_box.extent(),
        }
    }

    /// The normalised position of a point (0.5 along an axis of zero extent).
    fn position(&self, p: Vector) -> [f32; 3] {
        std::array::from_fn(|a| {
            if self.extent[a] > 0.0 {
                (p[a] - self.min[a]) / self.extent[a]
            } else {
                0.5
            }
        })
    }

    /// A normalised extent (0 along an axis of zero extent).
    fn extent(&self, e: Vector) -> [f32; 3] {
        std::array::from_fn(|a| {
            if self.extent[a] > 0.0 {
                e[a] / self.extent[a]
            } else {
                0.0
            }
        })
    }
}

/// Named pieces of a group: `(name, triangle indices)`.
type Pieces = Vec<(String, Vec<usize>)>;

/// The pieces of a split with targets (`into`): `(name, triangles)` in the order the names
/// first appear among the targets. Errors are `(field suffix, message)`.
fn split_into(
    group: &Group,
    rule: &SplitRule,
    orient: &impl Fn(Vector) -> Vector,
    frame: &NormalisedFrame,
) -> std::result::Result<Pieces, (String, String)> {
    let mut names: Vec<&str> = Vec::new();
    let slot_of_target: Vec<usize> = rule
        .into
        .iter()
        .map(|t| {
            names.iter().position(|n| *n == t.name).unwrap_or_else(|| {
                names.push(&t.name);
                names.len() - 1
            })
        })
        .collect();
    let mut pieces: Vec<Vec<usize>> = vec![Vec::new(); names.len()];
    let corners = |t: usize| group.triangles[t].map(|i| orient(group.vertices[i as usize]));
    let target_of = |center: [f32; 3], extent: [f32; 3]| {
        rule.into.iter().position(|t| t.matches(center, extent))
    };
    let no_match = |what: &str, center: [f32; 3]| {
        (
            ".into".to_string(),
            format!(
                "{what} of group {:?} centred at normalised ({:.4}, {:.4}, {:.4}) matches no target (add a catch-all target without boxes)",
                rule.group, center[0], center[1], center[2]
            ),
        )
    };
    if rule.by == SplitBy::Faces {
        for t in 0..group.triangles.len() {
            let [a, b, c] = corners(t);
            let center = frame.position((a + b + c) / 3.0);
            let k = target_of(center, [0.0; 3]).ok_or_else(|| no_match("a triangle", center))?;
            pieces[slot_of_target[k]].push(t);
        }
    } else {
        for component in group.components() {
            let aabb = component
                .iter()
                .flat_map(|&t| corners(t))
                .fold(Aabb::EMPTY, Aabb::with_point);
            let center = frame.position(aabb.center());
            let k = target_of(center, frame.extent(aabb.extent()))
                .ok_or_else(|| no_match("a component", center))?;
            pieces[slot_of_target[k]].extend(component);
        }
        for piece in &mut pieces {
            piece.sort_unstable();
        }
    }
    if let Some(empty) = pieces.iter().position(Vec::is_empty) {
        let k = slot_of_target.iter().position(|s| *s == empty).unwrap_or(0);
        return Err((
            format!(".into[{k}]"),
            format!(
                "no {} of group {:?} goes to {:?}",
                if rule.by == SplitBy::Faces {
                    "triangle"
                } else {
                    "component"
                },
                rule.group,
                names[empty]
            ),
        ));
    }
    Ok(names.into_iter().map(str::to_owned).zip(pieces).collect())
}

/// The OBJ text of a shape: one `o` per part (named by the part), preceded by a comment with
/// its id, label and (when it has one) semantic name. Coordinates are written in Rust's shortest round-trip form.
pub fn obj_to_string(shape: &Shape) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# fame-rs OBJ export of shape {:?}", shape.name);
    let categories: Vec<&str> = shape.categories.iter().map(|c| c.as_str()).collect();
    let _ = writeln!(out, "# categories: {}", categories.join(" "));
    let mut offset = 1u64;
    for part in &shape.parts {
        let label = part.label.as_ref().map_or("none", |l| l.as_str());
        match &part.semantic {
            Some(semantic) => {
                let _ = writeln!(
                    out,
                    "# part {} label {label} semantic {semantic}",
                    part.id.0
                );
            }
            None => {
                let _ = writeln!(out, "# part {} label {label}", part.id.0);
            }
        }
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
    fn split_into_targets_by_component_and_by_face() {
        // Block's components: a unit quad at z = 0 (x 0..1), a triangle at z = 0 (x 5..6) and
        // a triangle at z = 5; Other is a triangle at z = 2. The file box is x 0..6, y 0..6
        // and z 0..5.
        let sidecar = r#"{"format": "fame-sidecar/1",
            "split": [{"group": "Block", "by": "components", "into": [
                {"name": "high", "center": [[0, 0, 0.5], [1, 1, 1]]},
                {"name": "wide", "center": [[0, 0, 0], [0.2, 1, 1]], "extent": [[0.1, 0, 0], [1, 1, 1]]},
                {"name": "rest"}]}],
            "parts": [{"name": "top", "groups": ["Block.high"], "label": "placement", "semantic": "top"},
                      {"name": "quad", "groups": ["Block.wide"], "semantic": "panel"},
                      {"name": "small", "groups": ["Block.rest", "Other"]}]}"#;
        let shape = import(TWO_CUBES, Some(sidecar)).unwrap().shape;
        let counts: Vec<(&str, usize)> = shape
            .parts
            .iter()
            .map(|p| (p.name.as_str(), p.mesh.triangles().len()))
            .collect();
        assert_eq!(counts, [("top", 1), ("quad", 2), ("small", 2)]);
        assert_eq!(shape.parts[0].semantic, Some(crate::Semantic::TOP));
        assert_eq!(shape.parts[1].semantic, Some(crate::Semantic::PANEL));
        assert_eq!(shape.parts[2].semantic, None);
        // By face: the two triangles of the unit quad go apart by their centroids' x
        // (1/3 and 2/3 of a unit, over a file 6 wide).
        let sidecar = r#"{"format": "fame-sidecar/1",
            "split": [{"group": "Block", "by": "faces", "into": [
                {"name": "left", "center": [[0, 0, 0], [0.08, 1, 1]]}, {"name": "right"}]}]}"#;
        let shape = import(TWO_CUBES, Some(sidecar)).unwrap().shape;
        let counts: Vec<(&str, usize)> = shape
            .parts
            .iter()
            .map(|p| (p.name.as_str(), p.mesh.triangles().len()))
            .collect();
        assert_eq!(
            counts,
            [("Block.left", 1), ("Block.right", 3), ("Other", 1)]
        );
        // Errors: a component with no target, a target with nothing.
        let cases = [
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "Block", "by": "components", "into": [
                    {"name": "high", "center": [[0, 0, 0.5], [1, 1, 1]]}]}]}"#,
                "split[0].into",
                "matches no target",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "Block", "by": "components", "into": [
                    {"name": "all"}, {"name": "none", "center": [[0, 0, 0], [0.1, 0.1, 0.1]]}]}]}"#,
                "split[0].into[1]",
                "goes to \"none\"",
            ),
        ];
        for (text, field, message) in cases {
            let err = import(TWO_CUBES, Some(text)).unwrap_err().to_string();
            assert!(
                err.contains(&format!("thing.fame.json: {field}: ")) && err.contains(message),
                "{field}: {err}"
            );
        }
    }

    #[test]
    fn rotation_comes_before_the_up_axis_and_decimation_keeps_the_frame() {
        // A quarter turn about +z maps x to y: the 1 x 1 x 0 quad of Block spans y after it.
        let sidecar = r#"{"format": "fame-sidecar/1", "rotation": [0, -1, 0, 1, 0, 0, 0, 0, 1],
            "parts": [{"name": "b", "groups": ["Block"]}], "drop": ["Other"]}"#;
        let shape = import(TWO_CUBES, Some(sidecar)).unwrap().shape;
        let extent = shape.aabb().extent();
        assert!(
            (extent.x - 6.0).abs() < 1e-6 && (extent.y - 6.0).abs() < 1e-6,
            "{extent}"
        );
        let bad = r#"{"format": "fame-sidecar/1", "rotation": [2, 0, 0, 0, 1, 0, 0, 0, 1]}"#;
        let err = import(TWO_CUBES, Some(bad)).unwrap_err().to_string();
        assert!(err.contains(": rotation: "), "{err}");
        // Decimation: a dense grid of 2 x 200 x 200 triangles becomes at most 2,000, centred
        // and dropped like any import.
        let mut obj = String::from("o Grid\n");
        let n = 201;
        for i in 0..n {
            for j in 0..n {
                let z = ((i as f32) * 0.05).sin() * 3.0;
                obj.push_str(&format!("v {i} {j} {z}\n"));
            }
        }
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                let (a, b, c, d) = (
                    i * n + j + 1,
                    (i + 1) * n + j + 1,
                    (i + 1) * n + j + 2,
                    i * n + j + 2,
                );
                obj.push_str(&format!("f {a} {b} {c}\nf {a} {c} {d}\n"));
            }
        }
        let sidecar = r#"{"format": "fame-sidecar/1", "size": [2, 2, 1], "max_triangles": 2000,
            "parts": [{"name": "grid", "groups": ["Grid"], "semantic": "top"}]}"#;
        let import = import(&obj, Some(sidecar)).unwrap();
        let shape = &import.shape;
        let n_triangles = shape.triangle_count();
        assert!((500..=2000).contains(&n_triangles), "{n_triangles}");
        let aabb = shape.aabb();
        assert_eq!(aabb.min.z, 0.0);
        assert!(aabb.center().truncate().length() < 1e-5);
        assert!((aabb.extent().x - 2.0).abs() < 0.05, "{aabb:?}");
        assert!(
            import
                .report
                .warnings
                .iter()
                .any(|w| w.contains("decimated from 80000")),
            "{:?}",
            import.report.warnings
        );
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
        let mut named = shape.clone();
        named.parts[0].semantic = Some(crate::Semantic::SEAT);
        assert!(obj_to_string(&named).contains("# part 0 label sitting semantic seat\no seat\n"));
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
