//! Integration tests of fame-graph.

mod fixtures;
mod library;
mod properties;

use fame_geom::Shape;
use fame_graph::{Enumeration, PartGroup};

/// A group rendered as `Kind: name+name` (part names in index order), for readable asserts.
pub(crate) fn render(shape: &Shape, group: &PartGroup) -> String {
    let names: Vec<&str> = group
        .parts
        .iter()
        .map(|i| shape.parts[i].name.as_str())
        .collect();
    format!("{:?}: {}", group.kind, names.join("+"))
}

/// Every group of an enumeration, rendered.
pub(crate) fn render_all(shape: &Shape, groups: &Enumeration) -> Vec<String> {
    groups.groups.iter().map(|g| render(shape, g)).collect()
}
