//! Per-point descriptors in the authors' 18-column layout (NOTES section 5.2), computed from a
//! shape's surface samples.
//!
//! All columns are in `[0, 1]`. The shape (or part subset) is first brought to a unit frame:
//! translated so that its sample box has its minimum at the origin and scaled so that its
//! largest extent is 1, which makes every column invariant to translation and uniform scaling.
//!
//! | col | ours |
//! |---|---|
//! | 0 | normal angle `acos(n.up)/pi` |
//! | 1 | height `(z - min)/(max - min)` over the samples |
//! | 2 | distance to the best reflection plane / its maximum; candidates are the planes through the box centre normal to x and to y, the best is the one with the smaller mean mirrored nearest-sample distance (on a fixed subsample of 256 points) |
//! | 3 | surface variation `l0/(l0+l1+l2)` of the local PCA at radius 0.1, times 3 |
//! | 4 | the neighbourhood average of column 3 |
//! | 5, 6 | the principal curvatures `k1 >= k2` of the osculating quadric fitted to the neighbours over the sample's tangent plane, mapped by `0.5 + atan(k r)/pi` (the authors' k1, k2 from StyleSimilarity) |
//! | 7-9 | linearity `(l2-l1)/l2`, planarity `(l1-l0)/l2`, scattering `l0/l2` |
//! | 10, 11 | angles to up of the principal axis and of the normal axis of the local PCA, folded: `acos(|e.up|)/(pi/2)` |
//! | 12 | ray distance: along the normal from `p + 0.01 n`, the distance to the first sample of the shape within a tube of radius 0.02 (softened at the tube's wall), over the sample-box diagonal; 1 if none (the authors cast rays against the mesh; a sample tube keeps it per-part decomposable) |
//! | 13 | height over the largest extent, `(z - min) / max extent` (the authors repeat the normal angle here, which adds nothing to column 0; the height over the largest extent keeps the proportions that column 1's normalisation by the height loses: a stool's seat is at 1, a table's top at about 0.6) |
//! | 14, 15 | distance to the sample centroid over its maximum, and the angle of `p - centroid` to up over pi (the authors use the mean of the convex-hull vertices; the centroid is our approximation) |
//! | 16, 17 | the same pair relative to the sample box centre |
//!
//! **Continuity.** Every column is a continuous function of the sample positions wherever
//! that is cheap, so that float rounding (a shape moved or scaled) moves descriptors by
//! rounding-sized amounts: the local PCA and the curvature fit weight their neighbours by a
//! kernel that vanishes at the radius, the ray tube's wall is soft, and the curvature fit
//! gives near-duplicate samples (whose heights are rounding noise) little leverage. Together
//! with linear histogram binning this makes scores invariant to translation and uniform scale
//! up to rounding (see `tests/it/partial_props.rs`).
//!
//! A neighbourhood with fewer than 4 points gives 0 for columns 3-11.

use fame_geom::Shape;
use fame_geom::math::{UP, Vector};

/// Columns per point descriptor.
pub const POINT_FEATURE_DIM: usize = 18;
/// Local PCA radius in the unit frame.
pub const LOCAL_RADIUS: f32 = 0.1;
const RAY_OFFSET: f32 = 0.01;
const RAY_TUBE: f32 = 0.02;
/// Depth of the soft start of the ray (see [`tube_hit`]): a tenth of [`RAY_OFFSET`].
const RAY_START: f32 = 0.001;
const SYM_SUBSAMPLE: usize = 256;
/// Cell size of the ray-distance grid: twice the tube radius.
const RAY_CELL: f32 = 2.0 * RAY_TUBE;

/// The samples of a shape or of a subset of its parts, in the shape's frame.
#[derive(Clone, Debug, Default)]
pub struct ShapePoints {
    /// Sample positions.
    pub positions: Vec<Vector>,
    /// Unit sample normals.
    pub normals: Vec<Vector>,
    /// For each sample, the index of its part in `Shape::parts`.
    pub part_of: Vec<usize>,
    /// For each sample, its index within its part's `samples`.
    pub sample_of: Vec<usize>,
}

impl ShapePoints {
    /// The samples of the parts of `shape` whose indices are in `parts` (all parts if `None`),
    /// in part order.
    pub fn from_shape(shape: &Shape, parts: Option<&[usize]>) -> Self {
        let mut out = Self::default();
        for (pi, part) in shape.parts.iter().enumerate() {
            if parts.is_some_and(|p| !p.contains(&pi)) {
                continue;
            }
            for (si, s) in part.samples.iter().enumerate() {
                out.positions.push(s.position);
                out.normals.push(s.normal.normalize_or_zero());
                out.part_of.push(pi);
                out.sample_of.push(si);
            }
        }
        out
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

fn angle01(cos: f32) -> f32 {
    cos.clamp(-1.0, 1.0).acos() / std::f32::consts::PI
}

fn folded_axis_angle(e: Vector) -> f32 {
    e.dot(UP).abs().clamp(0.0, 1.0).acos() / std::f32::consts::FRAC_PI_2
}

fn finite01(v: f32) -> f32 {
    if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The weight of a neighbour at squared distance `d2` in a local neighbourhood: 1 within
/// [`KERNEL_FLAT`] of the radius [`LOCAL_RADIUS`], then falling linearly in `d2` to 0 at
/// the radius. It vanishes at the radius, so a neighbour that float rounding moves across it
/// changes nothing abruptly, and it keeps most neighbours at full weight, so neighbourhoods
/// stay as large (and their principal axes as steady) as unweighted ones.
#[inline]
fn kernel(d2: f32) -> f32 {
    const R2: f32 = LOCAL_RADIUS * LOCAL_RADIUS;
    const RAMP: f32 = R2 * (1.0 - KERNEL_FLAT * KERNEL_FLAT);
    ((R2 - d2) / RAMP).clamp(0.0, 1.0)
}

/// The fraction of [`LOCAL_RADIUS`] within which [`kernel`] is 1.
const KERNEL_FLAT: f32 = 0.8;

/// What a point's neighbourhood says about the surface there.
struct LocalShape {
    /// Eigenvalues of the kernel-weighted covariance, ascending.
    eigenvalues: [f32; 3],
    /// The matching unit eigenvectors (`axes[0]` is the normal axis of the neighbourhood).
    axes: [Vector; 3],
    /// The principal curvatures `k1 >= k2` of the osculating quadric.
    curvatures: [f32; 2],
}

/// The local shape of point `i` from its neighbours `nb` (itself included):
/// * the kernel-weighted covariance ([`kernel`]) and its eigen-decomposition (glamx's
///   closed-form solver for symmetric 3 x 3 matrices, in f64);
/// * the principal curvatures of the quadric `h = (a u^2 + 2 b u v + c v^2) / 2` fitted by
///   kernel-weighted least squares to the neighbours' heights `h = n.e` over the tangent
///   plane of the sample normal `n` (`e = p_j - p_i`, `(u, v)` its tangent coordinates): the
///   eigenvalues of `[[a, b], [b, c]]`. A neighbour's leverage grows with `|e|^2`, so
///   near-duplicate samples, whose heights are rounding noise, do not decide the curvature
///   (the extreme of `2 n.e / |e|^2` over the neighbours, used before, did).
fn local_shape(pos: &[Vector], normal: Vector, i: usize, nb: &[u32]) -> LocalShape {
    let p = pos[i];
    // One pass of kernel-weighted moments about the point itself (small numbers, so f64
    // loses nothing): the weight, the first and second moments of the offsets, and the
    // normal equations of the quadric fit, for (a, b, c).
    let (t1, t2) = normal.any_orthonormal_pair();
    let mut total = 0.0f64;
    let mut first = glamx::DVec3::ZERO;
    let mut second = [0.0f64; 6];
    let mut m = [0.0f64; 6];
    let mut rhs = [0.0f64; 3];
    for &j in nb {
        let e = pos[j as usize] - p;
        let w = f64::from(kernel(e.length_squared()));
        let d = e.as_dvec3();
        total += w;
        first += d * w;
        let wd = d * w;
        second[0] += wd.x * d.x;
        second[1] += wd.x * d.y;
        second[2] += wd.x * d.z;
        second[3] += wd.y * d.y;
        second[4] += wd.y * d.z;
        second[5] += wd.z * d.z;
        let (u, v, h) = (
            f64::from(e.dot(t1)),
            f64::from(e.dot(t2)),
            f64::from(e.dot(normal)),
        );
        let phi = [0.5 * u * u, u * v, 0.5 * v * v];
        let wp = phi.map(|x| w * x);
        rhs[0] += wp[0] * h;
        rhs[1] += wp[1] * h;
        rhs[2] += wp[2] * h;
        m[0] += wp[0] * phi[0];
        m[1] += wp[0] * phi[1];
        m[2] += wp[0] * phi[2];
        m[3] += wp[1] * phi[1];
        m[4] += wp[1] * phi[2];
        m[5] += wp[2] * phi[2];
    }
    // The weighted covariance (times the total weight) about the weighted mean.
    let mu = first / total.max(f64::MIN_POSITIVE);
    let c = [
        second[0] - first.x * mu.x,
        second[1] - first.x * mu.y,
        second[2] - first.x * mu.z,
        second[3] - first.y * mu.y,
        second[4] - first.y * mu.z,
        second[5] - first.z * mu.z,
    ];
    let cov = glamx::DMat3::from_cols(
        glamx::DVec3::new(c[0], c[1], c[2]),
        glamx::DVec3::new(c[1], c[3], c[4]),
        glamx::DVec3::new(c[2], c[4], c[5]),
    );
    let m = [[m[0], m[1], m[2]], [m[1], m[3], m[4]], [m[2], m[4], m[5]]];
    let eigen = glamx::DSymmetricEigen3::new(cov);
    let values = eigen.eigenvalues.to_array().map(|v| v.max(0.0) as f32);
    let cols = [
        eigen.eigenvectors.x_axis,
        eigen.eigenvectors.y_axis,
        eigen.eigenvectors.z_axis,
    ];
    let axes = cols.map(|c| c.as_vec3().normalize_or_zero());
    let [a, b, c] = solve_ridge3(m, rhs);
    let (half_sum, half_diff) = (0.5 * (a + c), (0.25 * (a - c) * (a - c) + b * b).sqrt());
    let curvatures = [half_sum + half_diff, half_sum - half_diff]
        .map(|k| if k.is_finite() { k as f32 } else { 0.0 });
    LocalShape {
        eigenvalues: values,
        axes,
        curvatures,
    }
}

/// Solves the symmetric positive semi-definite 3 x 3 system `m x = rhs` with a small ridge
/// (`1e-9` of the trace) by Cholesky factorisation; zero when `m` vanishes (all neighbours
/// at the point itself).
fn solve_ridge3(mut m: [[f64; 3]; 3], rhs: [f64; 3]) -> [f64; 3] {
    let trace = m[0][0] + m[1][1] + m[2][2];
    if !(trace > 0.0 && trace.is_finite()) {
        return [0.0; 3];
    }
    for (k, row) in m.iter_mut().enumerate() {
        row[k] += 1e-9 * trace;
    }
    // Cholesky: m = L L^T.
    let mut l = [[0.0f64; 3]; 3];
    for r in 0..3 {
        for c in 0..=r {
            let s: f64 = (0..c).map(|k| l[r][k] * l[c][k]).sum();
            if r == c {
                let d = m[r][r] - s;
                if d <= 0.0 {
                    return [0.0; 3];
                }
                l[r][r] = d.sqrt();
            } else {
                l[r][c] = (m[r][c] - s) / l[c][c];
            }
        }
    }
    let mut y = [0.0f64; 3];
    for r in 0..3 {
        y[r] = (rhs[r] - (0..r).map(|k| l[r][k] * y[k]).sum::<f64>()) / l[r][r];
    }
    let mut x = [0.0f64; 3];
    for r in (0..3).rev() {
        x[r] = (y[r] - (r + 1..3).map(|k| l[k][r] * x[k]).sum::<f64>()) / l[r][r];
    }
    x
}

/// The unit frame of a point set: `(min corner, 1 / largest extent)`.
pub fn unit_frame(positions: &[Vector]) -> (Vector, f32) {
    let mut lo = Vector::splat(f32::INFINITY);
    let mut hi = Vector::splat(f32::NEG_INFINITY);
    for p in positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let ext = (hi - lo).max_element();
    let inv = if ext.is_finite() && ext > 0.0 {
        1.0 / ext
    } else {
        1.0
    };
    (lo, inv)
}

/// A uniform grid over unit-frame positions (a counting sort): the points of cell `c` are
/// `order[start[c]..start[c + 1]]`, ascending by index. Coordinates outside the grid are
/// clamped to its boundary cells, which keeps every range query a superset of the exact one.
struct Grid {
    cell: f32,
    dims: [usize; 3],
    start: Vec<u32>,
    order: Vec<u32>,
}

/// Cells per axis at most (the unit frame needs `1 / cell + 1`).
const GRID_MAX_DIM: usize = 64;

impl Grid {
    fn new(pos: &[Vector], hi: Vector, cell: f32) -> Self {
        let dims = [0, 1, 2].map(|a| {
            let d = (hi[a] / cell).floor();
            if d.is_finite() && d >= 0.0 {
                (d as usize + 1).min(GRID_MAX_DIM)
            } else {
                1
            }
        });
        let mut grid = Grid {
            cell,
            dims,
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            order: vec![0; pos.len()],
        };
        let cells: Vec<usize> = pos.iter().map(|p| grid.cell_of(*p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 1..grid.start.len() {
            grid.start[c] += grid.start[c - 1];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid
    }

    fn coord(&self, v: f32, axis: usize) -> usize {
        // Truncation is the floor here (`c >= 0`), without a libm call; NaN goes to 0.
        let c = v / self.cell;
        if c >= 0.0 {
            (c as usize).min(self.dims[axis] - 1)
        } else {
            0
        }
    }

    fn cell_of(&self, p: Vector) -> usize {
        self.index([self.coord(p.x, 0), self.coord(p.y, 1), self.coord(p.z, 2)])
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    fn points(&self, cell: usize) -> &[u32] {
        &self.order[self.start[cell] as usize..self.start[cell + 1] as usize]
    }

    /// The cell coordinate ranges (inclusive) of the box `centre +- radius`.
    fn range(&self, centre: Vector, radius: f32) -> [(usize, usize); 3] {
        [0, 1, 2].map(|a| {
            (
                self.coord(centre[a] - radius, a),
                self.coord(centre[a] + radius, a),
            )
        })
    }

    /// Calls `f(cell)` for every cell of a coordinate range.
    fn for_cells(&self, r: [(usize, usize); 3], mut f: impl FnMut(usize)) {
        for z in r[2].0..=r[2].1 {
            for y in r[1].0..=r[1].1 {
                for x in r[0].0..=r[0].1 {
                    f(self.index([x, y, z]));
                }
            }
        }
    }

    /// The smallest squared distance from `m` to a point, exactly (rings of cells around
    /// `m`'s cell until no farther cell can hold a nearer point).
    fn nearest_sq(&self, pos: &[Vector], m: Vector) -> f32 {
        let c = [self.coord(m.x, 0), self.coord(m.y, 1), self.coord(m.z, 2)];
        let max_ring = self.dims.iter().copied().max().unwrap_or(1);
        let mut nn = f32::INFINITY;
        for r in 0..=max_ring {
            let lo = c.map(|v| v.saturating_sub(r));
            let hi = [0, 1, 2].map(|a| (c[a] + r).min(self.dims[a] - 1));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let ring = x.abs_diff(c[0]).max(y.abs_diff(c[1])).max(z.abs_diff(c[2]));
                        if ring != r {
                            continue;
                        }
                        for &j in self.points(self.index([x, y, z])) {
                            nn = nn.min(m.distance_squared(pos[j as usize]));
                        }
                    }
                }
            }
            // Points not yet seen are in cells `r + 1` or more away: at least `r * cell`.
            let bound = r as f32 * self.cell;
            if nn <= bound * bound {
                break;
            }
        }
        nn
    }
}

/// The effective distance at which the ray from `o` along the unit normal `n` meets a sample
/// at `o + v`, or `None`: a sample ahead of `o` (`t = v.n > 0`) within the tube of radius
/// [`RAY_TUBE`] counts at `t / (1 - rho^2 / RAY_TUBE^2)`, `rho` its distance from the ray.
/// At the tube's wall the distance grows without bound, so a sample that rounding moves
/// across the wall changes the ray distance continuously (the old hard tube jumped from a
/// hit to a miss). The same holds at the tube's start: a sample closer than [`RAY_START`]
/// ahead of `o` is divided by `(t / RAY_START)^2` as well, so its distance also grows
/// without bound as `t` falls to 0, where it stops counting. Without that, a sample that a
/// translation or a scaling moves across the start plane jumped from a hit at distance 0 to
/// a miss. The soft start is shallow, so that a surface just beyond the offset still counts
/// as near. The distance is never below `t`, which the early stop of [`ray_distance`] needs.
#[inline]
fn tube_hit(v: Vector, n: Vector) -> Option<f32> {
    let t = v.dot(n);
    let rho2 = (v - n * t).length_squared();
    let inside = 1.0 - rho2 / (RAY_TUBE * RAY_TUBE);
    let start = (t / RAY_START).min(1.0);
    (t > 0.0 && inside > 0.0).then(|| t / (inside * start * start))
}

/// Column 12's ray hit of point `i` (the smallest [`tube_hit`] distance of a sample `j != i`
/// from `o = p_i + RAY_OFFSET n`), or infinity. The tube is
/// covered by balls around `o + s n` for `s` = 0, `RAY_CELL`, ... whose cells are visited
/// once each (`stamp`), stopping when a hit is nearer than the covered length or the balls
/// leave the grid.
fn ray_distance(
    grid: &Grid,
    pos: &[Vector],
    hi: Vector,
    i: usize,
    n: Vector,
    stamp: &mut [u32],
) -> f32 {
    let o = pos[i] + n * RAY_OFFSET;
    let mut best = f32::INFINITY;
    if n == Vector::ZERO {
        // `t` is 0 for every sample: never a hit.
        return best;
    }
    if (n.length_squared() - 1.0).abs() > 1e-3 {
        // The ball cover below assumes a unit normal: test every sample instead.
        for (j, &pj) in pos.iter().enumerate() {
            if j != i
                && let Some(t) = tube_hit(pj - o, n)
            {
                best = best.min(t);
            }
        }
        return best;
    }
    let step = RAY_CELL;
    let radius = (0.5 * step + RAY_TUBE) * (1.0 + 1e-3) + 1e-6;
    // Every sample lies in `[0, hi]`, so no hit is farther than `|hi|` plus the offset.
    let reach = ((hi.length() + RAY_OFFSET + radius) / step).ceil();
    let max_steps = if reach.is_finite() {
        (reach as usize + 2).min(1 << 16)
    } else {
        1 << 16
    };
    for k in 0..max_steps {
        let s = k as f32 * step;
        let c = o + n * s;
        let outside = (0..3).any(|a| {
            (c[a] - radius > hi[a] && n[a] >= 0.0) || (c[a] + radius < 0.0 && n[a] <= 0.0)
        });
        if outside {
            break;
        }
        grid.for_cells(grid.range(c, radius), |cell| {
            if stamp[cell] == i as u32 {
                return;
            }
            stamp[cell] = i as u32;
            for &j in grid.points(cell) {
                let j = j as usize;
                if j != i
                    && let Some(t) = tube_hit(pos[j] - o, n)
                {
                    best = best.min(t);
                }
            }
        });
        if best <= s + 0.5 * step {
            break;
        }
    }
    best
}

/// The 18 descriptors of every point of `points` (see the module docs). Neighbourhoods, ray
/// hits and mirrored nearest neighbours come from uniform grids; the values are those of
/// the quadratic reference definition (`point_descriptors_all_pairs`, feature `oracles`),
/// bit for bit.
pub fn point_descriptors(points: &ShapePoints) -> Vec<[f32; POINT_FEATURE_DIM]> {
    describe(points, true)
}

/// [`point_descriptors`] by passes over all point pairs (quadratic): the reference definition,
/// kept for tests and as the speed baseline of the benches (feature `oracles`).
#[cfg(feature = "oracles")]
pub fn point_descriptors_all_pairs(points: &ShapePoints) -> Vec<[f32; POINT_FEATURE_DIM]> {
    describe(points, false)
}

fn describe(points: &ShapePoints, use_grid: bool) -> Vec<[f32; POINT_FEATURE_DIM]> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let (lo, inv) = unit_frame(&points.positions);
    let pos: Vec<Vector> = points.positions.iter().map(|p| (*p - lo) * inv).collect();
    let nrm = &points.normals;
    let mut hi = Vector::splat(f32::NEG_INFINITY);
    for p in &pos {
        hi = hi.max(*p);
    }
    let box_centre = hi * 0.5;
    let diag = hi.length().max(1e-6);
    let centroid = pos.iter().copied().sum::<Vector>() / n as f32;
    let mut out = vec![[0.0f32; POINT_FEATURE_DIM]; n];

    // Columns 0, 1, 13, 14-17.
    let height = hi.z.max(1e-6);
    let mut max_c = 0.0f32;
    let mut max_b = 0.0f32;
    for p in &pos {
        max_c = max_c.max((*p - centroid).length());
        max_b = max_b.max((*p - box_centre).length());
    }
    for i in 0..n {
        let a = angle01(nrm[i].dot(UP));
        let d = &mut out[i];
        d[0] = a;
        d[1] = finite01(pos[i].z / height);
        d[13] = finite01(pos[i].z);
        let vc = pos[i] - centroid;
        d[14] = finite01(vc.length() / max_c.max(1e-6));
        d[15] = angle01(vc.normalize_or_zero().dot(UP));
        let vb = pos[i] - box_centre;
        d[16] = finite01(vb.length() / max_b.max(1e-6));
        d[17] = angle01(vb.normalize_or_zero().dot(UP));
    }

    // Column 2: best of two reflection planes through the box centre.
    let step = n.div_ceil(SYM_SUBSAMPLE).max(1);
    let grid = Grid::new(&pos, hi, LOCAL_RADIUS);
    let mut best_axis = 0;
    let mut best_cost = f32::INFINITY;
    for axis in 0..2 {
        let mut cost = 0.0f32;
        for i in (0..n).step_by(step) {
            let mut m = pos[i];
            m[axis] = 2.0 * box_centre[axis] - m[axis];
            let nn = if use_grid {
                grid.nearest_sq(&pos, m)
            } else {
                pos.iter()
                    .fold(f32::INFINITY, |a, q| a.min(m.distance_squared(*q)))
            };
            cost += nn.sqrt();
        }
        if cost < best_cost {
            best_cost = cost;
            best_axis = axis;
        }
    }
    let mut max_s = 0.0f32;
    for p in &pos {
        max_s = max_s.max((p[best_axis] - box_centre[best_axis]).abs());
    }
    for i in 0..n {
        out[i][2] = finite01((pos[i][best_axis] - box_centre[best_axis]).abs() / max_s.max(1e-6));
    }

    // Columns 3-12: neighbourhoods and ray distances from two grids (the same predicates as
    // a pass over all pairs, on a superset of the candidates, so the same values).
    let r2 = LOCAL_RADIUS * LOCAL_RADIUS;
    let (neigh, ray) = if use_grid {
        // Neighbourhoods are symmetric: point `i` finds its neighbours `j > i` and hands
        // itself to them. Lists stay ascending, as the all-pairs pass builds them (the PCA
        // sums are order dependent): `i` reaches `neigh[j]` after every smaller neighbour.
        let mut neigh: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut upper: Vec<u32> = Vec::new();
        for i in 0..n {
            upper.clear();
            grid.for_cells(grid.range(pos[i], LOCAL_RADIUS * (1.0 + 1e-4)), |c| {
                for &j in grid.points(c) {
                    if j as usize > i && pos[i].distance_squared(pos[j as usize]) <= r2 {
                        upper.push(j);
                    }
                }
            });
            upper.sort_unstable();
            if pos[i].distance_squared(pos[i]) <= r2 {
                neigh[i].push(i as u32);
            }
            neigh[i].extend_from_slice(&upper);
            for &j in &upper {
                neigh[j as usize].push(i as u32);
            }
        }
        let ray_grid = Grid::new(&pos, hi, RAY_CELL);
        let mut stamp = vec![u32::MAX; ray_grid.start.len() - 1];
        let ray: Vec<f32> = (0..n)
            .map(|i| ray_distance(&ray_grid, &pos, hi, i, nrm[i], &mut stamp))
            .collect();
        (neigh, ray)
    } else {
        let mut neigh: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut ray = vec![f32::INFINITY; n];
        for i in 0..n {
            let o = pos[i] + nrm[i] * RAY_OFFSET;
            for j in 0..n {
                let pj = pos[j];
                if pos[i].distance_squared(pj) <= r2 {
                    neigh[i].push(j as u32);
                }
                if j != i
                    && let Some(t) = tube_hit(pj - o, nrm[i])
                {
                    ray[i] = ray[i].min(t);
                }
            }
        }
        (neigh, ray)
    };
    for i in 0..n {
        out[i][12] = if ray[i].is_finite() {
            finite01((ray[i] + RAY_OFFSET) / diag)
        } else {
            1.0
        };
        let nb = &neigh[i];
        if nb.len() < 4 {
            continue;
        }
        let local = local_shape(&pos, nrm[i], i, nb);
        let l = local.eigenvalues;
        let d = &mut out[i];
        let sum = l[0] + l[1] + l[2];
        if sum > 1e-12 {
            d[3] = finite01(3.0 * l[0] / sum);
        }
        d[5] = finite01(0.5 + (local.curvatures[0] * LOCAL_RADIUS).atan() / std::f32::consts::PI);
        d[6] = finite01(0.5 + (local.curvatures[1] * LOCAL_RADIUS).atan() / std::f32::consts::PI);
        if l[2] > 1e-12 {
            d[7] = finite01((l[2] - l[1]) / l[2]);
            d[8] = finite01((l[1] - l[0]) / l[2]);
            d[9] = finite01(l[0] / l[2]);
        }
        d[10] = finite01(folded_axis_angle(local.axes[2]));
        d[11] = finite01(folded_axis_angle(local.axes[0]));
    }
    for i in 0..n {
        let nb = &neigh[i];
        if nb.len() >= 4 {
            let (mut sum, mut total) = (0.0f32, 0.0f32);
            for &j in nb {
                let w = kernel(pos[i].distance_squared(pos[j as usize]));
                sum += w * out[j as usize][3];
                total += w;
            }
            out[i][4] = finite01(sum / total);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_shape_finds_the_plane_and_the_curvature_of_a_sphere() {
        // Points on a sphere of radius 0.5 around a pole, on a grid in the tangent plane.
        let radius = 0.5f32;
        let mut pos = vec![Vector::new(0.0, 0.0, radius)];
        for a in -6i32..=6 {
            for b in -6i32..=6 {
                if (a, b) != (0, 0) {
                    let (x, y) = (a as f32 * 0.012, b as f32 * 0.012);
                    pos.push(Vector::new(x, y, (radius * radius - x * x - y * y).sqrt()));
                }
            }
        }
        let nb: Vec<u32> = (0..pos.len() as u32)
            .filter(|&j| pos[0].distance_squared(pos[j as usize]) <= LOCAL_RADIUS * LOCAL_RADIUS)
            .collect();
        // The outward normal: the surface bends away from it, curvature -1/r.
        let local = local_shape(&pos, Vector::Z, 0, &nb);
        for k in local.curvatures {
            assert!((k + 1.0 / radius).abs() < 0.05, "{:?}", local.curvatures);
        }
        assert!(
            local.axes[0].z.abs() > 0.99,
            "normal axis {:?}",
            local.axes[0]
        );
        assert!(local.eigenvalues[0] < 0.05 * local.eigenvalues[1]);
        // A plane: no curvature, whatever the rounding of its heights.
        let flat: Vec<Vector> = pos
            .iter()
            .map(|p| Vector::new(p.x, p.y, 1e-7 * p.x))
            .collect();
        let local = local_shape(&flat, Vector::Z, 0, &nb);
        for k in local.curvatures {
            assert!(k.abs() < 1e-3, "{:?}", local.curvatures);
        }
    }
}
