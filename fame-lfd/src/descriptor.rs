//! The descriptor of one model and the v1.8 distance between two.

use crate::camera::{CAMERA_SETS, ROTATIONS, VIEWS, align_table, camera_sets};
use crate::error::LfdError;
use crate::features::{
    ART_COEFFS, ArtScratch, FD_COEFFS, FdScratch, art, circularity, eccentricity, find_center,
    find_radius, fourier_descriptor, quantise,
};
use crate::render::{NormalisedMesh, PIXELS, Rasterizer};
use fame_geom::{Mesh, Shape};
use std::sync::OnceLock;

/// Number of images per descriptor (10 camera sets × 10 views).
pub const IMAGES: usize = CAMERA_SETS * VIEWS;
/// Bytes of one packed view: 35 ART, the 10 FD bytes twice, circularity twice, eccentricity,
/// then zero padding, so that the weighted v1.8 view distance is a plain sum of absolute
/// differences.
const VIEW_BYTES: usize = 64;
const FD_AT: usize = ART_COEFFS;
const FD2_AT: usize = FD_AT + FD_COEFFS;
const CIR_AT: usize = FD2_AT + FD_COEFFS;
const ECC_AT: usize = CIR_AT + 2;

type View = [u8; VIEW_BYTES];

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
    /// `IMAGES` packed views, camera set major.
    views: Vec<View>,
}

impl std::fmt::Debug for LightFieldDescriptor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sum: u64 = self.views.iter().flatten().map(|&b| u64::from(b)).sum();
        f.debug_struct("LightFieldDescriptor")
            .field("images", &self.views.len())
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

/// The 60 view permutations: `[rotation][view]` = view of the other model matched to `view`.
fn rotation_perms() -> &'static [[u8; VIEWS]; ROTATIONS] {
    static P: OnceLock<[[u8; VIEWS]; ROTATIONS]> = OnceLock::new();
    P.get_or_init(|| {
        let t = align_table();
        std::array::from_fn(|r| std::array::from_fn(|v| t[r][v]))
    })
}

#[inline]
fn sad(a: &View, b: &View) -> u32 {
    let mut s = 0u32;
    for i in 0..VIEW_BYTES {
        s += u32::from(a[i].abs_diff(b[i]));
    }
    s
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
        let sets: Vec<[View; VIEWS]> = {
            use rayon::prelude::*;
            (0..CAMERA_SETS)
                .into_par_iter()
                .map(|s| camera_set_views(mesh, s))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let sets: Vec<[View; VIEWS]> = (0..CAMERA_SETS)
            .map(|s| camera_set_views(mesh, s))
            .collect();
        LightFieldDescriptor {
            views: sets.into_iter().flatten().collect(),
        }
    }

    /// The v1.8 byte arrays of this descriptor.
    pub fn to_bytes(&self) -> DescriptorBytes {
        let mut b = DescriptorBytes {
            art: Vec::with_capacity(IMAGES * ART_COEFFS),
            fd: Vec::with_capacity(IMAGES * FD_COEFFS),
            cir: Vec::with_capacity(IMAGES),
            ecc: Vec::with_capacity(IMAGES),
        };
        for v in &self.views {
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
        let views = (0..IMAGES)
            .map(|i| {
                pack(
                    &b.art[i * ART_COEFFS..(i + 1) * ART_COEFFS],
                    &b.fd[i * FD_COEFFS..(i + 1) * FD_COEFFS],
                    b.cir[i],
                    b.ecc[i],
                )
            })
            .collect();
        Ok(LightFieldDescriptor { views })
    }

    /// The quantised ART coefficients of one image (`set` and `view` below 10).
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn art(&self, set: usize, view: usize) -> &[u8] {
        &self.views[set * VIEWS + view][..ART_COEFFS]
    }

    /// The quantised Fourier coefficients of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn fourier(&self, set: usize, view: usize) -> &[u8] {
        &self.views[set * VIEWS + view][FD_AT..FD_AT + FD_COEFFS]
    }

    /// The quantised circularity of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn circularity(&self, set: usize, view: usize) -> u8 {
        self.views[set * VIEWS + view][CIR_AT]
    }

    /// The quantised eccentricity of one image.
    ///
    /// # Panics
    /// If `set` or `view` is 10 or more.
    pub fn eccentricity(&self, set: usize, view: usize) -> u8 {
        self.views[set * VIEWS + view][ECC_AT]
    }

    /// The LFD distance of v1.8 (with the source eccentricity read, as the original program
    /// does): the minimum over 10 × 10 camera-set pairs and the 60 dodecahedron rotations of
    /// the summed view costs `Σ|ΔART| + 2 Σ|ΔFD| + 2 |Δcir| + |Δecc|`.
    ///
    /// `a.distance(b)` equals v1.8's `Distance a b`; it is symmetric and `d(a, a) = 0`.
    pub fn distance(&self, other: &Self) -> u32 {
        // cost[j][i]: view i of self (camera set major) against view j of other.
        let mut cost = [[0u16; IMAGES]; IMAGES];
        for (row, b) in cost.iter_mut().zip(&other.views) {
            for (c, a) in row.iter_mut().zip(&self.views) {
                *c = sad(a, b) as u16; // at most 58 × 255 < 2^16
            }
        }
        let perms = rotation_perms();
        let mut best = u32::MAX;
        let mut block = [[0u16; VIEWS]; VIEWS];
        for sb in 0..CAMERA_SETS {
            for sa in 0..CAMERA_SETS {
                // Lower bound: each matched view costs at least its row minimum.
                let mut bound = 0u32;
                for (m, brow) in block.iter_mut().enumerate() {
                    brow.copy_from_slice(&cost[sb * VIEWS + m][sa * VIEWS..(sa + 1) * VIEWS]);
                    bound += u32::from(brow.iter().copied().min().unwrap_or(0));
                }
                if bound >= best {
                    continue;
                }
                for perm in perms {
                    let mut s = 0u32;
                    for m in 0..VIEWS {
                        s += u32::from(block[m][perm[m] as usize]);
                    }
                    best = best.min(s);
                }
            }
        }
        best
    }
}

fn pack(art: &[u8], fd: &[u8], cir: u8, ecc: u8) -> View {
    let mut v = [0u8; VIEW_BYTES];
    v[..ART_COEFFS].copy_from_slice(art);
    v[FD_AT..FD_AT + FD_COEFFS].copy_from_slice(fd);
    v[FD2_AT..FD2_AT + FD_COEFFS].copy_from_slice(fd);
    v[CIR_AT] = cir;
    v[CIR_AT + 1] = cir;
    v[ECC_AT] = ecc;
    v
}

/// Renders the 10 views of one camera set into `images`.
fn render_set(mesh: &NormalisedMesh, set: usize, images: &mut [Vec<u8>]) {
    let mut raster = Rasterizer::default();
    for (img, eye) in images.iter_mut().zip(&camera_sets()[set][..VIEWS]) {
        raster.render(mesh, *eye, img);
    }
}

fn camera_set_views(mesh: &NormalisedMesh, set: usize) -> [View; VIEWS] {
    let mut images = vec![vec![0u8; PIXELS]; VIEWS];
    render_set(mesh, set, &mut images);
    let centers: Vec<(f64, f64)> = images.iter().map(|img| find_center(img)).collect();
    let radius = find_radius(&images, &centers);
    let mut art_scratch = ArtScratch::default();
    let mut fd_scratch = FdScratch::default();
    std::array::from_fn(|i| {
        let (cx, cy) = centers[i];
        let img = &images[i];
        let a = art(img, cx, cy, radius, &mut art_scratch);
        let f = fourier_descriptor(img, cx, cy, &mut fd_scratch);
        let e = eccentricity(img, cx, cy);
        let c = circularity(img);
        let qa: [u8; ART_COEFFS] = a.map(|v| quantise(v, 256.0));
        let qf: [u8; FD_COEFFS] = f.map(|v| quantise(v, 512.0));
        pack(&qa, &qf, quantise(c, 256.0), quantise(e, 256.0))
    })
}

/// The 100 silhouettes v1.8 would render for a mesh, camera set major, each 256 × 256 bytes
/// in `glReadPixels` order (row 0 at the bottom), 0 for covered pixels and 255 elsewhere.
pub fn render_silhouettes(mesh: &Mesh) -> Result<Vec<Vec<u8>>, LfdError> {
    let m = NormalisedMesh::from_mesh(mesh)?;
    let mut images = vec![vec![0u8; PIXELS]; IMAGES];
    for (set, chunk) in images.chunks_mut(VIEWS).enumerate() {
        render_set(&m, set, chunk);
    }
    Ok(images)
}
