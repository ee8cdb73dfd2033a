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
//!    (slower), on shapes whose contacts are those that still touch (as an import would
//!    detect them), so a part moved or shrunk away from the rest is detached.
//!
//! `cargo run --release -p fame-func --example quality -- [--partial | --partial-every N]
//! [--label-grid] [--labels-only] [--k N] [--absent-as-zero] [--paper] [library dir]`
//! (`--partial-every N` runs the partial matching on every N-th evaluated shape only;
//! `--labels-only --label-grid` compares predictor settings without the LOSO training).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fame_func::predict::{LabelRule, PatchPredictor, part_labels};
use fame_func::{
    CategoryScore, FunctionalityModel, KnowledgeBase, Normalisation, PartialParams, TrainParams,
    TrainingSet, auc,
};
use fame_geom::math::Vector;
use fame_geom::{Label, PartTransform, Shape};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut partial = false;
    let mut label_grid = false;
    let mut partial_every = 1usize;
    let mut labels_only = false;
    let mut params = TrainParams::default();
    let mut root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--partial" => partial = true,
            "--partial-every" => {
                partial = true;
                partial_every = args
                    .next()
                    .ok_or("--partial-every needs a number")?
                    .parse()?;
            }
            "--label-grid" => label_grid = true,
            "--labels-only" => labels_only = true,
            "--absent-as-zero" => params.absent_as_missing = false,
            "--paper" => params.normalisation = fame_func::Normalisation::Paper,
            "--k" => params.k = args.next().ok_or("--k needs a number")?.parse()?,
            _ => root = PathBuf::from(a),
        }
    }
    let files = fame_geom::io::find_glb_files(&root)?;
    let shapes = files
        .iter()
        .map(|p| fame_geom::io::read_glb(p))
        .collect::<Result<Vec<_>, _>>()?;
    let t = std::time::Instant::now();
    let set = TrainingSet::new(&shapes);
    let (full, report) = set.train(&params, None)?;
    println!(
        "{} shapes, {} category models (k = {}); described and trained in {:.1?}",
        shapes.len(),
        full.models.len(),
        params.k,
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
    let mut label_hit_argmax = 0.0;
    // Per ranking: plausibility of the real shapes and of each kind of broken variant.
    let mut plaus: BTreeMap<String, Plausibility> = BTreeMap::new();
    let mut skipped = Vec::new();
    let mut evaluated = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let Some(cat) = shape.categories.first().map(|c| c.as_str().to_string()) else {
            continue;
        };
        if full.model(&cat).is_none() {
            continue; // a category of one shape: no model even with it
        }
        if labels_only {
            let n = shapes
                .iter()
                .filter(|s| s.categories.first() == shape.categories.first())
                .count();
            if n >= 3 {
                evaluated.push(i);
            }
            continue;
        }
        let (kb, _) = set.train(&params, Some(i))?;
        let Some(own) = kb.model(&cat) else {
            skipped.push(shape.name.clone());
            continue;
        };
        evaluated.push(i);
        // 1. Category accuracy.
        let scores = kb.scores(shape, None);
        let rankings = rankings(&kb, &scores);
        acc.add(&kb, &cat, &rankings);
        // 2. Part labels.
        let fields = own.predict_weight_fields(shape);
        let (hit, area) = label_accuracy(shape, &fields, &own.patch_labels, LabelRule::PartMean);
        label_hit += hit;
        label_area += area;
        label_hit_literal +=
            label_accuracy(shape, &fields, &own.patch_labels, LabelRule::ShapeSum).0;
        label_hit_argmax +=
            label_accuracy(shape, &fields, &own.patch_labels, LabelRule::PartArgmax).0;
        // 3. Plausibility of the real shape and of its broken variants, per ranking.
        let variants = broken_variants(shape);
        let variant_rankings: Vec<_> = variants.iter().map(|(_, v)| rankings_of(&kb, v)).collect();
        for (r, (name, v)) in rankings.iter().enumerate() {
            let e = plaus.entry(name.clone()).or_default();
            e.real.push(max(v));
            for ((kind, _), vr) in variants.iter().zip(&variant_rankings) {
                e.broken.entry(kind).or_default().push(max(&vr[r].1));
            }
        }
        if partial && evaluated.len() % partial_every.max(1) == 1 % partial_every.max(1) {
            let pp = PartialParams::default();
            let e = plaus.entry("partial (kb default)".into()).or_default();
            e.real.push(
                kb.partial_match(&touching_contacts(shape), &pp)?
                    .plausibility,
            );
            for (kind, v) in &variants {
                let p = kb.partial_match(&touching_contacts(v), &pp)?.plausibility;
                e.broken.entry(kind).or_default().push(p);
            }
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
        "part-label accuracy by area (own category's predictor): {:.1} % with the paper's \
         rule per part (PartMean); {:.1} % over the whole shape (ShapeSum); {:.1} % by argmax \
         against no patch (PartArgmax)",
        100.0 * label_hit / label_area,
        100.0 * label_hit_literal / label_area,
        100.0 * label_hit_argmax / label_area
    );
    for (name, p) in &plaus {
        let all: Vec<f64> = p.broken.values().flatten().copied().collect();
        let per: Vec<String> = p
            .broken
            .iter()
            .map(|(k, v)| format!("{k} {:.3}", auc(&p.real, v)))
            .collect();
        println!(
            "plausibility AUC real ({}) vs broken ({}), {name:<20}: {:.3}  ({}; mean real {:.3}, broken {:.3}, real at >= 0.999: {})",
            p.real.len(),
            all.len(),
            auc(&p.real, &all),
            per.join(", "),
            mean(&p.real),
            mean(&all),
            p.real.iter().filter(|&&v| v >= 0.999).count()
        );
    }
    if label_grid {
        label_grid_search(&set, &evaluated);
    }
    Ok(())
}

/// Plausibility values of one ranking.
#[derive(Default)]
struct Plausibility {
    real: Vec<f64>,
    broken: BTreeMap<&'static str, Vec<f64>>,
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Per ranking (raw, then every normalisation), the score of each model.
fn rankings(kb: &KnowledgeBase, scores: &[CategoryScore]) -> Vec<(String, Vec<f64>)> {
    let mut out: Vec<(String, Vec<f64>)> =
        vec![("raw".into(), scores.iter().map(|s| s.raw).collect())];
    for norm in Normalisation::ALL {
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
        out.push((format!("{norm:?}"), v));
    }
    out
}

fn rankings_of(kb: &KnowledgeBase, shape: &Shape) -> Vec<(String, Vec<f64>)> {
    rankings(kb, &kb.scores(shape, None))
}

/// (area whose predicted label is right, total area) of a shape.
fn label_accuracy(
    shape: &Shape,
    fields: &[Vec<f32>],
    patch_labels: &[String],
    rule: LabelRule,
) -> (f64, f64) {
    let predicted = part_labels(shape, fields, patch_labels, rule);
    let (mut hit, mut area) = (0.0, 0.0);
    for (part, p) in shape.parts.iter().zip(&predicted) {
        let a = f64::from(part.mesh.area());
        area += a;
        if p == &part.label {
            hit += a;
        }
    }
    (hit, area)
}

/// Part-label accuracy for other predictor settings (neighbours, points per shape).
fn label_grid_search(set: &TrainingSet<'_>, evaluated: &[usize]) {
    let shapes = set.shapes();
    let ones = [1.0f32; 18];
    let mut half = [0.5f32; 18];
    half[0] = 1.0;
    half[1] = 1.0;
    let mut global = [0.0f32; 18];
    for c in [0, 1, 2, 12, 14, 15, 16, 17] {
        global[c] = 1.0;
    }
    let mut two = [0.0f32; 18];
    two[0] = 1.0;
    two[1] = 1.0;
    let mut nodup = [1.0f32; 18];
    nodup[13] = 0.0;
    let scale = |d: &[[f32; 18]], w: &[f32; 18]| -> Vec<[f32; 18]> {
        d.iter()
            .map(|r| {
                let mut o = *r;
                for c in 0..18 {
                    o[c] *= w[c];
                }
                o
            })
            .collect()
    };
    for (k, pts, cw, cname) in [
        (15, 128, ones, "all"),
        (15, 128, half, "0,1 + half"),
        (15, 128, global, "global cols"),
        (15, 128, two, "0,1 only"),
        (15, 128, nodup, "no col 13"),
    ] {
        let (mut hit, mut area) = (0.0, 0.0);
        let mut confusion: BTreeMap<(String, String), f64> = BTreeMap::new();
        let mut hit_argmax = 0.0;
        for &i in evaluated {
            let cat = shapes[i].categories[0].as_str();
            let members: Vec<usize> = (0..shapes.len())
                .filter(|&j| {
                    j != i && shapes[j].categories.first().map(|c| c.as_str()) == Some(cat)
                })
                .collect();
            let labels: std::collections::BTreeSet<String> = members
                .iter()
                .flat_map(|&j| shapes[j].parts.iter())
                .filter_map(|p| p.label.as_ref().map(|l| l.as_str().to_string()))
                .collect();
            let labels: Vec<String> = labels.into_iter().collect();
            let mut pred = PatchPredictor::new(labels.len());
            pred.k = k;
            for &j in &members {
                let w = set.described(j).weights(&shapes[j], cat, &labels);
                pred.add_shape_points(&scale(&set.described(j).descriptors, &cw), &w, pts);
            }
            let fields = pred.predict(&scale(&set.described(i).descriptors, &cw));
            let (h, a) = label_accuracy(&shapes[i], &fields, &labels, LabelRule::PartMean);
            hit += h;
            area += a;
            hit_argmax += label_accuracy(&shapes[i], &fields, &labels, LabelRule::PartArgmax).0;
            let predicted = part_labels(&shapes[i], &fields, &labels, LabelRule::PartMean);
            for (part, p) in shapes[i].parts.iter().zip(&predicted) {
                *confusion
                    .entry((
                        part.label
                            .as_ref()
                            .map_or("-".to_string(), |l| l.to_string()),
                        p.as_ref().map_or("-".to_string(), |l| l.to_string()),
                    ))
                    .or_default() += f64::from(part.mesh.area());
            }
        }
        println!(
            "  predictor k {k:>2}, {pts:>3} points per shape, columns {cname}: part-label accuracy {:.1} % (argmax rule {:.1} %)",
            100.0 * hit / area,
            100.0 * hit_argmax / area
        );
        let c: Vec<String> = confusion
            .iter()
            .map(|((t, p), a)| format!("{t}->{p} {:.1}%", 100.0 * a / area))
            .collect();
        println!("    area by (annotated -> predicted): {}", c.join(", "));
    }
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
    fn add(&mut self, kb: &KnowledgeBase, cat: &str, rankings: &[(String, Vec<f64>)]) {
        self.total += 1;
        for (r, (name, v)) in rankings.iter().enumerate() {
            let top = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let tied: Vec<usize> = (0..v.len()).filter(|&k| v[k] == top).collect();
            let own = tied.iter().any(|&k| kb.models[k].category == cat);
            let e = self.hits.entry(name.clone()).or_default();
            if own {
                e.0 += 1.0 / tied.len() as f64;
            }
            e.1 += usize::from(tied.len() > 1);
            if r == 0 && !own {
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
        println!("  most frequent confusions (raw): {}", list.join(", "));
    }
}

/// The shape with only the contacts whose two parts still touch, within the contact
/// detector's tolerance (1 % of the diagonal), as importing the shape would find them: a part
/// moved or shrunk away from its neighbours is then detached in the relation graph that
/// partial matching walks (the real shapes keep all their contacts).
fn touching_contacts(shape: &Shape) -> Shape {
    let tolerance = fame_geom::ContactParams::default().tolerance_fraction * shape.diagonal();
    let mut s = shape.clone();
    s.contacts
        .retain(|c| match (shape.part(c.parts[0]), shape.part(c.parts[1])) {
            (Some(a), Some(b)) => fame_geom::part_distance(a, b) <= tolerance,
            _ => false,
        });
    s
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
