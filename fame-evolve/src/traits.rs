//! The extension points of the evolution: how offspring are scored, thinned and picked.

use fame_geom::{Category, Shape};
use fame_lfd::{LightFieldDescriptor, Selection};

use crate::crossover::Offspring;
use crate::error::{EvolveError, Result};

/// An offspring's functional scores.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scores {
    /// The paper's plausibility: the maximum over categories of the normalised
    /// partial-matching score, in [0, 1].
    pub plausibility: f32,
    /// The paper's multi-functionality: the number of categories whose best normalised
    /// score exceeds the threshold (θ = 0.9).
    pub multi_functionality: u32,
    /// The normalised score per category, best first.
    pub per_category: Vec<(Category, f32)>,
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
}

impl<T: Fitness + ?Sized> Fitness for &T {
    fn score(&self, offspring: &Offspring) -> std::result::Result<Scores, FitnessError> {
        (**self).score(offspring)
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
