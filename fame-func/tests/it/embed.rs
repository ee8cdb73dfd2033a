//! The API a program embedding fame-func meets: the built-in knowledge base, `load` of every
//! file type, `KnowledgeBase::score`, and the downstream example shown in the README.

use std::path::{Path, PathBuf};

use fame_func::{FuncError, KnowledgeBase};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The built-in model is the committed file `fame train` reproduces (fame-cli's
/// `fame_train_reproduces_the_default_knowledge_base`), parsed.
#[test]
fn the_built_in_model_is_the_committed_file() {
    let built_in = KnowledgeBase::default_model().unwrap();
    let file = KnowledgeBase::load(&root().join("fame-func/model/default-kb.json")).unwrap();
    assert_eq!(built_in.to_json().unwrap(), file.to_json().unwrap());
    assert!(
        built_in.models.len() >= 10,
        "{} models",
        built_in.models.len()
    );
}

/// A library chair (GLB) and the unlabelled table OBJ of the downstream example are judged
/// as their categories; an unknown file type and a missing file are errors naming the file.
#[test]
fn load_and_score_judge_a_glb_and_an_unlabelled_obj() {
    let kb = crate::library::default_kb();
    let cases = [
        ("data/library/chair/chair_agam_0005.glb", "chair"),
        ("examples/downstream/table.obj", "table"),
    ];
    for (file, category) in cases {
        let shape = fame_func::load(&root().join(file)).unwrap();
        assert!(shape.parts.iter().any(|p| !p.samples.is_empty()), "{file}");
        let verdict = kb.score(&shape).unwrap();
        let judged = verdict.judged_category().unwrap();
        assert_eq!(judged.category, category, "{file}");
        // The paper's plausibility is the judged category's score; the headline one, the
        // calibrated whole-shape judgement, a probability.
        assert_eq!(verdict.paper, judged.score, "{file}");
        assert!((0.0..=1.0).contains(&verdict.plausibility), "{file}");
    }
    let obj = fame_func::load(&root().join("examples/downstream/table.obj")).unwrap();
    assert!(
        obj.parts.iter().all(|p| p.label.is_none()),
        "the OBJ has no labels"
    );
    for bad in ["no/such/chair.glb", "Cargo.toml"] {
        let err = fame_func::load(&root().join(bad)).unwrap_err().to_string();
        let name = Path::new(bad).file_name().unwrap().to_str().unwrap();
        assert!(err.contains(name), "{err}");
    }
}

/// A shape without samples is refused, not scored as empty.
#[test]
fn score_refuses_an_unsampled_shape() {
    let kb = crate::library::default_kb();
    let chair = fame_func::fame_geom::testutil::box_chair();
    assert!(chair.parts.iter().all(|p| p.samples.is_empty()));
    assert!(matches!(kb.score(&chair), Err(FuncError::Unsampled { .. })));
}

/// The README and the crate docs show the downstream program as it is.
#[test]
fn the_readme_shows_the_downstream_program() {
    let main = std::fs::read_to_string(root().join("examples/downstream/src/main.rs")).unwrap();
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.contains(&format!("```rust\n{main}```")),
        "README.md must show examples/downstream/src/main.rs verbatim"
    );
    // The crate docs carry a copy (a published crate cannot include a file outside it).
    let lib = std::fs::read_to_string(root().join("fame-func/src/lib.rs")).unwrap();
    let quoted: String = main
        .lines()
        .map(|l| format!("{}\n", format!("//! {l}").trim_end()))
        .collect();
    assert!(
        lib.contains(&format!("//! ```no_run\n{quoted}//! ```")),
        "fame-func/src/lib.rs must show examples/downstream/src/main.rs verbatim"
    );
    assert!(
        main.lines().count() <= 30,
        "the downstream program grew past 30 lines"
    );
}
