//! Per-image features of v1.8: ART, Fourier descriptor, eccentricity and circularity.
//!
//! Images are 256 × 256 bytes in `glReadPixels` order (row 0 at the bottom), foreground
//! below 255, exactly the buffer v1.8 reads back.

use crate::render::{BG, FG, IMAGE_SIZE, PIXELS};
use realfft::RealFftPlanner;
use std::sync::OnceLock;

/// Number of Fourier-descriptor coefficients per image.
pub const FD_COEFFS: usize = 10;

const W: usize = IMAGE_SIZE;

/// Per image row (in `glReadPixels` order), the half-open column range from its first to
/// its last foreground pixel; `(0, 0)` for a row without foreground.
pub(crate) type Extents = [(u16, u16); IMAGE_SIZE];

/// The row extents of an image, found by scanning it (the rasterizer tracks them as it
/// fills).
#[cfg(test)]
pub(crate) fn row_extents(img: &[u8]) -> Extents {
    std::array::from_fn(|y| {
        let row = &img[y * W..(y + 1) * W];
        match (
            row.iter().position(|&v| v < BG),
            row.iter().rposition(|&v| v < BG),
        ) {
            (Some(a), Some(b)) => (a as u16, b as u16 + 1),
            _ => (0, 0),
        }
    })
}

/// The non-empty rows of `ext` as `(y, first, last + 1)`.
pub(crate) fn rows(ext: &Extents) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
    ext.iter()
        .enumerate()
        .filter(|(_, e)| e.0 < e.1)
        .map(|(y, e)| (y, usize::from(e.0), usize::from(e.1)))
}

/// The foreground's bounding box from its row extents.
pub(crate) fn extents_box(ext: &Extents) -> FgBox {
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for (y, a, b) in rows(ext) {
        x0 = x0.min(a);
        x1 = x1.max(b);
        y0 = y0.min(y);
        y1 = y1.max(y + 1);
    }
    (x0 < x1).then_some((x0, x1, y0, y1))
}

/// Bounding-box centre of the foreground, or (-1, -1) when v1.8 treats the image as empty
/// (no foreground pixel right of column 0).
pub(crate) fn find_center(ext: &Extents) -> (f64, f64) {
    match extents_box(ext) {
        Some((min_x, x1, min_y, y1)) if x1 > 1 => {
            let (max_x, max_y) = (x1 - 1, y1 - 1);
            ((max_x + min_x) as f64 / 2.0, (max_y + min_y) as f64 / 2.0)
        }
        _ => (-1.0, -1.0),
    }
}

/// Largest distance of a foreground pixel from its image's centre, over one camera set.
pub(crate) fn find_radius(extents: &[Extents], centers: &[(f64, f64)]) -> f64 {
    let mut radius: f64 = 0.0;
    for (ext, &(cx, cy)) in extents.iter().zip(centers) {
        for (y, first, end) in rows(ext) {
            // The farthest pixel of a row is one of its extreme foreground pixels.
            for x in [first, end - 1] {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                radius = radius.max((dx * dx + dy * dy).sqrt());
            }
        }
    }
    radius
}

/// A loop that the compiler vectorises, run by [`widest`]: `run` must be
/// `#[inline(always)]`, so that it is compiled for the instruction set of its caller. The
/// type holds the loop's arguments; the tests call `run` directly for the baseline build.
pub(crate) trait Kernel {
    /// What the loop computes.
    type Output;
    /// Runs the loop.
    fn run(self) -> Self::Output;
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
struct Dispatch<K>(K);

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl<K: Kernel> pulp::WithSimd for Dispatch<K> {
    type Output = K::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> K::Output {
        self.0.run()
    }
}

/// Runs `kernel` compiled for the widest vectors the CPU has (AVX2 or AVX-512, detected at
/// run time through `pulp`), as it is otherwise: for integer arithmetic, or the same
/// floating-point operations in the same order, so that the results are the same bits on
/// every path.
#[inline]
pub(crate) fn widest<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    return pulp::Arch::new().dispatch(Dispatch(kernel));
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    kernel.run()
}

/// [`eccentricity`]'s arguments and body, for [`widest`].
pub(crate) struct Eccentricity<'a>(
    pub(crate) &'a [u8],
    pub(crate) f64,
    pub(crate) f64,
    pub(crate) &'a Extents,
);

impl Kernel for Eccentricity<'_> {
    type Output = f64;
    #[inline(always)]
    fn run(self) -> f64 {
        let Eccentricity(img, cx, cy, ext) = self;
        let (mut i11, mut i02, mut i20) = (0.0f64, 0.0f64, 0.0f64);
        let mut count = 0usize;
        let (cx2, cy2) = (2.0 * cx, 2.0 * cy);
        if cx2.fract() == 0.0 && cy2.fract() == 0.0 && cx2.abs() < 1e6 && cy2.abs() < 1e6 {
            // The centre is a bounding-box centre (or v1.8's -1 of an empty image), so every
            // dx and dy is a multiple of 1/2 below 2^9 and every product a multiple of 1/4
            // below 2^18: v1.8's floating-point sums are exact in any order. They are summed
            // here in integers of 2 dx and 2 dy, per row, branch-free.
            let (cx2, cy2) = (cx2 as i64, cy2 as i64);
            let (mut s11, mut s02, mut s20) = (0i64, 0i64, 0i64);
            for (y, x0, x1) in rows(ext) {
                let dy2 = 2 * y as i64 - cy2;
                let (mut n, mut sx, mut sxx) = (0i32, 0i32, 0i32);
                let row = &img[y * W + x0..y * W + x1];
                let base = (2 * x0 as i64 - cx2) as i32;
                for (i, &v) in row.iter().enumerate() {
                    let f = i32::from(v < BG);
                    let dx2 = base + 2 * i as i32;
                    n += f;
                    sx += f * dx2;
                    sxx += f * dx2 * dx2;
                }
                count += n as usize;
                s02 += i64::from(n) * dy2 * dy2;
                s11 += i64::from(sx) * dy2;
                s20 += i64::from(sxx);
            }
            (i11, i02, i20) = (s11 as f64 / 4.0, s02 as f64 / 4.0, s20 as f64 / 4.0);
        } else {
            for (y, x0, x1) in rows(ext) {
                let dy = y as f64 - cy;
                for (x, &v) in (x0..).zip(&img[y * W + x0..y * W + x1]) {
                    if v < BG {
                        let dx = x as f64 - cx;
                        i02 += dy * dy;
                        i11 += dx * dy;
                        i20 += dx * dx;
                        count += 1;
                    }
                }
            }
        }
        if count > 1 {
            let d = i20 - i02;
            let s = i20 + i02;
            ((d * d + 4.0 * i11 * i11) / (s * s)).min(1.0)
        } else {
            0.0
        }
    }
}

/// [`circularity`]'s arguments and body, for [`widest`].
pub(crate) struct Circularity<'a>(pub(crate) &'a [u8], pub(crate) &'a Extents);

impl Kernel for Circularity<'_> {
    type Output = f64;
    #[inline(always)]
    fn run(self) -> f64 {
        let Circularity(img, ext) = self;
        let mut area = 0i64;
        let mut perimeter = 0i64;
        for (y, x0, x1) in rows(ext) {
            if y == 0 || y == IMAGE_SIZE - 1 {
                let (a, p) = circularity_counts_generic(img, y, x0, x1);
                area += a;
                perimeter += p;
                continue;
            }
            // Interior row: the first and last columns take the generic path, the others read
            // their eight neighbours without bounds arithmetic.
            let (lo, hi) = (x0.max(1), x1.min(IMAGE_SIZE - 1));
            if lo >= hi {
                let (a, p) = circularity_counts_generic(img, y, x0, x1);
                area += a;
                perimeter += p;
                continue;
            }
            for (gx0, gx1) in [(x0, lo), (hi, x1)] {
                let (a, p) = circularity_counts_generic(img, y, gx0, gx1);
                area += a;
                perimeter += p;
            }
            let (a, p) = circularity_counts_interior(img, y, lo, hi);
            area += a;
            perimeter += p;
        }
        if perimeter > 0 {
            (12.5663704 * area as f64 / (perimeter * perimeter) as f64).min(1.0)
        } else {
            0.0
        }
    }
}

/// Eccentricity from second moments about the centre, clipped to 1 (0 for < 2 pixels).
pub(crate) fn eccentricity(img: &[u8], cx: f64, cy: f64, ext: &Extents) -> f64 {
    widest(Eccentricity(img, cx, cy, ext))
}

/// Circularity 4πA/p², A the pixel count and p the number of foreground pixels with a
/// background 8-neighbour inside the image, clipped to 1 (0 when p = 0).
pub(crate) fn circularity(img: &[u8], ext: &Extents) -> f64 {
    widest(Circularity(img, ext))
}

/// Area and perimeter counts of interior row `y` (not the first or last), columns
/// `lo..hi` with `1 <= lo` and `hi < IMAGE_SIZE`: branch-free over the nine neighbourhood
/// slices, so that it vectorises.
#[inline(always)]
fn circularity_counts_interior(img: &[u8], y: usize, lo: usize, hi: usize) -> (i64, i64) {
    let n = hi - lo;
    let row = |r: usize, shift: usize| &img[r * W + lo + shift - 1..r * W + lo + shift - 1 + n];
    let (u0, u1, u2) = (row(y - 1, 0), row(y - 1, 1), row(y - 1, 2));
    let (m0, m1, m2) = (row(y, 0), row(y, 1), row(y, 2));
    let (d0, d1, d2) = (row(y + 1, 0), row(y + 1, 1), row(y + 1, 2));
    // Counts per row stay below 256 in u16 lanes.
    let (mut area, mut perimeter) = (0u16, 0u16);
    for i in 0..n {
        let fg = u16::from(m1[i] != BG);
        let bg = (u0[i] == BG)
            | (u1[i] == BG)
            | (u2[i] == BG)
            | (m0[i] == BG)
            | (m2[i] == BG)
            | (d0[i] == BG)
            | (d1[i] == BG)
            | (d2[i] == BG);
        area += fg;
        perimeter += fg & u16::from(bg);
    }
    (i64::from(area), i64::from(perimeter))
}

/// Area and perimeter counts of row `y`, columns `x0..x1`, with the image bounds checked.
fn circularity_counts_generic(img: &[u8], y: usize, x0: usize, x1: usize) -> (i64, i64) {
    let (mut area, mut perimeter) = (0, 0);
    for x in x0..x1 {
        if img[y * W + x] == BG {
            continue;
        }
        area += 1;
        let mut edge = false;
        'n: for ny in y.saturating_sub(1)..=(y + 1).min(IMAGE_SIZE - 1) {
            for nx in x.saturating_sub(1)..=(x + 1).min(IMAGE_SIZE - 1) {
                if img[ny * W + nx] == BG {
                    edge = true;
                    break 'n;
                }
            }
        }
        perimeter += i64::from(edge);
    }
    (area, perimeter)
}

/// Scratch buffers for the Fourier descriptor.
pub(crate) struct FdScratch {
    contour: Vec<(i16, i16)>,
    mask: Vec<u8>,
    buff: Vec<u8>,
    flag: Vec<u8>,
    backup: Vec<u8>,
    queue: Vec<u32>,
    signal: Vec<f64>,
    planner: RealFftPlanner<f64>,
}

impl Default for FdScratch {
    fn default() -> Self {
        FdScratch {
            contour: Vec::new(),
            mask: vec![0; PIXELS],
            buff: vec![0; PIXELS],
            flag: vec![0; PIXELS],
            backup: vec![0; PIXELS],
            queue: Vec::new(),
            signal: Vec::new(),
            planner: RealFftPlanner::new(),
        }
    }
}

#[inline]
fn at(img: &[u8], idx: isize) -> u8 {
    if idx < 0 {
        BG
    } else {
        img.get(idx as usize).copied().unwrap_or(BG)
    }
}

/// v1.8's contour tracer. Returns the number of points (the start point is listed first and
/// last) or `None` for an empty image or an isolated pixel.
fn trace_contour(img: &[u8], contour: &mut Vec<(i16, i16)>, mask: &mut [u8]) -> Option<usize> {
    let w = W as isize;
    let next_pos: [[isize; 3]; 4] = [
        [w - 1, w, w + 1],
        [w + 1, 1, -w + 1],
        [-w + 1, -w, -w - 1],
        [-w - 1, -1, w - 1],
    ];
    let next_dir: [[usize; 3]; 4] = [[3, 0, 0], [0, 1, 1], [1, 2, 2], [2, 3, 3]];
    let start = img.iter().position(|&v| v < BG)? as isize;
    let may_loss = at(img, start + w - 1) < BG
        && at(img, start + w) == BG
        && (at(img, start + w + 1) < BG || at(img, start + 1) < BG);
    let mut pos = start;
    let mut dir = 0usize;
    contour.clear();
    mask.fill(0);
    let push = |contour: &mut Vec<(i16, i16)>, mask: &mut [u8], pos: isize| {
        contour.push(((pos % w) as i16, (pos / w) as i16));
        mask[pos as usize] = 255;
    };
    push(contour, mask, pos);
    loop {
        let mut walked = false;
        for _ in 0..4 {
            for i in 0..3 {
                let cand = pos + next_pos[dir][i];
                if at(img, cand) < BG {
                    pos = cand;
                    dir = next_dir[dir][i];
                    push(contour, mask, pos);
                    walked = true;
                    break;
                }
            }
            if walked {
                break;
            }
            dir = (dir + 1) % 4;
        }
        if !walked || contour.len() > PIXELS {
            return None;
        }
        if pos == start && (!may_loss || dir != 1) {
            return Some(contour.len());
        }
    }
}

/// v1.8's `IsMultiPart`: floods the outside of the traced contour (4-connected, from the
/// image border) and reports whether at most 95 % of the foreground lies inside it.
///
/// `mask` holds 255 on the `contour` points and 0 elsewhere. Everything outside the
/// contour's bounding box grown by one pixel is reachable from the border, so the flood
/// runs inside that window only, seeded from its boundary, a run of a row at a time; the
/// counts equal those of v1.8's whole-image pixel flood (`inside_and_total_whole` in the
/// tests).
fn is_multi_part(
    mask: &mut [u8],
    img: &[u8],
    contour: &[(i16, i16)],
    queue: &mut Vec<u32>,
) -> bool {
    let (inside, total) = inside_and_total(mask, img, contour, queue);
    let ratio = inside as f64 / total as f64;
    // NaN (no foreground) counts as multi-part, as in v1.8.
    ratio.partial_cmp(&0.95) != Some(std::cmp::Ordering::Greater)
}

/// The foreground pixels inside the traced contour and all foreground pixels, for
/// [`is_multi_part`].
fn inside_and_total(
    mask: &mut [u8],
    img: &[u8],
    contour: &[(i16, i16)],
    queue: &mut Vec<u32>,
) -> (usize, usize) {
    const OUT: u8 = 128;
    // Counted per row in u16 lanes, which vectorise (a usize count per byte does not).
    let total: usize = img
        .chunks_exact(W)
        .map(|row| usize::from(row.iter().map(|&v| u16::from(v < BG)).sum::<u16>()))
        .sum();
    let mut inside = 0usize;
    if let (Some(x0), Some(x1), Some(y0), Some(y1)) = (
        contour.iter().map(|p| p.0).min(),
        contour.iter().map(|p| p.0).max(),
        contour.iter().map(|p| p.1).min(),
        contour.iter().map(|p| p.1).max(),
    ) {
        // Window [wx0, wx1] × [wy0, wy1], inclusive.
        let wx0 = (x0 as usize).saturating_sub(1);
        let wy0 = (y0 as usize).saturating_sub(1);
        let wx1 = (x1 as usize + 1).min(W - 1);
        let wy1 = (y1 as usize + 1).min(W - 1);
        queue.clear();
        // The window's boundary ring.
        for y in [wy0, wy1] {
            mask[y * W + wx0..=y * W + wx1].fill(OUT);
        }
        for y in wy0..=wy1 {
            mask[y * W + wx0] = OUT;
            mask[y * W + wx1] = OUT;
        }
        // Seeds: the open interior pixels next to the boundary. Every pixel on the queue is
        // then interior, so its four neighbours lie inside the window.
        let seed = |idx: usize, mask: &mut [u8], queue: &mut Vec<u32>| {
            if mask[idx] == 0 {
                mask[idx] = OUT;
                queue.push(idx as u32);
            }
        };
        if wx1 > wx0 + 1 && wy1 > wy0 + 1 {
            for x in wx0 + 1..wx1 {
                seed((wy0 + 1) * W + x, mask, queue);
                seed((wy1 - 1) * W + x, mask, queue);
            }
            for y in wy0 + 1..wy1 {
                seed(y * W + wx0 + 1, mask, queue);
                seed(y * W + wx1 - 1, mask, queue);
            }
        }
        // Span flood: a popped open pixel floods its whole run of open pixels in its row,
        // then queues the first pixel of every open run in the rows above and below. The
        // boundary ring is marked, so no run leaves the window. Runs are found eight mask
        // bytes at a time: a mask byte is 0 (open), OUT or 255 (the contour), so a byte is
        // open exactly when its high bit is clear.
        while let Some(idx) = queue.pop() {
            let idx = idx as usize;
            let (lo, hi) = (open_run_start(mask, idx), open_run_end(mask, idx));
            mask[lo..=hi].fill(OUT);
            for row in [lo - W, lo + W] {
                push_run_starts(mask, row, hi - lo + 1, queue);
            }
        }
        for y in wy0..=wy1 {
            let row = y * W + wx0..=y * W + wx1;
            inside += usize::from(
                mask[row.clone()]
                    .iter()
                    .zip(&img[row])
                    .map(|(&m, &v)| u16::from(v < BG && m != OUT))
                    .sum::<u16>(),
            );
        }
    }
    (inside, total)
}

/// The high bit of each byte of a word.
const HIGH_BITS: u64 = 0x8080_8080_8080_8080;

/// Mask bytes `at..at + 8` as a little-endian word.
#[inline(always)]
fn mask_word(mask: &[u8], at: usize) -> u64 {
    let mut w = [0u8; 8];
    w.copy_from_slice(&mask[at..at + 8]);
    u64::from_le_bytes(w)
}

/// The first index of the run of open (0) mask bytes that ends at the open byte `idx`: the
/// byte before it is not open (a closed byte lies before `idx` in its row).
#[inline]
fn open_run_start(mask: &[u8], idx: usize) -> usize {
    let mut lo = idx;
    while lo >= 8 {
        // High bits of the bytes lo - 8..lo that are not open; the last of them ends the run.
        let closed = mask_word(mask, lo - 8) & HIGH_BITS;
        if closed != 0 {
            return lo - (closed.leading_zeros() / 8) as usize;
        }
        lo -= 8;
    }
    while mask[lo - 1] == 0 {
        lo -= 1;
    }
    lo
}

/// The last index of the run of open mask bytes that starts at the open byte `idx` (a
/// closed byte lies after `idx` in its row).
#[inline]
fn open_run_end(mask: &[u8], idx: usize) -> usize {
    let mut hi = idx;
    while hi + 9 <= mask.len() {
        let closed = mask_word(mask, hi + 1) & HIGH_BITS;
        if closed != 0 {
            return hi + (closed.trailing_zeros() / 8) as usize;
        }
        hi += 8;
    }
    while mask[hi + 1] == 0 {
        hi += 1;
    }
    hi
}

/// Pushes the index of the first byte of every run of open mask bytes in `row..row + len`
/// (a run open at `row` starts there), in increasing order.
#[inline]
fn push_run_starts(mask: &[u8], row: usize, len: usize, queue: &mut Vec<u32>) {
    let mut before = 0u64;
    let mut k = 0;
    while k < len {
        let word = if len - k >= 8 {
            mask_word(mask, row + k)
        } else {
            // The bytes past the segment count as closed.
            let mut w = [255u8; 8];
            w[..len - k].copy_from_slice(&mask[row + k..row + len]);
            u64::from_le_bytes(w)
        };
        let open = !word & HIGH_BITS;
        // An open byte whose predecessor (in this word, or the last byte of the previous
        // one) is not open starts a run.
        let mut starts = open & !(open << 8 | before);
        while starts != 0 {
            queue.push((row + k + (starts.trailing_zeros() / 8) as usize) as u32);
            starts &= starts - 1;
        }
        before = (open >> 63) << 7;
        k += 8;
    }
}

/// Columns and rows holding foreground, as a half-open box `(x0, x1, y0, y1)`, or `None`.
pub(crate) type FgBox = Option<(usize, usize, usize, usize)>;

/// Rows and columns holding foreground, as a half-open box, or `None`.
pub(crate) fn foreground_box(img: &[u8]) -> Option<(usize, usize, usize, usize)> {
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for y in 0..IMAGE_SIZE {
        let row = &img[y * W..(y + 1) * W];
        if let (Some(a), Some(b)) = (
            row.iter().position(|&v| v < BG),
            row.iter().rposition(|&v| v < BG),
        ) {
            x0 = x0.min(a);
            x1 = x1.max(b + 1);
            y0 = y0.min(y);
            y1 = y1.max(y + 1);
        }
    }
    (x0 < x1).then_some((x0, x1, y0, y1))
}

/// v1.8's `BINARYErosion` with a 3×3 or 5×5 mask: grows the foreground (it erodes the 255
/// region), on rows and columns 2..254 only.
fn grow(img: &mut [u8], backup: &mut [u8], big: bool) {
    const M3: [(isize, isize); 9] = [
        (-1, -1),
        (-1, 0),
        (-1, 1),
        (0, -1),
        (0, 0),
        (0, 1),
        (1, -1),
        (1, 0),
        (1, 1),
    ];
    const M5: [(isize, isize); 21] = [
        (-2, -1),
        (-2, 0),
        (-2, 1),
        (-1, -2),
        (-1, -1),
        (-1, 0),
        (-1, 1),
        (-1, 2),
        (0, -2),
        (0, -1),
        (0, 0),
        (0, 1),
        (0, 2),
        (1, -2),
        (1, -1),
        (1, 0),
        (1, 1),
        (1, 2),
        (2, -1),
        (2, 0),
        (2, 1),
    ];
    let Some((x0, x1, y0, y1)) = foreground_box(img) else {
        return;
    };
    backup.copy_from_slice(img);
    let mask: &[(isize, isize)] = if big { &M5 } else { &M3 };
    let (ylo, yhi) = (y0.saturating_sub(2).max(2), (y1 + 2).min(W - 2));
    let (xlo, xhi) = (x0.saturating_sub(2).max(2), (x1 + 2).min(W - 2));
    for y in ylo..yhi {
        for x in xlo..xhi {
            let hit = mask.iter().any(|&(mx, my)| {
                let idx = (y as isize + my) * W as isize + x as isize + mx;
                backup[idx as usize] < BG
            });
            if hit {
                img[y * W + x] = FG;
            }
        }
    }
}

/// Fills the bounding box of the foreground.
fn fill_bounding_box(img: &mut [u8]) {
    if let Some((x0, x1, y0, y1)) = foreground_box(img) {
        for y in y0..y1 {
            img[y * W + x0..y * W + x1].fill(FG);
        }
    }
}

/// v1.8's deletion table for thinning, as a rule: deletable when the Yokoi 4-connectivity
/// number is 1 and the pixel has more than one neighbour, or when it has no 4-neighbour and
/// not exactly one neighbour (and, for completeness, index 255).
fn deletable(index: usize) -> bool {
    let bit = |k: usize| (index >> (k - 1)) & 1;
    // Ring order: E, SE, S, SW, W, NW, N, NE in v1.8's neighbour numbering.
    let r = [
        bit(1),
        bit(5),
        bit(4),
        bit(8),
        bit(3),
        bit(7),
        bit(2),
        bit(6),
    ];
    let yokoi: usize = [0, 2, 4, 6]
        .iter()
        .map(|&k| r[k] - r[k] * r[(k + 1) % 8] * r[(k + 2) % 8])
        .sum();
    let n = index.count_ones();
    let n4 = bit(1) + bit(2) + bit(3) + bit(4);
    index == 255 || (yokoi == 1 && n > 1) || (n4 == 0 && n != 1)
}

fn del_table() -> &'static [bool; 256] {
    static T: OnceLock<[bool; 256]> = OnceLock::new();
    T.get_or_init(|| std::array::from_fn(deletable))
}

/// v1.8's `Thin`: removes simple border pixels of `src` that are background in `silhouette`,
/// side by side (up, down, left, right in index terms), until nothing changes.
fn thin(src: &mut [u8], silhouette: &[u8], flag: &mut [u8]) {
    let w = W as isize;
    let offs: [isize; 9] = [0, 1, -w, -1, w, 1 + w, 1 - w, -1 - w, -1 + w];
    let sides = [2usize, 4, 3, 1];
    let table = del_table();
    for (f, &s) in flag.iter_mut().zip(src.iter()) {
        *f = u8::from(s < BG);
    }
    let Some((x0, x1, y0, y1)) = foreground_box(src) else {
        return;
    };
    let (ylo, yhi) = (y0.max(1), y1.min(W - 1));
    let (xlo, xhi) = (x0.max(1), x1.min(W - 1));
    loop {
        let mut change = false;
        for &side in &sides {
            let mut side_change = false;
            for y in ylo..yhi {
                for x in xlo..xhi {
                    let p = (y * W + x) as isize;
                    let pu = p as usize;
                    if flag[pu] == 0 || flag[(p + offs[side]) as usize] != 0 || silhouette[pu] != BG
                    {
                        continue;
                    }
                    let mut index = 0usize;
                    for (k, &o) in offs.iter().enumerate().skip(1) {
                        index |= (flag[(p + o) as usize] as usize) << (k - 1);
                    }
                    if table[index] {
                        src[pu] = BG;
                        side_change = true;
                    }
                }
            }
            if side_change {
                for y in ylo..yhi {
                    for x in xlo..xhi {
                        let p = y * W + x;
                        if flag[p] != 0 && src[p] == BG {
                            flag[p] = 0;
                        }
                    }
                }
                change = true;
            }
        }
        if !change {
            break;
        }
    }
}

/// The 10 Fourier-descriptor magnitudes |F_k| / |F_0| of the centroid-distance signature,
/// with v1.8's handling of multi-part silhouettes.
pub(crate) fn fourier_descriptor(
    img: &[u8],
    cx: f64,
    cy: f64,
    s: &mut FdScratch,
) -> [f64; FD_COEFFS] {
    let mut out = [0.0; FD_COEFFS];
    let Some(first) = trace_contour(img, &mut s.contour, &mut s.mask) else {
        // Empty image or isolated pixel: v1.8 ends with fewer than 8 points either way,
        // except for an isolated start pixel, handled below like v1.8 does.
        if img.iter().all(|&v| v == BG) {
            return out;
        }
        return multi_part_path(img, cx, cy, s, None);
    };
    if is_multi_part(&mut s.mask, img, &s.contour, &mut s.queue) {
        return multi_part_path(img, cx, cy, s, Some(first));
    }
    spectrum(&s.contour, cx, cy, &mut s.signal, &mut s.planner, &mut out);
    out
}

fn multi_part_path(
    img: &[u8],
    cx: f64,
    cy: f64,
    s: &mut FdScratch,
    first: Option<usize>,
) -> [f64; FD_COEFFS] {
    let mut out = [0.0; FD_COEFFS];
    if first.is_none() {
        // v1.8 runs IsMultiPart on the mask left by the failed trace (all zero but the
        // start pixel): every foreground pixel then counts as inside unless flooded.
        if !is_multi_part(&mut s.mask, img, &s.contour, &mut s.queue) {
            return out;
        }
    }
    s.buff.copy_from_slice(img);
    grow(&mut s.buff, &mut s.backup, false);
    let _ = trace_contour(&s.buff, &mut s.contour, &mut s.mask);
    if is_multi_part(&mut s.mask, &s.buff, &s.contour, &mut s.queue) {
        grow(&mut s.buff, &mut s.backup, true);
        let _ = trace_contour(&s.buff, &mut s.contour, &mut s.mask);
        if is_multi_part(&mut s.mask, &s.buff, &s.contour, &mut s.queue) {
            s.buff.copy_from_slice(img);
            fill_bounding_box(&mut s.buff);
        }
    }
    thin(&mut s.buff, img, &mut s.flag);
    if trace_contour(&s.buff, &mut s.contour, &mut s.mask).is_some() {
        spectrum(&s.contour, cx, cy, &mut s.signal, &mut s.planner, &mut out);
    }
    out
}

fn spectrum(
    contour: &[(i16, i16)],
    cx: f64,
    cy: f64,
    signal: &mut Vec<f64>,
    planner: &mut RealFftPlanner<f64>,
    out: &mut [f64; FD_COEFFS],
) {
    let n = contour.len();
    if n < 8 {
        return;
    }
    signal.clear();
    signal.extend(contour.iter().map(|&(x, y)| {
        let (dx, dy) = (x as f64 - cx, y as f64 - cy);
        (dx * dx + dy * dy).sqrt()
    }));
    let fft = planner.plan_fft_forward(n);
    let mut spec = fft.make_output_vec();
    if fft.process(signal, &mut spec).is_err() {
        return;
    }
    let dc = spec[0].re.abs();
    let half = n / 2 + 1;
    for (i, o) in out.iter_mut().enumerate() {
        let k = i + 1;
        if k < half {
            let c = spec[k];
            // At the Nyquist bin of an even length v1.8 uses the real part only.
            let mag = if n.is_multiple_of(2) && k == n / 2 {
                c.re.abs()
            } else {
                (c.re * c.re + c.im * c.im).sqrt()
            };
            *o = mag / dc;
        }
    }
}

/// v1.8's 8-bit linear quantisation: `(int)(scale * c)`, capped at 255; C's conversion
/// yields 0 for NaN and out-of-range values.
pub(crate) fn quantise(c: f64, scale: f64) -> u8 {
    let v = scale * c;
    if v.is_nan() || !(-2147483648.0..2147483648.0).contains(&v) {
        return 0;
    }
    let t = v as i32;
    if t > 255 { 255 } else { t as u8 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// v1.8's `IsMultiPart` as written: floods the outside of the traced contour (4-connected, from the
    /// image border) and reports whether at most 95 % of the foreground lies inside it.
    fn inside_and_total_whole(mask: &mut [u8], img: &[u8], queue: &mut Vec<u32>) -> (usize, usize) {
        const OUT: u8 = 128;
        queue.clear();
        for i in 0..W {
            for idx in [i, PIXELS - W + i, i * W, i * W + W - 1] {
                if mask[idx] != OUT {
                    mask[idx] = OUT;
                    queue.push(idx as u32);
                }
            }
        }
        while let Some(idx) = queue.pop() {
            let idx = idx as usize;
            let (x, y) = (idx % W, idx / W);
            let mut visit = |n: usize| {
                let (nx, ny) = (n % W, n / W);
                if (1..W - 1).contains(&nx) && (1..W - 1).contains(&ny) && mask[n] == 0 {
                    mask[n] = OUT;
                    queue.push(n as u32);
                }
            };
            if x > 0 {
                visit(idx - 1);
            }
            if x + 1 < W {
                visit(idx + 1);
            }
            if y > 0 {
                visit(idx - W);
            }
            if y + 1 < W {
                visit(idx + W);
            }
        }
        let (mut inside, mut outside) = (0usize, 0usize);
        for (m, &v) in mask.iter().zip(img) {
            if v < BG {
                if *m == OUT {
                    outside += 1;
                } else {
                    inside += 1;
                }
            }
        }
        (inside, inside + outside)
    }

    fn circularity_whole(img: &[u8], ext: &Extents) -> f64 {
        let mut area = 0i64;
        let mut perimeter = 0i64;
        for (y, x0, x1) in rows(ext) {
            for x in x0..x1 {
                if img[y * W + x] == BG {
                    continue;
                }
                area += 1;
                let mut edge = false;
                'n: for ny in y.saturating_sub(1)..=(y + 1).min(IMAGE_SIZE - 1) {
                    for nx in x.saturating_sub(1)..=(x + 1).min(IMAGE_SIZE - 1) {
                        if img[ny * W + nx] == BG {
                            edge = true;
                            break 'n;
                        }
                    }
                }
                perimeter += i64::from(edge);
            }
        }
        if perimeter > 0 {
            (12.5663704 * area as f64 / (perimeter * perimeter) as f64).min(1.0)
        } else {
            0.0
        }
    }

    #[test]
    fn circularity_fast_path_equals_plain_loop() {
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for case in 0..40 {
            let mut img = vec![BG; PIXELS];
            // Blocks, some touching the image border, and single pixels.
            for _ in 0..(1 + next() % 6) {
                let (x, y) = ((next() % 256) as usize, (next() % 256) as usize);
                let (w, h) = (1 + (next() % 90) as usize, 1 + (next() % 90) as usize);
                for yy in y..(y + h).min(W) {
                    img[yy * W + x..yy * W + (x + w).min(W)].fill(FG);
                }
            }
            for _ in 0..(next() % 300) {
                img[(next() % PIXELS as u64) as usize] = if case % 2 == 0 { FG } else { BG };
            }
            let ext = row_extents(&img);
            assert_eq!(
                circularity(&img, &ext).to_bits(),
                circularity_whole(&img, &ext).to_bits(),
                "case {case}"
            );
        }
    }

    #[test]
    fn windowed_flood_equals_whole_image_flood() {
        // Blobs, rings and noise: traced, then both floods on the same mask.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut s = FdScratch::default();
        let mut mask2 = vec![0u8; PIXELS];
        let mut queue2 = Vec::new();
        let mut multi = 0;
        for case in 0..60 {
            let mut img = vec![BG; PIXELS];
            let blobs = 1 + (next() % 4) as usize;
            for _ in 0..blobs {
                let cx = (next() % 256) as f64;
                let cy = (next() % 256) as f64;
                let r = 2.0 + (next() % 60) as f64;
                let hole = if case % 3 == 0 { r * 0.5 } else { -1.0 };
                for y in 0..W {
                    for x in 0..W {
                        let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
                        if d <= r && d > hole {
                            img[y * W + x] = FG;
                        }
                    }
                }
            }
            for _ in 0..(next() % 50) {
                img[(next() % PIXELS as u64) as usize] = FG;
            }
            if trace_contour(&img, &mut s.contour, &mut s.mask).is_none() {
                continue;
            }
            mask2.copy_from_slice(&s.mask);
            let mut mask3 = s.mask.clone();
            let fast = inside_and_total(&mut s.mask, &img, &s.contour, &mut s.queue);
            let whole = inside_and_total_whole(&mut mask2, &img, &mut queue2);
            assert_eq!(fast, whole, "case {case}");
            let multi_part = is_multi_part(&mut mask3, &img, &s.contour, &mut s.queue);
            multi += usize::from(multi_part);
        }
        // Both outcomes occur.
        assert!(multi > 5 && multi < 55, "{multi}");
    }

    fn disc(cx: f64, cy: f64, r: f64) -> Vec<u8> {
        let mut img = vec![BG; PIXELS];
        for y in 0..W {
            for x in 0..W {
                if (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2) <= r * r {
                    img[y * W + x] = FG;
                }
            }
        }
        img
    }

    #[test]
    fn deletion_rule_basics() {
        // Isolated pixel and interior pixel handling as v1.8's table.
        assert!(deletable(0));
        assert!(!deletable(1)); // one neighbour: an end point is kept
        assert!(deletable(1 | 2 | 32)); // E, N and NE: a corner, simple
        assert!(!deletable(1 | 2)); // E and N without NE are not 4-connected
        assert!(!deletable(1 | 4)); // E and W only: a bridge
    }

    #[test]
    fn disc_features_are_round() {
        let img = disc(128.0, 128.0, 40.0);
        let ext = row_extents(&img);
        let (cx, cy) = find_center(&ext);
        assert_eq!((cx, cy), (128.0, 128.0));
        assert!(eccentricity(&img, cx, cy, &ext) < 1e-3);
        let c = circularity(&img, &ext);
        assert!(c > 0.5 && c <= 1.0, "{c}");
        let mut s = FdScratch::default();
        let fd = fourier_descriptor(&img, cx, cy, &mut s);
        assert!(fd.iter().all(|&v| v < 0.02), "{fd:?}");
        let r = find_radius(std::slice::from_ref(&ext), &[(cx, cy)]);
        assert!((r - 40.0).abs() < 1e-9);
        let a = crate::art::art(
            &img,
            cx,
            cy,
            r,
            &ext,
            &mut crate::art::ArtScratch::default(),
        );
        // Angular coefficients of a centred disc vanish; radial ones do not.
        assert!(a[2..].iter().all(|&v| v < 0.01), "{a:?}");
        assert!(a[0] > 0.1);
    }

    #[test]
    fn two_discs_take_the_multi_part_path() {
        let mut img = disc(80.0, 128.0, 20.0);
        for (a, b) in img.iter_mut().zip(disc(180.0, 128.0, 20.0)) {
            *a = (*a).min(b);
        }
        let (cx, cy) = find_center(&row_extents(&img));
        let mut s = FdScratch::default();
        let single = trace_contour(&img, &mut s.contour, &mut s.mask);
        assert!(single.is_some());
        assert!(is_multi_part(&mut s.mask, &img, &s.contour, &mut s.queue));
        let fd = fourier_descriptor(&img, cx, cy, &mut s);
        // The bridged outline is elongated: a strong second harmonic.
        assert!(fd[1] > 0.05, "{fd:?}");
    }

    /// The integer eccentricity sums are v1.8's floating-point ones, bit for bit.
    #[test]
    fn eccentricity_in_integers_equals_the_float_loop() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for case in 0..40 {
            let mut img = vec![BG; PIXELS];
            let (x0, y0) = ((next() % 200) as usize, (next() % 200) as usize);
            let (w, h) = (1 + (next() % 56) as usize, 1 + (next() % 56) as usize);
            for y in y0..y0 + h {
                for x in x0..x0 + w {
                    if next() % 4 != 0 {
                        img[y * W + x] = (next() % 255) as u8;
                    }
                }
            }
            let ext = row_extents(&img);
            let (cx, cy) = find_center(&ext);
            let float = {
                let (mut i11, mut i02, mut i20, mut count) = (0.0f64, 0.0f64, 0.0f64, 0);
                for y in 0..W {
                    for x in 0..W {
                        if img[y * W + x] < BG {
                            let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                            i02 += dy * dy;
                            i11 += dx * dy;
                            i20 += dx * dx;
                            count += 1;
                        }
                    }
                }
                let (d, s) = (i20 - i02, i20 + i02);
                if count > 1 {
                    ((d * d + 4.0 * i11 * i11) / (s * s)).min(1.0)
                } else {
                    0.0
                }
            };
            let ours = eccentricity(&img, cx, cy, &ext);
            assert_eq!(ours.to_bits(), float.to_bits(), "case {case}");
        }
    }

    #[test]
    fn quantisation_matches_c() {
        assert_eq!(quantise(0.5, 256.0), 128);
        assert_eq!(quantise(0.999, 256.0), 255);
        assert_eq!(quantise(3.0, 256.0), 255);
        assert_eq!(quantise(f64::NAN, 256.0), 0);
        assert_eq!(quantise(f64::INFINITY, 256.0), 0);
    }
}
