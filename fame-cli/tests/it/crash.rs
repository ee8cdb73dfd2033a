//! Crash safety and determinism of `fame evolve`: a run killed with SIGKILL at random points
//! and resumed with `--resume` ends byte for byte equal to an uninterrupted run with the same
//! seed, no visible file is ever half-written, and the thread count changes nothing.
//!
//! `FAME_CRASH_TRIALS` sets the number of kill/resume trials (default 24).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The small run every test here makes: mixed4, few crossovers (two generations, given
/// separately).
const RUN_ARGS: &[&str] = &[
    "--seed",
    "5",
    "--paper-filters",
    "--max-offspring",
    "40",
    "--keep",
    "3",
    "--simplified",
    "--no-gallery",
];

/// `fame evolve` creating a run of two generations in `out`, on `threads` threads.
fn create_command(out: &Path, threads: usize) -> Command {
    create_command_for(out, threads, 2)
}

/// `fame evolve` creating a run of `generations` in `out`, on `threads` threads.
fn create_command_for(out: &Path, threads: usize, generations: usize) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_fame"));
    command
        .current_dir(crate::root())
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args(["evolve", "mixed4", "--out", out.to_str().unwrap()])
        .args(["--generations", &generations.to_string()])
        .args(RUN_ARGS)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

/// `fame evolve --resume out`, on `threads` threads.
fn resume_command(out: &Path, threads: usize) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_fame"));
    command
        .current_dir(crate::root())
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args(["evolve", "--resume", out.to_str().unwrap()])
        .args(["--generations", "2"])
        .args(RUN_ARGS)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

/// Runs `command` to the end; panics with its stderr when it fails.
fn run_to_end(mut command: Command) {
    let output = command.output().expect("fame runs");
    assert!(
        output.status.success(),
        "fame failed ({:?}): {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
}

/// When to kill a run.
#[derive(Clone, Copy, Debug)]
enum KillPoint {
    /// After this long.
    After(Duration),
    /// As soon as the run folder holds this many visible files (it is then writing the next
    /// one), which reaches the short moments a delay seldom hits, such as `Run::create`.
    Files(usize),
}

/// Counts the visible (non-temporary) files under `dir`.
fn visible_files(dir: &Path) -> usize {
    let mut count = 0;
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if !is_temporary(&entry.file_name().to_string_lossy()) {
                count += 1;
            }
        }
    }
    count
}

/// Starts `command` on the run folder `dir`, kills it (SIGKILL) at `point` unless it
/// finished first; returns whether it was killed.
fn kill_at(mut command: Command, dir: &Path, point: KillPoint) -> bool {
    let mut child: Child = command.spawn().expect("fame starts");
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            if let Some(mut pipe) = child.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut pipe, &mut stderr);
            }
            assert!(
                status.success(),
                "fame {:?} failed before the kill: {status:?}: {stderr}",
                command.get_args().collect::<Vec<_>>()
            );
            return false;
        }
        let now = match point {
            KillPoint::After(delay) => started.elapsed() >= delay,
            KillPoint::Files(n) => visible_files(dir) >= n,
        };
        if now {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Whether a file name is a temporary of `fame_geom::io::write_atomic` (`.name.tmp-PID`).
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp-")
}

/// Every file under `dir`, relative path → bytes.
pub(crate) fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let relative = path.strip_prefix(dir).unwrap().to_string_lossy();
                files.insert(relative.replace('\\', "/"), std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// Checks what an interrupted run left: every visible file parses and is the reference's
/// file byte for byte, except `run.json`, whose generations are a prefix of the reference's.
/// Returns how many generations `run.json` lists (`None` when there is no `run.json`).
fn check_interrupted(
    dir: &Path,
    reference: &BTreeMap<String, Vec<u8>>,
    trial: usize,
) -> Option<usize> {
    let mut listed = None;
    for (name, bytes) in snapshot(dir) {
        let base = name.rsplit('/').next().unwrap();
        if is_temporary(base) {
            continue;
        }
        if name == "run.json" {
            let run: serde_json::Value = serde_json::from_slice(&bytes)
                .unwrap_or_else(|e| panic!("trial {trial}: run.json does not parse: {e}"));
            let full: serde_json::Value = serde_json::from_slice(&reference["run.json"]).unwrap();
            assert_eq!(run["config"], full["config"], "trial {trial}");
            assert_eq!(run["initial"], full["initial"], "trial {trial}");
            let generations = run["generations"].as_array().unwrap();
            let all = full["generations"].as_array().unwrap();
            assert!(
                generations.len() <= all.len() && generations[..] == all[..generations.len()],
                "trial {trial}: run.json's generations are not a prefix of the full run's"
            );
            listed = Some(generations.len());
            continue;
        }
        if name.ends_with(".glb") {
            fame_geom::io::read_glb(&dir.join(&name))
                .unwrap_or_else(|e| panic!("trial {trial}: {name} does not load: {e}"));
        }
        let expected = reference
            .get(&name)
            .unwrap_or_else(|| panic!("trial {trial}: {name} is not a file of the full run"));
        assert!(
            &bytes == expected,
            "trial {trial}: {name} differs from the full run's"
        );
    }
    listed
}

/// Checks the offspring of a finished run: every file `run.json` lists exists, none twice,
/// and each generation folder holds exactly its listed offspring.
fn check_offspring(files: &BTreeMap<String, Vec<u8>>) {
    let run: serde_json::Value = serde_json::from_slice(&files["run.json"]).unwrap();
    let generations = run["generations"].as_array().unwrap();
    assert_eq!(generations.len(), 2);
    let mut listed = std::collections::BTreeSet::new();
    for generation in generations {
        let index = generation["index"].as_u64().unwrap();
        let offspring = generation["offspring"].as_array().unwrap();
        assert!(!offspring.is_empty(), "generation {index} has no offspring");
        for o in offspring {
            let file = o["file"].as_str().unwrap().to_owned();
            assert!(files.contains_key(&file), "{file} is listed but missing");
            assert!(listed.insert(file.clone()), "{file} is listed twice");
        }
        let prefix = format!("gen-{index:03}/");
        let on_disk = files
            .keys()
            .filter(|f| f.starts_with(&prefix) && f.ends_with(".glb"))
            .count();
        assert_eq!(on_disk, offspring.len(), "generation {index}");
    }
}

#[test]
fn killed_and_resumed_runs_equal_an_uninterrupted_run() {
    let trials: usize = std::env::var("FAME_CRASH_TRIALS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(24);
    let scratch = tempfile::tempdir().unwrap();
    let reference_dir = scratch.path().join("reference");
    let started = Instant::now();
    run_to_end(create_command(&reference_dir, 2));
    let full_time = started.elapsed();
    let reference = snapshot(&reference_dir);
    check_offspring(&reference);
    assert!(
        reference
            .keys()
            .all(|f| !is_temporary(f.rsplit('/').next().unwrap()))
    );

    // The narrowest window, hit on purpose: killed while Run::create wrote run.json.
    let partial = scratch.path().join("partial");
    std::fs::create_dir_all(partial.join("gen-000")).unwrap();
    for (name, bytes) in reference.iter().filter(|(n, _)| n.starts_with("gen-000/")) {
        std::fs::write(partial.join(name), bytes).unwrap();
    }
    std::fs::write(
        partial.join(".run.json.tmp-1"),
        &reference["run.json"][..100],
    )
    .unwrap();
    std::fs::write(partial.join("gen-000/.shelf_shelves.glb.tmp-1"), b"glTF").unwrap();
    run_to_end(create_command(&partial, 2));
    assert!(
        snapshot(&partial) == reference,
        "a run killed in Run::create does not recover"
    );

    // A deterministic random stream, so the kill points are the same every time.
    let mut rng = fame_geom::seed::SplitMix64::new(0x5eed);
    let (mut kills, mut kills_of_resumes, mut before_run_json) = (0, 0, 0);
    for trial in 0..trials {
        let dir = scratch.path().join(format!("trial-{trial:02}"));
        let threads = 1 + (rng.next_u64() % 2) as usize;
        // Half the trials kill after a random delay, half when a random number of the
        // full run's files are visible.
        let point = if trial % 2 == 0 {
            KillPoint::After(full_time.mul_f64(0.05 + 0.95 * rng.fraction()))
        } else {
            KillPoint::Files(1 + (rng.next_u64() % reference.len() as u64) as usize)
        };
        if kill_at(create_command(&dir, threads), &dir, point) {
            kills += 1;
        }
        // Resume (rerunning the command when the kill came before run.json existed), and
        // now and then kill the resume too.
        let mut attempt = 0;
        loop {
            let listed = if dir.exists() {
                check_interrupted(&dir, &reference, trial)
            } else {
                None
            };
            if listed.is_none() {
                before_run_json += 1;
            }
            let threads = 1 + (rng.next_u64() % 2) as usize;
            let command = match listed {
                Some(_) => resume_command(&dir, threads),
                None => create_command(&dir, threads),
            };
            if attempt < 2 && rng.next_u64().is_multiple_of(3) {
                let point = KillPoint::After(full_time.mul_f64(0.8 * rng.fraction()));
                if kill_at(command, &dir, point) {
                    kills_of_resumes += 1;
                    attempt += 1;
                    continue;
                }
            } else {
                run_to_end(command);
            }
            break;
        }
        let finished = snapshot(&dir);
        let leftovers: Vec<&String> = finished
            .keys()
            .filter(|f| is_temporary(f.rsplit('/').next().unwrap()))
            .collect();
        assert!(
            leftovers.is_empty(),
            "trial {trial}: temporaries left: {leftovers:?}"
        );
        let names: Vec<&String> = finished.keys().collect();
        assert_eq!(
            names,
            reference.keys().collect::<Vec<_>>(),
            "trial {trial}: the files differ from the full run's"
        );
        for (name, bytes) in &finished {
            assert!(bytes == &reference[name], "trial {trial}: {name} differs");
        }
        check_offspring(&finished);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    eprintln!(
        "{trials} trials: {kills} runs and {kills_of_resumes} resumes killed, \
         {before_run_json} times before run.json existed; full run {full_time:?}"
    );
    assert!(kills >= trials / 2, "most trials must really kill the run");
    assert!(
        trials < 8 || before_run_json > 0,
        "some kills must come before run.json exists"
    );
}

#[test]
fn runs_are_byte_identical_on_one_and_two_threads_and_across_resume() {
    let scratch = tempfile::tempdir().unwrap();
    let one = scratch.path().join("one");
    let two = scratch.path().join("two");
    run_to_end(create_command(&one, 1));
    run_to_end(create_command(&two, 2));
    let reference = snapshot(&one);
    assert!(reference == snapshot(&two), "1 and 2 threads differ");
    check_offspring(&reference);

    // One generation, then a resume (on the other thread count) that extends it to two.
    let split = scratch.path().join("split");
    run_to_end(create_command_for(&split, 2, 1));
    let partial: serde_json::Value =
        serde_json::from_slice(&std::fs::read(split.join("run.json")).unwrap()).unwrap();
    assert_eq!(partial["generations"].as_array().unwrap().len(), 1);
    run_to_end(resume_command(&split, 1));
    let resumed = snapshot(&split);
    assert_eq!(
        resumed.keys().collect::<Vec<_>>(),
        reference.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &resumed {
        assert!(bytes == &reference[name], "{name} differs after a resume");
    }
}
