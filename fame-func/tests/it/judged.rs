//! The shipped judged set (`data/judged`) and library against the whole-shape plausibility
//! and `fame check`: floors under the figures the targets name, measured on the test
//! split (nothing was fitted on it) with the shipped knowledge base.

use std::path::Path;

use fame_func::judged::{JudgedShape, Scored, Split};
use fame_func::{KnowledgeBase, check};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// Each shape of `judged` scored by `kb` ([`KnowledgeBase::score`]), on two threads.
fn score(kb: &KnowledgeBase, judged: &[JudgedShape]) -> Vec<Scored> {
    let work = |j: &JudgedShape| {
        let shape = fame_func::load(&j.path).unwrap_or_else(|e| panic!("{e}"));
        let v = kb.score(&shape).unwrap_or_else(|e| panic!("{}: {e}", j.id));
        Scored {
            plausibility: v.plausibility,
            paper: v.paper,
            multi_functionality: v.multi_functionality as f64,
            passes: v.check.passed(),
        }
    };
    let half = judged.len().div_ceil(2);
    std::thread::scope(|s| {
        let a = s.spawn(|| judged[..half].iter().map(work).collect::<Vec<_>>());
        let b = judged[half..].iter().map(work).collect::<Vec<_>>();
        let mut out = a.join().expect("a scoring thread panicked");
        out.extend(b);
        out
    })
}

fn read(split: Split) -> Vec<JudgedShape> {
    fame_func::judged::read(&root().join("data/judged"))
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .filter(|j| j.split == split)
        .collect()
}

/// The figures of the test split: ranking against people, calibration, what `fame check`
/// rejects, and per run the plausible share and the top 12 (see `data/judged/README.md`).
/// Each floor sits just under the value measured when it was set; a change that makes a
/// figure worse fails here.
#[test]
fn the_judged_test_split_keeps_its_figures() {
    let kb = KnowledgeBase::default_model().unwrap();
    assert!(
        kb.calibration.is_some(),
        "the shipped knowledge base is calibrated"
    );
    let judged = read(Split::Test);
    assert!(judged.len() >= 200, "{} test shapes", judged.len());
    let scored = score(&kb, &judged);
    let f = fame_func::judged::figures(&judged, &scored);
    eprintln!(
        "test split: AUC {:.3} ({:.3} without tables; paper {:.3}/{:.3}), rho {:.3}, ECE {:.3}, \
         multi-functionality AUC {:.3}, check rejects {:.2} of implausible and {:.2} of \
         plausible, implausible median {:.3}",
        f.auc,
        f.auc_without_tables,
        f.paper_auc,
        f.paper_auc_without_tables,
        f.spearman,
        f.ece,
        f.multi_functionality_auc,
        f.check_rejects_implausible,
        f.check_rejects_plausible,
        f.median_implausible
    );
    assert!(f.auc >= 0.86, "ranking AUC {:.3}", f.auc);
    assert!(f.auc_without_tables >= 0.79, "{:.3}", f.auc_without_tables);
    // The paper's rule is at chance on the same shapes: the new ranking wins.
    assert!(
        f.auc > f.paper_auc + 0.3,
        "{:.3} against {:.3}",
        f.auc,
        f.paper_auc
    );
    assert!(f.spearman >= 0.56, "rho {:.3}", f.spearman);
    assert!(f.ece <= 0.14, "ECE {:.3}", f.ece);
    assert!(f.median_implausible <= 0.32, "{:.3}", f.median_implausible);
    assert!(
        f.multi_functionality_auc >= 0.5,
        "{:.3}",
        f.multi_functionality_auc
    );
    // Most of the test split passed the new filters in its run; of what did not, the
    // implausible are caught far more often than the plausible.
    assert!(
        f.check_rejects_implausible >= 0.5,
        "{:.3}",
        f.check_rejects_implausible
    );
    assert!(
        f.check_rejects_plausible <= 0.18,
        "{:.3}",
        f.check_rejects_plausible
    );
    let run = |name: &str| {
        f.runs
            .iter()
            .find(|r| r.run == name)
            .unwrap_or_else(|| panic!("no run {name}"))
    };
    for (name, share, top12) in [
        ("r3:augment16:sitting+leaning:g1", 0.45, 8.0),
        ("r3:augment_tables15:placement:g1", 0.75, 10.5),
        ("r3:mixed4::g1", 0.55, 3.0),
        ("r3:mixed4::g2", 0.55, 2.5),
    ] {
        let r = run(name);
        eprintln!(
            "{name}: plausible {:.2}, top 12 {:.1} ({})",
            r.plausible_share, r.top12.0, r.top12.1
        );
        assert!(
            r.plausible_share >= share,
            "{name}: {:.2}",
            r.plausible_share
        );
        assert!(r.top12.0 >= top12, "{name}: top 12 {:.1}", r.top12.0);
    }
}

/// Of the offspring judged plausible at commit 534b5be, before the new filters, the share
/// `fame check` still keeps (recall).
#[test]
fn fame_check_keeps_most_of_what_people_kept_before() {
    let kb = KnowledgeBase::default_model().unwrap();
    let models = fame_func::ModelSet::from(&kb);
    let before: Vec<JudgedShape> = read(Split::Tune)
        .into_iter()
        .filter(|j| j.run.starts_with("534b5be:") && j.plausible())
        .collect();
    assert!(before.len() >= 50, "{}", before.len());
    let kept = before
        .iter()
        .filter(|j| {
            let shape = fame_func::load(&j.path).unwrap();
            check::check(&shape, &models, &check::CheckParams::default()).passed()
        })
        .count();
    let recall = kept as f64 / before.len() as f64;
    eprintln!("recall {kept} of {} = {recall:.3}", before.len());
    assert!(recall >= 0.75, "{recall:.3}");
}

/// `fame check` on every shipped library shape: the few it rejects are the ones known, each
/// for the reason printed.
#[test]
fn fame_check_rejects_few_library_shapes() {
    let kb = KnowledgeBase::default_model().unwrap();
    let models = fame_func::ModelSet::from(&kb);
    let files = fame_geom::io::find_glb_files(&root().join("data/library")).unwrap();
    assert!(files.len() >= 290, "{}", files.len());
    let known = [
        "bed_dalselv_0270",
        "bed_mezzanine_bed",
        "cabinet_double_vanity",
        "chair_garden_lounge_chair",
        "chair_relax_chair",
        "rocking_chair_spring_rider",
        "stool_kitchen_stool",
        "table_bedside_table",
        "table_glass_coffee_table",
    ];
    let mut rejected = Vec::new();
    for file in &files {
        let shape = fame_func::load(file).unwrap();
        let report = check::check(&shape, &models, &check::CheckParams::default());
        if let Some(f) = report.first() {
            eprintln!("{}: {f}", shape.name);
            rejected.push(shape.name.clone());
        }
    }
    let share = rejected.len() as f64 / files.len() as f64;
    eprintln!(
        "{} of {} library shapes rejected ({share:.3})",
        rejected.len(),
        files.len()
    );
    for name in &rejected {
        assert!(known.contains(&name.as_str()), "{name} is newly rejected");
    }
    assert!(share <= 0.031, "{share:.3}");
}

/// Real library shapes read as plausible on the calibrated scale (leave-one-out: each
/// shape's own training data is left out by its name), the tests' share of the library.
#[test]
fn library_shapes_score_high_on_the_calibrated_scale() {
    let kb = KnowledgeBase::default_model().unwrap();
    let Some(library) = crate::library::library() else {
        return;
    };
    let mut scores: Vec<f64> = library
        .iter()
        .map(|s| kb.score(s).unwrap().plausibility)
        .collect();
    scores.sort_by(f64::total_cmp);
    let median = scores[scores.len() / 2];
    eprintln!(
        "median plausibility of {} library shapes: {median:.3}",
        scores.len()
    );
    assert!(median >= 0.75, "{median:.3}");
}
