//! The shipped shape library (`data/library/**/*.glb`), when present.

use std::path::Path;

use fame_graph::{GroupParams, RelationGraph};

#[test]
fn every_labelled_library_part_is_in_a_group() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let files = fame_geom::io::find_glb_files(&root).unwrap_or_default();
    if files.is_empty() {
        eprintln!("skipping: no shipped library yet ({})", root.display());
        return;
    }
    let params = GroupParams::default();
    for path in &files {
        let shape = fame_geom::io::read_glb(path).unwrap_or_else(|e| panic!("{e}"));
        let graph =
            RelationGraph::from_shape(&shape).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let groups = graph.enumerate_groups(&params);
        for (part_idx, part) in shape.parts.iter().enumerate() {
            if part.label.is_some() {
                assert!(
                    groups.groups.iter().any(|g| g.parts.contains(part_idx)),
                    "{}: part {} is in no group",
                    path.display(),
                    part.name
                );
            }
        }
        assert!(groups.groups.iter().all(|g| g.labels.len() <= 2));
        println!(
            "{}: {} parts, {} groups ({} base){}",
            shape.name,
            shape.parts.len(),
            groups.len(),
            groups.base_count,
            if groups.truncated { ", truncated" } else { "" }
        );
    }
}

/// Group counts per library shape are stable: they match the committed snapshot
/// `tests/snapshots/library-groups.txt` (regenerate with `FAME_UPDATE_SNAPSHOTS=1`).
#[test]
fn library_group_counts_match_the_snapshot() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let files = fame_geom::io::find_glb_files(&root).unwrap_or_default();
    if files.is_empty() {
        eprintln!("skipping: no shipped library yet ({})", root.display());
        return;
    }
    let params = GroupParams::default();
    let mut text = String::from("# shape parts groups base truncated\n");
    for file in &files {
        let shape = fame_geom::io::read_glb(file).unwrap();
        let groups = RelationGraph::from_shape(&shape)
            .unwrap()
            .enumerate_groups(&params);
        text.push_str(&format!(
            "{} {} {} {} {}\n",
            shape.name,
            shape.parts.len(),
            groups.len(),
            groups.base_count,
            groups.truncated
        ));
    }
    let snapshot = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/library-groups.txt");
    if std::env::var_os("FAME_UPDATE_SNAPSHOTS").is_some() {
        std::fs::create_dir_all(snapshot.parent().unwrap()).unwrap();
        std::fs::write(&snapshot, &text).unwrap();
    }
    let expected = std::fs::read_to_string(&snapshot).unwrap_or_default();
    assert!(
        expected == text,
        "group counts changed; diff {} against:\n{text}",
        snapshot.display()
    );
}
