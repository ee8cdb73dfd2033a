//! The canonical shape file: binary glTF (`.glb`) with the FAME data in `extras`
//! (format `fame-glb/1`, see `docs/formats.md`).
//!
//! Writing gives one glTF node and mesh per part, under a root node that rotates the canonical
//! Z-up frame to glTF's Y-up, so that ordinary viewers show the shape upright. Vertex
//! positions, triangles and surface samples are stored as binary little-endian data, so a
//! write followed by a read gives back the shape bit for bit. Reading also accepts plain glTF
//! files (GLB or `.gltf` with embedded or neighbouring buffers) without FAME extras.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{Value, json};

use crate::contact::{Contact, SymmetryGroup};
use crate::error::{GeomError, Result};
use crate::io::atomic::{Limits, read_file_limited, write_atomic};
use crate::io::sidecar::Json;
use crate::label::{Category, Label, Semantic};
use crate::math::Vector;
use crate::mesh::Mesh;
use crate::part::{Part, PartId, Sample};
use crate::shape::Shape;

/// The format tag in the scene extras of a canonical GLB.
pub const GLB_FORMAT: &str = "fame-glb/1";

/// The name of the root node that carries the Z-up to Y-up rotation.
const ROOT_NODE: &str = "fame_root";

/// Bytes per stored sample: position and normal (6 × f32) and the triangle (u32).
const SAMPLE_BYTES: usize = 28;

/// The base colour (linear RGB) given to parts with `label` in the written glTF; `None` is
/// for unlabelled parts. The palette is documented in `docs/formats.md`.
pub fn label_color(label: Option<&Label>) -> [f32; 3] {
    match label.map(Label::as_str) {
        None => [0.60, 0.60, 0.60],
        Some("sitting") => [0.90, 0.45, 0.10],
        Some("leaning") => [0.20, 0.45, 0.85],
        Some("holding") => [0.85, 0.20, 0.60],
        Some("placement") => [0.25, 0.70, 0.30],
        Some("storage") => [0.60, 0.40, 0.20],
        Some("rolling") => [0.15, 0.15, 0.15],
        Some("rocking") => [0.55, 0.25, 0.75],
        Some("hanging") => [0.10, 0.70, 0.75],
        Some("support") => [0.80, 0.75, 0.30],
        Some(_) => [0.90, 0.25, 0.25],
    }
}

/// An f32 as a JSON number that reads back to the same f32 (through f64, exactly).
fn num(x: f32) -> Value {
    Value::from(f64::from(x))
}

fn vec3_json(v: Vector) -> Value {
    json!([num(v.x), num(v.y), num(v.z)])
}

/// The binary chunk and the JSON arrays being built.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    /// Appends `bytes` (padded to 4) as a buffer view; returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.views.push(view);
        self.views.len() - 1
    }

    fn accessor(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }
}

/// Serialises a shape as canonical GLB bytes (the shape is validated first).
pub fn glb_to_vec(shape: &Shape) -> Result<Vec<u8>> {
    encode(shape, &[])
}

/// A translucent box drawn over a shape ([`glb_with_boxes_to_vec`]): its extent and its
/// colour, linear RGB and alpha.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayBox {
    /// The name of its node.
    pub name: String,
    /// The box, in the shape's frame.
    pub aabb: crate::Aabb,
    /// Red, green, blue and alpha in `[0, 1]`.
    pub rgba: [f32; 4],
}

/// Serialises a shape with translucent boxes drawn over it, for viewing (in the gallery or
/// any glTF viewer): the parts as [`glb_to_vec`] writes them, and one blended, double-sided
/// box mesh per overlay. The file is plain glTF, not canonical: it carries no `fame` extras,
/// so it is a picture, not a shape file to evolve.
pub fn glb_with_boxes_to_vec(shape: &Shape, boxes: &[OverlayBox]) -> Result<Vec<u8>> {
    encode(shape, boxes)
}

/// [`glb_to_vec`], with `boxes` drawn over the shape and no `fame` extras when there are
/// any.
fn encode(shape: &Shape, boxes: &[OverlayBox]) -> Result<Vec<u8>> {
    shape.validate()?;
    let canonical = boxes.is_empty();
    let mut builder = Builder::default();
    let mut nodes = vec![json!({
        "name": ROOT_NODE,
        "rotation": [-std::f64::consts::FRAC_1_SQRT_2, 0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2],
        "children": (1..=shape.parts.len() + boxes.len()).collect::<Vec<_>>(),
    })];
    let mut meshes = Vec::new();
    let mut materials: Vec<Value> = Vec::new();
    let mut material_keys: Vec<Option<&str>> = Vec::new();
    for part in &shape.parts {
        let mut fame = json!({
            "id": part.id.0,
            "label": part.label.as_ref().map(Label::as_str),
            "origin": part.origin,
            "samples": Value::Null,
        });
        if let Some(semantic) = &part.semantic {
            fame["semantic"] = json!(semantic.as_str());
        }
        if !part.samples.is_empty() {
            let mut bytes = Vec::with_capacity(part.samples.len() * SAMPLE_BYTES);
            for sample in &part.samples {
                for x in sample
                    .position
                    .to_array()
                    .into_iter()
                    .chain(sample.normal.to_array())
                {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
                bytes.extend_from_slice(&sample.triangle.to_le_bytes());
            }
            let view = builder.view(&bytes, None);
            fame["samples"] = json!({"count": part.samples.len(), "bufferView": view});
        }
        if !part.sample_fields.is_empty() {
            let mut fields = serde_json::Map::new();
            for (name, values) in &part.sample_fields {
                let bytes: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
                let view = builder.view(&bytes, None);
                fields.insert(
                    name.clone(),
                    json!({"count": values.len(), "bufferView": view}),
                );
            }
            fame["sample_fields"] = Value::Object(fields);
        }
        let mut node = if canonical {
            json!({"name": part.name, "extras": {"fame": fame}})
        } else {
            json!({"name": part.name})
        };
        let vertices = part.mesh.vertices();
        if !vertices.is_empty() {
            let mut bytes = Vec::with_capacity(vertices.len() * 12);
            for v in vertices {
                for x in v.to_array() {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
            }
            let view = builder.view(&bytes, Some(34962));
            let (min, max) = vertices
                .iter()
                .fold((vertices[0], vertices[0]), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                });
            let position = builder.accessor(json!({
                "bufferView": view, "componentType": 5126, "count": vertices.len(), "type": "VEC3",
                "min": vec3_json(min), "max": vec3_json(max),
            }));
            let key = part.label.as_ref().map(Label::as_str);
            let material = match material_keys.iter().position(|k| *k == key) {
                Some(m) => m,
                None => {
                    let [r, g, b] = label_color(part.label.as_ref());
                    materials.push(json!({
                        "name": format!("fame:{}", key.unwrap_or("unlabelled")),
                        "pbrMetallicRoughness": {
                            "baseColorFactor": [num(r), num(g), num(b), 1.0],
                            "metallicFactor": 0.0, "roughnessFactor": 0.8,
                        },
                        "doubleSided": true,
                    }));
                    material_keys.push(key);
                    materials.len() - 1
                }
            };
            let mut primitive = json!({"attributes": {"POSITION": position}, "material": material});
            let triangles = part.mesh.triangles();
            if triangles.is_empty() {
                primitive["mode"] = json!(0);
            } else {
                let mut bytes = Vec::with_capacity(triangles.len() * 12);
                for index in triangles.iter().flatten() {
                    bytes.extend_from_slice(&index.to_le_bytes());
                }
                let view = builder.view(&bytes, Some(34963));
                let indices = builder.accessor(json!({
                    "bufferView": view, "componentType": 5125, "count": triangles.len() * 3, "type": "SCALAR",
                }));
                primitive["indices"] = json!(indices);
                primitive["mode"] = json!(4);
            }
            node["mesh"] = json!(meshes.len());
            meshes.push(json!({"name": part.name, "primitives": [primitive]}));
        }
        nodes.push(node);
    }
    for b in boxes {
        let mesh = crate::Mesh::cuboid(&b.aabb);
        let mut bytes = Vec::with_capacity(mesh.vertices().len() * 12);
        for v in mesh.vertices() {
            for x in v.to_array() {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        let view = builder.view(&bytes, Some(34962));
        let position = builder.accessor(json!({
            "bufferView": view, "componentType": 5126, "count": mesh.vertices().len(), "type": "VEC3",
            "min": vec3_json(b.aabb.min), "max": vec3_json(b.aabb.max),
        }));
        let mut bytes = Vec::with_capacity(mesh.triangles().len() * 12);
        for index in mesh.triangles().iter().flatten() {
            bytes.extend_from_slice(&index.to_le_bytes());
        }
        let view = builder.view(&bytes, Some(34963));
        let indices = builder.accessor(json!({
            "bufferView": view, "componentType": 5125, "count": mesh.triangles().len() * 3, "type": "SCALAR",
        }));
        let [r, g, bl, a] = b.rgba;
        materials.push(json!({
            "name": format!("overlay:{}", b.name),
            "pbrMetallicRoughness": {
                "baseColorFactor": [num(r), num(g), num(bl), num(a)],
                "metallicFactor": 0.0, "roughnessFactor": 1.0,
            },
            "alphaMode": "BLEND",
            "doubleSided": true,
        }));
        let primitive = json!({
            "attributes": {"POSITION": position}, "indices": indices, "mode": 4,
            "material": materials.len() - 1,
        });
        nodes.push(json!({"name": b.name, "mesh": meshes.len()}));
        meshes.push(json!({"name": b.name, "primitives": [primitive]}));
    }
    let scene_extras = json!({"fame": {
        "format": GLB_FORMAT,
        "name": shape.name,
        "categories": shape.categories.iter().map(Category::as_str).collect::<Vec<_>>(),
        "contacts": shape.contacts.iter()
            .map(|c| json!({"position": vec3_json(c.position), "parts": [c.parts[0].0, c.parts[1].0]}))
            .collect::<Vec<_>>(),
        "symmetry": shape.symmetry.iter()
            .map(|g| g.parts.iter().map(|p| p.0).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
    }});
    let mut root = json!({
        "asset": {"version": "2.0", "generator": "fame-rs"},
        "scene": 0,
        "scenes": [if canonical {
            json!({"name": shape.name, "nodes": [0], "extras": scene_extras})
        } else {
            json!({"name": shape.name, "nodes": [0]})
        }],
        "nodes": nodes,
    });
    if !meshes.is_empty() {
        root["meshes"] = Value::Array(meshes);
        root["materials"] = Value::Array(materials);
        root["accessors"] = Value::Array(builder.accessors);
    }
    if !builder.bin.is_empty() {
        root["buffers"] = json!([{"byteLength": builder.bin.len()}]);
        root["bufferViews"] = Value::Array(builder.views);
    }
    let mut json_bytes = serde_json::to_vec(&root).map_err(|e| GeomError::InvalidArgument {
        operation: "glb_to_vec",
        message: e.to_string(),
    })?;
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    let total = 12
        + 8
        + json_bytes.len()
        + if builder.bin.is_empty() {
            0
        } else {
            8 + builder.bin.len()
        };
    let total = u32::try_from(total).map_err(|_| GeomError::InvalidArgument {
        operation: "glb_to_vec",
        message: format!("the shape needs {total} bytes, more than a GLB can hold (4 GiB)"),
    })?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    if !builder.bin.is_empty() {
        out.extend_from_slice(&(builder.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&builder.bin);
    }
    Ok(out)
}

/// Writes a shape as a canonical GLB file, crash-safely.
pub fn write_glb(shape: &Shape, path: &Path) -> Result<()> {
    let bytes = glb_to_vec(shape)?;
    write_atomic(path, &bytes)
}

/// Reads a canonical GLB, or a plain glTF/GLB file, with the default [`Limits`].
pub fn read_glb(path: &Path) -> Result<Shape> {
    read_glb_with_limits(path, &Limits::default())
}

/// Reads a GLB or glTF file, refusing inputs past `limits`.
pub fn read_glb_with_limits(path: &Path, limits: &Limits) -> Result<Shape> {
    let bytes = read_file_limited(path, limits)?;
    read_glb_slice_with_limits(&bytes, path, limits)
}

/// Parses GLB or glTF bytes with the default [`Limits`]; `path` names the file in errors
/// (and is where relative buffer URIs of a `.gltf` are resolved from).
pub fn read_glb_slice(bytes: &[u8], path: &Path) -> Result<Shape> {
    read_glb_slice_with_limits(bytes, path, &Limits::default())
}

/// Parses GLB or glTF bytes, refusing inputs past `limits`.
pub fn read_glb_slice_with_limits(bytes: &[u8], path: &Path, limits: &Limits) -> Result<Shape> {
    limits.check_file_size(path, bytes.len() as u64)?;
    let bytes = check_glb_header(bytes, path)?;
    let gltf_error = |e: gltf::Error| GeomError::parse(path, "glTF", e.to_string());
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(gltf_error)?;
    let blob = gltf.blob;
    let root = gltf.document.into_json();
    // gltf-json 1.4.1 indexes `accessors` with the POSITION index without a bounds check
    // while validating, so check it first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(GeomError::parse(
                        path,
                        format!("meshes[{m}].primitives[{p}].attributes.{semantic:?}"),
                        format!("accessor {} does not exist", index.value()),
                    ));
                }
            }
        }
    }
    let document = gltf::Document::from_json(root).map_err(gltf_error)?;
    let buffers = load_buffers(&document, blob, path, limits)?;
    let reader = Reader {
        path,
        json: Json { path },
        buffers,
        limits,
    };
    let shape = reader.shape(&document)?;
    shape
        .validate()
        .map_err(|e| GeomError::parse(path, "shape", e.to_string()))?;
    Ok(shape)
}

/// Checks the GLB header's length field (gltf 1.4 would underflow on a length below 12) and
/// returns the bytes the header claims.
fn check_glb_header<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a [u8]> {
    if !bytes.starts_with(b"glTF") {
        return Ok(bytes);
    }
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize)
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(GeomError::parse(
            path,
            "GLB header",
            "truncated: shorter than 12 bytes",
        ));
    };
    if version != 2 {
        return Err(GeomError::parse(
            path,
            "GLB header.version",
            format!("is {version}, expected 2"),
        ));
    }
    if length < 20 || length > bytes.len() {
        return Err(GeomError::parse(
            path,
            "GLB header.length",
            format!(
                "claims {length} bytes but the file has {} (truncated or corrupt)",
                bytes.len()
            ),
        ));
    }
    Ok(&bytes[..length])
}

/// Decodes standard base64 (with or without padding).
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in text.bytes() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(value);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Some(out)
}

/// Loads every buffer's bytes, checking the declared lengths against `limits` first.
fn load_buffers(
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
    path: &Path,
    limits: &Limits,
) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let field = format!("buffers[{}]", buffer.index());
        let length = buffer.length();
        Limits::check(
            path,
            &format!("{field}.byteLength"),
            length as u64,
            limits.max_file_bytes,
        )?;
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                GeomError::parse(
                    path,
                    &field,
                    "refers to the GLB BIN chunk, which is missing",
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let encoded = rest
                        .split_once(";base64,")
                        .map(|(_, data)| data)
                        .ok_or_else(|| {
                            GeomError::parse(
                                path,
                                format!("{field}.uri"),
                                "only base64 data URIs are supported",
                            )
                        })?;
                    decode_base64(encoded).ok_or_else(|| {
                        GeomError::parse(path, format!("{field}.uri"), "invalid base64")
                    })?
                } else {
                    let file = path
                        .parent()
                        .unwrap_or(Path::new("."))
                        .join(uri.replace("%20", " "));
                    // Name the glTF and its field as well as the buffer file.
                    read_file_limited(&file, limits).map_err(|e| {
                        GeomError::parse(path, format!("{field}.uri"), e.to_string())
                    })?
                }
            }
        };
        if data.len() < length {
            return Err(GeomError::parse(
                path,
                format!("{field}.byteLength"),
                format!("claims {length} bytes but only {} are present", data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

struct Reader<'a> {
    path: &'a Path,
    json: Json<'a>,
    buffers: Vec<Vec<u8>>,
    limits: &'a Limits,
}

/// The `extras.fame` object of a glTF object, if it has one.
fn fame_extras(extras: &gltf::json::Extras, path: &Path, field: &str) -> Result<Option<Value>> {
    let Some(raw) = extras else { return Ok(None) };
    let value: Value = serde_json::from_str(raw.get())
        .map_err(|e| GeomError::parse(path, format!("{field}.extras"), e.to_string()))?;
    match value {
        Value::Object(mut map) => Ok(map.remove("fame")),
        _ => Ok(None),
    }
}

impl Reader<'_> {
    fn err(&self, field: &str, message: impl Into<String>) -> GeomError {
        GeomError::parse(self.path, field, message)
    }

    /// The bytes of `count` elements of `element_size` bytes starting at `offset` in buffer
    /// view `view`, with the view's stride (checked arithmetic throughout).
    fn view_bytes(
        &self,
        view: &gltf::buffer::View<'_>,
        offset: usize,
        count: usize,
        element_size: usize,
        field: &str,
    ) -> Result<(&[u8], usize)> {
        let view_field = format!("bufferViews[{}]", view.index());
        let stride = view.stride().unwrap_or(element_size);
        if stride < element_size {
            return Err(self.err(
                &format!("{view_field}.byteStride"),
                "smaller than the element",
            ));
        }
        let buffer = self
            .buffers
            .get(view.buffer().index())
            .ok_or_else(|| self.err(&view_field, "no buffer"))?;
        let view_end = view.offset().checked_add(view.length());
        let view_bytes = view_end
            .and_then(|end| buffer.get(view.offset()..end))
            .ok_or_else(|| self.err(&view_field, "extends past the end of its buffer"))?;
        let needed = match count {
            0 => Some(0),
            n => (n - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(element_size))
                .and_then(|x| x.checked_add(offset)),
        };
        let bytes = needed
            .and_then(|end| view_bytes.get(offset..end))
            .ok_or_else(|| {
                self.err(
                    field,
                    format!("{count} elements do not fit in {view_field}"),
                )
            })?;
        Ok((bytes, stride))
    }

    /// Reads a float VEC3 accessor.
    fn read_vec3(&self, accessor: &gltf::Accessor<'_>, field: &str) -> Result<Vec<Vector>> {
        use gltf::accessor::{DataType, Dimensions};
        if accessor.data_type() != DataType::F32 || accessor.dimensions() != Dimensions::Vec3 {
            return Err(self.err(field, "expected a FLOAT VEC3 accessor"));
        }
        if accessor.sparse().is_some() {
            return Err(self.err(field, "sparse accessors are not supported"));
        }
        let count = accessor.count();
        Limits::check(
            self.path,
            &format!("{field}.count"),
            count as u64,
            self.limits.max_vertices,
        )?;
        let Some(view) = accessor.view() else {
            return Ok(vec![Vector::ZERO; count]);
        };
        let (bytes, stride) = self.view_bytes(&view, accessor.offset(), count, 12, field)?;
        let f = |at: usize| {
            f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        };
        let vertices: Vec<Vector> = (0..count)
            .map(|i| i * stride)
            .map(|at| Vector::new(f(at), f(at + 4), f(at + 8)))
            .collect();
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(self.err(field, format!("element {i} is not finite")));
        }
        Ok(vertices)
    }

    /// Reads an unsigned integer SCALAR accessor (indices).
    fn read_indices(&self, accessor: &gltf::Accessor<'_>, field: &str) -> Result<Vec<u32>> {
        use gltf::accessor::{DataType, Dimensions};
        let size = match accessor.data_type() {
            DataType::U8 => 1,
            DataType::U16 => 2,
            DataType::U32 => 4,
            _ => return Err(self.err(field, "indices must be unsigned integers")),
        };
        if accessor.dimensions() != Dimensions::Scalar || accessor.sparse().is_some() {
            return Err(self.err(field, "indices must be a dense SCALAR accessor"));
        }
        let count = accessor.count();
        Limits::check(
            self.path,
            &format!("{field}.count"),
            count as u64 / 3,
            self.limits.max_triangles,
        )?;
        let view = accessor
            .view()
            .ok_or_else(|| self.err(field, "indices need a buffer view"))?;
        let (bytes, stride) = self.view_bytes(&view, accessor.offset(), count, size, field)?;
        Ok((0..count)
            .map(|i| {
                let at = i * stride;
                match size {
                    1 => u32::from(bytes[at]),
                    2 => u32::from(u16::from_le_bytes([bytes[at], bytes[at + 1]])),
                    _ => {
                        u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
                    }
                }
            })
            .collect())
    }

    /// The mesh of a glTF mesh: every triangle primitive merged (strips and fans are
    /// triangulated; points and lines contribute only vertices in canonical files, nothing
    /// otherwise).
    fn mesh(&self, mesh: &gltf::Mesh<'_>, canonical: bool) -> Result<Mesh> {
        use gltf::mesh::Mode;
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for primitive in mesh.primitives() {
            let field = format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index());
            let mode = primitive.mode();
            let keeps_points = canonical && mode == Mode::Points;
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) && !keeps_points
            {
                continue;
            }
            let position = primitive
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.err(&field, "has no POSITION attribute"))?;
            let positions =
                self.read_vec3(&position, &format!("accessors[{}]", position.index()))?;
            let n_vertices = positions.len() as u64;
            let offset = vertices.len() as u32;
            Limits::check(
                self.path,
                "vertices",
                vertices.len() as u64 + n_vertices,
                self.limits.max_vertices,
            )?;
            vertices.extend_from_slice(&positions);
            if keeps_points {
                continue;
            }
            let indices = match primitive.indices() {
                Some(accessor) => {
                    self.read_indices(&accessor, &format!("accessors[{}]", accessor.index()))?
                }
                None => (0..n_vertices as u32).collect(),
            };
            if let Some(bad) = indices.iter().find(|&&i| u64::from(i) >= n_vertices) {
                return Err(self.err(
                    &format!("{field}.indices"),
                    format!("index {bad} but only {n_vertices} vertices"),
                ));
            }
            match mode {
                Mode::Triangles => triangles.extend(
                    indices
                        .chunks_exact(3)
                        .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
                ),
                Mode::TriangleStrip => {
                    triangles.extend(indices.windows(3).enumerate().map(|(k, t)| {
                        if k % 2 == 0 {
                            [t[0], t[1], t[2]]
                        } else {
                            [t[1], t[0], t[2]]
                        }
                        .map(|i| i + offset)
                    }))
                }
                _ => {
                    if let Some((&first, rest)) = indices.split_first() {
                        triangles.extend(
                            rest.windows(2)
                                .map(|t| [first + offset, t[0] + offset, t[1] + offset]),
                        )
                    }
                }
            }
            Limits::check(
                self.path,
                "triangles",
                triangles.len() as u64,
                self.limits.max_triangles,
            )?;
        }
        Mesh::try_new(vertices, triangles)
            .map_err(|e| self.err(&format!("meshes[{}]", mesh.index()), e.to_string()))
    }

    fn shape(&self, document: &gltf::Document) -> Result<Shape> {
        let views: Vec<gltf::buffer::View<'_>> = document.views().collect();
        let scene = document
            .default_scene()
            .or_else(|| document.scenes().next());
        let scene_fame = match &scene {
            Some(scene) => fame_extras(
                scene.extras(),
                self.path,
                &format!("scenes[{}]", scene.index()),
            )?,
            None => None,
        };
        match scene_fame {
            Some(fame) => {
                let field = format!("scenes[{}].extras.fame", scene.map_or(0, |s| s.index()));
                self.canonical_shape(document, &views, &fame, &field)
            }
            None => self.plain_shape(document),
        }
    }

    fn canonical_shape(
        &self,
        document: &gltf::Document,
        views: &[gltf::buffer::View<'_>],
        fame: &Value,
        field: &str,
    ) -> Result<Shape> {
        let json = &self.json;
        let sub = |key: &str| crate::io::sidecar::join_field(field, key);
        let object = json.object(fame, field)?;
        json.check_keys(
            object,
            field,
            &["format", "name", "categories", "contacts", "symmetry"],
        )?;
        match object.get("format").and_then(Value::as_str) {
            Some(GLB_FORMAT) => {}
            other => {
                return Err(self.err(
                    &sub("format"),
                    format!("is {other:?}, expected {GLB_FORMAT:?}"),
                ));
            }
        }
        let mut shape = Shape::new(json.req_string(object, field, "name")?);
        for (i, item) in json
            .opt_array(object, field, "categories")?
            .iter()
            .enumerate()
        {
            let item_field = format!("{}[{i}]", sub("categories"));
            let text = json.string(item, &item_field)?;
            shape
                .categories
                .push(Category::try_new(text).map_err(|m| self.err(&item_field, m))?);
        }
        for (i, item) in json
            .opt_array(object, field, "contacts")?
            .iter()
            .enumerate()
        {
            let item_field = format!("{}[{i}]", sub("contacts"));
            let contact = json.object(item, &item_field)?;
            json.check_keys(contact, &item_field, &["position", "parts"])?;
            let position = json.vec3(
                contact.get("position").unwrap_or(&Value::Null),
                &format!("{item_field}.position"),
            )?;
            let parts_field = format!("{item_field}.parts");
            let ids = json.array(contact.get("parts").unwrap_or(&Value::Null), &parts_field)?;
            let [a, b] = ids else {
                return Err(self.err(&parts_field, "expected two part ids"));
            };
            let a = json.u32(a, &format!("{parts_field}[0]"))?;
            let b = json.u32(b, &format!("{parts_field}[1]"))?;
            shape.contacts.push(Contact {
                position: Vector::from(position),
                parts: [PartId(a), PartId(b)],
            });
        }
        for (i, item) in json
            .opt_array(object, field, "symmetry")?
            .iter()
            .enumerate()
        {
            let item_field = format!("{}[{i}]", sub("symmetry"));
            let ids = json.array(item, &item_field)?;
            let parts = ids
                .iter()
                .enumerate()
                .map(|(k, id)| json.u32(id, &format!("{item_field}[{k}]")).map(PartId))
                .collect::<Result<Vec<_>>>()?;
            shape.symmetry.push(SymmetryGroup { parts });
        }
        for node in document.nodes() {
            let node_field = format!("nodes[{}]", node.index());
            let Some(fame) = fame_extras(node.extras(), self.path, &node_field)? else {
                if node.mesh().is_some() {
                    return Err(self.err(
                        &format!("{node_field}.extras.fame"),
                        "missing: every mesh node of a fame-glb/1 file describes a part",
                    ));
                }
                continue;
            };
            Limits::check(
                self.path,
                "parts",
                shape.parts.len() as u64 + 1,
                self.limits.max_parts,
            )?;
            let fame_field = format!("{node_field}.extras.fame");
            let part_object = json.object(&fame, &fame_field)?;
            json.check_keys(
                part_object,
                &fame_field,
                &[
                    "id",
                    "label",
                    "semantic",
                    "origin",
                    "samples",
                    "sample_fields",
                ],
            )?;
            let id = json.u32(
                part_object.get("id").unwrap_or(&Value::Null),
                &format!("{fame_field}.id"),
            )?;
            let label = match json.opt_string(part_object, &fame_field, "label")? {
                Some(text) => Some(
                    Label::try_new(&text)
                        .map_err(|m| self.err(&format!("{fame_field}.label"), m))?,
                ),
                None => None,
            };
            let semantic = match json.opt_string(part_object, &fame_field, "semantic")? {
                Some(text) => Some(
                    Semantic::try_new(&text)
                        .map_err(|m| self.err(&format!("{fame_field}.semantic"), m))?,
                ),
                None => None,
            };
            let origin = json.opt_string(part_object, &fame_field, "origin")?;
            let samples_field = format!("{fame_field}.samples");
            let samples = match part_object.get("samples") {
                None | Some(Value::Null) => Vec::new(),
                Some(value) => self.samples_in(value, views, &samples_field)?,
            };
            let fields_field = format!("{fame_field}.sample_fields");
            let sample_fields = match part_object.get("sample_fields") {
                None | Some(Value::Null) => BTreeMap::new(),
                Some(value) => self.sample_fields_in(value, views, samples.len(), &fields_field)?,
            };
            let name = node
                .name()
                .ok_or_else(|| self.err(&format!("{node_field}.name"), "missing"))?;
            let mesh = match node.mesh() {
                Some(mesh) => self.mesh(&mesh, true)?,
                None => Mesh::default(),
            };
            shape.parts.push(Part {
                id: PartId(id),
                name: name.to_owned(),
                mesh,
                label,
                semantic,
                samples,
                origin,
                sample_fields,
            });
        }
        Ok(shape)
    }

    /// Reads `{"<name>": {"count": n, "bufferView": v}, ...}`: one f32 per sample each.
    fn sample_fields_in(
        &self,
        value: &Value,
        views: &[gltf::buffer::View<'_>],
        n_samples: usize,
        field: &str,
    ) -> Result<BTreeMap<String, Vec<f32>>> {
        let object = self.json.object(value, field)?;
        let mut fields = BTreeMap::new();
        for (name, entry) in object {
            let entry_field = format!("{field}.{name}");
            let entry_object = self.json.object(entry, &entry_field)?;
            self.json
                .check_keys(entry_object, &entry_field, &["count", "bufferView"])?;
            let count_field = format!("{entry_field}.count");
            let count = self.json.u32(
                entry_object.get("count").unwrap_or(&Value::Null),
                &count_field,
            )? as usize;
            if count != n_samples {
                return Err(self.err(
                    &count_field,
                    format!("{count} values, but the part has {n_samples} samples"),
                ));
            }
            let view_field = format!("{entry_field}.bufferView");
            let index = self.json.u32(
                entry_object.get("bufferView").unwrap_or(&Value::Null),
                &view_field,
            )? as usize;
            let view = views
                .get(index)
                .ok_or_else(|| self.err(&view_field, format!("no buffer view {index}")))?;
            let (bytes, stride) = self.view_bytes(view, 0, count, 4, &entry_field)?;
            let values: Vec<f32> = (0..count)
                .map(|i| {
                    let at = i * stride;
                    f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
                })
                .collect();
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(self.err(&entry_field, format!("value {i} is not finite")));
            }
            fields.insert(name.clone(), values);
        }
        Ok(fields)
    }

    fn samples_in(
        &self,
        value: &Value,
        views: &[gltf::buffer::View<'_>],
        field: &str,
    ) -> Result<Vec<Sample>> {
        let object = self.json.object(value, field)?;
        let view_field = format!("{field}.bufferView");
        let index = self.json.u32(
            object.get("bufferView").unwrap_or(&Value::Null),
            &view_field,
        )? as usize;
        let view = views
            .get(index)
            .ok_or_else(|| self.err(&view_field, format!("no buffer view {index}")))?;
        self.samples_with_view(value, view, field)
    }

    fn samples_with_view(
        &self,
        value: &Value,
        view: &gltf::buffer::View<'_>,
        field: &str,
    ) -> Result<Vec<Sample>> {
        let object = self.json.object(value, field)?;
        self.json
            .check_keys(object, field, &["count", "bufferView"])?;
        let count_field = format!("{field}.count");
        let count = self
            .json
            .u32(object.get("count").unwrap_or(&Value::Null), &count_field)?
            as usize;
        Limits::check(
            self.path,
            &count_field,
            count as u64,
            self.limits.max_vertices,
        )?;
        let (bytes, stride) = self.view_bytes(view, 0, count, SAMPLE_BYTES, field)?;
        let word = |at: usize| [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]];
        let f = |at: usize| f32::from_le_bytes(word(at));
        let samples: Vec<Sample> = (0..count)
            .map(|i| i * stride)
            .map(|at| Sample {
                position: Vector::new(f(at), f(at + 4), f(at + 8)),
                normal: Vector::new(f(at + 12), f(at + 16), f(at + 20)),
                triangle: u32::from_le_bytes(word(at + 24)),
            })
            .collect();
        if let Some(i) = samples
            .iter()
            .position(|s| !(s.position.is_finite() && s.normal.is_finite()))
        {
            return Err(self.err(field, format!("sample {i} is not finite")));
        }
        Ok(samples)
    }

    /// A plain glTF: one part per node with a mesh (in scene order), node transforms applied,
    /// converted from glTF's Y-up to Z-up, centred at x = y = 0 and dropped to z = 0.
    fn plain_shape(&self, document: &gltf::Document) -> Result<Shape> {
        let name = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "shape".into());
        let mut shape = Shape::new(name);
        let roots: Vec<gltf::Node<'_>> = match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; document.nodes().len()];
                for node in document.nodes() {
                    for child in node.children() {
                        if let Some(flag) = is_child.get_mut(child.index()) {
                            *flag = true;
                        }
                    }
                }
                document
                    .nodes()
                    .filter(|n| !is_child.get(n.index()).copied().unwrap_or(true))
                    .collect()
            }
        };
        let mut stack: Vec<(gltf::Node<'_>, glam::Mat4, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, glam::Mat4::IDENTITY, 0))
            .collect();
        let mut visits = 0usize;
        while let Some((node, parent, depth)) = stack.pop() {
            visits += 1;
            if depth > 64 || visits > 1_000_000 {
                return Err(self.err(
                    &format!("nodes[{}]", node.index()),
                    "node hierarchy too deep or cyclic",
                ));
            }
            let world = parent * glam::Mat4::from_cols_array_2d(&node.transform().matrix());
            if let Some(mesh) = node.mesh() {
                let mut part_mesh = self.mesh(&mesh, false)?;
                if !part_mesh.is_empty() {
                    Limits::check(
                        self.path,
                        "parts",
                        shape.parts.len() as u64 + 1,
                        self.limits.max_parts,
                    )?;
                    let yup_to_zup = glam::Mat4::from_cols_array_2d(&[
                        [1.0, 0.0, 0.0, 0.0],
                        [0.0, 0.0, 1.0, 0.0],
                        [0.0, -1.0, 0.0, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ]);
                    let matrix = yup_to_zup * world;
                    let vertices: Vec<Vector> = part_mesh
                        .vertices()
                        .iter()
                        .map(|v| matrix.transform_point3(*v))
                        .collect();
                    part_mesh =
                        Mesh::try_new(vertices, part_mesh.triangles().to_vec()).map_err(|e| {
                            self.err(&format!("nodes[{}]", node.index()), e.to_string())
                        })?;
                    let base = node
                        .name()
                        .or(mesh.name())
                        .map(str::to_owned)
                        .unwrap_or_else(|| format!("part_{}", shape.parts.len()));
                    let mut name = base.clone();
                    let mut k = 1;
                    while shape.part_by_name(&name).is_some() {
                        name = format!("{base}.{k}");
                        k += 1;
                    }
                    let id = PartId(shape.parts.len() as u32);
                    shape.parts.push(Part::new(id, name, part_mesh));
                }
            }
            let children: Vec<gltf::Node<'_>> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world, depth + 1));
            }
        }
        if shape.parts.is_empty() {
            return Err(self.err("meshes", "the file has no triangle mesh in its scene"));
        }
        let aabb = shape.aabb();
        let center = aabb.center();
        shape.transform(&crate::transform::PartTransform::from_translation(
            Vector::new(-center.x, -center.y, -aabb.min.z),
        ));
        Ok(shape)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_drawn_over_a_shape_read_back_as_plain_parts_in_the_same_frame() {
        let chair = crate::testutil::box_chair();
        let b = crate::Aabb::new(Vector::new(0.1, 0.1, 0.5), Vector::new(0.4, 0.4, 0.7));
        let bytes = glb_with_boxes_to_vec(
            &chair,
            &[OverlayBox {
                name: "space".into(),
                aabb: b,
                rgba: [0.2, 0.8, 0.3, 0.35],
            }],
        )
        .unwrap();
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("\"alphaMode\":\"BLEND\""));
        assert!(!text.contains(GLB_FORMAT), "not a canonical file");
        let back = read_glb_slice(&bytes, Path::new("chair.spaces.glb")).unwrap();
        assert_eq!(back.parts.len(), chair.parts.len() + 1);
        // The plain reader centres the shape: the box keeps its place beside the parts.
        let drawn = back.parts.last().unwrap().aabb();
        let offset = drawn.min - back.parts[0].aabb().min;
        let expected = b.min - chair.parts[0].aabb().min;
        assert!((offset - expected).abs().max_element() < 1e-5, "{drawn:?}");
        assert!(
            (drawn.extent() - b.extent()).abs().max_element() < 1e-5,
            "{drawn:?}"
        );
        // Without boxes the bytes are the canonical file's.
        assert_eq!(
            glb_with_boxes_to_vec(&chair, &[]).unwrap(),
            glb_to_vec(&chair).unwrap()
        );
    }

    #[test]
    fn a_missing_external_buffer_names_the_gltf_and_the_field() {
        let gltf = br#"{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 12, "uri": "missing.bin"}]}"#;
        let err = read_glb_slice(gltf, Path::new("/nonexistent-fame/scene.gltf"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("scene.gltf")
                && err.contains("buffers[0].uri")
                && err.contains("missing.bin"),
            "{err}"
        );
    }
}
