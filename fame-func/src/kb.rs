//! The knowledge base: one [`CategoryModel`] per category, trained from labelled shapes.

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use fame_geom::{Label, Shape};
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::hist::{
    BINARY_LEN, BLOCKS, KNN_K, PatchHistograms, UNARY_LEN, block_distances, pair_count, pair_index,
    raw_score,
};
use crate::model::{
    CategoryModel, DescribedShape, FunctionalityModel, Normalisation, check_training, fit_logistic,
    learn_block_weights, pairwise_auc, weight_field_key,
};
use crate::predict::{PREDICTOR_FEATURES, PatchPredictor, PredictorExample};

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
}

impl Default for TrainParams {
    fn default() -> Self {
        Self {
            min_shapes: 2,
            normalisation: Normalisation::BetaProduct,
            k: KNN_K,
            absent_as_missing: true,
        }
    }
}

/// What training measured, per category.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryTrainReport {
    /// The category.
    pub category: String,
    /// Training shapes of the category.
    pub n_in: usize,
    /// Shapes of other categories.
    pub n_out: usize,
    /// AUC of leave-one-out in-category versus out-of-category raw scores, learned weights.
    pub auc_learned: f64,
    /// The same with uniform weights (1/17).
    pub auc_uniform: f64,
}

/// Labelled shapes prepared for training: their descriptors are computed once, and their
/// patch histograms once per category, so that many knowledge bases can be trained from
/// subsets of them (leave-one-shape-out evaluation) at the cost of the kNN distances alone.
#[derive(Debug)]
pub struct TrainingSet<'a> {
    shapes: &'a [Shape],
    described: Vec<DescribedShape>,
    features: Vec<Vec<[f32; PREDICTOR_FEATURES]>>,
    cat_of: Vec<Option<String>>,
    hists: RefCell<HistCache>,
}

/// Histograms per (shape, category, patch labels).
type HistCache = HashMap<(usize, String, Vec<String>), PatchHistograms>;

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
            hists: RefCell::new(HashMap::new()),
        }
    }

    /// The shapes.
    pub fn shapes(&self) -> &'a [Shape] {
        self.shapes
    }

    /// The described form of shape `i`.
    pub fn described(&self, i: usize) -> &DescribedShape {
        &self.described[i]
    }

    fn histograms(&self, i: usize, cat: &str, patch_labels: &[String]) -> PatchHistograms {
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
        let k = params.k;
        let shapes = self.shapes;
        let active: Vec<usize> = (0..shapes.len())
            .filter(|&i| Some(i) != leave_out)
            .collect();
        let names: BTreeSet<&str> = active
            .iter()
            .filter_map(|&i| self.cat_of[i].as_deref())
            .collect();
        let mut models = Vec::new();
        let mut reports = Vec::new();
        for cat in names {
            let members: Vec<usize> = active
                .iter()
                .copied()
                .filter(|&i| self.cat_of[i].as_deref() == Some(cat))
                .collect();
            if members.len() < params.min_shapes {
                continue;
            }
            check_training(cat, members.len())?;
            let labels: BTreeSet<String> = members
                .iter()
                .flat_map(|&i| shapes[i].parts.iter())
                .filter_map(|p| p.label.as_ref().map(|l| l.as_str().to_string()))
                .collect();
            let patch_labels: Vec<String> = labels.into_iter().collect();
            if patch_labels.is_empty() {
                continue;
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
            let d_in: Vec<[f64; BLOCKS]> = (0..members.len())
                .map(|j| block_distances(&queries[j], &training, Some(j), k))
                .collect();
            let d_out: Vec<[f64; BLOCKS]> = active
                .iter()
                .filter(|i| !members.contains(i))
                .map(|&i| {
                    block_distances(&self.histograms(i, cat, &patch_labels), &training, None, k)
                })
                .collect();
            let weights = learn_block_weights(&d_in, &d_out);
            let uniform = [1.0 / BLOCKS as f64; BLOCKS];
            reports.push(CategoryTrainReport {
                category: cat.to_string(),
                n_in: d_in.len(),
                n_out: d_out.len(),
                auc_learned: pairwise_auc(&weights, &d_in, &d_out),
                auc_uniform: pairwise_auc(&uniform, &d_in, &d_out),
            });
            let mut in_scores: Vec<f64> = d_in.iter().map(|d| raw_score(&weights, d)).collect();
            let mut out_scores: Vec<f64> = d_out.iter().map(|d| raw_score(&weights, d)).collect();
            in_scores.sort_by(f64::total_cmp);
            out_scores.sort_by(f64::total_cmp);
            let calibration = fit_logistic(&in_scores, &out_scores);
            let member_weights: Vec<Vec<Vec<f32>>> = members
                .iter()
                .map(|&i| self.described[i].weights(&shapes[i], cat, &patch_labels))
                .collect();
            let examples: Vec<PredictorExample<'_>> = members
                .iter()
                .zip(&member_weights)
                .map(|(&i, w)| PredictorExample {
                    features: &self.features[i],
                    weights: w,
                })
                .collect();
            let predictor = PatchPredictor::train(patch_labels.len(), &examples);
            models.push(CategoryModel {
                category: cat.to_string(),
                patch_labels,
                training_names: members.iter().map(|&i| shapes[i].name.clone()).collect(),
                training,
                weights,
                in_scores,
                out_scores,
                normalisation: params.normalisation,
                k,
                calibration,
                predictor,
            });
        }
        if models.is_empty() {
            return Err(FuncError::Training(
                "no category has enough labelled shapes".into(),
            ));
        }
        Ok((KnowledgeBase { models }, reports))
    }
}

/// `h` with every patch of zero mass, and every pair involving one, marked absent.
fn mark_absent(h: &PatchHistograms) -> PatchHistograms {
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

/// One category's score of a shape or part subset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryScore {
    /// The category.
    pub category: String,
    /// The raw score `1 - sum w d`.
    pub raw: f64,
    /// The normalised score in `[0, 1]`.
    pub normalised: f64,
}

/// Checks that a stored patch predictor fits a model of `patches` proto-patches (see
/// [`PatchPredictor`]); the error names the model and the field.
fn check_predictor(p: &PatchPredictor, patches: usize, path: &Path, m: usize) -> Result<()> {
    p.check(patches).map_err(|(field, message)| FuncError::Parse {
        path: path.to_path_buf(),
        field: format!("models[{m}].predictor.{field}"),
        message,
    })
}

/// The category models of a knowledge base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnowledgeBase {
    /// The models, in category-name order.
    pub models: Vec<CategoryModel>,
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

    /// The model of `category`, if any.
    pub fn model(&self, category: &str) -> Option<&CategoryModel> {
        self.models.iter().find(|m| m.category == category)
    }

    /// Every category's score of the parts `parts` of `shape` (all parts when `None`); the
    /// descriptors are computed once.
    pub fn scores(&self, shape: &Shape, parts: Option<&[usize]>) -> Vec<CategoryScore> {
        let described = DescribedShape::new(shape, parts);
        self.models
            .iter()
            .map(|m| {
                let raw = m.score_described(shape, &described);
                CategoryScore {
                    category: m.category.clone(),
                    raw,
                    normalised: m.normalise_raw(raw),
                }
            })
            .collect()
    }

    /// Predicts every model's weight fields on `shape` from its descriptors (ignoring its
    /// labels and any stored fields) and stores them on its parts as the sample fields named
    /// [`weight_field_key`], which the scorer then uses in place of the label rule: how an
    /// unlabelled shape is scored, and how its fields travel into offspring.
    pub fn predict_fields(&self, shape: &mut Shape) {
        let described = DescribedShape::new(shape, None);
        for m in &self.models {
            let fields = m.predictor.predict(&described.predictor_features());
            for (p, f) in fields.into_iter().enumerate() {
                let key = weight_field_key(&m.category, p);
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
    /// [`FunctionalityModel::predict_part_labels`]), one per part. Errors when the knowledge
    /// base has no model of that category.
    pub fn predict_part_labels(&self, shape: &Shape, category: &str) -> Result<Vec<Option<Label>>> {
        let m = self.model(category).ok_or_else(|| {
            FuncError::InvalidArgument(format!(
                "the knowledge base has no model of category {category:?}"
            ))
        })?;
        Ok(m.predict_part_labels(shape))
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| FuncError::InvalidArgument(e.to_string()))
    }

    /// Parses JSON written by [`Self::to_json`]; `path` names the source in errors. The
    /// histograms must have the sizes scoring indexes them with (one unary histogram per
    /// proto-patch, one binary histogram per pair).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let kb: Self = serde_json::from_str(text).map_err(|e| FuncError::Parse {
            path: path.to_path_buf(),
            field: format!("line {} column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        for (m, model) in kb.models.iter().enumerate() {
            let patches = model.patch_labels.len();
            check_predictor(&model.predictor, patches, path, m)?;
            for (t, training) in model.training.iter().enumerate() {
                let field = format!("models[{m}].training[{t}]");
                let lists = [
                    ("unary", &training.unary, patches, UNARY_LEN),
                    ("binary", &training.binary, pair_count(patches), BINARY_LEN),
                ];
                for (name, list, count, len) in lists {
                    let bad = |message: String| FuncError::Parse {
                        path: path.to_path_buf(),
                        field: format!("{field}.{name}"),
                        message,
                    };
                    if list.len() != count {
                        return Err(bad(format!(
                            "has {} histograms; {patches} proto-patches need {count}",
                            list.len()
                        )));
                    }
                    if let Some(k) = list
                        .iter()
                        .position(|h| h.as_ref().is_some_and(|h| h.len() != len))
                    {
                        return Err(bad(format!("histogram {k} does not have {len} bins")));
                    }
                }
            }
        }
        Ok(kb)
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
}
