//! Learned functional spaces: what the default knowledge base holds, how well the spaces
//! tell real shapes from filled ones (leave-one-shape-out, against the hand-made boxes), and
//! that partial matching uses them.

use fame_func::obstruction::{FunctionalSpaces, SpaceKind};
use fame_func::spaces::{self, MIN_SHAPES};
use fame_func::spaces_eval::{Filling, evaluate_spaces, filled_variant};
use fame_func::{Categories, KnowledgeBase, PartialParams, Patches, ScoreOptions};
use fame_geom::Label;
use fame_graph::PartSet;

use crate::library::library;

/// The (category, label) pairs of the shipped library with enough shapes but no learned
/// space: in front of a sofa's or a bed's back rest lie the seat cushions, pillows and
/// bedding, so no region stays free in nearly all of them ([`spaces::MIN_COLUMNS`]).
const NO_SPACE: [(&str, &str); 2] = [("bed", "leaning"), ("sofa", "leaning")];

/// Shipped shapes whose own category's learned spaces their whole shape obstructs, and by
/// what (`cargo run --release -p fame-func --example spaces` lists them for the whole library,
/// with the parts that block each space).
const OBSTRUCTED: [(&str, &str); 22] = [
    (
        "bed_hospital_bed",
        "holding (pooled): the mattress and footboard beside the rails",
    ),
    (
        "bed_mezzanine_bed",
        "storage (pooled): the stair drawers inside the stairs",
    ),
    (
        "bookcase_besta_0170",
        "placement: the shelves close above the bottom",
    ),
    (
        "bookcase_besta_0172",
        "placement: boards close above one another",
    ),
    (
        "bookcase_dining_room_display",
        "holding (pooled): the low unit over the handles",
    ),
    ("box_bread_box", "storage: the bread inside it"),
    (
        "cabinet_bathroom_vanity",
        "holding: the basin over the handles",
    ),
    (
        "cabinet_bedside_cabinet",
        "holding: the body over the handles",
    ),
    (
        "cabinet_chest_of_drawers",
        "holding: the body over the handles",
    ),
    ("cabinet_cupboard", "storage: the body around the drawers"),
    (
        "cabinet_hemnes_0539",
        "placement: the next shelf close above",
    ),
    (
        "cabinet_kitchen_drawers_cabinet",
        "holding: the top over the handles",
    ),
    (
        "cabinet_wardrobe_mirror",
        "placement: the body and divider close above the shelves",
    ),
    (
        "chair_garden_lounge_chair",
        "leaning: the pillows on the back",
    ),
    (
        "shelf_vertical_shelves",
        "placement: the lower drawer on the bottom board",
    ),
    ("sofa_corner_couch", "holding: the back over the arms"),
    (
        "table_benno_0141",
        "placement: the top close above the lower shelf",
    ),
    (
        "table_liden_0921",
        "placement: the top and walls close above the lower shelf",
    ),
    (
        "table_saloon_coffee_table",
        "placement: the top and drawer above the shelf",
    ),
    (
        "table_table_with_tablecloth",
        "placement: the cloth on the top",
    ),
    ("vase_flower_box", "storage: the soil and flowers in it"),
    (
        "vase_vase_with_flowers",
        "storage: the flowers and stones in it",
    ),
];

#[test]
fn the_default_knowledge_base_has_a_space_for_every_label_with_enough_data() {
    let Some(lib) = library() else { return };
    let kb = KnowledgeBase::default_model().expect("default model");
    let mut missing = Vec::new();
    for m in &kb.models {
        for label in m.patch_labels.iter().filter(|l| spaces::has_space(l)) {
            let own = m.spaces.iter().find(|s| &s.label == label);
            // The test library holds at most 8 shapes a category: a count of at least
            // MIN_SHAPES there means the whole library has enough too.
            let with = lib
                .iter()
                .filter(|s| s.categories.first() == Some(&m.category))
                .filter(|s| s.parts.iter().any(|p| p.label.as_ref() == Some(label)))
                .count();
            match own {
                Some(s) => {
                    assert!(s.shapes >= MIN_SHAPES, "{} {label}", m.category);
                    assert!(spaces::cell_count(&s.cells) > 0, "{} {label}", m.category);
                }
                None if with >= MIN_SHAPES => {
                    missing.push((m.category.to_string(), label.to_string()));
                }
                None => {}
            }
        }
    }
    for (c, l) in &missing {
        assert!(
            NO_SPACE.contains(&(c.as_str(), l.as_str())),
            "{c} {l}: enough shapes but no learned space"
        );
    }
    let chair = kb.model("chair").expect("chair");
    for label in ["sitting", "leaning", "holding"] {
        let s = chair
            .spaces
            .iter()
            .find(|s| s.label.as_str() == label)
            .expect(label);
        assert!(!s.pooled, "{label}");
    }
}

#[test]
fn learned_spaces_tell_filled_shapes_better_than_the_boxes() {
    let Some(lib) = library() else { return };
    let eval = evaluate_spaces(lib, 6);
    println!("{}", eval.table());
    let learned = eval.summary(None, true);
    let boxes = eval.summary(None, false);
    assert!(learned.real > 100 && learned.broken > 150, "{learned:?}");
    // Floors a little under the figures measured on the test library (120 shapes);
    // `docs/algorithms.md` gives them on the whole library.
    assert!(learned.auc >= 0.85, "{learned:?}");
    assert!(learned.auc > boxes.auc + 0.05, "{learned:?} {boxes:?}");
    assert!(learned.detected >= 0.6, "{learned:?}");
    assert!(learned.false_alarms <= 0.12, "{learned:?}");
    for (label, floor) in [("sitting", 0.95), ("placement", 0.85), ("storage", 0.8)] {
        let s = eval.summary(Some(&label.parse::<Label>().unwrap()), true);
        assert!(s.auc >= floor, "{label}: {s:?}");
    }
    // Labels without a box (leaning, holding, storage) are judged at all only by the
    // learned spaces.
    for label in ["leaning", "holding"] {
        let l = label.parse::<Label>().unwrap();
        assert_eq!(eval.summary(Some(&l), false).detected, 0.0);
        assert!(eval.summary(Some(&l), true).auc > 0.6, "{label}");
    }
}

#[test]
fn shipped_shapes_are_free_under_their_own_spaces_but_the_listed_ones() {
    let Some(lib) = library() else { return };
    let kb = KnowledgeBase::default_model().expect("default model");
    let mut seen = 0;
    for shape in lib {
        let Some(m) = shape.categories.first().and_then(|c| kb.model(c.as_str())) else {
            continue;
        };
        let spaces = FunctionalSpaces::new(shape);
        let check = spaces.check(&m.patch_labels, &m.spaces);
        for v in check.verdicts(&spaces, PartSet::first_n(shape.parts.len())) {
            seen += 1;
            if v.obstructed {
                assert!(
                    OBSTRUCTED.iter().any(|(n, _)| *n == shape.name),
                    "{}: the {} space of {:?} is obstructed ({:.2})",
                    shape.name,
                    v.label,
                    v.parts,
                    v.obstruction
                );
            }
        }
    }
    assert!(seen > 100, "{seen}");
}

#[test]
fn partial_matching_refuses_a_board_across_a_library_seat() {
    let Some(lib) = library() else { return };
    let kb = KnowledgeBase::default_model().expect("default model");
    let chair = lib
        .iter()
        .find(|s| s.name == "chair_agam_0005")
        .or_else(|| {
            lib.iter()
                .find(|s| s.categories.first().is_some_and(|c| c == "chair"))
        })
        .expect("a chair");
    let spaces = FunctionalSpaces::new(chair);
    let seat = spaces
        .patches()
        .find(|p| p.label == Label::SITTING)
        .expect("a seat")
        .clone();
    let mut boarded = filled_variant(chair, &seat, Filling::BoardAcross);
    fame_func::prepare(&mut boarded, 0).expect("prepare");
    let board = boarded.parts.len() - 1;
    let params = PartialParams {
        score: ScoreOptions {
            patches: Patches::Labels,
            categories: Categories::All,
            leave_out_ancestors: false,
        },
        ..PartialParams::default()
    };
    let m = kb.partial_match(&boarded, &params).expect("partial");
    let c = m
        .categories
        .iter()
        .find(|c| c.category == "chair")
        .expect("chair");
    for s in std::iter::once(&c.best).chain(&c.best_stable) {
        assert!(!s.obstructed);
        assert!(
            !(seat.parts.iter().all(|p| s.parts.contains(p)) && s.parts.contains(&board)),
            "seat and board together: {:?}",
            s.parts
        );
    }
    // The learned space, not a box, judged it.
    let spaces = FunctionalSpaces::new(&boarded);
    let model = kb.model("chair").unwrap();
    let verdicts = spaces
        .check(&model.patch_labels, &model.spaces)
        .verdicts(&spaces, PartSet::first_n(boarded.parts.len()));
    let v = verdicts
        .iter()
        .find(|v| v.label == Label::SITTING)
        .expect("a sitting verdict");
    assert_eq!(v.kind, SpaceKind::Learned);
    assert!(v.obstructed && v.obstruction > 0.9, "{v:?}");
    assert!(!v.boxes.is_empty());
}

#[test]
fn a_bad_space_in_a_knowledge_base_file_is_refused_naming_the_field() {
    let kb = KnowledgeBase::default_model().expect("default model");
    let mut bad = kb.clone();
    let m = bad
        .models
        .iter_mut()
        .find(|m| !m.spaces.is_empty())
        .expect("a model with spaces");
    m.spaces[0].free.pop();
    let json = bad.to_json().unwrap();
    let err = KnowledgeBase::from_json(&json, std::path::Path::new("kb.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("spaces[0]"), "{err}");
    // The shipped file round-trips with its spaces.
    let again = KnowledgeBase::from_json(&kb.to_json().unwrap(), std::path::Path::new("kb.json"))
        .expect("round trip");
    assert_eq!(again, kb);
}
