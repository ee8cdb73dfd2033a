//! Shaded thumbnails of shapes, parts coloured by label (or each part in its own colour, to
//! check a segmentation): our own z-buffer rasterizer.
//!
//! The camera looks at the shape's bounding-box centre from the front-right, above
//! (azimuth and elevation configurable), with an orthographic projection that fits the
//! bounding sphere. Triangles are flat-shaded with two-sided lighting (polygon soups have
//! no consistent winding) and the image is supersampled 3×3 for smooth edges. The shape's
//! footprint (every triangle projected straight down onto the ground plane) is drawn as a
//! light shadow behind it, so that a reader sees at a glance which parts stand on the ground
//! and which float.
//!
//! `--sheet FILE` puts many renders on one captioned contact sheet, for review
//! (`../shared/design/HUMAN-REVIEW.md`: a judge sees the renders and their ids only).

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
    #[arg(short, long, value_name = "DIR", required_unless_present = "sheet")]
    out: Option<PathBuf>,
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
    /// Also (or, without `--out`, only) write one contact sheet of every shape, each render
    /// captioned with its file name (stem), to this PNG file.
    #[arg(long, value_name = "FILE")]
    sheet: Option<PathBuf>,
    /// Renders per row of the contact sheet.
    #[arg(long, default_value_t = 6, value_name = "N")]
    columns: u32,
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
/// The footprint's colour on the ground (linear RGB).
const SHADOW: [f32; 3] = [0.62, 0.62, 0.64];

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
    let to_screen = |v: Vector| {
        let p = view_matrix.transform_point3(v);
        // Camera space: x right, y up, looking down −z; depth = −z.
        Vector::new(
            n as f32 * 0.5 + p.x * scale,
            n as f32 * 0.5 - p.y * scale,
            -p.z,
        )
    };
    // The footprint first, at infinite depth, so that every part covers it.
    let ground = aabb.min.z;
    let mut shadow = vec![f32::INFINITY; n * n];
    for part in &shape.parts {
        let flat: Vec<Vector> = part
            .mesh
            .vertices()
            .iter()
            .map(|v| to_screen(Vector::new(v.x, v.y, ground)))
            .collect();
        for corners in part.mesh.triangles() {
            let [a, b, c] = corners.map(|i| flat[i as usize]);
            raster_triangle(a, b, c, n, &mut shadow, &mut color, SHADOW);
        }
    }
    for (part_idx, part) in shape.parts.iter().enumerate() {
        let base = if view.by_part {
            part_color(part_idx)
        } else {
            io::label_color(part.label.as_ref())
        };
        let projected: Vec<Vector> = part.mesh.vertices().iter().map(|v| to_screen(*v)).collect();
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

/// Height of a caption band under each render of a contact sheet, in pixels.
const CAPTION: u32 = 24;
/// Pixels per font pixel of the captions (8×8 glyphs drawn at 16×16).
const GLYPH_SCALE: u32 = 2;

/// One contact sheet: the `renders` with their captions under them, `columns` per row, on a
/// white ground with a 4-pixel gutter. Captions longer than a cell are cut.
pub(crate) fn contact_sheet(
    renders: &[(String, image::RgbImage)],
    columns: u32,
) -> image::RgbImage {
    const GUTTER: u32 = 4;
    let columns = columns.max(1).min(renders.len().max(1) as u32);
    let rows = (renders.len() as u32).div_ceil(columns).max(1);
    let cell = renders.iter().map(|(_, r)| r.width()).max().unwrap_or(8);
    let (cell_w, cell_h) = (cell + 2 * GUTTER, cell + CAPTION + 2 * GUTTER);
    let mut sheet =
        image::RgbImage::from_pixel(columns * cell_w, rows * cell_h, image::Rgb([255; 3]));
    for (k, (caption, render)) in renders.iter().enumerate() {
        let (col, row) = (k as u32 % columns, k as u32 / columns);
        let (x0, y0) = (col * cell_w + GUTTER, row * cell_h + GUTTER);
        image::imageops::overlay(&mut sheet, render, i64::from(x0), i64::from(y0));
        let glyph = 8 * GLYPH_SCALE;
        let fits = (cell / glyph) as usize;
        let text: String = caption.chars().take(fits).collect();
        let width = text.chars().count() as u32 * glyph;
        let tx = x0 + (cell.saturating_sub(width)) / 2;
        let ty = y0 + cell + (CAPTION - glyph) / 2;
        draw_text(&mut sheet, &text, tx, ty);
    }
    sheet
}

/// Draws `text` (ASCII; anything else as `?`) in black at (`x`, `y`), top-left, with the
/// 8×8 public-domain font of `font8x8` scaled by [`GLYPH_SCALE`].
fn draw_text(image: &mut image::RgbImage, text: &str, x: u32, y: u32) {
    for (k, ch) in text.chars().enumerate() {
        let code = if ch.is_ascii() {
            ch as usize
        } else {
            '?' as usize
        };
        let rows = font8x8::legacy::BASIC_LEGACY[code];
        for (dy, bits) in rows.iter().enumerate() {
            for dx in 0..8u32 {
                if bits >> dx & 1 == 0 {
                    continue;
                }
                for sy in 0..GLYPH_SCALE {
                    for sx in 0..GLYPH_SCALE {
                        let px = x + (k as u32 * 8 + dx) * GLYPH_SCALE + sx;
                        let py = y + dy as u32 * GLYPH_SCALE + sy;
                        if px < image.width() && py < image.height() {
                            image.put_pixel(px, py, image::Rgb([0; 3]));
                        }
                    }
                }
            }
        }
    }
}

/// Runs `fame render`.
pub(crate) fn run(args: &RenderArgs) -> CliResult {
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
    }
    let view = View {
        size: args.size,
        azimuth: args.azimuth,
        elevation: args.elevation,
        by_part: args.by_part,
    };
    let mut sheet = Vec::new();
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
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("shape");
        if let Some(out) = &args.out {
            let file = out.join(format!("{stem}.png"));
            io::write_atomic(
                &file,
                &png_bytes(&image).map_err(crate::CliError::Internal)?,
            )?;
            println!("{}", file.display());
        }
        if args.sheet.is_some() {
            sheet.push((stem.to_string(), image));
        }
    }
    if let Some(file) = &args.sheet {
        let image = contact_sheet(&sheet, args.columns);
        io::write_atomic(file, &png_bytes(&image).map_err(crate::CliError::Internal)?)?;
        println!("{}", file.display());
    }
    Ok(())
}
