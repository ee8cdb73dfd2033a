//! How well functional spaces tell a real shape from one whose space is filled,
//! leave-one-shape-out.
//!
//! For every patch of a real shape ([`crate::spaces::patches`]) whose label has a space, the
//! evaluation builds broken variants that fill the space the way a bad hybrid does
//! ([`Filling`]: a board across a seat, a box on a top or inside a container, a board in front
//! of a back rest, a wall over a handle, a wheel encased), and scores the patch's obstruction
//! in the real shape and in each variant two ways:
//!
//! - **learned**: what partial matching checks, the spaces learned from every other shape
//!   ([`crate::spaces::learn_spaces`] with the shape left out), with the hand-made box where a
//!   label has no learned space;
//! - **boxes**: the hand-made boxes alone ([`crate::obstruction`]), what partial matching
//!   checked before spaces were learned.
//!
//! The figures are the AUC of the obstruction, broken against real, per label (ties count
//! half), and at each method's own threshold the share of broken variants judged obstructed
//! and of real patches judged obstructed (false alarms). The fillings are made in metres of
//! the shape's diagonal `D`, not in grid cells, so that they do not favour the learned grid.

use std::collections::{BTreeMap, BTreeSet};

use fame_geom::math::Vector;
use fame_geom::{Aabb, Label, Mesh, Part, Shape};
use fame_graph::PartSet;
use serde::{Deserialize, Serialize};

use crate::obstruction::{FunctionalSpaces, SpaceKind};
use crate::spaces::{self, LearnedSpace, Patch};

/// A way to fill a patch's functional space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Filling {
    /// A board over the whole patch, 0.05 `D` above it, 0.02 `D` thick.
    BoardAcross,
    /// A box on the patch: the central 40 % of its width and depth, 0.1 `D` tall.
    BoxOnTop,
    /// A board facing a back rest, 0.05 `D` in front of it (on the inside of the shape).
    BoardInFront,
    /// A wall 0.01 `D` outside a handle, half as large again as the handle's face.
    WallOverHandle,
    /// A board 0.02 `D` above a hand-held part, half as large again.
    BoardOverHandle,
    /// Four walls 0.02 `D` around a wheel, as high as the wheel.
    WheelEncased,
    /// A box in a container: the central 60 % of its width and depth, from a tenth to
    /// six tenths of its height.
    BoxInside,
    /// A board 0.05 `D` below a rail.
    BoardBelow,
}

impl Filling {
    /// The fillings that break the function of `label`.
    pub fn for_label(label: &Label) -> &'static [Filling] {
        match label.as_str() {
            "sitting" | "placement" => &[Filling::BoardAcross, Filling::BoxOnTop],
            "leaning" => &[Filling::BoardInFront],
            "holding" => &[Filling::WallOverHandle, Filling::BoardOverHandle],
            "rolling" => &[Filling::WheelEncased],
            "storage" => &[Filling::BoxInside],
            "hanging" => &[Filling::BoardBelow],
            _ => &[],
        }
    }

    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Filling::BoardAcross => "board across",
            Filling::BoxOnTop => "box on top",
            Filling::BoardInFront => "board in front",
            Filling::WallOverHandle => "wall over handle",
            Filling::BoardOverHandle => "board over handle",
            Filling::WheelEncased => "wheel encased",
            Filling::BoxInside => "box inside",
            Filling::BoardBelow => "board below",
        }
    }

    /// The boxes that fill the space of a patch with bounding box `b` and outward axis `u`
    /// in a shape of diagonal `d`.
    fn boxes(self, b: Aabb, u: Vector, d: f32) -> Vec<Aabb> {
        let thick = 0.02 * d;
        match self {
            Filling::BoardAcross => vec![beside(b, Vector::Z, 0.05 * d, thick, 1.0)],
            Filling::BoxOnTop => {
                let c = b.center();
                let h = b.extent() * 0.2;
                vec![Aabb::new(
                    Vector::new(c.x - h.x, c.y - h.y, b.max.z + 0.002 * d),
                    Vector::new(c.x + h.x, c.y + h.y, b.max.z + 0.1 * d),
                )]
            }
            Filling::BoardInFront => vec![beside(b, -u, 0.05 * d, thick, 1.0)],
            Filling::WallOverHandle => vec![beside(b, u, 0.01 * d, thick, 1.5)],
            Filling::BoardOverHandle => vec![beside(b, Vector::Z, 0.02 * d, thick, 1.5)],
            Filling::WheelEncased => [Vector::X, -Vector::X, Vector::Y, -Vector::Y]
                .into_iter()
                .map(|dir| {
                    let mut w = beside(b, dir, 0.02 * d, thick, 1.0);
                    // Across the wheel, wide enough to meet the neighbouring walls.
                    let across = if dir.x != 0.0 { 1 } else { 0 };
                    w.min[across] = b.min[across] - 0.04 * d;
                    w.max[across] = b.max[across] + 0.04 * d;
                    w
                })
                .collect(),
            Filling::BoxInside => {
                let c = b.center();
                let (e, h) = (b.extent(), b.extent() * 0.3);
                vec![Aabb::new(
                    Vector::new(c.x - h.x, c.y - h.y, b.min.z + 0.1 * e.z),
                    Vector::new(c.x + h.x, c.y + h.y, b.min.z + 0.6 * e.z),
                )]
            }
            Filling::BoardBelow => vec![beside(b, -Vector::Z, 0.05 * d, thick, 1.0)],
        }
    }
}

/// A board beyond the face of `b` that `dir` (a signed unit axis) points through, `gap` from
/// it and `thick` thick, spanning the face's other two axes scaled by `grow` about its centre.
fn beside(b: Aabb, dir: Vector, gap: f32, thick: f32, grow: f32) -> Aabb {
    let axis = if dir.x != 0.0 {
        0
    } else if dir.y != 0.0 {
        1
    } else {
        2
    };
    let c = b.center();
    let h = b.extent() * (0.5 * grow);
    let mut min = c - h;
    let mut max = c + h;
    if dir[axis] > 0.0 {
        min[axis] = b.max[axis] + gap;
        max[axis] = b.max[axis] + gap + thick;
    } else {
        max[axis] = b.min[axis] - gap;
        min[axis] = b.min[axis] - gap - thick;
    }
    Aabb::new(min, max)
}

/// `shape` with the space of `patch` filled by `filling`: unlabelled box parts added.
pub fn filled_variant(shape: &Shape, patch: &Patch, filling: Filling) -> Shape {
    let b = patch
        .parts
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.union(shape.parts[i].aabb()));
    let mut out = shape.clone();
    out.name = format!("{} ({})", shape.name, filling.name());
    for (k, region) in filling
        .boxes(b, patch.grid.u_axis(), shape.diagonal())
        .into_iter()
        .enumerate()
    {
        let id = out.next_part_id();
        out.parts.push(Part::new(
            id,
            format!("obstacle_{k}"),
            Mesh::cuboid(&region),
        ));
    }
    out
}

/// One real patch and its broken variants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PatchRecord {
    /// The shape.
    pub shape: String,
    /// Its category.
    pub category: String,
    /// The patch's label.
    pub label: Label,
    /// What the learned check used: a learned or pooled space, a box, or nothing.
    pub kind: Option<SpaceKind>,
    /// The real patch's obstruction, learned check and boxes.
    pub real: [f64; 2],
    /// Whether the real patch is judged obstructed, learned check and boxes.
    pub real_obstructed: [bool; 2],
    /// Each broken variant: its filling, obstruction and verdict (learned check, boxes).
    pub broken: Vec<(Filling, [f64; 2], [bool; 2])>,
}

/// The records of [`evaluate_spaces`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpaceEvaluation {
    /// One per real patch evaluated.
    pub records: Vec<PatchRecord>,
}

/// The figures of one label (or all) under one method ([`SpaceEvaluation::summary`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SpaceSummary {
    /// Real patches.
    pub real: usize,
    /// Broken variants.
    pub broken: usize,
    /// AUC of the obstruction, broken against real (ties half).
    pub auc: f64,
    /// The share of broken variants judged obstructed.
    pub detected: f64,
    /// The share of real patches judged obstructed.
    pub false_alarms: f64,
}

impl SpaceEvaluation {
    /// The labels evaluated.
    pub fn labels(&self) -> BTreeSet<Label> {
        self.records.iter().map(|r| r.label.clone()).collect()
    }

    /// The figures of `label` (every label when `None`) with the learned check
    /// (`learned`) or the boxes alone.
    pub fn summary(&self, label: Option<&Label>, learned: bool) -> SpaceSummary {
        let m = usize::from(!learned);
        let records: Vec<&PatchRecord> = self
            .records
            .iter()
            .filter(|r| label.is_none_or(|l| &r.label == l))
            .collect();
        let real: Vec<f64> = records.iter().map(|r| r.real[m]).collect();
        let broken: Vec<f64> = records
            .iter()
            .flat_map(|r| r.broken.iter().map(move |b| b.1[m]))
            .collect();
        let share = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        SpaceSummary {
            real: real.len(),
            broken: broken.len(),
            auc: crate::normalise::auc(&broken, &real),
            detected: share(
                records
                    .iter()
                    .flat_map(|r| &r.broken)
                    .filter(|b| b.2[m])
                    .count(),
                broken.len(),
            ),
            false_alarms: share(
                records.iter().filter(|r| r.real_obstructed[m]).count(),
                real.len(),
            ),
        }
    }

    /// A markdown table: per label, the patches, variants and the figures of both methods.
    pub fn table(&self) -> String {
        let mut out = String::from(
            "| label | real patches | filled variants | AUC learned | AUC boxes | detected learned | detected boxes | false alarms learned | false alarms boxes |\n|---|---|---|---|---|---|---|---|---|\n",
        );
        let labels: Vec<Option<Label>> = self
            .labels()
            .into_iter()
            .map(Some)
            .chain(std::iter::once(None))
            .collect();
        for l in &labels {
            let a = self.summary(l.as_ref(), true);
            let b = self.summary(l.as_ref(), false);
            out.push_str(&format!(
                "| {} | {} | {} | {:.3} | {:.3} | {:.1} % | {:.1} % | {:.1} % | {:.1} % |\n",
                l.as_ref().map_or("all", |l| l.as_str()),
                a.real,
                a.broken,
                a.auc,
                b.auc,
                100.0 * a.detected,
                100.0 * b.detected,
                100.0 * a.false_alarms,
                100.0 * b.false_alarms,
            ));
        }
        out
    }

    /// The real patches judged obstructed by the learned check: `(shape, label)`.
    pub fn false_alarms(&self) -> Vec<(String, Label)> {
        self.records
            .iter()
            .filter(|r| r.real_obstructed[0])
            .map(|r| (r.shape.clone(), r.label.clone()))
            .collect()
    }
}

/// The worst verdict, in the whole of `spaces`' shape (`n_parts` parts), among the spaces
/// of `patch`'s parts that its label's learned space in `learned` (or, without one, its
/// box) gives: `(obstruction, obstructed, kind)`, `(0, false, None)` when nothing checks it.
fn patch_verdict(
    spaces: &FunctionalSpaces,
    patch: &Patch,
    learned: &[LearnedSpace],
    n_parts: usize,
) -> (f64, bool, Option<SpaceKind>) {
    let check = spaces.check(std::slice::from_ref(&patch.label), learned);
    let all = PartSet::first_n(n_parts);
    let mut worst = (0.0, false, None);
    for v in check.verdicts(spaces, all) {
        if !v.parts.iter().all(|p| patch.parts.contains(p)) {
            continue;
        }
        if worst.2.is_none() || v.obstruction > worst.0 {
            worst = (v.obstruction, v.obstructed, Some(v.kind));
        }
    }
    worst
}

/// Evaluates the functional spaces on `shapes` (labelled, with categories and contacts),
/// leave-one-shape-out: every shape of a category with at least `min_shapes` shapes is
/// judged by spaces learned from all the other shapes (see the module docs).
pub fn evaluate_spaces(shapes: &[Shape], min_shapes: usize) -> SpaceEvaluation {
    let occupancy: Vec<Vec<spaces::PatchOccupancy>> =
        shapes.iter().map(spaces::shape_occupancy).collect();
    let category = |s: &Shape| s.categories.first().map(|c| c.as_str().to_string());
    let mut per_category: BTreeMap<String, usize> = BTreeMap::new();
    for s in shapes {
        if let Some(c) = category(s) {
            *per_category.entry(c).or_default() += 1;
        }
    }
    let mut records = Vec::new();
    for (q, shape) in shapes.iter().enumerate() {
        let Some(cat) = category(shape) else { continue };
        if per_category[&cat] < min_shapes {
            continue;
        }
        let training: Vec<spaces::TrainingPatches<'_>> = shapes
            .iter()
            .zip(&occupancy)
            .enumerate()
            .map(|(i, (s, o))| {
                (
                    s.categories.first().map(|c| c.as_str()).filter(|_| i != q),
                    o.as_slice(),
                )
            })
            .collect();
        let labels: Vec<Label> = shape.labels().into_iter().collect();
        let learned = spaces::learn_spaces(&cat, &labels, &training);
        let real_spaces = FunctionalSpaces::new(shape);
        for patch in real_spaces.patches() {
            let fillings = Filling::for_label(&patch.label);
            if fillings.is_empty() {
                continue;
            }
            let n = shape.parts.len();
            let (rl, ol, kind) = patch_verdict(&real_spaces, patch, &learned, n);
            let (rb, ob, _) = patch_verdict(&real_spaces, patch, &[], n);
            let broken = fillings
                .iter()
                .map(|&f| {
                    let v = filled_variant(shape, patch, f);
                    let sp = FunctionalSpaces::new(&v);
                    let n = v.parts.len();
                    let (l, lo, _) = patch_verdict(&sp, patch, &learned, n);
                    let (b, bo, _) = patch_verdict(&sp, patch, &[], n);
                    (f, [l, b], [lo, bo])
                })
                .collect();
            records.push(PatchRecord {
                shape: shape.name.clone(),
                category: cat.clone(),
                label: patch.label.clone(),
                kind,
                real: [rl, rb],
                real_obstructed: [ol, ob],
                broken,
            });
        }
    }
    SpaceEvaluation { records }
}
