//! The experiment's data on the shipped library: the split keeps every test chair, and every
//! hybrid made from one, out of training.

use std::path::Path;

use fame_augment::experiment::{
    ExperimentConfig, RankingModel, check_split, load_library, prepare,
};
use fame_augment::{Cloud, POINTS, Task};

#[test]
fn chair_hybrids_come_from_training_chairs_only() {
    let chairs =
        load_library(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library/chair")).unwrap();
    let config = ExperimentConfig {
        hybrids: Some(12),
        max_crossovers: 120,
        ranking_model: RankingModel::Default,
        partial_copies: 2,
        ..ExperimentConfig::default()
    };
    let mut lines = Vec::new();
    let data = prepare(Task::Chair, &chairs, &config, &mut |l| lines.push(l)).unwrap();
    assert!(!lines.is_empty());
    assert_eq!(data.train_names.len() + data.test_names.len(), chairs.len());
    assert_eq!(
        data.test_names.len(),
        (0.3 * chairs.len() as f64).round() as usize
    );
    assert!(!data.hybrids.is_empty() && data.hybrids.len() <= 12);
    assert_eq!(data.hybrid_clouds.len(), data.hybrids.len());
    assert_eq!(data.jitter_clouds.len(), data.hybrids.len());
    assert_eq!(data.test_partial.len(), 2 * data.test_names.len());
    for cloud in data
        .train
        .iter()
        .chain(&data.hybrid_clouds)
        .chain(&data.test_whole)
    {
        assert_eq!(cloud.positions.len(), POINTS, "{}", cloud.name);
    }
    // Every hybrid is made of training chairs, and at least one mixes two of them.
    for h in &data.hybrids {
        assert!(
            h.origins.iter().all(|o| data.train_names.contains(o)),
            "{h:?}"
        );
        assert!(
            !h.origins.iter().any(|o| data.test_names.contains(o)),
            "{h:?}"
        );
    }
    assert!(data.hybrids.iter().any(|h| h.origins.len() >= 2));
    // Partial test shapes come from test chairs only.
    for cloud in &data.test_partial {
        assert!(
            cloud.origins.iter().all(|o| data.test_names.contains(o)),
            "{}",
            cloud.name
        );
    }
    // The check refuses a training set with a test chair's hybrid in it.
    let mut leaking: Vec<Cloud> = data.hybrid_clouds.clone();
    leaking[0].origins.insert(data.test_names[0].clone());
    let error = check_split(&data.train_names, &data.test_names, &leaking)
        .unwrap_err()
        .to_string();
    assert!(error.contains(&data.test_names[0]), "{error}");
    // Real chairs label most of their points with the four classes, not "other".
    let other = Task::Chair.classes().len() as u8 - 1;
    let points: usize = data.train.iter().map(|c| c.classes.len()).sum();
    let others: usize = data
        .train
        .iter()
        .flat_map(|c| &c.classes)
        .filter(|&&k| k == other)
        .count();
    assert!(
        (others as f64) < 0.05 * points as f64,
        "{others} of {points}"
    );
}
