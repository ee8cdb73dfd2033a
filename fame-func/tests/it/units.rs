//! Unit-level properties: descriptors, normalisations, loader errors.

use fame_func::descriptor::{ShapePoints, point_descriptors};
use fame_func::reference::ReferenceData;
use fame_func::{CategoryModel, FieldSource, FuncError, Normalisation, ScoreScale, hist::BLOCKS};
use fame_geom::sample_surface;
use fame_geom::testutil::{box_chair, box_table};

#[test]
fn descriptors_are_in_unit_range_and_flat_tops_are_planar() {
    let mut shape = box_table();
    sample_surface(&mut shape, 2000, 7);
    let pts = ShapePoints::from_shape(&shape, None);
    let d = point_descriptors(&pts);
    assert_eq!(d.len(), pts.len());
    for row in &d {
        assert!(
            row.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{row:?}"
        );
    }
    // Upward-facing points in the middle of the table top: normal angle 0, height 1, the
    // local PCA is planar with its normal axis vertical.
    let aabb = shape.aabb();
    let c = aabb.center();
    let (mut n, mut planarity, mut scatter) = (0, 0.0, 0.0);
    for (i, p) in pts.positions.iter().enumerate() {
        let mid =
            (p.x - c.x).abs() < 0.2 * aabb.extent().x && (p.y - c.y).abs() < 0.2 * aabb.extent().y;
        if pts.normals[i].z > 0.99 && p.z > aabb.max.z - 1e-4 && mid {
            let r = &d[i];
            assert!(r[0] < 0.01 && r[1] > 0.99, "{r:?}");
            assert!(r[11] < 0.15, "normal axis angle {}", r[11]);
            planarity += r[8];
            scatter += r[9];
            n += 1;
        }
    }
    assert!(n > 10, "only {n} top points");
    // On average (random samples make single neighbourhoods anisotropic; the top is a thin
    // slab, so the radius-0.1 neighbourhood also holds its underside).
    let (planarity, scatter) = (planarity / n as f32, scatter / n as f32);
    assert!(
        planarity > 0.6 && scatter < 0.15,
        "planarity {planarity} scatter {scatter}"
    );
}

#[test]
fn subset_points_only_hold_their_parts() {
    let mut shape = box_chair();
    sample_surface(&mut shape, 600, 1);
    let pts = ShapePoints::from_shape(&shape, Some(&[0, 1]));
    assert!(!pts.is_empty());
    assert!(pts.part_of.iter().all(|&p| p < 2));
    let expected: usize = shape.parts[..2].iter().map(|p| p.samples.len()).sum();
    assert_eq!(pts.len(), expected);
}

fn toy_model(norm: Normalisation) -> CategoryModel {
    CategoryModel {
        category: "toy".parse().unwrap(),
        patch_labels: vec![fame_geom::Label::SITTING],
        training_names: vec![],
        training: vec![],
        labelled: ScoreScale {
            weights: [1.0 / BLOCKS as f64; BLOCKS],
            in_scores: vec![0.90, 0.92, 0.93, 0.95, 0.97],
            out_scores: vec![0.60, 0.70, 0.75, 0.80, 0.85, 0.88, 0.91],
            calibration: [0.0, 0.0],
        },
        predicted: None,
        normalisation: norm,
        k: 5,
        predictor: Default::default(),
        spaces: vec![],
    }
}

#[test]
fn normalisations_are_monotone_and_bounded() {
    for norm in [
        Normalisation::Paper,
        Normalisation::BetaProduct,
        Normalisation::InCategoryCdf,
    ] {
        let m = toy_model(norm);
        let mut last = -1.0;
        for k in 0..=100 {
            let s = 0.5 + 0.5 * f64::from(k) / 100.0;
            let p = m.normalise_raw(s, FieldSource::Labels);
            assert!((0.0..=1.0).contains(&p), "{norm:?} {s} -> {p}");
            assert!(p >= last - 1e-9 || (norm == Normalisation::BetaProduct && last == 0.01));
            last = p;
        }
        assert!(m.normalise_raw(0.99, FieldSource::Labels) > 0.9, "{norm:?}");
        assert!(m.normalise_raw(0.55, FieldSource::Labels) < 0.1, "{norm:?}");
    }
    // The paper's weighted sum with class frequencies 5/12 and 7/12.
    let m = toy_model(Normalisation::Paper);
    let p = m.normalise_raw(0.925, FieldSource::Labels);
    assert!((p - (5.0 * 0.4 + 7.0 * 1.0) / 12.0).abs() < 1e-12, "{p}");
}

#[test]
fn reference_loader_reports_missing_and_malformed_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    match ReferenceData::load(dir.path()) {
        Err(FuncError::Io { path, .. }) => assert!(path.ends_with("patchFeature")),
        other => panic!("expected an Io error, got {other:?}"),
    }
    for sub in ["patchFeature/Backpack", "featureWeight", "categoryScores"] {
        std::fs::create_dir_all(dir.path().join(sub)).expect("mkdir");
    }
    let f = dir
        .path()
        .join("patchFeature/Backpack/Backpack_funcpatch_0_unary_feature_gt.csv");
    std::fs::write(&f, "0.1,0.2\n0.3,x\n").expect("write");
    match ReferenceData::load(dir.path()) {
        Err(FuncError::Parse { path, field, .. }) => {
            assert_eq!(path, f);
            assert_eq!(field, "line 2 column 2");
        }
        other => panic!("expected a Parse error, got {other:?}"),
    }
}
