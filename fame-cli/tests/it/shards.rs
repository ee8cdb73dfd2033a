//! `fame evolve --shards N --shard K` and `fame merge`: a run whose generations are made by
//! shards, in any order, and merged is byte-identical to one evolved in one process; bad
//! shard flags and incomplete fragments are refused with one line naming what is wrong.

use crate::crash::snapshot;
use crate::fame;

const SETTINGS: &[&str] = &[
    "--simplified",
    "--paper-filters",
    "--max-offspring",
    "40",
    "--seed",
    "3",
];

#[test]
fn a_run_made_by_shards_and_merged_equals_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let sharded = dir.path().join("sharded");
    let (one_s, sharded_s) = (one.to_str().unwrap(), sharded.to_str().unwrap());
    let mut args = vec![
        "evolve",
        "mixed4",
        "-o",
        one_s,
        "--generations",
        "2",
        "--no-gallery",
    ];
    args.extend(SETTINGS);
    let (code, _, err) = fame(&args);
    assert_eq!(code, 0, "{err}");
    // The sharded run is created with no generation, then each generation is three shards,
    // run out of order, and a merge.
    let mut args = vec![
        "evolve",
        "mixed4",
        "-o",
        sharded_s,
        "--generations",
        "0",
        "--no-gallery",
    ];
    args.extend(SETTINGS);
    let (code, _, err) = fame(&args);
    assert_eq!(code, 0, "{err}");
    for generation in 1..=2 {
        let before = std::fs::read(sharded.join("run.json")).unwrap();
        for shard in ["2", "0", "1"] {
            let (code, out, err) = fame(&[
                "--json", "evolve", "--resume", sharded_s, "--shards", "3", "--shard", shard,
            ]);
            assert_eq!(code, 0, "{err}");
            let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert_eq!(summary["generation"], generation, "{summary}");
            assert!(summary["bytes"].as_u64().unwrap() > 0, "{summary}");
        }
        assert_eq!(
            std::fs::read(sharded.join("run.json")).unwrap(),
            before,
            "a shard leaves run.json alone"
        );
        let (code, out, err) = fame(&["merge", sharded_s, "--no-gallery"]);
        assert_eq!(code, 0, "{err}");
        assert!(
            out.contains(&format!("generation {generation} merged")),
            "{out}"
        );
        assert!(
            !sharded.join("shards").exists(),
            "the fragments are removed"
        );
    }
    assert_eq!(snapshot(&one), snapshot(&sharded), "the two run folders");
}

#[test]
fn bad_shard_flags_and_missing_fragments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let mut args = vec![
        "evolve",
        "mixed4",
        "-o",
        run_s,
        "--generations",
        "0",
        "--no-gallery",
    ];
    args.extend(SETTINGS);
    assert_eq!(fame(&args).0, 0);
    let (code, _, err) = fame(&["merge", run_s]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no fragments of generation 1"), "{err}");
    let (code, _, err) = fame(&["evolve", "--resume", run_s, "--shards", "3", "--shard", "3"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--shard: 3 is not below --shards 3"), "{err}");
    let (code, _, err) = fame(&[
        "evolve", "--resume", run_s, "--shards", "2", "--shard", "0", "--labels", "rolling",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--labels: a shard runs the next generation"),
        "{err}"
    );
    let (code, _, err) = fame(&[
        "evolve", "mixed4", "-o", run_s, "--shards", "2", "--shard", "0",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--shards: shards run the next generation of an existing run"),
        "{err}"
    );
    let (code, _, err) = fame(&["evolve", "--resume", run_s, "--shard", "0"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--shard: give the number of shards"), "{err}");
    assert_eq!(
        fame(&["evolve", "--resume", run_s, "--shards", "3", "--shard", "1"]).0,
        0
    );
    let (code, _, err) = fame(&["merge", run_s, "--no-gallery"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("shards 0, 2 of 3 are missing"), "{err}");
    // A fragment renamed to another shard's name, or damaged, is named.
    let folder = run.join("shards/gen-001");
    std::fs::rename(
        folder.join("001-of-003.json"),
        folder.join("000-of-003.json"),
    )
    .unwrap();
    let (code, _, err) = fame(&["merge", run_s, "--no-gallery"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("000-of-003.json: shard: it holds shard 1 of 3"),
        "{err}"
    );
    std::fs::write(folder.join("000-of-003.json"), b"{\"format\": 3}").unwrap();
    let (code, _, err) = fame(&["merge", run_s, "--no-gallery"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("000-of-003.json: not a fragment"), "{err}");
}
