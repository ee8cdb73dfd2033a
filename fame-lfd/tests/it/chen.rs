//! Our descriptors against Chen's own program (`../shared/tools/lfd-baseline`) on committed
//! meshes: library shapes and the box fixtures, each described by both from the same
//! normalised OBJ. Skipped with a reason when the tool is not built, unless
//! `FAME_REQUIRE_SHARED=1` (as in `.ci/run`, which builds it).

use fame_geom::Shape;
use fame_geom::testutil::{box_cart, box_chair, box_table, cube};
use fame_lfd::{DescriptorBytes, LightFieldDescriptor};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Library shapes in the comparison: every `LIBRARY_STEP`-th of the sorted file list.
const LIBRARY_STEP: usize = 24;

/// The `lfd-baseline` script, when its fixed variant is built.
fn tool() -> Option<PathBuf> {
    let shared = crate::shared_dir()?;
    let tool = shared.join("tools/lfd-baseline/lfd-baseline");
    let built = Command::new(&tool)
        .arg("info")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .is_some_and(|info| {
            info.lines()
                .any(|l| l.starts_with("build fixed:") && !l.contains("not built"))
        });
    if !built {
        assert!(
            !crate::require_shared(),
            "FAME_REQUIRE_SHARED=1 but {} is not built (run it with `setup --fixed`)",
            tool.display()
        );
        eprintln!(
            "skipping: {} is not built (`setup --fixed`)",
            tool.display()
        );
        return None;
    }
    Some(tool)
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().expect("lfd-baseline runs");
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn shapes() -> Vec<(String, Shape)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let paths = fame_geom::io::find_glb_files(&root).expect("the shipped library");
    let mut shapes: Vec<(String, Shape)> = paths
        .iter()
        .step_by(LIBRARY_STEP)
        .map(|p| {
            let name = p
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            (name, fame_geom::io::read_glb(p).expect("library shape"))
        })
        .collect();
    for (name, shape) in [
        ("box_chair", box_chair()),
        ("box_table", box_table()),
        ("box_cart", box_cart()),
        ("cube", cube()),
    ] {
        shapes.push((name.into(), shape));
    }
    shapes
}

/// The prefix of a kept descriptor (`<keep>/<k>_<stem>`).
fn kept(keep: &Path, stem: &str) -> PathBuf {
    let suffix = format!("_{stem}_q8_v1.8.art");
    let name = std::fs::read_dir(keep)
        .expect("kept descriptors")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|n| n.ends_with(&suffix))
        .unwrap_or_else(|| panic!("no kept descriptor for {stem}"));
    keep.join(name.trim_end_matches("_q8_v1.8.art"))
}

#[test]
fn descriptors_match_chens_program() {
    let Some(tool) = tool() else {
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("chen-compare");
    let _ = std::fs::remove_dir_all(&dir);
    let keep = dir.join("keep");
    std::fs::create_dir_all(&keep).expect("output folder");
    let shapes = shapes();
    let mut list = String::new();
    let mut ours = Vec::new();
    for (name, shape) in &shapes {
        let raw = dir.join(format!("{name}.raw.obj"));
        fame_geom::io::write_obj(shape, &raw).expect("obj");
        let obj = dir.join(format!("{name}.obj"));
        run(Command::new(&tool).arg("normalize").arg(&raw).arg(&obj));
        // The same triangles as Chen's program reads (no sidecar: Z up, as written).
        let normalised = fame_geom::io::read_obj(&obj, None)
            .expect("normalised obj")
            .shape;
        ours.push(LightFieldDescriptor::from_shape(&normalised).expect("descriptor"));
        list += &format!("{}\n", obj.display());
    }
    std::fs::write(dir.join("list.txt"), &list).expect("list");
    let matrix = run(Command::new(&tool)
        .arg("matrix")
        .arg(dir.join("list.txt"))
        .arg("--keep")
        .arg(&keep));
    let n = shapes.len();
    let theirs: Vec<LightFieldDescriptor> = shapes
        .iter()
        .map(|(name, _)| {
            let bytes = DescriptorBytes::read_v18(&kept(&keep, name)).expect("v1.8 files");
            LightFieldDescriptor::from_bytes(&bytes).expect("v1.8 descriptor")
        })
        .collect();
    let base: Vec<Vec<u32>> = matrix
        .lines()
        .skip(1)
        .map(|l| {
            l.split('\t')
                .skip(1)
                .map(|v| v.trim().parse().expect("distance"))
                .collect()
        })
        .collect();
    assert_eq!(base.len(), n);

    // Our distance on Chen's descriptors is Chen's distance, entry for entry.
    for (i, (a, row)) in theirs.iter().zip(&base).enumerate() {
        for (j, (b, &d)) in theirs.iter().zip(row).enumerate() {
            assert_eq!(a.distance(b), d, "({i}, {j})");
        }
    }

    // Bytes: identical descriptors, identical images, and the size of what differs.
    let mut identical = 0;
    let mut images_same = 0;
    let mut bytes_differ = 0;
    let mut worst_byte = 0u8;
    let mut worst_gap = 0.0f64;
    let mut inter: Vec<u32> = base
        .iter()
        .enumerate()
        .flat_map(|(i, row)| row[i + 1..].iter().copied())
        .collect();
    inter.sort_unstable();
    let median = f64::from(inter[inter.len() / 2]);
    println!(
        "{:<28} {:>7} {:>10} {:>9} {:>10}",
        "mesh", "images", "bytes off", "max |d|", "d(ours,C)"
    );
    for ((name, _), (a, b)) in shapes.iter().zip(ours.iter().zip(&theirs)) {
        let (ab, bb) = (a.to_bytes(), b.to_bytes());
        let pairs = ab
            .art
            .iter()
            .zip(&bb.art)
            .chain(ab.fd.iter().zip(&bb.fd))
            .chain(ab.cir.iter().zip(&bb.cir))
            .chain(ab.ecc.iter().zip(&bb.ecc));
        let mut off = 0;
        let mut max = 0u8;
        for (x, y) in pairs {
            if x != y {
                off += 1;
                max = max.max(x.abs_diff(*y));
            }
        }
        let mut same = 0;
        for s in 0..10 {
            for v in 0..10 {
                same += usize::from(
                    a.art(s, v) == b.art(s, v)
                        && a.fourier(s, v) == b.fourier(s, v)
                        && a.circularity(s, v) == b.circularity(s, v)
                        && a.eccentricity(s, v) == b.eccentricity(s, v),
                );
            }
        }
        let gap = a.distance(b);
        println!("{name:<28} {same:>7} {off:>10} {max:>9} {gap:>10}");
        identical += usize::from(a == b);
        images_same += same;
        bytes_differ += off;
        worst_byte = worst_byte.max(max);
        worst_gap = worst_gap.max(f64::from(gap) / median);
    }
    println!(
        "{identical} of {n} descriptors byte-identical; {:.2} % of images identical; {bytes_differ} bytes differ, by at most {worst_byte}; largest d(ours, Chen's) is {:.2} % of the median distance between different meshes ({median})",
        100.0 * images_same as f64 / (100 * n) as f64,
        100.0 * worst_gap
    );
    // Floors from the measured agreement: a rasteriser or feature change that moves pixels
    // shows here first.
    assert!(
        identical + 2 >= n,
        "only {identical} of {n} descriptors identical"
    );
    assert!(
        images_same * 1000 >= 995 * 100 * n,
        "{images_same} identical images"
    );
    assert!(
        worst_gap <= 0.02,
        "a descriptor differs by {:.1} % of the median distance",
        100.0 * worst_gap
    );
}
