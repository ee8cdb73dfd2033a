//! The JSON sidecar of an OBJ import (`<stem>.fame.json`, format `fame-sidecar/1`), and the
//! small JSON-reading helpers that the GLB reader shares.
//!
//! The schema is parsed by hand from a `serde_json::Value` rather than with serde derives, so
//! that it works without the `serde` feature and every error names the JSON path of the bad
//! field (`parts[1].label`). Unknown fields are refused, as `deny_unknown_fields` would.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited};
use crate::io::frame::Axis;
use crate::label::{Category, Label, Semantic};
use crate::math::glam;

/// The format tag a sidecar must carry.
pub const SIDECAR_FORMAT: &str = "fame-sidecar/1";

/// How a group is split into several parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitBy {
    /// By connected component (triangles sharing a vertex). Without [`SplitRule::into`], one
    /// piece per component, ordered by the bounding-box minimum (x, then y, then z) in the
    /// canonical frame; with it, each component goes to the first matching target.
    Components,
    /// One part per material, in order of first use in the group.
    Material,
    /// Triangle by triangle: each triangle goes to the first [`SplitRule::into`] target whose
    /// box holds its centroid (a cut through a mesh that is one piece).
    Faces,
}

/// A box in normalised coordinates: the bounding box of the whole OBJ file (every group with
/// a triangle, in the canonical orientation, before scaling) maps to `[0, 1]` on each axis.
pub type NormalisedBox = [[f32; 3]; 2];

/// One piece a split rule makes, and which components or triangles go to it.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitTarget {
    /// The piece is named `<group>.<name>`; several targets may share a name (one piece).
    pub name: String,
    /// The box that must hold the component's bounding-box centre (or the triangle's
    /// centroid); `None` matches everything.
    pub center: Option<NormalisedBox>,
    /// The range of the component's bounding-box extent, per axis, in the same normalised
    /// units (components only); `None` matches everything.
    pub extent: Option<NormalisedBox>,
}

impl SplitTarget {
    /// Whether a component (or triangle) with this normalised centre and extent matches.
    pub fn matches(&self, center: [f32; 3], extent: [f32; 3]) -> bool {
        let inside = |range: &Option<NormalisedBox>, p: [f32; 3]| {
            range.is_none_or(|[lo, hi]| (0..3).all(|k| lo[k] <= p[k] && p[k] <= hi[k]))
        };
        inside(&self.center, center) && inside(&self.extent, extent)
    }
}

/// A rule splitting one OBJ group into parts: `<group>.<k>` by connected component,
/// `<group>.<material>` by material, or `<group>.<name>` by the targets of `into`.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitRule {
    /// The group to split (a piece of an earlier split is a group too).
    pub group: String,
    /// How to split it.
    pub by: SplitBy,
    /// Where the components (or triangles) go, first match wins; required by
    /// [`SplitBy::Faces`], refused by [`SplitBy::Material`]. Every component must match a
    /// target and every target must receive something.
    pub into: Vec<SplitTarget>,
}

/// A part made of one or more groups.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SidecarPart {
    /// The part's name.
    pub name: String,
    /// The groups merged into it (after splits, so `Circle.003.1` is a valid group).
    pub groups: Vec<String>,
    /// Its functionality label, if any.
    pub label: Option<Label>,
    /// Its semantic name, if any.
    pub semantic: Option<Semantic>,
}

/// A contact given in the sidecar, in the final canonical frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SidecarContact {
    /// The two parts, by name.
    pub parts: [String; 2],
    /// Where they touch, in the final frame (after up conversion, scaling, centring and
    /// dropping to z = 0).
    pub position: [f32; 3],
}

/// A parsed `fame-sidecar/1` file (see `docs/formats.md`).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Sidecar {
    /// The shape's name (default: the OBJ file stem).
    pub name: Option<String>,
    /// The shape's categories.
    pub categories: Vec<Category>,
    /// A rotation applied to the file's coordinates before the up conversion: a 3 × 3
    /// matrix, row by row (Sweet Home 3D's `modelRotation`), `v' = M v`.
    pub rotation: Option<[f32; 9]>,
    /// The up axis of the OBJ file; `None`: the importer's default (+Z, or `fame import
    /// --up`).
    pub up: Option<Axis>,
    /// The axis the OBJ file's front faces; `None`: [`Axis::default_front`] of the up axis.
    pub front: Option<Axis>,
    /// The extent of the bounding box in the canonical frame, per axis, after scaling.
    pub size: Option<[f32; 3]>,
    /// A uniform scale factor, used when `size` is absent.
    pub scale: Option<f32>,
    /// Groups to split.
    pub split: Vec<SplitRule>,
    /// Parts made of groups.
    pub parts: Vec<SidecarPart>,
    /// Groups to leave out.
    pub drop: Vec<String>,
    /// Symmetry groups, by part name.
    pub symmetry: Vec<Vec<String>>,
    /// Contacts, by part name.
    pub contacts: Vec<SidecarContact>,
    /// Decimate the imported shape to at most this many triangles (see
    /// [`crate::decimate_shape`]); `None` keeps every triangle.
    pub max_triangles: Option<u32>,
}

impl Sidecar {
    /// Reads and parses a sidecar file.
    pub fn read(path: &Path) -> Result<Sidecar> {
        let limits = Limits {
            max_file_bytes: 16 << 20,
            ..Limits::default()
        };
        let bytes = read_file_limited(path, &limits)?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| GeomError::parse(path, "file", format!("not UTF-8: {e}")))?;
        Sidecar::from_json_str(text, path)
    }

    /// Parses sidecar JSON text; `path` is only used in error messages.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Sidecar> {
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
                "front",
                "size",
                "scale",
                "split",
                "parts",
                "drop",
                "symmetry",
                "contacts",
                "max_triangles",
            ],
        )?;
        match root.get("format") {
            Some(Value::String(format)) if format == SIDECAR_FORMAT => {}
            Some(other) => {
                return Err(json.err("format", format!("is {other}, expected {SIDECAR_FORMAT:?}")));
            }
            None => return Err(json.err("format", format!("missing; expected {SIDECAR_FORMAT:?}"))),
        }
        let mut sidecar = Sidecar {
            name: json.opt_string(root, "", "name")?,
            ..Sidecar::default()
        };
        for (i, item) in json.opt_array(root, "", "categories")?.iter().enumerate() {
            let field = format!("categories[{i}]");
            let text = json.string(item, &field)?;
            sidecar
                .categories
                .push(Category::try_new(text).map_err(|m| json.err(&field, m))?);
        }
        if let Some(rotation) = root.get("rotation") {
            let items = json.array(rotation, "rotation")?;
            if items.len() != 9 {
                return Err(json.err(
                    "rotation",
                    format!(
                        "expected 9 numbers (3 x 3, row by row), found {}",
                        items.len()
                    ),
                ));
            }
            let mut matrix = [0.0f32; 9];
            for (k, item) in items.iter().enumerate() {
                matrix[k] = json.f32(item, &format!("rotation[{k}]"))?;
            }
            let m = glam::Mat3::from_cols_array(&matrix).transpose();
            let orthonormal = (m * m.transpose()).abs_diff_eq(glam::Mat3::IDENTITY, 1e-3);
            if !orthonormal || (m.determinant() - 1.0).abs() > 1e-3 {
                return Err(json.err("rotation", "is not a rotation matrix"));
            }
            sidecar.rotation = Some(matrix);
        }
        if let Some(value) = root.get("max_triangles") {
            let n = json.u32(value, "max_triangles")?;
            if n < 4 {
                return Err(json.err("max_triangles", "must be at least 4"));
            }
            sidecar.max_triangles = Some(n);
        }
        for key in ["up", "front"] {
            let axis = match json.opt_string(root, "", key)? {
                None => None,
                Some(text) => Some(text.parse::<Axis>().map_err(|e| json.err(key, e))?),
            };
            if key == "up" {
                sidecar.up = axis;
            } else {
                sidecar.front = axis;
            }
        }
        if sidecar.front.is_some() {
            crate::io::frame::orientation(sidecar.up.unwrap_or_default(), sidecar.front)
                .map_err(|e| json.err("front", e))?;
        }
        if let Some(size) = root.get("size") {
            let size = json.vec3(size, "size")?;
            if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(json.err("size", "every extent must be positive and finite"));
            }
            sidecar.size = Some(size);
        }
        if let Some(scale) = root.get("scale") {
            let scale = json.f32(scale, "scale")?;
            if !(scale.is_finite() && scale > 0.0) {
                return Err(json.err("scale", "must be positive and finite"));
            }
            sidecar.scale = Some(scale);
        }
        for (i, item) in json.opt_array(root, "", "split")?.iter().enumerate() {
            let field = format!("split[{i}]");
            let object = json.object(item, &field)?;
            json.check_keys(object, &field, &["group", "by", "into"])?;
            let group = json.req_string(object, &field, "group")?;
            let by = match json.req_string(object, &field, "by")?.as_str() {
                "components" => SplitBy::Components,
                "material" => SplitBy::Material,
                "faces" => SplitBy::Faces,
                other => {
                    return Err(json.err(
                        &format!("{field}.by"),
                        format!("is {other:?}, expected \"components\", \"material\" or \"faces\""),
                    ));
                }
            };
            let mut into = Vec::new();
            for (k, target) in json.opt_array(object, &field, "into")?.iter().enumerate() {
                let target_field = format!("{field}.into[{k}]");
                let target_object = json.object(target, &target_field)?;
                json.check_keys(target_object, &target_field, &["name", "center", "extent"])?;
                let name = json.req_string(target_object, &target_field, "name")?;
                if name.is_empty() || name.contains('.') {
                    return Err(json.err(
                        &format!("{target_field}.name"),
                        "must be non-empty and without '.'",
                    ));
                }
                let normalised_box = |key: &str| -> Result<Option<NormalisedBox>> {
                    let Some(value) = target_object.get(key) else {
                        return Ok(None);
                    };
                    let box_field = format!("{target_field}.{key}");
                    let corners = json.array(value, &box_field)?;
                    if corners.len() != 2 {
                        return Err(json.err(&box_field, "expected [[x0, y0, z0], [x1, y1, z1]]"));
                    }
                    let lo = json.vec3(&corners[0], &format!("{box_field}[0]"))?;
                    let hi = json.vec3(&corners[1], &format!("{box_field}[1]"))?;
                    if (0..3).any(|a| lo[a] > hi[a]) {
                        return Err(json.err(&box_field, "a lower corner exceeds the upper one"));
                    }
                    Ok(Some([lo, hi]))
                };
                let center = normalised_box("center")?;
                let extent = normalised_box("extent")?;
                if by == SplitBy::Faces && extent.is_some() {
                    return Err(json.err(
                        &format!("{target_field}.extent"),
                        "a split by faces tests triangle centroids only",
                    ));
                }
                into.push(SplitTarget {
                    name,
                    center,
                    extent,
                });
            }
            match by {
                SplitBy::Material if !into.is_empty() => {
                    return Err(json.err(
                        &format!("{field}.into"),
                        "a split by material names its pieces after the materials",
                    ));
                }
                SplitBy::Faces if into.is_empty() => {
                    return Err(json.err(
                        &format!("{field}.into"),
                        "a split by faces needs at least one target",
                    ));
                }
                _ => {}
            }
            sidecar.split.push(SplitRule { group, by, into });
        }
        for (i, item) in json.opt_array(root, "", "parts")?.iter().enumerate() {
            let field = format!("parts[{i}]");
            let object = json.object(item, &field)?;
            json.check_keys(object, &field, &["name", "groups", "label", "semantic"])?;
            let name = json.req_string(object, &field, "name")?;
            let groups = json.string_list(object.get("groups"), &format!("{field}.groups"))?;
            if groups.is_empty() {
                return Err(json.err(&format!("{field}.groups"), "must list at least one group"));
            }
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
            sidecar.parts.push(SidecarPart {
                name,
                groups,
                label,
                semantic,
            });
        }
        sidecar.drop = json.string_list_opt(root.get("drop"), "drop")?;
        for (i, item) in json.opt_array(root, "", "symmetry")?.iter().enumerate() {
            let field = format!("symmetry[{i}]");
            let names = json.string_list(Some(item), &field)?;
            if names.len() < 2 {
                return Err(json.err(&field, "a symmetry group needs at least two parts"));
            }
            sidecar.symmetry.push(names);
        }
        for (i, item) in json.opt_array(root, "", "contacts")?.iter().enumerate() {
            let field = format!("contacts[{i}]");
            let object = json.object(item, &field)?;
            json.check_keys(object, &field, &["parts", "position"])?;
            let names = json.string_list(object.get("parts"), &format!("{field}.parts"))?;
            let [a, b]: [String; 2] = names
                .try_into()
                .map_err(|_| json.err(&format!("{field}.parts"), "must name exactly two parts"))?;
            let position = match object.get("position") {
                Some(value) => json.vec3(value, &format!("{field}.position"))?,
                None => return Err(json.err(&format!("{field}.position"), "missing")),
            };
            sidecar.contacts.push(SidecarContact {
                parts: [a, b],
                position,
            });
        }
        Ok(sidecar)
    }
}

/// The sidecar path looked for beside an OBJ file: `<stem>.fame.json`.
pub fn default_sidecar_path(obj_path: &Path) -> PathBuf {
    let stem = obj_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    obj_path.with_file_name(format!("{stem}.fame.json"))
}

/// JSON-reading helpers whose errors name the file and the JSON path of the field.
pub(crate) struct Json<'a> {
    pub(crate) path: &'a Path,
}

/// `parent.key`, or `key` at the root.
pub(crate) fn join_field(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_owned()
    } else {
        format!("{parent}.{key}")
    }
}

fn type_name(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl Json<'_> {
    pub(crate) fn err(&self, field: &str, message: impl Into<String>) -> GeomError {
        let field = if field.is_empty() { "(root)" } else { field };
        GeomError::parse(self.path, field, message)
    }

    fn expected(&self, field: &str, what: &str, value: &Value) -> GeomError {
        self.err(
            field,
            format!("expected {what}, found {}", type_name(value)),
        )
    }

    pub(crate) fn object<'v>(
        &self,
        value: &'v Value,
        field: &str,
    ) -> Result<&'v Map<String, Value>> {
        value
            .as_object()
            .ok_or_else(|| self.expected(field, "an object", value))
    }

    pub(crate) fn array<'v>(&self, value: &'v Value, field: &str) -> Result<&'v [Value]> {
        value
            .as_array()
            .map(Vec::as_slice)
            .ok_or_else(|| self.expected(field, "an array", value))
    }

    pub(crate) fn string<'v>(&self, value: &'v Value, field: &str) -> Result<&'v str> {
        value
            .as_str()
            .ok_or_else(|| self.expected(field, "a string", value))
    }

    /// Refuses keys not in `allowed`.
    pub(crate) fn check_keys(
        &self,
        object: &Map<String, Value>,
        field: &str,
        allowed: &[&str],
    ) -> Result<()> {
        if let Some(key) = object.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(self.err(
                &join_field(field, key),
                format!("unknown field; expected one of {}", allowed.join(", ")),
            ));
        }
        Ok(())
    }

    /// An optional string member (`null` counts as absent).
    pub(crate) fn opt_string(
        &self,
        object: &Map<String, Value>,
        field: &str,
        key: &str,
    ) -> Result<Option<String>> {
        match object.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(value) => Ok(Some(
                self.string(value, &join_field(field, key))?.to_owned(),
            )),
        }
    }

    pub(crate) fn req_string(
        &self,
        object: &Map<String, Value>,
        field: &str,
        key: &str,
    ) -> Result<String> {
        self.opt_string(object, field, key)?
            .ok_or_else(|| self.err(&join_field(field, key), "missing"))
    }

    /// An optional array member (absent or `null` is empty).
    pub(crate) fn opt_array<'v>(
        &self,
        object: &'v Map<String, Value>,
        field: &str,
        key: &str,
    ) -> Result<&'v [Value]> {
        match object.get(key) {
            None | Some(Value::Null) => Ok(&[]),
            Some(value) => self.array(value, &join_field(field, key)),
        }
    }

    fn string_list(&self, value: Option<&Value>, field: &str) -> Result<Vec<String>> {
        let value = value.ok_or_else(|| self.err(field, "missing"))?;
        self.array(value, field)?
            .iter()
            .enumerate()
            .map(|(i, item)| {
                self.string(item, &format!("{field}[{i}]"))
                    .map(str::to_owned)
            })
            .collect()
    }

    fn string_list_opt(&self, value: Option<&Value>, field: &str) -> Result<Vec<String>> {
        match value {
            None | Some(Value::Null) => Ok(Vec::new()),
            some => self.string_list(some, field),
        }
    }

    pub(crate) fn f64(&self, value: &Value, field: &str) -> Result<f64> {
        value
            .as_f64()
            .ok_or_else(|| self.expected(field, "a number", value))
    }

    /// A number as f32, refusing values out of the f32 range.
    pub(crate) fn f32(&self, value: &Value, field: &str) -> Result<f32> {
        let number = self.f64(value, field)?;
        let single = number as f32;
        if !single.is_finite() {
            return Err(self.err(field, format!("{number} is out of the f32 range")));
        }
        Ok(single)
    }

    pub(crate) fn u32(&self, value: &Value, field: &str) -> Result<u32> {
        value
            .as_u64()
            .and_then(|n| u32::try_from(n).ok())
            .ok_or_else(|| {
                self.err(
                    field,
                    format!("expected an integer in 0..2^32, found {value}"),
                )
            })
    }

    pub(crate) fn vec3(&self, value: &Value, field: &str) -> Result<[f32; 3]> {
        let items = self.array(value, field)?;
        if items.len() != 3 {
            return Err(self.err(field, format!("expected 3 numbers, found {}", items.len())));
        }
        let mut out = [0.0; 3];
        for (i, item) in items.iter().enumerate() {
            out[i] = self.f32(item, &format!("{field}[{i}]"))?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Sidecar> {
        Sidecar::from_json_str(text, Path::new("car.fame.json"))
    }

    #[test]
    fn full_example_parses() {
        let sidecar = parse(
            r#"{"format": "fame-sidecar/1", "name": "wheelbarrow", "categories": ["handcart"],
                "up": "y", "size": [1.66, 0.6, 0.57], "scale": 0.01,
                "split": [{"group": "Circle.003", "by": "components"}],
                "parts": [{"name": "wheel", "groups": ["Wheel", "WheelHub"], "label": "rolling"},
                          {"name": "barrow", "groups": ["Barrow"]}],
                "drop": ["BottomScrew"], "symmetry": [["a", "b"]],
                "contacts": [{"parts": ["wheel", "barrow"], "position": [0.1, 0.0, 0.3]}]}"#,
        )
        .unwrap();
        assert_eq!(sidecar.up, Some(Axis::Y));
        assert_eq!(sidecar.categories, vec![Category::HANDCART]);
        assert_eq!(sidecar.split[0].by, SplitBy::Components);
        assert_eq!(sidecar.parts[0].label, Some(Label::ROLLING));
        assert_eq!(sidecar.parts[1].label, None);
        assert_eq!(sidecar.contacts[0].position, [0.1, 0.0, 0.3]);
        assert_eq!(sidecar.size, Some([1.66, 0.6, 0.57]));
    }

    #[test]
    fn errors_name_file_and_field() {
        let cases = [
            (r#"{"format": "fame-sidecar/1", "colour": 1}"#, "colour"),
            (r#"{"format": "fame-sidecar/2"}"#, "format"),
            (r#"{"categories": []}"#, "format"),
            (
                r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["g"], "label": "rollin"}]}"#,
                "parts[0].label",
            ),
            (
                r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["g"], "lable": "x"}]}"#,
                "parts[0].lable",
            ),
            (r#"{"format": "fame-sidecar/1", "size": [1, 2]}"#, "size"),
            (r#"{"format": "fame-sidecar/1", "up": "w"}"#, "up"),
            (
                r#"{"format": "fame-sidecar/1", "contacts": [{"parts": ["a"], "position": [0,0,0]}]}"#,
                "contacts[0].parts",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "colour"}]}"#,
                "split[0].by",
            ),
            (r#"{"format": "fame-sidecar/1", "drop": [3]}"#, "drop[0]"),
            (
                r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["g"], "semantic": "sesat"}]}"#,
                "parts[0].semantic",
            ),
            (
                r#"{"format": "fame-sidecar/1", "rotation": [1, 0, 0]}"#,
                "rotation",
            ),
            (
                r#"{"format": "fame-sidecar/1", "max_triangles": 2}"#,
                "max_triangles",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "faces"}]}"#,
                "split[0].into",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "material", "into": [{"name": "a"}]}]}"#,
                "split[0].into",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "components", "into": [{"name": "a", "center": [[1, 0, 0], [0, 1, 1]]}]}]}"#,
                "split[0].into[0].center",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "faces", "into": [{"name": "a", "extent": [[0, 0, 0], [1, 1, 1]]}]}]}"#,
                "split[0].into[0].extent",
            ),
            (
                r#"{"format": "fame-sidecar/1", "split": [{"group": "g", "by": "components", "into": [{"name": "a.b"}]}]}"#,
                "split[0].into[0].name",
            ),
            ("{not json", "line 1"),
        ];
        for (text, field) in cases {
            let err = parse(text).unwrap_err().to_string();
            assert!(err.starts_with("car.fame.json: "), "{err}");
            assert!(err.contains(&format!(": {field}")), "{field}: {err}");
        }
        let err = parse(r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["g"], "label": "rollin"}]}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("did you mean \"rolling\""), "{err}");
    }

    #[test]
    fn default_path_is_beside_the_obj() {
        assert_eq!(
            default_sidecar_path(Path::new("a/b/chair.obj")),
            Path::new("a/b/chair.fame.json")
        );
    }
}
