//! Partial matching: the fast path against the baseline, the properties of check 3 of the
//! issue, and the functional-space obstruction test.

use fame_func::descriptor::{ShapePoints, point_descriptors, point_descriptors_all_pairs};
use fame_func::obstruction::FunctionalSpaces;
use fame_func::{KnowledgeBase, PartialParams, SubsetScorer, TrainParams, baseline};
use fame_geom::math::Vector;
use fame_geom::testutil::{box_chair, box_part, box_table};
use fame_geom::{Contact, Label, PartId, PartSupportCache, PartTransform, Shape, sample_surface};
use fame_graph::{PartSet, RelationGraph};
use proptest::prelude::*;

use crate::library::{library, trained};

#[test]
fn grid_descriptors_equal_all_pairs_bit_for_bit() {
    let Some(lib) = library() else { return };
    for shape in lib.iter().step_by(9) {
        let points = ShapePoints::from_shape(shape, None);
        let a = point_descriptors(&points);
        let b = point_descriptors_all_pairs(&points);
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits()),
                "{} point {i}: {x:?} vs {y:?}",
                shape.name
            );
        }
    }
}

#[test]
fn partial_match_equals_the_baseline_on_the_library() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let params = PartialParams {
        functional_space: false,
        ..crate::library::params()
    };
    let mut worst = 0.0f64;
    for shape in lib.iter().step_by(11) {
        let fast = kb.partial_match(shape, &params).expect("fast");
        let slow = baseline::partial_match(kb, shape, &params).expect("baseline");
        for (f, s) in fast.categories.iter().zip(&slow.categories) {
            assert_eq!(f.category, s.category);
            let d = (f.best.raw - s.best.raw).abs();
            worst = worst.max(d);
            assert!(
                d < 1e-4,
                "{} {}: {} vs {}",
                shape.name,
                f.category,
                f.best.raw,
                s.best.raw
            );
            assert_eq!(f.best_stable.is_some(), s.best_stable.is_some());
            if let (Some(a), Some(b)) = (&f.best_stable, &s.best_stable) {
                assert!(
                    (a.raw - b.raw).abs() < 1e-4,
                    "{} {}",
                    shape.name,
                    f.category
                );
            }
        }
        assert!((fast.plausibility - slow.plausibility).abs() < 1e-4);
        assert_eq!(fast.multi_functionality, slow.multi_functionality);
    }
    println!("largest best-subset raw-score difference to the baseline: {worst:e}");
}

/// The best subset by brute force over every connected subset (the whole shape included), with the
/// validity rules of `partial_match`: `(best raw, best stable raw)`, unobstructed only.
fn exhaustive(
    kb: &KnowledgeBase,
    shape: &Shape,
    params: &PartialParams,
) -> Vec<(Option<f64>, Option<f64>)> {
    let graph = RelationGraph::from_shape(shape).expect("graph");
    let scorer = SubsetScorer::new(kb, shape).expect("scorer");
    let support = PartSupportCache::new(shape, &params.stability);
    let spaces = FunctionalSpaces::new(shape);
    let ids: Vec<PartId> = shape.part_ids().collect();
    let n = shape.parts.len();
    let mut out = vec![(None::<f64>, None::<f64>); kb.models.len()];
    for mask in 1u32..(1 << n) {
        let set = PartSet::from_indices((0..n).filter(|i| mask >> i & 1 == 1));
        let whole = set.len() == n;
        if !graph.is_connected(&set) || (!whole && set.len() < params.min_parts) {
            continue;
        }
        let parts: Vec<usize> = set.iter().collect();
        let sid: Vec<PartId> = parts.iter().map(|&i| ids[i]).collect();
        let stable = support.stability_of(&sid).stable;
        for (c, (o, m)) in out.iter_mut().zip(&kb.models).enumerate() {
            if params.functional_space
                && spaces
                    .check(&m.patch_labels, &m.spaces)
                    .is_obstructed(&spaces, set)
            {
                continue;
            }
            let r = scorer.raw_score(c, &parts);
            o.0 = Some(o.0.map_or(r, |b: f64| b.max(r)));
            if stable {
                o.1 = Some(o.1.map_or(r, |b: f64| b.max(r)));
            }
        }
    }
    out
}

#[test]
fn wide_beam_equals_exhaustive_search_up_to_10_parts() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let mut checked = 0;
    let mut largest = 0;
    for shape in lib.iter().filter(|s| s.parts.len() <= 10).step_by(5) {
        let graph = RelationGraph::from_shape(shape).expect("graph");
        if !graph.is_connected(&graph.parts()) {
            // The reverse search cannot reach the connected subsets of a split shape.
            continue;
        }
        let n = shape.parts.len();
        let params = PartialParams {
            beam_width: 1 << n,
            ..crate::library::params()
        };
        let m = kb.partial_match(shape, &params).expect("partial match");
        let brute = exhaustive(kb, shape, &params);
        for (c, (best, best_stable)) in m.categories.iter().zip(&brute) {
            if let Some(b) = best {
                assert!(!c.best.obstructed);
                assert!(
                    (c.best.raw - b).abs() < 1e-12,
                    "{} {}",
                    shape.name,
                    c.category
                );
            } else {
                assert!(c.best.obstructed, "{} {}", shape.name, c.category);
            }
            let fast = c.best_stable.as_ref().map(|s| s.raw);
            assert_eq!(
                fast.is_some(),
                best_stable.is_some(),
                "{} {}",
                shape.name,
                c.category
            );
            if let (Some(a), Some(b)) = (fast, best_stable) {
                assert!((a - b).abs() < 1e-12, "{} {}", shape.name, c.category);
            }
        }
        checked += 1;
        largest = largest.max(n);
    }
    println!("{checked} shapes checked, up to {largest} parts");
    assert!(checked >= 5);
}

#[test]
fn removing_a_part_from_the_best_subset_never_scores_above_it() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    // Without the functional-space rule the best subset is the best of its level, so the
    // beam expands it and every child is scored.
    let params = PartialParams {
        functional_space: false,
        ..crate::library::params()
    };
    let mut checked = 0;
    for shape in lib.iter().step_by(7) {
        let graph = RelationGraph::from_shape(shape).expect("graph");
        let scorer = SubsetScorer::new(kb, shape).expect("scorer");
        let m = kb.partial_match(shape, &params).expect("partial match");
        for (c, cat) in m.categories.iter().enumerate() {
            let best = PartSet::from_indices(cat.best.parts.iter().copied());
            for a in best.iter() {
                let mut child = best;
                child.remove(a);
                if child.len() < params.min_parts || !graph.is_connected(&child) {
                    continue;
                }
                let parts: Vec<usize> = child.iter().collect();
                let r = scorer.raw_score(c, &parts);
                assert!(
                    r <= cat.best.raw + 1e-12,
                    "{} {}: removing {a} gives {r} > {}",
                    shape.name,
                    cat.category,
                    cat.best.raw
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
}

/// A part floated free (moved up by 20 % of the diagonal, its contacts gone, as a re-import
/// would find them) splits the relation graph: no category's best match may then use it, since
/// only connected subsets count and the rest of the shape is one removal away.
#[test]
fn a_floating_part_never_belongs_to_the_best_match() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let mut checked = 0;
    for shape in lib.iter().filter(|s| s.parts.len() >= 3).step_by(7) {
        let Some(largest) = shape
            .parts
            .iter()
            .max_by(|a, b| a.mesh.area().total_cmp(&b.mesh.area()))
            .map(|p| p.id)
        else {
            continue;
        };
        let mut floated = shape.clone();
        let lift = PartTransform::from_translation(Vector::new(0.0, 0.0, 0.2 * shape.diagonal()));
        if let Some(p) = floated.part_mut(largest) {
            p.transform(&lift);
        }
        floated.contacts.retain(|c| !c.parts.contains(&largest));
        let graph = RelationGraph::from_shape(&floated).expect("graph");
        let index = floated.part_index(largest).expect("the floated part");
        let mut rest = graph.parts();
        rest.remove(index);
        if !graph.is_connected(&rest) {
            continue; // the part held the shape together: nothing connected is one step away
        }
        let m = kb
            .partial_match(&floated, &crate::library::params())
            .expect("partial match");
        for c in &m.categories {
            assert!(
                !c.best.parts.contains(&index),
                "{}: {} matched with the floating part",
                shape.name,
                c.category
            );
        }
        checked += 1;
    }
    println!("{checked} shapes checked");
    assert!(checked >= 5, "{checked}");
}

/// How far a raw score may move under translation and uniform scale. The descriptors live in
/// a unit frame and every step after it is continuous in the sample positions (linear
/// histogram binning, kernel-weighted neighbourhoods, the quadric curvature fit, the soft ray
/// tube), so float rounding moves scores by rounding-sized amounts: 5.2e-5 at worst over 3,000
/// random shapes and transforms of the library. (The bound was 5e-3 when hard bin edges let a
/// flat surface's curvature, which sits on an edge, fall either side of it.)
pub(crate) const INVARIANCE_TOLERANCE: f64 = 5e-4;

/// Translation and uniform scale leave every score within [`INVARIANCE_TOLERANCE`].
pub(crate) fn check_invariance(kb: &KnowledgeBase, shape: &Shape, scale: f32, t: [f32; 3]) {
    let mut moved = shape.clone();
    moved.transform(&PartTransform {
        scale: Vector::splat(scale),
        translation: Vector::from_array(t),
    });
    let a = kb
        .scores(shape, &crate::library::all_labels())
        .expect("scores");
    let b = kb
        .scores(&moved, &crate::library::all_labels())
        .expect("scores");
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.raw - y.raw).abs() < INVARIANCE_TOLERANCE,
            "{} {} scale {scale} t {t:?}: {} vs {}",
            shape.name,
            x.category,
            x.raw,
            y.raw
        );
    }
    // A beam of width 2 can take another path at a near tie, so the search result is compared
    // with a beam wide enough to visit every reachable subset: a maximum of invariant scores.
    // The functional-space rule is off: a rounding may move a box edge across a triangle.
    let params = PartialParams {
        beam_width: 1 << shape.parts.len(),
        functional_space: false,
        ..crate::library::params()
    };
    let pa = kb.partial_match(shape, &params).expect("partial");
    let pb = kb.partial_match(&moved, &params).expect("partial");
    for (x, y) in pa.categories.iter().zip(&pb.categories) {
        assert!(
            (x.best.raw - y.best.raw).abs() < INVARIANCE_TOLERANCE,
            "{} {} scale {scale} t {t:?}: best {} vs {}",
            shape.name,
            x.category,
            x.best.raw,
            y.best.raw
        );
    }
    // And the subset the default search picks scores the same on the moved shape.
    let m = kb
        .partial_match(shape, &crate::library::params())
        .expect("partial");
    let scorer = SubsetScorer::new(kb, &moved).expect("scorer");
    for (c, cat) in m.categories.iter().enumerate() {
        let r = scorer.raw_score(c, &cat.best.parts);
        assert!(
            (r - cat.best.raw).abs() < INVARIANCE_TOLERANCE,
            "{} {}",
            shape.name,
            cat.category
        );
    }
}

/// The same with fields each model of the shipped knowledge base predicts on the shape, within
/// [`INVARIANCE_TOLERANCE`]: the network is a continuous function of its inputs and no
/// descriptor column jumps (column 12's ray is soft at its start as at its wall), so predicted
/// fields move by rounding-sized amounts too. (The bound was 5e-3 while a sample at the ray's
/// start plane could flip between a hit at distance 0 and a miss: 1.5e-3 on the cabinet of
/// `regression::recorded_predicted_invariance_cases_hold`.)
pub(crate) fn check_predicted_invariance(
    kb: &KnowledgeBase,
    shape: &Shape,
    scale: f32,
    t: [f32; 3],
) {
    let mut moved = shape.clone();
    moved.transform(&PartTransform {
        scale: Vector::splat(scale),
        translation: Vector::from_array(t),
    });
    let options = fame_func::ScoreOptions {
        patches: fame_func::Patches::Predicted,
        ..crate::library::all_labels()
    };
    let a = kb.scores(shape, &options).expect("scores");
    let b = kb.scores(&moved, &options).expect("scores");
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.source, fame_func::FieldSource::Predicted);
        assert!(
            (x.raw - y.raw).abs() < INVARIANCE_TOLERANCE,
            "{} {} scale {scale} t {t:?}: {} vs {}",
            shape.name,
            x.category,
            x.raw,
            y.raw
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn predicted_scores_are_invariant_to_translation_and_uniform_scale(
        pick in 0usize..1000,
        scale in 0.25f32..4.0,
        tx in -3.0f32..3.0,
        ty in -3.0f32..3.0,
        tz in 0.0f32..2.0,
    ) {
        let Some(lib) = library() else { return Ok(()) };
        let shape = &lib[pick % lib.len()];
        check_predicted_invariance(crate::library::default_kb(), shape, scale, [tx, ty, tz]);
    }


    #[test]
    fn scores_are_invariant_to_translation_and_uniform_scale(
        pick in 0usize..1000,
        scale in 0.25f32..4.0,
        tx in -3.0f32..3.0,
        ty in -3.0f32..3.0,
        tz in 0.0f32..2.0,
    ) {
        let Some((kb, _)) = trained() else { return Ok(()) };
        let Some(lib) = library() else { return Ok(()) };
        let small: Vec<&Shape> = lib.iter().filter(|s| s.parts.len() <= 8).collect();
        let shape = small[pick % small.len()];
        check_invariance(kb, shape, scale, [tx, ty, tz]);
    }
}

/// A box chair with a plank lying on its seat, under the back rest.
fn covered_chair() -> Shape {
    let mut shape = box_chair();
    let lid = box_part(9, "lid", [0.0, 0.0, 0.55], [0.5, 0.44, 0.6], None);
    shape.parts.push(lid);
    shape.contacts.push(Contact::new(
        Vector::new(0.25, 0.45, 0.575),
        PartId(1),
        PartId(9),
    ));
    shape
}

#[test]
fn a_plank_over_the_seat_obstructs_the_sitting_space() {
    let open = box_chair();
    let spaces = FunctionalSpaces::new(&open);
    let all = PartSet::first_n(open.parts.len());
    assert_eq!(spaces.spaces().count(), 1, "one sitting space");
    assert!(!spaces.is_obstructed(all, None));
    let covered = covered_chair();
    let spaces = FunctionalSpaces::new(&covered);
    let all = PartSet::first_n(covered.parts.len());
    assert!(spaces.coverage(0, all) > 0.9);
    assert!(spaces.is_obstructed(all, Some(&[fame_geom::Label::SITTING])));
    // Only the labels of the category count; without the lid or the seat nothing is covered.
    assert!(!spaces.is_obstructed(all, Some(&[fame_geom::Label::PLACEMENT])));
    let mut no_lid = all;
    no_lid.remove(covered.parts.len() - 1);
    assert!(!spaces.is_obstructed(no_lid, None));
    let mut no_seat = all;
    no_seat.remove(0);
    assert!(!spaces.is_obstructed(no_seat, None));
    // A table's top is free; the box scales with the shape.
    let table = box_table();
    let spaces = FunctionalSpaces::new(&table);
    let (_, label, region) = spaces.spaces().next().expect("placement space");
    assert_eq!(label, &Label::PLACEMENT);
    assert!(region.min.z > 0.7 && region.max.z < 0.9);
}

#[test]
fn partial_match_refuses_subsets_with_an_obstructed_seat() {
    let mut shapes = Vec::new();
    for (i, base) in [box_chair(), box_chair(), box_table(), box_table()]
        .into_iter()
        .enumerate()
    {
        let mut s = base;
        if i % 2 == 1 {
            s.transform(&PartTransform {
                scale: Vector::new(1.2, 0.9, 1.1),
                translation: Vector::ZERO,
            });
        }
        sample_surface(&mut s, 400, i as u64);
        shapes.push(s);
    }
    let (kb, _) = KnowledgeBase::train(&shapes, &TrainParams::default()).expect("train");
    let mut covered = covered_chair();
    sample_surface(&mut covered, 440, 7);
    let lid = covered.parts.len() - 1;
    let m = kb
        .partial_match(&covered, &crate::library::params())
        .expect("partial");
    let chair = m
        .categories
        .iter()
        .find(|c| c.category == "chair")
        .expect("chair");
    for s in std::iter::once(&chair.best).chain(&chair.best_stable) {
        assert!(!s.obstructed);
        assert!(
            !(s.parts.contains(&0) && s.parts.contains(&lid)),
            "seat and lid together: {:?}",
            s.parts
        );
    }
    let off = kb
        .partial_match(
            &covered,
            &PartialParams {
                functional_space: false,
                ..crate::library::params()
            },
        )
        .expect("partial");
    let chair_off = off
        .categories
        .iter()
        .find(|c| c.category == "chair")
        .expect("chair");
    assert!(chair_off.best.raw >= chair.best.raw);
}

#[test]
fn no_shipped_shape_has_an_obstructed_functional_space() {
    let Some(lib) = library() else { return };
    let mut bad = Vec::new();
    for shape in lib {
        let spaces = FunctionalSpaces::new(shape);
        let all = PartSet::first_n(shape.parts.len());
        for (k, (part, label, _)) in spaces.spaces().enumerate() {
            let c = spaces.coverage(k, all);
            if c > fame_func::obstruction::OBSTRUCTED_FRACTION {
                bad.push(format!("{} part {part} ({label}): {c:.2}", shape.name));
            }
        }
    }
    assert!(bad.is_empty(), "obstructed: {bad:#?}");
}
