//! Per-point proto-patch prediction for unlabelled shapes, and part labels from weight fields.
//!
//! The paper predicts the proto-patch weight fields of a new shape with the regression models
//! of Hu et al.; the authors' models (MATLAB `loadAllRegressionModels`) were never published.
//! **Our method: k-nearest-neighbour classification over the 18 per-point descriptors.** Each
//! category model keeps a fixed subsample of its training shapes' points
//! ([`PREDICTOR_POINTS_PER_SHAPE`] per shape, by a fixed stride over the samples, which are
//! apportioned by area, so every surface is represented in proportion), each with its 18
//! descriptors quantised to a byte and its class: the proto-patch its weight field puts it in,
//! or "no patch" (an unlabelled part). The weight of patch `p` at a query point is the
//! fraction of its [`PREDICTOR_K`] nearest stored points (squared Euclidean distance over the
//! 18 columns) in class `p`.
//!
//! Why this method:
//! * the descriptors are already in `[0, 1]` and commensurate, so no feature scaling has to
//!   be learned, and the shape-relative columns (height, normal angle, distances to the
//!   symmetry plane and the centres) separate a seat from a back rest or a top from a leg only
//!   in combination (a horizontal surface *at mid height*), which a nearest-neighbour rule
//!   captures and a linear model over the columns does not;
//! * it has no training step to tune or to make deterministic, and leave-one-shape-out
//!   evaluation only drops the shape's points;
//! * the cost is bounded: about `2000 x 128 x N` distance evaluations for a shape against a
//!   category of `N` training shapes (well under a second for the shipped library), and the
//!   stored points take `19 x 128` bytes per training shape in the knowledge base. The
//!   search is brute force: at this size a k-d tree would not repay its build, and it keeps
//!   the dependency tree unchanged.
//!
//! **Part labels** ([`part_labels`]) follow the paper's rule: a part takes the label of the
//! patch with the largest weight sum in the part, and stays unlabelled when every sum is
//! below 0.5. The paper normalises each patch's weights to sum 1; applied over the whole
//! shape that rule could never label a leg of four (each holds a quarter of the support
//! weight), so [`LabelRule::PartMean`] (the default) normalises within the part: the sum is
//! the mean per-point weight of the patch over the part's samples. [`LabelRule::ShapeSum`]
//! is the literal reading, kept for comparison.

use fame_geom::{Label, Shape};
use serde::{Deserialize, Serialize};

use crate::descriptor::POINT_FEATURE_DIM;

/// Neighbours voting for a query point's patch weights.
pub const PREDICTOR_K: usize = 15;
/// Stored points per training shape (a fixed stride over its samples).
pub const PREDICTOR_POINTS_PER_SHAPE: usize = 128;
/// The part-label threshold of the paper.
pub const LABEL_THRESHOLD: f32 = 0.5;

/// The k-nearest-neighbour patch predictor of one category (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatchPredictor {
    /// Number of proto-patches; class `patches` means "no patch".
    pub patches: usize,
    /// Stored points' descriptors, [`POINT_FEATURE_DIM`] bytes per point, `round(255 v)`.
    pub descriptors: Vec<u8>,
    /// Each stored point's class (`0..patches`, or `patches` for no patch).
    pub classes: Vec<u8>,
    /// Neighbours voting ([`PREDICTOR_K`] by default).
    #[serde(default = "default_predictor_k")]
    pub k: usize,
}

fn default_predictor_k() -> usize {
    PREDICTOR_K
}

fn quantise(v: f32) -> u8 {
    if v.is_finite() {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    } else {
        0
    }
}

impl Default for PatchPredictor {
    fn default() -> Self {
        Self::new(0)
    }
}

impl PatchPredictor {
    /// An empty predictor for `patches` patches (it predicts no patch anywhere).
    pub fn new(patches: usize) -> Self {
        Self {
            patches,
            descriptors: Vec::new(),
            classes: Vec::new(),
            k: PREDICTOR_K,
        }
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.classes.len()
    }

    /// Whether no point is stored.
    pub fn is_empty(&self) -> bool {
        self.classes.is_empty()
    }

    /// Stores the points of one training shape: its descriptors and per-patch weights (as
    /// [`crate::DescribedShape::weights`] gives them). A point's class is the patch with the
    /// largest positive weight, or no patch. At most [`PREDICTOR_POINTS_PER_SHAPE`] points are
    /// kept, by a fixed stride.
    pub fn add_shape(&mut self, desc: &[[f32; POINT_FEATURE_DIM]], weights: &[Vec<f32>]) {
        self.add_shape_points(desc, weights, PREDICTOR_POINTS_PER_SHAPE);
    }

    /// [`Self::add_shape`] keeping at most `max_points` points.
    pub fn add_shape_points(
        &mut self,
        desc: &[[f32; POINT_FEATURE_DIM]],
        weights: &[Vec<f32>],
        max_points: usize,
    ) {
        let n = desc.len();
        let step = n.div_ceil(max_points.max(1)).max(1);
        for i in (0..n).step_by(step) {
            let mut class = self.patches;
            let mut best = 0.0f32;
            for (p, w) in weights.iter().enumerate().take(self.patches) {
                if let Some(&v) = w.get(i)
                    && v > best
                {
                    best = v;
                    class = p;
                }
            }
            self.descriptors
                .extend(desc[i].iter().map(|&v| quantise(v)));
            self.classes.push(class.min(u8::MAX as usize) as u8);
        }
    }

    /// Per patch, per query point, the fraction of the point's [`Self::k`] nearest stored
    /// points in that patch (in `[0, 1]`; zero everywhere when nothing is stored). Ties in
    /// distance go to the earlier stored point, so the result is deterministic.
    pub fn predict(&self, desc: &[[f32; POINT_FEATURE_DIM]]) -> Vec<Vec<f32>> {
        let mut out = vec![vec![0.0f32; desc.len()]; self.patches];
        let m = self.len();
        if m == 0 {
            return out;
        }
        let stored: Vec<[f32; POINT_FEATURE_DIM]> = self
            .descriptors
            .chunks_exact(POINT_FEATURE_DIM)
            .map(|c| {
                let mut a = [0.0f32; POINT_FEATURE_DIM];
                for (x, &b) in a.iter_mut().zip(c) {
                    *x = f32::from(b) / 255.0;
                }
                a
            })
            .collect();
        let k = self.k.clamp(1, m);
        let mut best: Vec<(f32, usize)> = Vec::with_capacity(k + 1);
        for (i, q) in desc.iter().enumerate() {
            best.clear();
            for (j, s) in stored.iter().enumerate() {
                let mut d = 0.0f32;
                for c in 0..POINT_FEATURE_DIM {
                    let e = q[c] - s[c];
                    d += e * e;
                }
                if best.len() < k || d < best[best.len() - 1].0 {
                    let pos = best.partition_point(|&(b, _)| b <= d);
                    best.insert(pos, (d, j));
                    best.truncate(k);
                }
            }
            let mut votes = vec![0u32; self.patches + 1];
            for &(_, j) in &best {
                votes[usize::from(self.classes[j]).min(self.patches)] += 1;
            }
            for (o, &v) in out.iter_mut().zip(&votes) {
                o[i] = v as f32 / k as f32;
            }
        }
        out
    }
}

/// How [`part_labels`] sums a patch's weights over a part (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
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
/// order (as [`crate::FunctionalityModel::predict_weight_fields`] returns them): per part,
/// the label of the patch with the largest weight sum, or `None` when every sum is below
/// [`LABEL_THRESHOLD`] (or the part has no samples). `patch_labels` names the patches;
/// a name that is not a valid label leaves the part unlabelled.
pub fn part_labels(
    shape: &Shape,
    fields: &[Vec<f32>],
    patch_labels: &[String],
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
                .and_then(|(p, _)| patch_labels.get(p))
                .and_then(|l| l.parse::<Label>().ok()),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_neighbours_vote_for_their_patch() {
        let mut pred = PatchPredictor::new(2);
        pred.k = 5;
        let desc: Vec<[f32; POINT_FEATURE_DIM]> = (0..30)
            .map(|i| {
                [if i < 10 {
                    0.1
                } else if i < 20 {
                    0.5
                } else {
                    0.9
                }; 18]
            })
            .collect();
        let w0: Vec<f32> = (0..30).map(|i| f32::from(u8::from(i < 10))).collect();
        let w1: Vec<f32> = (0..30)
            .map(|i| f32::from(u8::from((10..20).contains(&i))))
            .collect();
        pred.add_shape(&desc, &[w0, w1]);
        assert_eq!(pred.len(), 30);
        let q = [[0.12f32; 18], [0.48; 18], [0.95; 18]];
        let p = pred.predict(&q);
        assert_eq!(p[0], vec![1.0, 0.0, 0.0]);
        assert_eq!(p[1], vec![0.0, 1.0, 0.0]);
    }
}
