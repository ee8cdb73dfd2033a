//! Cases that failed once, kept so that they keep passing.

use fame_geom::Shape;

use crate::library::{library, trained};
use crate::partial_props::check_invariance;

fn shape(name: &str) -> Option<&'static Shape> {
    let found = library()?.iter().find(|s| s.name == name);
    if found.is_none() {
        eprintln!("skipping: {name} is not in the library");
    }
    found
}

/// Issue 14, item 0: the bedside table scaled by a quarter and lifted by 0.85 scored
/// 0.9327 against 0.9383 under the box model. A flat surface's curvature descriptor sits on a
/// histogram bin edge, and the sign of a rounding error picked its bin.
#[test]
fn bedside_table_scaled_and_lifted_scores_the_same() {
    let Some((kb, _)) = trained() else { return };
    let Some(s) = shape("table_bedside_table") else {
        return;
    };
    check_invariance(kb, s, 0.25, [0.0, 0.0, 0.851_162_1]);
}

/// The two cases proptest recorded in `proptest-regressions/partial_props.txt`, by name
/// (the recorded `pick` indexes the library's shapes of at most 8 parts, a list that changes
/// when the library grows: 578 and 951 were these two cabinets among 93 shapes).
#[test]
fn recorded_invariance_cases_hold() {
    let Some((kb, _)) = trained() else { return };
    for (name, scale, t) in [
        ("cabinet_akurum_0019", 0.25, [0.313_725_4, 0.0, 0.0]),
        (
            "cabinet_akurum_0021",
            1.077_626_5,
            [0.352_404_53, -2.861_672_6, 0.0],
        ),
    ] {
        if let Some(s) = shape(name) {
            check_invariance(kb, s, scale, t);
        }
    }
}

/// The case proptest recorded for the predicted fields
/// (`predicted_scores_are_invariant_to_translation_and_uniform_scale`, pick 523): two samples
/// of the scaled cabinet saw a third one at the very start of their column-12 ray, so their
/// ray distance dropped from "no hit" (1) to 0.008; the vase model's predictor turned that
/// into field weights that moved by up to 0.77, which moved the vase score by 1.5e-3. The
/// ray's start is now soft, and the case holds within
/// [`crate::partial_props::INVARIANCE_TOLERANCE`].
#[test]
fn recorded_predicted_invariance_cases_hold() {
    for (name, scale, t) in [
        (
            "cabinet_lillagen_0933",
            0.280_638_28,
            [2.505_051_6, 0.0, 0.0],
        ),
        (
            "cabinet_lillagen_0933",
            0.280_638_28,
            [2.505_051_6, 1.569_771_8, 0.752_245_84],
        ),
    ] {
        if let Some(s) = shape(name) {
            crate::partial_props::check_predicted_invariance(
                crate::library::default_kb(),
                s,
                scale,
                t,
            );
        }
    }
}
