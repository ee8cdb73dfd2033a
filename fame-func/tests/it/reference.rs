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
        eprintln!("skipping: {} has no patchFeature", dir.display());
        return;
    }
    let data = ReferenceData::load(&dir).expect("reference data load");
    assert_eq!(data.categories.len(), 15);
    let mut good = 0;
    println!(
        "{:<11} {:>3} {:>7} {:>7} {:>7}",
        "category", "n", "MAE", "max", "corr"
    );
    for (c, cat) in data.categories.iter().enumerate() {
        let n = cat.training.len();
        let mut computed = Vec::with_capacity(n);
        let mut stored = Vec::with_capacity(n);
        for j in 0..n {
            computed.push(cat.score_leave_one_out(j).expect("index in range"));
            stored.push(cat.stored_scores[j][c]);
        }
        let errs: Vec<f64> = computed
            .iter()
            .zip(&stored)
            .map(|(a, b)| (a - b).abs())
            .collect();
        let mae = errs.iter().sum::<f64>() / n as f64;
        let max = errs.iter().copied().fold(0.0, f64::max);
        let corr = correlation(&computed, &stored);
        println!(
            "{:<11} {n:>3} {mae:>7.4} {max:>7.4} {corr:>7.3}",
            REFERENCE_CATEGORIES[c]
        );
        if mae <= 0.01 {
            good += 1;
        }
        if cat.name == "Chair" {
            assert!(
                (computed[0] - 0.9625).abs() < 5e-4,
                "Chair_1 computed {}",
                computed[0]
            );
        }
    }
    println!("{good} of 15 categories with MAE <= 0.01");
    assert!(
        good >= 14,
        "only {good} categories reproduce with MAE <= 0.01"
    );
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
