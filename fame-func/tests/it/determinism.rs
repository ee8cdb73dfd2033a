//! Training is deterministic and the JSON form round-trips (what a committed, reproducible
//! default knowledge base needs).

use fame_func::{KnowledgeBase, TrainParams};
use fame_geom::math::Vector;
use fame_geom::testutil::{box_cart, box_chair, box_table};
use fame_geom::{PartTransform, Shape, sample_surface};

fn fixtures() -> Vec<Shape> {
    let mut shapes = Vec::new();
    for (i, base) in [
        box_chair(),
        box_chair(),
        box_table(),
        box_table(),
        box_cart(),
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = base;
        if i % 2 == 1 {
            s.transform(&PartTransform {
                scale: Vector::new(1.1, 0.8, 1.2),
                translation: Vector::ZERO,
            });
        }
        sample_surface(&mut s, 500, 10 + i as u64);
        shapes.push(s);
    }
    shapes
}

#[test]
fn training_twice_gives_identical_json() {
    let shapes = fixtures();
    let (a, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("train");
    let (b, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("train");
    assert_eq!(a.to_json().expect("json"), b.to_json().expect("json"));
    // The cart's category has one shape: no model, but it is an out-of-category example.
    assert_eq!(a.models.len(), 2);
    assert!(a.models.iter().all(|m| m.labelled.out_scores.len() == 3));
}

#[test]
fn json_round_trip_is_exact() {
    let shapes = fixtures();
    let (kb, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("train");
    let json = kb.to_json().expect("json");
    let back = KnowledgeBase::from_json(&json, std::path::Path::new("kb.json")).expect("parse");
    assert!(
        back == kb,
        "the parsed knowledge base differs from the saved one"
    );
    assert_eq!(back.to_json().expect("json"), json);
}

#[test]
fn malformed_json_names_the_file_and_position() {
    let err = KnowledgeBase::from_json("{\"models\": [", std::path::Path::new("x/kb.json"))
        .expect_err("truncated JSON");
    let msg = err.to_string();
    assert!(msg.starts_with("x/kb.json: line 1 column"), "{msg}");
}
