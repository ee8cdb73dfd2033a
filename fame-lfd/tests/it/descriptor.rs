//! Descriptor properties: invariance, serialisation, plausible features, bad input.

use crate::descriptors;
use fame_geom::math::Vector;
use fame_geom::testutil::{box_chair, box_part};
use fame_geom::{PartTransform, Shape};
use fame_lfd::{DescriptorBytes, LightFieldDescriptor};

#[test]
fn exact_translation_and_scale_give_the_same_descriptor() {
    let chair = box_chair();
    let mut moved = chair.clone();
    moved.transform(&PartTransform {
        scale: Vector::splat(2.0),
        translation: Vector::new(1.0, -3.0, 0.5),
    });
    let a = &descriptors()[0];
    let b = LightFieldDescriptor::from_shape(&moved).expect("descriptor");
    assert_eq!(a, &b);
    let mut scaled = chair;
    scaled.transform(&PartTransform {
        scale: Vector::splat(3.7),
        translation: Vector::new(0.3, 0.7, -1.1),
    });
    let c = LightFieldDescriptor::from_shape(&scaled).expect("descriptor");
    eprintln!("d(chair, chair x3.7 moved) = {}", a.distance(&c));
    assert_eq!(a.distance(&c), 0);
}

#[test]
fn bytes_and_serde_round_trip() {
    let a = &descriptors()[0];
    let bytes: DescriptorBytes = a.to_bytes();
    assert_eq!(
        (
            bytes.art.len(),
            bytes.fd.len(),
            bytes.cir.len(),
            bytes.ecc.len()
        ),
        (3500, 1000, 100, 100)
    );
    assert_eq!(&LightFieldDescriptor::from_bytes(&bytes).expect("valid"), a);
    let json = serde_json::to_string(a).expect("serialise");
    let back: LightFieldDescriptor = serde_json::from_str(&json).expect("deserialise");
    assert_eq!(&back, a);
    let mut bad = bytes;
    bad.fd.pop();
    assert!(LightFieldDescriptor::from_bytes(&bad).is_err());
}

#[test]
fn features_are_plausible() {
    let a = &descriptors()[0];
    // Every view of a chair covers pixels: some circularity and a first ART coefficient.
    for set in 0..10 {
        for view in 0..10 {
            assert!(a.circularity(set, view) > 0, "set {set} view {view}");
            assert!(a.art(set, view).iter().any(|&v| v > 0));
        }
    }
}

#[test]
fn empty_and_flat_inputs() {
    assert!(LightFieldDescriptor::from_shape(&Shape::new("empty")).is_err());
    // A flat square: some views see it edge-on (nothing, or a line) and must not panic.
    let mut flat = Shape::new("flat");
    flat.parts
        .push(box_part(0, "sheet", [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], None));
    let d = LightFieldDescriptor::from_shape(&flat).expect("descriptor");
    assert_eq!(d.distance(&d), 0);
}
