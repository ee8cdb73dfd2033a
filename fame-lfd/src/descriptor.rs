//! The descriptor of one model and the v1.8 distance between two.

use crate::camera::{CAMERA_SETS, ROTATIONS, VIEWS, align_table, camera_sets};
use crate::error::LfdError;
use crate::features::{
    ART_COEFFS, ArtScratch, Extents, FD_COEFFS, FdScratch, art, circularity, eccentricity,
    find_center, find_radius, fourier_descriptor, quantise,
};
use crate::render::{IMAGE_SIZE, NormalisedMesh, PIXELS, Rasterizer};
use fame_geom::{Mesh, Shape};
use std::sync::OnceLock;

/// Number of images per descriptor (10 camera sets × 10 views).
pub const IMAGES: usize = CAMERA_SETS * VIEWS;
/// Bytes of one image in v1.8 order: 35 ART, 10 FD, circularity, eccentricity.
const RAW_BYTES: usize = ART_COEFFS + FD_COEFFS + 2;
const FD_AT: usize = ART_COEFFS;
const CIR_AT: usize = FD_AT + FD_COEFFS;
const ECC_AT: usize = CIR_AT + 1;
/// Images padded to a multiple of 16 for the transposed layout.
const LANES: usize = 112;
/// Weighted slots of a view: the bytes of weight 1 (35 ART, eccentricity), then those of
/// weight 2 (10 FD, circularity).
const SLOTS: usize = RAW_BYTES;
const WEIGHT1: usize = ART_COEFFS + 1;
/// For each slot, the raw byte it holds.
const SLOT_SRC: [usize; SLOTS] = {
    let mut t = [0; SLOTS];
    let mut k = 0;
    while k < ART_COEFFS {
        t[k] = k;
        k += 1;
    }
    t[ART_COEFFS] = ECC_AT;
    let mut f = 0;
    while f < FD_COEFFS {
        t[WEIGHT1 + f] = FD_AT + f;
        f += 1;
    }
    t[WEIGHT1 + FD_COEFFS] = CIR_AT;
    t
};

type Raw = [u8; RAW_BYTES];
/// One byte slot of every image, `[image]`, zero padded: the view distance of one image of
/// another model against all images of this one is then a loop over lanes that the
/// compiler vectorises.
type Column = [u8; LANES];

/// The Light Field Descriptor of a model, quantised to bytes exactly as v1.8 stores it.
///
/// For each of the 10 camera sets and 10 views: 35 ART coefficients, 10 Fourier
/// coefficients, circularity and eccentricity, one byte each. Compare two with
/// [`LightFieldDescriptor::distance`].
///
/// With the `serde` feature it serialises as the four v1.8 byte arrays
/// ([`DescriptorBytes`]).
#[derive(Clone, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "DescriptorBytes", into = "DescriptorBytes")
)]
pub struct LightFieldDescriptor {
    /// `IMAGES` images in v1.8 byte order, camera set major.
    raw: Vec<Raw>,
    /// The same bytes transposed for the distance: `[slot][image]` ([`SLOT_SRC`]).
    columns: Box<[Column; SLOTS]>,
}

impl std::fmt::Debug for LightFieldDescriptor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sum: u64 = self.raw.iter().flatten().map(|&b| u64::from(b)).sum();
        f.debug_struct("LightFieldDescriptor")
            .field("images", &self.raw.len())
            .field("byte_sum", &sum)
            .finish()
    }
}

/// The four arrays of a v1.8 descriptor, laid out as its `_q8_v1.8.art`, `.fd`, `.cir` and
/// `.ecc` files: `[camera set][view][coefficient]`.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DescriptorBytes {
    /// ART coefficients, 10 × 10 × 35 bytes.
    pub art: Vec<u8>,
    /// Fourier-descriptor coefficients, 10 × 10 × 10 bytes.
    pub fd: Vec<u8>,
    /// Circularity, 10 × 10 bytes.
    pub cir: Vec<u8>,
    /// Eccentricity, 10 × 10 bytes.
    pub ecc: Vec<u8>,
}

impl From<LightFieldDescriptor> for DescriptorBytes {
    fn from(d: LightFieldDescriptor) -> Self {
        d.to_bytes()
    }
}

impl TryFrom<DescriptorBytes> for LightFieldDescriptor {
    type Error = LfdError;
    fn try_from(b: DescriptorBytes) -> Result<Self, LfdError> {
        LightFieldDescriptor::from_bytes(&b)
    }
}

/// The 60 rotations as flat indices into a camera-set pair's 10 × 10 cost block:
/// `[rotation][m]` = `m * 10 + view of the first model matched to view m of the second`.
fn rotation_indices() -> &'static [[u8; VIEWS]; ROTATIONS] {
    static P: OnceLock<[[u8; VIEWS]; ROTATIONS]> = OnceLock::new();
    P.get_or_init(|| {
        let t = align_table();
        std::array::from_fn(|r| std::array::from_fn(|m| (m * VIEWS) as u8 + t[r][m]))
    })
}

/// A camera-set pair's view costs, `[m * 10 + i]`: view `i` of the first model against
/// view `m` of the second; padded to 128 so that `u8 & 127` indices need no bounds check.
type Block = [u16; 128];

impl LightFieldDescriptor {
    /// The descriptor of a mesh: normalised, rendered from the 100 cameras, featurised.
    pub fn from_mesh(mesh: &Mesh) -> Result<Self, LfdError> {
        Ok(Self::from_normalised(&NormalisedMesh::from_mesh(mesh)?))
    }

    /// The descriptor of a whole shape, all parts merged into one mesh.
    pub fn from_shape(shape: &Shape) -> Result<Self, LfdError> {
        Ok(Self::from_normalised(&NormalisedMesh::from_shape(shape)?))
    }

    fn from_normalised(mesh: &NormalisedMesh) -> Self {
        #[cfg(feature = "parallel")]
        let sets: Vec<[Raw; VIEWS]> = {
            use rayon::prelude::*;
            (0..CAMERA_SETS)
                .into_par_iter()
                .map(|s| camera_set_views(mesh, s))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let sets: Vec<[Raw; VIEWS]> = (0..CAMERA_SETS)
            .map(|s| camera_set_views(mesh, s))
            .collect();
        Self::from_raw(sets.into_iter().flatten().collect())
    }

    /// The v1.8 byte arrays of this descriptor.
    pub fn to_bytes(&self) -> DescriptorBytes {
        let mut b = DescriptorBytes {
            art: Vec::with_capacity(IMAGES * ART_COEFFS),
            fd: Vec::with_capacity(IMAGES * FD_COEFFS),
            cir: Vec::with_capacity(IMAGES),
            ecc: Vec::with_capacity(IMAGES),
        };
        for v in &self.raw {
            b.art.extend_from_slice(&v[..ART_COEFFS]);
            b.fd.extend_from_slice(&v[FD_AT..FD_AT + FD_COEFFS]);
            b.cir.push(v[CIR_AT]);
            b.ecc.push(v[ECC_AT]);
        }
        b
    }

    /// A descriptor from v1.8 byte arrays (for example the files `3DAlignment` writes).
    pub fn from_bytes(b: &DescriptorBytes) -> Result<Self, LfdError> {
        for (field, len, expected) in [
            ("art", b.art.len(), IMAGES * ART_COEFFS),
            ("fd", b.fd.len(), IMAGES * FD_COEFFS),
            ("cir", b.cir.len(), IMAGES),
            ("ecc", b.ecc.len(), IMAGES),
        ] {
            if len != expected {
                return Err(LfdError::InvalidLength {
                    field,
                    expected,
                    found: len,
                });
            }
        }
        let raw = (0..IMAGES)
            .map(|i| {
                raw_image(
                    &b.art[i * ART_COEFFS..(i + 1) * ART_COEFFS],
                    &b.fd[i * FD_COEFFS..(i + 1) * FD_COEFFS],
                    b.cir[i],
                    b.ecc[i],
                )
            })
            .collect();
        Ok(Self::from_raw(raw))
    }

    fn from_raw(raw: Vec<Raw>) -> Self {
        let mut columns = Box::new([[0u8; LANES]; SLOTS]);
        for (i, r) in raw.iter().enumerate() {
            for (col, &src) in columns.iter_mut().zip(&SLOT_SRC) {
                col[i] = r[src];
            }
        }
        LightFieldDescriptor { raw, columns }
    }

    /// The quantised ART coefficients of one image (`set` and `view` below 10).
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn art(&self, set: usize, view: usize) -> &[u8] {
        &self.raw[set * VIEWS + view][..ART_COEFFS]
    }

    /// The quantised Fourier coefficients of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn fourier(&self, set: usize, view: usize) -> &[u8] {
        &self.raw[set * VIEWS + view][FD_AT..FD_AT + FD_COEFFS]
    }

    /// The quantised circularity of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn circularity(&self, set: usize, view: usize) -> u8 {
        self.raw[set * VIEWS + view][CIR_AT]
    }

    /// The quantised eccentricity of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn eccentricity(&self, set: usize, view: usize) -> u8 {
        self.raw[set * VIEWS + view][ECC_AT]
    }

    /// The LFD distance of v1.8 (with the source eccentricity read, as the original program
    /// does): the minimum over 10 × 10 camera-set pairs and the 60 dodecahedron rotations of
    /// the summed view costs `Σ|ΔART| + 2 Σ|ΔFD| + 2 |Δcir| + |Δecc|`.
    ///
    /// `a.distance(b)` equals v1.8's `Distance a b`; it is symmetric and `d(a, a) = 0`.
    pub fn distance(&self, other: &Self) -> u32 {
        self.distance_capped(other, u32::MAX)
    }

    /// `min(self.distance(other), cap)`, exactly, and faster the smaller `cap` is: the search
    /// over camera-set pairs and rotations stops as soon as no pair can beat `cap`. For
    /// questions such as "is `other` nearer than `cap`?" (farthest-point sampling asks it of
    /// every candidate).
    pub fn distance_capped(&self, other: &Self, cap: u32) -> u32 {
        let rots = rotation_indices();
        // cost[j][i]: view i of self against view j of other (camera set major), at most
        // 58 × 255 < 2^16.
        let mut cost = [[0u16; LANES]; IMAGES];
        for (row, b) in cost.iter_mut().zip(&other.raw) {
            view_costs(&self.columns, b, row);
        }
        // A lower bound of each camera-set pair: every matched view costs at least the
        // smallest cost of its row.
        let mut order = [(0u32, 0u8, 0u8); CAMERA_SETS * CAMERA_SETS];
        for sb in 0..CAMERA_SETS {
            for sa in 0..CAMERA_SETS {
                let mut bound = 0u32;
                for row in &cost[sb * VIEWS..(sb + 1) * VIEWS] {
                    let r = &row[sa * VIEWS..(sa + 1) * VIEWS];
                    bound += u32::from(r.iter().copied().min().unwrap_or(0));
                }
                order[sb * CAMERA_SETS + sa] = (bound, sb as u8, sa as u8);
            }
        }
        order.sort_unstable();
        // Most promising camera-set pairs first, until the bound reaches the best found.
        let mut best = cap;
        let mut block: Block = [0; 128];
        for &(bound, sb, sa) in &order {
            if bound >= best {
                break;
            }
            let (sb, sa) = (usize::from(sb), usize::from(sa));
            for m in 0..VIEWS {
                let row = &cost[sb * VIEWS + m][sa * VIEWS..(sa + 1) * VIEWS];
                block[m * VIEWS..(m + 1) * VIEWS].copy_from_slice(row);
            }
            best = best.min(best_rotation(&block, rots, best));
        }
        best
    }
}

/// The weighted v1.8 view distances of one image `b` (raw bytes) against every image of a
/// descriptor (its columns), into `out[image]`.
#[inline]
fn view_costs(columns: &[Column; SLOTS], b: &Raw, out: &mut [u16; LANES]) {
    let bs: [u8; SLOTS] = std::array::from_fn(|k| b[SLOT_SRC[k]]);
    let mut w1 = [0u16; LANES];
    let mut w2 = [0u16; LANES];
    add_diffs(&mut w1, &columns[..WEIGHT1], &bs[..WEIGHT1]);
    add_diffs(&mut w2, &columns[WEIGHT1..], &bs[WEIGHT1..]);
    for ((o, &x), &y) in out.iter_mut().zip(&w1).zip(&w2) {
        *o = x + 2 * y;
    }
}

/// |a - b| of bytes as saturating differences (stays in u8 lanes; `abs_diff` widens).
#[inline(always)]
fn diff(a: u8, b: u8) -> u16 {
    u16::from(a.saturating_sub(b) | b.saturating_sub(a))
}

/// `acc[i] += Σ_k |columns[k][i] - bs[k]|`, four slots per pass over the accumulator.
#[inline]
fn add_diffs(acc: &mut [u16; LANES], columns: &[Column], bs: &[u8]) {
    let quads = columns.chunks_exact(4).zip(bs.chunks_exact(4));
    for (c, b) in quads {
        let (c0, c1, c2, c3) = (&c[0], &c[1], &c[2], &c[3]);
        for i in 0..LANES {
            acc[i] += diff(c0[i], b[0]) + diff(c1[i], b[1]) + diff(c2[i], b[2]) + diff(c3[i], b[3]);
        }
    }
    let done = columns.len() / 4 * 4;
    for (col, &bk) in columns[done..].iter().zip(&bs[done..]) {
        for (x, &a) in acc.iter_mut().zip(col) {
            *x += diff(a, bk);
        }
    }
}

/// The smallest summed cost over the 60 rotations of one camera-set pair's view costs, or
/// any value of at least `limit` when none is below it (a rotation is abandoned as soon as
/// its first half reaches `limit`).
#[inline]
fn best_rotation(block: &Block, rots: &[[u8; VIEWS]; ROTATIONS], limit: u32) -> u32 {
    let mut best = limit;
    for idx in rots {
        let (first, second) = idx.split_at(VIEWS / 2);
        let mut s = 0u32;
        for &k in first {
            s += u32::from(block[usize::from(k & 127)]);
        }
        if s >= best {
            continue;
        }
        for &k in second {
            s += u32::from(block[usize::from(k & 127)]);
        }
        best = best.min(s);
    }
    best
}

fn raw_image(art: &[u8], fd: &[u8], cir: u8, ecc: u8) -> Raw {
    let mut v = [0u8; RAW_BYTES];
    v[..ART_COEFFS].copy_from_slice(art);
    v[FD_AT..FD_AT + FD_COEFFS].copy_from_slice(fd);
    v[CIR_AT] = cir;
    v[ECC_AT] = ecc;
    v
}

/// Renders the 10 views of one camera set into `images`, with their row extents.
fn render_set(
    raster: &mut Rasterizer,
    mesh: &NormalisedMesh,
    set: usize,
    images: &mut [Vec<u8>],
    ext: &mut [Extents],
) {
    for ((img, ext), eye) in images
        .iter_mut()
        .zip(ext.iter_mut())
        .zip(&camera_sets()[set][..VIEWS])
    {
        raster.render(mesh, *eye, img, ext);
    }
}

/// The buffers of one camera set, kept per thread from one set (and descriptor) to the
/// next: images, extents and the feature scratch, whose FFT planner caches its plans.
struct SetScratch {
    raster: Rasterizer,
    images: Vec<Vec<u8>>,
    extents: Vec<Extents>,
    art: ArtScratch,
    fd: FdScratch,
}

impl Default for SetScratch {
    fn default() -> Self {
        SetScratch {
            raster: Rasterizer::default(),
            images: vec![vec![0u8; PIXELS]; VIEWS],
            extents: vec![[(0u16, 0u16); IMAGE_SIZE]; VIEWS],
            art: ArtScratch::default(),
            fd: FdScratch::default(),
        }
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<SetScratch> = std::cell::RefCell::default();
}

fn camera_set_views(mesh: &NormalisedMesh, set: usize) -> [Raw; VIEWS] {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut s) => camera_set_views_with(mesh, set, &mut s),
        // Not reached (nothing here re-enters), but fresh buffers would do as well.
        Err(_) => camera_set_views_with(mesh, set, &mut SetScratch::default()),
    })
}

fn camera_set_views_with(mesh: &NormalisedMesh, set: usize, s: &mut SetScratch) -> [Raw; VIEWS] {
    let SetScratch {
        raster,
        images,
        extents,
        art: art_scratch,
        fd: fd_scratch,
    } = s;
    render_set(raster, mesh, set, images, extents);
    let centers: Vec<(f64, f64)> = extents.iter().map(find_center).collect();
    let radius = find_radius(extents, &centers);
    std::array::from_fn(|i| {
        let (cx, cy) = centers[i];
        let (img, ext) = (&images[i], &extents[i]);
        let a = art(img, cx, cy, radius, ext, art_scratch);
        let f = fourier_descriptor(img, cx, cy, fd_scratch);
        let e = eccentricity(img, cx, cy, ext);
        let c = circularity(img, ext);
        let qa: [u8; ART_COEFFS] = a.map(|v| quantise(v, 256.0));
        let qf: [u8; FD_COEFFS] = f.map(|v| quantise(v, 512.0));
        raw_image(&qa, &qf, quantise(c, 256.0), quantise(e, 256.0))
    })
}

/// The 100 silhouettes v1.8 would render for a mesh, camera set major, each 256 × 256 bytes
/// in `glReadPixels` order (row 0 at the bottom), 0 for covered pixels and 255 elsewhere.
pub fn render_silhouettes(mesh: &Mesh) -> Result<Vec<Vec<u8>>, LfdError> {
    let m = NormalisedMesh::from_mesh(mesh)?;
    let mut images = vec![vec![0u8; PIXELS]; IMAGES];
    let mut extents = vec![[(0u16, 0u16); IMAGE_SIZE]; VIEWS];
    let mut raster = Rasterizer::default();
    for (set, chunk) in images.chunks_mut(VIEWS).enumerate() {
        render_set(&mut raster, &m, set, chunk, &mut extents);
    }
    Ok(images)
}
