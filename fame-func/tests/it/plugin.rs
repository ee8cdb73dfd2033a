//! A functionality model of a program's own, plugged in through the `FunctionalityModel`
//! trait: partial matching runs with it, alone and beside the shipped models.

use std::sync::atomic::{AtomicUsize, Ordering};

use fame_func::{
    Category, FieldSource, FuncError, FunctionalityModel, KnowledgeBase, Label, ModelSet, PartSet,
    PartialParams, Query, Result, SubsetMode, SubsetScores,
};
use fame_geom::testutil;

/// "A chair's seat is at about 45 % of its height": minus the distance of the seat's mean
/// height from 45 % of the subset's height (z up). Counts the subsets it is asked about.
struct SeatHeight {
    category: Category,
    asked: AtomicUsize,
    fail: bool,
}

impl SeatHeight {
    fn new(fail: bool) -> Self {
        SeatHeight {
            category: Category::CHAIR,
            asked: AtomicUsize::new(0),
            fail,
        }
    }
}

struct SeatSubsets<'q> {
    model: &'q SeatHeight,
    query: &'q Query<'q>,
    source: FieldSource,
}

impl SubsetScores for SeatSubsets<'_> {
    fn source(&self) -> FieldSource {
        self.source
    }

    fn patches_missing(&self) -> bool {
        !self
            .query
            .shape()
            .parts
            .iter()
            .any(|p| p.label == Some(Label::SITTING))
    }

    fn raw(&mut self, parts: PartSet) -> Result<f64> {
        self.model.asked.fetch_add(1, Ordering::Relaxed);
        if self.model.fail {
            return Err(FuncError::model(
                &self.model.category,
                std::io::Error::other("the seat network is not loaded"),
            ));
        }
        let shape = self.query.shape();
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut seat, mut n) = (0.0f32, 0usize);
        for p in parts.iter() {
            for s in &shape.parts[p].samples {
                lo = lo.min(s.position.z);
                hi = hi.max(s.position.z);
                if shape.parts[p].label == Some(Label::SITTING) {
                    seat += s.position.z;
                    n += 1;
                }
            }
        }
        if n == 0 || hi <= lo {
            return Ok(-1.0);
        }
        let h = (seat / n as f32 - lo) / (hi - lo);
        Ok(-f64::from((h - 0.45).abs()))
    }
}

impl FunctionalityModel for SeatHeight {
    fn category(&self) -> &Category {
        &self.category
    }

    fn patch_labels(&self) -> &[Label] {
        std::slice::from_ref(&Label::SITTING)
    }

    fn subsets<'q>(
        &'q self,
        query: &'q Query<'q>,
        _mode: SubsetMode,
    ) -> Result<Box<dyn SubsetScores + 'q>> {
        Ok(Box::new(SeatSubsets {
            model: self,
            query,
            source: query.source(),
        }))
    }

    fn normalise(&self, raw: f64, _source: FieldSource) -> f64 {
        (1.0 + 2.0 * raw).clamp(0.0, 1.0)
    }
}

fn chair() -> fame_geom::Shape {
    let mut chair = testutil::box_chair();
    fame_func::prepare(&mut chair, 1).expect("prepared");
    chair
}

#[test]
fn partial_matching_runs_with_a_model_of_ones_own() {
    let model = SeatHeight::new(false);
    let set = ModelSet::from_models([&model as &dyn FunctionalityModel]);
    let chair = chair();
    let m = set
        .partial_match(&chair, &PartialParams::default())
        .expect("matched");
    assert_eq!(m.categories.len(), 1);
    let c = &m.categories[0];
    assert_eq!(c.category, Category::CHAIR);
    assert!(c.relevant);
    // The box chair's seat is at 0.4-0.45 of 0.9: h = 0.47, raw = -0.02.
    let whole = model_raw(&chair);
    assert!((whole + 0.025).abs() < 0.02, "{whole}");
    assert!(c.best.raw >= whole, "{c:?}");
    assert_eq!(
        c.judged().normalised,
        model.normalise(c.judged().raw, c.source)
    );
    assert_eq!(m.plausibility, c.score);
    assert!(m.plausibility > 0.8, "{m:?}");
    // The search asked the model about the whole shape and every subset it visited.
    assert!(
        model.asked.load(Ordering::Relaxed) >= m.subsets_scored,
        "{m:?}"
    );
    assert!(m.subsets_scored > 1);

    // The simplified matching too.
    let s = set
        .simplified_match(&chair, &PartialParams::default())
        .expect("simplified");
    assert_eq!(s.categories[0].category, Category::CHAIR);
}

fn model_raw(shape: &fame_geom::Shape) -> f64 {
    let model = SeatHeight::new(false);
    let set = ModelSet::from_models([&model as &dyn FunctionalityModel]);
    let scores = set
        .scores(shape, &fame_func::ScoreOptions::default())
        .expect("scored");
    scores[0].raw
}

#[test]
fn a_plugged_in_model_sits_beside_the_shipped_ones() {
    let kb = KnowledgeBase::default_model().expect("the built-in model");
    let chair = chair();
    let params = PartialParams::for_any_category();
    let shipped = kb.partial_match(&chair, &params).expect("shipped");
    // The knowledge base's own matching is that of the set of its models.
    assert_eq!(
        ModelSet::from(&kb)
            .partial_match(&chair, &params)
            .expect("set"),
        shipped
    );
    let model = SeatHeight::new(false);
    let mut set = ModelSet::from(&kb);
    set.push(&model);
    let mixed = set.partial_match(&chair, &params).expect("mixed");
    assert_eq!(mixed.categories.len(), kb.models.len() + 1);
    // Every shipped model's subsets and scores are unchanged by the newcomer ...
    for (a, b) in shipped.categories.iter().zip(&mixed.categories) {
        assert_eq!(a.category, b.category);
        assert_eq!(a.best, b.best);
        assert_eq!(a.best_stable, b.best_stable);
        assert_eq!(a.score, b.score);
    }
    // ... and the plug-in is judged by its own scale.
    let own = mixed.categories.last().expect("the plug-in's match");
    assert_eq!(own.category, Category::CHAIR);
    assert!(own.score > 0.8, "{own:?}");
    // Plausibility is the best of the shape's own category (two chair models now).
    let best_chair = mixed
        .categories
        .iter()
        .filter(|c| c.category == Category::CHAIR)
        .map(|c| c.score)
        .fold(0.0, f64::max);
    assert_eq!(mixed.plausibility, best_chair);
}

#[test]
fn a_failing_model_reports_its_error() {
    let model = SeatHeight::new(true);
    let set = ModelSet::from_models([&model as &dyn FunctionalityModel]);
    let err = set
        .partial_match(&chair(), &PartialParams::default())
        .expect_err("the model fails");
    let FuncError::Model { category, source } = &err else {
        panic!("not a model error: {err:?}");
    };
    assert_eq!(category, "chair");
    assert!(
        source.downcast_ref::<std::io::Error>().is_some(),
        "{source:?}"
    );
    assert!(
        err.to_string().contains("the seat network is not loaded"),
        "{err}"
    );
}
