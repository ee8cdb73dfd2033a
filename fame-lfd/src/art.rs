//! v1.8's ART (MPEG-7 Angular Radial Transform) coefficients of one silhouette, computed in
//! two passes whose work does not grow with the pixel count.
//!
//! v1.8 samples its 101 × 101 basis look-up table bilinearly at every foreground pixel and
//! sums the samples. The sum is linear in the table, so it equals Σ over table cells of
//! (the cell's total bilinear weight) × (the cell's basis values). This module computes it
//! in that form:
//!
//! 1. **Weights, separably.** A pixel's table coordinate is `tx(x)` by column and `ty(y)` by
//!    row, so its four bilinear weights are products of a column factor and a row factor.
//!    Each image row is first reduced to one value per table column (the sums of `1 - dx`
//!    and `dx` over its foreground pixels; whole runs of foreground add precomputed sums per
//!    table column, so only the pixels at a run's ends are visited one by one), then spread
//!    over two table rows with `1 - dy` and `dy`.
//! 2. **Basis sums, folded.** The basis `cos(π n ρ / 50) e^{i m θ}` is even or odd under
//!    the reflections `x → -x` and `y → -y` of the table about its centre, so the four
//!    cells `(±x, ±y)` contribute through one cell of the first quadrant, with four signed
//!    combinations of their weights (cosines of even and of odd `m`, sines of even and of
//!    odd `m`). Only the 2,006 quadrant cells inside the table's circle are summed, over a
//!    table of their basis values laid out for those four combinations.
//!
//! Both are re-associations of v1.8's sum: the coefficients agree with the per-pixel order
//! to rounding (about 1e-15 relative; the tests hold them to 1e-12 of the per-pixel
//! reference), and a quantised byte can differ only when a coefficient falls within that of
//! a quantisation step.

use crate::features::{Extents, rows};
use crate::render::{BG, IMAGE_SIZE};
use std::sync::OnceLock;

/// Number of ART coefficients per image (12 angular × 3 radial, minus the DC term).
pub const ART_COEFFS: usize = 35;

const ART_ANGULAR: usize = 12;
const ART_RADIAL: usize = 3;
const LUT_RADIUS: f64 = 50.0;
/// The table's centre index and its radius in cells.
const CENTRE: usize = 50;
const LUT_SIZE: usize = 101;
/// Table columns and rows of the weights: v1.8 may touch index 101 (with a basis of zero).
const PAD: usize = LUT_SIZE + 1;
/// v1.8's truncated pi (its `PI` macro), kept for identical basis values.
#[allow(clippy::approx_constant)]
const PI_V18: f64 = 3.141592653;
const W: usize = IMAGE_SIZE;

/// Lanes of one weight combination: 6 angular orders of one parity × 3 radial orders, and
/// two lanes of zeros so that a combination fills whole vectors of 2 and 4 lanes.
const GROUP: usize = 20;
/// Lanes summed in one pass over the cells: two combinations.
const PASS: usize = 2 * GROUP;

/// The basis values of the first-quadrant cells inside the table's circle.
struct FoldedLut {
    /// Per cell: the weight indices (in [`PAD`] × [`PAD`] row-major order, `row * PAD +
    /// column`) of `(+x, +y)`, `(-x, +y)`, `(+x, -y)` and `(-x, -y)`, `None` where the
    /// reflection is the cell itself (on an axis).
    sources: Vec<[Option<u16>; 4]>,
    /// Per pass and cell: [`PASS`] basis values. Pass 0 holds the real parts (cosines of
    /// even `m`, then of odd `m`), pass 1 the imaginary parts (sines of even, then odd `m`),
    /// each group `m / 2 * 3 + n` for its six `m` of one parity.
    basis: [Vec<[f64; PASS]>; 2],
}

/// The lane of angular order `m` and radial order `n` in pass `m`-parity layout: the group
/// (0 for even `m`, 1 for odd) times [`GROUP`] plus the index within the group.
const fn lane(m: usize, n: usize) -> usize {
    (m % 2) * GROUP + (m / 2) * ART_RADIAL + n
}

fn folded_lut() -> &'static FoldedLut {
    static LUT: OnceLock<FoldedLut> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut sources = Vec::new();
        let mut basis = [Vec::new(), Vec::new()];
        let index = |column: usize, row: usize| Some((row * PAD + column) as u16);
        for ay in 0..=CENTRE {
            for ax in 0..=CENTRE {
                // v1.8's table cell (x, y) = (CENTRE + ax, CENTRE + ay), computed as v1.8
                // computes it, so the quadrant's values are v1.8's to the bit.
                let (fx, fy) = (ax as f64, ay as f64);
                let radius = (fx * fx + fy * fy).sqrt();
                if radius >= LUT_RADIUS {
                    continue;
                }
                let angle = fy.atan2(fx);
                let mut re = [0.0; PASS];
                let mut im = [0.0; PASS];
                for m in 0..ART_ANGULAR {
                    for n in 0..ART_RADIAL {
                        let temp = (radius * PI_V18 * n as f64 / LUT_RADIUS).cos();
                        re[lane(m, n)] = temp * (angle * m as f64).cos();
                        im[lane(m, n)] = temp * (angle * m as f64).sin();
                    }
                }
                basis[0].push(re);
                basis[1].push(im);
                let (px, mx, py, my) = (CENTRE + ax, CENTRE - ax, CENTRE + ay, CENTRE - ay);
                sources.push([
                    index(px, py),
                    (ax > 0).then_some(()).and(index(mx, py)),
                    (ay > 0).then_some(()).and(index(px, my)),
                    (ax > 0 && ay > 0).then_some(()).and(index(mx, my)),
                ]);
            }
        }
        FoldedLut { sources, basis }
    })
}

/// C's `(int)` truncation of a table coordinate, capped at the last table index (negative
/// values and NaN give 0, as `(t as usize).min(LUT_SIZE - 1)`).
#[inline(always)]
fn lut_index(t: f64) -> usize {
    (t as i32).clamp(0, LUT_SIZE as i32 - 1) as usize
}

/// Scratch buffers for ART, kept from one image to the next.
pub(crate) struct ArtScratch {
    /// Bilinear weight per table cell, `row * PAD + column`; all zero between images.
    weights: Vec<f64>,
    /// Per image column: its table column, `1 - dx` and `dx`.
    column: Vec<usize>,
    one_minus_dx: Vec<f64>,
    dx: Vec<f64>,
    /// Per table column: its first image column and the sums of `1 - dx` and of `dx` over
    /// its image columns (within the image's foreground columns).
    first: Vec<usize>,
    sum_one_minus_dx: Vec<f64>,
    sum_dx: Vec<f64>,
    /// One image row reduced to table columns; all zero between rows.
    row: Vec<f64>,
    /// The weight combinations of the cells with weight, and those cells.
    combos: Vec<[f64; 4]>,
    cells: Vec<u32>,
}

impl Default for ArtScratch {
    fn default() -> Self {
        ArtScratch {
            weights: vec![0.0; PAD * PAD],
            column: vec![0; W],
            one_minus_dx: vec![0.0; W],
            dx: vec![0.0; W],
            first: vec![0; PAD + 1],
            sum_one_minus_dx: vec![0.0; PAD],
            sum_dx: vec![0.0; PAD],
            row: vec![0.0; PAD],
            combos: Vec::new(),
            cells: Vec::new(),
        }
    }
}

/// The index of the first byte in `row[from..to]` that is (`bg`) or is not (`!bg`) the
/// background, or `to`; eight bytes at a time.
#[inline(always)]
fn next_edge(row: &[u8], mut from: usize, to: usize, bg: bool) -> usize {
    const _: () = assert!(BG == 0xff);
    while from + 8 <= to {
        let mut word = [0u8; 8];
        word.copy_from_slice(&row[from..from + 8]);
        // Non-zero bytes of `hit` mark what is searched for.
        let inverse = !u64::from_le_bytes(word);
        let hit = if bg {
            // Bytes equal to 0xff: zero bytes of the inverse (exact for the lowest one).
            inverse.wrapping_sub(0x0101_0101_0101_0101) & !inverse & 0x8080_8080_8080_8080
        } else {
            inverse
        };
        if hit != 0 {
            return from + (hit.trailing_zeros() / 8) as usize;
        }
        from += 8;
    }
    while from < to && (row[from] == BG) != bg {
        from += 1;
    }
    from
}

/// The 35 ART magnitudes in MPEG-7 order, unquantised.
///
/// v1.8 divides every coefficient by `m_Coeff[0][0]` in a loop that first sets that entry to
/// 1, so only the mean over the pixels is applied; this reproduces that.
pub(crate) fn art(
    img: &[u8],
    cx: f64,
    cy: f64,
    radius: f64,
    ext: &Extents,
    s: &mut ArtScratch,
) -> [f64; ART_COEFFS] {
    crate::features::widest(Art(img, cx, cy, radius, ext, s))
}

/// [`art`]'s arguments and body, for [`crate::features::widest`].
struct Art<'a>(&'a [u8], f64, f64, f64, &'a Extents, &'a mut ArtScratch);

impl crate::features::Kernel for Art<'_> {
    type Output = [f64; ART_COEFFS];
    #[inline(always)]
    fn run(self) -> [f64; ART_COEFFS] {
        let Art(img, cx, cy, radius, ext, s) = self;
        let mut out = [0.0; ART_COEFFS];
        if radius <= 0.0 {
            return out;
        }
        let Some((x0, x1, _, _)) = crate::features::extents_box(ext) else {
            return out;
        };
        let r_radius = LUT_RADIUS / radius;
        // Per image column: v1.8's table coordinate, its truncation and its fraction.
        for x in x0..x1 {
            let tx = (x as f64 - cx) * r_radius + LUT_RADIUS;
            let ix = lut_index(tx);
            let dx = tx - ix as f64;
            s.column[x] = ix;
            s.one_minus_dx[x] = 1.0 - dx;
            s.dx[x] = dx;
        }
        // Per table column: its image columns (consecutive, since tx grows with x) and sums.
        let (j0, j1) = (s.column[x0], s.column[x1 - 1]);
        let mut x = x0;
        for j in j0..=j1 {
            s.first[j] = x;
            let (mut a, mut b) = (0.0, 0.0);
            while x < x1 && s.column[x] == j {
                a += s.one_minus_dx[x];
                b += s.dx[x];
                x += 1;
            }
            s.sum_one_minus_dx[j] = a;
            s.sum_dx[j] = b;
        }
        s.first[j1 + 1] = x1;
        let (mut row_lo, mut row_hi) = (usize::MAX, 0);
        let mut count = 0usize;
        for (y, ex0, ex1) in rows(ext) {
            let line = &img[y * W..(y + 1) * W];
            // Reduce the row to table columns: r[j] += 1 - dx, r[j + 1] += dx per pixel.
            let mut at = ex0;
            while at < ex1 {
                let start = next_edge(line, at, ex1, false);
                if start >= ex1 {
                    break;
                }
                let end = next_edge(line, start, ex1, true);
                count += end - start;
                let (js, je) = (s.column[start], s.column[end - 1]);
                // The run's pixels one by one in its first and last table columns, and whole
                // table columns in between.
                let partial = |s: &mut ArtScratch, from: usize, to: usize| {
                    for x in from..to {
                        let j = s.column[x];
                        s.row[j] += s.one_minus_dx[x];
                        s.row[j + 1] += s.dx[x];
                    }
                };
                if js == je {
                    partial(s, start, end);
                } else {
                    let (first_end, last_start) = (s.first[js + 1], s.first[je]);
                    partial(s, start, first_end);
                    // Two passes, so that no addition waits for the one before.
                    let whole = js + 1..je;
                    for (r, &a) in s.row[whole.clone()]
                        .iter_mut()
                        .zip(&s.sum_one_minus_dx[whole.clone()])
                    {
                        *r += a;
                    }
                    for (r, &b) in s.row[js + 2..je + 1].iter_mut().zip(&s.sum_dx[whole]) {
                        *r += b;
                    }
                    partial(s, last_start, end);
                }
                at = end;
            }
            // Spread the row over table rows iy and iy + 1.
            let ty = (y as f64 - cy) * r_radius + LUT_RADIUS;
            let iy = lut_index(ty);
            let dy = ty - iy as f64;
            let (lo, hi) = (s.column[ex0], s.column[ex1 - 1] + 1);
            let (upper, lower) = s.weights[iy * PAD..(iy + 2) * PAD].split_at_mut(PAD);
            let one_minus_dy = 1.0 - dy;
            let cells = upper[lo..=hi].iter_mut().zip(&mut lower[lo..=hi]);
            for ((u, l), r) in cells.zip(&mut s.row[lo..=hi]) {
                *u += *r * one_minus_dy;
                *l += *r * dy;
                *r = 0.0;
            }
            row_lo = row_lo.min(iy);
            row_hi = row_hi.max(iy + 1);
        }
        if count == 0 {
            return out;
        }
        let acc = folded_sums(&mut s.weights, &mut s.combos, &mut s.cells);
        for row in s.weights[row_lo * PAD..(row_hi + 1) * PAD].chunks_exact_mut(PAD) {
            row[j0..=j1 + 1].fill(0.0);
        }
        let n = count as f64;
        let coeff = |m: usize, n_r: usize| {
            let (re, im) = (acc[0][lane(m, n_r)] / n, acc[1][lane(m, n_r)] / n);
            (re * re + im * im).sqrt()
        };
        out[0] = coeff(0, 1);
        out[1] = coeff(0, 2);
        let mut k = 2;
        for m in 1..ART_ANGULAR {
            for n_r in 0..ART_RADIAL {
                out[k] = coeff(m, n_r);
                k += 1;
            }
        }
        out
    }
}

/// Σ over cells of weight × basis for every lane: the real parts (pass 0) and imaginary
/// parts (pass 1), through the folded table.
fn folded_sums(
    weights: &mut [f64],
    combos: &mut Vec<[f64; 4]>,
    cells: &mut Vec<u32>,
) -> [[f64; PASS]; 2] {
    let lut = folded_lut();
    combos.clear();
    cells.clear();
    let w = |i: Option<u16>| i.map_or(0.0, |i| weights[usize::from(i)]);
    for (k, src) in lut.sources.iter().enumerate() {
        let [pp, mp, pm, mm] = src.map(w);
        if pp == 0.0 && mp == 0.0 && pm == 0.0 && mm == 0.0 {
            continue;
        }
        // Real parts: cos(m θ) is even in y, and (-1)^m under x → -x. Imaginary parts:
        // sin(m θ) is odd in y, and -(-1)^m under x → -x.
        combos.push([
            pp + mp + pm + mm,
            pp - mp + pm - mm,
            pp - mp - pm + mm,
            pp + mp - pm - mm,
        ]);
        cells.push(k as u32);
    }
    let mut out = [[0.0; PASS]; 2];
    for (pass, out) in out.iter_mut().enumerate() {
        *out = pass_sums(&lut.basis[pass], cells, combos, pass);
    }
    out
}

/// One pass of [`folded_sums`], with the widest vectors the CPU has (AVX2 or AVX-512,
/// detected at run time through `pulp`, else SSE2). Every lane is the same chain of
/// multiplications and additions in the same order (Rust never fuses them), so each width
/// gives the same bits.
fn pass_sums(
    basis: &[[f64; PASS]],
    cells: &[u32],
    combos: &[[f64; 4]],
    pass: usize,
) -> [f64; PASS] {
    crate::features::widest(PassSums(basis, cells, combos, pass))
}

/// [`pass_sums`]'s arguments and body, compiled for each vector width it is run with: 40
/// lanes in registers (ten AVX2 registers), two weight combinations per cell.
struct PassSums<'a>(&'a [[f64; PASS]], &'a [u32], &'a [[f64; 4]], usize);

impl crate::features::Kernel for PassSums<'_> {
    type Output = [f64; PASS];
    #[inline(always)]
    fn run(self) -> [f64; PASS] {
        let PassSums(basis, cells, combos, pass) = self;
        let mut sum = [0.0f64; PASS];
        for (&k, c) in cells.iter().zip(combos) {
            let (even, odd) = (c[2 * pass], c[2 * pass + 1]);
            let b = &basis[k as usize];
            let (s_even, s_odd) = sum.split_at_mut(GROUP);
            for (a, &v) in s_even.iter_mut().zip(&b[..GROUP]) {
                *a += even * v;
            }
            for (a, &v) in s_odd.iter_mut().zip(&b[GROUP..]) {
                *a += odd * v;
            }
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{
        Kernel, circularity, eccentricity, extents_box, find_center, row_extents,
    };

    /// v1.8's ART as it reads: the bilinear sample of the full 101 × 101 table at every
    /// foreground pixel, summed in pixel order.
    fn art_per_pixel(img: &[u8], cx: f64, cy: f64, radius: f64) -> [f64; ART_COEFFS] {
        let mut table = vec![[[0.0f64; 2]; ART_ANGULAR * ART_RADIAL]; PAD * PAD];
        for y in 0..LUT_SIZE {
            for x in 0..LUT_SIZE {
                let (fx, fy) = (x as f64 - LUT_RADIUS, y as f64 - LUT_RADIUS);
                let r = (fx * fx + fy * fy).sqrt();
                if r < LUT_RADIUS {
                    let angle = fy.atan2(fx);
                    for m in 0..ART_ANGULAR {
                        for n in 0..ART_RADIAL {
                            let temp = (r * PI_V18 * n as f64 / LUT_RADIUS).cos();
                            table[x * PAD + y][m * 3 + n] = [
                                temp * (angle * m as f64).cos(),
                                temp * (angle * m as f64).sin(),
                            ];
                        }
                    }
                }
            }
        }
        let r_radius = LUT_RADIUS / radius;
        let mut acc = [[0.0f64; 2]; ART_ANGULAR * ART_RADIAL];
        let mut count = 0;
        for y in 0..W {
            for x in 0..W {
                if img[y * W + x] == BG {
                    continue;
                }
                let tx = (x as f64 - cx) * r_radius + LUT_RADIUS;
                let ty = (y as f64 - cy) * r_radius + LUT_RADIUS;
                let (ix, iy) = (lut_index(tx), lut_index(ty));
                let (dx, dy) = (tx - ix as f64, ty - iy as f64);
                let corners = [
                    (ix, iy, (1.0 - dx) * (1.0 - dy)),
                    (ix + 1, iy, dx * (1.0 - dy)),
                    (ix, iy + 1, (1.0 - dx) * dy),
                    (ix + 1, iy + 1, dx * dy),
                ];
                for (b, a) in acc.iter_mut().enumerate() {
                    for (cx_, cy_, w) in corners {
                        a[0] += w * table[cx_ * PAD + cy_][b][0];
                        a[1] += w * table[cx_ * PAD + cy_][b][1];
                    }
                }
                count += 1;
            }
        }
        let n = count as f64;
        let coeff = |m: usize, r: usize| {
            let [re, im] = acc[m * 3 + r].map(|v| v / n);
            (re * re + im * im).sqrt()
        };
        let mut out = [0.0; ART_COEFFS];
        out[0] = coeff(0, 1);
        out[1] = coeff(0, 2);
        let mut k = 2;
        for m in 1..ART_ANGULAR {
            for r in 0..ART_RADIAL {
                out[k] = coeff(m, r);
                k += 1;
            }
        }
        out
    }

    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// Random blobs, holes and speckle, so that runs start and end everywhere.
    fn random_image(seed: u64) -> Vec<u8> {
        let mut next = xorshift(seed);
        let mut img = vec![BG; W * W];
        let (cx, cy) = (60 + next() % 136, 60 + next() % 136);
        let (rx, ry) = (10 + next() % 50, 10 + next() % 50);
        for y in 0..W {
            for x in 0..W {
                let (dx, dy) = (x as f64 - cx as f64, y as f64 - cy as f64);
                let e = (dx / rx as f64).powi(2) + (dy / ry as f64).powi(2);
                let hole = next().is_multiple_of(7);
                if (e < 1.0 && !hole) || next().is_multiple_of(97) {
                    img[y * W + x] = 0;
                }
            }
        }
        img
    }

    #[test]
    fn art_equals_the_per_pixel_sum_to_rounding() {
        let mut scratch = ArtScratch::default();
        for seed in 1..40u64 {
            let img = random_image(seed * 0x9e37_79b9);
            let ext = row_extents(&img);
            let (cx, cy) = find_center(&ext);
            let Some((x0, x1, y0, y1)) = extents_box(&ext) else {
                continue;
            };
            // The set's radius is at least this image's farthest pixel; take a bit more for
            // some images, as a camera set's other views give.
            let far = [(x0, y0), (x0, y1 - 1), (x1 - 1, y0), (x1 - 1, y1 - 1)]
                .iter()
                .map(|&(x, y)| ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt())
                .fold(0.0, f64::max);
            let radius = far * (1.0 + (seed % 3) as f64 * 0.2);
            let ours = art(&img, cx, cy, radius, &ext, &mut scratch);
            let reference = art_per_pixel(&img, cx, cy, radius);
            for (k, (a, b)) in ours.iter().zip(&reference).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1e-3),
                    "seed {seed}, coefficient {k}: {a} against {b}"
                );
            }
            // The scratch is clean for the next image.
            assert!(scratch.weights.iter().all(|&w| w == 0.0));
            assert!(scratch.row.iter().all(|&w| w == 0.0));
        }
    }

    #[test]
    fn kernels_compiled_for_avx2_give_the_same_bits() {
        // `art`, `circularity` and `eccentricity` dispatch to the widest vectors the CPU
        // has (AVX2 or AVX-512); the bodies called directly are compiled for the baseline.
        let (mut a, mut b) = (ArtScratch::default(), ArtScratch::default());
        for seed in 1..30u64 {
            let img = random_image(seed * 0x51af_d7ed);
            let ext = row_extents(&img);
            let (cx, cy) = find_center(&ext);
            let radius = 60.0 + seed as f64;
            let wide = art(&img, cx, cy, radius, &ext, &mut a).map(f64::to_bits);
            let plain = Art(&img, cx, cy, radius, &ext, &mut b)
                .run()
                .map(f64::to_bits);
            assert_eq!(wide, plain, "seed {seed}");
            let c = crate::features::Circularity(&img, &ext).run();
            assert_eq!(circularity(&img, &ext).to_bits(), c.to_bits());
            for (x, y) in [(cx, cy), (cx + 0.25, cy - 1.0 / 3.0)] {
                let e = crate::features::Eccentricity(&img, x, y, &ext).run();
                assert_eq!(eccentricity(&img, x, y, &ext).to_bits(), e.to_bits());
            }
        }
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let lut = folded_lut();
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let cells: Vec<u32> = (0..lut.sources.len() as u32)
            .filter(|_| !next().is_multiple_of(3))
            .collect();
        let combos: Vec<[f64; 4]> = cells
            .iter()
            .map(|_| std::array::from_fn(|_| (next() % 10_000) as f64 / 3.7 - 1000.0))
            .collect();
        for pass in 0..2 {
            let plain = PassSums(&lut.basis[pass], &cells, &combos, pass)
                .run()
                .map(f64::to_bits);
            assert_eq!(
                pass_sums(&lut.basis[pass], &cells, &combos, pass).map(f64::to_bits),
                plain
            );
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            {
                if let Some(simd) = pulp::x86::V3::try_new() {
                    let v3 =
                        simd.vectorize(|| PassSums(&lut.basis[pass], &cells, &combos, pass).run());
                    assert_eq!(v3.map(f64::to_bits), plain);
                }
            }
        }
    }

    #[test]
    fn next_edge_finds_the_first_match() {
        let mut next = xorshift(7);
        for _ in 0..200 {
            let row: Vec<u8> = (0..W)
                .map(|_| {
                    if next().is_multiple_of(3) {
                        BG
                    } else {
                        (next() % 255) as u8
                    }
                })
                .collect();
            let from = (next() % W as u64) as usize;
            let to = from + (next() % (W - from) as u64) as usize;
            for bg in [false, true] {
                let expected = (from..to).find(|&x| (row[x] == BG) == bg).unwrap_or(to);
                assert_eq!(next_edge(&row, from, to, bg), expected);
            }
        }
    }

    #[test]
    fn lut_index_truncates_as_the_capped_usize_cast() {
        let mut values = vec![f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, -0.0];
        for i in -3000..13000 {
            let v = i as f64 / 100.0;
            values.extend([v, v.next_up(), v.next_down()]);
        }
        for v in values {
            assert_eq!(lut_index(v), (v as usize).min(LUT_SIZE - 1), "{v}");
        }
    }

    #[test]
    fn the_folded_table_has_the_quadrant_cells_inside_the_circle() {
        let lut = folded_lut();
        let inside = (0..=CENTRE)
            .flat_map(|y| (0..=CENTRE).map(move |x| x * x + y * y))
            .filter(|&r2| r2 < CENTRE * CENTRE)
            .count();
        assert_eq!(lut.sources.len(), inside);
        assert_eq!(lut.basis[0].len(), inside);
        // The count the module docs and docs/algorithms.md give.
        assert_eq!(inside, 2006);
    }
}
