//! Normalisation and the orthographic silhouette rasterizer.
//!
//! The rasterizer reproduces what v1.8 gets from OpenGL on Mesa's llvmpipe: the GLU
//! `gluLookAt` view matrix and the vertex transform in `f32`, the viewport transform, vertices
//! snapped to 1/256 pixel (round half to even) after the half-pixel offset, and integer edge
//! functions with llvmpipe's fill convention for a window framebuffer (`y = 0` at the top of
//! memory, bottom-left rule there: left edges and the edges at the bottom of memory are
//! inside). The image is returned in `glReadPixels` order, row 0 at the bottom.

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
/// then converted to `f32` as `glVertex3d` does.
#[derive(Clone, Debug)]
pub(crate) struct NormalisedMesh {
    pub(crate) vertices: Vec<[f32; 3]>,
    pub(crate) triangles: Vec<[u32; 3]>,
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
        let vertices = vertices
            .iter()
            .map(|v| [0, 1, 2].map(|k| ((v[k] + translate[k]) * scale) as f32))
            .collect();
        Ok(NormalisedMesh {
            vertices,
            triangles,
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

/// Reusable buffers for rendering.
#[derive(Default)]
pub(crate) struct Rasterizer {
    snapped: Vec<[i64; 2]>,
}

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
        self.snapped.clear();
        self.snapped.extend(mesh.vertices.iter().map(|v| {
            let x = rows[0][0] * v[0] + rows[0][1] * v[1] + rows[0][2] * v[2] + rows[0][3];
            let y = rows[1][0] * v[0] + rows[1][1] * v[1] + rows[1][2] * v[2] + rows[1][3];
            // glOrtho(-1, 1, -1, 1, 0, 2) keeps x and y; the window framebuffer flips y.
            let xw = x * 128.0 + 128.0;
            let yw = y * -128.0 + 128.0;
            [rint((xw - 0.5) * 256.0), rint((yw - 0.5) * 256.0)]
        }));
        for t in &mesh.triangles {
            let p = [
                self.snapped[t[0] as usize],
                self.snapped[t[1] as usize],
                self.snapped[t[2] as usize],
            ];
            fill_triangle(p, image, ext);
        }
    }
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

/// Fills one triangle given in snapped memory coordinates (1/256 pixel, y down).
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

/// Fills columns `lo..=hi` of memory row `mem_row` and widens its extent.
#[inline]
fn fill_span(image: &mut [u8], ext: &mut Extents, mem_row: usize, lo: i64, hi: i64) {
    let start = mem_row * IMAGE_SIZE;
    image[start + lo as usize..=start + hi as usize].fill(FG);
    let e = &mut ext[mem_row];
    let (lo, end) = (lo as u16, hi as u16 + 1);
    *e = if e.0 < e.1 {
        (e.0.min(lo), e.1.max(end))
    } else {
        (lo, end)
    };
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |n: i64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % n as u64) as i64
        };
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
}
