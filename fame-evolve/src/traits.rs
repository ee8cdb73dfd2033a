//! The extension points of the evolution: how offspring are scored, thinned and picked.

use fame_geom::{Category, Shape};
use fame_lfd::{LightFieldDescriptor, Selection};

use crate::crossover::Offspring;
use crate::error::Result;

/// An offspring's functional scores.
#[derive(Clone, Debug, PartialEq)]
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

/// Scores an offspring. Implemented by fame-func's knowledge base (with either partial
/// matcher); tests use cheap geometric stand-ins.
pub trait Fitness: Sync {
    /// The offspring's scores.
    fn score(&self, offspring: &Offspring) -> Scores;
}

impl<T: Fitness + ?Sized> Fitness for &T {
    fn score(&self, offspring: &Offspring) -> Scores {
        (**self).score(offspring)
    }
}

/// Picks a geometrically diverse subset of a generation.
pub trait Diversity: Sync {
    /// The indices of the shapes to keep, in the order picked. Deterministic for a seed.
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>>;
}

impl<T: Diversity + ?Sized> Diversity for &T {
    fn select(&self, shapes: &[&Shape], seed: u64) -> Result<Vec<usize>> {
        (**self).select(shapes, seed)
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
        if shapes.is_empty() {
            return Ok(Vec::new());
        }
        let descriptors =
            crate::generation::map_in_order(shapes, |s| LightFieldDescriptor::from_shape(s))
                .into_iter()
                .collect::<std::result::Result<Vec<_>, _>>()?;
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
        let features: Vec<[f32; 4]> = shapes
            .iter()
            .map(|s| {
                let e = s.aabb().extent() / s.diagonal().max(f32::MIN_POSITIVE);
                [e.x, e.y, e.z, s.parts.len() as f32 / 10.0]
            })
            .collect();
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
    /// Indices into the ranked offspring of `generation`.
    fn select(&mut self, generation: &crate::Generation) -> Vec<usize>;
}

/// Automatic selection of the `k` best-ranked offspring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopK(pub usize);

impl ParentSelector for TopK {
    fn select(&mut self, generation: &crate::Generation) -> Vec<usize> {
        (0..generation.offspring.len().min(self.0)).collect()
    }
}

/// Explicit picks (for example from the design gallery's selection file); out-of-range
/// indices are ignored.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Explicit(pub Vec<usize>);

impl ParentSelector for Explicit {
    fn select(&mut self, generation: &crate::Generation) -> Vec<usize> {
        self.0
            .iter()
            .copied()
            .filter(|&i| i < generation.offspring.len())
            .collect()
    }
}
