//! Model quality on the shipped library, leave-one-shape-out (check 2 of issue 5).
//!
//! For every shape whose category keeps a model without it (at least 2 other shapes), a
//! knowledge base is trained on all the *other* shapes (the shape is neither a training shape
//! nor an out-of-category example), and the example measures:
//!
//! 1. **category accuracy**: the argmax over categories of the whole-shape score, raw and
//!    under each [`Normalisation`] (ties share the credit; the tie count shows saturation);
//! 2. **part-label accuracy** of the patch predictor of the shape's own category, by area:
//!    the fraction of the shape's surface area (all parts, unlabelled ones included) whose
//!    predicted label equals the annotated one;
//! 3. **AUC of plausibility** (max over categories of the normalised score) of the real
//!    shapes against broken variants of them: supports removed, the largest part floated up
//!    by 20 % of the diagonal, the largest seat or top shrunk to a tenth. By default the
//!    whole-shape score is used; `--partial` uses the reverse beam-search partial matching
//!    (slower).
//!
//! `cargo run --release -p fame-func --example quality -- [--partial] [library dir]`

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fame_func::predict::{LabelRule, part_labels};
use fame_func::{
    CategoryScore, FunctionalityModel, KnowledgeBase, Normalisation, PartialParams, TrainParams,
    TrainingSet, auc,
};
use fame_geom::math::Vector;
use fame_geom::{Label, PartTransform, Shape};

const NORMALISATIONS: [Normalisation; 3] = [
    Normalisation::Paper,
    Normalisation::BetaProduct,
    Normalisation::InCategoryCdf,
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut partial = false;
    let mut root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    for a in std::env::args().skip(1) {
        if a == "--partial" {
            partial = true;
        } else {
            root = PathBuf::from(a);
        }
    }
    let files = fame_geom::io::find_glb_files(&root)?;
    let shapes = files
        .iter()
        .map(|p| fame_geom::io::read_glb(p))
        .collect::<Result<Vec<_>, _>>()?;
    let t = std::time::Instant::now();
    let set = TrainingSet::new(&shapes);
    let params = TrainParams::default();
    let (full, report) = set.train(&params, None)?;
    println!(
        "{} shapes, {} category models; described and trained in {:.1?}",
        shapes.len(),
        full.models.len(),
        t.elapsed()
    );
    println!(
        "{:<14} {:>4} {:>4} {:>8} {:>8}",
        "category", "in", "out", "AUC lrn", "AUC unif"
    );
    for r in &report {
        println!(
            "{:<14} {:>4} {:>4} {:>8.3} {:>8.3}",
            r.category, r.n_in, r.n_out, r.auc_learned, r.auc_uniform
        );
    }

    let t = std::time::Instant::now();
    let mut acc = Accuracy::default();
    let (mut label_hit, mut label_hit_literal, mut label_area) = (0.0, 0.0, 0.0);
    let mut plaus_real = Vec::new();
    let mut plaus_broken: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut skipped = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let Some(cat) = shape.categories.first().map(|c| c.as_str().to_string()) else {
            continue;
        };
        if full.model(&cat).is_none() {
            continue; // a category of one shape: no model even with it
        }
        let (kb, _) = set.train(&params, Some(i))?;
        let Some(own) = kb.model(&cat) else {
            skipped.push(shape.name.clone());
            continue;
        };
        // 1. Category accuracy.
        let scores = kb.scores(shape, None);
        acc.add(&kb, &cat, &scores);
        // 2. Part labels.
        let fields = own.predict_weight_fields(shape);
        let predicted = part_labels(shape, &fields, &own.patch_labels, LabelRule::PartMean);
        let literal = part_labels(shape, &fields, &own.patch_labels, LabelRule::ShapeSum);
        for ((part, p), l) in shape.parts.iter().zip(&predicted).zip(&literal) {
            let a = f64::from(part.mesh.area());
            label_area += a;
            if p == &part.label {
                label_hit += a;
            }
            if l == &part.label {
                label_hit_literal += a;
            }
        }
        // 3. Plausibility of the real shape and of its broken variants.
        let plaus = |s: &Shape| -> Result<f64, fame_func::FuncError> {
            if partial {
                Ok(kb.partial_match(s, &PartialParams::default())?.plausibility)
            } else {
                Ok(kb
                    .scores(s, None)
                    .iter()
                    .map(|c| c.normalised)
                    .fold(0.0, f64::max))
            }
        };
        plaus_real.push(plaus(shape)?);
        for (kind, variant) in broken_variants(shape) {
            plaus_broken.entry(kind).or_default().push(plaus(&variant)?);
        }
    }
    println!(
        "\nleave-one-shape-out over {} shapes in {:.1?} (not evaluated: {} whose category has \
         a single other shape: {})",
        acc.total,
        t.elapsed(),
        skipped.len(),
        skipped.join(", ")
    );
    acc.print();
    println!(
        "part-label accuracy by area (own category's predictor): {:.1} % \
         (paper rule over the whole shape: {:.1} %)",
        100.0 * label_hit / label_area,
        100.0 * label_hit_literal / label_area
    );
    let all_broken: Vec<f64> = plaus_broken.values().flatten().copied().collect();
    println!(
        "plausibility AUC, real ({}) vs broken ({}), {} score: {:.3}",
        plaus_real.len(),
        all_broken.len(),
        if partial {
            "partial-matching"
        } else {
            "whole-shape"
        },
        auc(&plaus_real, &all_broken)
    );
    for (kind, v) in &plaus_broken {
        println!(
            "  vs {kind:<16} ({:>3}): AUC {:.3}, mean plausibility {:.3} (real {:.3})",
            v.len(),
            auc(&plaus_real, v),
            mean(v),
            mean(&plaus_real)
        );
    }
    Ok(())
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Hits of the argmax category per ranking, with ties sharing the credit.
#[derive(Default)]
struct Accuracy {
    total: usize,
    /// Per ranking name: (credit, shapes with a tie at the top).
    hits: BTreeMap<String, (f64, usize)>,
    confusions: BTreeMap<(String, String), usize>,
}

impl Accuracy {
    fn add(&mut self, kb: &KnowledgeBase, cat: &str, scores: &[CategoryScore]) {
        self.total += 1;
        let mut rankings: Vec<(String, Vec<f64>)> =
            vec![("raw".into(), scores.iter().map(|s| s.raw).collect())];
        for norm in NORMALISATIONS {
            let v = kb
                .models
                .iter()
                .zip(scores)
                .map(|(m, s)| {
                    let mut m = m.clone();
                    m.normalisation = norm;
                    m.normalise_raw(s.raw)
                })
                .collect();
            rankings.push((format!("{norm:?}"), v));
        }
        for (r, (name, v)) in rankings.iter().enumerate() {
            let top = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let tied: Vec<usize> = (0..v.len()).filter(|&k| v[k] == top).collect();
            let own = tied.iter().any(|&k| kb.models[k].category == cat);
            let e = self.hits.entry(name.clone()).or_default();
            if own {
                e.0 += 1.0 / tied.len() as f64;
            }
            e.1 += usize::from(tied.len() > 1);
            if r == 1 && !own {
                let got = kb.models[tied[0]].category.clone();
                *self.confusions.entry((cat.to_string(), got)).or_default() += 1;
            }
        }
    }

    fn print(&self) {
        for (name, (hits, ties)) in &self.hits {
            println!(
                "category accuracy, argmax {name:<14}: {:5.1} %  ({hits:.1}/{}; {ties} with a tie at the top)",
                100.0 * hits / self.total as f64,
                self.total
            );
        }
        let mut c: Vec<_> = self.confusions.iter().collect();
        c.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        let list: Vec<String> = c
            .iter()
            .take(10)
            .map(|((a, b), n)| format!("{a}->{b} {n}"))
            .collect();
        println!("  most frequent confusions (Paper): {}", list.join(", "));
    }
}

/// The broken variants of a shape that exist for it: supports removed (when it has support
/// parts and other parts), the largest part floated up by 20 % of the diagonal, the largest
/// `sitting` or `placement` part shrunk to a tenth about its centre.
fn broken_variants(shape: &Shape) -> Vec<(&'static str, Shape)> {
    let mut out = Vec::new();
    let supports: Vec<_> = shape
        .parts
        .iter()
        .filter(|p| p.label.as_ref() == Some(&Label::SUPPORT))
        .map(|p| p.id)
        .collect();
    if !supports.is_empty() && supports.len() < shape.parts.len() {
        let mut s = shape.clone();
        s.remove_parts(&supports);
        out.push(("supports removed", s));
    }
    let largest = |filter: &dyn Fn(&fame_geom::Part) -> bool| {
        shape
            .parts
            .iter()
            .filter(|p| filter(p))
            .max_by(|a, b| a.mesh.area().total_cmp(&b.mesh.area()))
            .map(|p| p.id)
    };
    if let Some(id) = largest(&|_| true) {
        let mut s = shape.clone();
        let lift = PartTransform::from_translation(Vector::new(0.0, 0.0, 0.2 * shape.diagonal()));
        if let Some(p) = s.part_mut(id) {
            p.transform(&lift);
        }
        s.contacts.retain(|c| !c.parts.contains(&id));
        out.push(("part floated", s));
    }
    if let Some(id) = largest(&|p| {
        p.label
            .as_ref()
            .is_some_and(|l| *l == Label::SITTING || *l == Label::PLACEMENT)
    }) {
        let mut s = shape.clone();
        if let Some(p) = s.part_mut(id) {
            let c = p.aabb().center();
            p.transform(&PartTransform::from_scale_about(Vector::splat(0.1), c));
        }
        out.push(("seat/top shrunk", s));
    }
    out
}
