//! The Light Field Descriptor (Chen, Tian, Shen and Ouhyoung 2003) exactly as their v1.8 C
//! code computes it, and LFD-based diversity selection for FAME.
//!
//! FAME keeps the most distinct offspring of a generation ("diversity selection"); the
//! distance it uses is LFD. The paper is vague about LFD and every published LFD number
//! comes from Chen's v1.8 code, so this crate follows the code (see
//! `shared/reference/LFD.md`), not the paper:
//!
//! 1. **Normalise**: bounding-box centre to the origin, largest extent 1 (no rotation).
//! 2. **Render** 10 camera sets × 10 views = 100 orthographic 256 × 256 silhouettes with our
//!    own rasterizer (integer edge functions on a 1/256-pixel grid, llvmpipe's fill rule;
//!    each pixel's cover count is summed from the triangles' boundary, which is exact and
//!    much shorter than the triangles: see `docs/algorithms.md`).
//! 3. **Featurise** each image: 35 MPEG-7 ART coefficients, 10 Fourier coefficients of the
//!    centroid-distance contour signature (with v1.8's multi-part handling: grow 3 × 3, 5 × 5,
//!    else the bounding box, then thin), eccentricity and circularity, quantised to bytes.
//! 4. **Compare**: L1 with weights ART 1, Fourier 2, circularity 2, eccentricity 1, minimised
//!    over 10 × 10 camera-set pairs and the 60 rotations of the dodecahedron.
//!
//! The camera sets and the rotation table are regenerated in code ([`camera_sets`],
//! [`align_table`]) and tested against v1.8's data files.
//!
//! # Overview
//!
//! ```
//! use fame_geom::{Aabb, Mesh, math::Vector};
//! use fame_lfd::{LightFieldDescriptor, distance_matrix, farthest_point_selection};
//!
//! let slab = Mesh::cuboid(&Aabb::new(Vector::ZERO, Vector::new(1.0, 0.6, 0.1)));
//! let pole = Mesh::cuboid(&Aabb::new(Vector::ZERO, Vector::new(0.1, 0.1, 1.0)));
//! let a = LightFieldDescriptor::from_mesh(&slab)?;
//! let b = LightFieldDescriptor::from_mesh(&pole)?;
//! assert_eq!(a.distance(&a), 0);
//! assert_eq!(a.distance(&b), b.distance(&a));
//! assert!(a.distance(&b) > 0);
//!
//! let matrix = distance_matrix(&[a.clone(), b, a]);
//! let kept = farthest_point_selection(&matrix, 0.5, 7)?;
//! assert_eq!(kept.len(), 2);
//! # Ok::<(), fame_lfd::LfdError>(())
//! ```
//!
//! # Status
//!
//! Done: cameras and rotation table; normalisation; rasterizer; all four features and their
//! quantisation; the distance; distance matrices; farthest-point and k-means selection;
//! serialisation. Not done or not exact:
//!
//! - Pixel agreement with llvmpipe is by construction, not by a shared test: the rounding
//!   of Mesa's vertex pipeline (operation order, possible fused multiply-adds) is assumed, so
//!   a boundary pixel can differ. The side-by-side comparison with the reference build is the
//!   `baseline` example (it needs the `lfd-baseline` tool).
//! - ART sums the bilinear basis samples per look-up-table cell (rows reduced to table
//!   columns, then the four reflections of a first-quadrant cell combined, see
//!   `docs/algorithms.md`), and the FFT is `realfft` rather than FFTW 2, so coefficients
//!   agree with v1.8 up to floating-point rounding; a quantised byte can differ when a
//!   value falls within rounding of a step.
//! - v1.8 divides ART coefficients by `|F00|` in a loop that overwrites `|F00|` with 1 first,
//!   so the division has no effect; this crate reproduces that.
//! - Agreement with the reference build and speed are measured, not stated here: see
//!   `docs/benchmarks.md`, written by `scripts/bench.sh` (the `baseline` example compares
//!   our descriptors and distances with Chen's program on the same meshes).
//! - The distance lays each image out as 64 bytes (the 35 ART coefficients and the
//!   eccentricity once, the 10 Fourier coefficients and the circularity twice, so that the
//!   weights 1 and 2 become a plain sum of absolute differences). The 100 × 100 image
//!   costs are `psadbw` sums: 64-byte AVX-512 or 32-byte AVX2 `vpsadbw` when the CPU has
//!   them (detected at run time through `pulp`), SSE2 through `safe_arch` otherwise,
//!   portable code off x86; the 60
//!   rotations are then summed for all 100 camera-set pairs at once in saturating u16 lanes,
//!   with an exact u32 pass for the rare pair whose every alignment costs 2^16 or more.
//! - The 4-bit ART file (`_q4_v1.8.art`) is not produced: no distance program reads it.
//!
//! # Crate features
//!
//! - `serde` (default): `Serialize`/`Deserialize` for [`LightFieldDescriptor`] (as the four
//!   v1.8 byte arrays, [`DescriptorBytes`]), [`DistanceMatrix`] and [`Selection`].
//! - `parallel` (default): rayon over camera sets and over distance-matrix rows. Results
//!   are identical with and without it.

mod art;
mod camera;
mod descriptor;
mod error;
mod features;
mod render;
mod select;

pub use art::ART_COEFFS;
pub use camera::{CAM_MAP, CAMERA_SETS, ROTATIONS, VIEWS, align_table, camera_faces, camera_sets};
pub use descriptor::{DescriptorBytes, IMAGES, LightFieldDescriptor, render_silhouettes};
pub use error::LfdError;
pub use features::FD_COEFFS;
pub use render::{IMAGE_SIZE, PIXELS};
pub use select::{
    DEFAULT_KEEP_FRACTION, DistanceMatrix, Selection, distance_matrix, farthest_point_selection,
    farthest_point_selection_of, kmeans_selection,
};
