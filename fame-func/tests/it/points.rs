//! Scoring point sets (`.pts` + `.seg`, as ShapeNet-Part ships them): the library's shapes
//! sampled at ShapeNet-Part's 2,500 points without normals, scored unlabelled by the built-in
//! knowledge base, against the same shapes scored as surfaces the same way.

use std::path::Path;

use fame_func::{Categories, KnowledgeBase, PartialParams, Patches, ScoreOptions};
use fame_geom::Shape;

/// `shape` as a user's unlabelled file arrives: no categories, labels or stored fields.
fn unlabelled(shape: &Shape) -> Shape {
    let mut s = shape.clone();
    s.categories.clear();
    for p in &mut s.parts {
        p.label = None;
        p.semantic = None;
        p.sample_fields.clear();
    }
    s
}

/// Writes `shape` sampled at `count` points as `<dir>/<stem>.pts` + `.seg`
/// ([`fame_geom::testutil::point_set_files`], without normals).
fn write_pts(dir: &Path, stem: &str, shape: &Shape, count: usize) -> std::path::PathBuf {
    let (pts, seg, _) = fame_geom::testutil::point_set_files(shape, count, 11, false);
    let path = dir.join(format!("{stem}.pts"));
    std::fs::write(&path, pts).unwrap();
    std::fs::write(path.with_extension("seg"), seg).unwrap();
    path
}

#[test]
fn point_sets_score_like_their_surfaces() {
    let Some(lib) = crate::library::library() else {
        return;
    };
    let kb = KnowledgeBase::default_model().unwrap();
    let params = PartialParams {
        score: ScoreOptions {
            patches: Patches::Predicted,
            categories: Categories::All,
            // Each library shape's own training data is left out (by its parts' origins).
            leave_out_ancestors: true,
        },
        ..PartialParams::for_any_category()
    };
    let dir = tempfile::tempdir().unwrap();
    // Every third shape of the tests' library sample: 40 shapes over every category.
    let shapes: Vec<&Shape> = lib.iter().step_by(3).collect();
    let (mut same_judged, mut right_mesh, mut right_points) = (0usize, 0usize, 0usize);
    let mut gaps = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let truth = shape.categories.first().map(|c| c.as_str().to_owned());
        let mut mesh = unlabelled(shape);
        fame_func::prepare(&mut mesh, 0).unwrap();
        let path = write_pts(dir.path(), &format!("s{i}"), shape, 2500);
        let mut points = unlabelled(&fame_func::load(&path).unwrap());
        assert!(points.is_point_set());
        assert_eq!(
            points.contacts.is_empty(),
            mesh.contacts.is_empty(),
            "{}: contacts on one of points and surfaces only",
            shape.name
        );
        // The same part order: the points' parts carry the surfaces' origins.
        for (p, q) in points.parts.iter_mut().zip(&shape.parts) {
            p.origin.clone_from(&q.origin);
        }
        let on_mesh = kb.partial_match(&mesh, &params).unwrap();
        let on_points = kb.partial_match(&points, &params).unwrap();
        let judged = |m: &fame_func::PartialMatch| {
            m.judged_category().map(|c| c.category.as_str().to_owned())
        };
        let (jm, jp) = (judged(&on_mesh), judged(&on_points));
        same_judged += usize::from(jm == jp);
        right_mesh += usize::from(jm.is_some() && jm == truth);
        right_points += usize::from(jp.is_some() && jp == truth);
        gaps.push((on_mesh.plausibility - on_points.plausibility).abs());
        assert!((0.0..=1.0).contains(&on_points.plausibility));
    }
    let n = shapes.len();
    gaps.sort_by(f64::total_cmp);
    let median_gap = gaps[n / 2];
    println!(
        "{n} library shapes as 2,500 points: judged category as on the surface {same_judged}/{n}, \
         right on surfaces {right_mesh}/{n}, right on points {right_points}/{n}, \
         plausibility gap median {median_gap:.3}, mean {:.3}",
        gaps.iter().sum::<f64>() / n as f64
    );
    // Floors under the figures measured when point sets came in (31/40, 15 and 16 of 40,
    // median gap 0.014, mean 0.085).
    assert!(same_judged * 100 >= n * 65, "{same_judged} of {n}");
    assert!(
        right_points + 3 >= right_mesh,
        "{right_points} against {right_mesh}"
    );
    assert!(median_gap <= 0.04, "{median_gap}");
    assert!(gaps.iter().sum::<f64>() / n as f64 <= 0.15);
}
