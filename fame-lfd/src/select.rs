//! Distance matrices and diversity selection.

use crate::descriptor::LightFieldDescriptor;
use crate::error::LfdError;
use fame_geom::seed::SplitMix64;

/// The paper's share of offspring kept by diversity selection.
pub const DEFAULT_KEEP_FRACTION: f64 = 0.5;

/// A square matrix of LFD distances, row major.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DistanceMatrix {
    size: usize,
    entries: Vec<u32>,
}

impl DistanceMatrix {
    /// A matrix from `size × size` row-major entries.
    pub fn new(size: usize, entries: Vec<u32>) -> Result<Self, LfdError> {
        if size.checked_mul(size) != Some(entries.len()) {
            return Err(LfdError::MatrixShape {
                size,
                entries: entries.len(),
            });
        }
        Ok(DistanceMatrix { size, entries })
    }

    /// Number of shapes (rows).
    pub fn len(&self) -> usize {
        self.size
    }

    /// Whether the matrix has no rows.
    pub fn is_empty(&self) -> bool {
        self.size == 0
    }

    /// The distance between shapes `i` and `j`.
    ///
    /// # Panics
    /// If `i` or `j` is out of range.
    pub fn get(&self, i: usize, j: usize) -> u32 {
        assert!(
            i < self.size && j < self.size,
            "index ({i}, {j}) out of range {}",
            self.size
        );
        self.entries[i * self.size + j]
    }

    /// Row `i`: distances from shape `i` to all shapes.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.entries[i * self.size..(i + 1) * self.size]
    }

    /// All entries, row major.
    pub fn as_slice(&self) -> &[u32] {
        &self.entries
    }
}

/// All pairwise distances of a set of descriptors.
///
/// The upper triangle is computed (in parallel with the `parallel` feature) and mirrored, so
/// the matrix is symmetric with a zero diagonal; the result does not depend on threading.
pub fn distance_matrix(descriptors: &[LightFieldDescriptor]) -> DistanceMatrix {
    let n = descriptors.len();
    let row = |i: usize| -> Vec<u32> {
        (i + 1..n)
            .map(|j| descriptors[i].distance(&descriptors[j]))
            .collect()
    };
    #[cfg(feature = "parallel")]
    let upper: Vec<Vec<u32>> = {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(row).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let upper: Vec<Vec<u32>> = (0..n).map(row).collect();
    let mut entries = vec![0u32; n * n];
    for (i, r) in upper.iter().enumerate() {
        for (k, &d) in r.iter().enumerate() {
            let j = i + 1 + k;
            entries[i * n + j] = d;
            entries[j * n + i] = d;
        }
    }
    DistanceMatrix { size: n, entries }
}

/// How many of `n` shapes a fraction keeps: `ceil(fraction · n)`, at least 1 when `n > 0`.
fn keep_count(n: usize, fraction: f64) -> Result<usize, LfdError> {
    if !(fraction > 0.0 && fraction <= 1.0) {
        return Err(LfdError::InvalidFraction(fraction));
    }
    Ok(((fraction * n as f64).ceil() as usize).clamp(usize::from(n > 0), n))
}

/// Diversity selection by farthest-point sampling (the paper's method).
///
/// Keeps `ceil(fraction · n)` shapes: the first is drawn from the seed, then each next one
/// is the shape whose smallest distance to those already kept is largest (ties go to the
/// lowest index). Returns indices in the order picked. Deterministic for a seed.
pub fn farthest_point_selection(
    matrix: &DistanceMatrix,
    fraction: f64,
    seed: u64,
) -> Result<Vec<usize>, LfdError> {
    farthest_points(matrix.len(), fraction, seed, |from, nearest, _| {
        for (m, &d) in nearest.iter_mut().zip(matrix.row(from)) {
            *m = (*m).min(d);
        }
    })
}

/// Farthest-point sampling over `n` shapes: `lower(from, nearest, taken)` must lower each
/// not-taken shape's `nearest` distance to its distance from shape `from` when that is
/// smaller. The first pick is drawn from the seed; ties go to the lowest index.
fn farthest_points(
    n: usize,
    fraction: f64,
    seed: u64,
    mut lower: impl FnMut(usize, &mut [u32], &[bool]),
) -> Result<Vec<usize>, LfdError> {
    let k = keep_count(n, fraction)?;
    if k == 0 {
        return Ok(Vec::new());
    }
    let mut rng = SplitMix64::new(seed);
    let first = rng.below(n);
    let mut picked = vec![first];
    let mut taken = vec![false; n];
    taken[first] = true;
    let mut nearest = vec![u32::MAX; n];
    lower(first, &mut nearest, &taken);
    while picked.len() < k {
        let mut best: Option<(u32, usize)> = None;
        for (i, &d) in nearest.iter().enumerate() {
            if !taken[i] && best.is_none_or(|(bd, _)| d > bd) {
                best = Some((d, i));
            }
        }
        let Some((_, next)) = best else { break };
        taken[next] = true;
        picked.push(next);
        if picked.len() < k {
            lower(next, &mut nearest, &taken);
        }
    }
    Ok(picked)
}

/// [`farthest_point_selection`] computed from the descriptors, without the distance matrix:
/// the same picks for the same seed, in the same order.
///
/// After each pick only the distances from the new pick to the shapes not yet picked are
/// needed, and only whether they are below each shape's current nearest distance
/// ([`LightFieldDescriptor::distance_capped`]), so this computes fewer distances than the
/// matrix's `n (n - 1) / 2`. With the `parallel` feature the
/// candidates are updated in parallel; the result does not depend on threading.
pub fn farthest_point_selection_of(
    descriptors: &[LightFieldDescriptor],
    fraction: f64,
    seed: u64,
) -> Result<Vec<usize>, LfdError> {
    farthest_points(descriptors.len(), fraction, seed, |from, nearest, taken| {
        let step = |(i, m): (usize, &mut u32)| {
            if !taken[i] {
                *m = descriptors[from].distance_capped(&descriptors[i], *m);
            }
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            nearest.par_iter_mut().enumerate().for_each(step);
        }
        #[cfg(not(feature = "parallel"))]
        nearest.iter_mut().enumerate().for_each(step);
    })
}

/// The authors' variant (FAME's `GLViewer.LFD`, NOTES §4.4): k-means on the rows of the
/// distance matrix, then at most `per_cluster` random members of each cluster.
///
/// As in their code, columns are divided by their variance (columns of zero variance are
/// left as they are); items `0..k` start in clusters `0..k` and the others in random
/// clusters; Lloyd iterations stop when nothing changes, a cluster empties, or after `10 n`
/// rounds. `k` is clamped to `n`. Returns the kept indices in increasing order.
/// Deterministic for a seed.
pub fn kmeans_selection(
    matrix: &DistanceMatrix,
    clusters: usize,
    per_cluster: usize,
    seed: u64,
) -> Result<Vec<usize>, LfdError> {
    if clusters == 0 || per_cluster == 0 {
        return Err(LfdError::InvalidClusterCount);
    }
    let n = matrix.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let k = clusters.min(n);
    // Standardised features.
    let mut feat: Vec<f64> = matrix.as_slice().iter().map(|&d| f64::from(d)).collect();
    for c in 0..n {
        let mean = (0..n).map(|r| feat[r * n + c]).sum::<f64>() / n as f64;
        let var = (0..n)
            .map(|r| (feat[r * n + c] - mean).powi(2))
            .sum::<f64>()
            / n as f64;
        if var > 0.0 {
            for r in 0..n {
                feat[r * n + c] /= var;
            }
        }
    }
    let mut rng = SplitMix64::new(seed);
    let mut assign: Vec<usize> = (0..n)
        .map(|i| if i < k { i } else { rng.below(k) })
        .collect();
    let mut means = vec![0.0f64; k * n];
    for _round in 0..10 * n {
        means.fill(0.0);
        let mut counts = vec![0usize; k];
        for (i, &a) in assign.iter().enumerate() {
            counts[a] += 1;
            for c in 0..n {
                means[a * n + c] += feat[i * n + c];
            }
        }
        if counts.contains(&0) {
            break;
        }
        for (a, &cnt) in counts.iter().enumerate() {
            for c in 0..n {
                means[a * n + c] /= cnt as f64;
            }
        }
        let mut changed = false;
        for (i, slot) in assign.iter_mut().enumerate() {
            let row = &feat[i * n..(i + 1) * n];
            let mut best = (f64::INFINITY, *slot);
            for a in 0..k {
                let d: f64 = row
                    .iter()
                    .zip(&means[a * n..(a + 1) * n])
                    .map(|(x, m)| (x - m).powi(2))
                    .sum();
                if d < best.0 {
                    best = (d, a);
                }
            }
            if best.1 != *slot {
                *slot = best.1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut kept = Vec::new();
    for a in 0..k {
        let mut members: Vec<usize> = (0..n).filter(|&i| assign[i] == a).collect();
        // Partial Fisher–Yates: the first `per_cluster` members are a random subset.
        let take = per_cluster.min(members.len());
        for t in 0..take {
            let j = t + rng.below(members.len() - t);
            members.swap(t, j);
        }
        kept.extend_from_slice(&members[..take]);
    }
    kept.sort_unstable();
    Ok(kept)
}

/// A diversity-selection method, for callers that make it configurable.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Selection {
    /// [`farthest_point_selection`] keeping this fraction.
    FarthestPoint {
        /// Share of shapes kept, in (0, 1].
        fraction: f64,
    },
    /// [`kmeans_selection`] with this many clusters and members kept per cluster.
    KMeans {
        /// Number of clusters (FAME uses the number of ancestor models).
        clusters: usize,
        /// Members kept per cluster (FAME uses 2).
        per_cluster: usize,
    },
}

impl Default for Selection {
    fn default() -> Self {
        Selection::FarthestPoint {
            fraction: DEFAULT_KEEP_FRACTION,
        }
    }
}

impl Selection {
    /// Runs this selection on descriptors: farthest-point sampling without the distance
    /// matrix ([`farthest_point_selection_of`]), k-means on the full matrix. The same result
    /// as [`Selection::select`] on their [`distance_matrix`].
    pub fn select_descriptors(
        &self,
        descriptors: &[LightFieldDescriptor],
        seed: u64,
    ) -> Result<Vec<usize>, LfdError> {
        match *self {
            Selection::FarthestPoint { fraction } => {
                farthest_point_selection_of(descriptors, fraction, seed)
            }
            Selection::KMeans { .. } => self.select(&distance_matrix(descriptors), seed),
        }
    }

    /// Runs this selection on a distance matrix.
    pub fn select(&self, matrix: &DistanceMatrix, seed: u64) -> Result<Vec<usize>, LfdError> {
        match *self {
            Selection::FarthestPoint { fraction } => {
                farthest_point_selection(matrix, fraction, seed)
            }
            Selection::KMeans {
                clusters,
                per_cluster,
            } => kmeans_selection(matrix, clusters, per_cluster, seed),
        }
    }
}
