//! Functional spaces learned from the library: which space around a patch stays empty in the
//! real shapes of a category.
//!
//! The paper's third partial-matching constraint asks that "the space needed to perform the
//! function associated to the label is free", with the functional spaces of Hu et al.'s
//! model, which learned them from interaction data that is not published. FAME-rs learns
//! them from the library instead: in a real shape, the space a function needs is empty.
//!
//! **Patches.** A patch is a functional unit: the parts of one label that touch one another
//! (by the shape's contacts), such as a seat with its cushion, the walls of a box, or a
//! stack of drawers. Every label but `support` and `rocking` has spaces (legs and frames
//! carry the rest, and their function is checked by the stability test).
//!
//! **The patch's grid** ([`PatchGrid`]). Around the patch's bounding box `b` (each side at
//! least a tenth of the patch's size `s`, the median of `b`'s extents), in the patch's own
//! frame:
//!
//! - `w` is the shape's up axis (+Z);
//! - `u` is the shape axis (±X or ±Y) that points from the centre of the shape's bounding
//!   box to the centre of the patch, seen from above ("outward"; a patch within 2 % of the
//!   shape's horizontal size of the centre takes the canonical front, −Y);
//! - `v = w × u`.
//!
//! Each axis is cut into [`INNER`] cells across `b` and [`OUTER`] cells beyond each side, to
//! a depth of [`SLAB_DEPTH`] `s`. The grid keeps the [`INNER`]³ cells inside `b` and the six
//! slabs of cells beyond its faces ([`CELLS`] = 1,280 cells in all; edge and corner cells
//! are left out). Every cell is relative to the patch, so the grid transfers to any size and to
//! any proportion of the patch. A cell is *occupied* when a triangle of a part outside the
//! patch meets it (the cell shrunk by 1 % of its size on each side, so that a part merely
//! touching a face does not count; a point of a point set meets it when it lies within half
//! its part's point spacing).
//!
//! **Where a function acts** ([`regions`]). A label's space is looked for only on the side
//! of the patch its function faces: above a seat or a top, in front of a back rest, inside
//! and at the opening of a container, around a wheel, below a rail. Everything else about
//! the space, how far it reaches and which part of the face it covers, is learned. Without
//! this, the space would take in every region that happens to be empty in most real
//! shapes, the sides of a table top say, and a real table with rails beside its top would be
//! judged obstructed.
//!
//! **Learning** ([`learn`]). For a category and a label, every training patch of that label
//! gives the cells that are empty. A cell's *free fraction* is the share of the training
//! patches in which it is empty. The functional space is the set of cells of the label's
//! regions whose free fraction is at least [`FREE_FRACTION`] (90 %). A (category, label)
//! with fewer than [`MIN_SHAPES`] training shapes takes the space pooled over every training
//! shape with the label ([`LearnedSpace::pooled`]), and a label with fewer in all the library
//! has none (the hand-made boxes of [`crate::obstruction`] stand in for `sitting` and
//! `placement`). So does a space whose regions all have fewer than [`MIN_COLUMNS`] space
//! columns: no part of it stays free in nearly all the shapes (in front of a sofa's back rest
//! lie its seat cushions and pillows).
//!
//! **Obstruction** ([`obstruction`]). The grid's seven regions (the inside and the six
//! slabs) are each seen as [`INNER`] × [`INNER`] columns: along `w` inside, away from the
//! face in a slab. A column is part of the space when one of its cells is, and blocked when
//! one of its space cells is occupied. A column weighs as its surest space cell: from nearly
//! 0 at a free fraction of 90 % to 1 when no training patch fills it. A region with at least
//! [`MIN_COLUMNS`] space columns scores the blocked share of their weight; the patch's
//! obstruction is the largest region score, and the space is obstructed above
//! [`OBSTRUCTED_FRACTION`]. So a board across a seat, at
//! whatever height within the space, blocks every column above the seat; a thin wall through
//! the space blocks one row of columns, and passes.

use fame_geom::math::Vector;
use fame_geom::{Aabb, Label, Part, Shape};
use serde::{Deserialize, Serialize};

/// Cells across the patch's box, per axis.
pub const INNER: usize = 8;
/// Cells beyond each face, per axis.
pub const OUTER: usize = 2;
/// Cells per axis of the full grid.
const AXIS: usize = INNER + 2 * OUTER;
/// How far the slabs reach beyond the patch's box, as a fraction of the patch's size.
pub const SLAB_DEPTH: f32 = 0.5;
/// A side of the patch's box is at least this fraction of the patch's size.
pub const MIN_THICKNESS: f32 = 0.1;
/// Cells of a grid: the inside and six slabs.
pub const CELLS: usize = INNER * INNER * INNER + 6 * INNER * INNER * OUTER;
/// Words of a [`CellMask`].
pub const WORDS: usize = CELLS.div_ceil(64);
/// A cell is in a learned space when it is empty in at least this share of the training
/// shapes.
pub const FREE_FRACTION: f64 = 0.9;
/// A (category, label) needs this many training shapes with the label for a space of its
/// own (else it takes the pooled space).
pub const MIN_SHAPES: usize = 5;
/// A region counts when at least this many of its columns are in the space (half).
pub const MIN_COLUMNS: usize = INNER * INNER / 4;
/// A space is obstructed when more than this share of a region's space columns is
/// blocked (by weight, [`region_scores`]). A third: the hand-made boxes
/// ([`crate::obstruction`]) are obstructed when half of the central 60 % of a face is
/// covered, about a fifth of the face, and a learned space spans the whole face, its
/// surest cells in the middle.
pub const OBSTRUCTED_FRACTION: f64 = 1.0 / 3.0;
/// How much each cell shrinks on each side before a triangle is tested against it, as a
/// fraction of its size.
const SHRINK: f32 = 0.01;

/// One bit per cell of a patch grid, in the order of [`cell_index`].
pub type CellMask = [u64; WORDS];

/// A patch's label and the cells the rest of its shape occupies ([`shape_occupancy`]).
pub type PatchOccupancy = (Label, CellMask);

/// A training shape as [`learn_spaces`] sees it: its category (`None` for a shape left out)
/// and its patches.
pub type TrainingPatches<'a> = (Option<&'a str>, &'a [PatchOccupancy]);

/// The regions of the grid, in [`cell_index`] order: the inside of the patch's box, then the
/// slabs beyond its faces.
pub const REGIONS: [&str; 7] = ["inside", "-u", "+u", "-v", "+v", "-w", "+w"];

/// The regions (indices into [`REGIONS`]) where the function of `label` acts, the side of
/// the patch its function faces; the space is learned within them. `None` for a label with
/// no functional space (`support`, whose legs and frames carry the rest and are checked by
/// the stability test, and `rocking`).
///
/// | label | regions | why |
/// |---|---|---|
/// | `sitting`, `placement` | +w | a sitter and a placed object rest on top |
/// | `leaning` | −u | a back rest is leant on from the inside of the shape (`u` points outward) |
/// | `holding` | +u, +w | a hand grips a handle from outside and rests on an arm rest from above |
/// | `hanging` | −w | what hangs from a rail or a hook hangs below it |
/// | `rolling` | ±u, ±v | a wheel turns free of what is beside it |
/// | `storage` | inside, +u, +w | a container holds things inside and is opened from the top or the front |
/// | any other label | the six slabs | |
pub fn regions(label: &Label) -> Option<&'static [usize]> {
    Some(match label.as_str() {
        "support" | "rocking" => return None,
        "sitting" | "placement" => &[6],
        "leaning" => &[1],
        "holding" => &[2, 6],
        "hanging" => &[5],
        "rolling" => &[1, 2, 3, 4],
        "storage" => &[0, 2, 6],
        _ => &[1, 2, 3, 4, 5, 6],
    })
}

/// The cells of region `r` ([`REGIONS`]), as a range of cell indices.
pub fn region_cells(r: usize) -> std::ops::Range<usize> {
    let inside = INNER * INNER * INNER;
    let slab = INNER * INNER * OUTER;
    if r == 0 {
        0..inside
    } else {
        inside + (r - 1) * slab..inside + r * slab
    }
}

/// Whether patches of `label` have a functional space ([`regions`]).
pub fn has_space(label: &Label) -> bool {
    regions(label).is_some()
}

/// The cell of grid coordinates `i` (per patch axis `u`, `v`, `w`: `0..OUTER` before the
/// box, then [`INNER`] inside, then [`OUTER`] beyond), or `None` for an edge or corner cell.
///
/// Inside cells come first, `(u * INNER + v) * INNER + w`; then the slabs, in the order
/// −u, +u, −v, +v, −w, +w, each `depth * INNER² + p * INNER + q` with depth 0 next to the
/// face and `(p, q)` the other two axes in order.
pub fn cell_index(i: [usize; 3]) -> Option<usize> {
    let outside = |k: usize| !(OUTER..OUTER + INNER).contains(&k);
    let mut axis = None;
    for (a, &k) in i.iter().enumerate() {
        if outside(k) {
            if axis.is_some() {
                return None;
            }
            axis = Some(a);
        }
    }
    let inner = |k: usize| k - OUTER;
    let Some(a) = axis else {
        return Some((inner(i[0]) * INNER + inner(i[1])) * INNER + inner(i[2]));
    };
    let k = i[a];
    let (side, depth) = if k < OUTER {
        (0, OUTER - 1 - k)
    } else {
        (1, k - OUTER - INNER)
    };
    let (p, q) = match a {
        0 => (i[1], i[2]),
        1 => (i[0], i[2]),
        _ => (i[0], i[1]),
    };
    Some(
        INNER * INNER * INNER
            + ((a * 2 + side) * OUTER + depth) * INNER * INNER
            + inner(p) * INNER
            + inner(q),
    )
}

/// The masks of the columns of every region: 7 regions × [`INNER`]² columns.
fn columns() -> &'static [[CellMask; INNER * INNER]; 7] {
    static COLUMNS: std::sync::OnceLock<[[CellMask; INNER * INNER]; 7]> =
        std::sync::OnceLock::new();
    COLUMNS.get_or_init(|| {
        let mut cols = [[[0u64; WORDS]; INNER * INNER]; 7];
        let mut set = |r: usize, c: usize, cell: usize| cols[r][c][cell / 64] |= 1 << (cell % 64);
        for a in 0..INNER {
            for b in 0..INNER {
                for w in 0..INNER {
                    set(0, a * INNER + b, (a * INNER + b) * INNER + w);
                }
            }
        }
        for slab in 0..6 {
            for depth in 0..OUTER {
                for pq in 0..INNER * INNER {
                    let cell = INNER * INNER * INNER + (slab * OUTER + depth) * INNER * INNER + pq;
                    set(1 + slab, pq, cell);
                }
            }
        }
        cols
    })
}

/// The weight of a space cell of free share `free` (thousandths): how sure the training
/// shapes are that it stays empty, from nearly 0 at [`FREE_FRACTION`] to 1 when no training
/// patch occupies it.
fn cell_weight(free: u16) -> f64 {
    let at = FREE_FRACTION * 1000.0;
    ((f64::from(free) - at + 1.0) / (1001.0 - at)).clamp(0.0, 1.0)
}

/// The blocked share of each region ([`REGIONS`]) of a patch whose learned space is `space`
/// (its cells' free shares `free`, or every cell sure when `None`) and whose occupied cells
/// are `occupied`: `None` for a region with fewer than [`MIN_COLUMNS`] space columns. A
/// column weighs as its surest space cell (from nearly 0 at a free share of
/// [`FREE_FRACTION`] to 1 when no training patch fills it), so that a cell that some real
/// shapes fill counts less than one that none does.
pub fn region_scores(
    space: &CellMask,
    free: Option<&[u16]>,
    occupied: &CellMask,
) -> [Option<f64>; 7] {
    SpaceColumns::new(space, free).region_scores(occupied)
}

/// A space's columns prepared for testing many occupancies ([`region_scores`] without
/// redoing the per-cell work): per region that counts, its space columns, each the words of
/// its space cells and its weight.
#[derive(Clone, Debug, PartialEq)]
pub struct SpaceColumns {
    /// The regions that count.
    regions: Vec<RegionColumns>,
    /// `(word, space bits)` of every column, in order.
    words: Vec<(usize, u64)>,
}

/// A region of a [`SpaceColumns`].
#[derive(Clone, Debug, PartialEq)]
struct RegionColumns {
    /// Its index in [`REGIONS`].
    region: usize,
    /// The total weight of its space columns.
    total: f64,
    /// Each space column: its weight and its range of [`SpaceColumns::words`].
    columns: Vec<(f64, std::ops::Range<usize>)>,
}

impl SpaceColumns {
    /// The columns of the space `space` whose cells have free shares `free` (every cell sure
    /// when `None`).
    pub fn new(space: &CellMask, free: Option<&[u16]>) -> Self {
        let mut regions = Vec::new();
        let mut words = Vec::new();
        for (r, region) in columns().iter().enumerate() {
            let start = words.len();
            let mut cols = Vec::new();
            let mut total = 0.0f64;
            for col in region {
                let first = words.len();
                let mut weight: Option<f64> = None;
                for k in 0..WORDS {
                    let bits = col[k] & space[k];
                    if bits == 0 {
                        continue;
                    }
                    words.push((k, bits));
                    let mut s = bits;
                    while s != 0 {
                        let cell = k * 64 + s.trailing_zeros() as usize;
                        s &= s - 1;
                        let w = free.map_or(1.0, |f| cell_weight(f[cell]));
                        weight = Some(weight.map_or(w, |x: f64| x.max(w)));
                    }
                }
                if let Some(w) = weight {
                    total += w;
                    cols.push((w, first..words.len()));
                }
            }
            if cols.len() >= MIN_COLUMNS && total > 0.0 {
                regions.push(RegionColumns {
                    region: r,
                    total,
                    columns: cols,
                });
            } else {
                words.truncate(start);
            }
        }
        SpaceColumns { regions, words }
    }

    /// The blocked share of each region when `occupied` cells are occupied ([`region_scores`]).
    pub fn region_scores(&self, occupied: &CellMask) -> [Option<f64>; 7] {
        let mut out = [None; 7];
        for r in &self.regions {
            let mut blocked = 0.0f64;
            for (w, words) in &r.columns {
                if self.words[words.clone()]
                    .iter()
                    .any(|&(k, bits)| bits & occupied[k] != 0)
                {
                    blocked += w;
                }
            }
            out[r.region] = Some(blocked / r.total);
        }
        out
    }

    /// The largest blocked share over the regions that count, or `None` when none does
    /// ([`obstruction`]).
    pub fn obstruction(&self, occupied: &CellMask) -> Option<f64> {
        self.region_scores(occupied)
            .into_iter()
            .flatten()
            .reduce(f64::max)
    }
}

/// The obstruction of a patch whose learned space is `space` (free shares `free`, see
/// [`region_scores`]) and whose occupied cells are `occupied` (see the module docs): the
/// largest blocked share over the regions with at least [`MIN_COLUMNS`] space columns, or
/// `None` when no region has that many (the space says nothing).
pub fn obstruction(space: &CellMask, free: Option<&[u16]>, occupied: &CellMask) -> Option<f64> {
    SpaceColumns::new(space, free).obstruction(occupied)
}

/// The regions of a patch's learned space to draw: for each region that counts, the box of
/// its space cells in shape coordinates and its blocked fraction ([`region_scores`]).
pub fn region_boxes(
    grid: &PatchGrid,
    space: &LearnedSpace,
    occupied: &CellMask,
) -> Vec<(Aabb, f64)> {
    let scores = region_scores(&space.cells, Some(&space.free), occupied);
    let space = &space.cells;
    let mut boxes = [Aabb::EMPTY; 7];
    for x in 0..AXIS {
        for y in 0..AXIS {
            for z in 0..AXIS {
                let Some(c) = cell_index(grid.frame([x, y, z])) else {
                    continue;
                };
                if space[c / 64] & (1 << (c % 64)) == 0 {
                    continue;
                }
                let r = (0..7).find(|&r| region_cells(r).contains(&c)).unwrap_or(0);
                boxes[r] = boxes[r].union(grid.cell_box([x, y, z]));
            }
        }
    }
    scores
        .iter()
        .zip(boxes)
        .filter_map(|(s, b)| Some((b, (*s)?)))
        .filter(|(b, _)| !b.is_empty())
        .collect()
}

/// The cells of a learned space, the union of its regions' space columns that count.
pub fn cell_count(mask: &CellMask) -> u32 {
    mask.iter().map(|w| w.count_ones()).sum()
}

/// The grid of a patch (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchGrid {
    /// The patch's box, each side at least [`MIN_THICKNESS`] of its size.
    pub bounds: Aabb,
    /// The patch's size: the median of its box's extents.
    pub size: f32,
    /// The cell boundaries along the shape's x, y and z axes.
    edges: [[f32; AXIS + 1]; 3],
    /// The shape axis of `u` and whether it points along the axis (`true`) or against it.
    u: (usize, bool),
}

impl PatchGrid {
    /// The grid of a patch with bounding box `patch` in a shape with bounding box `shape`,
    /// or `None` when the patch's box is empty or not finite.
    pub fn new(patch: Aabb, shape: Aabb) -> Option<Self> {
        if patch.is_empty() || !patch.min.is_finite() || !patch.max.is_finite() {
            return None;
        }
        let e = patch.extent();
        let mut sorted = [e.x, e.y, e.z];
        sorted.sort_by(f32::total_cmp);
        let size = if sorted[1] > 0.0 {
            sorted[1]
        } else {
            sorted[2]
        };
        if size.is_nan() || size <= 0.0 {
            return None;
        }
        let c = patch.center();
        let half = (e * 0.5).max(Vector::splat(0.5 * MIN_THICKNESS * size));
        let bounds = Aabb::new(c - half, c + half);
        let depth = SLAB_DEPTH * size / OUTER as f32;
        let mut edges = [[0.0; AXIS + 1]; 3];
        for (a, row) in edges.iter_mut().enumerate() {
            let (lo, hi) = (bounds.min[a], bounds.max[a]);
            for (k, x) in row.iter_mut().enumerate() {
                *x = if k <= OUTER {
                    lo - (OUTER - k) as f32 * depth
                } else if k <= OUTER + INNER {
                    lo + (hi - lo) * (k - OUTER) as f32 / INNER as f32
                } else {
                    hi + (k - OUTER - INNER) as f32 * depth
                };
            }
        }
        let offset = c - shape.center();
        let horizontal = shape.extent().x.hypot(shape.extent().y);
        let u = if offset.x.abs().max(offset.y.abs()) <= 0.02 * horizontal
            || !offset.x.is_finite()
            || !offset.y.is_finite()
        {
            (1, false)
        } else if offset.x.abs() >= offset.y.abs() {
            (0, offset.x >= 0.0)
        } else {
            (1, offset.y >= 0.0)
        };
        Some(PatchGrid {
            bounds,
            size,
            edges,
            u,
        })
    }

    /// The box the grid covers, slabs included.
    pub fn extent(&self) -> Aabb {
        Aabb::new(
            Vector::new(self.edges[0][0], self.edges[1][0], self.edges[2][0]),
            Vector::new(
                self.edges[0][AXIS],
                self.edges[1][AXIS],
                self.edges[2][AXIS],
            ),
        )
    }

    /// The patch axis `u` as a unit vector of the shape's frame.
    pub fn u_axis(&self) -> Vector {
        let mut v = Vector::ZERO;
        v[self.u.0] = if self.u.1 { 1.0 } else { -1.0 };
        v
    }

    /// The patch coordinates `(u, v, w)` of shape cell `(x, y, z)`.
    fn frame(&self, s: [usize; 3]) -> [usize; 3] {
        let flip = |k: usize, along: bool| if along { k } else { AXIS - 1 - k };
        // v = w × u: u = +x gives v = +y, u = +y gives v = −x.
        let (iu, iv) = match self.u {
            (0, along) => (flip(s[0], along), flip(s[1], along)),
            (_, along) => (flip(s[1], along), flip(s[0], !along)),
        };
        [iu, iv, s[2]]
    }

    /// The box of shape cell `(x, y, z)`.
    fn cell_box(&self, s: [usize; 3]) -> Aabb {
        Aabb::new(
            Vector::new(
                self.edges[0][s[0]],
                self.edges[1][s[1]],
                self.edges[2][s[2]],
            ),
            Vector::new(
                self.edges[0][s[0] + 1],
                self.edges[1][s[1] + 1],
                self.edges[2][s[2] + 1],
            ),
        )
    }

    /// The box in shape coordinates of cell `cell` ([`cell_index`] order).
    pub fn cell(&self, cell: usize) -> Option<Aabb> {
        for x in 0..AXIS {
            for y in 0..AXIS {
                for z in 0..AXIS {
                    if cell_index(self.frame([x, y, z])) == Some(cell) {
                        return Some(self.cell_box([x, y, z]));
                    }
                }
            }
        }
        None
    }

    /// The range of cells along shape axis `a` that `[lo, hi]` meets.
    fn range(&self, a: usize, lo: f32, hi: f32) -> Option<(usize, usize)> {
        let e = &self.edges[a];
        if !(hi >= e[0] && lo <= e[AXIS]) {
            return None;
        }
        let first = e[1..AXIS].partition_point(|&x| x < lo);
        let last = e[1..AXIS].partition_point(|&x| x <= hi);
        Some((first, last.min(AXIS - 1)))
    }

    /// Marks in `mask` the cells that `part` occupies (see the module docs); `spacing` is
    /// the part's point spacing when it is a point set.
    pub fn occupy(&self, part: &Part, spacing: Option<f32>, mask: &mut CellMask) {
        let extent = self.extent();
        let mark = |s: [usize; 3], mask: &mut CellMask| -> Option<Aabb> {
            let cell = cell_index(self.frame(s))?;
            if mask[cell / 64] & (1 << (cell % 64)) != 0 {
                return None;
            }
            let b = self.cell_box(s);
            let shrink = b.extent() * SHRINK;
            Some(Aabb::new(b.min + shrink, b.max - shrink))
        };
        let set = |s: [usize; 3], mask: &mut CellMask| {
            if let Some(cell) = cell_index(self.frame(s)) {
                mask[cell / 64] |= 1 << (cell % 64);
            }
        };
        if let Some(spacing) = spacing {
            let half = 0.5 * spacing;
            for p in part.mesh.vertices() {
                let (lo, hi) = (*p - Vector::splat(half), *p + Vector::splat(half));
                let (Some(rx), Some(ry), Some(rz)) = (
                    self.range(0, lo.x, hi.x),
                    self.range(1, lo.y, hi.y),
                    self.range(2, lo.z, hi.z),
                ) else {
                    continue;
                };
                for x in rx.0..=rx.1 {
                    for y in ry.0..=ry.1 {
                        for z in rz.0..=rz.1 {
                            if let Some(b) = mark([x, y, z], mask) {
                                let grown = Aabb::new(
                                    b.min - Vector::splat(half),
                                    b.max + Vector::splat(half),
                                );
                                if grown.contains(*p) {
                                    set([x, y, z], mask);
                                }
                            }
                        }
                    }
                }
            }
            return;
        }
        for tri in part.mesh.triangle_corners() {
            let tb = Aabb::from_points(tri.iter());
            if !(tb.min.cmple(extent.max).all() && extent.min.cmple(tb.max).all()) {
                continue;
            }
            let (Some(rx), Some(ry), Some(rz)) = (
                self.range(0, tb.min.x, tb.max.x),
                self.range(1, tb.min.y, tb.max.y),
                self.range(2, tb.min.z, tb.max.z),
            ) else {
                continue;
            };
            for x in rx.0..=rx.1 {
                for y in ry.0..=ry.1 {
                    for z in rz.0..=rz.1 {
                        if let Some(b) = mark([x, y, z], mask)
                            && triangle_meets_box(&tri, &b)
                        {
                            set([x, y, z], mask);
                        }
                    }
                }
            }
        }
    }
}

/// Whether triangle `tri` meets box `b` (the separating-axis test: the box's three axes,
/// the triangle's normal and the nine edge cross products).
pub fn triangle_meets_box(tri: &[Vector; 3], b: &Aabb) -> bool {
    let c = b.center();
    let h = b.extent() * 0.5;
    let v = [tri[0] - c, tri[1] - c, tri[2] - c];
    for a in 0..3 {
        let lo = v[0][a].min(v[1][a]).min(v[2][a]);
        let hi = v[0][a].max(v[1][a]).max(v[2][a]);
        if lo > h[a] || hi < -h[a] {
            return false;
        }
    }
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated = |axis: Vector| -> bool {
        if axis.length_squared() <= f32::EPSILON * 1e-6 {
            return false;
        }
        let p = [axis.dot(v[0]), axis.dot(v[1]), axis.dot(v[2])];
        let r = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
        p[0].min(p[1]).min(p[2]) > r || p[0].max(p[1]).max(p[2]) < -r
    };
    if separated(edges[0].cross(edges[1])) {
        return false;
    }
    for e in &edges {
        for a in [Vector::X, Vector::Y, Vector::Z] {
            if separated(a.cross(*e)) {
                return false;
            }
        }
    }
    true
}

/// A functional unit of a shape: the touching parts of one label (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// The label.
    pub label: Label,
    /// Its parts (indices into `Shape::parts`), ascending.
    pub parts: Vec<usize>,
    /// Its grid.
    pub grid: PatchGrid,
}

/// The patches of `shape` whose labels have spaces ([`has_space`]), ordered by their first
/// part.
pub fn patches(shape: &Shape) -> Vec<Patch> {
    let n = shape.parts.len();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for c in &shape.contacts {
        let (Some(a), Some(b)) = (shape.part_index(c.parts[0]), shape.part_index(c.parts[1]))
        else {
            continue;
        };
        if a != b && shape.parts[a].label.is_some() && shape.parts[a].label == shape.parts[b].label
        {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            root[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut units: Vec<(Label, Vec<usize>)> = Vec::new();
    let mut unit_of: Vec<Option<usize>> = vec![None; n];
    for i in 0..n {
        let Some(label) = &shape.parts[i].label else {
            continue;
        };
        if !has_space(label) {
            continue;
        }
        let r = find(&mut root, i);
        match unit_of[r] {
            Some(u) => units[u].1.push(i),
            None => {
                unit_of[r] = Some(units.len());
                units.push((label.clone(), vec![i]));
            }
        }
    }
    let whole = shape.aabb();
    units
        .into_iter()
        .filter_map(|(label, parts)| {
            let b = parts
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(shape.parts[i].aabb()));
            Some(Patch {
                label,
                grid: PatchGrid::new(b, whole)?,
                parts,
            })
        })
        .collect()
}

/// The cells of `patch` that each other part of `shape` occupies: `(part, mask)` for the
/// parts that occupy any. `spacing` gives a point-set part's point spacing (computed when
/// first needed).
pub fn occupancy(
    shape: &Shape,
    patch: &Patch,
    spacing: &mut [Option<f32>],
) -> Vec<(usize, CellMask)> {
    let extent = patch.grid.extent();
    let mut out = Vec::new();
    for (b, part) in shape.parts.iter().enumerate() {
        if patch.parts.contains(&b) {
            continue;
        }
        let pb = part.aabb();
        if pb.is_empty() || !(pb.min.cmple(extent.max).all() && extent.min.cmple(pb.max).all()) {
            continue;
        }
        let s = part
            .is_point_set()
            .then(|| *spacing[b].get_or_insert_with(|| part.point_spacing()));
        let mut mask = [0u64; WORDS];
        patch.grid.occupy(part, s, &mut mask);
        if mask.iter().any(|w| *w != 0) {
            out.push((b, mask));
        }
    }
    out
}

/// The occupied cells of every patch of `shape` by the whole rest of the shape: what
/// [`learn`] learns from, `(label, occupied cells)` per patch.
pub fn shape_occupancy(shape: &Shape) -> Vec<PatchOccupancy> {
    let mut spacing = vec![None; shape.parts.len()];
    patches(shape)
        .into_iter()
        .map(|p| {
            let mut m = [0u64; WORDS];
            for (_, o) in occupancy(shape, &p, &mut spacing) {
                for (a, b) in m.iter_mut().zip(o) {
                    *a |= b;
                }
            }
            (p.label, m)
        })
        .collect()
}

/// A functional space learned for a label (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct LearnedSpace {
    /// The label.
    pub label: Label,
    /// Training shapes with a patch of the label.
    pub shapes: usize,
    /// Their patches of the label.
    pub patches: usize,
    /// Whether the space was pooled over every training shape with the label, the category
    /// having fewer than [`MIN_SHAPES`].
    pub pooled: bool,
    /// Per cell ([`cell_index`] order), the share of the training patches in which it is
    /// empty, in thousandths (rounded to the nearest).
    pub free: Vec<u16>,
    /// The cells whose free share is at least [`FREE_FRACTION`]: the space.
    pub cells: CellMask,
}

impl LearnedSpace {
    /// Checks the sizes and values: [`CELLS`] free shares in `[0, 1]` and the cells that
    /// follow from them.
    pub(crate) fn check(&self) -> std::result::Result<(), String> {
        if self.free.len() != CELLS {
            return Err(format!(
                "space of {:?}: free has {} values, not {CELLS}",
                self.label.as_str(),
                self.free.len()
            ));
        }
        if self.free.iter().any(|f| *f > 1000) {
            return Err(format!(
                "space of {:?}: free values must be thousandths, at most 1000",
                self.label.as_str()
            ));
        }
        if self.cells != cells_of(&self.label, &self.free) {
            return Err(format!(
                "space of {:?}: cells do not follow from free",
                self.label.as_str()
            ));
        }
        Ok(())
    }

    /// The obstruction of a patch of this space's label whose occupied cells are
    /// `occupied` ([`obstruction`]).
    pub fn obstruction(&self, occupied: &CellMask) -> Option<f64> {
        self.columns().obstruction(occupied)
    }

    /// Its columns, prepared to test many occupancies ([`SpaceColumns`]).
    pub fn columns(&self) -> SpaceColumns {
        SpaceColumns::new(&self.cells, Some(&self.free))
    }
}

/// The cells of a space of `label` with free shares `free`: those of its regions that are
/// free in at least [`FREE_FRACTION`] of the training patches.
fn cells_of(label: &Label, free: &[u16]) -> CellMask {
    let mut m = [0u64; WORDS];
    for &r in regions(label).unwrap_or(&[]) {
        for i in region_cells(r) {
            if free
                .get(i)
                .is_some_and(|f| f64::from(*f) >= FREE_FRACTION * 1000.0)
            {
                m[i / 64] |= 1 << (i % 64);
            }
        }
    }
    m
}

/// Learns the space of `label` from training shapes' patches: `shapes` gives, per shape,
/// the occupied cells of its patches of every label ([`shape_occupancy`]). `None` when
/// fewer than `min_shapes` shapes have a patch of the label, or when the space has no
/// region of [`MIN_COLUMNS`] columns.
pub fn learn<'a>(
    label: &Label,
    shapes: impl IntoIterator<Item = &'a [(Label, CellMask)]>,
    min_shapes: usize,
    pooled: bool,
) -> Option<LearnedSpace> {
    let mut free = vec![0.0f64; CELLS];
    let (mut n_shapes, mut n_patches) = (0usize, 0usize);
    for patches in shapes {
        let own: Vec<&CellMask> = patches
            .iter()
            .filter(|(l, _)| l == label)
            .map(|(_, m)| m)
            .collect();
        if own.is_empty() {
            continue;
        }
        n_shapes += 1;
        n_patches += own.len();
        for m in own {
            for (i, f) in free.iter_mut().enumerate() {
                if m[i / 64] & (1 << (i % 64)) == 0 {
                    *f += 1.0;
                }
            }
        }
    }
    if n_shapes < min_shapes.max(1) {
        return None;
    }
    let free: Vec<u16> = free
        .iter()
        .map(|f| (1000.0 * f / n_patches as f64).round() as u16)
        .collect();
    let cells = cells_of(label, &free);
    obstruction(&cells, None, &[0; WORDS])?;
    Some(LearnedSpace {
        label: label.clone(),
        shapes: n_shapes,
        patches: n_patches,
        pooled,
        free,
        cells,
    })
}

/// The functional spaces of a model of category `category` with patch labels `labels`
/// (see the module docs): per label with a space, learned from the category's own shapes
/// when at least [`MIN_SHAPES`] of them have the label, else pooled over every shape. `shapes`
/// gives each training shape's category (`None` for a shape left out) and its patches'
/// occupied cells ([`shape_occupancy`]).
pub fn learn_spaces(
    category: &str,
    labels: &[Label],
    shapes: &[TrainingPatches<'_>],
) -> Vec<LearnedSpace> {
    let members: Vec<&[PatchOccupancy]> = shapes
        .iter()
        .filter(|(c, _)| *c == Some(category))
        .map(|(_, o)| *o)
        .collect();
    let all: Vec<&[PatchOccupancy]> = shapes
        .iter()
        .filter(|(c, _)| c.is_some())
        .map(|(_, o)| *o)
        .collect();
    let mut out = Vec::new();
    for label in labels.iter().filter(|l| has_space(l)) {
        let with = members
            .iter()
            .filter(|o| o.iter().any(|(l, _)| l == label))
            .count();
        let space = if with >= MIN_SHAPES {
            learn(label, members.iter().copied(), MIN_SHAPES, false)
        } else {
            learn(label, all.iter().copied(), MIN_SHAPES, true)
        };
        out.extend(space);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_indices_are_a_bijection_onto_the_cells() {
        let mut seen = vec![false; CELLS];
        for x in 0..AXIS {
            for y in 0..AXIS {
                for z in 0..AXIS {
                    if let Some(c) = cell_index([x, y, z]) {
                        assert!(!seen[c], "{x} {y} {z}");
                        seen[c] = true;
                    }
                }
            }
        }
        assert!(seen.iter().all(|s| *s));
        let cols = columns();
        let mut union = [0u64; WORDS];
        for r in cols {
            for c in r {
                for (a, b) in union.iter_mut().zip(c) {
                    assert_eq!(*a & b, 0);
                    *a |= b;
                }
            }
        }
        assert_eq!(cell_count(&union), CELLS as u32);
    }

    #[test]
    fn the_separating_axis_test_meets_what_it_should() {
        let b = Aabb::new(Vector::ZERO, Vector::ONE);
        let inside = [
            Vector::splat(0.2),
            Vector::new(0.8, 0.2, 0.2),
            Vector::splat(0.5),
        ];
        assert!(triangle_meets_box(&inside, &b));
        // A large triangle through the box, no vertex inside.
        let through = [
            Vector::new(-5.0, -5.0, 0.5),
            Vector::new(10.0, -5.0, 0.5),
            Vector::new(-5.0, 10.0, 0.5),
        ];
        assert!(triangle_meets_box(&through, &b));
        // Beside the box's corner: its bounding box meets the box but the plane does not.
        let corner = [
            Vector::new(1.5, 0.0, 0.5),
            Vector::new(0.0, 1.5, 0.5),
            Vector::new(1.5, 1.5, 0.5),
        ];
        assert!(triangle_meets_box(&corner, &b));
        let beside = [
            Vector::new(2.1, 0.0, 0.5),
            Vector::new(0.0, 2.1, 0.5),
            Vector::new(2.1, 2.1, 0.5),
        ];
        assert!(!triangle_meets_box(&beside, &b));
    }

    #[test]
    fn the_frame_points_outward_and_v_is_w_cross_u() {
        let shape = Aabb::new(Vector::new(-1.0, -1.0, 0.0), Vector::new(1.0, 1.0, 1.0));
        let right = PatchGrid::new(
            Aabb::new(Vector::new(0.5, -0.1, 0.4), Vector::new(0.9, 0.1, 0.5)),
            shape,
        )
        .unwrap();
        assert_eq!(right.u_axis(), Vector::X);
        let back = PatchGrid::new(
            Aabb::new(Vector::new(-0.2, 0.8, 0.4), Vector::new(0.2, 0.9, 0.9)),
            shape,
        )
        .unwrap();
        assert_eq!(back.u_axis(), Vector::Y);
        let centre = PatchGrid::new(
            Aabb::new(Vector::new(-0.2, -0.2, 0.4), Vector::new(0.2, 0.2, 0.5)),
            shape,
        )
        .unwrap();
        assert_eq!(centre.u_axis(), -Vector::Y);
        // The +w slab's first cell lies just above the patch, whatever the frame.
        for g in [&right, &back, &centre] {
            let base = INNER * INNER * INNER + (5 * OUTER) * INNER * INNER;
            let c = g.cell(base).unwrap();
            assert!((c.min.z - g.bounds.max.z).abs() < 1e-6);
            // The +u slab lies along u.
            let plus_u = g
                .cell(INNER * INNER * INNER + OUTER * INNER * INNER)
                .unwrap();
            assert!((plus_u.center() - g.bounds.center()).dot(g.u_axis()) > 0.0);
            // v = w × u: the −v... +v slab lies along z × u.
            let plus_v = g
                .cell(INNER * INNER * INNER + 3 * OUTER * INNER * INNER)
                .unwrap();
            let v = Vector::Z.cross(g.u_axis());
            assert!((plus_v.center() - g.bounds.center()).dot(v) > 0.0);
        }
    }

    #[test]
    fn a_board_over_a_seat_obstructs_it_and_a_thin_wall_does_not() {
        // Space: the whole +w slab.
        let mut space = [0u64; WORDS];
        let base = INNER * INNER * INNER + 5 * OUTER * INNER * INNER;
        for c in base..base + OUTER * INNER * INNER {
            space[c / 64] |= 1 << (c % 64);
        }
        assert_eq!(obstruction(&space, None, &[0; WORDS]), Some(0.0));
        // A board at depth 1 over the whole footprint.
        let mut board = [0u64; WORDS];
        for c in base + INNER * INNER..base + 2 * INNER * INNER {
            board[c / 64] |= 1 << (c % 64);
        }
        assert_eq!(obstruction(&space, None, &board), Some(1.0));
        // A wall: one row of columns.
        let mut wall = [0u64; WORDS];
        for q in 0..INNER {
            let c = base + q;
            wall[c / 64] |= 1 << (c % 64);
        }
        assert_eq!(obstruction(&space, None, &wall), Some(1.0 / INNER as f64));
        // Too few columns: no verdict.
        let mut few = [0u64; WORDS];
        for c in base..base + 3 {
            few[c / 64] |= 1 << (c % 64);
        }
        assert_eq!(obstruction(&few, None, &board), None);
    }

    #[test]
    fn a_seat_learns_the_space_above_it() {
        let chair = fame_geom::testutil::box_chair();
        let occupied = shape_occupancy(&chair);
        let labels: Vec<&str> = occupied.iter().map(|(l, _)| l.as_str()).collect();
        assert!(labels.contains(&"sitting"), "{labels:?}");
        let shapes: Vec<&[PatchOccupancy]> = (0..5).map(|_| occupied.as_slice()).collect();
        let space = learn(&Label::SITTING, shapes.iter().copied(), 5, false).unwrap();
        assert_eq!(space.shapes, 5);
        assert!(space.check().is_ok());
        let seat = occupied.iter().find(|(l, _)| *l == Label::SITTING).unwrap();
        assert_eq!(space.obstruction(&seat.1), Some(0.0));
        assert!(learn(&Label::SITTING, shapes.iter().copied(), 6, false).is_none());
    }
}
