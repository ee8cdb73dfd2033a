//! Crash-safe writing and bounded reading, shared by every loader and writer.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{GeomError, Result};

/// Resource limits that loaders enforce before allocating, so that a hostile or broken file
/// gives an error instead of exhausting memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The largest file a loader reads, in bytes (default 512 MiB).
    pub max_file_bytes: u64,
    /// The most triangles in one shape (default 5 million).
    pub max_triangles: u64,
    /// The most vertices in one shape (default 10 million).
    pub max_vertices: u64,
    /// The most parts in one shape (default 4096).
    pub max_parts: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_file_bytes: 512 << 20,
            max_triangles: 5_000_000,
            max_vertices: 10_000_000,
            max_parts: 4096,
        }
    }
}

impl Limits {
    /// Checks `actual` against `limit`, naming `path` and `field` in the error.
    pub fn check(path: &Path, field: &str, actual: u64, limit: u64) -> Result<()> {
        if actual > limit {
            return Err(GeomError::Limit {
                path: path.to_path_buf(),
                field: field.to_owned(),
                limit,
                actual,
            });
        }
        Ok(())
    }

    /// Checks a file's size in bytes against [`Limits::max_file_bytes`], naming `path`.
    pub(crate) fn check_file_size(&self, path: &Path, bytes: u64) -> Result<()> {
        Self::check(path, "file size in bytes", bytes, self.max_file_bytes)
    }
}

/// The in-memory file `bytes` as UTF-8 text, refusing it past `limits.max_file_bytes` or when it
/// is not UTF-8; `format` names the file kind in the message ("MJCF", "OFF").
pub(crate) fn limited_text<'a>(
    bytes: &'a [u8],
    path: &Path,
    limits: &Limits,
    format: &str,
) -> Result<&'a str> {
    limits.check_file_size(path, bytes.len() as u64)?;
    std::str::from_utf8(bytes)
        .map_err(|e| GeomError::parse(path, "text", format!("{format} file is not UTF-8: {e}")))
}

/// Reads a whole file, refusing files larger than `limits.max_file_bytes`.
pub fn read_file_limited(path: &Path, limits: &Limits) -> Result<Vec<u8>> {
    let metadata = std::fs::metadata(path).map_err(|e| GeomError::io(path, e))?;
    if metadata.is_dir() {
        return Err(GeomError::parse(
            path,
            "path",
            "is a directory, expected a file",
        ));
    }
    limits.check_file_size(path, metadata.len())?;
    // The size on disk is only a hint (a device, a pipe or a growing file reports another
    // one), so the read itself stops one byte past the limit as well.
    let file = std::fs::File::open(path).map_err(|e| GeomError::io(path, e))?;
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(limits.max_file_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| GeomError::io(path, e))?;
    limits.check_file_size(path, bytes.len() as u64)?;
    Ok(bytes)
}

/// Writes `bytes` to `path` crash-safely: the data goes to a temporary file in the same
/// folder, is flushed to disk, and is then renamed over `path`. Readers see either the old
/// file or the new one, never a partial one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| GeomError::parse(path, "path", "has no file name"))?
        .to_string_lossy()
        .into_owned();
    let temp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&temp);
        return Err(GeomError::io(path, e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[cfg(unix)]
    #[test]
    fn limited_read_stops_when_the_size_on_disk_lies() {
        // A device reports size 0 and never ends.
        let limits = Limits {
            max_file_bytes: 1000,
            ..Limits::default()
        };
        let err = read_file_limited(Path::new("/dev/zero"), &limits)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("/dev/zero") && err.contains("exceeds"),
            "{err}"
        );
    }

    #[test]
    fn limited_read_refuses_large_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.bin");
        std::fs::write(&path, vec![0u8; 100]).unwrap();
        let limits = Limits {
            max_file_bytes: 10,
            ..Limits::default()
        };
        let err = read_file_limited(&path, &limits).unwrap_err().to_string();
        assert!(err.contains("big.bin") && err.contains("exceeds"), "{err}");
    }
}
