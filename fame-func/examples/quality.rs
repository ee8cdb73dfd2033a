//! Category accuracy on the shipped library with the kNN left out (check 2 of the issue,
//! partly): trains a knowledge base on `data/library`, then classifies each shape by the
//! argmax over categories, with the shape removed from its own category's kNN and from its
//! in-category score distribution. The block weights and the out-of-category distributions
//! still saw it (a full leave-one-shape-out retrains 119 times; not done yet).
//!
//! `cargo run --release -p fame-func --example quality [library dir]`

use std::path::{Path, PathBuf};

use fame_func::{KnowledgeBase, Normalisation, TrainParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library"));
    let files = fame_geom::io::find_glb_files(&root).unwrap_or_default();
    let shapes = files
        .iter()
        .map(|p| fame_geom::io::read_glb(p))
        .collect::<Result<Vec<_>, _>>()?;
    let t = std::time::Instant::now();
    let (kb, report) = KnowledgeBase::train(&shapes, &TrainParams::default())?;
    println!(
        "trained {} models on {} shapes in {:.1?}",
        kb.models.len(),
        shapes.len(),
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
    // Raw scores per shape per model, the shape left out of its own category's kNN.
    let mut rows = Vec::new();
    for s in &shapes {
        let Some(cat) = s.categories.first().map(|c| c.as_str().to_string()) else {
            continue;
        };
        if kb.model(&cat).is_none() {
            continue;
        }
        let mut scores = kb.scores(s, None);
        for (m, sc) in kb.models.iter().zip(scores.iter_mut()) {
            if let Some(j) = m.training_names.iter().position(|n| *n == s.name) {
                sc.raw = m.score_histograms(&m.training[j], Some(j));
            }
        }
        rows.push((cat, scores));
    }
    let raw_hits = rows
        .iter()
        .filter(|(cat, sc)| {
            sc.iter()
                .max_by(|a, b| a.raw.total_cmp(&b.raw))
                .is_some_and(|b| &b.category == cat)
        })
        .count();
    println!(
        "argmax raw score: {raw_hits}/{} = {:.1} %",
        rows.len(),
        100.0 * raw_hits as f64 / rows.len() as f64
    );
    for norm in [
        Normalisation::Paper,
        Normalisation::BetaProduct,
        Normalisation::InCategoryCdf,
    ] {
        let mut hits = 0;
        for (cat, sc) in &rows {
            let best = kb
                .models
                .iter()
                .zip(sc)
                .map(|(m, s)| {
                    let mut m = m.clone();
                    m.normalisation = norm;
                    if &m.category == cat
                        && let Some(k) = m.in_scores.iter().position(|v| *v == s.raw)
                    {
                        m.in_scores.remove(k);
                    }
                    (m.normalise_raw(s.raw), &m.category == cat)
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            hits += usize::from(best.is_some_and(|b| b.1));
        }
        println!(
            "argmax normalised ({norm:?}): {hits}/{} = {:.1} %",
            rows.len(),
            100.0 * hits as f64 / rows.len() as f64
        );
    }
    Ok(())
}
