//! A run's sharded generation on disk: each shard's fragment is a file of the run folder,
//! `shards/gen-NNN/KKK-of-NNN.json`, written to a temporary name and renamed; the merge reads
//! them all, checks that they are one complete split, records the generation and removes
//! them. The CLI (`fame evolve --shards N --shard K`, `fame merge`) and the Python package's
//! Ray driver share this layout, so fragments written by either merge with the other.
//!
//! A shard killed while it writes leaves at most a temporary file, which the merge ignores
//! and removes; running the shard again writes the same bytes (its seed is the
//! generation's), so a shard run twice is not duplicated.

use std::path::{Path, PathBuf};

use super::{GenerationRecord, Run, io_error};
use crate::error::{EvolveError, Result};
use crate::shard::{Fragment, Outcome, Shard};
use crate::traits::{Diversity, Fitness, ParentSelector};

/// The folder of a run that holds generation `index`'s fragments: `shards/gen-NNN`.
pub fn fragment_folder(run_dir: &Path, index: usize) -> PathBuf {
    run_dir.join("shards").join(format!("gen-{index:03}"))
}

/// The file name of the fragment of shard `shard` of `shards`: `KKK-of-NNN.json`.
pub fn fragment_file_name(shard: usize, shards: usize) -> String {
    format!("{shard:03}-of-{shards:03}.json")
}

/// What [`Run::write_shard`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrittenShard {
    /// The generation the shard belongs to.
    pub generation: usize,
    /// The shard (its range of crossovers).
    pub shard: Shard,
    /// The fragment file.
    pub path: PathBuf,
    /// Its size in bytes.
    pub bytes: usize,
    /// How many of its crossovers gave a valid offspring (before duplicates are removed,
    /// which happens when merging).
    pub valid: usize,
}

impl Run {
    /// Performs shard `shard` of `shards` of the next generation ([`Self::run_shard`]) and
    /// writes its fragment to [`fragment_folder`] atomically, leaving `run.json` alone. The
    /// fitness and diversity must be the ones the merge and a one-process step use.
    pub fn write_shard(
        &self,
        shards: usize,
        shard: usize,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
    ) -> Result<WrittenShard> {
        let fragment = self.shard_fragment(shards, shard, fitness, diversity)?;
        self.write_fragment(&fragment)
    }

    /// Performs shard `shard` of a split of the next generation into `shards`
    /// ([`Self::plan_shards`], [`Self::run_shard`]) and returns its fragment, writing nothing:
    /// for a worker that does not share the run folder, whose driver then calls
    /// [`Self::write_fragment`]. An error if `shard` is not below `shards`.
    pub fn shard_fragment(
        &self,
        shards: usize,
        shard: usize,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
    ) -> Result<Fragment> {
        let plan = self.plan_shards(shards)?;
        let Some(this) = plan.get(shard) else {
            return Err(EvolveError::Invalid {
                message: format!("shard: {shard} is not below the number of shards, {shards}"),
            });
        };
        self.run_shard(this, fitness, diversity)
    }

    /// Writes a fragment of the next generation, made elsewhere ([`Self::shard_fragment`] on a
    /// machine that does not share the run folder, sent back as JSON), where
    /// [`Self::write_shard`] would have written it: [`fragment_folder`], named by its shard,
    /// atomically. Whether it belongs to this generation is checked when merging (its
    /// fingerprint).
    pub fn write_fragment(&self, fragment: &Fragment) -> Result<WrittenShard> {
        let index = self.require_next()?.index;
        if fragment.shard.index >= fragment.shard.shards {
            return Err(EvolveError::Invalid {
                message: format!(
                    "shard: {} is not below the number of shards, {}",
                    fragment.shard.index, fragment.shard.shards
                ),
            });
        }
        let folder = fragment_folder(&self.dir, index);
        std::fs::create_dir_all(&folder).map_err(|e| io_error(&folder, e))?;
        let path = folder.join(fragment_file_name(
            fragment.shard.index,
            fragment.shard.shards,
        ));
        let bytes = serde_json::to_vec(fragment).map_err(|e| EvolveError::Invalid {
            message: format!("{}: serialising the fragment: {e}", path.display()),
        })?;
        fame_geom::io::write_atomic(&path, &bytes)?;
        let valid = fragment
            .outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Valid(_)))
            .count();
        Ok(WrittenShard {
            generation: index,
            shard: fragment.shard,
            path,
            bytes: bytes.len(),
            valid,
        })
    }

    /// The shards of a split into `shards` whose fragment file of the next generation is
    /// already written, ascending: what a driver restarted after a crash need not run again
    /// (the merge still checks every fragment).
    pub fn written_shards(&self, shards: usize) -> Result<Vec<usize>> {
        let index = self.require_next()?.index;
        let folder = fragment_folder(&self.dir, index);
        Ok((0..shards)
            .filter(|&k| folder.join(fragment_file_name(k, shards)).is_file())
            .collect())
    }

    /// Reads the fragments of the next generation: every `*.json` of its
    /// [`fragment_folder`], each named as the shard it holds, all of one split, none missing.
    /// Errors name the folder or the file.
    pub fn read_fragments(&self) -> Result<Vec<Fragment>> {
        let index = self.require_next()?.index;
        let folder = fragment_folder(&self.dir, index);
        let invalid = |message: String| EvolveError::Invalid { message };
        let mut files: Vec<PathBuf> = match std::fs::read_dir(&folder) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "json"))
                .filter(|p| {
                    !p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                })
                .collect(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(io_error(&folder, e)),
        };
        files.sort();
        if files.is_empty() {
            return Err(invalid(format!(
                "{}: no fragments of generation {index}",
                folder.display()
            )));
        }
        let mut fragments = Vec::with_capacity(files.len());
        for file in &files {
            let bytes = std::fs::read(file).map_err(|e| io_error(file, e))?;
            let fragment: Fragment = serde_json::from_slice(&bytes)
                .map_err(|e| invalid(format!("{}: not a fragment: {e}", file.display())))?;
            let expected = fragment_file_name(fragment.shard.index, fragment.shard.shards);
            if file.file_name().is_none_or(|n| *n != *expected) {
                return Err(invalid(format!(
                    "{}: shard: it holds shard {} of {}, which is {expected}",
                    file.display(),
                    fragment.shard.index,
                    fragment.shard.shards
                )));
            }
            fragments.push(fragment);
        }
        let shards = fragments[0].shard.shards;
        if let Some(other) = fragments.iter().find(|f| f.shard.shards != shards) {
            return Err(invalid(format!(
                "{}: fragments of two splits ({shards} and {} shards); remove one",
                folder.display(),
                other.shard.shards
            )));
        }
        let missing: Vec<String> = (0..shards)
            .filter(|k| !fragments.iter().any(|f| f.shard.index == *k))
            .map(|k| k.to_string())
            .collect();
        if !missing.is_empty() {
            return Err(invalid(format!(
                "{}: shards {} of {shards} are missing",
                folder.display(),
                missing.join(", ")
            )));
        }
        Ok(fragments)
    }

    /// Merges the fragments [`Self::write_shard`] wrote for the next generation
    /// ([`Self::read_fragments`], then [`Self::merge_fragments`]), records the generation
    /// and removes the fragments: the run is then byte-identical to one stepped in one
    /// process. Failing to remove the spent fragments is a warning, not an error (the
    /// generation is recorded, and a later merge reads the next generation's folder).
    pub fn merge_shards(
        &mut self,
        diversity: &dyn Diversity,
        selector: &mut dyn ParentSelector,
    ) -> Result<&GenerationRecord> {
        let index = self.require_next()?.index;
        let folder = fragment_folder(&self.dir, index);
        let fragments = self.read_fragments()?;
        self.merge_fragments(fragments, diversity, selector)
            .map_err(|e| EvolveError::Invalid {
                message: format!("{}: {e}", folder.display()),
            })?;
        if let Err(e) = std::fs::remove_dir_all(&folder) {
            tracing::warn!("{}: the merged fragments stay: {e}", folder.display());
        }
        let _ = std::fs::remove_dir(self.dir.join("shards"));
        self.record
            .generations
            .last()
            .ok_or_else(|| EvolveError::Invalid {
                message: "the merge recorded no generation".into(),
            })
    }
}
