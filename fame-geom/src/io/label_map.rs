//! The label map (`fame-label-map/1`): how the part names of the field's datasets (PartNet
//! node names, COSEG and PSB label names, Sweet Home 3D group names) become FAME's semantic
//! names and functionality labels, and how their category names become FAME categories. One
//! user-editable table, `data/annotations/label-map.json`, instead of predicting what the
//! source already says.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use crate::error::Result;
use crate::io::atomic::{Limits, read_file_limited};
use crate::io::sidecar::Json;
use crate::label::{Category, Label, Semantic};
use crate::shape::Shape;

/// The format tag a label map must carry.
pub const LABEL_MAP_FORMAT: &str = "fame-label-map/1";

/// What a source part name maps to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapEntry {
    /// The semantic name (`seat`, `leg`, ...), if the entry gives one.
    pub semantic: Option<Semantic>,
    /// The functionality label, if the entry gives one (`null` in the file: a part with no
    /// function of its own, such as a decoration).
    pub label: Option<Label>,
}

/// A parsed label map (see `docs/formats.md`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabelMap {
    /// Part names (normalised, see [`normalise_name`]), each plain (`chair_seat`) or for one
    /// category (`table/top`).
    pub names: BTreeMap<String, MapEntry>,
    /// Source category names (normalised) and the FAME category each becomes.
    pub categories: BTreeMap<String, Category>,
}

/// A name as the map matches it: lower case, every run of characters other than letters and
/// digits made one `_`, no `_` at either end (`"Chair Back"` and `"chair-back"` are both
/// `chair_back`).
pub fn normalise_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if c.is_alphanumeric() {
            out.extend(c.to_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_owned()
}

/// `name` without a numeric suffix (`leg_3`, `leg_003` from `leg.003`, `leg3`), if it has
/// one and something is left.
fn without_number(name: &str) -> Option<&str> {
    let trimmed = name.trim_end_matches(|c: char| c.is_ascii_digit());
    let trimmed = trimmed.trim_end_matches('_');
    (trimmed.len() < name.len() && !trimmed.is_empty()).then_some(trimmed)
}

impl LabelMap {
    /// Reads and parses a label map file.
    pub fn read(path: &Path) -> Result<LabelMap> {
        let bytes = read_file_limited(path, &Limits::default())?;
        LabelMap::parse_slice(&bytes, path)
    }

    /// Parses label map bytes; `path` names the source in errors.
    pub fn parse_slice(bytes: &[u8], path: &Path) -> Result<LabelMap> {
        let json = Json { path };
        let root: Value = serde_json::from_slice(bytes)
            .map_err(|e| json.err("", format!("not valid JSON: {e}")))?;
        let object = json.object(&root, "")?;
        json.check_keys(object, "", &["format", "about", "names", "categories"])?;
        match object.get("format").and_then(Value::as_str) {
            Some(LABEL_MAP_FORMAT) => {}
            Some(other) => {
                return Err(json.err(
                    "format",
                    format!("is {other:?}, expected {LABEL_MAP_FORMAT:?}"),
                ));
            }
            None => {
                return Err(json.err("format", format!("missing; expected {LABEL_MAP_FORMAT:?}")));
            }
        }
        let mut map = LabelMap::default();
        if let Some(names) = object.get("names") {
            for (key, value) in json.object(names, "names")? {
                let field = format!("names.{key}");
                let entry = json.object(value, &field)?;
                json.check_keys(entry, &field, &["semantic", "label"])?;
                let semantic = match json.opt_string(entry, &field, "semantic")? {
                    Some(text) => Some(
                        Semantic::try_new(&text)
                            .map_err(|m| json.err(&format!("{field}.semantic"), m))?,
                    ),
                    None => None,
                };
                let label = match json.opt_string(entry, &field, "label")? {
                    Some(text) => Some(
                        Label::try_new(&text)
                            .map_err(|m| json.err(&format!("{field}.label"), m))?,
                    ),
                    None => None,
                };
                let normalised = match key.split_once('/') {
                    Some((category, name)) => {
                        format!("{}/{}", normalise_name(category), normalise_name(name))
                    }
                    None => normalise_name(key),
                };
                if normalised.is_empty() || map.names.contains_key(&normalised) {
                    return Err(json.err(
                        &field,
                        "empty, or the same name as another entry once normalised",
                    ));
                }
                map.names.insert(normalised, MapEntry { semantic, label });
            }
        }
        if let Some(categories) = object.get("categories") {
            for (key, value) in json.object(categories, "categories")? {
                let field = format!("categories.{key}");
                let text = json.string(value, &field)?;
                let category = Category::try_new(text).map_err(|m| json.err(&field, m))?;
                map.categories.insert(normalise_name(key), category);
            }
        }
        Ok(map)
    }

    /// The entry for part name `name` in a shape of `category`: the category's own entry
    /// (`category/name`) first, then the plain one, each tried as given and then without a
    /// numeric suffix (`leg_3` finds `leg`).
    pub fn lookup(&self, name: &str, category: Option<&str>) -> Option<&MapEntry> {
        let name = normalise_name(name);
        let category = category.map(normalise_name);
        let mut candidates = vec![name.as_str()];
        if let Some(bare) = without_number(&name) {
            candidates.push(bare);
        }
        for candidate in candidates {
            if let Some(category) = &category
                && let Some(entry) = self.names.get(&format!("{category}/{candidate}"))
            {
                return Some(entry);
            }
            if let Some(entry) = self.names.get(candidate) {
                return Some(entry);
            }
        }
        None
    }

    /// The FAME category of a source category name (`Chair`, `StorageFurniture`), if the
    /// map has it.
    pub fn category(&self, name: &str) -> Option<&Category> {
        self.categories.get(&normalise_name(name))
    }

    /// Gives the parts of `shape` that have no label the map's label for their name, and
    /// those without a semantic name its semantic name (under the shape's first category).
    /// Returns the parts it labelled, as `name = label` (with the semantic name when it gave
    /// one).
    pub fn apply(&self, shape: &mut Shape) -> Vec<String> {
        let category = shape.categories.first().map(|c| c.as_str().to_owned());
        let mut given = Vec::new();
        for part in &mut shape.parts {
            let Some(entry) = self.lookup(&part.name, category.as_deref()) else {
                continue;
            };
            let mut said = Vec::new();
            if part.label.is_none()
                && let Some(label) = &entry.label
            {
                part.label = Some(label.clone());
                said.push(label.to_string());
            }
            if part.semantic.is_none()
                && let Some(semantic) = &entry.semantic
            {
                part.semantic = Some(semantic.clone());
                said.push(format!("({semantic})"));
            }
            if !said.is_empty() {
                given.push(format!("{} = {}", part.name, said.join(" ")));
            }
        }
        given
    }
}

/// Reads a seg label names file (COSEG, the Princeton Segmentation Benchmark): a JSON
/// object from the integer labels of `.seg` files to part names, such as
/// `{"1": "back", "2": "seat", "3": "leg"}`. The names then go through the label map.
pub fn read_seg_names(path: &Path) -> Result<BTreeMap<i64, String>> {
    let json = Json { path };
    let bytes = read_file_limited(path, &Limits::default())?;
    let root: Value =
        serde_json::from_slice(&bytes).map_err(|e| json.err("", format!("not valid JSON: {e}")))?;
    let mut out = BTreeMap::new();
    for (key, value) in json.object(&root, "")? {
        let id: i64 = key
            .trim()
            .parse()
            .map_err(|_| json.err(key, "the key must be an integer seg label"))?;
        let name = json.string(value, key)?;
        if normalise_name(name).is_empty() {
            return Err(json.err(key, "the part name is empty"));
        }
        out.insert(id, name.to_owned());
    }
    Ok(out)
}

/// Renames the parts that [`super::read_off`] named `seg<label>` after `names` (two parts
/// of one name become `name`, `name_1`, ...). Returns how many it renamed.
pub fn rename_seg_parts(shape: &mut Shape, names: &BTreeMap<i64, String>) -> usize {
    let mut renamed = 0;
    for i in 0..shape.parts.len() {
        let Some(name) = shape.parts[i]
            .name
            .strip_prefix("seg")
            .and_then(|n| n.parse::<i64>().ok())
            .and_then(|id| names.get(&id))
        else {
            continue;
        };
        let base = normalise_name(name);
        let mut candidate = base.clone();
        let mut k = 1;
        while shape.parts.iter().any(|p| p.name == candidate) {
            candidate = format!("{base}_{k}");
            k += 1;
        }
        shape.parts[i].name = candidate;
        renamed += 1;
    }
    renamed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> LabelMap {
        LabelMap::parse_slice(
            br#"{"format": "fame-label-map/1",
                "names": {
                    "chair_seat": {"semantic": "seat", "label": "sitting"},
                    "Leg": {"semantic": "leg", "label": "support"},
                    "table/top": {"semantic": "top", "label": "placement"},
                    "top": {"semantic": "top"},
                    "decoration": {"label": null}
                },
                "categories": {"StorageFurniture": "cabinet"}}"#,
            Path::new("map.json"),
        )
        .unwrap()
    }

    #[test]
    fn names_are_normalised_and_numbers_dropped() {
        assert_eq!(normalise_name("Chair Back"), "chair_back");
        assert_eq!(normalise_name("  chair--seat. "), "chair_seat");
        let map = map();
        assert_eq!(
            map.lookup("Chair Seat", None).unwrap().label,
            Some(Label::SITTING)
        );
        assert_eq!(
            map.lookup("leg.003", None).unwrap().label,
            Some(Label::SUPPORT)
        );
        assert_eq!(
            map.lookup("leg_2", None).unwrap().semantic,
            Some(Semantic::LEG)
        );
        assert!(map.lookup("wheel", None).is_none());
        assert_eq!(map.lookup("decoration", None).unwrap().label, None);
        assert_eq!(map.category("storage furniture"), None);
        assert_eq!(map.category("StorageFurniture"), Some(&Category::CABINET));
    }

    #[test]
    fn a_category_entry_wins() {
        let map = map();
        assert_eq!(
            map.lookup("top", Some("table")).unwrap().label,
            Some(Label::PLACEMENT)
        );
        assert_eq!(map.lookup("top", Some("chair")).unwrap().label, None);
    }

    #[test]
    fn apply_keeps_given_labels() {
        let mut shape = crate::testutil::box_chair();
        shape.parts[0].name = "chair_seat".into();
        shape.parts[0].label = None;
        shape.parts[1].name = "leg_1".into();
        shape.parts[1].label = Some(Label::ROLLING);
        let given = map().apply(&mut shape);
        assert_eq!(shape.parts[0].label, Some(Label::SITTING));
        assert_eq!(
            shape.parts[1].label,
            Some(Label::ROLLING),
            "given labels stay"
        );
        assert_eq!(shape.parts[1].semantic, Some(Semantic::LEG));
        assert_eq!(given[0], "chair_seat = sitting (seat)");
    }

    #[test]
    fn errors_name_the_field() {
        for (text, field) in [
            (r#"{"format": "x"}"#, "format"),
            (
                r#"{"format": "fame-label-map/1", "names": {"a": {"label": "sittng"}}}"#,
                "names.a.label",
            ),
            (
                r#"{"format": "fame-label-map/1", "names": {"a": {"colour": 1}}}"#,
                "names.a.colour",
            ),
            (
                r#"{"format": "fame-label-map/1", "names": {"A b": {}, "a-b": {}}}"#,
                "names.a-b",
            ),
            (
                r#"{"format": "fame-label-map/1", "categories": {"Chair": 3}}"#,
                "categories.Chair",
            ),
        ] {
            let err = LabelMap::parse_slice(text.as_bytes(), Path::new("map.json"))
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("map.json") && err.contains(field),
                "{text}: {err}"
            );
        }
    }

    #[test]
    fn seg_parts_take_their_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chairs.json");
        std::fs::write(&path, r#"{"1": "Chair Back", "2": "leg", "3": "leg"}"#).unwrap();
        let names = read_seg_names(&path).unwrap();
        let mut shape = crate::testutil::box_chair();
        for (i, part) in shape.parts.iter_mut().enumerate() {
            part.name = format!("seg{}", i + 1);
        }
        let renamed = rename_seg_parts(&mut shape, &names);
        assert_eq!(renamed, 3);
        assert_eq!(shape.parts[0].name, "chair_back");
        assert_eq!(shape.parts[1].name, "leg");
        assert_eq!(shape.parts[2].name, "leg_1");
        std::fs::write(&path, r#"{"one": "back"}"#).unwrap();
        let err = read_seg_names(&path).unwrap_err().to_string();
        assert!(err.contains("chairs.json") && err.contains("one"), "{err}");
    }

    #[test]
    fn the_shipped_map_parses() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/annotations/label-map.json");
        let map = LabelMap::read(&path).unwrap();
        for (name, label) in [
            ("chair_seat", Label::SITTING),
            ("chair_back", Label::LEANING),
            ("leg", Label::SUPPORT),
            ("arm_sofa_style", Label::HOLDING),
            ("wheel", Label::ROLLING),
            ("drawer", Label::STORAGE),
        ] {
            assert_eq!(
                map.lookup(name, None).and_then(|e| e.label.clone()),
                Some(label),
                "{name}"
            );
        }
        assert_eq!(map.category("Chair"), Some(&Category::CHAIR));
        assert_eq!(map.category("StorageFurniture"), Some(&Category::CABINET));
    }
}
