//! How often [`fame_geom::guess_up`] finds the up axis of the shapes in a folder of FAME GLBs
//! (canonical, +Z up), each turned so that each of the six axes is its file's up:
//! `cargo run --release -p fame-geom --example up_guess -- data/library`.

use fame_geom::io::{Axis, find_glb_files, orientation, read_glb, rotate_shape};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/library".into());
    let verbose = std::env::args().any(|a| a == "-v");
    let (mut right, mut total) = (0usize, 0usize);
    let mut upright_right = 0usize;
    for path in find_glb_files(std::path::Path::new(&dir))? {
        let shape = read_glb(&path)?;
        for truth in Axis::ALL {
            let mut file = shape.clone();
            rotate_shape(&mut file, &orientation(truth, None)?.transpose());
            let guess = fame_geom::guess_up(&file);
            total += 1;
            if std::env::var_os("UP_DUMP").is_some() {
                println!(
                    "DUMP {} {} {} {:.4}",
                    path.display(),
                    truth,
                    guess.up,
                    guess.confidence
                );
            }
            if guess.up == truth {
                right += 1;
                if truth == Axis::Z {
                    upright_right += 1;
                }
            } else if verbose && truth == Axis::Z {
                println!(
                    "{}: guessed {} ({:.2})",
                    path.display(),
                    guess.up,
                    guess.confidence
                );
                for c in &guess.candidates {
                    println!("   {c:?}");
                }
            }
        }
    }
    println!(
        "{right} of {total} right ({:.1} %); upright files {upright_right} of {}",
        100.0 * right as f64 / total as f64,
        total / 6
    );
    Ok(())
}
