//! Side-by-side comparison with the reference v1.8 build (`shared/tools/lfd-baseline`).
//!
//! ```sh
//! shared/tools/lfd-baseline/lfd-baseline setup --fixed      # once
//! cargo run --release -p fame-lfd --example baseline -- /tmp/lfd-compare [RESULT.json]
//! ```
//!
//! Meshes: 24 shapes of the shipped library (`data/library/**/*.glb`, every fifth in path
//! order, so that the categories are spread), every OBJ under
//! `shared/data/sweethome3d-furniture`, and four box fixtures. Each is rewritten by
//! `lfd-baseline normalize`, described by the baseline (`matrix --keep`) and
//! by this crate from the same file. Printed: the share of images whose quantised bytes are
//! identical (all 47, and per feature), whether our distance on the baseline's descriptors
//! reproduces its matrix, the Spearman rank correlation of the two distance matrices (over
//! all meshes and over the library shapes alone), and timings measured in the same run, like
//! for like: the descriptor per mesh on one thread against one Chen process, file reading
//! and writing counted on both sides, and on two threads against two Chen processes at
//! once; the distance per pair on one thread against Chen's matching in one process
//! (`lfd-match-bench`, no process start). With a second argument the figures are also
//! written to that JSON file (`scripts/bench.sh` reads it). `FAME_SHARED` overrides the shared folder (default `../shared` from the
//! workspace).

use fame_geom::math::Vector;
use fame_geom::testutil::{box_cart, box_chair, box_table, cube};
use fame_geom::{Mesh, Shape};
use fame_lfd::{DescriptorBytes, LightFieldDescriptor, distance_matrix};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

type Res<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

/// Number of shipped library shapes in the comparison.
const LIBRARY_SHAPES: usize = 24;

fn shared() -> PathBuf {
    std::env::var_os("FAME_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"))
}

fn find_files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            find_files(&p, ext, out);
        } else if p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
            out.push(p);
        }
    }
}

fn write_shape_obj(shape: &Shape, path: &Path) -> Res<()> {
    let mut s = String::new();
    let mut base = 1;
    for part in &shape.parts {
        for v in part.mesh.vertices() {
            s += &format!("v {} {} {}\n", v.x, v.y, v.z);
        }
        for t in part.mesh.triangles() {
            s += &format!("f {} {} {}\n", t[0] + base, t[1] + base, t[2] + base);
        }
        base += part.mesh.vertices().len() as u32;
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Reads the triangle-only OBJ that `lfd-baseline normalize` writes.
fn read_plain_obj(path: &Path) -> Res<Mesh> {
    let text = std::fs::read_to_string(path)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    // One buffer for every face's indices (no allocation per line).
    let mut idx: Vec<u32> = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0f32; 3];
                for v in &mut c {
                    *v = it
                        .next()
                        .ok_or("vertex with fewer than 3 coordinates")?
                        .parse()?;
                }
                vertices.push(Vector::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                idx.clear();
                for t in it {
                    let i: u32 = t.split('/').next().unwrap_or("").parse()?;
                    idx.push(i.checked_sub(1).ok_or("face index 0")?);
                }
                for k in 1..idx.len().saturating_sub(1) {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(Mesh::try_new(vertices, triangles)?)
}

fn read_keep(keep: &Path, stem: &str) -> Res<LightFieldDescriptor> {
    let mut prefix = None;
    for e in std::fs::read_dir(keep)? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if let Some(p) = name.strip_suffix("_q8_v1.8.art")
            && p.ends_with(&format!("_{stem}"))
        {
            prefix = Some(p.to_string());
        }
    }
    let p = prefix.ok_or(format!("no kept descriptor for {stem}"))?;
    Ok(LightFieldDescriptor::from_bytes(
        &DescriptorBytes::read_v18(&keep.join(p))?,
    )?)
}

fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        for &k in &idx[i..=j] {
            r[k] = (i + j) as f64 / 2.0;
        }
        i = j + 1;
    }
    r
}

fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

fn main() -> Res<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/lfd-compare".into()),
    );
    let tool = shared().join("tools/lfd-baseline/lfd-baseline");
    std::fs::create_dir_all(out.join("in"))?;
    let keep = out.join("keep");
    let _ = std::fs::remove_dir_all(&keep);
    let mut sources = Vec::new();
    let mut glbs = Vec::new();
    find_files(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library"),
        "glb",
        &mut glbs,
    );
    for (k, glb) in glbs.iter().step_by(5).take(LIBRARY_SHAPES).enumerate() {
        let shape = fame_geom::io::read_glb(glb)?;
        let p = out.join("in").join(format!("lib{k:02}.obj"));
        write_shape_obj(&shape, &p)?;
        sources.push(p);
    }
    let library = sources.len();
    find_files(
        &shared().join("data/sweethome3d-furniture"),
        "obj",
        &mut sources,
    );
    for (name, shape) in [
        ("box_chair", box_chair()),
        ("box_table", box_table()),
        ("box_cart", box_cart()),
        ("cube", cube()),
    ] {
        let p = out.join("in").join(format!("{name}.obj"));
        write_shape_obj(&shape, &p)?;
        sources.push(p);
    }
    let mut list = String::new();
    let mut normalised = Vec::new();
    for (i, src) in sources.iter().enumerate() {
        let dst = out.join("in").join(format!("s{i:02}.obj"));
        let st = Command::new(&tool)
            .arg("normalize")
            .arg(src)
            .arg(&dst)
            .status()?;
        if !st.success() {
            return Err(format!("normalize failed for {}", src.display()).into());
        }
        list += &format!("{}\n", dst.display());
        normalised.push(dst);
    }
    std::fs::write(out.join("list.txt"), &list)?;
    eprintln!("running the baseline on {} meshes ...", normalised.len());
    let run = Command::new(&tool)
        .arg("matrix")
        .arg(out.join("list.txt"))
        .arg("--keep")
        .arg(&keep)
        .arg("--times")
        .arg(out.join("times.tsv"))
        .output()?;
    if !run.status.success() {
        return Err(format!("baseline failed: {}", String::from_utf8_lossy(&run.stderr)).into());
    }
    let stderr = String::from_utf8_lossy(&run.stderr);
    let n = normalised.len();
    let mut base = vec![0u32; n * n];
    for (i, line) in String::from_utf8_lossy(&run.stdout)
        .lines()
        .skip(1)
        .enumerate()
    {
        for (j, v) in line.split('\t').skip(1).enumerate() {
            base[i * n + j] = v.trim().parse()?;
        }
    }
    let times = std::fs::read_to_string(out.join("times.tsv"))?;
    let base_secs: Vec<f64> = times
        .lines()
        .skip(1)
        .filter_map(|l| l.split('\t').nth(4).and_then(|t| t.parse().ok()))
        .collect();

    // Ours on one thread, per mesh: read the OBJ, describe it, write the four v1.8 files,
    // as one 3DAlignment process does (its time in times.tsv includes its file I/O).
    let ours_dir = out.join("ours");
    std::fs::create_dir_all(&ours_dir)?;
    let describe = |p: &PathBuf| -> Res<(LightFieldDescriptor, f64)> {
        let t = Instant::now();
        let d = LightFieldDescriptor::from_mesh(&read_plain_obj(p)?)?;
        let stem = p
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let b = d.to_bytes();
        for (ext, bytes) in [
            ("art", &b.art),
            ("fd", &b.fd),
            ("cir", &b.cir),
            ("ecc", &b.ecc),
        ] {
            std::fs::write(ours_dir.join(format!("{stem}_q8_v1.8.{ext}")), bytes)?;
        }
        Ok((d, t.elapsed().as_secs_f64()))
    };
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let (ours, our_secs): (Vec<LightFieldDescriptor>, Vec<f64>) = one
        .install(|| normalised.iter().map(describe).collect::<Res<Vec<_>>>())?
        .into_iter()
        .unzip();
    // Ours on two threads: the same work for every mesh, wall time.
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let t = Instant::now();
    two.install(|| {
        use rayon::prelude::*;
        normalised.par_iter().map(describe).collect::<Res<Vec<_>>>()
    })?;
    let ours_two = t.elapsed().as_secs_f64();
    let theirs: Vec<LightFieldDescriptor> = normalised
        .iter()
        .map(|p| read_keep(&keep, &p.file_stem().unwrap_or_default().to_string_lossy()))
        .collect::<Res<_>>()?;

    // Image bytes.
    let (mut same, mut same_art, mut same_fd, mut same_cir, mut same_ecc) = (0, 0, 0, 0, 0);
    for (a, b) in ours.iter().zip(&theirs) {
        for s in 0..10 {
            for v in 0..10 {
                let art = a.art(s, v) == b.art(s, v);
                let fd = a.fourier(s, v) == b.fourier(s, v);
                let cir = a.circularity(s, v) == b.circularity(s, v);
                let ecc = a.eccentricity(s, v) == b.eccentricity(s, v);
                same += usize::from(art && fd && cir && ecc);
                same_art += usize::from(art);
                same_fd += usize::from(fd);
                same_cir += usize::from(cir);
                same_ecc += usize::from(ecc);
            }
        }
    }
    let images = (n * 100) as f64;
    println!("meshes: {n} ({library} from the shipped library)");
    println!(
        "identical image bytes: {:.1} % (ART {:.1} %, FD {:.1} %, circularity {:.1} %, eccentricity {:.1} %)",
        100.0 * same as f64 / images,
        100.0 * same_art as f64 / images,
        100.0 * same_fd as f64 / images,
        100.0 * same_cir as f64 / images,
        100.0 * same_ecc as f64 / images
    );
    let exact_desc = ours.iter().zip(&theirs).filter(|(a, b)| a == b).count();
    println!("byte-identical descriptors: {exact_desc} of {n}");

    let t = Instant::now();
    let on_theirs = distance_matrix(&theirs);
    let t_theirs = t.elapsed().as_secs_f64();
    let agree = on_theirs
        .as_slice()
        .iter()
        .zip(&base)
        .filter(|(a, b)| a == b)
        .count();
    println!(
        "our distance on the baseline's descriptors equals its matrix: {agree} of {} entries",
        n * n
    );

    let t = Instant::now();
    let m = distance_matrix(&ours);
    let t_ours = t.elapsed().as_secs_f64();
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    for i in 0..n {
        for j in i + 1..n {
            xa.push(f64::from(m.get(i, j)));
            xb.push(f64::from(base[i * n + j]));
        }
    }
    println!(
        "Spearman (upper triangle, {} pairs): {:.4}",
        xa.len(),
        spearman(&xa, &xb)
    );
    let (mut la, mut lb) = (Vec::new(), Vec::new());
    for i in 0..library {
        for j in i + 1..library {
            la.push(f64::from(m.get(i, j)));
            lb.push(f64::from(base[i * n + j]));
        }
    }
    println!(
        "Spearman over the {library} library shapes ({} pairs): {:.4}",
        la.len(),
        spearman(&la, &lb)
    );
    let mut row_rho = Vec::new();
    for i in 0..n {
        let a: Vec<f64> = (0..n)
            .filter(|&j| j != i)
            .map(|j| f64::from(m.get(i, j)))
            .collect();
        let b: Vec<f64> = (0..n)
            .filter(|&j| j != i)
            .map(|j| f64::from(base[i * n + j]))
            .collect();
        row_rho.push(spearman(&a, &b));
    }
    println!(
        "Spearman per row: min {:.4}, mean {:.4}",
        row_rho.iter().copied().fold(f64::INFINITY, f64::min),
        row_rho.iter().sum::<f64>() / n as f64
    );
    let rel: f64 = xa
        .iter()
        .zip(&xb)
        .map(|(a, b)| (a - b).abs() / b.max(1.0))
        .sum::<f64>()
        / xa.len() as f64;
    println!("mean relative distance difference: {:.2} %", 100.0 * rel);

    // Chen's program as two processes at once: the meshes in two interleaved halves, each
    // half described by its own `matrix` run (its own Xvfb); the time per mesh is the
    // longer half's summed process time over all meshes.
    let mut halves = Vec::new();
    for h in 0..2 {
        let list: String = normalised
            .iter()
            .skip(h)
            .step_by(2)
            .map(|p| format!("{}\n", p.display()))
            .collect();
        let list_path = out.join(format!("half{h}.txt"));
        std::fs::write(&list_path, list)?;
        let times = out.join(format!("times{h}.tsv"));
        let child = Command::new(&tool)
            .arg("matrix")
            .arg(&list_path)
            .arg("--times")
            .arg(&times)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()?;
        halves.push((child, times));
    }
    let mut half_secs = Vec::new();
    for (mut child, times) in halves {
        if !child.wait()?.success() {
            return Err("a baseline half failed".into());
        }
        let text = std::fs::read_to_string(&times)?;
        half_secs.push(
            text.lines()
                .skip(1)
                .filter_map(|l| l.split('\t').nth(4).and_then(|t| t.parse::<f64>().ok()))
                .sum::<f64>(),
        );
    }
    let base_two = half_secs.iter().copied().fold(0.0, f64::max) / n as f64;

    let ours_one = our_secs.iter().sum::<f64>() / n as f64;
    let base_one = base_secs.iter().sum::<f64>() / n.max(1) as f64;
    let ours_two = ours_two / n as f64;
    println!(
        "descriptor, one thread vs one process (file reading and writing on both sides): ours {:.1} ms per mesh, Chen {:.0} ms, ratio {:.1}x",
        1e3 * ours_one,
        1e3 * base_one,
        base_one / ours_one
    );
    println!(
        "descriptor, two threads vs two processes at once: ours {:.1} ms per mesh, Chen {:.0} ms, ratio {:.1}x",
        1e3 * ours_two,
        1e3 * base_two,
        base_two / ours_two
    );
    let pairs = (n * (n - 1) / 2) as f64;
    // One thread: every ordered pair, in turn, best of 25 passes (tens of milliseconds each,
    // so that a passing disturbance on a shared machine does not set the figure).
    let mut single = f64::MAX;
    let mut check = 0u64;
    for _ in 0..25 {
        check = 0;
        let t = Instant::now();
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    check += u64::from(ours[i].distance(&ours[j]));
                }
            }
        }
        single = single.min(t.elapsed().as_secs_f64() / (2.0 * pairs));
    }
    // Chen's matching in one process (lfd-match-bench), as `matrix` reports it.
    let base_pair = stderr
        .split("in-process matching ")
        .nth(1)
        .and_then(|rest| rest.split(" us a pair").next())
        .and_then(|us| us.trim().parse::<f64>().ok())
        .map(|us| us * 1e-6);
    println!(
        "distance, in-process, one thread: ours {:.2} us per pair (checksum {check}), Chen's MatchLF {}",
        1e6 * single,
        base_pair.map_or("not reported".into(), |b| format!(
            "{:.1} us per pair, ratio {:.1}x",
            1e6 * b,
            b / single
        ))
    );
    println!(
        "distance matrix on {} threads: {:.1} ms ({:.2} us per pair; on Chen's descriptors {:.1} ms)",
        rayon_threads(),
        1e3 * t_ours,
        1e6 * t_ours / pairs,
        1e3 * t_theirs
    );
    if let Some(line) = stderr.lines().find(|l| l.contains("a pair")) {
        println!("baseline: {}", line.trim());
    }
    if let Some(json) = std::env::args().nth(2) {
        let value = serde_json::json!({
            "meshes": n,
            "library_meshes": library,
            "identical_descriptors": exact_desc,
            "identical_images_percent": 100.0 * same as f64 / images,
            "distance_agreement": agree == n * n,
            "descriptor_ms_one_thread": 1e3 * ours_one,
            "chen_descriptor_ms_one_process": 1e3 * base_one,
            "descriptor_ms_two_threads": 1e3 * ours_two,
            "chen_descriptor_ms_two_processes": 1e3 * base_two,
            "distance_us_one_thread": 1e6 * single,
            "chen_match_us_in_process": base_pair.map(|b| 1e6 * b),
        });
        let tmp = PathBuf::from(format!("{json}.tmp"));
        std::fs::write(&tmp, serde_json::to_string_pretty(&value)?)?;
        std::fs::rename(&tmp, &json)?;
    }
    Ok(())
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}
