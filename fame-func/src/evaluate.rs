//! Quality as a user meets it: leave-one-shape-out evaluation of a knowledge base's training
//! recipe on a labelled library.
//!
//! For each query shape (every [`EvalOptions::every`]-th shape whose category keeps a model
//! without it), a knowledge base is trained on every *other* shape ([`TrainingSet::train`]
//! with the query left out: it is neither a training shape nor an out-of-category example).
//! The query then arrives as a new user's shape would: its categories are removed, its
//! contacts are detected afresh, and for the [`FieldSource::Predicted`] figures its labels and
//! stored fields are removed too, so every category model predicts its own patches on it. The
//! [`FieldSource::Labels`] figures keep the annotated labels, for comparison.
//!
//! Measured per query:
//! * **category ranking**: every model's whole-shape category probability
//!   ([`crate::CategoryScore::probability`]), for top-1 and top-3 accuracy (the report also
//!   gives top-1 under every normalisation);
//! * **plausibility** of the real shape and of its **broken variants** ([`Broken`]), made from
//!   the annotated shape and then imported the same way (re-sampled, contacts detected): by
//!   reverse beam-search partial matching over every model ([`EvalOptions::partial`]) or by
//!   the whole-shape score;
//! * **part-label accuracy**: the share of the query's surface area whose label predicted by
//!   its own category's model (the paper's part rule) equals the annotation, averaged over
//!   queries (each shape counts once, whatever its size or unit).
//!
//! Queries are spread over [`EvalOptions::threads`] threads, each with its own
//! [`TrainingSet`]; the result does not depend on the thread count.

use std::collections::BTreeMap;

use fame_geom::math::Vector;
use fame_geom::{Label, PartId, PartTransform, Shape};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::fields::{FieldSource, Patches};
use crate::normalise::{Normalisation, auc};
use crate::partial::PartialParams;
use crate::predict::{LabelRule, part_labels};
use crate::query::{Categories, ScoreOptions, prepare};
use crate::train::{TrainParams, TrainingSet};

/// The kinds of broken variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Broken {
    /// Every part labelled `support` removed (when that leaves something).
    SupportsRemoved,
    /// The largest part lifted by 20 % of the diagonal, floating free.
    PartFloated,
    /// The largest `sitting` or `placement` part shrunk to a tenth about its centre.
    SeatOrTopShrunk,
    /// The parts' places permuted: each part moved so that its box centre is where another
    /// part's was.
    PartsShuffled,
    /// Half of the shape's parts and half of an unrelated shape's (another category), the
    /// other one scaled to the same diagonal and centred on it.
    UnrelatedMix,
}

impl Broken {
    /// Every kind, in declaration order.
    pub const ALL: [Broken; 5] = [
        Broken::SupportsRemoved,
        Broken::PartFloated,
        Broken::SeatOrTopShrunk,
        Broken::PartsShuffled,
        Broken::UnrelatedMix,
    ];

    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Broken::SupportsRemoved => "supports removed",
            Broken::PartFloated => "part floated",
            Broken::SeatOrTopShrunk => "seat/top shrunk",
            Broken::PartsShuffled => "parts shuffled",
            Broken::UnrelatedMix => "unrelated mix",
        }
    }
}

/// Options of [`evaluate`].
#[derive(Clone, Debug, PartialEq)]
pub struct EvalOptions {
    /// How every leave-one-out knowledge base is trained.
    pub train: TrainParams,
    /// Evaluate every `every`-th eligible shape (1: all of them).
    pub every: usize,
    /// Judge plausibility by reverse beam-search partial matching (else by the best
    /// whole-shape score).
    pub partial: bool,
    /// Worker threads (the result does not depend on it).
    pub threads: usize,
    /// The seed of the variants that draw at random (shuffles, mixes, re-sampling).
    pub seed: u64,
    /// The partial matching's options (its scoring options are set per source: every
    /// model, fields predicted or from labels, ancestors left out).
    pub matching: PartialParams,
    /// Keep the knowledge base's joint category classifier ([`crate::classify`]); without
    /// it, category probabilities are each model's own logistic calibration.
    pub joint_classifier: bool,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            train: TrainParams::default(),
            every: 1,
            partial: true,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            seed: 0x5eed,
            matching: PartialParams::default(),
            joint_classifier: true,
        }
    }
}

/// What one source of weight fields gave for one query.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceRecord {
    /// Every model's whole-shape category probability ([`crate::CategoryScore::probability`]),
    /// most probable first.
    pub ranking: Vec<(String, f64)>,
    /// Every model's whole-shape raw score and its value under each of
    /// [`Normalisation::ALL`], in model order (to compare normalisations on one run).
    pub by_normalisation: Vec<(String, f64, Vec<f64>)>,
    /// The real shape's plausibility.
    pub real: f64,
    /// The broken variants' plausibilities.
    pub broken: Vec<(Broken, f64)>,
}

/// What was measured on one query shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QueryRecord {
    /// The shape.
    pub shape: String,
    /// Its category.
    pub category: String,
    /// With labels removed and predicted.
    pub predicted: SourceRecord,
    /// With the annotated labels.
    pub labels: SourceRecord,
    /// The share of its area whose predicted label is the annotated one.
    pub label_accuracy: f64,
}

/// The records of an evaluation and the figures computed from them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// One record per query, in shape order.
    pub records: Vec<QueryRecord>,
    /// Shapes not evaluated because their category has no model without them.
    pub skipped: Vec<String>,
}

impl Evaluation {
    fn source(r: &QueryRecord, source: FieldSource) -> &SourceRecord {
        match source {
            FieldSource::Predicted => &r.predicted,
            FieldSource::Labels => &r.labels,
        }
    }

    /// The share of queries whose own category is among the `k` best-scoring ones.
    pub fn top_k(&self, source: FieldSource, k: usize) -> f64 {
        let hits = self
            .records
            .iter()
            .filter(|r| {
                Self::source(r, source)
                    .ranking
                    .iter()
                    .take(k)
                    .any(|(c, _)| *c == r.category)
            })
            .count();
        hits as f64 / self.records.len().max(1) as f64
    }

    /// The share of queries whose own category has the best whole-shape score under the
    /// normalisation `k` of [`Normalisation::ALL`] (`None`: the raw score).
    pub fn top_1_under(&self, source: FieldSource, k: Option<usize>) -> f64 {
        let hits = self
            .records
            .iter()
            .filter(|r| {
                let rows = &Self::source(r, source).by_normalisation;
                let value = |row: &(String, f64, Vec<f64>)| k.map_or(row.1, |k| row.2[k]);
                rows.iter()
                    .max_by(|a, b| value(a).total_cmp(&value(b)))
                    .is_some_and(|best| best.0 == r.category)
            })
            .count();
        hits as f64 / self.records.len().max(1) as f64
    }

    /// The real shapes' plausibilities.
    pub fn real(&self, source: FieldSource) -> Vec<f64> {
        self.records
            .iter()
            .map(|r| Self::source(r, source).real)
            .collect()
    }

    /// The broken variants' plausibilities, of one kind or of all.
    pub fn broken(&self, source: FieldSource, kind: Option<Broken>) -> Vec<f64> {
        self.records
            .iter()
            .flat_map(|r| Self::source(r, source).broken.iter())
            .filter(|(k, _)| kind.is_none_or(|want| want == *k))
            .map(|(_, v)| *v)
            .collect()
    }

    /// The AUC of real against broken plausibility (of one kind or of all).
    pub fn auc(&self, source: FieldSource, kind: Option<Broken>) -> f64 {
        auc(&self.real(source), &self.broken(source, kind))
    }

    /// The share of real shapes with plausibility at least `threshold`.
    pub fn saturated(&self, source: FieldSource, threshold: f64) -> f64 {
        let real = self.real(source);
        real.iter().filter(|&&v| v >= threshold).count() as f64 / real.len().max(1) as f64
    }

    /// The median plausibility of the real shapes minus that of the broken variants.
    pub fn median_gap(&self, source: FieldSource) -> f64 {
        median(&self.real(source)) - median(&self.broken(source, None))
    }

    /// The mean over queries of the share of area labelled right.
    pub fn label_accuracy(&self) -> f64 {
        self.records.iter().map(|r| r.label_accuracy).sum::<f64>()
            / self.records.len().max(1) as f64
    }

    /// A plain-text table of every figure, predicted and annotated labels side by side.
    pub fn report(&self) -> String {
        let mut out = String::new();
        let row = |out: &mut String, name: &str, f: &dyn Fn(FieldSource) -> String| {
            out.push_str(&format!(
                "| {name} | {} | {} |\n",
                f(FieldSource::Predicted),
                f(FieldSource::Labels)
            ));
        };
        out.push_str(&format!(
            "{} queries, leave-one-shape-out ({} not evaluated: their category has no model without them)\n\n",
            self.records.len(),
            self.skipped.len()
        ));
        out.push_str("| figure | labels removed, predicted | annotated labels |\n|---|---|---|\n");
        let pct = |v: f64| format!("{:.1} %", 100.0 * v);
        row(&mut out, "category top-1", &|s| pct(self.top_k(s, 1)));
        row(&mut out, "category top-3", &|s| pct(self.top_k(s, 3)));
        for (k, n) in Normalisation::ALL.iter().enumerate() {
            row(&mut out, &format!("  top-1 under {n:?}"), &|s| {
                pct(self.top_1_under(s, Some(k)))
            });
        }
        row(&mut out, "  top-1 by raw score", &|s| {
            pct(self.top_1_under(s, None))
        });
        row(&mut out, "real vs broken AUC", &|s| {
            format!("{:.3}", self.auc(s, None))
        });
        for kind in Broken::ALL {
            let n = self.broken(FieldSource::Predicted, Some(kind)).len();
            row(&mut out, &format!("  AUC, {} ({n})", kind.name()), &|s| {
                format!("{:.3}", self.auc(s, Some(kind)))
            });
        }
        row(&mut out, "real shapes at >= 0.999 plausibility", &|s| {
            pct(self.saturated(s, 0.999))
        });
        row(&mut out, "median real - median broken plausibility", &|s| {
            format!("{:.3}", self.median_gap(s))
        });
        row(&mut out, "median real plausibility", &|s| {
            format!("{:.3}", median(&self.real(s)))
        });
        out.push_str(&format!(
            "| part-label accuracy by area (own category, mean over shapes) | {} | - |\n",
            pct(self.label_accuracy())
        ));
        let mut confusion: BTreeMap<(String, String), usize> = BTreeMap::new();
        for r in &self.records {
            if let Some((top, _)) = r.predicted.ranking.first()
                && *top != r.category
            {
                *confusion
                    .entry((r.category.clone(), top.clone()))
                    .or_default() += 1;
            }
        }
        let mut c: Vec<_> = confusion.into_iter().collect();
        c.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let list: Vec<String> = c
            .iter()
            .take(12)
            .map(|((a, b), n)| format!("{a}->{b} {n}"))
            .collect();
        out.push_str(&format!(
            "\nmost frequent top-1 confusions (predicted): {}\n",
            list.join(", ")
        ));
        out
    }
}

fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Evaluates the training recipe `options.train` on `shapes`, leave-one-shape-out (see the
/// module docs).
pub fn evaluate(shapes: &[Shape], options: &EvalOptions) -> Result<Evaluation> {
    if options.every == 0 {
        return Err(FuncError::InvalidArgument(
            "every must be at least 1".into(),
        ));
    }
    // Eligible queries: a category with more than `min_shapes` shapes keeps a model without
    // any one of them.
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for s in shapes {
        if let Some(c) = s.categories.first() {
            *counts.entry(c.as_str()).or_default() += 1;
        }
    }
    let mut eligible = Vec::new();
    let mut skipped = Vec::new();
    for (i, s) in shapes.iter().enumerate() {
        let Some(c) = s.categories.first() else {
            continue;
        };
        let n = counts[c.as_str()];
        if n >= options.train.min_shapes {
            if n > options.train.min_shapes {
                eligible.push(i);
            } else {
                skipped.push(s.name.clone());
            }
        }
    }
    let queries: Vec<usize> = eligible.into_iter().step_by(options.every).collect();
    let threads = options.threads.clamp(1, queries.len().max(1));
    let results: Vec<Result<Vec<(usize, QueryRecord)>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let mine: Vec<usize> = queries.iter().copied().skip(t).step_by(threads).collect();
                scope.spawn(move || {
                    let set = TrainingSet::new(shapes);
                    mine.into_iter()
                        .map(|q| evaluate_query(&set, q, options).map(|r| (q, r)))
                        .collect::<Result<Vec<_>>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("an evaluation thread panicked"))
            .collect()
    });
    let mut records: Vec<(usize, QueryRecord)> = Vec::new();
    for r in results {
        records.extend(r?);
    }
    records.sort_by_key(|(q, _)| *q);
    Ok(Evaluation {
        records: records.into_iter().map(|(_, r)| r).collect(),
        skipped,
    })
}

/// A seed for query `q`.
fn query_seed(seed: u64, q: usize) -> u64 {
    let mut z = seed ^ (q as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn evaluate_query(set: &TrainingSet<'_>, q: usize, options: &EvalOptions) -> Result<QueryRecord> {
    let shapes = set.shapes();
    let shape = &shapes[q];
    let category = shape.categories[0].as_str().to_string();
    let (mut kb, _) = set.train(&options.train, Some(q))?;
    if !options.joint_classifier {
        kb.classifier = None;
        kb.predicted_classifier = None;
    }
    let seed = query_seed(options.seed, q);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // The variants, from the annotated shape, before anything is stripped.
    let mut variants: Vec<(Broken, Shape)> = Vec::new();
    for kind in Broken::ALL {
        if let Some(v) = broken_variant(shapes, q, kind, &mut rng) {
            variants.push((kind, v));
        }
    }
    let real = arrive(shape, None);
    let variants: Vec<(Broken, Shape)> = variants
        .into_iter()
        .enumerate()
        .map(|(k, (kind, v))| (kind, arrive(&v, Some(seed.wrapping_add(k as u64)))))
        .collect();
    let record = |source: FieldSource| -> Result<SourceRecord> {
        let strip = |s: &Shape| {
            if source == FieldSource::Predicted {
                without_labels(s)
            } else {
                s.clone()
            }
        };
        let score = ScoreOptions {
            patches: match source {
                FieldSource::Predicted => Patches::Predicted,
                FieldSource::Labels => Patches::Labels,
            },
            categories: Categories::All,
            leave_out_ancestors: true,
        };
        let params = PartialParams {
            score: score.clone(),
            ..options.matching.clone()
        };
        let plausibility = |s: &Shape| -> Result<f64> {
            if options.partial {
                Ok(kb.partial_match(s, &params)?.plausibility)
            } else {
                let whole = kb.scores(s, &score)?;
                Ok(if params.classify_unknown {
                    whole
                        .iter()
                        .reduce(|a, b| if b.probability > a.probability { b } else { a })
                        .map_or(0.0, |c| c.normalised)
                } else {
                    whole.iter().map(|c| c.normalised).fold(0.0, f64::max)
                })
            }
        };
        let real_shape = strip(&real);
        let whole = kb.scores(&real_shape, &score)?;
        let by_normalisation = whole
            .iter()
            .map(|c| {
                let model = kb.model(c.category.as_str()).expect("a scored model");
                let scale = model.scale(c.source);
                let values = Normalisation::ALL
                    .iter()
                    .map(|&n| scale.normalise(c.raw, n))
                    .collect();
                (c.category.to_string(), c.raw, values)
            })
            .collect();
        let mut ranking: Vec<(String, f64)> = whole
            .into_iter()
            .map(|c| (c.category.to_string(), c.probability))
            .collect();
        ranking.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let broken = variants
            .iter()
            .map(|(kind, v)| plausibility(&strip(v)).map(|p| (*kind, p)))
            .collect::<Result<Vec<_>>>()?;
        Ok(SourceRecord {
            ranking,
            by_normalisation,
            real: plausibility(&real_shape)?,
            broken,
        })
    };
    let predicted = record(FieldSource::Predicted)?;
    let labels = record(FieldSource::Labels)?;
    let label_accuracy = match kb.model(&category) {
        Some(model) => {
            let bare = without_labels(&real);
            let fields = model.predict_weight_fields(&bare);
            let predicted = part_labels(&bare, &fields, &model.patch_labels, LabelRule::default());
            area_agreement(&real, &predicted)
        }
        None => 0.0,
    };
    Ok(QueryRecord {
        shape: shape.name.clone(),
        category,
        predicted,
        labels,
        label_accuracy,
    })
}

/// `shape` with its part labels and stored weight fields removed, as a user's unlabelled
/// shape arrives.
fn without_labels(shape: &Shape) -> Shape {
    let mut s = shape.clone();
    for p in &mut s.parts {
        p.label = None;
        p.sample_fields.clear();
    }
    s
}

/// The share of the shape's area whose part label is `labels`' (one per part).
fn area_agreement(shape: &Shape, labels: &[Option<Label>]) -> f64 {
    let (mut hit, mut all) = (0.0, 0.0);
    for (p, l) in shape.parts.iter().zip(labels) {
        let a = f64::from(p.mesh.area());
        all += a;
        if *l == p.label {
            hit += a;
        }
    }
    if all > 0.0 { hit / all } else { 0.0 }
}

/// The shape as a user's file would arrive: no categories, contacts detected afresh,
/// re-sampled when `resample` gives a seed (a variant whose parts were moved or scaled).
fn arrive(shape: &Shape, resample: Option<u64>) -> Shape {
    let mut s = shape.clone();
    s.categories.clear();
    s.contacts.clear();
    if let Some(seed) = resample {
        for p in &mut s.parts {
            p.samples.clear();
            p.sample_fields.clear();
        }
        fame_geom::sample_surface(&mut s, fame_geom::DEFAULT_SAMPLES_PER_SHAPE, seed);
    }
    // `prepare` detects the contacts (and samples only an unsampled shape); a variant that
    // prepare refuses is kept as it is, since scoring reports what it can.
    let _ = prepare(&mut s, 0);
    s
}

/// The broken variant `kind` of shape `q`, or `None` when the shape has nothing to break
/// that way.
pub(crate) fn broken_variant(
    shapes: &[Shape],
    q: usize,
    kind: Broken,
    rng: &mut ChaCha8Rng,
) -> Option<Shape> {
    let shape = &shapes[q];
    let largest = |filter: &dyn Fn(&fame_geom::Part) -> bool| {
        shape
            .parts
            .iter()
            .filter(|p| filter(p))
            .max_by(|a, b| a.mesh.area().total_cmp(&b.mesh.area()))
            .map(|p| p.id)
    };
    let mut s = shape.clone();
    match kind {
        Broken::SupportsRemoved => {
            let supports: Vec<PartId> = shape
                .parts
                .iter()
                .filter(|p| p.label.as_ref() == Some(&Label::SUPPORT))
                .map(|p| p.id)
                .collect();
            if supports.is_empty() || supports.len() == shape.parts.len() {
                return None;
            }
            s.remove_parts(&supports);
            s.drop_to_ground();
        }
        Broken::PartFloated => {
            if shape.parts.len() < 2 {
                return None;
            }
            let id = largest(&|_| true)?;
            let lift =
                PartTransform::from_translation(Vector::new(0.0, 0.0, 0.2 * shape.diagonal()));
            s.part_mut(id)?.transform(&lift);
        }
        Broken::SeatOrTopShrunk => {
            let id = largest(&|p| {
                p.label
                    .as_ref()
                    .is_some_and(|l| *l == Label::SITTING || *l == Label::PLACEMENT)
            })?;
            let p = s.part_mut(id)?;
            let c = p.aabb().center();
            p.transform(&PartTransform::from_scale_about(Vector::splat(0.1), c));
            s.drop_to_ground();
        }
        Broken::PartsShuffled => {
            let n = shape.parts.len();
            if n < 2 {
                return None;
            }
            // A random cyclic shift of a random order: every part moves.
            let mut order: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            let centres: Vec<Vector> = shape.parts.iter().map(|p| p.aabb().center()).collect();
            for k in 0..n {
                let (from, to) = (order[k], order[(k + 1) % n]);
                let t = PartTransform::from_translation(centres[to] - centres[from]);
                s.parts[from].transform(&t);
            }
            s.drop_to_ground();
        }
        Broken::UnrelatedMix => {
            let own = shape.categories.first()?;
            let others: Vec<usize> = (0..shapes.len())
                .filter(|&j| shapes[j].categories.first().is_some_and(|c| c != own))
                .collect();
            if others.is_empty() || shape.parts.len() < 2 {
                return None;
            }
            let other = &shapes[others[rng.random_range(0..others.len())]];
            let half = |s: &Shape, rng: &mut ChaCha8Rng| -> Vec<PartId> {
                let mut ids: Vec<PartId> = s.part_ids().collect();
                for i in (1..ids.len()).rev() {
                    let j = rng.random_range(0..=i);
                    ids.swap(i, j);
                }
                ids.truncate(s.parts.len().div_ceil(2));
                ids
            };
            let keep = half(shape, rng);
            let mut s2 = shape.subshape(&keep);
            let mut donor = other.subshape(&half(other, rng));
            let (a, b) = (s2.aabb(), donor.aabb());
            let scale = shape.diagonal() / b.diagonal().max(f32::MIN_POSITIVE);
            donor.transform(&PartTransform {
                scale: Vector::splat(scale),
                translation: a.center() - b.center() * scale,
            });
            let first = s2.next_part_id().0;
            for (id, mut p) in (first..).zip(donor.parts) {
                p.id = PartId(id);
                p.name = format!("mixed_in_{}", p.name);
                s2.parts.push(p);
            }
            s2.symmetry.clear();
            s2.drop_to_ground();
            s = s2;
        }
    }
    s.contacts.clear();
    Some(s)
}
