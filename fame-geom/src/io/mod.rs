//! File I/O: the canonical GLB, importers (OBJ + JSON sidecar, IKEA MJCF + STL, OFF + seg,
//! assemblies of part OBJ files, `.pts` + seg point sets)
//! and exporters (OBJ, labelled PLY point clouds).
//!
//! Every loader names the file and the field at fault in its errors, and refuses inputs past
//! the documented limits ([`Limits`]) instead of exhausting memory. Every writer writes to a
//! temporary name in the destination folder and renames it into place, so an interrupted
//! write never leaves a half-written file behind.

mod any;
mod assembly;
mod atomic;
mod frame;
mod glb;
mod label_map;
mod mjcf;
mod obj;
mod off;
mod partnet;
mod ply;
mod pts;
mod sidecar;
mod stl;

pub use self::any::{
    GUESS_CONFIDENCE, Loaded, SUPPORTED_EXTENSIONS, UpSource, read_any, read_any_with, reframe,
};
pub use self::assembly::{
    ASSEMBLY_FORMAT, Assembly, AssemblyPart, read_assembly, read_assembly_with_limits,
};
pub use self::atomic::{Limits, read_file_limited, write_atomic};
pub use self::frame::{Axis, FrameOptions, Units, UpAxis, orientation, resize_shape, rotate_shape};
pub use self::glb::{
    GLB_FORMAT, OverlayBox, glb_to_vec, glb_with_boxes_to_vec, label_color, read_glb,
    read_glb_slice, read_glb_slice_with_limits, read_glb_with_limits, write_glb,
};
pub use self::label_map::{
    LABEL_MAP_FORMAT, LabelMap, MapEntry, normalise_name, read_seg_names, rename_seg_parts,
};
pub use self::mjcf::{
    MjcfImport, MjcfPart, MjcfReport, NameSource, SITE_CONTACT_TOLERANCE, SiteContact,
    category_from_model_name, read_mjcf, read_mjcf_slice, read_mjcf_with_limits,
};
pub use self::obj::{
    ObjImport, ObjReport, obj_to_string, read_obj, read_obj_slice, read_obj_with_limits, write_obj,
};
pub use self::off::{read_obj_seg, read_off, read_off_slice};
pub use self::partnet::{
    PartnetImport, PartnetLevel, is_partnet_dir, read_partnet, read_partnet_with,
};
pub use self::ply::{
    LabelledPoint, PLY_POINT_BYTES, PlyOptions, PointLabels, points_ply_from_slice,
    points_ply_to_vec, points_ply_to_vec_with, read_points_ply, shape_points, write_points_ply,
    write_points_ply_with,
};
pub use self::pts::{
    SHAPENET_PART_SYNSETS, pts_seg_path, read_pts, read_pts_slice, shapenet_part_category,
};
pub use self::sidecar::{
    NormalisedBox, SIDECAR_FORMAT, Sidecar, SidecarContact, SidecarPart, SplitBy, SplitRule,
    SplitTarget, default_sidecar_path,
};
pub use self::stl::{parse_stl, read_stl};

/// Every `.glb` file under `dir` (recursively, in sorted path order): how the shipped
/// library (`data/library/<category>/<name>.glb`) and run folders are listed.
pub fn find_glb_files(dir: &std::path::Path) -> crate::Result<Vec<std::path::PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        let entries = std::fs::read_dir(&folder).map_err(|e| crate::GeomError::io(&folder, e))?;
        for entry in entries {
            let path = entry.map_err(|e| crate::GeomError::io(&folder, e))?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
            {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}
