//! The partial matching as it was before the subset caches and the descriptor grids (commit
//! b0bdae8): kept callable so that the benches measure the speed-up against it in the same
//! run and the tests check that the fast path gives the same scores. Not for production use.

use std::collections::{BTreeMap, HashMap};

use fame_geom::math::Vector2;
use fame_geom::{PartId, PartSupportCache, Shape};
use fame_graph::{PartSet, RelationGraph};

use crate::descriptor::{ShapePoints, point_descriptors_all_pairs};
use crate::error::{FuncError, Result};
use crate::fields::{DescribedShape, FieldSource};
use crate::hist::{BINARY_LEN, PatchHistograms, UNARY_LEN, pair_count, proportions};
use crate::histogram::{PairFrame, accumulate_pairs, add_point_unary, subsample_support};
use crate::kb::KnowledgeBase;
use crate::partial::{CategoryMatch, PartialMatch, PartialParams, SubsetScore};
use crate::query::relevant_models;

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
pub struct BaselineScorer<'a> {
    kb: &'a KnowledgeBase,
    n_parts: usize,
    cats: Vec<CategoryParts>,
    /// Per part, its samples.
    part_points: Vec<Vec<fame_geom::math::Vector>>,
}

impl<'a> BaselineScorer<'a> {
    /// Describes `shape` and caches its per-part contributions for every model of `kb`.
    pub fn new(kb: &'a KnowledgeBase, shape: &Shape) -> Self {
        let n = shape.parts.len();
        let described = all_pairs_described(shape);
        let part_of = &described.points.part_of;
        let mut cats = Vec::with_capacity(kb.models.len());
        for m in &kb.models {
            let weights = described.weights(shape, m.category.as_str(), &m.patch_labels);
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
        let mut part_points = vec![Vec::new(); n];
        for (p, &a) in described.points.positions.iter().zip(part_of) {
            part_points[a].push(*p);
        }
        Self {
            kb,
            n_parts: n,
            cats,
            part_points,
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
        let points: Vec<fame_geom::math::Vector> = parts
            .iter()
            .flat_map(|&a| self.part_points[a].iter().copied())
            .collect();
        let (lo, hi) = crate::fields::bounds(&points);
        PatchHistograms {
            unary,
            binary,
            proportions: Some(proportions((hi - lo).to_array())),
        }
    }

    /// The raw score of subset `parts` under every model, in `kb.models` order (label
    /// fields, no training shape left out).
    pub fn raw_scores(&self, parts: &[usize]) -> Vec<f64> {
        (0..self.cats.len())
            .map(|m| {
                let h = self.histograms(m, parts);
                self.kb.models[m].score_histograms(&h, &[], FieldSource::Labels)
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
                |i, j, bins, m| bins.add(&mut out[part_of[i] * n + part_of[j]], m),
            );
            idx += 1;
        }
    }
}

/// The whole shape described with the quadratic all-pairs descriptor pass.
fn all_pairs_described(shape: &Shape) -> DescribedShape {
    let points = ShapePoints::from_shape(shape, None);
    let descriptors = point_descriptors_all_pairs(&points);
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
    DescribedShape {
        points,
        descriptors,
        labels,
    }
}

struct Search<'s, 'a> {
    scorer: &'s BaselineScorer<'a>,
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

/// The reverse beam search as it was before the subset caches: every subset visited is scored
/// under every category, descriptors by [`point_descriptors_all_pairs`], with label fields
/// and no training shape left out (what [`KnowledgeBase::partial_match`] does with
/// `Patches::Labels`, `Categories::All` and `leave_out_ancestors: false`).
pub fn partial_match(
    kb: &KnowledgeBase,
    shape: &Shape,
    params: &PartialParams,
) -> Result<PartialMatch> {
    let this = kb;
    if params.beam_width == 0 {
        return Err(FuncError::InvalidArgument(
            "beam_width must be at least 1".into(),
        ));
    }
    let graph = RelationGraph::from_shape(shape)?;
    let wholeness = crate::partial::wholeness(shape, &graph, params);
    let scorer = BaselineScorer::new(this, shape);
    let mut search = Search {
        scorer: &scorer,
        cache: HashMap::new(),
        support: PartSupportCache::new(shape, &params.stability),
        ids: shape.part_ids().collect(),
        scratch: Vec::new(),
    };
    let full = graph.parts();
    let set = crate::set::ModelSet::from(this);
    let relevant = relevant_models(&set, shape);
    let mut categories = Vec::with_capacity(this.models.len());
    let mut whole_raw = Vec::with_capacity(this.models.len());
    for (c, model) in this.models.iter().enumerate() {
        let mk = |set: PartSet, raw: f64, stable: bool| SubsetScore {
            parts: set.iter().collect(),
            raw,
            normalised: model.normalise_raw(raw, FieldSource::Labels),
            stable,
            obstructed: false,
        };
        let (raws, stable) = search.eval(full).clone();
        whole_raw.push((raws[c], FieldSource::Labels));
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
        categories.push(CategoryMatch::new(
            model.category.clone(),
            mk(best.0, best.1, best.2),
            best_stable.map(|(s, r)| mk(s, r, true)),
            FieldSource::Labels,
            relevant.contains(&c),
            scorer.cats[c]
                .mass
                .iter()
                .all(|m| m.iter().all(|&v| v == 0.0)),
            params,
            wholeness,
        ));
    }
    let models: Vec<usize> = (0..this.models.len()).collect();
    Ok(set.finish_match(
        &models,
        &whole_raw,
        categories,
        search.cache.len(),
        wholeness,
        params,
    ))
}
