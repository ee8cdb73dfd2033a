//! The bad-input corpus (`tests/data/bad-inputs/`, made by its `make.py`): every file gives a
//! clear error naming the file and the problem, or is accepted where a tolerant reading is
//! the better answer. Never a panic, never exit code 2.

use std::path::PathBuf;

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad-inputs")
}

/// (file, the file the message must name, words the message must contain).
const REFUSED: &[(&str, &str, &[&str])] = &[
    (
        "bad-face-index.obj",
        "bad-face-index.obj",
        &["index out of bounds"],
    ),
    (
        "bad-up-axis.obj",
        "bad-up-axis.fame.json",
        &["up", "\"sideways\""],
    ),
    ("binary-garbage.obj", "binary-garbage.obj", &["no triangle"]),
    (
        "contact-missing-part.obj",
        "contact-missing-part.fame.json",
        &["contacts[0].parts[1]", "ghost"],
    ),
    (
        "duplicate-part-names.obj",
        "duplicate-part-names.fame.json",
        &["parts[1].name", "\"x\""],
    ),
    ("inf-vertex.obj", "inf-vertex.obj", &["not finite"]),
    (
        "missing-group.obj",
        "missing-group.fame.json",
        &["parts[0].groups[0]", "Leg.001"],
    ),
    ("nan-vertex.obj", "nan-vertex.obj", &["not finite"]),
    (
        "near-miss-label.obj",
        "near-miss-label.fame.json",
        &["parts[0].label", "did you mean \"sitting\""],
    ),
    (
        "negative-size.obj",
        "negative-size.fame.json",
        &["size", "positive"],
    ),
    ("no-faces.obj", "no-faces.obj", &["no triangle"]),
    (
        "sidecar-not-json.obj",
        "sidecar-not-json.fame.json",
        &["line 1"],
    ),
    (
        "unknown-sidecar-field.obj",
        "unknown-sidecar-field.fame.json",
        &["colour", "unknown field"],
    ),
    (
        "glb-2gb-buffer.glb",
        "glb-2gb-buffer.glb",
        &["byteLength", "exceeds the limit"],
    ),
    ("glb-bad-json.glb", "glb-bad-json.glb", &["glTF"]),
    (
        "glb-contact-missing-part.glb",
        "glb-contact-missing-part.glb",
        &["contact 0", "#99"],
    ),
    ("glb-empty.glb", "glb-empty.glb", &["glTF"]),
    (
        "glb-nan-vertex.glb",
        "glb-nan-vertex.glb",
        &["accessors[0]", "not finite"],
    ),
    (
        "glb-near-miss-label.glb",
        "glb-near-miss-label.glb",
        &["nodes[1].extras.fame.label", "did you mean \"rolling\""],
    ),
    ("glb-not-a-glb.glb", "glb-not-a-glb.glb", &["glTF"]),
    ("glb-truncated.glb", "glb-truncated.glb", &["truncated"]),
    (
        "mjcf-bad-quat.xml",
        "mjcf-bad-quat.xml",
        &["body[0]@quat", "\"one\""],
    ),
    (
        "mjcf-missing-mesh.xml",
        "mjcf-missing-mesh.xml",
        &["nowhere.stl"],
    ),
    ("mjcf-not-xml.xml", "mjcf-not-xml.xml", &["xml"]),
    (
        "stl-ten-million-triangles.xml",
        "huge-claim.stl",
        &["10000000", "exceeds the limit"],
    ),
    ("stl-truncated.xml", "truncated.stl", &["truncated"]),
    ("off-bad-header.off", "off-bad-header.off", &["OFF header"]),
    (
        "off-huge-claim.off",
        "off-huge-claim.off",
        &["exceeds the limit"],
    ),
    ("off-seg-count.off", "off-seg-count.seg", &["face labels"]),
    (
        "off-seg-text.off",
        "off-seg-text.seg",
        &["integer", "\"seat\""],
    ),
    ("off-short.off", "off-short.off", &["faces"]),
    ("truncated.obj", "truncated.obj", &["invalid polygon"]),
    (
        "empty-part.obj",
        "empty-part.fame.json",
        &["parts[1].groups", "at least one group"],
    ),
    (
        "all-dropped.obj",
        "all-dropped.fame.json",
        &["drop", "every group is dropped"],
    ),
    (
        "stl-nan-vertex.xml",
        "nan.stl",
        &["triangle 0", "non-finite"],
    ),
    (
        "off-nan-vertex.off",
        "off-nan-vertex.off",
        &["line 4", "bad coordinate \"nan\""],
    ),
    (
        "off-inf-vertex.off",
        "off-inf-vertex.off",
        &["line 4", "bad coordinate \"1e39\""],
    ),
    (
        "glb-ten-million-triangles.glb",
        "glb-ten-million-triangles.glb",
        &["accessors[1].count", "exceeds the limit"],
    ),
    (
        "glb-duplicate-part-names.glb",
        "glb-duplicate-part-names.glb",
        &["two parts are named \"seat\""],
    ),
    (
        "unknown-extension.xyz",
        "unknown-extension.xyz",
        &["unknown file type"],
    ),
];

/// Files read tolerantly: inside-out and non-manifold meshes and zero-area triangles are
/// fine for FAME (it never needs watertight meshes), a shape that is not upright is moved to
/// the canonical frame, an OBJ group without faces is skipped, a canonical GLB part without
/// triangles is one the format allows (written as points), and a minimal valid GLB loads.
const ACCEPTED: &[&str] = &[
    "inside-out.obj",
    "non-manifold.obj",
    "not-upright.obj",
    "zero-area.obj",
    "empty-group.obj",
    "glb-empty-part.glb",
    "glb-ok-single-triangle.glb",
];

#[test]
fn every_bad_input_is_refused_with_a_clear_message() {
    let mut failures = Vec::new();
    for (file, named, words) in REFUSED {
        let path = corpus().join(file);
        assert!(
            path.is_file(),
            "{} is missing from the corpus",
            path.display()
        );
        let (code, _, stderr) = crate::fame(&["info", path.to_str().unwrap()]);
        let ok = code == 1 && stderr.contains(named) && words.iter().all(|w| stderr.contains(w));
        if !ok {
            failures.push(format!("{file}: exit {code}, message {stderr:?}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(REFUSED.len() + ACCEPTED.len() >= 30);
}

#[test]
fn tolerable_inputs_are_accepted_in_the_canonical_frame() {
    for file in ACCEPTED {
        let path = corpus().join(file);
        let (code, stdout, stderr) = crate::fame(&["info", "--json", path.to_str().unwrap()]);
        assert_eq!(code, 0, "{file}: {stderr}");
        let info: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert!(!info[0]["parts"].as_array().unwrap().is_empty(), "{file}");
    }
    let shape = fame_geom::io::read_obj(&corpus().join("not-upright.obj"), None)
        .unwrap()
        .shape;
    let aabb = shape.aabb();
    assert_eq!(aabb.min.z, 0.0);
    assert!(aabb.center().truncate().length() < 1e-6);
}

#[test]
fn a_population_of_one_shape_is_a_user_error() {
    let data = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(data.path().join("library/stool")).unwrap();
    std::fs::create_dir_all(data.path().join("populations")).unwrap();
    std::fs::copy(
        crate::root().join("data/library/stool/stool_agne_0007.glb"),
        data.path().join("library/stool/stool_agne_0007.glb"),
    )
    .unwrap();
    std::fs::write(
        data.path().join("populations/one.json"),
        r#"{"shapes": ["stool_agne_0007"]}"#,
    )
    .unwrap();
    let out = data.path().join("out");
    let (code, _, stderr) = crate::fame(&[
        "--data",
        data.path().to_str().unwrap(),
        "demo",
        "--population",
        "one",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("one.json") && stderr.contains("at least two shapes"),
        "{stderr}"
    );
}

/// Broken knowledge bases given to `fame evolve --model`: (file, words the message must
/// contain besides the file name).
const BAD_MODELS: &[(&str, &[&str])] = &[
    (
        "kb-short-histogram.kb.json",
        &[
            "models[0].training[0].unary",
            "histogram 0 does not have 420 bins",
        ],
    ),
    (
        "kb-missing-patch.kb.json",
        &["models[0].training[0].unary", "has 0 histograms"],
    ),
    ("kb-truncated.kb.json", &["line 1", "EOF"]),
    (
        "kb-bad-predictor.kb.json",
        &[
            "models[0].predictor.net.mean",
            "the predictor has 25 inputs",
        ],
    ),
    (
        "kb-old-format.kb.json",
        &["format", "an older fame", "fame train"],
    ),
];

#[test]
fn a_broken_knowledge_base_is_refused_before_the_run_starts() {
    let scratch = tempfile::tempdir().unwrap();
    for (file, words) in BAD_MODELS {
        let model = corpus().join(file);
        let out = scratch.path().join(file);
        let (code, _, stderr) = crate::fame(&[
            "evolve",
            "mixed4",
            "--model",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-gallery",
        ]);
        assert_eq!(code, 1, "{file}: {stderr}");
        assert!(
            stderr.contains(file) && words.iter().all(|w| stderr.contains(w)),
            "{file}: {stderr}"
        );
        assert!(!out.exists(), "{file}: a run folder was made");
    }
}

#[test]
fn every_file_of_the_corpus_is_checked() {
    // Companion files are read through the file they belong to.
    let companion =
        |name: &str| name == "make.py" || name.ends_with(".fame.json") || name.ends_with(".seg");
    let checked: Vec<&str> = REFUSED
        .iter()
        .map(|(file, _, _)| *file)
        .chain(ACCEPTED.iter().copied())
        .chain(BAD_MODELS.iter().map(|(file, _)| *file))
        .collect();
    let mut unchecked = Vec::new();
    for entry in std::fs::read_dir(corpus()).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.path().is_file() && !companion(&name) && !checked.contains(&name.as_str()) {
            unchecked.push(name);
        }
    }
    assert!(
        unchecked.is_empty(),
        "not in REFUSED or ACCEPTED: {unchecked:?}"
    );
    let mjcf_meshes = std::fs::read_dir(corpus().join("mjcf")).unwrap().count();
    assert_eq!(
        mjcf_meshes, 3,
        "mjcf/ holds the STL files the .xml files name"
    );
}
