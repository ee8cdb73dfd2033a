//! Shaded thumbnails of shapes, parts coloured by label (or each part in its own colour, to
//! check a segmentation): our own z-buffer rasterizer.
//!
//! The camera looks at the shape's bounding-box centre from the front-right, above
//! (azimuth and elevation configurable), with an orthographic projection that fits the
//! bounding sphere. Triangles are flat-shaded with two-sided lighting (polygon soups have
//! no consistent winding) and the image is supersampled 3×3 for smooth edges.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use fame_geom::math::{Vector, glam};
use fame_geom::{Shape, io};

use crate::CliResult;

/// Arguments of `fame render`.
#[derive(Args, Debug)]
pub(crate) struct RenderArgs {
    /// Shape files.
    #[arg(required = true, value_name = "SHAPE")]
    shapes: Vec<PathBuf>,
    /// The output folder; each shape becomes `<DIR>/<name>.png`.
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 256)]
    size: u32,
    /// Camera azimuth in degrees, counter-clockwise from the front (−y) seen from above.
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    azimuth: f32,
    /// Camera elevation in degrees above the ground plane.
    #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
    elevation: f32,
    /// Colour each part differently instead of by label (to see the segmentation).
    #[arg(long)]
    by_part: bool,
}

/// How to look at a shape.
#[derive(Clone, Copy, Debug)]
pub(crate) struct View {
    /// Image width and height.
    pub(crate) size: u32,
    /// Azimuth in degrees.
    pub(crate) azimuth: f32,
    /// Elevation in degrees.
    pub(crate) elevation: f32,
    /// Colour by part (distinct hues in part order) instead of by label.
    pub(crate) by_part: bool,
}

impl Default for View {
    fn default() -> Self {
        View {
            size: 256,
            azimuth: 35.0,
            elevation: 25.0,
            by_part: false,
        }
    }
}

const SUPERSAMPLE: u32 = 3;
const BACKGROUND: [f32; 3] = [1.0, 1.0, 1.0];

/// Renders `shape` to an RGB image.
pub(crate) fn render(shape: &Shape, view: &View) -> image::RgbImage {
    let size = view.size.max(8);
    let n = (size * SUPERSAMPLE) as usize;
    let aabb = shape.aabb();
    let center = aabb.center();
    let radius = (aabb.diagonal() * 0.5).max(1e-6);
    let (az, el) = (view.azimuth.to_radians(), view.elevation.to_radians());
    // The front of a canonical shape faces −y.
    let direction = Vector::new(az.sin() * el.cos(), -az.cos() * el.cos(), el.sin());
    let eye = center + direction * (radius * 4.0);
    let view_matrix = glam::camera::rh::view::look_at_mat4(eye, center, Vector::Z);
    let light = (direction + Vector::new(0.3, 0.0, 0.6)).normalize();
    let scale = n as f32 / (2.0 * radius * 1.05);
    let mut depth = vec![f32::INFINITY; n * n];
    let mut color = vec![BACKGROUND; n * n];
    for (part_idx, part) in shape.parts.iter().enumerate() {
        let base = if view.by_part {
            part_color(part_idx)
        } else {
            io::label_color(part.label.as_ref())
        };
        let projected: Vec<Vector> = part
            .mesh
            .vertices()
            .iter()
            .map(|v| {
                let p = view_matrix.transform_point3(*v);
                // Camera space: x right, y up, looking down −z; depth = −z.
                Vector::new(
                    n as f32 * 0.5 + p.x * scale,
                    n as f32 * 0.5 - p.y * scale,
                    -p.z,
                )
            })
            .collect();
        for (t, corners) in part.mesh.triangles().iter().enumerate() {
            let normal = part.mesh.triangle_normal(t);
            let shade = 0.35 + 0.65 * normal.dot(light).abs();
            let rgb = [base[0] * shade, base[1] * shade, base[2] * shade];
            let [a, b, c] = corners.map(|i| projected[i as usize]);
            raster_triangle(a, b, c, n, &mut depth, &mut color, rgb);
        }
    }
    let mut image = image::RgbImage::new(size, size);
    for (x, y, pixel) in image.enumerate_pixels_mut() {
        let mut sum = [0.0f32; 3];
        for dy in 0..SUPERSAMPLE {
            for dx in 0..SUPERSAMPLE {
                let i = ((y * SUPERSAMPLE + dy) as usize) * n + (x * SUPERSAMPLE + dx) as usize;
                for (s, c) in sum.iter_mut().zip(color[i]) {
                    *s += c;
                }
            }
        }
        let k = (SUPERSAMPLE * SUPERSAMPLE) as f32;
        // The palette is linear RGB: encode to sRGB for display.
        *pixel = image::Rgb(sum.map(|s| (srgb(s / k) * 255.0).round().clamp(0.0, 255.0) as u8));
    }
    image
}

/// A distinct colour for the `k`-th part: hues a golden angle apart, alternating lightness.
fn part_color(k: usize) -> [f32; 3] {
    let hue = (k as f32 * 0.618_034).fract() * 6.0;
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    let light = if k.is_multiple_of(2) { 0.85 } else { 0.55 };
    [r * light + 0.05, g * light + 0.05, b * light + 0.05]
}

/// Linear to sRGB.
fn srgb(linear: f32) -> f32 {
    let x = linear.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Fills triangle `abc` (x, y in pixels, z = depth) with a depth test, sampling pixel
/// centres.
fn raster_triangle(
    a: Vector,
    b: Vector,
    c: Vector,
    n: usize,
    depth: &mut [f32],
    color: &mut [[f32; 3]],
    rgb: [f32; 3],
) {
    let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if area.abs() < 1e-12 || !area.is_finite() {
        return;
    }
    let min_x = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
    let max_x = (a.x.max(b.x).max(c.x).ceil() as usize).min(n);
    let min_y = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
    let max_y = (a.y.max(b.y).max(c.y).ceil() as usize).min(n);
    for y in min_y..max_y {
        let py = y as f32 + 0.5;
        for x in min_x..max_x {
            let px = x as f32 + 0.5;
            let w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
            let w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * a.z + w1 * b.z + w2 * c.z;
            let i = y * n + x;
            if z < depth[i] {
                depth[i] = z;
                color[i] = rgb;
            }
        }
    }
}

/// Encodes an image as PNG bytes.
pub(crate) fn png_bytes(image: &image::RgbImage) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .context("encoding a PNG")?;
    Ok(bytes)
}

/// Runs `fame render`.
pub(crate) fn run(args: &RenderArgs) -> CliResult {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let view = View {
        size: args.size,
        azimuth: args.azimuth,
        elevation: args.elevation,
        by_part: args.by_part,
    };
    for path in &args.shapes {
        let shape = fame_geom::io::read_any(path)?.shape;
        if shape.parts.iter().any(|p| p.is_point_set()) {
            return Err(anyhow::anyhow!(
                "{}: a point set has no surface to render (fame render draws triangles)",
                path.display()
            )
            .into());
        }
        let image = render(&shape, &view);
        let out = args.out.join(format!(
            "{}.png",
            path.file_stem().and_then(|s| s.to_str()).unwrap_or("shape")
        ));
        io::write_atomic(&out, &png_bytes(&image).map_err(crate::CliError::Internal)?)?;
        println!("{}", out.display());
    }
    Ok(())
}
