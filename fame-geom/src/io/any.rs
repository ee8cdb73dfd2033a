//! Reading a shape from any supported file, chosen by its extension.

use std::path::Path;

use crate::{GeomError, Result, Shape};

/// The file extensions [`read_any`] reads (lower case; matched case-insensitively).
pub const SUPPORTED_EXTENSIONS: [&str; 5] = ["glb", "gltf", "obj", "xml", "off"];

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
}

/// Reads a shape from `path` by its extension: `.glb` / `.gltf` ([`super::read_glb`]), `.obj`
/// with its JSON sidecar when there is one ([`super::read_obj`]), `.xml` IKEA MJCF with its STL
/// meshes ([`super::read_mjcf`]), `.off` with the `.seg` file beside it when there is one
/// ([`super::read_off`]). Every loader's limits apply ([`super::Limits::default`]). Any other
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
        }),
        Some("obj") => {
            let import = super::read_obj(path, None)?;
            let mut notes = import.report.warnings.clone();
            for group in &import.report.unlisted_groups {
                notes.push(format!(
                    "group {group:?} became an unlabelled part (name it in the sidecar)"
                ));
            }
            Ok(Loaded {
                shape: import.shape,
                notes,
            })
        }
        Some("xml") => {
            let import = super::read_mjcf(path)?;
            Ok(Loaded {
                notes: import.report.warnings.clone(),
                shape: import.shape,
            })
        }
        Some("off") => {
            let seg = path.with_extension("seg");
            let seg = seg.is_file().then_some(seg);
            Ok(Loaded {
                shape: super::read_off(path, seg.as_deref(), &super::Limits::default())?,
                notes: Vec::new(),
            })
        }
        _ => Err(GeomError::Parse {
            path: path.to_path_buf(),
            field: "(file name)".into(),
            message: "unknown file type (expected .glb, .gltf, .obj, .xml or .off)".into(),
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
