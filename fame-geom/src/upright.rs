//! Guessing which way is up in a file that does not say: each of the six axes is tried as
//! up, and scored by the ground contact and the horizontal support planes it gives, under
//! the same rules as the stability test ([`crate::stability`]).

use crate::io::{Axis, orientation, rotate_shape};
use crate::math::Real;
use crate::shape::Shape;
use crate::stability::{StabilityParams, SupportKind, stability};

/// The cosine above which an upward-facing triangle counts as part of a horizontal plane.
pub const HORIZONTAL_COSINE: Real = 0.985;

/// What one candidate up axis gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpCandidate {
    /// The file's axis tried as up.
    pub up: Axis,
    /// Whether the shape stands on the ground with this axis up (the stability test).
    pub stable: bool,
    /// The stability margin over the bounding-box diagonal (positive inside the support).
    pub margin: Real,
    /// The area of the largest horizontal upward-facing plane above the ground band, over
    /// the shape's footprint (its bounding box's ground area).
    pub support_plane: Real,
    /// The height of that plane over the shape's height.
    pub support_height: Real,
    /// The area of the downward-facing horizontal triangles in the ground band (what rests on
    /// the ground) over the footprint.
    pub contact: Real,
    /// How unlike its mirror image across the plane normal to the candidate the shape is
    /// (1 − the intersection over union of the occupied cells of a 16³ grid and their
    /// mirror): gravity breaks the symmetry of up and down, while furniture is often
    /// symmetric left to right and front to back.
    pub asymmetry: Real,
    /// The candidate's score (the guess is the highest).
    pub score: Real,
}

/// The guess of [`guess_up`].
#[derive(Clone, Debug, PartialEq)]
pub struct UpGuess {
    /// The axis guessed as up.
    pub up: Axis,
    /// How sure the guess is, in `[0, 1]`: the best score's share of the best two.
    pub confidence: Real,
    /// Every candidate, in [`Axis::ALL`] order.
    pub candidates: Vec<UpCandidate>,
}

/// The area of a simple polygon (shoelace formula).
fn polygon_area(polygon: &[crate::math::Vector2]) -> Real {
    let n = polygon.len();
    let twice: Real = (0..n)
        .map(|i| polygon[i].perp_dot(polygon[(i + 1) % n]))
        .sum();
    0.5 * twice.abs()
}

/// The features of `shape` (already turned so that the candidate is +Z).
fn candidate(shape: &Shape, up: Axis, params: &StabilityParams) -> UpCandidate {
    let aabb = shape.aabb();
    let extent = aabb.extent();
    let diagonal = aabb.diagonal().max(Real::MIN_POSITIVE);
    let footprint = (extent.x * extent.y).max(Real::MIN_POSITIVE);
    let height = extent.z.max(Real::MIN_POSITIVE);
    let verdict = stability(shape, params);
    let band = aabb.min.z + params.ground_band_fraction * diagonal;
    // Upward-facing horizontal triangles above the ground band, binned by height.
    const BINS: usize = 64;
    let mut bins = [0.0 as Real; BINS];
    let mut ground = 0.0;
    for part in &shape.parts {
        for [a, b, c] in part.mesh.triangle_corners() {
            let n = (b - a).cross(c - a);
            let double_area = n.length();
            if double_area.is_nan() || double_area <= 0.0 {
                continue;
            }
            let z = (a.z + b.z + c.z) / 3.0;
            if z < band {
                if n.z.abs() >= HORIZONTAL_COSINE * double_area {
                    ground += 0.5 * double_area;
                }
                continue;
            }
            if n.z.abs() < HORIZONTAL_COSINE * double_area {
                continue;
            }
            let bin = (((z - aabb.min.z) / height) * BINS as Real) as usize;
            bins[bin.min(BINS - 1)] += 0.5 * double_area;
        }
    }
    // A plane may straddle two bins.
    let (mut best, mut best_bin) = (0.0, 0);
    for i in 0..BINS {
        let area = bins[i] + if i + 1 < BINS { bins[i + 1] } else { 0.0 };
        if area > best {
            best = area;
            best_bin = i;
        }
    }
    let _hull = match verdict.kind {
        SupportKind::Polygon => polygon_area(&verdict.support) / footprint,
        _ => 0.0,
    };
    let contact = ground / footprint;
    UpCandidate {
        up,
        stable: verdict.stable,
        margin: verdict.margin / diagonal,
        support_plane: best / footprint,
        support_height: (best_bin as Real + 0.5) / BINS as Real,
        contact,
        asymmetry: 0.0,
        score: 0.0,
    }
}

/// Guesses the up axis of `shape` (in its file's frame): each of the six axes is tried as
/// up; unstable candidates score nothing, stable ones by their largest horizontal support
/// plane, weighted by its height (seats, table tops and shelves stand above the ground) and
/// discounted by a ground contact that covers the whole footprint (a shape lying on its side
/// or top rests on a face, one standing on legs or a base on less). The confidence is the
/// best score's share of the best two; 0.5 means a tie.
pub fn guess_up(shape: &Shape) -> UpGuess {
    let params = StabilityParams::default();
    let asymmetry = mirror_asymmetry(shape);
    let mut candidates: Vec<UpCandidate> = Axis::ALL
        .iter()
        .map(|&up| {
            let mut turned = shape.clone();
            let m = orientation(up, None).expect("the default front is never parallel to up");
            rotate_shape(&mut turned, &m);
            let mut c = candidate(&turned, up, &params);
            let axis = match up {
                Axis::X | Axis::NegX => 0,
                Axis::Y | Axis::NegY => 1,
                Axis::Z | Axis::NegZ => 2,
            };
            c.asymmetry = asymmetry[axis];
            c.score = if c.stable {
                (0.02 + c.support_plane) * (1.25 - c.contact.min(1.0)) * (0.1 + c.asymmetry)
            } else {
                0.0
            };
            c
        })
        .collect();
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| candidates[b].score.total_cmp(&candidates[a].score));
    let (first, second) = (candidates[order[0]].score, candidates[order[1]].score);
    let confidence = if first + second > 0.0 {
        first / (first + second)
    } else {
        0.5
    };
    let up = candidates[order[0]].up;
    for c in &mut candidates {
        c.score = c.score.max(0.0);
    }
    UpGuess {
        up,
        confidence,
        candidates,
    }
}

/// Per canonical axis, 1 − the IoU of the shape's occupied cells (16 per axis over its
/// bounding box; a cell is occupied when a sample of the surface falls in it) and their
/// mirror image across the box's mid-plane normal to that axis.
fn mirror_asymmetry(shape: &Shape) -> [Real; 3] {
    const N: usize = 16;
    let aabb = shape.aabb();
    if aabb.is_empty() {
        return [0.0; 3];
    }
    let extent = aabb
        .extent()
        .max(crate::math::Vector::splat(Real::MIN_POSITIVE));
    let mut grid = vec![false; N * N * N];
    let cell = |p: crate::math::Vector| {
        let q = (p - aabb.min) / extent * N as Real;
        let c = |x: Real| (x as usize).min(N - 1);
        [c(q.x), c(q.y), c(q.z)]
    };
    let step = aabb.diagonal() / (4 * N) as Real;
    for part in &shape.parts {
        for [a, b, c] in part.mesh.triangle_corners() {
            // Points on the triangle no further apart than a quarter cell.
            let longest = (b - a).length().max((c - a).length()).max((c - b).length());
            let k = ((longest / step).ceil() as usize).clamp(1, 64);
            for i in 0..=k {
                for j in 0..=(k - i) {
                    let (u, v) = (i as Real / k as Real, j as Real / k as Real);
                    let [x, y, z] = cell(a + (b - a) * u + (c - a) * v);
                    grid[(x * N + y) * N + z] = true;
                }
            }
        }
    }
    let mut out = [0.0; 3];
    for (axis, slot) in out.iter_mut().enumerate() {
        let (mut both, mut either) = (0usize, 0usize);
        for x in 0..N {
            for y in 0..N {
                for z in 0..N {
                    let mut m = [x, y, z];
                    m[axis] = N - 1 - m[axis];
                    let a = grid[(x * N + y) * N + z];
                    let b = grid[(m[0] * N + m[1]) * N + m[2]];
                    both += usize::from(a && b);
                    either += usize::from(a || b);
                }
            }
        }
        *slot = if either == 0 {
            0.0
        } else {
            1.0 - both as Real / either as Real
        };
    }
    out
}
