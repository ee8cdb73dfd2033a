//! The per-point patch predictor, part labels from weight fields, leave-one-out training and
//! the added normalisations.

use fame_func::predict::{LabelRule, part_labels};
use fame_func::{
    FieldSource, FunctionalityModel, KnowledgeBase, Normalisation, TrainParams, TrainingSet,
    fit_logistic,
};
use fame_geom::math::Vector;
use fame_geom::testutil::{box_chair, box_table};
use fame_geom::{PartTransform, Shape, sample_surface};

/// Three chairs and three tables, stretched differently, sampled with different seeds.
fn fixtures() -> Vec<Shape> {
    let mut shapes = Vec::new();
    for (i, base) in [
        box_chair(),
        box_chair(),
        box_chair(),
        box_table(),
        box_table(),
        box_table(),
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = base;
        s.name = format!("{}_{i}", s.name);
        let f = 1.0 + 0.1 * (i % 3) as f32;
        s.transform(&PartTransform {
            scale: Vector::new(f, 2.0 - f, 1.0 + 0.05 * i as f32),
            translation: Vector::ZERO,
        });
        sample_surface(&mut s, 600, 40 + i as u64);
        shapes.push(s);
    }
    shapes
}

/// The fraction of the area whose label `labels` gets right.
fn area_accuracy(shape: &Shape, labels: &[Option<fame_geom::Label>]) -> f64 {
    let (mut hit, mut all) = (0.0, 0.0);
    for (p, l) in shape.parts.iter().zip(labels) {
        let a = f64::from(p.mesh.area());
        all += a;
        if *l == p.label {
            hit += a;
        }
    }
    hit / all
}

#[test]
fn predicted_part_labels_match_the_annotation_of_a_held_out_shape() {
    let shapes = fixtures();
    let set = TrainingSet::new(&shapes);
    for held_out in [0, 3] {
        let (kb, _) = set
            .train(&TrainParams::default(), Some(held_out))
            .expect("train");
        let shape = &shapes[held_out];
        let cat = shape.categories[0].as_str();
        let model = kb.model(cat).expect("own model");
        assert!(!model.training_names.contains(&shape.name));
        let labels = model.predict_part_labels(shape);
        assert_eq!(labels.len(), shape.parts.len());
        let acc = area_accuracy(shape, &labels);
        assert!(acc >= 0.8, "{}: {acc} ({labels:?})", shape.name);
        // Predicted fields are per patch, per sample, in [0, 1].
        let fields = model.predict_weight_fields(shape);
        let n: usize = shape.parts.iter().map(|p| p.samples.len()).sum();
        assert_eq!(fields.len(), model.patch_labels.len());
        assert!(
            fields
                .iter()
                .all(|f| f.len() == n && f.iter().all(|v| (0.0..=1.0).contains(v)))
        );
    }
}

#[test]
fn unlabelled_shapes_are_scored_with_predicted_fields() {
    let shapes = fixtures();
    let set = TrainingSet::new(&shapes);
    let (kb, _) = set.train(&TrainParams::default(), Some(0)).expect("train");
    let mut bare = shapes[0].clone();
    bare.parts.iter_mut().for_each(|p| p.label = None);
    // Without labels or fields every patch is empty: the chair is far from every chair.
    let before = kb
        .scores(&bare, &crate::library::all_labels())
        .expect("scores");
    kb.predict_fields(&mut bare);
    assert!(bare.validate().is_ok());
    let after = kb
        .scores(&bare, &crate::library::all_labels())
        .expect("scores");
    let labelled = kb
        .scores(&shapes[0], &crate::library::all_labels())
        .expect("scores");
    let chair = |v: &[fame_func::CategoryScore]| {
        v.iter().find(|s| s.category == "chair").expect("chair").raw
    };
    assert!(chair(&after) > chair(&before), "{after:?} vs {before:?}");
    assert!(
        (chair(&after) - chair(&labelled)).abs() < 0.05,
        "{} vs {}",
        chair(&after),
        chair(&labelled)
    );
    let table = after.iter().find(|s| s.category == "table").expect("table");
    assert!(chair(&after) > table.raw);
    // kb.predict_part_labels names the model and refuses unknown categories.
    assert!(kb.predict_part_labels(&bare, "chair").is_ok());
    assert!(kb.predict_part_labels(&bare, "vase").is_err());
}

#[test]
fn the_paper_rule_leaves_low_weight_parts_unlabelled() {
    let mut shape = box_table();
    sample_surface(&mut shape, 500, 3);
    let n: usize = shape.parts.iter().map(|p| p.samples.len()).sum();
    let top = shape.parts[0].samples.len();
    // Patch 0 ("placement") on the top only; patch 1 ("support") at 0.4 on the legs.
    let f0: Vec<f32> = (0..n).map(|i| if i < top { 1.0 } else { 0.0 }).collect();
    let f1: Vec<f32> = (0..n).map(|i| if i < top { 0.0 } else { 0.4 }).collect();
    let labels = [fame_geom::Label::PLACEMENT, fame_geom::Label::SUPPORT];
    let got = part_labels(
        &shape,
        &[f0.clone(), f1.clone()],
        &labels,
        LabelRule::PartMean,
    );
    assert_eq!(got[0], Some(fame_geom::Label::PLACEMENT));
    assert!(got[1..].iter().all(Option::is_none), "{got:?}");
    // The argmax rule: on the legs "no patch" has weight 0.6 against 0.4, and wins...
    let got = part_labels(&shape, &[f0.clone(), f1], &labels, LabelRule::PartArgmax);
    assert!(got[1..].iter().all(Option::is_none), "{got:?}");
    // ... until the support weight is the larger.
    let f1: Vec<f32> = (0..n).map(|i| if i < top { 0.0 } else { 0.6 }).collect();
    let got = part_labels(
        &shape,
        &[f0.clone(), f1.clone()],
        &labels,
        LabelRule::PartArgmax,
    );
    assert!(
        got[1..]
            .iter()
            .all(|l| *l == Some(fame_geom::Label::SUPPORT)),
        "{got:?}"
    );
    // Over the whole shape, each of four legs holds a quarter of the support weight.
    let got = part_labels(&shape, &[f0, f1], &labels, LabelRule::ShapeSum);
    assert_eq!(got[0], Some(fame_geom::Label::PLACEMENT));
    assert!(got[1..].iter().all(Option::is_none), "{got:?}");
}

#[test]
fn training_set_matches_knowledge_base_train_and_leaves_shapes_out() {
    let shapes = fixtures();
    let params = TrainParams::default();
    let (a, ra) = KnowledgeBase::train(&shapes, &params).expect("train");
    let set = TrainingSet::new(&shapes);
    let (b, rb) = set.train(&params, None).expect("train");
    assert_eq!(a.to_json().expect("json"), b.to_json().expect("json"));
    assert_eq!(ra, rb);
    let (c, _) = set.train(&params, Some(4)).expect("train");
    let table = c.model("table").expect("table");
    assert_eq!(table.training_names.len(), 2);
    assert_eq!(table.labelled.out_scores.len(), 3);
    assert_eq!(
        c.model("chair").expect("chair").labelled.out_scores.len(),
        2
    );
    // Bad parameters are refused.
    let bad = TrainParams {
        k: 0,
        ..TrainParams::default()
    };
    assert!(set.train(&bad, None).is_err());
}

#[test]
fn logistic_calibration_is_monotone_and_finite_on_separable_scores() {
    let ins = [0.90, 0.92, 0.95];
    let outs = [0.60, 0.70, 0.75, 0.80, 0.85];
    let [a, b] = fit_logistic(&ins, &outs);
    assert!(a.is_finite() && b.is_finite() && b > 0.0, "{a} {b}");
    let p = |s: f64| 1.0 / (1.0 + (-(a + b * s)).exp());
    assert!(p(0.95) > 0.5 && p(0.6) < 0.5);
    assert_eq!(fit_logistic(&[], &outs), [0.0, 0.0]);
}

#[test]
fn every_normalisation_is_bounded_and_monotone_on_a_trained_model() {
    let shapes = fixtures();
    let (kb, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("train");
    for norm in Normalisation::ALL {
        let mut m = kb.models[0].clone();
        m.normalisation = norm;
        let mut last = f64::NEG_INFINITY;
        for k in 0..=50 {
            let s = 0.5 + f64::from(k) / 100.0;
            let p = m.normalise(s, FieldSource::Labels);
            assert!((0.0..=1.0).contains(&p), "{norm:?} {s} -> {p}");
            let floor = norm == Normalisation::BetaProduct && p == 0.01;
            assert!(floor || p >= last - 1e-9, "{norm:?} {s}: {p} < {last}");
            if !floor {
                last = p;
            }
        }
    }
}
