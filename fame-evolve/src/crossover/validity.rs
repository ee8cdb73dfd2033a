//! The validity filters every offspring passes before scoring (no deep intersection, a
//! connected relation graph counting only real joints, static stability), and the counts of
//! what each removed. The mesh queries are fame-geom's ([`fame_geom::PartMeshes`]).

use std::collections::HashSet;

use fame_geom::{PartMeshes, StabilityParams};

use super::Offspring;

/// Thresholds of the validity filters that every offspring passes before scoring.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidityParams {
    /// The stability test's parameters.
    pub stability: StabilityParams,
    /// An incoming part and another part intersect when at least this share of either's
    /// samples lies inside the other deeper than the margin.
    pub overlap_share: f32,
    /// The depth (fraction of the offspring's diagonal) a sample must reach inside the other
    /// part to count, so that parts that merely touch or nest at a joint pass.
    pub overlap_margin_fraction: f32,
    /// A contact joins its two parts only when they come this close (fraction of the
    /// offspring's diagonal); otherwise the offspring has a detached part.
    pub attach_fraction: f32,
}

impl Default for ValidityParams {
    fn default() -> Self {
        ValidityParams {
            stability: StabilityParams::default(),
            overlap_share: 0.2,
            overlap_margin_fraction: 0.01,
            attach_fraction: 0.02,
        }
    }
}

/// Why an offspring was not kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rejection {
    /// The placement operator failed on it, or it has more parts than a relation graph
    /// indexes (`fame_graph::PartSet::CAPACITY`), so that no partial matching could judge
    /// it (reported in the counts, not an error).
    Failed,
    /// It still lacks a label the user asked for.
    MissingLabel,
    /// The same parts from the same parents already make an offspring of this generation.
    Duplicate,
    /// An incoming part intersects another part beyond the tolerance.
    Intersecting,
    /// Its relation graph is not connected, counting only contacts whose parts touch (a
    /// detached part).
    Disconnected,
    /// It is not statically stable.
    Unstable,
}

/// How many offspring were generated and how many each filter removed.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CrossoverCounts {
    /// Candidate crossovers enumerated (before the cap).
    pub candidates: usize,
    /// Whether [`crate::EvolveConfig::max_offspring`] cut the enumeration.
    pub capped: bool,
    /// Offspring made (after the cap).
    pub generated: usize,
    /// Placement failures.
    pub failed: usize,
    /// Removed for lacking a user label.
    pub missing_label: usize,
    /// Removed as duplicates.
    pub duplicate: usize,
    /// Removed for intersecting parts.
    pub intersecting: usize,
    /// Removed for a disconnected relation graph.
    pub disconnected: usize,
    /// Removed for being unstable.
    pub unstable: usize,
    /// Kept.
    pub kept: usize,
    /// Kept offspring that break a symmetry group ([`crate::Lineage::breaks_symmetry`]).
    #[serde(default)]
    pub symmetry_breaking: usize,
    /// Kept offspring made with more than one insertion ([`crate::Lineage::further`]).
    #[serde(default)]
    pub multi_insertion: usize,
}

impl CrossoverCounts {
    /// Counts one offspring removed for `rejection`.
    pub(crate) fn count(&mut self, rejection: Rejection) {
        match rejection {
            Rejection::Failed => self.failed += 1,
            Rejection::MissingLabel => self.missing_label += 1,
            Rejection::Duplicate => self.duplicate += 1,
            Rejection::Intersecting => self.intersecting += 1,
            Rejection::Disconnected => self.disconnected += 1,
            Rejection::Unstable => self.unstable += 1,
        }
    }
}

/// The validity verdict of an offspring (paper: connected, stable; plus no intersecting
/// parts), or `None` when it is valid.
pub fn check_validity(offspring: &Offspring, params: &ValidityParams) -> Option<Rejection> {
    let shape = &offspring.shape;
    let incoming: Vec<usize> = offspring
        .lineage
        .incoming_ids
        .iter()
        .filter_map(|id| shape.part_index(*id))
        .collect();
    let meshes = PartMeshes::new(shape);
    let margin = params.overlap_margin_fraction * shape.diagonal();
    for &i in &incoming {
        for j in 0..shape.parts.len() {
            if !incoming.contains(&j) && meshes.deep_overlap(i, j, margin, params.overlap_share) {
                return Some(Rejection::Intersecting);
            }
        }
    }
    if !attached_and_connected(&meshes, params) {
        return Some(Rejection::Disconnected);
    }
    if !fame_geom::stability(shape, &params.stability).stable {
        return Some(Rejection::Unstable);
    }
    None
}

/// Whether the offspring's relation graph is connected when only contacts whose two parts
/// really touch count (the parts come within [`ValidityParams::attach_fraction`] of the
/// diagonal of each other). Placement re-attaches the target's old contacts to the nearest
/// incoming part, which may be far away: such a contact records an intent, not a joint (the
/// authors' `hasDetachedParts` makes the same check with 0.04 of the unit frame).
fn attached_and_connected(meshes: &PartMeshes<'_>, params: &ValidityParams) -> bool {
    let shape = meshes.shape();
    let n = shape.parts.len();
    if n <= 1 {
        return n == 1;
    }
    let tolerance = params.attach_fraction * shape.diagonal();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut checked = HashSet::new();
    for contact in &shape.contacts {
        let (Some(a), Some(b)) = (
            shape.part_index(contact.parts[0]),
            shape.part_index(contact.parts[1]),
        ) else {
            continue;
        };
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra == rb || !checked.insert((a.min(b), a.max(b))) {
            continue;
        }
        if meshes.within(a, b, tolerance) {
            parent[ra] = rb;
        }
    }
    let root = find(&mut parent, 0);
    (1..n).all(|i| find(&mut parent, i) == root)
}
