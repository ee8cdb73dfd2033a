//! `fame score`, `fame export`, `fame serve` and `fame evolve --parents FILE` on the shipped
//! data: outputs, exit codes, one-line errors and no partial output.

use std::collections::BTreeSet;
use std::path::Path;

use serde_json::{Value, json};

const CHAIR: &str = "data/library/stool/stool_agne_0007.glb";
const TABLE: &str = "data/library/table/table_lack_0825.glb";

/// Asserts a user error: exit code 1, one line on stderr starting `error:`, nothing on
/// stdout, no panic.
fn assert_user_error(outcome: (i32, String, String), needle: &str) {
    let (code, stdout, stderr) = outcome;
    assert_eq!(code, 1, "stdout: {stdout}\nstderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!stderr.contains("panick"), "{stderr}");
    assert!(stderr.contains(needle), "{needle:?} in {stderr}");
}

#[test]
fn score_reports_plausibility_categories_and_the_best_subset() {
    let (code, stdout, stderr) = crate::fame(&["score", CHAIR, TABLE, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let reports: Vec<Value> = serde_json::from_str(&stdout).unwrap();
    assert_eq!(reports.len(), 2);
    let n_models = fame_func::KnowledgeBase::default_model()
        .unwrap()
        .models
        .len();
    for (report, file) in reports.iter().zip([CHAIR, TABLE]) {
        let shape = fame_geom::io::read_glb(&crate::root().join(file)).unwrap();
        let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
        let plausibility = report["plausibility"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&plausibility), "{report}");
        let categories = report["categories"].as_array().unwrap();
        assert_eq!(categories.len(), n_models);
        let scores: Vec<f64> = categories
            .iter()
            .map(|c| c["score"].as_f64().unwrap())
            .collect();
        // The shape's own categories first, then the others, each best first.
        let own: Vec<bool> = categories
            .iter()
            .map(|c| c["own"].as_bool().unwrap())
            .collect();
        let declared: Vec<String> = shape.categories.iter().map(|c| c.to_string()).collect();
        for (c, &o) in categories.iter().zip(&own) {
            assert_eq!(
                o,
                declared.contains(&c["category"].as_str().unwrap().to_string())
            );
        }
        assert!(own.windows(2).all(|w| w[0] >= w[1]), "own first: {own:?}");
        assert!(
            scores
                .windows(2)
                .zip(own.windows(2))
                .all(|(s, o)| o[0] != o[1] || s[0] >= s[1]),
            "best first: {scores:?}"
        );
        assert!(own[0], "the shape's category is modelled");
        assert_eq!(
            scores[0],
            report["paper_plausibility"].as_f64().unwrap(),
            "the paper's plausibility is the best score of the shape's own categories"
        );
        // The default ranking judges the whole shape: a real library shape passes every
        // test in place, and its plausibility is the calibrated whole-shape judgement.
        assert_eq!(report["ranking"], "whole");
        assert_eq!(report["whole"]["plausibility"], report["plausibility"]);
        assert!(report["whole"]["calibrated"].as_bool().unwrap());
        let tests = report["whole"]["tests"].as_array().unwrap();
        assert_eq!(tests.len(), 6, "{report}");
        assert!(tests.iter().all(|t| t[1] == true), "{report}");
        assert_eq!(
            report["whole"]["parts"].as_array().unwrap().len(),
            names.len()
        );
        assert_eq!(report["fields"], "labels");
        assert_eq!(report["left_out"][0], shape.name.as_str());
        let best = &report["best"];
        assert_eq!(best["category"], categories[0]["category"]);
        let parts: Vec<&str> = best["parts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_str().unwrap())
            .collect();
        assert!(parts.len() >= 2, "{best}");
        assert!(
            parts.iter().all(|p| names.contains(p)),
            "{parts:?} of {names:?}"
        );
        assert_eq!(
            parts.len() + best["left_out"].as_array().unwrap().len(),
            names.len()
        );
    }
    // The text output names the best match and the tests in place; `--ranking paper` gives
    // the paper's rule, with its multi-functionality (categories above 0.9).
    let (code, stdout, stderr) = crate::fame(&["score", CHAIR, "--explain"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("best match:"), "{stdout}");
    assert!(stdout.contains("plausibility"), "{stdout}");
    assert!(stdout.contains("passes all 6 tests"), "{stdout}");
    assert!(stdout.contains("earns its place"), "{stdout}");
    let (code, stdout, stderr) = crate::fame(&["score", CHAIR, "--ranking", "paper", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    let report = &report[0];
    assert_eq!(report["ranking"], "paper");
    assert_eq!(report["plausibility"], report["paper_plausibility"]);
    let above = report["categories"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["score"].as_f64().unwrap() > 0.9)
        .count() as u64;
    assert_eq!(report["multi_functionality"], above);
}

/// `fame check` passes a library shape and names the part and the test a broken one fails;
/// `--json` gives every test's verdict; `--only` runs the tests named.
#[test]
fn check_names_the_failing_part_and_test() {
    let dir = tempfile::tempdir().unwrap();
    let mut chair = fame_geom::io::read_glb(&crate::root().join(CHAIR)).unwrap();
    // The seat lifted half a metre: it floats, and the chair has lost its seat.
    let seat = chair.parts.iter_mut().find(|p| p.name == "seat").unwrap();
    seat.transform(&fame_geom::PartTransform::from_translation(
        fame_geom::math::Vector::new(0.0, 0.0, 0.5),
    ));
    let broken = dir.path().join("floating_seat.glb");
    fame_geom::io::write_glb(&chair, &broken).unwrap();
    let (code, stdout, stderr) = crate::fame(&["check", CHAIR, broken.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains(&format!("{CHAIR}: passed (6 tests)")),
        "{stdout}"
    );
    assert!(stdout.contains("floating_seat.glb: failed"), "{stdout}");
    assert!(stdout.contains("rooted: seat"), "{stdout}");
    assert!(stdout.contains("1 of 2 shapes passed"), "{stdout}");
    let (code, stdout, stderr) = crate::fame(&["check", broken.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    let report = &report[0];
    assert_eq!(report["passed"], false);
    assert_eq!(report["tests"].as_array().unwrap().len(), 6);
    let rooted = report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["test"] == "rooted")
        .expect("a rooted finding");
    assert_eq!(rooted["names"][0], "seat");
    let (code, stdout, _) = crate::fame(&[
        "check",
        broken.to_str().unwrap(),
        "--only",
        "perched,clutter",
        "--json",
    ]);
    assert_eq!(code, 0);
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report[0]["tests"].as_array().unwrap().len(), 2);
    assert_user_error(
        crate::fame(&["check", CHAIR, "--only", "rooted,perhced"]),
        "perhced",
    );
    assert_user_error(crate::fame(&["check", "no/such.glb"]), "no/such.glb");
}

/// `fame render --sheet` writes one captioned contact sheet of many shapes.
#[test]
fn render_writes_a_contact_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let sheet = dir.path().join("sheet.png");
    let table = "data/library/table/table_lack_0825.glb";
    let (code, stdout, stderr) = crate::fame(&[
        "render",
        CHAIR,
        table,
        "--sheet",
        sheet.to_str().unwrap(),
        "--size",
        "96",
        "--columns",
        "2",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("sheet.png"), "{stdout}");
    let image = image::open(&sheet).unwrap().to_rgb8();
    // Two cells of 96 + 8 gutter wide; one row of 96 + 24 caption + 8 high.
    assert_eq!((image.width(), image.height()), (2 * 104, 128));
    // The captions are drawn: dark pixels below each render.
    let dark = (0..image.width())
        .flat_map(|x| (100..image.height()).map(move |y| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[0] < 64)
        .count();
    assert!(dark > 50, "{dark} caption pixels");
}

#[test]
fn score_refuses_bad_files_and_models_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.glb");
    assert_user_error(
        crate::fame(&["score", CHAIR, missing.to_str().unwrap()]),
        "missing.glb",
    );
    let model = dir.path().join("kb.json");
    std::fs::write(&model, b"{\"models\": 3}").unwrap();
    assert_user_error(
        crate::fame(&["score", CHAIR, "--model", model.to_str().unwrap()]),
        "kb.json",
    );
    let bad = crate::root().join("fame-cli/tests/data/bad-inputs/glb-truncated.glb");
    assert_user_error(
        crate::fame(&["score", bad.to_str().unwrap()]),
        "glb-truncated.glb",
    );
    assert_user_error(crate::fame(&["score"]), "SHAPE");
    assert_user_error(crate::fame(&["score", CHAIR, "--top", "many"]), "--top");
}

/// The vertex count, label ids and semantic ids of a binary PLY written by `fame export`
/// (36-byte records: position, normal, part id, label id, semantic id).
fn ply_labels(path: &Path) -> (usize, Vec<i32>, Vec<i32>) {
    let bytes = std::fs::read(path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("a PLY header")
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    let count: usize = header
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(header.contains("property int semantic_id\n"), "{header}");
    assert_eq!(bytes.len() - end, count * 36, "{}", path.display());
    let field = |at: usize| -> Vec<i32> {
        bytes[end..]
            .chunks(36)
            .map(|r| i32::from_le_bytes(r[at..at + 4].try_into().unwrap()))
            .collect()
    };
    (count, field(28), field(32))
}

#[test]
fn export_labels_choose_the_columns_and_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let chair = crate::root().join("data/library/chair/chair_agam_0005.glb");
    let shape = fame_geom::io::read_glb(&chair).unwrap();
    for (kind, functionality, semantic) in [
        ("semantic", false, true),
        ("functionality", true, false),
        ("both", true, true),
    ] {
        let out = dir.path().join(kind);
        let (code, stdout, stderr) = crate::fame(&[
            "export",
            chair.to_str().unwrap(),
            "--format",
            "points",
            "--labels",
            kind,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stdout}{stderr}");
        let manifest: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap())
                .unwrap();
        assert_eq!(manifest["point_labels"], kind);
        assert_eq!(
            manifest.get("label_ids").is_some(),
            functionality,
            "{manifest}"
        );
        assert_eq!(
            manifest.get("semantic_ids").is_some(),
            semantic,
            "{manifest}"
        );
        let points = fame_geom::io::read_points_ply(&out.join("chair_agam_0005.ply")).unwrap();
        assert_eq!(points.len(), 2048);
        for point in &points {
            let part = shape.part(point.part).expect("a part of the chair");
            let label = if functionality {
                part.label.clone()
            } else {
                None
            };
            let name = if semantic {
                part.semantic.clone()
            } else {
                None
            };
            assert_eq!((&point.label, &point.semantic), (&label, &name), "{kind}");
        }
        if semantic {
            // The vocabulary names the ids: the seat's points carry the id of "seat".
            let vocabulary = manifest["semantic_ids"].as_array().unwrap();
            let seat = fame_geom::Semantic::KNOWN
                .iter()
                .position(|n| *n == "seat")
                .unwrap();
            assert_eq!(vocabulary[seat], "seat", "{vocabulary:?}");
            let seat_points = points
                .iter()
                .filter(|p| p.semantic == Some(fame_geom::Semantic::SEAT))
                .count();
            assert!(seat_points > 0);
            // The raw ids, as a data loader reads them, name the same parts by the manifest.
            let bytes = std::fs::read(out.join("chair_agam_0005.ply")).unwrap();
            let end = bytes
                .windows(11)
                .position(|w| w == b"end_header\n")
                .unwrap()
                + 11;
            let (record, at) = if functionality { (36, 32) } else { (32, 28) };
            for (raw, point) in bytes[end..].chunks(record).zip(&points) {
                let id = i32::from_le_bytes(raw[at..at + 4].try_into().unwrap());
                assert_eq!(
                    vocabulary[id as usize].as_str(),
                    point.semantic.as_ref().map(|s| s.as_str())
                );
            }
        }
    }
    let (code, _, stderr) = crate::fame(&[
        "export",
        chair.to_str().unwrap(),
        "--format",
        "points",
        "--labels",
        "parts",
        "-o",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(stderr.contains("--labels"), "{stderr}");
}

#[test]
fn export_writes_labelled_point_clouds_of_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    crate::gallery::small_run(&run, 2, 40);
    let out = dir.path().join("points");
    let (code, stdout, stderr) = crate::fame(&[
        "export",
        run.to_str().unwrap(),
        "--format",
        "points",
        "--points",
        "512",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    assert_eq!(
        manifest["semantic_ids"].as_array().map(Vec::len),
        Some(fame_geom::Semantic::KNOWN.len())
    );
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let offspring: usize = record["generations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["offspring"].as_array().unwrap().len())
        .sum();
    let shapes = manifest["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), offspring);
    let known = fame_geom::Label::KNOWN.len() as i32;
    for entry in shapes {
        let file = out.join(entry["file"].as_str().unwrap());
        let (count, labels, semantics) = ply_labels(&file);
        assert_eq!(count, 512, "{}", file.display());
        assert!(labels.iter().all(|&l| (-1..known + 8).contains(&l)));
        assert!(labels.iter().any(|&l| l >= 0), "labelled points");
        // Every library part has a built-in semantic name, and offspring inherit them.
        let semantic_known = fame_geom::Semantic::KNOWN.len() as i32;
        assert!(
            semantics.iter().all(|&s| (0..semantic_known).contains(&s)),
            "{}: semantic ids {:?}",
            file.display(),
            semantics
                .iter()
                .filter(|&&s| !(0..semantic_known).contains(&s))
                .collect::<Vec<_>>()
        );
        assert!(entry["scores"]["plausibility"].is_number(), "{entry}");
    }
    // One generation, as OBJ.
    let obj = dir.path().join("obj");
    let (code, _, stderr) = crate::fame(&[
        "export",
        run.to_str().unwrap(),
        "--format",
        "obj",
        "--generation",
        "2",
        "-o",
        obj.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let n2 = record["generations"][1]["offspring"]
        .as_array()
        .unwrap()
        .len();
    let files = std::fs::read_dir(&obj).unwrap().count();
    assert_eq!(files, n2 + 1, "the OBJ files and export.json");
    assert!(obj.join("gen-002-0000.obj").is_file());
}

#[test]
fn export_of_shapes_and_bad_exports_leave_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("glb");
    let (code, _, stderr) = crate::fame(&[
        "export",
        CHAIR,
        TABLE,
        "--format",
        "glb",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let chair = fame_geom::io::read_glb(&out.join("stool_agne_0007.glb")).unwrap();
    assert_eq!(
        chair,
        fame_geom::io::read_glb(&crate::root().join(CHAIR)).unwrap()
    );
    // The folder now exists and is not empty: refused, untouched.
    assert_user_error(
        crate::fame(&[
            "export",
            CHAIR,
            "--format",
            "glb",
            "-o",
            out.to_str().unwrap(),
        ]),
        "not an empty folder",
    );
    // A bad file among good ones: nothing is written, no staging folder is left.
    let fresh = dir.path().join("fresh");
    let bad = crate::root().join("fame-cli/tests/data/bad-inputs/glb-nan-vertex.glb");
    assert_user_error(
        crate::fame(&[
            "export",
            CHAIR,
            bad.to_str().unwrap(),
            "--format",
            "points",
            "-o",
            fresh.to_str().unwrap(),
        ]),
        "glb-nan-vertex.glb",
    );
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, vec!["glb".to_owned()], "nothing else left behind");
    assert_user_error(
        crate::fame(&[
            "export",
            CHAIR,
            "--format",
            "points",
            "--points",
            "0",
            "-o",
            fresh.to_str().unwrap(),
        ]),
        "--points",
    );
    assert_user_error(
        crate::fame(&[
            "export",
            dir.path().to_str().unwrap(),
            "--format",
            "glb",
            "-o",
            fresh.to_str().unwrap(),
        ]),
        "run.json",
    );
    assert_user_error(
        crate::fame(&["export", CHAIR, "--format", "fbx", "-o", "x"]),
        "fbx",
    );
    assert!(!fresh.exists());
}

/// Writes a selection file.
fn selection(dir: &Path, generation: usize, ranks: &[usize]) -> String {
    let path = dir.join(format!("selection-{generation}.json"));
    let text = json!({"format": "fame-selection/1", "generation": generation, "selected": ranks});
    std::fs::write(&path, text.to_string()).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn evolve_resumes_from_picked_parents() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    crate::gallery::small_run(&run, 2, 40);
    let run_arg = run.to_str().unwrap();
    // Picks from an older generation are refused, the run untouched.
    let before = std::fs::read(run.join("run.json")).unwrap();
    assert_user_error(
        crate::fame(&[
            "evolve",
            "--resume",
            run_arg,
            "--parents",
            &selection(dir.path(), 1, &[0, 1]),
            "--simplified",
        ]),
        "newest generation is 2",
    );
    assert_user_error(
        crate::fame(&[
            "evolve",
            "--resume",
            run_arg,
            "--parents",
            &selection(dir.path(), 2, &[0, 999]),
            "--simplified",
        ]),
        "rank 999",
    );
    assert_eq!(std::fs::read(run.join("run.json")).unwrap(), before);
    let (code, stdout, stderr) = crate::fame(&[
        "evolve",
        "--resume",
        run_arg,
        "--parents",
        &selection(dir.path(), 2, &[1, 0]),
        "--simplified",
        "--no-gallery",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["generations"][0]["index"], 3, "{summary}");
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["generations"][1]["selected"], json!([1, 0]));
    assert_eq!(record["generations"].as_array().unwrap().len(), 3);
    let g2 = &record["generations"][1]["offspring"];
    let names = [g2[0]["name"].clone(), g2[1]["name"].clone()];
    for o in record["generations"][2]["offspring"].as_array().unwrap() {
        assert!(names.contains(&o["target"]), "{o}: parents are the picks");
        assert!(names.contains(&o["donor"]), "{o}: parents are the picks");
    }
}

#[cfg(feature = "serve")]
#[test]
fn serve_evolves_the_picks_and_refuses_bad_requests() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    crate::gallery::small_run(&run, 1, 40);
    let (server, url) = crate::browser::serve(&run);
    let port: u16 = url
        .strip_prefix("http://127.0.0.1:")
        .and_then(|r| r.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("a port in {url:?}"));
    let http = |method: &str, path: &str, body: Option<&Value>| {
        crate::browser::http(port, method, path, body).unwrap()
    };
    let (status, page) = http("GET", "/", None);
    assert_eq!(status, 200);
    assert!(page.contains("fame-data"), "the gallery page");
    let (status, _) = http("GET", "/gen-001/0000.glb", None);
    assert_eq!(status, 200);
    let (status, _) = http("GET", "/../run.json", None);
    assert_ne!(status, 200, "nothing outside the run");
    let (status, message) = http(
        "POST",
        "/api/evolve",
        Some(&json!({"format": "fame-selection/1", "generation": 1, "selected": [0]})),
    );
    assert_eq!(status, 400, "{message}");
    assert!(message.contains("at least two"), "{message}");
    let (status, message) = http("POST", "/api/evolve", Some(&json!({"format": "nope"})));
    assert_eq!(status, 400, "{message}");
    assert!(message.contains("fame-selection/1"), "{message}");
    let (status, message) = http(
        "POST",
        "/api/evolve",
        Some(
            &json!({"format": "fame-selection/1", "run": "run", "generation": 1, "selected": [0, 1]}),
        ),
    );
    assert_eq!(status, 200, "{message}");
    let summary: Value = serde_json::from_str(&message).unwrap();
    assert_eq!(summary["index"], 2);
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["generations"][0]["selected"], json!([0, 1]));
    assert_eq!(record["generations"].as_array().unwrap().len(), 2);
    let (_, page) = http("GET", "/index.html", None);
    assert!(page.contains("gen-002/0000"), "the page shows generation 2");
    drop(server);
    // A bad run directory is refused before listening.
    assert_user_error(
        crate::fame(&["serve", dir.path().to_str().unwrap(), "--port", "0"]),
        "run.json",
    );
}

#[test]
fn a_new_run_keeps_the_picked_shapes_of_its_population() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_arg = run.to_str().unwrap();
    assert_user_error(
        crate::fame(&[
            "evolve",
            "mixed4",
            "-o",
            run_arg,
            "--parents",
            &selection(dir.path(), 1, &[0, 1]),
        ]),
        "generation 0",
    );
    assert!(!run.exists(), "nothing written");
    let (code, stdout, stderr) = crate::fame(&[
        "evolve",
        "mixed4",
        "-o",
        run_arg,
        "--parents",
        &selection(dir.path(), 0, &[0, 2]),
        "--generations",
        "1",
        "--max-offspring",
        "10",
        "--simplified",
        "--paper-filters",
        "--no-gallery",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["generations"].as_array().unwrap().len(), 1);
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let population: Value = serde_json::from_str(
        &std::fs::read_to_string(crate::root().join("data/populations/mixed4.json")).unwrap(),
    )
    .unwrap();
    let initial: Vec<String> = record["initial"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_owned())
        .collect();
    let expected: Vec<String> = [0, 2]
        .iter()
        .map(|&i| format!("gen-000/{}.glb", population["shapes"][i].as_str().unwrap()))
        .collect();
    assert_eq!(initial, expected);
}

#[test]
fn import_with_one_bad_source_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("imported");
    let bad = crate::root().join("fame-cli/tests/data/bad-inputs/glb-truncated.glb");
    assert_user_error(
        crate::fame(&[
            "import",
            CHAIR,
            bad.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]),
        "glb-truncated.glb",
    );
    assert!(!out.exists(), "no output folder, no partial output");
}

/// `fame import` labels unlabelled parts with the knowledge base's patch predictor, reports
/// the labels it gave, and `--no-predict` leaves them unlabelled.
#[test]
fn import_predicts_labels_of_unlabelled_parts() {
    let dir = tempfile::tempdir().unwrap();
    let library = crate::root().join("data/library/stool/stool_agne_0007.glb");
    let original = fame_geom::io::read_glb(&library).unwrap();
    let mut bare = original.clone();
    // Neutral names, so that the label map (which labels `seat`, `leg`, ...) leaves the
    // prediction to the knowledge base.
    for (i, part) in bare.parts.iter_mut().enumerate() {
        part.label = None;
        part.semantic = None;
        part.name = format!("part{i}");
        part.sample_fields.clear();
    }
    let src = dir.path().join("bare.glb");
    fame_geom::io::write_glb(&bare, &src).unwrap();

    let out = dir.path().join("out");
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("predicted labels (stool model"), "{stdout}");
    let imported = fame_geom::io::read_glb(&out.join(format!("{}.glb", bare.name))).unwrap();
    let kb = fame_func::KnowledgeBase::default_model().unwrap();
    let stool = kb.model("stool").unwrap();
    let mut agree = 0;
    for (got, want) in imported.parts.iter().zip(&original.parts) {
        if let Some(label) = &got.label {
            assert!(
                stool.patch_labels.iter().any(|l| l == label.as_str()),
                "{label} is not a stool patch"
            );
        }
        agree += usize::from(got.label == want.label);
    }
    assert!(
        2 * agree >= original.parts.len(),
        "only {agree} of {} predicted labels match the annotation",
        original.parts.len()
    );

    let plain = dir.path().join("plain");
    let (code, _, stderr) = crate::fame(&[
        "import",
        src.to_str().unwrap(),
        "-o",
        plain.to_str().unwrap(),
        "--no-predict",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let kept = fame_geom::io::read_glb(&plain.join(format!("{}.glb", bare.name))).unwrap();
    assert!(kept.parts.iter().all(|p| p.label.is_none()));

    assert_user_error(
        crate::fame(&[
            "import",
            src.to_str().unwrap(),
            "-o",
            dir.path().join("x").to_str().unwrap(),
            "--category",
            "spaceship",
        ]),
        "--category",
    );
    assert!(!dir.path().join("x").exists());
}

/// What holds for the whole run is refused when a resume contradicts it (`--seed`); a label
/// no next parent carries is refused too, naming it. Both leave the run untouched.
#[test]
fn resume_refuses_flags_that_contradict_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    crate::gallery::small_run(&run, 1, 40);
    let before = std::fs::read(run.join("run.json")).unwrap();
    let run_arg = run.to_str().unwrap();
    // One line (assert_user_error checks it).
    assert_user_error(
        crate::fame(&["evolve", "--resume", run_arg, "--seed", "6", "--no-gallery"]),
        "--seed",
    );
    assert_user_error(
        crate::fame(&[
            "evolve",
            "--resume",
            run_arg,
            "--labels",
            "hanging",
            "--simplified",
            "--no-gallery",
        ]),
        "\"hanging\"",
    );
    assert_user_error(
        crate::fame(&[
            "evolve",
            "--resume",
            run_arg,
            "--space-filter",
            "--no-gallery",
        ]),
        "--space-filter",
    );
    assert_eq!(std::fs::read(run.join("run.json")).unwrap(), before);
}

/// `fame score --explain` lists the functional spaces of the best match's category, and
/// `--draw-spaces` draws them over the shape; a board across the seat makes the sitting
/// space obstructed and red.
#[test]
fn score_explains_and_draws_functional_spaces() {
    let dir = tempfile::tempdir().unwrap();
    let chair =
        fame_geom::io::read_glb(&crate::root().join("data/library/chair/chair_agam_0005.glb"))
            .unwrap();
    let spaces = fame_func::obstruction::FunctionalSpaces::new(&chair);
    let seat = spaces
        .patches()
        .find(|p| p.label == fame_geom::Label::SITTING)
        .unwrap()
        .clone();
    let mut boarded = fame_func::spaces_eval::filled_variant(
        &chair,
        &seat,
        fame_func::spaces_eval::Filling::BoardAcross,
    );
    boarded.name = "boarded".into();
    fame_func::prepare(&mut boarded, 0).unwrap();
    let file = dir.path().join("boarded.glb");
    fame_geom::io::write_glb(&boarded, &file).unwrap();
    let drawn = dir.path().join("drawn");
    let (code, stdout, stderr) = crate::fame(&[
        "score",
        file.to_str().unwrap(),
        "--explain",
        "--draw-spaces",
        drawn.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("functional spaces under the chair model"),
        "{stdout}"
    );
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("sitting"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.contains("obstructed") && line.contains("learned"),
        "{line}"
    );
    let bytes = std::fs::read(drawn.join("boarded.spaces.glb")).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(
        text.contains("alphaMode") && text.contains("space 0"),
        "boxes drawn"
    );
    // Red (blocked) and green (free) boxes both appear: the back's space is free.
    assert!(
        text.contains("(blocked)") && text.contains("(free)"),
        "both colours"
    );
    let (code, stdout, stderr) = crate::fame(&["score", file.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: Vec<Value> = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report[0]["spaces_category"], "chair");
    let spaces = report[0]["spaces"].as_array().unwrap();
    let sitting = spaces.iter().find(|s| s["label"] == "sitting").unwrap();
    assert_eq!(sitting["obstructed"], true);
    assert_eq!(sitting["kind"], "learned");
    assert!(!sitting["boxes"].as_array().unwrap().is_empty());
}

/// The paper's designer adds constraints mid-run: `--labels`, `--keep`, `--max-offspring`
/// and `--ranking` on a resume apply from the next generation on, and run.json records each
/// generation's settings.
#[test]
fn resume_changes_the_settings_of_the_next_generation() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    crate::gallery::small_run(&run, 2, 40);
    let run_arg = run.to_str().unwrap();
    // A label that the next parents carry and some offspring of generation 2 lack.
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let g2 = &record["generations"][1];
    let labels_of = |o: &Value| -> BTreeSet<String> {
        fame_geom::io::read_glb(&run.join(o["file"].as_str().unwrap()))
            .unwrap()
            .labels()
            .iter()
            .map(|l| l.to_string())
            .collect()
    };
    let offspring = g2["offspring"].as_array().unwrap();
    let parents: BTreeSet<String> = g2["selected"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|i| labels_of(&offspring[i.as_u64().unwrap() as usize]))
        .collect();
    let label = parents
        .iter()
        .find(|l| offspring.iter().any(|o| !labels_of(o).contains(*l)))
        .expect("a label to add")
        .clone();
    let (code, stdout, stderr) = crate::fame(&[
        "evolve",
        "--resume",
        run_arg,
        "--labels",
        &label,
        "--keep",
        "2",
        "--max-offspring",
        "24",
        "--ranking",
        "multi-functionality",
        "--simplified",
        "--no-gallery",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["generations"][0]["index"], 3, "{summary}");
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    for g in 0..2 {
        let s = &record["generations"][g]["settings"];
        assert_eq!(s["user_labels"], json!([]), "{s}");
        assert_eq!(s["keep"], 3, "{s}");
        assert_eq!(s["ranking"], "plausibility", "{s}");
    }
    let third = &record["generations"][2];
    assert_eq!(
        third["settings"],
        json!({"user_labels": [label], "max_offspring": 24, "ranking": "multi-functionality", "keep": 2})
    );
    assert_eq!(third["selected"].as_array().unwrap().len(), 2);
    assert!(third["counts"]["generated"].as_u64().unwrap() <= 24);
    let made = third["offspring"].as_array().unwrap();
    assert!(!made.is_empty());
    for o in made {
        assert!(labels_of(o).contains(&label), "{o} lacks {label}");
    }
    assert_eq!(record["config"]["user_labels"], json!([label]));
    // `--labels ""` drops the constraint for the generation after.
    let (code, _, stderr) = crate::fame(&[
        "evolve",
        "--resume",
        run_arg,
        "--labels",
        "",
        "--simplified",
        "--no-gallery",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        record["generations"][3]["settings"]["user_labels"],
        json!([])
    );
}

/// A folder is a batch: a bad file is listed with its error and the others are imported; a
/// Y-up OBJ stands with `--up y`, and without it the guess is reported.
#[test]
fn import_of_a_folder_lists_failures_and_frames_by_up() {
    let dir = tempfile::tempdir().unwrap();
    let sources = dir.path().join("dataset");
    std::fs::create_dir_all(sources.join("sub")).unwrap();
    let chair = fame_geom::io::read_glb(&crate::root().join(CHAIR)).unwrap();
    let mut y_up = chair.clone();
    let m = fame_geom::io::orientation(fame_geom::io::Axis::Y, None).unwrap();
    fame_geom::io::rotate_shape(&mut y_up, &m.transpose());
    std::fs::write(
        sources.join("sub/lying.obj"),
        fame_geom::io::obj_to_string(&y_up),
    )
    .unwrap();
    std::fs::write(sources.join("broken.off"), "OFF\n3 1 0\n0 0 0\n").unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        sources.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--no-predict",
        "--up",
        "y",
    ]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("failed: ") && stdout.contains("broken.off"),
        "{stdout}"
    );
    assert!(
        stdout.contains("shapes imported                     1"),
        "{stdout}"
    );
    assert!(stderr.contains("1 of 2 files failed"), "{stderr}");
    let imported = fame_geom::io::read_glb(&out.join("lying.glb")).unwrap();
    let (a, b) = (imported.aabb().extent(), chair.aabb().extent());
    assert!(
        (a - b).abs().max_element() < 1e-4,
        "{a} vs {b}: stands as the chair"
    );

    // Without --up the Z convention is kept and the guess reported.
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        sources.join("sub/lying.obj").to_str().unwrap(),
        "-o",
        dir.path().join("out2").to_str().unwrap(),
        "--no-predict",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("up axis guessed +y") && stdout.contains("pass --up +y"),
        "{stdout}"
    );
    let (code, _, stderr) = crate::fame(&[
        "import",
        sources.join("sub/lying.obj").to_str().unwrap(),
        "-o",
        dir.path().join("out3").to_str().unwrap(),
        "--up",
        "w",
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--up"), "{stderr}");
}

/// Part names the label map knows give labels and semantic names from the source, before any
/// prediction; a PartNet folder imports with its hierarchy cut at the semantic level.
#[test]
fn import_labels_parts_by_name_and_reads_partnet() {
    let dir = tempfile::tempdir().unwrap();
    let partnet = crate::root().join("fame-geom/tests/data/partnet/1234");
    let out = dir.path().join("out");
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        partnet.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("labels from part names (the label map): chair_back = leaning (back)"),
        "{stdout}"
    );
    assert!(stdout.contains("up axis guessed +y"), "{stdout}");
    let shape = fame_geom::io::read_glb(&out.join("partnet_1234.glb")).unwrap();
    assert_eq!(shape.parts.len(), 9);
    assert_eq!(shape.categories, [fame_geom::Category::CHAIR]);
    let seat = shape.parts.iter().find(|p| p.name == "chair_seat").unwrap();
    assert_eq!(seat.label, Some(fame_geom::Label::SITTING));
    assert!((shape.aabb().extent().z - 0.99).abs() < 1e-4, "stands Y-up");

    let (code, _, stderr) = crate::fame(&[
        "import",
        partnet.to_str().unwrap(),
        "-o",
        dir.path().join("o2").to_str().unwrap(),
        "--partnet-level",
        "1",
        "--no-predict",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let shape = fame_geom::io::read_glb(&dir.path().join("o2/partnet_1234.glb")).unwrap();
    assert_eq!(shape.parts.len(), 4);
    assert_user_error(
        crate::fame(&[
            "import",
            partnet.to_str().unwrap(),
            "-o",
            dir.path().join("o3").to_str().unwrap(),
            "--partnet-level",
            "deep",
        ]),
        "--partnet-level",
    );
}

/// The worked OFF + seg example of docs/formats.md, with COSEG-style label ids named by
/// `--labels-map`: Y-up, it stands with `--up y` and its parts get labels from the map.
#[test]
fn import_of_off_and_seg_with_named_labels() {
    let dir = tempfile::tempdir().unwrap();
    let off = dir.path().join("table.off");
    std::fs::write(
        &off,
        "OFF\n8 2 0\n-1 1 -1\n1 1 -1\n1 1 1\n-1 1 1\n-0.1 0 0\n0.1 0 0\n0.1 1 0\n-0.1 1 0\n\
         4 0 1 2 3\n4 4 5 6 7\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("table.seg"), "1\n2\n").unwrap();
    let names = dir.path().join("names.json");
    std::fs::write(&names, r#"{"1": "tabletop", "2": "leg"}"#).unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        off.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--up",
        "y",
        "--labels-map",
        names.to_str().unwrap(),
        "--no-predict",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("2 seg parts named by --labels-map"),
        "{stdout}"
    );
    let shape = fame_geom::io::read_glb(&out.join("table.glb")).unwrap();
    let top = &shape.parts[0];
    assert_eq!(top.name, "tabletop");
    assert_eq!(top.label, Some(fame_geom::Label::PLACEMENT));
    assert_eq!(shape.parts[1].label, Some(fame_geom::Label::SUPPORT));
    let top_box = top.aabb();
    assert_eq!(top_box.min.z, top_box.max.z, "the top is horizontal");
    assert_eq!(shape.aabb().min.z, 0.0);
}

/// A folder import writes the same bytes on one thread and on two.
#[test]
fn folder_import_is_the_same_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let sources = dir.path().join("in");
    std::fs::create_dir_all(&sources).unwrap();
    for name in [CHAIR, TABLE, "data/library/chair/chair_wooden_chair.glb"] {
        let mut shape = fame_geom::io::read_glb(&crate::root().join(name)).unwrap();
        for part in &mut shape.parts {
            part.label = None;
            part.samples.clear();
            part.sample_fields.clear();
        }
        shape.contacts.clear();
        std::fs::write(
            sources.join(format!("{}.obj", shape.name)),
            fame_geom::io::obj_to_string(&shape),
        )
        .unwrap();
    }
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("out{threads}"));
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_fame"))
            .args([
                "import",
                sources.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(crate::root())
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| {
                let path = e.unwrap().path();
                (
                    path.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&path).unwrap(),
                )
            })
            .collect();
        files.sort();
        assert_eq!(files.len(), 3);
        outputs.push((files, String::from_utf8_lossy(&output.stdout).into_owned()));
    }
    assert!(
        outputs[0].0 == outputs[1].0,
        "the files differ between 1 and 2 threads"
    );
    let strip = |text: &str| text.replace("out1", "out").replace("out2", "out");
    assert_eq!(strip(&outputs[0].1), strip(&outputs[1].1));
}

/// A `.pts` + `.seg` point set (ShapeNet-Part's files): `fame score` scores it, `fame export
/// --format points` thins it to `--points`, and import, GLB export and render refuse it
/// with one line naming the file.
#[test]
fn point_sets_score_and_export_but_do_not_import() {
    let dir = tempfile::tempdir().unwrap();
    let chair = fame_geom::io::read_glb(&crate::root().join(CHAIR)).unwrap();
    let (pts, seg, _) = fame_geom::testutil::point_set_files(&chair, 2500, 5, false);
    let path = dir.path().join("chair.pts");
    std::fs::write(&path, pts).unwrap();
    std::fs::write(dir.path().join("chair.seg"), seg).unwrap();
    let file = path.to_str().unwrap();

    let (code, stdout, stderr) = crate::fame(&["score", file, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let reports: Vec<Value> = serde_json::from_str(&stdout).unwrap();
    let plausibility = reports[0]["plausibility"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&plausibility), "{}", reports[0]);

    let out = dir.path().join("points");
    let (code, _, stderr) = crate::fame(&[
        "export",
        file,
        "--format",
        "points",
        "--points",
        "1000",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (count, labels, _) = ply_labels(&out.join("chair.ply"));
    assert_eq!(count, 1000);
    assert!(
        labels.iter().all(|&l| l < 0),
        "no labels without --labels-map"
    );
    // With the seg ids named (here by the source's own part names), the label map labels them.
    let names: serde_json::Map<String, Value> = chair
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| ((i + 1).to_string(), json!(p.name)))
        .collect();
    let names_file = dir.path().join("names.json");
    std::fs::write(&names_file, Value::Object(names).to_string()).unwrap();
    let named = dir.path().join("named");
    let (code, _, stderr) = crate::fame(&[
        "export",
        file,
        "--format",
        "points",
        "--labels-map",
        names_file.to_str().unwrap(),
        "-o",
        named.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (count, labels, semantics) = ply_labels(&named.join("chair.ply"));
    assert_eq!(count, 2048, "the default --points of the 2,500");
    assert!(labels.iter().any(|&l| l >= 0) && semantics.iter().any(|&s| s >= 0));
    // fame score names them the same way, and then scores by the labels.
    assert_eq!(reports[0]["fields"], "predicted", "{}", reports[0]);
    let (code, stdout, stderr) = crate::fame(&[
        "score",
        file,
        "--json",
        "--labels-map",
        names_file.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let reports: Vec<Value> = serde_json::from_str(&stdout).unwrap();
    assert_eq!(reports[0]["fields"], "labels", "{}", reports[0]);

    let glb_out = dir.path().join("glb");
    assert_user_error(
        crate::fame(&[
            "export",
            file,
            "--format",
            "glb",
            "-o",
            glb_out.to_str().unwrap(),
        ]),
        "a point set has no surface to write as GLB",
    );
    assert!(!glb_out.exists());
    let lib = dir.path().join("lib");
    assert_user_error(
        crate::fame(&["import", file, "-o", lib.to_str().unwrap()]),
        "chair.pts: a point set cannot join a library",
    );
    assert!(!lib.exists());
    let renders = dir.path().join("renders");
    assert_user_error(
        crate::fame(&["render", file, "-o", renders.to_str().unwrap()]),
        "chair.pts: a point set has no surface to render",
    );
}
