//! Labelled point clouds: a shape sampled with the paper's 2048 points, each point labelled
//! with its part's class, centred and scaled into the unit sphere; partial shapes (parts
//! removed at random, as the paper's test set) and the jitter baseline (random anisotropic
//! scaling).

use std::collections::BTreeSet;

use anyhow::ensure;
use fame_geom::Shape;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::Task;

/// Points per shape, as the paper samples them.
pub const POINTS: usize = 2048;

/// One labelled point cloud.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloud {
    /// The shape it was sampled from (with a suffix for partial and jittered copies).
    pub name: String,
    /// Positions, centred on the bounding box and scaled so the farthest point is at 1.
    pub positions: Vec<[f32; 3]>,
    /// Each point's class id ([`Task::classes`]).
    pub classes: Vec<u8>,
    /// The library shapes its parts came from ([`fame_geom::Part::origin`], or the shape's
    /// own name for a library shape).
    pub origins: BTreeSet<String>,
}

impl Cloud {
    /// Samples `n` points of `shape` (area-weighted, seed `seed`), labels them with `task`'s
    /// classes and normalises them.
    pub fn sample(shape: &Shape, task: Task, n: usize, seed: u64) -> anyhow::Result<Cloud> {
        let mut shape = shape.clone();
        fame_geom::sample_surface(&mut shape, n, seed);
        let points = fame_geom::io::shape_points(&shape);
        ensure!(
            points.len() == n,
            "{}: sampled {} points, not {n} (a part without area?)",
            shape.name,
            points.len()
        );
        let mut cloud = Cloud {
            name: shape.name.clone(),
            positions: points.iter().map(|p| p.position.to_array()).collect(),
            classes: points
                .iter()
                .map(|p| task.class_of(p.semantic.as_ref()))
                .collect(),
            origins: origins(&shape),
        };
        cloud.normalise();
        Ok(cloud)
    }

    /// Centres the cloud on its bounding box and scales it so that its farthest point is at
    /// distance 1 (PointNet's unit-sphere normalisation).
    pub fn normalise(&mut self) {
        if self.positions.is_empty() {
            return;
        }
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let centre: [f32; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let radius = self
            .positions
            .iter()
            .map(|p| (0..3).map(|k| (p[k] - centre[k]).powi(2)).sum::<f32>())
            .fold(0.0f32, f32::max)
            .sqrt();
        let scale = if radius > 0.0 { 1.0 / radius } else { 1.0 };
        for p in &mut self.positions {
            for k in 0..3 {
                p[k] = (p[k] - centre[k]) * scale;
            }
        }
    }

    /// The jitter baseline: this cloud stretched along each axis by a factor drawn
    /// uniformly from `[1 - amount, 1 + amount]`, then normalised again. Labels do not move.
    pub fn jittered(&self, amount: f32, seed: u64) -> Cloud {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let factors: [f32; 3] =
            std::array::from_fn(|_| 1.0 - amount + 2.0 * amount * rng.random::<f32>());
        let mut out = self.clone();
        out.name = format!("{}~jitter{seed}", self.name);
        for p in &mut out.positions {
            for k in 0..3 {
                p[k] *= factors[k];
            }
        }
        out.normalise();
        out
    }
}

/// The library shapes `shape`'s parts came from.
pub fn origins(shape: &Shape) -> BTreeSet<String> {
    shape
        .parts
        .iter()
        .map(|p| p.origin.clone().unwrap_or_else(|| shape.name.clone()))
        .collect()
}

/// A partial copy of `shape`, as the paper's test set: between one part and half of its
/// parts (rounded down, at least one) removed at random with seed `seed`. A shape of one
/// part is returned whole. The copy keeps its parts' origins and is named `<name>~partial<seed>`.
pub fn partial(shape: &Shape, seed: u64) -> Shape {
    let mut out = shape.clone();
    out.name = format!("{}~partial{seed}", shape.name);
    let n = shape.parts.len();
    if n < 2 {
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let remove = 1 + rng.random_range(0..(n / 2).max(1));
    let mut order: Vec<usize> = (0..n).collect();
    for i in 0..remove {
        let j = rng.random_range(i..n);
        order.swap(i, j);
    }
    let removed: Vec<_> = order[..remove].iter().map(|&i| shape.parts[i].id).collect();
    for part in &mut out.parts {
        if part.origin.is_none() {
            part.origin = Some(shape.name.clone());
        }
    }
    out.remove_parts(&removed);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use fame_geom::testutil;

    #[test]
    fn clouds_are_normalised_and_labelled() {
        let chair = testutil::box_chair();
        let cloud = Cloud::sample(&chair, Task::Chair, 500, 3).unwrap();
        assert_eq!(cloud.positions.len(), 500);
        assert_eq!(cloud.classes.len(), 500);
        let r = cloud
            .positions
            .iter()
            .map(|p| p.iter().map(|x| x * x).sum::<f32>().sqrt())
            .fold(0.0f32, f32::max);
        assert!((r - 1.0).abs() < 1e-5, "{r}");
        assert_eq!(cloud.origins, [chair.name.clone()].into());
        assert_eq!(cloud, Cloud::sample(&chair, Task::Chair, 500, 3).unwrap());
        let jittered = cloud.jittered(0.3, 9);
        assert_eq!(jittered.classes, cloud.classes);
        assert_ne!(jittered.positions, cloud.positions);
    }

    #[test]
    fn partial_shapes_lose_between_one_part_and_half() {
        let chair = testutil::box_chair();
        let n = chair.parts.len();
        assert!(n >= 4);
        let mut sizes = BTreeSet::new();
        for seed in 0..40 {
            let p = partial(&chair, seed);
            assert!(
                p.parts.len() < n && p.parts.len() >= n - n / 2,
                "{}",
                p.parts.len()
            );
            assert_eq!(origins(&p), [chair.name.clone()].into());
            sizes.insert(p.parts.len());
        }
        assert!(sizes.len() > 1, "{sizes:?}");
    }
}
