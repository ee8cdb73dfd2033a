//! The shipped shape library (`data/library`) and demo populations (`data/populations`).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;

use fame_geom::{Shape, StabilityParams, io};
use fame_graph::RelationGraph;
use rayon::prelude::*;

/// Shapes that are not statically stable on their own, with the reason.
const KNOWN_UNSTABLE: &[(&str, &str)] = &[
    (
        "shelf_liden_0922",
        "a wall shelf: its boards reach far in front of the two columns, so it stands only against a wall",
    ),
    (
        "shelf_ivar_0678",
        "a wall column with five boxes hung on one side: it stands only against a wall",
    ),
    (
        "drying_rack_towel_rack",
        "a wall towel rack: its rails reach out from a wall plate",
    ),
    ("hanger_wall_hanger", "a strip of hooks screwed to a wall"),
];

/// Shapes whose relation graph is not connected, with the reason.
const KNOWN_DISCONNECTED: &[(&str, &str)] = &[];

fn library_files() -> &'static [PathBuf] {
    static FILES: OnceLock<Vec<PathBuf>> = OnceLock::new();
    FILES.get_or_init(|| {
        io::find_glb_files(&crate::root().join("data/library")).expect("data/library exists")
    })
}

/// Every library shape, read once for all the tests here (in parallel: the library is large).
fn load_library() -> &'static [(PathBuf, Shape)] {
    static SHAPES: OnceLock<Vec<(PathBuf, Shape)>> = OnceLock::new();
    SHAPES.get_or_init(|| {
        library_files()
            .par_iter()
            .map(|f| {
                let shape = io::read_glb(f).unwrap_or_else(|e| panic!("{e}"));
                (f.clone(), shape)
            })
            .collect()
    })
}

#[test]
fn every_library_shape_is_upright_stable_connected_and_labelled() {
    let shapes = load_library();
    assert!(shapes.len() >= 290, "{} shapes", shapes.len());
    let problems: Vec<String> = shapes
        .par_iter()
        .flat_map(|(file, shape)| check_shape(file, shape))
        .collect();
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// What is wrong with one library shape (nothing, for a good one).
fn check_shape(file: &std::path::Path, shape: &Shape) -> Vec<String> {
    let mut problems = Vec::new();
    {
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
        // Every part has a semantic name (the point clouds for segmentation need them).
        for part in &shape.parts {
            if part.semantic.is_none() {
                problems.push(format!(
                    "{}: part {:?} has no semantic name",
                    shape.name, part.name
                ));
            }
        }
    }
    problems
}

#[test]
fn library_covers_the_categories_the_issue_asks_for() {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for (_, shape) in load_library() {
        *counts.entry(shape.categories[0].to_string()).or_default() += 1;
    }
    eprintln!("library categories: {counts:?}");
    let total: usize = counts.values().sum();
    assert!(total >= 290, "{total} shapes");
    // The issue's targets where the allowed sources reach them (data/annotations/README.md
    // lists what is short and why): chair 40, table 30, and 15 in the core categories.
    let at_least = [
        ("chair", 40),
        ("table", 30),
        ("desk", 15),
        ("bookcase", 15),
        ("cabinet", 15),
        ("bed", 15),
        ("sofa", 15),
        ("box", 6),
        ("vase", 6),
        ("stool", 6),
        ("bench", 6),
    ];
    for (category, n) in at_least {
        let have = counts.get(category).copied().unwrap_or(0);
        assert!(have >= n, "{category}: {have} shapes, want at least {n}");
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
    let attribution =
        std::fs::read_to_string(crate::root().join("data/LICENSES/ATTRIBUTION.md")).unwrap();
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
        let count = |prefix: &str| shapes.iter().filter(|s| s.starts_with(prefix)).count();
        let (chairs, tables) = (count("chair_"), count("table_"));
        match path.file_stem().unwrap().to_str().unwrap() {
            // The paper's four: a chair, a shelf, a cart and a table.
            "mixed4" => {
                let kinds: Vec<&str> = shapes
                    .iter()
                    .map(|s| s.split('_').next().unwrap())
                    .collect();
                assert_eq!(kinds, ["chair", "shelf", "handcart", "table"]);
            }
            "augment16" => assert_eq!((chairs, shapes.len() - chairs), (7, 9)),
            "augment_tables15" => assert_eq!((tables, shapes.len() - tables), (10, 5)),
            "large17" => assert_eq!(shapes.len(), 17),
            _ => {}
        }
        names.push(path.file_stem().unwrap().to_str().unwrap().to_owned());
    }
    names.sort();
    assert_eq!(
        names,
        [
            "augment16",
            "augment_tables15",
            "large17",
            "mixed4",
            "unknown"
        ]
    );
}

/// Rebuilding from the sources gives the committed files byte for byte, for every shape of
/// the manifest, whenever the sources are on this machine: the IKEA set in `../shared`, the
/// Sweet Home 3D libraries that `data/tools/fetch-sweethome3d.sh` extracts and the
/// furniture-bench wheel that `data/tools/fetch-furniture-bench.sh` extracts. Without them
/// the test is skipped with a message, unless `FAME_REQUIRE_SHARED=1` (as in CI), which makes
/// a missing source a failure.
#[test]
fn library_rebuild_reproduces_every_committed_file() {
    let required = crate::require_shared();
    let Some(shared) = crate::shared_dir() else {
        assert!(!required, "FAME_REQUIRE_SHARED=1 but ../shared is missing");
        return;
    };
    let sources = crate::root().join("target/sources");
    let fetched = [
        "sweethome3d/BlendSwap-CC-0",
        "sweethome3d/BlendSwap-CC-BY",
        "sweethome3d/Scopia",
        "furniture-bench/furniture_bench",
    ];
    let missing: Vec<&str> = fetched
        .iter()
        .copied()
        .filter(|p| !sources.join(p).is_dir())
        .collect();
    if !missing.is_empty() && !required {
        eprintln!(
            "skipping: {} missing under {} (run data/tools/fetch-sweethome3d.sh and data/tools/fetch-furniture-bench.sh)",
            missing.join(", "),
            sources.display()
        );
        return;
    }
    let manifest: Vec<serde_json::Value> = serde_json::from_str(
        &std::fs::read_to_string(crate::root().join("data/annotations/manifest.json")).unwrap(),
    )
    .unwrap();
    let ikea = shared.join("data/ikea-furniture");
    let started = std::time::Instant::now();
    let (code, stdout, stderr) = crate::fame(&[
        "library",
        "build",
        "--check",
        "--require-all",
        "--ikea",
        ikea.to_str().unwrap(),
        "--sweethome",
        sources.join("sweethome3d").to_str().unwrap(),
        "--furniture-bench",
        sources.join("furniture-bench").to_str().unwrap(),
    ]);
    eprintln!("{stdout}\nrebuilt in {:.1?}", started.elapsed());
    assert_eq!(code, 0, "{stderr}");
    let checked = stdout.lines().filter(|l| l.starts_with("checked")).count();
    assert_eq!(
        checked,
        manifest.len(),
        "not every manifest entry was rebuilt:\n{stdout}"
    );
}
