//! The histogram layout of the authors' functionality model and the kNN block distances.
//!
//! One shape, seen by the model of one category with `P` proto-patches, is described by
//! [`PatchHistograms`]: per patch a unary vector of [`UNARY_LEN`] = 420 values (12
//! one-dimensional histograms of [`BINS`] bins, then 3 joint 10 x 10 histograms with the first
//! variable's bin varying fastest), and per patch pair `p <= q` a binary vector of
//! [`BINARY_LEN`] = 110 values (a 10-bin histogram, then a 10 x 10 one). This is the layout of
//! the authors' `patchFeature` CSV files, so the same scoring code serves their data and ours.
//!
//! The score of a query against a set of training shapes (NOTES section 5.4): per descriptor
//! block (15 unary + 2 binary), the mean of the [`KNN_K`] = 5 smallest squared L2 distances to
//! the training shapes' blocks; unary block distances are averaged over the `P` patches,
//! binary ones summed over pairs `p <= q` with off-diagonal pairs counted twice and divided by
//! `P^2`; the raw score is `1 - sum_t w_t d_t`.
//!
//! **One more block of ours, the shape's proportions** ([`SHAPE_BLOCK`], so [`BLOCKS`] = 18):
//! the logarithms of the height and of the smaller horizontal extent over the larger
//! horizontal extent of the (sub)shape's bounding box, compared by the same kNN rule. Every
//! per-point descriptor lives in a unit frame, so none says that a bench is wide, a stool's
//! seat small or a bookcase tall; these two numbers do. The authors' data have no such block
//! (their weight for it is 0).

use std::ops::Range;

use serde::{Deserialize, Serialize};

/// Bins per histogram axis.
pub const BINS: usize = 10;
/// Values per patch (unary) descriptor: `12 * 10 + 3 * 10 * 10`.
pub const UNARY_LEN: usize = 12 * BINS + 3 * BINS * BINS;
/// Values per patch-pair (binary) descriptor: `10 + 10 * 10`.
pub const BINARY_LEN: usize = BINS + BINS * BINS;
/// Unary descriptor blocks per patch (12 single histograms and 3 joint ones).
pub const UNARY_BLOCKS: usize = 15;
/// Binary descriptor blocks per patch pair.
pub const BINARY_BLOCKS: usize = 2;
/// The index of the shape-proportions block (see the module docs).
pub const SHAPE_BLOCK: usize = UNARY_BLOCKS + BINARY_BLOCKS;
/// Blocks in all, and the number of learned block weights: the authors' 17 and the
/// proportions.
pub const BLOCKS: usize = SHAPE_BLOCK + 1;

/// The proportions of a bounding box of extent `extent` (+Z up): `ln(height / l)` and
/// `ln(w / l)`, `l` and `w` the larger and the smaller horizontal extent, each ratio at
/// least 1e-3.
pub fn proportions(extent: [f32; 3]) -> [f64; 2] {
    let [x, y, z] = extent.map(|v| f64::from(v.max(0.0)));
    let l = x.max(y);
    if !(l > 0.0 && l.is_finite()) {
        return [0.0; 2];
    }
    [(z / l).max(1e-3).ln(), (x.min(y) / l).max(1e-3).ln()]
}
/// Neighbours averaged by the kNN block distance.
pub const KNN_K: usize = 5;

/// The rows of unary block `b` (0..15) in a unary vector.
pub fn unary_block_range(b: usize) -> Range<usize> {
    if b < 12 {
        b * BINS..(b + 1) * BINS
    } else {
        let start = 12 * BINS + (b - 12) * BINS * BINS;
        start..start + BINS * BINS
    }
}

/// The rows of binary block `b` (0..2) in a binary vector.
pub fn binary_block_range(b: usize) -> Range<usize> {
    if b == 0 { 0..BINS } else { BINS..BINARY_LEN }
}

/// Number of patch pairs `p <= q` for `patches` patches.
pub fn pair_count(patches: usize) -> usize {
    patches * (patches + 1) / 2
}

/// Index of the pair `(p, q)`, `p <= q < patches`, in the order
/// `(0,0), (0,1), ..., (0,P-1), (1,1), ...` (the order of the authors' files).
pub fn pair_index(p: usize, q: usize, patches: usize) -> usize {
    let (p, q) = if p <= q { (p, q) } else { (q, p) };
    // Pairs before row p: sum_{i<p} (patches - i).
    p * patches - p * p.saturating_sub(1) / 2 + (q - p)
}

/// The descriptors of one shape under one category model.
///
/// A `None` patch (or pair) is a shape that lacks that proto-patch (a NaN column in the
/// authors' data): it is skipped as a kNN neighbour, and as a query it contributes no
/// distance (see [`block_distances`]). Made by [`Self::new`], which checks the sizes the
/// distances index them with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatchHistograms {
    /// Per patch, [`UNARY_LEN`] values, or `None` when the patch is absent.
    pub(crate) unary: Vec<Option<Vec<f64>>>,
    /// Per pair `p <= q` (see [`pair_index`]), [`BINARY_LEN`] values, or `None`.
    pub(crate) binary: Vec<Option<Vec<f64>>>,
    /// The (sub)shape's [`proportions`], `None` where unknown (the authors' data).
    #[serde(default)]
    pub(crate) proportions: Option<[f64; 2]>,
}

impl PatchHistograms {
    /// The histograms of a shape with `unary.len()` proto-patches: per patch [`UNARY_LEN`]
    /// values or `None`, per pair `p <= q` (in [`pair_index`] order) [`BINARY_LEN`] values or
    /// `None`, and the shape's [`proportions`] if known. Errors when a size is wrong.
    pub fn new(
        unary: Vec<Option<Vec<f64>>>,
        binary: Vec<Option<Vec<f64>>>,
        proportions: Option<[f64; 2]>,
    ) -> crate::Result<Self> {
        let h = PatchHistograms {
            unary,
            binary,
            proportions,
        };
        h.check().map_err(|(field, message)| {
            crate::FuncError::InvalidArgument(format!("histograms: {field}: {message}"))
        })?;
        Ok(h)
    }

    /// Checks the sizes of [`Self::new`] (for histograms read from a file): the field at
    /// fault and what is wrong with it.
    pub(crate) fn check(&self) -> std::result::Result<(), (String, String)> {
        let patches = self.unary.len();
        let lists = [
            ("unary", &self.unary, patches, UNARY_LEN),
            ("binary", &self.binary, pair_count(patches), BINARY_LEN),
        ];
        for (name, list, count, len) in lists {
            if list.len() != count {
                return Err((
                    name.to_string(),
                    format!(
                        "has {} histograms; {patches} proto-patches need {count}",
                        list.len()
                    ),
                ));
            }
            if let Some(k) = list
                .iter()
                .position(|h| h.as_ref().is_some_and(|h| h.len() != len))
            {
                return Err((
                    name.to_string(),
                    format!("histogram {k} does not have {len} bins"),
                ));
            }
        }
        Ok(())
    }

    /// Number of proto-patches.
    pub fn patches(&self) -> usize {
        self.unary.len()
    }

    /// Per patch, its [`UNARY_LEN`] values, or `None` when the patch is absent.
    pub fn unary(&self) -> &[Option<Vec<f64>>] {
        &self.unary
    }

    /// Per pair `p <= q` (see [`pair_index`]), its [`BINARY_LEN`] values, or `None`.
    pub fn binary(&self) -> &[Option<Vec<f64>>] {
        &self.binary
    }

    /// The (sub)shape's [`proportions`], `None` where unknown.
    pub fn proportions(&self) -> Option<[f64; 2]> {
        self.proportions
    }
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Mean of the `k` smallest values of `d` (all of them when fewer); `None` when empty.
fn mean_smallest(d: &mut [f64], k: usize) -> Option<f64> {
    if d.is_empty() {
        return None;
    }
    let k = k.min(d.len());
    d.sort_unstable_by(f64::total_cmp);
    Some(d[..k].iter().sum::<f64>() / k as f64)
}

/// Per unary block, the mean of the `k` smallest squared L2 distances of the query patch
/// vector `q` ([`UNARY_LEN`] values) to patch `patch` of the training shapes, leaving out the
/// training indices in `exclude`; `None` for a block when no training shape has the patch.
pub fn unary_patch_knn(
    q: &[f64],
    training: &[PatchHistograms],
    patch: usize,
    exclude: &[usize],
    k: usize,
) -> [Option<f64>; UNARY_BLOCKS] {
    let mut out = [None; UNARY_BLOCKS];
    let mut d = Vec::with_capacity(training.len());
    for (b, o) in out.iter_mut().enumerate() {
        let range = unary_block_range(b);
        d.clear();
        for (j, t) in training.iter().enumerate() {
            if exclude.contains(&j) {
                continue;
            }
            if let Some(Some(tv)) = t.unary.get(patch) {
                d.push(sq_dist(&q[range.clone()], &tv[range.clone()]));
            }
        }
        *o = mean_smallest(&mut d, k);
    }
    out
}

/// Per binary block, the mean of the `k` smallest squared L2 distances of the query pair
/// vector `q` ([`BINARY_LEN`] values) to pair `pair` (a [`pair_index`]) of the training
/// shapes, leaving out the training indices in `exclude`; `None` for a block when no training shape has
/// the pair.
pub fn binary_pair_knn(
    q: &[f64],
    training: &[PatchHistograms],
    pair: usize,
    exclude: &[usize],
    k: usize,
) -> [Option<f64>; BINARY_BLOCKS] {
    let mut out = [None; BINARY_BLOCKS];
    let mut d = Vec::with_capacity(training.len());
    for (b, o) in out.iter_mut().enumerate() {
        let range = binary_block_range(b);
        d.clear();
        for (j, t) in training.iter().enumerate() {
            if exclude.contains(&j) {
                continue;
            }
            if let Some(Some(tv)) = t.binary.get(pair) {
                d.push(sq_dist(&q[range.clone()], &tv[range.clone()]));
            }
        }
        *o = mean_smallest(&mut d, k);
    }
    out
}

/// The combined block distances of `query` against `training`, leaving out the training
/// indices in `exclude` (leave-one-out, or a shape's ancestors), with `k` nearest neighbours.
///
/// Training shapes whose patch (pair) is `None` drop out of that patch's kNN, as NaN columns
/// do in the authors' code. A query patch that is `None`, or one with no training neighbour,
/// adds nothing to its blocks (the normalisation by `P` and `P^2` is kept). Per patch (pair)
/// this is [`unary_patch_knn`] ([`binary_pair_knn`]); the proportions block is
/// [`proportions_knn`].
pub fn block_distances(
    query: &PatchHistograms,
    training: &[PatchHistograms],
    exclude: &[usize],
    k: usize,
) -> [f64; BLOCKS] {
    let p_count = query.patches();
    let mut res = [0.0; BLOCKS];
    if p_count == 0 {
        return res;
    }
    for p in 0..p_count {
        let Some(q) = query.unary[p].as_deref() else {
            continue;
        };
        let d = unary_patch_knn(q, training, p, exclude, k);
        for (r, m) in res.iter_mut().zip(d) {
            if let Some(m) = m {
                *r += m / p_count as f64;
            }
        }
    }
    let norm = (p_count * p_count) as f64;
    for p in 0..p_count {
        for q in p..p_count {
            let idx = pair_index(p, q, p_count);
            let Some(Some(qv)) = query.binary.get(idx) else {
                continue;
            };
            let mult = if p == q { 1.0 } else { 2.0 };
            let d = binary_pair_knn(qv, training, idx, exclude, k);
            for (b, m) in d.into_iter().enumerate() {
                if let Some(m) = m {
                    res[UNARY_BLOCKS + b] += mult * m / norm;
                }
            }
        }
    }
    if let Some(q) = query.proportions
        && let Some(d) = proportions_knn(q, training, exclude, k)
    {
        res[SHAPE_BLOCK] = d;
    }
    res
}

/// The mean of the `k` smallest squared distances of proportions `q` to those of the
/// training shapes (leaving out `exclude`); `None` when none has them.
pub fn proportions_knn(
    q: [f64; 2],
    training: &[PatchHistograms],
    exclude: &[usize],
    k: usize,
) -> Option<f64> {
    let mut d: Vec<f64> = training
        .iter()
        .enumerate()
        .filter(|(j, _)| !exclude.contains(j))
        .filter_map(|(_, t)| t.proportions)
        .map(|t| (t[0] - q[0]).powi(2) + (t[1] - q[1]).powi(2))
        .collect();
    mean_smallest(&mut d, k)
}

/// The raw score `1 - sum_t w_t d_t`.
pub fn raw_score(weights: &[f64; BLOCKS], distances: &[f64; BLOCKS]) -> f64 {
    1.0 - weights
        .iter()
        .zip(distances)
        .map(|(w, d)| w * d)
        .sum::<f64>()
}
