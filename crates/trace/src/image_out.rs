//! Image files: linear OpenEXR (f32 RGB) and 8-bit sRGB PNG, encoded to bytes so callers can
//! write them atomically; reading an EXR back (for reference comparisons).

use crate::TraceError;
use crate::render::XyzImage;
use sharp_colour::{RgbSpace, srgb_encode};
use std::io::Cursor;
use std::path::Path;

/// A linear RGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Linear RGB per pixel, row-major from the top-left.
    pub pixels: Vec<[f32; 3]>,
}

/// Converts an XYZ image to linear RGB in `space`; non-finite results (which the renderer
/// never produces) become 0 and are counted.
pub fn xyz_to_rgb_image(img: &XyzImage, space: &RgbSpace) -> (RgbImage, usize) {
    let m = space.xyz_to_rgb_matrix();
    let mut bad = 0;
    let pixels = img
        .pixels
        .iter()
        .map(|p| {
            let rgb = [0, 1, 2].map(|r| {
                (m[(r, 0)] * p[0] as f64 + m[(r, 1)] * p[1] as f64 + m[(r, 2)] * p[2] as f64) as f32
            });
            if rgb.iter().all(|v| v.is_finite()) {
                rgb
            } else {
                bad += 1;
                [0.0; 3]
            }
        })
        .collect();
    (
        RgbImage {
            width: img.width,
            height: img.height,
            pixels,
        },
        bad,
    )
}

/// Converts linear RGB in `space` back to XYZ.
pub fn rgb_to_xyz_pixels(img: &RgbImage, space: &RgbSpace) -> Vec<[f32; 3]> {
    let m = space.rgb_to_xyz_matrix();
    img.pixels
        .iter()
        .map(|p| {
            [0, 1, 2].map(|r| {
                (m[(r, 0)] * p[0] as f64 + m[(r, 1)] * p[1] as f64 + m[(r, 2)] * p[2] as f64) as f32
            })
        })
        .collect()
}

/// Encodes a linear RGB image as an OpenEXR file (f32 channels R, G, B).
pub fn exr_bytes(img: &RgbImage) -> Result<Vec<u8>, TraceError> {
    use exr::prelude::*;
    let w = img.width as usize;
    let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
        let p = img.pixels[y * w + x];
        (p[0], p[1], p[2])
    });
    let image = Image::from_channels((w, img.height as usize), channels);
    let mut buf = Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut buf)
        .map_err(|e| TraceError::Image(format!("cannot encode EXR: {e}")))?;
    Ok(buf.into_inner())
}

/// Reads the first RGB(A) layer of an OpenEXR file as linear RGB.
pub fn read_exr(path: &Path) -> Result<RgbImage, TraceError> {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![[0.0f32; 3]; res.width() * res.height()]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b];
        },
    )
    .map_err(|e| TraceError::Image(format!("{}: cannot read EXR: {e}", path.display())))?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    Ok(RgbImage {
        width: size.width() as u32,
        height: size.height() as u32,
        pixels,
    })
}

/// Encodes 8-bit RGB pixels as a PNG.
pub fn png_bytes_rgb8(width: u32, height: u32, rgb8: &[u8]) -> Result<Vec<u8>, TraceError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc
            .write_header()
            .map_err(|e| TraceError::Image(format!("cannot encode PNG: {e}")))?;
        w.write_image_data(rgb8)
            .map_err(|e| TraceError::Image(format!("cannot encode PNG: {e}")))?;
    }
    Ok(out)
}

/// Encodes a linear sRGB image as an 8-bit sRGB PNG after scaling by 2^exposure (values
/// clipped to [0, 1]).
pub fn png_bytes_srgb(img: &RgbImage, exposure_stops: f32) -> Result<Vec<u8>, TraceError> {
    let k = 2f32.powf(exposure_stops);
    let data: Vec<u8> = img
        .pixels
        .iter()
        .flat_map(|p| {
            p.map(|v| (srgb_encode(((v * k) as f64).clamp(0.0, 1.0)) * 255.0 + 0.5) as u8)
        })
        .collect();
    png_bytes_rgb8(img.width, img.height, &data)
}
