//! Quality floors: the figures of `cargo run --release -p fame-func --example quality`,
//! measured the same way (leave-one-shape-out, labels removed and predicted, against broken
//! variants) on the tests' share of the library (at most 8 shapes per category, every 4th
//! eligible shape), must not fall below what they were when the floors were set. A change
//! that makes quality worse fails here; one that makes it better should raise the floors.

use fame_func::FieldSource;
use fame_func::evaluate::{EvalOptions, evaluate};

use crate::library::library;

/// Floors (ceilings for saturation), a small margin under the values measured when they
/// were set, which the comments give (same shapes, same options).
struct Floors {
    top_1: f64,
    top_3: f64,
    auc: f64,
    saturated_at_most: f64,
    median_gap: f64,
}

#[test]
fn quality_figures_hold_their_floors() {
    let Some(shapes) = library() else { return };
    let mut options = EvalOptions {
        every: 4,
        threads: 2,
        ..EvalOptions::default()
    };
    // As the shipped knowledge base and the quality example.
    options.train.min_shapes = 6;
    let evaluation = evaluate(shapes, &options).expect("evaluation");
    let report = evaluation.report();
    println!("{report}");
    assert!(
        evaluation.records.len() >= 20,
        "only {} queries\n{report}",
        evaluation.records.len()
    );
    for (source, floors) in [
        (FieldSource::Predicted, PREDICTED),
        (FieldSource::Labels, LABELS),
    ] {
        let figures = [
            ("category top-1", evaluation.top_k(source, 1), floors.top_1),
            ("category top-3", evaluation.top_k(source, 3), floors.top_3),
            (
                "real vs broken AUC",
                evaluation.auc(source, None),
                floors.auc,
            ),
            (
                "median real - median broken",
                evaluation.median_gap(source),
                floors.median_gap,
            ),
        ];
        for (name, value, floor) in figures {
            assert!(
                value >= floor,
                "{source:?}: {name} {value:.4} fell below its floor {floor}\n{report}"
            );
        }
        let saturated = evaluation.saturated(source, 0.999);
        assert!(
            saturated <= floors.saturated_at_most,
            "{source:?}: {saturated:.4} of real shapes at >= 0.999, more than {}\n{report}",
            floors.saturated_at_most
        );
    }
    let accuracy = evaluation.label_accuracy();
    assert!(
        accuracy >= LABEL_ACCURACY,
        "part-label accuracy {accuracy:.4} fell below its floor {LABEL_ACCURACY}\n{report}"
    );
}

// Measured when the floors were set (24 queries; 2026-12-17): predicted top-1 45.8 %, top-3
// 70.8 %, AUC 0.631, saturated 0 %, median gap 0.185; annotated top-1 37.5 %, top-3 75.0 %,
// AUC 0.733, saturated 4.2 % (1 of 24), gap 0.256; part labels 84.8 %. The floors sit about
// one query (1/24) under them. Eight shapes per category train weak models: the full
// library's figures are the quality example's (docs/algorithms.md).

/// Predicted fields (labels removed).
const PREDICTED: Floors = Floors {
    top_1: 0.41,
    top_3: 0.66,
    auc: 0.61,
    saturated_at_most: 0.05,
    median_gap: 0.16,
};

/// Annotated labels.
const LABELS: Floors = Floors {
    top_1: 0.33,
    top_3: 0.70,
    auc: 0.71,
    saturated_at_most: 0.05,
    median_gap: 0.23,
};

/// Part-label accuracy by area of the own category's predictor.
const LABEL_ACCURACY: f64 = 0.82;
