//! Shapes people judged (`../shared/design/HUMAN-REVIEW.md`), and the figures that compare
//! a score with their judgement.
//!
//! A judged set is a folder with `judged.tsv` and `shapes/<id>.glb`. `judged.tsv` has a
//! header line, then one line per shape: `id`, `run` (where it came from), `rank` (its
//! rank there), `split` (`tune`: what calibration is fitted on; `test`: what figures are
//! reported on), `letters` (one per judge: `P` plausible, `B` borderline, `I`
//! implausible) and `reasons`. A shape's human score is the mean of its letters with
//! P = 1, B = 0.5, I = 0; it is plausible at 2/3 or more and implausible at 1/6 or less.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{FuncError, Result};

/// Which part of a judged set a shape belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// What calibration and thresholds may be fitted on.
    Tune,
    /// What figures are reported on; nothing is fitted on it.
    Test,
}

/// One judged shape ([`read`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JudgedShape {
    /// Its id (the file is `shapes/<id>.glb`).
    pub id: String,
    /// The run it came from.
    pub run: String,
    /// Its rank in that run (0 = best).
    pub rank: usize,
    /// Tune or test.
    pub split: Split,
    /// The judges' letters.
    pub letters: String,
    /// The judges' reasons.
    pub reasons: String,
    /// The shape file.
    pub path: PathBuf,
}

impl JudgedShape {
    /// The human score: the mean letter with P = 1, B = 0.5, I = 0.
    pub fn human(&self) -> f64 {
        let n = self.letters.len().max(1) as f64;
        self.letters
            .chars()
            .map(|c| match c {
                'P' => 1.0,
                'B' => 0.5,
                _ => 0.0,
            })
            .sum::<f64>()
            / n
    }

    /// Whether people judged it plausible (human score at least 2/3).
    pub fn plausible(&self) -> bool {
        self.human() >= 2.0 / 3.0 - 1e-9
    }

    /// Whether people judged it implausible (human score at most 1/6).
    pub fn implausible(&self) -> bool {
        self.human() <= 1.0 / 6.0 + 1e-9
    }
}

/// Reads the judged set in `dir` (see the module docs). Errors name the file, the line and
/// the field.
pub fn read(dir: &Path) -> Result<Vec<JudgedShape>> {
    let table = dir.join("judged.tsv");
    let text = std::fs::read_to_string(&table).map_err(|e| FuncError::Parse {
        path: table.clone(),
        field: "(file)".into(),
        message: e.to_string(),
    })?;
    let bad = |line: usize, field: &str, message: String| FuncError::Parse {
        path: table.clone(),
        field: format!("line {line}: {field}"),
        message,
    };
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() < 5 {
            return Err(bad(
                k + 1,
                "(line)",
                format!("{} fields, 5 or 6 needed", f.len()),
            ));
        }
        let rank = f[2]
            .parse()
            .map_err(|_| bad(k + 1, "rank", format!("{:?} is not a rank", f[2])))?;
        let split = match f[3] {
            "tune" => Split::Tune,
            "test" => Split::Test,
            other => return Err(bad(k + 1, "split", format!("{other:?}: tune or test"))),
        };
        if f[4].is_empty() || !f[4].chars().all(|c| matches!(c, 'P' | 'B' | 'I')) {
            return Err(bad(
                k + 1,
                "letters",
                format!("{:?}: P, B or I per judge", f[4]),
            ));
        }
        out.push(JudgedShape {
            id: f[0].to_string(),
            run: f[1].to_string(),
            rank,
            split,
            letters: f[4].to_string(),
            reasons: f.get(5).unwrap_or(&"").to_string(),
            path: dir.join("shapes").join(format!("{}.glb", f[0])),
        });
    }
    Ok(out)
}

/// The probability that a plausible shape scores above an implausible one (ties half).
pub fn ranking_auc(plausible: &[f64], implausible: &[f64]) -> f64 {
    crate::normalise::auc(plausible, implausible)
}

/// Spearman's rank correlation of `a` and `b` (average ranks for ties); 0 for fewer than
/// two pairs or a constant side.
pub fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n < 2 {
        return 0.0;
    }
    let ranks = |v: &[f64]| {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        let mut r = vec![0.0; n];
        let mut i = 0;
        while i < n {
            let mut j = i;
            while j + 1 < n && v[order[j + 1]] == v[order[i]] {
                j += 1;
            }
            for &o in &order[i..=j] {
                r[o] = (i + j) as f64 / 2.0;
            }
            i = j + 1;
        }
        r
    };
    let (ra, rb) = (ranks(&a[..n]), ranks(&b[..n]));
    let mean = (n - 1) as f64 / 2.0;
    let (mut num, mut da, mut db) = (0.0, 0.0, 0.0);
    for k in 0..n {
        num += (ra[k] - mean) * (rb[k] - mean);
        da += (ra[k] - mean).powi(2);
        db += (rb[k] - mean).powi(2);
    }
    if da <= 0.0 || db <= 0.0 {
        return 0.0;
    }
    num / (da * db).sqrt()
}

/// One bin of a reliability curve ([`reliability`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReliabilityBin {
    /// The bin's range of predicted probability.
    pub range: [f64; 2],
    /// Shapes in it.
    pub count: usize,
    /// Their mean predicted probability.
    pub predicted: f64,
    /// The share of them people judged kept (plausible; borderline counts half).
    pub observed: f64,
}

/// The reliability curve of predicted probabilities `p` against outcomes `y` (1 kept, 0
/// not, 0.5 borderline) in `bins` equal bins of [0, 1], and the expected calibration
/// error: the count-weighted mean of |predicted − observed| over the bins.
pub fn reliability(p: &[f64], y: &[f64], bins: usize) -> (Vec<ReliabilityBin>, f64) {
    let bins = bins.max(1);
    let n = p.len().min(y.len());
    let mut out = Vec::new();
    let mut ece = 0.0;
    for b in 0..bins {
        let (lo, hi) = (b as f64 / bins as f64, (b + 1) as f64 / bins as f64);
        let members: Vec<usize> = (0..n)
            .filter(|&i| p[i] >= lo && (p[i] < hi || (b + 1 == bins && p[i] <= hi)))
            .collect();
        if members.is_empty() {
            continue;
        }
        let m = members.len() as f64;
        let predicted = members.iter().map(|&i| p[i]).sum::<f64>() / m;
        let observed = members.iter().map(|&i| y[i]).sum::<f64>() / m;
        ece += m / n as f64 * (predicted - observed).abs();
        out.push(ReliabilityBin {
            range: [lo, hi],
            count: members.len(),
            predicted,
            observed,
        });
    }
    (out, ece)
}

/// The figures of one run of a judged set ([`Figures::runs`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFigures {
    /// The run.
    pub run: String,
    /// Judged shapes from it.
    pub judged: usize,
    /// Their mean human score.
    pub mean_human: f64,
    /// The share of them people judged plausible.
    pub plausible_share: f64,
    /// The sum of the human scores of its 12 best-ranked offspring (rank below 12 in the
    /// run), and how many of them were judged.
    pub top12: (f64, usize),
}

/// How a score compares with people's judgement on a judged set ([`figures`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Shapes, plausible ones, implausible ones.
    pub counts: [usize; 3],
    /// The ranking AUC of the score: a plausible shape above an implausible one.
    pub auc: f64,
    /// The same without the runs of tables alone (run names with `tables`).
    pub auc_without_tables: f64,
    /// The same AUC of the paper's plausibility.
    pub paper_auc: f64,
    /// [`Self::paper_auc`] without the tables-only runs.
    pub paper_auc_without_tables: f64,
    /// Spearman's rho of the score against the human score.
    pub spearman: f64,
    /// The AUC of multi-functionality.
    pub multi_functionality_auc: f64,
    /// The expected calibration error of the score (10 bins; borderline counts half).
    pub ece: f64,
    /// The reliability curve behind it.
    pub reliability: Vec<ReliabilityBin>,
    /// The share of implausible shapes that fail a test of [`crate::check`].
    pub check_rejects_implausible: f64,
    /// The share of plausible shapes that fail one.
    pub check_rejects_plausible: f64,
    /// The median score of the implausible shapes.
    pub median_implausible: f64,
    /// Per run.
    pub runs: Vec<RunFigures>,
}

/// What [`figures`] needs of each judged shape's judgement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scored {
    /// The score (the whole-shape plausibility).
    pub plausibility: f64,
    /// The paper's plausibility.
    pub paper: f64,
    /// The multi-functionality.
    pub multi_functionality: f64,
    /// Whether every test of [`crate::check`] passed.
    pub passes: bool,
}

/// The figures of `scored` (parallel to `judged`) against the judges' letters.
pub fn figures(judged: &[JudgedShape], scored: &[Scored]) -> Figures {
    let pairs: Vec<(&JudgedShape, &Scored)> = judged.iter().zip(scored).collect();
    let tables = |j: &JudgedShape| j.run.contains("tables");
    let auc_of = |value: &dyn Fn(&Scored) -> f64, keep: &dyn Fn(&JudgedShape) -> bool| {
        let pos: Vec<f64> = pairs
            .iter()
            .filter(|(j, _)| keep(j) && j.plausible())
            .map(|(_, s)| value(s))
            .collect();
        let neg: Vec<f64> = pairs
            .iter()
            .filter(|(j, _)| keep(j) && j.implausible())
            .map(|(_, s)| value(s))
            .collect();
        ranking_auc(&pos, &neg)
    };
    let human: Vec<f64> = judged.iter().map(JudgedShape::human).collect();
    let p: Vec<f64> = scored.iter().map(|s| s.plausibility).collect();
    let (reliability, ece) = reliability(&p, &human, 10);
    let share_failing = |select: &dyn Fn(&JudgedShape) -> bool| {
        let chosen: Vec<&Scored> = pairs
            .iter()
            .filter(|(j, _)| select(j))
            .map(|(_, s)| *s)
            .collect();
        chosen.iter().filter(|s| !s.passes).count() as f64 / chosen.len().max(1) as f64
    };
    let mut implausible: Vec<f64> = pairs
        .iter()
        .filter(|(j, _)| j.implausible())
        .map(|(_, s)| s.plausibility)
        .collect();
    implausible.sort_by(f64::total_cmp);
    let mut runs: Vec<String> = judged.iter().map(|j| j.run.clone()).collect();
    runs.sort();
    runs.dedup();
    let runs = runs
        .into_iter()
        .map(|run| {
            let mine: Vec<&JudgedShape> = judged.iter().filter(|j| j.run == run).collect();
            let n = mine.len().max(1) as f64;
            let top: Vec<&&JudgedShape> = mine.iter().filter(|j| j.rank < 12).collect();
            RunFigures {
                judged: mine.len(),
                mean_human: mine.iter().map(|j| j.human()).sum::<f64>() / n,
                plausible_share: mine.iter().filter(|j| j.plausible()).count() as f64 / n,
                top12: (top.iter().map(|j| j.human()).sum(), top.len()),
                run,
            }
        })
        .collect();
    Figures {
        counts: [
            judged.len(),
            judged.iter().filter(|j| j.plausible()).count(),
            judged.iter().filter(|j| j.implausible()).count(),
        ],
        auc: auc_of(&|s| s.plausibility, &|_| true),
        auc_without_tables: auc_of(&|s| s.plausibility, &|j| !tables(j)),
        paper_auc: auc_of(&|s| s.paper, &|_| true),
        paper_auc_without_tables: auc_of(&|s| s.paper, &|j| !tables(j)),
        spearman: spearman(&p, &human),
        multi_functionality_auc: auc_of(&|s| s.multi_functionality, &|_| true),
        ece,
        reliability,
        check_rejects_implausible: share_failing(&|j| j.implausible()),
        check_rejects_plausible: share_failing(&|j| j.plausible()),
        median_implausible: implausible
            .get(implausible.len() / 2)
            .copied()
            .unwrap_or(0.0),
        runs,
    }
}
