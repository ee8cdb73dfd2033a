//! Part-group pools of the shipped demo populations.
//!
//! For each population in `data/populations/`, enumerates every shape's part groups (the
//! paper's "Part groups": base groups, symmetric sets, breadth-first expansions, single
//! symmetric parts, the null group) and prints the pool size. The paper reports a pool of 17
//! part groups, null groups included, for its four-shape example (our `mixed4`).
//!
//! Groups are made of units (`GroupParams::default()`: contact-connected parts of one label
//! with their symmetric and repeated copies, small attachments joined to their host). The pool of the
//! earlier per-part enumeration (`GroupParams::per_part()`) is printed beside it, from the
//! same run.
//!
//! Run with `cargo run -p fame-examples --example groups`; with `-- --list`, every group's
//! kind and parts are printed under its shape.

use std::path::Path;

use anyhow::Context;
use fame_graph::{GroupKind, GroupParams};

fn main() -> anyhow::Result<()> {
    let list = std::env::args().skip(1).any(|a| a == "--list");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let mut populations: Vec<_> = std::fs::read_dir(data.join("populations"))?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    populations.sort();
    for path in populations {
        let value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path)?)?;
        let names: Vec<&str> = value["shapes"]
            .as_array()
            .context("shapes")?
            .iter()
            .filter_map(|s| s.as_str())
            .collect();
        let (mut pool, mut per_part, mut truncated) = (0, 0, 0);
        let mut lines = Vec::new();
        for name in &names {
            let file = std::fs::read_dir(data.join("library"))?
                .filter_map(|e| e.ok())
                .map(|e| e.path().join(format!("{name}.glb")))
                .find(|p| p.is_file())
                .with_context(|| format!("{name} is not in the library"))?;
            let shape = fame_geom::io::read_glb(&file)?;
            let groups = fame_graph::enumerate_groups(&shape, &GroupParams::default())?;
            let count = |kind| groups.of_kind(kind).count();
            lines.push(format!(
                "  {name:<34} {:>3} parts {:>4} groups ({} base, {} symmetric, {} single symmetric, {} expanded, {} null)",
                shape.parts.len(),
                groups.len(),
                count(GroupKind::Base),
                count(GroupKind::Symmetric),
                count(GroupKind::SingleSymmetric),
                count(GroupKind::Expanded),
                count(GroupKind::Null),
            ));
            let old = fame_graph::enumerate_groups(&shape, &GroupParams::per_part())?.len();
            lines.push(format!("  {:<34} {old:>4} groups per part", ""));
            if list {
                for group in &groups.groups {
                    let parts: Vec<&str> = group
                        .parts
                        .iter()
                        .map(|i| shape.parts[i].name.as_str())
                        .collect();
                    lines.push(format!("      {:?}: {}", group.kind, parts.join(" + ")));
                }
            }
            pool += groups.len();
            per_part += old;
            truncated += usize::from(groups.truncated);
        }
        println!(
            "{}: {} shapes, a pool of {pool} part groups ({per_part} per part){}",
            path.file_stem().and_then(|s| s.to_str()).unwrap_or("?"),
            names.len(),
            if truncated > 0 {
                format!(" ({truncated} enumerations cut by the bounds)")
            } else {
                String::new()
            }
        );
        for line in lines {
            println!("{line}");
        }
    }
    Ok(())
}
