//! Which category is a shape? A joint classifier over every model's raw score.
//!
//! Each category model's score says how well a shape fits *that* category; taken one at a
//! time (the per-model logistic calibration, [`crate::CategoryScore::probability`]) they do
//! not say which category fits best, because categories that share their labels score each
//! other's shapes highly too: a cabinet's boards are a passable chair seat, a desk is a
//! passable table. A [`CategoryClassifier`] reads the vector of every model's raw score at
//! once (multinomial logistic regression, "stacking"), so that "high as a chair, higher
//! still as a cabinet" can mean cabinet.
//!
//! It is fitted on the training shapes' honest scores: each shape's score under its own
//! category's model with itself left out of the kNN (and, for predicted fields, with a
//! predictor that never saw it: the cross-fitted folds), and under every other model as an
//! out-of-category shape. These are the scores a new shape gets, so the classifier meets
//! the same distribution at query time.
//!
//! Every training shape weighs the same, so the categories' frequencies in the library are
//! the classifier's prior (61 chairs, 7 benches in the shipped one, roughly as common as
//! they are in furniture catalogues). Weighting the classes to equal total weight instead
//! was measured worse on every figure of the quality example (`docs/algorithms.md`): it
//! sends doubtful shapes to the small categories, whose loose score scales then judge
//! them leniently.

use serde::{Deserialize, Serialize};

/// Full-batch gradient steps of the fit (convex; enough to converge on a few hundred shapes).
const STEPS: usize = 3000;
/// The step size in standardised units.
const STEP: f64 = 0.5;
/// L2 penalty on the weights (not on the biases), per unit of total sample weight (the
/// sample weights sum to 1).
const L2: f64 = 1e-2;

/// A multinomial logistic regression from every model's raw score to the probability of
/// each category (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryClassifier {
    /// The categories, in the knowledge base's model order; also the order of the features
    /// (the raw score under each category's model).
    pub categories: Vec<String>,
    /// Feature means, for standardisation.
    pub mean: Vec<f64>,
    /// Feature standard deviations, for standardisation.
    pub sd: Vec<f64>,
    /// Per category: the bias, then one weight per feature (standardised units).
    pub weights: Vec<Vec<f64>>,
}

impl CategoryClassifier {
    /// Fits the classifier to `features[i]` (the raw score of shape `i` under each of the
    /// `categories`' models) and `targets[i]` (the index of its category). `None` when
    /// fewer than two categories or no shapes are given, or a feature vector has the wrong
    /// length. Deterministic.
    pub fn fit(categories: Vec<String>, features: &[Vec<f64>], targets: &[usize]) -> Option<Self> {
        let c = categories.len();
        if c < 2
            || features.is_empty()
            || features.len() != targets.len()
            || features
                .iter()
                .any(|f| f.len() != c || f.iter().any(|v| !v.is_finite()))
            || targets.iter().any(|&t| t >= c)
        {
            return None;
        }
        let n = features.len();
        let mut mean = vec![0.0; c];
        for f in features {
            for (m, v) in mean.iter_mut().zip(f) {
                *m += v / n as f64;
            }
        }
        let mut sd = vec![0.0; c];
        for f in features {
            for ((s, v), m) in sd.iter_mut().zip(f).zip(&mean) {
                *s += (v - m).powi(2) / n as f64;
            }
        }
        for s in &mut sd {
            *s = s.sqrt().max(1e-9);
        }
        let x: Vec<Vec<f64>> = features
            .iter()
            .map(|f| {
                f.iter()
                    .zip(&mean)
                    .zip(&sd)
                    .map(|((v, m), s)| (v - m) / s)
                    .collect()
            })
            .collect();
        // Every shape weighs the same, so the classes' frequencies in the training set are
        // the prior (module docs).
        let sample_weight = 1.0 / n as f64;
        let mut w = vec![vec![0.0; c + 1]; c];
        let mut grad = vec![vec![0.0; c + 1]; c];
        let mut p = vec![0.0; c];
        for _ in 0..STEPS {
            for g in &mut grad {
                g.iter_mut().for_each(|v| *v = 0.0);
            }
            for (xi, &t) in x.iter().zip(targets) {
                softmax_into(&w, xi, &mut p);
                for (k, g) in grad.iter_mut().enumerate() {
                    let e = sample_weight * (p[k] - if k == t { 1.0 } else { 0.0 });
                    g[0] += e;
                    for (gj, xj) in g[1..].iter_mut().zip(xi) {
                        *gj += e * xj;
                    }
                }
            }
            for (wk, gk) in w.iter_mut().zip(&grad) {
                wk[0] -= STEP * gk[0];
                for (wj, gj) in wk[1..].iter_mut().zip(&gk[1..]) {
                    *wj -= STEP * (gj + L2 * *wj);
                }
            }
        }
        Some(CategoryClassifier {
            categories,
            mean,
            sd,
            weights: w,
        })
    }

    /// The probability of each category (in [`Self::categories`] order) for a shape whose
    /// raw scores under the categories' models are `raw` (same order). `None` when `raw` has
    /// the wrong length or a value that is not finite.
    pub fn probabilities(&self, raw: &[f64]) -> Option<Vec<f64>> {
        if raw.len() != self.categories.len() || raw.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let x: Vec<f64> = raw
            .iter()
            .zip(&self.mean)
            .zip(&self.sd)
            .map(|((v, m), s)| (v - m) / s)
            .collect();
        let mut p = vec![0.0; self.categories.len()];
        softmax_into(&self.weights, &x, &mut p);
        Some(p)
    }

    /// Checks the stored shapes (what a file could get wrong): the field at fault and why.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let c = self.categories.len();
        if self.mean.len() != c {
            return Err((
                "mean".into(),
                format!("{} values for {c} categories", self.mean.len()),
            ));
        }
        if self.sd.len() != c || self.sd.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(("sd".into(), format!("needs {c} positive values")));
        }
        if self.weights.len() != c || self.weights.iter().any(|w| w.len() != c + 1) {
            return Err((
                "weights".into(),
                format!("needs {c} rows of {} values", c + 1),
            ));
        }
        if self
            .weights
            .iter()
            .flatten()
            .chain(&self.mean)
            .any(|v| !v.is_finite())
        {
            return Err(("weights".into(), "a value is not finite".into()));
        }
        Ok(())
    }
}

/// `p = softmax(w x)` with `w[k] = [bias, weights...]`.
fn softmax_into(w: &[Vec<f64>], x: &[f64], p: &mut [f64]) {
    for (pk, wk) in p.iter_mut().zip(w) {
        *pk = wk[0] + wk[1..].iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    }
    let max = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for v in p.iter_mut() {
        *v = (*v - max).exp();
        sum += *v;
    }
    for v in p.iter_mut() {
        *v /= sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separates_what_one_score_at_a_time_cannot() {
        // Class 1 scores high under both models, class 0 high under model 0 only: model 0's
        // score alone cannot tell them apart, the pair can.
        let mut features = Vec::new();
        let mut targets = Vec::new();
        for i in 0..20 {
            let e = f64::from(i) * 0.005;
            features.push(vec![0.9 + e, 0.3 + e]);
            targets.push(0);
            features.push(vec![0.9 + e, 0.8 + e]);
            targets.push(1);
        }
        let c = CategoryClassifier::fit(vec!["a".into(), "b".into()], &features, &targets)
            .expect("fit");
        assert!(c.check().is_ok());
        let p0 = c.probabilities(&[0.95, 0.32]).unwrap();
        let p1 = c.probabilities(&[0.95, 0.82]).unwrap();
        assert!(p0[0] > 0.9 && p1[1] > 0.9, "{p0:?} {p1:?}");
        assert!((p0.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(c.probabilities(&[0.9]).is_none());
        assert!(c.probabilities(&[f64::NAN, 0.1]).is_none());
    }

    #[test]
    fn refuses_what_it_cannot_fit() {
        let two = vec!["a".to_string(), "b".to_string()];
        assert!(CategoryClassifier::fit(vec!["a".into()], &[vec![0.1]], &[0]).is_none());
        assert!(CategoryClassifier::fit(two.clone(), &[], &[]).is_none());
        assert!(CategoryClassifier::fit(two.clone(), &[vec![0.1]], &[0]).is_none());
        assert!(CategoryClassifier::fit(two, &[vec![0.1, 0.2]], &[2]).is_none());
    }
}
