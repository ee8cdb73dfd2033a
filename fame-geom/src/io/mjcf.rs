//! MuJoCo MJCF + STL assemblies (the IKEA Furniture Assembly Environment models).
//!
//! One part per `<body>`, made of all the body's `type="mesh"` geoms placed in the assembled
//! pose; semantic part names from the connection sites; contacts where matching connection
//! sites meet; the `<equality><weld>` pairs as an adjacency list in the report.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use roxmltree::Node;

use crate::contact::Contact;
use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::io::off::canonicalize_placement;
use crate::io::stl::parse_stl;
use crate::label::Category;
use crate::math::{Real, Vector};
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;

/// Two connection sites that match by name are taken to meet (and give a contact) when they
/// are at most this fraction of the shape's bounding-box diagonal apart. On the IKEA data,
/// paired sites are almost all within 0.2 % and at most 2.6 % (`table_klubbo_0743`); the
/// pairs farther apart (5.2 % in `chair_agne_0007`, 10 % in `table_benno_0141`, 23 % to 76 %
/// in the benches and `chair_ingolf_0650`) are sites placed off the assembled pose, and are
/// reported as warnings instead.
pub const SITE_CONTACT_TOLERANCE: Real = 0.05;

/// The result of [`read_mjcf`]: the shape and a report on how it was built.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfImport {
    /// The shape, in the canonical frame (centred at x = y = 0, resting on z = 0). Its
    /// contacts are the [`MjcfReport::site_contacts`].
    pub shape: Shape,
    /// How the parts were named, which parts are welded together, and what was odd.
    pub report: MjcfReport,
}

/// How an MJCF assembly was turned into a shape.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MjcfReport {
    /// One entry per part, in part order.
    pub parts: Vec<MjcfPart>,
    /// The `<equality><weld>` pairs between parts (smaller id first, sorted, no duplicates):
    /// an adjacency graph of the parts as the model's author gave it.
    pub welds: Vec<[PartId; 2]>,
    /// The contacts found from matching connection sites (the shape's contacts).
    pub site_contacts: Vec<SiteContact>,
    /// Things that were skipped or looked wrong but did not stop the import.
    pub warnings: Vec<String>,
}

impl MjcfReport {
    /// The weld pairs with no site contact between them: adjacency the sites do not show,
    /// left for geometric contact detection to fill in.
    pub fn weld_only_pairs(&self) -> Vec<[PartId; 2]> {
        let touching: BTreeSet<[PartId; 2]> = self.site_contacts.iter().map(|c| c.parts).collect();
        self.welds
            .iter()
            .copied()
            .filter(|pair| !touching.contains(pair))
            .collect()
    }

    /// The report entry of part `id`.
    pub fn part(&self, id: PartId) -> Option<&MjcfPart> {
        self.parts.iter().find(|p| p.id == id)
    }
}

/// Where a part came from and how it got its name.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfPart {
    /// The part's id in the shape.
    pub id: PartId,
    /// Its (unique) name in the shape.
    pub name: String,
    /// The name before it was made unique (`leg` for `leg_3`).
    pub base_name: String,
    /// Where the name came from.
    pub name_source: NameSource,
    /// The MJCF body.
    pub body: String,
    /// The mesh files the part is made of.
    pub mesh_files: Vec<PathBuf>,
}

/// Where a part's name came from, best first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum NameSource {
    /// The `A` of the body's connection sites `A-B,...,conn_siteN`.
    ConnectionSite,
    /// The name of the body's first mesh asset.
    MeshAsset,
    /// The stem of the body's first mesh file.
    MeshFile,
    /// The body's name (nothing better was found).
    Body,
}

/// A contact between two parts where two connection sites `A-B,...` and `B-A,...` meet.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteContact {
    /// The two parts, smaller id first.
    pub parts: [PartId; 2],
    /// The midpoint of the two sites (canonical frame).
    pub position: Vector,
    /// How far apart the two sites are.
    pub gap: Real,
    /// The two site names, in the order of `parts`.
    pub sites: [String; 2],
}

/// Reads an MJCF assembly with the default [`Limits`]; see [`read_mjcf_with_limits`].
pub fn read_mjcf(path: &Path) -> Result<MjcfImport> {
    read_mjcf_with_limits(path, &Limits::default())
}

/// Reads an MJCF assembly whose meshes are STL files, as the IKEA furniture models are.
///
/// Each `<body>` with at least one `type="mesh"` geom becomes one part; collision primitives
/// are ignored. A vertex `v` of a mesh goes to
/// `body.pos + R(body.quat) * (geom.pos + R(geom.quat) * (mesh.scale * v))` (nested bodies
/// compose), quaternions in MuJoCo's (w, x, y, z) order and normalised as MuJoCo does.
/// Orientations given as `euler`, `axisangle`, `xyaxes` or `zaxis` on bodies or mesh geoms
/// are refused (their meaning depends on compiler settings the IKEA data does not use).
/// Mesh files are resolved against the XML's folder (or `<compiler meshdir>`).
///
/// Part names come from the connection sites `A-B,...,conn_siteN` of the body (the `A`
/// found most often; ties go to the shortest), then the mesh asset name, then the mesh file
/// stem, then the body name; generic names (`part3`, `2_part2`, digits, body names) are
/// skipped. Repeated names get `_2`, `_3` suffixes. Category comes from the model-name
/// prefix (`chair_` ...). The shape is centred at x = y = 0 and dropped to z = 0.
///
/// Contacts: sites `A-B,...` on one part and `B-A,...` on another are paired greedily,
/// nearest first, each site used once; a pair at most [`SITE_CONTACT_TOLERANCE`] times the
/// diagonal apart gives a contact at its midpoint. Errors name the XML file and the element
/// and attribute (`worldbody/body[3]/geom[0]@quat`) or the mesh file.
pub fn read_mjcf_with_limits(path: &Path, limits: &Limits) -> Result<MjcfImport> {
    let bytes = read_file_limited(path, limits)?;
    read_mjcf_slice(&bytes, path, limits, &mut |file: &Path| {
        read_file_limited(file, limits)
    })
}

/// Parses MJCF bytes as [`read_mjcf_with_limits`] does, taking the bytes of each mesh file
/// from `mesh_bytes` (called once per mesh asset a body uses, with the resolved path) instead
/// of from disk. `path` names the XML in errors and is what mesh paths are resolved against.
pub fn read_mjcf_slice(
    bytes: &[u8],
    path: &Path,
    limits: &Limits,
    mesh_bytes: &mut dyn FnMut(&Path) -> Result<Vec<u8>>,
) -> Result<MjcfImport> {
    let text = super::atomic::limited_text(bytes, path, limits, "MJCF")?;
    let document = roxmltree::Document::parse(text)
        .map_err(|e| GeomError::parse(path, "xml", e.to_string()))?;
    Importer::new(path, limits, mesh_bytes).run(&document)
}

/// The category named by a model name's prefix (`chair_agam_0005` → chair), if known.
pub fn category_from_model_name(model: &str) -> Option<Category> {
    let prefix = model.split('_').next().unwrap_or("").to_ascii_lowercase();
    Some(match prefix.as_str() {
        "chair" | "chairs" => Category::CHAIR,
        "table" | "tables" => Category::TABLE,
        "desk" | "desks" => Category::DESK,
        "bookcase" | "bookcases" | "bookshelf" => Category::BOOKCASE,
        "shelf" | "shelves" => Category::SHELF,
        "bench" | "benches" => Category::BENCH,
        "cabinet" | "cabinets" => Category::CABINET,
        "bed" | "beds" => Category::BED,
        "box" | "boxes" => Category::BOX,
        "tvunit" | "tv" | "tvbench" => Category::TV_BENCH,
        _ => return None,
    })
}

/// A mesh asset: where its file is and how it is scaled.
struct MeshAsset {
    name: String,
    file: PathBuf,
    scale: DVec3,
    field: String,
}

/// A rigid transform in f64.
#[derive(Clone, Copy)]
struct Frame {
    translation: DVec3,
    rotation: DQuat,
}

impl Frame {
    const IDENTITY: Frame = Frame {
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
    };

    fn apply(&self, point: DVec3) -> DVec3 {
        self.translation + self.rotation * point
    }

    /// `self ∘ inner`.
    fn compose(&self, inner: &Frame) -> Frame {
        Frame {
            translation: self.apply(inner.translation),
            rotation: (self.rotation * inner.rotation).normalize(),
        }
    }
}

/// A connection site of a part, in world coordinates.
struct ConnSite {
    part: PartId,
    this: String,
    other: String,
    name: String,
    position: DVec3,
}

/// A body that became a part, before naming.
struct BodyPart {
    body: String,
    mesh: Mesh,
    site_names: Vec<String>,
    first_asset: Option<usize>,
    mesh_files: Vec<PathBuf>,
}

struct Importer<'a> {
    path: &'a Path,
    limits: &'a Limits,
    mesh_bytes: &'a mut dyn FnMut(&Path) -> Result<Vec<u8>>,
    warnings: Vec<String>,
    assets: Vec<MeshAsset>,
    asset_index: HashMap<String, usize>,
    loaded: Vec<Option<Mesh>>,
    n_triangles: u64,
}

impl<'a> Importer<'a> {
    fn new(
        path: &'a Path,
        limits: &'a Limits,
        mesh_bytes: &'a mut dyn FnMut(&Path) -> Result<Vec<u8>>,
    ) -> Self {
        Importer {
            path,
            limits,
            mesh_bytes,
            warnings: Vec::new(),
            assets: Vec::new(),
            asset_index: HashMap::new(),
            loaded: Vec::new(),
            n_triangles: 0,
        }
    }

    fn error(&self, field: impl Into<String>, message: impl Into<String>) -> GeomError {
        GeomError::parse(self.path, field, message)
    }

    fn run(mut self, document: &roxmltree::Document<'_>) -> Result<MjcfImport> {
        let root = document.root_element();
        if root.tag_name().name() != "mujoco" {
            return Err(self.error(
                "root",
                format!(
                    "expected a <mujoco> root element, found <{}>",
                    root.tag_name().name()
                ),
            ));
        }
        let stem = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        let model = root.attribute("model").map(str::to_owned);
        let name = stem.clone().or_else(|| model.clone()).unwrap_or_default();

        let folder = self
            .path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut mesh_dir = folder.clone();
        for compiler in children(root, "compiler") {
            if let Some(dir) = compiler
                .attribute("meshdir")
                .or(compiler.attribute("assetdir"))
            {
                mesh_dir = folder.join(dir);
            }
        }
        for default in children(root, "default") {
            if default.children().any(|c| c.is_element()) {
                self.warnings.push(
                    "<default> classes are not applied; geoms are read as written".to_owned(),
                );
            }
        }
        for (asset_idx, asset) in children(root, "asset").enumerate() {
            for (mesh_idx, mesh) in children(asset, "mesh").enumerate() {
                self.read_asset(
                    mesh,
                    &format!("asset[{asset_idx}]/mesh[{mesh_idx}]"),
                    &mesh_dir,
                )?;
            }
        }
        self.loaded = (0..self.assets.len()).map(|_| None).collect();

        let mut body_parts = Vec::new();
        let mut sites = Vec::new();
        for (world_idx, worldbody) in children(root, "worldbody").enumerate() {
            let mut stack: Vec<(Node<'_, '_>, String, Frame)> = Vec::new();
            push_bodies(
                &mut stack,
                worldbody,
                &format!("worldbody[{world_idx}]"),
                Frame::IDENTITY,
            );
            while let Some((body, field, parent)) = stack.pop() {
                let local = self.read_frame(body, &field)?;
                let frame = parent.compose(&local);
                self.read_body(body, &field, &frame, &mut body_parts, &mut sites)?;
                push_bodies(&mut stack, body, &field, frame);
            }
        }
        if body_parts.is_empty() {
            return Err(self.error("worldbody", "no body has a mesh geom"));
        }
        Limits::check(
            self.path,
            "parts",
            body_parts.len() as u64,
            self.limits.max_parts,
        )?;

        let body_names: BTreeSet<String> = document
            .descendants()
            .filter(|n| n.has_tag_name("body"))
            .filter_map(|n| n.attribute("name").map(str::to_owned))
            .collect();
        let mut shape = Shape::new(name.clone());
        if let Some(category) = stem
            .as_deref()
            .and_then(category_from_model_name)
            .or_else(|| model.as_deref().and_then(category_from_model_name))
        {
            shape.categories.push(category);
        } else {
            self.warnings.push(format!(
                "no known category prefix in the model name {name:?}"
            ));
        }
        let mut report = MjcfReport::default();
        let mut used_names = BTreeSet::new();
        for (part_idx, body_part) in body_parts.into_iter().enumerate() {
            let id = PartId(part_idx as u32);
            let (base_name, name_source) = self.part_name(&body_part, &body_names);
            let name = unique_name(&base_name, &mut used_names);
            report.parts.push(MjcfPart {
                id,
                name: name.clone(),
                base_name,
                name_source,
                body: body_part.body,
                mesh_files: body_part.mesh_files,
            });
            shape.parts.push(Part::new(id, name, body_part.mesh));
        }

        report.welds = self.read_welds(root, &report.parts);
        let diagonal = shape.diagonal();
        report.site_contacts = self.match_sites(&sites, diagonal, &report.parts);
        for contact in &report.site_contacts {
            shape.contacts.push(Contact::new(
                contact.position,
                contact.parts[0],
                contact.parts[1],
            ));
        }

        canonicalize_placement(&mut shape);
        // The shape's contacts were pushed in the report's order; copy their moved positions.
        for (contact, shape_contact) in report.site_contacts.iter_mut().zip(&shape.contacts) {
            contact.position = shape_contact.position;
        }
        shape.validate()?;
        report.warnings = self.warnings;
        Ok(MjcfImport { shape, report })
    }

    fn read_asset(&mut self, mesh: Node<'_, '_>, field: &str, mesh_dir: &Path) -> Result<()> {
        let file = mesh
            .attribute("file")
            .ok_or_else(|| self.error(format!("{field}@file"), "a mesh asset needs a file"))?;
        let file_path = mesh_dir.join(file);
        let name = match mesh.attribute("name") {
            Some(n) => n.to_owned(),
            None => Path::new(file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        let scale = match mesh.attribute("scale") {
            Some(_) => parse_numbers::<3>(mesh, "scale", field, self.path)?
                .map(DVec3::from_array)
                .unwrap_or(DVec3::ONE),
            None => DVec3::ONE,
        };
        if scale.cmple(DVec3::ZERO).any() {
            return Err(self.error(format!("{field}@scale"), "mesh scales must be positive"));
        }
        for attribute in ["refpos", "refquat", "vertex", "face", "content_type"] {
            if mesh.attribute(attribute).is_some() {
                self.warnings
                    .push(format!("{field}@{attribute} is ignored"));
            }
        }
        if self
            .asset_index
            .insert(name.clone(), self.assets.len())
            .is_some()
        {
            return Err(self.error(
                format!("{field}@name"),
                format!("duplicate mesh name {name:?}"),
            ));
        }
        self.assets.push(MeshAsset {
            name,
            file: file_path,
            scale,
            field: field.to_owned(),
        });
        Ok(())
    }

    /// The body's pose relative to its parent.
    fn read_frame(&self, element: Node<'_, '_>, field: &str) -> Result<Frame> {
        for attribute in ["euler", "axisangle", "xyaxes", "zaxis"] {
            if element.attribute(attribute).is_some() {
                return Err(self.error(
                    format!("{field}@{attribute}"),
                    "orientation given as `{attribute}` is not supported; use `quat`"
                        .replace("{attribute}", attribute),
                ));
            }
        }
        let translation = parse_numbers::<3>(element, "pos", field, self.path)?
            .map(DVec3::from_array)
            .unwrap_or(DVec3::ZERO);
        let rotation = match parse_numbers::<4>(element, "quat", field, self.path)? {
            None => DQuat::IDENTITY,
            Some([w, x, y, z]) => {
                let q = DQuat::from_xyzw(x, y, z, w);
                if q.length() < 1e-12 {
                    return Err(self.error(format!("{field}@quat"), "the quaternion is zero"));
                }
                q.normalize()
            }
        };
        Ok(Frame {
            translation,
            rotation,
        })
    }

    fn read_body(
        &mut self,
        body: Node<'_, '_>,
        field: &str,
        frame: &Frame,
        body_parts: &mut Vec<BodyPart>,
        sites: &mut Vec<ConnSite>,
    ) -> Result<()> {
        let body_name = body
            .attribute("name")
            .map(str::to_owned)
            .unwrap_or_else(|| field.to_owned());
        let mut mesh = Mesh::default();
        let mut first_asset = None;
        let mut mesh_files = Vec::new();
        for (geom_idx, geom) in children(body, "geom").enumerate() {
            let geom_field = format!("{field}/geom[{geom_idx}]");
            let is_mesh = geom.attribute("type") == Some("mesh");
            let Some(mesh_name) = geom.attribute("mesh") else {
                if is_mesh {
                    return Err(self.error(
                        format!("{geom_field}@mesh"),
                        "a type=\"mesh\" geom needs a mesh attribute",
                    ));
                }
                continue;
            };
            if !is_mesh {
                self.warnings.push(format!(
                    "{geom_field} names mesh {mesh_name:?} but is not type=\"mesh\"; ignored"
                ));
                continue;
            }
            let asset_idx = *self.asset_index.get(mesh_name).ok_or_else(|| {
                self.error(
                    format!("{geom_field}@mesh"),
                    format!("no mesh asset named {mesh_name:?}"),
                )
            })?;
            let geom_frame = frame.compose(&self.read_frame(geom, &geom_field)?);
            let part_mesh = self.placed_mesh(asset_idx, &geom_frame)?;
            first_asset.get_or_insert(asset_idx);
            mesh_files.push(self.assets[asset_idx].file.clone());
            mesh.append(&part_mesh);
        }
        let id = PartId(body_parts.len() as u32);
        let mut site_names = Vec::new();
        for (site_idx, site) in children(body, "site").enumerate() {
            let Some(name) = site.attribute("name") else {
                continue;
            };
            if !name.contains("conn_site") {
                continue;
            }
            let head = name.split(',').next().unwrap_or("");
            let Some((this, other)) = head
                .split_once('-')
                .filter(|(a, b)| !a.is_empty() && !b.is_empty())
            else {
                self.warnings.push(format!(
                    "{field}/site[{site_idx}]: connection site {name:?} is not named `A-B,...`"
                ));
                continue;
            };
            let site_field = format!("{field}/site[{site_idx}]");
            let position = parse_numbers::<3>(site, "pos", &site_field, self.path)?
                .map(DVec3::from_array)
                .unwrap_or(DVec3::ZERO);
            site_names.push(this.to_owned());
            if first_asset.is_some() {
                sites.push(ConnSite {
                    part: id,
                    this: this.to_owned(),
                    other: other.to_owned(),
                    name: name.to_owned(),
                    position: frame.apply(position),
                });
            }
        }
        if first_asset.is_none() {
            self.warnings.push(format!(
                "body {body_name:?} ({field}) has no mesh geom; skipped"
            ));
            return Ok(());
        }
        body_parts.push(BodyPart {
            body: body_name,
            mesh,
            site_names,
            first_asset,
            mesh_files,
        });
        Ok(())
    }

    /// The asset's mesh, scaled and placed by `frame`.
    fn placed_mesh(&mut self, asset_idx: usize, frame: &Frame) -> Result<Mesh> {
        if self.loaded[asset_idx].is_none() {
            let asset = &self.assets[asset_idx];
            let is_stl = asset
                .file
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
            if !is_stl {
                return Err(self.error(
                    format!("{}@file", asset.field),
                    format!(
                        "only STL meshes are supported, not {}",
                        asset.file.display()
                    ),
                ));
            }
            let mesh = (self.mesh_bytes)(&asset.file)
                .and_then(|bytes| parse_stl(&bytes, &asset.file, self.limits))
                .map_err(|e| {
                    self.error(
                        format!("{}@file", asset.field),
                        format!("mesh {:?}: {e}", asset.name),
                    )
                })?;
            self.loaded[asset_idx] = Some(mesh);
        }
        let asset = &self.assets[asset_idx];
        let Some(source) = self.loaded[asset_idx].as_ref() else {
            return Err(self.error(format!("{}@file", asset.field), "mesh failed to load"));
        };
        self.n_triangles += source.triangles().len() as u64;
        Limits::check(
            self.path,
            "triangles",
            self.n_triangles,
            self.limits.max_triangles,
        )?;
        let scale = asset.scale;
        let vertices: Vec<Vector> = source
            .vertices()
            .iter()
            .map(|v| frame.apply(scale * v.as_dvec3()).as_vec3())
            .collect();
        let mut triangles = source.triangles().to_vec();
        // A mirroring scale would turn the mesh inside out; keep outward windings.
        if scale.x * scale.y * scale.z < 0.0 {
            triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        Mesh::try_new(vertices, triangles)
            .map_err(|e| self.error(format!("{}@file", asset.field), e.to_string()))
    }

    fn part_name(&self, part: &BodyPart, body_names: &BTreeSet<String>) -> (String, NameSource) {
        let generic = |name: &str| is_generic_name(name, body_names);
        let mut counts: HashMap<&str, usize> = HashMap::new();
        for name in part.site_names.iter().filter(|n| !generic(n)) {
            *counts.entry(name.as_str()).or_default() += 1;
        }
        let best = counts
            .into_iter()
            .min_by(|(a, na), (b, nb)| nb.cmp(na).then(a.len().cmp(&b.len())).then(a.cmp(b)));
        if let Some((name, _)) = best {
            return (name.to_owned(), NameSource::ConnectionSite);
        }
        if let Some(asset) = part.first_asset.map(|i| &self.assets[i]) {
            if !generic(&asset.name) {
                return (asset.name.clone(), NameSource::MeshAsset);
            }
            if let Some(stem) = asset.file.file_stem().map(|s| s.to_string_lossy())
                && !generic(&stem)
            {
                return (stem.into_owned(), NameSource::MeshFile);
            }
        }
        (part.body.clone(), NameSource::Body)
    }

    fn read_welds(&mut self, root: Node<'_, '_>, parts: &[MjcfPart]) -> Vec<[PartId; 2]> {
        let by_body: HashMap<&str, PartId> =
            parts.iter().map(|p| (p.body.as_str(), p.id)).collect();
        let mut welds = BTreeSet::new();
        for (equality_idx, equality) in children(root, "equality").enumerate() {
            for (weld_idx, weld) in children(equality, "weld").enumerate() {
                let field = format!("equality[{equality_idx}]/weld[{weld_idx}]");
                let ends = [weld.attribute("body1"), weld.attribute("body2")];
                let ids = ends.map(|end| end.and_then(|b| by_body.get(b).copied()));
                match ids {
                    [Some(a), Some(b)] if a != b => {
                        welds.insert(if a < b { [a, b] } else { [b, a] });
                    }
                    _ => self.warnings.push(format!(
                        "{field}: weld between {:?} and {:?} does not join two parts; ignored",
                        ends[0].unwrap_or(""),
                        ends[1].unwrap_or("")
                    )),
                }
            }
        }
        welds.into_iter().collect()
    }

    /// Pairs `A-B` sites with `B-A` sites on other parts, nearest first.
    fn match_sites(
        &mut self,
        sites: &[ConnSite],
        diagonal: Real,
        parts: &[MjcfPart],
    ) -> Vec<SiteContact> {
        let tolerance = f64::from(SITE_CONTACT_TOLERANCE * diagonal);
        let mut by_key: HashMap<(&str, &str), Vec<usize>> = HashMap::new();
        for (i, site) in sites.iter().enumerate() {
            by_key.entry((&site.this, &site.other)).or_default().push(i);
        }
        let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
        for (i, site) in sites.iter().enumerate() {
            for &j in by_key
                .get(&(site.other.as_str(), site.this.as_str()))
                .into_iter()
                .flatten()
            {
                if j > i && sites[j].part != site.part {
                    candidates.push((site.position.distance(sites[j].position), i, j));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut used = vec![false; sites.len()];
        let mut contacts: Vec<SiteContact> = Vec::new();
        let part_name = |id: PartId| parts.get(id.index()).map_or("", |p| p.name.as_str());
        for (gap, i, j) in candidates {
            if used[i] || used[j] {
                continue;
            }
            used[i] = true;
            used[j] = true;
            let (a, b) = if sites[i].part <= sites[j].part {
                (i, j)
            } else {
                (j, i)
            };
            if gap > tolerance {
                self.warnings.push(format!(
                    "sites {:?} (part {}) and {:?} (part {}) match by name but are {gap:.4} apart; \
                     no contact",
                    sites[a].name,
                    part_name(sites[a].part),
                    sites[b].name,
                    part_name(sites[b].part)
                ));
                continue;
            }
            let position = ((sites[a].position + sites[b].position) * 0.5).as_vec3();
            let parts_pair = [sites[a].part, sites[b].part];
            let duplicate = contacts
                .iter()
                .any(|c| c.parts == parts_pair && c.position.distance(position) <= 1e-6 * diagonal);
            if !duplicate {
                contacts.push(SiteContact {
                    parts: parts_pair,
                    position,
                    gap: gap as Real,
                    sites: [sites[a].name.clone(), sites[b].name.clone()],
                });
            }
        }
        for (site, _) in sites.iter().zip(&used).filter(|(_, used)| !**used) {
            self.warnings.push(format!(
                "site {:?} (part {}) has no matching `{}-{}` site",
                site.name,
                part_name(site.part),
                site.other,
                site.this
            ));
        }
        contacts
    }
}

/// Pushes the body children of `parent` so that they pop in document order.
fn push_bodies<'a, 'input>(
    stack: &mut Vec<(Node<'a, 'input>, String, Frame)>,
    parent: Node<'a, 'input>,
    field: &str,
    frame: Frame,
) {
    let bodies: Vec<_> = children(parent, "body").collect();
    for (idx, body) in bodies.into_iter().enumerate().rev() {
        stack.push((body, format!("{field}/body[{idx}]"), frame));
    }
}

/// The element children of `node` named `tag`.
fn children<'a, 'input>(
    node: Node<'a, 'input>,
    tag: &'static str,
) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children().filter(move |c| c.has_tag_name(tag))
}

/// Parses attribute `attribute` of `element` as exactly `N` finite numbers.
fn parse_numbers<const N: usize>(
    element: Node<'_, '_>,
    attribute: &str,
    field: &str,
    path: &Path,
) -> Result<Option<[f64; N]>> {
    let Some(text) = element.attribute(attribute) else {
        return Ok(None);
    };
    let error = |message: String| GeomError::parse(path, format!("{field}@{attribute}"), message);
    let mut values = [0.0f64; N];
    let mut tokens = text.split_ascii_whitespace();
    for slot in &mut values {
        let token = tokens
            .next()
            .ok_or_else(|| error(format!("expected {N} numbers, found {text:?}")))?;
        *slot = token
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| error(format!("bad number {token:?}")))?;
    }
    if tokens.next().is_some() {
        return Err(error(format!("expected {N} numbers, found {text:?}")));
    }
    Ok(Some(values))
}

/// Whether `name` says nothing about the part: empty, digits, `part3`, `2_part2`, or a body
/// name.
fn is_generic_name(name: &str, body_names: &BTreeSet<String>) -> bool {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let lower = name.to_ascii_lowercase();
    let after_index = match lower.split_once('_') {
        Some((index, rest)) if digits(index) => rest,
        _ => lower.as_str(),
    };
    name.is_empty()
        || digits(name)
        || after_index.strip_prefix("part").is_some_and(digits)
        || body_names.contains(name)
}

/// `base`, or `base_2`, `base_3` ... whichever is not taken yet (and takes it).
fn unique_name(base: &str, used: &mut BTreeSet<String>) -> String {
    let mut name = base.to_owned();
    let mut k = 2;
    while used.contains(&name) {
        name = format!("{base}_{k}");
        k += 1;
    }
    used.insert(name.clone());
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_bytes_come_from_the_callback() {
        let xml = r#"<mujoco model="chair_x"><asset><mesh file="m/a.stl" name="seat"/></asset>
            <worldbody><body name="0_part0"><geom type="mesh" mesh="seat"/></body></worldbody></mujoco>"#;
        let stl = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let mut asked = Vec::new();
        let import = read_mjcf_slice(
            xml.as_bytes(),
            Path::new("dir/chair_x.xml"),
            &Limits::default(),
            &mut |file: &Path| {
                asked.push(file.to_path_buf());
                Ok(stl.to_vec())
            },
        )
        .unwrap();
        assert_eq!(asked, [PathBuf::from("dir/m/a.stl")]);
        assert_eq!(import.shape.parts.len(), 1);
        assert_eq!(import.shape.parts[0].name, "seat");
        // A truncated mesh: the error names the XML and the mesh file.
        let err = read_mjcf_slice(
            xml.as_bytes(),
            Path::new("dir/chair_x.xml"),
            &Limits::default(),
            &mut |_: &Path| Ok(stl[..40].to_vec()),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("chair_x.xml") && err.contains("a.stl"),
            "{err}"
        );
    }

    #[test]
    fn generic_names() {
        let bodies: BTreeSet<String> = ["0_part0".to_owned()].into();
        for name in ["", "7", "part3", "12_part12", "0_part0", "Part2"] {
            assert!(is_generic_name(name, &bodies), "{name}");
        }
        for name in ["seat", "leg7", "left_leg", "part", "backpanel"] {
            assert!(!is_generic_name(name, &bodies), "{name}");
        }
    }

    #[test]
    fn unique_names_get_suffixes() {
        let mut used = BTreeSet::new();
        let names: Vec<_> = ["leg", "leg", "leg_2", "leg"]
            .iter()
            .map(|n| unique_name(n, &mut used))
            .collect();
        assert_eq!(names, ["leg", "leg_2", "leg_2_2", "leg_3"]);
    }

    #[test]
    fn categories_from_prefixes() {
        assert_eq!(
            category_from_model_name("chair_agam_0005"),
            Some(Category::CHAIR)
        );
        assert_eq!(
            category_from_model_name("tvunit_0406"),
            Some(Category::TV_BENCH)
        );
        assert_eq!(
            category_from_model_name("shelf_ivar_0678"),
            Some(Category::SHELF)
        );
        assert_eq!(category_from_model_name("toy_table"), None);
    }
}
