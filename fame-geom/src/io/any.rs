//! Reading a shape from any supported file, chosen by its extension.

use std::path::Path;

use crate::io::frame::{Axis, FrameOptions, orientation, resize_shape, rotate_shape};
use crate::io::off::canonicalize_placement;
use crate::math::{Vector, glam};
use crate::part::{Part, PartId};
use crate::upright::{UpGuess, guess_up};
use crate::{GeomError, Result, Shape};

/// The file extensions [`read_any`] reads (lower case; matched case-insensitively).
pub const SUPPORTED_EXTENSIONS: [&str; 8] =
    ["glb", "gltf", "obj", "xml", "off", "stl", "pts", "txt"];

/// The confidence a guess of the up axis needs before [`FrameOptions::guess_up`] turns a
/// shape by it.
pub const GUESS_CONFIDENCE: f32 = 0.7;

/// A shape read by [`read_any`], with what its loader noticed.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Loaded {
    /// The shape, as the loader made it (an OBJ, MJCF or OFF import has no samples and only
    /// the contacts its file gives; a GLB written by FAME has both).
    pub shape: Shape,
    /// The loader's warnings, for the user to read (for example an OBJ group that no sidecar
    /// part names, which became an unlabelled part).
    pub notes: Vec<String>,
    /// The up axis the file was read with, in its own coordinates, and where it came from.
    pub up: UpSource,
    /// The guess of the up axis ([`crate::guess_up`], in the file's own coordinates), made
    /// by [`read_any_with`] when neither the options nor the file give the up axis.
    pub up_guess: Option<UpGuess>,
}

/// Where the up axis of a [`Loaded`] shape came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpSource {
    /// The file fixes its frame: a FAME GLB (canonical) or an IKEA MJCF (Z up). An up axis
    /// in the options still turns it.
    File,
    /// The OBJ sidecar gives `up` or `rotation`; it wins over the options' up axis.
    Sidecar,
    /// The format's convention, since nothing said otherwise: +Z for OBJ, OFF and STL, +Y
    /// for a plain glTF.
    Convention(Axis),
    /// The options' `up` ([`FrameOptions::up`]).
    Given(Axis),
    /// The confident guess, applied because [`FrameOptions::guess_up`] asked for it.
    Guessed(Axis),
}

/// The signed axis `v` is (`v` must be one, as the images of axes under [`orientation`]
/// are).
fn axis_of(v: Vector) -> Axis {
    Axis::ALL
        .into_iter()
        .max_by(|a, b| a.vector().dot(v).total_cmp(&b.vector().dot(v)))
        .unwrap_or_default()
}

/// Whether a glTF file's JSON carries the FAME scene tag ([`super::GLB_FORMAT`]): the frame
/// of a FAME GLB is canonical, while a plain glTF is Y-up by the glTF convention.
fn is_fame_gltf(path: &Path) -> Result<bool> {
    let bytes = super::read_file_limited(path, &super::Limits::default())?;
    let json: &[u8] = if bytes.starts_with(b"glTF") && bytes.len() >= 20 {
        let length = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        &bytes[20..(20 + length).min(bytes.len())]
    } else {
        &bytes
    };
    let tag = super::GLB_FORMAT.as_bytes();
    Ok(json.windows(tag.len()).any(|w| w == tag))
}

/// Reads a shape as [`read_any`] does, then brings it to the canonical frame by `options`:
/// the up and front axes (`options.up`, in the file's own coordinates; an OBJ sidecar's
/// `up` or `rotation` overrides them for its file), then the size (`options.size`, else the
/// factor of `options.units` and `options.scale`; an OBJ sidecar's `size` or `scale`
/// overrides them), then centred at x = y = 0 and dropped to z = 0. When neither the options
/// nor the file give the up axis, [`crate::guess_up`] guesses it; the shape is turned by the
/// guess only when `options.guess_up` is set and the guess's confidence is at least
/// [`GUESS_CONFIDENCE`], and a note says what was guessed and done either way.
pub fn read_any_with(path: &Path, options: &FrameOptions) -> Result<Loaded> {
    options
        .validate()
        .map_err(|e| GeomError::parse(path, "(import options)", e))?;
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if extension.as_deref() == Some("obj") && !is_obj_with_seg(path) {
        let (import, frame_given, size_given) = super::obj::read_obj_with_frame(
            path,
            options.up,
            options.front,
            &super::Limits::default(),
        )?;
        let mut loaded = obj_loaded(import);
        loaded.up = match (frame_given, options.up) {
            (true, _) => UpSource::Sidecar,
            (false, Some(up)) => UpSource::Given(up),
            (false, None) => UpSource::Convention(Axis::Z),
        };
        frame_loaded(loaded, path, options, size_given)
    } else {
        frame_loaded(read_any(path)?, path, options, false)
    }
}

/// Brings a shape that a loader read to the canonical frame by `options`, as
/// [`read_any_with`] does after reading: `loaded.up` says the frame the loader left it in
/// (for [`UpSource::Convention`], the loader turned the file's coordinates by that axis's
/// [`orientation`]). For loaders of one's own (a PartNet folder, see
/// [`super::read_partnet`]); `path` names the source in errors.
pub fn reframe(loaded: Loaded, path: &Path, options: &FrameOptions) -> Result<Loaded> {
    options
        .validate()
        .map_err(|e| GeomError::parse(path, "(import options)", e))?;
    frame_loaded(loaded, path, options, false)
}

/// [`reframe`]; `size_done` says that the loader applied a size or scale of the file's own.
fn frame_loaded(
    mut loaded: Loaded,
    path: &Path,
    options: &FrameOptions,
    size_done: bool,
) -> Result<Loaded> {
    // The loaded shape is in the loader's frame: `convention` (the rotation the loader
    // applied to the file's coordinates) tells how to undo it.
    let convention = match loaded.up {
        UpSource::Convention(axis) => {
            orientation(axis, None).map_err(|e| GeomError::parse(path, "(frame)", e))?
        }
        _ => glam::Mat3::IDENTITY,
    };
    if options.up.is_some() && loaded.up == UpSource::Sidecar {
        loaded
            .notes
            .push("the sidecar's up axis is used instead of --up".into());
    }
    if let Some(up) = options.up
        && !matches!(loaded.up, UpSource::Given(_) | UpSource::Sidecar)
    {
        let m = orientation(up, options.front).map_err(|e| GeomError::parse(path, "--front", e))?;
        rotate_shape(&mut loaded.shape, &(m * convention.transpose()));
        loaded.up = UpSource::Given(up);
    }
    if let UpSource::Convention(kept) = loaded.up
        && loaded.shape.is_point_set()
    {
        // The guess weighs ground contact, support planes and mirror symmetry of surfaces.
        loaded.notes.push(format!(
            "no guess of the up axis for a point set: the format's {kept} is kept (pass --up to choose)"
        ));
    } else if let UpSource::Convention(kept) = loaded.up {
        // The guess is made in the loader's frame; report it in the file's coordinates.
        let mut guess = guess_up(&loaded.shape);
        let loader_axis = guess.up;
        let to_file = convention.transpose();
        guess.up = axis_of(to_file * loader_axis.vector());
        for candidate in &mut guess.candidates {
            candidate.up = axis_of(to_file * candidate.up.vector());
        }
        let confident = guess.confidence >= GUESS_CONFIDENCE;
        let what = format!(
            "up axis guessed {} (confidence {:.2})",
            guess.up, guess.confidence
        );
        if guess.up == kept {
            loaded
                .notes
                .push(format!("{what}: the file's {kept} is kept"));
        } else if options.guess_up && confident {
            let m =
                orientation(loader_axis, None).map_err(|e| GeomError::parse(path, "(frame)", e))?;
            rotate_shape(&mut loaded.shape, &m);
            loaded.notes.push(format!(
                "{what}: turned to stand on it, instead of the format's {kept}; pass --up to choose"
            ));
            loaded.up = UpSource::Guessed(guess.up);
        } else {
            loaded.notes.push(format!(
                "{what}, but the format's {kept} is kept{}: pass --up {} if the shape lies wrong",
                if options.guess_up {
                    " (not confident enough)"
                } else {
                    ""
                },
                guess.up
            ));
        }
        loaded.up_guess = Some(guess);
    }
    if !size_done {
        resize_shape(&mut loaded.shape, options.size, options.factor());
    } else if options.size.is_some() || options.scale.is_some() || options.units.is_some() {
        loaded
            .notes
            .push("the sidecar's size or scale is used instead of the options'".into());
    }
    canonicalize_placement(&mut loaded.shape);
    Ok(loaded)
}

/// Whether `path` is an OBJ with a per-face label file (`<stem>.seg`) beside it and no
/// sidecar: read by [`super::read_obj_seg`].
fn is_obj_with_seg(path: &Path) -> bool {
    path.with_extension("seg").is_file() && !super::default_sidecar_path(path).is_file()
}

/// A [`Loaded`] from an OBJ import, its unlisted groups turned into notes.
fn obj_loaded(import: super::ObjImport) -> Loaded {
    let mut notes = import.report.warnings.clone();
    for group in &import.report.unlisted_groups {
        notes.push(format!(
            "group {group:?} became an unlabelled part (name it in the sidecar)"
        ));
    }
    Loaded {
        shape: import.shape,
        notes,
        up: UpSource::Convention(Axis::Z),
        up_guess: None,
    }
}

/// Reads a shape from `path` by its extension: `.glb` / `.gltf` ([`super::read_glb`]), `.obj`
/// with its JSON sidecar when there is one ([`super::read_obj`]) or else, when `<stem>.seg` is
/// beside it, split by that file's per-face labels ([`super::read_obj_seg`]), `.xml` IKEA
/// MJCF with its STL
/// meshes ([`super::read_mjcf`]), `.off` with the `.seg` file beside it when there is one
/// ([`super::read_off`]), `.stl` as one part named `whole` ([`super::read_stl`], centred and
/// dropped to the ground), `.pts` point sets with their per-point `.seg` ([`super::read_pts`],
/// the seg found by [`super::pts_seg_path`]) and `.txt` point sets (ShapeNet-Part's normal
/// variant, labels on the lines, read the same way). Axes are kept as the file has them, except
/// the Y up of plain glTF and of `.pts` / `.txt` (ShapeNet-Part's convention), turned to Z up;
/// [`read_any_with`] changes them. Every loader's limits apply ([`super::Limits::default`]). Any other
/// extension is an error naming the file.
pub fn read_any(path: &Path) -> Result<Loaded> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("glb" | "gltf") => Ok(Loaded {
            shape: super::read_glb(path)?,
            notes: Vec::new(),
            up: if is_fame_gltf(path)? {
                UpSource::File
            } else {
                UpSource::Convention(Axis::Y)
            },
            up_guess: None,
        }),
        Some("obj") if is_obj_with_seg(path) => Ok(Loaded {
            shape: super::read_obj_seg(
                path,
                &path.with_extension("seg"),
                &super::Limits::default(),
            )?,
            notes: vec!["parts from the per-face labels of the .seg file beside it".into()],
            up: UpSource::Convention(Axis::Z),
            up_guess: None,
        }),
        Some("obj") => {
            let (import, frame_given, _) =
                super::obj::read_obj_with_frame(path, None, None, &super::Limits::default())?;
            let mut loaded = obj_loaded(import);
            if frame_given {
                loaded.up = UpSource::Sidecar;
            }
            Ok(loaded)
        }
        Some("xml") => {
            let import = super::read_mjcf(path)?;
            Ok(Loaded {
                notes: import.report.warnings.clone(),
                shape: import.shape,
                up: UpSource::File,
                up_guess: None,
            })
        }
        Some("off") => {
            let seg = path.with_extension("seg");
            let seg = seg.is_file().then_some(seg);
            Ok(Loaded {
                shape: super::read_off(path, seg.as_deref(), &super::Limits::default())?,
                notes: Vec::new(),
                up: UpSource::Convention(Axis::Z),
                up_guess: None,
            })
        }
        Some("pts" | "txt") => {
            let seg = super::pts_seg_path(path);
            let mut shape = super::read_pts(path, seg.as_deref(), &super::Limits::default())?;
            // ShapeNet-Part, where .pts files come from, is Y up.
            let m = orientation(Axis::Y, None).map_err(|e| GeomError::parse(path, "(frame)", e))?;
            rotate_shape(&mut shape, &m);
            canonicalize_placement(&mut shape);
            let labelled = shape.parts.iter().any(|p| p.name != "whole");
            let mut notes = vec![match (&seg, labelled) {
                (Some(seg), _) => format!("a point set, split by {}", seg.display()),
                (None, true) => "a point set, split by the labels on its lines".to_owned(),
                (None, false) => "a point set with no labels: one part".to_owned(),
            }];
            if let Some(category) = super::shapenet_part_category(path) {
                notes.push(format!(
                    "ShapeNet-Part category {category} (by its synset folder)"
                ));
            }
            Ok(Loaded {
                shape,
                notes,
                up: UpSource::Convention(Axis::Y),
                up_guess: None,
            })
        }
        Some("stl") => {
            let mesh = super::read_stl(path, &super::Limits::default())?;
            let mut shape = Shape::new(
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "shape".into()),
            );
            shape.parts.push(Part::new(PartId(0), "whole", mesh));
            canonicalize_placement(&mut shape);
            Ok(Loaded {
                shape,
                notes: Vec::new(),
                up: UpSource::Convention(Axis::Z),
                up_guess: None,
            })
        }
        _ => Err(GeomError::Parse {
            path: path.to_path_buf(),
            field: "(file name)".into(),
            message: "unknown file type (expected .glb, .gltf, .obj, .xml, .off or .stl)".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extension_names_the_file() {
        let err = read_any(Path::new("/nowhere/chair.stp")).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("chair.stp") && text.contains("unknown file type"),
            "{text}"
        );
    }

    /// A library chair (Sweet Home 3D's wooden chair, canonical).
    fn library_chair() -> Shape {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data/library/chair/chair_wooden_chair.glb");
        let mut chair = super::super::read_glb(&path).unwrap();
        for part in &mut chair.parts {
            part.samples.clear();
            part.sample_fields.clear();
        }
        chair.contacts.clear();
        chair
    }

    /// The library chair in a Y-up file frame (what PartNet, ShapeNet, COSEG and most OBJ
    /// exporters write): `(x, y, z)` of the canonical chair becomes `(x, z, -y)`.
    fn y_up_chair() -> Shape {
        let mut chair = library_chair();
        rotate_shape(&mut chair, &orientation(Axis::Y, None).unwrap().transpose());
        chair
    }

    /// The triangles of every part, in file coordinates.
    fn triangles(shape: &Shape) -> Vec<[Vector; 3]> {
        shape
            .parts
            .iter()
            .flat_map(|p| p.mesh.triangle_corners())
            .collect()
    }

    fn write_off(shape: &Shape, path: &Path) {
        let tris = triangles(shape);
        let mut text = format!("OFF\n{} {} 0\n", tris.len() * 3, tris.len());
        for t in &tris {
            for v in t {
                text += &format!("{} {} {}\n", v.x, v.y, v.z);
            }
        }
        for i in 0..tris.len() {
            text += &format!("3 {} {} {}\n", 3 * i, 3 * i + 1, 3 * i + 2);
        }
        std::fs::write(path, text).unwrap();
    }

    fn write_stl(shape: &Shape, path: &Path) {
        let tris = triangles(shape);
        let mut bytes = vec![0u8; 80];
        bytes.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in &tris {
            bytes.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in [v.x, v.y, v.z] {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
            bytes.extend_from_slice(&[0u8; 2]);
        }
        std::fs::write(path, bytes).unwrap();
    }

    /// A plain glTF binary (no FAME extras): one node and mesh per part.
    fn write_plain_glb(shape: &Shape, path: &Path) {
        let mut bin = Vec::new();
        let (mut meshes, mut nodes, mut accessors, mut views) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (i, part) in shape.parts.iter().enumerate() {
            let offset = bin.len();
            for v in part.mesh.vertices() {
                for c in [v.x, v.y, v.z] {
                    bin.extend_from_slice(&c.to_le_bytes());
                }
            }
            let aabb = part.mesh.aabb();
            views.push(serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}));
            accessors.push(serde_json::json!({"bufferView": 2 * i, "componentType": 5126, "count": part.mesh.vertices().len(), "type": "VEC3", "min": [aabb.min.x, aabb.min.y, aabb.min.z], "max": [aabb.max.x, aabb.max.y, aabb.max.z]}));
            let offset = bin.len();
            for t in part.mesh.triangles() {
                for &k in t {
                    bin.extend_from_slice(&k.to_le_bytes());
                }
            }
            views.push(serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}));
            accessors.push(serde_json::json!({"bufferView": 2 * i + 1, "componentType": 5125, "count": 3 * part.mesh.triangles().len(), "type": "SCALAR"}));
            meshes.push(serde_json::json!({"primitives": [{"attributes": {"POSITION": 2 * i}, "indices": 2 * i + 1}]}));
            nodes.push(serde_json::json!({"name": part.name, "mesh": i}));
        }
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": (0..shape.parts.len()).collect::<Vec<_>>()}],
            "nodes": nodes, "meshes": meshes, "accessors": accessors, "bufferViews": views,
            "buffers": [{"byteLength": bin.len()}],
        });
        let mut json = serde_json::to_vec(&json).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bytes = b"glTF".to_vec();
        bytes.extend_from_slice(&2u32.to_le_bytes());
        bytes.extend_from_slice(&((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
        bytes.extend_from_slice(&(json.len() as u32).to_le_bytes());
        bytes.extend_from_slice(b"JSON");
        bytes.extend_from_slice(&json);
        bytes.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        bytes.extend_from_slice(b"BIN\0");
        bytes.extend_from_slice(&bin);
        std::fs::write(path, bytes).unwrap();
    }

    /// Whether `shape` stands as the library chair does: the same extents per axis, and
    /// stable.
    fn stands_like_the_chair(shape: &Shape) -> bool {
        let chair = library_chair();
        let (a, b) = (shape.aabb().extent(), chair.aabb().extent());
        (a - b).abs().max_element() < 1e-4 * b.max_element() && crate::is_stable(shape)
    }

    #[test]
    fn a_y_up_chair_in_every_format_stands_with_up_y_and_is_guessed_without_it() {
        let dir = tempfile::tempdir().unwrap();
        let chair = y_up_chair();
        let obj = dir.path().join("chair.obj");
        std::fs::write(&obj, super::super::obj_to_string(&chair)).unwrap();
        let off = dir.path().join("chair.off");
        write_off(&chair, &off);
        let stl = dir.path().join("chair.stl");
        write_stl(&chair, &stl);
        // A plain glTF is Y-up by convention: its file holds the Y-up coordinates as they are.
        let glb = dir.path().join("chair.glb");
        write_plain_glb(&chair, &glb);
        for path in [&obj, &off, &stl, &glb] {
            let name = path.display();
            let given = read_any_with(
                path,
                &FrameOptions {
                    up: Some(Axis::Y),
                    ..FrameOptions::default()
                },
            )
            .unwrap();
            assert!(stands_like_the_chair(&given.shape), "{name} with --up y");
            assert_eq!(given.up, UpSource::Given(Axis::Y), "{name}");
            let guessed = read_any_with(path, &FrameOptions::default()).unwrap();
            let guess = guessed.up_guess.as_ref().expect("a guess");
            assert_eq!(guess.up, Axis::Y, "{name}: {guess:?}");
            assert!(guess.confidence >= GUESS_CONFIDENCE, "{name}: {guess:?}");
            let note = guessed
                .notes
                .iter()
                .find(|n| n.contains("up axis guessed +y"));
            assert!(note.is_some(), "{name}: {:?}", guessed.notes);
            // Without --up the guess is only reported, unless asked for.
            if path != &glb {
                assert!(
                    !stands_like_the_chair(&guessed.shape),
                    "{name} turned silently"
                );
            } else {
                assert!(
                    stands_like_the_chair(&guessed.shape),
                    "{name}: glTF is Y-up"
                );
            }
            let applied = read_any_with(
                path,
                &FrameOptions {
                    guess_up: true,
                    ..FrameOptions::default()
                },
            )
            .unwrap();
            assert!(
                stands_like_the_chair(&applied.shape),
                "{name} with --up guess"
            );
        }
    }

    #[test]
    fn an_obj_with_a_seg_file_is_split_by_face_labels() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("table.obj");
        // A top (one quad, two triangles) and a leg (one triangle), Y-up; the second face
        // uses negative indices and v/t/n corners.
        std::fs::write(
            &obj,
            "g top\nv -1 1 -1\nv 1 1 -1\nv 1 1 1\nv -1 1 1\nf 1 2 3 4\ng leg\nv 0 0 0\nv 0.1 0 0\nv 0 1 0\nf -3/1/1 -2/2/2 -1/3/3\n",
        )
        .unwrap();
        std::fs::write(dir.path().join("table.seg"), "7\n3\n").unwrap();
        let loaded = read_any_with(
            &obj,
            &FrameOptions {
                up: Some(Axis::Y),
                ..FrameOptions::default()
            },
        )
        .unwrap();
        let names: Vec<&str> = loaded.shape.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["seg3", "seg7"]);
        assert_eq!(loaded.shape.parts[1].mesh.triangles().len(), 2);
        let top = loaded.shape.parts[1].aabb();
        assert_eq!(top.min.z, top.max.z, "the top is horizontal after --up y");
        std::fs::write(dir.path().join("table.seg"), "7\n").unwrap();
        let err = read_any(&obj).unwrap_err().to_string();
        assert!(
            err.contains("table.seg") && err.contains("1 face labels"),
            "{err}"
        );
        std::fs::write(&obj, "v 0 0 0\nf 1 2 3\n").unwrap();
        let err = read_any(&obj).unwrap_err().to_string();
        assert!(
            err.contains("line 2") && err.contains("out of range"),
            "{err}"
        );
    }

    #[test]
    fn a_fame_glb_keeps_its_frame_and_a_sidecar_up_wins() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chair.glb");
        super::super::write_glb(&library_chair(), &path).unwrap();
        let loaded = read_any_with(&path, &FrameOptions::default()).unwrap();
        assert_eq!(loaded.up, UpSource::File);
        assert!(loaded.up_guess.is_none());
        assert!(stands_like_the_chair(&loaded.shape));
        // A Y-up OBJ whose sidecar says so ignores --up z.
        let obj = dir.path().join("chair.obj");
        std::fs::write(&obj, super::super::obj_to_string(&y_up_chair())).unwrap();
        std::fs::write(
            dir.path().join("chair.fame.json"),
            r#"{"format": "fame-sidecar/1", "up": "y"}"#,
        )
        .unwrap();
        let loaded = read_any_with(
            &obj,
            &FrameOptions {
                up: Some(Axis::Z),
                ..FrameOptions::default()
            },
        )
        .unwrap();
        assert_eq!(loaded.up, UpSource::Sidecar);
        assert!(stands_like_the_chair(&loaded.shape));
        assert!(loaded.notes.iter().any(|n| n.contains("instead of --up")));
    }

    #[test]
    fn units_and_size_scale_every_format() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chair.stl");
        let mut chair = library_chair();
        resize_shape(&mut chair, None, 100.0);
        write_stl(&chair, &path);
        let cm = read_any_with(
            &path,
            &FrameOptions {
                units: Some(crate::io::Units::Centimetres),
                ..FrameOptions::default()
            },
        )
        .unwrap();
        assert!(stands_like_the_chair(&cm.shape));
        let sized = read_any_with(
            &path,
            &FrameOptions {
                size: Some([1.0, 2.0, 3.0]),
                ..FrameOptions::default()
            },
        )
        .unwrap();
        let extent = sized.shape.aabb().extent();
        assert!(
            (extent - Vector::new(1.0, 2.0, 3.0)).abs().max_element() < 1e-4,
            "{extent}"
        );
        assert_eq!(sized.shape.aabb().min.z, 0.0);
        let bad = read_any_with(
            &path,
            &FrameOptions {
                up: Some(Axis::Y),
                front: Some(Axis::Y),
                ..FrameOptions::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            bad.contains("chair.stl") && bad.contains("--front"),
            "{bad}"
        );
    }

    #[test]
    fn reads_a_glb_by_extension_case_insensitively() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("Chair.GLB");
        let chair = crate::testutil::box_chair();
        super::super::write_glb(&chair, &path).unwrap();
        let loaded = read_any(&path).unwrap();
        assert_eq!(loaded.shape.parts.len(), chair.parts.len());
        assert!(loaded.notes.is_empty());
    }
}
