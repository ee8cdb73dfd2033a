//! Patch histograms: how a shape's samples, their descriptors and a weight field become the
//! unary and binary vectors of [`crate::hist`].
//!
//! **Binning is linear** (`SoftBin`): a value's mass is split between the two nearest bin
//! centres, so histograms, and every score built from them, are continuous functions of the
//! descriptors. Hard bin edges made scores jump when float rounding moved a value across an
//! edge (a shape translated or scaled scored up to 6e-3 apart).

use fame_geom::math::{UP, Vector};

use crate::descriptor::{POINT_FEATURE_DIM, ShapePoints, unit_frame};
use crate::hist::{BINARY_LEN, BINS, PatchHistograms, UNARY_LEN, pair_count, pair_index};

/// At most this many points of a patch enter the pair histograms (a fixed stride, weights
/// rescaled to keep the patch mass), which bounds their cost at `256^2` per pair.
pub const PAIR_SUBSAMPLE: usize = 128;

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

    /// [`Self::linear`] with the width given as its inverse (a multiplication per value).
    #[inline]
    pub(crate) fn linear_inv(v: f32, inv_width: f32) -> Self {
        Self::from_position(v * inv_width - 0.5)
    }

    /// Linear binning of a position measured in bins from the first centre.
    #[inline]
    fn from_position(x: f32) -> Self {
        // NaN goes to the first bin too.
        if x.is_nan() || x <= 0.0 {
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
        SoftBin {
            bin: above - 1,
            frac: ((FOLDED_CENTRES[above - 1] - c) * FOLDED_INV_GAPS[above - 1]).clamp(0.0, 1.0),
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
    PatchHistograms {
        unary,
        binary,
        proportions: None,
    }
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
#[derive(Debug)]
pub(crate) struct PairFrame {
    pos: Vec<Vector>,
    /// One over the pair-distance bin width (a tenth of the sample-box diagonal).
    inv_dist_bin: f32,
}

impl PairFrame {
    pub(crate) fn new(points: &ShapePoints) -> Self {
        let (lo, inv) = unit_frame(&points.positions);
        let pos: Vec<Vector> = points.positions.iter().map(|p| (*p - lo) * inv).collect();
        let mut hi = Vector::ZERO;
        for p in &pos {
            hi = hi.max(*p);
        }
        let dist_bin = (hi.length() / BINS as f32).max(1e-6);
        Self {
            pos,
            inv_dist_bin: 1.0 / dist_bin,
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
    0.996_917_3,
    0.972_369_9,
    0.923_879_5,
    0.852_640_2,
    0.760_406,
    0.649_448,
    0.522_498_6,
    0.382_683_4,
    0.233_445_4,
    0.078_459_1,
];

/// `1 / (FOLDED_CENTRES[k] - FOLDED_CENTRES[k + 1])`.
const FOLDED_INV_GAPS: [f32; BINS - 1] = {
    let mut g = [0.0f32; BINS - 1];
    let mut k = 0;
    while k < BINS - 1 {
        g[k] = 1.0 / (FOLDED_CENTRES[k] - FOLDED_CENTRES[k + 1]);
        k += 1;
    }
    g
};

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
    #[inline(always)]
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
#[inline(always)]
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
        distance: SoftBin::linear_inv(len, frame.inv_dist_bin),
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
        for (k, &centre) in FOLDED_CENTRES.iter().enumerate() {
            let s = SoftBin::folded_angle(centre);
            let a = angle_bin(centre);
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
