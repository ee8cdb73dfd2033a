//! A digest of the contacts detected on every shape of a folder of GLBs (their own contacts
//! removed first), to check that a change to detection keeps its output bit for bit, and its
//! time: `cargo run --release -p fame-geom --example contact_digest -- data/library`.

use std::hash::{Hash, Hasher};

use fame_geom::io::{find_glb_files, read_glb};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/library".into());
    let mut shapes = Vec::new();
    for path in find_glb_files(std::path::Path::new(&dir))? {
        let mut shape = read_glb(&path)?;
        shape.contacts.clear();
        shapes.push(shape);
    }
    let start = std::time::Instant::now();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    let mut count = 0usize;
    for shape in &shapes {
        for contact in fame_geom::detect_contacts(shape, &fame_geom::ContactParams::default()) {
            count += 1;
            contact.parts.hash(&mut hasher);
            for c in contact.position.to_array() {
                c.to_bits().hash(&mut hasher);
            }
        }
    }
    println!(
        "{} shapes, {count} contacts, digest {:016x}, {:.2} s detecting",
        shapes.len(),
        hasher.finish(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
