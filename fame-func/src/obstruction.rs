//! Functional-space obstruction: the free space a sitter, a placed object or a hand needs.
//!
//! The paper (section "Functionality score of partial shapes", constraint iii) requires that
//! "the space needed to perform the function associated to the label is free", using the
//! functional spaces of Hu et al.'s model. Those are not published. FAME-rs learns them from
//! the library, per category and label ([`crate::spaces`], stored in each
//! [`crate::CategoryModel`]), and checks them through [`FunctionalSpaces::check`]. A label
//! whose model has no learned space (too few training shapes with it, or a model of a
//! program's own) falls back to a hand-made box where it has one.
//!
//! **The hand-made boxes.** One axis-aligned box per labelled part from the part's bounding
//! box `b` and the diagonal `D` of the whole shape (+Z up), which keeps the test invariant to
//! translation and uniform scaling:
//!
//! | label | box | why |
//! |---|---|---|
//! | `sitting` | the central 60 % of `b` in x and y, from `b.max.z + 0.01 D` to `b.max.z + 0.25 D` | a sitter's thighs and torso rest above the seat; the back rest and arms stand at its edges, outside the central part |
//! | `placement` | the central 80 % in x and y, from `b.max.z + 0.01 D` to `b.max.z + 0.05 D` | an object placed on a top or a shelf needs a little height; the plank above a shelf is farther away |
//!
//! Other labels get no box: `holding` (a hand grips a drawer pull from the front and a
//! handlebar from above; the part's box does not say which), `leaning` (its free side depends
//! on where the sitter is, not on the back's box), `storage` (the free space is inside the part itself), `hanging` (what
//! hangs below a rail may be another rail of the same rack), and the ground labels
//! (`support`, `rolling`, `rocking`).
//!
//! **Obstruction.** A box is obstructed in a subset when the other parts of the subset,
//! except those with the same label (a cushion on a seat is the same surface), cover more
//! than [`OBSTRUCTED_FRACTION`] of its footprint: the footprint is a 16 x 16 grid, and a cell
//! is covered when a triangle of such a part, clipped to the box and projected down, holds
//! its centre or a vertex of the clipped triangle falls in it (a point of a point set covers
//! the cells under the square of side its part's point spacing about it, when it lies within
//! the box's heights). This catches a lid or a plank
//! over the patch and lets a thin wall through it pass, like the authors' test (a fitted
//! cuboid filling more than half of the box). Coverage is computed once per (box, part), so
//! a subset's verdict is a union of bit masks.

use fame_geom::math::Vector;
use fame_geom::{Aabb, Label, Shape};
use fame_graph::PartSet;
use serde::{Deserialize, Serialize};

use crate::spaces::{self, CellMask, LearnedSpace, Patch};

/// Footprint cells per axis.
const CELLS: usize = 16;
/// Words of a footprint mask.
const WORDS: usize = CELLS * CELLS / 64;
/// A box is obstructed when more than this fraction of its footprint is covered.
pub const OBSTRUCTED_FRACTION: f64 = 0.5;

/// The box rule of a label: `(label, central fraction of x and y kept, gap above the part,
/// height of the box)`, the last two as fractions of the shape diagonal.
const RULES: [(&str, f32, f32, f32); 2] =
    [("sitting", 0.6, 0.01, 0.25), ("placement", 0.8, 0.01, 0.05)];

/// The functional space of a part with `label` and bounding box `part_box` in a shape of
/// diagonal `diagonal` (see the module docs), or `None` for a label without one.
pub fn functional_space(label: &Label, part_box: &Aabb, diagonal: f32) -> Option<Aabb> {
    let &(_, keep, gap, height) = RULES.iter().find(|r| r.0 == label.as_str())?;
    if part_box.is_empty() || diagonal.is_nan() || diagonal <= 0.0 {
        return None;
    }
    let c = part_box.center();
    let half = part_box.extent() * (0.5 * keep);
    let z0 = part_box.max.z + gap * diagonal;
    Some(Aabb::new(
        Vector::new(c.x - half.x, c.y - half.y, z0),
        Vector::new(c.x + half.x, c.y + half.y, z0 + (height - gap) * diagonal),
    ))
}

/// One functional space and the footprint cells each other part covers.
#[derive(Clone, Debug)]
struct Space {
    part: usize,
    label: usize,
    region: Aabb,
    /// `(part, covered cells)` for the parts that cover any.
    covers: Vec<(usize, [u64; WORDS])>,
}

/// A patch's grid and the cells each other part occupies.
#[derive(Clone, Debug)]
struct GridPatch {
    patch: Patch,
    /// `(part, occupied cells)` for the parts that occupy any.
    covers: Vec<(usize, CellMask)>,
}

/// The functional spaces of a shape: its hand-made boxes ([`Self::spaces`]) and the grids of
/// its patches ([`Self::patches`]), with what the other parts cover of each. One per shape;
/// [`Self::check`] then applies a model's learned spaces.
#[derive(Clone, Debug)]
pub struct FunctionalSpaces {
    labels: Vec<Label>,
    spaces: Vec<Space>,
    grids: Vec<GridPatch>,
}

/// Where a space checked by [`SpaceCheck`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SpaceKind {
    /// Learned from the model's own category ([`crate::spaces`]).
    Learned,
    /// Learned over every training shape with the label (the category had too few).
    Pooled,
    /// The hand-made box of the label (no learned space).
    Box,
}

impl SpaceKind {
    /// The obstruction above which a space (or one of its drawn regions) of this kind is
    /// obstructed: [`crate::spaces::OBSTRUCTED_FRACTION`] for a learned space,
    /// [`OBSTRUCTED_FRACTION`] for a box.
    pub fn threshold(self) -> f64 {
        match self {
            SpaceKind::Box => OBSTRUCTED_FRACTION,
            SpaceKind::Learned | SpaceKind::Pooled => spaces::OBSTRUCTED_FRACTION,
        }
    }
}

/// One space of a shape checked against a part subset ([`SpaceCheck::verdicts`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SpaceVerdict {
    /// The label whose function needs the space.
    pub label: Label,
    /// The parts of the patch (indices into `Shape::parts`).
    pub parts: Vec<usize>,
    /// Where the space came from.
    pub kind: SpaceKind,
    /// The obstruction: the blocked fraction of the worst region of a learned space, or the
    /// covered fraction of a box's footprint.
    pub obstruction: f64,
    /// Whether the space is obstructed (the obstruction is above its kind's threshold).
    pub obstructed: bool,
    /// The boxes to draw, in shape coordinates: a learned space's regions (each the box of
    /// its space cells, with its blocked fraction), or the box itself.
    pub boxes: Vec<(Aabb, f64)>,
}

/// What a model checks of a shape's functional spaces: for each patch of one of its labels,
/// the learned space of the label, else the label's box ([`FunctionalSpaces::check`]).
#[derive(Clone, Debug)]
pub struct SpaceCheck<'a> {
    items: Vec<Item<'a>>,
    /// The columns of each learned space checked, prepared once ([`spaces::SpaceColumns`]).
    columns: Vec<spaces::SpaceColumns>,
}

#[derive(Clone, Debug)]
enum Item<'a> {
    /// A hand-made box (index into the boxes).
    Box(usize),
    /// A patch grid (index), its label's learned space and that space's columns (index).
    Grid(usize, &'a LearnedSpace, usize),
}

impl FunctionalSpaces {
    /// The spaces of every labelled part of `shape` with a box rule.
    pub fn new(shape: &Shape) -> Self {
        let boxes: Vec<Aabb> = shape.parts.iter().map(|p| p.aabb()).collect();
        let whole = boxes
            .iter()
            .filter(|b| b.min.is_finite() && b.max.is_finite())
            .fold(Aabb::EMPTY, |a, b| a.union(*b));
        let diagonal = whole.diagonal();
        // A point-set part's spacing, computed once per part when a space first needs it.
        let mut spacing: Vec<Option<f32>> = vec![None; shape.parts.len()];
        let mut labels: Vec<Label> = Vec::new();
        let mut spaces = Vec::new();
        for (a, part) in shape.parts.iter().enumerate() {
            let Some(label) = &part.label else { continue };
            let Some(region) = functional_space(label, &boxes[a], diagonal) else {
                continue;
            };
            let li = match labels.iter().position(|l| l == label) {
                Some(i) => i,
                None => {
                    labels.push(label.clone());
                    labels.len() - 1
                }
            };
            let mut covers = Vec::new();
            for (b, other) in shape.parts.iter().enumerate() {
                if b == a || other.label.as_ref() == Some(label) || !overlaps(&boxes[b], &region) {
                    continue;
                }
                let mut mask = [0u64; WORDS];
                if other.is_point_set() {
                    let half = 0.5 * *spacing[b].get_or_insert_with(|| other.point_spacing());
                    for v in other.mesh.vertices() {
                        cover_square(&region, *v, half, &mut mask);
                    }
                } else {
                    for tri in other.mesh.triangle_corners() {
                        cover_triangle(&region, tri, &mut mask);
                    }
                }
                if mask.iter().any(|w| *w != 0) {
                    covers.push((b, mask));
                }
            }
            spaces.push(Space {
                part: a,
                label: li,
                region,
                covers,
            });
        }
        let grids = spaces::patches(shape)
            .into_iter()
            .map(|patch| GridPatch {
                covers: spaces::occupancy(shape, &patch, &mut spacing),
                patch,
            })
            .collect();
        FunctionalSpaces {
            labels,
            spaces,
            grids,
        }
    }

    /// The patches of the shape ([`crate::spaces::patches`]), in the order [`Self::occupied`]
    /// takes.
    pub fn patches(&self) -> impl Iterator<Item = &Patch> + '_ {
        self.grids.iter().map(|g| &g.patch)
    }

    /// The cells of patch `patch` that the parts of `set` occupy, or `None` when no part of
    /// the patch is in `set` (or there is no such patch).
    pub fn occupied(&self, patch: usize, set: PartSet) -> Option<CellMask> {
        let g = self.grids.get(patch)?;
        if !g.patch.parts.iter().any(|&p| set.contains(p)) {
            return None;
        }
        let mut mask = [0u64; spaces::WORDS];
        for (b, m) in &g.covers {
            if set.contains(*b) {
                for (x, y) in mask.iter_mut().zip(m) {
                    *x |= y;
                }
            }
        }
        Some(mask)
    }

    /// What a model with patch labels `labels` and learned spaces `learned` checks: every
    /// patch of a label in `labels` against the learned space of its label, and where
    /// `learned` has none, the label's hand-made boxes.
    pub fn check<'a>(&self, labels: &[Label], learned: &'a [LearnedSpace]) -> SpaceCheck<'a> {
        let mut items = Vec::new();
        let mut columns = Vec::new();
        for label in labels {
            match learned.iter().find(|s| &s.label == label) {
                Some(space) => {
                    let mut prepared = None;
                    for (k, g) in self.grids.iter().enumerate() {
                        if &g.patch.label == label {
                            let c = *prepared.get_or_insert_with(|| {
                                columns.push(space.columns());
                                columns.len() - 1
                            });
                            items.push(Item::Grid(k, space, c));
                        }
                    }
                }
                None => {
                    for (k, s) in self.spaces.iter().enumerate() {
                        if &self.labels[s.label] == label {
                            items.push(Item::Box(k));
                        }
                    }
                }
            }
        }
        SpaceCheck { items, columns }
    }

    /// The spaces: `(part index, label, box)`.
    pub fn spaces(&self) -> impl Iterator<Item = (usize, &Label, Aabb)> + '_ {
        self.spaces
            .iter()
            .map(|s| (s.part, &self.labels[s.label], s.region))
    }

    /// The fraction of the footprint of space `space` (in [`Self::spaces`] order) covered by
    /// the parts of `set` (`0` when the space's own part is not in `set`).
    pub fn coverage(&self, space: usize, set: PartSet) -> f64 {
        let s = &self.spaces[space];
        if !set.contains(s.part) {
            return 0.0;
        }
        let mut mask = [0u64; WORDS];
        for (b, m) in &s.covers {
            if set.contains(*b) {
                for (x, y) in mask.iter_mut().zip(m) {
                    *x |= y;
                }
            }
        }
        mask.iter().map(|w| w.count_ones()).sum::<u32>() as f64 / (CELLS * CELLS) as f64
    }

    /// Whether a hand-made box of a label in `labels` (every label when `None`) is
    /// obstructed in `set`. Learned spaces are checked through [`Self::check`].
    pub fn is_obstructed(&self, set: PartSet, labels: Option<&[Label]>) -> bool {
        self.spaces.iter().enumerate().any(|(k, s)| {
            labels.is_none_or(|l| l.contains(&self.labels[s.label]))
                && self.coverage(k, set) > OBSTRUCTED_FRACTION
        })
    }
}

impl SpaceCheck<'_> {
    /// Whether any space checked is obstructed in part subset `set` (a space whose patch
    /// has no part in `set` is not checked).
    pub fn is_obstructed(&self, spaces: &FunctionalSpaces, set: PartSet) -> bool {
        self.items.iter().any(|item| match *item {
            Item::Box(k) => spaces.coverage(k, set) > OBSTRUCTED_FRACTION,
            Item::Grid(k, _, c) => spaces.occupied(k, set).is_some_and(|o| {
                self.columns[c]
                    .obstruction(&o)
                    .is_some_and(|f| f > SpaceKind::Learned.threshold())
            }),
        })
    }

    /// Whether nothing is checked.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Every space checked in `set`, with its verdict and the boxes to draw it with.
    pub fn verdicts(&self, spaces: &FunctionalSpaces, set: PartSet) -> Vec<SpaceVerdict> {
        let mut out = Vec::new();
        for item in &self.items {
            match *item {
                Item::Box(k) => {
                    let s = &spaces.spaces[k];
                    if !set.contains(s.part) {
                        continue;
                    }
                    let c = spaces.coverage(k, set);
                    out.push(SpaceVerdict {
                        label: spaces.labels[s.label].clone(),
                        parts: vec![s.part],
                        kind: SpaceKind::Box,
                        obstruction: c,
                        obstructed: c > SpaceKind::Box.threshold(),
                        boxes: vec![(s.region, c)],
                    });
                }
                Item::Grid(k, space, c) => {
                    let Some(occupied) = spaces.occupied(k, set) else {
                        continue;
                    };
                    let g = &spaces.grids[k];
                    let Some(f) = self.columns[c].obstruction(&occupied) else {
                        continue;
                    };
                    let kind = if space.pooled {
                        SpaceKind::Pooled
                    } else {
                        SpaceKind::Learned
                    };
                    out.push(SpaceVerdict {
                        label: g.patch.label.clone(),
                        parts: g.patch.parts.clone(),
                        kind,
                        obstruction: f,
                        obstructed: f > kind.threshold(),
                        boxes: spaces::region_boxes(&g.patch.grid, space, &occupied),
                    });
                }
            }
        }
        out
    }
}

fn overlaps(a: &Aabb, b: &Aabb) -> bool {
    !a.is_empty() && a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

/// Marks the footprint cells of `region` that the horizontal square of half side `half`
/// about `p` overlaps, when `p` is within the region's heights: a point of a point set
/// stands for the patch of surface around it.
fn cover_square(region: &Aabb, p: Vector, half: f32, mask: &mut [u64; WORDS]) {
    if !(p.z >= region.min.z && p.z <= region.max.z) {
        return;
    }
    let ext = region.extent();
    if ext.x.is_nan() || ext.y.is_nan() || ext.x <= 0.0 || ext.y <= 0.0 {
        return;
    }
    let range = |axis: usize| -> Option<(usize, usize)> {
        let lo = (p[axis] - half - region.min[axis]) / ext[axis] * CELLS as f32;
        let hi = (p[axis] + half - region.min[axis]) / ext[axis] * CELLS as f32;
        if !(hi >= 0.0 && lo < CELLS as f32) {
            return None;
        }
        Some(((lo.max(0.0)) as usize, (hi as usize).min(CELLS - 1)))
    };
    let (Some((x0, x1)), Some((y0, y1))) = (range(0), range(1)) else {
        return;
    };
    for cy in y0..=y1 {
        for cx in x0..=x1 {
            let k = cy * CELLS + cx;
            mask[k / 64] |= 1 << (k % 64);
        }
    }
}

/// Marks the footprint cells of `region` covered by triangle `tri` clipped to it.
fn cover_triangle(region: &Aabb, tri: [Vector; 3], mask: &mut [u64; WORDS]) {
    let tb = Aabb::from_points(tri.iter());
    if !overlaps(&tb, region) {
        return;
    }
    let mut poly: Vec<Vector> = tri.to_vec();
    for axis in 0..3 {
        poly = clip(&poly, axis, region.min[axis], true);
        poly = clip(&poly, axis, region.max[axis], false);
        if poly.is_empty() {
            return;
        }
    }
    let ext = region.extent();
    if ext.x.is_nan() || ext.y.is_nan() || ext.x <= 0.0 || ext.y <= 0.0 {
        return;
    }
    let to_cell = |v: f32, axis: usize| -> usize {
        let t = (v - region.min[axis]) / ext[axis] * CELLS as f32;
        if t >= 0.0 {
            (t as usize).min(CELLS - 1)
        } else {
            0
        }
    };
    let mut set = |x: usize, y: usize| {
        let k = y * CELLS + x;
        mask[k / 64] |= 1 << (k % 64);
    };
    for v in &poly {
        set(to_cell(v.x, 0), to_cell(v.y, 1));
    }
    if poly.len() < 3 {
        return;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (CELLS, 0, CELLS, 0);
    for v in &poly {
        let (cx, cy) = (to_cell(v.x, 0), to_cell(v.y, 1));
        x0 = x0.min(cx);
        x1 = x1.max(cx);
        y0 = y0.min(cy);
        y1 = y1.max(cy);
    }
    for cy in y0..=y1 {
        for cx in x0..=x1 {
            let px = region.min.x + (cx as f32 + 0.5) / CELLS as f32 * ext.x;
            let py = region.min.y + (cy as f32 + 0.5) / CELLS as f32 * ext.y;
            if inside_convex(&poly, px, py) {
                set(cx, cy);
            }
        }
    }
}

/// Sutherland-Hodgman: the part of convex polygon `poly` with `v[axis] >= at` (`keep_above`)
/// or `<= at`.
fn clip(poly: &[Vector], axis: usize, at: f32, keep_above: bool) -> Vec<Vector> {
    let inside = |v: &Vector| {
        if keep_above {
            v[axis] >= at
        } else {
            v[axis] <= at
        }
    };
    let mut out = Vec::with_capacity(poly.len() + 2);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        let (ia, ib) = (inside(a), inside(b));
        if ia {
            out.push(*a);
        }
        if ia != ib {
            let t = (at - a[axis]) / (b[axis] - a[axis]);
            let mut p = *a + (*b - *a) * t;
            p[axis] = at;
            out.push(p);
        }
    }
    out
}

/// Whether `(px, py)` is inside the xy projection of convex polygon `poly` (either winding;
/// a degenerate projection holds nothing).
fn inside_convex(poly: &[Vector], px: f32, py: f32) -> bool {
    let (mut pos, mut neg) = (false, false);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        let cross = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
        if cross > 0.0 {
            pos = true;
        } else if cross < 0.0 {
            neg = true;
        }
        if pos && neg {
            return false;
        }
    }
    pos || neg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_a_large_triangle_covers_the_footprint() {
        let region = Aabb::new(Vector::ZERO, Vector::new(1.0, 1.0, 1.0));
        let tri = [
            Vector::new(-5.0, -5.0, 0.5),
            Vector::new(10.0, -5.0, 0.5),
            Vector::new(-5.0, 10.0, 0.5),
        ];
        let mut mask = [0u64; WORDS];
        cover_triangle(&region, tri, &mut mask);
        assert!(mask.iter().all(|w| *w == u64::MAX));
    }

    /// A box seat and, above it, a point-set lid: a grid of points of spacing `step` at
    /// height `z`.
    fn seat_with_point_lid(step: f32, z: f32) -> Shape {
        use fame_geom::{Mesh, Part, PartId, Sample};
        let mut shape = Shape::new("lidded");
        shape.parts.push(fame_geom::testutil::box_part(
            0,
            "seat",
            [0.0, 0.0, 0.4],
            [0.5, 0.5, 0.45],
            Some(Label::SITTING),
        ));
        let n = (0.5 / step).round() as usize + 1;
        let points: Vec<Vector> = (0..n * n)
            .map(|i| Vector::new((i % n) as f32 * step, (i / n) as f32 * step, z))
            .collect();
        let mut lid = Part::new(
            PartId(1),
            "lid",
            Mesh::try_new(points.clone(), vec![]).unwrap(),
        );
        lid.samples = points
            .iter()
            .map(|&position| Sample {
                position,
                normal: Vector::Z,
                triangle: Sample::NO_TRIANGLE,
            })
            .collect();
        shape.parts.push(lid);
        shape
    }

    #[test]
    fn a_point_set_lid_covers_the_seat_however_sparse() {
        for step in [0.01, 0.05, 0.1] {
            let spaces = FunctionalSpaces::new(&seat_with_point_lid(step, 0.5));
            let both = PartSet::from_indices([0, 1]);
            assert_eq!(spaces.coverage(0, both), 1.0, "step {step}");
            assert!(spaces.is_obstructed(both, None));
            assert_eq!(spaces.coverage(0, PartSet::single(0)), 0.0);
        }
        // Above the space (the shape's diagonal is about 1.2: the space ends near 0.75).
        let spaces = FunctionalSpaces::new(&seat_with_point_lid(0.05, 1.0));
        assert_eq!(spaces.coverage(0, PartSet::from_indices([0, 1])), 0.0);
    }

    #[test]
    fn a_vertical_wall_covers_one_line_of_cells_at_most() {
        let region = Aabb::new(Vector::ZERO, Vector::new(1.0, 1.0, 1.0));
        let tri = [
            Vector::new(0.5, -1.0, -1.0),
            Vector::new(0.5, 3.0, -1.0),
            Vector::new(0.5, -1.0, 3.0),
        ];
        let mut mask = [0u64; WORDS];
        cover_triangle(&region, tri, &mut mask);
        let n: u32 = mask.iter().map(|w| w.count_ones()).sum();
        assert!(n <= CELLS as u32, "{n}");
    }
}
