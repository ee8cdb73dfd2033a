//! The PartNet importer on the project's synthetic fixture (`tests/data/partnet/1234`,
//! written by `tests/data/partnet/make.py` in PartNet's layout; no PartNet data is shipped).

use std::path::{Path, PathBuf};

use fame_geom::io::Limits;
use fame_geom::io::{
    FrameOptions, LabelMap, PartnetLevel, UpSource, is_partnet_dir, read_partnet, read_partnet_with,
};
use fame_geom::{Category, Label, Semantic};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/partnet/1234")
}

fn shipped_map() -> LabelMap {
    LabelMap::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/annotations/label-map.json"),
    )
    .unwrap()
}

fn names(shape: &fame_geom::Shape) -> Vec<&str> {
    shape.parts.iter().map(|p| p.name.as_str()).collect()
}

#[test]
fn the_semantic_level_makes_seat_back_legs_and_arms_parts() {
    assert!(is_partnet_dir(&fixture()));
    let map = shipped_map();
    let import =
        read_partnet(&fixture(), PartnetLevel::Semantic, &map, &Limits::default()).unwrap();
    let mut shape = import.shape;
    assert_eq!(
        names(&shape),
        [
            "chair_back",
            "chair_seat",
            "leg",
            "leg_1",
            "leg_2",
            "leg_3",
            "bar_stretcher",
            "arm_sofa_style",
            "arm_sofa_style_1"
        ]
    );
    assert_eq!(shape.categories, [Category::CHAIR]);
    assert_eq!(import.source_category.as_deref(), Some("Chair"));
    // The back is its surface and its frame merged.
    assert_eq!(shape.parts[0].mesh.triangles().len(), 24);
    let given = map.apply(&mut shape);
    let label = |i: usize| shape.parts[i].label.clone();
    assert_eq!(label(0), Some(Label::LEANING));
    assert_eq!(label(1), Some(Label::SITTING));
    assert_eq!(label(3), Some(Label::SUPPORT));
    assert_eq!(label(6), None, "a stretcher has no function of its own");
    assert_eq!(shape.parts[6].semantic, Some(Semantic::STRETCHER));
    assert_eq!(label(8), Some(Label::HOLDING));
    assert_eq!(given.len(), 9, "{given:?}");
}

#[test]
fn a_depth_cuts_at_that_level() {
    let map = shipped_map();
    let one = read_partnet(&fixture(), PartnetLevel::Depth(1), &map, &Limits::default()).unwrap();
    assert_eq!(
        names(&one.shape),
        ["chair_back", "chair_seat", "chair_base", "chair_arm"]
    );
    let leaves =
        read_partnet(&fixture(), PartnetLevel::Depth(9), &map, &Limits::default()).unwrap();
    assert_eq!(leaves.shape.parts.len(), 10);
}

#[test]
fn it_stands_in_the_canonical_frame() {
    let loaded = read_partnet_with(
        &fixture(),
        PartnetLevel::Semantic,
        &shipped_map(),
        &FrameOptions::default(),
    )
    .unwrap();
    assert_eq!(loaded.up, UpSource::Convention(fame_geom::io::Axis::Y));
    let aabb = loaded.shape.aabb();
    assert!((aabb.extent().z - 0.99).abs() < 1e-5, "{aabb:?}");
    assert_eq!(aabb.min.z, 0.0);
    assert!(fame_geom::is_stable(&loaded.shape));
    let guess = loaded.up_guess.expect("guessed");
    assert_eq!(guess.up, fame_geom::io::Axis::Y, "{guess:?}");
    // The back is behind the seat: the front faces -Y.
    let back = loaded.shape.parts[0].aabb().center().y;
    let seat = loaded.shape.parts[1].aabb().center().y;
    assert!(back > seat, "back {back} seat {seat}");
}

#[test]
fn errors_name_the_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let map = LabelMap::default();
    let err = read_partnet(dir.path(), PartnetLevel::Semantic, &map, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("result.json") && err.contains("missing"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("result.json"),
        r#"[{"name": "chair", "children": [{"name": "leg", "objs": ["../x"]}]}]"#,
    )
    .unwrap();
    let err = read_partnet(dir.path(), PartnetLevel::Semantic, &map, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("[0].children[0].objs[0]"), "{err}");
    std::fs::write(
        dir.path().join("result.json"),
        r#"[{"name": "chair", "children": [{"name": "leg", "objs": ["new-0"]}]}]"#,
    )
    .unwrap();
    let err = read_partnet(dir.path(), PartnetLevel::Semantic, &map, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("new-0.obj"), "{err}");
}
