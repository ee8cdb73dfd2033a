//! OBJ import with a sidecar (on a real Sweet Home 3D model), OBJ export, PLY export.

use std::path::{Path, PathBuf};

use fame_geom::io::{
    LabelledPoint, PLY_POINT_BYTES, read_obj, shape_points, write_obj, write_points_ply,
};
use fame_geom::math::Vector;
use fame_geom::{Category, Label, Sample, testutil};

/// Reads `key#index` values of a Sweet Home 3D catalog for the entry whose model is `model`.
fn catalog_size_m(catalog: &Path, model: &str) -> [f32; 3] {
    let text = std::fs::read_to_string(catalog).unwrap();
    let index = text
        .lines()
        .find_map(|l| {
            l.strip_prefix("model#")
                .and_then(|r| r.split_once('='))
                .filter(|(_, m)| *m == model)
        })
        .map(|(i, _)| i.to_owned())
        .expect("model in catalog");
    let value = |key: &str| -> f32 {
        let prefix = format!("{key}#{index}=");
        let cm: f32 = text
            .lines()
            .find_map(|l| l.strip_prefix(&prefix))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        cm / 100.0
    };
    [value("width"), value("depth"), value("height")]
}

fn wheelbarrow(shared: &Path) -> (PathBuf, [f32; 3]) {
    let root = shared.join("data/sweethome3d-furniture/BlendSwap-CC-0");
    let size = catalog_size_m(
        &root.join("PluginFurnitureCatalog.properties"),
        "/blendswap-cc-0/wheelbarrow/wheelbarrow.obj",
    );
    (
        root.join("blendswap-cc-0/wheelbarrow/wheelbarrow.obj"),
        size,
    )
}

#[test]
fn sweet_home_wheelbarrow_imports_upright_with_catalog_size() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let (obj, size) = wheelbarrow(&shared);
    assert!(
        (Vector::from(size) - Vector::new(1.663, 0.598, 0.567)).length() < 1e-6,
        "{size:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let sidecar = dir.path().join("wheelbarrow.fame.json");
    let text = serde_json::json!({
        "format": "fame-sidecar/1",
        "categories": ["handcart"],
        "up": "y",
        "size": size,
        "split": [{"group": "Handles_Mesh", "by": "material"}],
        "parts": [
            {"name": "wheel", "groups": ["Wheel_Circle.002", "WheelHub_Circle.000"], "label": "rolling"},
            {"name": "barrow", "groups": ["Barrow_Plane"], "label": "storage"},
            {"name": "grips", "groups": ["Handles_Mesh.Rubber_Handles"], "label": "holding"},
        ],
        "drop": ["BottomScrew_Circle"],
        "contacts": [{"parts": ["wheel", "Handles_Mesh.Plug_rusty"], "position": [0.5, 0.0, 0.2]}],
    });
    std::fs::write(&sidecar, serde_json::to_string_pretty(&text).unwrap()).unwrap();
    let import = read_obj(&obj, Some(&sidecar)).unwrap();
    let shape = &import.shape;
    assert_eq!(
        import.report.groups,
        [
            "WheelHub_Circle.000",
            "Barrow_Plane",
            "Handles_Mesh",
            "BottomScrew_Circle",
            "Wheel_Circle.002"
        ]
    );
    assert_eq!(import.report.unlisted_groups, ["Handles_Mesh.Plug_rusty"]);
    assert_eq!(shape.name, "wheelbarrow");
    assert_eq!(shape.categories, [Category::HANDCART]);
    let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["wheel", "barrow", "grips", "Handles_Mesh.Plug_rusty"]
    );
    assert_eq!(shape.parts[3].label, None);
    assert!(
        shape
            .parts
            .iter()
            .all(|p| !p.mesh.is_empty() && p.samples.is_empty())
    );
    assert_eq!(shape.contacts.len(), 1);
    assert_eq!(shape.contacts[0].position, Vector::new(0.5, 0.0, 0.2));
    let aabb = shape.aabb();
    let extent = aabb.extent();
    for axis in 0..3 {
        assert!(
            (extent[axis] - size[axis]).abs() < 1e-4,
            "axis {axis}: {extent} vs {size:?}"
        );
    }
    assert_eq!(aabb.min.z, 0.0);
    assert!(
        aabb.center().x.abs() < 1e-5 && aabb.center().y.abs() < 1e-5,
        "{aabb:?}"
    );
    // Upright: the wheel is at the bottom and the barrow above its lowest point.
    let wheel = shape.part_by_name("wheel").unwrap().aabb();
    let barrow = shape.part_by_name("barrow").unwrap().aabb();
    assert!(wheel.min.z < 1e-4, "{wheel:?}");
    assert!(barrow.max.z > 0.9 * size[2], "{barrow:?}");
    assert!(barrow.min.z > wheel.min.z + 0.1, "{barrow:?} {wheel:?}");
}

#[test]
fn sidecar_errors_name_the_sidecar_and_field() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let (obj, _) = wheelbarrow(&shared);
    let dir = tempfile::tempdir().unwrap();
    let sidecar = dir.path().join("bad.fame.json");
    let cases = [
        (
            r#"{"format": "fame-sidecar/1", "upp": "y"}"#,
            "upp",
            "unknown field",
        ),
        (
            r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["Wheel"]}]}"#,
            "parts[0].groups[0]",
            "no group \"Wheel\"",
        ),
        (
            r#"{"format": "fame-sidecar/1", "parts": [{"name": "w", "groups": ["Wheel_Circle.002"], "label": "rollin"}]}"#,
            "parts[0].label",
            "did you mean \"rolling\"",
        ),
    ];
    for (text, field, what) in cases {
        std::fs::write(&sidecar, text).unwrap();
        let err = read_obj(&obj, Some(&sidecar)).unwrap_err().to_string();
        assert!(
            err.starts_with(&format!("{}: {field}: ", sidecar.display())),
            "{err}"
        );
        assert!(err.contains(what), "{err}");
    }
}

#[test]
fn obj_export_reimports_to_the_same_parts() {
    let dir = tempfile::tempdir().unwrap();
    for shape in [testutil::box_chair(), testutil::box_cart()] {
        let path = dir.path().join(format!("{}.obj", shape.name));
        write_obj(&shape, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("label rolling") || text.contains("label sitting"));
        let back = read_obj(&path, None).unwrap();
        assert!(back.report.sidecar.is_none());
        let names = |s: &fame_geom::Shape| {
            s.parts
                .iter()
                .map(|p| (p.name.clone(), p.mesh.triangles().len()))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&back.shape), names(&shape));
        let (a, b) = (shape.aabb().extent(), back.shape.aabb().extent());
        assert!((a - b).length() < 1e-5);
    }
}

#[test]
fn ply_export_writes_header_and_records() {
    let mut shape = testutil::box_cart();
    for part in &mut shape.parts {
        for k in 0..5 {
            part.samples.push(Sample {
                position: Vector::splat(k as f32),
                normal: Vector::Z,
                triangle: k,
            });
        }
    }
    let points: Vec<LabelledPoint> = shape_points(&shape);
    assert_eq!(points.len(), 5 * shape.parts.len());
    assert_eq!(points[5].part, shape.parts[1].id);
    assert_eq!(points[0].label, Some(Label::STORAGE));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cart.ply");
    write_points_ply(&points, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    assert!(header.contains("element vertex 35\n"));
    assert!(
        header.contains("comment label 4 storage\n")
            && header.contains("comment label 5 rolling\n"),
        "{header}"
    );
    assert!(
        header.contains("property uint part_id\nproperty int label_id\nproperty int semantic_id\n")
    );
    assert_eq!(bytes.len() - end, 35 * PLY_POINT_BYTES);
    // The frame (part 1) is unlabelled and, like every fixture part, has no semantic name.
    let record = &bytes[end + 5 * PLY_POINT_BYTES..end + 6 * PLY_POINT_BYTES];
    assert_eq!(i32::from_le_bytes(record[28..32].try_into().unwrap()), -1);
    assert_eq!(i32::from_le_bytes(record[32..36].try_into().unwrap()), -1);
}
