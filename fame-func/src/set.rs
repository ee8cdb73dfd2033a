//! A set of functionality models that judge shapes together: the knowledge base's models,
//! a program's own, or both.

use fame_geom::{Category, Shape};

use crate::classify::CategoryClassifier;
use crate::error::Result;
use crate::fields::FieldSource;
use crate::kb::{CategoryScore, KnowledgeBase};
use crate::model::FunctionalityModel;
use crate::query::{Query, ScoreOptions, relevant_models};

/// Functionality models that score shapes together, through the [`FunctionalityModel`]
/// trait: whole-shape [`scores`](Self::scores), reverse beam-search
/// [`partial_match`](Self::partial_match) (plausibility, multi-functionality),
/// [`simplified_match`](Self::simplified_match) and the one-call [`score`](Self::score).
///
/// A [`KnowledgeBase`] converts into the set of its models (`ModelSet::from(&kb)`), with its
/// joint category classifiers; its own scoring methods are this set's. A program adds its
/// own models with [`push`](Self::push) (or builds a set of them alone with
/// [`from_models`](Self::from_models)). The joint classifiers judge "which category is
/// this?" only while the set's categories are exactly the knowledge base's, in its order;
/// otherwise each model's own [`FunctionalityModel::category_probability`] does.
///
/// ```
/// use fame_func::{FunctionalityModel, KnowledgeBase, ModelSet};
///
/// let kb = KnowledgeBase::default_model()?;
/// let mut models = ModelSet::from(&kb);
/// assert_eq!(models.len(), kb.models.len());
/// // A second chair model, here the shipped one again; a program would push its own.
/// models.push(kb.model("chair").unwrap() as &dyn FunctionalityModel);
/// assert_eq!(models.len(), kb.models.len() + 1);
/// # Ok::<(), fame_func::FuncError>(())
/// ```
#[derive(Clone, Default)]
pub struct ModelSet<'a> {
    models: Vec<&'a dyn FunctionalityModel>,
    /// The knowledge base's joint classifiers (label fields, predicted fields).
    classifiers: [Option<&'a CategoryClassifier>; 2],
    /// The knowledge base's calibration of the whole-shape plausibility.
    calibration: Option<&'a crate::whole::Calibration>,
    /// The knowledge base's label frequencies of every category.
    category_labels: &'a [crate::kb::CategoryLabels],
}

impl std::fmt::Debug for ModelSet<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelSet")
            .field(
                "categories",
                &self.models.iter().map(|m| m.category()).collect::<Vec<_>>(),
            )
            .field("classifiers", &self.classifiers.map(|c| c.is_some()))
            .finish()
    }
}

impl<'a> From<&'a KnowledgeBase> for ModelSet<'a> {
    fn from(kb: &'a KnowledgeBase) -> Self {
        ModelSet {
            models: kb
                .models
                .iter()
                .map(|m| m as &dyn FunctionalityModel)
                .collect(),
            classifiers: [kb.classifier.as_ref(), kb.predicted_classifier.as_ref()],
            calibration: kb.calibration.as_ref(),
            category_labels: &kb.category_labels,
        }
    }
}

impl<'a> ModelSet<'a> {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The set of `models`, in this order (no joint classifier).
    pub fn from_models(models: impl IntoIterator<Item = &'a dyn FunctionalityModel>) -> Self {
        ModelSet {
            models: models.into_iter().collect(),
            classifiers: [None, None],
            calibration: None,
            category_labels: &[],
        }
    }

    /// How often each label occurs in `category`'s real shapes: its model's
    /// ([`FunctionalityModel::label_frequencies`]) when the set has one that knows, else the
    /// knowledge base's table ([`KnowledgeBase::category_labels`]), else none.
    pub fn label_frequencies(&self, category: &Category) -> Vec<(fame_geom::Label, f64)> {
        let from_model = self
            .models
            .iter()
            .filter(|m| m.category() == category)
            .map(|m| m.label_frequencies())
            .find(|f| !f.is_empty());
        from_model
            .or_else(|| {
                self.category_labels
                    .iter()
                    .find(|c| &c.category == category)
                    .map(|c| c.frequencies.clone())
            })
            .unwrap_or_default()
    }

    /// The calibration of the whole-shape plausibility ([`crate::whole::judge`]): the
    /// knowledge base's, or one set with [`Self::set_calibration`]; `None` judges by the
    /// paper's plausibility.
    pub fn calibration(&self) -> Option<&'a crate::whole::Calibration> {
        self.calibration
    }

    /// Sets the calibration [`Self::calibration`] gives.
    pub fn set_calibration(&mut self, calibration: Option<&'a crate::whole::Calibration>) {
        self.calibration = calibration;
    }

    /// Adds a model at the end.
    pub fn push(&mut self, model: &'a dyn FunctionalityModel) -> &mut Self {
        self.models.push(model);
        self
    }

    /// The number of models.
    pub fn len(&self) -> usize {
        self.models.len()
    }

    /// Whether the set has no model.
    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    /// The model at position `m`. Panics when `m` is not below [`Self::len`].
    pub fn model(&self, m: usize) -> &'a dyn FunctionalityModel {
        self.models[m]
    }

    /// The models, in order.
    pub fn models(&self) -> impl ExactSizeIterator<Item = &'a dyn FunctionalityModel> + '_ {
        self.models.iter().copied()
    }

    /// The position of the first model of `category`, if any.
    pub fn position(&self, category: &Category) -> Option<usize> {
        self.models.iter().position(|m| m.category() == category)
    }

    /// The joint classifier for fields from `source`, when the set's categories are exactly
    /// the classifier's, in its order.
    pub(crate) fn classifier(&self, source: FieldSource) -> Option<&'a CategoryClassifier> {
        let c = match source {
            FieldSource::Labels => self.classifiers[0],
            FieldSource::Predicted => self.classifiers[1],
        }?;
        let same = c.categories.len() == self.models.len()
            && c.categories
                .iter()
                .zip(&self.models)
                .all(|(a, m)| a == m.category().as_str());
        same.then_some(c)
    }

    /// The whole-shape score of `shape` under every model `options` selects, in model order
    /// (see [`ScoreOptions`]: fields from labels or predicted, ancestors left out). Errors
    /// when the shape has no surface samples, or a model fails.
    pub fn scores(&self, shape: &Shape, options: &ScoreOptions) -> Result<Vec<CategoryScore>> {
        let query = Query::new(shape, options)?;
        self.query_scores(&query, &options.categories.models(self, shape))
    }

    /// The whole-shape scores of a prepared query under the models at positions `models`.
    pub fn query_scores(&self, query: &Query<'_>, models: &[usize]) -> Result<Vec<CategoryScore>> {
        let relevant = relevant_models(self, query.shape());
        let mut scores = Vec::with_capacity(models.len());
        for &m in models {
            let model = self.models[m];
            let s = model.score_query(query)?;
            scores.push(CategoryScore {
                category: model.category().clone(),
                raw: s.raw,
                normalised: model.normalise(s.raw, s.source),
                probability: model.category_probability(s.raw, s.source),
                source: s.source,
                relevant: relevant.contains(&m),
                patches_missing: s.patches_missing,
            });
        }
        let mut raw = vec![None; self.models.len()];
        for (&m, s) in models.iter().zip(&scores) {
            raw[m] = Some((s.raw, s.source));
        }
        let probabilities = self.category_probabilities(&raw);
        for (&m, s) in models.iter().zip(&mut scores) {
            if let Some(p) = probabilities[m] {
                s.probability = p;
            }
        }
        Ok(scores)
    }

    /// Every model's category probability for a shape whose raw score under model `m`, and
    /// where its fields came from, are `raw[m]` (`None` where the model did not score it):
    /// the joint classifier's ([`crate::classify`]) when every model scored the shape from
    /// one source and the set has a classifier for it, else each model's own
    /// [`FunctionalityModel::category_probability`] (`None` where a model did not score the
    /// shape).
    pub fn category_probabilities(&self, raw: &[Option<(f64, FieldSource)>]) -> Vec<Option<f64>> {
        let joint = (|| {
            let source = raw.first()?.as_ref()?.1;
            let values: Vec<f64> = raw
                .iter()
                .map(|r| r.filter(|r| r.1 == source).map(|r| r.0))
                .collect::<Option<_>>()?;
            if values.len() != self.models.len() {
                return None;
            }
            self.classifier(source)?.probabilities(&values)
        })();
        match joint {
            Some(p) => p.into_iter().map(Some).collect(),
            None => raw
                .iter()
                .zip(&self.models)
                .map(|(r, model)| r.map(|(v, source)| model.category_probability(v, source)))
                .collect(),
        }
    }
}
