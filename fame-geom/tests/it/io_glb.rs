//! The canonical GLB: exact round trips, plain glTF input, and refusal of broken files.

use std::path::Path;

use fame_geom::io::{glb_to_vec, read_glb, read_glb_slice, write_glb};
use fame_geom::math::Vector;
use fame_geom::{
    Contact, Label, Mesh, Part, PartId, Sample, Semantic, Shape, SymmetryGroup, testutil,
};
use proptest::prelude::*;
use serde_json::{Value, json};

/// Fills every part with a few hand-made samples (odd values, to catch any decimal rounding).
fn with_samples(mut shape: Shape) -> Shape {
    for (k, part) in shape.parts.iter_mut().enumerate() {
        for i in 0..(k as u32 + 1) {
            let t = i as f32 * 0.1234567 + 1e-7;
            part.samples.push(Sample {
                position: Vector::new(t, -t / 3.0, 0.1 + t * t),
                normal: Vector::new(0.6, 0.0, -0.8),
                triangle: i % 12,
            });
        }
        part.origin = Some(format!("origin_of_{k}"));
        part.semantic = match k % 3 {
            0 => Some(Semantic::LEG),
            1 => Some(Semantic::try_new("spoke").unwrap()),
            _ => None,
        };
        if k % 2 == 0 {
            let n = part.samples.len();
            part.sample_fields
                .insert("chair/0".into(), (0..n).map(|i| i as f32 / 7.0).collect());
            part.sample_fields
                .insert("table/2".into(), vec![f32::MIN_POSITIVE; n]);
        }
    }
    shape
}

/// Splits a GLB into its JSON and BIN chunks.
fn split_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin = if bytes.len() > 20 + json_len {
        bytes[28 + json_len..].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// Builds a GLB from a JSON value and a BIN chunk.
fn join_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json_bytes = serde_json::to_vec(json).unwrap();
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json_bytes.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}

fn check_round_trip(shape: &Shape) {
    let bytes = glb_to_vec(shape).unwrap();
    let back = read_glb_slice(&bytes, Path::new("mem.glb")).unwrap();
    assert_eq!(&back, shape);
    for (a, b) in shape.parts.iter().zip(&back.parts) {
        let bits = |m: &Mesh| {
            m.vertices()
                .iter()
                .flat_map(|v| v.to_array())
                .map(f32::to_bits)
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a.mesh), bits(&b.mesh), "vertex bits of {}", a.name);
        let sample_bits = |p: &Part| {
            p.samples
                .iter()
                .flat_map(|s| s.position.to_array().into_iter().chain(s.normal.to_array()))
                .map(f32::to_bits)
                .collect::<Vec<_>>()
        };
        assert_eq!(sample_bits(a), sample_bits(b));
    }
}

#[test]
fn fixtures_round_trip_exactly_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    for shape in [
        testutil::cube(),
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ] {
        let mut shape = with_samples(shape);
        shape.parts[0].label = Some(Label::try_new("propeller").unwrap());
        let path = dir.path().join(format!("{}.glb", shape.name));
        write_glb(&shape, &path).unwrap();
        let back = read_glb(&path).unwrap();
        assert_eq!(shape, back);
        check_round_trip(&shape);
    }
}

#[test]
fn written_file_is_valid_viewable_gltf() {
    let shape = testutil::box_chair();
    let bytes = glb_to_vec(&shape).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    assert_eq!(gltf.meshes().count(), shape.parts.len());
    for mesh in gltf.meshes() {
        let primitive = mesh.primitives().next().unwrap();
        let position = primitive.get(&gltf::Semantic::Positions).unwrap();
        assert!(position.min().is_some() && position.max().is_some());
        let color = primitive
            .material()
            .pbr_metallic_roughness()
            .base_color_factor();
        assert_eq!(color[3], 1.0);
    }
    let seat = gltf.meshes().find(|m| m.name() == Some("seat")).unwrap();
    let material = seat.primitives().next().unwrap().material();
    assert_eq!(material.name(), Some("fame:sitting"));
    let (json, _) = split_glb(&bytes);
    assert_eq!(json["scenes"][0]["extras"]["fame"]["format"], "fame-glb/1");
    assert_eq!(json["nodes"][1]["extras"]["fame"]["label"], "sitting");
}

fn small_shape() -> impl Strategy<Value = Shape> {
    let part = (
        prop::collection::vec(prop::array::uniform3(-1e3f32..1e3), 3..8),
        prop::collection::vec(prop::array::uniform3(0u32..3), 0..6),
        prop::option::of(0usize..Label::KNOWN.len()),
        prop::collection::vec((prop::array::uniform3(-10f32..10.0), 0u32..100), 0..4),
    );
    (
        prop::collection::vec(part, 1..5),
        prop::collection::vec(
            (0usize..5, 0usize..5, prop::array::uniform3(-5f32..5.0)),
            0..4,
        ),
    )
        .prop_map(|(parts, contacts)| {
            let mut shape = Shape::new("random");
            let n = parts.len();
            for (k, (vertices, triangles, label, samples)) in parts.into_iter().enumerate() {
                let vertices: Vec<Vector> = vertices.into_iter().map(Vector::from).collect();
                let mesh = Mesh::try_new(vertices, triangles).unwrap();
                let mut part = Part::new(PartId(10 * k as u32 + 3), format!("p{k}"), mesh);
                part.label = label.map(|l| Label::try_new(Label::KNOWN[l]).unwrap());
                part.samples = samples
                    .into_iter()
                    .map(|(p, t)| Sample {
                        position: Vector::from(p),
                        normal: Vector::from(p).normalize_or_zero(),
                        triangle: t,
                    })
                    .collect();
                shape.parts.push(part);
            }
            for (a, b, p) in contacts {
                let (a, b) = (a % n, b % n);
                if a != b {
                    shape.contacts.push(Contact::new(
                        Vector::from(p),
                        shape.parts[a].id,
                        shape.parts[b].id,
                    ));
                }
            }
            if n >= 2 {
                shape
                    .symmetry
                    .push(SymmetryGroup::new([shape.parts[0].id, shape.parts[1].id]));
            }
            shape
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_shapes_round_trip(shape in small_shape()) {
        check_round_trip(&shape);
    }
}

#[test]
fn plain_gltf_without_extras_loads_upright() {
    // One triangle in glTF's Y-up frame, under a node translated by (10, 0, 0) and a mesh
    // node with no name (the mesh's name is used).
    let mut bin = Vec::new();
    for x in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0] {
        bin.extend_from_slice(&x.to_le_bytes());
    }
    let json = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"translation": [10.0, 0.0, 0.0], "children": [1]}, {"mesh": 0}],
        "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 2.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36}],
    });
    let bytes = join_glb(&json, &bin);
    let shape = read_glb_slice(&bytes, Path::new("some/plain_thing.glb")).unwrap();
    assert_eq!(shape.name, "plain_thing");
    assert_eq!(shape.parts.len(), 1);
    assert_eq!(shape.parts[0].name, "tri");
    assert_eq!(shape.parts[0].label, None);
    let aabb = shape.aabb();
    // Y-up height 2 becomes Z-up height 2; centred in x and y; on the ground.
    assert_eq!(aabb.min.z, 0.0);
    assert!((aabb.max.z - 2.0).abs() < 1e-6, "{aabb:?}");
    assert!(
        (aabb.min.x + 0.5).abs() < 1e-6 && (aabb.max.x - 0.5).abs() < 1e-6,
        "{aabb:?}"
    );

    // The same as a .gltf with an embedded base64 buffer.
    let mut json = json;
    let b64 = base64_encode(&bin);
    json["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
    let text = serde_json::to_vec(&json).unwrap();
    let again = read_glb_slice(&text, Path::new("plain_thing.gltf")).unwrap();
    assert_eq!(again, shape);
}

fn base64_encode(bytes: &[u8]) -> String {
    const TABLE: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, b)| n | u32::from(*b) << (16 - 8 * i));
        for i in 0..=chunk.len() {
            out.push(TABLE[(n >> (18 - 6 * i) & 63) as usize] as char);
        }
    }
    while !out.len().is_multiple_of(4) {
        out.push('=');
    }
    out
}

#[test]
fn truncated_and_corrupted_bytes_give_errors_naming_the_file() {
    let bytes = glb_to_vec(&with_samples(testutil::box_cart())).unwrap();
    let path = Path::new("broken/cart.glb");
    for cut in [0, 3, 11, 12, 19, 20, 100, bytes.len() / 2, bytes.len() - 1] {
        let err = read_glb_slice(&bytes[..cut], path).unwrap_err().to_string();
        assert!(err.starts_with("broken/cart.glb: "), "cut {cut}: {err}");
    }
    // Flip bytes all over the file: never a panic, and any error names the file.
    for at in 0..bytes.len() {
        let mut broken = bytes.clone();
        broken[at] ^= 0x5a;
        if let Err(err) = read_glb_slice(&broken, path) {
            assert!(
                err.to_string().starts_with("broken/cart.glb: "),
                "byte {at}: {err}"
            );
        }
    }
}

#[test]
fn huge_buffer_claims_are_refused_before_allocating() {
    let bytes = glb_to_vec(&testutil::cube()).unwrap();
    let (mut json, bin) = split_glb(&bytes);
    json["buffers"][0]["byteLength"] = json!(2_000_000_000u64);
    let err = read_glb_slice(&join_glb(&json, &bin), Path::new("huge.glb"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("huge.glb")
            && err.contains("buffers[0].byteLength")
            && err.contains("exceeds"),
        "{err}"
    );
    // An accessor claiming more elements than its view holds.
    let (mut json, bin) = split_glb(&bytes);
    json["accessors"][0]["count"] = json!(1_000_000);
    let err = read_glb_slice(&join_glb(&json, &bin), Path::new("big_count.glb"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("big_count.glb") && err.contains("accessors[0]"),
        "{err}"
    );
}

#[test]
fn bad_extras_name_file_and_field() {
    let bytes = glb_to_vec(&testutil::box_chair()).unwrap();
    type Edit = fn(&mut Value);
    let cases: [(&str, Edit); 7] = [
        ("nodes[3].extras.fame.label", |j| {
            j["nodes"][3]["extras"]["fame"]["label"] = json!("suport")
        }),
        ("nodes[2].extras.fame.semantic", |j| {
            j["nodes"][2]["extras"]["fame"]["semantic"] = json!("sesat")
        }),
        ("nodes[2].extras.fame.semantic", |j| {
            j["nodes"][2]["extras"]["fame"]["semantic"] = json!(7)
        }),
        ("nodes[1].extras.fame.id", |j| {
            j["nodes"][1]["extras"]["fame"]["id"] = json!(-1)
        }),
        ("scenes[0].extras.fame.format", |j| {
            j["scenes"][0]["extras"]["fame"]["format"] = json!("fame-glb/9")
        }),
        ("scenes[0].extras.fame.categories[0]", |j| {
            j["scenes"][0]["extras"]["fame"]["categories"][0] = json!("chairs")
        }),
        ("scenes[0].extras.fame.contacts[0].parts[1]", |j| {
            j["scenes"][0]["extras"]["fame"]["contacts"][0]["parts"][1] = json!("seat")
        }),
    ];
    for (field, edit) in cases {
        let (mut json, bin) = split_glb(&bytes);
        edit(&mut json);
        let err = read_glb_slice(&join_glb(&json, &bin), Path::new("chair.glb"))
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("chair.glb: ") && err.contains(field),
            "{field}: {err}"
        );
    }
    // A file written before semantic names existed (no such key) reads with none; a null
    // reads the same.
    let (mut json, bin) = split_glb(&bytes);
    assert!(json["nodes"][1]["extras"]["fame"].get("semantic").is_none());
    json["nodes"][1]["extras"]["fame"]["semantic"] = Value::Null;
    let shape = read_glb_slice(&join_glb(&json, &bin), Path::new("chair.glb")).unwrap();
    assert!(shape.parts.iter().all(|p| p.semantic.is_none()));
    // A contact naming a part that does not exist fails shape validation, naming the file.
    let (mut json, bin) = split_glb(&bytes);
    json["scenes"][0]["extras"]["fame"]["contacts"][0]["parts"][1] = json!(99);
    let err = read_glb_slice(&join_glb(&json, &bin), Path::new("chair.glb"))
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("chair.glb: shape: ") && err.contains("99"),
        "{err}"
    );
}
