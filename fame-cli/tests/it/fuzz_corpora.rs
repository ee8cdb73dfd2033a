//! Replays the committed fuzz corpora (`fuzz/corpus/<target>`) through the same checks the
//! cargo-fuzz targets make (`fuzz/fuzz_targets/checks.rs`), without libFuzzer, so that every
//! test run and CI catch a regression on an input fuzzing once found interesting.

use std::path::Path;

#[path = "../../../fuzz/fuzz_targets/checks.rs"]
mod checks;

/// Runs `check` on every file of `fuzz/corpus/<target>` and fails naming each file whose
/// check panicked.
fn replay(target: &str, check: fn(&[u8])) {
    let dir = crate::root().join("fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("a corpus entry").path())
        .collect();
    files.sort();
    assert!(
        files.len() >= 100,
        "{}: {} inputs, the committed corpus has hundreds",
        dir.display(),
        files.len()
    );
    let failed: Vec<String> = files
        .iter()
        .filter(|file| {
            let data = std::fs::read(file).expect("a corpus file");
            std::panic::catch_unwind(|| check(&data)).is_err()
        })
        .map(|file| file_name(file))
        .collect();
    assert!(
        failed.is_empty(),
        "{target}: {} of {} corpus inputs fail their check (replay one with \
         `fuzz/run.sh replay {target}`): {}",
        failed.len(),
        files.len(),
        failed.join(", ")
    );
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[test]
fn obj_corpus_replays() {
    replay("obj", checks::obj);
}

#[test]
fn glb_corpus_replays() {
    replay("glb", checks::glb);
}

#[test]
fn mjcf_corpus_replays() {
    replay("mjcf", checks::mjcf);
}

#[test]
fn stl_corpus_replays() {
    replay("stl", checks::stl);
}

#[test]
fn off_corpus_replays() {
    replay("off", checks::off);
}

#[test]
fn pts_corpus_replays() {
    replay("pts", checks::pts);
}

#[test]
fn kb_corpus_replays() {
    replay("kb", checks::kb);
}

#[test]
fn run_json_corpus_replays() {
    replay("run", checks::run);
}
