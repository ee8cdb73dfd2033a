//! The frame of an imported file: which of its axes is up (and which faces front), and its
//! unit or size, so that any input reaches the canonical frame (+Z up, front towards −Y,
//! metres).

use std::fmt;
use std::str::FromStr;

use crate::math::{Vector, glam};
use crate::shape::Shape;
use crate::transform::PartTransform;

/// A signed axis of a file's own coordinates (`+x` … `-z`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub enum Axis {
    /// +X.
    X,
    /// −X.
    NegX,
    /// +Y (most OBJ exporters, glTF, Sweet Home 3D, PartNet, ShapeNet, COSEG).
    Y,
    /// −Y.
    NegY,
    /// +Z (the canonical up axis; CAD tools, STL, IKEA MJCF).
    #[default]
    Z,
    /// −Z.
    NegZ,
}

/// The up axis of an imported file (the same six signed axes as [`Axis`]).
pub type UpAxis = Axis;

impl Axis {
    /// The six axes, in the order `+x, -x, +y, -y, +z, -z`.
    pub const ALL: [Axis; 6] = [
        Axis::X,
        Axis::NegX,
        Axis::Y,
        Axis::NegY,
        Axis::Z,
        Axis::NegZ,
    ];

    /// The unit vector of the axis.
    pub fn vector(self) -> Vector {
        match self {
            Axis::X => Vector::X,
            Axis::NegX => Vector::NEG_X,
            Axis::Y => Vector::Y,
            Axis::NegY => Vector::NEG_Y,
            Axis::Z => Vector::Z,
            Axis::NegZ => Vector::NEG_Z,
        }
    }

    /// The axis pointing the other way.
    pub fn opposite(self) -> Axis {
        match self {
            Axis::X => Axis::NegX,
            Axis::NegX => Axis::X,
            Axis::Y => Axis::NegY,
            Axis::NegY => Axis::Y,
            Axis::Z => Axis::NegZ,
            Axis::NegZ => Axis::Z,
        }
    }

    /// The front a file with this up axis faces when none is given: +Z for +Y up (the OBJ and
    /// glTF convention, which makes this the `(x, y, z) -> (x, -z, y)` turn of the sidecar's
    /// `"up": "y"`), −Z for −Y up, −Y for ±X and +Z up, +Y for −Z up. Every default keeps the
    /// file's X axis, or its Y axis for an X-up file.
    pub fn default_front(self) -> Axis {
        match self {
            Axis::Y => Axis::Z,
            Axis::NegY => Axis::NegZ,
            Axis::Z | Axis::X | Axis::NegX => Axis::NegY,
            Axis::NegZ => Axis::Y,
        }
    }

    /// The name as the command line and the sidecar write it (`+x`, `-y`, …).
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "+x",
            Axis::NegX => "-x",
            Axis::Y => "+y",
            Axis::NegY => "-y",
            Axis::Z => "+z",
            Axis::NegZ => "-z",
        }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Axis {
    type Err = String;

    /// Parses `x`, `+x`, `-x`, … (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "x" | "+x" => Axis::X,
            "-x" => Axis::NegX,
            "y" | "+y" => Axis::Y,
            "-y" => Axis::NegY,
            "z" | "+z" => Axis::Z,
            "-z" => Axis::NegZ,
            other => {
                return Err(format!(
                    "{other:?} is not an axis (expected x, y, z, -x, -y or -z)"
                ));
            }
        })
    }
}

/// The rotation from a file's frame to the canonical one, given the file's up axis and the
/// axis its front faces (`None`: [`Axis::default_front`]): `v' = M v` maps `up` to +Z and
/// `front` to −Y. It is a proper rotation (a signed permutation with determinant 1), so the
/// winding of triangles is kept and coordinates are moved exactly. An error says why when
/// `front` is parallel to `up`.
pub fn orientation(up: Axis, front: Option<Axis>) -> Result<glam::Mat3, String> {
    let front = front.unwrap_or_else(|| up.default_front());
    let (u, f) = (up.vector(), front.vector());
    if u.dot(f) != 0.0 {
        return Err(format!(
            "the front axis {front} is parallel to the up axis {up}; it must be one of the other four"
        ));
    }
    let z = u;
    let y = -f;
    let x = y.cross(z);
    // Rows x, y, z: the canonical coordinates are the dot products with them.
    Ok(glam::Mat3::from_cols(x, y, z).transpose())
}

/// A rotation applied exactly: a signed permutation ([`orientation`]'s) moves each
/// coordinate, negated or not, so no rounding happens and signed zeros are kept, as a
/// hand-written `(x, -z, y)` does; any other matrix is multiplied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Turn {
    /// Output axis `i` is input axis `.0[i].0`, negated when `.0[i].1`.
    Permutation([(usize, bool); 3]),
    /// A general matrix.
    Matrix(glam::Mat3),
}

impl Turn {
    /// The turn of `m`.
    pub(crate) fn new(m: &glam::Mat3) -> Turn {
        let mut axes = [(0usize, false); 3];
        for (i, slot) in axes.iter_mut().enumerate() {
            let row = m.row(i).to_array();
            let nonzero: Vec<usize> = (0..3).filter(|&j| row[j] != 0.0).collect();
            match nonzero[..] {
                [j] if row[j].abs() == 1.0 => *slot = (j, row[j] < 0.0),
                _ => return Turn::Matrix(*m),
            }
        }
        Turn::Permutation(axes)
    }

    /// `m v`.
    pub(crate) fn apply(&self, v: Vector) -> Vector {
        match self {
            Turn::Permutation(axes) => {
                let input = v.to_array();
                let pick = |(j, negate): (usize, bool)| if negate { -input[j] } else { input[j] };
                Vector::new(pick(axes[0]), pick(axes[1]), pick(axes[2]))
            }
            Turn::Matrix(m) => *m * v,
        }
    }
}

/// Length units of a file, as factors to metres.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// Millimetres (0.001 m).
    Millimetres,
    /// Centimetres (0.01 m; Sweet Home 3D).
    Centimetres,
    /// Metres.
    Metres,
    /// Inches (0.0254 m).
    Inches,
}

impl Units {
    /// The length of one unit in metres.
    pub fn metres(self) -> f32 {
        match self {
            Units::Millimetres => 0.001,
            Units::Centimetres => 0.01,
            Units::Metres => 1.0,
            Units::Inches => 0.0254,
        }
    }
}

impl FromStr for Units {
    type Err = String;

    /// Parses `mm`, `cm`, `m` or `in`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "mm" => Units::Millimetres,
            "cm" => Units::Centimetres,
            "m" => Units::Metres,
            "in" | "inch" | "inches" => Units::Inches,
            other => {
                return Err(format!(
                    "{other:?} is not a unit (expected mm, cm, m or in)"
                ));
            }
        })
    }
}

/// How an imported file's frame and size reach the canonical frame: what `fame import`'s
/// `--up`, `--front`, `--scale`, `--size` and `--units` say. Every field is optional; a
/// sidecar's own `up`, `front`, `size` or `scale` override them for its file.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameOptions {
    /// The file's up axis; `None` keeps the format's convention, or guesses it (see
    /// [`crate::guess_up`]) when [`FrameOptions::guess_up`] is set.
    pub up: Option<Axis>,
    /// The axis the file's front faces; `None`: [`Axis::default_front`] of the up axis. It
    /// needs [`FrameOptions::up`].
    pub front: Option<Axis>,
    /// A uniform scale factor applied after [`FrameOptions::units`].
    pub scale: Option<f32>,
    /// The bounding-box extent per canonical axis (width, depth, height), in metres; it
    /// replaces `scale` and `units`.
    pub size: Option<[f32; 3]>,
    /// The file's length unit.
    pub units: Option<Units>,
    /// Guess the up axis when neither these options nor the file (a sidecar, a FAME GLB) give
    /// it, and turn the shape when the guess is confident.
    pub guess_up: bool,
}

impl FrameOptions {
    /// The uniform factor of `units` and `scale` (1 when neither is given).
    pub fn factor(&self) -> f32 {
        self.units.map_or(1.0, Units::metres) * self.scale.unwrap_or(1.0)
    }

    /// Checks the values: a positive, finite scale and size, and a front not parallel to up.
    /// The error names the option.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(s) = self.scale
            && !(s.is_finite() && s > 0.0)
        {
            return Err(format!("--scale: {s} must be positive and finite"));
        }
        if let Some(size) = self.size
            && size.iter().any(|s| !(s.is_finite() && *s > 0.0))
        {
            return Err(format!(
                "--size: {size:?}: every extent must be positive and finite"
            ));
        }
        if let Some(front) = self.front {
            let Some(up) = self.up else {
                return Err(format!(
                    "--front: {front} needs --up (the front is only used to turn a file by a given up axis)"
                ));
            };
            orientation(up, Some(front)).map_err(|e| format!("--front: {e}"))?;
        }
        Ok(())
    }
}

/// Turns `shape` by the rotation `m` (positions and normals of the meshes, the samples and
/// the contacts). `m` must be a rotation; [`orientation`]'s are signed permutations, which
/// move coordinates exactly (signed zeros included).
pub fn rotate_shape(shape: &mut Shape, m: &glam::Mat3) {
    if *m == glam::Mat3::IDENTITY {
        return;
    }
    let turn = Turn::new(m);
    for part in &mut shape.parts {
        part.mesh.map_vertices(|v| turn.apply(v));
        for sample in &mut part.samples {
            sample.position = turn.apply(sample.position);
            sample.normal = turn.apply(sample.normal);
        }
    }
    for contact in &mut shape.contacts {
        contact.position = turn.apply(contact.position);
    }
}

/// Scales `shape` to the extent `size` per canonical axis (an axis of zero extent is left
/// alone), or by the uniform `factor` when `size` is `None`, about the origin.
pub fn resize_shape(shape: &mut Shape, size: Option<[f32; 3]>, factor: f32) {
    let scale = match size {
        Some(size) => {
            let extent = shape.aabb().extent();
            let axis = |target: f32, current: f32| {
                if current > 0.0 && current.is_finite() {
                    target / current
                } else {
                    1.0
                }
            };
            Vector::new(
                axis(size[0], extent.x),
                axis(size[1], extent.y),
                axis(size[2], extent.z),
            )
        }
        None => Vector::splat(factor),
    };
    if scale != Vector::ONE {
        shape.transform(&PartTransform {
            scale,
            translation: Vector::ZERO,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_orientation_is_a_proper_rotation_mapping_up_to_z() {
        for up in Axis::ALL {
            for front in Axis::ALL {
                let Ok(m) = orientation(up, Some(front)) else {
                    assert_eq!(up.vector().dot(front.vector()).abs(), 1.0);
                    continue;
                };
                assert_eq!(m.determinant(), 1.0, "{up} {front}");
                assert_eq!(m * up.vector(), Vector::Z, "{up} {front}");
                assert_eq!(m * front.vector(), Vector::NEG_Y, "{up} {front}");
            }
            let m = orientation(up, None).unwrap();
            assert_eq!(m * up.vector(), Vector::Z);
        }
    }

    #[test]
    fn the_turn_is_exact_and_keeps_signed_zeros() {
        let v = Vector::new(-0.0, 0.1, 0.0);
        let y = Turn::new(&orientation(Axis::Y, None).unwrap());
        let turned = y.apply(v);
        // The hand-written Y-up conversion (x, -z, y).
        let by_hand = Vector::new(v.x, -v.z, v.y);
        for (a, b) in turned.to_array().iter().zip(by_hand.to_array()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        let z = Turn::new(&orientation(Axis::Z, None).unwrap());
        assert_eq!(z.apply(v).x.to_bits(), (-0.0f32).to_bits());
        let general = glam::Mat3::from_rotation_z(0.3);
        assert_eq!(Turn::new(&general), Turn::Matrix(general));
    }

    #[test]
    fn y_up_is_the_sidecar_turn() {
        let m = orientation(Axis::Y, None).unwrap();
        let v = Vector::new(1.0, 2.0, 3.0);
        assert_eq!(m * v, Vector::new(1.0, -3.0, 2.0));
        assert_eq!(orientation(Axis::Z, None).unwrap(), glam::Mat3::IDENTITY);
    }

    #[test]
    fn parsing_axes_and_units() {
        assert_eq!("y".parse::<Axis>(), Ok(Axis::Y));
        assert_eq!("-Z".parse::<Axis>(), Ok(Axis::NegZ));
        assert_eq!("+x".parse::<Axis>(), Ok(Axis::X));
        assert!("w".parse::<Axis>().unwrap_err().contains("not an axis"));
        for axis in Axis::ALL {
            assert_eq!(axis.name().parse::<Axis>(), Ok(axis));
        }
        assert_eq!("cm".parse::<Units>().unwrap().metres(), 0.01);
        assert!("ft".parse::<Units>().is_err());
    }

    #[test]
    fn validation_names_the_option() {
        let bad = FrameOptions {
            up: Some(Axis::Y),
            front: Some(Axis::NegY),
            ..FrameOptions::default()
        };
        assert!(bad.validate().unwrap_err().starts_with("--front"));
        let alone = FrameOptions {
            front: Some(Axis::Z),
            ..FrameOptions::default()
        };
        assert!(alone.validate().unwrap_err().contains("needs --up"));
        let bad = FrameOptions {
            scale: Some(0.0),
            ..FrameOptions::default()
        };
        assert!(bad.validate().unwrap_err().starts_with("--scale"));
        let bad = FrameOptions {
            size: Some([1.0, -1.0, 1.0]),
            ..FrameOptions::default()
        };
        assert!(bad.validate().unwrap_err().starts_with("--size"));
    }

    #[test]
    fn rotating_and_resizing_a_chair() {
        let mut chair = crate::testutil::box_chair();
        let before = chair.aabb().extent();
        let m = orientation(Axis::Y, None).unwrap();
        // Turning a Z-up chair as if it were Y-up lays it on its back; the inverse stands it.
        rotate_shape(&mut chair, &m.transpose());
        let lying = chair.aabb().extent();
        assert_eq!((lying.x, lying.y, lying.z), (before.x, before.z, before.y));
        rotate_shape(&mut chair, &m);
        assert_eq!(chair.aabb().extent(), before);
        resize_shape(&mut chair, Some([1.0, 2.0, 3.0]), 1.0);
        let sized = chair.aabb().extent();
        assert!((sized - Vector::new(1.0, 2.0, 3.0)).abs().max_element() < 1e-5);
        resize_shape(&mut chair, None, 0.5);
        assert!(
            (chair.aabb().extent() - Vector::new(0.5, 1.0, 1.5))
                .abs()
                .max_element()
                < 1e-5
        );
    }
}
