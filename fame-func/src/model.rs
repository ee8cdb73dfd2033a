//! The learned category functionality model: proto-patches, their weight fields on a query,
//! training histograms, and the two fitted score scales.
//!
//! **Proto-patches** (our choice, the authors' ICON patches are not published): per category,
//! one proto-patch per functionality label present on the parts of that category's training
//! shapes, in label order (a chair has `leaning`, `sitting`, `support`). The training
//! histograms of a patch come from the annotated labels: its weight field is 1 on the samples
//! of parts carrying the label.
//!
//! A query's weight fields come from the labels or from the model's own
//! [`PatchPredictor`] ([`crate::fields`]); each source has its own [`ScoreScale`], fitted on
//! training shapes whose fields were obtained the same way, so every score lands on one
//! scale.

use std::collections::BTreeSet;

use fame_geom::{Category, Label, Shape};
use fame_graph::PartSet;
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::fields::{DescribedShape, FieldSource, floored, normalise_field};
use crate::hist::{BLOCKS, PatchHistograms, block_distances};
use crate::normalise::{Normalisation, ScoreScale};
use crate::predict::{LabelRule, PREDICTOR_FEATURES, PatchPredictor, part_labels};
use crate::query::Query;
use crate::spaces::LearnedSpace;

/// How a [`FunctionalityModel`] judges the part subsets of a shape
/// ([`crate::PartialParams::redescribe`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SubsetMode {
    /// A subset keeps what its points are in the whole shape; a model may sum per-part
    /// terms (the default, and what [`CategoryModel`] does: see [`crate::SubsetScorer`]).
    #[default]
    Decomposed,
    /// Every subset is judged as a shape of its own (the paper's reading; costly).
    Redescribed,
}

/// A model's raw score of a whole shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawScore {
    /// The raw score (for [`CategoryModel`], `1 - sum w d`; any real number for another
    /// model, larger is more plausible).
    pub raw: f64,
    /// Where the model's weight fields came from.
    pub source: FieldSource,
    /// Whether the model found none of its patches on the shape.
    pub patches_missing: bool,
}

/// Scores how well a shape, or a subset of its parts, supports one category's functionality:
/// the seam through which the knowledge base, partial matching
/// ([`crate::ModelSet::partial_match`]) and fame-evolve's functional fitness use a model.
///
/// [`CategoryModel`] (the paper's histogram model) is one implementation; a program can plug
/// in its own, for example a learned network, and mix it with the shipped models in a
/// [`crate::ModelSet`]. A model scores *raw* values on its own scale (larger is more
/// plausible), and maps them to `[0, 1]` with [`Self::normalise`]; partial matching compares
/// raw values of one model only, so scales need not agree between models.
///
/// ```
/// use fame_func::{
///     Category, FieldSource, FunctionalityModel, ModelSet, PartSet, PartialParams, Query,
///     Result, SubsetMode, SubsetScores,
/// };
///
/// /// "A table is flat on top": the share of the subset's samples in its top tenth (z up).
/// struct FlatTop(Category);
///
/// struct Subsets<'q> {
///     query: &'q Query<'q>,
/// }
///
/// impl SubsetScores for Subsets<'_> {
///     fn source(&self) -> FieldSource {
///         FieldSource::Labels
///     }
///     fn raw(&mut self, parts: PartSet) -> Result<f64> {
///         let shape = self.query.shape();
///         let ys: Vec<f32> = parts
///             .iter()
///             .flat_map(|p| shape.parts[p].samples.iter().map(|s| s.position.z))
///             .collect();
///         let (lo, hi) = ys.iter().fold((f32::MAX, f32::MIN), |(l, h), &y| (l.min(y), h.max(y)));
///         let top = ys.iter().filter(|&&y| y >= hi - 0.1 * (hi - lo)).count();
///         Ok(top as f64 / ys.len().max(1) as f64)
///     }
/// }
///
/// impl FunctionalityModel for FlatTop {
///     fn category(&self) -> &Category {
///         &self.0
///     }
///     fn subsets<'q>(
///         &'q self,
///         query: &'q Query<'q>,
///         _mode: SubsetMode,
///     ) -> Result<Box<dyn SubsetScores + 'q>> {
///         Ok(Box::new(Subsets { query }))
///     }
///     fn normalise(&self, raw: f64, _source: FieldSource) -> f64 {
///         raw.clamp(0.0, 1.0)
///     }
/// }
///
/// let mut table = fame_func::fame_geom::testutil::box_table();
/// fame_func::prepare(&mut table, 0)?;
/// let model = FlatTop(Category::TABLE);
/// let models = ModelSet::from_models([&model as &dyn FunctionalityModel]);
/// let matched = models.partial_match(&table, &PartialParams::default())?;
/// assert_eq!(matched.categories[0].category, Category::TABLE);
/// # Ok::<(), fame_func::FuncError>(())
/// ```
pub trait FunctionalityModel: Send + Sync {
    /// The category whose functionality the model scores.
    fn category(&self) -> &Category;

    /// The functionality labels of the model's patches. Partial matching refuses a subset
    /// whose functional space of one of these labels is obstructed
    /// ([`crate::obstruction`]); the default, no labels, checks none.
    fn patch_labels(&self) -> &[Label] {
        &[]
    }

    /// The functional spaces learned for the model's patch labels ([`crate::spaces`]).
    /// Partial matching checks a label's learned space in place of its hand-made box
    /// ([`crate::obstruction`]); the default, none, checks the boxes.
    fn functional_spaces(&self) -> &[LearnedSpace] {
        &[]
    }

    /// How often each label occurs in the category's real shapes: `(label, share of the
    /// training shapes with a part of it)`. [`crate::check`]'s key-part test takes the
    /// category's functional core from it; the default, none, leaves the core unknown.
    fn label_frequencies(&self) -> Vec<(Label, f64)> {
        Vec::new()
    }

    /// Prepares the scoring of part subsets of `query`'s shape: partial matching calls this
    /// once per shape, then [`SubsetScores::raw`] for every subset it visits. `query` holds
    /// the shape, the source of weight fields asked for ([`Query::source`]), the training
    /// shapes to leave out ([`Query::ancestors`]) and the shape's described samples.
    fn subsets<'q>(
        &'q self,
        query: &'q Query<'q>,
        mode: SubsetMode,
    ) -> Result<Box<dyn SubsetScores + 'q>>;

    /// The raw score of the whole shape of `query`. The provided method scores the set of
    /// all parts through [`Self::subsets`]; [`CategoryModel`] computes it directly.
    fn score_query(&self, query: &Query<'_>) -> Result<RawScore> {
        let mut subsets = self.subsets(query, SubsetMode::Decomposed)?;
        let all = PartSet::from_indices(0..query.shape().parts.len());
        Ok(RawScore {
            raw: subsets.raw(all)?,
            source: subsets.source(),
            patches_missing: subsets.patches_missing(),
        })
    }

    /// The normalised score in `[0, 1]` of a raw score obtained with fields from `source`:
    /// how well the shape supports the category's functionality.
    fn normalise(&self, raw: f64, source: FieldSource) -> f64;

    /// The probability that a shape of raw score `raw` is of the category (used to pick the
    /// category of a shape of no known category, [`crate::PartialParams::classify_unknown`]).
    /// The provided method is [`Self::normalise`].
    fn category_probability(&self, raw: f64, source: FieldSource) -> f64 {
        self.normalise(raw, source)
    }
}

/// One model's scoring of the part subsets of one shape (see
/// [`FunctionalityModel::subsets`]).
pub trait SubsetScores {
    /// Where the weight fields come from (for a model without fields, the source asked for).
    fn source(&self) -> FieldSource;

    /// Whether the model finds none of its patches on the whole shape (reported with the
    /// match; the default is `false`).
    fn patches_missing(&self) -> bool {
        false
    }

    /// The raw score of the subset `parts` (indices into the shape's parts; never empty).
    fn raw(&mut self, parts: PartSet) -> Result<f64>;
}

/// A category model learned from labelled shapes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryModel {
    /// The category.
    pub category: Category,
    /// The label of each proto-patch.
    pub patch_labels: Vec<Label>,
    /// The names of the training shapes.
    pub training_names: Vec<String>,
    /// Their histograms (from their annotated labels).
    pub training: Vec<PatchHistograms>,
    /// Neighbours of the kNN block distance (the authors' 5; see [`crate::TrainParams::k`]).
    pub k: usize,
    /// The normalisation in use.
    pub normalisation: Normalisation,
    /// The scale of scores whose fields come from labels.
    pub labelled: ScoreScale,
    /// The scale of scores whose fields are predicted (`None` when the model has no
    /// predictor).
    pub predicted: Option<ScoreScale>,
    /// The per-point patch predictor.
    pub predictor: PatchPredictor,
    /// The functional spaces learned for its patch labels ([`crate::spaces`]), one per
    /// label that has one. A file without them checks the hand-made boxes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spaces: Vec<LearnedSpace>,
}

impl CategoryModel {
    /// Checks that the model can score without failing: `k` at least 1, a name per training
    /// shape, finite score scales, a predictor that fits its proto-patches, and training
    /// histograms of the sizes scoring indexes them with. [`KnowledgeBase::from_models`]
    /// and [`KnowledgeBase::load`] check every model so.
    ///
    /// [`KnowledgeBase::from_models`]: crate::KnowledgeBase::from_models
    /// [`KnowledgeBase::load`]: crate::KnowledgeBase::load
    pub fn validate(&self) -> Result<()> {
        self.check().map_err(|(field, message)| {
            FuncError::InvalidArgument(format!(
                "the model of category {:?}: {field}: {message}",
                self.category.as_str()
            ))
        })
    }

    /// [`Self::validate`]'s checks: the field at fault and what is wrong with it.
    pub(crate) fn check(&self) -> std::result::Result<(), (String, String)> {
        if self.k == 0 {
            return Err(("k".into(), "must be at least 1".into()));
        }
        if self.training.len() != self.training_names.len() {
            return Err((
                "training".into(),
                format!(
                    "has {} shapes but training_names names {}",
                    self.training.len(),
                    self.training_names.len()
                ),
            ));
        }
        for (name, scale) in std::iter::once(("labelled", &self.labelled))
            .chain(self.predicted.as_ref().map(|s| ("predicted", s)))
        {
            if scale.weights.iter().any(|w| !w.is_finite())
                || scale
                    .in_scores
                    .iter()
                    .chain(&scale.out_scores)
                    .any(|v| !v.is_finite())
            {
                return Err((
                    name.into(),
                    "holds a value that is not a finite number".into(),
                ));
            }
        }
        for (k, space) in self.spaces.iter().enumerate() {
            space.check().map_err(|m| (format!("spaces[{k}]"), m))?;
            if !self.patch_labels.contains(&space.label) {
                return Err((
                    format!("spaces[{k}].label"),
                    format!("{:?} is not a patch label", space.label.as_str()),
                ));
            }
        }
        let patches = self.patch_labels.len();
        self.predictor
            .check(patches)
            .map_err(|(field, message)| (format!("predictor.{field}"), message))?;
        for (t, training) in self.training.iter().enumerate() {
            if training.patches() != patches {
                return Err((
                    format!("training[{t}].unary"),
                    format!(
                        "has {} histograms; {patches} proto-patches need {patches}",
                        training.patches()
                    ),
                ));
            }
            training
                .check()
                .map_err(|(field, message)| (format!("training[{t}].{field}"), message))?;
        }
        Ok(())
    }

    /// The scale of scores whose fields come from `source` (the label scale when the model
    /// predicts nothing).
    pub fn scale(&self, source: FieldSource) -> &ScoreScale {
        match source {
            FieldSource::Predicted => self.predicted.as_ref().unwrap_or(&self.labelled),
            FieldSource::Labels => &self.labelled,
        }
    }

    /// The source the model really scores `source` with: [`FieldSource::Labels`] when asked
    /// for predictions and the model has no predictor.
    pub fn effective_source(&self, source: FieldSource) -> FieldSource {
        if source == FieldSource::Predicted
            && (self.predicted.is_none() || self.predictor.is_empty())
        {
            FieldSource::Labels
        } else {
            source
        }
    }

    /// The normalised score of a raw score obtained with fields from `source`.
    pub fn normalise_raw(&self, raw: f64, source: FieldSource) -> f64 {
        self.scale(source).normalise(raw, self.normalisation)
    }

    /// The probability that a shape of raw score `raw` (fields from `source`) is of the
    /// category: the logistic calibration of the score scale
    /// ([`crate::CategoryScore::probability`]).
    pub fn category_probability(&self, raw: f64, source: FieldSource) -> f64 {
        self.scale(source).normalise(raw, Normalisation::Logistic)
    }

    /// The indices of the training shapes named in `names` (a shape's ancestors, left out
    /// of the kNN so that it is scored as a training shape is scored leave-one-out).
    pub fn training_indices(&self, names: &BTreeSet<String>) -> Vec<usize> {
        if names.is_empty() {
            return Vec::new();
        }
        self.training_names
            .iter()
            .enumerate()
            .filter(|(_, n)| names.contains(n.as_str()))
            .map(|(i, _)| i)
            .collect()
    }

    /// The block distances of histograms `h`, leaving out the training indices `exclude`.
    pub fn block_distances(&self, h: &PatchHistograms, exclude: &[usize]) -> [f64; BLOCKS] {
        block_distances(h, &self.training, exclude, self.k)
    }

    /// The raw score of histograms `h` obtained with fields from `source`, leaving out the
    /// training indices `exclude`.
    pub fn score_histograms(
        &self,
        h: &PatchHistograms,
        exclude: &[usize],
        source: FieldSource,
    ) -> f64 {
        self.scale(source).raw(&self.block_distances(h, exclude))
    }

    /// The normalised weight fields of this model's patches on a described shape.
    pub fn fields(
        &self,
        shape: &Shape,
        described: &DescribedShape,
        features: Option<&[[f32; PREDICTOR_FEATURES]]>,
        source: FieldSource,
    ) -> Vec<Vec<f32>> {
        match self.effective_source(source) {
            FieldSource::Labels => {
                described.weights(shape, self.category.as_str(), &self.patch_labels)
            }
            FieldSource::Predicted => {
                let owned;
                let features = match features {
                    Some(f) => f,
                    None => {
                        owned = described.predictor_features();
                        &owned
                    }
                };
                predicted_fields(&self.predictor, features)
            }
        }
    }

    /// The raw score of an already described shape (no training shape left out).
    pub fn score_described(
        &self,
        shape: &Shape,
        described: &DescribedShape,
        source: FieldSource,
    ) -> f64 {
        let source = self.effective_source(source);
        let w = self.fields(shape, described, None, source);
        self.score_histograms(&described.histograms(&w), &[], source)
    }

    /// The raw score (`1 - sum w d`) of the parts `parts` of `shape` (all parts when
    /// `None`), described as a shape of their own, with weight fields from `source` and no
    /// training shape left out.
    pub fn raw_score(&self, shape: &Shape, parts: Option<&[usize]>, source: FieldSource) -> f64 {
        self.score_described(shape, &DescribedShape::new(shape, parts), source)
    }

    /// The normalised score of the parts `parts` of `shape` (all parts when `None`): see
    /// [`Self::raw_score`].
    pub fn score(&self, shape: &Shape, parts: Option<&[usize]>, source: FieldSource) -> f64 {
        let source = self.effective_source(source);
        self.normalise_raw(self.raw_score(shape, parts, source), source)
    }

    /// The per-patch, per-sample weight fields the scorer uses for `shape` with fields from
    /// `source` (see the module docs), each normalised to sum 1.
    pub fn weight_fields(&self, shape: &Shape, source: FieldSource) -> Vec<Vec<f32>> {
        let d = DescribedShape::new(shape, None);
        self.fields(shape, &d, None, source)
    }

    /// Weight fields predicted from the geometry alone, ignoring labels and stored fields:
    /// per patch, per sample of `shape` in part order, a probability in `[0, 1]` (see
    /// [`crate::predict`]).
    pub fn predict_weight_fields(&self, shape: &Shape) -> Vec<Vec<f32>> {
        let d = DescribedShape::new(shape, None);
        self.predictor.predict(&d.predictor_features())
    }

    /// Part labels predicted by the paper's rule from [`Self::predict_weight_fields`] (see
    /// [`crate::predict::part_labels`]), one per part.
    pub fn predict_part_labels(&self, shape: &Shape) -> Vec<Option<Label>> {
        let fields = self.predict_weight_fields(shape);
        part_labels(shape, &fields, &self.patch_labels, LabelRule::default())
    }
}

/// The normalised predicted fields of a predictor on points with inputs `features`.
pub(crate) fn predicted_fields(
    predictor: &PatchPredictor,
    features: &[[f32; PREDICTOR_FEATURES]],
) -> Vec<Vec<f32>> {
    let mut fields = predictor.predict(features);
    for f in &mut fields {
        f.iter_mut().for_each(|v| *v = floored(*v));
        normalise_field(f);
    }
    fields
}

impl FunctionalityModel for CategoryModel {
    fn category(&self) -> &Category {
        &self.category
    }

    fn patch_labels(&self) -> &[Label] {
        &self.patch_labels
    }

    fn functional_spaces(&self) -> &[LearnedSpace] {
        &self.spaces
    }

    fn label_frequencies(&self) -> Vec<(Label, f64)> {
        let n = self.training.len().max(1) as f64;
        self.patch_labels
            .iter()
            .enumerate()
            .map(|(p, label)| {
                let with = self
                    .training
                    .iter()
                    .filter(|h| h.unary.get(p).is_some_and(Option::is_some))
                    .count();
                (label.clone(), with as f64 / n)
            })
            .collect()
    }

    fn subsets<'q>(
        &'q self,
        query: &'q Query<'q>,
        mode: SubsetMode,
    ) -> Result<Box<dyn SubsetScores + 'q>> {
        Ok(Box::new(crate::subsets::CategorySubsets::new(
            self, query, mode,
        )))
    }

    fn score_query(&self, query: &Query<'_>) -> Result<RawScore> {
        let (fields, source) = query.category_fields(self);
        let patches_missing = fields.iter().all(|f| f.iter().all(|&v| v == 0.0));
        let h = query.described().histograms(&fields);
        let exclude = self.training_indices(query.ancestors());
        Ok(RawScore {
            raw: self.score_histograms(&h, &exclude, source),
            source,
            patches_missing,
        })
    }

    fn normalise(&self, raw: f64, source: FieldSource) -> f64 {
        self.normalise_raw(raw, self.effective_source(source))
    }

    fn category_probability(&self, raw: f64, source: FieldSource) -> f64 {
        self.scale(self.effective_source(source))
            .normalise(raw, Normalisation::Logistic)
    }
}

/// Checks that a training set can make a model.
pub(crate) fn check_training(category: &str, n: usize) -> Result<()> {
    if n < 2 {
        return Err(FuncError::Training(format!(
            "category {category:?} has {n} training shape(s); at least 2 are needed"
        )));
    }
    Ok(())
}
