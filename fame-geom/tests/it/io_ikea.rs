//! The IKEA MJCF + STL importer on every shipped model, and on small assemblies built here.

use std::path::{Path, PathBuf};

use fame_geom::io::{MjcfImport, NameSource, read_mjcf};
use fame_geom::math::{Pose, Real, Vector};
use fame_geom::{Category, PartId};

/// How far (in model units) a part may be from its nearest neighbour, by true mesh distance.
///
/// The models are in simulation units (0.15 to 0.9 tall, about half to two thirds of the
/// real size), so 0.01 is one to two centimetres of the real product. Measured on the data:
/// most parts touch or intersect a neighbour (distance 0); the largest nearest-neighbour gap
/// over all 58 models is 0.0054 (the top of `bench_bjursta_0210`), printed by
/// `every_ikea_model_loads`.
const NEIGHBOUR_TOLERANCE: Real = 0.01;

fn ikea_models(shared: &Path) -> Vec<PathBuf> {
    let folder = shared.join("data/ikea-furniture/objects");
    let mut models: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    models.sort();
    models
}

/// The smallest mesh distance from part `index` to any other part, stopping early at one
/// within `tolerance`. Parts whose boxes are farther apart than the best distance so far (or
/// than 4 × `tolerance`) get no mesh query; when none gets one, the smallest box distance is
/// returned, which is then more than the tolerance.
fn nearest_neighbour_distance(import: &MjcfImport, index: usize, tolerance: Real) -> Real {
    let parts = &import.shape.parts;
    let this = parts[index]
        .mesh
        .to_trimesh()
        .expect("part mesh is not empty");
    let this_box = parts[index].aabb();
    let mut others: Vec<(Real, usize)> = (0..parts.len())
        .filter(|&j| j != index)
        .map(|j| (this_box.distance(&parts[j].aabb()), j))
        .collect();
    others.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = others
        .first()
        .map_or(Real::INFINITY, |o| o.0.max(4.0 * tolerance));
    for &(box_distance, j) in &others {
        if box_distance >= best.min(4.0 * tolerance) {
            break;
        }
        let other = parts[j].mesh.to_trimesh().expect("part mesh is not empty");
        let d = parry3d::query::distance(&Pose::IDENTITY, &this, &Pose::IDENTITY, &other)
            .expect("trimesh distance is supported")
            .distance;
        best = best.min(d);
        if best <= tolerance {
            break;
        }
    }
    best
}

#[test]
fn every_ikea_model_loads() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let models = ikea_models(&shared);
    assert_eq!(models.len(), 58, "the README lists 58 models");
    let mut worst_gap: (Real, String) = (0.0, String::new());
    let mut load_time = std::time::Duration::ZERO;
    for path in &models {
        let start = std::time::Instant::now();
        let import = read_mjcf(path).unwrap_or_else(|e| panic!("{e}"));
        load_time += start.elapsed();
        let shape = &import.shape;
        let name = &shape.name;
        shape.validate().unwrap();
        assert!(!shape.parts.is_empty(), "{name}: no parts");
        assert_eq!(
            shape.categories.len(),
            1,
            "{name}: categories {:?}",
            shape.categories
        );

        let aabb = shape.aabb();
        let extent = aabb.extent();
        assert!(extent.z > 0.0, "{name}: flat");
        assert!(aabb.min.z.abs() <= 1e-6, "{name}: min z = {}", aabb.min.z);
        let center = aabb.center();
        assert!(
            center.x.abs() <= 1e-5 && center.y.abs() <= 1e-5,
            "{name}: centre {center}"
        );
        // The README: assembled models are 0.15 to 0.9 units in size.
        assert!(
            extent.max_element() > 0.1 && extent.max_element() < 1.5,
            "{name}: {extent}"
        );

        assert_eq!(import.report.parts.len(), shape.parts.len());
        for (part, info) in shape.parts.iter().zip(&import.report.parts) {
            assert_eq!(part.id, info.id);
            assert_eq!(part.name, info.name);
            assert!(!part.mesh.is_empty(), "{name}/{}: empty mesh", part.name);
        }
        let ids: Vec<PartId> = shape.part_ids().collect();
        for pair in &import.report.welds {
            assert!(
                ids.contains(&pair[0]) && ids.contains(&pair[1]),
                "{name}: weld {pair:?}"
            );
            assert!(pair[0] < pair[1], "{name}: weld {pair:?} not ordered");
        }
        // Sites sit on the part surfaces, give or take a fraction of a millimetre.
        let slack = 0.01 * aabb.diagonal();
        for contact in &import.report.site_contacts {
            assert!(
                aabb.expanded(slack).contains(contact.position),
                "{name}: {contact:?} {aabb:?}"
            );
        }
        assert_eq!(import.report.site_contacts.len(), shape.contacts.len());

        if shape.parts.len() > 1 {
            for index in 0..shape.parts.len() {
                let gap = nearest_neighbour_distance(&import, index, NEIGHBOUR_TOLERANCE);
                let part = &shape.parts[index].name;
                assert!(
                    gap <= NEIGHBOUR_TOLERANCE,
                    "{name}/{part}: nearest part is {gap} away"
                );
                if gap > worst_gap.0 {
                    worst_gap = (gap, format!("{name}/{part}"));
                }
            }
        }
        if shape.categories.contains(&Category::CHAIR) {
            // chair_agne_0010 (a stool) calls its seat `top` in its connection sites.
            let seat = if name == "chair_agne_0010" {
                "top"
            } else {
                "seat"
            };
            assert!(
                shape.parts.iter().any(|p| p.name.contains(seat)),
                "{name}: no {seat} among {:?}",
                shape.parts.iter().map(|p| &p.name).collect::<Vec<_>>()
            );
        }
        let names: Vec<String> = shape
            .parts
            .iter()
            .zip(&import.report.parts)
            .map(|(p, info)| match info.name_source {
                NameSource::ConnectionSite => p.name.clone(),
                NameSource::MeshAsset => format!("{}(asset)", p.name),
                NameSource::MeshFile => format!("{}(file)", p.name),
                NameSource::Body => format!("{}(body)", p.name),
            })
            .collect();
        eprintln!(
            "{name}: {} parts, {} triangles, extent {:.3} x {:.3} x {:.3}, {} contacts, {} welds \
             ({} weld-only), {} warnings: {}",
            shape.parts.len(),
            shape.triangle_count(),
            extent.x,
            extent.y,
            extent.z,
            shape.contacts.len(),
            import.report.welds.len(),
            import.report.weld_only_pairs().len(),
            import.report.warnings.len(),
            names.join(" "),
        );
        for w in &import.report.warnings {
            eprintln!("   warning: {w} (diagonal {})", shape.diagonal());
        }
    }
    eprintln!("loading all {} models took {load_time:?}", models.len());
    eprintln!(
        "largest nearest-neighbour gap: {} ({})",
        worst_gap.0, worst_gap.1
    );
}

#[test]
fn bench_top_merges_six_meshes() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let path = shared.join("data/ikea-furniture/objects/bench_bjoderna_0208.xml");
    let import = read_mjcf(&path).unwrap();
    let top = import
        .report
        .parts
        .iter()
        .find(|p| p.body == "10_part10")
        .expect("top body");
    assert_eq!(top.mesh_files.len(), 6, "{top:?}");
    assert_eq!(top.name, "top");
    assert_eq!(top.name_source, NameSource::ConnectionSite);
    assert_eq!(import.shape.categories, [Category::BENCH]);
}

#[test]
fn semantic_file_names_are_used_when_sites_are_generic() {
    let Some(shared) = crate::shared_dir() else {
        return;
    };
    let path = shared.join("data/ikea-furniture/objects/chair_bernhard_0146.xml");
    let import = read_mjcf(&path).unwrap();
    let mut names: Vec<&str> = import.shape.parts.iter().map(|p| p.name.as_str()).collect();
    names.sort();
    assert_eq!(names, ["left_leg", "right_leg", "seat"]);
    assert!(
        import
            .report
            .parts
            .iter()
            .all(|p| p.name_source == NameSource::MeshFile)
    );
    // Each leg meets the seat at a connection site.
    assert_eq!(
        import.shape.contacts.len(),
        2,
        "{:?}",
        import.shape.contacts
    );
}

// Small assemblies written here: transforms, scale, naming, contacts, errors.

/// A binary STL of one axis-aligned box `[0, size]`.
fn box_stl(size: [f32; 3]) -> Vec<u8> {
    let mesh = fame_geom::Mesh::cuboid(&fame_geom::Aabb::new(Vector::ZERO, Vector::from(size)));
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(mesh.triangles().len() as u32).to_le_bytes());
    for corners in mesh.triangle_corners() {
        bytes.extend_from_slice(&[0u8; 12]);
        for corner in corners {
            for c in corner.to_array() {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    bytes
}

fn write_model(dir: &Path, name: &str, xml: &str) -> PathBuf {
    std::fs::create_dir_all(dir.join("m")).unwrap();
    std::fs::write(dir.join("m/board.stl"), box_stl([1.0, 1.0, 0.1])).unwrap();
    std::fs::write(dir.join("m/0.stl"), box_stl([0.1, 0.1, 1.0])).unwrap();
    let path = dir.join(format!("{name}.xml"));
    std::fs::write(&path, xml).unwrap();
    path
}

const TABLE_XML: &str = r#"<mujoco model="table_test">
  <asset>
    <mesh file="m/board.stl" name="part0" scale="0.5 0.5 0.5"/>
    <mesh file="m/0.stl" name="1_part1" scale="0.5 0.5 0.5"/>
  </asset>
  <equality>
    <weld body1="1_part1" body2="0_part0"/>
    <weld body1="2_part2" body2="0_part0"/>
    <weld body1="1_part1" body2="2_part2"/>
  </equality>
  <worldbody>
    <body name="0_part0" pos="10 20 0.5" quat="2 0 0 0">
      <geom type="mesh" mesh="part0" pos="0 0 0"/>
      <geom type="box" size="1 1 1" euler="1 0 0"/>
      <site name="top-leg,0,conn_site1" pos="0 0 0"/>
      <site name="top-leg,0,conn_site2" pos="0.45 0.45 0"/>
      <site name="0_part0_corner_site1" pos="0 0 0"/>
    </body>
    <body name="1_part1" pos="10 20 0">
      <geom type="mesh" mesh="1_part1"/>
      <site name="leg-top,0,conn_site2" pos="0 0 0.5"/>
    </body>
    <body name="2_part2" pos="10.45 20.45 0" quat="0 0 0 1">
      <geom type="mesh" mesh="1_part1" pos="-0.05 -0.05 0"/>
      <site name="leg-top,0,conn_site1" pos="0 0 0.5"/>
    </body>
  </worldbody>
</mujoco>"#;

#[test]
fn small_assembly_is_placed_named_and_connected() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_model(dir.path(), "table_test", TABLE_XML);
    let import = read_mjcf(&path).unwrap();
    let shape = &import.shape;
    assert_eq!(shape.name, "table_test");
    assert_eq!(shape.categories, [Category::TABLE]);
    let names: Vec<&str> = shape.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["top", "leg", "leg_2"]);
    assert_eq!(import.report.parts[1].base_name, "leg");

    // Top: a 0.5 x 0.5 x 0.05 board from (10, 20, 0.5); legs: 0.05 x 0.05 x 0.5 posts, the
    // second rotated half a turn about z. The whole spans x, y in [10, 10.5], z in [0, 0.55].
    let aabb = shape.aabb();
    assert!(
        (aabb.extent() - Vector::new(0.5, 0.5, 0.55)).length() < 1e-5,
        "{aabb:?}"
    );
    assert!(
        aabb.min.z.abs() < 1e-6 && aabb.center().x.abs() < 1e-5 && aabb.center().y.abs() < 1e-5
    );
    let leg2 = shape.part_by_name("leg_2").unwrap().aabb();
    assert!(
        (leg2.max - Vector::new(0.25, 0.25, 0.5)).length() < 1e-5,
        "{leg2:?}"
    );

    // Sites pair nearest first: conn_site1 of the top (at the first leg) with the first leg,
    // although the numbers say otherwise.
    assert_eq!(shape.contacts.len(), 2, "{:?}", shape.contacts);
    let first = shape
        .contacts
        .iter()
        .find(|c| c.joins(PartId(0), PartId(1)))
        .unwrap();
    assert!(
        (first.position - Vector::new(-0.25, -0.25, 0.5)).length() < 1e-5,
        "{first:?}"
    );
    assert!(shape.contacts.iter().any(|c| c.joins(PartId(0), PartId(2))));
    assert_eq!(
        import.report.welds,
        [
            [PartId(0), PartId(1)],
            [PartId(0), PartId(2)],
            [PartId(1), PartId(2)]
        ]
    );
    assert_eq!(import.report.weld_only_pairs(), [[PartId(1), PartId(2)]]);
}

#[test]
fn unsupported_orientation_names_element_and_attribute() {
    let dir = tempfile::tempdir().unwrap();
    let xml = TABLE_XML.replace(
        r#"mesh="1_part1" pos="-0.05"#,
        r#"mesh="1_part1" euler="0 0 1" pos="-0.05"#,
    );
    let path = write_model(dir.path(), "table_euler", &xml);
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(
        err.contains("table_euler.xml") && err.contains("body[2]/geom[0]@euler"),
        "{err}"
    );
}

#[test]
fn bad_attributes_and_missing_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let xml = TABLE_XML.replace(r#"quat="2 0 0 0""#, r#"quat="1 0 0""#);
    let path = write_model(dir.path(), "table_quat", &xml);
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(
        err.contains("table_quat.xml") && err.contains("body[0]@quat"),
        "{err}"
    );

    let xml = TABLE_XML.replace("m/0.stl", "m/missing.stl");
    let path = write_model(dir.path(), "table_missing", &xml);
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(
        err.contains("table_missing.xml") && err.contains("missing.stl"),
        "{err}"
    );

    let xml = TABLE_XML.replace(r#"mesh="part0" pos"#, r#"mesh="nope" pos"#);
    let path = write_model(dir.path(), "table_nope", &xml);
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(
        err.contains("body[0]/geom[0]@mesh") && err.contains("nope"),
        "{err}"
    );

    let path = write_model(dir.path(), "table_bad", "<mujoco><worldbody>");
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(err.contains("table_bad.xml"), "{err}");
}

#[test]
fn truncated_stl_inside_a_model_names_both_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_model(dir.path(), "table_cut", TABLE_XML);
    let stl = dir.path().join("m/board.stl");
    let bytes = std::fs::read(&stl).unwrap();
    std::fs::write(&stl, &bytes[..bytes.len() - 7]).unwrap();
    let err = read_mjcf(&path).unwrap_err().to_string();
    assert!(
        err.contains("table_cut.xml") && err.contains("board.stl"),
        "{err}"
    );
}
