//! A shape prepared for scoring, and which category models score it.
//!
//! **One scale.** A shape is compared with the training shapes the way a training shape is
//! compared with the others when the normalisation is fitted: leave-one-out. So a query
//! leaves out of every model's kNN the training shapes it is made of, its *ancestors*: the
//! shapes named by its parts' [`Part::origin`](fame_geom::Part::origin) (an offspring's parts
//! name the library shapes they came from) and the shape's own name. A library shape then
//! scores exactly its leave-one-out score, an offspring is not flattered by near copies of
//! its parents, and a shape never seen leaves nothing out.

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex, OnceLock};

use fame_geom::{Category, Shape};

use crate::error::{FuncError, Result};
use crate::fields::{DescribedShape, FieldSource, Patches};
#[cfg(doc)]
use crate::kb::KnowledgeBase;
use crate::model::CategoryModel;
use crate::predict::PREDICTOR_FEATURES;
use crate::set::ModelSet;
use crate::subsets::SplitStore;

/// Which category models score a shape.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Categories {
    /// The shape's own categories (declared, or inherited from its parents) that the
    /// knowledge base models, or every model when it models none of them (paper: "the
    /// categories indicate which functionality models should be used").
    #[default]
    Relevant,
    /// Every model (to find functionality nobody expected).
    All,
    /// These categories (those without a model are skipped).
    Only(Vec<Category>),
}

impl Categories {
    /// The positions in `models` of the models that score `shape`, in model order (a
    /// [`KnowledgeBase`] converts: `categories.models(&kb.into(), shape)`).
    pub fn models(&self, models: &ModelSet<'_>, shape: &Shape) -> Vec<usize> {
        let all = || (0..models.len()).collect::<Vec<_>>();
        match self {
            Categories::All => all(),
            Categories::Only(names) => (0..models.len())
                .filter(|&m| names.iter().any(|n| n == models.model(m).category()))
                .collect(),
            Categories::Relevant => {
                let own = relevant_models(models, shape);
                if own.is_empty() { all() } else { own }
            }
        }
    }
}

/// The positions in `models` of the models of `shape`'s own categories.
pub(crate) fn relevant_models(models: &ModelSet<'_>, shape: &Shape) -> Vec<usize> {
    (0..models.len())
        .filter(|&m| shape.categories.contains(models.model(m).category()))
        .collect()
}

/// How a shape is scored: where its fields come from, which models score it, and whether
/// its ancestors are left out (see the module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScoreOptions {
    /// Where the weight fields come from ([`Patches::Auto`]: labels when the shape has any).
    pub patches: Patches,
    /// Which models score the shape ([`Categories::Relevant`]).
    pub categories: Categories,
    /// Leave the shape's ancestors out of every model's kNN (on by default).
    pub leave_out_ancestors: bool,
}

impl Default for ScoreOptions {
    fn default() -> Self {
        ScoreOptions {
            patches: Patches::Auto,
            categories: Categories::Relevant,
            leave_out_ancestors: true,
        }
    }
}

/// A shape prepared for scoring: the source of its weight fields, its ancestors, and, made
/// on first use and then shared by every model that scores the query, its described samples
/// and the predictor's inputs. [`CategoryModel`]s also share the per-part split of their
/// weight fields through it (see [`crate::SubsetScorer`]); a model of a program's own that
/// never asks for the description does not pay for it.
#[derive(Debug)]
pub struct Query<'s> {
    pub(crate) shape: &'s Shape,
    described: OnceLock<DescribedShape>,
    pub(crate) source: FieldSource,
    features: OnceLock<Vec<[f32; PREDICTOR_FEATURES]>>,
    pub(crate) ancestors: BTreeSet<String>,
    /// The weight fields split by parts, shared by the category models scoring the query.
    pub(crate) split: Arc<Mutex<SplitStore>>,
}

impl Clone for Query<'_> {
    /// A copy with the same description; the split fields are computed again when needed.
    fn clone(&self) -> Self {
        Query {
            shape: self.shape,
            described: self.described.clone(),
            source: self.source,
            features: self.features.clone(),
            ancestors: self.ancestors.clone(),
            split: Arc::default(),
        }
    }
}

impl<'s> Query<'s> {
    /// Prepares `shape` for scoring (its samples are described when a model first asks).
    /// Errors when it has no surface samples (a shape is never scored as if it were empty:
    /// sample it first, see `fame_geom::sample_surface`).
    pub fn new(shape: &'s Shape, options: &ScoreOptions) -> Result<Self> {
        if shape.parts.iter().all(|p| p.samples.is_empty()) {
            return Err(FuncError::Unsampled {
                shape: shape.name.clone(),
                parts: shape.parts.len(),
            });
        }
        let ancestors = if options.leave_out_ancestors {
            ancestors(shape)
        } else {
            BTreeSet::new()
        };
        Ok(Query {
            shape,
            described: OnceLock::new(),
            source: options.patches.source_for(shape),
            features: OnceLock::new(),
            ancestors,
            split: Arc::default(),
        })
    }

    /// [`Self::new`] on an already described shape (all parts of `shape`).
    pub fn from_described(
        shape: &'s Shape,
        described: DescribedShape,
        options: &ScoreOptions,
    ) -> Result<Self> {
        let query = Self::new(shape, options)?;
        let _ = query.described.set(described);
        Ok(query)
    }

    /// The shape.
    pub fn shape(&self) -> &'s Shape {
        self.shape
    }

    /// Where its fields come from (asked for: a model without a predictor scores predicted
    /// fields from labels).
    pub fn source(&self) -> FieldSource {
        self.source
    }

    /// The training shapes it leaves out (see the module docs).
    pub fn ancestors(&self) -> &BTreeSet<String> {
        &self.ancestors
    }

    /// Its described samples: every sample of the shape with its 18 descriptors (described
    /// on the first call, about 10 ms for 2,000 samples).
    pub fn described(&self) -> &DescribedShape {
        self.described
            .get_or_init(|| DescribedShape::new(self.shape, None))
    }

    /// The predictor's inputs of every sample, when the query's fields are predicted
    /// ([`FieldSource::Predicted`]); computed on the first call.
    pub fn predictor_features(&self) -> Option<&[[f32; PREDICTOR_FEATURES]]> {
        (self.source == FieldSource::Predicted).then(|| {
            self.features
                .get_or_init(|| self.described().predictor_features())
                .as_slice()
        })
    }

    /// The weight fields of `model` on the query, and the source they really came from
    /// (labels when the model has no predictor).
    pub(crate) fn category_fields(&self, model: &CategoryModel) -> (Vec<Vec<f32>>, FieldSource) {
        let source = model.effective_source(self.source);
        let fields = model.fields(
            self.shape,
            self.described(),
            self.predictor_features(),
            source,
        );
        (fields, source)
    }
}

/// The ancestors of a shape: the names in its parts' origins and its own name.
pub fn ancestors(shape: &Shape) -> BTreeSet<String> {
    let mut out: BTreeSet<String> = shape
        .parts
        .iter()
        .filter_map(|p| p.origin.clone())
        .collect();
    out.insert(shape.name.clone());
    out
}

/// Makes a shape ready for scoring as `fame import` does: detects the contacts between parts
/// that have none (fame-geom's contact detector, default tolerance) and, when the shape has no
/// surface samples at all, draws [`fame_geom::DEFAULT_SAMPLES_PER_SHAPE`] of them with `seed`.
/// Returns the number of contacts added. Errors when the result is not a valid shape.
pub fn prepare(shape: &mut Shape, seed: u64) -> Result<usize> {
    prepare_with_samples(shape, fame_geom::DEFAULT_SAMPLES_PER_SHAPE, seed)
}

/// [`prepare`] drawing `samples` surface samples (when the shape has none) instead of the
/// default count: what `fame import --samples N` does.
pub fn prepare_with_samples(shape: &mut Shape, samples: usize, seed: u64) -> Result<usize> {
    let added = fame_geom::add_detected_contacts(shape, &fame_geom::ContactParams::default());
    if shape.parts.iter().all(|p| p.samples.is_empty()) {
        fame_geom::sample_surface(shape, samples, seed);
    }
    shape.validate()?;
    Ok(added)
}
