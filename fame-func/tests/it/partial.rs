//! Partial matching: the decomposed subset scorer and the reverse beam search.

use fame_func::{PartialParams, SubsetScorer};
use fame_graph::{PartSet, RelationGraph};

use crate::library::{library, trained};

#[test]
fn scorer_on_all_parts_equals_whole_shape_scores() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    for shape in lib.iter().step_by(17) {
        let scorer = SubsetScorer::new(kb, shape).expect("scorer");
        let all: Vec<usize> = (0..shape.parts.len()).collect();
        let a = scorer.raw_scores(&all);
        let b = kb
            .scores(shape, &crate::library::all_labels())
            .expect("scores");
        for (x, y) in a.iter().zip(&b) {
            // Equal up to the summation order of the per-part sums.
            assert!(
                (x - y.raw).abs() < 1e-7,
                "{} {}: {x} vs {}",
                shape.name,
                y.category,
                y.raw
            );
        }
    }
}

#[test]
fn wide_beam_equals_exhaustive_search() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let mut checked = 0;
    for shape in lib
        .iter()
        .filter(|s| (4..=7).contains(&s.parts.len()))
        .take(3)
    {
        let graph = RelationGraph::from_shape(shape).expect("graph");
        let scorer = SubsetScorer::new(kb, shape).expect("scorer");
        let n = shape.parts.len();
        let mut best = vec![f64::NEG_INFINITY; kb.models.len()];
        for mask in 1u32..(1 << n) {
            let set = PartSet::from_indices((0..n).filter(|i| mask >> i & 1 == 1));
            if set.len() < 2 || !graph.is_connected(&set) {
                continue;
            }
            let parts: Vec<usize> = set.iter().collect();
            for (b, r) in best.iter_mut().zip(scorer.raw_scores(&parts)) {
                *b = b.max(r);
            }
        }
        // The brute force above scores every subset: so does the search without the
        // functional-space rule (`partial_props` checks the search with it).
        let params = PartialParams {
            beam_width: 1 << n,
            functional_space: false,
            ..crate::library::params()
        };
        let m = kb.partial_match(shape, &params).expect("partial match");
        for (c, b) in m.categories.iter().zip(&best) {
            assert!(
                (c.best.raw - b).abs() < 1e-12,
                "{} {}: {} vs {b}",
                shape.name,
                c.category,
                c.best.raw
            );
        }
        checked += 1;
    }
    assert!(checked > 0);
}

#[test]
fn beam_search_never_reports_less_than_the_whole_shape() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    let shape = lib
        .iter()
        .find(|s| s.name.starts_with("chair") && s.parts.len() >= 6)
        .expect("chair");
    let t = std::time::Instant::now();
    let m = kb
        .partial_match(shape, &crate::library::params())
        .expect("partial match");
    let dt = t.elapsed();
    let whole = kb
        .scores(shape, &crate::library::all_labels())
        .expect("scores");
    for (c, w) in m.categories.iter().zip(&whole) {
        // The scorer sums per-part histograms, `scores` per point: equal up to the summation
        // order (the module docs of `partial` say about 1e-9).
        assert!(
            c.best.raw >= w.raw - 1e-9,
            "{} {}: {} vs {}",
            shape.name,
            c.category,
            c.best.raw,
            w.raw
        );
        if let Some(s) = &c.best_stable {
            assert!(s.stable && s.raw <= c.best.raw);
        }
    }
    let judged = m
        .categories
        .iter()
        .map(|c| c.judged().normalised)
        .fold(0.0, f64::max);
    assert_eq!(m.plausibility, judged);
    println!(
        "{} ({} parts): plausibility {:.3}, multi-functionality {}, {} subsets scored in {dt:.1?}",
        shape.name,
        shape.parts.len(),
        m.plausibility,
        m.multi_functionality,
        m.subsets_scored
    );
    for c in &m.categories {
        let j = c.judged();
        println!(
            "  {:<14} raw {:.3} norm {:.3} parts {:?}",
            c.category, j.raw, j.normalised, j.parts
        );
    }
}

/// The subsets the simplified matching should score: the whole shape, then the connected
/// pieces of each group, without repeats.
fn connected_pieces(shape: &fame_geom::Shape, groups: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let graph = RelationGraph::from_shape(shape).expect("graph");
    let mut out: Vec<Vec<usize>> = vec![(0..shape.parts.len()).collect()];
    for group in groups {
        for piece in graph.components(&PartSet::from_indices(group.iter().copied())) {
            let piece: Vec<usize> = piece.iter().collect();
            if !out.contains(&piece) {
                out.push(piece);
            }
        }
    }
    out
}

/// Each category's best is the best raw score among `candidates`, and one of them.
fn best_among(
    kb: &fame_func::KnowledgeBase,
    shape: &fame_geom::Shape,
    m: &fame_func::PartialMatch,
    candidates: &[Vec<usize>],
) {
    assert_eq!(m.subsets_scored, candidates.len());
    let scorer = SubsetScorer::new(kb, shape).expect("scorer");
    let raws: Vec<Vec<f64>> = candidates.iter().map(|c| scorer.raw_scores(c)).collect();
    for (k, c) in m.categories.iter().enumerate() {
        let best = raws.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c.best.raw, best, "{}", c.category);
        assert!(candidates.contains(&c.best.parts));
    }
}

#[test]
fn simplified_match_scores_whole_shape_and_connected_origin_groups() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    // A two-origin "offspring": a chair whose first three parts claim another parent.
    let mut shape = lib
        .iter()
        .find(|s| s.name.starts_with("chair") && s.parts.len() >= 6)
        .expect("chair")
        .clone();
    for (i, p) in shape.parts.iter_mut().enumerate() {
        p.origin = Some(if i < 3 { "parent_a" } else { "parent_b" }.to_string());
    }
    let m = kb
        .simplified_match(&shape, &crate::library::params())
        .expect("simplified");
    let n = shape.parts.len();
    let candidates = connected_pieces(&shape, &[(0..3).collect(), (3..n).collect()]);
    assert!(candidates.len() >= 3);
    best_among(kb, &shape, &m, &candidates);
}

#[test]
fn simplified_match_by_parents_scores_whole_shape_and_each_parents_connected_parts() {
    let Some((kb, _)) = trained() else { return };
    let Some(lib) = library() else { return };
    // Ancestors say three (or more) origins; the crossover says which parts came in. The
    // parents' split wins, and each parent's parts are scored as connected pieces.
    let mut shape = lib
        .iter()
        .find(|s| s.name.starts_with("chair") && s.parts.len() >= 6)
        .expect("chair")
        .clone();
    let n = shape.parts.len();
    for (i, p) in shape.parts.iter_mut().enumerate() {
        p.origin = Some(format!("ancestor_{}", i % 3));
    }
    let incoming: Vec<fame_geom::PartId> = shape.parts[n - 2..].iter().map(|p| p.id).collect();
    let m = kb
        .simplified_match_parents(&shape, &incoming, &crate::library::params())
        .expect("simplified");
    let candidates = connected_pieces(&shape, &[(0..n - 2).collect(), (n - 2..n).collect()]);
    best_among(kb, &shape, &m, &candidates);
    let graph = RelationGraph::from_shape(&shape).unwrap();
    for c in &m.categories {
        assert!(graph.is_connected(&PartSet::from_indices(c.best.parts.iter().copied())));
    }
    // No donor parts: the whole shape and the receiver's pieces (the whole again, once).
    let alone = kb
        .simplified_match_parents(&shape, &[], &crate::library::params())
        .unwrap();
    assert_eq!(
        alone.subsets_scored,
        connected_pieces(&shape, &[(0..n).collect()]).len()
    );
}
