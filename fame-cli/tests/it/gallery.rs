//! `fame gallery`: the page references every shape's thumbnail, view and GLB, the files
//! exist, the viewer is written, and bad runs are refused with exit code 1.

use std::collections::BTreeSet;
use std::path::Path;

use fame_evolve::run::{RankingName, Run, RunConfig};
use fame_evolve::{BoxDiversity, Fitness, Offspring, Scores, TopK};
use fame_geom::Shape;

/// A test fitness: the support margin (relative to the size) as plausibility, the number of
/// labels as multi-functionality, and made-up per-category scores.
struct Margin;

impl Fitness for Margin {
    fn score(&self, o: &Offspring) -> Result<Scores, fame_evolve::FitnessError> {
        let verdict = fame_geom::stability(&o.shape, &Default::default());
        let plausibility = (verdict.margin / o.shape.diagonal()).max(0.0);
        Ok(Scores {
            plausibility,
            multi_functionality: o.shape.labels().len() as u32,
            per_category: vec![
                ("chair".parse().expect("a category"), plausibility),
                ("table".parse().expect("a category"), plausibility * 0.5),
            ],
            paper_plausibility: None,
            explanation: None,
        })
    }
}

/// The shipped mixed4 population (chair, shelf, handcart, table).
fn parents() -> Vec<Shape> {
    let library = crate::root().join("data/library");
    [
        "chair/chair_balser_0115.glb",
        "shelf/shelf_shelves.glb",
        "handcart/handcart_wheelbarrow.glb",
        "table/table_lack_0825.glb",
    ]
    .iter()
    .map(|f| fame_geom::io::read_glb(&library.join(f)).expect("a shipped shape"))
    .collect()
}

/// Writes a small two-generation run into `dir`.
pub(crate) fn small_run(dir: &Path, generations: usize, max_offspring: usize) {
    let config = RunConfig {
        seed: 5,
        generations,
        user_labels: BTreeSet::new(),
        ranking: RankingName::Plausibility,
        max_offspring,
        simplified: true,
        keep: 3,
        categories: Vec::new(),
        all_categories: false,
        space_filter: false,
        // The mechanics of runs, galleries and exports on few crossovers: the paper's
        // filters, which keep enough of them.
        paper_filters: true,
    };
    let mut run = Run::create(dir, &parents(), config).expect("a run");
    run.run_to_end(&Margin, &BoxDiversity { fraction: 0.7 }, &mut TopK(3))
        .expect("the run completes");
}

/// Every `src="..."`, `href="..."` and JSON `"thumb"/"view"/"file"` value in the page.
fn referenced(page: &str) -> BTreeSet<String> {
    let mut refs = BTreeSet::new();
    for key in ["\"thumb\":\"", "\"view\":\"", "\"file\":\"", "src=\""] {
        for (start, _) in page.match_indices(key) {
            let rest = &page[start + key.len()..];
            if let Some(end) = rest.find('"') {
                refs.insert(rest[..end].to_owned());
            }
        }
    }
    refs
}

#[test]
fn the_gallery_references_every_shape_and_every_reference_exists() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    small_run(&run_dir, 2, 40);
    let run_arg = run_dir.to_str().unwrap();
    let (code, out, err) = crate::fame(&["gallery", run_arg]);
    assert_eq!(code, 0, "{out}{err}");
    let page = std::fs::read_to_string(run_dir.join("index.html")).unwrap();
    let refs = referenced(&page);

    let run = Run::open(&run_dir).unwrap();
    let record = run.record();
    let mut files: Vec<String> = record.initial.clone();
    for generation in &record.generations {
        assert!(!generation.offspring.is_empty());
        files.extend(generation.offspring.iter().map(|o| o.file.clone()));
    }
    assert!(files.len() > record.initial.len());
    for file in &files {
        let stem = file.strip_suffix(".glb").unwrap();
        for expected in [
            file.clone(),
            format!("thumbs/{stem}.png"),
            format!("view/{stem}.js"),
        ] {
            assert!(refs.contains(&expected), "index.html lacks {expected}");
        }
        // The thumbnail is a real, non-blank PNG of the requested size.
        let thumb = image::open(run_dir.join(format!("thumbs/{stem}.png")))
            .unwrap()
            .to_rgb8();
        assert_eq!(thumb.dimensions(), (256, 256));
        assert!(
            thumb.pixels().any(|p| p.0 != [255, 255, 255]),
            "{stem}: blank"
        );
    }
    // Every reference resolves to a file of the run.
    for reference in &refs {
        assert!(run_dir.join(reference).is_file(), "{reference} is missing");
    }
    let viewer = std::fs::read(run_dir.join("vendor/model-viewer-umd.min.js")).unwrap();
    assert!(viewer.len() > 500_000);
    assert!(page.contains("vendor/model-viewer-umd.min.js"));
    assert!(run_dir.join("vendor/LICENSE-model-viewer").is_file());
    assert!(run_dir.join("vendor/LICENSE-three.js").is_file());
    // No CDN: nothing on the page or in its script points off the machine (the one http
    // link is the "Open in fame serve" link to the loopback server).
    assert!(!page.contains("https://"));
    assert!(
        page.match_indices("http://")
            .all(|(at, _)| page[at..].starts_with("http://127.0.0.1:")),
        "a link off the machine"
    );
    assert!(page.contains("http://127.0.0.1:${servePort()}/#"));
    // The selection format and the server endpoint are wired in.
    assert!(page.contains("fame-selection/1") && page.contains("/api/evolve"));

    // Rewriting keeps the up-to-date thumbnails; --force renders them all.
    let (code, out, err) = crate::fame(&["--json", "gallery", run_arg]);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["shapes"], files.len());
    assert_eq!(summary["rendered"], 0);
    let (code, out, _) = crate::fame(&["--json", "gallery", "--force", run_arg]);
    assert_eq!(code, 0);
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["rendered"], files.len());
}

#[test]
fn a_view_script_holds_the_glb_in_base64() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    small_run(&run_dir, 1, 24);
    let (code, _, err) = crate::fame(&["gallery", run_dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let run = Run::open(&run_dir).unwrap();
    let first = &run.record().generations[0].offspring[0];
    let stem = first.file.strip_suffix(".glb").unwrap();
    let script = std::fs::read_to_string(run_dir.join(format!("view/{stem}.js"))).unwrap();
    let prefix = format!("window.fameGlb&&window.fameGlb(\"{}\",\"", first.file);
    assert!(
        script.starts_with(&prefix),
        "{}",
        &script[..80.min(script.len())]
    );
    let body = script[prefix.len()..].trim_end().trim_end_matches("\");");
    // Base64 of a GLB starts with the magic "glTF".
    assert!(body.starts_with("Z2xURg"), "{}", &body[..12]);
    assert_eq!(body.len() % 4, 0);
}

#[test]
fn a_missing_or_bad_run_json_is_a_user_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, _, err) = crate::fame(&["gallery", empty.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("run.json"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!empty.join("index.html").exists());

    for (content, field) in [
        ("{not json", "not valid JSON"),
        ("{\"format\": \"other/1\"}", "format"),
        (
            "{\"format\": \"fame-run/1\", \"initial\": 3}",
            "not a valid run",
        ),
    ] {
        std::fs::write(empty.join("run.json"), content).unwrap();
        let (code, _, err) = crate::fame(&["gallery", empty.to_str().unwrap()]);
        assert_eq!(code, 1, "{content}: {err}");
        assert!(
            err.contains("run.json") && err.contains(field),
            "{content}: {err}"
        );
        assert!(!empty.join("index.html").exists());
    }

    // A run listing a GLB that is not there names that file.
    let run_dir = dir.path().join("run");
    small_run(&run_dir, 1, 24);
    std::fs::remove_file(run_dir.join("gen-001/0000.glb")).unwrap();
    let (code, _, err) = crate::fame(&["gallery", run_dir.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("0000.glb"), "{err}");
    assert!(!run_dir.join("index.html").exists());
}
