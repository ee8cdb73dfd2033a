//! Functionality partial matching: scoring part subsets of a shape against every category.
//!
//! **Decomposed subset scoring.** A [`SubsetScorer`] describes the whole shape once (per-point
//! descriptors on all its samples) and, per category, caches each part's weighted unary
//! histogram contribution and patch mass and each part pair's binary contribution. The
//! histograms of a subset are then sums over its parts (pairs), divided by the subset's patch
//! masses, so a subset costs a few vector sums plus the kNN distances. The approximation: a
//! subset's points keep the descriptors they have in the whole shape, so the shape-wide terms
//! (height, distance to the reflection plane, to the centroid and the box centre, ray
//! distances, and the unit frame of the pair-distance bins) are those of the whole shape, not
//! recomputed on the subset. The whole set of parts scores as
//! [`KnowledgeBase::scores`] does (up to the summation order, about 1e-9).
//!
//! **Reverse beam search** ([`KnowledgeBase::partial_match`]): per category, start from all
//! parts; expand every subset in the beam by removing one part (the first level is the whole
//! set of single removals, since the beam starts with one subset); keep only connected subsets
//! (fame-graph) of at least [`PartialParams::min_parts`] parts; the next beam is the
//! `beam_width` best by raw score, stable or not, while the best *stable* subset (fame-geom's stability test) is kept beside the beam, as the paper
//! does. Subset scores are computed for all categories at once and cached across categories.
//! The functional-space (obstruction) check is **not** implemented yet.

use std::collections::{BTreeMap, HashMap};

use fame_geom::math::Vector2;
use fame_geom::{PartId, PartSupportCache, Shape, StabilityParams};
use fame_graph::{PartSet, RelationGraph};
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::hist::{
    BINARY_LEN, BINS, KNN_K, PatchHistograms, UNARY_LEN, block_distances, pair_count,
};
use crate::kb::KnowledgeBase;
use crate::model::{
    DescribedShape, PairFrame, accumulate_pairs, add_point_unary, subsample_support,
};

/// The cached per-part histogram contributions of one category.
#[derive(Clone, Debug)]
struct CategoryParts {
    /// `[patch][part]` unary sums (weights not normalised).
    unary: Vec<Vec<Vec<f64>>>,
    /// `[patch][part]` weight mass.
    mass: Vec<Vec<f64>>,
    /// `[pair][part a * n + part b]` binary sums.
    binary: Vec<Vec<Vec<f64>>>,
}

/// Scores part subsets of one shape under every model of a knowledge base (see the module
/// docs for what is cached and approximated).
#[derive(Clone, Debug)]
pub struct SubsetScorer<'a> {
    kb: &'a KnowledgeBase,
    n_parts: usize,
    cats: Vec<CategoryParts>,
}

impl<'a> SubsetScorer<'a> {
    /// Describes `shape` and caches its per-part contributions for every model of `kb`.
    pub fn new(kb: &'a KnowledgeBase, shape: &Shape) -> Self {
        let n = shape.parts.len();
        let described = DescribedShape::new(shape, None);
        let part_of = &described.points.part_of;
        let mut cats = Vec::with_capacity(kb.models.len());
        for m in &kb.models {
            let weights = described.weights(shape, &m.category, &m.patch_labels);
            let n_patch = weights.len();
            let mut unary = vec![vec![vec![0.0; UNARY_LEN]; n]; n_patch];
            let mut mass = vec![vec![0.0; n]; n_patch];
            let mut binary = vec![vec![vec![0.0; BINARY_LEN]; n * n]; pair_count(n_patch)];
            // Per part: unary sums and masses of the part's own weights, in one pass.
            for (p, w) in weights.iter().enumerate() {
                for (i, &v) in w.iter().enumerate() {
                    if v > 0.0 {
                        let a = part_of[i];
                        mass[p][a] += f64::from(v);
                        add_point_unary(&mut unary[p][a], &described.descriptors[i], f64::from(v));
                    }
                }
            }
            // Pairs: one pass over the whole shape's (subsampled) point pairs, split by parts.
            pair_contributions(&described, &weights, n, &mut binary);
            cats.push(CategoryParts {
                unary,
                mass,
                binary,
            });
        }
        Self {
            kb,
            n_parts: n,
            cats,
        }
    }

    /// Number of parts of the shape.
    pub fn part_count(&self) -> usize {
        self.n_parts
    }

    /// The histograms of subset `parts` under model `model` (index into `kb.models`).
    pub fn histograms(&self, model: usize, parts: &[usize]) -> PatchHistograms {
        let c = &self.cats[model];
        let n_patch = c.mass.len();
        let n = self.n_parts;
        let masses: Vec<f64> = (0..n_patch)
            .map(|p| parts.iter().map(|&a| c.mass[p][a]).sum())
            .collect();
        let mut unary = Vec::with_capacity(n_patch);
        for ((cu, cm), &mp) in c.unary.iter().zip(&c.mass).zip(&masses) {
            let mut h = vec![0.0; UNARY_LEN];
            if mp > 0.0 {
                for &a in parts.iter().filter(|&&a| cm[a] > 0.0) {
                    for (x, y) in h.iter_mut().zip(&cu[a]) {
                        *x += y;
                    }
                }
                h.iter_mut().for_each(|x| *x /= mp);
            }
            unary.push(Some(h));
        }
        let mut binary = Vec::with_capacity(pair_count(n_patch));
        let mut idx = 0;
        for p in 0..n_patch {
            for q in p..n_patch {
                let mut h = vec![0.0; BINARY_LEN];
                let m = masses[p] * masses[q];
                if m > 0.0 {
                    for &a in parts.iter().filter(|&&a| c.mass[p][a] > 0.0) {
                        for &b in parts.iter().filter(|&&b| c.mass[q][b] > 0.0) {
                            for (x, y) in h.iter_mut().zip(&c.binary[idx][a * n + b]) {
                                *x += y;
                            }
                        }
                    }
                    h.iter_mut().for_each(|x| *x /= m);
                }
                binary.push(Some(h));
                idx += 1;
            }
        }
        PatchHistograms { unary, binary }
    }

    /// The raw score of subset `parts` under every model, in `kb.models` order.
    pub fn raw_scores(&self, parts: &[usize]) -> Vec<f64> {
        (0..self.cats.len())
            .map(|m| {
                let h = self.histograms(m, parts);
                let model = &self.kb.models[m];
                crate::hist::raw_score(
                    &model.weights,
                    &block_distances(&h, &model.training, None, KNN_K),
                )
            })
            .collect()
    }
}

/// Fills `binary[pair][a * n + b]` with the pair-histogram mass of points of parts `a`, `b`,
/// with the same subsampling and binning as [`patch_histograms`] applied to the whole shape.
fn pair_contributions(
    described: &DescribedShape,
    weights: &[Vec<f32>],
    n: usize,
    binary: &mut [Vec<Vec<f64>>],
) {
    let frame = PairFrame::new(&described.points);
    let supports: Vec<Vec<(usize, f64)>> = weights.iter().map(|w| subsample_support(w)).collect();
    let n_patch = weights.len();
    let part_of = &described.points.part_of;
    let mut idx = 0;
    for p in 0..n_patch {
        for q in p..n_patch {
            let out = &mut binary[idx];
            accumulate_pairs(
                &described.points,
                &frame,
                &supports[p],
                &supports[q],
                |i, j, ba, bd, m| {
                    let h = &mut out[part_of[i] * n + part_of[j]];
                    h[ba] += m;
                    h[BINS + bd] += m;
                },
            );
            idx += 1;
        }
    }
}

/// Options of the partial matching.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartialParams {
    /// Beam width (paper: 2).
    pub beam_width: usize,
    /// Subsets with fewer parts are not considered (2: in the authors' code an isolated part
    /// fails the connectivity test).
    pub min_parts: usize,
    /// The stability test's parameters.
    pub stability: StabilityParams,
}

impl Default for PartialParams {
    fn default() -> Self {
        Self {
            beam_width: 2,
            min_parts: 2,
            stability: StabilityParams::default(),
        }
    }
}

/// A scored part subset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubsetScore {
    /// Part indices (positions in `Shape::parts`), ascending.
    pub parts: Vec<usize>,
    /// Raw score.
    pub raw: f64,
    /// Normalised score.
    pub normalised: f64,
    /// Whether the subset passes the stability test.
    pub stable: bool,
}

/// The partial-matching result of one category.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryMatch {
    /// The category.
    pub category: String,
    /// The best subset by raw score (the whole shape included), stable or not.
    pub best: SubsetScore,
    /// The best stable subset, if any subset evaluated is stable.
    pub best_stable: Option<SubsetScore>,
}

impl CategoryMatch {
    /// The subset the category is judged by: the best stable one, else the best one.
    pub fn judged(&self) -> &SubsetScore {
        self.best_stable.as_ref().unwrap_or(&self.best)
    }
}

/// The partial-matching result of a shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartialMatch {
    /// Per category, in `kb.models` order.
    pub categories: Vec<CategoryMatch>,
    /// Plausibility: the largest normalised score of the judged subsets.
    pub plausibility: f64,
    /// Multi-functionality: the number of categories whose judged subset's normalised score
    /// exceeds 0.9.
    pub multi_functionality: usize,
    /// Distinct subsets scored (the cache size).
    pub subsets_scored: usize,
}

impl PartialMatch {
    /// Aggregates per-category matches: plausibility is the largest judged normalised score,
    /// multi-functionality the number of categories above [`MULTI_FUNCTIONALITY_THRESHOLD`].
    fn from_categories(categories: Vec<CategoryMatch>, subsets_scored: usize) -> Self {
        let judged = || categories.iter().map(|c| c.judged().normalised);
        let plausibility = judged().fold(0.0, f64::max);
        let multi_functionality = judged()
            .filter(|&n| n > MULTI_FUNCTIONALITY_THRESHOLD)
            .count();
        PartialMatch {
            categories,
            plausibility,
            multi_functionality,
            subsets_scored,
        }
    }
}

/// Threshold of the multi-functionality count.
pub const MULTI_FUNCTIONALITY_THRESHOLD: f64 = 0.9;

struct Search<'s, 'a> {
    scorer: &'s SubsetScorer<'a>,
    cache: HashMap<PartSet, (Vec<f64>, bool)>,
    support: PartSupportCache,
    ids: Vec<PartId>,
    scratch: Vec<Vector2>,
}

impl Search<'_, '_> {
    fn eval(&mut self, set: PartSet) -> &(Vec<f64>, bool) {
        if !self.cache.contains_key(&set) {
            let parts: Vec<usize> = set.iter().collect();
            let raws = self.scorer.raw_scores(&parts);
            let ids: Vec<PartId> = parts.iter().map(|&i| self.ids[i]).collect();
            let stable = self.support.is_stable_with(&ids, &mut self.scratch);
            self.cache.insert(set, (raws, stable));
        }
        &self.cache[&set]
    }
}

impl KnowledgeBase {
    /// Reverse beam-search partial matching of `shape` against every category (see the module
    /// docs). Errors when the shape's relation graph cannot be built.
    pub fn partial_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        if params.beam_width == 0 {
            return Err(FuncError::InvalidArgument(
                "beam_width must be at least 1".into(),
            ));
        }
        let graph = RelationGraph::from_shape(shape)?;
        let scorer = SubsetScorer::new(self, shape);
        let mut search = Search {
            scorer: &scorer,
            cache: HashMap::new(),
            support: PartSupportCache::new(shape, &params.stability),
            ids: shape.part_ids().collect(),
            scratch: Vec::new(),
        };
        let full = graph.parts();
        let mut categories = Vec::with_capacity(self.models.len());
        for (c, model) in self.models.iter().enumerate() {
            let mk = |set: PartSet, raw: f64, stable: bool| SubsetScore {
                parts: set.iter().collect(),
                raw,
                normalised: model.normalise_raw(raw),
                stable,
            };
            let (raws, stable) = search.eval(full).clone();
            let mut best = (full, raws[c], stable);
            let mut best_stable = stable.then_some((full, raws[c]));
            let mut beam = vec![full];
            let mut seen: BTreeMap<PartSet, ()> = BTreeMap::new();
            while !beam.is_empty() {
                let mut next: Vec<(PartSet, f64)> = Vec::new();
                for set in &beam {
                    for part in set.iter() {
                        let mut sub = *set;
                        sub.remove(part);
                        if sub.len() < params.min_parts.max(1)
                            || seen.insert(sub, ()).is_some()
                            || !graph.is_connected(&sub)
                        {
                            continue;
                        }
                        let (raws, stable) = search.eval(sub);
                        let (raw, stable) = (raws[c], *stable);
                        if raw > best.1 {
                            best = (sub, raw, stable);
                        }
                        if stable && best_stable.is_none_or(|(_, r)| raw > r) {
                            best_stable = Some((sub, raw));
                        }
                        next.push((sub, raw));
                    }
                }
                next.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                next.truncate(params.beam_width);
                beam = next.into_iter().map(|(s, _)| s).collect();
            }
            categories.push(CategoryMatch {
                category: model.category.clone(),
                best: mk(best.0, best.1, best.2),
                best_stable: best_stable.map(|(s, r)| mk(s, r, true)),
            });
        }
        Ok(PartialMatch::from_categories(
            categories,
            search.cache.len(),
        ))
    }

    /// Simplified partial matching: scores the whole shape and, for each distinct
    /// `Part::origin`, the group of parts that came from it; per category, the best of these.
    pub fn simplified_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        let scorer = SubsetScorer::new(self, shape);
        let support = PartSupportCache::new(shape, &params.stability);
        let ids: Vec<PartId> = shape.part_ids().collect();
        let mut groups: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (i, p) in shape.parts.iter().enumerate() {
            if let Some(o) = &p.origin {
                groups.entry(o.as_str()).or_default().push(i);
            }
        }
        let mut subsets: Vec<Vec<usize>> = vec![(0..shape.parts.len()).collect()];
        subsets.extend(groups.into_values().filter(|g| g.len() < shape.parts.len()));
        let mut scratch = Vec::new();
        let scored: Vec<(Vec<usize>, Vec<f64>, bool)> = subsets
            .into_iter()
            .map(|s| {
                let raws = scorer.raw_scores(&s);
                let sid: Vec<PartId> = s.iter().map(|&i| ids[i]).collect();
                let stable = support.is_stable_with(&sid, &mut scratch);
                (s, raws, stable)
            })
            .collect();
        let mut categories = Vec::new();
        for (c, model) in self.models.iter().enumerate() {
            let mk = |(s, raws, stable): &(Vec<usize>, Vec<f64>, bool)| SubsetScore {
                parts: s.clone(),
                raw: raws[c],
                normalised: model.normalise_raw(raws[c]),
                stable: *stable,
            };
            let by_raw = |a: &&(Vec<usize>, Vec<f64>, bool), b: &&(Vec<usize>, Vec<f64>, bool)| {
                a.1[c].total_cmp(&b.1[c])
            };
            let Some(best) = scored.iter().max_by(by_raw) else {
                continue;
            };
            let best_stable = scored.iter().filter(|s| s.2).max_by(by_raw).map(mk);
            categories.push(CategoryMatch {
                category: model.category.clone(),
                best: mk(best),
                best_stable,
            });
        }
        Ok(PartialMatch::from_categories(categories, scored.len()))
    }
}
