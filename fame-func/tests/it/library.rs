//! Training on the shipped library (`data/library/**/*.glb`).

use std::path::Path;
use std::sync::OnceLock;

use fame_func::{
    Categories, FieldSource, KnowledgeBase, Normalisation, PartialParams, Patches, ScoreOptions,
    TrainParams,
};
use fame_geom::Shape;

/// Shapes per category that the tests load (see [`library`]).
const PER_CATEGORY: usize = 8;

/// The shipped library, or `None` (with a printed reason) when absent: at most
/// [`PER_CATEGORY`] shapes of each category folder, spread evenly over the folder's sorted
/// files, so that every category is represented and the tests do not slow down as the
/// library grows (120 of the 292 shapes).
pub(crate) fn library() -> Option<&'static [Shape]> {
    static LIB: OnceLock<Vec<Shape>> = OnceLock::new();
    let lib = LIB.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
        let files = fame_geom::io::find_glb_files(&root).unwrap_or_default();
        let mut by_folder: std::collections::BTreeMap<_, Vec<_>> = Default::default();
        for file in &files {
            by_folder.entry(file.parent()).or_default().push(file);
        }
        by_folder
            .values()
            .flat_map(|folder| {
                let n = folder.len();
                let k = n.min(PER_CATEGORY);
                (0..k).map(move |i| folder[i * n / k])
            })
            .map(|p| fame_geom::io::read_glb(p).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    });
    if lib.is_empty() {
        eprintln!("skipping: no shipped library");
        None
    } else {
        Some(lib)
    }
}

/// Scoring as the tests mostly want it: label fields, every model, no training shape left out.
pub(crate) fn all_labels() -> ScoreOptions {
    ScoreOptions {
        patches: Patches::Labels,
        categories: Categories::All,
        leave_out_ancestors: false,
    }
}

/// Partial matching with [`all_labels`] scoring.
pub(crate) fn params() -> PartialParams {
    PartialParams {
        score: all_labels(),
        ..PartialParams::default()
    }
}

/// The shipped default knowledge base ([`KnowledgeBase::default_model`]), with predictors.
pub(crate) fn default_kb() -> &'static KnowledgeBase {
    static KB: OnceLock<KnowledgeBase> = OnceLock::new();
    KB.get_or_init(|| KnowledgeBase::default_model().unwrap_or_else(|e| panic!("{e}")))
}

/// The knowledge base trained on the library without predictors (label fields only), with
/// its report (trained once per test run).
pub(crate) fn trained() -> Option<&'static (KnowledgeBase, Vec<fame_func::CategoryTrainReport>)> {
    static KB: OnceLock<(KnowledgeBase, Vec<fame_func::CategoryTrainReport>)> = OnceLock::new();
    let lib = library()?;
    Some(KB.get_or_init(|| {
        let t = std::time::Instant::now();
        let params = TrainParams {
            predictors: false,
            ..TrainParams::default()
        };
        let out = KnowledgeBase::train(lib, &params).expect("training");
        eprintln!(
            "trained {} models in {:.1?}",
            out.0.models.len(),
            t.elapsed()
        );
        out
    }))
}

#[test]
fn learned_weights_separate_categories_better_than_uniform() {
    let Some((kb, report)) = trained() else {
        return;
    };
    println!(
        "{:<14} {:>4} {:>4} {:>8} {:>8}",
        "category", "in", "out", "learned", "uniform"
    );
    let (mut sum_l, mut sum_u) = (0.0, 0.0);
    for r in report {
        println!(
            "{:<14} {:>4} {:>4} {:>8.3} {:>8.3}",
            r.category, r.n_in, r.n_out, r.auc_learned, r.auc_uniform
        );
        sum_l += r.auc_learned;
        sum_u += r.auc_uniform;
        // The learned weights optimise a smooth surrogate of this AUC from uniform weights.
        assert!(
            r.auc_learned >= r.auc_uniform - 0.02,
            "{}: learned worse",
            r.category
        );
    }
    let n = report.len() as f64;
    println!(
        "mean AUC learned {:.3}, uniform {:.3}",
        sum_l / n,
        sum_u / n
    );
    assert!(sum_l >= sum_u);
    for m in &kb.models {
        let s: f64 = m.labelled.weights.iter().sum();
        assert!((s - 1.0).abs() < 1e-9 && m.labelled.weights.iter().all(|w| *w >= 0.0));
    }
}

#[test]
fn scores_are_invariant_to_translation_and_uniform_scale() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let shape = lib
        .iter()
        .find(|s| s.name.starts_with("chair"))
        .expect("a chair");
    let mut moved = shape.clone();
    moved.transform(&fame_geom::PartTransform {
        scale: fame_geom::math::Vector::splat(2.5),
        translation: fame_geom::math::Vector::new(3.0, -1.0, 0.5),
    });
    let a = kb
        .scores(shape, &crate::library::all_labels())
        .expect("scores");
    let b = kb
        .scores(&moved, &crate::library::all_labels())
        .expect("scores");
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.raw - y.raw).abs() < 2e-3,
            "{}: {} vs {}",
            x.category,
            x.raw,
            y.raw
        );
    }
}

#[test]
fn save_load_round_trip() {
    let Some((kb, _)) = trained() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("kb.json");
    kb.save(&path).expect("save");
    let back = KnowledgeBase::load(&path).expect("load");
    let Some(lib) = library() else { return };
    let shape = &lib[0];
    let m0 = &kb.models[0];
    let m1 = &back.models[0];
    assert_eq!(m0.patch_labels, m1.patch_labels);
    let (a, b) = (
        m0.raw_score(shape, None, FieldSource::Labels),
        m1.raw_score(shape, None, FieldSource::Labels),
    );
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
}

#[test]
fn own_category_is_usually_the_best() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    // In-sample (each shape is among its category's training shapes): a sanity check of the
    // pipeline and a comparison of the normalisations, not the leave-one-shape-out figure.
    let mut best_hits = 0;
    let mut total = 0;
    for norm in [
        Normalisation::Paper,
        Normalisation::BetaProduct,
        Normalisation::InCategoryCdf,
    ] {
        let mut kb = kb.clone();
        kb.models.iter_mut().for_each(|m| m.normalisation = norm);
        let (mut hits, mut raw_hits) = (0, 0);
        total = 0;
        for s in lib {
            let Some(cat) = s.categories.first() else {
                continue;
            };
            if kb.model(cat.as_str()).is_none() {
                continue;
            }
            let scores = kb.scores(s, &crate::library::all_labels()).expect("scores");
            let best = scores
                .iter()
                .max_by(|a, b| a.normalised.total_cmp(&b.normalised))
                .expect("models");
            let best_raw = scores
                .iter()
                .max_by(|a, b| a.raw.total_cmp(&b.raw))
                .expect("models");
            total += 1;
            hits += usize::from(best.category == cat.as_str());
            raw_hits += usize::from(best_raw.category == cat.as_str());
        }
        println!("{norm:?}: in-sample argmax category {hits}/{total} (raw argmax {raw_hits})");
        best_hits = best_hits.max(hits);
    }
    // Chance is 1/16; shared labels (chair, bench, stool; bookcase, shelf, cabinet) confuse.
    assert!(best_hits * 3 > total, "{best_hits}/{total}");
}

/// A training shape scored with its ancestors left out (the default, as `fame score` scores
/// it) gets its leave-one-out raw score, the one its category's normalisation was fitted on:
/// library shapes, offspring and new shapes are on one scale.
#[test]
fn training_shapes_score_their_leave_one_out_score() {
    let Some((kb, _)) = trained() else { return };
    let lib = library().expect("library");
    let mut checked = 0;
    for shape in lib {
        let Some(model) = shape.categories.first().and_then(|c| kb.model(c.as_str())) else {
            continue;
        };
        let options = ScoreOptions {
            patches: Patches::Labels,
            categories: Categories::Only(vec![model.category.clone()]),
            leave_out_ancestors: true,
        };
        let raw = kb.scores(shape, &options).expect("scores")[0].raw;
        let scale = model.scale(FieldSource::Labels);
        let nearest = scale
            .in_scores
            .iter()
            .map(|s| (s - raw).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-9,
            "{}: raw {raw} is not among {}'s leave-one-out scores {:?}",
            shape.name,
            model.category,
            scale.in_scores
        );
        // In-sample (the shape in its own kNN) it scores higher: the gap leaving out closes.
        let in_sample = ScoreOptions {
            leave_out_ancestors: false,
            ..options
        };
        assert!(kb.scores(shape, &in_sample).expect("scores")[0].raw >= raw - 1e-12);
        checked += 1;
    }
    assert!(checked >= 50, "only {checked} shapes checked");
}

/// The shipped knowledge base carries both joint classifiers, over its models in order, and
/// a file whose classifier does not match its models is refused, naming the field.
#[test]
fn classifiers_match_the_models_and_a_mismatch_is_refused() {
    let kb = default_kb();
    let names: Vec<&str> = kb.models.iter().map(|m| m.category.as_str()).collect();
    for c in [&kb.classifier, &kb.predicted_classifier] {
        let c = c
            .as_ref()
            .expect("the shipped knowledge base has both classifiers");
        assert_eq!(c.categories, names);
        assert!(c.check().is_ok());
    }
    let mut bad = kb.clone();
    if let Some(c) = &mut bad.classifier {
        c.categories.swap(0, 1);
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("swapped.kb.json");
    bad.save(&path).expect("save");
    let err = KnowledgeBase::load(&path).expect_err("a mismatched classifier is refused");
    assert!(err.to_string().contains("classifier.categories"), "{err}");
}

/// Plausibility comes from the judged category: the best own category of a shape that
/// declares one, the most probable category of a shape that declares none.
#[test]
fn plausibility_is_the_judged_categorys_score() {
    let kb = default_kb();
    let lib = library().expect("library");
    let shape = lib
        .iter()
        .find(|s| s.name == "chair_agam_0005")
        .expect("the chair");
    let own = kb
        .partial_match(shape, &PartialParams::default())
        .expect("match");
    let i = own.judged.expect("a judged category");
    assert_eq!(own.categories[i].category, "chair");
    assert_eq!(own.plausibility, own.categories[i].score);
    let mut unknown = shape.clone();
    unknown.categories.clear();
    let m = kb
        .partial_match(&unknown, &PartialParams::default())
        .expect("match");
    assert_eq!(m.categories.len(), kb.models.len(), "every model scores it");
    let i = m.judged.expect("a judged category");
    let top = m
        .categories
        .iter()
        .map(|c| c.probability)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(m.categories[i].probability, top);
    assert_eq!(m.plausibility, m.categories[i].score);
    let best_of_all = kb
        .partial_match(
            &unknown,
            &PartialParams {
                classify_unknown: false,
                ..PartialParams::default()
            },
        )
        .expect("match");
    let max = m.categories.iter().map(|c| c.score).fold(0.0, f64::max);
    assert_eq!(best_of_all.plausibility, max);
}
