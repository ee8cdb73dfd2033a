//! Persistent runs: layout, resume, determinism.

use std::collections::BTreeSet;
use std::path::Path;

use fame_evolve::run::{RankingName, Run, RunConfig};
use fame_evolve::{BoxDiversity, TopK};
use fame_geom::{Label, Shape, testutil};

use crate::Margin;

pub(crate) fn parents() -> Vec<Shape> {
    let mut shapes = vec![
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ];
    for (i, shape) in shapes.iter_mut().enumerate() {
        fame_geom::sample_surface(shape, 300, i as u64);
    }
    shapes
}

pub(crate) fn config() -> RunConfig {
    RunConfig {
        seed: 17,
        generations: 3,
        user_labels: BTreeSet::new(),
        ranking: RankingName::Plausibility,
        max_offspring: 60,
        simplified: false,
        keep: 4,
        categories: Vec::new(),
        all_categories: false,
        space_filter: false,
        paper_filters: false,
    }
}

/// Every file of a run directory, relative path → bytes.
pub(crate) fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let relative = path
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                files.push((relative, std::fs::read(&path).unwrap()));
            }
        }
    }
    files.sort();
    files
}

fn full_run(dir: &Path) {
    let mut run = Run::create(dir, &parents(), config()).unwrap();
    run.run_to_end(&Margin, &BoxDiversity { fraction: 0.5 }, &mut TopK(3))
        .unwrap();
}

#[test]
fn a_run_writes_every_generation_with_lineage_and_scores() {
    let dir = tempfile::tempdir().unwrap();
    full_run(dir.path());
    let run = Run::open(dir.path()).unwrap();
    assert!(run.is_complete());
    assert_eq!(run.record().generations.len(), 3);
    for generation in &run.record().generations {
        assert!(!generation.offspring.is_empty());
        assert_eq!(generation.selected.len(), 3.min(generation.offspring.len()));
        for offspring in &generation.offspring {
            let shape = fame_geom::io::read_glb(&dir.path().join(&offspring.file)).unwrap();
            assert_eq!(shape.name, offspring.name);
        }
        let csv = std::fs::read_to_string(
            dir.path()
                .join(format!("gen-{:03}/scores.csv", generation.index)),
        )
        .unwrap();
        assert_eq!(csv.lines().count(), generation.offspring.len() + 1);
    }
    // Generation 2's parents are generation 1's selected offspring.
    let second = &run.record().generations[1];
    let first_names: BTreeSet<&str> = run.record().generations[0].offspring[..3]
        .iter()
        .map(|o| o.name.as_str())
        .collect();
    for offspring in &second.offspring {
        assert!(
            first_names.contains(offspring.target.as_str()),
            "{}",
            offspring.target
        );
    }
}

#[test]
fn resuming_an_interrupted_run_gives_the_same_bytes() {
    let reference = tempfile::tempdir().unwrap();
    full_run(reference.path());
    let expected = snapshot(reference.path());

    let dir = tempfile::tempdir().unwrap();
    let mut run = Run::create(dir.path(), &parents(), config()).unwrap();
    run.step(&Margin, &BoxDiversity { fraction: 0.5 }, &mut TopK(3))
        .unwrap();
    drop(run);
    // Simulate a kill in the middle of generation 2: some of its files written, a temporary
    // file left behind, run.json not yet updated.
    std::fs::create_dir_all(dir.path().join("gen-002")).unwrap();
    std::fs::copy(
        reference.path().join("gen-002/0000.glb"),
        dir.path().join("gen-002/0000.glb"),
    )
    .unwrap();
    std::fs::write(dir.path().join("gen-002/.0001.glb.tmp-999"), b"half").unwrap();
    let mut resumed = Run::open(dir.path()).unwrap();
    assert_eq!(resumed.record().generations.len(), 1);
    resumed
        .run_to_end(&Margin, &BoxDiversity { fraction: 0.5 }, &mut TopK(3))
        .unwrap();
    assert_eq!(snapshot(dir.path()), expected);
}

#[test]
fn runs_are_byte_identical_for_one_and_two_threads() {
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| full_run(one.path()));
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| full_run(two.path()));
    assert_eq!(snapshot(one.path()), snapshot(two.path()));
}

#[test]
fn a_run_refuses_a_non_empty_folder_and_a_bad_run_json() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mine.txt"), b"keep").unwrap();
    let err = Run::create(dir.path(), &parents(), config())
        .unwrap_err()
        .to_string();
    assert!(err.contains("not empty"), "{err}");
    assert_eq!(std::fs::read(dir.path().join("mine.txt")).unwrap(), b"keep");
    std::fs::write(dir.path().join("run.json"), b"{\"format\": 3}").unwrap();
    let err = Run::open(dir.path()).unwrap_err().to_string();
    assert!(err.contains("run.json"), "{err}");
}

#[test]
fn picked_parents_replace_the_selection_and_become_the_next_parents() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = Run::create(dir.path(), &parents(), config()).unwrap();
    let err = run.select_parents(&[0, 1]).unwrap_err().to_string();
    assert!(err.contains("no generation"), "{err}");
    run.step(&Margin, &BoxDiversity { fraction: 0.5 }, &mut TopK(3))
        .unwrap();
    let n = run.record().generations[0].offspring.len();
    assert!(n >= 3, "{n} offspring");
    for bad in [vec![0], vec![0, 0], vec![0, n]] {
        assert!(run.select_parents(&bad).is_err(), "{bad:?}");
    }
    assert_eq!(run.record().generations[0].selected, vec![0, 1, 2]);
    run.select_parents(&[2, 0]).unwrap();
    let reopened = Run::open(dir.path()).unwrap();
    assert_eq!(reopened.record().generations[0].selected, vec![2, 0]);
    let names: Vec<String> = reopened
        .next_parents()
        .unwrap()
        .into_iter()
        .map(|s| s.name)
        .collect();
    let offspring = &reopened.record().generations[0].offspring;
    assert_eq!(
        names,
        vec![offspring[2].name.clone(), offspring[0].name.clone()]
    );
}

#[test]
fn settings_change_from_the_next_generation_on_and_each_generation_records_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let diversity = BoxDiversity { fraction: 0.5 };
    let mut run = Run::create(dir.path(), &parents(), config()).unwrap();
    for _ in 0..2 {
        run.step(&Margin, &diversity, &mut TopK(3)).unwrap();
    }
    // The designer's move at generation 3: a label the next parents carry, but not every
    // offspring of generation 2 has.
    let present: BTreeSet<Label> = run
        .next_parents()
        .unwrap()
        .iter()
        .flat_map(|p| p.labels())
        .collect();
    let generation2 = &run.record().generations[1];
    let lacking = |label: &Label| {
        generation2.offspring.iter().any(|o| {
            !fame_geom::io::read_glb(&dir.path().join(&o.file))
                .unwrap()
                .labels()
                .contains(label)
        })
    };
    let label = present
        .iter()
        .find(|l| lacking(l))
        .cloned()
        .expect("a label some offspring of generation 2 lack");

    // Refused, leaving run.json as it was: a label no parent has, keep below 2, no crossovers.
    let before = std::fs::read(dir.path().join("run.json")).unwrap();
    let mut absent = run.record().config.settings();
    absent.user_labels = BTreeSet::from([Label::HANGING]);
    let err = run.set_settings(absent).unwrap_err().to_string();
    assert!(
        err.contains("user_labels") && err.contains("hanging") && err.contains("generation 3"),
        "{err}"
    );
    let mut bad = run.record().config.settings();
    bad.keep = 1;
    assert!(
        run.set_settings(bad)
            .unwrap_err()
            .to_string()
            .contains("keep")
    );
    let mut bad = run.record().config.settings();
    bad.max_offspring = 0;
    assert!(
        run.set_settings(bad)
            .unwrap_err()
            .to_string()
            .contains("max_offspring")
    );
    assert_eq!(std::fs::read(dir.path().join("run.json")).unwrap(), before);

    let mut settings = run.record().config.settings();
    settings.user_labels = BTreeSet::from([label.clone()]);
    settings.max_offspring = 40;
    run.set_settings(settings.clone()).unwrap();
    // Saved at once, so a served run or a later resume sees it.
    assert_eq!(
        Run::open(dir.path()).unwrap().record().config.settings(),
        settings
    );
    run.step(&Margin, &diversity, &mut TopK(3)).unwrap();

    let record = Run::open(dir.path()).unwrap().record().clone();
    for generation in &record.generations[..2] {
        let s = generation.settings.as_ref().expect("recorded settings");
        assert!(s.user_labels.is_empty());
        assert_eq!(s.max_offspring, 60);
    }
    let third = &record.generations[2];
    assert_eq!(third.settings.as_ref(), Some(&settings));
    assert!(third.counts.crossovers.generated <= 40);
    assert!(!third.offspring.is_empty());
    for offspring in &third.offspring {
        let shape = fame_geom::io::read_glb(&dir.path().join(&offspring.file)).unwrap();
        assert!(
            shape.labels().contains(&label),
            "{} lacks {label:?}",
            offspring.name
        );
    }

    // A run.json written before settings were recorded still opens.
    let mut value: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("run.json")).unwrap()).unwrap();
    for generation in value["generations"].as_array_mut().unwrap() {
        generation.as_object_mut().unwrap().remove("settings");
    }
    std::fs::write(dir.path().join("run.json"), value.to_string()).unwrap();
    let old = Run::open(dir.path()).unwrap();
    assert!(
        old.record()
            .generations
            .iter()
            .all(|g| g.settings.is_none())
    );
}

/// Scores as `Margin`, records the progress it sees, and cancels `control` after `cancel_after`
/// scores (never when `None`).
struct Watching<'c> {
    control: &'c fame_evolve::Control,
    seen: std::sync::Mutex<Vec<fame_evolve::Progress>>,
    cancel_after: Option<usize>,
}

impl fame_evolve::Fitness for Watching<'_> {
    fn score(
        &self,
        o: &fame_evolve::Offspring,
    ) -> Result<fame_evolve::Scores, fame_evolve::FitnessError> {
        let mut seen = self.seen.lock().unwrap();
        seen.push(self.control.progress());
        if self.cancel_after.is_some_and(|n| seen.len() >= n) {
            self.control.cancel();
        }
        fame_evolve::Fitness::score(&Margin, o)
    }
}

#[test]
fn a_watched_generation_reports_progress_and_a_cancelled_one_leaves_the_run_as_it_was() {
    use fame_evolve::{Control, EvolveError, Stage};
    let diversity = BoxDiversity { fraction: 0.5 };

    // Watched to the end: the same generation as unwatched, and the progress it reported.
    let (plain, watched) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let mut run = Run::create(plain.path(), &parents(), config()).unwrap();
    run.step(&Margin, &diversity, &mut TopK(3)).unwrap();
    let control = Control::new();
    let fitness = Watching {
        control: &control,
        seen: Default::default(),
        cancel_after: None,
    };
    let mut run = Run::create(watched.path(), &parents(), config()).unwrap();
    let record = run
        .step_with(&fitness, &diversity, &mut TopK(3), &control)
        .unwrap()
        .unwrap()
        .clone();
    assert_eq!(snapshot(plain.path()), snapshot(watched.path()));
    let seen = fitness.seen.into_inner().unwrap();
    assert_eq!(seen.len(), record.counts.kept_after_diversity);
    for p in &seen {
        assert_eq!(p.stage, Stage::Scoring);
        assert_eq!(p.total, record.counts.kept_after_diversity);
        assert!(p.done < p.total && !p.cancelled, "{p:?}");
    }
    let end = control.progress();
    assert_eq!(end.stage, Stage::Done);
    assert!(record.counts.crossovers.generated > 0);

    // Cancelled while scoring: the error, and not a file of the run changed.
    let before = snapshot(watched.path());
    let control = Control::new();
    let fitness = Watching {
        control: &control,
        seen: Default::default(),
        cancel_after: Some(2),
    };
    let err = run
        .step_with(&fitness, &diversity, &mut TopK(3), &control)
        .unwrap_err();
    assert!(matches!(err, EvolveError::Cancelled), "{err}");
    assert!(control.progress().cancelled);
    assert_eq!(snapshot(watched.path()), before);
    assert_eq!(
        Run::open(watched.path())
            .unwrap()
            .record()
            .generations
            .len(),
        1
    );

    // Cancelled before it starts: no crossover is made.
    let control = Control::new();
    control.cancel();
    let err = run
        .step_with(&Margin, &diversity, &mut TopK(3), &control)
        .unwrap_err();
    assert!(matches!(err, EvolveError::Cancelled), "{err}");
    assert_eq!(control.progress().done, 0);
    assert_eq!(snapshot(watched.path()), before);
    // The run goes on as if nothing had happened.
    run.step(&Margin, &diversity, &mut TopK(3)).unwrap();
    assert_eq!(run.record().generations.len(), 2);
}
