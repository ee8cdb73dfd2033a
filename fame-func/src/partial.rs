//! Functionality partial matching: scoring part subsets of a shape against every category.
//!
//! **Subset scores.** Every model scores the subsets through [`crate::FunctionalityModel::subsets`];
//! how a [`crate::CategoryModel`] does it quickly, summing per-part histograms with its kNN
//! distances cached by key, is in [`crate::subsets`].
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

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};

use fame_geom::math::Vector2;
use fame_geom::{Category, PartId, PartSupportCache, Shape, StabilityParams};
use fame_graph::{PartSet, RelationGraph};
use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};
use crate::fields::FieldSource;
use crate::kb::KnowledgeBase;
use crate::model::{SubsetMode, SubsetScores};
use crate::obstruction::{FunctionalSpaces, SpaceCheck};
use crate::query::{Categories, Query, ScoreOptions, relevant_models};
use crate::set::ModelSet;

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
/// graph, or 1 when [`PartialParams::whole_object`] is off (or the shape has no area). A
/// point set, which has no area, is weighed by its points (they sample the surface evenly).
pub(crate) fn wholeness(shape: &Shape, graph: &RelationGraph, params: &PartialParams) -> f64 {
    if !params.whole_object {
        return 1.0;
    }
    let points = shape.is_point_set();
    let area: Vec<f64> = shape
        .parts
        .iter()
        .map(|p| match points {
            true => p.samples.len() as f64,
            false => f64::from(p.mesh.area()),
        })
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
    /// Per subset: stable.
    verdicts: HashMap<PartSet, bool>,
    support: PartSupportCache,
    ids: Vec<PartId>,
    scratch: Vec<Vector2>,
}

impl Search {
    fn stable(&mut self, set: PartSet) -> bool {
        if let Some(v) = self.verdicts.get(&set) {
            return *v;
        }
        let ids: Vec<PartId> = set.iter().map(|i| self.ids[i]).collect();
        let stable = self.support.is_stable_with(&ids, &mut self.scratch);
        self.verdicts.insert(set, stable);
        stable
    }

    /// `set`'s raw score under `scorer`, and its verdicts (obstructed by the spaces `check`
    /// checks).
    fn score(
        &mut self,
        scorer: &mut dyn SubsetScores,
        set: PartSet,
        check: Option<(&FunctionalSpaces, &SpaceCheck<'_>)>,
    ) -> Result<Scored> {
        let raw = scorer.raw(set)?;
        let stable = self.stable(set);
        Ok(Scored {
            set,
            raw,
            stable,
            obstructed: check.is_some_and(|(spaces, c)| c.is_obstructed(spaces, set)),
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
            ids: shape.part_ids().collect(),
            scratch: Vec::new(),
        };
        let full = graph.parts();
        let mut categories = Vec::with_capacity(models.len());
        let mut whole_raw = Vec::with_capacity(models.len());
        for (&m, scorer) in models.iter().zip(&mut scorers) {
            let model = self.model(m);
            let scorer = scorer.as_mut();
            let check = spaces
                .as_ref()
                .map(|s| s.check(model.patch_labels(), model.functional_spaces()));
            let check = spaces.as_ref().zip(check.as_ref());
            let whole = search.score(scorer, full, check)?;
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
                        let s = search.score(scorer, sub, check)?;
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

    /// Simplified partial matching as the paper describes it (section "Trade-off between
    /// user and machine time"): scores the whole shape and the parts from each of its two
    /// parents, connected subsets only, and per category keeps the best of these whose
    /// functional space is free (the same rule as [`Self::partial_match`]). `from_donor` are
    /// the ids of the parts that came in from the donor (`Lineage::incoming_ids` in
    /// fame-evolve); every other part is the receiving parent's. A parent's parts that fall
    /// apart into several connected pieces are scored piece by piece. Ids the shape lacks are
    /// ignored.
    pub fn simplified_match_parents(
        &self,
        shape: &Shape,
        from_donor: &[PartId],
        params: &PartialParams,
    ) -> Result<PartialMatch> {
        let donor: BTreeSet<PartId> = from_donor.iter().copied().collect();
        let (incoming, kept): (Vec<usize>, Vec<usize>) =
            (0..shape.parts.len()).partition(|&i| donor.contains(&shape.parts[i].id));
        self.match_subsets(shape, vec![kept, incoming], params)
    }

    /// Simplified partial matching for a shape without a recorded crossover: the whole shape
    /// and, for each distinct `Part::origin` (the library shape a part came from), the parts
    /// from it, connected subsets only (an ancestor's parts that fall apart are scored piece
    /// by piece); per category the best of these whose functional space is free. From the
    /// second generation on an offspring has three or four ancestors, so this scores more
    /// subsets than [`Self::simplified_match_parents`], which the evolution uses.
    pub fn simplified_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        let mut groups: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (i, p) in shape.parts.iter().enumerate() {
            if let Some(o) = &p.origin {
                groups.entry(o.as_str()).or_default().push(i);
            }
        }
        self.match_subsets(shape, groups.into_values().collect(), params)
    }

    /// Scores the whole shape and the connected pieces of each of `groups` (part indices),
    /// without repeats, and matches as [`Self::simplified_match`].
    fn match_subsets(
        &self,
        shape: &Shape,
        groups: Vec<Vec<usize>>,
        params: &PartialParams,
    ) -> Result<PartialMatch> {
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
        let whole: Vec<usize> = (0..shape.parts.len()).collect();
        let mut subsets: Vec<Vec<usize>> = vec![whole.clone()];
        for group in groups {
            let set = PartSet::from_indices(group.iter().copied());
            for piece in graph.components(&set) {
                let piece: Vec<usize> = piece.iter().collect();
                if !piece.is_empty() && !subsets.contains(&piece) {
                    subsets.push(piece);
                }
            }
        }
        let mut scratch = Vec::new();
        let spaces = params
            .functional_space
            .then(|| FunctionalSpaces::new(shape));
        let checks: Vec<Option<SpaceCheck<'_>>> = models
            .iter()
            .map(|&m| {
                let model = self.model(m);
                spaces
                    .as_ref()
                    .map(|sp| sp.check(model.patch_labels(), model.functional_spaces()))
            })
            .collect();
        // (parts, raw per model, stable, obstructed per model)
        type Candidate = (Vec<usize>, Vec<f64>, bool, Vec<bool>);
        let mut scored: Vec<Candidate> = Vec::with_capacity(subsets.len());
        for s in subsets {
            let set = PartSet::from_indices(s.iter().copied());
            let raws = scorers
                .iter_mut()
                .map(|scorer| scorer.raw(set))
                .collect::<Result<Vec<f64>>>()?;
            let sid: Vec<PartId> = s.iter().map(|&i| ids[i]).collect();
            let stable = support.is_stable_with(&sid, &mut scratch);
            let obstructed = checks
                .iter()
                .map(|c| {
                    spaces
                        .as_ref()
                        .zip(c.as_ref())
                        .is_some_and(|(sp, c)| c.is_obstructed(sp, set))
                })
                .collect();
            scored.push((s, raws, stable, obstructed));
        }
        let mut categories = Vec::new();
        let mut whole_raw = Vec::with_capacity(models.len());
        for (c, &m) in models.iter().enumerate() {
            let model = self.model(m);
            let source = scorers[c].source();
            let blocked = |s: &Candidate| s.3[c];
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

    /// Simplified partial matching by ancestor ([`ModelSet::simplified_match`] on this
    /// knowledge base's models).
    pub fn simplified_match(&self, shape: &Shape, params: &PartialParams) -> Result<PartialMatch> {
        ModelSet::from(self).simplified_match(shape, params)
    }

    /// Simplified partial matching by the two parents
    /// ([`ModelSet::simplified_match_parents`] on this knowledge base's models).
    pub fn simplified_match_parents(
        &self,
        shape: &Shape,
        from_donor: &[PartId],
        params: &PartialParams,
    ) -> Result<PartialMatch> {
        ModelSet::from(self).simplified_match_parents(shape, from_donor, params)
    }
}
