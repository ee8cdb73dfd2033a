//! The shipped shape library (`data/library`) and demo populations (`data/populations`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use fame_geom::{Shape, StabilityParams, io};
use fame_graph::RelationGraph;

/// Shapes that are not statically stable on their own, with the reason.
const KNOWN_UNSTABLE: &[(&str, &str)] = &[(
    "shelf_liden_0922",
    "a wall shelf: its boards reach far in front of the two columns, so it stands only against a wall",
)];

/// Shapes whose relation graph is not connected, with the reason.
const KNOWN_DISCONNECTED: &[(&str, &str)] = &[];

fn library_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    let library = crate::root().join("data/library");
    for category in std::fs::read_dir(&library).expect("data/library exists") {
        let category = category.unwrap().path();
        if category.is_dir() {
            for file in std::fs::read_dir(&category).unwrap() {
                let file = file.unwrap().path();
                if file.extension().is_some_and(|e| e == "glb") {
                    files.push(file);
                }
            }
        }
    }
    files.sort();
    files
}

fn load_library() -> Vec<(PathBuf, Shape)> {
    library_files()
        .into_iter()
        .map(|f| {
            let shape = io::read_glb(&f).unwrap_or_else(|e| panic!("{e}"));
            (f, shape)
        })
        .collect()
}

#[test]
fn every_library_shape_is_upright_stable_connected_and_labelled() {
    let shapes = load_library();
    assert!(shapes.len() >= 100, "{} shapes", shapes.len());
    let mut problems = Vec::new();
    for (file, shape) in &shapes {
        let category_dir = file
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap();
        assert_eq!(
            shape.categories[0].as_str(),
            category_dir,
            "{}: category folder",
            shape.name
        );
        assert_eq!(file.file_stem().unwrap().to_str().unwrap(), shape.name);
        let aabb = shape.aabb();
        assert_eq!(aabb.min.z, 0.0, "{}: rests on z = 0", shape.name);
        assert!(
            aabb.center().truncate().length() < 1e-4 * aabb.diagonal(),
            "{}: centred",
            shape.name
        );
        let samples: usize = shape.parts.iter().map(|p| p.samples.len()).sum();
        assert_eq!(
            samples,
            fame_geom::DEFAULT_SAMPLES_PER_SHAPE,
            "{}: samples",
            shape.name
        );
        if !shape.parts.iter().any(|p| p.label.is_some()) {
            problems.push(format!("{}: no labelled part", shape.name));
        }
        let stable = fame_geom::stability(shape, &StabilityParams::default()).stable;
        let known_unstable = KNOWN_UNSTABLE.iter().any(|(n, _)| *n == shape.name);
        if stable == known_unstable {
            problems.push(format!(
                "{}: stable = {stable}, listed as a known exception = {known_unstable}",
                shape.name
            ));
        }
        let graph = RelationGraph::from_shape(shape).unwrap();
        let all = graph.set_of(&shape.part_ids().collect::<Vec<_>>()).unwrap();
        let connected = graph.is_connected(&all);
        let known_disconnected = KNOWN_DISCONNECTED.iter().any(|(n, _)| *n == shape.name);
        if connected == known_disconnected {
            problems.push(format!(
                "{}: connected = {connected}, listed as a known exception = {known_disconnected}",
                shape.name
            ));
        }
        for group in &shape.symmetry {
            let mut extents: Vec<[f32; 3]> = group
                .parts
                .iter()
                .map(|id| {
                    let mut e = shape.part(*id).unwrap().aabb().extent().to_array();
                    // Mirror images may be rotated copies: compare sorted extents.
                    e.sort_by(f32::total_cmp);
                    e
                })
                .collect();
            extents.sort_by(|a, b| a[2].total_cmp(&b[2]));
            let (first, last) = (extents[0], extents[extents.len() - 1]);
            for axis in 0..3 {
                let tolerance = 0.1 * last[2] + 0.004 * aabb.diagonal();
                if (first[axis] - last[axis]).abs() > tolerance {
                    problems.push(format!(
                        "{}: symmetry group {:?} pairs parts of different sizes {:?} and {:?}",
                        shape.name, group.parts, first, last
                    ));
                    break;
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn library_covers_the_categories_the_issue_asks_for() {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for (_, shape) in load_library() {
        *counts.entry(shape.categories[0].to_string()).or_default() += 1;
    }
    eprintln!("library categories: {counts:?}");
    assert!(counts.len() >= 12, "{counts:?}");
    for category in ["chair", "table", "desk", "bookcase", "cabinet"] {
        assert!(counts[category] >= 6, "{category}: {}", counts[category]);
    }
}

#[test]
fn manifest_readme_and_library_agree() {
    let manifest: Vec<serde_json::Value> = serde_json::from_str(
        &std::fs::read_to_string(crate::root().join("data/annotations/manifest.json")).unwrap(),
    )
    .unwrap();
    let readme = std::fs::read_to_string(crate::root().join("data/library/README.md")).unwrap();
    let files = library_files();
    assert_eq!(manifest.len(), files.len());
    for entry in &manifest {
        let name = entry["name"].as_str().unwrap();
        let category = entry["category"].as_str().unwrap();
        let path = crate::root()
            .join("data/library")
            .join(category)
            .join(format!("{name}.glb"));
        assert!(files.contains(&path), "{name}: no {}", path.display());
        assert!(
            readme.contains(&format!("| `{name}` |")),
            "{name}: not in the library README"
        );
        let licence = entry["licence"].as_str().unwrap();
        assert!(
            ["MIT", "CC0-1.0", "CC-BY-3.0"].contains(&licence),
            "{name}: licence {licence}"
        );
        if licence == "CC-BY-3.0" {
            let attribution =
                std::fs::read_to_string(crate::root().join("data/LICENSES/ATTRIBUTION.md"))
                    .unwrap();
            assert!(
                attribution.contains(name) || attribution.contains(entry["path"].as_str().unwrap()),
                "{name}: not credited"
            );
        }
    }
}

#[test]
fn populations_name_library_shapes() {
    let dir = crate::root().join("data/populations");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let value: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let shapes: Vec<String> = value["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_owned())
            .collect();
        for shape in &shapes {
            let found = library_files()
                .iter()
                .any(|f| f.file_stem().unwrap() == shape.as_str());
            assert!(found, "{}: {shape} is not in the library", path.display());
        }
        let chairs = shapes.iter().filter(|s| s.starts_with("chair_")).count();
        match path.file_stem().unwrap().to_str().unwrap() {
            "mixed4" => assert_eq!(shapes.len(), 4),
            "augment16" => assert_eq!((chairs, shapes.len() - chairs), (7, 9)),
            "large17" => assert_eq!(shapes.len(), 17),
            _ => {}
        }
        names.push(path.file_stem().unwrap().to_str().unwrap().to_owned());
    }
    names.sort();
    assert_eq!(names, ["augment16", "large17", "mixed4", "unknown"]);
}

/// Rebuilding from the sources gives the committed files byte for byte (for every shape
/// whose source is on this machine: the IKEA set and the Sweet Home 3D subset in
/// `../shared`, plus whatever `data/tools/fetch-sweethome3d.sh` extracted).
#[test]
fn library_rebuild_reproduces_the_committed_files() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let ikea = shared.join("data/ikea-furniture");
    let sweethome = shared.join("data/sweethome3d-furniture");
    let (code, stdout, stderr) = crate::fame(&[
        "library",
        "build",
        "--check",
        "--ikea",
        ikea.to_str().unwrap(),
        "--sweethome",
        sweethome.to_str().unwrap(),
    ]);
    eprintln!("{stdout}");
    assert_eq!(code, 0, "{stderr}");
    let checked = stdout.lines().filter(|l| l.starts_with("checked")).count();
    assert!(
        checked >= 56,
        "only {checked} shapes were rebuilt:\n{stdout}"
    );
}
