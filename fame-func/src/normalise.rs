//! Score normalisation: how one category model maps block distances to a raw score and a raw
//! score to `[0, 1]`, fitted on the training shapes (paper, "Functionality score
//! normalization").
//!
//! A [`ScoreScale`] holds what is fitted for one way of obtaining a query's weight fields
//! (from its part labels, or predicted by the model): the learned block weights, the
//! leave-one-out in-category and the out-of-category raw scores, and a logistic calibration.
//! Queries scored one way are normalised by the scale fitted the same way, so that a shape
//! never seen, an offspring and a leave-one-out training shape land on one scale.

use serde::{Deserialize, Serialize};

use crate::hist::{BLOCKS, raw_score};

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
    /// at their class frequencies (see [`ScoreScale::calibration`]).
    Logistic,
    /// [`Normalisation::Logistic`] for equal priors: the same curve with the log prior odds
    /// `ln(n_in / n_out)` taken out of its intercept, so that 0.5 is where an in-category
    /// and an out-of-category score are equally likely, whatever the category's size.
    BalancedLogistic,
}

impl Normalisation {
    /// Every normalisation, in declaration order.
    pub const ALL: [Normalisation; 6] = [
        Normalisation::Paper,
        Normalisation::BetaProduct,
        Normalisation::InCategoryCdf,
        Normalisation::PaperBeta,
        Normalisation::Logistic,
        Normalisation::BalancedLogistic,
    ];
}

/// What a category model fits for one way of obtaining weight fields (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoreScale {
    /// The learned block weights (non-negative, summing to 1).
    pub weights: [f64; BLOCKS],
    /// Leave-one-out raw scores of the category's training shapes, ascending.
    pub in_scores: Vec<f64>,
    /// Raw scores of the other categories' training shapes, ascending.
    pub out_scores: Vec<f64>,
    /// The logistic calibration `(a, b)` of [`Normalisation::Logistic`].
    pub calibration: [f64; 2],
}

impl ScoreScale {
    /// Fits a scale to the block distances of the in-category shapes (each left out of the
    /// kNN) and of the out-of-category shapes: block weights by
    /// [`learn_block_weights`], then their raw scores and the logistic calibration.
    pub fn fit(d_in: &[[f64; BLOCKS]], d_out: &[[f64; BLOCKS]]) -> Self {
        let weights = learn_block_weights(d_in, d_out);
        let mut in_scores: Vec<f64> = d_in.iter().map(|d| raw_score(&weights, d)).collect();
        let mut out_scores: Vec<f64> = d_out.iter().map(|d| raw_score(&weights, d)).collect();
        in_scores.sort_by(f64::total_cmp);
        out_scores.sort_by(f64::total_cmp);
        let calibration = fit_logistic(&in_scores, &out_scores);
        Self {
            weights,
            in_scores,
            out_scores,
            calibration,
        }
    }

    /// The raw score `1 - sum w_t d_t` of block distances `d`.
    pub fn raw(&self, d: &[f64; BLOCKS]) -> f64 {
        raw_score(&self.weights, d)
    }

    /// The AUC of the in-category against the out-of-category raw scores.
    pub fn auc(&self) -> f64 {
        auc(&self.in_scores, &self.out_scores)
    }

    /// The normalised score in `[0, 1]` of a raw score.
    pub fn normalise(&self, raw: f64, normalisation: Normalisation) -> f64 {
        let (ni, no) = (self.in_scores.len() as f64, self.out_scores.len() as f64);
        match normalisation {
            Normalisation::Paper => {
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
            Normalisation::BalancedLogistic => {
                let [a, b] = self.calibration;
                if ni == 0.0 || no == 0.0 {
                    return 0.5;
                }
                let prior_logit = (ni / no).ln();
                1.0 / (1.0 + (-(a - prior_logit + b * raw)).exp())
            }
        }
    }
}

fn ecdf(sorted: &[f64], s: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted.partition_point(|&v| v <= s) as f64 / sorted.len() as f64
}

/// The cumulative distribution at `s` of a Beta distribution fitted to `sorted` by the method
/// of moments (the sample variance with `n - 1`, as the authors' Accord.NET fit), the
/// empirical one when the moments admit no Beta. The regularised incomplete beta function is
/// statrs's.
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
    let x = s.clamp(0.0, 1.0);
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    statrs::function::beta::beta_reg(mean * common, (1.0 - mean) * common, x).clamp(0.0, 1.0)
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

/// Learns the block weights (non-negative, summing to 1) so that the in-category distance
/// vectors `d_in` score above the out-of-category ones `d_out`: exponentiated-gradient descent
/// on the mean pairwise logistic loss of `s_in - s_out = w.(d_out - d_in)`, from uniform
/// weights, 60 deterministic steps of at most a factor e^0.1 per weight (early stopping keeps
/// the weights from collapsing onto one block, which overfits small categories). The logistic
/// loss is a surrogate of the AUC, and a step can lower the AUC itself (the sofas of the
/// second-wave library: 0.957 after 60 steps, 0.987 uniform), so the weights returned are
/// those of the step, the uniform start included, with the best pairwise AUC (the first
/// of equals). Returns uniform weights when a set is empty.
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
    // Pairs ranked correctly (ties one half), doubled: the AUC times 2 |deltas|, exact.
    let ranked = |m: f64| -> u64 {
        if m > 0.0 {
            2
        } else if m == 0.0 {
            1
        } else {
            0
        }
    };
    let mut best = (0u64, w);
    for step in 0..=LEARN_STEPS {
        let mut g = [0.0; BLOCKS];
        let mut correct = 0u64;
        for d in &deltas {
            let m = margin(&w, d);
            correct += ranked(m);
            let m = m / tau;
            let s = 1.0 / (1.0 + m.exp()); // sigmoid(-m)
            for t in 0..BLOCKS {
                g[t] -= s * d[t] / tau;
            }
        }
        if correct > best.0 {
            best = (correct, w);
        }
        let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if step == LEARN_STEPS || gmax <= 0.0 {
            break;
        }
        let mut sum = 0.0;
        for t in 0..BLOCKS {
            w[t] *= (-LEARN_RATE * g[t] / gmax).exp();
            sum += w[t];
        }
        w.iter_mut().for_each(|v| *v /= sum);
    }
    best.1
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
