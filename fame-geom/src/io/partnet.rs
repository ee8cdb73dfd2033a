//! PartNet shapes as they come from the dataset (`<anno_id>/result.json`, `objs/`,
//! `meta.json`): the part hierarchy is cut into parts at a level the user picks, and the
//! node names give semantic names and labels through the label map. No PartNet data is
//! shipped (its terms forbid redistribution); FAME reads the user's copy.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::io::label_map::{LabelMap, MapEntry};
use crate::io::sidecar::Json;
use crate::label::Category;
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;

/// Where PartNet's hierarchy is cut into parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PartnetLevel {
    /// The level where seat, back, legs and arms are parts: a node is one part when the
    /// label map knows it, every node under it that the map knows maps to the same semantic
    /// name and label (a chair back made of a surface and a frame), and no two of its
    /// children share a name; else its children are cut further (a chair base of legs and
    /// stretchers, a chair arm node holding two arms). Leaves are always parts.
    #[default]
    Semantic,
    /// The nodes at this depth (1: the root's children), and leaves above it.
    Depth(u32),
}

/// The result of [`read_partnet`].
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct PartnetImport {
    /// The shape, in the file's own (Y-up) coordinates, not centred; parts named after their
    /// nodes (`chair_back`, `leg`, `leg_1`, ...), with no labels (see [`LabelMap::apply`]).
    pub shape: Shape,
    /// The hierarchy file read (`result.json`, else `result_after_merging.json`).
    pub tree: PathBuf,
    /// The category name of `meta.json` (`model_cat`), if it has one.
    pub source_category: Option<String>,
    /// Things worth a look (a node without meshes, an unknown category).
    pub notes: Vec<String>,
}

/// Whether `dir` holds a PartNet shape (a `result.json` or `result_after_merging.json`).
pub fn is_partnet_dir(dir: &Path) -> bool {
    dir.join("result.json").is_file() || dir.join("result_after_merging.json").is_file()
}

/// One node of the hierarchy, as read.
struct Node {
    name: String,
    objs: Vec<String>,
    children: Vec<Node>,
}

fn parse_node(json: &Json, value: &Value, field: &str, depth: usize) -> Result<Node> {
    if depth > 64 {
        return Err(json.err(field, "the hierarchy is deeper than 64 levels"));
    }
    let object = json.object(value, field)?;
    let name = match (object.get("name"), object.get("text")) {
        (Some(v), _) => json.string(v, &format!("{field}.name"))?.to_owned(),
        (None, Some(v)) => json.string(v, &format!("{field}.text"))?.to_owned(),
        (None, None) => return Err(json.err(&format!("{field}.name"), "missing")),
    };
    let mut objs = Vec::new();
    for (i, item) in json.opt_array(object, field, "objs")?.iter().enumerate() {
        let obj = json.string(item, &format!("{field}.objs[{i}]"))?;
        if obj.is_empty() || obj.contains(['/', '\\']) || obj.starts_with('.') {
            return Err(json.err(
                &format!("{field}.objs[{i}]"),
                format!("{obj:?} is not a file name in objs/"),
            ));
        }
        objs.push(obj.to_owned());
    }
    let mut children = Vec::new();
    for (i, child) in json
        .opt_array(object, field, "children")?
        .iter()
        .enumerate()
    {
        children.push(parse_node(
            json,
            child,
            &format!("{field}.children[{i}]"),
            depth + 1,
        )?);
    }
    Ok(Node {
        name,
        objs,
        children,
    })
}

impl Node {
    /// Every obj of the subtree, each once, in depth-first order.
    fn all_objs(&self, out: &mut Vec<String>) {
        for obj in &self.objs {
            if !out.contains(obj) {
                out.push(obj.clone());
            }
        }
        for child in &self.children {
            child.all_objs(out);
        }
    }

    /// Whether every mapped node strictly under this one maps to `own`.
    fn uniform_below(
        &self,
        map: &LabelMap,
        category: Option<&str>,
        own: Option<&MapEntry>,
    ) -> bool {
        self.children.iter().all(|child| {
            let entry = map.lookup(&child.name, category);
            let agrees = match (entry, own) {
                (None, _) => true,
                (Some(e), Some(o)) => e == o,
                (Some(_), None) => false,
            };
            agrees && child.uniform_below(map, category, own)
        })
    }

    /// Whether two children share a name (the two arms of a chair arm node, the legs of a
    /// base): repeated elements are parts of their own.
    fn has_repeated_children(&self) -> bool {
        self.children
            .iter()
            .enumerate()
            .any(|(i, a)| self.children[..i].iter().any(|b| b.name == a.name))
    }

    /// The nodes that become parts, in depth-first order.
    fn cut<'a>(
        &'a self,
        level: PartnetLevel,
        depth: u32,
        map: &LabelMap,
        category: Option<&str>,
        out: &mut Vec<&'a Node>,
    ) {
        let whole = self.children.is_empty()
            || match level {
                PartnetLevel::Depth(d) => depth >= d,
                PartnetLevel::Semantic => {
                    depth > 0 && !self.has_repeated_children() && {
                        let own = map.lookup(&self.name, category);
                        own.is_some() && self.uniform_below(map, category, own)
                    }
                }
            };
        if whole {
            out.push(self);
        } else {
            for child in &self.children {
                child.cut(level, depth + 1, map, category, out);
            }
        }
    }
}

/// Reads the PartNet shape in `dir`: the hierarchy of `result.json` (else
/// `result_after_merging.json`), cut at `level` (the label map decides the semantic cut;
/// see [`PartnetLevel`]), each part the union of the `objs/<name>.obj` meshes under its
/// node, and the category from `meta.json`'s `model_cat` through the map's `categories`.
/// Errors name the file and the JSON path of the bad field.
pub fn read_partnet(
    dir: &Path,
    level: PartnetLevel,
    map: &LabelMap,
    limits: &Limits,
) -> Result<PartnetImport> {
    let tree = ["result.json", "result_after_merging.json"]
        .iter()
        .map(|f| dir.join(f))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            GeomError::parse(
                dir.join("result.json"),
                "(file)",
                "missing: a PartNet shape folder holds result.json or result_after_merging.json",
            )
        })?;
    let json = Json { path: &tree };
    let bytes = read_file_limited(&tree, limits)?;
    let root: Value =
        serde_json::from_slice(&bytes).map_err(|e| json.err("", format!("not valid JSON: {e}")))?;
    let roots: Vec<Node> = match &root {
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, v)| parse_node(&json, v, &format!("[{i}]"), 0))
            .collect::<Result<_>>()?,
        other => vec![parse_node(&json, other, "", 0)?],
    };
    let mut notes = Vec::new();
    let meta = dir.join("meta.json");
    let source_category = if meta.is_file() {
        let meta_json = Json { path: &meta };
        let value: Value = serde_json::from_slice(&read_file_limited(&meta, limits)?)
            .map_err(|e| meta_json.err("", format!("not valid JSON: {e}")))?;
        let object = meta_json.object(&value, "")?;
        meta_json.opt_string(object, "", "model_cat")?
    } else {
        None
    };
    let category = match &source_category {
        Some(name) => match map.category(name) {
            Some(c) => Some(c.clone()),
            None => match Category::try_new(name) {
                Ok(c) if c.is_known() => Some(c),
                _ => {
                    notes.push(format!(
                        "category {name:?} of meta.json is not in the label map's categories"
                    ));
                    None
                }
            },
        },
        None => None,
    };
    let category_name = category.as_ref().map(|c| c.as_str().to_owned());
    let mut cut = Vec::new();
    for root in &roots {
        root.cut(level, 0, map, category_name.as_deref(), &mut cut);
    }
    let anno = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "shape".into());
    let mut shape = Shape::new(format!("partnet_{anno}"));
    shape.categories.extend(category);
    let objs_dir = dir.join("objs");
    for node in cut {
        let mut objs = Vec::new();
        node.all_objs(&mut objs);
        let mut mesh = Mesh::default();
        for obj in &objs {
            mesh.append(&crate::io::obj::read_obj_mesh(
                &objs_dir.join(format!("{obj}.obj")),
                limits,
            )?);
        }
        if mesh.triangles().is_empty() {
            notes.push(format!(
                "node {:?} has no triangles and was left out",
                node.name
            ));
            continue;
        }
        let base = crate::io::label_map::normalise_name(&node.name);
        let base = if base.is_empty() {
            "part".to_owned()
        } else {
            base
        };
        let mut name = base.clone();
        let mut k = 1;
        while shape.parts.iter().any(|p| p.name == name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        let id = PartId(shape.parts.len() as u32);
        shape.parts.push(Part::new(id, name, mesh));
    }
    if shape.parts.is_empty() {
        return Err(json.err("", "no node has a mesh"));
    }
    shape
        .validate()
        .map_err(|e| GeomError::parse(&tree, "shape", e.to_string()))?;
    Ok(PartnetImport {
        shape,
        tree,
        source_category,
        notes,
    })
}

/// [`read_partnet`], then brought to the canonical frame by `options` as
/// [`super::read_any_with`] does: PartNet is Y-up by convention (`--up` changes it, and
/// without it the guess is reported). The label map's labels and semantic names are not
/// applied: see [`LabelMap::apply`].
pub fn read_partnet_with(
    dir: &Path,
    level: PartnetLevel,
    map: &LabelMap,
    options: &super::FrameOptions,
) -> Result<super::Loaded> {
    let import = read_partnet(dir, level, map, &Limits::default())?;
    let mut shape = import.shape;
    let convention = super::Axis::Y;
    let m = super::orientation(convention, None)
        .map_err(|e| GeomError::parse(&import.tree, "(frame)", e))?;
    super::rotate_shape(&mut shape, &m);
    let loaded = super::Loaded {
        shape,
        notes: import.notes,
        up: super::UpSource::Convention(convention),
        up_guess: None,
    };
    super::reframe(loaded, &import.tree, options)
}
