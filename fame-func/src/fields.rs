//! A query's proto-patch weight fields: where they come from, and the shape's samples and
//! descriptors they weigh ([`DescribedShape`]).
//!
//! **A query's weight fields** come from one of two sources ([`FieldSource`]):
//! * [`FieldSource::Labels`]: the query's own part labels, by the same rule (a part that
//!   carries a stored field named [`weight_field_key`] `"<category>/<p>"` in
//!   `Part::sample_fields` uses it instead). Fast, and what a labelled shape or an offspring of
//!   labelled parts has.
//! * [`FieldSource::Predicted`]: the model's own [`PatchPredictor`](crate::predict::PatchPredictor) predicts where its patches
//!   are on the query (Hu et al.; paper section 4), from the query's geometry alone. A board
//!   that could be sat on then counts as a chair's seat. Probabilities below
//!   [`PREDICTED_FLOOR`] are cut (continuously) to zero.
//!
//! Either way each field is normalised to sum 1 over the evaluated samples; a patch with no
//! weight gives all-zero histograms (a shape without a chair's seat is far from every chair).
//! Each source has its own [`ScoreScale`](crate::ScoreScale), fitted on training shapes whose fields were
//! obtained the same way, so every score lands on one scale.

use fame_geom::{Label, Shape};
use serde::{Deserialize, Serialize};

use crate::descriptor::{POINT_FEATURE_DIM, ShapePoints, point_descriptors};
use crate::hist::{PatchHistograms, proportions};
use crate::histogram::patch_histograms;
use crate::predict::PREDICTOR_FEATURES;

/// The name of the per-sample field holding patch `patch` of `category`.
pub fn weight_field_key(category: &str, patch: usize) -> String {
    format!("{category}/{patch}")
}

/// Predicted patch probabilities up to this value count as no weight; above it the weight is
/// `(p - floor) / (1 - floor)`, which is continuous in `p`. It keeps the long tail of small
/// probabilities a network gives every point out of the histograms, and keeps each patch on
/// the few parts that carry it, which partial matching's caches rely on.
pub const PREDICTED_FLOOR: f32 = 0.1;

/// Where a query's proto-patch weight fields come from (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldSource {
    /// The query's part labels (and fields stored on its parts).
    Labels,
    /// Predicted by each category model on the query.
    Predicted,
}

impl std::fmt::Display for FieldSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FieldSource::Labels => "labels",
            FieldSource::Predicted => "predicted",
        })
    }
}

/// Which [`FieldSource`] scoring uses for a shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Patches {
    /// The labels when any part of the shape is labelled, else predicted fields: a user's
    /// unlabelled shape is never scored as if every patch were missing.
    #[default]
    Auto,
    /// Always the labels.
    Labels,
    /// Always predicted fields.
    Predicted,
}

impl Patches {
    /// The source used for `shape`.
    pub fn source_for(self, shape: &Shape) -> FieldSource {
        match self {
            Patches::Labels => FieldSource::Labels,
            Patches::Predicted => FieldSource::Predicted,
            Patches::Auto => {
                if shape.parts.iter().any(|p| p.label.is_some()) {
                    FieldSource::Labels
                } else {
                    FieldSource::Predicted
                }
            }
        }
    }
}

/// A shape's samples and their descriptors, computed once and shared by every category.
#[derive(Clone, Debug)]
pub struct DescribedShape {
    /// The samples.
    pub points: ShapePoints,
    /// Their 18 descriptors.
    pub descriptors: Vec<[f32; POINT_FEATURE_DIM]>,
    /// Per sample, the label of its part (if any).
    pub labels: Vec<Option<String>>,
}

impl DescribedShape {
    /// Describes the parts of `shape` with indices in `parts` (all parts when `None`).
    pub fn new(shape: &Shape, parts: Option<&[usize]>) -> Self {
        let points = ShapePoints::from_shape(shape, parts);
        let descriptors = point_descriptors(&points);
        let labels = points
            .part_of
            .iter()
            .map(|&p| {
                shape.parts[p]
                    .label
                    .as_ref()
                    .map(|l| l.as_str().to_string())
            })
            .collect();
        Self {
            points,
            descriptors,
            labels,
        }
    }

    /// The label-rule weight fields of a category's patches, per patch per sample, normalised
    /// to sum 1 (all zero for a patch without weight). Stored fields of `shape` take
    /// precedence over the labels (see the module docs).
    pub fn weights(&self, shape: &Shape, category: &str, patch_labels: &[Label]) -> Vec<Vec<f32>> {
        let n = self.points.len();
        let mut out = Vec::with_capacity(patch_labels.len());
        for (p, label) in patch_labels.iter().enumerate() {
            let key = weight_field_key(category, p);
            let mut w = vec![0.0f32; n];
            for i in 0..n {
                let part = &shape.parts[self.points.part_of[i]];
                let stored = part
                    .sample_fields
                    .get(&key)
                    .filter(|f| f.len() == part.samples.len())
                    .map(|f| f[self.points.sample_of[i]]);
                w[i] = match stored {
                    Some(v) if v.is_finite() && v > 0.0 => v,
                    Some(_) => 0.0,
                    None => f32::from(self.labels[i].as_deref() == Some(label.as_str())),
                };
            }
            normalise_field(&mut w);
            out.push(w);
        }
        out
    }

    /// The patch predictor's inputs for every sample (see
    /// [`crate::predict::predictor_features`]).
    pub fn predictor_features(&self) -> Vec<[f32; PREDICTOR_FEATURES]> {
        crate::predict::predictor_features(&self.points, &self.descriptors)
    }

    /// The patch histograms for the given per-patch weights, with the proportions of the
    /// samples' bounding box.
    pub fn histograms(&self, weights: &[Vec<f32>]) -> PatchHistograms {
        let mut h = patch_histograms(&self.points, &self.descriptors, weights);
        h.proportions = Some(self.proportions());
        h
    }

    /// The [`proportions`] of the samples' bounding box.
    pub fn proportions(&self) -> [f64; 2] {
        let (lo, hi) = bounds(&self.points.positions);
        proportions((hi - lo).to_array())
    }
}

/// The bounding box of points (`(inf, -inf)` when there are none).
pub(crate) fn bounds(
    points: &[fame_geom::math::Vector],
) -> (fame_geom::math::Vector, fame_geom::math::Vector) {
    use fame_geom::math::Vector;
    let mut lo = Vector::splat(f32::INFINITY);
    let mut hi = Vector::splat(f32::NEG_INFINITY);
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo, hi)
}

/// Scales a field to sum 1 (a field without weight stays zero).
pub(crate) fn normalise_field(w: &mut [f32]) {
    let sum: f32 = w.iter().sum();
    if sum > 0.0 {
        w.iter_mut().for_each(|v| *v /= sum);
    }
}

/// A predicted probability as a weight: zero up to [`PREDICTED_FLOOR`], then linear to 1.
pub(crate) fn floored(p: f32) -> f32 {
    ((p - PREDICTED_FLOOR) / (1.0 - PREDICTED_FLOOR)).max(0.0)
}
