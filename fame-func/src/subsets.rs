//! How a [`CategoryModel`] scores the part subsets of one shape in partial matching.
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

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use fame_geom::Shape;
use fame_geom::math::Vector;
use fame_graph::PartSet;

use crate::error::Result;
use crate::fields::{DescribedShape, FieldSource};
use crate::hist::{
    BINARY_BLOCKS, BINARY_LEN, BLOCKS, PatchHistograms, SHAPE_BLOCK, UNARY_BLOCKS, UNARY_LEN,
    binary_pair_knn, pair_count, proportions, proportions_knn, unary_patch_knn,
};
use crate::histogram::{
    PairFrame, accumulate_pairs, accumulate_pairs_within, add_point_unary, subsample_support,
};
use crate::kb::KnowledgeBase;
use crate::model::{CategoryModel, SubsetMode, SubsetScores};
use crate::predict::PREDICTOR_FEATURES;
use crate::query::{Categories, Query, ScoreOptions};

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
/// with the same subsampling and binning as [`crate::histogram::patch_histograms`] applied to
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
            patches: crate::fields::Patches::Labels,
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
