//! Per-point proto-patch prediction for unlabelled shapes, and part labels from weight fields.
//!
//! The paper predicts the proto-patch weight fields of a new shape with the regression models
//! of Hu et al.; the authors' models (MATLAB `loadAllRegressionModels`) were never published.
//! **Our method: a small network per category over point and part features.** Each
//! category model holds a [`PatchPredictor`]: a multilayer perceptron (ReLU, hidden layers
//! [`PREDICTOR_HIDDEN`], softmax over the category's proto-patches and "no patch") from a
//! point's [`predictor_features`] (its 18 descriptors and 7 features of the part it lies on)
//! to the probability of each patch. It is trained on [`PREDICTOR_POINTS_PER_SHAPE`] points
//! per training shape (a fixed stride over the area-apportioned samples), each labelled with
//! the patch its weight field puts it in, by Adam with a seeded shuffle, so training is
//! deterministic.
//!
//! Why this method:
//! * function is carried by parts: a leg is a thin vertical part that reaches the ground, a
//!   seat a flat part at mid height. The point descriptors see a neighbourhood of a tenth
//!   of the shape; the part features give the predictor the part the point belongs to. The
//!   earlier k-nearest-neighbour rule over the 18 descriptors alone reached 58-60 % part-label
//!   accuracy whatever its k and its stored points; with part features the network reaches
//!   over 80 % (`docs/algorithms.md`, measured leave-one-shape-out);
//! * the columns separate a seat from a back rest or a top from a leg only in combination (a
//!   horizontal surface *at mid height*), which a network captures and a linear model over
//!   the columns does not;
//! * it is small: about 2,000 weights per category in the knowledge base, and a prediction
//!   costs one pass per sample point, so predicting a shape's fields for every model fits in
//!   the evolution's budget.
//!
//! Leave-one-shape-out scores with predicted fields need a predictor that never saw the
//! shape: training cross-fits [`crate::TrainParams::folds`] predictors for the category's
//! own shapes (see [`crate::CategoryModel::predicted`]).
//!
//! **Part labels** ([`part_labels`]) follow the paper's rule: a part takes the label of the
//! patch with the largest weight sum in the part, and stays unlabelled when every sum is
//! below 0.5. The paper normalises each patch's weights to sum 1; applied over the whole
//! shape that rule could never label a leg of four (each holds a quarter of the support
//! weight), so [`LabelRule::PartMean`] (the default) normalises within the part: the sum is
//! the mean per-point weight of the patch over the part's samples. [`LabelRule::ShapeSum`]
//! is the literal reading, kept for comparison.

use fame_geom::math::Vector;
use fame_geom::{Label, Shape};
use serde::{Deserialize, Serialize};

use crate::descriptor::{POINT_FEATURE_DIM, ShapePoints};
use crate::mlp::{Mlp, Scratch, TrainOptions};

/// Inputs of the predictor per point: the 18 point descriptors and [`PART_FEATURES`]
/// features of the point's part.
pub const PREDICTOR_FEATURES: usize = POINT_FEATURE_DIM + PART_FEATURES;
/// Features of a point's part (see [`predictor_features`]).
pub const PART_FEATURES: usize = 7;
/// Training points per training shape (a fixed stride over its samples).
pub const PREDICTOR_POINTS_PER_SHAPE: usize = 256;
/// Hidden layer sizes of the predictor's network.
pub const PREDICTOR_HIDDEN: [usize; 2] = [32, 32];
/// The part-label threshold of the paper.
pub const LABEL_THRESHOLD: f32 = 0.5;

/// The predictor's inputs for every point of `points` (samples of `shape`, see
/// [`ShapePoints::from_shape`]) with descriptors `desc`: the point's 18 descriptors, then
/// seven features of its part in the unit frame of `points` (height `H`, largest extent
/// `L`), all in `[0, 1]`:
///
/// | | |
/// |---|---|
/// | 0, 1 | the part's lowest and highest sample over `H` |
/// | 2, 3, 4 | the part's larger and smaller horizontal extent and its vertical extent, over `L` |
/// | 5 | the part's share of the samples |
/// | 6 | the horizontal distance of the part's box centre from the shape's, over `L / 2` |
///
/// Function is carried by parts: a leg is a thin vertical part that reaches the ground, a
/// seat a flat part at mid height, a back rest a tall part above it. The point descriptors
/// alone see a neighbourhood of a tenth of the shape; these give the predictor the part it
/// belongs to. Every feature is a continuous function of the sample positions.
pub fn predictor_features(
    points: &ShapePoints,
    desc: &[[f32; POINT_FEATURE_DIM]],
) -> Vec<[f32; PREDICTOR_FEATURES]> {
    let n = points.len();
    let mut out = vec![[0.0f32; PREDICTOR_FEATURES]; n];
    if n == 0 {
        return out;
    }
    let parts = points.part_of.iter().copied().max().map_or(0, |m| m + 1);
    let mut lo = vec![Vector::splat(f32::INFINITY); parts];
    let mut hi = vec![Vector::splat(f32::NEG_INFINITY); parts];
    let mut count = vec![0usize; parts];
    let (mut slo, mut shi) = (
        Vector::splat(f32::INFINITY),
        Vector::splat(f32::NEG_INFINITY),
    );
    for (p, &part) in points.positions.iter().zip(&points.part_of) {
        lo[part] = lo[part].min(*p);
        hi[part] = hi[part].max(*p);
        count[part] += 1;
        slo = slo.min(*p);
        shi = shi.max(*p);
    }
    let ext = shi - slo;
    let big = ext.max_element().max(f32::MIN_POSITIVE);
    let height = ext.z.max(f32::MIN_POSITIVE);
    let centre = (slo + shi) * 0.5;
    let part_features: Vec<[f32; PART_FEATURES]> = (0..parts)
        .map(|k| {
            if count[k] == 0 {
                return [0.0; PART_FEATURES];
            }
            let e = hi[k] - lo[k];
            let c = (lo[k] + hi[k]) * 0.5;
            let off = (c - centre).truncate().length();
            [
                (lo[k].z - slo.z) / height,
                (hi[k].z - slo.z) / height,
                e.x.max(e.y) / big,
                e.x.min(e.y) / big,
                e.z / big,
                count[k] as f32 / n as f32,
                off / (0.5 * big),
            ]
            .map(|v| {
                if v.is_finite() {
                    v.clamp(0.0, 1.0)
                } else {
                    0.0
                }
            })
        })
        .collect();
    for (i, row) in out.iter_mut().enumerate() {
        row[..POINT_FEATURE_DIM].copy_from_slice(&desc[i]);
        row[POINT_FEATURE_DIM..].copy_from_slice(&part_features[points.part_of[i]]);
    }
    out
}

/// The per-point patch predictor of one category (see the module docs): a small network
/// from [`predictor_features`] to the probabilities of each proto-patch and of "no patch".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatchPredictor {
    /// Number of proto-patches; class `patches` means "no patch".
    pub patches: usize,
    /// The network, `None` when nothing was trained (it then predicts no patch).
    net: Option<Mlp>,
}

impl Default for PatchPredictor {
    fn default() -> Self {
        Self::empty(0)
    }
}

/// One training shape of a [`PatchPredictor`]: its points' predictor inputs and per-patch
/// weight fields (as [`crate::DescribedShape::weights`] gives them).
#[derive(Clone, Copy, Debug)]
pub struct PredictorExample<'a> {
    /// Per point, the predictor's inputs.
    pub features: &'a [[f32; PREDICTOR_FEATURES]],
    /// Per patch, per point, the weight.
    pub weights: &'a [Vec<f32>],
}

impl PatchPredictor {
    /// A predictor for `patches` patches that predicts no patch anywhere.
    pub fn empty(patches: usize) -> Self {
        Self { patches, net: None }
    }

    /// Whether nothing was trained.
    pub fn is_empty(&self) -> bool {
        self.net.is_none()
    }

    /// Trains a predictor of `patches` patches on `examples`: at most
    /// [`PREDICTOR_POINTS_PER_SHAPE`] points per shape by a fixed stride, each of the class of
    /// its largest positive weight (or "no patch"). Deterministic for the same examples.
    pub fn train(patches: usize, examples: &[PredictorExample<'_>]) -> Self {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for ex in examples {
            let n = ex.features.len();
            let step = n.div_ceil(PREDICTOR_POINTS_PER_SHAPE).max(1);
            for i in (0..n).step_by(step) {
                let mut class = patches;
                let mut best = 0.0f32;
                for (p, w) in ex.weights.iter().enumerate().take(patches) {
                    if let Some(&v) = w.get(i)
                        && v > best
                    {
                        best = v;
                        class = p;
                    }
                }
                xs.extend_from_slice(&ex.features[i]);
                ys.push(class.min(u8::MAX as usize) as u8);
            }
        }
        if ys.is_empty() || patches == 0 {
            return Self::empty(patches);
        }
        let net = Mlp::train(
            &xs,
            &ys,
            PREDICTOR_FEATURES,
            patches + 1,
            &PREDICTOR_HIDDEN,
            &TrainOptions::default(),
        );
        Self {
            patches,
            net: Some(net),
        }
    }

    /// Per patch, per point, the predicted probability that the point belongs to the patch
    /// (in `[0, 1]`; zero everywhere when nothing was trained).
    pub fn predict(&self, features: &[[f32; PREDICTOR_FEATURES]]) -> Vec<Vec<f32>> {
        let mut out = vec![vec![0.0f32; features.len()]; self.patches];
        let Some(net) = &self.net else {
            return out;
        };
        let mut scratch = Scratch::default();
        let mut p = vec![0.0f32; net.classes()];
        for (i, x) in features.iter().enumerate() {
            net.probabilities(x, &mut scratch, &mut p);
            for (o, &v) in out.iter_mut().zip(&p) {
                o[i] = v;
            }
        }
        out
    }

    /// Checks the stored network against a model of `patches` proto-patches: `Err` names
    /// the field at fault.
    pub(crate) fn check(&self, patches: usize) -> Result<(), (String, String)> {
        if self.patches != patches {
            return Err((
                "patches".into(),
                format!(
                    "is {}, but the model has {patches} proto-patches",
                    self.patches
                ),
            ));
        }
        let Some(net) = &self.net else {
            return Ok(());
        };
        net.check(PREDICTOR_FEATURES, patches + 1)
            .map_err(|(f, m)| (format!("net.{f}"), m))
    }
}

/// How [`part_labels`] sums a patch's weights over a part (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum LabelRule {
    /// The mean per-point weight over the part's samples (weights normalised within the part).
    #[default]
    PartMean,
    /// The part's share of the patch's weight over the whole shape (the literal reading).
    ShapeSum,
    /// The mean per-point weight, as [`Self::PartMean`], but the threshold is the mean weight
    /// of "no patch" (one minus the patches' total) instead of 0.5: the part takes its most
    /// likely class, patch or none.
    PartArgmax,
}

/// Part labels from per-patch, per-sample weight fields over all samples of `shape` in part
/// order (as [`crate::CategoryModel::predict_weight_fields`] returns them): per part,
/// the label of the patch with the largest weight sum, or `None` when every sum is below
/// [`LABEL_THRESHOLD`] (or the part has no samples). `patch_labels` names the patches.
pub fn part_labels(
    shape: &Shape,
    fields: &[Vec<f32>],
    patch_labels: &[Label],
    rule: LabelRule,
) -> Vec<Option<Label>> {
    let totals: Vec<f64> = fields
        .iter()
        .map(|f| f.iter().map(|&v| f64::from(v.max(0.0))).sum())
        .collect();
    let mut out = Vec::with_capacity(shape.parts.len());
    let mut start = 0;
    for part in &shape.parts {
        let n = part.samples.len();
        let mut best: Option<(usize, f64)> = None;
        let mut patch_total = 0.0;
        for (p, f) in fields.iter().enumerate() {
            let Some(slice) = f.get(start..start + n) else {
                continue;
            };
            let sum: f64 = slice.iter().map(|&v| f64::from(v.max(0.0))).sum();
            let s = match rule {
                LabelRule::PartMean | LabelRule::PartArgmax if n > 0 => sum / n as f64,
                LabelRule::ShapeSum if totals[p] > 0.0 => sum / totals[p],
                _ => 0.0,
            };
            patch_total += s;
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((p, s));
            }
        }
        start += n;
        let threshold = match rule {
            LabelRule::PartArgmax => (1.0 - patch_total).max(f64::MIN_POSITIVE),
            _ => f64::from(LABEL_THRESHOLD),
        };
        out.push(
            best.filter(|&(_, s)| s >= threshold)
                .and_then(|(p, _)| patch_labels.get(p).cloned()),
        );
    }
    out
}
