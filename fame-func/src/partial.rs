//! Functionality partial matching: scoring part subsets of a shape against every category.
//!
//! **Decomposed subset scoring.** A [`SubsetScorer`] describes the whole shape once (per-point
//! descriptors on all its samples) and splits every patch histogram by parts: per distinct
//! weight field (the categories that share a label share its field), each part's weighted
//! unary histogram and patch mass, and per pair of fields each part pair's binary histogram.
//! The histograms of a subset are then sums over its parts (pairs), divided by the subset's
//! patch masses. The approximation: a subset's points keep the descriptors they have in the
//! whole shape, so the shape-wide terms (height, distance to the reflection plane, to the
//! centroid and the box centre, ray distances, and the unit frame of the pair-distance bins)
//! are those of the whole shape, not recomputed on the subset. The whole set of parts scores
//! as [`KnowledgeBase::scores`] does (up to the summation order, about 1e-9).
//!
//! **Caches.** A patch's histogram depends only on the subset's parts that carry weight in
//! it (its *key*), and a pair's only on the parts of its two patches, so the kNN distances
//! of a patch (a pair) are computed once per category and key. With label-rule weight fields a
//! patch lives on a few parts, so most subsets of a search reuse every patch's distances, and
//! a subset's score costs a few table look-ups. The stability and functional-space verdicts
//! of a subset are computed once and shared by the categories.
//!
//! **Which models, which fields.** [`PartialParams::score`] says which category models score
//! the shape ([`Categories`]: by default its own, as the paper's relevant categories), where
//! the weight fields come from (labels or predicted by each model), and whether the shape's
//! ancestors are left out of every kNN (see [`crate::query`]). Plausibility is the best judged
//! score over the shape's own categories among those scored (over all scored when it has
//! none of them); multi-functionality counts every scored category above the threshold.
//!
//! **Reverse beam search** ([`KnowledgeBase::partial_match`]): per category, start from all
//! parts; expand every subset in the beam by removing one part (the first level is the whole
//! set of single removals, since the beam starts with one subset); keep only connected subsets
//! (fame-graph) of at least [`PartialParams::min_parts`] parts — the whole shape too: a shape
//! whose relation graph is split (a part floating free) is matched by its best connected
//! subset, and by the whole only when no connected subset can be reached; the next beam is the
//! `beam_width` best by raw score, stable or not, while the best *stable* subset (fame-geom's
//! stability test) is kept beside the beam, as the paper does. A subset whose functional space
//! is obstructed ([`crate::obstruction`]) stays in the beam (removing the obstacle may free
//! it) but cannot be a result.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use fame_geom::math::{Vector, Vector2};
use fame_geom::{Category, PartId, PartSupportCache, Shape, StabilityParams};
use fame_graph::{PartSet, RelationGraph};
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::hist::{
    BINARY_BLOCKS, BINARY_LEN, BLOCKS, PatchHistograms, SHAPE_BLOCK, UNARY_BLOCKS, UNARY_LEN,
    binary_pair_knn, pair_count, proportions, proportions_knn, unary_patch_knn,
};
use crate::histogram::{
    PairFrame, accumulate_pairs, accumulate_pairs_within, add_point_unary, subsample_support,
};
use crate::kb::KnowledgeBase;
use crate::model::{CategoryModel, DescribedShape, FieldSource, SubsetMode, SubsetScores};
use crate::obstruction::FunctionalSpaces;
use crate::predict::PREDICTOR_FEATURES;
use crate::query::{Categories, Query, ScoreOptions, relevant_models};
use crate::set::ModelSet;

/// One distinct weight field of the shape, split by parts.
#[derive(Debug)]
struct Field {
    /// The per-sample weights (the identity of the field).
    weights: Vec<f32>,
    /// The subsampled support of the pair histograms.
    support: Vec<(usize, f64)>,
    /// `[part]` unary sums (weights not normalised), [`UNARY_LEN`] each.
    unary: Vec<Vec<f64>>,
    /// `[part]` weight mass.
    mass: Vec<f64>,
    /// The parts with positive mass.
    parts: PartSet,
}

/// The binary histograms of two fields `a <= b`, split by part pairs.
#[derive(Debug)]
struct FieldPair {
    /// `[part of a's point * n + part of b's point]`, [`BINARY_LEN`] each, flattened.
    binary: Vec<f64>,
}

/// A part subset described as a shape of its own ([`SubsetMode::Redescribed`]).
#[derive(Debug)]
struct DescribedSubset {
    described: DescribedShape,
    features: OnceLock<Vec<[f32; PREDICTOR_FEATURES]>>,
}

/// At most this many described subsets are kept for the category models of one query (a
/// few hundred kilobytes each); later subsets are described per model.
const REDESCRIBED_CACHE: usize = 256;

/// What the [`CategoryModel`]s scoring one query share, kept in the [`Query`]: the distinct
/// weight fields split by parts (categories that share a label share its field), their pair
/// histograms, the parts' bounding boxes, and the subsets described afresh.
#[derive(Debug, Default)]
pub(crate) struct SplitStore {
    fields: Vec<Arc<Field>>,
    pairs: HashMap<(usize, usize), Arc<FieldPair>>,
    frame: Option<Arc<PairFrame>>,
    part_bounds: Option<Arc<Vec<(Vector, Vector)>>>,
    redescribed: HashMap<PartSet, Arc<DescribedSubset>>,
}

/// Locks a query's store (a poisoned lock only means another model panicked mid-way; the
/// store's entries are complete when inserted).
fn lock(store: &Mutex<SplitStore>) -> MutexGuard<'_, SplitStore> {
    store.lock().unwrap_or_else(|e| e.into_inner())
}

impl SplitStore {
    /// The index of the field with weights `w`, split by parts when it is new.
    fn field(&mut self, w: Vec<f32>, described: &DescribedShape, n: usize) -> usize {
        if let Some(id) = self.fields.iter().position(|f| f.weights == w) {
            return id;
        }
        let part_of = &described.points.part_of;
        let mut unary = vec![vec![0.0; UNARY_LEN]; n];
        let mut mass = vec![0.0; n];
        for (i, &v) in w.iter().enumerate() {
            if v > 0.0 {
                let a = part_of[i];
                mass[a] += f64::from(v);
                add_point_unary(&mut unary[a], &described.descriptors[i], f64::from(v));
            }
        }
        let parts = PartSet::from_indices((0..n).filter(|&a| mass[a] > 0.0));
        self.fields.push(Arc::new(Field {
            support: subsample_support(&w),
            weights: w,
            unary,
            mass,
            parts,
        }));
        self.fields.len() - 1
    }

    /// The part-split binary histograms of fields `a <= b`.
    fn pair(&mut self, a: usize, b: usize, described: &DescribedShape, n: usize) -> Arc<FieldPair> {
        if let Some(p) = self.pairs.get(&(a, b)) {
            return p.clone();
        }
        let frame = self
            .frame
            .get_or_insert_with(|| Arc::new(PairFrame::new(&described.points)))
            .clone();
        let other = (a != b).then(|| &self.fields[b].support[..]);
        let pair = Arc::new(field_pair_histograms(
            described,
            &frame,
            &self.fields[a].support,
            other,
            n,
        ));
        self.pairs.insert((a, b), pair.clone());
        pair
    }

    /// Per part, the bounding box of its samples.
    fn part_bounds(&mut self, described: &DescribedShape, n: usize) -> Arc<Vec<(Vector, Vector)>> {
        self.part_bounds
            .get_or_insert_with(|| {
                let mut b = vec![
                    (
                        Vector::splat(f32::INFINITY),
                        Vector::splat(f32::NEG_INFINITY)
                    );
                    n
                ];
                for (p, &a) in described
                    .points
                    .positions
                    .iter()
                    .zip(&described.points.part_of)
                {
                    b[a].0 = b[a].0.min(*p);
                    b[a].1 = b[a].1.max(*p);
                }
                Arc::new(b)
            })
            .clone()
    }
}

/// The part-split binary histograms of a field with itself (`b` = `None`) or with another,
/// with the same subsampling and binning as [`crate::model::patch_histograms`] applied to
/// the whole shape.
fn field_pair_histograms(
    described: &DescribedShape,
    frame: &PairFrame,
    a: &[(usize, f64)],
    b: Option<&[(usize, f64)]>,
    n: usize,
) -> FieldPair {
    let part_of = &described.points.part_of;
    let mut binary = vec![0.0; n * n * BINARY_LEN];
    let cell = |i: usize, j: usize| (part_of[i] * n + part_of[j]) * BINARY_LEN;
    match b {
        None => {
            // A field with itself: each unordered pair once, into the cell of its (i, j)
            // order; the (j, i) order has the same bins, so the two cells of a part pair
            // are summed afterwards (a part with itself counts twice).
            accumulate_pairs_within(&described.points, frame, a, |i, j, bins, m| {
                let c = cell(i, j);
                bins.add(&mut binary[c..c + BINARY_LEN], m);
            });
            for pa in 0..n {
                for pb in pa..n {
                    let (x, y) = ((pa * n + pb) * BINARY_LEN, (pb * n + pa) * BINARY_LEN);
                    for k in 0..BINARY_LEN {
                        let sum = binary[x + k] + binary[y + k];
                        binary[x + k] = sum;
                        binary[y + k] = sum;
                    }
                }
            }
        }
        Some(b) => accumulate_pairs(&described.points, frame, a, b, |i, j, bins, m| {
            let c = cell(i, j);
            bins.add(&mut binary[c..c + BINARY_LEN], m);
        }),
    }
    FieldPair { binary }
}

/// How one [`CategoryModel`] scores the part subsets of one shape: its patches' fields split
/// by parts (shared with the other category models of the query), and its kNN distances by
/// key (see the module docs). What [`FunctionalityModel::subsets`] returns for a
/// [`CategoryModel`].
#[derive(Clone, Debug)]
pub(crate) struct CategorySubsets<'m> {
    model: &'m CategoryModel,
    shape: &'m Shape,
    /// The query's store (for the subsets described afresh).
    store: Arc<Mutex<SplitStore>>,
    mode: SubsetMode,
    /// Where its fields came from.
    source: FieldSource,
    /// The training shapes it leaves out (the shape's ancestors).
    exclude: Vec<usize>,
    /// Whether every patch is missing on the whole shape.
    patches_missing: bool,
    n_parts: usize,
    /// Per patch, its field.
    fields: Vec<Arc<Field>>,
    /// Per pair `p <= q` (in [`crate::hist::pair_index`] order): the field pair and whether
    /// the category's `(p, q)` is the field pair's `(b, a)`.
    pairs: Vec<(Arc<FieldPair>, bool)>,
    /// Per part, the bounding box of its samples (for the subsets' proportions).
    part_bounds: Arc<Vec<(Vector, Vector)>>,
    unary: HashMap<(usize, PartSet), [Option<f64>; UNARY_BLOCKS]>,
    binary: HashMap<(usize, PartSet), [Option<f64>; BINARY_BLOCKS]>,
}

impl<'m> CategorySubsets<'m> {
    /// Splits `model`'s weight fields on `query` by parts (in the query's shared store).
    pub(crate) fn new(model: &'m CategoryModel, query: &Query<'m>, mode: SubsetMode) -> Self {
        let shape = query.shape();
        let described = query.described();
        let n = shape.parts.len();
        let (weights, source) = query.category_fields(model);
        let patches_missing = weights.iter().all(|w| w.iter().all(|&v| v == 0.0));
        let mut store = lock(&query.split);
        let (mut fields, mut pairs) = (Vec::new(), Vec::new());
        if mode == SubsetMode::Decomposed {
            let ids: Vec<usize> = weights
                .into_iter()
                .map(|w| store.field(w, described, n))
                .collect();
            pairs.reserve(pair_count(ids.len()));
            for p in 0..ids.len() {
                for q in p..ids.len() {
                    let (a, b) = (ids[p], ids[q]);
                    pairs.push((store.pair(a.min(b), a.max(b), described, n), a > b));
                }
            }
            fields = ids.iter().map(|&i| store.fields[i].clone()).collect();
        }
        let part_bounds = store.part_bounds(described, n);
        drop(store);
        CategorySubsets {
            model,
            shape,
            store: query.split.clone(),
            mode,
            source,
            exclude: model.training_indices(query.ancestors()),
            patches_missing,
            n_parts: n,
            fields,
            pairs,
            part_bounds,
            unary: HashMap::new(),
            binary: HashMap::new(),
        }
    }

    /// The [`proportions`] of the samples of the parts in `set`.
    fn proportions(&self, set: PartSet) -> [f64; 2] {
        let (mut lo, mut hi) = (
            Vector::splat(f32::INFINITY),
            Vector::splat(f32::NEG_INFINITY),
        );
        for a in set.iter() {
            lo = lo.min(self.part_bounds[a].0);
            hi = hi.max(self.part_bounds[a].1);
        }
        proportions((hi - lo).to_array())
    }

    /// The parts of `set` that carry weight in patch `patch`.
    fn unary_key(&self, patch: usize, set: PartSet) -> PartSet {
        set & self.fields[patch].parts
    }

    /// The parts of `set` that carry weight in either patch of pair `(p, q)`.
    fn pair_key(&self, p: usize, q: usize, set: PartSet) -> PartSet {
        set & (self.fields[p].parts | self.fields[q].parts)
    }

    /// The unary vector of patch `patch` on the parts of `key`.
    fn unary_vector(&self, patch: usize, key: PartSet) -> Vec<f64> {
        let f = &self.fields[patch];
        let mut h = vec![0.0; UNARY_LEN];
        let mp: f64 = key.iter().map(|a| f.mass[a]).sum();
        if mp > 0.0 {
            for a in key.iter() {
                for (x, y) in h.iter_mut().zip(&f.unary[a]) {
                    *x += y;
                }
            }
            h.iter_mut().for_each(|x| *x /= mp);
        }
        h
    }

    /// The binary vector of pair `pair` = `(p, q)` on the parts of `key`.
    fn binary_vector(&self, pair: usize, p: usize, q: usize, key: PartSet) -> Vec<f64> {
        let (fp, fq) = (&self.fields[p], &self.fields[q]);
        let (fpair, swapped) = &self.pairs[pair];
        let n = self.n_parts;
        let mut h = vec![0.0; BINARY_LEN];
        let mass = |f: &Field| key.iter().map(|a| f.mass[a]).sum::<f64>();
        let m = mass(fp) * mass(fq);
        if m > 0.0 {
            let (pp, pq) = (fp.parts & key, fq.parts & key);
            for a in pp.iter() {
                for b in pq.iter() {
                    let cell = if *swapped { b * n + a } else { a * n + b };
                    let src = &fpair.binary[cell * BINARY_LEN..(cell + 1) * BINARY_LEN];
                    for (x, y) in h.iter_mut().zip(src) {
                        *x += y;
                    }
                }
            }
            h.iter_mut().for_each(|x| *x /= m);
        }
        h
    }

    /// The histograms of subset `set`, computed afresh.
    fn histograms(&self, set: PartSet) -> PatchHistograms {
        let n_patch = self.fields.len();
        let unary = (0..n_patch)
            .map(|p| Some(self.unary_vector(p, self.unary_key(p, set))))
            .collect();
        let mut binary = Vec::with_capacity(pair_count(n_patch));
        let mut idx = 0;
        for p in 0..n_patch {
            for q in p..n_patch {
                binary.push(Some(self.binary_vector(
                    idx,
                    p,
                    q,
                    self.pair_key(p, q, set),
                )));
                idx += 1;
            }
        }
        PatchHistograms {
            unary,
            binary,
            proportions: Some(self.proportions(set)),
        }
    }

    /// The raw score of `set` with every patch's and pair's kNN distances looked up by key.
    fn decomposed_raw(&mut self, set: PartSet) -> f64 {
        let m = self.model;
        let scale = m.scale(self.source);
        let n_patch = self.fields.len();
        let mut res = [0.0; BLOCKS];
        if n_patch == 0 {
            return scale.raw(&res);
        }
        for p in 0..n_patch {
            let key = self.unary_key(p, set);
            let d = match self.unary.get(&(p, key)) {
                Some(d) => *d,
                None => {
                    let q = self.unary_vector(p, key);
                    let d = unary_patch_knn(&q, &m.training, p, &self.exclude, m.k);
                    self.unary.insert((p, key), d);
                    d
                }
            };
            for (r, v) in res.iter_mut().zip(d) {
                if let Some(v) = v {
                    *r += v / n_patch as f64;
                }
            }
        }
        let norm = (n_patch * n_patch) as f64;
        let mut idx = 0;
        for p in 0..n_patch {
            for q in p..n_patch {
                let key = self.pair_key(p, q, set);
                let d = match self.binary.get(&(idx, key)) {
                    Some(d) => *d,
                    None => {
                        let h = self.binary_vector(idx, p, q, key);
                        let d = binary_pair_knn(&h, &m.training, idx, &self.exclude, m.k);
                        self.binary.insert((idx, key), d);
                        d
                    }
                };
                let mult = if p == q { 1.0 } else { 2.0 };
                for (b, v) in d.into_iter().enumerate() {
                    if let Some(v) = v {
                        res[UNARY_BLOCKS + b] += mult * v / norm;
                    }
                }
                idx += 1;
            }
        }
        if let Some(d) = proportions_knn(self.proportions(set), &m.training, &self.exclude, m.k) {
            res[SHAPE_BLOCK] = d;
        }
        scale.raw(&res)
    }

    /// The raw score of `set` described as a shape of its own
    /// ([`PartialParams::redescribe`]); the description is shared with the other category
    /// models of the query.
    fn redescribed_raw(&self, set: PartSet) -> f64 {
        let cached = lock(&self.store).redescribed.get(&set).cloned();
        let subset = cached.unwrap_or_else(|| {
            let parts: Vec<usize> = set.iter().collect();
            let subset = Arc::new(DescribedSubset {
                described: DescribedShape::new(self.shape, Some(&parts)),
                features: OnceLock::new(),
            });
            let mut store = lock(&self.store);
            if store.redescribed.len() < REDESCRIBED_CACHE {
                store.redescribed.insert(set, subset.clone());
            }
            subset
        });
        let described = &subset.described;
        let features = (self.source == FieldSource::Predicted).then(|| {
            subset
                .features
                .get_or_init(|| described.predictor_features())
                .as_slice()
        });
        let fields = self
            .model
            .fields(self.shape, described, features, self.source);
        self.model
            .score_histograms(&described.histograms(&fields), &self.exclude, self.source)
    }
}

impl SubsetScores for CategorySubsets<'_> {
    fn source(&self) -> FieldSource {
        self.source
    }

    fn patches_missing(&self) -> bool {
        self.patches_missing
    }

    fn raw(&mut self, parts: PartSet) -> Result<f64> {
        Ok(match self.mode {
            SubsetMode::Redescribed => self.redescribed_raw(parts),
            _ => self.decomposed_raw(parts),
        })
    }
}

/// Scores part subsets of one shape under some [`CategoryModel`]s of a knowledge base, as
/// partial matching does (see the module docs for what is shared and approximated), but
/// every score computed afresh: the tests' and benches' view of the decomposition. Models
/// are addressed by their position in the list the scorer was made for.
#[derive(Clone, Debug)]
pub struct SubsetScorer<'a> {
    models: Vec<usize>,
    cats: Vec<CategorySubsets<'a>>,
    n_parts: usize,
    field_count: usize,
}

impl<'a> SubsetScorer<'a> {
    /// Describes `shape` and splits its patch histograms by parts for every model of `kb`,
    /// with label fields and no training shape left out.
    pub fn new(kb: &'a KnowledgeBase, shape: &'a Shape) -> Result<Self> {
        let options = ScoreOptions {
            patches: crate::model::Patches::Labels,
            categories: Categories::All,
            leave_out_ancestors: false,
        };
        let query = Query::new(shape, &options)?;
        let models: Vec<usize> = (0..kb.models.len()).collect();
        Ok(Self::for_query(kb, &query, &models))
    }

    /// Splits the patch histograms of a prepared query by parts for the models `models`
    /// (indices into `kb.models`).
    pub fn for_query(kb: &'a KnowledgeBase, query: &Query<'a>, models: &[usize]) -> Self {
        let cats: Vec<CategorySubsets<'a>> = models
            .iter()
            .map(|&m| CategorySubsets::new(&kb.models[m], query, SubsetMode::Decomposed))
            .collect();
        SubsetScorer {
            models: models.to_vec(),
            cats,
            n_parts: query.shape().parts.len(),
            field_count: lock(&query.split).fields.len(),
        }
    }

    /// The models scored, as indices into `kb.models`, in scorer order.
    pub fn models(&self) -> Vec<usize> {
        self.models.clone()
    }

    /// Number of parts of the shape.
    pub fn part_count(&self) -> usize {
        self.n_parts
    }

    /// Number of distinct weight fields over all categories (categories that share a label
    /// share its field).
    pub fn field_count(&self) -> usize {
        self.field_count
    }

    /// The histograms of subset `parts` under scored model `model` (a position in
    /// [`Self::models`]).
    pub fn histograms(&self, model: usize, parts: &[usize]) -> PatchHistograms {
        self.cats[model].histograms(PartSet::from_indices(parts.iter().copied()))
    }

    /// The raw score of subset `parts` under scored model `model`, computed afresh.
    pub fn raw_score(&self, model: usize, parts: &[usize]) -> f64 {
        let c = &self.cats[model];
        c.model
            .score_histograms(&self.histograms(model, parts), &c.exclude, c.source)
    }

    /// The raw score of subset `parts` under every scored model, in scorer order.
    pub fn raw_scores(&self, parts: &[usize]) -> Vec<f64> {
        (0..self.cats.len())
            .map(|m| self.raw_score(m, parts))
            .collect()
    }
}

/// Options of the partial matching.
#[derive(Clone, Debug, PartialEq)]
pub struct PartialParams {
    /// Which models score the shape, where its fields come from, and whether its ancestors
    /// are left out (see [`ScoreOptions`]).
    pub score: ScoreOptions,
    /// Beam width (paper: 2).
    pub beam_width: usize,
    /// Subsets with fewer parts are not considered (2: in the authors' code an isolated part
    /// fails the connectivity test).
    pub min_parts: usize,
    /// The stability test's parameters.
    pub stability: StabilityParams,
    /// Whether a subset whose functional space is obstructed ([`crate::obstruction`]) is
    /// refused as a result (it stays in the beam). Only the spaces of labels that are
    /// patches of the category count.
    pub functional_space: bool,
    /// Judge every subset as a shape of its own: describe its samples afresh (height,
    /// centroid, symmetry plane, ray distances and the pair frame of the subset itself) and
    /// obtain its fields on it, instead of summing the whole shape's per-part histograms.
    /// The paper's reading; off by default, because it costs a description per subset (see
    /// `docs/algorithms.md` for what it changes).
    pub redescribe: bool,
    /// The paper's constraint (ii): a category is judged by its best *stable* subset, and
    /// scores 0 when no subset evaluated is stable (else its best unstable subset counts).
    pub require_stable: bool,
    /// A shape is one object: every category's score is multiplied by the share of the
    /// shape's surface area in its largest connected piece (1 for a connected shape), so
    /// parts floating in the air cost what they cover (see [`PartialMatch::wholeness`]).
    pub whole_object: bool,
    /// A shape none of whose categories is scored (a user's new shape, categories unknown)
    /// is judged by its most probable category, the one whose model gives the whole shape
    /// the highest [`crate::CategoryScore::probability`], instead of by the best score of
    /// every model. Choosing the category by one figure and judging it by another keeps the
    /// best of many models from lifting junk: some model always fits some junk well.
    pub classify_unknown: bool,
}

impl PartialParams {
    /// The default parameters with every model scoring the shape ([`Categories::All`]): a
    /// shape of no known category is judged by its most probable one. What
    /// [`KnowledgeBase::score`] uses.
    pub fn for_any_category() -> Self {
        PartialParams {
            score: ScoreOptions {
                categories: Categories::All,
                ..ScoreOptions::default()
            },
            ..PartialParams::default()
        }
    }
}

impl Default for PartialParams {
    fn default() -> Self {
        Self {
            score: ScoreOptions::default(),
            beam_width: 2,
            min_parts: 2,
            stability: StabilityParams::default(),
            functional_space: true,
            redescribe: false,
            require_stable: true,
            whole_object: true,
            classify_unknown: true,
        }
    }
}

/// A scored part subset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SubsetScore {
    /// Part indices (positions in `Shape::parts`), ascending.
    pub parts: Vec<usize>,
    /// Raw score.
    pub raw: f64,
    /// Normalised score.
    pub normalised: f64,
    /// Whether the subset passes the stability test.
    pub stable: bool,
    /// Whether a functional space of the subset is obstructed. Only a category whose every
    /// evaluated subset is obstructed reports one: the whole shape, with normalised score 0.
    #[serde(default)]
    pub obstructed: bool,
}

/// The partial-matching result of one category.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CategoryMatch {
    /// The category.
    pub category: Category,
    /// The best subset by raw score (the whole shape included), stable or not, among those
    /// whose functional space is free.
    pub best: SubsetScore,
    /// The best stable subset with a free functional space, if any subset evaluated is one.
    pub best_stable: Option<SubsetScore>,
    /// Where the weight fields came from.
    pub source: FieldSource,
    /// Whether the shape declares (or inherited) the category.
    pub relevant: bool,
    /// Whether every patch of the category is missing on the whole shape.
    pub patches_missing: bool,
    /// The category's score: the judged subset's normalised score times the shape's
    /// wholeness, 0 when stability is required and no subset is stable.
    pub score: f64,
    /// The probability that the whole shape is of the category
    /// ([`crate::CategoryScore::probability`]): a shape of no known category is judged by
    /// its most probable one ([`PartialParams::classify_unknown`]).
    #[serde(default)]
    pub probability: f64,
}

impl CategoryMatch {
    /// A category's match with its [`Self::score`] by the rules of `params`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        category: Category,
        best: SubsetScore,
        best_stable: Option<SubsetScore>,
        source: FieldSource,
        relevant: bool,
        patches_missing: bool,
        params: &PartialParams,
        wholeness: f64,
    ) -> Self {
        let judged = match (&best_stable, params.require_stable) {
            (Some(s), _) => s.normalised,
            (None, false) => best.normalised,
            (None, true) => 0.0,
        };
        CategoryMatch {
            category,
            best,
            best_stable,
            source,
            relevant,
            patches_missing,
            score: judged * wholeness,
            probability: 0.0,
        }
    }

    /// The subset the category is judged by: the best stable one, else the best one.
    pub fn judged(&self) -> &SubsetScore {
        self.best_stable.as_ref().unwrap_or(&self.best)
    }
}

/// The partial-matching result of a shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PartialMatch {
    /// Per scored category, in `kb.models` order.
    pub categories: Vec<CategoryMatch>,
    /// Plausibility: the largest score ([`CategoryMatch::score`]) of the shape's own
    /// categories; for a shape none of whose categories is scored, the score of its most
    /// probable category ([`PartialParams::classify_unknown`], else the largest of all).
    pub plausibility: f64,
    /// The index into [`Self::categories`] of the category plausibility is taken from (its
    /// best own category, or its most probable one), `None` when no category was scored.
    #[serde(default)]
    pub judged: Option<usize>,
    /// Multi-functionality: the number of scored categories whose score exceeds 0.9.
    pub multi_functionality: usize,
    /// The share of the shape's surface area in its largest connected piece (1 when
    /// [`PartialParams::whole_object`] is off).
    pub wholeness: f64,
    /// Distinct subsets evaluated (over all categories).
    pub subsets_scored: usize,
}

impl PartialMatch {
    /// The category plausibility is taken from ([`Self::judged`]), if any.
    pub fn judged_category(&self) -> Option<&CategoryMatch> {
        self.judged.and_then(|i| self.categories.get(i))
    }

    /// Aggregates per-category matches: plausibility is the largest score of the shape's own
    /// categories (see [`Self::plausibility`] for a shape of no known category),
    /// multi-functionality the number of categories above [`MULTI_FUNCTIONALITY_THRESHOLD`].
    pub(crate) fn from_categories(
        categories: Vec<CategoryMatch>,
        subsets_scored: usize,
        wholeness: f64,
        params: &PartialParams,
    ) -> Self {
        let any_relevant = categories.iter().any(|c| c.relevant);
        // The first of equals (model order), so ties do not depend on floats' order of arrival.
        let first_max = |key: &dyn Fn(&CategoryMatch) -> f64,
                         candidates: &dyn Fn(&CategoryMatch) -> bool| {
            categories
                .iter()
                .enumerate()
                .filter(|(_, c)| candidates(c))
                .reduce(|a, b| if key(b.1) > key(a.1) { b } else { a })
                .map(|(i, _)| i)
        };
        let judged = if !any_relevant && params.classify_unknown {
            first_max(&|c| c.probability, &|_| true)
        } else {
            first_max(&|c| c.score, &|c| c.relevant || !any_relevant)
        };
        let plausibility = judged.map_or(0.0, |i| categories[i].score.max(0.0));
        let multi_functionality = categories
            .iter()
            .filter(|c| c.score > MULTI_FUNCTIONALITY_THRESHOLD)
            .count();
        PartialMatch {
            categories,
            plausibility,
            judged,
            multi_functionality,
            subsets_scored,
            wholeness,
        }
    }
}

/// The share of `shape`'s surface area in the largest connected piece of its relation
/// graph, or 1 when [`PartialParams::whole_object`] is off (or the shape has no area).
pub(crate) fn wholeness(shape: &Shape, graph: &RelationGraph, params: &PartialParams) -> f64 {
    if !params.whole_object {
        return 1.0;
    }
    let area: Vec<f64> = shape
        .parts
        .iter()
        .map(|p| f64::from(p.mesh.area()))
        .collect();
    let total: f64 = area.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return 1.0;
    }
    let largest = graph
        .components(&graph.parts())
        .map(|c| c.iter().map(|i| area[i]).sum::<f64>())
        .fold(0.0, f64::max);
    (largest / total).clamp(0.0, 1.0)
}

/// Threshold of the multi-functionality count.
pub const MULTI_FUNCTIONALITY_THRESHOLD: f64 = 0.9;

/// The search state shared by the categories of one shape.
struct Search {
    /// Per subset: stable, and the obstructed labels' bits.
    verdicts: HashMap<PartSet, (bool, u64)>,
    support: PartSupportCache,
    spaces: Option<FunctionalSpaces>,
    ids: Vec<PartId>,
    scratch: Vec<Vector2>,
}

impl Search {
    fn verdict(&mut self, set: PartSet) -> (bool, u64) {
        if let Some(v) = self.verdicts.get(&set) {
            return *v;
        }
        let ids: Vec<PartId> = set.iter().map(|i| self.ids[i]).collect();
        let stable = self.support.is_stable_with(&ids, &mut self.scratch);
        let obstructed = self
            .spaces
            .as_ref()
            .map_or(0, |s| s.obstructed_label_bits(set));
        self.verdicts.insert(set, (stable, obstructed));
        (stable, obstructed)
    }

    /// `set`'s raw score under `scorer`, and its verdicts (obstructed only by the labels of
    /// `label_mask`).
    fn score(
        &mut self,
        scorer: &mut dyn SubsetScores,
        set: PartSet,
        label_mask: u64,
    ) -> Result<Scored> {
        let raw = scorer.raw(set)?;
        let (stable, obstructed) = self.verdict(set);
        Ok(Scored {
            set,
            raw,
            stable,
            obstructed: obstructed & label_mask != 0,
        })
    }
}

/// A subset's raw score and verdicts under one category.
#[derive(Clone, Copy)]
struct Scored {
    set: PartSet,
    raw: f64,
    stable: bool,
    obstructed: bool,
}

impl ModelSet<'_> {
    /// The shape's match from the per-category matches of `models` (positions in the set):
    /// each gets its category probability from the whole-shape raw scores `whole_raw`
    /// ([`ModelSet::category_probabilities`]), then plausibility and multi-functionality are
    /// aggregated ([`PartialMatch::from_categories`]).
    pub(crate) fn finish_match(
        &self,
        models: &[usize],
        whole_raw: &[(f64, FieldSource)],
        mut categories: Vec<CategoryMatch>,
        subsets_scored: usize,
        wholeness: f64,
        params: &PartialParams,
    ) -> PartialMatch {
        let mut raw = vec![None; self.len()];
        for (&m, &r) in models.iter().zip(whole_raw) {
            raw[m] = Some(r);
        }
        let p = self.category_probabilities(&raw);
        for (&m, c) in models.iter().zip(categories.iter_mut()) {
            c.probability = p[m].unwrap_or(0.0);
        }
        PartialMatch::from_categories(categories, subsets_scored, wholeness, params)
    }

    /// Reverse beam-search partial matching of `shape` against the models `params.score`
    /// selects (see the module docs). Errors when the shape has no samples, its relation
    /// graph cannot be built, or a model fails.
    pub fn partial_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        if params.beam_width == 0 {
            return Err(FuncError::InvalidArgument(
                "beam_width must be at least 1".into(),
            ));
        }
        let graph = RelationGraph::from_shape(shape)?;
        let wholeness = wholeness(shape, &graph, params);
        let query = Query::new(shape, &params.score)?;
        let models = params.score.categories.models(self, shape);
        let relevant = relevant_models(self, shape);
        let mode = if params.redescribe {
            SubsetMode::Redescribed
        } else {
            SubsetMode::Decomposed
        };
        let mut scorers = models
            .iter()
            .map(|&m| self.model(m).subsets(&query, mode))
            .collect::<Result<Vec<_>>>()?;
        let spaces = params
            .functional_space
            .then(|| FunctionalSpaces::new(shape));
        let mut search = Search {
            verdicts: HashMap::new(),
            support: PartSupportCache::new(shape, &params.stability),
            spaces,
            ids: shape.part_ids().collect(),
            scratch: Vec::new(),
        };
        let full = graph.parts();
        let mut categories = Vec::with_capacity(models.len());
        let mut whole_raw = Vec::with_capacity(models.len());
        for (&m, scorer) in models.iter().zip(&mut scorers) {
            let model = self.model(m);
            let scorer = scorer.as_mut();
            let label_mask = search
                .spaces
                .as_ref()
                .map_or(0, |s| s.label_bits(model.patch_labels()));
            let whole = search.score(scorer, full, label_mask)?;
            let whole_connected = graph.is_connected(&full);
            let mut best: Option<Scored> = None;
            let mut best_stable: Option<Scored> = None;
            let mut consider = |s: Scored| {
                if s.obstructed {
                    return;
                }
                if best.is_none_or(|b| s.raw > b.raw) {
                    best = Some(s);
                }
                if s.stable && best_stable.is_none_or(|b| s.raw > b.raw) {
                    best_stable = Some(s);
                }
            };
            if whole_connected {
                consider(whole);
            }
            let mut beam = vec![full];
            let mut seen: HashSet<PartSet> = HashSet::new();
            while !beam.is_empty() {
                let mut next: Vec<(PartSet, f64)> = Vec::new();
                for set in &beam {
                    for part in set.iter() {
                        let mut sub = *set;
                        sub.remove(part);
                        if sub.len() < params.min_parts.max(1)
                            || !seen.insert(sub)
                            || !graph.is_connected(&sub)
                        {
                            continue;
                        }
                        let s = search.score(scorer, sub, label_mask)?;
                        consider(s);
                        next.push((sub, s.raw));
                    }
                }
                next.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                next.truncate(params.beam_width);
                beam = next.into_iter().map(|(s, _)| s).collect();
            }
            let source = scorer.source();
            let mk = |s: Scored| SubsetScore {
                parts: s.set.iter().collect(),
                raw: s.raw,
                normalised: if s.obstructed {
                    0.0
                } else {
                    model.normalise(s.raw, source)
                },
                stable: s.stable,
                obstructed: s.obstructed,
            };
            whole_raw.push((whole.raw, source));
            categories.push(CategoryMatch::new(
                model.category().clone(),
                mk(best.unwrap_or(whole)),
                best_stable.map(mk),
                source,
                relevant.contains(&m),
                scorer.patches_missing(),
                params,
                wholeness,
            ));
        }
        Ok(self.finish_match(
            &models,
            &whole_raw,
            categories,
            search.verdicts.len(),
            wholeness,
            params,
        ))
    }

    /// Simplified partial matching: scores the whole shape and, for each distinct
    /// `Part::origin`, the group of parts that came from it; per category, the best of these
    /// whose functional space is free (the same rule as [`Self::partial_match`]).
    pub fn simplified_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        let graph = RelationGraph::from_shape(shape)?;
        let wholeness = wholeness(shape, &graph, params);
        let query = Query::new(shape, &params.score)?;
        let models = params.score.categories.models(self, shape);
        let relevant = relevant_models(self, shape);
        let mut scorers = models
            .iter()
            .map(|&m| self.model(m).subsets(&query, SubsetMode::Decomposed))
            .collect::<Result<Vec<_>>>()?;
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
        let spaces = params
            .functional_space
            .then(|| FunctionalSpaces::new(shape));
        // (parts, raw per model, stable, obstructed label bits)
        type Candidate = (Vec<usize>, Vec<f64>, bool, u64);
        let mut scored: Vec<Candidate> = Vec::with_capacity(subsets.len());
        for s in subsets {
            let set = PartSet::from_indices(s.iter().copied());
            let raws = scorers
                .iter_mut()
                .map(|scorer| scorer.raw(set))
                .collect::<Result<Vec<f64>>>()?;
            let sid: Vec<PartId> = s.iter().map(|&i| ids[i]).collect();
            let stable = support.is_stable_with(&sid, &mut scratch);
            let obstructed = spaces
                .as_ref()
                .map_or(0, |sp| sp.obstructed_label_bits(set));
            scored.push((s, raws, stable, obstructed));
        }
        let mut categories = Vec::new();
        let mut whole_raw = Vec::with_capacity(models.len());
        for (c, &m) in models.iter().enumerate() {
            let model = self.model(m);
            let source = scorers[c].source();
            let mask = spaces
                .as_ref()
                .map_or(0, |sp| sp.label_bits(model.patch_labels()));
            let blocked = |s: &Candidate| s.3 & mask != 0;
            let mk = |s: &Candidate| SubsetScore {
                parts: s.0.clone(),
                raw: s.1[c],
                normalised: if blocked(s) {
                    0.0
                } else {
                    model.normalise(s.1[c], source)
                },
                stable: s.2,
                obstructed: blocked(s),
            };
            let by_raw = |a: &&Candidate, b: &&Candidate| a.1[c].total_cmp(&b.1[c]);
            let free = || scored.iter().filter(|s| !blocked(s));
            let Some(best) = free().max_by(by_raw).or(scored.first()) else {
                continue;
            };
            let best_stable = free().filter(|s| s.2).max_by(by_raw).map(mk);
            let whole = scored.first().map_or(f64::NAN, |whole| whole.1[c]);
            whole_raw.push((whole, source));
            categories.push(CategoryMatch::new(
                model.category().clone(),
                mk(best),
                best_stable,
                source,
                relevant.contains(&m),
                scorers[c].patches_missing(),
                params,
                wholeness,
            ));
        }
        Ok(self.finish_match(
            &models,
            &whole_raw,
            categories,
            scored.len(),
            wholeness,
            params,
        ))
    }

    /// Judges a prepared shape ([`crate::prepare`], [`crate::load`]) the one obvious way:
    /// [`Self::partial_match`] against every model of the set with the default parameters
    /// (see [`KnowledgeBase::score`]).
    pub fn score(&self, shape: &Shape) -> Result<PartialMatch> {
        self.partial_match(shape, &PartialParams::for_any_category())
    }
}

impl KnowledgeBase {
    /// Reverse beam-search partial matching of `shape` against every category model
    /// `params.score` selects ([`ModelSet::partial_match`] on the set of this knowledge
    /// base's models; see the module docs). Errors when the shape has no samples or its
    /// relation graph cannot be built.
    pub fn partial_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        ModelSet::from(self).partial_match(shape, params)
    }

    /// Simplified partial matching ([`ModelSet::simplified_match`] on this knowledge base's
    /// models).
    pub fn simplified_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        ModelSet::from(self).simplified_match(shape, params)
    }
}
