//! Judging the whole shape, on a scale a person can read: the probability that a person
//! would keep it.
//!
//! The paper's plausibility is the normalised score of the best-scoring *subset* of parts,
//! maximised over categories ([`crate::PartialMatch::plausibility`], kept as
//! [`Judgement::paper`] and the `paper` ranking). It is a lower bound of the shape's
//! functionality: the parts outside the subset cost nothing, so a shelf with a tub through
//! it scores as its shelf. This module judges every part:
//!
//! - **Earning a place.** A part earns its place when it belongs to the matched subset of one
//!   of the shape's categories (the judged subset of [`crate::CategoryMatch`]), credited with
//!   that category's score, or when it holds such a part up (it touches it from below, as a
//!   leg does a seat). The categories' subsets are combined: a bench made of a table top and
//!   a chair's back has its top earned by the table and its back by the chair. The
//!   *earned share* is the earned parts' share of the surface area; the rest costs in
//!   proportion to its area ([`PartEarning`]).
//! - **Working in place.** The tests of [`crate::check`] (a wheel that does not reach the
//!   ground, a seat with a board over it, a floating piece, a tub perched on two posts):
//!   how many fail, how filled the worst free space is, how far off its support the worst
//!   group's centre of mass lies.
//! - **Functions beyond its kind.** How many more distinct functions (labels) the shape has
//!   than the real shapes of its categories have on average ([`crate::FunctionalityModel::label_frequencies`]).
//!
//! These [`FEATURES`] are combined by a logistic [`Calibration`] fitted on shapes people
//! judged ([`Calibration::fit`]: the library's real shapes and human-plausible offspring as
//! kept, broken variants and human-implausible offspring as not), so that
//! [`Judgement::plausibility`] reads as a probability. Multi-functionality counts only the
//! functions that work in place ([`Judgement::multi_functionality`]).

use fame_geom::{Category, Label, PartId, Shape};
use serde::{Deserialize, Serialize};

use crate::check::{CheckParams, CheckReport, Finding};
use crate::partial::PartialMatch;
use crate::set::ModelSet;

/// The features of a [`Judgement`], in [`Calibration`] order:
///
/// - `credited`: the area-weighted credit of the parts (each part the score of the category
///   whose matched subset it belongs to, or of the part it holds up; 0 for a part that
///   earned no place);
/// - `failed_tests`: how many tests of [`crate::check`] fail;
/// - `obstruction`: how filled the worst free space a function needs is (0 to 1);
/// - `perch_margin`: how far inside what holds it the worst-carried group's centre of mass
///   lies, over the diagonal, clamped to ±0.1 (negative outside);
/// - `excess_functions`: how many more distinct labels than the real shapes of its kind.
pub const FEATURES: [&str; 5] = [
    "credited",
    "failed_tests",
    "obstruction",
    "perch_margin",
    "excess_functions",
];

/// How a part earned its place ([`PartEarning::earned`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "by")]
pub enum Earned {
    /// It is in the matched subset of `category`, serving `label`.
    Function {
        /// The category whose subset it belongs to.
        category: Category,
        /// Its label, if any.
        label: Option<Label>,
    },
    /// It holds up `part`, which earned its place.
    HoldsUp {
        /// The part it holds up.
        part: String,
    },
    /// It earned no place.
    Nothing,
}

/// One part's place in the whole shape ([`Judgement::parts`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartEarning {
    /// The part.
    pub part: PartId,
    /// Its name.
    pub name: String,
    /// How it earned its place.
    pub earned: Earned,
    /// The score it is credited with: its category's score, or that of the part it holds up
    /// (0 when it earned nothing).
    pub credit: f64,
    /// Its share of the shape's surface area: what it costs when it earned nothing.
    pub area_share: f64,
    /// Whether a test of [`crate::check`] names it.
    pub fails_in_place: bool,
}

/// The whole-shape judgement of a shape ([`judge`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Judgement {
    /// The probability that a person would keep the shape ([`Calibration::probability`] of
    /// [`Self::features`]); the paper's rule when there is no calibration.
    pub plausibility: f64,
    /// The paper's plausibility: the best subset's normalised score, maximised over
    /// categories ([`PartialMatch::plausibility`]).
    pub paper: f64,
    /// Multi-functionality: the shape's categories whose function works in place: each keeps
    /// its functional core working ([`crate::check`]'s key part) and, when it has a model,
    /// its matched subset has no part failing a test. (The paper's count of categories
    /// scoring above 0.9 is [`PartialMatch::multi_functionality`].)
    pub multi_functionality: usize,
    /// The feature values, in [`FEATURES`] order.
    pub features: Vec<f64>,
    /// Every part's place.
    pub parts: Vec<PartEarning>,
    /// The earned parts' share of the surface area.
    pub earned_share: f64,
    /// What [`crate::check`] found.
    pub check: CheckReport,
    /// The partial match behind it.
    pub matched: PartialMatch,
}

impl Judgement {
    /// The category the paper's plausibility is taken from, if any.
    pub fn judged_category(&self) -> Option<&crate::CategoryMatch> {
        self.matched.judged_category()
    }

    /// The findings of [`crate::check`].
    pub fn findings(&self) -> &[Finding] {
        &self.check.findings
    }
}

/// A logistic calibration of the [`FEATURES`]: `1 / (1 + exp(-(bias + w · z)))` with `z`
/// the features standardised by `mean` and `scale`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The feature names, [`FEATURES`] when fitted by [`Calibration::fit`].
    pub features: Vec<String>,
    /// Their means over the fitting examples.
    pub mean: Vec<f64>,
    /// Their standard deviations over the fitting examples.
    pub scale: Vec<f64>,
    /// The weights of the standardised features.
    pub weights: Vec<f64>,
    /// The bias.
    pub bias: f64,
    /// Kept and not-kept examples it was fitted on.
    pub examples: [usize; 2],
}

/// The ridge penalty of [`Calibration::fit`] on the standardised weights.
pub const CALIBRATION_RIDGE: f64 = 1.0;

impl Calibration {
    /// The calibrated probability of feature values `x` ([`FEATURES`] order).
    pub fn probability(&self, x: &[f64]) -> f64 {
        let mut t = self.bias;
        for (k, w) in self.weights.iter().enumerate() {
            let v = x.get(k).copied().unwrap_or(self.mean[k]);
            t += w * (v - self.mean[k]) / self.scale[k];
        }
        1.0 / (1.0 + (-t).exp())
    }

    /// Fits the calibration on `examples`, each the feature values, whether the shape is
    /// kept (1) or not (0), and a weight: maximum likelihood with a ridge penalty
    /// [`CALIBRATION_RIDGE`] on the standardised weights, by deterministic Newton steps.
    /// `None` when a class is empty.
    pub fn fit(examples: &[(Vec<f64>, f64, f64)]) -> Option<Self> {
        let k = FEATURES.len();
        let kept = examples.iter().filter(|e| e.1 > 0.5).count();
        if kept == 0 || kept == examples.len() {
            return None;
        }
        let total: f64 = examples.iter().map(|e| e.2).sum();
        let mut mean = vec![0.0; k];
        for (x, _, w) in examples {
            for j in 0..k {
                mean[j] += w * x[j] / total;
            }
        }
        let mut scale = vec![0.0; k];
        for (x, _, w) in examples {
            for j in 0..k {
                scale[j] += w * (x[j] - mean[j]).powi(2) / total;
            }
        }
        let scale: Vec<f64> = scale.into_iter().map(|v| v.sqrt().max(1e-9)).collect();
        let z: Vec<Vec<f64>> = examples
            .iter()
            .map(|(x, _, _)| (0..k).map(|j| (x[j] - mean[j]) / scale[j]).collect())
            .collect();
        // Parameters: bias then the k weights.
        let n = k + 1;
        let mut beta = vec![0.0; n];
        for _ in 0..100 {
            let mut grad = vec![0.0; n];
            let mut hess = vec![vec![0.0; n]; n];
            for ((_, y, w), zi) in examples.iter().zip(&z) {
                let row: Vec<f64> = std::iter::once(1.0).chain(zi.iter().copied()).collect();
                let t: f64 = row.iter().zip(&beta).map(|(a, b)| a * b).sum();
                let p = 1.0 / (1.0 + (-t).exp());
                let v = (p * (1.0 - p)).max(1e-12);
                for a in 0..n {
                    grad[a] += w * (y - p) * row[a];
                    for b in 0..n {
                        hess[a][b] += w * v * row[a] * row[b];
                    }
                }
            }
            for a in 1..n {
                grad[a] -= 2.0 * CALIBRATION_RIDGE * beta[a];
                hess[a][a] += 2.0 * CALIBRATION_RIDGE;
            }
            let step = solve(hess, grad)?;
            let mut largest = 0.0f64;
            for (b, s) in beta.iter_mut().zip(&step) {
                *b += s;
                largest = largest.max(s.abs());
            }
            if largest < 1e-10 {
                break;
            }
        }
        Some(Calibration {
            features: FEATURES.iter().map(|s| s.to_string()).collect(),
            mean,
            scale,
            bias: beta[0],
            weights: beta[1..].to_vec(),
            examples: [kept, examples.len() - kept],
        })
    }
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None` when `a` is
/// singular.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let (done, rest) = a.split_at_mut(col + 1);
        let top = &done[col];
        for (i, row) in rest.iter_mut().enumerate() {
            let f = row[col] / top[col];
            for (x, t) in row[col..].iter_mut().zip(&top[col..]) {
                *x -= f * t;
            }
            b[col + 1 + i] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|c| a[row][c] * x[c]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}

/// Judges `shape` whole from its partial match `matched` (by `models`): runs
/// [`crate::check`] with `params`, works out every part's place and the [`FEATURES`], and
/// calibrates them with the models' calibration ([`ModelSet::calibration`]; the paper's
/// plausibility without one).
pub fn judge(
    shape: &Shape,
    models: &ModelSet<'_>,
    matched: PartialMatch,
    params: &CheckParams,
) -> Judgement {
    let calibration = models.calibration();
    let check = crate::check::check(shape, models, params);
    let n = shape.parts.len();
    let areas: Vec<f64> = shape
        .parts
        .iter()
        .map(|p| match p.is_point_set() {
            true => p.samples.len() as f64,
            false => f64::from(p.mesh.area()),
        })
        .collect();
    let total = areas.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let failing: std::collections::BTreeSet<PartId> = check
        .findings
        .iter()
        .flat_map(|f| f.parts.iter().copied())
        .collect();
    // The categories whose subsets earn places: the shape's own, else the judged one.
    let own: Vec<usize> = match matched.categories.iter().any(|c| c.relevant) {
        true => (0..matched.categories.len())
            .filter(|&i| matched.categories[i].relevant)
            .collect(),
        false => matched.judged.into_iter().collect(),
    };
    let mut earned: Vec<(Earned, f64)> = vec![(Earned::Nothing, 0.0); n];
    for &c in &own {
        let category = &matched.categories[c];
        if category.score <= 0.0 {
            continue;
        }
        for &i in &category.judged().parts {
            if i < n && category.score > earned[i].1 {
                earned[i] = (
                    Earned::Function {
                        category: category.category.clone(),
                        label: shape.parts[i].label.clone(),
                    },
                    category.score,
                );
            }
        }
    }
    // Parts that hold an earned part up: they touch it and lie below its centre.
    let boxes: Vec<fame_geom::Aabb> = shape.parts.iter().map(|p| p.aabb()).collect();
    for _ in 0..n {
        let mut changed = false;
        for contact in &shape.contacts {
            let (Some(a), Some(b)) = (
                shape.part_index(contact.parts[0]),
                shape.part_index(contact.parts[1]),
            ) else {
                continue;
            };
            for (low, high) in [(a, b), (b, a)] {
                let credit = earned[high].1;
                if credit > earned[low].1 && boxes[low].min.z < boxes[high].center().z {
                    earned[low] = (
                        Earned::HoldsUp {
                            part: shape.parts[high].name.clone(),
                        },
                        credit,
                    );
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let parts: Vec<PartEarning> = shape
        .parts
        .iter()
        .zip(earned)
        .zip(&areas)
        .map(|((p, (earned, credit)), a)| PartEarning {
            part: p.id,
            name: p.name.clone(),
            earned,
            credit,
            area_share: a / total,
            fails_in_place: failing.contains(&p.id),
        })
        .collect();
    let earned_share: f64 = parts
        .iter()
        .filter(|p| p.earned != Earned::Nothing)
        .map(|p| p.area_share)
        .sum();
    let credited: f64 = parts.iter().map(|p| p.area_share * p.credit).sum();
    let failed_tests = check
        .tests
        .iter()
        .filter(|t| !check.passed_test(**t))
        .count();
    let excess = excess_functions(shape, models);
    let paper = matched.plausibility;
    let features = vec![
        credited,
        failed_tests as f64,
        check.measures.obstruction,
        check.measures.perch_margin.clamp(-0.1, 0.1),
        excess,
    ];
    let plausibility = calibration.map_or(paper, |c| c.probability(&features));
    // Functions that work in place: the shape's categories that keep their functional core
    // working and, when they have a model, whose matched subset has no part failing a test.
    let multi_functionality = check
        .cores
        .iter()
        .filter(|(_, kept)| *kept == Some(true))
        .filter(|(category, _)| {
            matched
                .categories
                .iter()
                .find(|c| &c.category == category)
                .is_none_or(|c| {
                    c.judged()
                        .parts
                        .iter()
                        .all(|&i| i >= n || !failing.contains(&shape.parts[i].id))
                })
        })
        .count();
    Judgement {
        plausibility,
        paper,
        multi_functionality,
        features,
        parts,
        earned_share,
        check,
        matched,
    }
}

/// How many more distinct labels `shape` has than the real shapes of the categories it
/// keeps the core of have on average (the sum of their label frequencies,
/// [`ModelSet::label_frequencies`], the largest over those categories; all of its
/// categories when it keeps none), at least 0.
fn excess_functions(shape: &Shape, models: &ModelSet<'_>) -> f64 {
    let labels: std::collections::BTreeSet<&Label> = shape
        .parts
        .iter()
        .filter_map(|p| p.label.as_ref())
        .collect();
    let params = CheckParams::default();
    let mut typical_kept: Option<f64> = None;
    let mut typical_any: Option<f64> = None;
    for category in &shape.categories {
        let frequencies = models.label_frequencies(category);
        if frequencies.is_empty() {
            continue;
        }
        let typical: f64 = frequencies.iter().map(|(_, f)| f).sum();
        typical_any = Some(typical_any.map_or(typical, |t: f64| t.max(typical)));
        let core = crate::check::core_of(&frequencies, &params);
        if core
            .iter()
            .all(|alts| alts.iter().any(|l| labels.contains(l)))
        {
            typical_kept = Some(typical_kept.map_or(typical, |t: f64| t.max(typical)));
        }
    }
    match typical_kept.or(typical_any) {
        Some(t) => (labels.len() as f64 - t).max(0.0),
        None => 0.0,
    }
}

/// How a calibration is fitted ([`fit_calibration`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationOptions {
    /// The weight of each real (library) shape, kept: there are many, and they are not
    /// offspring.
    pub real_weight: f64,
    /// Broken variants ([`crate::evaluate::Broken`]) are made of every this-many-th real
    /// shape (0: none), each not kept, with weight [`Self::broken_weight`].
    pub broken_every: usize,
    /// The weight of each broken variant.
    pub broken_weight: f64,
    /// Threads to score on (the result does not depend on it).
    pub threads: usize,
    /// The seed of the broken variants.
    pub seed: u64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            real_weight: 0.3,
            broken_every: 8,
            broken_weight: 0.3,
            threads: 1,
            seed: 0,
        }
    }
}

/// The [`FEATURES`] of `shape` judged by `kb` ([`crate::KnowledgeBase::score`]'s partial
/// match and [`judge`]).
pub fn features_of(kb: &crate::KnowledgeBase, shape: &Shape) -> crate::Result<Vec<f64>> {
    let matched = kb.partial_match(shape, &crate::PartialParams::for_any_category())?;
    let mut models = ModelSet::from(kb);
    models.set_calibration(None);
    Ok(judge(shape, &models, matched, &CheckParams::default()).features)
}

/// Fits the whole-shape calibration of `kb`: `real` shapes (the library, each scored
/// leave-one-out, as its own name leaves it out of every model) kept, broken variants of
/// some of them not kept, and `judged` shapes with their human scores (plausible kept,
/// implausible not, borderline left out). `None` when a class is empty.
pub fn fit_calibration(
    kb: &crate::KnowledgeBase,
    real: &[Shape],
    judged: &[(Shape, f64)],
    options: &CalibrationOptions,
) -> crate::Result<Option<Calibration>> {
    use rand::SeedableRng;
    // (shape, kept, weight), in a fixed order.
    let mut items: Vec<(Shape, f64, f64)> = Vec::new();
    for shape in real {
        items.push((shape.clone(), 1.0, options.real_weight));
    }
    if options.broken_every > 0 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed);
        for q in (0..real.len()).step_by(options.broken_every) {
            for kind in crate::evaluate::Broken::ALL {
                let Some(mut variant) = crate::evaluate::broken_variant(real, q, kind, &mut rng)
                else {
                    continue;
                };
                for p in &mut variant.parts {
                    p.samples.clear();
                    p.sample_fields.clear();
                }
                fame_geom::sample_surface(
                    &mut variant,
                    fame_geom::DEFAULT_SAMPLES_PER_SHAPE,
                    options.seed ^ q as u64,
                );
                if crate::prepare(&mut variant, 0).is_ok() {
                    items.push((variant, 0.0, options.broken_weight));
                }
            }
        }
    }
    for (shape, human) in judged {
        if *human >= 2.0 / 3.0 - 1e-9 {
            items.push((shape.clone(), 1.0, 1.0));
        } else if *human <= 1.0 / 6.0 + 1e-9 {
            items.push((shape.clone(), 0.0, 1.0));
        }
    }
    let threads = options.threads.clamp(1, items.len().max(1));
    let features: Vec<crate::Result<Vec<f64>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let items = &items;
                scope.spawn(move || {
                    (t..items.len())
                        .step_by(threads)
                        .map(|i| (i, features_of(kb, &items[i].0)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(usize, crate::Result<Vec<f64>>)> = handles
            .into_iter()
            .flat_map(|h| h.join().expect("a calibration thread panicked"))
            .collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, f)| f).collect()
    });
    let mut examples = Vec::with_capacity(items.len());
    for ((_, kept, weight), f) in items.iter().zip(features) {
        examples.push((f?, *kept, *weight));
    }
    Ok(Calibration::fit(&examples))
}
