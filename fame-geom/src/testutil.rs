//! Fixture shapes built in code, for tests in this and downstream crates (feature
//! `testutil`). Every fixture is upright on z = 0, labelled, with contacts and symmetry.

use crate::aabb::Aabb;
use crate::contact::{Contact, SymmetryGroup};
use crate::label::{Category, Label};
use crate::math::Vector;
use crate::mesh::Mesh;
use crate::part::{Part, PartId};
use crate::shape::Shape;

/// A box part.
pub fn box_part(id: u32, name: &str, min: [f32; 3], max: [f32; 3], label: Option<Label>) -> Part {
    let mesh = Mesh::cuboid(&Aabb::new(Vector::from(min), Vector::from(max)));
    let mut part = Part::new(PartId(id), name, mesh);
    part.label = label;
    part
}

/// A unit cube resting on z = 0, one part labelled `placement`.
pub fn cube() -> Shape {
    let mut shape = Shape::new("cube");
    shape.categories = vec![Category::BOX];
    shape.parts.push(box_part(
        0,
        "cube",
        [0.0; 3],
        [1.0; 3],
        Some(Label::PLACEMENT),
    ));
    shape
}

/// Four legs of side `leg` under a rectangle `[x0, x1] × [y0, y1]`, `height` tall, with ids
/// starting at `first_id`; returns the parts and the contacts of each leg's top centre with
/// part `top`.
fn legs(
    first_id: u32,
    x: [f32; 2],
    y: [f32; 2],
    leg: f32,
    height: f32,
    top: PartId,
) -> (Vec<Part>, Vec<Contact>) {
    let mut parts = Vec::new();
    let mut contacts = Vec::new();
    let corners = [
        (x[0], y[0], "front_left"),
        (x[1], y[0], "front_right"),
        (x[0], y[1], "back_left"),
        (x[1], y[1], "back_right"),
    ];
    for (i, (cx, cy, name)) in corners.into_iter().enumerate() {
        let (x0, x1) = if cx == x[0] {
            (cx, cx + leg)
        } else {
            (cx - leg, cx)
        };
        let (y0, y1) = if cy == y[0] {
            (cy, cy + leg)
        } else {
            (cy - leg, cy)
        };
        let id = PartId(first_id + i as u32);
        parts.push(box_part(
            id.0,
            &format!("leg_{name}"),
            [x0, y0, 0.0],
            [x1, y1, height],
            Some(Label::SUPPORT),
        ));
        contacts.push(Contact::new(
            Vector::new((x0 + x1) / 2.0, (y0 + y1) / 2.0, height),
            id,
            top,
        ));
    }
    (parts, contacts)
}

/// A box chair: seat (`sitting`, 0.45 high), back (`leaning`) and four legs (`support`, in
/// two mirror pairs), 0.5 × 0.5 footprint, 0.9 tall.
pub fn box_chair() -> Shape {
    let mut shape = Shape::new("box_chair");
    shape.categories = vec![Category::CHAIR];
    let seat = box_part(
        0,
        "seat",
        [0.0, 0.0, 0.4],
        [0.5, 0.5, 0.45],
        Some(Label::SITTING),
    );
    let back = box_part(
        1,
        "back",
        [0.0, 0.45, 0.45],
        [0.5, 0.5, 0.9],
        Some(Label::LEANING),
    );
    let (leg_parts, leg_contacts) = legs(2, [0.0, 0.5], [0.0, 0.5], 0.05, 0.4, PartId(0));
    shape.parts.extend([seat, back]);
    shape.parts.extend(leg_parts);
    shape.contacts.extend(leg_contacts);
    for x in [0.05, 0.25, 0.45] {
        shape.contacts.push(Contact::new(
            Vector::new(x, 0.475, 0.45),
            PartId(0),
            PartId(1),
        ));
    }
    shape.symmetry = vec![
        SymmetryGroup::new([PartId(2), PartId(3)]),
        SymmetryGroup::new([PartId(4), PartId(5)]),
    ];
    shape
}

/// A box table: top (`placement`, 0.7 high, 1.2 × 0.8) on four legs (`support`).
pub fn box_table() -> Shape {
    let mut shape = Shape::new("box_table");
    shape.categories = vec![Category::TABLE];
    let top = box_part(
        0,
        "top",
        [0.0, 0.0, 0.66],
        [1.2, 0.8, 0.7],
        Some(Label::PLACEMENT),
    );
    let (leg_parts, leg_contacts) = legs(1, [0.05, 1.15], [0.05, 0.75], 0.06, 0.66, PartId(0));
    shape.parts.push(top);
    shape.parts.extend(leg_parts);
    shape.contacts.extend(leg_contacts);
    shape.symmetry = vec![
        SymmetryGroup::new([PartId(1), PartId(2)]),
        SymmetryGroup::new([PartId(3), PartId(4)]),
    ];
    shape
}

/// A cart: a basket (`storage`) on a frame (unlabelled), a handle (`holding`) and four
/// wheels (`rolling`, below the frame).
pub fn box_cart() -> Shape {
    let mut shape = Shape::new("box_cart");
    shape.categories = vec![Category::HANDCART];
    shape.parts.push(box_part(
        0,
        "basket",
        [0.0, 0.0, 0.3],
        [0.8, 0.5, 0.6],
        Some(Label::STORAGE),
    ));
    shape
        .parts
        .push(box_part(1, "frame", [0.0, 0.0, 0.2], [0.8, 0.5, 0.3], None));
    shape.parts.push(box_part(
        2,
        "handle",
        [0.8, 0.1, 0.55],
        [0.9, 0.4, 0.6],
        Some(Label::HOLDING),
    ));
    let wheels = [(0.05, 0.0), (0.65, 0.0), (0.05, 0.45), (0.65, 0.45)];
    for (i, (x, y)) in wheels.into_iter().enumerate() {
        let id = 3 + i as u32;
        shape.parts.push(box_part(
            id,
            &format!("wheel_{i}"),
            [x, y, 0.0],
            [x + 0.1, y + 0.05, 0.2],
            Some(Label::ROLLING),
        ));
        shape.contacts.push(Contact::new(
            Vector::new(x + 0.05, y + 0.025, 0.2),
            PartId(id),
            PartId(1),
        ));
    }
    for x in [0.1, 0.7] {
        shape.contacts.push(Contact::new(
            Vector::new(x, 0.25, 0.3),
            PartId(0),
            PartId(1),
        ));
    }
    shape.contacts.push(Contact::new(
        Vector::new(0.8, 0.25, 0.575),
        PartId(0),
        PartId(2),
    ));
    shape.symmetry = vec![
        SymmetryGroup::new([PartId(3), PartId(5)]),
        SymmetryGroup::new([PartId(4), PartId(6)]),
    ];
    shape
}

/// `shape` as the text of a ShapeNet-Part `.pts` file and its `.seg`: `count` surface
/// samples (seed `seed`), in ShapeNet-Part's Y-up frame (the file's y is the shape's z, its
/// z the shape's -y), with their normals on each line when `normals`; the seg label of a
/// point is its part's index + 1. Also returns the samples' normals in file order, in the
/// shape's frame, to compare estimated normals with.
pub fn point_set_files(
    shape: &Shape,
    count: usize,
    seed: u64,
    normals: bool,
) -> (String, String, Vec<Vector>) {
    use std::fmt::Write as _;
    let mut sampled = shape.clone();
    crate::sample_surface(&mut sampled, count, seed);
    let (mut pts, mut seg, mut truth) = (String::new(), String::new(), Vec::new());
    for (i, part) in sampled.parts.iter().enumerate() {
        for s in &part.samples {
            let (p, n) = (s.position, s.normal);
            let _ = if normals {
                writeln!(pts, "{} {} {} {} {} {}", p.x, p.z, -p.y, n.x, n.z, -n.y)
            } else {
                writeln!(pts, "{} {} {}", p.x, p.z, -p.y)
            };
            let _ = writeln!(seg, "{}", i + 1);
            truth.push(n);
        }
    }
    (pts, seg, truth)
}
