//! `run.json`: open a run folder holding the fuzzed `run.json`, then list its next parents,
//! as `fame evolve --resume` does.
#![no_main]

use std::sync::OnceLock;

use fame_evolve::run::Run;
use libfuzzer_sys::fuzz_target;

fn folder() -> &'static tempfile::TempDir {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let gen0 = dir.path().join("gen-000");
        std::fs::create_dir_all(&gen0).unwrap();
        let chair = fame_geom::testutil::box_chair();
        let table = fame_geom::testutil::box_table();
        fame_geom::io::write_glb(&chair, &gen0.join("box_chair.glb")).unwrap();
        fame_geom::io::write_glb(&table, &gen0.join("box_table.glb")).unwrap();
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    let dir = folder().path();
    // A plain write: the fsync of write_atomic would make this target disk-bound.
    std::fs::write(dir.join("run.json"), data).unwrap();
    match Run::open(dir) {
        Ok(run) => {
            let _ = run.is_complete();
            let _ = run.next_parents();
        }
        Err(e) => assert!(e.to_string().contains("run.json"), "{e}"),
    }
});
