//! A loader and scorer for the FAME authors' functionality-model data (the `data/` folder of
//! their repository: `patchFeature`, `featureWeight`, `categoryScores`).
//!
//! These files are used as a **test reference** for the scoring math of [`crate::hist`]: the
//! loader reads them from wherever they are (they are not shipped with this crate).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{FuncError, Result};
use crate::hist::{
    BINARY_LEN, BLOCKS, KNN_K, PatchHistograms, SHAPE_BLOCK, UNARY_LEN, block_distances,
    pair_count, pair_index, raw_score,
};

/// The 15 categories of the authors' model, in their enum order (the order of the entries of
/// a `.score` file).
pub const REFERENCE_CATEGORIES: [&str; 15] = [
    "Backpack",
    "Basket",
    "Bicycle",
    "Chair",
    "Desk",
    "DryingRack",
    "Handcart",
    "Hanger",
    "Hook",
    "Shelf",
    "Stand",
    "Stroller",
    "Table",
    "TVBench",
    "Vase",
];

/// Largest file the loader reads (the biggest shipped CSV is about 200 kB).
const MAX_FILE_BYTES: u64 = 64 << 20;

/// One category model of the authors' data.
#[derive(Clone, Debug)]
pub struct ReferenceCategory {
    /// The category's name as in [`REFERENCE_CATEGORIES`].
    pub name: String,
    /// The ground-truth histograms of each training shape (column `j` = shape `j + 1`).
    pub training: Vec<PatchHistograms>,
    /// The 17 learned block weights (`featureWeight/<Cat>_weight_optimal.csv`), then 0 for
    /// our proportions block, which their data do not have.
    pub weights: [f64; BLOCKS],
    /// Per training shape (index `j` = `<Cat>_<j+1>.score`), its stored raw score under each
    /// of the 15 category models.
    pub stored_scores: Vec<[f64; 15]>,
}

impl ReferenceCategory {
    /// Number of proto-patches.
    pub fn patches(&self) -> usize {
        self.training.first().map_or(0, PatchHistograms::patches)
    }

    /// Raw score of `query` under this category's model (all training shapes used).
    pub fn score(&self, query: &PatchHistograms) -> f64 {
        raw_score(
            &self.weights,
            &block_distances(query, &self.training, &[], KNN_K),
        )
    }

    /// Raw score of training shape `j` under its own category, leaving it out of the kNN.
    /// `None` when `j` is out of range.
    pub fn score_leave_one_out(&self, j: usize) -> Option<f64> {
        let query = self.training.get(j)?;
        Some(raw_score(
            &self.weights,
            &block_distances(query, &self.training, &[j], KNN_K),
        ))
    }
}

/// All 15 category models of the authors' data.
#[derive(Clone, Debug)]
pub struct ReferenceData {
    /// The categories, in [`REFERENCE_CATEGORIES`] order.
    pub categories: Vec<ReferenceCategory>,
}

fn read_text(path: &Path) -> Result<String> {
    let io = |source| FuncError::Io {
        path: path.to_path_buf(),
        source,
    };
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > MAX_FILE_BYTES {
        return Err(FuncError::Parse {
            path: path.to_path_buf(),
            field: "size".into(),
            message: format!("{len} bytes exceeds the limit of {MAX_FILE_BYTES}"),
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

/// The entries of `dir` by lower-case file name.
fn list_dir(dir: &Path) -> Result<BTreeMap<String, PathBuf>> {
    let io = |source| FuncError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        if let Some(name) = entry.file_name().to_str() {
            out.insert(name.to_ascii_lowercase(), entry.path());
        }
    }
    Ok(out)
}

fn find<'a>(map: &'a BTreeMap<String, PathBuf>, dir: &Path, name: &str) -> Result<&'a PathBuf> {
    map.get(&name.to_ascii_lowercase())
        .ok_or_else(|| FuncError::Io {
            path: dir.join(name),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "file not found"),
        })
}

/// Parses a comma-separated matrix of `rows` rows; returns its columns, `None` for a column
/// holding any NaN (a shape without that patch).
fn parse_columns(path: &Path, rows: usize) -> Result<Vec<Option<Vec<f64>>>> {
    let text = read_text(path)?;
    let perr = |field: String, message: String| FuncError::Parse {
        path: path.to_path_buf(),
        field,
        message,
    };
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut row = 0;
    for (ln, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        if row >= rows {
            return Err(perr(
                format!("line {}", ln + 1),
                format!("more than {rows} rows"),
            ));
        }
        let mut n = 0;
        for (c, tok) in line.split(',').enumerate() {
            let v: f64 = tok.trim().parse().map_err(|_| {
                perr(
                    format!("line {} column {}", ln + 1, c + 1),
                    format!("not a number: {tok:?}"),
                )
            })?;
            if row == 0 {
                cols.push(Vec::with_capacity(rows));
            }
            let Some(col) = cols.get_mut(c) else {
                return Err(perr(
                    format!("line {}", ln + 1),
                    "more columns than line 1".into(),
                ));
            };
            col.push(v);
            n += 1;
        }
        if n != cols.len() {
            return Err(perr(
                format!("line {}", ln + 1),
                format!("{n} columns, expected {}", cols.len()),
            ));
        }
        row += 1;
    }
    if row != rows {
        return Err(perr("rows".into(), format!("{row} rows, expected {rows}")));
    }
    Ok(cols
        .into_iter()
        .map(|c| {
            if c.iter().any(|v| v.is_nan()) {
                None
            } else {
                Some(c)
            }
        })
        .collect())
}

fn parse_numbers(path: &Path, sep: &[char]) -> Result<Vec<f64>> {
    let text = read_text(path)?;
    text.split(|ch: char| ch.is_whitespace() || sep.contains(&ch))
        .filter(|t| !t.is_empty())
        .enumerate()
        .map(|(i, t)| {
            t.parse().map_err(|_| FuncError::Parse {
                path: path.to_path_buf(),
                field: format!("value {}", i + 1),
                message: format!("not a number: {t:?}"),
            })
        })
        .collect()
}

impl ReferenceData {
    /// Loads the data from `dir` (holding `patchFeature/`, `featureWeight/`, `categoryScores/`).
    /// File names are matched case-insensitively (`Tvbench` and `TVBench` both occur).
    pub fn load(dir: &Path) -> Result<Self> {
        let pf_dir = dir.join("patchFeature");
        let fw_dir = dir.join("featureWeight");
        let cs_dir = dir.join("categoryScores");
        let pf = list_dir(&pf_dir)?;
        let fw = list_dir(&fw_dir)?;
        let cs = list_dir(&cs_dir)?;
        let mut categories = Vec::with_capacity(REFERENCE_CATEGORIES.len());
        for name in REFERENCE_CATEGORIES {
            let cat_dir = find(&pf, &pf_dir, name)?.clone();
            let files = list_dir(&cat_dir)?;
            let lower = name.to_ascii_lowercase();
            let mut patches = 0;
            while files.contains_key(&format!("{lower}_funcpatch_{patches}_unary_feature_gt.csv")) {
                patches += 1;
            }
            if patches == 0 {
                return Err(FuncError::Parse {
                    path: cat_dir,
                    field: "funcpatch_0".into(),
                    message: "no unary feature file".into(),
                });
            }
            let mut unary = Vec::with_capacity(patches);
            for p in 0..patches {
                let f = find(
                    &files,
                    &cat_dir,
                    &format!("{name}_funcpatch_{p}_unary_feature_gt.csv"),
                )?;
                unary.push(parse_columns(f, UNARY_LEN)?);
            }
            let n = unary[0].len();
            let mut binary = vec![Vec::new(); pair_count(patches)];
            for p in 0..patches {
                for q in p..patches {
                    let f = find(
                        &files,
                        &cat_dir,
                        &format!("{name}_pair_{p}_{q}_binary_feature_gt.csv"),
                    )?;
                    binary[pair_index(p, q, patches)] = parse_columns(f, BINARY_LEN)?;
                }
            }
            for (what, len) in unary
                .iter()
                .map(Vec::len)
                .chain(binary.iter().map(Vec::len))
                .enumerate()
            {
                if len != n {
                    return Err(FuncError::Parse {
                        path: cat_dir.clone(),
                        field: format!("file {what}"),
                        message: format!("{len} columns, expected {n}"),
                    });
                }
            }
            let training = (0..n)
                .map(|j| PatchHistograms {
                    unary: unary.iter().map(|u| u[j].clone()).collect(),
                    binary: binary.iter().map(|b| b[j].clone()).collect(),
                    proportions: None,
                })
                .collect();
            let wf = find(&fw, &fw_dir, &format!("{name}_weight_optimal.csv"))?;
            let w = parse_numbers(wf, &[','])?;
            if w.len() != SHAPE_BLOCK {
                return Err(FuncError::Parse {
                    path: wf.clone(),
                    field: "weights".into(),
                    message: format!("{} values, expected {SHAPE_BLOCK}", w.len()),
                });
            }
            let mut weights = [0.0; BLOCKS];
            weights[..SHAPE_BLOCK].copy_from_slice(&w);
            let mut stored_scores = Vec::with_capacity(n);
            for k in 1..=n {
                let sf = find(&cs, &cs_dir, &format!("{name}_{k}.score"))?;
                let s = parse_numbers(sf, &[])?;
                stored_scores.push(s.as_slice().try_into().map_err(|_| FuncError::Parse {
                    path: sf.clone(),
                    field: "scores".into(),
                    message: format!("{} values, expected 15", s.len()),
                })?);
            }
            categories.push(ReferenceCategory {
                name: name.to_string(),
                training,
                weights,
                stored_scores,
            });
        }
        Ok(Self { categories })
    }
}
