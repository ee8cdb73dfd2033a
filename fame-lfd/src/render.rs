//! Normalisation and the orthographic silhouette rasterizer.
//!
//! The rasterizer reproduces what v1.8 gets from OpenGL on Mesa's llvmpipe: the GLU
//! `gluLookAt` view matrix and the vertex transform in `f32`, the viewport transform, vertices
//! snapped to 1/256 pixel (round half to even) after the half-pixel offset, and integer edge
//! functions with llvmpipe's fill convention for a window framebuffer (`y = 0` at the top of
//! memory, bottom-left rule there: left edges and the edges at the bottom of memory are
//! inside). The image is returned in `glReadPixels` order, row 0 at the bottom.
//!
//! High-poly meshes are mostly triangles of a pixel or less at 256 pixels, so the per-view
//! work is kept per triangle small: vertices are snapped once per view into `i32`, boxes
//! without a pixel centre and triangles over already covered pixels are dropped early, and
//! narrow triangles test a few pixel centres per row in `i32` lanes (see [`fill_fast`]).
//!
//! Of a closed surface only the triangles facing one way are drawn (see
//! [`NormalisedMesh::closed`]): every pixel that a closed surface covers is covered by one of
//! its triangles of each orientation, so the other half changes no pixel.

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
    /// The triangles, those of closed components first (the order of triangles changes no
    /// pixel: a silhouette is their union).
    pub(crate) triangles: Vec<[u32; 3]>,
    /// How many of the first `triangles` form closed components.
    ///
    /// A component (triangles connected through shared vertex indices) is closed when each
    /// of its edges is walked as often from `a` to `b` as from `b` to `a`: its triangles are
    /// then a 2-cycle, and so are their images in the plane, whatever the projection and the
    /// snapping (a vertex snaps to one point for all its triangles). The signed number of
    /// times a 2-cycle's triangles cover a point of the plane off their edges is 0, so a
    /// point covered by one of them is covered by one of each orientation. The fill rule
    /// decides pixel centres on an edge as if the centre were moved by a fixed infinitesimal
    /// offset (to the right, then up in memory: a left edge holds it, and a bottom edge), the
    /// same for every triangle, so it holds at pixel centres too: drawing only the
    /// triangles of positive area of a closed component gives the same pixels as drawing
    /// them all. A component with one unmatched edge is drawn whole.
    pub(crate) closed: usize,
}

/// `triangles` reordered with those of closed components (see [`NormalisedMesh::closed`])
/// first, each part in its given order, and how many those are. `vertices` is the number of
/// vertices (every index is below it).
fn closed_first(vertices: usize, triangles: Vec<[u32; 3]>) -> (Vec<[u32; 3]>, usize) {
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            let up = parent[parent[v as usize] as usize];
            parent[v as usize] = up;
            v = up;
        }
        v
    }
    let mut parent: Vec<u32> = (0..vertices as u32).collect();
    for t in &triangles {
        for k in 1..3 {
            let (a, b) = (root(&mut parent, t[0]), root(&mut parent, t[k]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    // Each directed edge as its undirected key and direction, sorted: a key's run sums to 0
    // exactly when the edge is walked as often each way.
    let mut edges: Vec<u64> = Vec::with_capacity(3 * triangles.len());
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                let key = u64::from(a.min(b)) << 32 | u64::from(a.max(b));
                edges.push(key << 1 | u64::from(a > b));
            }
        }
    }
    edges.sort_unstable();
    let mut open = vec![false; vertices];
    for run in edges.chunk_by(|x, y| x >> 1 == y >> 1) {
        let back = run.iter().filter(|&&e| e & 1 == 1).count();
        if 2 * back != run.len() {
            let v = (run[0] >> 33) as u32;
            let r = root(&mut parent, v);
            open[r as usize] = true;
        }
    }
    let (mut closed, mut rest): (Vec<[u32; 3]>, Vec<[u32; 3]>) = (Vec::new(), Vec::new());
    for t in triangles {
        if open[root(&mut parent, t[0]) as usize] {
            rest.push(t);
        } else {
            closed.push(t);
        }
    }
    let n = closed.len();
    closed.extend(rest);
    (closed, n)
}

impl NormalisedMesh {
    /// Normalises triangles given as `f64` vertices and indices (all indices must be valid).
    fn new(vertices: &[[f64; 3]], triangles: Vec<[u32; 3]>) -> Result<Self, LfdError> {
        if triangles.is_empty() {
            return Err(LfdError::EmptyGeometry);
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
        let (triangles, closed) = closed_first(vertices.len(), triangles);
        Ok(NormalisedMesh {
            xs: coord(0),
            ys: coord(1),
            zs: coord(2),
            triangles,
            closed,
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

/// Reusable buffers for rendering: the snapped vertices of the current view.
#[derive(Default)]
pub(crate) struct Rasterizer {
    xy: Vec<[i32; 2]>,
    /// The snapped vertices when a view has coordinates beyond [`SNAP_LIMIT`].
    far: Vec<[i64; 2]>,
    /// Draw both orientations of closed components too (the tests compare the two).
    all_faces: bool,
}

/// Snapped coordinates below this magnitude (1/256 pixel, 2^14 pixels) are rasterised in
/// the fast paths of [`fill_fast`]; a view with any vertex beyond it takes [`fill_triangle`]
/// for all its triangles. (A normalised mesh stays within 0.87 of the origin, about 5 % of
/// the image from its border, so this never happens for finite input.)
const SNAP_LIMIT: f32 = 4_194_304.0;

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
        image.fill(BG);
        ext.fill((0, 0));
        let rows = look_at_rows(eye);
        if self.snap(mesh, &rows) {
            // Closed components drawn one way, and everything else.
            let split = if self.all_faces { 0 } else { mesh.closed };
            let (one_way, both_ways) = mesh.triangles.split_at(split);
            for t in one_way {
                fill_fast::<true>(t.map(|i| self.xy[i as usize]), image, ext);
            }
            for t in both_ways {
                fill_fast::<false>(t.map(|i| self.xy[i as usize]), image, ext);
            }
        } else {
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
    }

    /// Snaps every vertex into `xy`; false when some coordinate is not below
    /// [`SNAP_LIMIT`] (or is NaN), in which case `xy` is not to be used.
    fn snap(&mut self, mesh: &NormalisedMesh, rows: &[[f32; 4]; 2]) -> bool {
        let n = mesh.xs.len();
        self.xy.resize(n, [0; 2]);
        let mut ok = true;
        let input = mesh.xs.iter().zip(&mesh.ys).zip(&mesh.zs);
        for (((&x, &y), &z), out) in input.zip(self.xy.iter_mut()) {
            let [sx, sy] = snap_vertex(rows, [x, y, z]);
            ok &= (sx.abs() < SNAP_LIMIT) & (sy.abs() < SNAP_LIMIT);
            *out = [rint_small(sx), rint_small(sy)];
        }
        ok
    }
}

/// A vertex in memory coordinates before snapping, 1/256 pixel units (y down).
#[inline(always)]
fn snap_vertex(rows: &[[f32; 4]; 2], v: [f32; 3]) -> [f32; 2] {
    let x = rows[0][0] * v[0] + rows[0][1] * v[1] + rows[0][2] * v[2] + rows[0][3];
    let y = rows[1][0] * v[0] + rows[1][1] * v[1] + rows[1][2] * v[2] + rows[1][3];
    // glOrtho(-1, 1, -1, 1, 0, 2) keeps x and y; the window framebuffer flips y.
    let xw = x * 128.0 + 128.0;
    let yw = y * -128.0 + 128.0;
    [(xw - 0.5) * 256.0, (yw - 0.5) * 256.0]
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
/// the tests hold [`fill_fast`] to.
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

/// Fills one triangle given in snapped memory coordinates of magnitude below
/// [`SNAP_LIMIT`]: the same pixels as [`fill_triangle`], with cheap paths for the small
/// triangles that dominate high-poly meshes. A triangle whose bounding box holds no pixel
/// centre is dropped before anything else is computed, and so is one whose candidate
/// pixels are all covered already (drawing it again changes neither pixels nor extents);
/// a box at most eight columns wide tests its pixel centres row by row in `i32`; wider ones
/// fill spans whose bounds step from row to row exactly. With `POSITIVE`, a triangle of
/// negative area (one of the other orientation of a closed component) is dropped too.
#[inline(always)]
fn fill_fast<const POSITIVE: bool>(p: [[i32; 2]; 3], image: &mut [u8], ext: &mut Extents) {
    const LAST: i32 = IMAGE_SIZE as i32 - 1;
    let (xa, xb, xc) = (p[0][0], p[1][0], p[2][0]);
    let (min_x, max_x) = (xa.min(xb).min(xc), xa.max(xb).max(xc));
    // Pixel-centre columns in [min_x, max_x]: ceil(min_x / 256) ..= floor(max_x / 256).
    let (c0, c1) = ((min_x + 255) >> 8, max_x >> 8);
    if c0 > c1 {
        return;
    }
    let (ya, yb, yc) = (p[0][1], p[1][1], p[2][1]);
    let (min_y, max_y) = (ya.min(yb).min(yc), ya.max(yb).max(yc));
    let (r0, r1) = ((min_y + 255) >> 8, max_y >> 8);
    if r0 > r1 || c1 < 0 || c0 > LAST || r1 < 0 || r0 > LAST {
        return;
    }
    if POSITIVE {
        let d = p.map(|q| q.map(i64::from));
        let area =
            (d[1][0] - d[0][0]) * (d[2][1] - d[0][1]) - (d[1][1] - d[0][1]) * (d[2][0] - d[0][0]);
        if area <= 0 {
            return;
        }
    }
    let (col0, col1, row0, row1) = (c0.max(0), c1.min(LAST), r0.max(0), r1.min(LAST));
    let (w, h) = (max_x - min_x, max_y - min_y);
    if w < 4 * 256 && h < 65_536 {
        fill_narrow::<4>(p, col0, col1, row0, row1, image, ext);
    } else if w < 8 * 256 && h < 65_536 {
        fill_narrow::<8>(p, col0, col1, row0, row1, image, ext);
    } else {
        let p = p.map(|q| q.map(i64::from));
        let [col0, col1, row0, row1] = [col0, col1, row0, row1].map(i64::from);
        fill_wide(p, col0, col1, row0, row1, image, ext);
    }
}

/// The vertices in counter-clockwise order (positive area, y down), or `None` for a
/// degenerate triangle; the products fit in `i32` for the triangles [`fill_fast`] passes
/// here (width below 2^11 and height below 2^16).
#[inline(always)]
fn oriented(mut p: [[i32; 2]; 3]) -> Option<[[i32; 2]; 3]> {
    let area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if area == 0 {
        return None;
    }
    if area < 0 {
        p.swap(1, 2);
    }
    Some(p)
}

/// Bytes `at..at + L` of `image` as the low bytes of a little-endian word whose other
/// bytes are [`BG`].
#[inline(always)]
fn load<const L: usize>(image: &[u8], at: usize) -> u64 {
    let mut w = [BG; 8];
    w[..L].copy_from_slice(&image[at..at + L]);
    u64::from_le_bytes(w)
}

/// A triangle whose bounding box is narrower than `L` pixels (so it holds at most `L`
/// pixel-centre columns; `L` is 4 or 8) and lower than 256 pixels, clipped to columns
/// `col0..=col1` and rows `row0..=row1` of the image.
///
/// Each row is read as `L` bytes from column `s = min(col0, 256 - L)`; rows whose candidate
/// pixels are all covered are skipped, and the whole triangle when every row is. The edge
/// functions are then evaluated at the `L` pixel centres from `s` of each remaining row, in
/// `i32` (every value stays below 2^30): a pixel centre outside the bounding box is outside
/// the triangle, so the lanes beyond `col0..=col1` need no mask. With `f = E + bias - 1`
/// per edge, a pixel is inside when all three `f` are non-negative, that is when the sign
/// bit of `f0 | f1 | f2` is clear.
#[inline(always)]
fn fill_narrow<const L: usize>(
    p: [[i32; 2]; 3],
    col0: i32,
    col1: i32,
    row0: i32,
    row1: i32,
    image: &mut [u8],
    ext: &mut Extents,
) {
    const _: () = assert!(FG == 0 && BG == 255);
    let s = col0.min((IMAGE_SIZE - L) as i32);
    let (c0, c1, su) = (col0 as usize, col1 as usize, s as usize);
    // Bytes col0..=col1 of the word at s (a covered run reads as zero bytes).
    let span = u64::MAX >> (8 * (7 - (c1 - c0))) << (8 * (c0 - su));
    let row_at = |row: i32| (IMAGE_SIZE - 1 - row as usize) * IMAGE_SIZE + su;
    let mut first = row0;
    while load::<L>(image, row_at(first)) & span == 0 {
        if first == row1 {
            return;
        }
        first += 1;
    }
    let Some(p) = oriented(p) else {
        return;
    };
    let mut f = [[0i32; L]; 3];
    let mut step_r = [0i32; 3];
    for k in 0..3 {
        let (a, b) = (p[k], p[(k + 1) % 3]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let bias = i32::from(dy < 0 || (dy == 0 && dx < 0));
        let f0 = dx * (first * 256 - a[1]) - dy * (s * 256 - a[0]) + bias - 1;
        for (j, l) in f[k].iter_mut().enumerate() {
            *l = f0 - 256 * dy * j as i32;
        }
        step_r[k] = 256 * dx;
    }
    for row in first..=row1 {
        // 0xff for a pixel left as it is, 0 for a covered one.
        let mut keep = [BG; 8];
        for (j, byte) in keep.iter_mut().take(L).enumerate() {
            *byte = ((f[0][j] | f[1][j] | f[2][j]) >> 31) as u8;
        }
        let keep = u64::from_le_bytes(keep);
        if keep != u64::MAX {
            let at = row_at(row);
            let w = (load::<L>(image, at) & keep).to_le_bytes();
            image[at..at + L].copy_from_slice(&w[..L]);
            let inside = !keep;
            let lo = su + (inside.trailing_zeros() / 8) as usize;
            let hi = su + ((63 - inside.leading_zeros()) / 8) as usize;
            widen(ext, IMAGE_SIZE - 1 - row as usize, lo as u16, hi as u16 + 1);
        }
        for (lanes, step) in f.iter_mut().zip(step_r) {
            for l in lanes {
                *l += step;
            }
        }
    }
}

/// The column bound one edge puts on the spans of [`fill_wide`], stepped exactly from row to
/// row: `q = floor(n / d)` and `r = n mod d` of a numerator `n` that grows by a fixed step
/// per row (`step = qd d + rd`, `0 <= rd < d`).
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

/// How an edge bounds the spans of [`fill_wide`].
#[derive(Clone, Copy, PartialEq)]
enum Side {
    /// The span starts at `q + 1` or later.
    Lo,
    /// The span ends at `q` or earlier.
    Hi,
    /// A horizontal edge: the row is empty when `q <= 0`.
    Flat,
}

/// The bound edge `k` of an oriented triangle puts on the spans of rows `row0..` (see
/// [`fill_wide`]).
#[inline(always)]
fn edge_bound(p: &[[i64; 2]; 3], k: usize, row0: i64) -> (Side, Stepper) {
    const ONE: i64 = 256;
    let (a, b) = (p[k], p[(k + 1) % 3]);
    let (dx, dy, x0, y0) = (b[0] - a[0], b[1] - a[1], a[0], a[1]);
    let bias = i64::from(dy < 0 || (dy == 0 && dx < 0));
    // Column c is inside the edge when A + B c > 0, with B = -256 dy and
    // A = dx (256 row - y0) + dy x0 + bias growing by 256 dx per row.
    let a0 = dx * (row0 * ONE - y0) + dy * x0 + bias;
    let b0 = -ONE * dy;
    if b0 > 0 {
        // The smallest c with b c > -a: floor(-a / b) + 1.
        (Side::Lo, Stepper::new(-a0, b0, -ONE * dx))
    } else if b0 < 0 {
        // The largest c with -b c < a: floor((a - 1) / -b).
        (Side::Hi, Stepper::new(a0 - 1, -b0, ONE * dx))
    } else {
        let flat = Stepper {
            q: a0,
            r: 0,
            d: i64::MAX,
            qd: ONE * dx,
            rd: 0,
        };
        (Side::Flat, flat)
    }
}

/// A wide triangle (any size) over the clipped box `col0..=col1 × row0..=row1`, as the span
/// loop of [`fill_triangle_with`] computes it, with the per-row divisions replaced by exact
/// integer stepping.
fn fill_wide(
    mut p: [[i64; 2]; 3],
    col0: i64,
    col1: i64,
    row0: i64,
    row1: i64,
    image: &mut [u8],
    ext: &mut Extents,
) {
    let area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if area == 0 {
        return;
    }
    if area < 0 {
        p.swap(1, 2);
    }
    let mut bounds = [
        edge_bound(&p, 0, row0),
        edge_bound(&p, 1, row0),
        edge_bound(&p, 2, row0),
    ];
    for row in row0..=row1 {
        let (mut lo, mut hi) = (col0, col1);
        for (side, b) in &mut bounds {
            match side {
                Side::Lo => lo = lo.max(b.q + 1),
                Side::Hi => hi = hi.min(b.q),
                Side::Flat => {
                    if b.q <= 0 {
                        hi = lo - 1;
                    }
                }
            }
            b.next();
        }
        if lo <= hi {
            fill_span(image, ext, IMAGE_SIZE - 1 - row as usize, lo, hi);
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

    /// Renders the 100 views of `mesh` with one orientation of its closed components and
    /// with both, and checks that every pixel and extent agrees.
    fn one_orientation_draws_what_both_draw(mesh: &NormalisedMesh) {
        let mut one = Rasterizer::default();
        let mut both = Rasterizer {
            all_faces: true,
            ..Rasterizer::default()
        };
        let (mut a, mut b) = (vec![0u8; PIXELS], vec![0u8; PIXELS]);
        let mut ext_a = [(0u16, 0u16); IMAGE_SIZE];
        let mut ext_b = [(0u16, 0u16); IMAGE_SIZE];
        for set in crate::camera::camera_sets() {
            for eye in &set[..10] {
                one.render(mesh, *eye, &mut a, &mut ext_a);
                both.render(mesh, *eye, &mut b, &mut ext_b);
                assert!(a == b, "{eye:?}");
                assert_eq!(ext_a, ext_b);
            }
        }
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
    fn closed_components_are_found() {
        // Two cubes and a lone triangle; then the first cube loses a face's triangle.
        let mut t = cube(0);
        t.extend(cube(8));
        t.push([16, 17, 18]);
        let (order, closed) = closed_first(19, t.clone());
        assert_eq!(closed, 24);
        assert_eq!(order[24], [16, 17, 18]);
        let mut holed = t.clone();
        holed.remove(3);
        let (order, closed) = closed_first(19, holed);
        assert_eq!(closed, 12);
        assert!(
            order[..12]
                .iter()
                .all(|t| t.iter().all(|&i| (8..16).contains(&i)))
        );
        // A face walked twice the same way is not closed; one walked both ways is (a
        // two-sided sheet covers its pixels from either side).
        let mut twice = cube(0);
        twice.push([0, 2, 1]);
        assert_eq!(closed_first(8, twice).1, 0);
        let sheet = vec![[0, 1, 2], [0, 2, 1]];
        assert_eq!(closed_first(3, sheet).1, 2);
        // A triangle with a repeated index has no edge of its own to match.
        let mut degenerate = cube(0);
        degenerate.push([3, 3, 5]);
        assert_eq!(closed_first(8, degenerate).1, 13);
    }

    #[test]
    fn one_orientation_of_closed_components_draws_every_pixel() {
        // Box chair (closed boxes), then shapes of the library with open and closed parts.
        let chair = fame_geom::testutil::box_chair();
        let mesh = NormalisedMesh::from_shape(&chair).expect("mesh");
        assert_eq!(mesh.closed, mesh.triangles.len());
        one_orientation_draws_what_both_draw(&mesh);
        let library = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
        let (mut closed, mut all) = (0, 0);
        for name in [
            "stool/stool_agne_0007.glb",
            "chair/chair_balser_0115.glb",
            "shelf/shelf_shelves.glb",
            "handcart/handcart_wheelbarrow.glb",
            "table/table_benno_0141.glb",
            "sofa/sofa_beige_sofa_2seats.glb",
        ] {
            let shape = fame_geom::io::read_glb(&library.join(name)).expect(name);
            let mesh = NormalisedMesh::from_shape(&shape).expect(name);
            closed += mesh.closed;
            all += mesh.triangles.len();
            one_orientation_draws_what_both_draw(&mesh);
        }
        assert!(closed > 0 && closed < all, "{closed} of {all}");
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

    /// Triangles of every size class of [`fill_fast`] (sub-pixel, four and eight columns,
    /// wide), anywhere from off-screen to the image corners, some on the pixel grid or with
    /// nearly horizontal edges.
    fn random_triangle(next: &mut impl FnMut(i64) -> i64, t: usize) -> [[i64; 2]; 3] {
        let size = [200, 600, 1_000, 1_030, 1_500, 2_040, 2_100, 5_000, 30_000][t % 9];
        let (ox, oy) = (next(72_000) - 4_000, next(72_000) - 4_000);
        let mut p: [[i64; 2]; 3] = std::array::from_fn(|_| {
            let mut q = [ox + next(size), oy + next(size)];
            if next(4) == 0 {
                q = q.map(|v| v.div_euclid(256) * 256);
            }
            q
        });
        if next(5) == 0 {
            p[1] = [p[0][0] + next(size), p[0][1] + next(5) - 2];
        }
        p
    }

    #[test]
    fn fast_paths_draw_what_the_span_path_draws() {
        // Sequences of triangles drawn into one image, so that the skipping of covered rows
        // and triangles is exercised: after each, the fast paths and `fill_triangle` agree
        // on every pixel and every extent.
        let mut next = xorshift(0x51af_d7ed_558c_cd1du64);
        let mut drawn = 0;
        for _ in 0..30 {
            let mut fast = vec![BG; PIXELS];
            let mut span = vec![BG; PIXELS];
            let mut ext_fast = [(0u16, 0u16); IMAGE_SIZE];
            let mut ext_span = [(0u16, 0u16); IMAGE_SIZE];
            for t in 0..300 {
                let p = random_triangle(&mut next, t);
                let q = p.map(|v| v.map(|c| i32::try_from(c).expect("small")));
                fill_fast::<false>(q, &mut fast, &mut ext_fast);
                fill_triangle(p, &mut span, &mut ext_span);
                assert!(fast == span, "{p:?}");
                assert_eq!(ext_fast, ext_span, "{p:?}");
            }
            assert_eq!(ext_fast, crate::features::row_extents(&fast));
            drawn += fast.iter().filter(|&&v| v == FG).count();
        }
        assert!(drawn > 100_000, "{drawn}");
    }

    #[test]
    fn fast_paths_follow_the_reference_rule() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1du64);
        for t in 0..900 {
            let p = random_triangle(&mut next, t);
            let q = p.map(|v| v.map(|c| i32::try_from(c).expect("small")));
            let mut img = vec![BG; PIXELS];
            let mut ext = [(0u16, 0u16); IMAGE_SIZE];
            fill_fast::<false>(q, &mut img, &mut ext);
            for row in 0..IMAGE_SIZE as i64 {
                for col in 0..IMAGE_SIZE as i64 {
                    let mem = (IMAGE_SIZE - 1 - row as usize) * IMAGE_SIZE + col as usize;
                    let want = covered_reference(p, col * 256, row * 256);
                    assert_eq!(img[mem] == FG, want, "{t} {p:?} ({col}, {row})");
                }
            }
            assert_eq!(ext, crate::features::row_extents(&img));
        }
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
        assert!(raster.snap(&mesh, &rows));
        assert!(!raster.snap(&far, &rows));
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
