//! Floors for the up-axis guess ([`fame_geom::guess_up`]) on the shipped library: every
//! shape turned so that each of the six axes is its file's up. The figures are printed by
//! `cargo run --release -p fame-geom --example up_guess -- data/library`.

use std::collections::BTreeMap;
use std::path::Path;

use fame_geom::io::{Axis, GUESS_CONFIDENCE, find_glb_files, orientation, read_glb, rotate_shape};

#[test]
fn the_guess_finds_up_on_the_library_above_its_floors() {
    let library = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    // Per category: (right, confident, confident and right, total).
    let mut per: BTreeMap<String, [usize; 4]> = BTreeMap::new();
    for path in find_glb_files(&library).unwrap() {
        let category = path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let shape = read_glb(&path).unwrap();
        for truth in Axis::ALL {
            let mut file = shape.clone();
            rotate_shape(&mut file, &orientation(truth, None).unwrap().transpose());
            let guess = fame_geom::guess_up(&file);
            let slot = per.entry(category.clone()).or_default();
            let right = guess.up == truth;
            let confident = guess.confidence >= GUESS_CONFIDENCE;
            slot[0] += usize::from(right);
            slot[1] += usize::from(confident);
            slot[2] += usize::from(confident && right);
            slot[3] += 1;
        }
    }
    let sum = |cats: &[&str]| {
        per.iter()
            .filter(|(c, _)| cats.is_empty() || cats.contains(&c.as_str()))
            .fold([0usize; 4], |mut a, (_, v)| {
                for i in 0..4 {
                    a[i] += v[i];
                }
                a
            })
    };
    let all = sum(&[]);
    let seating = sum(&["chair", "table", "desk", "sofa", "stool", "bench"]);
    let accuracy = all[0] as f64 / all[3] as f64;
    let precision = all[2] as f64 / all[1] as f64;
    let seating_accuracy = seating[0] as f64 / seating[3] as f64;
    println!(
        "up guess: {:.3} right over {} files; {:.3} right among the {:.3} confident; \
         chairs, tables, desks, sofas, stools, benches {:.3}",
        accuracy,
        all[3],
        precision,
        all[1] as f64 / all[3] as f64,
        seating_accuracy
    );
    // Measured 0.747, 0.857 (of 0.635 confident), 0.970.
    assert!(accuracy >= 0.73, "accuracy {accuracy}");
    assert!(precision >= 0.84, "precision {precision}");
    assert!(seating_accuracy >= 0.95, "seating {seating_accuracy}");
}
