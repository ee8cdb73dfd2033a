//! The extension points of the evolution: how offspring are scored, thinned and picked.

use fame_geom::{Category, Shape};
use fame_lfd::{LightFieldDescriptor, Selection};

use crate::crossover::Offspring;
use crate::error::{EvolveError, Result};

/// An offspring's functional scores.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scores {
    /// The plausibility the generation ranks by, in [0, 1]: for [`crate::FunctionalFitness`]
    /// the whole-shape judgement, the probability that a person would keep the offspring
    /// ([`fame_func::whole`]).
    pub plausibility: f32,
    /// The multi-functionality: the number of categories whose best normalised score
    /// exceeds the threshold (θ = 0.9) and, for [`crate::FunctionalFitness`], whose matched
    /// subset works in place.
    pub multi_functionality: u32,
    /// The normalised score per category, best first.
    pub per_category: Vec<(Category, f32)>,
    /// The paper's plausibility (the best subset's normalised score, maximised over
    /// categories) when it differs from [`Self::plausibility`]; [`crate::Ranking::Paper`]
    /// ranks by it. `None` for a fitness that scores by the paper's rule alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_plausibility: Option<f32>,
    /// Why the offspring ranks where it does: the tests in place and every part's place.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explanation: Option<Explanation>,
}

impl Scores {
    /// Scores with a plausibility alone (no category, no explanation).
    pub fn of_plausibility(plausibility: f32) -> Self {
        Scores {
            plausibility,
            multi_functionality: 0,
            per_category: Vec::new(),
            paper_plausibility: None,
            explanation: None,
        }
    }

    /// The paper's plausibility: [`Self::paper_plausibility`], else [`Self::plausibility`].
    pub fn paper(&self) -> f32 {
        self.paper_plausibility.unwrap_or(self.plausibility)
    }
}

/// Why an offspring ranks where it does ([`Scores::explanation`]), for the gallery and
/// `run.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Explanation {
    /// Each test of [`fame_func::check`] that ran, and whether it passed.
    pub tests: Vec<(String, bool)>,
    /// What the failed tests found, one line each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub findings: Vec<String>,
    /// The share of the surface area that earns its place.
    pub earned_share: f32,
    /// Every part: its name, how it earned its place (or that it did not), and what it
    /// costs (its share of the area when it earned nothing, else 0).
    pub parts: Vec<(String, String, f32)>,
}

/// The error a [`Fitness`] reports: any error of the implementation's own, which the
/// generation returns unchanged inside [`EvolveError::Fitness`].
pub type FitnessError = Box<dyn std::error::Error + Send + Sync>;

/// Scores an offspring. Implemented by [`crate::FunctionalFitness`] (fame-func's partial
/// matching, with any [`fame_func::ModelSet`] of models); tests use cheap geometric
/// stand-ins.
pub trait Fitness: Sync {
    /// The offspring's scores, or the reason it could not be scored: the generation then
    /// fails with [`EvolveError::Fitness`] (an error is never turned into a zero score).
    fn score(&self, offspring: &Offspring) -> std::result::Result<Scores, FitnessError>;

    /// Whether a valid offspring is removed before diversity selection and scoring because
    /// the space one of its functions needs is filled (counted as
    /// [`crate::CrossoverCounts::obstructed`]). The provided method removes none;
    /// [`crate::FunctionalFitness`] checks its models' functional spaces when
    /// [`crate::FunctionalFitness::space_filter`] is set.
    fn is_obstructed(&self, offspring: &Offspring) -> std::result::Result<bool, FitnessError> {
        let _ = offspring;
        Ok(false)
    }

    /// The first failure of [`fame_func::check`]'s tests (`params.tests`) on an offspring
    /// that passed the other filters (the part meshes of its shape, which the filters built),
    /// or `None` when it passes (the generation removes it with the test's
    /// [`crate::Rejection`]). The provided method runs the tests without models (the
    /// geometric ones, and none that needs a category's learned spaces or core);
    /// [`crate::FunctionalFitness`] runs them with its models.
    fn check(
        &self,
        meshes: &fame_geom::PartMeshes<'_>,
        params: &fame_func::check::CheckParams,
    ) -> Option<fame_func::check::Finding> {
        fame_func::check::first_failure(meshes, &fame_func::ModelSet::new(), params)
    }
}

impl<T: Fitness + ?Sized> Fitness for &T {
    fn score(&self, offspring: &Offspring) -> std::result::Result<Scores, FitnessError> {
        (**self).score(offspring)
    }

    fn check(
        &self,
        meshes: &fame_geom::PartMeshes<'_>,
        params: &fame_func::check::CheckParams,
    ) -> Option<fame_func::check::Finding> {
        (**self).check(meshes, params)
    }

    fn is_obstructed(&self, offspring: &Offspring) -> std::result::Result<bool, FitnessError> {
        (**self).is_obstructed(offspring)
    }
}

/// What diversity selection keeps of one offspring while a generation streams through its
/// filters ([`Diversity::describe`]): a few kilobytes instead of the shape, so that a
/// generation does not hold every valid offspring's geometry at once.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum DiversityKey {
    /// The whole shape (the provided [`Diversity::describe`], for selections that need the
    /// geometry itself; it saves no memory).
    Shape(Box<Shape>),
    /// The shape's Light Field Descriptor ([`LfdDiversity`]).
    Lfd(Box<LightFieldDescriptor>),
    /// A small feature vector ([`BoxDiversity`]).
    Features(Vec<f32>),
}

/// Picks a geometrically diverse subset of a generation.
///
/// A generation describes each valid offspring as it is made ([`Diversity::describe`]) and
/// selects from the descriptions ([`Diversity::select_described`]), so only the keys are held,
/// never every offspring's shape. An implementation that overrides one of the two overrides
/// both, so that `select_described` on the keys of `describe` picks what `select` picks.
pub trait Diversity: Sync {
    /// The indices of the shapes to keep, in the order picked. Deterministic for a seed.
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>>;

    /// What [`Self::select_described`] needs of one shape. The provided method keeps the
    /// whole shape.
    fn describe(&self, shape: &Shape) -> Result<DiversityKey> {
        Ok(DiversityKey::Shape(Box::new(shape.clone())))
    }

    /// [`Self::select`] on the shapes that `keys` describe (in order): the same indices for
    /// the same seed. The provided method accepts [`DiversityKey::Shape`] keys only.
    fn select_described(&self, keys: Vec<DiversityKey>, seed: u64) -> Result<Vec<usize>> {
        let shapes = keys
            .iter()
            .map(|key| match key {
                DiversityKey::Shape(shape) => Ok(shape.as_ref()),
                other => Err(unexpected_key(other)),
            })
            .collect::<Result<Vec<&Shape>>>()?;
        self.select(&shapes, seed)
    }
}

impl<T: Diversity + ?Sized> Diversity for &T {
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>> {
        (**self).select(shapes, seed)
    }

    fn describe(&self, shape: &Shape) -> Result<DiversityKey> {
        (**self).describe(shape)
    }

    fn select_described(&self, keys: Vec<DiversityKey>, seed: u64) -> Result<Vec<usize>> {
        (**self).select_described(keys, seed)
    }
}

/// The error for a key that the selection did not make.
fn unexpected_key(key: &DiversityKey) -> EvolveError {
    let kind = match key {
        DiversityKey::Shape(_) => "shape",
        DiversityKey::Lfd(_) => "light field descriptor",
        DiversityKey::Features(_) => "feature vector",
    };
    EvolveError::Invalid {
        message: format!("diversity selection: unexpected {kind} key"),
    }
}

/// The paper's diversity selection: Light Field Descriptor distances, then farthest-point
/// sampling keeping half (or the authors' k-means variant).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LfdDiversity {
    /// The selection method (default: farthest-point sampling keeping 50 %).
    pub selection: Selection,
}

impl Diversity for LfdDiversity {
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>> {
        let keys = crate::generation::map_in_order(shapes, |s| self.describe(s))
            .into_iter()
            .collect::<Result<Vec<_>>>()?;
        self.select_described(keys, seed)
    }

    fn describe(&self, shape: &Shape) -> Result<DiversityKey> {
        Ok(DiversityKey::Lfd(Box::new(
            LightFieldDescriptor::from_shape(shape)?,
        )))
    }

    fn select_described(&self, keys: Vec<DiversityKey>, seed: u64) -> Result<Vec<usize>> {
        if keys.is_empty() {
            return Ok(Vec::new());
        }
        let descriptors = keys
            .into_iter()
            .map(|key| match key {
                DiversityKey::Lfd(descriptor) => Ok(*descriptor),
                other => Err(unexpected_key(&other)),
            })
            .collect::<Result<Vec<LightFieldDescriptor>>>()?;
        Ok(self.selection.select_descriptors(&descriptors, seed)?)
    }
}

/// A cheap diversity for tests and quick previews: farthest-point sampling on the distance
/// between the shapes' bounding-box extents (normalised by the diagonal) and part counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxDiversity {
    /// Share of shapes kept, in (0, 1].
    pub fraction: f64,
}

impl Diversity for BoxDiversity {
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>> {
        let keys = shapes
            .iter()
            .map(|s| self.describe(s))
            .collect::<Result<Vec<_>>>()?;
        self.select_described(keys, seed)
    }

    fn describe(&self, shape: &Shape) -> Result<DiversityKey> {
        let e = shape.aabb().extent() / shape.diagonal().max(f32::MIN_POSITIVE);
        Ok(DiversityKey::Features(vec![
            e.x,
            e.y,
            e.z,
            shape.parts.len() as f32 / 10.0,
        ]))
    }

    fn select_described(&self, keys: Vec<DiversityKey>, seed: u64) -> Result<Vec<usize>> {
        let features = keys
            .into_iter()
            .map(|key| match key {
                DiversityKey::Features(features) => Ok(features),
                other => Err(unexpected_key(&other)),
            })
            .collect::<Result<Vec<Vec<f32>>>>()?;
        let n = features.len();
        let mut entries = vec![0u32; n * n];
        for i in 0..n {
            for j in 0..n {
                let d: f32 = features[i]
                    .iter()
                    .zip(&features[j])
                    .map(|(a, b)| (a - b).abs())
                    .sum();
                entries[i * n + j] = (d * 1e6) as u32;
            }
        }
        let matrix = fame_lfd::DistanceMatrix::new(n, entries)?;
        Ok(fame_lfd::farthest_point_selection(
            &matrix,
            self.fraction,
            seed,
        )?)
    }
}

/// The user in the loop: which offspring of a generation become the next parents.
pub trait ParentSelector {
    /// Indices into the ranked offspring of `generation` (its lineages and scores are at
    /// hand; [`crate::CompactGeneration::offspring`] makes a shape when one is needed).
    fn select(&mut self, generation: &crate::CompactGeneration<'_>) -> Vec<usize>;
}

/// Automatic selection of the `k` best-ranked offspring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopK(pub usize);

impl ParentSelector for TopK {
    fn select(&mut self, generation: &crate::CompactGeneration<'_>) -> Vec<usize> {
        (0..generation.len().min(self.0)).collect()
    }
}

/// Explicit picks (for example from the design gallery's selection file); out-of-range
/// indices are ignored.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Explicit(pub Vec<usize>);

impl ParentSelector for Explicit {
    fn select(&mut self, generation: &crate::CompactGeneration<'_>) -> Vec<usize> {
        self.0
            .iter()
            .copied()
            .filter(|&i| i < generation.len())
            .collect()
    }
}
