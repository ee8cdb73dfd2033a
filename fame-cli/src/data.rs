//! Locating the shipped data folder and reading populations from it.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use fame_geom::Shape;

/// The shipped data folder: `library/`, `populations/`, `annotations/`, `LICENSES/`.
pub(crate) struct DataDir {
    root: PathBuf,
}

impl DataDir {
    /// `explicit`, else `$FAME_DATA`, else `./data`, else the folder beside the sources.
    pub(crate) fn locate(explicit: Option<&Path>) -> DataDir {
        if let Some(dir) = explicit {
            return DataDir {
                root: dir.to_path_buf(),
            };
        }
        if let Some(dir) = std::env::var_os("FAME_DATA") {
            return DataDir {
                root: PathBuf::from(dir),
            };
        }
        let local = PathBuf::from("data");
        if local.join("library").is_dir() {
            return DataDir { root: local };
        }
        DataDir {
            root: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../data")),
        }
    }

    /// The folder.
    pub(crate) fn root(&self) -> &Path {
        &self.root
    }

    /// The path of library shape `name`: `library/<category>/<name>.glb`, found by search.
    pub(crate) fn library_shape(&self, name: &str) -> anyhow::Result<PathBuf> {
        let library = self.root.join("library");
        let entries = std::fs::read_dir(&library)
            .with_context(|| format!("{}: cannot list the shape library", library.display()))?;
        let mut dirs: Vec<PathBuf> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.is_dir())
            .collect();
        dirs.sort();
        for dir in dirs {
            let candidate = dir.join(format!("{name}.glb"));
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
        bail!(
            "{}: no shape named {name:?} in the library",
            library.display()
        )
    }

    /// Reads population `name` (`populations/<name>.json`): its shapes, loaded.
    pub(crate) fn population(&self, name: &str) -> anyhow::Result<Vec<Shape>> {
        self.population_file(&self.root.join("populations").join(format!("{name}.json")))
    }

    /// Reads a population file: `{"shapes": [library names]}`.
    pub(crate) fn population_file(&self, path: &Path) -> anyhow::Result<Vec<Shape>> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read the population", path.display()))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?;
        let Some(names) = value.get("shapes").and_then(|s| s.as_array()) else {
            bail!(
                "{}: shapes: missing, or not a list of names",
                path.display()
            );
        };
        let mut shapes = Vec::with_capacity(names.len());
        for (i, entry) in names.iter().enumerate() {
            let Some(shape_name) = entry.as_str() else {
                bail!("{}: shapes[{i}]: not a string", path.display());
            };
            let file = self
                .library_shape(shape_name)
                .with_context(|| format!("{}: shapes[{i}]", path.display()))?;
            shapes.push(fame_geom::io::read_glb(&file)?);
        }
        if shapes.len() < 2 {
            bail!(
                "{}: shapes: a population needs at least two shapes, found {}",
                path.display(),
                shapes.len()
            );
        }
        Ok(shapes)
    }
}
