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
        !single.counts().capped && single.len() >= 10,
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
