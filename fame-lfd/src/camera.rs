//! The 10 camera sets (dodecahedra) and the 60-rotation alignment table of v1.8.
//!
//! Set 0 (`12_0.obj`) is a regular dodecahedron with two pentagonal faces normal to z; it is
//! rebuilt here from the golden ratio and rounded to 5 significant digits, as the file prints
//! it. Sets 1–9 are rotated copies whose rotations Chen chose (no closed form is known); they
//! are stored as unit quaternions fitted to the shipped files (least squares, residual below
//! 6e-7) and the rotated coordinates are rounded to 6 decimals as the files print them.
//!
//! The alignment table (`align10.txt`) is regenerated from the rotation group: row `j` is the
//! rotation sending vertex 0 to `p` and vertex 1 to `q`, for the `j`-th directed edge `(p, q)`
//! of the dodecahedron, edges taken in order of first appearance along the faces of
//! `12_0.obj`, each undirected edge giving `(lo, hi)` then `(hi, lo)`. Entry `[j][v]` is the
//! view (0–9) seen from the image of vertex `v` under that rotation.

use std::sync::OnceLock;

/// Number of camera sets (light fields) per model.
pub const CAMERA_SETS: usize = 10;
/// Number of distinct views rendered per camera set (the first 10 dodecahedron vertices).
pub const VIEWS: usize = 10;
/// Number of rotations of the dodecahedron (its rotation group).
pub const ROTATIONS: usize = 60;

/// The view of each of the 20 dodecahedron vertices: antipodal vertices share a view.
pub const CAM_MAP: [u8; 20] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 5, 6, 7, 8, 9, 2, 3, 4, 0, 1];

/// Faces of the camera dodecahedron, 0-based, in the order of `12_*.obj`.
const FACES: [[usize; 5]; 12] = [
    [0, 1, 2, 3, 4],
    [0, 4, 5, 6, 7],
    [0, 7, 8, 9, 1],
    [1, 9, 10, 11, 2],
    [2, 11, 12, 13, 3],
    [13, 14, 5, 4, 3],
    [7, 6, 15, 16, 8],
    [9, 8, 16, 17, 10],
    [11, 10, 17, 18, 12],
    [13, 12, 18, 19, 14],
    [5, 14, 19, 15, 6],
    [16, 15, 19, 18, 17],
];

/// Rotations (w, x, y, z) taking set 0 onto sets 1–9, fitted to the shipped camera files.
const SET_ROTATIONS: [[f64; 4]; 9] = [
    [
        0.946770116125,
        -0.071956344862,
        0.268214722581,
        0.162817364669,
    ],
    [
        0.917623083700,
        0.047373575113,
        -0.288274246395,
        0.269483913261,
    ],
    [
        0.929075631816,
        -0.003471963838,
        -0.293814391131,
        -0.224676477177,
    ],
    [
        0.970532777443,
        0.015738314504,
        -0.237037025536,
        0.040396557909,
    ],
    [
        0.965158172046,
        0.252786003434,
        -0.054480177602,
        -0.040010619193,
    ],
    [
        0.978335789151,
        0.001770676476,
        -0.008729036718,
        -0.206832667366,
    ],
    [
        0.936890446024,
        0.279023031178,
        -0.093622913570,
        0.188725171280,
    ],
    [
        0.960836517270,
        -0.234690702490,
        -0.070061320134,
        0.129633609325,
    ],
    [
        0.976787943203,
        0.006998945513,
        0.002858160078,
        0.214075126291,
    ],
];

/// Rounds to `digits` significant digits (as `%.5g`-style printing does).
fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let magnitude = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits - 1 - magnitude);
    (x * scale).round() / scale
}

fn round_decimals(x: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    let r = (x * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

/// The exact dodecahedron of set 0, before rounding.
fn dodecahedron() -> [[f64; 3]; 20] {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let edge = 2.0 / (phi * phi);
    let r1 = edge / (2.0 * 36f64.to_radians().sin());
    let circumradius = edge * 3f64.sqrt() * phi / 2.0;
    let a = (circumradius * circumradius - r1 * r1).sqrt();
    let r2 = phi * r1;
    let b = (circumradius * circumradius - r2 * r2).sqrt();
    let mut v = [[0.0; 3]; 20];
    for (i, p) in v[0..5].iter_mut().enumerate() {
        let t = (36.0 + 72.0 * i as f64).to_radians();
        *p = [r1 * t.cos(), r1 * t.sin(), a];
    }
    for (i, p) in v[5..15].iter_mut().enumerate() {
        let t = (324.0 + 36.0 * i as f64).to_radians();
        *p = [r2 * t.cos(), r2 * t.sin(), if i % 2 == 0 { b } else { -b }];
    }
    for (i, p) in v[15..20].iter_mut().enumerate() {
        let t = (72.0 * i as f64).to_radians();
        *p = [r1 * t.cos(), r1 * t.sin(), -a];
    }
    v
}

fn rotate(q: [f64; 4], p: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let m = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    [0, 1, 2].map(|r| m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2])
}

fn build_camera_sets() -> [[[f64; 3]; 20]; CAMERA_SETS] {
    let base = dodecahedron().map(|p| p.map(|c| round_significant(c, 5)));
    let mut sets = [base; CAMERA_SETS];
    for (set, q) in sets[1..].iter_mut().zip(SET_ROTATIONS) {
        for (out, p) in set.iter_mut().zip(base) {
            *out = rotate(q, p).map(|c| round_decimals(c, 6));
        }
    }
    sets
}

/// The 20 vertices of each of the 10 camera sets, as `12_<k>.obj` lists them.
///
/// Only the first [`VIEWS`] vertices of a set are rendered; the others are their antipodes.
pub fn camera_sets() -> &'static [[[f64; 3]; 20]; CAMERA_SETS] {
    static SETS: OnceLock<[[[f64; 3]; 20]; CAMERA_SETS]> = OnceLock::new();
    SETS.get_or_init(build_camera_sets)
}

/// The faces of the camera dodecahedron (0-based vertex indices), as in `12_*.obj`.
pub fn camera_faces() -> &'static [[usize; 5]; 12] {
    &FACES
}

fn build_align_table() -> [[u8; 20]; ROTATIONS] {
    let v = dodecahedron();
    // Directed edges in order of first appearance along the faces.
    let mut edges: Vec<(usize, usize)> = Vec::with_capacity(30);
    for face in FACES {
        for i in 0..5 {
            let (a, b) = (face[i], face[(i + 1) % 5]);
            let e = (a.min(b), a.max(b));
            if !edges.contains(&e) {
                edges.push(e);
            }
        }
    }
    let frame = |p: usize, q: usize| -> [[f64; 3]; 3] {
        let n = |u: [f64; 3]| {
            let l = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            u.map(|c| c / l)
        };
        let e1 = n(v[p]);
        let d = v[q][0] * e1[0] + v[q][1] * e1[1] + v[q][2] * e1[2];
        let e2 = n([
            v[q][0] - d * e1[0],
            v[q][1] - d * e1[1],
            v[q][2] - d * e1[2],
        ]);
        let e3 = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        [e1, e2, e3]
    };
    let f0 = frame(0, 1);
    let mut table = [[0u8; 20]; ROTATIONS];
    let mut row = 0;
    for &(lo, hi) in &edges {
        for (p, q) in [(lo, hi), (hi, lo)] {
            let fp = frame(p, q);
            // R = sum_i fp_i f0_i^T maps frame 0 onto frame p.
            for (w, entry) in table[row].iter_mut().enumerate() {
                let x = v[w];
                let local = [0, 1, 2].map(|i| f0[i][0] * x[0] + f0[i][1] * x[1] + f0[i][2] * x[2]);
                let y = [0, 1, 2].map(|c| (0..3).map(|i| fp[i][c] * local[i]).sum::<f64>());
                let nearest = (0..20)
                    .min_by(|&a, &b| {
                        let da: f64 = (0..3).map(|c| (v[a][c] - y[c]).powi(2)).sum();
                        let db: f64 = (0..3).map(|c| (v[b][c] - y[c]).powi(2)).sum();
                        da.total_cmp(&db)
                    })
                    .unwrap_or(0);
                *entry = CAM_MAP[nearest];
            }
            row += 1;
        }
    }
    table
}

/// The alignment table: `[rotation][vertex]` gives the view seen from the rotated vertex.
///
/// Byte-for-byte what `align10.txt` holds (60 rows of 20 bytes); the distance uses the first
/// [`VIEWS`] columns and matches every row against row 0 (the identity).
pub fn align_table() -> &'static [[u8; 20]; ROTATIONS] {
    static TABLE: OnceLock<[[u8; 20]; ROTATIONS]> = OnceLock::new();
    TABLE.get_or_init(build_align_table)
}
