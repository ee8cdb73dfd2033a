//! Training: one [`CategoryModel`] per category from labelled shapes.
//!
//! Per category with at least [`TrainParams::min_shapes`] shapes:
//!
//! 1. **Proto-patches**: the functionality labels on the category's shapes, in label order.
//! 2. **Training histograms** from the annotated labels; a patch a shape lacks is stored as
//!    missing ([`TrainParams::absent_as_missing`]), as the authors' NaN columns are.
//! 3. **The label scale** ([`CategoryModel::labelled`]): block distances of every
//!    in-category shape (left out of the kNN) and every other shape, label fields on both,
//!    then [`ScoreScale::fit`].
//! 4. **The patch predictor**, trained on the category's shapes.
//! 5. **The predicted scale** ([`CategoryModel::predicted`]): the same distances with
//!    predicted fields. An in-category shape's fields come from a predictor that never saw it
//!    (cross-fitting over [`TrainParams::folds`] folds: each fold is predicted by a predictor
//!    trained on the other folds), an out-of-category shape's from the category's predictor.
//!    So every raw score behind the normalisation was computed as a new user's shape would
//!    be: by a model that never saw it.
//!
//! 6. **The functional spaces** of its patch labels ([`crate::spaces::learn_spaces`]): the
//!    cells around each label's patches that stay empty in 90 % of the category's training
//!    patches (pooled over every category for a label the category has fewer than five
//!    shapes with).
//!
//! Then, over all categories: **the joint category classifiers**
//! ([`crate::classify::CategoryClassifier`], one for label fields and one for predicted
//! ones), fitted on each training shape's raw scores under every model, the same honest
//! scores the scales were fitted on.
//!
//! A [`TrainingSet`] keeps what a category costs to train (descriptors, histograms,
//! predictors, distances), so that leaving one shape out retrains only that shape's own
//! category; every other category's model is refitted from its cached distances without the
//! shape, which gives exactly what training from scratch without it would.

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};

use fame_geom::{Category, Label, Shape};
use serde::{Deserialize, Serialize};

use crate::classify::CategoryClassifier;
use crate::error::{FuncError, Result};
use crate::fields::DescribedShape;
use crate::hist::{BLOCKS, KNN_K, PatchHistograms, pair_index};
use crate::kb::KnowledgeBase;
use crate::model::{CategoryModel, check_training, predicted_fields};
use crate::normalise::{Normalisation, ScoreScale, pairwise_auc};
use crate::predict::{PREDICTOR_FEATURES, PatchPredictor, PredictorExample};
use crate::spaces::{self, LearnedSpace};

/// Options of [`KnowledgeBase::train`].
///
/// The defaults follow the authors' code where it differs from the paper, because that
/// measured better on the shipped library (leave-one-shape-out, `fame-func` example
/// `quality`; the figures are in `docs/algorithms.md`): the Beta-product normalisation and
/// absent training patches as missing columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainParams {
    /// Categories with fewer training shapes get no model (at least 2).
    pub min_shapes: usize,
    /// The normalisation of every model ([`Normalisation::BetaProduct`], the authors' code).
    pub normalisation: Normalisation,
    /// Neighbours of the kNN block distance (the authors' 5).
    pub k: usize,
    /// Store a training shape's patch that has no weight as absent (`None`, the authors' NaN
    /// columns), so that it drops out of that patch's kNN, instead of as all-zero
    /// histograms. Queries keep their all-zero histograms either way.
    pub absent_as_missing: bool,
    /// Folds of the cross-fitted predictions behind the predicted scale (at least 2; fewer
    /// when a category has fewer shapes).
    pub folds: usize,
    /// Whether to train patch predictors (and the predicted scale) at all.
    pub predictors: bool,
}

impl Default for TrainParams {
    fn default() -> Self {
        Self {
            min_shapes: 2,
            normalisation: Normalisation::BetaProduct,
            k: KNN_K,
            absent_as_missing: true,
            folds: 4,
            predictors: true,
        }
    }
}

/// What training measured, per category.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CategoryTrainReport {
    /// The category.
    pub category: String,
    /// Training shapes of the category.
    pub n_in: usize,
    /// Shapes of other categories.
    pub n_out: usize,
    /// AUC of leave-one-out in-category versus out-of-category raw scores, label fields,
    /// learned weights.
    pub auc_learned: f64,
    /// The same with uniform weights.
    pub auc_uniform: f64,
    /// The same with predicted fields and their learned weights (`None` without a
    /// predictor).
    pub auc_predicted: Option<f64>,
}

/// `(shape, block distances)` of a category's own shapes (each left out of the kNN) and of
/// the other shapes.
type Distances = (Vec<(usize, [f64; BLOCKS])>, Vec<(usize, [f64; BLOCKS])>);

/// A trained category: its model, its report, and the distances its scales were fitted on
/// (label fields, predicted fields).
type TrainedCategory = (
    CategoryModel,
    CategoryTrainReport,
    Distances,
    Option<Distances>,
);

/// Everything training a category costs, kept for refits without a shape.
#[derive(Clone, Debug)]
struct CategoryFit {
    model: CategoryModel,
    /// With label fields.
    labelled: Distances,
    /// With predicted fields.
    predicted: Option<Distances>,
}

/// Labelled shapes prepared for training: descriptors and predictor inputs are computed
/// once, label histograms once per category, and every category's fit is kept, so that many
/// knowledge bases can be trained from subsets of the shapes (leave-one-shape-out
/// evaluation) at the cost of retraining one category each.
#[derive(Debug)]
pub struct TrainingSet<'a> {
    shapes: &'a [Shape],
    described: Vec<DescribedShape>,
    features: Vec<Vec<[f32; PREDICTOR_FEATURES]>>,
    cat_of: Vec<Option<String>>,
    /// Per shape, the occupied cells of its patches ([`crate::spaces::shape_occupancy`]).
    occupancy: Vec<Vec<spaces::PatchOccupancy>>,
    hists: RefCell<HistCache>,
    fits: RefCell<HashMap<(String, TrainKey), CategoryFit>>,
}

/// Label histograms per (shape, category, patch labels).
type HistCache = HashMap<(usize, String, Vec<Label>), PatchHistograms>;

/// The options that change a fit (a cached fit is reused only under the same ones).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct TrainKey {
    k: usize,
    absent_as_missing: bool,
    folds: usize,
    predictors: bool,
}

impl From<&TrainParams> for TrainKey {
    fn from(p: &TrainParams) -> Self {
        TrainKey {
            k: p.k,
            absent_as_missing: p.absent_as_missing,
            folds: p.folds,
            predictors: p.predictors,
        }
    }
}

impl<'a> TrainingSet<'a> {
    /// Describes every shape (the expensive step, about 10 ms a shape).
    pub fn new(shapes: &'a [Shape]) -> Self {
        let described: Vec<DescribedShape> = shapes
            .iter()
            .map(|s| DescribedShape::new(s, None))
            .collect();
        Self {
            shapes,
            features: described.iter().map(|d| d.predictor_features()).collect(),
            described,
            cat_of: shapes
                .iter()
                .map(|s| s.categories.first().map(|c| c.as_str().to_string()))
                .collect(),
            occupancy: shapes.iter().map(spaces::shape_occupancy).collect(),
            hists: RefCell::new(HashMap::new()),
            fits: RefCell::new(HashMap::new()),
        }
    }

    /// The functional spaces of a model of `cat` with patch labels `labels`, learned from
    /// the training shapes but `leave_out` ([`spaces::learn_spaces`]).
    fn learn_spaces(
        &self,
        cat: &str,
        labels: &[Label],
        leave_out: Option<usize>,
    ) -> Vec<LearnedSpace> {
        let shapes: Vec<spaces::TrainingPatches<'_>> = self
            .cat_of
            .iter()
            .zip(&self.occupancy)
            .enumerate()
            .map(|(i, (c, o))| (c.as_deref().filter(|_| Some(i) != leave_out), o.as_slice()))
            .collect();
        spaces::learn_spaces(cat, labels, &shapes)
    }

    /// The shapes.
    pub fn shapes(&self) -> &'a [Shape] {
        self.shapes
    }

    /// The described form of shape `i`.
    pub fn described(&self, i: usize) -> &DescribedShape {
        &self.described[i]
    }

    /// The predictor inputs of shape `i`.
    pub fn features(&self, i: usize) -> &[[f32; PREDICTOR_FEATURES]] {
        &self.features[i]
    }

    /// The category of shape `i` (its first), if any.
    pub fn category_of(&self, i: usize) -> Option<&str> {
        self.cat_of[i].as_deref()
    }

    fn histograms(&self, i: usize, cat: &str, patch_labels: &[Label]) -> PatchHistograms {
        let key = (i, cat.to_string(), patch_labels.to_vec());
        if let Some(h) = self.hists.borrow().get(&key) {
            return h.clone();
        }
        let w = self.described[i].weights(&self.shapes[i], cat, patch_labels);
        let h = self.described[i].histograms(&w);
        self.hists.borrow_mut().insert(key, h.clone());
        h
    }

    /// Trains a knowledge base as [`KnowledgeBase::train`] does, on every shape but
    /// `leave_out` (which then takes no part at all: neither as a training shape of its
    /// category nor as an out-of-category example).
    pub fn train(
        &self,
        params: &TrainParams,
        leave_out: Option<usize>,
    ) -> Result<(KnowledgeBase, Vec<CategoryTrainReport>)> {
        if params.min_shapes < 2 {
            return Err(FuncError::InvalidArgument(
                "min_shapes must be at least 2".into(),
            ));
        }
        if params.k == 0 {
            return Err(FuncError::InvalidArgument("k must be at least 1".into()));
        }
        if params.folds < 2 {
            return Err(FuncError::InvalidArgument(
                "folds must be at least 2".into(),
            ));
        }
        let names: BTreeSet<&str> = (0..self.shapes.len())
            .filter(|&i| Some(i) != leave_out)
            .filter_map(|i| self.cat_of[i].as_deref())
            .collect();
        let mut models = Vec::new();
        let mut reports = Vec::new();
        let mut fits = Vec::new();
        for cat in names {
            if let Some((mut model, report, labelled, predicted)) =
                self.train_category(cat, params, leave_out)?
            {
                model.spaces = self.learn_spaces(cat, &model.patch_labels, leave_out);
                models.push(model);
                reports.push(report);
                fits.push((labelled, predicted));
            }
        }
        if models.is_empty() {
            return Err(FuncError::Training(
                "no category has enough labelled shapes".into(),
            ));
        }
        let labelled: Vec<(&ScoreScale, &Distances)> = models
            .iter()
            .zip(&fits)
            .map(|(m, f)| (&m.labelled, &f.0))
            .collect();
        let classifier = self.fit_classifier(&models, &labelled);
        let predicted: Option<Vec<(&ScoreScale, &Distances)>> = models
            .iter()
            .zip(&fits)
            .map(|(m, f)| Some((m.predicted.as_ref()?, f.1.as_ref()?)))
            .collect();
        let predicted_classifier = predicted.and_then(|p| self.fit_classifier(&models, &p));
        let mut kb = KnowledgeBase::from_models(models)?;
        kb.classifier = classifier;
        kb.predicted_classifier = predicted_classifier;
        kb.category_labels = self.category_labels(leave_out);
        Ok((kb, reports))
    }

    /// How often each label occurs in each category's shapes (every category, with a model
    /// or not), `leave_out` aside: [`crate::CategoryLabels`].
    fn category_labels(&self, leave_out: Option<usize>) -> Vec<crate::kb::CategoryLabels> {
        let mut by: BTreeMap<&str, (usize, BTreeMap<Label, usize>)> = BTreeMap::new();
        for (i, shape) in self.shapes.iter().enumerate() {
            if Some(i) == leave_out {
                continue;
            }
            let Some(cat) = self.cat_of[i].as_deref() else {
                continue;
            };
            let entry = by.entry(cat).or_default();
            entry.0 += 1;
            for label in shape.labels() {
                *entry.1.entry(label).or_default() += 1;
            }
        }
        by.into_iter()
            .filter_map(|(cat, (n, labels))| {
                Some(crate::kb::CategoryLabels {
                    category: cat.parse().ok()?,
                    shapes: n,
                    frequencies: labels
                        .into_iter()
                        .map(|(l, k)| (l, k as f64 / n as f64))
                        .collect(),
                })
            })
            .collect()
    }

    /// The joint category classifier ([`crate::classify`]) fitted on the training shapes'
    /// honest raw scores under every model: `scales[m]` and its in- and out-of-category
    /// distances (own category left out, other categories as out-of-category shapes).
    fn fit_classifier(
        &self,
        models: &[CategoryModel],
        scales: &[(&ScoreScale, &Distances)],
    ) -> Option<CategoryClassifier> {
        let raw: Vec<BTreeMap<usize, f64>> = scales
            .iter()
            .map(|(scale, (d_in, d_out))| {
                d_in.iter()
                    .chain(d_out)
                    .map(|(i, d)| (*i, scale.raw(d)))
                    .collect()
            })
            .collect();
        let mut features = Vec::new();
        let mut targets = Vec::new();
        for i in 0..self.shapes.len() {
            let Some(t) = self.cat_of[i]
                .as_deref()
                .and_then(|c| models.iter().position(|m| m.category.as_str() == c))
            else {
                continue;
            };
            let Some(f) = raw.iter().map(|r| r.get(&i).copied()).collect() else {
                continue;
            };
            features.push(f);
            targets.push(t);
        }
        CategoryClassifier::fit(
            models.iter().map(|m| m.category.to_string()).collect(),
            &features,
            &targets,
        )
    }

    /// The model of `cat` trained without `leave_out`, or `None` when the category has too
    /// few shapes or no labels.
    fn train_category(
        &self,
        cat: &str,
        params: &TrainParams,
        leave_out: Option<usize>,
    ) -> Result<Option<TrainedCategory>> {
        let all_members: Vec<usize> = (0..self.shapes.len())
            .filter(|&i| self.cat_of[i].as_deref() == Some(cat))
            .collect();
        let member_left_out = leave_out.is_some_and(|s| all_members.contains(&s));
        let key = (cat.to_string(), TrainKey::from(params));
        let cached = self.fits.borrow().get(&key).cloned();
        let full = match cached {
            Some(f) => Some(f),
            None => {
                let f = self.fit_category(cat, &all_members, params, None)?;
                if let Some(f) = &f {
                    self.fits.borrow_mut().insert(key, f.clone());
                }
                f
            }
        };
        let fit = if member_left_out {
            let members: Vec<usize> = all_members
                .iter()
                .copied()
                .filter(|&i| Some(i) != leave_out)
                .collect();
            self.fit_category(cat, &members, params, leave_out)?
        } else {
            // The category's shapes are unchanged: refit the scales without the shape's
            // out-of-category distances.
            full.map(|mut f| {
                if let Some(s) = leave_out {
                    f.labelled.1.retain(|(j, _)| *j != s);
                    if let Some(p) = &mut f.predicted {
                        p.1.retain(|(j, _)| *j != s);
                    }
                    f.model.labelled = fit_scale(&f.labelled);
                    f.model.predicted = f.predicted.as_ref().map(fit_scale);
                }
                f
            })
        };
        let Some(fit) = fit else {
            return Ok(None);
        };
        let report = CategoryTrainReport {
            category: cat.to_string(),
            n_in: fit.labelled.0.len(),
            n_out: fit.labelled.1.len(),
            auc_learned: fit.model.labelled.auc(),
            auc_uniform: {
                let uniform = [1.0 / BLOCKS as f64; BLOCKS];
                let (d_in, d_out) = distances(&fit.labelled);
                pairwise_auc(&uniform, &d_in, &d_out)
            },
            auc_predicted: fit.model.predicted.as_ref().map(ScoreScale::auc),
        };
        let mut model = fit.model;
        model.normalisation = params.normalisation;
        Ok(Some((model, report, fit.labelled, fit.predicted)))
    }

    /// Trains the model of `cat` from `members`; the shape `leave_out` is no out-of-category
    /// example either.
    fn fit_category(
        &self,
        cat: &str,
        members: &[usize],
        params: &TrainParams,
        leave_out: Option<usize>,
    ) -> Result<Option<CategoryFit>> {
        if members.len() < params.min_shapes {
            return Ok(None);
        }
        check_training(cat, members.len())?;
        let shapes = self.shapes;
        let k = params.k;
        let labels: BTreeSet<Label> = members
            .iter()
            .flat_map(|&i| shapes[i].parts.iter())
            .filter_map(|p| p.label.clone())
            .collect();
        let patch_labels: Vec<Label> = labels.into_iter().collect();
        if patch_labels.is_empty() {
            return Ok(None);
        }
        let queries: Vec<PatchHistograms> = members
            .iter()
            .map(|&i| self.histograms(i, cat, &patch_labels))
            .collect();
        let training: Vec<PatchHistograms> = if params.absent_as_missing {
            queries.iter().map(mark_absent).collect()
        } else {
            queries.clone()
        };
        let others: Vec<usize> = (0..shapes.len())
            .filter(|i| !members.contains(i) && Some(*i) != leave_out)
            .collect();
        let mut model = CategoryModel {
            category: Category::try_new(cat).map_err(FuncError::Training)?,
            patch_labels,
            training_names: members.iter().map(|&i| shapes[i].name.clone()).collect(),
            training,
            k,
            normalisation: params.normalisation,
            labelled: ScoreScale::fit(&[], &[]),
            predicted: None,
            predictor: PatchPredictor::empty(0),
            spaces: Vec::new(),
        };
        let labelled = (
            members
                .iter()
                .zip(&queries)
                .enumerate()
                .map(|(j, (&i, q))| (i, model.block_distances(q, &[j])))
                .collect(),
            others
                .iter()
                .map(|&i| {
                    let h = self.histograms(i, cat, &model.patch_labels);
                    (i, model.block_distances(&h, &[]))
                })
                .collect(),
        );
        model.labelled = fit_scale(&labelled);
        let n_patch = model.patch_labels.len();
        model.predictor = PatchPredictor::empty(n_patch);
        let mut predicted = None;
        if params.predictors {
            let weights: Vec<Vec<Vec<f32>>> = members
                .iter()
                .map(|&i| self.described[i].weights(&shapes[i], cat, &model.patch_labels))
                .collect();
            let train_on = |keep: &dyn Fn(usize) -> bool| {
                let examples: Vec<PredictorExample<'_>> = members
                    .iter()
                    .zip(&weights)
                    .enumerate()
                    .filter(|(j, _)| keep(*j))
                    .map(|(_, (&i, w))| PredictorExample {
                        features: &self.features[i],
                        weights: w,
                    })
                    .collect();
                PatchPredictor::train(n_patch, &examples)
            };
            model.predictor = train_on(&|_| true);
            let folds = params.folds.min(members.len());
            let fold_predictors: Vec<PatchPredictor> =
                (0..folds).map(|f| train_on(&|j| j % folds != f)).collect();
            let score = |predictor: &PatchPredictor, i: usize, exclude: &[usize]| {
                let fields = predicted_fields(predictor, &self.features[i]);
                let h = self.described[i].histograms(&fields);
                model.block_distances(&h, exclude)
            };
            let d_in: Vec<(usize, [f64; BLOCKS])> = members
                .iter()
                .enumerate()
                .map(|(j, &i)| (i, score(&fold_predictors[j % folds], i, &[j])))
                .collect();
            let d_out: Vec<(usize, [f64; BLOCKS])> = others
                .iter()
                .map(|&i| (i, score(&model.predictor, i, &[])))
                .collect();
            let p = (d_in, d_out);
            model.predicted = Some(fit_scale(&p));
            predicted = Some(p);
        }
        Ok(Some(CategoryFit {
            model,
            labelled,
            predicted,
        }))
    }
}

/// The distance vectors of a fit's in- and out-of-category shapes.
fn distances(d: &Distances) -> (Vec<[f64; BLOCKS]>, Vec<[f64; BLOCKS]>) {
    (
        d.0.iter().map(|v| v.1).collect(),
        d.1.iter().map(|v| v.1).collect(),
    )
}

fn fit_scale(d: &Distances) -> ScoreScale {
    let (d_in, d_out) = distances(d);
    ScoreScale::fit(&d_in, &d_out)
}

/// `h` with every patch of zero mass, and every pair involving one, marked absent.
pub(crate) fn mark_absent(h: &PatchHistograms) -> PatchHistograms {
    let n = h.patches();
    let absent: Vec<bool> = h
        .unary
        .iter()
        .map(|u| u.as_ref().is_none_or(|v| v.iter().all(|&x| x == 0.0)))
        .collect();
    let mut out = h.clone();
    for p in 0..n {
        if absent[p] {
            out.unary[p] = None;
        }
        for q in p..n {
            if absent[p] || absent[q] {
                out.binary[pair_index(p, q, n)] = None;
            }
        }
    }
    out
}

impl KnowledgeBase {
    /// Trains one model per category of `shapes` (the first entry of `Shape::categories`;
    /// shapes without a category only serve as out-of-category examples) with at least
    /// `params.min_shapes` shapes. Deterministic. The same as
    /// `TrainingSet::new(shapes).train(params, None)`.
    pub fn train(
        shapes: &[Shape],
        params: &TrainParams,
    ) -> Result<(Self, Vec<CategoryTrainReport>)> {
        TrainingSet::new(shapes).train(params, None)
    }
}
