//! The knowledge base: one [`CategoryModel`] per category, and how a shape is scored by it.

use std::path::Path;

use fame_geom::{Category, Label, Shape};
use serde::{Deserialize, Serialize};

use crate::classify::CategoryClassifier;
use crate::error::{FuncError, Result};
use crate::fields::{DescribedShape, FieldSource, weight_field_key};
use crate::model::CategoryModel;
use crate::partial::PartialParams;
use crate::query::{Query, ScoreOptions};
use crate::set::ModelSet;

/// The format written by [`KnowledgeBase::to_json`] and the only one read.
pub const FORMAT: &str = "fame-kb/2";

/// One category's score of a shape or part subset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CategoryScore {
    /// The category.
    pub category: Category,
    /// The raw score `1 - sum w d` (for a model of a program's own, its raw score).
    pub raw: f64,
    /// The normalised score in `[0, 1]` (the model's [`crate::Normalisation`]): how well
    /// the shape supports the category's functionality, against the category's own shapes.
    pub normalised: f64,
    /// The probability that the shape is of the category. It answers "which category is
    /// this?" (the highest probability), where [`Self::normalised`] answers "how plausible
    /// is it as one?". When every model scored the shape, it is the knowledge base's joint
    /// classifier over all their raw scores ([`crate::classify`]); else the category's own
    /// logistic calibration of its raw score alone ([`crate::Normalisation::Logistic`]).
    /// Both take the training shapes' category frequencies as the prior.
    pub probability: f64,
    /// Where the weight fields came from.
    pub source: FieldSource,
    /// Whether the shape declares (or inherited) the category.
    pub relevant: bool,
    /// Whether every patch of the category is missing on the shape (no weight anywhere):
    /// the score then only says that the category's patches were not found.
    pub patches_missing: bool,
}

/// The category models of a knowledge base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnowledgeBase {
    /// The format, [`FORMAT`].
    pub format: String,
    /// The models, in category-name order.
    pub models: Vec<CategoryModel>,
    /// The joint category classifier over every model's raw score with label fields
    /// ([`crate::classify`]); `None` for fewer than two models or a file without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub classifier: Option<CategoryClassifier>,
    /// The same with predicted fields.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_classifier: Option<CategoryClassifier>,
    /// The calibration of the whole-shape plausibility ([`crate::whole`]), fitted on shapes
    /// people judged; `None` in a file without one, whose [`Self::score`] then gives the
    /// paper's plausibility.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<crate::whole::Calibration>,
    /// How often each label occurs in the training shapes of every category, those with
    /// too few shapes for a model included ([`crate::check`]'s key part takes a category's
    /// functional core from it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub category_labels: Vec<CategoryLabels>,
}

/// How often each label occurs in one category's training shapes
/// ([`KnowledgeBase::category_labels`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryLabels {
    /// The category.
    pub category: Category,
    /// Its training shapes.
    pub shapes: usize,
    /// Per label, the share of those shapes with a part of it, in label order.
    pub frequencies: Vec<(Label, f64)>,
}

impl KnowledgeBase {
    /// A knowledge base of these models (no joint classifier). Errors when a model is
    /// inconsistent ([`CategoryModel::validate`]).
    pub fn from_models(models: Vec<CategoryModel>) -> Result<Self> {
        for m in &models {
            m.validate()?;
        }
        Ok(KnowledgeBase {
            format: FORMAT.to_string(),
            models,
            classifier: None,
            predicted_classifier: None,
            calibration: None,
            category_labels: Vec::new(),
        })
    }

    /// The model of `category`, if any.
    pub fn model(&self, category: &str) -> Option<&CategoryModel> {
        self.models.iter().find(|m| m.category.as_str() == category)
    }

    /// The whole-shape score of `shape` under every model `options` selects, in model order
    /// (see [`ScoreOptions`]: fields from labels or predicted, ancestors left out). Errors
    /// when the shape has no surface samples. [`ModelSet::scores`] on this knowledge base's
    /// models.
    pub fn scores(&self, shape: &Shape, options: &ScoreOptions) -> Result<Vec<CategoryScore>> {
        ModelSet::from(self).scores(shape, options)
    }

    /// The whole-shape scores of a prepared query under the models `models` (indices into
    /// [`Self::models`]).
    pub fn query_scores(&self, query: &Query<'_>, models: &[usize]) -> Result<Vec<CategoryScore>> {
        ModelSet::from(self).query_scores(query, models)
    }

    /// Predicts every model's weight fields on `shape` from its geometry (ignoring its
    /// labels and any stored fields) and stores them on its parts as the sample fields named
    /// [`weight_field_key`], which label-field scoring then uses in place of the labels.
    pub fn predict_fields(&self, shape: &mut Shape) {
        let described = DescribedShape::new(shape, None);
        let features = described.predictor_features();
        for m in &self.models {
            let fields = m.predictor.predict(&features);
            for (p, f) in fields.into_iter().enumerate() {
                let key = weight_field_key(m.category.as_str(), p);
                let mut start = 0;
                for part in &mut shape.parts {
                    let n = part.samples.len();
                    part.sample_fields
                        .insert(key.clone(), f[start..start + n].to_vec());
                    start += n;
                }
            }
        }
    }

    /// Part labels of `shape` predicted by the model of `category` (see
    /// [`CategoryModel::predict_part_labels`]), one per part. Errors when the knowledge
    /// base has no model of that category.
    pub fn predict_part_labels(&self, shape: &Shape, category: &str) -> Result<Vec<Option<Label>>> {
        let m = self.model(category).ok_or_else(|| {
            FuncError::InvalidArgument(format!(
                "the knowledge base has no model of category {category:?}"
            ))
        })?;
        Ok(m.predict_part_labels(shape))
    }

    /// The functional spaces of `shape` that the model of `category` checks, judged on the
    /// whole shape: for each patch of one of the model's labels, its learned space (or the
    /// label's hand-made box), whether it is obstructed, and boxes to draw it with
    /// ([`crate::obstruction::SpaceCheck::verdicts`]). Errors when the knowledge base has no
    /// model of that category. A shape without part labels has no patches, so none.
    pub fn functional_spaces(
        &self,
        shape: &Shape,
        category: &str,
    ) -> Result<Vec<crate::obstruction::SpaceVerdict>> {
        let m = self.model(category).ok_or_else(|| {
            FuncError::InvalidArgument(format!(
                "the knowledge base has no model of category {category:?}"
            ))
        })?;
        let spaces = crate::obstruction::FunctionalSpaces::new(shape);
        Ok(spaces
            .check(&m.patch_labels, &m.spaces)
            .verdicts(&spaces, fame_graph::PartSet::first_n(shape.parts.len())))
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| FuncError::InvalidArgument(e.to_string()))
    }

    /// Parses JSON written by [`Self::to_json`]; `path` names the source in errors. The
    /// histograms must have the sizes scoring indexes them with (one unary histogram per
    /// proto-patch, one binary histogram per pair).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        // The format is checked first, so that an old file gets that error and not the
        // first field it lacks.
        #[derive(Deserialize)]
        struct Header {
            #[serde(default)]
            format: Option<String>,
        }
        let parse_error = |e: serde_json::Error| FuncError::Parse {
            path: path.to_path_buf(),
            field: format!("line {} column {}", e.line(), e.column()),
            message: e.to_string(),
        };
        let header: Header = serde_json::from_str(text).map_err(parse_error)?;
        if header.format.as_deref() != Some(FORMAT) {
            return Err(FuncError::Parse {
                path: path.to_path_buf(),
                field: "format".into(),
                message: format!(
                    "is {}, this fame reads {FORMAT:?}; retrain the knowledge base with `fame train`",
                    header.format.map_or(
                        "absent (a knowledge base of an older fame)".to_string(),
                        |f| format!("{f:?}")
                    )
                ),
            });
        }
        let kb: Self = serde_json::from_str(text).map_err(parse_error)?;
        for (m, model) in kb.models.iter().enumerate() {
            model.check().map_err(|(field, message)| FuncError::Parse {
                path: path.to_path_buf(),
                field: format!("models[{m}].{field}"),
                message,
            })?;
        }
        let names: Vec<&str> = kb.models.iter().map(|m| m.category.as_str()).collect();
        for (field, c) in [
            ("classifier", &kb.classifier),
            ("predicted_classifier", &kb.predicted_classifier),
        ] {
            let Some(c) = c else { continue };
            let bad = |sub: &str, message: String| FuncError::Parse {
                path: path.to_path_buf(),
                field: format!("{field}.{sub}"),
                message,
            };
            if c.categories
                .iter()
                .map(String::as_str)
                .ne(names.iter().copied())
            {
                return Err(bad(
                    "categories",
                    "must name the models' categories, in model order".into(),
                ));
            }
            c.check().map_err(|(sub, message)| bad(&sub, message))?;
        }
        Ok(kb)
    }

    /// The joint classifier for fields from `source`, if the knowledge base has one.
    pub fn classifier(&self, source: FieldSource) -> Option<&CategoryClassifier> {
        match source {
            FieldSource::Labels => self.classifier.as_ref(),
            FieldSource::Predicted => self.predicted_classifier.as_ref(),
        }
    }

    /// Every model's category probability for a shape whose raw score under model `m`, and
    /// where its fields came from, are `raw[m]` ([`ModelSet::category_probabilities`] on
    /// this knowledge base's models).
    pub fn category_probabilities(&self, raw: &[Option<(f64, FieldSource)>]) -> Vec<Option<f64>> {
        ModelSet::from(self).category_probabilities(raw)
    }

    /// Writes the knowledge base as JSON to `path`, atomically (a temporary file in the same
    /// folder, then a rename), so an existing file is never left half-written.
    pub fn save(&self, path: &Path) -> Result<()> {
        fame_geom::io::write_atomic(path, self.to_json()?.as_bytes())?;
        Ok(())
    }

    /// Reads a knowledge base written by [`Self::save`]; files larger than
    /// [`fame_geom::io::Limits::default`]'s `max_file_bytes` are refused.
    pub fn load(path: &Path) -> Result<Self> {
        // The loaders' file-size limit (512 MiB by default) bounds what is read into memory.
        let bytes = fame_geom::io::read_file_limited(path, &fame_geom::io::Limits::default())?;
        let text = String::from_utf8(bytes).map_err(|e| FuncError::Parse {
            path: path.to_path_buf(),
            field: "(file)".into(),
            message: format!("not UTF-8 text: {e}"),
        })?;
        Self::from_json(&text, path)
    }

    /// The knowledge base this crate ships: [`Self::train`] on the shipped shape library
    /// (`fame train`, which reproduces it byte for byte), one model per category with enough
    /// shapes, with their patch predictors and the category classifiers. Built into the crate
    /// by the default-on `default-model` feature, so scoring needs no file; parsed on every
    /// call (tens of milliseconds), so keep the result.
    ///
    /// ```
    /// let kb = fame_func::KnowledgeBase::default_model()?;
    /// assert!(kb.model("chair").is_some());
    /// # Ok::<(), fame_func::FuncError>(())
    /// ```
    #[cfg(feature = "default-model")]
    pub fn default_model() -> Result<Self> {
        Self::from_json(DEFAULT_MODEL_JSON, Path::new(DEFAULT_MODEL_NAME))
    }

    /// Judges a prepared shape ([`crate::prepare`], [`crate::load`]) the one obvious way:
    /// reverse beam-search partial matching ([`Self::partial_match`]) against every category
    /// model, with the default parameters (weight fields from the part labels, or predicted
    /// by each model when no part is labelled; the shape's ancestors left out of the models),
    /// then the whole shape judged ([`crate::whole::judge`]: every part earning its place,
    /// the tests of [`crate::check`], the knowledge base's calibration). Its
    /// [`crate::whole::Judgement::plausibility`] is the headline score, the probability that a
    /// person would keep the shape; [`crate::whole::Judgement::paper`] is the paper's, taken
    /// from the shape's own category or, for a shape of no known category, its most
    /// probable one ([`crate::PartialMatch::judged`]). A shape without surface samples is refused
    /// ([`FuncError::Unsampled`]).
    pub fn score(&self, shape: &Shape) -> Result<crate::whole::Judgement> {
        let matched = self.partial_match(shape, &PartialParams::for_any_category())?;
        Ok(crate::whole::judge(
            shape,
            &ModelSet::from(self),
            matched,
            &crate::check::CheckParams::default(),
        ))
    }
}

/// The shipped knowledge base, as `fame train` writes it.
#[cfg(feature = "default-model")]
const DEFAULT_MODEL_JSON: &str = include_str!("../model/default-kb.json");

/// How errors name the shipped knowledge base.
#[cfg(feature = "default-model")]
const DEFAULT_MODEL_NAME: &str = "fame-func/model/default-kb.json (built in)";
