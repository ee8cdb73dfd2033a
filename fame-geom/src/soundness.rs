//! What a person sees of a shape's physical soundness at a glance, measured: which parts
//! touch and over how much area, which parts reach the ground through such contacts, which
//! parts run through one another, which groups are perched on small supports off their
//! centre of mass, and which parts face up with free space above them.
//!
//! [`Soundness::new`] measures a shape once; the tests of validity (fame-evolve's filters,
//! fame-func's `check`) read the measurements and apply their thresholds, so every figure a
//! test is decided by can be reported with it.
//!
//! **Touches.** Two parts *touch* when their meshes come within the attach distance
//! ([`SoundnessParams::attach_fraction`] of the diagonal, the detached-part filter's
//! tolerance). Their *contact* is the surface samples of either part within the much
//! smaller contact distance ([`SoundnessParams::contact_fraction`]) of the other, and its
//! *area* the mean over the two parts of those samples' share of the part's area. Samples
//! are spread by area, so a leg standing on a board, a board between two side panels and a
//! back on its seat's edge all have a contact of real area, and a part held by the tip of a
//! post or the corner of a board has almost none.
//!
//! **Pieces and rooted.** A part's mesh may fall into several *pieces* (connected sets of
//! triangles, vertices welded by position): a chair's four legs in one part, or a stroller
//! handle whose crossbar was the only piece that met the rest. Every piece with samples must
//! reach a piece in the ground band through pieces that hold each other: two pieces of
//! different parts hold each other where samples of one lie within the attach distance of
//! the other's triangles, and two pieces of one part where their boxes do. A piece is rooted
//! as strongly as the weakest hold on its strongest path to the ground (a widest-path search),
//! a hold weighing the share of the smaller piece's samples in it. ShapeAssembly's check
//! (Jones et al. 2020) is the same search over parts with every contact counted alike.
//!
//! **Crossings.** Part `a` crosses part `b` when some of `a`'s samples lie inside `b`
//! (a closed surface, by ray-crossing parity) deeper than a quarter of `b`'s thickness, and
//! `a` reaches out of `b`'s box on both sides of it along one axis, in the column those
//! samples occupy: a leg through a shelf board, a tub through a shelf. The *emergence* is the
//! shorter of the two reaches; a leg under a board, or flush with its top, does not emerge.
//! Parts that overlap by a large share of their samples ([`Crossing::share`]) run through
//! each other however thin.
//!
//! **Perched groups.** A group (the touching parts of one label, or an unlabelled part) that
//! does not reach the ground is carried by its contacts with the other parts. It is
//! *perched* when the projection of its centre of mass lies outside the convex hull of those
//! contacts' samples seen from above ([`Perch::margin`] < 0) and the contacts are small for
//! its weight ([`Perch::contact_share`]): a tub on two back posts, a table top on one edge.
//! A seat on a central column or a top on four legs has its centre over its support.
//!
//! **Facing up.** A part's *up-clear* share is the share of its horizontal samples (normals
//! within about 25° of vertical) from which a vertical ray upward meets nothing, this part
//! included, within a clearance height ([`SoundnessParams::clearance_fraction`] of the
//! diagonal): a seat's top face is clear, its underside is not, and a seat under a board is
//! not clear at all.

use crate::hull::{convex_hull_2d, convex_polygon_signed_distance};
use crate::math::{Real, Vector, Vector2};
use crate::{Aabb, PartMeshes, Shape};

/// Distances of the measurements, as fractions of the shape's bounding-box diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoundnessParams {
    /// Two parts touch when their meshes come this close (the detached-part tolerance).
    pub attach_fraction: Real,
    /// A sample lies in the contact of its part with another when it is this close to the
    /// other's surface.
    pub contact_fraction: Real,
    /// A part reaches the ground when its lowest point lies this close to the shape's lowest
    /// point (the stability test's ground band).
    pub ground_fraction: Real,
    /// How far above a horizontal sample the space must be empty for it to count as clear.
    pub clearance_fraction: Real,
}

impl Default for SoundnessParams {
    fn default() -> Self {
        SoundnessParams {
            attach_fraction: 0.02,
            contact_fraction: 0.005,
            ground_fraction: 0.01,
            clearance_fraction: 0.1,
        }
    }
}

/// Two parts that touch ([`Soundness::touches`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Touch {
    /// The two parts (indices into `Shape::parts`), the smaller first.
    pub parts: [usize; 2],
    /// Samples of each part in the contact (within the contact distance of the other).
    pub contact_samples: [usize; 2],
    /// Samples of each part within the attach distance of the other.
    pub near_samples: [usize; 2],
    /// The contact's area, the mean over the two parts of their contact samples' share of
    /// the part's area, in the shape's units squared.
    pub area: Real,
    /// The positions of both parts' samples within the attach distance of the other part:
    /// where the two hold each other.
    pub points: Vec<Vector>,
    /// Which pieces hold each other: `(piece, piece, samples)` for every pair of pieces
    /// ([`Soundness::pieces`] indices) joined by samples within the attach distance.
    pub holds: Vec<(usize, usize, usize)>,
}

/// A connected piece of a part's mesh ([`Soundness::pieces`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The part (index into `Shape::parts`).
    pub part: usize,
    /// Its bounding box.
    pub aabb: Aabb,
    /// How many of the part's samples lie on it.
    pub samples: usize,
}

/// Two parts that run into each other ([`Soundness::crossings`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The two parts (indices into `Shape::parts`), the smaller first.
    pub parts: [usize; 2],
    /// The share of each part's samples inside the other deeper than the depth margin.
    pub share: [Real; 2],
    /// How far each part comes out on both sides of its stretch inside the other, along
    /// the axis where it comes out farthest, the shorter side, as a fraction of the
    /// diagonal; negative when it does not come out on both sides (it ends inside the
    /// other, or touches it).
    pub emergence: [Real; 2],
    /// How far each part comes out on both sides of the other along the other's thinnest
    /// axis, from a stretch inside the middle of the other (away from its box's edges by a
    /// tenth of its extent on the two other axes); negative otherwise: a rod through a
    /// cushion's middle, not a leg into a stretcher's end.
    pub piercing: [Real; 2],
}

impl Crossing {
    /// The smaller of the two emergences: positive when each part comes out of the other
    /// on both sides, as a leg through a board does and a leg into a board does not.
    pub fn through(&self) -> Real {
        self.emergence[0].min(self.emergence[1])
    }
}

/// How a group that does not reach the ground is carried ([`Soundness::perches`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Perch {
    /// The group's parts (indices into `Shape::parts`), ascending.
    pub parts: Vec<usize>,
    /// The signed distance of its centre of mass, seen from above, to the convex hull of
    /// its contacts with the other parts, as a fraction of the diagonal: positive inside.
    pub margin: Real,
    /// Its contacts' area over its own surface area.
    pub contact_share: Real,
    /// Its surface area over the shape's.
    pub weight_share: Real,
    /// The area of the convex hull of its contacts seen from above over the area of its box
    /// seen from above: about 1 for a top on four legs at its corners, almost 0 for a tub on
    /// two posts.
    pub support_share: Real,
}

/// The measurements of one shape (see the module docs), over its part meshes (which the
/// caller may share with other tests). Part indices are positions in `shape.parts`.
#[derive(Debug)]
pub struct Soundness<'m, 's> {
    meshes: &'m PartMeshes<'s>,
    params: SoundnessParams,
    diagonal: Real,
    ground: Real,
    areas: Vec<Real>,
    touches: Vec<Touch>,
    pieces: Vec<Piece>,
    /// Per part, the piece of each of its triangles.
    piece_of: Vec<Vec<usize>>,
}

/// A vertical ray's direction.
const UP: Vector = Vector::Z;
/// A sample is horizontal when its normal's z is at least this (about 25°).
pub const HORIZONTAL_NORMAL_Z: Real = 0.9;

impl<'m, 's> Soundness<'m, 's> {
    /// Measures the touches of the shape of `meshes` (the other measurements are computed
    /// on demand).
    pub fn new(meshes: &'m PartMeshes<'s>, params: &SoundnessParams) -> Self {
        let shape = meshes.shape();
        let aabb = shape.aabb();
        let diagonal = aabb.diagonal().max(Real::MIN_POSITIVE);
        let areas: Vec<Real> = shape.parts.iter().map(|p| p.mesh.area()).collect();
        let mut soundness = Soundness {
            meshes,
            params: *params,
            diagonal,
            ground: aabb.min.z,
            areas,
            touches: Vec::new(),
            pieces: Vec::new(),
            piece_of: Vec::new(),
        };
        for (i, part) in shape.parts.iter().enumerate() {
            let (of, count) = mesh_pieces(&part.mesh);
            let first = soundness.pieces.len();
            let mut boxes = vec![Aabb::EMPTY; count];
            for (t, &k) in of.iter().enumerate() {
                for v in part.mesh.triangle(t) {
                    boxes[k] = boxes[k].with_point(v);
                }
            }
            let mut samples = vec![0usize; count];
            for sample in &part.samples {
                if let Some(&k) = of.get(sample.triangle as usize) {
                    samples[k] += 1;
                }
            }
            soundness
                .pieces
                .extend(boxes.into_iter().zip(samples).map(|(aabb, samples)| Piece {
                    part: i,
                    aabb,
                    samples,
                }));
            soundness
                .piece_of
                .push(of.into_iter().map(|k| first + k).collect());
        }
        soundness.touches = soundness.measure_touches();
        soundness
    }

    /// The shape.
    pub fn shape(&self) -> &'s Shape {
        self.meshes.shape()
    }

    /// The part meshes the measurements query.
    pub fn meshes(&self) -> &'m PartMeshes<'s> {
        self.meshes
    }

    /// The shape's bounding-box diagonal.
    pub fn diagonal(&self) -> Real {
        self.diagonal
    }

    /// The surface area of part `i`.
    pub fn area(&self, i: usize) -> Real {
        self.areas[i]
    }

    /// The height of part `i`'s lowest point above the shape's lowest point.
    pub fn bottom(&self, i: usize) -> Real {
        self.meshes.aabb(i).min.z - self.ground
    }

    /// The height of part `i`'s highest point above the shape's lowest point.
    pub fn top(&self, i: usize) -> Real {
        self.meshes.aabb(i).max.z - self.ground
    }

    /// Whether part `i` reaches the ground band.
    pub fn on_ground(&self, i: usize) -> bool {
        !self.meshes.aabb(i).is_empty()
            && self.bottom(i) <= self.params.ground_fraction * self.diagonal
    }

    /// Every pair of touching parts, in order of their parts.
    pub fn touches(&self) -> &[Touch] {
        &self.touches
    }

    /// The parts that touch part `i`, with the touch.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = (usize, &Touch)> + '_ {
        self.touches.iter().filter_map(move |t| match t.parts {
            [a, b] if a == i => Some((b, t)),
            [a, b] if b == i => Some((a, t)),
            _ => None,
        })
    }

    fn measure_touches(&self) -> Vec<Touch> {
        let shape = self.shape();
        let n = shape.parts.len();
        let attach = self.params.attach_fraction * self.diagonal;
        let contact = self.params.contact_fraction * self.diagonal;
        let mut touches = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if self.meshes.aabb(a).distance(&self.meshes.aabb(b)) > attach
                    || !self.meshes.within(a, b, attach)
                {
                    continue;
                }
                let mut points = Vec::new();
                let mut counts = [0usize; 2];
                let mut near_counts = [0usize; 2];
                let mut area = 0.0;
                let mut holds: Vec<(usize, usize, usize)> = Vec::new();
                for (k, (from, onto)) in [(a, b), (b, a)].into_iter().enumerate() {
                    let near = self.meshes.samples_within_at(from, onto, attach);
                    counts[k] = near.iter().filter(|(_, d, _)| *d <= contact).count();
                    near_counts[k] = near.len();
                    let samples = &shape.parts[from].samples;
                    if !samples.is_empty() {
                        area += 0.5 * self.areas[from] * counts[k] as Real / samples.len() as Real;
                    }
                    for (sample, _, triangle) in near {
                        points.push(samples[sample].position);
                        let (Some(&p), Some(&q)) = (
                            self.piece_of[from].get(samples[sample].triangle as usize),
                            self.piece_of[onto].get(triangle as usize),
                        ) else {
                            continue;
                        };
                        let key = (p.min(q), p.max(q));
                        match holds.iter_mut().find(|h| (h.0, h.1) == key) {
                            Some(h) => h.2 += 1,
                            None => holds.push((key.0, key.1, 1)),
                        }
                    }
                }
                holds.sort_unstable();
                touches.push(Touch {
                    parts: [a, b],
                    contact_samples: counts,
                    near_samples: near_counts,
                    area,
                    points,
                    holds,
                });
            }
        }
        touches
    }

    /// The pieces of every part's mesh, part by part (see the module docs).
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Per piece ([`Self::pieces`]), how strongly it is rooted: the largest, over paths of
    /// holds from a piece in the ground band, of the smallest hold on the path, a hold
    /// weighing its samples over the samples of the smaller of its two pieces (see the
    /// module docs). Infinite for a piece in the ground band, 0 for one no path reaches or
    /// one without samples.
    pub fn rooted_strength(&self) -> Vec<Real> {
        let band = self.ground + self.params.ground_fraction * self.diagonal;
        let attach = self.params.attach_fraction * self.diagonal;
        let mut strength: Vec<Real> = self
            .pieces
            .iter()
            .map(|p| {
                if p.samples > 0 && p.aabb.min.z <= band {
                    Real::INFINITY
                } else {
                    0.0
                }
            })
            .collect();
        let mut edges: Vec<(usize, usize, Real)> = Vec::new();
        let width = |p: usize, q: usize, n: usize| {
            let smaller = self.pieces[p].samples.min(self.pieces[q].samples).max(1);
            (n as Real / smaller as Real).min(1.0)
        };
        for t in &self.touches {
            edges.extend(t.holds.iter().map(|&(p, q, n)| (p, q, width(p, q, n))));
        }
        // Pieces of one part hold each other where their boxes come within the attach
        // distance (the part was one whole in its shape of origin).
        let mut start = 0;
        while start < self.pieces.len() {
            let part = self.pieces[start].part;
            let end = start
                + self.pieces[start..]
                    .iter()
                    .take_while(|p| p.part == part)
                    .count();
            for p in start..end {
                for q in p + 1..end {
                    if self.pieces[p].aabb.distance(&self.pieces[q].aabb) <= attach {
                        edges.push((p, q, 1.0));
                    }
                }
            }
            start = end;
        }
        // A widest-path relaxation: at most one round per piece.
        for _ in 0..self.pieces.len() {
            let mut changed = false;
            for &(p, q, w) in &edges {
                for (from, to) in [(p, q), (q, p)] {
                    let through = strength[from].min(w);
                    if through > strength[to] && self.pieces[to].samples > 0 {
                        strength[to] = through;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        strength
    }

    /// Every pair of parts where at least one runs into the other deeper than the depth
    /// margin (a quarter of the other's thinnest extent, at most the contact distance),
    /// with how far each comes out of the other (see the module docs). Only pairs whose
    /// boxes overlap are examined.
    pub fn crossings(&self) -> Vec<Crossing> {
        let n = self.shape().parts.len();
        let mut out = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let (ab, ba) = (self.run_into(a, b), self.run_into(b, a));
                if ab.is_none() && ba.is_none() {
                    continue;
                }
                let none = (0.0, Real::NEG_INFINITY, Real::NEG_INFINITY);
                let (sa, ea, pa) = ab.unwrap_or(none);
                let (sb, eb, pb) = ba.unwrap_or(none);
                out.push(Crossing {
                    parts: [a, b],
                    share: [sa, sb],
                    emergence: [ea, eb],
                    piercing: [pa, pb],
                });
            }
        }
        out
    }

    /// How part `a` runs into part `b`: the share of its samples inside `b` beyond the depth
    /// margin, how far it comes out on both sides of them, and how far along `b`'s thinnest
    /// axis through `b`'s middle ([`Crossing::piercing`]); `None` when no sample is inside.
    fn run_into(&self, a: usize, b: usize) -> Option<(Real, Real, Real)> {
        let shape = self.shape();
        let (box_a, box_b) = (self.meshes.aabb(a), self.meshes.aabb(b));
        if box_a.is_empty() || box_b.is_empty() {
            return None;
        }
        let thin = box_b.extent().min_element();
        let margin = (0.25 * thin).min(self.params.contact_fraction * self.diagonal);
        let inner = box_b.expanded(-margin);
        if inner.is_empty() || box_a.distance(&inner) > 0.0 {
            return None;
        }
        let samples = &shape.parts[a].samples;
        let inside: Vec<Vector> = samples
            .iter()
            .map(|s| s.position)
            .filter(|p| inner.contains(*p) && self.meshes.is_inside(b, *p, margin))
            .collect();
        if inside.is_empty() {
            return None;
        }
        let region = Aabb::from_points(&inside);
        let extent_b = box_b.extent();
        let thin_axis = (0..3)
            .min_by(|&i, &j| extent_b[i].total_cmp(&extent_b[j]))
            .unwrap_or(2);
        let in_middle = (0..3).filter(|&j| j != thin_axis).all(|j| {
            let edge = 0.1 * extent_b[j];
            region.min[j] >= box_b.min[j] + edge && region.max[j] <= box_b.max[j] - edge
        });
        let mut emergence = Real::NEG_INFINITY;
        let mut piercing = Real::NEG_INFINITY;
        for k in 0..3 {
            // The column through the inside samples along axis k, widened by the margin.
            let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
            for s in samples {
                let p = s.position;
                let in_column = (0..3).all(|j| {
                    j == k || (p[j] >= region.min[j] - margin && p[j] <= region.max[j] + margin)
                });
                if in_column {
                    lo = lo.min(p[k]);
                    hi = hi.max(p[k]);
                }
            }
            let reach = (region.min[k] - lo).min(hi - region.max[k]) / self.diagonal;
            emergence = emergence.max(reach);
            if k == thin_axis && in_middle {
                // Out of both faces of `b`, not only of the inside stretch.
                piercing = (box_b.min[k] - lo).min(hi - box_b.max[k]) / self.diagonal;
            }
        }
        Some((
            inside.len() as Real / samples.len() as Real,
            emergence,
            piercing,
        ))
    }

    /// The groups of the shape: the parts of one label that touch one another, and every
    /// unlabelled part on its own; each ascending, in order of their first part.
    pub fn groups(&self) -> Vec<Vec<usize>> {
        let shape = self.shape();
        let n = shape.parts.len();
        let mut root: Vec<usize> = (0..n).collect();
        fn find(root: &mut [usize], mut i: usize) -> usize {
            while root[i] != i {
                root[i] = root[root[i]];
                i = root[i];
            }
            i
        }
        for t in &self.touches {
            let [a, b] = t.parts;
            if shape.parts[a].label.is_some() && shape.parts[a].label == shape.parts[b].label {
                let (ra, rb) = (find(&mut root, a), find(&mut root, b));
                root[ra.max(rb)] = ra.min(rb);
            }
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut group_of: Vec<Option<usize>> = vec![None; n];
        for i in 0..n {
            let r = find(&mut root, i);
            match group_of[r] {
                Some(g) => groups[g].push(i),
                None => {
                    group_of[r] = Some(groups.len());
                    groups.push(vec![i]);
                }
            }
        }
        groups
    }

    /// The area, seen from above, of the parts for which `counts` holds that rest flat on the
    /// ground (their horizontal samples in the ground band), over the area of the shape's
    /// box seen from above: a cabinet standing on its base rests on most of its footprint, a
    /// cart on its wheels and two thin legs on almost none.
    pub fn flat_on_ground(&self, counts: impl Fn(usize) -> bool) -> Real {
        let shape = self.shape();
        let band = self.ground + self.params.ground_fraction * self.diagonal;
        let mut area = 0.0;
        for (i, part) in shape.parts.iter().enumerate() {
            if !counts(i) || part.samples.is_empty() || !self.on_ground(i) {
                continue;
            }
            let per_sample = self.areas[i] / part.samples.len() as Real;
            let flat = part
                .samples
                .iter()
                .filter(|s| s.position.z <= band && s.normal.z.abs() >= HORIZONTAL_NORMAL_Z)
                .count();
            area += per_sample * flat as Real;
        }
        let e = shape.aabb().extent();
        area / (e.x * e.y).max(Real::MIN_POSITIVE)
    }

    /// How each group ([`Self::groups`]) that does not reach the ground is carried.
    pub fn perches(&self) -> Vec<Perch> {
        let shape = self.shape();
        let total_area: Real = self.areas.iter().sum::<Real>().max(Real::MIN_POSITIVE);
        let mut out = Vec::new();
        for group in self.groups() {
            if group.iter().any(|&i| self.on_ground(i)) {
                continue;
            }
            let mut points: Vec<Vector2> = Vec::new();
            let mut contact = 0.0;
            for t in &self.touches {
                let [a, b] = t.parts;
                if group.contains(&a) == group.contains(&b) {
                    continue;
                }
                contact += t.area;
                points.extend(t.points.iter().map(|p| p.truncate()));
            }
            let (mut sum, mut count) = (Vector::ZERO, 0usize);
            for &i in &group {
                for s in &shape.parts[i].samples {
                    sum += s.position;
                    count += 1;
                }
            }
            if count == 0 {
                continue;
            }
            let center = (sum / count as Real).truncate();
            let hull = convex_hull_2d(&points);
            let margin = convex_polygon_signed_distance(center, &hull) / self.diagonal;
            let weight: Real = group.iter().map(|&i| self.areas[i]).sum();
            let footprint = group
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(self.meshes.aabb(i)))
                .extent();
            let support_share =
                polygon_area(&hull) / (footprint.x * footprint.y).max(Real::MIN_POSITIVE);
            out.push(Perch {
                margin,
                support_share,
                contact_share: contact / weight.max(Real::MIN_POSITIVE),
                weight_share: weight / total_area,
                parts: group,
            });
        }
        out
    }

    /// The share of the samples of part `i` in the middle of its footprint (the central half
    /// of its box on each horizontal axis) on its upper side (within a tenth of its height of
    /// its top) from which the space straight up is filled within `reach` by a part that
    /// `counts` (a seat under a board: a person cannot sit there), and the number of samples
    /// looked from.
    pub fn headroom_blocked(
        &self,
        i: usize,
        reach: Real,
        counts: impl Fn(usize) -> bool,
    ) -> (Real, usize) {
        let shape = self.shape();
        let b = self.meshes.aabb(i);
        if b.is_empty() {
            return (0.0, 0);
        }
        let e = b.extent();
        let c = b.center();
        let start = 1e-4 * self.diagonal;
        let (mut looked, mut blocked) = (0usize, 0usize);
        for s in &shape.parts[i].samples {
            let p = s.position;
            if (p.x - c.x).abs() > 0.25 * e.x
                || (p.y - c.y).abs() > 0.25 * e.y
                || p.z < b.max.z - 0.1 * e.z - start
            {
                continue;
            }
            looked += 1;
            let origin = p + UP * start;
            if self
                .meshes
                .first_hit(origin, UP, reach, |j| j == i)
                .is_some_and(|(j, _)| counts(j))
            {
                blocked += 1;
            }
        }
        if looked == 0 {
            return (0.0, 0);
        }
        (blocked as Real / looked as Real, looked)
    }

    /// The share of part `i`'s horizontal samples ([`HORIZONTAL_NORMAL_Z`]) from which the
    /// space straight up is empty to the clearance height, and the number of its horizontal
    /// samples (see the module docs).
    pub fn up_clear(&self, i: usize) -> (Real, usize) {
        let shape = self.shape();
        let reach = self.params.clearance_fraction * self.diagonal;
        let start = 1e-4 * self.diagonal;
        let (mut horizontal, mut clear) = (0usize, 0usize);
        for s in &shape.parts[i].samples {
            if s.normal.z.abs() < HORIZONTAL_NORMAL_Z {
                continue;
            }
            horizontal += 1;
            let origin = s.position + UP * start;
            if !self.meshes.ray_hits(origin, UP, reach) {
                clear += 1;
            }
        }
        if horizontal == 0 {
            return (0.0, 0);
        }
        (clear as Real / horizontal as Real, horizontal)
    }
}

/// The connected pieces of `mesh`: for each triangle the index of its piece, and the number
/// of pieces. Triangles join when they share a vertex, vertices at the same position counting
/// as one (meshes split vertices for normals and texture coordinates).
fn mesh_pieces(mesh: &crate::Mesh) -> (Vec<usize>, usize) {
    use std::collections::HashMap;
    let vertices = mesh.vertices();
    let mut welded: HashMap<[u32; 3], usize> = HashMap::with_capacity(vertices.len());
    let weld: Vec<usize> = vertices
        .iter()
        .map(|v| {
            let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
            let next = welded.len();
            *welded.entry(key).or_insert(next)
        })
        .collect();
    let mut root: Vec<usize> = (0..welded.len()).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for t in mesh.triangles() {
        let r = find(&mut root, weld[t[0] as usize]);
        for &c in &t[1..] {
            let rc = find(&mut root, weld[c as usize]);
            if rc != r {
                let (lo, hi) = (r.min(rc), r.max(rc));
                root[hi] = lo;
            }
        }
    }
    let mut index: HashMap<usize, usize> = HashMap::new();
    let of: Vec<usize> = mesh
        .triangles()
        .iter()
        .map(|t| {
            let r = find(&mut root, weld[t[0] as usize]);
            let next = index.len();
            *index.entry(r).or_insert(next)
        })
        .collect();
    let count = index.len();
    (of, count)
}

/// The area of a convex polygon (counter-clockwise; 0 for fewer than three points).
fn polygon_area(hull: &[Vector2]) -> Real {
    if hull.len() < 3 {
        return 0.0;
    }
    let mut twice = 0.0f64;
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        twice += f64::from(a.x) * f64::from(b.y) - f64::from(b.x) * f64::from(a.y);
    }
    (0.5 * twice.abs()) as Real
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{box_chair, box_part};

    fn sampled(mut shape: Shape) -> Shape {
        crate::sample_surface(&mut shape, 3000, 2);
        shape
    }

    #[test]
    fn the_box_chair_touches_where_it_is_joined_and_is_rooted() {
        let chair = sampled(box_chair());
        let meshes = PartMeshes::new(&chair);
        let s = Soundness::new(&meshes, &SoundnessParams::default());
        // Seat–back and seat–each leg.
        assert_eq!(
            s.touches().len(),
            5,
            "{:?}",
            s.touches().iter().map(|t| t.parts).collect::<Vec<_>>()
        );
        assert!(
            s.touches()
                .iter()
                .all(|t| t.area > 0.0 && !t.points.is_empty())
        );
        assert_eq!(s.pieces().len(), chair.parts.len());
        assert!(s.rooted_strength().iter().all(|&r| r > 0.0));
        assert!(s.crossings().is_empty());
        // The seat is carried over its legs, its centre well inside them.
        let seat = s.perches().into_iter().find(|p| p.parts == [0]).unwrap();
        assert!(seat.margin > 0.1 && seat.support_share > 0.8, "{seat:?}");
        // Its top is clear above, its underside is not.
        let (clear, horizontal) = s.up_clear(0);
        assert!(horizontal > 0 && (0.3..0.7).contains(&clear), "{clear}");
    }

    #[test]
    fn a_part_in_two_pieces_has_a_loose_piece() {
        let mut chair = box_chair();
        // One part of two boxes: one under the seat, one floating above the back.
        let mut part = box_part(9, "split", [0.2, 0.2, 0.35], [0.3, 0.3, 0.4], None);
        let far = crate::Mesh::cuboid(&crate::Aabb::new(
            Vector::new(0.2, 0.2, 1.3),
            Vector::new(0.3, 0.3, 1.4),
        ));
        part.mesh.append(&far);
        chair.parts.push(part);
        let chair = sampled(chair);
        let meshes = PartMeshes::new(&chair);
        let s = Soundness::new(&meshes, &SoundnessParams::default());
        let strength = s.rooted_strength();
        let mine: Vec<(usize, Real)> = s
            .pieces()
            .iter()
            .zip(&strength)
            .enumerate()
            .filter(|(_, (p, _))| p.part == 6)
            .map(|(k, (_, r))| (k, *r))
            .collect();
        assert_eq!(mine.len(), 2);
        assert!(
            mine.iter().any(|(_, r)| *r > 0.0) && mine.iter().any(|(_, r)| *r == 0.0),
            "{mine:?}"
        );
    }

    #[test]
    fn a_rod_through_a_board_pierces_it_and_a_leg_under_it_does_not() {
        let mut shape = Shape::new("board");
        shape.parts.push(box_part(
            0,
            "board",
            [0.0, 0.0, 0.5],
            [1.0, 1.0, 0.55],
            None,
        ));
        shape.parts.push(box_part(
            1,
            "rod",
            [0.45, 0.45, 0.0],
            [0.52, 0.52, 1.0],
            None,
        ));
        shape.parts.push(box_part(
            2,
            "leg",
            [0.0, 0.0, 0.0],
            [0.07, 0.07, 0.52],
            None,
        ));
        let shape = sampled(shape);
        let meshes = PartMeshes::new(&shape);
        let s = Soundness::new(&meshes, &SoundnessParams::default());
        let crossing = |a: usize, b: usize| s.crossings().into_iter().find(|c| c.parts == [a, b]);
        let rod = crossing(0, 1).expect("the rod runs into the board");
        assert!(rod.piercing[1] > 0.1, "{rod:?}");
        if let Some(leg) = crossing(0, 2) {
            assert!(leg.piercing[1] < 0.0 && leg.through() < 0.01, "{leg:?}");
        }
    }
}
