//! What each fuzz target checks of one input, shared by the cargo-fuzz targets here and by
//! the workspace test that replays the committed corpora without libFuzzer
//! (`fame-cli/tests/it/fuzz_corpora.rs`). Every function panics when the loader under test
//! misbehaves: a panic inside it, an error that does not name the input file, or an accepted
//! input that is not a valid shape.

use std::path::Path;
use std::sync::OnceLock;

use fame_geom::io::{self, Limits, Sidecar};
use fame_geom::{GeomError, Shape};

/// Splits an input at its first NUL byte: the main file, and the companion file (sidecar,
/// seg or STL) if there is a NUL.
fn split(data: &[u8]) -> (&[u8], Option<&[u8]>) {
    match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], Some(&data[at + 1..])),
        None => (data, None),
    }
}

/// Whatever a loader accepts must be a valid shape that the canonical GLB writer can write
/// and the GLB reader read back.
fn check_loaded(shape: &Shape) {
    shape.validate().expect("a loaded shape is valid");
    let bytes = io::glb_to_vec(shape).expect("a loaded shape can be written as GLB");
    io::read_glb_slice(&bytes, Path::new("roundtrip.glb")).expect("a written GLB reads back");
}

/// OBJ + JSON sidecar: the OBJ text, optionally a NUL and the sidecar's JSON.
pub(crate) fn obj(data: &[u8]) {
    let (obj, sidecar) = split(data);
    let obj_path = Path::new("fuzz.obj");
    let sidecar_path = Path::new("fuzz.fame.json");
    let sidecar = match sidecar.map(std::str::from_utf8) {
        None => None,
        Some(Err(_)) => return,
        Some(Ok(text)) => match Sidecar::from_json_str(text, sidecar_path) {
            Ok(sidecar) => Some(sidecar),
            Err(e) => {
                assert!(e.to_string().contains("fuzz.fame.json"), "{e}");
                return;
            }
        },
    };
    let limits = Limits::default();
    match io::read_obj_slice(
        obj,
        obj_path,
        sidecar.as_ref().map(|s| (s, sidecar_path)),
        &limits,
    ) {
        Ok(import) => check_loaded(&import.shape),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.obj") || message.contains("fuzz.fame.json"),
                "{message}"
            );
        }
    }
}

/// The canonical GLB (and glTF JSON) reader.
pub(crate) fn glb(data: &[u8]) {
    // A directory that does not exist: a `.gltf`'s relative buffer URIs resolve to nothing.
    let path = Path::new("/nonexistent-fame-fuzz/fuzz.glb");
    match io::read_glb_slice(data, path) {
        Ok(shape) => check_loaded(&shape),
        Err(e) => assert!(e.to_string().contains("fuzz.glb"), "{e}"),
    }
}

/// MJCF + STL: the XML, optionally a NUL and the STL bytes served for every mesh file.
pub(crate) fn mjcf(data: &[u8]) {
    let (xml, stl) = split(data);
    let path = Path::new("/nonexistent-fame-fuzz/fuzz.xml");
    let limits = Limits::default();
    let mut mesh = |file: &Path| match stl {
        Some(bytes) => Ok(bytes.to_vec()),
        None => Err(GeomError::io(
            file,
            std::io::Error::from(std::io::ErrorKind::NotFound),
        )),
    };
    match io::read_mjcf_slice(xml, path, &limits, &mut mesh) {
        Ok(import) => check_loaded(&import.shape),
        Err(e) => assert!(e.to_string().contains("fuzz.xml"), "{e}"),
    }
}

/// STL alone (binary and ASCII).
pub(crate) fn stl(data: &[u8]) {
    let path = Path::new("fuzz.stl");
    match io::parse_stl(data, path, &Limits::default()) {
        Ok(mesh) => {
            let n = mesh.vertices().len() as u32;
            assert!(mesh.triangles().iter().flatten().all(|&i| i < n));
            assert!(mesh.vertices().iter().all(|v| v.is_finite()));
        }
        Err(e) => assert!(e.to_string().contains("fuzz.stl"), "{e}"),
    }
}

/// OFF + seg: the OFF text, optionally a NUL and the seg file.
pub(crate) fn off(data: &[u8]) {
    let (off, seg) = split(data);
    let off_path = Path::new("fuzz.off");
    let seg_path = Path::new("fuzz.seg");
    match io::read_off_slice(
        off,
        off_path,
        seg.map(|s| (s, seg_path)),
        &Limits::default(),
    ) {
        Ok(shape) => check_loaded(&shape),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.off") || message.contains("fuzz.seg"),
                "{message}"
            );
        }
    }
}

/// `.pts` + seg: the point text, optionally a NUL and the seg file. An accepted point set
/// must be valid, with unit normals on every point, and contacts, thinning, its PLY points
/// and a GLB round trip must work on it.
pub(crate) fn pts(data: &[u8]) {
    let (pts, seg) = split(data);
    let pts_path = Path::new("fuzz.pts");
    let seg_path = Path::new("fuzz.seg");
    match io::read_pts_slice(
        pts,
        pts_path,
        seg.map(|s| (s, seg_path)),
        &Limits::default(),
    ) {
        Ok(mut shape) => {
            shape.validate().expect("a loaded point set is valid");
            assert!(shape.is_point_set());
            for part in &shape.parts {
                assert_eq!(part.samples.len(), part.mesh.vertices().len());
                for s in &part.samples {
                    assert!(s.position.is_finite());
                    assert!((s.normal.length() - 1.0).abs() < 1e-3, "{}", s.normal);
                }
            }
            fame_geom::add_detected_contacts(&mut shape, &fame_geom::ContactParams::default());
            shape.validate().expect("contacts on a point set are valid");
            let total: usize = shape.parts.iter().map(|p| p.samples.len()).sum();
            fame_geom::sample_surface(&mut shape, total / 2, 0);
            let kept: usize = shape.parts.iter().map(|p| p.samples.len()).sum();
            assert_eq!(kept, total / 2);
            assert_eq!(io::shape_points(&shape).len(), kept);
            check_loaded(&shape);
        }
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.pts") || message.contains("fuzz.seg"),
                "{message}"
            );
        }
    }
}

fn box_chair() -> &'static Shape {
    static SHAPE: OnceLock<Shape> = OnceLock::new();
    SHAPE.get_or_init(|| {
        let mut s = fame_geom::testutil::box_chair();
        fame_geom::sample_surface(&mut s, 400, 0);
        s
    })
}

/// The knowledge-base file: parse it, then score a fixture shape with it, as `fame evolve`
/// does with a model given by `--model`, and predict its patches as `fame import` does.
pub(crate) fn kb(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match fame_func::KnowledgeBase::from_json(text, Path::new("fuzz-kb.json")) {
        Ok(kb) => {
            let shape = box_chair();
            let all = |patches| fame_func::ScoreOptions {
                patches,
                categories: fame_func::Categories::All,
                leave_out_ancestors: true,
            };
            let _ = kb.scores(shape, &all(fame_func::Patches::Labels));
            let _ = kb.scores(shape, &all(fame_func::Patches::Predicted));
            let mut unlabelled = shape.clone();
            kb.predict_fields(&mut unlabelled);
            let _ = kb.scores(&unlabelled, &all(fame_func::Patches::Auto));
            if let Some(m) = kb.models.first() {
                let _ = kb.predict_part_labels(shape, m.category.as_str());
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz-kb.json"), "{e}"),
    }
}

/// A run folder with two fixture parents in `gen-000`, made once per process.
fn run_folder() -> &'static tempfile::TempDir {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let gen0 = dir.path().join("gen-000");
        std::fs::create_dir_all(&gen0).expect("gen-000");
        let chair = fame_geom::testutil::box_chair();
        let table = fame_geom::testutil::box_table();
        io::write_glb(&chair, &gen0.join("box_chair.glb")).expect("a fixture GLB");
        io::write_glb(&table, &gen0.join("box_table.glb")).expect("a fixture GLB");
        dir
    })
}

/// `run.json`: open a run folder holding the input as its `run.json`, then list its next
/// parents, as `fame evolve --resume` does. Not reentrant: the folder is shared.
pub(crate) fn run(data: &[u8]) {
    let dir = run_folder().path();
    // A plain write: the fsync of write_atomic would make this disk-bound.
    std::fs::write(dir.join("run.json"), data).expect("run.json written");
    match fame_evolve::run::Run::open(dir) {
        Ok(run) => {
            let _ = run.is_complete();
            let _ = run.next_parents();
        }
        Err(e) => assert!(e.to_string().contains("run.json"), "{e}"),
    }
}
