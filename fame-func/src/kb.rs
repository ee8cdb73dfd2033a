//! The knowledge base: one [`CategoryModel`] per category, trained from labelled shapes.

use std::collections::BTreeSet;
use std::path::Path;

use fame_geom::Shape;
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::hist::{BINARY_LEN, BLOCKS, KNN_K, UNARY_LEN, block_distances, pair_count, raw_score};
use crate::model::{
    CategoryModel, DescribedShape, Normalisation, check_training, learn_block_weights, pairwise_auc,
};

/// Options of [`KnowledgeBase::train`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainParams {
    /// Categories with fewer training shapes get no model (at least 2).
    pub min_shapes: usize,
    /// The normalisation of every model.
    pub normalisation: Normalisation,
}

impl Default for TrainParams {
    fn default() -> Self {
        Self {
            min_shapes: 2,
            normalisation: Normalisation::Paper,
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

/// The category models of a knowledge base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnowledgeBase {
    /// The models, in category-name order.
    pub models: Vec<CategoryModel>,
}

impl KnowledgeBase {
    /// Trains one model per category of `shapes` (the first entry of `Shape::categories`;
    /// shapes without a category only serve as out-of-category examples) with at least
    /// `params.min_shapes` shapes. Deterministic.
    pub fn train(
        shapes: &[Shape],
        params: &TrainParams,
    ) -> Result<(Self, Vec<CategoryTrainReport>)> {
        if params.min_shapes < 2 {
            return Err(FuncError::InvalidArgument(
                "min_shapes must be at least 2".into(),
            ));
        }
        let cat_of: Vec<Option<String>> = shapes
            .iter()
            .map(|s| s.categories.first().map(|c| c.as_str().to_string()))
            .collect();
        let names: BTreeSet<&str> = cat_of.iter().flatten().map(String::as_str).collect();
        let described: Vec<DescribedShape> = shapes
            .iter()
            .map(|s| DescribedShape::new(s, None))
            .collect();
        let mut models = Vec::new();
        let mut reports = Vec::new();
        for cat in names {
            let members: Vec<usize> = (0..shapes.len())
                .filter(|&i| cat_of[i].as_deref() == Some(cat))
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
            let hists: Vec<_> = (0..shapes.len())
                .map(|i| {
                    let w = described[i].weights(&shapes[i], cat, &patch_labels);
                    described[i].histograms(&w)
                })
                .collect();
            let training: Vec<_> = members.iter().map(|&i| hists[i].clone()).collect();
            let d_in: Vec<[f64; BLOCKS]> = (0..members.len())
                .map(|j| block_distances(&training[j], &training, Some(j), KNN_K))
                .collect();
            let d_out: Vec<[f64; BLOCKS]> = (0..shapes.len())
                .filter(|i| !members.contains(i))
                .map(|i| block_distances(&hists[i], &training, None, KNN_K))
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
            models.push(CategoryModel {
                category: cat.to_string(),
                patch_labels,
                training_names: members.iter().map(|&i| shapes[i].name.clone()).collect(),
                training,
                weights,
                in_scores,
                out_scores,
                normalisation: params.normalisation,
            });
        }
        if models.is_empty() {
            return Err(FuncError::Training(
                "no category has enough labelled shapes".into(),
            ));
        }
        Ok((Self { models }, reports))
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

    /// Writes the knowledge base as JSON to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json()?).map_err(|source| FuncError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads a knowledge base written by [`Self::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| FuncError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, path)
    }
}
