//! Area-weighted uniform surface sampling of parts (the paper samples about 2000 points per
//! shape; the authors' code uses 2000 Poisson samples).
//!
//! A shape's sample budget is apportioned to its parts by area (largest remainders), then
//! each part is sampled on its own RNG stream, derived from the seed and the part's id, so
//! the result does not depend on the thread count (feature `parallel`) or on the order in
//! which parts are processed.

use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;
use rand_distr::weighted::WeightedAliasIndex;

use crate::math::{Real, Vector};
use crate::mesh::Mesh;
use crate::part::Sample;
use crate::shape::Shape;

/// The number of samples per shape the paper uses.
pub const DEFAULT_SAMPLES_PER_SHAPE: usize = 2000;

/// A uniform point on the triangle `a b c` from two uniform numbers in [0, 1) (the
/// √-barycentric formula).
fn point_on_triangle([a, b, c]: [Vector; 3], u: Real, v: Real) -> Vector {
    let r = u.sqrt();
    a * (1.0 - r) + b * (r * (1.0 - v)) + c * (r * v)
}

/// `n` samples drawn uniformly (by area) from the surface of `mesh`, each with its
/// triangle's unit normal and index. A mesh with no area gives no samples.
pub fn sample_mesh<R: rand::Rng + ?Sized>(mesh: &Mesh, n: usize, rng: &mut R) -> Vec<Sample> {
    if n == 0 || mesh.is_empty() {
        return Vec::new();
    }
    let areas: Vec<Real> = (0..mesh.triangles().len())
        .map(|i| mesh.triangle_area(i))
        .collect();
    let Ok(table) = WeightedAliasIndex::new(areas) else {
        // All areas zero (or an overflowing area): nothing to sample.
        return Vec::new();
    };
    (0..n)
        .map(|_| {
            let triangle = table.sample(rng);
            let u: Real = rng.random();
            let v: Real = rng.random();
            Sample {
                position: point_on_triangle(mesh.triangle(triangle), u, v),
                normal: mesh.triangle_normal(triangle),
                triangle: triangle as u32,
            }
        })
        .collect()
}

/// Splits `total` among items in proportion to `weights` (largest-remainder method: floors of
/// the quotas, then one more for the largest remainders, ties to the lower index). Items of
/// zero (or non-finite, or negative) weight get nothing; when `total` is at least the number
/// of positive-weight items, each of them gets at least one (taken from the largest share).
/// The counts sum to `total` unless no weight is positive (then all are zero).
pub(crate) fn apportion(weights: &[f64], total: usize) -> Vec<usize> {
    let clean: Vec<f64> = weights
        .iter()
        .map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
        .collect();
    let sum: f64 = clean.iter().sum();
    let mut counts = vec![0usize; clean.len()];
    if sum <= 0.0 || !sum.is_finite() || total == 0 {
        return counts;
    }
    let mut remainders: Vec<(f64, usize)> = Vec::with_capacity(clean.len());
    let mut assigned = 0usize;
    for (i, &w) in clean.iter().enumerate() {
        let quota = total as f64 * (w / sum);
        let floor = quota.floor();
        counts[i] = floor as usize;
        assigned += counts[i];
        if w > 0.0 {
            remainders.push((quota - floor, i));
        }
    }
    // Rounding can only leave a shortfall smaller than the number of positive items, but
    // guard against float edge cases both ways.
    remainders.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut k = 0;
    while assigned < total && !remainders.is_empty() {
        counts[remainders[k % remainders.len()].1] += 1;
        assigned += 1;
        k += 1;
    }
    while assigned > total {
        let Some(i) = (0..counts.len()).max_by(|&a, &b| counts[a].cmp(&counts[b]).then(b.cmp(&a)))
        else {
            break;
        };
        counts[i] -= 1;
        assigned -= 1;
    }
    let positive = clean.iter().filter(|&&w| w > 0.0).count();
    if total >= positive {
        for i in 0..clean.len() {
            if clean[i] > 0.0 && counts[i] == 0 {
                // Some item has at least two (pigeonhole), so this never empties another.
                let donor =
                    (0..counts.len()).max_by(|&a, &b| counts[a].cmp(&counts[b]).then(b.cmp(&a)));
                if let Some(d) = donor.filter(|&d| counts[d] >= 2) {
                    counts[d] -= 1;
                    counts[i] = 1;
                }
            }
        }
    }
    counts
}

/// The RNG of one part: the seed, on the stream numbered by the part id.
fn part_rng(seed: u64, part_id: u32) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::from(part_id));
    rng
}

/// Replaces every part's samples with `total` area-weighted samples over the whole shape.
///
/// The budget is split by part area ([largest remainders](https://en.wikipedia.org/wiki/Largest_remainder_method)),
/// so the counts sum exactly to `total`; parts with zero area get none, and every other part
/// gets at least one when `total` allows. Part `p` is sampled with [`sample_mesh`] on a
/// ChaCha8 stream derived from `(seed, p.id)`: the same seed gives the same samples, with or
/// without the `parallel` feature.
///
/// ```
/// use fame_geom::{sample_surface, testutil};
///
/// let mut chair = testutil::box_chair();
/// sample_surface(&mut chair, 2000, 7);
/// assert_eq!(chair.parts.iter().map(|p| p.samples.len()).sum::<usize>(), 2000);
/// ```
///
/// A point set ([`Shape::is_point_set`]) has no surface: its parts' samples are thinned to
/// `total` of their points instead ([`sample_points`]). In a shape that mixes surfaces with
/// point-set parts, the point-set parts keep their samples.
pub fn sample_surface(shape: &mut Shape, total: usize, seed: u64) {
    if shape.is_point_set() {
        sample_points(shape, total, seed);
        return;
    }
    let areas: Vec<f64> = shape
        .parts
        .iter()
        .map(|p| f64::from(p.mesh.area()))
        .collect();
    let counts = apportion(&areas, total);
    let sample_part = |(part, &n): (&crate::part::Part, &usize)| {
        let mut rng = part_rng(seed, part.id.0);
        sample_mesh(&part.mesh, n, &mut rng)
    };
    #[cfg(feature = "parallel")]
    let samples: Vec<Vec<Sample>> = {
        use rayon::prelude::*;
        shape
            .parts
            .par_iter()
            .zip(counts.par_iter())
            .map(sample_part)
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let samples: Vec<Vec<Sample>> = shape
        .parts
        .iter()
        .zip(counts.iter())
        .map(sample_part)
        .collect();
    for (part, s) in shape.parts.iter_mut().zip(samples) {
        if !part.is_point_set() {
            part.samples = s;
        }
    }
}

/// Thins a point set's samples to `total` points, split among the parts in proportion to
/// their sample counts (largest remainders, as [`sample_surface`] splits by area), each
/// part's drawn without replacement on the ChaCha8 stream of `(seed, part id)` and kept in
/// their file order. A shape with at most `total` samples keeps them all: a point set has
/// no more points to give. The points are drawn from the current samples, so thinning twice
/// draws from the first draw.
///
/// ```
/// use fame_geom::{Part, PartId, Sample, Shape, Mesh, sample_points, math::Vector};
///
/// let points: Vec<Vector> = (0..100).map(|i| Vector::new(i as f32, 0.0, 0.0)).collect();
/// let mut part = Part::new(PartId(0), "whole", Mesh::try_new(points.clone(), vec![])?);
/// part.samples = points
///     .iter()
///     .map(|&position| Sample { position, normal: Vector::Z, triangle: Sample::NO_TRIANGLE })
///     .collect();
/// let mut shape = Shape::new("line");
/// shape.parts.push(part);
/// sample_points(&mut shape, 10, 7);
/// assert_eq!(shape.parts[0].samples.len(), 10);
/// # Ok::<(), fame_geom::GeomError>(())
/// ```
pub fn sample_points(shape: &mut Shape, total: usize, seed: u64) {
    let counts: Vec<usize> = shape.parts.iter().map(|p| p.samples.len()).collect();
    if counts.iter().sum::<usize>() <= total {
        return;
    }
    let weights: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
    let quotas = apportion(&weights, total);
    for ((part, &quota), &count) in shape.parts.iter_mut().zip(&quotas).zip(&counts) {
        let keep = quota.min(count);
        let mut rng = part_rng(seed, part.id.0);
        let mut order: Vec<usize> = (0..count).collect();
        for i in 0..keep {
            let j = rng.random_range(i..count);
            order.swap(i, j);
        }
        let mut chosen = order[..keep].to_vec();
        chosen.sort_unstable();
        part.samples = chosen.iter().map(|&i| part.samples[i]).collect();
        for values in part.sample_fields.values_mut() {
            *values = chosen.iter().map(|&i| values[i]).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apportionment() {
        assert_eq!(apportion(&[1.0, 1.0, 2.0], 8), vec![2, 2, 4]);
        assert_eq!(apportion(&[1.0, 1.0, 1.0], 10).iter().sum::<usize>(), 10);
        assert_eq!(apportion(&[1.0, 0.0, 1.0], 3), vec![2, 0, 1]);
        assert_eq!(apportion(&[1e6, 1.0, 1.0], 3), vec![1, 1, 1]);
        assert_eq!(apportion(&[1e6, 1.0, 1.0], 2).iter().sum::<usize>(), 2);
        assert_eq!(apportion(&[0.0, 0.0], 5), vec![0, 0]);
        assert_eq!(apportion(&[f64::NAN, 1.0], 5), vec![0, 5]);
        assert_eq!(apportion(&[], 5), Vec::<usize>::new());
    }
}
