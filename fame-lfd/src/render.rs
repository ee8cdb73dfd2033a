//! Normalisation and the orthographic silhouette rasterizer.
//!
//! The rasterizer reproduces what v1.8 gets from OpenGL on Mesa's llvmpipe: the GLU
//! `gluLookAt` view matrix and the vertex transform in `f32`, the viewport transform, vertices
//! snapped to 1/256 pixel (round half to even) after the half-pixel offset, and integer edge
//! functions with llvmpipe's fill convention for a window framebuffer (`y = 0` at the top of
//! memory, bottom-left rule there: left edges and the edges at the bottom of memory are
//! inside). The image is returned in `glReadPixels` order, row 0 at the bottom.
//!
//! A silhouette is the set of pixels covered by at least one triangle, so it is drawn from
//! how many triangles cover each pixel centre, counted exactly from the triangles' boundary
//! (see [`Rasterizer::cover`]): each triangle is taken with the orientation that makes its
//! area positive, the edges shared by two triangles of that chain cancel, and the edges
//! that remain (a closed surface's outline in the view, an open sheet's border) are walked
//! column by column. The work per view is then one sign per triangle and one sum per edge,
//! plus a pass over the silhouette's box, instead of a fill per triangle.

use crate::error::LfdError;
use crate::features::Extents;
use fame_geom::{Mesh, Shape};

/// Width and height of a silhouette image in pixels.
pub const IMAGE_SIZE: usize = 256;
/// Number of pixels of one silhouette image.
pub const PIXELS: usize = IMAGE_SIZE * IMAGE_SIZE;

/// Silhouette pixel value (any value below 255 is foreground, as v1.8's depth test).
pub(crate) const FG: u8 = 0;
/// Background pixel value.
pub(crate) const BG: u8 = 255;

/// Triangles normalised as v1.8 does: bounding-box centre at the origin, largest extent 1,
/// then converted to `f32` as `glVertex3d` does. The vertices are stored per coordinate, so
/// that the per-view transform runs over whole lanes.
#[derive(Clone, Debug)]
pub(crate) struct NormalisedMesh {
    pub(crate) xs: Vec<f32>,
    pub(crate) ys: Vec<f32>,
    pub(crate) zs: Vec<f32>,
    pub(crate) triangles: Vec<[u32; 3]>,
    /// The edges of `triangles` with the triangles that walk them (see [`Edge`]).
    pub(crate) edges: Vec<Edge>,
    /// Each triangle's normal `(v1 - v0) × (v2 - v0)` per coordinate, and how far from 0
    /// its projection on a view direction can be while the snapped area's sign is not yet
    /// known from it (see [`Rasterizer::signs`]).
    facing: [Vec<f32>; 4],
}

/// How much a snapped area (in 1/256 pixel units squared) can differ from the area of the
/// same triangle projected without rounding, per unit of edge length (the mesh is
/// normalised to extent 1) and in all. A snapped coordinate is within 0.55 of the exact
/// projection (0.5 from rounding, the rest a bound on the `f32` transform's rounding), so
/// an edge vector is within 1.1 per coordinate; with edges `e1`, `e2` from the first
/// vertex, the area moves by at most 1.1 (|e1|₁ + |e2|₁) + 2 × 1.1², and a projected
/// edge's 1-norm is at most √2 × 32768 × 1.000001 times its length (32768 units per
/// normalised unit, rows of norm 1 to `f32` precision).
const SLACK_PER_LENGTH: f64 = 52_000.0;
const SLACK_AREA: f64 = 3.0;
/// The error of a normal's projection computed in `f32`, relative to the normal's length:
/// the view vector and the normal rounded to `f32`, then three products and two sums, seven
/// roundings of 2^-24 of at most |c| |n| (Cauchy–Schwarz, |c| within 10^-6 of 1), with
/// margin.
const SLACK_DOT: f64 = 1.0e-6;

/// An undirected edge between vertices `a < b` of the welded mesh (vertices at the same
/// normalised position are one vertex, since they snap to one point in every view) and up
/// to two of the triangles that walk it: `dir` is +1 for a walk from `a` to `b`, -1 for one
/// from `b` to `a`, and 0 for a missing second walk, whose `tri` is one past the last
/// triangle. An edge walked more than twice is stored as several of these.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edge {
    a: u32,
    b: u32,
    tri: [u32; 2],
    dir: [i8; 2],
}

/// The edges of `triangles` (see [`Edge`]), whose vertex `i` is welded to `weld[i]`;
/// triangle `triangles.len()` stands for a missing walk.
fn edges(triangles: &[[u32; 3]], weld: &[u32]) -> Vec<Edge> {
    // Each walk as (undirected key, triangle << 1 | backwards), sorted by key.
    let mut walks: Vec<(u64, u32)> = Vec::with_capacity(3 * triangles.len());
    for (i, t) in (0u32..).zip(triangles) {
        let w = t.map(|v| weld[v as usize]);
        for k in 0..3 {
            let (a, b) = (w[k], w[(k + 1) % 3]);
            if a != b {
                let key = u64::from(a.min(b)) << 32 | u64::from(a.max(b));
                walks.push((key, i << 1 | u32::from(a > b)));
            }
        }
    }
    walks.sort_unstable();
    let none = triangles.len() as u32;
    let dir = |w: u32| if w & 1 == 0 { 1 } else { -1 };
    let mut out = Vec::with_capacity(walks.len() / 2 + 1);
    for run in walks.chunk_by(|x, y| x.0 == y.0) {
        let (a, b) = ((run[0].0 >> 32) as u32, run[0].0 as u32);
        for pair in run.chunks(2) {
            let (first, second) = (pair[0].1, pair.get(1).map(|w| w.1));
            out.push(Edge {
                a,
                b,
                tri: [first >> 1, second.map_or(none, |w| w >> 1)],
                dir: [dir(first), second.map_or(0, dir)],
            });
        }
    }
    out
}

/// The normal and slack of each triangle (see [`NormalisedMesh::facing`]).
fn facing(xs: &[f32], ys: &[f32], zs: &[f32], triangles: &[[u32; 3]]) -> [Vec<f32>; 4] {
    let mut out: [Vec<f32>; 4] = std::array::from_fn(|_| Vec::with_capacity(triangles.len()));
    for t in triangles {
        let v = t.map(|i| {
            let i = i as usize;
            [xs[i], ys[i], zs[i]].map(f64::from)
        });
        let e1 = [0, 1, 2].map(|k| v[1][k] - v[0][k]);
        let e2 = [0, 1, 2].map(|k| v[2][k] - v[0][k]);
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let norm = |e: [f64; 3]| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        // Areas are in units of 2^30 (32768^2) here; the rounding of the normal to f32
        // is within the dot product's relative slack.
        let slack = (SLACK_PER_LENGTH * (norm(e1) + norm(e2)) + SLACK_AREA) / f64::from(1u32 << 30)
            + SLACK_DOT * norm(n);
        for (o, x) in out.iter_mut().zip([n[0], n[1], n[2], slack]) {
            o.push(x as f32);
        }
    }
    out
}

/// For each vertex, the first vertex at the same position (`-0.0` and `0.0` are one).
fn weld(xs: &[f32], ys: &[f32], zs: &[f32]) -> Vec<u32> {
    let key = |i: u32| {
        let i = i as usize;
        [xs[i], ys[i], zs[i]].map(|c| (c + 0.0).to_bits())
    };
    let mut order: Vec<u32> = (0..xs.len() as u32).collect();
    order.sort_unstable_by_key(|&i| (key(i), i));
    let mut weld = vec![0; xs.len()];
    for run in order.chunk_by(|&a, &b| key(a) == key(b)) {
        for &i in run {
            weld[i as usize] = run[0];
        }
    }
    weld
}

impl NormalisedMesh {
    /// Normalises triangles given as `f64` vertices and indices (all indices must be valid).
    fn new(vertices: &[[f64; 3]], triangles: Vec<[u32; 3]>) -> Result<Self, LfdError> {
        if triangles.is_empty() {
            return Err(LfdError::EmptyGeometry);
        }
        if triangles.len() >= u32::MAX as usize || vertices.len() > u32::MAX as usize {
            return Err(LfdError::TooLarge);
        }
        let mut min = [f64::MAX; 3];
        let mut max = [-f64::MAX; 3];
        for t in &triangles {
            for &i in t {
                let v = vertices[i as usize];
                for k in 0..3 {
                    min[k] = min[k].min(v[k]);
                    max[k] = max[k].max(v[k]);
                }
            }
        }
        let translate = [0, 1, 2].map(|k| -(min[k] + max[k]) / 2.0);
        let extent = (max[0] - min[0]).max(max[1] - min[1]).max(max[2] - min[2]);
        if !(extent > 0.0 && extent.is_finite()) {
            return Err(LfdError::DegenerateGeometry { extent });
        }
        let scale = 1.0 / extent;
        let coord = |k: usize| -> Vec<f32> {
            vertices
                .iter()
                .map(|v| ((v[k] + translate[k]) * scale) as f32)
                .collect()
        };
        let (xs, ys, zs) = (coord(0), coord(1), coord(2));
        let edges = edges(&triangles, &weld(&xs, &ys, &zs));
        let facing = facing(&xs, &ys, &zs, &triangles);
        Ok(NormalisedMesh {
            xs,
            ys,
            zs,
            triangles,
            edges,
            facing,
        })
    }

    pub(crate) fn from_mesh(mesh: &Mesh) -> Result<Self, LfdError> {
        let vertices: Vec<[f64; 3]> = mesh
            .vertices()
            .iter()
            .map(|v| [v.x as f64, v.y as f64, v.z as f64])
            .collect();
        Self::new(&vertices, mesh.triangles().to_vec())
    }

    pub(crate) fn from_shape(shape: &Shape) -> Result<Self, LfdError> {
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for part in &shape.parts {
            let base = u32::try_from(vertices.len()).map_err(|_| LfdError::TooLarge)?;
            vertices.extend(
                part.mesh
                    .vertices()
                    .iter()
                    .map(|v| [v.x as f64, v.y as f64, v.z as f64]),
            );
            for t in part.mesh.triangles() {
                let shifted = [
                    t[0].checked_add(base),
                    t[1].checked_add(base),
                    t[2].checked_add(base),
                ];
                match shifted {
                    [Some(a), Some(b), Some(c)] => triangles.push([a, b, c]),
                    _ => return Err(LfdError::TooLarge),
                }
            }
        }
        Self::new(&vertices, triangles)
    }
}

fn normalize(v: &mut [f32; 3]) {
    // GLU: r = sqrt(float sum) computed in double, stored to float.
    let r = ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt() as f32;
    if r == 0.0 {
        return;
    }
    for c in v.iter_mut() {
        *c /= r;
    }
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The first two rows of the GLU look-at matrix (camera at `eye`, looking at the origin, up
/// = +y), with the translation column, all in `f32` as GLU and Mesa compute them.
fn look_at_rows(eye: [f64; 3]) -> [[f32; 4]; 2] {
    let mut forward = [
        (0.0 - eye[0]) as f32,
        (0.0 - eye[1]) as f32,
        (0.0 - eye[2]) as f32,
    ];
    normalize(&mut forward);
    let mut side = cross(forward, [0.0, 1.0, 0.0]);
    normalize(&mut side);
    let up = cross(side, forward);
    let t = [(-eye[0]) as f32, (-eye[1]) as f32, (-eye[2]) as f32];
    // Mesa's glTranslate: m[12] = m[0]*x + m[4]*y + m[8]*z + m[12].
    let tx = side[0] * t[0] + side[1] * t[1] + side[2] * t[2] + 0.0;
    let ty = up[0] * t[0] + up[1] * t[1] + up[2] * t[2] + 0.0;
    [[side[0], side[1], side[2], tx], [up[0], up[1], up[2], ty]]
}

/// Reusable buffers for rendering one view.
#[derive(Default)]
pub(crate) struct Rasterizer {
    /// The snapped vertices of the current view.
    xy: Vec<[i32; 2]>,
    /// Their coordinates before rounding (see [`snap_vertex`]).
    window: [Vec<f32>; 2],
    /// The sign of each triangle's snapped area, then a 0 for a missing walk.
    sign: Vec<i8>,
    /// The edges that remain of the positively oriented triangles' boundary, with their
    /// multiplicity (see [`Rasterizer::cover`]).
    boundary: Vec<(u32, u32, i8)>,
    /// Per-pixel changes of the cover count down each column, `i16` while the boundary is
    /// short enough for every count to fit, kept zero between views.
    steps16: Vec<i16>,
    /// The same in `i32`, for longer boundaries.
    steps32: Vec<i32>,
    /// The snapped vertices when a view has coordinates beyond [`SNAP_LIMIT`].
    far: Vec<[i64; 2]>,
    /// Draw every triangle with [`fill_triangle`] (the tests compare the two paths).
    reference: bool,
}

/// Snapped coordinates below this magnitude (1/256 pixel, 2^14 pixels) are counted by
/// [`Rasterizer::cover`]; a view with any vertex beyond it draws every triangle with
/// [`fill_triangle`]. (A normalised mesh stays within 0.87 of the origin, about 5 % of the
/// image from its border, so this never happens for finite input.)
const SNAP_LIMIT: f32 = 4_194_304.0;

/// The pixel centres a view can cover: columns `col0..=col1` and rows `row0..=row1`
/// (memory coordinates, y down), inside the image.
#[derive(Clone, Copy, Debug)]
struct PixelBox {
    col0: i32,
    col1: i32,
    row0: i32,
    row1: i32,
}

impl PixelBox {
    /// The pixel centres `k * 256` within the snapped bounds `lo..=hi`, inside the image.
    fn new(lo: [i32; 2], hi: [i32; 2]) -> Self {
        const LAST: i32 = IMAGE_SIZE as i32 - 1;
        PixelBox {
            col0: ((lo[0] + 255) >> 8).max(0),
            col1: (hi[0] >> 8).min(LAST),
            row0: ((lo[1] + 255) >> 8).max(0),
            row1: (hi[1] >> 8).min(LAST),
        }
    }
}

/// A cover count: `i16` or `i32`.
trait Count: Copy + Default + PartialEq + std::ops::AddAssign + From<i8> {}
impl Count for i16 {}
impl Count for i32 {}

impl Rasterizer {
    /// Renders the silhouette seen from `eye` into `image` (row 0 at the bottom; [`FG`] for
    /// covered pixels, [`BG`] elsewhere).
    pub(crate) fn render(
        &mut self,
        mesh: &NormalisedMesh,
        eye: [f64; 3],
        image: &mut [u8],
        ext: &mut Extents,
    ) {
        let rows = look_at_rows(eye);
        if !self.reference
            && let Some(bx) = self.snap(mesh, &rows)
        {
            self.signs(mesh, &rows);
            self.cover(&mesh.edges, bx, image, ext);
            return;
        }
        image.fill(BG);
        ext.fill((0, 0));
        self.far.clear();
        self.far.extend(
            (0..mesh.xs.len())
                .map(|i| snap_vertex(&rows, [mesh.xs[i], mesh.ys[i], mesh.zs[i]]))
                .map(|[x, y]| [rint(x), rint(y)]),
        );
        for t in &mesh.triangles {
            let p = t.map(|i| self.far[i as usize]);
            fill_triangle(p, image, ext);
        }
    }

    /// Snaps every vertex into `xy` and returns the box of pixel centres their hull can
    /// cover; `None` when some coordinate is not below [`SNAP_LIMIT`] (or is NaN), in
    /// which case `xy` is not to be used, or when the box misses the image.
    fn snap(&mut self, mesh: &NormalisedMesh, rows: &[[f32; 4]; 2]) -> Option<PixelBox> {
        let n = mesh.xs.len();
        self.xy.resize(n, [0; 2]);
        // Coordinate by coordinate over whole lanes (these loops vectorise).
        let mut ok = true;
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for (k, out) in self.window.iter_mut().enumerate() {
            out.resize(n, 0.0);
            let (row, scale) = (&rows[k], [128.0, -128.0][k]);
            let input = mesh.xs.iter().zip(&mesh.ys).zip(&mesh.zs);
            for (o, ((&x, &y), &z)) in out.iter_mut().zip(input) {
                *o = window_coord(row, scale, [x, y, z]);
            }
            for &c in out.iter() {
                ok &= c.abs() < SNAP_LIMIT;
                lo[k] = if c < lo[k] { c } else { lo[k] };
                hi[k] = if c > hi[k] { c } else { hi[k] };
            }
        }
        for ((o, &x), &y) in self.xy.iter_mut().zip(&self.window[0]).zip(&self.window[1]) {
            *o = [rint_small(x), rint_small(y)];
        }
        if !ok {
            return None;
        }
        // Rounding is monotonic, so these are the bounds of the snapped coordinates.
        Some(PixelBox::new(lo.map(rint_small), hi.map(rint_small)))
    }

    /// The sign of each triangle's snapped area into `sign`, then a 0 for a missing walk
    /// (see [`Edge`]), from the snapped vertices in `xy`.
    ///
    /// A triangle's area in the view is, before snapping, -2^30 (R0 × R1) · n for its normal
    /// `n` and the first two rows `R0`, `R1` of the view matrix (y flips, and a normalised
    /// unit is 32768 units of 1/256 pixel), and snapping moves it by less than the
    /// triangle's slack (see [`SLACK_PER_LENGTH`]). So the sign is read from that product
    /// where it is beyond the slack, over whole lanes of triangles, and computed exactly
    /// from the snapped vertices for the few edge-on or tiny triangles left.
    fn signs(&mut self, mesh: &NormalisedMesh, rows: &[[f32; 4]; 2]) {
        let c = facing_direction(rows).map(|x| x as f32);
        let [nx, ny, nz, slack] = &mesh.facing;
        self.sign.clear();
        let facing = nx.iter().zip(ny).zip(nz).zip(slack);
        self.sign.extend(facing.map(|(((&x, &y), &z), &s)| {
            let d = c[0] * x + c[1] * y + c[2] * z;
            i8::from(d > s) - i8::from(d < -s)
        }));
        for (t, s) in mesh.triangles.iter().zip(self.sign.iter_mut()) {
            if *s == 0 {
                *s = exact_sign(&self.xy, t);
            }
        }
        self.sign.push(0);
    }

    /// Draws the triangles of `edges` into `image` and `ext` from the snapped vertices in
    /// `xy` and the signs in `sign` (see [`Rasterizer::signs`]), by counting at each pixel
    /// centre of `bx` how many of them cover it (every pixel outside `bx` is background).
    ///
    /// Take each triangle with the orientation that makes its snapped area positive (one of
    /// zero area covers nothing and is left out). The number of these triangles covering a
    /// point off their edges is the winding number of their summed boundary around it, and
    /// an edge shared by two of them with opposite walks cancels from that sum, exactly,
    /// since both ends snap to the same points for both. What remains is short: a closed
    /// surface's outline in this view (where a triangle facing the camera meets one facing
    /// away, the two walks add), the border of an open sheet.
    ///
    /// The winding number is counted along a ray from the pixel centre towards row 0: an
    /// edge crossing it from left to right adds its multiplicity, from right to left takes
    /// it away. The fill rule decides a pixel centre on an edge as if the centre were moved
    /// by a fixed infinitesimal offset (+ε, -ε²), the same for every triangle; with the
    /// centre so moved it lies on no edge and no vertical line through a vertex, so the
    /// count is exact for ties too: an edge from `p` to `q` with `p.x < q.x` crosses the ray
    /// of column `X` when `p.x <= X < q.x`, and lies above the centre `(X, Y)` when its
    /// edge function is positive there with the fill rule's bias, `dx (Y - p.y) - dy (X -
    /// p.x) + [dy < 0] > 0`. For each column an edge spans, that is every row from the
    /// first such `Y` down, one step added at that row; the steps summed down each column
    /// are the counts, and a pixel is covered when its count is not zero.
    fn cover(&mut self, edges: &[Edge], bx: PixelBox, image: &mut [u8], ext: &mut Extents) {
        ext.fill((0, 0));
        if bx.col0 > bx.col1 || bx.row0 > bx.row1 {
            image.fill(BG);
            return;
        }
        // Every pixel outside the box is background; `count` writes those inside.
        let (c0, c1) = (bx.col0 as usize, bx.col1 as usize);
        let (top, bottom) = (
            IMAGE_SIZE - 1 - bx.row1 as usize,
            IMAGE_SIZE - 1 - bx.row0 as usize,
        );
        image[..top * IMAGE_SIZE].fill(BG);
        image[(bottom + 1) * IMAGE_SIZE..].fill(BG);
        for row in image[top * IMAGE_SIZE..(bottom + 1) * IMAGE_SIZE].chunks_exact_mut(IMAGE_SIZE) {
            row[..c0].fill(BG);
            row[c1 + 1..].fill(BG);
        }
        let (xy, sign) = (&self.xy, &self.sign);
        self.boundary.clear();
        let mut total = 0u64;
        for e in edges {
            let k = sign[e.tri[0] as usize] * e.dir[0] + sign[e.tri[1] as usize] * e.dir[1];
            if k != 0 {
                self.boundary.push((e.a, e.b, k));
                total += u64::from(k.unsigned_abs());
            }
        }
        // No count exceeds the boundary's total multiplicity.
        if total <= i16::MAX as u64 {
            self.steps16.resize(PIXELS, 0);
            count(&self.boundary, xy, bx, &mut self.steps16, image, ext);
        } else {
            self.steps32.resize(PIXELS, 0);
            count(&self.boundary, xy, bx, &mut self.steps32, image, ext);
        }
    }
}

/// -(R0 × R1) for the first two rows of the view matrix: a triangle's area in the view is,
/// before snapping, 2^30 times its normal's product with this (see [`Rasterizer::signs`]).
fn facing_direction(rows: &[[f32; 4]; 2]) -> [f64; 3] {
    let [r0, r1] = rows.map(|r| [r[0], r[1], r[2]].map(f64::from));
    [
        r0[2] * r1[1] - r0[1] * r1[2],
        r0[0] * r1[2] - r0[2] * r1[0],
        r0[1] * r1[0] - r0[0] * r1[1],
    ]
}

/// The sign of the snapped area of triangle `t` of the vertices `xy` (coordinates below
/// 2^22, so the differences fit in `i32` and their products in `i64`).
#[inline]
fn exact_sign(xy: &[[i32; 2]], t: &[u32; 3]) -> i8 {
    let [a, b, c] = t.map(|i| xy[i as usize]);
    let area = i64::from(b[0] - a[0]) * i64::from(c[1] - a[1])
        - i64::from(b[1] - a[1]) * i64::from(c[0] - a[0]);
    area.signum() as i8
}

/// Adds the boundary's steps into `steps` (zero outside what this adds), then sums them
/// down the columns of `bx` into `image` and `ext`, leaving `steps` zero again (see
/// [`Rasterizer::cover`]).
fn count<T: Count>(
    boundary: &[(u32, u32, i8)],
    xy: &[[i32; 2]],
    bx: PixelBox,
    steps: &mut [T],
    image: &mut [u8],
    ext: &mut Extents,
) {
    for &(a, b, k) in boundary {
        let (pa, pb) = (xy[a as usize], xy[b as usize]);
        match pa[0].cmp(&pb[0]) {
            std::cmp::Ordering::Less => add_edge(pa, pb, k, bx, steps),
            std::cmp::Ordering::Greater => add_edge(pb, pa, -k, bx, steps),
            std::cmp::Ordering::Equal => {}
        }
    }
    let (c0, c1) = (bx.col0 as usize, bx.col1 as usize);
    let mut sums = [T::default(); IMAGE_SIZE];
    let sums = &mut sums[c0..=c1];
    for row in bx.row0 as usize..=bx.row1 as usize {
        let mem_row = IMAGE_SIZE - 1 - row;
        let at = mem_row * IMAGE_SIZE;
        let out = &mut image[at + c0..=at + c1];
        let row_steps = &mut steps[row * IMAGE_SIZE + c0..=row * IMAGE_SIZE + c1];
        for ((s, d), o) in sums
            .iter_mut()
            .zip(row_steps.iter_mut())
            .zip(out.iter_mut())
        {
            *s += *d;
            *d = T::default();
            *o = if *s == T::default() { BG } else { FG };
        }
        ext[mem_row] = row_extent(&image[at..at + IMAGE_SIZE]);
    }
}

/// The steps of the edge from `p` to `q` (`p.x < q.x`, walked `k` times) on the rays of
/// the columns of `bx` it spans (see [`Rasterizer::cover`]): the first row whose centre
/// lies below the edge, found for each column by exact integer stepping.
#[inline(always)]
fn add_edge<T: Count>(p: [i32; 2], q: [i32; 2], k: i8, bx: PixelBox, steps: &mut [T]) {
    // Columns X = 256 c with p.x <= X < q.x.
    let c_lo = ((p[0] + 255) >> 8).max(bx.col0);
    let c_hi = (((q[0] + 255) >> 8) - 1).min(bx.col1);
    if c_lo > c_hi {
        return;
    }
    let (dx, dy) = (i64::from(q[0] - p[0]), i64::from(q[1] - p[1]));
    // Row Y = 256 r lies below the edge when 256 dx r > dx p.y + dy (X - p.x) - [dy < 0],
    // that is from r = floor(m / (256 dx)) + 1 on, where m grows by 256 dy per column.
    let m =
        dx * i64::from(p[1]) + dy * (256 * i64::from(c_lo) - i64::from(p[0])) - i64::from(dy < 0);
    let mut s = Stepper::new(m, 256 * dx, 256 * dy);
    let (row0, row1) = (i64::from(bx.row0), i64::from(bx.row1));
    let k = T::from(k);
    for c in c_lo as usize..=c_hi as usize {
        let r = s.q + 1;
        if r <= row1 {
            steps[r.max(row0) as usize * IMAGE_SIZE + c] += k;
        }
        s.next();
    }
}

/// The extent of one image row: the half-open range from its first to its last
/// foreground pixel, `(0, 0)` for a row without one.
#[inline]
fn row_extent(row: &[u8]) -> (u16, u16) {
    const _: () = assert!(FG == 0 && BG == 255 && IMAGE_SIZE.is_multiple_of(8));
    // A word's foreground bytes as 0xff bytes.
    let fg = |i: usize| !u64::from_le_bytes(std::array::from_fn(|j| row[8 * i + j]));
    let words = IMAGE_SIZE / 8;
    let Some(first) = (0..words).find(|&i| fg(i) != 0) else {
        return (0, 0);
    };
    let last = (first..words).rev().find(|&i| fg(i) != 0).unwrap_or(first);
    let lo = 8 * first + (fg(first).trailing_zeros() / 8) as usize;
    let hi = 8 * last + ((63 - fg(last).leading_zeros()) / 8) as usize;
    (lo as u16, hi as u16 + 1)
}

/// A vertex in memory coordinates before snapping, 1/256 pixel units (y down).
#[inline(always)]
fn snap_vertex(rows: &[[f32; 4]; 2], v: [f32; 3]) -> [f32; 2] {
    [
        window_coord(&rows[0], 128.0, v),
        window_coord(&rows[1], -128.0, v),
    ]
}

/// One coordinate of [`snap_vertex`]: the view row `row` applied to `v`, then the viewport
/// (`scale` is 128 for x and -128 for y: glOrtho(-1, 1, -1, 1, 0, 2) keeps x and y, and the
/// window framebuffer flips y), the half-pixel offset and the 1/256-pixel grid.
#[inline(always)]
fn window_coord(row: &[f32; 4], scale: f32, v: [f32; 3]) -> f32 {
    let c = row[0] * v[0] + row[1] * v[1] + row[2] * v[2] + row[3];
    (c * scale + 128.0 - 0.5) * 256.0
}

/// [`rint`] for |v| < 2^22 (any value otherwise), in integer arithmetic that vectorises:
/// v + 1.5 × 2^23 rounds to an integer in [2^23, 2^24], where consecutive floats are
/// consecutive integers, so its bits minus those of 1.5 × 2^23 are `(v + M) - M`.
#[inline(always)]
fn rint_small(v: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0;
    (v + MAGIC).to_bits() as i32 - MAGIC.to_bits() as i32
}

/// Round half to even, as `f32::round_ties_even` (which calls `rintf` without SSE4.1):
/// adding and subtracting 1.5 × 2^23 rounds in the FPU's default mode when |v| < 2^22.
#[inline]
fn rint(v: f32) -> i64 {
    const MAGIC: f32 = 12_582_912.0;
    if v.abs() < 4_194_304.0 {
        ((v + MAGIC) - MAGIC) as i64
    } else {
        v.round_ties_even() as i64
    }
}

/// Bounding boxes narrower than this many pixels are tested pixel by pixel.
const SMALL: i64 = 8;

/// Largest `c` with `c * d < a` for `d > 0`.
fn last_below(a: i64, d: i64) -> i64 {
    (a - 1).div_euclid(d)
}

/// Fills one triangle given in snapped memory coordinates (1/256 pixel, y down), for any
/// coordinates: the path of views with a vertex beyond [`SNAP_LIMIT`], and the reference
/// the tests hold [`Rasterizer::cover`] to.
fn fill_triangle(p: [[i64; 2]; 3], image: &mut [u8], ext: &mut Extents) {
    fill_triangle_with(p, image, ext, SMALL);
}

/// [`fill_triangle`] with the pixel-by-pixel path for boxes narrower than `small` pixels.
fn fill_triangle_with(mut p: [[i64; 2]; 3], image: &mut [u8], ext: &mut Extents, small: i64) {
    let area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if area == 0 {
        return;
    }
    if area < 0 {
        p.swap(1, 2);
    }
    const ONE: i64 = 256;
    let min_x = p.iter().map(|q| q[0]).min().unwrap_or(0);
    let max_x = p.iter().map(|q| q[0]).max().unwrap_or(0);
    let min_y = p.iter().map(|q| q[1]).min().unwrap_or(0);
    let max_y = p.iter().map(|q| q[1]).max().unwrap_or(0);
    let col0 = (-last_below(-min_x + 1, ONE)).max(0); // ceil(min_x / 256)
    let col1 = max_x.div_euclid(ONE).min(IMAGE_SIZE as i64 - 1);
    let row0 = (-last_below(-min_y + 1, ONE)).max(0);
    let row1 = max_y.div_euclid(ONE).min(IMAGE_SIZE as i64 - 1);
    if col0 > col1 || row0 > row1 {
        return;
    }
    // Edge i from p[i] to p[i+1]: E(X, Y) = dx (Y - y_i) - dy (X - x_i) > 0 inside, with
    // E = 0 inside on left edges (dy < 0) and bottom edges (dy = 0, dx < 0).
    let edges: [(i64, i64, i64, i64); 3] = [0, 1, 2].map(|i| {
        let (a, b) = (p[i], p[(i + 1) % 3]);
        (b[0] - a[0], b[1] - a[1], a[0], a[1])
    });
    let biases = edges.map(|(dx, dy, _, _)| i64::from(dy < 0 || (dy == 0 && dx < 0)));
    if col1 - col0 < small {
        // A narrow triangle: evaluate the three edge functions at every pixel centre of its
        // bounding box, stepping them incrementally (the same integers as the spans below,
        // without a division per row).
        let mut e_row: [i64; 3] = std::array::from_fn(|k| {
            let (dx, dy, x0, y0) = edges[k];
            dx * (row0 * ONE - y0) - dy * (col0 * ONE - x0) + biases[k]
        });
        let step_c = edges.map(|(_, dy, _, _)| -ONE * dy);
        let step_r = edges.map(|(dx, _, _, _)| ONE * dx);
        for row in row0..=row1 {
            let mem_row = IMAGE_SIZE - 1 - row as usize;
            let mut e = e_row;
            let (mut lo, mut hi) = (i64::MAX, -1);
            for c in col0..=col1 {
                if e[0] > 0 && e[1] > 0 && e[2] > 0 {
                    lo = lo.min(c);
                    hi = c;
                }
                for k in 0..3 {
                    e[k] += step_c[k];
                }
            }
            if lo <= hi {
                fill_span(image, ext, mem_row, lo, hi);
            }
            for k in 0..3 {
                e_row[k] += step_r[k];
            }
        }
        return;
    }
    for row in row0..=row1 {
        let y = row * ONE;
        let mut lo = col0;
        let mut hi = col1;
        for (&(dx, dy, x0, y0), &bias) in edges.iter().zip(&biases) {
            // A + B c > 0 with A = dx (y - y0) + dy x0 + bias, B = -256 dy.
            let a = dx * (y - y0) + dy * x0 + bias;
            let b = -ONE * dy;
            if b > 0 {
                // The smallest c with b c > -a, i.e. b c >= 1 - a.
                lo = lo.max(last_below(1 - a, b) + 1);
            } else if b < 0 {
                hi = hi.min(last_below(a, -b));
            } else if a <= 0 {
                hi = lo - 1;
            }
        }
        if lo <= hi {
            fill_span(image, ext, IMAGE_SIZE - 1 - row as usize, lo, hi);
        }
    }
}

/// Bytes `at..at + L` of `image` as the low bytes of a little-endian word whose other
/// bytes are [`BG`].
#[inline(always)]
fn load<const L: usize>(image: &[u8], at: usize) -> u64 {
    let mut w = [BG; 8];
    w[..L].copy_from_slice(&image[at..at + L]);
    u64::from_le_bytes(w)
}

/// `q = floor(n / d)` and `r = n mod d` of a numerator `n` that grows by a fixed step at
/// each [`Stepper::next`] (`step = qd d + rd`, `0 <= rd < d`), stepped exactly without a
/// division.
struct Stepper {
    q: i64,
    r: i64,
    d: i64,
    qd: i64,
    rd: i64,
}

impl Stepper {
    fn new(n: i64, d: i64, step: i64) -> Self {
        Stepper {
            q: n.div_euclid(d),
            r: n.rem_euclid(d),
            d,
            qd: step.div_euclid(d),
            rd: step.rem_euclid(d),
        }
    }

    #[inline(always)]
    fn next(&mut self) {
        self.q += self.qd;
        self.r += self.rd;
        if self.r >= self.d {
            self.r -= self.d;
            self.q += 1;
        }
    }
}

/// Widens the extent of memory row `mem_row` to cover columns `lo..end`.
#[inline(always)]
fn widen(ext: &mut Extents, mem_row: usize, lo: u16, end: u16) {
    let e = &mut ext[mem_row];
    *e = if e.0 < e.1 {
        (e.0.min(lo), e.1.max(end))
    } else {
        (lo, end)
    };
}

/// Fills columns `lo..=hi` of memory row `mem_row` and widens its extent.
#[inline]
fn fill_span(image: &mut [u8], ext: &mut Extents, mem_row: usize, lo: i64, hi: i64) {
    let start = mem_row * IMAGE_SIZE;
    let (l, h) = (lo as usize, hi as usize);
    if h - l < 8 && l <= IMAGE_SIZE - 8 {
        // A short span as one eight-byte write (a memset call costs more).
        let at = start + l;
        let keep = !(u64::MAX >> (8 * (7 - (h - l))));
        let w = (load::<8>(image, at) & keep).to_le_bytes();
        image[at..at + 8].copy_from_slice(&w);
    } else {
        image[start + l..=start + h].fill(FG);
    }
    widen(ext, mem_row, lo as u16, hi as u16 + 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Renders the 100 views of `mesh` by counting and with [`fill_triangle`] for every
    /// triangle, and checks that every pixel and extent agrees; returns how many boundary
    /// edges the views counted and how many edges the mesh has in all views.
    fn counting_draws_what_filling_draws(mesh: &NormalisedMesh) -> (usize, usize) {
        let mut counted = Rasterizer::default();
        let mut filled = Rasterizer {
            reference: true,
            ..Rasterizer::default()
        };
        let (mut a, mut b) = (vec![0u8; PIXELS], vec![0u8; PIXELS]);
        let mut ext_a = [(0u16, 0u16); IMAGE_SIZE];
        let mut ext_b = [(0u16, 0u16); IMAGE_SIZE];
        let mut boundary = 0;
        for set in crate::camera::camera_sets() {
            for eye in &set[..10] {
                counted.render(mesh, *eye, &mut a, &mut ext_a);
                boundary += counted.boundary.len();
                filled.render(mesh, *eye, &mut b, &mut ext_b);
                assert!(a == b, "{eye:?}");
                assert_eq!(ext_a, ext_b);
                assert_eq!(ext_a, crate::features::row_extents(&a));
            }
        }
        (boundary, 100 * mesh.edges.len())
    }

    /// The library shapes the rasterizer tests draw: closed, open and mixed parts, from
    /// 600 to 35,000 triangles.
    const LIBRARY: [&str; 6] = [
        "stool/stool_agne_0007.glb",
        "chair/chair_balser_0115.glb",
        "shelf/shelf_shelves.glb",
        "handcart/handcart_wheelbarrow.glb",
        "table/table_benno_0141.glb",
        "sofa/sofa_beige_sofa_2seats.glb",
    ];

    fn library_mesh(name: &str) -> NormalisedMesh {
        let library = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
        let shape = fame_geom::io::read_glb(&library.join(name)).expect(name);
        NormalisedMesh::from_shape(&shape).expect(name)
    }

    #[test]
    fn counting_draws_every_pixel_that_filling_draws() {
        let chair = fame_geom::testutil::box_chair();
        let mesh = NormalisedMesh::from_shape(&chair).expect("mesh");
        counting_draws_what_filling_draws(&mesh);
        let (mut boundary, mut edges) = (0, 0);
        for name in LIBRARY {
            let (b, e) = counting_draws_what_filling_draws(&library_mesh(name));
            boundary += b;
            edges += e;
        }
        // What makes it fast: most edges cancel.
        assert!(4 * boundary < edges, "{boundary} of {edges}");
    }

    #[test]
    fn signs_from_normals_equal_exact_signs() {
        let mut raster = Rasterizer::default();
        let (mut sure, mut all) = (0, 0);
        for name in LIBRARY {
            let mesh = library_mesh(name);
            for set in crate::camera::camera_sets() {
                for eye in &set[..10] {
                    let rows = look_at_rows(*eye);
                    assert!(raster.snap(&mesh, &rows).is_some());
                    raster.signs(&mesh, &rows);
                    assert_eq!(raster.sign.len(), mesh.triangles.len() + 1);
                    for (t, &s) in mesh.triangles.iter().zip(&raster.sign) {
                        assert_eq!(s, exact_sign(&raster.xy, t), "{name} {eye:?} {t:?}");
                    }
                    // How many of them the normals decide.
                    let [nx, ny, nz, slack] = &mesh.facing;
                    let c = facing_direction(&rows);
                    for i in 0..nx.len() {
                        let d = c[0] * f64::from(nx[i])
                            + c[1] * f64::from(ny[i])
                            + c[2] * f64::from(nz[i]);
                        sure += usize::from(d.abs() > 1.01 * f64::from(slack[i]));
                    }
                    all += nx.len();
                }
            }
        }
        assert!(sure * 10 > all * 9, "{sure} of {all}");
    }

    /// A unit cube's twelve triangles, outward facing, vertex indices from `base`.
    fn cube(base: u32) -> Vec<[u32; 3]> {
        [
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [2, 3, 7],
            [2, 7, 6],
            [1, 2, 6],
            [1, 6, 5],
            [0, 4, 7],
            [0, 7, 3],
        ]
        .iter()
        .map(|t: &[u32; 3]| t.map(|i| i + base))
        .collect()
    }

    #[test]
    fn edges_pair_the_walks_of_each_edge() {
        let identity: Vec<u32> = (0..19).collect();
        let mut t = cube(0);
        t.push([16, 17, 18]);
        let e = edges(&t, &identity);
        // A cube's 18 edges, each walked once each way, and the lone triangle's three.
        assert_eq!(e.len(), 21);
        let none = t.len() as u32;
        for edge in &e {
            assert!(edge.a < edge.b);
            if edge.a < 8 {
                assert_eq!(edge.dir[0] + edge.dir[1], 0, "{edge:?}");
                assert!(edge.tri[1] != none);
            } else {
                assert_eq!((edge.tri[1], edge.dir[1]), (none, 0), "{edge:?}");
            }
        }
        // A face walked a third time gives its edges a second record; a triangle with a
        // repeated index has one edge; welded vertices share their edges.
        let mut more = cube(0);
        more.push([0, 2, 1]);
        more.push([3, 3, 5]);
        assert_eq!(edges(&more, &identity).len(), 18 + 3 + 1);
        let weld: Vec<u32> = (0..19).map(|i| if i == 18 { 0 } else { i }).collect();
        let welded = edges(&[[0, 1, 2], [18, 2, 1]], &weld);
        assert_eq!(welded.len(), 3);
        assert!(
            welded
                .iter()
                .all(|e| e.dir[0] + e.dir[1] == 0 && e.dir[0] != 0)
        );
        assert_eq!(edges(&[[0, 1, 2], [18, 2, 1]], &identity).len(), 5);
    }

    #[test]
    fn vertices_at_one_position_are_welded() {
        let xs = [0.0, 1.0, -0.0, 0.0, 1.0];
        let ys = [0.5, 0.5, 0.5, 0.5, 0.25];
        let zs = [0.0, 0.0, 0.0, 2.0, 0.0];
        assert_eq!(weld(&xs, &ys, &zs), vec![0, 1, 0, 3, 4]);
    }

    /// Draws `triangles` of the snapped vertices `xy` (every coordinate below 2^22) by
    /// counting, with exact signs.
    fn count_snapped(
        raster: &mut Rasterizer,
        xy: &[[i32; 2]],
        triangles: &[[u32; 3]],
        image: &mut [u8],
        ext: &mut Extents,
    ) {
        let identity: Vec<u32> = (0..xy.len() as u32).collect();
        let edges = edges(triangles, &identity);
        raster.xy = xy.to_vec();
        raster.sign.clear();
        raster
            .sign
            .extend(triangles.iter().map(|t| exact_sign(xy, t)));
        raster.sign.push(0);
        let lo = [0, 1].map(|k| xy.iter().map(|p| p[k]).min().unwrap_or(0));
        let hi = [0, 1].map(|k| xy.iter().map(|p| p[k]).max().unwrap_or(0));
        raster.cover(&edges, PixelBox::new(lo, hi), image, ext);
    }

    /// Draws `triangles` of `xy` by counting and by filling, checks that they agree and
    /// returns the number of covered pixels.
    fn counting_follows_the_fill_rule(xy: &[[i32; 2]], triangles: &[[u32; 3]]) -> usize {
        let mut raster = Rasterizer::default();
        let (mut a, mut b) = (vec![0u8; PIXELS], vec![BG; PIXELS]);
        let mut ext_a = [(7u16, 9u16); IMAGE_SIZE];
        let mut ext_b = [(0u16, 0u16); IMAGE_SIZE];
        count_snapped(&mut raster, xy, triangles, &mut a, &mut ext_a);
        for t in triangles {
            fill_triangle(t.map(|i| xy[i as usize].map(i64::from)), &mut b, &mut ext_b);
        }
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "pixel {} of row {}", i % IMAGE_SIZE, i / IMAGE_SIZE);
        }
        assert_eq!(ext_a, ext_b);
        assert!(raster.steps16.iter().all(|&s| s == 0));
        assert!(raster.steps32.iter().all(|&s| s == 0));
        a.iter().filter(|&&v| v == FG).count()
    }

    #[test]
    fn counting_follows_the_fill_rule_on_random_meshes() {
        // Vertices shared by several triangles of either orientation, some on the pixel
        // grid, on half pixels or on a common line, some off the image; triangles doubled,
        // degenerate or with a repeated vertex.
        let mut next = xorshift(0x0bad_5eed_1234_5678u64);
        let mut drawn = 0;
        for case in 0..300 {
            let size = [600, 3_000, 20_000, 70_000][case % 4];
            let (ox, oy) = (next(70_000) - 8_000, next(70_000) - 8_000);
            let n = 3 + next(40) as usize;
            let xy: Vec<[i32; 2]> = (0..n)
                .map(|_| {
                    let mut q = [ox + next(size), oy + next(size)];
                    match next(7) {
                        0 => q = q.map(|v| v.div_euclid(256) * 256),
                        1 => q = q.map(|v| v.div_euclid(128) * 128),
                        // On a common pixel row or column (horizontal or vertical edges
                        // through pixel centres), or a common line between them.
                        2 => q[1] = oy.div_euclid(256) * 256 + 512,
                        3 => q[0] = ox.div_euclid(256) * 256 + 768,
                        4 => q[1] = oy + 300,
                        _ => {}
                    }
                    q.map(|v| v as i32)
                })
                .collect();
            let mut triangles: Vec<[u32; 3]> = (0..1 + next(60))
                .map(|_| [0, 1, 2].map(|_| next(n as i64) as u32))
                .collect();
            if case % 3 == 0 {
                // A fan, closed up: shared edges walked both ways.
                let k = n as u32;
                triangles.extend((1..k - 1).map(|i| [0, i, i + 1]));
                triangles.extend((1..k - 1).map(|i| [k - 1, i + 1, i]));
            }
            if case % 5 == 0 {
                let copy = triangles[0];
                triangles.push(copy);
                triangles.push([copy[0], copy[2], copy[1]]);
            }
            drawn += counting_follows_the_fill_rule(&xy, &triangles);
        }
        assert!(drawn > 200_000, "{drawn}");
    }

    #[test]
    fn ties_on_pixel_centres_follow_the_fill_rule() {
        // A strip of triangles with corners on pixel centres and half pixels, sharing
        // edges, split along either diagonal.
        let s = 256;
        let grid: Vec<[i32; 2]> = (0..6)
            .flat_map(|y| (0..6).map(move |x| [x * 3 * s, y * 2 * s + s / 2 * (x % 2)]))
            .collect();
        let mut triangles = Vec::new();
        for y in 0..5u32 {
            for x in 0..5u32 {
                let v = y * 6 + x;
                triangles.push([v, v + 1, v + 7]);
                if (x + y) % 2 == 0 {
                    triangles.push([v, v + 7, v + 6]);
                } else {
                    triangles.push([v, v + 6, v + 7]);
                }
            }
        }
        assert!(counting_follows_the_fill_rule(&grid, &triangles) > 100);
        // Axis-aligned squares from pixel centre to pixel centre, and one of them alone.
        let square = |x: i32, y: i32, w: i32| {
            [[x, y], [x + w, y], [x + w, y + w], [x, y + w]].map(|p| p.map(|v| v * s))
        };
        let mut xy = Vec::new();
        let mut triangles = Vec::new();
        for (i, (x, y, w)) in (0u32..).zip([(2, 3, 5), (7, 3, 2), (2, 8, 1), (40, 40, 1)]) {
            xy.extend(square(x, y, w));
            let v = 4 * i;
            triangles.extend([[v, v + 1, v + 2], [v, v + 2, v + 3]]);
        }
        assert_eq!(
            counting_follows_the_fill_rule(&xy, &triangles),
            25 + 4 + 1 + 1
        );
    }

    #[test]
    fn long_boundaries_count_in_i32() {
        // 12,000 separate triangles over one region: a boundary of 36,000 walks, beyond
        // what i16 counts hold, and pixels covered thousands of times.
        let mut next = xorshift(0x1357_9bdf_2468_ace0u64);
        let mut xy = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..12_000u32 {
            let (x, y) = (20_000 + next(3_000) as i32, 20_000 + next(3_000) as i32);
            xy.extend([[x, y], [x + 9_000, y + 500], [x + 2_000, y + 8_000]]);
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        assert!(counting_follows_the_fill_rule(&xy, &triangles) > 1_000);
        let mut raster = Rasterizer::default();
        let (mut img, mut ext) = (vec![0u8; PIXELS], [(0u16, 0u16); IMAGE_SIZE]);
        count_snapped(&mut raster, &xy, &triangles, &mut img, &mut ext);
        assert_eq!(raster.steps32.len(), PIXELS);
        assert!(raster.steps16.is_empty());
    }

    #[test]
    fn tracked_extents_equal_scanned_extents() {
        let chair = fame_geom::testutil::box_chair();
        let mesh = NormalisedMesh::from_shape(&chair).expect("mesh");
        let mut raster = Rasterizer::default();
        let mut img = vec![0u8; PIXELS];
        let mut ext = [(0u16, 0u16); IMAGE_SIZE];
        for eye in &crate::camera::camera_sets()[3][..10] {
            raster.render(&mesh, *eye, &mut img, &mut ext);
            assert_eq!(ext, crate::features::row_extents(&img));
            assert!(ext.iter().any(|e| e.0 < e.1));
        }
    }

    /// A seeded xorshift stream of integers in `0..n` (tests only).
    fn xorshift(mut seed: u64) -> impl FnMut(i64) -> i64 {
        move |n: i64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % n as u64) as i64
        }
    }

    /// Pixel-by-pixel reference of the fill rule: all three edge functions positive, zero
    /// counting as inside on left and bottom-of-memory edges.
    fn covered_reference(mut p: [[i64; 2]; 3], x: i64, y: i64) -> bool {
        let area =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if area == 0 {
            return false;
        }
        if area < 0 {
            p.swap(1, 2);
        }
        (0..3).all(|i| {
            let (a, b) = (p[i], p[(i + 1) % 3]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let e = dx * (y - a[1]) - dy * (x - a[0]);
            e > 0 || (e == 0 && (dy < 0 || (dy == 0 && dx < 0)))
        })
    }

    #[test]
    fn narrow_and_wide_triangles_follow_the_reference_rule() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15u64);
        for case in 0..1000 {
            // Sizes from sub-pixel to most of the image; some vertices on the pixel grid.
            let size = [300, 2_000, 6_000, 40_000][case % 4];
            let (ox, oy) = (next(60_000), next(60_000));
            let mut p: [[i64; 2]; 3] = std::array::from_fn(|_| {
                let mut q = [ox + next(size), oy + next(size)];
                if next(3) == 0 {
                    q = q.map(|v| v / 256 * 256);
                }
                q
            });
            if case < 2 {
                // The line of the first edge has edge function -1 at the pixel centre
                // (9984, 3328) between its end points: a span bound falls exactly there.
                let third = [[8_000, 6_000], [9_000, 1_000]][case];
                p = [[9_719, 3_454], [10_575, 3_047], third];
            } else if case % 2 == 1 {
                // A nearly horizontal edge (|dy| of 1 or 2 sub-pixels) on a wide triangle:
                // the span bounds then fall exactly on pixel centres now and then.
                p[1] = [
                    p[0][0] + 3_000 + next(3_000),
                    p[0][1] + [-2, -1, 1, 2][case % 4],
                ];
                p[2] = [p[0][0] + next(6_000), p[0][1] + next(4_000) - 2_000];
            }
            // Spans only, the default split, pixels only.
            for small in [0, SMALL, i64::MAX] {
                let mut img = vec![BG; PIXELS];
                let mut ext = [(0u16, 0u16); IMAGE_SIZE];
                fill_triangle_with(p, &mut img, &mut ext, small);
                for row in 0..IMAGE_SIZE as i64 {
                    for col in 0..IMAGE_SIZE as i64 {
                        let mem = (IMAGE_SIZE - 1 - row as usize) * IMAGE_SIZE + col as usize;
                        let want = covered_reference(p, col * 256, row * 256);
                        assert_eq!(
                            img[mem] == FG,
                            want,
                            "case {case} {small} {p:?} ({col}, {row})"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rint_rounds_half_to_even() {
        for i in -2000..2000 {
            for f in [0.0f32, 0.25, 0.5, 0.75, 0.499_999_97, 0.500_000_06] {
                let v = i as f32 + f;
                assert_eq!(rint(v), v.round_ties_even() as i64, "{v}");
                assert_eq!(rint(v * 37.0), (v * 37.0).round_ties_even() as i64, "{v}");
            }
        }
        assert_eq!(rint(1.0e7), 10_000_000);
        assert_eq!(rint(-8_388_609.0), -8_388_609);
    }

    #[test]
    fn last_below_is_exact() {
        for a in -20..20 {
            for d in 1..5 {
                let c = last_below(a, d);
                assert!(c * d < a && (c + 1) * d >= a, "a={a} d={d} c={c}");
            }
        }
    }

    #[test]
    fn shared_edge_pixels_are_filled_once() {
        // Two triangles of a square split along its diagonal: every pixel centre inside the
        // square is covered exactly once (the fill rule gives each boundary pixel one owner).
        let sq = [[1000i64, 1000], [9000, 1100], [8800, 9000], [900, 8700]];
        let mut ext = [(0u16, 0u16); IMAGE_SIZE];
        let mut a = vec![BG; PIXELS];
        let mut b = vec![BG; PIXELS];
        fill_triangle([sq[0], sq[1], sq[2]], &mut a, &mut ext);
        fill_triangle([sq[0], sq[2], sq[3]], &mut b, &mut ext);
        let both = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| **x == FG && **y == FG)
            .count();
        assert_eq!(both, 0);
        let mut whole = vec![BG; PIXELS];
        fill_triangle([sq[0], sq[1], sq[2]], &mut whole, &mut ext);
        fill_triangle([sq[0], sq[2], sq[3]], &mut whole, &mut ext);
        let n = whole.iter().filter(|&&v| v == FG).count();
        assert!(n > 900, "{n}");
    }

    #[test]
    fn pixel_on_edges_follows_the_fill_rule() {
        // Axis-aligned square from pixel centre 2 to pixel centre 5 in x and y (memory coords):
        // left (x = 2) and bottom-of-memory (y = 5) edges are in, right and top are out.
        let s = 256;
        let q = [
            [2 * s, 2 * s],
            [5 * s, 2 * s],
            [5 * s, 5 * s],
            [2 * s, 5 * s],
        ];
        let mut img = vec![BG; PIXELS];
        let mut ext = [(0u16, 0u16); IMAGE_SIZE];
        fill_triangle([q[0], q[1], q[2]], &mut img, &mut ext);
        fill_triangle([q[0], q[2], q[3]], &mut img, &mut ext);
        let covered = |x: usize, y_mem: usize| img[(IMAGE_SIZE - 1 - y_mem) * IMAGE_SIZE + x] == FG;
        for y in 0..8 {
            for x in 0..8 {
                let expect = (2..5).contains(&x) && (3..=5).contains(&y);
                assert_eq!(covered(x, y), expect, "x={x} y={y}");
            }
        }
    }

    #[test]
    fn rint_small_equals_rint_below_the_limit() {
        let mut v = -SNAP_LIMIT;
        let mut checked = 0u64;
        // Every float step near the limit, ties and their neighbours everywhere.
        while v < SNAP_LIMIT {
            let u = v.next_up();
            if u.abs() < SNAP_LIMIT {
                assert_eq!(i64::from(rint_small(u)), rint(u), "{u}");
                checked += 1;
            }
            let a = v.abs();
            v = if a > 4_194_000.0 {
                u
            } else if a < 4.0 {
                v + 1.0 / 128.0
            } else {
                v + a / 997.0 + 0.5
            };
        }
        for i in -5000..5000 {
            for f in [0.0f32, 0.25, 0.5, 0.75, 0.499_999_97, 0.500_000_06] {
                let v = i as f32 * 37.0 + f;
                assert_eq!(i64::from(rint_small(v)), rint(v), "{v}");
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    #[test]
    fn a_far_vertex_switches_to_the_generic_path_with_the_same_pixels() {
        let chair = fame_geom::testutil::box_chair();
        let mesh = NormalisedMesh::from_shape(&chair).expect("mesh");
        let mut far = mesh.clone();
        // An unreferenced vertex beyond the snapping limit: every triangle of the view then
        // takes `fill_triangle`.
        far.xs.push(1.0e9);
        far.ys.push(0.0);
        far.zs.push(0.0);
        let mut raster = Rasterizer::default();
        let rows = look_at_rows(crate::camera::camera_sets()[0][0]);
        assert!(raster.snap(&mesh, &rows).is_some());
        assert!(raster.snap(&far, &rows).is_none());
        let (mut a, mut b) = (vec![0u8; PIXELS], vec![0u8; PIXELS]);
        let mut ext_a = [(0u16, 0u16); IMAGE_SIZE];
        let mut ext_b = [(0u16, 0u16); IMAGE_SIZE];
        for eye in &crate::camera::camera_sets()[5][..10] {
            raster.render(&mesh, *eye, &mut a, &mut ext_a);
            raster.render(&far, *eye, &mut b, &mut ext_b);
            assert!(a == b);
            assert_eq!(ext_a, ext_b);
            assert!(a.contains(&FG));
        }
    }
}
