//! How one generation scales: the shipped 17-shape population (`data/populations/large17.json`)
//! evolved for one generation (reverse beam search scoring against the default knowledge
//! base, LFD diversity, as `fame evolve` does) at 1 and 2 threads, for 100, 400, 1,600 and
//! 3,000 of its 9,302 crossovers, with each row's wall time, peak memory and the offspring
//! kept; then the 1-vs-2-thread speed-up per crossover count. (The mixed set of four has 232
//! crossovers in its first generation, too few for the larger rows: `--population mixed4`
//! measures it.)
//!
//! ```text
//! cargo run --release -p fame-evolve --example scaling -- --json target/bench/scaling.json
//! ```
//!
//! Flags (all optional):
//!
//! - `--json FILE`: also write the rows as JSON (written to `FILE.tmp`, then renamed);
//! - `--population NAME`: the population of the data folder (default `large17`);
//! - `--crossovers LIST`: the crossover counts, comma-separated (default `100,400,1600,3000`;
//!   a count above the generation's crossovers makes all of them);
//! - `--threads LIST`: the thread counts, comma-separated (default `1,2`);
//! - `--seed N`: the run seed (default 0, as `fame evolve`; the generation's seed is
//!   `fame_evolve::run::generation_seed(N, 1)`).
//!
//! The data folder is `$FAME_DATA`, else the `data/` beside these sources.
//!
//! **Which crossovers.** The population enumerates every ordered parent pair's group
//! exchanges. A row of `N` crossovers sets
//! `EvolveConfig::max_offspring = N`, the cap `fame evolve --max-offspring` sets: crossover
//! `i * total / N` of the enumeration for `i` in `0..N`, an evenly spread, deterministic
//! subset in which every parent pair keeps its share. A count past the total performs them
//! all (the row's `crossovers` is the number performed).
//!
//! **What is timed.** `seconds` is the wall time of [`fame_evolve::evolve_compact`] alone:
//! crossovers, validity filters, LFD descriptors, farthest-point selection, scoring and
//! ranking (not loading the population and the knowledge base, not writing offspring files).
//! Each row runs in a fresh child process (this program started again with `--row N T`), in
//! a rayon pool of `T` threads built for it, so that `peak_mib` is that row's own peak
//! resident memory: the child's `VmHWM` from `/proc/self/status` at its end (whole process,
//! the loaded knowledge base included; `null` where `/proc` is absent).
//!
//! JSON: `{"population", "seed", "rows": [{"crossovers", "threads", "seconds", "peak_mib",
//! "offspring_kept", "valid"}], "speedups": [{"crossovers", "seconds_1", "seconds_2",
//! "speedup"}], "speedup"}` where each `speedups` entry is one crossover count's 1-thread time
//! over its 2-thread time and `speedup` is the mean of those ratios (`null` when no count was
//! measured at both 1 and 2 threads).

use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use fame_evolve::{EvolveConfig, FunctionalFitness, LfdDiversity, evolve_compact};
use fame_func::KnowledgeBase;
use fame_geom::Shape;
use serde_json::{Value, json};

type Result<T> = std::result::Result<T, Box<dyn Error + Send + Sync>>;

/// The marker of a child's result line.
const ROW: &str = "scaling-row ";

/// One measured row.
#[derive(Clone, Debug)]
struct Row {
    crossovers: usize,
    threads: usize,
    seconds: f64,
    peak_mib: Option<f64>,
    offspring_kept: usize,
    valid: usize,
}

impl Row {
    fn to_json(&self) -> Value {
        json!({
            "crossovers": self.crossovers,
            "threads": self.threads,
            "seconds": self.seconds,
            "peak_mib": self.peak_mib,
            "offspring_kept": self.offspring_kept,
            "valid": self.valid,
        })
    }

    fn from_json(value: &Value) -> Option<Row> {
        let count = |key: &str| value.get(key)?.as_u64().map(|v| v as usize);
        Some(Row {
            crossovers: count("crossovers")?,
            threads: count("threads")?,
            seconds: value.get("seconds")?.as_f64()?,
            peak_mib: value.get("peak_mib").and_then(Value::as_f64),
            offspring_kept: count("offspring_kept")?,
            valid: count("valid")?,
        })
    }
}

/// The command line.
struct Args {
    json: Option<PathBuf>,
    population: String,
    crossovers: Vec<usize>,
    threads: Vec<usize>,
    seed: u64,
    /// `--row N T`: measure one row (the child process).
    row: Option<(usize, usize)>,
}

fn list(text: &str, flag: &str) -> Result<Vec<usize>> {
    let values = text
        .split(',')
        .map(|v| v.trim().parse::<usize>())
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| format!("{flag}: {text:?}: {e}"))?;
    if values.is_empty() || values.contains(&0) {
        return Err(format!("{flag}: {text:?}: expected positive numbers").into());
    }
    Ok(values)
}

fn parse_args() -> Result<Args> {
    let mut args = Args {
        json: None,
        population: "large17".to_owned(),
        crossovers: vec![100, 400, 1600, 3000],
        threads: vec![1, 2],
        seed: 0,
        row: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag}: missing value"));
        match flag.as_str() {
            "--json" => args.json = Some(PathBuf::from(value()?)),
            "--population" => args.population = value()?,
            "--crossovers" => args.crossovers = list(&value()?, "--crossovers")?,
            "--threads" => args.threads = list(&value()?, "--threads")?,
            "--seed" => args.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--row" => {
                let n = value()?.parse().map_err(|e| format!("--row: {e}"))?;
                let t = value()?.parse().map_err(|e| format!("--row: {e}"))?;
                args.row = Some((n, t));
            }
            "-h" | "--help" => {
                println!(
                    "usage: scaling [--json FILE] [--population large17] [--crossovers 100,400,1600,3000] [--threads 1,2] [--seed N]"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?} (see --help)").into()),
        }
    }
    Ok(args)
}

fn data() -> PathBuf {
    std::env::var_os("FAME_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../data"))
}

/// The shapes of population `name` of the data folder.
fn population(name: &str) -> Result<Vec<Shape>> {
    let file = data().join(format!("populations/{name}.json"));
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    let value: Value = serde_json::from_str(&text)?;
    let library = fame_geom::io::find_glb_files(&data().join("library"))?;
    let names = value["shapes"]
        .as_array()
        .ok_or_else(|| format!("{}: shapes: not a list", file.display()))?;
    names
        .iter()
        .map(|n| {
            let n = n.as_str().ok_or("a shape name is not a string")?;
            let path = library
                .iter()
                .find(|f| f.file_stem().and_then(|s| s.to_str()) == Some(n))
                .ok_or_else(|| format!("{n}: not in the library"))?;
            Ok(fame_geom::io::read_glb(path)?)
        })
        .collect()
}

/// The peak resident memory of this process so far, in MiB (`VmHWM`), where `/proc` has it.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// The child: one generation of `crossovers` crossovers on `threads` threads.
fn measure(population_name: &str, crossovers: usize, threads: usize, seed: u64) -> Result<()> {
    let parents = population(population_name)?;
    let kb = KnowledgeBase::default_model()?;
    let fitness = FunctionalFitness::for_population(&kb, &parents);
    let diversity = LfdDiversity::default();
    let config = EvolveConfig {
        max_offspring: crossovers,
        ..EvolveConfig::default()
    };
    let seed = fame_evolve::run::generation_seed(seed, 1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let (seconds, counts, kept) = pool.install(|| -> Result<_> {
        let started = Instant::now();
        let generation = evolve_compact(&parents, &config, &fitness, &diversity, seed)?;
        let seconds = started.elapsed().as_secs_f64();
        Ok((seconds, generation.counts().clone(), generation.len()))
    })?;
    let row = Row {
        crossovers: counts.generated,
        threads,
        seconds,
        peak_mib: peak_mib(),
        offspring_kept: kept,
        valid: counts.kept,
    };
    println!("{ROW}{}", row.to_json());
    Ok(())
}

/// Runs one row in a child process and reads its result line.
fn run_row(population: &str, crossovers: usize, threads: usize, seed: u64) -> Result<Row> {
    let output = Command::new(std::env::current_exe()?)
        .args(["--population", population])
        .args(["--row", &crossovers.to_string(), &threads.to_string()])
        .args(["--seed", &seed.to_string()])
        .output()?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        return Err(format!(
            "row {crossovers} crossovers, {threads} threads: {}; {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        )
        .into());
    }
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix(ROW))
        .ok_or("a row printed no result")?;
    Row::from_json(&serde_json::from_str(line)?).ok_or_else(|| "a row's result is malformed".into())
}

fn fmt_peak(peak: Option<f64>) -> String {
    peak.map_or_else(|| "-".to_owned(), |p| format!("{p:.1}"))
}

fn main() -> Result<()> {
    let args = parse_args()?;
    if let Some((crossovers, threads)) = args.row {
        return measure(&args.population, crossovers, threads, args.seed);
    }
    println!(
        "one generation of {} (seed {}), every row in its own process",
        args.population, args.seed
    );
    println!(
        "{:>10} {:>7} {:>9} {:>9} {:>6} {:>6}",
        "crossovers", "threads", "seconds", "peak MiB", "valid", "kept"
    );
    let mut rows = Vec::new();
    for &crossovers in &args.crossovers {
        for &threads in &args.threads {
            let row = run_row(&args.population, crossovers, threads, args.seed)?;
            println!(
                "{:>10} {:>7} {:>9.2} {:>9} {:>6} {:>6}",
                row.crossovers,
                row.threads,
                row.seconds,
                fmt_peak(row.peak_mib),
                row.valid,
                row.offspring_kept
            );
            rows.push((crossovers, row));
        }
    }
    let mut speedups = Vec::new();
    let mut ratios = Vec::new();
    for &crossovers in &args.crossovers {
        let at = |threads| {
            rows.iter()
                .find(|(asked, r)| *asked == crossovers && r.threads == threads)
                .map(|(_, r)| r)
        };
        if let (Some(one), Some(two)) = (at(1), at(2)) {
            let speedup = one.seconds / two.seconds;
            println!(
                "speed-up 1 -> 2 threads at {} crossovers: {speedup:.2}x",
                one.crossovers
            );
            speedups.push(json!({
                "crossovers": one.crossovers,
                "seconds_1": one.seconds,
                "seconds_2": two.seconds,
                "speedup": speedup,
            }));
            ratios.push(speedup);
        }
    }
    let mean_speedup =
        (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
    if let Some(mean) = mean_speedup {
        println!("mean speed-up 1 -> 2 threads: {mean:.2}x");
    }
    if let Some(path) = &args.json {
        let report = json!({
            "population": args.population,
            "seed": args.seed,
            "rows": rows.iter().map(|(_, r)| r.to_json()).collect::<Vec<_>>(),
            "speedup": mean_speedup,
            "speedups": speedups,
        });
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let mut tmp = path.clone().into_os_string();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        std::fs::write(&tmp, serde_json::to_string_pretty(&report)? + "\n")?;
        std::fs::rename(&tmp, path)?;
        println!("written to {}", path.display());
    }
    Ok(())
}
