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

/// The OpenEXR `chromaticities` attribute of `space`: its primaries and white point (CIE 1931
/// xy), so that readers know the RGB space instead of assuming Rec. 709.
pub fn exr_chromaticities(space: &RgbSpace) -> exr::meta::attribute::Chromaticities {
    use exr::math::Vec2;
    let xy = |p: [f64; 2]| Vec2(p[0] as f32, p[1] as f32);
    exr::meta::attribute::Chromaticities {
        red: xy(space.primaries[0]),
        green: xy(space.primaries[1]),
        blue: xy(space.primaries[2]),
        white: xy(space.white_xy),
    }
}

/// Image attributes of an RGB OpenEXR in `space`: `chromaticities` (primaries and white) and
/// the standard `adoptedNeutral` attribute (the white's xy, where the OpenEXR standard
/// attributes put the white point a viewer adapts to).
pub(crate) fn image_attributes(
    space: &RgbSpace,
    size: (usize, usize),
) -> exr::meta::header::ImageAttributes {
    let mut a = exr::meta::header::ImageAttributes::with_size(size);
    a.chromaticities = Some(exr_chromaticities(space));
    a
}

/// Layer attributes of an RGB OpenEXR in `space`: `adoptedNeutral` = the white's xy.
pub(crate) fn layer_attributes(space: &RgbSpace) -> exr::meta::header::LayerAttributes {
    exr::meta::header::LayerAttributes {
        adopted_neutral: Some(exr::math::Vec2(
            space.white_xy[0] as f32,
            space.white_xy[1] as f32,
        )),
        ..Default::default()
    }
}

/// Encodes a linear RGB image in `space` as an OpenEXR file (f32 channels R, G, B, with the
/// `chromaticities` and `adoptedNeutral` attributes of `space`).
pub fn exr_bytes(img: &RgbImage, space: &RgbSpace) -> Result<Vec<u8>, TraceError> {
    let mut buf = Cursor::new(Vec::new());
    write_exr_to(img, space, &mut buf)
        .map_err(|e| TraceError::Image(format!("cannot encode EXR: {e}")))?;
    Ok(buf.into_inner())
}

/// Encodes `img` (linear RGB in `space`) as OpenEXR straight into `out` (no intermediate
/// buffer): use it with `sharp_io::write_atomic_with(path, |w| write_exr_to(&img, space, w))`.
pub fn write_exr_to<W: std::io::Write + std::io::Seek>(
    img: &RgbImage,
    space: &RgbSpace,
    out: &mut W,
) -> std::io::Result<()> {
    use exr::prelude::*;
    let w = img.width as usize;
    let size = (w, img.height as usize);
    let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
        let p = img.pixels[y * w + x];
        (p[0], p[1], p[2])
    });
    let layer = Layer::new(
        size,
        layer_attributes(space),
        Encoding::FAST_LOSSLESS,
        channels,
    );
    Image::new(image_attributes(space, size), layer)
        .write()
        .to_buffered(out)
        .map_err(|e| std::io::Error::other(format!("cannot encode EXR: {e}")))
}

/// Writes `img` (linear RGB in `space`) as OpenEXR to `path` with the workspace's one atomic
/// writer, streaming.
pub fn write_exr_atomic(path: &Path, img: &RgbImage, space: &RgbSpace) -> Result<(), TraceError> {
    sharp_io::write_atomic_with(path, |w| write_exr_to(img, space, w))
        .map_err(|e| TraceError::Image(e.to_string()))
}

/// Most pixels [`read_exr`] accepts (checked on the header, before the pixel buffer exists).
pub const MAX_READ_PIXELS: usize = 1 << 26;

/// Reads the first RGB(A) layer of an OpenEXR file as linear RGB. The file must be a regular
/// file within the texture limit of `sharp-io`, of at most [`MAX_READ_PIXELS`] pixels.
pub fn read_exr(path: &Path) -> Result<RgbImage, TraceError> {
    let bytes = sharp_io::read_bounded(path, sharp_io::InputKind::Texture)
        .map_err(|e| TraceError::Image(e.to_string()))?;
    use exr::prelude::{ReadChannels as _, ReadLayers as _};
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |res, _| {
                let n = res.width().saturating_mul(res.height());
                // An oversize header gets no buffer; the size check below reports it.
                let px = if n <= MAX_READ_PIXELS {
                    vec![[0.0f32; 3]; n]
                } else {
                    Vec::new()
                };
                (res.width(), px)
            },
            |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                if let Some(p) = px.get_mut(pos.y() * *w + pos.x()) {
                    *p = [r, g, b];
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| TraceError::Image(format!("{}: cannot read EXR: {e}", path.display())))?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    if pixels.len() != size.width().saturating_mul(size.height()) {
        return Err(TraceError::Image(format!(
            "{}: EXR of {}x{} pixels is larger than the {MAX_READ_PIXELS}-pixel limit",
            path.display(),
            size.width(),
            size.height()
        )));
    }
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
    if !(k.is_finite() && k > 0.0) {
        return Err(TraceError::Image(format!(
            "exposure {exposure_stops} stops: the scale 2^{exposure_stops} is not a finite positive number"
        )));
    }
    let data: Vec<u8> = img
        .pixels
        .iter()
        .flat_map(|p| {
            p.map(|v| (srgb_encode(((v * k) as f64).clamp(0.0, 1.0)) * 255.0 + 0.5) as u8)
        })
        .collect();
    png_bytes_rgb8(img.width, img.height, &data)
}
