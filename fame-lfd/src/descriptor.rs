//! The descriptor of one model and the v1.8 distance between two.

use crate::art::{ART_COEFFS, ArtScratch, art};
use crate::camera::{CAMERA_SETS, ROTATIONS, VIEWS, align_table, camera_sets};
use crate::error::LfdError;
use crate::features::{
    Extents, FD_COEFFS, FdScratch, circularity, eccentricity, find_center, find_radius,
    fourier_descriptor, quantise,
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
/// Bytes of one image in the distance layout ([`Sad`]).
const SAD_BYTES: usize = 64;
/// Where each byte of the distance layout comes from: the 35 ART coefficients and the
/// eccentricity (weight 1), then the 10 Fourier coefficients and the circularity twice
/// (weight 2, as two bytes of weight 1), then zeros.
const SAD_SRC: [Option<usize>; SAD_BYTES] = {
    let mut t = [None; SAD_BYTES];
    let mut k = 0;
    while k < ART_COEFFS {
        t[k] = Some(k);
        k += 1;
    }
    t[ART_COEFFS] = Some(ECC_AT);
    let weight2 = ART_COEFFS + 1;
    let mut f = 0;
    while f < FD_COEFFS {
        t[weight2 + f] = Some(FD_AT + f);
        t[weight2 + FD_COEFFS + 1 + f] = Some(FD_AT + f);
        f += 1;
    }
    t[weight2 + FD_COEFFS] = Some(CIR_AT);
    t[weight2 + 2 * FD_COEFFS + 1] = Some(CIR_AT);
    t
};

type Raw = [u8; RAW_BYTES];
/// One image laid out for the distance ([`SAD_SRC`]): the weighted v1.8 view distance of
/// two images is then the plain sum of absolute differences of their 64 bytes, which
/// compiles to packed SAD instructions (`psadbw` on x86-64, 16 bytes each) without
/// `unsafe` or target-specific code.
type Sad = [[u8; 16]; SAD_BYTES / 16];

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
    /// The same bytes laid out for the distance ([`Sad`]), view major: `[view * 10 + set]`.
    sad: Box<[Sad; IMAGES]>,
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

impl DescriptorBytes {
    /// Reads the four files that v1.8's `3DAlignment` writes for one model:
    /// `<prefix>_q8_v1.8.art`, `.fd`, `.cir` and `.ecc` (raw bytes, no header). The 4-bit
    /// `_q4_v1.8.art` file is not read.
    ///
    /// # Errors
    /// [`LfdError::Io`] naming the file that cannot be read, or
    /// [`LfdError::InvalidLength`] naming the array whose length is wrong.
    pub fn read_v18(prefix: &std::path::Path) -> Result<Self, LfdError> {
        let read = |ext: &str| {
            let mut name = prefix.as_os_str().to_owned();
            name.push(format!("_q8_v1.8.{ext}"));
            let path = std::path::PathBuf::from(name);
            std::fs::read(&path).map_err(|e| LfdError::Io {
                message: e.to_string(),
                path,
            })
        };
        let bytes = DescriptorBytes {
            art: read("art")?,
            fd: read("fd")?,
            cir: read("cir")?,
            ecc: read("ecc")?,
        };
        LightFieldDescriptor::from_bytes(&bytes)?;
        Ok(bytes)
    }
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

/// The 60 rotations as row indices of a [`CostTable`]:
/// `[rotation][m]` = `m * 10 + view of the first model matched to view m of the second`.
fn rotation_indices() -> &'static [[u8; VIEWS]; ROTATIONS] {
    static P: OnceLock<[[u8; VIEWS]; ROTATIONS]> = OnceLock::new();
    P.get_or_init(|| {
        let t = align_table();
        std::array::from_fn(|r| std::array::from_fn(|m| (m * VIEWS) as u8 + t[r][m]))
    })
}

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
        let mut sad = Box::new([[[0u8; 16]; SAD_BYTES / 16]; IMAGES]);
        for (image, r) in raw.iter().enumerate() {
            let (set, view) = (image / VIEWS, image % VIEWS);
            for (b, src) in sad[view * CAMERA_SETS + set]
                .iter_mut()
                .flatten()
                .zip(SAD_SRC)
            {
                *b = src.map_or(0, |k| r[k]);
            }
        }
        LightFieldDescriptor { raw, sad }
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

    /// `min(self.distance(other), cap)`, exactly. For questions such as "is `other` nearer
    /// than `cap`?" (farthest-point sampling asks it of every candidate); the cost does not
    /// depend on `cap`.
    ///
    /// The image costs are 64-byte `vpsadbw` on x86-64 CPUs with AVX-512 (F, BW, CD, DQ,
    /// VL), 32-byte `vpsadbw` with AVX2 (both detected at run time, through `pulp`),
    /// elsewhere on x86 16-byte SSE2 `psadbw` (`safe_arch`), else portable code; all give
    /// the same distances.
    pub fn distance_capped(&self, other: &Self, cap: u32) -> u32 {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(simd) = pulp::x86::V4::try_new() {
            return simd.vectorize(move || self.distance_with(other, cap, Avx512(simd)));
        }
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(simd) = pulp::x86::V3::try_new() {
            return simd.vectorize(move || self.distance_with(other, cap, Avx2(simd)));
        }
        self.distance_with(other, cap, Baseline)
    }

    /// [`Self::distance_capped`] with one image-cost kernel; inlined into the caller, so
    /// that under AVX2 the rotation search is compiled for it too.
    #[inline(always)]
    fn distance_with<K: CostKernel>(&self, other: &Self, cap: u32, kernel: K) -> u32 {
        let table = self.cost_table(other, kernel);
        let best = best_alignment(&table);
        if best < u16::MAX {
            u32::from(best).min(cap)
        } else {
            // Some sum saturated: no alignment costs less than 2^16 - 1 (two very different
            // models), so sum again in u32.
            best_alignment_u32(&table).min(cap)
        }
    }

    /// The view costs of every image pair, laid out for the rotation search ([`CostTable`]).
    #[inline(always)]
    fn cost_table<K: CostKernel>(&self, other: &Self, kernel: K) -> CostTable {
        let mut table = CostTable([[u16::MAX; PAIR_LANES]; VIEWS * VIEWS]);
        // `row[i * 10 + sa]`: image `b` of the other model against view `i` of set `sa`;
        // the ten sets of one view go to ten adjacent lanes of one table row.
        let mut row = [0u16; IMAGES];
        for (j, b) in other.sad.iter().enumerate() {
            kernel.view_costs(&self.sad, b, &mut row);
            let (m, sb) = (j / CAMERA_SETS, j % CAMERA_SETS);
            for (i, costs) in row.chunks_exact(CAMERA_SETS).enumerate() {
                table.0[m * VIEWS + i][sb * CAMERA_SETS..(sb + 1) * CAMERA_SETS]
                    .copy_from_slice(costs);
            }
        }
        table
    }
}

/// The weighted v1.8 view distances of one image `b` against every image of a descriptor,
/// into `out[image]`: at most 58 × 255 < 2^16 each.
trait CostKernel: Copy {
    fn view_costs(self, images: &[Sad; IMAGES], b: &Sad, out: &mut [u16; IMAGES]);
}

/// The kernel every build has: SSE2 on x86 and x86-64, else portable code.
#[derive(Clone, Copy)]
struct Baseline;

/// The AVX2 kernel, with the token that proves the CPU has it.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[derive(Clone, Copy)]
struct Avx2(pulp::x86::V3);

/// The AVX-512 kernel, with the token that proves the CPU has AVX-512 F/BW/CD/DQ/VL.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[derive(Clone, Copy)]
struct Avx512(pulp::x86::V4);

/// Camera-set pairs, `sb * 10 + sa` (set `sb` of the second model, `sa` of the first).
const SET_PAIRS: usize = CAMERA_SETS * CAMERA_SETS;
/// Camera-set pairs padded to a multiple of 8 lanes; the padding holds `u16::MAX`.
const PAIR_LANES: usize = SET_PAIRS.next_multiple_of(8);

/// The view costs of two descriptors, `[m * 10 + i][sb * 10 + sa]`: view `i` of camera set
/// `sa` of the first model against view `m` of set `sb` of the second. One rotation then
/// sums ten rows, every camera-set pair at once, in u16 lanes.
#[repr(align(16))]
struct CostTable([[u16; PAIR_LANES]; VIEWS * VIEWS]);

/// The smallest summed cost over all camera-set pairs and rotations, saturated at
/// `u16::MAX`: the sums of one rotation are saturating u16 additions of ten table rows
/// (vectorised as `paddusw`), so every sum is `min(true sum, 65535)` and the result is exact
/// whenever it is below 65535.
#[inline(always)]
fn best_alignment(table: &CostTable) -> u16 {
    let mut best = [u16::MAX; PAIR_LANES];
    for idx in rotation_indices() {
        let mut acc = table.0[usize::from(idx[0])];
        for &k in &idx[1..] {
            let row = &table.0[usize::from(k)];
            for (a, &c) in acc.iter_mut().zip(row) {
                *a = a.saturating_add(c);
            }
        }
        for (b, &a) in best.iter_mut().zip(&acc) {
            *b = (*b).min(a);
        }
    }
    best.into_iter().min().unwrap_or(u16::MAX)
}

/// [`best_alignment`] summed in u32, for the rare pair whose every alignment costs at least
/// `u16::MAX`.
#[inline(always)]
fn best_alignment_u32(table: &CostTable) -> u32 {
    let mut best = u32::MAX;
    for idx in rotation_indices() {
        for pair in 0..SET_PAIRS {
            let s: u32 = idx
                .iter()
                .map(|&k| u32::from(table.0[usize::from(k)][pair]))
                .sum();
            best = best.min(s);
        }
    }
    best
}

/// Four SSE2 `psadbw` per image pair, through `safe_arch`'s safe wrappers.
#[cfg(all(
    any(target_arch = "x86", target_arch = "x86_64"),
    target_feature = "sse2"
))]
impl CostKernel for Baseline {
    #[inline(always)]
    fn view_costs(self, images: &[Sad; IMAGES], b: &Sad, out: &mut [u16; IMAGES]) {
        use safe_arch::{
            add_i16_m128i, add_i64_m128i, byte_shr_imm_u128_m128i, get_i64_from_m128i_s,
            load_unaligned_m128i, m128i, shl_imm_u64_m128i, sum_of_u8_abs_diff_m128i,
        };
        let [b0, b1, b2, b3] = b.each_ref().map(load_unaligned_m128i);
        // Two u64 lanes, the sums of bytes 0-7 and 8-15 of each 16-byte chunk: at most
        // 32 × 255 < 2^16 each.
        let sad = |a: &Sad| -> m128i {
            let [a0, a1, a2, a3] = a.each_ref().map(load_unaligned_m128i);
            add_i64_m128i(
                add_i64_m128i(
                    sum_of_u8_abs_diff_m128i(a0, b0),
                    sum_of_u8_abs_diff_m128i(a1, b1),
                ),
                add_i64_m128i(
                    sum_of_u8_abs_diff_m128i(a2, b2),
                    sum_of_u8_abs_diff_m128i(a3, b3),
                ),
            )
        };
        // Four images at a time: their lane sums packed into the four u16 fields of each
        // u64 lane, then the two lanes added as u16s (each total is below 2^16), so one
        // 64-bit move yields four costs.
        for (o, a) in out.chunks_exact_mut(4).zip(images.chunks_exact(4)) {
            let p = add_i64_m128i(
                add_i64_m128i(sad(&a[0]), shl_imm_u64_m128i::<16>(sad(&a[1]))),
                add_i64_m128i(
                    shl_imm_u64_m128i::<32>(sad(&a[2])),
                    shl_imm_u64_m128i::<48>(sad(&a[3])),
                ),
            );
            let q = add_i16_m128i(p, byte_shr_imm_u128_m128i::<8>(p));
            unpack4(get_i64_from_m128i_s(q) as u64, o);
        }
    }
}

/// Portable code, for targets without SSE2.
#[cfg(not(all(
    any(target_arch = "x86", target_arch = "x86_64"),
    target_feature = "sse2"
)))]
impl CostKernel for Baseline {
    #[inline(always)]
    fn view_costs(self, images: &[Sad; IMAGES], b: &Sad, out: &mut [u16; IMAGES]) {
        for (o, a) in out.iter_mut().zip(images) {
            let mut s = 0u16;
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                s += u16::from(x.abs_diff(*y));
            }
            *o = s;
        }
    }
}

/// Two 32-byte `vpsadbw` per image pair.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl CostKernel for Avx2 {
    #[inline(always)]
    fn view_costs(self, images: &[Sad; IMAGES], b: &Sad, out: &mut [u16; IMAGES]) {
        use pulp::{bytemuck::cast, u8x32, u64x4};
        let simd = self.0;
        let load = |lo: [u8; 16], hi: [u8; 16]| -> u8x32 { cast([lo, hi]) };
        let (b01, b23) = (load(b[0], b[1]), load(b[2], b[3]));
        // Four u64 lanes of at most 16 × 255 < 2^16 each.
        let sad = |a: &Sad| -> u64x4 {
            simd.wrapping_add_u64x4(
                simd.sum_of_absolute_differences_u8x32(load(a[0], a[1]), b01),
                simd.sum_of_absolute_differences_u8x32(load(a[2], a[3]), b23),
            )
        };
        let add = |x, y| simd.wrapping_add_u64x4(x, y);
        // As the SSE2 kernel: four images' lane sums in the four u16 fields of each lane
        // (no field carries: each total is below 2^16).
        let packed = |a: &[Sad]| -> u64x4 {
            add(
                add(sad(&a[0]), simd.shl_const_u64x4::<16>(sad(&a[1]))),
                add(
                    simd.shl_const_u64x4::<32>(sad(&a[2])),
                    simd.shl_const_u64x4::<48>(sad(&a[3])),
                ),
            )
        };
        let avx2 = simd.avx2;
        // Lanes (0, 1) and (2, 3) of `x` and of `y` summed, interleaved per 128-bit half:
        // (x01, y01 | x23, y23).
        let pairs = |x: u64x4, y: u64x4| -> u64x4 {
            let (x, y) = (cast(x), cast(y));
            add(
                cast(avx2._mm256_unpacklo_epi64(x, y)),
                cast(avx2._mm256_unpackhi_epi64(x, y)),
            )
        };
        // The low halves of `x` and `y` plus their high halves.
        let halves = |x: u64x4, y: u64x4| -> u64x4 {
            let (x, y) = (cast(x), cast(y));
            add(
                cast(avx2._mm256_permute2x128_si256::<0x20>(x, y)),
                cast(avx2._mm256_permute2x128_si256::<0x31>(x, y)),
            )
        };
        let (head, tail) = out.split_at_mut(IMAGES / 16 * 16);
        for (o, a) in head.chunks_exact_mut(16).zip(images.chunks_exact(16)) {
            // A transposing reduction: lane `k` of `r` sums the lanes of the k-th packed
            // vector, the costs of images `4k..4k + 4` in its u16 fields, so `r` holds the
            // 16 costs in order.
            let (p0, p1) = (packed(&a[0..4]), packed(&a[4..8]));
            let (p2, p3) = (packed(&a[8..12]), packed(&a[12..16]));
            let r = halves(pairs(p0, p1), pairs(p2, p3));
            let costs: [u16; 16] = cast(r);
            o.copy_from_slice(&costs);
        }
        let rest = &images[IMAGES / 16 * 16..];
        for (o, a) in tail.chunks_exact_mut(4).zip(rest.chunks_exact(4)) {
            let u64x4(w0, w1, w2, w3) = packed(a);
            unpack4(w0.wrapping_add(w1).wrapping_add(w2).wrapping_add(w3), o);
        }
    }
}

/// One 64-byte `vpsadbw` per image pair; 32 images' costs leave the vector unit in one
/// 64-byte store.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl CostKernel for Avx512 {
    #[inline(always)]
    fn view_costs(self, images: &[Sad; IMAGES], b: &Sad, out: &mut [u16; IMAGES]) {
        use pulp::{bytemuck::cast, u8x64, u64x8};
        let simd = self.0;
        let b: u8x64 = cast(*b);
        let (f, add) = (simd.avx512f, |x, y| simd.wrapping_add_u64x8(x, y));
        // Eight u64 lanes of at most 8 × 255 < 2^16 each.
        let sad = |a: &Sad| simd.sum_of_absolute_differences_u8x64(cast(*a), b);
        // As the SSE2 kernel: four images' lane sums in the four u16 fields of each lane
        // (no field carries: each total is below 2^16).
        let packed = |a: &[Sad]| -> u64x8 {
            add(
                add(sad(&a[0]), simd.shl_const_u64x8::<16>(sad(&a[1]))),
                add(
                    simd.shl_const_u64x8::<32>(sad(&a[2])),
                    simd.shl_const_u64x8::<48>(sad(&a[3])),
                ),
            )
        };
        // Lane `2l` and `2l + 1` sums of `x` and of `y`, interleaved: the lanes of 128-bit
        // block `l` are (x's, y's).
        let pairs = |x: u64x8, y: u64x8| -> u64x8 {
            let (x, y) = (cast(x), cast(y));
            add(
                cast(f._mm512_unpacklo_epi64(x, y)),
                cast(f._mm512_unpackhi_epi64(x, y)),
            )
        };
        // Blocks (0, 2) of `x` then of `y`, plus blocks (1, 3) of each.
        let blocks = |x: u64x8, y: u64x8| -> u64x8 {
            let (x, y) = (cast(x), cast(y));
            add(
                cast(f._mm512_shuffle_i64x2::<0x88>(x, y)),
                cast(f._mm512_shuffle_i64x2::<0xdd>(x, y)),
            )
        };
        let (head, tail) = out.split_at_mut(IMAGES / 32 * 32);
        for (o, a) in head.chunks_exact_mut(32).zip(images.chunks_exact(32)) {
            // (Written out: a closure passed to `array::from_fn` would be compiled without
            // AVX-512 and call the intrinsics out of line.)
            let p = [
                packed(&a[0..4]),
                packed(&a[4..8]),
                packed(&a[8..12]),
                packed(&a[12..16]),
                packed(&a[16..20]),
                packed(&a[20..24]),
                packed(&a[24..28]),
                packed(&a[28..32]),
            ];
            // A transposing reduction: lane `k` of `r` is the sum of the lanes of `p[k]`,
            // that is the costs of images `4k..4k + 4` in its u16 fields, so `r` holds the
            // 32 costs in order.
            let r = blocks(
                blocks(pairs(p[0], p[1]), pairs(p[2], p[3])),
                blocks(pairs(p[4], p[5]), pairs(p[6], p[7])),
            );
            let costs: [u16; 32] = cast(r);
            o.copy_from_slice(&costs);
        }
        let rest = &images[IMAGES / 32 * 32..];
        for (o, a) in tail.chunks_exact_mut(4).zip(rest.chunks_exact(4)) {
            let lanes: [u64; 8] = cast(packed(a));
            unpack4(lanes.into_iter().fold(0u64, u64::wrapping_add), o);
        }
    }
}

/// The four u16 fields of `v`, low first, into `out`.
#[inline(always)]
fn unpack4(v: u64, out: &mut [u16]) {
    for (k, c) in out.iter_mut().enumerate() {
        *c = (v >> (16 * k)) as u16;
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn descriptor(bytes: &[u8]) -> LightFieldDescriptor {
        LightFieldDescriptor::from_raw(
            bytes
                .chunks_exact(RAW_BYTES)
                .map(|c| std::array::from_fn(|k| c[k]))
                .collect(),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Every kernel this CPU can run gives the same distance (the integration tests
        /// reach only the one `distance` picks here).
        #[test]
        fn kernels_agree(
            a in proptest::collection::vec(any::<u8>(), IMAGES * RAW_BYTES),
            noise in proptest::collection::vec((0usize..IMAGES * RAW_BYTES, any::<u8>()), 0..300),
            far in any::<bool>(),
        ) {
            let mut b = a.clone();
            if far {
                b.iter_mut().for_each(|x| *x = 255 - *x);
            }
            for (i, v) in noise {
                b[i] = v;
            }
            let (a, b) = (descriptor(&a), descriptor(&b));
            let base = a.distance_with(&b, u32::MAX, Baseline);
            prop_assert_eq!(base, b.distance_with(&a, u32::MAX, Baseline));
            prop_assert_eq!(base, a.distance(&b));
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            if let Some(simd) = pulp::x86::V3::try_new() {
                prop_assert_eq!(base, simd.vectorize(|| a.distance_with(&b, u32::MAX, Avx2(simd))));
            }
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            if let Some(simd) = pulp::x86::V4::try_new() {
                prop_assert_eq!(base, simd.vectorize(|| a.distance_with(&b, u32::MAX, Avx512(simd))));
            }
        }
    }
}
