//! Check 1 of the issue: the authors' stored own-category scores are reproduced from their
//! histograms and weights by the kNN scoring math.

use fame_func::hist::{pair_count, pair_index};
use fame_func::reference::{REFERENCE_CATEGORIES, ReferenceData};

#[test]
fn pair_index_is_dense_and_ordered() {
    for p_count in 1..6 {
        let mut expected = 0;
        for p in 0..p_count {
            for q in p..p_count {
                assert_eq!(pair_index(p, q, p_count), expected);
                assert_eq!(pair_index(q, p, p_count), expected);
                expected += 1;
            }
        }
        assert_eq!(expected, pair_count(p_count));
    }
}

#[test]
fn leave_one_out_reproduces_stored_scores() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let dir = shared.join("reference/fame-icon-data");
    if !dir.join("patchFeature").is_dir() {
        assert!(
            !crate::require_shared(),
            "FAME_REQUIRE_SHARED=1 but {} has no patchFeature",
            dir.display()
        );
        eprintln!("skipping: {} has no patchFeature", dir.display());
        return;
    }
    let data = ReferenceData::load(&dir).expect("reference data load");
    assert_eq!(data.categories.len(), 15);
    println!(
        "{:<11} {:>3} {:>7} {:>7} {:>7} {:>9} {:>8}",
        "category", "n", "MAE", "max", "corr", "MAE limit", "mean MAE"
    );
    let mut mean_rejected = 0;
    for (c, cat) in data.categories.iter().enumerate() {
        let name = REFERENCE_CATEGORIES[c];
        let &(_, notes_mae, notes_corr) = NOTES_5_6
            .iter()
            .find(|(n, _, _)| *n == name)
            .expect("every category is in NOTES 5.6");
        let n = cat.training.len();
        let mut computed = Vec::with_capacity(n);
        let mut stored = Vec::with_capacity(n);
        for j in 0..n {
            computed.push(cat.score_leave_one_out(j).expect("index in range"));
            stored.push(cat.stored_scores[j][c]);
        }
        let mae = mean_abs_error(&computed, &stored);
        let max = computed
            .iter()
            .zip(&stored)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let corr = correlation(&computed, &stored);
        // The floor a trivial scorer reaches: each category's mean stored score.
        let mean = stored.iter().sum::<f64>() / n as f64;
        let mean_mae = mean_abs_error(&vec![mean; n], &stored);
        let limit = 1.5 * notes_mae;
        println!(
            "{name:<11} {n:>3} {mae:>7.4} {max:>7.4} {corr:>7.3} {limit:>9.4} {mean_mae:>8.4}"
        );
        assert!(
            mae <= limit,
            "{name}: MAE {mae:.4} above 1.5 x the {notes_mae} of NOTES 5.6"
        );
        assert!(
            corr >= notes_corr - 0.02,
            "{name}: correlation {corr:.3} below the {notes_corr} of NOTES 5.6 less 0.02"
        );
        if mean_mae > limit {
            mean_rejected += 1;
        }
        if name == "Chair" {
            // The stored value itself, pinned, and what the method reaches for it (NOTES:
            // 0.9625 computed against 0.9618 stored).
            assert!(
                (stored[0] - 0.9618).abs() < 5e-5,
                "stored Chair_1 {}",
                stored[0]
            );
            assert!(
                (computed[0] - stored[0]).abs() <= 1e-3,
                "Chair_1 computed {} against stored {}",
                computed[0],
                stored[0]
            );
        }
    }
    // The limits discriminate: predicting each category's mean score fails the MAE limit in
    // 13 of 15 categories (TVBench and Stroller, whose stored scores spread least relative
    // to the method's error, are caught by the correlation floor: a constant has none).
    println!("the category mean fails the MAE limit in {mean_rejected} of 15 categories");
    assert!(
        mean_rejected >= 13,
        "only {mean_rejected} of 15 limits reject the category mean"
    );
}

/// NOTES § 5.6: the authors' method recomputed from the shipped data, per category
/// (name, mean |error|, Pearson correlation) against the stored `.score` values.
const NOTES_5_6: [(&str, f64, f64); 15] = [
    ("Backpack", 0.0008, 0.986),
    ("Basket", 0.0017, 0.989),
    ("Bicycle", 0.0005, 0.998),
    ("Chair", 0.0010, 0.993),
    ("Desk", 0.0033, 0.966),
    ("DryingRack", 0.0009, 0.998),
    ("Handcart", 0.0043, 0.969),
    ("Hanger", 0.0017, 0.984),
    ("Hook", 0.0014, 0.991),
    ("Shelf", 0.0071, 0.920),
    ("Stand", 0.0015, 0.993),
    ("Stroller", 0.0083, 0.962),
    ("Table", 0.0019, 0.985),
    ("TVBench", 0.0153, 0.793),
    ("Vase", 0.0010, 0.989),
];

fn mean_abs_error(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}
