//! Sharded generations: fragments of any sharding, sent as JSON, merge into the generation
//! of one process, and a run merged from shards is byte-identical to one stepped.

use fame_evolve::run::Run;
use fame_evolve::{
    BoxDiversity, CompactGeneration, Diversity, EvolveConfig, Fragment, LfdDiversity, TopK,
    evolve_compact, merge_fragments, plan_shards, run_shard,
};
use fame_geom::Shape;

use crate::Margin;

/// Every shard's fragment, each through JSON as it would travel.
fn fragments(
    parents: &[Shape],
    config: &EvolveConfig,
    diversity: &dyn Diversity,
    seed: u64,
    shards: usize,
) -> Vec<Fragment> {
    plan_shards(parents, config, seed, shards)
        .unwrap()
        .iter()
        .map(|shard| {
            let fragment = run_shard(parents, config, &Margin, diversity, seed, shard).unwrap();
            let json = serde_json::to_string(&fragment).unwrap();
            let back: Fragment = serde_json::from_str(&json).unwrap();
            assert_eq!(back, fragment, "shard {shard:?} through JSON");
            back
        })
        .collect()
}

fn assert_same(merged: &CompactGeneration<'_>, single: &CompactGeneration<'_>, what: &str) {
    assert_eq!(merged.counts(), single.counts(), "{what}");
    assert_eq!(merged.rejected(), single.rejected(), "{what}");
    assert_eq!(merged.ranked(), single.ranked(), "{what}");
    for rank in [0, merged.len().saturating_sub(1)] {
        if rank < merged.len() {
            assert_eq!(
                merged.offspring(rank).unwrap(),
                single.offspring(rank).unwrap(),
                "{what}, rank {rank}"
            );
        }
    }
}

#[test]
fn merged_fragments_of_any_sharding_equal_one_process() {
    let parents = crate::generation::mixed4();
    let config = EvolveConfig::default();
    let seed = 11;
    let boxes = BoxDiversity { fraction: 0.5 };
    let single = evolve_compact(&parents, &config, &Margin, &boxes, seed).unwrap();
    assert!(
        !single.counts().capped && single.len() >= 5 && !single.rejected().is_empty(),
        "{:?}",
        single.counts()
    );
    let total = single.counts().generated;
    // One shard, a few, one more than the crossovers (empty shards), in shuffled order.
    for shards in [1, 2, 7, total + 1] {
        let mut parts = fragments(&parents, &config, &boxes, seed, shards);
        parts.reverse();
        let merged = merge_fragments(&parents, &config, &boxes, seed, parts).unwrap();
        assert_same(&merged, &single, &format!("{shards} shards"));
    }
    // The paper's LFD selection, on a capped generation, with labels required.
    let config = EvolveConfig {
        max_offspring: 60,
        user_labels: [fame_geom::Label::ROLLING].into(),
        ..EvolveConfig::default()
    };
    let lfd = LfdDiversity::default();
    let single = evolve_compact(&parents, &config, &Margin, &lfd, seed).unwrap();
    let merged = merge_fragments(
        &parents,
        &config,
        &lfd,
        seed,
        fragments(&parents, &config, &lfd, seed, 3),
    )
    .unwrap();
    assert_same(&merged, &single, "LFD, 3 shards");
}

#[test]
fn fragments_that_do_not_make_the_generation_are_refused() {
    let parents = crate::generation::mixed4();
    let config = EvolveConfig {
        max_offspring: 30,
        ..EvolveConfig::default()
    };
    let boxes = BoxDiversity { fraction: 0.5 };
    let parts = fragments(&parents, &config, &boxes, 3, 3);
    let merge = |parts: Vec<Fragment>| {
        merge_fragments(&parents, &config, &boxes, 3, parts)
            .map(|g| g.len())
            .unwrap_err()
            .to_string()
    };
    let missing = merge(parts[..2].to_vec());
    assert!(missing.contains("are in no fragment"), "{missing}");
    let twice = merge(vec![
        parts[0].clone(),
        parts[0].clone(),
        parts[1].clone(),
        parts[2].clone(),
    ]);
    assert!(
        twice.contains("shard 0 of 3") && twice.contains("overlaps"),
        "{twice}"
    );
    let other_seed = fragments(&parents, &config, &boxes, 4, 3);
    let foreign = merge(vec![
        parts[0].clone(),
        other_seed[1].clone(),
        parts[2].clone(),
    ]);
    assert!(
        foreign.contains("shard 1 of 3") && foreign.contains("fingerprint"),
        "{foreign}"
    );
    let mut old = parts.clone();
    old[2].format = "fame-fragment/0".to_owned();
    let format = merge(old);
    assert!(
        format.contains("shard 2 of 3") && format.contains("format"),
        "{format}"
    );
    let mut short = parts.clone();
    short[1].outcomes.pop();
    let outcomes = merge(short);
    assert!(outcomes.contains("outcomes"), "{outcomes}");
    // A shard of another split of the generation is not one of this generation's shards.
    let mut moved = parts[0].clone();
    moved.shard.end += 1;
    let err = run_shard(&parents, &config, &Margin, &boxes, 3, &moved.shard).unwrap_err();
    assert!(err.to_string().contains("split so give"), "{err}");
    assert!(plan_shards(&parents, &config, 3, 0).is_err());
}

#[test]
fn a_run_merged_from_shards_is_byte_identical_to_one_stepped() {
    let dir = tempfile::tempdir().unwrap();
    let (one, sharded) = (dir.path().join("one"), dir.path().join("sharded"));
    let diversity = BoxDiversity { fraction: 0.6 };
    let mut run = Run::create(&one, &crate::run::parents(), crate::run::config()).unwrap();
    run.run_to_end(&Margin, &diversity, &mut TopK(4)).unwrap();
    let mut run = Run::create(&sharded, &crate::run::parents(), crate::run::config()).unwrap();
    let mut generations = 0;
    while run.next_index().is_some() {
        let fragments: Vec<Fragment> = run
            .plan_shards(3)
            .unwrap()
            .iter()
            .map(|shard| {
                let json = serde_json::to_vec(&run.run_shard(shard, &Margin, &diversity).unwrap())
                    .unwrap();
                serde_json::from_slice(&json).unwrap()
            })
            .collect();
        run.merge_fragments(fragments, &diversity, &mut TopK(4))
            .unwrap();
        generations += 1;
    }
    assert_eq!(generations, 3);
    assert!(
        run.plan_shards(2).is_err(),
        "a complete run has no next generation"
    );
    assert_eq!(
        crate::run::snapshot(&one),
        crate::run::snapshot(&sharded),
        "the two run folders"
    );
}

#[test]
fn fragments_written_in_the_run_folder_merge_into_the_stepped_run() {
    let dir = tempfile::tempdir().unwrap();
    let (one, sharded) = (dir.path().join("one"), dir.path().join("sharded"));
    let diversity = BoxDiversity { fraction: 0.6 };
    let mut run = Run::create(&one, &crate::run::parents(), crate::run::config()).unwrap();
    run.run_to_end(&Margin, &diversity, &mut TopK(4)).unwrap();
    let mut run = Run::create(&sharded, &crate::run::parents(), crate::run::config()).unwrap();
    let err = run.merge_shards(&diversity, &mut TopK(4)).unwrap_err();
    assert!(
        err.to_string().contains("no fragments of generation 1"),
        "{err}"
    );
    while let Some(index) = run.next_index() {
        let folder = fame_evolve::run::fragment_folder(&sharded, index);
        // Out of order, one at a time; each reported as written.
        for (n, k) in [2, 0, 1].into_iter().enumerate() {
            let written = if k == 0 {
                // A fragment made elsewhere and sent back as JSON, written by the driver.
                let fragment = run.shard_fragment(3, 0, &Margin, &diversity).unwrap();
                let shard = run.plan_shards(3).unwrap()[0];
                assert_eq!(
                    serde_json::to_vec(&fragment).unwrap(),
                    serde_json::to_vec(&run.run_shard(&shard, &Margin, &diversity).unwrap())
                        .unwrap(),
                    "shard_fragment is run_shard of the planned shard"
                );
                let json = serde_json::to_vec(&fragment).unwrap();
                run.write_fragment(&serde_json::from_slice(&json).unwrap())
                    .unwrap()
            } else {
                run.write_shard(3, k, &Margin, &diversity).unwrap()
            };
            assert_eq!(written.generation, index);
            assert_eq!(written.shard.index, k);
            assert_eq!(
                written.path,
                folder.join(fame_evolve::run::fragment_file_name(k, 3))
            );
            assert_eq!(
                std::fs::metadata(&written.path).unwrap().len() as usize,
                written.bytes
            );
            assert_eq!(run.written_shards(3).unwrap().len(), n + 1);
            if n == 1 {
                let err = run.merge_shards(&diversity, &mut TopK(4)).unwrap_err();
                assert!(
                    err.to_string().contains("shards 1 of 3 are missing"),
                    "{err}"
                );
            }
        }
        // What a task killed while writing leaves: a temporary, ignored and removed.
        std::fs::write(folder.join(".001-of-003.json.tmp-1"), b"half").unwrap();
        let recorded = run.merge_shards(&diversity, &mut TopK(4)).unwrap();
        assert_eq!(recorded.index, index);
        assert!(!folder.exists(), "the merge removes the spent fragments");
    }
    assert!(!sharded.join("shards").exists());
    assert!(run.write_shard(3, 0, &Margin, &diversity).is_err());
    assert_eq!(
        crate::run::snapshot(&one),
        crate::run::snapshot(&sharded),
        "the two run folders"
    );
}

#[test]
fn a_fragment_in_the_wrong_file_or_a_second_split_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let diversity = BoxDiversity { fraction: 0.6 };
    let mut run = Run::create(dir.path(), &crate::run::parents(), crate::run::config()).unwrap();
    let first = run.write_shard(2, 0, &Margin, &diversity).unwrap();
    let second = run.write_shard(2, 1, &Margin, &diversity).unwrap();
    std::fs::rename(&first.path, first.path.with_file_name("tmp")).unwrap();
    std::fs::rename(&second.path, &first.path).unwrap();
    std::fs::rename(first.path.with_file_name("tmp"), &second.path).unwrap();
    let err = run.read_fragments().unwrap_err().to_string();
    assert!(
        err.contains("000-of-002.json: shard: it holds shard 1 of 2"),
        "{err}"
    );
    std::fs::remove_file(&first.path).unwrap();
    std::fs::remove_file(&second.path).unwrap();
    run.write_shard(2, 0, &Margin, &diversity).unwrap();
    run.write_shard(2, 1, &Margin, &diversity).unwrap();
    run.write_shard(3, 2, &Margin, &diversity).unwrap();
    let err = run
        .merge_shards(&diversity, &mut TopK(4))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("fragments of two splits (2 and 3 shards)"),
        "{err}"
    );
    let err = run
        .write_shard(2, 2, &Margin, &diversity)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("shard: 2 is not below the number of shards, 2"),
        "{err}"
    );
    let err = run
        .shard_fragment(2, 5, &Margin, &diversity)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("shard: 5 is not below the number of shards, 2"),
        "{err}"
    );
}
