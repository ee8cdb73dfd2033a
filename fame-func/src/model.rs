//! The learned category functionality model: proto-patch weight fields, patch histograms,
//! learned block weights and the score normalisation.
//!
//! **Proto-patches** (our choice, the authors' ICON patches are not published): per category,
//! one proto-patch per functionality label present on the parts of that category's training
//! shapes, in label order (a chair has `leaning`, `sitting`, `support`). The weight field of
//! patch `p` on a shape is 1 on the samples of parts carrying that label and 0 elsewhere,
//! normalised to sum 1 over the evaluated samples. A part that carries a stored field named
//! [`weight_field_key`] `"<category>/<p>"` in `Part::sample_fields` uses it instead, so fields
//! travel with parts into offspring. A patch with no weight on a shape gives all-zero
//! histograms (so a shape without a chair's seat is far from every chair).

use fame_geom::math::{UP, Vector};
use fame_geom::{Label, Shape};
use serde::{Deserialize, Serialize};

use crate::descriptor::{POINT_FEATURE_DIM, ShapePoints, point_descriptors, unit_frame};
use crate::error::{FuncError, Result};
use crate::hist::{
    BINARY_LEN, BINS, BLOCKS, KNN_K, PatchHistograms, UNARY_LEN, block_distances, pair_count,
    pair_index, raw_score,
};
use crate::predict::{LabelRule, PatchPredictor, part_labels};

/// At most this many points of a patch enter the pair histograms (a fixed stride, weights
/// rescaled to keep the patch mass), which bounds their cost at `256^2` per pair.
pub const PAIR_SUBSAMPLE: usize = 256;

/// The name of the per-sample field holding patch `patch` of `category`.
pub fn weight_field_key(category: &str, patch: usize) -> String {
    format!("{category}/{patch}")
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

    /// The weight fields of a category's patches, per patch per sample, normalised to sum 1
    /// (all zero for a patch without weight). Stored fields of `shape` take precedence over
    /// the label rule (see the module docs).
    pub fn weights(&self, shape: &Shape, category: &str, patch_labels: &[String]) -> Vec<Vec<f32>> {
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
            let sum: f32 = w.iter().sum();
            if sum > 0.0 {
                w.iter_mut().for_each(|v| *v /= sum);
            }
            out.push(w);
        }
        out
    }

    /// The patch predictor's inputs for every sample (see
    /// [`crate::predict::predictor_features`]).
    pub fn predictor_features(&self) -> Vec<[f32; crate::predict::PREDICTOR_FEATURES]> {
        crate::predict::predictor_features(&self.points, &self.descriptors)
    }

    /// The patch histograms for the given per-patch weights.
    pub fn histograms(&self, weights: &[Vec<f32>]) -> PatchHistograms {
        patch_histograms(&self.points, &self.descriptors, weights)
    }
}

/// A value's share of two neighbouring bins (linear binning): `(b, f)` puts `1 - f` of the
/// mass in bin `b` and `f` in bin `b + 1` (`f` is 0 when `b` is the last bin).
///
/// Bins are `width` wide with their centres at `(k + 0.5) width`; a value between two centres
/// is split between them in proportion to its distance, and a value beyond the first (last)
/// centre goes wholly to the first (last) bin. The split is a continuous function of the
/// value, so a histogram no longer jumps when float rounding moves a value across a bin edge:
/// scores are invariant to translation and uniform scale up to rounding, by construction
/// (a flat surface's curvature sits exactly on the edge between two bins, where the sign of
/// a rounding error used to pick the bin). NaN goes wholly to bin 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SoftBin {
    /// The lower bin.
    pub(crate) bin: usize,
    /// The share of bin `bin + 1`.
    pub(crate) frac: f32,
}

impl SoftBin {
    /// Linear binning of `v` into [`BINS`] bins of width `width` from 0.
    #[inline]
    pub(crate) fn linear(v: f32, width: f32) -> Self {
        Self::from_position(v / width - 0.5)
    }

    /// Linear binning of a position measured in bins from the first centre.
    #[inline]
    fn from_position(x: f32) -> Self {
        // `!(x > 0)` also catches NaN.
        if !(x > 0.0) {
            return SoftBin { bin: 0, frac: 0.0 };
        }
        // Truncation is the floor here (x > 0), without a libm call.
        let bin = x as usize;
        if bin >= BINS - 1 {
            return SoftBin {
                bin: BINS - 1,
                frac: 0.0,
            };
        }
        SoftBin {
            bin,
            frac: x - bin as f32,
        }
    }

    /// Linear binning of the folded angle `acos(c) / pi` (for `c` in `[0, 1]`) at width
    /// 0.05, without the `acos`: the split is linear in the cosine between the cosines of
    /// neighbouring bin centres, which is as continuous and keeps the mass.
    #[inline]
    pub(crate) fn folded_angle(c: f32) -> Self {
        // The centres' cosines descend; those at or above `c` are a prefix.
        let above: usize = FOLDED_CENTRES.iter().map(|&e| usize::from(c <= e)).sum();
        if above == 0 {
            // Beyond the first centre (or NaN): the first bin.
            return SoftBin { bin: 0, frac: 0.0 };
        }
        if above == BINS {
            return SoftBin {
                bin: BINS - 1,
                frac: 0.0,
            };
        }
        let (hi, lo) = (FOLDED_CENTRES[above - 1], FOLDED_CENTRES[above]);
        SoftBin {
            bin: above - 1,
            frac: ((hi - c) / (hi - lo)).clamp(0.0, 1.0),
        }
    }

    /// Adds `w` to a 1D histogram.
    #[inline]
    fn add(self, h: &mut [f64], w: f64) {
        let f = f64::from(self.frac);
        h[self.bin] += w * (1.0 - f);
        if self.frac > 0.0 {
            h[self.bin + 1] += w * f;
        }
    }

    /// Adds `w` to a 10 x 10 histogram, `self` on the fast axis and `slow` on the slow one.
    #[inline]
    fn add_2d(self, slow: SoftBin, h: &mut [f64], w: f64) {
        let (fa, fb) = (f64::from(self.frac), f64::from(slow.frac));
        let row = slow.bin * BINS;
        h[row + self.bin] += w * (1.0 - fa) * (1.0 - fb);
        if self.frac > 0.0 {
            h[row + self.bin + 1] += w * fa * (1.0 - fb);
        }
        if slow.frac > 0.0 {
            let row = row + BINS;
            h[row + self.bin] += w * (1.0 - fa) * fb;
            if self.frac > 0.0 {
                h[row + self.bin + 1] += w * fa * fb;
            }
        }
    }
}

/// Patch histograms of points with descriptors `desc` and per-patch weights (see
/// [`crate::hist`] for the layout). Unary: 1D histograms of columns 0-11 and joint ones of
/// (12, 13), (14, 15), (16, 17), bin width 0.1. Binary, mass `w_i^p w_j^q` over `i != j`: the
/// folded normal angle `acos(|n_i.n_j|)/pi` at width 0.05, and distance bin
/// (`|p_i - p_j|` over a tenth of the sample-box diagonal, fastest) against the folded
/// direction angle `acos(|d.up|)/pi` at width 0.05. At most [`PAIR_SUBSAMPLE`] points per
/// patch enter the pairs.
pub fn patch_histograms(
    points: &ShapePoints,
    desc: &[[f32; POINT_FEATURE_DIM]],
    weights: &[Vec<f32>],
) -> PatchHistograms {
    let n_patch = weights.len();
    let unary = weights
        .iter()
        .map(|w| Some(unary_histogram(desc, w)))
        .collect();
    let frame = PairFrame::new(points);
    let supports: Vec<Vec<(usize, f64)>> = weights.iter().map(|w| subsample_support(w)).collect();
    let mut binary = vec![None; pair_count(n_patch)];
    for p in 0..n_patch {
        for q in p..n_patch {
            let mut h = vec![0.0f64; BINARY_LEN];
            accumulate_pairs(
                points,
                &frame,
                &supports[p],
                &supports[q],
                |_, _, bins, m| bins.add(&mut h, m),
            );
            binary[pair_index(p, q, n_patch)] = Some(h);
        }
    }
    PatchHistograms { unary, binary }
}

/// The unary vector of one patch (weights used as given, not renormalised).
pub(crate) fn unary_histogram(desc: &[[f32; POINT_FEATURE_DIM]], w: &[f32]) -> Vec<f64> {
    let mut h = vec![0.0f64; UNARY_LEN];
    for (d, &wi) in desc.iter().zip(w) {
        if wi > 0.0 {
            add_point_unary(&mut h, d, f64::from(wi));
        }
    }
    h
}

/// Adds one point of mass `w` to a unary vector.
pub(crate) fn add_point_unary(h: &mut [f64], d: &[f32; POINT_FEATURE_DIM], w: f64) {
    for c in 0..12 {
        SoftBin::linear(d[c], 0.1).add(&mut h[c * BINS..(c + 1) * BINS], w);
    }
    for (k, c) in [12usize, 14, 16].into_iter().enumerate() {
        let start = 12 * BINS + k * BINS * BINS;
        SoftBin::linear(d[c], 0.1).add_2d(
            SoftBin::linear(d[c + 1], 0.1),
            &mut h[start..start + BINS * BINS],
            w,
        );
    }
}

/// Sample positions in the unit frame and the pair-distance bin width.
pub(crate) struct PairFrame {
    pos: Vec<Vector>,
    dist_bin: f32,
}

impl PairFrame {
    pub(crate) fn new(points: &ShapePoints) -> Self {
        let (lo, inv) = unit_frame(&points.positions);
        let pos: Vec<Vector> = points.positions.iter().map(|p| (*p - lo) * inv).collect();
        let mut hi = Vector::ZERO;
        for p in &pos {
            hi = hi.max(*p);
        }
        Self {
            pos,
            dist_bin: (hi.length() / BINS as f32).max(1e-6),
        }
    }
}

/// The points with positive weight, at most [`PAIR_SUBSAMPLE`] of them by a fixed stride,
/// weights rescaled to keep the patch mass.
pub(crate) fn subsample_support(w: &[f32]) -> Vec<(usize, f64)> {
    let idx: Vec<usize> = (0..w.len()).filter(|&i| w[i] > 0.0).collect();
    let step = idx.len().div_ceil(PAIR_SUBSAMPLE).max(1);
    let picked: Vec<usize> = idx.iter().copied().step_by(step).collect();
    let total: f64 = idx.iter().map(|&i| f64::from(w[i])).sum();
    let kept: f64 = picked.iter().map(|&i| f64::from(w[i])).sum();
    let scale = if kept > 0.0 { total / kept } else { 0.0 };
    picked
        .into_iter()
        .map(|i| (i, f64::from(w[i]) * scale))
        .collect()
}

/// `cos((k + 0.5) pi / 20)` for `k = 0..10`: the bin centres of a folded angle
/// `acos(c)/pi` at width 0.05, as cosines (descending).
const FOLDED_CENTRES: [f32; BINS] = [
    0.996_917_33,
    0.972_369_9,
    0.923_879_5,
    0.852_640_16,
    0.760_405_96,
    0.649_448_05,
    0.522_498_56,
    0.382_683_43,
    0.233_445_36,
    0.078_459_1,
];

/// Where a point pair falls in a binary vector: the angle between the normals (the first
/// 10 bins) and the distance against the direction (the 10 x 10 block).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairBins {
    angle: SoftBin,
    distance: SoftBin,
    direction: SoftBin,
}

impl PairBins {
    /// Adds a pair of mass `m` to a binary vector ([`BINARY_LEN`] values).
    #[inline]
    pub(crate) fn add(self, h: &mut [f64], m: f64) {
        self.angle.add(&mut h[..BINS], m);
        self.distance
            .add_2d(self.direction, &mut h[BINS..BINARY_LEN], m);
    }
}

/// [`accumulate_pairs`] of a support with itself, each unordered pair `i != j` visited once:
/// `f(i, j, ...)` stands for both `(i, j)` and `(j, i)`, which have the same bins and mass.
pub(crate) fn accumulate_pairs_within(
    points: &ShapePoints,
    frame: &PairFrame,
    sp: &[(usize, f64)],
    mut f: impl FnMut(usize, usize, PairBins, f64),
) {
    for (k, &(i, wi)) in sp.iter().enumerate() {
        let ni = points.normals[i];
        for &(j, wj) in &sp[k + 1..] {
            if i == j {
                continue;
            }
            f(i, j, pair_bins(points, frame, i, ni, j), wi * wj);
        }
    }
}

/// The bins of the point pair `(i, j)`.
#[inline]
fn pair_bins(points: &ShapePoints, frame: &PairFrame, i: usize, ni: Vector, j: usize) -> PairBins {
    let angle = SoftBin::folded_angle(ni.dot(points.normals[j]).abs());
    let d = frame.pos[j] - frame.pos[i];
    let len = d.length();
    let dir = if len > 0.0 {
        (d.dot(UP) / len).abs()
    } else {
        1.0
    };
    PairBins {
        angle,
        distance: SoftBin::linear(len, frame.dist_bin),
        direction: SoftBin::folded_angle(dir),
    }
}

/// Calls `f(i, j, bins, mass)` for every point pair `i != j` of two supports.
pub(crate) fn accumulate_pairs(
    points: &ShapePoints,
    frame: &PairFrame,
    sp: &[(usize, f64)],
    sq: &[(usize, f64)],
    mut f: impl FnMut(usize, usize, PairBins, f64),
) {
    for &(i, wi) in sp {
        let ni = points.normals[i];
        for &(j, wj) in sq {
            if i == j {
                continue;
            }
            f(i, j, pair_bins(points, frame, i, ni, j), wi * wj);
        }
    }
}

/// How raw scores are mapped to `[0, 1]`.
///
/// [`KnowledgeBase::train`](crate::KnowledgeBase::train) uses
/// [`BetaProduct`](Self::BetaProduct) by default (see [`crate::TrainParams`]);
/// `Normalisation::default()` is the paper's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Normalisation {
    /// The paper: `w1 p1 + w2 p2`, with `p1`, `p2` the empirical cumulative distributions of
    /// the leave-one-out in-category and the out-of-category training scores at the query
    /// score and `w1`, `w2` their class frequencies. The empirical distributions make every
    /// score above all training scores exactly 1, which ties the best shapes.
    #[default]
    Paper,
    /// The authors' code: Beta distributions fitted by the method of moments to the two score
    /// sets, `p_in x p_out`, an exact 0 replaced by 0.01. Smooth, so shapes beyond the
    /// training range stay ranked; the default of training.
    BetaProduct,
    /// `p1` alone, the empirical in-category cumulative distribution (what the authors' code
    /// uses for selection, there with a Beta fit).
    InCategoryCdf,
    /// The paper's `w1 p1 + w2 p2` with the authors' smooth distributions: `p1`, `p2` are the
    /// cumulative distributions of Beta fits (method of moments) rather than empirical ones,
    /// so scores beyond the training range do not all saturate at exactly 1.
    PaperBeta,
    /// The probability that a shape with this raw score belongs to the category: a logistic
    /// curve `1 / (1 + exp(-(a + b s)))`, `b >= 0`, fitted by penalised maximum likelihood to
    /// the leave-one-out in-category (label 1) and out-of-category (label 0) training scores
    /// at their class frequencies (see [`CategoryModel::calibration`]).
    Logistic,
}

impl Normalisation {
    /// Every normalisation, in declaration order.
    pub const ALL: [Normalisation; 5] = [
        Normalisation::Paper,
        Normalisation::BetaProduct,
        Normalisation::InCategoryCdf,
        Normalisation::PaperBeta,
        Normalisation::Logistic,
    ];
}

/// Scores functionality under one category.
pub trait FunctionalityModel {
    /// The category's name.
    fn category(&self) -> &str;
    /// The raw score (`1 - sum w d`) of the parts `parts` of `shape` (all parts when `None`).
    fn raw_score(&self, shape: &Shape, parts: Option<&[usize]>) -> f64;
    /// The normalised score in `[0, 1]` of a raw score.
    fn normalise(&self, raw: f64) -> f64;
    /// The normalised score of the parts `parts` of `shape` (all parts when `None`).
    fn score(&self, shape: &Shape, parts: Option<&[usize]>) -> f64 {
        self.normalise(self.raw_score(shape, parts))
    }
    /// The labels of the proto-patches, in patch order.
    fn patch_labels(&self) -> &[String];
    /// The per-patch, per-sample weight fields the scorer uses for `shape` (see the module
    /// docs: stored fields, else the label rule), each normalised to sum 1.
    fn weight_fields(&self, shape: &Shape) -> Vec<Vec<f32>>;
    /// Weight fields predicted from the descriptors alone, ignoring labels and stored fields
    /// (for an unlabelled shape): per patch, per sample of `shape` in part order, a weight in
    /// `[0, 1]` (see [`crate::predict`]). They are what [`crate::KnowledgeBase::predict_fields`]
    /// stores on the parts; the scorer normalises them.
    fn predict_weight_fields(&self, shape: &Shape) -> Vec<Vec<f32>>;
    /// Part labels predicted by the paper's rule from [`Self::predict_weight_fields`] (see
    /// [`crate::predict::part_labels`]), one per part.
    fn predict_part_labels(&self, shape: &Shape) -> Vec<Option<Label>> {
        let fields = self.predict_weight_fields(shape);
        part_labels(shape, &fields, self.patch_labels(), LabelRule::default())
    }
}

/// A category model learned from labelled shapes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryModel {
    /// The category's name.
    pub category: String,
    /// The label of each proto-patch.
    pub patch_labels: Vec<String>,
    /// The names of the training shapes.
    pub training_names: Vec<String>,
    /// Their histograms.
    pub training: Vec<PatchHistograms>,
    /// The 17 learned block weights (non-negative, summing to 1).
    pub weights: [f64; BLOCKS],
    /// Leave-one-out raw scores of the training shapes, ascending.
    pub in_scores: Vec<f64>,
    /// Raw scores of the other categories' training shapes, ascending.
    pub out_scores: Vec<f64>,
    /// The normalisation in use.
    pub normalisation: Normalisation,
    /// Neighbours of the kNN block distance (the authors' 5; see [`crate::TrainParams::k`]).
    #[serde(default = "default_k")]
    pub k: usize,
    /// The logistic calibration `(a, b)` of [`Normalisation::Logistic`], fitted at training.
    #[serde(default)]
    pub calibration: [f64; 2],
    /// The per-point patch predictor for unlabelled shapes (empty in knowledge bases saved
    /// before it existed: it then predicts no patch).
    #[serde(default)]
    pub predictor: PatchPredictor,
}

/// The authors' kNN size, the default of [`CategoryModel::k`].
pub(crate) fn default_k() -> usize {
    KNN_K
}

impl CategoryModel {
    /// The raw score of histograms `h` (a training shape index in `exclude` is left out).
    pub fn score_histograms(&self, h: &PatchHistograms, exclude: Option<usize>) -> f64 {
        raw_score(
            &self.weights,
            &block_distances(h, &self.training, exclude, self.k),
        )
    }

    /// The raw score of an already described shape.
    pub fn score_described(&self, shape: &Shape, described: &DescribedShape) -> f64 {
        let w = described.weights(shape, &self.category, &self.patch_labels);
        self.score_histograms(&described.histograms(&w), None)
    }
}

fn ecdf(sorted: &[f64], s: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted.partition_point(|&v| v <= s) as f64 / sorted.len() as f64
}

fn beta_cdf_mom(sorted: &[f64], s: f64) -> f64 {
    let n = sorted.len();
    if n < 2 {
        return ecdf(sorted, s);
    }
    let mean = sorted.iter().sum::<f64>() / n as f64;
    let var = sorted.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    if !(mean > 0.0 && mean < 1.0 && var > 0.0) {
        return ecdf(sorted, s);
    }
    let common = mean * (1.0 - mean) / var - 1.0;
    if common <= 0.0 {
        return ecdf(sorted, s);
    }
    beta_cdf(s.clamp(0.0, 1.0), mean * common, (1.0 - mean) * common)
}

/// Regularised incomplete beta by Simpson integration of the density in log space (enough
/// for a normalisation curve).
fn beta_cdf(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_pdf = |t: f64| (a - 1.0) * t.ln() + (b - 1.0) * (1.0 - t).ln();
    let steps = 2000;
    let integrate = |lo: f64, hi: f64, shift: f64| {
        let h = (hi - lo) / steps as f64;
        let mut s = 0.0;
        for k in 0..=steps {
            let t = (lo + k as f64 * h).clamp(1e-12, 1.0 - 1e-12);
            let c = if k == 0 || k == steps {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += c * (ln_pdf(t) - shift).exp();
        }
        s * h / 3.0
    };
    let mode = ((a - 1.0) / (a + b - 2.0)).clamp(1e-6, 1.0 - 1e-6);
    let shift = ln_pdf(mode);
    let left = integrate(0.0, x, shift);
    let total = left + integrate(x, 1.0, shift);
    if total > 0.0 {
        (left / total).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

impl CategoryModel {
    /// The normalised score of a raw score under [`Self::normalisation`].
    pub fn normalise_raw(&self, raw: f64) -> f64 {
        match self.normalisation {
            Normalisation::Paper => {
                let (ni, no) = (self.in_scores.len() as f64, self.out_scores.len() as f64);
                if ni + no == 0.0 {
                    return 0.0;
                }
                (ni * ecdf(&self.in_scores, raw) + no * ecdf(&self.out_scores, raw)) / (ni + no)
            }
            Normalisation::BetaProduct => {
                let p = beta_cdf_mom(&self.in_scores, raw) * beta_cdf_mom(&self.out_scores, raw);
                if p == 0.0 { 0.01 } else { p }
            }
            Normalisation::InCategoryCdf => ecdf(&self.in_scores, raw),
            Normalisation::PaperBeta => {
                let (ni, no) = (self.in_scores.len() as f64, self.out_scores.len() as f64);
                if ni + no == 0.0 {
                    return 0.0;
                }
                (ni * beta_cdf_mom(&self.in_scores, raw) + no * beta_cdf_mom(&self.out_scores, raw))
                    / (ni + no)
            }
            Normalisation::Logistic => {
                let [a, b] = self.calibration;
                1.0 / (1.0 + (-(a + b * raw)).exp())
            }
        }
    }
}

impl FunctionalityModel for CategoryModel {
    fn category(&self) -> &str {
        &self.category
    }

    fn raw_score(&self, shape: &Shape, parts: Option<&[usize]>) -> f64 {
        self.score_described(shape, &DescribedShape::new(shape, parts))
    }

    fn normalise(&self, raw: f64) -> f64 {
        self.normalise_raw(raw)
    }

    fn patch_labels(&self) -> &[String] {
        &self.patch_labels
    }

    fn weight_fields(&self, shape: &Shape) -> Vec<Vec<f32>> {
        let d = DescribedShape::new(shape, None);
        d.weights(shape, &self.category, &self.patch_labels)
    }

    fn predict_weight_fields(&self, shape: &Shape) -> Vec<Vec<f32>> {
        let d = DescribedShape::new(shape, None);
        self.predictor.predict(&d.predictor_features())
    }
}

/// Fits the logistic calibration `(a, b)` of [`Normalisation::Logistic`]: maximum
/// likelihood of `P(in | s) = 1 / (1 + exp(-(a + b s)))` over the in-category scores (label 1)
/// and the out-of-category scores (label 0), each score counting once (so the class
/// frequencies are the prior, as the paper's `w1`, `w2`), with a ridge penalty
/// `LOGISTIC_RIDGE * b'^2` on the slope in standardised units `b' = b * sd(s)` (the classes are
/// often separable, where the unpenalised fit diverges), and `b >= 0` so the curve is
/// monotone. 50 deterministic Newton steps from `(logit(prior), 0)`. Returns `(0, 0)` (a
/// constant 0.5) when a set is empty.
pub fn fit_logistic(in_scores: &[f64], out_scores: &[f64]) -> [f64; 2] {
    if in_scores.is_empty() || out_scores.is_empty() {
        return [0.0, 0.0];
    }
    let all: Vec<(f64, f64)> = in_scores
        .iter()
        .map(|&s| (s, 1.0))
        .chain(out_scores.iter().map(|&s| (s, 0.0)))
        .collect();
    let n = all.len() as f64;
    let mean = all.iter().map(|v| v.0).sum::<f64>() / n;
    let sd = (all.iter().map(|v| (v.0 - mean).powi(2)).sum::<f64>() / n)
        .sqrt()
        .max(1e-9);
    let prior = in_scores.len() as f64 / n;
    // Parameters in standardised units x = (s - mean) / sd.
    let (mut a, mut b) = ((prior / (1.0 - prior)).ln(), 0.0f64);
    for _ in 0..50 {
        let (mut ga, mut gb, mut haa, mut hab, mut hbb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(s, y) in &all {
            let x = (s - mean) / sd;
            let p = 1.0 / (1.0 + (-(a + b * x)).exp());
            let w = (p * (1.0 - p)).max(1e-12);
            ga += y - p;
            gb += (y - p) * x;
            haa += w;
            hab += w * x;
            hbb += w * x * x;
        }
        gb -= 2.0 * LOGISTIC_RIDGE * b;
        hbb += 2.0 * LOGISTIC_RIDGE;
        let det = haa * hbb - hab * hab;
        if !(det.is_finite() && det > 0.0) {
            break;
        }
        let da = (hbb * ga - hab * gb) / det;
        let db = (haa * gb - hab * ga) / det;
        a += da;
        b = (b + db).max(0.0);
        if da.abs() + db.abs() < 1e-12 {
            break;
        }
    }
    // Back to raw units: a + b (s - mean) / sd.
    [a - b * mean / sd, b / sd]
}

/// The ridge penalty of [`fit_logistic`].
pub const LOGISTIC_RIDGE: f64 = 1.0;

/// Steps of the block-weight learning.
const LEARN_STEPS: usize = 60;
/// Largest log-change of a block weight per step.
const LEARN_RATE: f64 = 0.1;

/// Learns 17 block weights (non-negative, summing to 1) so that the in-category distance
/// vectors `d_in` score above the out-of-category ones `d_out`: exponentiated-gradient descent
/// on the mean pairwise logistic loss of `s_in - s_out = w.(d_out - d_in)`, from uniform
/// weights, 60 deterministic steps of at most a factor e^0.1 per weight (early stopping keeps
/// the weights from collapsing onto one block, which overfits small categories). Returns uniform weights when a set is empty.
pub fn learn_block_weights(d_in: &[[f64; BLOCKS]], d_out: &[[f64; BLOCKS]]) -> [f64; BLOCKS] {
    let mut w = [1.0 / BLOCKS as f64; BLOCKS];
    if d_in.is_empty() || d_out.is_empty() {
        return w;
    }
    let mut deltas = Vec::with_capacity(d_in.len() * d_out.len());
    for a in d_in {
        for b in d_out {
            let mut d = [0.0; BLOCKS];
            for t in 0..BLOCKS {
                d[t] = b[t] - a[t];
            }
            deltas.push(d);
        }
    }
    let margin =
        |w: &[f64; BLOCKS], d: &[f64; BLOCKS]| -> f64 { w.iter().zip(d).map(|(x, y)| x * y).sum() };
    // Temperature: the mean absolute margin under uniform weights.
    let tau =
        (deltas.iter().map(|d| margin(&w, d).abs()).sum::<f64>() / deltas.len() as f64).max(1e-12);
    for _ in 0..LEARN_STEPS {
        let mut g = [0.0; BLOCKS];
        for d in &deltas {
            let m = margin(&w, d) / tau;
            let s = 1.0 / (1.0 + m.exp()); // sigmoid(-m)
            for t in 0..BLOCKS {
                g[t] -= s * d[t] / tau;
            }
        }
        let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if gmax <= 0.0 {
            break;
        }
        let mut sum = 0.0;
        for t in 0..BLOCKS {
            w[t] *= (-LEARN_RATE * g[t] / gmax).exp();
            sum += w[t];
        }
        w.iter_mut().for_each(|v| *v /= sum);
    }
    w
}

/// The fraction of (in, out) pairs ranked correctly by weights `w` (ties count one half):
/// the AUC of in- versus out-of-category raw scores.
pub fn pairwise_auc(w: &[f64; BLOCKS], d_in: &[[f64; BLOCKS]], d_out: &[[f64; BLOCKS]]) -> f64 {
    let s_in: Vec<f64> = d_in.iter().map(|d| raw_score(w, d)).collect();
    let s_out: Vec<f64> = d_out.iter().map(|d| raw_score(w, d)).collect();
    auc(&s_in, &s_out)
}

/// AUC of positive scores `pos` against negative scores `neg` (ties count one half).
pub fn auc(pos: &[f64], neg: &[f64]) -> f64 {
    if pos.is_empty() || neg.is_empty() {
        return 0.5;
    }
    let mut good = 0.0;
    for a in pos {
        for b in neg {
            good += if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    good / (pos.len() * neg.len()) as f64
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact linear binning of an angle, by `acos`.
    fn angle_bin(c: f32) -> SoftBin {
        SoftBin::linear(c.acos() / std::f32::consts::PI, 0.05)
    }

    #[test]
    fn folded_angle_binning_agrees_with_acos_at_centres_and_is_continuous() {
        // At the bin centres and beyond the outer ones, the cosine split equals the angle split.
        for k in 0..BINS {
            let s = SoftBin::folded_angle(FOLDED_CENTRES[k]);
            let a = angle_bin(FOLDED_CENTRES[k]);
            let mass = |b: SoftBin, i: usize| {
                if b.bin == i {
                    1.0 - b.frac
                } else if b.bin + 1 == i {
                    b.frac
                } else {
                    0.0
                }
            };
            for i in 0..BINS {
                assert!(
                    (mass(s, i) - mass(a, i)).abs() < 1e-4,
                    "centre {k}, bin {i}"
                );
            }
        }
        assert_eq!(SoftBin::folded_angle(1.0), SoftBin { bin: 0, frac: 0.0 });
        assert_eq!(
            SoftBin::folded_angle(0.0),
            SoftBin {
                bin: BINS - 1,
                frac: 0.0
            }
        );
        // Continuity: a tiny change of the cosine moves little mass, everywhere.
        let mut prev = [0.0f64; BINS];
        SoftBin::folded_angle(0.0).add(&mut prev, 1.0);
        for k in 1..=100_000 {
            let c = k as f32 / 100_000.0;
            let mut h = [0.0f64; BINS];
            SoftBin::folded_angle(c).add(&mut h, 1.0);
            assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-6);
            let moved: f64 = h.iter().zip(&prev).map(|(a, b)| (a - b).abs()).sum();
            assert!(moved < 1e-3, "c {c}: {moved}");
            prev = h;
        }
    }

    #[test]
    fn linear_binning_keeps_the_mass_and_is_continuous() {
        let mut prev = [0.0f64; BINS * BINS];
        SoftBin::linear(0.0, 0.1).add_2d(SoftBin::linear(1.0, 0.1), &mut prev, 1.0);
        for k in 1..=20_000 {
            let v = k as f32 / 20_000.0;
            let mut h = [0.0f64; BINS * BINS];
            SoftBin::linear(v, 0.1).add_2d(SoftBin::linear(1.0 - v, 0.1), &mut h, 1.0);
            assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-6);
            let moved: f64 = h.iter().zip(&prev).map(|(a, b)| (a - b).abs()).sum();
            // Each axis moves its split by step / width = 5e-4, which moves at most 2e-3 of mass.
            assert!(moved < 2.1e-3, "v {v}: {moved}");
            prev = h;
        }
        // A value at a bin centre is wholly in its bin; NaN and out-of-range values in the
        // outer bins.
        assert_eq!(SoftBin::linear(0.35, 0.1).bin, 3);
        assert!(SoftBin::linear(0.35, 0.1).frac.abs() < 1e-5);
        assert_eq!(
            SoftBin::linear(f32::NAN, 0.1),
            SoftBin { bin: 0, frac: 0.0 }
        );
        assert_eq!(
            SoftBin::linear(7.0, 0.1),
            SoftBin {
                bin: BINS - 1,
                frac: 0.0
            }
        );
    }
}
