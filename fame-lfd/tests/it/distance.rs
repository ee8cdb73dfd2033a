//! The distance: identity, symmetry, ranking, and the fast implementation against a
//! straightforward one.

use crate::descriptors;
use fame_lfd::{
    ART_COEFFS, CAMERA_SETS, DescriptorBytes, FD_COEFFS, IMAGES, LightFieldDescriptor, ROTATIONS,
    VIEWS, align_table,
};
use proptest::prelude::*;

#[test]
fn distance_to_itself_is_zero_and_symmetric() {
    let d = descriptors();
    for a in d {
        assert_eq!(a.distance(a), 0);
        for b in d {
            assert_eq!(a.distance(b), b.distance(a));
        }
    }
    assert!(d[0].distance(&d[1]) > 0);
}

#[test]
fn chair_is_nearer_a_chair_than_a_table() {
    let [chair, chair2, table] = descriptors();
    let (cc, ct, c2t) = (
        chair.distance(chair2),
        chair.distance(table),
        chair2.distance(table),
    );
    eprintln!("chair-chair2 {cc}, chair-table {ct}, chair2-table {c2t}");
    assert!(cc < ct && cc < c2t);
}

/// v1.8's distance written out plainly: every camera-set pair, every rotation, every view.
fn reference_distance(a: &LightFieldDescriptor, b: &LightFieldDescriptor) -> u32 {
    let table = align_table();
    let view = |sa: usize, va: usize, sb: usize, vb: usize| -> u32 {
        let art: u32 = a
            .art(sa, va)
            .iter()
            .zip(b.art(sb, vb))
            .map(|(x, y)| u32::from(x.abs_diff(*y)))
            .sum();
        let fd: u32 = a
            .fourier(sa, va)
            .iter()
            .zip(b.fourier(sb, vb))
            .map(|(x, y)| u32::from(x.abs_diff(*y)))
            .sum();
        let cir = u32::from(a.circularity(sa, va).abs_diff(b.circularity(sb, vb)));
        let ecc = u32::from(a.eccentricity(sa, va).abs_diff(b.eccentricity(sb, vb)));
        art + 2 * fd + 2 * cir + ecc
    };
    let mut best = u32::MAX;
    for sa in 0..CAMERA_SETS {
        for sb in 0..CAMERA_SETS {
            for rot in table.iter().take(ROTATIONS) {
                let s: u32 = (0..VIEWS)
                    .map(|m| view(sa, usize::from(rot[m]), sb, m))
                    .sum();
                best = best.min(s);
            }
        }
    }
    best
}

fn descriptor_from(bytes: &[u8]) -> LightFieldDescriptor {
    let n = IMAGES;
    let b = DescriptorBytes {
        art: bytes[..n * ART_COEFFS].to_vec(),
        fd: bytes[n * ART_COEFFS..n * (ART_COEFFS + FD_COEFFS)].to_vec(),
        cir: bytes[n * (ART_COEFFS + FD_COEFFS)..n * (ART_COEFFS + FD_COEFFS + 1)].to_vec(),
        ecc: bytes[n * (ART_COEFFS + FD_COEFFS + 1)..].to_vec(),
    };
    LightFieldDescriptor::from_bytes(&b).expect("valid lengths")
}

const DESCRIPTOR_BYTES: usize = IMAGES * (ART_COEFFS + FD_COEFFS + 2);

#[test]
fn fast_distance_equals_reference_on_shapes() {
    let d = descriptors();
    for a in d {
        for b in d {
            assert_eq!(a.distance(b), reference_distance(a, b));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Independent random descriptors: large distances, extreme bytes.
    #[test]
    fn fast_distance_equals_reference_on_random_descriptors(
        a in proptest::collection::vec(any::<u8>(), DESCRIPTOR_BYTES),
        b in proptest::collection::vec(any::<u8>(), DESCRIPTOR_BYTES),
    ) {
        let (a, b) = (descriptor_from(&a), descriptor_from(&b));
        let d = a.distance(&b);
        prop_assert_eq!(d, reference_distance(&a, &b));
        prop_assert_eq!(d, b.distance(&a));
    }

    /// A descriptor against a perturbed copy: small distances, where the pruning of
    /// camera-set pairs matters.
    #[test]
    fn fast_distance_equals_reference_on_near_descriptors(
        a in proptest::collection::vec(any::<u8>(), DESCRIPTOR_BYTES),
        noise in proptest::collection::vec((0usize..DESCRIPTOR_BYTES, any::<u8>()), 0..200),
    ) {
        let mut b = a.clone();
        for (i, v) in noise {
            b[i] = v;
        }
        let (a, b) = (descriptor_from(&a), descriptor_from(&b));
        prop_assert_eq!(a.distance(&b), reference_distance(&a, &b));
        prop_assert_eq!(a.distance(&a), 0);
    }
}

/// Every alignment of these two costs more than `u16::MAX`: the saturating u16 search
/// hands over to the exact u32 sum, and `distance_capped` still cuts at the cap.
#[test]
fn distances_beyond_u16_are_exact() {
    let zeros = descriptor_from(&[0; DESCRIPTOR_BYTES]);
    let full = descriptor_from(&[255; DESCRIPTOR_BYTES]);
    // Ten views of 35 + 1 bytes of weight 1 and 10 + 1 of weight 2, all 255 apart.
    let expected = 10 * (36 + 2 * 11) * 255;
    assert!(expected > u32::from(u16::MAX));
    assert_eq!(zeros.distance(&full), expected);
    assert_eq!(full.distance(&zeros), expected);
    assert_eq!(reference_distance(&zeros, &full), expected);
    assert_eq!(zeros.distance_capped(&full, 70_000), 70_000);
    // Half the bytes far apart: sums on both sides of 2^16 - 1 across alignments.
    let mut half = [0u8; DESCRIPTOR_BYTES];
    for (i, b) in half.iter_mut().enumerate() {
        *b = if i % 3 == 0 { 255 } else { (i % 7) as u8 };
    }
    let half = descriptor_from(&half);
    assert_eq!(half.distance(&full), reference_distance(&half, &full));
    assert_eq!(half.distance(&zeros), reference_distance(&half, &zeros));
}
